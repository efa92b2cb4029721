//! Memory for a prepared frame, provided by the caller.
//!
//! A frame needs, per sphere, one [`PreparedSphere`] (the sphere in camera
//! space) and a few `u32` words of search data for the SIMD kernel: screen
//! tiles with depth-sorted candidates and a grid in the light's plane (see
//! `kernel/simd/bins.rs`). How many words is up to the caller:
//! [`MIN_WORDS_PER_SPHERE`] per sphere is the least that works (the grids
//! then have as few cells as spheres and as many entries), and
//! [`storage_len`] (`WORDS_PER_SPHERE` per sphere, 52 bytes) is what the
//! host uses, with room for fine tiles on scenes of millions of spheres.
//!
//! Three kinds of storage implement [`Storage`]:
//!
//! - [`Inline<N>`]: fixed arrays for at most `N` spheres, what
//!   [`Frame<N>`](crate::Frame) uses (firmware, no heap);
//! - [`Borrowed`]: two slices the caller lends (a static buffer, an arena);
//! - any type of the caller's (the `spherecast` host crate backs it with
//!   `Vec`s that grow to the scene on [`Storage::make_room`]).
//!
//! A frame re-prepared for a moved camera ([`FrameIn::update`]) reuses its
//! storage: nothing is allocated per frame.
//!
//! [`FrameIn::update`]: crate::FrameIn::update

use crate::Error;
use crate::prepared::Ball;
use crate::scene::SphereList;

/// One sphere prepared for a camera position: the storage unit of a
/// frame's spheres. Opaque; make slots with `PreparedSphere::default()`.
pub use crate::prepared::Ball as PreparedSphere;

/// The least number of search words per sphere a frame works with.
pub const MIN_WORDS_PER_SPHERE: usize = 8;

/// The search words per sphere of [`storage_len`]: room for fine screen
/// tiles and light cells on very large scenes.
pub const WORDS_PER_SPHERE: usize = 13;

/// The `u32` search words a frame of `spheres` spheres should be given
/// (see [`Storage::parts_mut`]): `13 * spheres` (52 bytes per sphere) and
/// 16384 more (64 KiB, for fine tiles and light cells whatever the count).
pub const fn storage_len(spheres: usize) -> usize {
    WORDS_PER_SPHERE * spheres + 4 * crate::kernel::EXTRA_TABLE
}

/// Memory a frame prepares into: slots for the prepared spheres and `u32`
/// words for the SIMD kernel's search data.
pub trait Storage {
    /// The sphere list of the scenes this storage is made for, which lets
    /// [`FrameIn::new`](crate::FrameIn::new) infer the storage from the
    /// scene's type.
    type Spheres: SphereList;

    /// Makes room for a frame of `spheres` spheres, if the storage can
    /// grow; storage that cannot leaves itself as it is (the frame then
    /// checks the lengths).
    ///
    /// # Errors
    /// [`Error::TooManySpheres`] when the storage cannot hold them.
    fn make_room(&mut self, spheres: usize) -> Result<(), Error>;

    /// The sphere slots and the search words.
    fn parts(&self) -> (&[PreparedSphere], &[u32]);

    /// The sphere slots and the search words, to prepare into.
    fn parts_mut(&mut self) -> (&mut [PreparedSphere], &mut [u32]);
}

/// Inline storage for at most `N` spheres, with
/// [`MIN_WORDS_PER_SPHERE`] search words each: what [`Frame<N>`](crate::Frame)
/// holds.
#[derive(Clone, Debug)]
pub struct Inline<const N: usize> {
    balls: [PreparedSphere; N],
    words: [[u32; N]; MIN_WORDS_PER_SPHERE],
}

impl<const N: usize> Inline<N> {
    /// Empty storage.
    pub const fn new() -> Self {
        Self {
            balls: [Ball::EMPTY; N],
            words: [[0; N]; MIN_WORDS_PER_SPHERE],
        }
    }
}

impl<const N: usize> Default for Inline<N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const N: usize> Storage for Inline<N> {
    type Spheres = heapless::Vec<crate::Sphere, N>;

    fn make_room(&mut self, spheres: usize) -> Result<(), Error> {
        if spheres <= N {
            Ok(())
        } else {
            Err(Error::TooManySpheres { capacity: N })
        }
    }

    fn parts(&self) -> (&[PreparedSphere], &[u32]) {
        (&self.balls, self.words.as_flattened())
    }

    fn parts_mut(&mut self) -> (&mut [PreparedSphere], &mut [u32]) {
        (&mut self.balls, self.words.as_flattened_mut())
    }
}

/// Storage the caller lends: `balls.len()` spheres at most, and
/// `words.len() >= MIN_WORDS_PER_SPHERE * spheres` (best
/// [`storage_len`]`(spheres)`).
#[derive(Debug)]
pub struct Borrowed<'a, S = heapless::Vec<crate::Sphere, 0>> {
    balls: &'a mut [PreparedSphere],
    words: &'a mut [u32],
    spheres: core::marker::PhantomData<S>,
}

impl<'a, S> Borrowed<'a, S> {
    /// Storage in the caller's two slices, for scenes whose spheres are
    /// kept in an `S`.
    pub fn new(balls: &'a mut [PreparedSphere], words: &'a mut [u32]) -> Self {
        Self {
            balls,
            words,
            spheres: core::marker::PhantomData,
        }
    }
}

impl<S: SphereList> Storage for Borrowed<'_, S> {
    type Spheres = S;

    fn make_room(&mut self, spheres: usize) -> Result<(), Error> {
        let fits = spheres <= self.balls.len()
            && spheres.saturating_mul(MIN_WORDS_PER_SPHERE) <= self.words.len();
        if fits {
            Ok(())
        } else {
            Err(Error::TooManySpheres {
                capacity: self
                    .balls
                    .len()
                    .min(self.words.len() / MIN_WORDS_PER_SPHERE),
            })
        }
    }

    fn parts(&self) -> (&[PreparedSphere], &[u32]) {
        (self.balls, self.words)
    }

    fn parts_mut(&mut self) -> (&mut [PreparedSphere], &mut [u32]) {
        (self.balls, self.words)
    }
}
