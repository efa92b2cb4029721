//! Shared support for the workspace's tests, spherecast-core's own
//! included: random valid scenes for property tests and their TOML form
//! ([`scenes`]), an independent `f64` reading of the model that knows where
//! the picture is discontinuous ([`reference`](mod@reference)), and approximate
//! comparisons that say by how much they failed ([`compare`],
//! [`assert_close!`]), and the bound on how much of an image the
//! reference may leave undecided ([`budget`]).
//!
//! It depends on `spherecast-core` only: the core crate's integration
//! tests (`core/tests/`) use it as a dev-dependency, and both link the same
//! `spherecast-core` library, so the types line up.

#![deny(missing_docs)]

pub mod budget;
pub mod compare;
pub mod reference;
pub mod scenes;
