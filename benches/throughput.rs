//! Scalar vs SIMD throughput (filled in by the performance work).
fn main() {}
