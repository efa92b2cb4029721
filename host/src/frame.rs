//! The host's prepared frame: whichever of the kernel's two kinds of frame
//! suits the scene ([`inline_suits`]). Up to [`INLINE_SPHERES`] spheres
//! that overlap little on the image, a [`Frame`]
//! with its spheres inline (the SIMD kernel's bins, fastest there);
//! otherwise a [`FrameIn`] in `Vec`-backed
//! storage (screen tiles in depth order and a light grid, which scale to
//! millions of spheres). Both render the same image bit for bit; the host
//! calls go to either.

use std::time::Duration;

use spherecast_core::{
    Error, Fork, Frame, FrameIn, HitMode, Kernel, Pass, Pixel, PreparedSphere, Rgb, Sequential,
    Storage, Tone, ToneMap, overlap_storage_words, storage_words,
};

use crate::HostScene;
use crate::bench::PassTimes;
use crate::render::Threads;

/// The most spheres a host frame keeps inline: the inline frame is a
/// value of 41 KB at 256 spheres (164 KB at 1024, which a debug build's
/// copies on the way to the heap took past a 2 MB thread stack).
pub const INLINE_SPHERES: usize = 256;

/// `FrameIn` storage in two `Vec`s, grown to the scene and kept: a frame
/// re-prepared for a moved camera ([`HostFrame::update`]) allocates
/// nothing.
#[derive(Clone, Debug, Default)]
pub struct VecStorage {
    balls: Vec<PreparedSphere>,
    words: Vec<u32>,
    overlap: bool,
}

impl VecStorage {
    /// Empty storage for frames prepared on `threads` threads: from two
    /// on, it grows to [`overlap_storage_words`] (16 bytes a sphere more),
    /// with which a large frame builds its two search structures at once.
    /// (`HostFrame::new_on` makes its frame's storage so, and a frame made
    /// on one thread and updated on two is made anew in such storage.)
    pub fn for_threads(threads: usize) -> Self {
        Self {
            overlap: threads >= 2,
            ..Self::default()
        }
    }
}

