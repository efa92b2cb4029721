//! # spherecast
//!
//! The host side of spherecast: scene files, PNG and PFM output and the
//! `spherecast` command-line tool, around the `no_std` kernel
//! [`spherecast_core`].
//!
//! The kernel owns no memory and renders one row per call; the host adds
//! what a desktop has. It reads scenes in MODEL.md's TOML format
//! ([`scene_file`]) or takes the report's figures by name ([`preset`]),
//! changes the view from the command line ([`view`]), renders whole frames
//! with rows shared among threads ([`render`]) and writes them without
//! ever leaving a partial file ([`output`]). Every failure is one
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

pub mod bench;
mod error;
pub mod image;
pub mod molecule;
pub mod output;
pub mod preset;
pub mod render;
pub mod scene_file;
pub mod view;

pub use error::Error;
pub use render::MEMORY_CAP;

/// How many spheres a host scene may hold: 2^22 (a little over four
/// million), also within [`MEMORY_CAP`] for the prepared frame
/// ([`frame_bytes`]).
pub const MAX_SPHERES: usize = 1 << 22;

/// The bytes a prepared [`HostFrame`] takes per sphere: the prepared sphere
/// and its search words ([`spherecast_core::storage_len`]).
pub const FRAME_BYTES_PER_SPHERE: usize =
    std::mem::size_of::<PreparedSphere>() + 4 * spherecast_core::WORDS_PER_SPHERE;

/// The memory a prepared frame of `spheres` spheres takes.
pub const fn frame_bytes(spheres: usize) -> u64 {
    spheres as u64 * FRAME_BYTES_PER_SPHERE as u64
}

/// The spheres of a host scene: a `Vec` (it derefs to one) that refuses
/// more than [`MAX_SPHERES`] through [`SceneOf::push`](spherecast_core::SceneOf::push).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct HostSpheres(pub Vec<Sphere>);

impl std::ops::Deref for HostSpheres {
    type Target = Vec<Sphere>;
    fn deref(&self) -> &Vec<Sphere> {
        &self.0
    }
}

impl std::ops::DerefMut for HostSpheres {
    fn deref_mut(&mut self) -> &mut Vec<Sphere> {
        &mut self.0
    }
}

impl<'a> IntoIterator for &'a HostSpheres {
    type Item = &'a Sphere;
    type IntoIter = std::slice::Iter<'a, Sphere>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter()
    }
}

impl<'a> IntoIterator for &'a mut HostSpheres {
    type Item = &'a mut Sphere;
    type IntoIter = std::slice::IterMut<'a, Sphere>;
    fn into_iter(self) -> Self::IntoIter {
        self.0.iter_mut()
    }
}

impl SphereList for HostSpheres {
    fn as_slice(&self) -> &[Sphere] {
        &self.0
    }

    fn try_push(&mut self, sphere: Sphere) -> Result<(), Sphere> {
        if self.0.len() >= MAX_SPHERES {
            return Err(sphere);
        }
        self.0.push(sphere);
        Ok(())
    }

    fn capacity(&self) -> usize {
        MAX_SPHERES
    }
}

/// A host scene: up to [`MAX_SPHERES`] spheres in a `Vec`.
pub type HostScene = SceneOf<HostSpheres>;

/// `Vec`-backed frame storage, grown to the scene on the first prepare
/// and reused by every later one ([`FrameIn::update`](spherecast_core::FrameIn::update)).
#[derive(Clone, Debug, Default)]
pub struct HostStorage {
    balls: Vec<PreparedSphere>,
    words: Vec<u32>,
}

impl Storage for HostStorage {
    type Spheres = HostSpheres;

    fn make_room(&mut self, spheres: usize) -> Result<(), CoreError> {
        let capacity = MAX_SPHERES.min((MEMORY_CAP / FRAME_BYTES_PER_SPHERE as u64) as usize);
        if spheres > capacity {
            return Err(CoreError::TooManySpheres { capacity });
        }
        if self.balls.len() < spheres {
            self.balls.resize(spheres, PreparedSphere::default());
        }
        let words = spherecast_core::storage_len(spheres);
        if self.words.len() < words {
            self.words.resize(words, 0);
        }
        Ok(())
    }

    fn parts(&self) -> (&[PreparedSphere], &[u32]) {
        (&self.balls, &self.words)
    }

    fn parts_mut(&mut self) -> (&mut [PreparedSphere], &mut [u32]) {
        (&mut self.balls, &mut self.words)
    }
}

/// A prepared frame of a host scene, in [`HostStorage`].
pub type HostFrame = FrameIn<HostStorage>;

use spherecast_core::{
    Error as CoreError, FrameIn, PreparedSphere, SceneOf, Sphere, SphereList, Storage,
};

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_sphere_limit_fits_the_memory_cap() {
        const { assert!(MAX_SPHERES >= 1 << 22) };
        assert!(frame_bytes(MAX_SPHERES) <= MEMORY_CAP);
    }

    #[test]
    fn storage_beyond_the_limit_is_refused_before_allocating() {
        let mut storage = HostStorage::default();
        let error = storage.make_room(MAX_SPHERES + 1).unwrap_err();
        assert_eq!(
            error,
            CoreError::TooManySpheres {
                capacity: MAX_SPHERES
            }
        );
        assert!(storage.balls.capacity() == 0 && storage.words.capacity() == 0);
        storage.make_room(3).unwrap();
        assert_eq!(storage.parts().0.len(), 3);
        assert_eq!(storage.parts().1.len(), spherecast_core::storage_len(3));
    }
}
