//! The two interchangeable kernels behind one API.
//!
//! The mathematics is written once, generic over the lane width
//! ([`lanes`]): the ray generator ([`ray`]), the hit tests ([`hit`]), the
//! nearest hit and its shading ([`trace`], [`crate::shade`]). [`scalar`]
//! runs it at `f32`, one ray at a time, testing every sphere: the
//! reference. [`simd`] runs it at `f32x8`, eight consecutive pixels of a
//! row at once, and narrows the search with its own bins.
//!
//! Both read the [`Prepared`] scene and nothing else of the frame; the
//! SIMD kernel's bins are built from it on their own.

pub(crate) mod hit;
pub(crate) mod lanes;
pub(crate) mod pow;
pub(crate) mod ray;
pub(crate) mod scalar;
pub(crate) mod simd;
pub(crate) mod tiled;
pub(crate) mod trace;

pub(crate) use simd::Bins;

use crate::prepared::Prepared;
use crate::shade::Paint;

/// Which kernel renders a frame.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Kernel {
    /// One ray at a time, every sphere tested: the readable reference.
    Scalar,
    /// Eight rays per `wide::f32x8` lane group, with screen and light bins.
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

/// Renders pixels `x0 .. x0 + out.len()` of row `row`: each the mean of
/// its `n x n` samples (one ray through the centre for `n = 1`). The
/// caller has checked that the span lies inside the image.
pub(crate) fn render_span<const N: usize, P: Paint>(
    kernel: Kernel,
    pre: &Prepared<heapless::Vec<crate::prepared::Ball, N>>,
    bins: Option<&Bins<N>>,
    row: u32,
    x0: u32,
    out: &mut [P],
) {
    match kernel {
        Kernel::Scalar => scalar::render_span(pre, row, x0, out),
        Kernel::Simd => simd::render_span(pre, bins, row, x0, out),
    }
}

#[cfg(test)]
mod tests;