impl Storage for VecStorage {
    fn make_room(&mut self, spheres: usize) -> Result<(), Error> {
        if self.balls.len() < spheres {
            self.balls.resize(spheres, PreparedSphere::default());
        }
        let words = if self.overlap {
            overlap_storage_words(spheres)
        } else {
            storage_words(spheres)
        };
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

impl VecStorage {
    /// Bytes held (the prepared spheres and the search words).
    pub fn bytes(&self) -> usize {
        self.balls.len() * size_of::<PreparedSphere>() + self.words.len() * 4
    }
}

/// The kernel's frame a [`HostFrame`] holds.
#[derive(Clone, Copy, Debug)]
pub enum CoreFrame<'a> {
    /// Spheres inline, with the bins.
    Inline(&'a Frame<INLINE_SPHERES>),
    /// In `Vec` storage, with the tiles and the light grid.
    Large(&'a FrameIn<VecStorage>),
}

/// A scene prepared for one camera position (see the module docs).
#[derive(Clone, Debug)]
pub struct HostFrame(Kind);

#[derive(Clone, Debug)]
enum Kind {
    Inline(Box<Frame<INLINE_SPHERES>>),
    Large(Box<FrameIn<VecStorage>>),
}

/// Calls the same method on either kind of frame.
macro_rules! either {
    ($self:expr, $f:ident => $call:expr) => {
        match &$self.0 {
            Kind::Inline($f) => $call,
            Kind::Large($f) => $call,
        }
    };
}

impl HostFrame {
    /// Checks `scene` and prepares it for rendering with hit mode `hit`.
    ///
    /// # Errors
    /// The first invalid field of the scene.
    pub fn new(scene: &HostScene, hit: HitMode) -> Result<Self, Error> {
        Self::for_kernel(scene, hit, Kernel::Simd)
    }

    /// Like [`HostFrame::new`], but builds only what `kernel` needs (no
    /// search structures for [`Kernel::Scalar`]).
    ///
    /// # Errors
    /// As [`HostFrame::new`].
    pub fn for_kernel(scene: &HostScene, hit: HitMode, kernel: Kernel) -> Result<Self, Error> {
        Self::prepare(&Sequential, scene, hit, kernel, VecStorage::default())
    }

    /// [`HostFrame::new`] prepared on `threads` (a large frame's passes
    /// split between them): the same frame, sooner.
    ///
    /// # Errors
    /// As [`HostFrame::new`].
    pub fn new_on(scene: &HostScene, hit: HitMode, threads: &Threads) -> Result<Self, Error> {
        let storage = VecStorage::for_threads(threads.count());
        threads.fork(|fork| Self::prepare(fork, scene, hit, Kernel::Simd, storage))
    }

    fn prepare<F: Fork>(
        fork: &F,
        scene: &HostScene,
        hit: HitMode,
        kernel: Kernel,
        storage: VecStorage,
    ) -> Result<Self, Error> {
        let kind = if inline_suits(scene) {
            let small = scene.map_spheres(|s| {
                // Cannot fail: the length was checked.
                heapless::Vec::from_slice(s).unwrap_or_default()
            });
            Kind::Inline(Box::new(Frame::for_kernel(&small, hit, kernel)?))
        } else {
            Kind::Large(Box::new(FrameIn::for_kernel_on(
                fork, scene, hit, kernel, storage,
            )?))
        };
        Ok(Self(kind))
    }

    /// Prepares `scene` (a moved camera, say) in place: a large frame
    /// keeps its storage, so nothing is allocated unless the scene grew.
    /// On an error the frame is left as it was.
    ///
    /// # Errors
    /// As [`HostFrame::new`].
    pub fn update(&mut self, scene: &HostScene, hit: HitMode) -> Result<(), Error> {
        self.update_in(&Sequential, scene, hit)
    }

    /// [`HostFrame::update`] on `threads`. A large frame made for one
    /// thread ([`HostFrame::new`]) and updated on two or more is made anew
    /// the first time, in storage with the words for two threads
    /// ([`VecStorage::for_threads`]); later updates reuse it.
    ///
    /// # Errors
    /// As [`HostFrame::new`].
    pub fn update_on(
        &mut self,
        scene: &HostScene,
        hit: HitMode,
        threads: &Threads,
    ) -> Result<(), Error> {
        threads.fork(|fork| self.update_in(fork, scene, hit))
    }

    /// The frame of `slot` prepared again for `scene` on `threads` (a
    /// moving camera's next frame, in the storage of the last), or made
    /// there if `slot` holds none. On an error `slot` is left as it was.
    ///
    /// # Errors
    /// As [`HostFrame::new`].
    pub fn update_in_slot<'s>(
        slot: &'s mut Option<Self>,
        scene: &HostScene,
        hit: HitMode,
        threads: &Threads,
    ) -> Result<&'s Self, Error> {
        match slot {
            Some(frame) => frame.update_on(scene, hit, threads).map(|()| &*frame),
            None => Self::new_on(scene, hit, threads).map(|frame| &*slot.insert(frame)),
        }
    }

    /// [`HostFrame::update_on`], timing each pass of the preparation:
    /// the passes in the order they ran, with their times (none for a
    /// scene prepared inline, which is one pass).
    ///
    /// # Errors
    /// As [`HostFrame::new`].
    pub fn update_timed(
        &mut self,
        scene: &HostScene,
        hit: HitMode,
        threads: &Threads,
    ) -> Result<Vec<(Pass, Duration)>, Error> {
        threads.fork(|fork| {
            let timed = PassTimes::new(fork);
            self.update_in(&timed, scene, hit)?;
            Ok(timed.into_times())
        })
    }

    fn update_in<F: Fork>(
        &mut self,
        fork: &F,
        scene: &HostScene,
        hit: HitMode,
    ) -> Result<(), Error> {
        match &mut self.0 {
            // Storage made for one thread lacks the words with which two
            // threads build the two structures at once: the frame is made
            // anew in storage for them, once.
            Kind::Large(frame)
                if !inline_suits(scene) && (fork.width() < 2 || frame.storage().overlap) =>
            {
                frame.update_on(fork, scene, hit)
            }
            _ => {
                let storage = VecStorage::for_threads(fork.width());
                *self = Self::prepare(fork, scene, hit, Kernel::Simd, storage)?;
                Ok(())
            }
        }
    }

    /// The kernel's frame inside, for calls that take one of its kinds
    /// (`draw_frame`, say).
    pub fn core(&self) -> CoreFrame<'_> {
        match &self.0 {
            Kind::Inline(frame) => CoreFrame::Inline(frame),
            Kind::Large(frame) => CoreFrame::Large(frame),
        }
    }

