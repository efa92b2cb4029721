//! The binned scalar kernel: one ray at a time, like the reference, but
//! through the SIMD kernel's screen and light bins instead of testing
//! every sphere. It is [`simd::render_groups`](super::simd::render_groups)
//! at lane width one, so it reads line by line like the SIMD kernel and
//! rounds like the reference (the same mathematics at `f32`, the
//! candidates in scene order): its images equal the scalar kernel's bit
//! for bit.
//!
//! This is the fast kernel where an `f32x8` is eight lanes in memory
//! rather than in a vector register: FPU-only microcontrollers
//! (Cortex-M4F, M33) and soft-float ones (Cortex-M0), where
//! [`Kernel::Auto`](crate::Kernel::Auto) picks it.

use heapless::Vec;

use super::simd::{self, Bins, CHUNK, RowState};
use super::{Span, scalar};
use crate::prepared::{Ball, Prepared};
use crate::shade::Paint;

/// Up to this many spheres a shadow ray would test every sphere instead of
/// querying the light bins: none, for this kernel. Measured on the
/// Cortex-M4F under `tests/firmware/run.sh` (tests/firmware/README.md,
/// "The binned kernel") with the first 2, 3 and 4 spheres of the shadows
/// scene: through the bins' row cache, which checks each entry's bounds
/// before its test and leaves out the ray's own sphere, 443, 448 and 468
/// cycles a pixel (high estimate) against 432, 490 and 561 with a
/// crossover of 4, the SIMD kernel's. Zero also keeps the every-sphere
/// search out of this kernel's code.
const SHADOW_EVERY_MAX: usize = 0;

// Out of line: inlined beside the other kernels into one caller, the
// kernels' row buffers can add up on the stack instead of sharing it
// (the micro:bit's 16 KiB has no room for that).
#[inline(never)]
pub(crate) fn render_span<const N: usize, P: Paint>(
    pre: &Prepared<Vec<Ball, N>>,
    bins: Option<&Bins<N>>,
    state: &mut RowState<N>,
    row: u32,
    x0: u32,
    out: &mut [P],
) -> Span {
    match bins {
        Some(bins) => simd::render_groups::<f32, P, N, CHUNK>(
            pre,
            bins,
            SHADOW_EVERY_MAX,
            state,
            row,
            x0,
            out,
        ),
        // Without bins this kernel is the reference, which is compiled in
        // already: no second copy of the every-sphere search.
        None => {
            scalar::render_span(pre, row, x0, out);
            Span::Drawn
        }
    }
}
