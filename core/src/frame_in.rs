//! Frames in storage the caller provides, for scenes of any size.

use crate::fork::{self, Fork, Pass, Sequential};
use crate::frame::{FrameOf, Search as FrameSearch};
use crate::kernel::{self, Span, tiled};
use crate::prepared::{Prepared, SceneBounds};
use crate::shade::Paint;
use crate::storage::{self, Storage};
use crate::{Error, HitMode, Kernel, SceneOf, Sphere};

/// A frame whose prepared spheres and search live in the caller's
/// [`Storage`]: any number of spheres the storage holds (up to
/// [`MAX_FRAME_SPHERES`](crate::MAX_FRAME_SPHERES)), with the SIMD
/// kernel's search for large scenes (screen tiles in depth order and a
/// grid in the light's plane). The render calls are [`FrameOf`]'s, the
/// same as a [`Frame`](crate::Frame)'s, and so are the images, bit for
/// bit. That search is eight lanes wide only: [`Kernel::Binned`] and
/// [`Kernel::Auto`] render through it too (a frame this large is a host's).
///
/// ```
/// use spherecast_core::{
///     Borrowed, Camera, FrameIn, HitMode, Kernel, Material, PreparedSphere, SceneOf, Sphere,
///     Vec3, storage_words,
/// };
///
/// let spheres: Vec<Sphere> = (0..100)
///     .map(|i| Sphere::new(Vec3::new(i as f32 - 50.0, 0.0, 80.0), 0.5, Material::matte(1.0)))
///     .collect();
/// let scene = SceneOf::with_spheres(
///     Camera::new(Vec3::ZERO, 40.0, 64, 16),
///     Vec3::new(1.0, -1.0, -1.0),
///     spheres,
/// );
/// let mut balls = vec![PreparedSphere::default(); 100];
/// let mut words = vec![0; storage_words(100)];
/// let frame = FrameIn::new(&scene, HitMode::Near, Borrowed::new(&mut balls, &mut words))?;
/// let mut row = [0.0f32; 64];
/// frame.render_row(Kernel::Simd, 8, &mut row)?;
/// # Ok::<(), spherecast_core::Error>(())
/// ```
pub type FrameIn<S> = FrameOf<Tiled<S>>;

/// What a [`FrameIn`] holds: the scene's header prepared for the camera,
/// the caller's storage (the prepared spheres and the search) and where
/// the search lies in it. Opaque.
#[derive(Clone, Debug)]
pub struct Tiled<S> {
    head: Prepared<()>,
    storage: S,
    len: usize,
    search: tiled::Search,
    /// The kernel the frame was prepared for, which `update` keeps.
    kernel: Kernel,
}

impl<S: Storage> FrameSearch for Tiled<S> {
    type Balls = ();
    type Row = ();

    fn pre(&self) -> &Prepared<()> {
        &self.head
    }

    fn span<P: Paint>(&self, kernel: Kernel, _: &mut (), row: u32, x0: u32, out: &mut [P]) -> Span {
        let (balls, words) = self.storage.parts();
        let pre = self.head.with(&balls[..self.len]);
        // One search for large scenes, eight lanes wide: every kernel but
        // the reference renders through it.
        match kernel {
            Kernel::Scalar => kernel::scalar::render_span(&pre, row, x0, out),
            _ => tiled::render_span(&pre, &self.search, words, row, x0, out),
        }
        Span::Drawn
    }
}

impl<S: Storage> FrameIn<S> {
    /// Checks `scene` and prepares it into `storage` for rendering with
    /// hit mode `hit`, for every kernel.
    ///
    /// # Errors
    /// The first invalid field of the scene (see [`SceneOf::validate`]),
    /// or [`Error::TooManySpheres`] when the storage cannot hold it.
    pub fn new<T: AsRef<[Sphere]>>(
        scene: &SceneOf<T>,
        hit: HitMode,
        storage: S,
    ) -> Result<Self, Error> {
        Self::for_kernel(scene, hit, Kernel::Auto, storage)
    }

    /// Like [`FrameIn::new`], but builds only what `kernel` needs: for
    /// [`Kernel::Scalar`] no search (the other kernels still render such a
    /// frame, testing every sphere).
    ///
    /// # Errors
    /// As [`FrameIn::new`].
    pub fn for_kernel<T: AsRef<[Sphere]>>(
        scene: &SceneOf<T>,
        hit: HitMode,
        kernel: Kernel,
        storage: S,
    ) -> Result<Self, Error> {
        Self::for_kernel_on(&Sequential, scene, hit, kernel, storage)
    }

