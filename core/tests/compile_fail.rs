//! What must not compile, checked with `trybuild` (`core/tests/ui/`).
//!
//! The SIMD kernel's screen bins store sphere indices as `u16`, so a
//! `Frame<N>` with `N > 1 << 16` is rejected at compile time, when
//! `Frame::<N>::new` is instantiated, and `N = 1 << 16` is accepted.
//! The rejection is a post-monomorphization error that `cargo check`
//! does not see; trybuild builds (instead of checking) every case when
//! one of them is a `pass` case, which the boundary case is.
//!
//! The `.stderr` snapshot is the compiler's report of the assertion. Its
//! first line, the assertion's message, is the contract; the location
//! inside spherecast-core that follows is not, and moves when the kernel
//! does: after such a move, check that the message is unchanged and
//! refresh the snapshot with
//! `TRYBUILD=overwrite cargo test -p spherecast-core --test compile_fail`.

#[test]
fn a_capacity_above_u16_indices_does_not_compile() {
    let t = trybuild::TestCases::new();
    t.pass("tests/ui/capacity_at_u16_limit.rs");
    t.compile_fail("tests/ui/capacity_above_u16.rs");
}

/// The snapshot is refreshed by hand when the kernel moves; this keeps a
/// refresh from accepting some other error (a renamed type, a missing
/// import) in place of the capacity assertion.
#[test]
fn the_snapshot_is_the_capacity_assertion() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/tests/ui/capacity_above_u16.stderr"
    );
    let stderr = std::fs::read_to_string(path).unwrap();
    let first = stderr.lines().next().unwrap_or_default();
    assert_eq!(
        first, "error[E0080]: evaluation panicked: sphere indices are stored as u16",
        "{path}"
    );
    assert_eq!(
        stderr.matches("error[").count(),
        1,
        "{path}: one error, the assertion"
    );
}
