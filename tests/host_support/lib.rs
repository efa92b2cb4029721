//! The root package's test support: what needs the host crate
//! (`spherecast`) and so cannot live in `spherecast-testkit`
//! (`tests/support/`), which spherecast-core's own tests use. Today that
//! is the checks the fuzz targets (`host/fuzz`) run ([`fuzz`]), shared
//! with the test that replays their regressions.

#![deny(missing_docs)]

pub mod fuzz;

/// The cloud scenes of the benches (the generator lives in `benches/`).
#[path = "../../benches/cloud.rs"]
pub mod cloud;