    /// [`FrameIn::for_kernel`] on the threads of `fork`: each pass of the
    /// preparation is split between them (see [`Fork`]). The frame is the
    /// same, bit for bit, as one prepared without.
    ///
    /// # Errors
    /// As [`FrameIn::new`].
    pub fn for_kernel_on<T: AsRef<[Sphere]>, F: Fork>(
        fork: &F,
        scene: &SceneOf<T>,
        hit: HitMode,
        kernel: Kernel,
        mut storage: S,
    ) -> Result<Self, Error> {
        let (head, len, search) = prepare(fork, scene, hit, kernel, &mut storage)?;
        Ok(FrameOf::of(Tiled {
            head,
            storage,
            len,
            search,
            kernel,
        }))
    }

    /// Prepares `scene` (the same scene with a moved camera, say, or
    /// another one) into the frame's storage, reusing it: nothing is
    /// allocated unless the storage must grow. On an error the frame is
    /// left as it was.
    ///
    /// # Errors
    /// As [`FrameIn::new`].
    pub fn update<T: AsRef<[Sphere]>>(
        &mut self,
        scene: &SceneOf<T>,
        hit: HitMode,
    ) -> Result<(), Error> {
        self.update_on(&Sequential, scene, hit)
    }

    /// [`FrameIn::update`] on the threads of `fork`.
    ///
    /// # Errors
    /// As [`FrameIn::new`].
    pub fn update_on<T: AsRef<[Sphere]>, F: Fork>(
        &mut self,
        fork: &F,
        scene: &SceneOf<T>,
        hit: HitMode,
    ) -> Result<(), Error> {
        let data = self.data_mut();
        let (head, len, search) = prepare(fork, scene, hit, data.kernel, &mut data.storage)?;
        (data.head, data.len, data.search) = (head, len, search);
        Ok(())
    }

    /// The storage the frame prepared into.
    pub fn storage(&self) -> &S {
        &self.data().storage
    }

    /// The storage, given back.
    pub fn into_storage(self) -> S {
        self.into_data().storage
    }

    /// Spheres drawn (those too small for `f32` in the frame's units are
    /// left out).
    pub fn sphere_count(&self) -> usize {
        self.data().len
    }
}

/// Validates `scene`, prepares its spheres into `storage` and builds the
/// search `kernel` needs, on `fork`'s threads.
fn prepare<S: Storage, T: AsRef<[Sphere]>, F: Fork>(
    fork: &F,
    scene: &SceneOf<T>,
    hit: HitMode,
    kernel: Kernel,
    storage: &mut S,
) -> Result<(Prepared<()>, usize, tiled::Search), Error> {
    scene.validate_header()?;
    // The first bad sphere in scene order, whichever thread finds it, and
    // in the same read what the later passes need of every sphere.
    let eye = scene.camera.eye.as_dvec3();
    let bounds = fork::reduce(
        fork,
        scene.spheres(),
        0,
        &|start, piece| {
            piece
                .iter()
                .enumerate()
                .try_fold(SceneBounds::EMPTY, |bounds, (i, s)| {
                    if !s.is_valid() {
                        s.validate(start + i)?;
                    }
                    Ok(bounds.with(eye, s))
                })
        },
        &|a: Result<SceneBounds, Error>, b| Ok(a?.join(b?)),
    )?;
    fork.passed(Pass::Validate);
    let n = scene.spheres().len();
    storage.make_room(n)?;
    let (balls, words) = storage.parts_mut();
    storage::capacity_check(n, balls.len(), words.len())?;
    // With the search, the balls go in the order of a space-filling curve
    // through the spheres' centres: the spheres a tile or a light cell
    // tests are then near each other in memory too (at a million spheres,
    // the render waits on memory more than it computes).
    let order = kernel.needs_bins().then(|| {
        let len = curve_order(fork, scene.spheres(), &bounds, words);
        fork.passed(Pass::CurveOrder);
        len
    });
    let (order, _) = match order {
        Some(len) => words.split_at(len),
        None => words.split_at(0),
    };
    let (order, _) = order.as_chunks::<2>();
    let order = (!order.is_empty()).then_some(order);
    let (head, len) = Prepared::prepare_in(
        fork,
        scene,
        hit,
        (bounds.extent, bounds.palette),
        order,
        balls,
    );
    fork.passed(Pass::Spheres);
    let search = if kernel.needs_bins() {
        tiled::Search::build(fork, &head, &mut balls[..len], words)
    } else {
        tiled::Search::NONE
    };
    Ok((head, len, search))
}

