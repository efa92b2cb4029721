//! The host's prepared frame: whichever of the kernel's two kinds of frame
//! suits the scene. Up to [`INLINE_SPHERES`] spheres, a
//! [`Frame`](spherecast_core::Frame) with its spheres inline (the SIMD
//! kernel's bins, which are fastest for small scenes); beyond, a
//! [`FrameIn`](spherecast_core::FrameIn) in `Vec`-backed storage (screen
//! tiles and a light grid that scale to millions of spheres). Both render
//! the same image bit for bit; the host calls go to either.

use spherecast_core::{
    Error, Frame, FrameIn, HitMode, Kernel, Pixel, PreparedSphere, Rgb, Storage, Tone, ToneMap,
    storage_words,
};

use crate::HostScene;

/// The most spheres a host frame keeps inline.
pub const INLINE_SPHERES: usize = 1024;

/// `FrameIn` storage in two `Vec`s, grown to the scene and kept: a frame
/// re-prepared for a moved camera ([`HostFrame::update`]) allocates
/// nothing.
#[derive(Clone, Debug, Default)]
pub struct VecStorage {
    balls: Vec<PreparedSphere>,
    words: Vec<u32>,
}

impl Storage for VecStorage {
    fn make_room(&mut self, spheres: usize) -> Result<(), Error> {
        if self.balls.len() < spheres {
            self.balls.resize(spheres, PreparedSphere::default());
        }
        let words = storage_words(spheres);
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
        Self::prepare(scene, hit, kernel, VecStorage::default())
    }

    fn prepare(
        scene: &HostScene,
        hit: HitMode,
        kernel: Kernel,
        storage: VecStorage,
    ) -> Result<Self, Error> {
        let kind = if scene.spheres.len() <= INLINE_SPHERES {
            let small = scene.map_spheres(|s| {
                // Cannot fail: the length was checked.
                heapless::Vec::from_slice(s).unwrap_or_default()
            });
            Kind::Inline(Box::new(Frame::for_kernel(&small, hit, kernel)?))
        } else {
            Kind::Large(Box::new(FrameIn::for_kernel(scene, hit, kernel, storage)?))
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
        match &mut self.0 {
            Kind::Large(frame) if scene.spheres.len() > INLINE_SPHERES => frame.update(scene, hit),
            _ => {
                *self = Self::new(scene, hit)?;
                Ok(())
            }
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
