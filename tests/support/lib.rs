//! Shared support for the workspace's integration tests and benchmarks:
//! random valid scenes for property tests ([`scenes`]), an independent
//! `f64` reading of the model that knows where the picture is
//! discontinuous ([`reference`]), and the checks the fuzz targets run
//! ([`fuzz`]), shared with the test that replays their regressions.

#![deny(missing_docs)]

pub mod fuzz;
pub mod reference;
pub mod scenes;
