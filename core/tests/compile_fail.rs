//! What must (and what may) compile, checked with `trybuild`
//! (`core/tests/ui/`).
//!
//! A `Frame<N>` keeps its spheres in inline storage whose type follows
//! from the scene's (`Storage::Spheres`), so a frame of another capacity
//! than its scene's is a type error; indices are `u32`, so a capacity
//! above `1 << 16` (once refused) compiles.
//!
//! The `.stderr` snapshot is the compiler's report; refresh it with
//! `TRYBUILD=overwrite cargo test -p spherecast-core --test compile_fail`
//! after checking that its first line is still the mismatch.

#[test]
fn capacities_follow_the_scene() {
    let t = trybuild::TestCases::new();
    t.pass("tests/ui/capacity_above_u16.rs");
    t.compile_fail("tests/ui/frame_of_another_capacity.rs");
}

/// A refreshed snapshot must still be the capacity mismatch, not some
/// other error (a renamed type, a missing import).
#[test]
fn the_snapshot_is_the_capacity_mismatch() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/ui/frame_of_another_capacity.stderr"
    );
    let stderr = std::fs::read_to_string(path).unwrap();
    let first = stderr.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("error[E0308]: mismatched types"),
        "{path}: {first}"
    );
    assert_eq!(stderr.matches("error[").count(), 1, "{path}: one error");
}
