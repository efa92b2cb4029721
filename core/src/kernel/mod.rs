//! The two interchangeable kernels behind one API.
//!
//! [`scalar`] follows MODEL.md line by line with `glam::Vec3`, one pixel at
//! a time: the reference. [`simd`] casts eight consecutive pixels of a row
//! at once with `wide::f32x8`, structure of arrays, masks and blends
//! instead of per-lane branches. They share the prepared [`Frame`] and
//! nothing else, so each can be read (and checked) on its own.

pub(crate) mod pow;
pub(crate) mod scalar;
pub(crate) mod simd;
pub(crate) mod vec3x8;

use crate::Frame;

/// Which kernel renders a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Kernel {
    /// One ray at a time, plain `glam::Vec3` code: the readable reference.
    Scalar,
    /// Eight rays per `wide::f32x8` lane group.
    #[default]
    Simd,
}

impl Kernel {
    /// Both kernels, reference first.
    pub const ALL: [Kernel; 2] = [Kernel::Scalar, Kernel::Simd];

    /// The kernel's name as the CLI spells it (`scalar`, `simd`).
    pub const fn name(self) -> &'static str {
        match self {
            Kernel::Scalar => "scalar",
            Kernel::Simd => "simd",
        }
    }
}

/// Renders pixels `x0 .. x0 + out.len()` of row `row` as linear brightness.
/// The caller has checked that the span lies inside the image.
pub(crate) fn render_span<const N: usize>(
    kernel: Kernel,
    frame: &Frame<N>,
    row: u32,
    x0: u32,
    out: &mut [f32],
) {
    match kernel {
        Kernel::Scalar => scalar::render_span(frame, row, x0, out),
        Kernel::Simd => simd::render_span(frame, row, x0, out),
    }
}

#[cfg(test)]
mod tests;
