//! The root package's test support: what needs the host crate
//! (`spherecast`) and so cannot live in `spherecast-testkit`
//! (`tests/support/`), which spherecast-core's own tests use: the checks
//! the fuzz targets (`host/fuzz`) run ([`fuzz`]), shared with the test
//! that replays their regressions, and the benchmarks' cloud scenes
//! ([`cloud`]).

#![deny(missing_docs)]

pub mod cloud;
pub mod fuzz;
