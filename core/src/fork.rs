//! Preparing a large frame on threads the caller owns.
//!
//! The core has no threads. Preparing a [`FrameIn`](crate::FrameIn) of
//! many spheres is a few passes over them (camera space, a sort along a
//! space-filling curve, the screen tiles, the light grid), and each pass
//! splits in halves down to pieces of [`GRAIN`] items; a [`Fork`] decides
//! whether two halves run at once. The split points depend only on the
//! scene, never on the fork, so a frame prepared with any fork is the same
//! bit for bit.

/// A way to run two closures, perhaps at the same time: the one thing a
/// frame's preparation needs from a thread pool. A host implements it
/// with its pool's join (`rayon::join`, say); [`Sequential`] runs one
/// closure after the other.
pub trait Fork: Sync {
    /// Runs `a` and `b`, perhaps in parallel, and returns both results.
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send;

    /// How many closures may run at once (1 for [`Sequential`]). Used only
    /// where the result does not depend on the split (the sorts, the
    /// lists' scatter), to split no finer than pays.
    fn width(&self) -> usize {
        1
    }

    /// Called on the preparing thread as each pass of a frame's
    /// preparation ends, so that a host can time the passes (`spherecast
    /// bench --passes`). The default does nothing.
    fn passed(&self, _pass: Pass) {}
}

/// The passes of preparing a [`FrameIn`](crate::FrameIn) for the large-scene
/// search, as [`Fork::passed`] reports them: the first eleven in the
/// order they run, and [`Pass::Overlapped`] in place of six of them when
/// a preparation on two threads overlaps them (see [`Pass::ALL`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Pass {
    /// Checking every sphere.
    Validate,
    /// Sorting the spheres along a space-filling curve.
    CurveOrder,
    /// The spheres in camera space, in curve order.
    Spheres,
    /// Each sphere's pixel box and nearest depth.
    TileBoxes,
    /// The boxes sorted by nearest depth.
    TileSort,
    /// The tiles' height chosen and their entries counted.
    TileCount,
    /// The tiles' lists filled.
    TileLists,
    /// Each sphere's shadow disc across the light.
    LightDiscs,
    /// The light grid's cells chosen and their entries counted.
    LightCount,
    /// The discs sorted by how far toward the light they reach.
    LightSort,
    /// The cells' lists filled.
    LightLists,
    /// On two threads with the words for it, the tiles' sort, count and
    /// lists on one thread and the light grid's count, sort and lists on
    /// the other, at once (after the tile boxes and the light discs).
    Overlapped,
}

impl Pass {
    /// Every pass: those of a preparation split pass by pass, in the
    /// order they run, then [`Pass::Overlapped`]. An overlapped
    /// preparation runs the first four, `LightDiscs` and `Overlapped`.
    pub const ALL: [Pass; 12] = [
        Pass::Validate,
        Pass::CurveOrder,
        Pass::Spheres,
        Pass::TileBoxes,
        Pass::TileSort,
        Pass::TileCount,
        Pass::TileLists,
        Pass::LightDiscs,
        Pass::LightCount,
        Pass::LightSort,
        Pass::LightLists,
        Pass::Overlapped,
    ];

    /// A short lower-case name (`"tile lists"`).
    pub fn name(self) -> &'static str {
        match self {
            Pass::Validate => "validate",
            Pass::CurveOrder => "curve order",
            Pass::Spheres => "spheres",
            Pass::TileBoxes => "tile boxes",
            Pass::TileSort => "tile sort",
            Pass::TileCount => "tile count",
            Pass::TileLists => "tile lists",
            Pass::LightDiscs => "light discs",
            Pass::LightCount => "light count",
            Pass::LightSort => "light sort",
            Pass::LightLists => "light lists",
            Pass::Overlapped => "overlapped lists",
        }
    }
}

/// No threads: [`Fork::join`] runs `a`, then `b`. What
/// [`FrameIn::new`](crate::FrameIn::new) uses.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sequential;

impl Fork for Sequential {
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        (a(), b())
    }
}

/// The most items a piece of a pass holds before it is split in two.
pub(crate) const GRAIN: usize = 4096;

/// Something a pass can cut in two at an item: slices, and pairs of them
/// of the same length cut together.
pub(crate) trait Parts: Send + Sized {
    /// Items in the part.
    fn len(&self) -> usize;
    /// Items `..at` and `at..`.
    fn split(self, at: usize) -> (Self, Self);
}

impl<T: Send> Parts for &mut [T] {
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn split(self, at: usize) -> (Self, Self) {
        self.split_at_mut(at)
    }
}

