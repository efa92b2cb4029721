//! Memory for a [`FrameIn`](crate::FrameIn), provided by the caller.
//!
//! A frame of `n` spheres needs `n` [`PreparedSphere`] slots (each sphere
//! in camera space) and `u32` words for the search: screen tiles with
//! depth-sorted candidates and a grid in the light's plane (see
//! `kernel/tiled.rs`). [`storage_words`] is the number of words that
//! gives both structures room at their finest in all but dense scenes
//! (spheres many tiles wide, whose tiles take up to three fifths of the
//! words and leave the light grid coarser); fewer (down to
//! [`min_storage_words`]) coarsen the tiles and cells, and a structure
//! with no room at all is left out (that search then tests every sphere).
//! The screen tiles also need two words a sphere of tight spans (`6 n`
//! words in all before them). [`overlap_storage_words`] adds four words a
//! sphere, with which a preparation on two threads builds the two
//! structures at once.
//!
//! The crate implements [`Storage`] for [`Borrowed`] (two slices the
//! caller lends: a static buffer, an arena); a host implements it for its
//! own growable buffers (the `spherecast` crate backs it with `Vec`s).
//! Re-preparing a frame for a moved camera
//! ([`FrameIn::update`](crate::FrameIn::update)) reuses the storage:
//! nothing is allocated per frame.

use crate::Error;

/// One sphere prepared for a camera position: the unit of a frame's
/// sphere storage. Opaque; make slots with `PreparedSphere::default()`.
pub use crate::prepared::Ball as PreparedSphere;

/// The most spheres a [`FrameIn`](crate::FrameIn) holds: a candidate
/// list packs the sphere's index into 24 bits.
pub const MAX_FRAME_SPHERES: usize = 1 << 24;

/// Search words per sphere of [`storage_words`]: 72 bytes.
pub const WORDS_PER_SPHERE: usize = 18;

/// Words of [`storage_words`] beyond those per sphere (256 KiB): tile and
/// cell tables that fine, whatever the count.
pub const EXTRA_WORDS: usize = 1 << 16;

/// The search words a frame of `spheres` spheres should be given:
/// [`WORDS_PER_SPHERE`] per sphere and [`EXTRA_WORDS`] more. On the
/// bench's clouds of `2^10` to `2^20` spheres the tiles come out 8 to 64
/// rows tall with this (finer ones did not render those views faster:
/// `benches/README.md`, "A million spheres from afar"),
/// and two or four rows tall from ten times as far (the spheres specks).
pub const fn storage_words(spheres: usize) -> usize {
    WORDS_PER_SPHERE * spheres + EXTRA_WORDS
}

/// Search words per sphere that [`overlap_storage_words`] adds to
/// [`storage_words`]: 16 bytes.
pub const OVERLAP_WORDS_PER_SPHERE: usize = 4;

/// The search words that let a frame of `spheres` spheres prepared on two
/// or more threads ([`FrameIn::for_kernel_on`](crate::FrameIn::for_kernel_on)) build its
/// two structures at once, one on each thread, from 16,384 spheres on:
/// [`storage_words`] and [`OVERLAP_WORDS_PER_SPHERE`] more per sphere
/// (the second structure's own records). With fewer, on one thread, or
/// in a dense scene whose tiles do not fit their usual share of the words,
/// the structures are built one after the other, each pass split between
/// the threads; the image is the same either way.
pub const fn overlap_storage_words(spheres: usize) -> usize {
    storage_words(spheres) + OVERLAP_WORDS_PER_SPHERE * spheres
}

/// The fewest search words a frame of `spheres` spheres works with (the
/// builders' scratch); both searches are then left out and every ray
/// tests every sphere.
pub const fn min_storage_words(spheres: usize) -> usize {
    4 * spheres + 64
}

/// Memory a [`FrameIn`](crate::FrameIn) prepares into: slots for the
/// prepared spheres and `u32` words for the search.
///
/// [`parts`](Storage::parts) and [`parts_mut`](Storage::parts_mut) must
/// give the same memory: a frame prepares through one and renders
/// through the other, and keeps no copy. An implementation whose `parts`
/// returns other slices (shorter ones, or another buffer) breaks that
/// contract: the frame's render calls may then panic or draw garbage, as
/// a `HashMap` may with a key type whose `Hash` and `Eq` disagree. The
/// two provided, [`Borrowed`] and the host's `Vec` storage, keep it.
pub trait Storage {
    /// Makes room for a frame of `spheres` spheres, if the storage can
    /// grow (to `spheres` slots and [`storage_words`]`(spheres)` words,
    /// or [`overlap_storage_words`]`(spheres)` for storage meant for a
    /// preparation on two threads); storage that cannot grow leaves itself
    /// as it is, and the frame checks the lengths.
    ///
    /// # Errors
    /// [`Error::TooManySpheres`] when the storage cannot hold them.
    fn make_room(&mut self, spheres: usize) -> Result<(), Error>;

    /// The sphere slots and the search words.
    fn parts(&self) -> (&[PreparedSphere], &[u32]);

    /// The sphere slots and the search words, to prepare into.
    fn parts_mut(&mut self) -> (&mut [PreparedSphere], &mut [u32]);
}

/// Storage the caller lends: at most `balls.len()` spheres, with at least
/// [`min_storage_words`] words for them (best [`storage_words`]).
#[derive(Debug)]
pub struct Borrowed<'a> {
    balls: &'a mut [PreparedSphere],
    words: &'a mut [u32],
}

impl<'a> Borrowed<'a> {
    /// Storage in the caller's two slices.
    pub fn new(balls: &'a mut [PreparedSphere], words: &'a mut [u32]) -> Self {
        Self { balls, words }
    }
}

impl Storage for Borrowed<'_> {
    fn make_room(&mut self, spheres: usize) -> Result<(), Error> {
        capacity_check(spheres, self.balls.len(), self.words.len())
    }

    fn parts(&self) -> (&[PreparedSphere], &[u32]) {
        (self.balls, self.words)
    }

    fn parts_mut(&mut self) -> (&mut [PreparedSphere], &mut [u32]) {
        (self.balls, self.words)
    }
}

/// Whether `slots` sphere slots and `words` search words hold a frame of
/// `spheres` spheres.
///
/// # Errors
/// [`Error::TooManySpheres`] with the most spheres they hold.
pub(crate) fn capacity_check(spheres: usize, slots: usize, words: usize) -> Result<(), Error> {
    let by_words = words.saturating_sub(64) / 4;
    let capacity = slots.min(by_words).min(MAX_FRAME_SPHERES);
    if spheres <= capacity {
        Ok(())
    } else {
        Err(Error::TooManySpheres { capacity })
    }
}