    /// Bytes of prepared spheres and search data the frame holds.
    pub fn bytes(&self) -> usize {
        match &self.0 {
            Kind::Inline(_) => size_of::<Frame<INLINE_SPHERES>>(),
            Kind::Large(frame) => frame.storage().bytes(),
        }
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        either!(self, f => f.width())
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        either!(self, f => f.height())
    }

    /// Number of pixels.
    pub fn pixel_count(&self) -> usize {
        either!(self, f => f.pixel_count())
    }

    /// The hit mode this frame renders with.
    pub fn hit_mode(&self) -> HitMode {
        either!(self, f => f.hit_mode())
    }

    /// Rays per pixel along each axis.
    pub fn samples(&self) -> u32 {
        either!(self, f => f.samples())
    }

    /// Whether the scene renders as one channel.
    pub fn is_grey(&self) -> bool {
        either!(self, f => f.is_grey())
    }

    /// The brightest value the scene can produce.
    pub fn white(&self) -> f32 {
        either!(self, f => f.white())
    }

    /// The brightness of a miss.
    pub fn background(&self) -> f32 {
        either!(self, f => f.background())
    }

    /// The colour of a miss.
    pub fn background_rgb(&self) -> Rgb {
        either!(self, f => f.background_rgb())
    }

    /// The `bound` tone map of this frame, linear.
    pub fn bound_tone(&self) -> ToneMap {
        either!(self, f => f.bound_tone())
    }

    /// The `normalize` tone map of the frame.
    pub fn normalize_tone(&self, kernel: Kernel) -> ToneMap {
        either!(self, f => f.normalize_tone(kernel))
    }

    /// Renders row `row` as linear brightness.
    ///
    /// # Errors
    /// A row outside the image or a buffer of the wrong length.
    pub fn render_row(&self, kernel: Kernel, row: u32, out: &mut [f32]) -> Result<(), Error> {
        either!(self, f => f.render_row(kernel, row, out))
    }

    /// Renders row `row` as linear RGB.
    ///
    /// # Errors
    /// As [`HostFrame::render_row`].
    pub fn render_row_rgb(&self, kernel: Kernel, row: u32, out: &mut [Rgb]) -> Result<(), Error> {
        either!(self, f => f.render_row_rgb(kernel, row, out))
    }

    /// Renders row `row` toned by `map` into pixels of type `P`.
    ///
    /// # Errors
    /// As [`HostFrame::render_row`].
    pub fn render_row_pixels<P: Pixel>(
        &self,
        kernel: Kernel,
        row: u32,
        map: &ToneMap,
        out: &mut [P],
    ) -> Result<(), Error> {
        either!(self, f => f.render_row_pixels(kernel, row, map, out))
    }

    /// Renders row `row` with the `bound` tone into 8-bit grey.
    ///
    /// # Errors
    /// As [`HostFrame::render_row`].
    pub fn render_row_u8(&self, kernel: Kernel, row: u32, out: &mut [u8]) -> Result<(), Error> {
        either!(self, f => f.render_row_u8(kernel, row, out))
    }

    /// Renders row `row` with the `bound` tone into 16-bit grey.
    ///
    /// # Errors
    /// As [`HostFrame::render_row`].
    pub fn render_row_u16(&self, kernel: Kernel, row: u32, out: &mut [u16]) -> Result<(), Error> {
        either!(self, f => f.render_row_u16(kernel, row, out))
    }

    /// Renders the whole frame as linear brightness, row-major.
    ///
    /// # Errors
    /// A buffer whose length is not `width * height`.
    pub fn render(&self, kernel: Kernel, out: &mut [f32]) -> Result<(), Error> {
        either!(self, f => f.render(kernel, out))
    }

    /// Renders the whole frame as linear RGB.
    ///
    /// # Errors
    /// As [`HostFrame::render`].
    pub fn render_rgb(&self, kernel: Kernel, out: &mut [Rgb]) -> Result<(), Error> {
        either!(self, f => f.render_rgb(kernel, out))
    }

