//! The one place where floating-point functions come from.
//!
//! `core` has no `f32::sqrt`, `sin` or `powf`, so every such call in the
//! crate goes through these wrappers over `libm`. Keeping them here means
//! the no_std build has a single place to look, and a target with a faster
//! instruction for one of them changes one line.
//!
//! On x86-64 the square roots do not go through `libm`: its x86 `sqrt` and
//! `sqrtf` are inline assembly in the legacy SSE encoding (`sqrtsd`), and
//! one of those between AVX instructions cost about 120 ns on the Zen 3
//! machine of `benches/README.md` ("A square root in the AVX encoding"),
//! where the VEX form that `wide`'s vectors compile to costs a few cycles.
//! glam's `length` and `normalize` take `libm`'s, so the core's own code
//! uses [`length64`] and [`normalize64`].

/// Square root.
#[inline]
pub fn sqrt(x: f32) -> f32 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        vsqrt(x)
    }
    #[cfg(target_arch = "x86_64")]
    {
        wide::f32x4::splat(x).sqrt().to_array()[0]
    }
    #[cfg(not(any(
        all(target_arch = "arm", target_abi = "eabihf"),
        target_arch = "x86_64"
    )))]
    {
        libm::sqrtf(x)
    }
}

/// Lane-wise square root of eight values, for the SIMD kernel.
///
/// On a hard-float ARM (Cortex-M4F and up) `wide` has no vector square
/// root and falls back to a software routine in `f64`, so the lanes go one
/// by one through the FPU's `vsqrt.f32` instead.
#[inline]
pub fn sqrt8(x: wide::f32x8) -> wide::f32x8 {
    #[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
    {
        wide::f32x8::from_array(x.to_array().map(vsqrt))
    }
    #[cfg(not(all(target_arch = "arm", target_abi = "eabihf")))]
    {
        x.sqrt()
    }
}

/// The smaller of `a` and `b`, where `b` is not NaN (a NaN `a` gives
/// `b`, as `f32::min` does).
///
/// A comparison and a select: `f32::min` must order `-0.0` below `0.0`
/// and becomes a call to `fminf` on the Cortex-M4F, whose FPU has no
/// minimum instruction (about 12 instructions against 3).
#[inline]
pub fn min(a: f32, b: f32) -> f32 {
    if a < b { a } else { b }
}

/// The larger of `a` and `b`, where `b` is not NaN (a NaN `a` gives `b`,
/// as `f32::max` does). See [`min`] for why not `f32::max`.
#[inline]
pub fn max(a: f32, b: f32) -> f32 {
    if a > b { a } else { b }
}

/// Absolute value.
#[inline]
pub fn abs(x: f32) -> f32 {
    libm::fabsf(x)
}

/// `x` raised to `y`.
#[inline]
pub fn powf(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}

/// `x = m 2^e` with `m` in `[0.5, 1)`, in `f64`.
pub fn frexp(x: f64) -> (f64, i32) {
    libm::frexp(x)
}

/// `x 2^e`, in `f64`.
pub fn ldexp(x: f64, e: i32) -> f64 {
    libm::ldexp(x, e)
}

/// Square root in `f64`, for per-frame set-up.
#[inline]
pub fn sqrt64(x: f64) -> f64 {
    #[cfg(target_arch = "x86_64")]
    {
        wide::f64x2::splat(x).sqrt().to_array()[0]
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        libm::sqrt(x)
    }
}

/// `|v|` in `f64` through [`sqrt64`] (glam's `length` is `libm`'s; see the
/// module's note). Both round the same exact square root, so the value is
/// the same to the bit.
#[inline]
pub fn length64(v: glam::DVec3) -> f64 {
    sqrt64(v.length_squared())
}

/// `v / |v|` through [`length64`], computed as glam's `normalize` is (the
/// same bits).
#[inline]
pub fn normalize64(v: glam::DVec3) -> glam::DVec3 {
    v * (1.0 / length64(v))
}

/// Floor and ceiling in `f64`, for per-frame set-up.
///
/// Where `f64` is in hardware (x86-64, AArch64) through an integer
/// conversion: `libm`'s bit-by-bit version was a call per sphere and 7% of
/// preparing a large frame. Elsewhere `libm`'s, which is smaller code on
/// a soft-float MCU.
pub fn floor64(x: f64) -> f64 {
    #[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
    {
        if x.is_nan() || x.abs() >= TWO_52 || x == 0.0 {
            // Already an integer (or 0, whose sign stays, or NaN).
            return x;
        }
        let t = x as i64 as f64;
        if t > x { t - 1.0 } else { t }
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        libm::floor(x)
    }
}

/// See [`floor64`].
pub fn ceil64(x: f64) -> f64 {
    #[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
    {
        if x.is_nan() || x.abs() >= TWO_52 || x == 0.0 {
            return x;
        }
        let t = x as i64 as f64;
        // A result of 0 from below keeps `x`'s sign, as `ceil` does.
        let up = if t < x { t + 1.0 } else { t };
        if up == 0.0 { 0.0f64.copysign(x) } else { up }
    }
    #[cfg(not(any(target_arch = "x86_64", target_arch = "aarch64")))]
    {
        libm::ceil(x)
    }
}

