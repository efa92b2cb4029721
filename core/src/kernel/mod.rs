//! The interchangeable kernels behind one API.
//!
//! The mathematics is written once, generic over the lane width
//! ([`lanes`]): the ray generator ([`ray`]), the hit tests ([`hit`]), the
//! nearest hit and its shading ([`trace`], [`crate::shade`]). [`scalar`]
//! runs it at `f32`, one ray at a time, testing every sphere: the
//! reference. [`simd`] runs it at `f32x8`, eight consecutive pixels of a
//! row at once, and narrows the search with its own bins; [`binned`] is
//! that search at `f32`, for targets without vector registers.
//!
//! Both read the [`Prepared`] scene and nothing else of the frame; the
//! SIMD kernel's bins are built from it on their own.

pub(crate) mod binned;
pub(crate) mod hit;
pub(crate) mod lanes;
pub(crate) mod pow;
pub(crate) mod ray;
pub(crate) mod scalar;
pub(crate) mod simd;
pub(crate) mod tiled;
pub(crate) mod trace;

pub(crate) use simd::{Bins, RowState};

use crate::prepared::Prepared;
use crate::shade::Paint;

/// Which kernel renders a frame.
///
/// Every kernel draws the same picture (the model's); they differ in
/// speed, and in rounding only as the model allows (the SIMD kernel may
/// round differently per architecture, the others match the reference bit
/// for bit). [`Kernel::Auto`], the default, is the fastest where the code
/// runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Kernel {
    /// One ray at a time, every sphere tested: the readable reference.
    Scalar,
    /// One ray at a time through the SIMD kernel's screen and light bins:
    /// the fast kernel of microcontrollers with a scalar FPU or none. (A
    /// [`FrameIn`](crate::FrameIn), for scenes of thousands to millions of
    /// spheres, has one search, eight lanes wide: there every kernel but
    /// [`Kernel::Scalar`] renders through it, and rounds as the SIMD
    /// kernel does.)
    Binned,
    /// Eight rays per `wide::f32x8` lane group, with screen and light bins.
    Simd,
    /// [`Kernel::Simd`] where the target has vector registers (x86 SSE,
    /// AArch64 or Arm NEON, WebAssembly `simd128`), [`Kernel::Binned`]
    /// elsewhere; see [`Kernel::resolve`].
    #[default]
    Auto,
}

impl Kernel {
    /// The distinct kernels, reference first ([`Kernel::Auto`] is one of
    /// them).
    pub const ALL: [Kernel; 3] = [Kernel::Scalar, Kernel::Binned, Kernel::Simd];

    /// The kernel as the CLI spells it (`scalar`, `binned`, `simd`,
    /// `auto`).
    pub const fn name(self) -> &'static str {
        match self {
            Kernel::Scalar => "scalar",
            Kernel::Binned => "binned",
            Kernel::Simd => "simd",
            Kernel::Auto => "auto",
        }
    }

    /// The kernel that renders for `self` on this target: `self`, or for
    /// [`Kernel::Auto`] the one it stands for here.
    pub const fn resolve(self) -> Kernel {
        match self {
            Kernel::Auto if VECTOR_REGISTERS => Kernel::Simd,
            Kernel::Auto => Kernel::Binned,
            k => k,
        }
    }

    /// Whether a frame for this kernel needs the screen and light bins.
    pub(crate) const fn needs_bins(self) -> bool {
        !matches!(self, Kernel::Scalar)
    }
}

/// Whether `wide::f32x8` lives in vector registers on this target, so
/// that eight lanes cost about what one does. Without them (Cortex-M, for
/// one) it is eight `f32`s in memory, and one ray at a time is faster
/// (tests/firmware/README.md has the counts).
pub(crate) const VECTOR_REGISTERS: bool = cfg!(any(
    all(
        any(target_arch = "x86", target_arch = "x86_64"),
        target_feature = "sse2"
    ),
    target_arch = "aarch64",
    all(target_arch = "arm", target_feature = "neon"),
    all(target_arch = "wasm32", target_feature = "simd128"),
));

/// What a kernel did with a span of a row.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[must_use]
pub(crate) enum Span {
    /// Every pixel is written.
    Drawn,
    /// No sphere can be seen anywhere in the span: every pixel is the
    /// background, and none was written (the caller fills or tones the
    /// background once, where it needs it).
    Background,
}

/// Renders pixels `x0 .. x0 + out.len()` of row `row`: each the mean of
/// its `n x n` samples (one ray through the centre for `n = 1`). The
/// caller has checked that the span lies inside the image.
pub(crate) fn render_span<const N: usize, P: Paint>(
    kernel: Kernel,
    pre: &Prepared<heapless::Vec<crate::prepared::Ball, N>>,
    bins: Option<&Bins<N>>,
    state: &mut RowState<N>,
    row: u32,
    x0: u32,
    out: &mut [P],
) -> Span {
    match kernel.resolve() {
        Kernel::Scalar => {
            scalar::render_span(pre, row, x0, out);
            Span::Drawn
        }
        Kernel::Binned => binned::render_span(pre, bins, state, row, x0, out),
        _ => simd::render_span(pre, bins, state, row, x0, out),
    }
}

#[cfg(test)]
mod tests;
