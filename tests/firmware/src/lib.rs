//! What the firmware's programs share: the scenes (also compiled by the
//! host test), stack painting, and semihosting without `core::fmt`.
//!
//! The programs (`src/main.rs` the checks, `src/bin/bench.rs` the
//! measured renders, `src/bin/minimal.rs` the size and RAM floor) link
//! only what they use of it.
#![no_std]

pub mod scenes;
pub mod semihost;
pub mod stack;
