//! A hint that memory is about to be written or read, for the passes of
//! a large frame's preparation that touch memory far apart.
//!
//! - A radix pass scatters its records into 256 runs at once: each run
//!   is written in order, but no hardware prefetcher follows 256
//!   streams, so every new cache line of a run waited on memory. Naming
//!   the line a few records ahead of each write lets those misses
//!   overlap (the 2^17 cloud's depth sorts took about a third less time).
//! - The spheres are read in curve order, at random in the scene: the
//!   batch after next is named while this batch is prepared.
//!
//! The figures are in `benches/README.md`, "Prefetching the sorts' runs and the spheres".
//!
//! On targets without such an instruction (or without a cache) the hint
//! is nothing.

/// Hints that the cache line holding `p` will be accessed soon. `p` need
/// not point into any allocation: a prefetch never faults, and a pointer
/// past the end of its slice only wastes the hint.
#[inline(always)]
pub(crate) fn prefetch<T>(p: *const T) {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: `prefetcht0` reads nothing the program can observe and
    // cannot fault, whatever the address; SSE is part of every x86-64.
    #[allow(unsafe_code)]
    unsafe {
        use core::arch::x86_64::{_MM_HINT_T0, _mm_prefetch};
        _mm_prefetch::<_MM_HINT_T0>(p.cast());
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = p;
}
