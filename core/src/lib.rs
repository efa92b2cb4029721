//! # spherecast-core
//!
//! A ray-casting kernel for shaded spheres that owns no memory and needs no
//! operating system.
//!
//! - **The caller owns memory.** Spheres live inline in a [`Scene`] whose
//!   capacity `N` is part of its type (a `heapless::Vec`); every render call
//!   writes into a slice the caller passes in. Nothing allocates: the crate
//!   is `#![no_std]` and does not use `alloc`.
//! - **A row is the unit of work.** [`Frame::render_row`] fills one row, so
//!   firmware with no framebuffer can stream rows to a display and bound
//!   the time of each call. Whole frames are rows in sequence.
//! - **Kernels with one contract.** [`Kernel::Scalar`] follows the
//!   [model] one ray at a time, testing every sphere; [`Kernel::Simd`]
//!   casts eight rays at once with `wide::f32x8` and narrows the search
//!   with its own bins; [`Kernel::Binned`] runs that search one ray at a
//!   time, for microcontrollers, with the reference's rounding. Their
//!   mathematics is written once for both lane widths, and they are tested
//!   against each other pixel by pixel. [`Kernel::Auto`], the default,
//!   picks the fastest for the target.
//! - **Grey or colour, exact.** A scene may colour its spheres and its
//!   background ([`Rgb`]) and ask for `n x n` samples per pixel; rows come
//!   out as linear brightness, 8- or 16-bit grey, RGB, or RGB565 for
//!   displays ([`Pixel`]). Far and tiny spheres are drawn as the exact
//!   mathematics says (the model's precision section).
//!
//! A [`Scene`] is plain data. [`Frame::new`] checks it (finite numbers,
//! the ranges of the model, at least one sphere) and precomputes what the
//! inner loops need; after that no render call can panic.
//!
//! The model itself, the specification every kernel follows, is [`model`];
//! how the crate is built, and where a feature goes, is [`architecture`].
//!
//! ```
//! use spherecast_core::{Camera, Frame, HitMode, Kernel, Material, Scene, Sphere};
//! use glam::Vec3;
//!
//! // At most 4 spheres, stored inline.
//! let mut scene: Scene<4> = Scene::new(
//!     Camera::new(Vec3::new(0.0, 0.0, -20.0), 20.0, 32, 24),
//!     Vec3::new(1.0, -5.0, -2.0), // toward the light
//! );
//! scene.push(Sphere::new(Vec3::new(0.0, 0.0, 40.0), 15.0, Material::glossy(1.0, 0.3, 8.0)))?;
//!
//! let frame = Frame::new(&scene, HitMode::Near)?;
//! let mut row = [0u8; 32];
//! for j in 0..frame.height() {
//!     frame.render_row_u8(Kernel::Auto, j, &mut row)?;
//!     // ... send `row` to the display ...
//! }
//! assert!(row.iter().any(|&p| p > 0));
//! # Ok::<(), spherecast_core::Error>(())
//! ```
#![no_std]
#![deny(missing_docs)]
#![deny(unsafe_code)]
#![deny(rustdoc::broken_intra_doc_links)]

mod camera;
mod color;
#[cfg(feature = "embedded-graphics")]
mod draw;
mod error;
mod figures;
mod fork;
mod frame;
mod frame_in;
mod kernel;
mod math;
mod prefetch;
mod prepared;
mod scene;
mod shade;
mod storage;
#[cfg(test)]
mod testing;
mod tone;

#[doc = include_str!("../MODEL.md")]
pub mod model {}

#[doc = include_str!("../ARCHITECTURE.md")]
pub mod architecture {}

pub use camera::Camera;
pub use color::{Encoding, Rgb};
#[cfg(feature = "embedded-graphics")]
pub use draw::{DrawError, draw_frame};
pub use error::{Error, Field, Location, Rule};
pub use figures::{FIGURES, figure};
pub use fork::{Fork, Pass, Sequential};
pub use frame::{Frame, FrameOf, HitMode, Inline};
pub use frame_in::{FrameIn, Tiled};
pub use kernel::Kernel;
pub use scene::{Ambient, MAX_BRIGHTNESS, MAX_SAMPLES, Material, Scene, SceneOf, Sphere};
pub use storage::{
    Borrowed, EXTRA_WORDS, MAX_FRAME_SPHERES, OVERLAP_WORDS_PER_SPHERE, PreparedSphere, Storage,
    WORDS_PER_SPHERE, min_storage_words, overlap_storage_words, storage_words,
};
pub use tone::{Pixel, Rgb565, Tone, ToneMap};

/// The math types of the public API, re-exported so that users need not
/// depend on the same `glam` version.
pub use glam::{DMat3, Vec3};