    /// Renders the whole frame toned into 8-bit grey.
    ///
    /// # Errors
    /// As [`HostFrame::render`].
    pub fn render_u8(&self, kernel: Kernel, tone: Tone, out: &mut [u8]) -> Result<(), Error> {
        either!(self, f => f.render_u8(kernel, tone, out))
    }

    /// Renders the whole frame toned into 16-bit grey.
    ///
    /// # Errors
    /// As [`HostFrame::render`].
    pub fn render_u16(&self, kernel: Kernel, tone: Tone, out: &mut [u16]) -> Result<(), Error> {
        either!(self, f => f.render_u16(kernel, tone, out))
    }
}

/// Whether the inline frame suits `scene`: at most [`INLINE_SPHERES`]
/// spheres whose images overlap little (a depth complexity of at most
/// [`DEEP`]). Its bins then beat the tiles (no depth order to keep, row
/// terms shared along a chunk of a row); on deeper scenes the tiles' front
/// to back search wins.
pub fn inline_suits(scene: &HostScene) -> bool {
    scene.spheres.len() <= INLINE_SPHERES && depth_complexity(scene) <= DEEP
}

/// The depth complexity above which a scene goes to the tiles: measured
/// on clouds (`cargo run --release -p spherecast-tests --example cloud --
/// N DIR`, then `spherecast bench DIR/cloudN.toml --threads 1 --repeat
/// 10`, each frame kind forced in turn by a temporary switch), the inline
/// frame is 1.15x as fast at 64 spheres (depth 0.77), the tiles 1.14x at
/// 256 (1.22) and 2.6x at 1024 (1.93); the benchmark grids lie at 0.25 to
/// 0.42, where the inline frame is 1.5x to 3x as fast.
pub const DEEP: f64 = 1.0;

/// How many spheres cover a pixel, on average over the image: the sum of
/// the spheres' projected areas (the disc of radius `f r / z` for a
/// sphere in front of the eye, none for one wholly behind it) over the
/// image's area.
pub fn depth_complexity(scene: &HostScene) -> f64 {
    let cam = &scene.camera;
    let to_camera = cam.rotation().transpose();
    let f = f64::from(cam.focal_length);
    let area: f64 = scene
        .spheres
        .iter()
        .map(|s| {
            let c = to_camera * (s.center - cam.eye);
            let (z, r) = (f64::from(c.z), f64::from(s.radius));
            if z + r < 0.0 {
                // Wholly behind the eye: no pixel.
                return 0.0;
            }
            if z <= r {
                // Reaching the eye plane: the whole image.
                return f64::from(cam.width) * f64::from(cam.height);
            }
            let disc = f * r / (z * z - r * r).sqrt();
            std::f64::consts::PI * disc * disc
        })
        .sum();
    area / (f64::from(cam.width) * f64::from(cam.height))
}

#[cfg(test)]
mod tests {
    use spherecast_core::{Camera, Material, Sphere, Vec3};

    use super::*;

    /// A few thousand small spheres in a slab: deep enough for the tiles.
    fn scene(eye: Vec3) -> HostScene {
        slab(3000, (30, 10), 0.7, eye)
    }

    /// `count` spheres of radius `r` in layers of `cols x rows`, one unit
    /// apart, from 40 units ahead of the origin.
    fn slab(count: u32, (cols, rows): (u32, u32), r: f32, eye: Vec3) -> HostScene {
        let spheres = (0..count)
            .map(|i| {
                let (x, y, z) = (i % cols, i / cols % rows, i / (cols * rows));
                let at = Vec3::new(x as f32, y as f32, z as f32);
                let centre = at - Vec3::new((cols / 2) as f32, (rows / 2) as f32, -40.0);
                Sphere::new(centre, r, Material::matte(1.0))
            })
            .collect();
        HostScene::with_spheres(
            Camera::new(eye, 50.0, 64, 32),
            Vec3::new(1.0, -1.0, -1.0),
            spheres,
        )
    }

    fn image(frame: &HostFrame) -> Vec<f32> {
        let mut out = vec![0.0; frame.pixel_count()];
        frame.render(Kernel::Simd, &mut out).unwrap();
        out
    }

