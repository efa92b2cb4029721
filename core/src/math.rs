//! The one place where floating-point functions come from.
//!
//! `core` has no `f32::sqrt`, `sin` or `powf`, so every such call in the
//! crate goes through these wrappers over `libm`. Keeping them here means
//! the no_std build has a single place to look, and a target with a faster
//! instruction for one of them changes one line.

/// Square root.
#[inline]
pub fn sqrt(x: f32) -> f32 {
    libm::sqrtf(x)
}

/// Lane-wise square root of eight values, for the SIMD kernel.
#[inline]
pub fn sqrt8(x: wide::f32x8) -> wide::f32x8 {
    x.sqrt()
}

/// `x` raised to `y`.
#[inline]
pub fn powf(x: f32, y: f32) -> f32 {
    libm::powf(x, y)
}

/// Sine and cosine of an angle given in degrees, computed in `f64`.
///
/// Degrees are reduced modulo 360 before the conversion so that a pan of
/// exactly 360 degrees gives back the same matrix (to the last bit) as no
/// pan at all.
pub fn sin_cos_degrees(degrees: f32) -> (f32, f32) {
    let reduced = libm::fmod(f64::from(degrees), 360.0);
    let radians = reduced.to_radians();
    (libm::sin(radians) as f32, libm::cos(radians) as f32)
}
