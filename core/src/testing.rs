//! Helpers for the crate's unit tests.

/// Uniform numbers in `[0, 1)` (53 bits) from a xorshift generator with
/// the given non-zero seed: the same stream on every run.
pub(crate) fn uniform(seed: u64) -> impl FnMut() -> f64 {
    let mut x = seed;
    move || {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        (x >> 11) as f64 / (1u64 << 53) as f64
    }
}