/// Writes into `words` one record `[key, index]` per sphere, sorted by
/// the Morton code of its centre (8 bits an axis over the centres'
/// bounding box, from `bounds`); returns the words the records take. (Two
/// words, not the builders' four: the sort moves half the bytes. Eight
/// bits, not ten: 24-bit keys sort in three radix passes, not four, and
/// 2^24 cells leave even 2^22 spheres mostly one to a cell.)
fn curve_order<F: Fork>(
    fork: &F,
    spheres: &[Sphere],
    bounds: &SceneBounds,
    words: &mut [u32],
) -> usize {
    let n = spheres.len();
    let (lo, hi) = (bounds.lo, bounds.hi);
    let scale = (hi - lo).max(glam::Vec3::splat(f32::MIN_POSITIVE)).recip() * 255.0;
    let (records, scratch) = words.split_at_mut(2 * n);
    let (records, _) = records.as_chunks_mut::<2>();
    fork::for_each(fork, (spheres, &mut records[..]), &|start, (piece, out)| {
        for (i, (s, rec)) in piece.iter().zip(out.iter_mut()).enumerate() {
            // Finite and inside the box: the scene is valid; `as` saturates.
            let q = ((s.center - lo) * scale).to_array().map(|v| v as u32);
            *rec = [
                spread(q[0]) | spread(q[1]) << 1 | spread(q[2]) << 2,
                (start + i) as u32,
            ];
        }
    });
    tiled::sort_records_in(fork, records, scratch);
    2 * n
}

/// The low 10 bits of `v` spread to every third bit.
fn spread(v: u32) -> u32 {
    let mut x = v & 0x3ff;
    x = (x | x << 16) & 0x0300_00ff;
    x = (x | x << 8) & 0x0300_f00f;
    x = (x | x << 4) & 0x030c_30c3;
    (x | x << 2) & 0x0924_9249
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{Borrowed, Camera, Material, PreparedSphere, Vec3};

    /// `N` matte spheres of radius `r`, centres uniform in a cube of side
    /// `side` about the origin (seeded).
    fn cube<const N: usize>(seed: u64, r: f32, side: f32) -> [Sphere; N] {
        let mut next = crate::testing::uniform(seed);
        core::array::from_fn(|_| {
            let at = Vec3::new(next() as f32, next() as f32, next() as f32);
            Sphere::new(at * side - Vec3::splat(side / 2.0), r, Material::matte(1.0))
        })
    }

    /// The search a sequential preparation of `scene` builds in `W` words.
    fn search_in<const N: usize, const W: usize>(scene: &SceneOf<[Sphere; N]>) -> tiled::Search {
        let mut balls = [PreparedSphere::default(); N];
        let mut words = [0u32; W];
        let mut storage = Borrowed::new(&mut balls, &mut words);
        let (_, _, search) = prepare(
            &Sequential,
            scene,
            HitMode::Near,
            Kernel::Auto,
            &mut storage,
        )
        .unwrap();
        search
    }

    /// The tiles check the balls' tight spans where the spheres are specks
    /// and not where they are a few pixels across: without this, the
    /// tests of the far views in `tests/large.rs` would pass as well with
    /// the spans never checked.
    #[test]
    fn spans_are_checked_for_specks_only() {
        const N: usize = 512;
        let spheres = cube::<N>(11, 40.0, 600.0);
        // A sphere of radius 40 is 0.4 pixel across at 12,000 through
        // this lens, about five pixels at 900.
        for (eye_z, specks) in [(-12_000.0, true), (-900.0, false)] {
            let camera = Camera::new(Vec3::new(0.0, 0.0, eye_z), 60.0, 64, 48);
            let scene = SceneOf::with_spheres(camera, Vec3::new(-1.0, -0.8, -0.45), spheres);
            let search = search_in::<N, { 6 * N + 20_000 }>(&scene);
            assert!(search.screen.built, "eye at {eye_z}");
            assert_eq!(search.screen.spans_pay, specks, "eye at {eye_z}");
        }
    }

    /// Spheres so large on the image that the tiles' lists do not fit the
    /// share of the words they are meant to have (two fifths of what the
    /// records and spans leave) at any height: they take up to three
    /// fifths, where they were left out (and every camera ray tested every
    /// sphere: 47 s a frame for a dense 2^17 cloud at 1024 x 1024).
    #[test]
    fn tiles_too_large_for_their_share_take_more() {
        const N: usize = 2000;
        let spheres = cube::<N>(5, 25.0, 200.0);
        let camera = Camera::new(Vec3::new(0.0, 0.0, -300.0), 60.0, 64, 48);
        let scene = SceneOf::with_spheres(camera, Vec3::new(-1.0, -0.8, -0.45), spheres);
        const WORDS: usize = 11 * N + 2000;
        let search = search_in::<N, WORDS>(&scene);
        let share = (WORDS - 6 * N) / 5 * 2;
        assert!(search.screen.built);
        assert!(
            search.screen.used > share,
            "{} of {share}",
            search.screen.used
        );
        assert!(search.light.built);
    }
}