impl<T: Sync> Parts for &[T] {
    fn len(&self) -> usize {
        <[T]>::len(self)
    }
    fn split(self, at: usize) -> (Self, Self) {
        self.split_at(at)
    }
}

impl<A: Parts, B: Parts> Parts for (A, B) {
    fn len(&self) -> usize {
        debug_assert_eq!(self.0.len(), self.1.len());
        self.0.len()
    }
    fn split(self, at: usize) -> (Self, Self) {
        let (a0, a1) = self.0.split(at);
        let (b0, b1) = self.1.split(at);
        ((a0, b0), (a1, b1))
    }
}

/// Runs `f(start, piece)` on pieces of `parts` of at most [`GRAIN`]
/// items (`start` the piece's first item, counting from `first`) and
/// combines their results with `join`, left before right.
pub(crate) fn reduce<F, P, R>(
    fork: &F,
    parts: P,
    first: usize,
    f: &(impl Fn(usize, P) -> R + Sync),
    join: &(impl Fn(R, R) -> R + Sync),
) -> R
where
    F: Fork,
    P: Parts,
    R: Send,
{
    let n = parts.len();
    if n <= GRAIN {
        return f(first, parts);
    }
    let mid = n / 2;
    let (a, b) = parts.split(mid);
    let (ra, rb) = fork.join(
        || reduce(fork, a, first, f, join),
        || reduce(fork, b, first + mid, f, join),
    );
    join(ra, rb)
}

/// [`reduce`] for passes that return nothing.
pub(crate) fn for_each<F: Fork, P: Parts>(fork: &F, parts: P, f: &(impl Fn(usize, P) + Sync)) {
    reduce(fork, parts, 0, f, &|(), ()| ());
}

/// A pass that keeps some of its items: `f(start, out, piece)` writes
/// the items it keeps of `piece` to the front of `out` (as long as
/// `piece`) and returns how many; the kept items of all pieces end up at
/// the front of `out`, in order. Returns how many were kept.
pub(crate) fn compact<F, T, P>(
    fork: &F,
    out: &mut [T],
    parts: P,
    first: usize,
    f: &(impl Fn(usize, &mut [T], P) -> usize + Sync),
) -> usize
where
    F: Fork,
    T: Copy + Send,
    P: Parts,
{
    let n = parts.len();
    if n <= GRAIN {
        return f(first, out, parts);
    }
    let mid = n / 2;
    let (a, b) = parts.split(mid);
    let (oa, ob) = out.split_at_mut(mid);
    let (ka, kb) = fork.join(
        || compact(fork, oa, a, first, f),
        || compact(fork, ob, b, first + mid, f),
    );
    if ka < mid {
        out.copy_within(mid..mid + kb, ka);
    }
    ka + kb
}

/// Runs both closures, the second first, and claims the given number of
/// threads: a fork whose order differs from the sequential one, for the
/// tests.
#[cfg(test)]
pub(crate) struct Backwards(pub usize);

#[cfg(test)]
impl Fork for Backwards {
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        let rb = b();
        (a(), rb)
    }
    fn width(&self) -> usize {
        self.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reduce_sees_every_item_once_with_its_index() {
        let mut items = [0u32; 3 * GRAIN + 17];
        let sum = reduce(
            &Backwards(2),
            &mut items[..],
            5,
            &|start, piece: &mut [u32]| {
                for (k, v) in piece.iter_mut().enumerate() {
                    *v = (start + k) as u32;
                }
                piece.len()
            },
            &|a, b| a + b,
        );
        assert_eq!(sum, items.len());
        assert!(items.iter().enumerate().all(|(i, &v)| v as usize == i + 5));
    }

    #[test]
    fn compact_keeps_order_and_count() {
        let input: [u32; 5 * GRAIN + 3] = core::array::from_fn(|i| i as u32);
        let mut out = [u32::MAX; 5 * GRAIN + 3];
        // Keeps the multiples of 3 and 5, so every piece keeps a different
        // share.
        let keep = |v: u32| v.is_multiple_of(3) || v.is_multiple_of(5);
        let kept = compact(
            &Backwards(2),
            &mut out,
            &input[..],
            0,
            &|_, out: &mut [u32], piece: &[u32]| {
                let mut k = 0;
                for &v in piece {
                    if keep(v) {
                        out[k] = v;
                        k += 1;
                    }
                }
                k
            },
        );
        let mut expected = input.iter().copied().filter(|&v| keep(v));
        assert_eq!(kept, input.iter().filter(|&&v| keep(v)).count());
        assert!(out[..kept].iter().all(|&v| Some(v) == expected.next()));
    }
}