/// `2^52`: every `f64` at least this large is an integer.
#[cfg(any(target_arch = "x86_64", target_arch = "aarch64"))]
const TWO_52: f64 = 4_503_599_627_370_496.0;

/// Sine and cosine of an angle given in degrees, computed in `f64`.
///
/// Degrees are reduced modulo 360 before the conversion so that a pan of
/// exactly 360 degrees gives back the same matrix (to the last bit) as no
/// pan at all.
pub fn sin_cos_degrees(degrees: f32) -> (f32, f32) {
    let (s, c) = sin_cos_degrees64(degrees);
    (s as f32, c as f32)
}

/// [`sin_cos_degrees`] before rounding to `f32`.
///
/// The quadrant is taken off in degrees, exactly (`d - 90 q` of an angle
/// below 360 in magnitude is an `f64` without rounding), which leaves an
/// angle of at most 45 degrees, whose sine and cosine a short series gives
/// to `f64` precision. So multiples of 90 degrees come out exact, and the
/// firmware carries no general argument reduction (`libm`'s `rem_pio2`, 3
/// KB of code).
pub fn sin_cos_degrees64(degrees: f32) -> (f64, f64) {
    // In `f32`: `fmod` is exact in any format, and the 32-bit one is the
    // smaller code on a 32-bit MCU.
    let reduced = f64::from(libm::fmodf(degrees, 360.0));
    let quadrant = libm::round(reduced / 90.0);
    let (s, c) = sin_cos_small((reduced - 90.0 * quadrant).to_radians());
    // No negative zeros: `-0.0` of a right angle would only flip signs.
    let neg = |v: f64| if v == 0.0 { 0.0 } else { -v };
    match (quadrant as i32).rem_euclid(4) {
        0 => (s, c),
        1 => (c, neg(s)),
        2 => (neg(s), neg(c)),
        _ => (neg(c), s),
    }
}

/// Sine and cosine of `|x| <= pi/4` by their Taylor series to `x^19` and
/// `x^20`: the first term left out is below `10^-21` of the result.
fn sin_cos_small(x: f64) -> (f64, f64) {
    let x2 = x * x;
    // sin x = x (1 - x^2/(2*3) (1 - x^2/(4*5) (1 - ...))), cos alike; the
    // factors' reciprocals are constants (a division is a long call in a
    // soft-float f64).
    let mut sin = 1.0;
    let mut cos = 1.0;
    for k in (0..TERMS).rev() {
        sin = 1.0 - x2 * SIN_FACTORS[k] * sin;
        cos = 1.0 - x2 * COS_FACTORS[k] * cos;
    }
    (x * sin, cos)
}

/// Terms of [`sin_cos_small`]'s series after the first.
const TERMS: usize = 10;

/// `1 / ((2k) (2k + 1))` for `k = 1 ..= TERMS`.
const SIN_FACTORS: [f64; TERMS] = factors(1);

/// `1 / ((2k - 1) (2k))` for `k = 1 ..= TERMS`.
const COS_FACTORS: [f64; TERMS] = factors(0);

/// `1 / ((2k - 1 + odd) (2k + odd))` for `k = 1 ..= TERMS`.
const fn factors(odd: u32) -> [f64; TERMS] {
    let mut out = [0.0; TERMS];
    let mut k = 0;
    while k < TERMS {
        let n = 2 * (k as u32 + 1) + odd;
        out[k] = 1.0 / ((n - 1) as f64 * n as f64);
        k += 1;
    }
    out
}

