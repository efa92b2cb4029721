//! `x^n` for eight lanes, for the gloss term `Cgl^n`.
//!
//! Computed as `exp2(n * log2(x))` with short polynomials, for the only
//! inputs the shading equation produces: `x` in `(0, 1]` and `n >= 0`.
//!
//! - `log2`: `x = 2^e * m` with `m` in `[sqrt(1/2), sqrt(2))`, then
//!   `ln m = 2 atanh(u)`, `u = (m - 1) / (m + 1)`, `|u| <= 0.172`, by its
//!   odd series to `u^9`: relative error below `2e-8` before rounding.
//! - `exp2`: `y = i + f` with `i = round(y)`, `|f| <= 1/2`; `2^f` by its
//!   Taylor series to degree 6 (error below `2e-7` relative), `2^i` built in
//!   the exponent bits. `y` is held at `-126` and above, so results below
//!   `2^-126` come out as `2^-126` (an absolute error under `1.2e-38`).
//!
//! An error `δ` in `log2 x` becomes an absolute error of about
//! `ln 2 * n * δ * x^n` in the result, and `y 2^-y` is at most `0.53`, so
//! the relative error of the logarithm is not amplified by a large `n`.
//! `pow::tests` measures the worst case against `libm::powf` over the whole
//! input range: an absolute error of `1.8e-7` (x86-64-v3, at `x = 0.5075`,
//! `n = 0.5`); the test holds it under `1e-6`. The kernels' tolerance for
//! brightness is `1e-4 * white`.

use wide::{f32x8, i32x8, u32x8};

/// Twice the largest shininess that [`pow_uniform`] raises by
/// multiplication: whole numbers up to 63 and the halves between.
const MAX_TWICE: f32 = 127.0;

/// `x^n` for one `n` shared by every lane, `x` in `(0, 1]`.
///
/// Shininess is very often a small whole or half number (1, 2.5, 8, 40),
/// and then `x^n` is a handful of multiplications: the squares `x^2,
/// x^4 .. x^32` multiplied in where `n` has a bit, times `sqrt(x)` for a
/// half. Without a branch on `n` (neighbouring groups often see different
/// spheres): about 20 operations, a relative error below `4e-6` (the
/// square `x^32` carries 31 roundings), far cheaper than the logarithm and
/// exponential of [`pow`], which serves every other `n`.
#[inline]
pub(crate) fn pow_uniform(x: f32x8, n: f32) -> f32x8 {
    let twice = n * 2.0;
    // `n >= 0`, so the cast is exact exactly when 2n is a whole number.
    if !(twice <= MAX_TWICE && (twice as u32) as f32 == twice) {
        return pow(x, f32x8::splat(n));
    }
    let twice = twice as u32;
    let has = |bit: u32| f32x8::from_bits(u32x8::splat(0).simd_ne(u32x8::splat(twice & bit)));
    // Bit 0 of 2n is the half, bits 1.. are the whole part's.
    let mut result = has(1).select(crate::math::sqrt8(x), f32x8::ONE);
    let mut square = x;
    for bit in 1..7 {
        result *= has(1 << bit).select(square, f32x8::ONE);
        square *= square;
    }
    result
}

/// `x^n`, lane-wise, for `x` in `(0, 1]` and `n >= 0`. Subnormal `x` is
/// treated as the smallest normal number.
#[inline]
pub(crate) fn pow(x: f32x8, n: f32x8) -> f32x8 {
    let y = n * log2(x.max(f32x8::splat(f32::MIN_POSITIVE)));
    exp2(y.max(f32x8::splat(-126.0)))
}

/// `log2 x` for normal, positive `x`.
#[inline]
fn log2(x: f32x8) -> f32x8 {
    let bits = x.to_bits();
    // Mantissa in [1, 2) and the biased exponent as a float, with integer
    // operations only on u32 lanes.
    let mantissa = f32x8::from_bits((bits & u32x8::splat(0x007f_ffff)) | u32x8::splat(0x3f80_0000));
    let exponent = exponent_as_float(bits >> 23);
    // Move m into [sqrt(1/2), sqrt(2)) so that u stays small.
    let high = mantissa.simd_gt(f32x8::splat(core::f32::consts::SQRT_2));
    let m = high.select(mantissa * 0.5, mantissa);
    let e = exponent - f32x8::splat(127.0) + high.select(f32x8::ONE, f32x8::ZERO);

    let u = (m - f32x8::ONE) / (m + f32x8::ONE);
    let u2 = u * u;
    let series = f32x8::splat(1.0 / 9.0);
    let series = series * u2 + f32x8::splat(1.0 / 7.0);
    let series = series * u2 + f32x8::splat(1.0 / 5.0);
    let series = series * u2 + f32x8::splat(1.0 / 3.0);
    let series = series * u2 + f32x8::ONE;
    let ln_m = f32x8::splat(2.0) * u * series;
    e + ln_m * f32x8::splat(core::f32::consts::LOG2_E)
}

