//! # spherecast
//!
//! The host side of spherecast: scene files, PNG and PFM output and the
//! `spherecast` command-line tool, around the `no_std` kernel
//! [`spherecast_core`].
//!
//! The kernel owns no memory and renders one row per call; the host adds
//! what a desktop has. It reads scenes in MODEL.md's TOML format
//! ([`scene_file`]) or takes the report's figures by name ([`preset`]),
//! changes the view from the command line ([`view`]) or fits it to the
//! spheres ([`fit`]), reads large sphere lists from CSV tables
//! ([`table`]) and molecules from PDB, mmCIF and XYZ files
//! ([`molecule`]), renders whole frames with rows shared among threads
//! ([`render`]) and writes them without ever leaving a partial file
//! ([`output`]). Every failure is one
//! [`Error`] whose message is one line naming what to fix;
//! [`Error::report`] adds its causes on the same line.
//!
//! ```
//! use spherecast::{HostFrame, preset, render};
//! use spherecast_core::{HitMode, Kernel, Tone};
//!
//! let scene = preset::preset("fig1")?;
//! let frame = HostFrame::new(&scene, HitMode::Near)?;
//! let threads = render::Threads::new(2)?;
//! let brightness = render::render(&frame, Kernel::Simd, &threads)?;
//! let map = render::tone_map(&frame, Tone::Bound, &brightness);
//! let pixels = render::to_u8(&map, &brightness);
//! assert_eq!(pixels.len(), 200 * 200);
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```
#![deny(missing_docs)]
#![deny(unsafe_code)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod animate;
pub mod bench;
mod error;
pub mod fit;
pub mod frame;
pub mod image;
#[cfg(feature = "view")]
pub mod live;
pub mod molecule;
pub mod output;
pub mod path;
pub mod preset;
pub mod render;
pub mod scene_file;
#[cfg(feature = "simulator")]
pub mod simulator;
pub mod table;
pub mod view;

pub use error::Error;
pub use render::MEMORY_CAP;

/// How many spheres a host scene may hold (`2^22`, 4,194,304): a scene
/// file or table with more is refused before they are read. The kernel
/// takes up to [`spherecast_core::MAX_FRAME_SPHERES`]; this bound keeps a
/// scene and its frame (about 230 bytes a sphere: the scene's 40, a
/// prepared sphere's 128, the search's 64) below 1 GB.
pub const MAX_SPHERES: usize = 1 << 22;

/// A host scene: its spheres in a `Vec`, up to [`MAX_SPHERES`].
pub type HostScene = spherecast_core::SceneOf<Vec<spherecast_core::Sphere>>;

pub use frame::{CoreFrame, HostFrame, INLINE_SPHERES, VecStorage};