    #[test]
    fn update_reuses_the_storage_and_renders_as_a_new_frame() {
        let first = scene(Vec3::new(0.0, 0.0, -10.0));
        assert!(!inline_suits(&first));
        let mut frame = HostFrame::new(&first, HitMode::Near).unwrap();
        let Kind::Large(large) = &frame.0 else {
            panic!("a deep scene of 3000 spheres goes to the tiles");
        };
        let (balls, words) = large.storage().parts();
        let before = (balls.as_ptr(), words.as_ptr(), frame.bytes());
        let moved = scene(Vec3::new(2.0, 1.0, -9.0));
        frame.update(&moved, HitMode::Near).unwrap();
        let Kind::Large(large) = &frame.0 else {
            panic!("still the tiles");
        };
        let (balls, words) = large.storage().parts();
        assert_eq!(before, (balls.as_ptr(), words.as_ptr(), frame.bytes()));
        let fresh = HostFrame::new(&moved, HitMode::Near).unwrap();
        assert_eq!(image(&frame), image(&fresh));
        assert_ne!(
            image(&frame),
            image(&HostFrame::new(&first, HitMode::Near).unwrap())
        );
    }

    #[test]
    fn a_slot_is_filled_then_updated_in_place_and_kept_on_an_error() {
        let threads = Threads::new(2).unwrap();
        let mut slot = None;
        let first = scene(Vec3::new(0.0, 0.0, -10.0));
        let made = HostFrame::update_in_slot(&mut slot, &first, HitMode::Near, &threads).unwrap();
        assert_eq!(
            image(made),
            image(&HostFrame::new(&first, HitMode::Near).unwrap())
        );
        let words = |slot: &Option<HostFrame>| match slot.as_ref().map(|f| &f.0) {
            Some(Kind::Large(large)) => large.storage().parts().1.as_ptr(),
            _ => panic!("a large frame in the slot"),
        };
        let before = words(&slot);
        let moved = scene(Vec3::new(2.0, 1.0, -9.0));
        let updated =
            HostFrame::update_in_slot(&mut slot, &moved, HitMode::Near, &threads).unwrap();
        assert_eq!(
            image(updated),
            image(&HostFrame::new(&moved, HitMode::Near).unwrap())
        );
        assert_eq!(words(&slot), before);
        let mut bad = moved.clone();
        bad.spheres[7].radius = -1.0;
        let error = HostFrame::update_in_slot(&mut slot, &bad, HitMode::Near, &threads);
        assert!(error.is_err());
        let kept = slot.as_ref().unwrap();
        assert_eq!(
            image(kept),
            image(&HostFrame::new(&moved, HitMode::Near).unwrap())
        );
    }

    #[test]
    fn a_frame_made_on_one_thread_and_updated_on_two_overlaps() {
        // 20,000 spheres: enough for the two structures to be built at
        // once (from 16,384 on).
        let big = slab(20_000, (50, 20), 0.4, Vec3::new(0.0, 0.0, -10.0));
        let two = Threads::new(2).unwrap();
        let mut frame = HostFrame::new(&big, HitMode::Near).unwrap();
        let one_thread = frame.bytes();
        let passes = frame.update_timed(&big, HitMode::Near, &two).unwrap();
        assert!(
            passes.iter().any(|(pass, _)| *pass == Pass::Overlapped),
            "{passes:?}"
        );
        assert!(frame.bytes() > one_thread);
        // Made anew once: the next update reuses that storage.
        let bytes = frame.bytes();
        frame.update_on(&big, HitMode::Near, &two).unwrap();
        assert_eq!(frame.bytes(), bytes);
        assert_eq!(
            image(&frame),
            image(&HostFrame::new(&big, HitMode::Near).unwrap())
        );
    }

    #[test]
    fn shallow_scenes_stay_inline() {
        let mut few = scene(Vec3::new(0.0, 0.0, -10.0));
        few.spheres.truncate(30);
        assert!(inline_suits(&few));
        let frame = HostFrame::new(&few, HitMode::Near).unwrap();
        assert!(matches!(frame.0, Kind::Inline(_)));
    }
}