/// The FPU's square root, `vsqrt.f32`, which every hard-float ARM target
/// has.
///
/// `libm::sqrtf` is a bit-by-bit software loop on ARM (hundreds of
/// instructions); `vsqrt.f32` is IEEE 754's correctly rounded square root,
/// the same value `libm::sqrtf` returns (it is correctly rounded too), so
/// the results do not depend on the target.
///
/// Stable Rust only lets `asm!` name VFP registers when the `vfp2` feature
/// is on, and the Cortex-M4F's single-precision FPU (`vfp4d16sp`) does not
/// have it. So the value travels in a core register and the instruction
/// borrows `s0`, saving and restoring it: four `vmov`s around the `vsqrt`,
/// still a few dozen times cheaper than the software loop.
#[cfg(all(target_arch = "arm", target_abi = "eabihf"))]
#[allow(unsafe_code)]
#[inline]
fn vsqrt(x: f32) -> f32 {
    let mut bits = x.to_bits();
    // SAFETY: the block only moves values between core registers and `s0`
    // and runs `vsqrt.f32` on `s0`. `s0` is saved into `saved` first and
    // restored last, so no register the compiler allocated changes except
    // the declared operands. It touches no memory and no stack (`nomem`,
    // `nostack`) and its result depends only on its input (`pure`). The
    // `eabihf` ABI guarantees an FPU with VFP registers that is enabled
    // before Rust code runs (cortex-m-rt does this for the eabihf targets).
    // `vsqrt.f32` may set the FPSCR's cumulative exception bits (invalid
    // for a negative input, inexact), so `preserves_flags` is not claimed.
    unsafe {
        core::arch::asm!(
            "vmov {saved}, s0",
            "vmov s0, {bits}",
            "vsqrt.f32 s0, s0",
            "vmov {bits}, s0",
            "vmov s0, {saved}",
            bits = inout(reg) bits,
            saved = out(reg) _,
            options(pure, nomem, nostack),
        );
    }
    f32::from_bits(bits)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_roots_equal_libm_to_the_bit() {
        // Both round the exact root to nearest, so any difference is a
        // wrong lane or a lost special value. Walks the bit patterns of
        // every magnitude, subnormals, zeros, infinities and a NaN.
        let mut bits = 0u32;
        while bits < 0x7f80_0000 {
            let x = f32::from_bits(bits);
            assert_eq!(sqrt(x).to_bits(), libm::sqrtf(x).to_bits(), "{x:e}");
            let y = f64::from(x) * 1.000_000_1;
            assert_eq!(sqrt64(y).to_bits(), libm::sqrt(y).to_bits(), "{y:e}");
            bits += 0x1357;
        }
        for x in [0.0f32, -0.0, f32::INFINITY, f32::MIN_POSITIVE / 8.0] {
            assert_eq!(sqrt(x).to_bits(), libm::sqrtf(x).to_bits(), "{x:e}");
            let y = f64::from(x);
            assert_eq!(sqrt64(y).to_bits(), libm::sqrt(y).to_bits(), "{y:e}");
        }
        assert!(sqrt(-1.0).is_nan() && sqrt64(-1.0).is_nan());
        let v = glam::DVec3::new(3.0e-5, -4.0, 1.0e7);
        assert_eq!(length64(v).to_bits(), v.length().to_bits());
        assert_eq!(
            normalize64(v).to_array().map(f64::to_bits),
            v.normalize().to_array().map(f64::to_bits)
        );
    }

    #[test]
    fn sine_and_cosine_of_degrees_match_libm_and_are_exact_at_right_angles() {
        // Every tenth of a degree over two turns, both signs, and some
        // awkward f32 angles.
        let awkward = [
            1e-7f32, 44.999_996, 45.0, 45.000_004, 89.999_99, 359.999_97, 12_345.678,
        ];
        let angles = (-7200..=7200)
            .map(|k| k as f32 / 10.0)
            .chain(awkward)
            .chain(awkward.map(|a| -a));
        for degrees in angles {
            let (s, c) = sin_cos_degrees64(degrees);
            let radians = libm::fmod(f64::from(degrees), 360.0).to_radians();
            let (ls, lc) = (libm::sin(radians), libm::cos(radians));
            // libm is within an ulp of the truth of the angle it is given,
            // whose conversion to radians rounds by an ulp of its size;
            // ours reduces in degrees first.
            let tolerance = 4e-16 + 2.5e-16 * radians.abs();
            assert!(
                (s - ls).abs() <= tolerance && (c - lc).abs() <= tolerance,
                "{degrees}: {s} {c} vs {ls} {lc}"
            );
            assert!((s * s + c * c - 1.0).abs() <= 4e-16, "{degrees}");
        }
        for (degrees, expected) in [
            (0.0, (0.0, 1.0)),
            (90.0, (1.0, 0.0)),
            (180.0, (0.0, -1.0)),
            (-90.0, (-1.0, 0.0)),
            (270.0, (-1.0, 0.0)),
            (360.0, (0.0, 1.0)),
            (-720.0, (0.0, 1.0)),
        ] {
            let got = sin_cos_degrees64(degrees);
            assert_eq!(got, expected, "{degrees}");
            assert!(got.0.is_sign_positive() || got.0 != 0.0, "{degrees}: -0");
            assert!(got.1.is_sign_positive() || got.1 != 0.0, "{degrees}: -0");
        }
    }

    #[test]
    fn floor_and_ceiling_equal_libm_bit_for_bit() {
        let fixed = [
            0.0f64,
            -0.0,
            0.5,
            -0.5,
            1.0,
            -1.0,
            1.5,
            -1.5,
            f64::MIN_POSITIVE,
            -f64::MIN_POSITIVE,
            4_503_599_627_370_495.5,
            -4_503_599_627_370_495.5,
            4_503_599_627_370_496.0,
            9.3e18,
            -9.3e18,
            1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
        ];
        let check = |v: f64| {
            assert_eq!(
                floor64(v).to_bits(),
                libm::floor(v).to_bits(),
                "floor {v:e}"
            );
            assert_eq!(ceil64(v).to_bits(), libm::ceil(v).to_bits(), "ceil {v:e}");
        };
        fixed.into_iter().for_each(check);
        // Deterministic spread over every magnitude, and small values with
        // every kind of fraction.
        let mut x = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..100_000 {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            let v = f64::from_bits(x);
            if v.is_finite() {
                check(v);
                check(
                    f64::from_bits(x >> 12 | 0x3ff0_0000_0000_0000) - 1.0 + (x % 4096) as f64
                        - 2048.0,
                );
            }
        }
        assert!(floor64(f64::NAN).is_nan() && ceil64(f64::NAN).is_nan());
    }
}
