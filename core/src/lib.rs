//! # spherecast-core
//!
//! A ray-casting kernel for shaded spheres that owns no memory and needs no
//! operating system.
//!
//! - **The caller owns memory.** A scene keeps its spheres in any
//!   [`SphereList`]: [`Scene<N>`] inline (a `heapless::Vec`, capacity in the
//!   type), or a host's growable list in a [`SceneOf`]. A prepared frame
//!   lives in a [`Storage`] the caller provides: [`Frame<N>`] holds inline
//!   arrays ([`Inline<N>`], what firmware uses), [`Borrowed`] lends two
//!   slices, and a host implements [`Storage`] over its own `Vec`s. The
//!   sizes are a function of the sphere count that the crate exports
//!   ([`storage_len`]: one [`PreparedSphere`] and 13 `u32` words per sphere,
//!   plus 64 KiB; [`MIN_WORDS_PER_SPHERE`] is the least that works), so any
//!   count the storage allows renders (up to [`MAX_FRAME_SPHERES`]), and
//!   [`FrameIn::update`] re-prepares a moved camera in the same storage.
//!   Every render call writes into a slice the caller passes in. Nothing
//!   allocates: the crate is `#![no_std]` and does not use `alloc`.
//! - **A row is the unit of work.** [`Frame::render_row`] fills one row, so
//!   firmware with no framebuffer can stream rows to a display and bound
//!   the time of each call. Whole frames are rows in sequence.
//! - **Two kernels, one contract.** [`Kernel::Scalar`] follows the model
//!   (`MODEL.md`) line by line, one ray at a time; [`Kernel::Simd`] casts
//!   eight rays at once with `wide::f32x8` and searches through per-frame
//!   screen tiles (candidate lists sorted by a depth bound, so a group of
//!   rays stops at its nearest hit) and a grid in the light's plane for
//!   the shadow rays, built in the frame's storage in linear time plus
//!   sorts; millions of spheres are an ordinary scene. Both kernels render
//!   the same [`Frame`] and are tested against each other pixel by pixel,
//!   and the SIMD search against testing every sphere, bit for bit.
//!
//! A [`Scene`] is plain data. [`Frame::new`] checks it (finite numbers,
//! the ranges of the model, at least one sphere) and precomputes what the
//! inner loops need; after that no render call can panic.
//!
//! The model itself, the specification both kernels follow, is [`model`].
//!
//! A frame in borrowed storage, for any number of spheres:
//!
//! ```
//! use spherecast_core::{
//!     Borrowed, Camera, FrameIn, HitMode, Kernel, Material, PreparedSphere, Scene, Sphere,
//!     Vec3, storage_len,
//! };
//!
//! let mut scene: Scene<8> = Scene::new(
//!     Camera::new(Vec3::new(0.0, 0.0, -20.0), 20.0, 16, 16),
//!     Vec3::new(1.0, -5.0, -2.0),
//! );
//! scene.push(Sphere::new(Vec3::new(0.0, 0.0, 40.0), 15.0, Material::matte(1.0)))?;
//! // Storage sized for 8 spheres, e.g. static buffers or an arena.
//! let mut balls = [PreparedSphere::default(); 8];
//! let mut words = [0u32; storage_len(8)];
//! let storage: Borrowed = Borrowed::new(&mut balls, &mut words);
//! let mut frame = FrameIn::new_in(storage, &scene, HitMode::Near, Kernel::Simd)?;
//! // The camera moves: prepare again in the same storage.
//! scene.camera.track(Vec3::new(1.0, 0.0, 0.0));
//! frame.update(&scene, HitMode::Near, Kernel::Simd)?;
//! let mut row = [0.0f32; 16];
//! frame.render_row(Kernel::Simd, 8, &mut row)?;
//! # Ok::<(), spherecast_core::Error>(())
//! ```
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
//!     frame.render_row_u8(Kernel::Simd, j, &mut row)?;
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
mod frame;
mod kernel;
mod math;
mod prepared;
mod scene;
mod shade;
mod storage;
mod tone;

#[doc = include_str!("../MODEL.md")]
pub mod model {}

pub use camera::Camera;
pub use color::{Encoding, Rgb};
#[cfg(feature = "embedded-graphics")]
pub use draw::{DrawError, draw_frame};
pub use error::{Error, Field, Location};
pub use figures::{FIGURES, figure, figure_in};
pub use frame::{Frame, FrameIn, HitMode};
pub use kernel::Kernel;
pub use prepared::MAX_FRAME_SPHERES;
pub use scene::{
    Ambient, MAX_BRIGHTNESS, MAX_SAMPLES, Material, Scene, SceneOf, Sphere, SphereList,
};
pub use storage::{
    Borrowed, Inline, MIN_WORDS_PER_SPHERE, PreparedSphere, Storage, WORDS_PER_SPHERE, storage_len,
};
pub use tone::{Pixel, Rgb565, Tone, ToneMap};

/// The math types of the public API, re-exported so that users need not
/// depend on the same `glam` version.
pub use glam::Vec3;