/// A small non-negative integer held in u32 lanes, as a float: placed in
/// the mantissa of 2^23, which then is subtracted.
#[inline]
fn exponent_as_float(small: u32x8) -> f32x8 {
    let two23 = f32x8::splat(8_388_608.0);
    f32x8::from_bits(small | two23.to_bits()) - two23
}

/// `2^y` for `y` in `[-126, 0]`.
#[inline]
fn exp2(y: f32x8) -> f32x8 {
    let i = y.round();
    let f = (y - i) * f32x8::splat(core::f32::consts::LN_2);
    // e^f, |f| <= ln2 / 2, Taylor to degree 6 in Horner form.
    let p = f32x8::splat(1.0 / 720.0);
    let p = p * f + f32x8::splat(1.0 / 120.0);
    let p = p * f + f32x8::splat(1.0 / 24.0);
    let p = p * f + f32x8::splat(1.0 / 6.0);
    let p = p * f + f32x8::splat(0.5);
    let p = p * f + f32x8::ONE;
    let p = p * f + f32x8::ONE;
    // 2^i from its biased exponent i + 127, which lies in [1, 127].
    let biased: i32x8 = (i + f32x8::splat(127.0)).round_int();
    let scale: f32x8 = wide::bytemuck::cast(biased << 23);
    p * scale
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Worst absolute error of `pow` against `libm::powf` over a grid of
    /// normal `x` in `(0, 1]` (log-spaced down to `1.26e-38`, and dense near 1) and
    /// `n` from 0 to `1e30`.
    #[test]
    fn pow_matches_libm_within_documented_bound() {
        // 1500 log-spaced, 1500 just below 1, 1000 evenly spaced.
        let x_at = |k: usize| match k {
            0..1500 => libm::powf(10.0, -37.9 * k as f32 / 1499.0),
            1500..3000 => 1.0 - (k - 1500) as f32 * 1e-6,
            _ => (k - 3000) as f32 / 1000.0 + 0.0005,
        };
        let mut xs = [0.0f32; 4000];
        for (k, x) in xs.iter_mut().enumerate() {
            *x = x_at(k);
        }
        let ns = [
            0.0, 1e-6, 0.1, 0.5, 1.0, 1.5, 2.0, 3.0, 5.0, 7.3, 10.0, 16.0, 50.0, 100.0, 1e3, 1e4,
            1e5, 1e6, 1e9, 1e30,
        ];
        let mut worst = (0.0f32, 0.0f32, 0.0f32);
        for &n in &ns {
            for chunk in xs.chunks(8) {
                let mut lanes = [1.0f32; 8];
                lanes[..chunk.len()].copy_from_slice(chunk);
                let got = pow(f32x8::from_array(lanes), f32x8::splat(n)).to_array();
                for (k, &x) in chunk.iter().enumerate() {
                    let want = libm::powf(x, n);
                    let err = (got[k] - want).abs();
                    assert!(got[k].is_finite(), "pow({x}, {n}) = {}", got[k]);
                    if err > worst.0 {
                        worst = (err, x, n);
                    }
                }
            }
        }
        assert!(
            worst.0 < 1e-6,
            "worst |pow - powf| = {:e} at x = {}, n = {}",
            worst.0,
            worst.1,
            worst.2
        );
    }

    /// The multiplied shininess against `libm::powf`, and the fallback for
    /// every other `n`.
    #[test]
    fn pow_uniform_matches_libm() {
        let ns = [
            0.0, 0.5, 1.0, 1.5, 2.0, 2.5, 3.0, 5.0, 7.5, 8.0, 13.0, 40.0, 63.5, 64.0, 64.5, 100.0,
            2.25, 1e-3,
        ];
        let mut worst = 0.0f32;
        for &n in &ns {
            for k in 0..1000 {
                let lanes: [f32; 8] =
                    core::array::from_fn(|j| 1.0 - (k * 8 + j) as f32 / 8000.0 * 0.999);
                let got = pow_uniform(f32x8::from_array(lanes), n).to_array();
                for (j, &x) in lanes.iter().enumerate() {
                    let want = libm::powf(x, n);
                    let err = (got[j] - want).abs() / want.max(1e-30);
                    assert!(
                        err < 1e-5 || (got[j] - want).abs() < 1e-6,
                        "pow_uniform({x}, {n}) = {} vs {want}",
                        got[j]
                    );
                    if want > 1e-30 {
                        worst = worst.max(err);
                    }
                }
            }
        }
        assert!(worst > 0.0, "compared nothing");
    }

    #[test]
    fn pow_edge_cases() {
        let x = f32x8::from_array([1.0, 0.5, 1e-30, 1e-45, 0.999, 0.25, 1.0, 0.5]);
        let n = f32x8::from_array([0.0, 0.0, 0.0, 3.0, 1e30, 0.5, 1e30, 1.0]);
        let got = pow(x, n).to_array();
        let want = [1.0, 1.0, 1.0, 0.0, 0.0, 0.5, 1.0, 0.5];
        for k in 0..8 {
            assert!(
                (got[k] - want[k]).abs() < 1e-6,
                "lane {k}: {} vs {}",
                got[k],
                want[k]
            );
        }
    }
}
