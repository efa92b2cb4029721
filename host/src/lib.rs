//! # spherecast
//!
//! The host side of spherecast: scene files, PNG and PFM output and the
//! `spherecast` command-line tool, around the `no_std` kernel
//! [`spherecast_core`].
#![deny(missing_docs)]

pub mod image;

/// How many spheres a host scene may hold.
pub const MAX_SPHERES: usize = 1024;

/// A scene of the host's capacity.
pub type HostScene = spherecast_core::Scene<MAX_SPHERES>;

/// A prepared frame of the host's capacity.
pub type HostFrame = spherecast_core::Frame<MAX_SPHERES>;
