//! A scene prepared for rendering from one camera position, and the render
//! calls that fill caller buffers.

use crate::kernel::{self, Bins, RowState, Span};
use crate::prepared::{Ball, Prepared};
use crate::shade::Paint;
use crate::tone::{Pixel, Rgb565, Tone, ToneMap};
use crate::{Encoding, Error, Kernel, Rgb, Scene};

/// Which intersection of a ray with a sphere is shaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum HitMode {
    /// The nearest intersection in front of the eye (the correct model).
    #[default]
    Near,
    /// The far intersection `t1`, shaded with the outward normal and no
    /// inside rule: the report's method, kept for comparison.
    Far,
}

/// A validated scene prepared for one camera position.
///
/// Building one checks the scene ([`Scene::validate`]) and precomputes what
/// the kernels need per frame: the spheres in camera space, relative to the
/// eye (see the [model](crate::model)'s precision section), the unit light
/// and the tone's white; and, for the SIMD kernel, its screen and light
/// bins. After [`Frame::new`] succeeds, no render call panics; they return
/// an error only for a buffer of the wrong length or a row outside the
/// image.
///
/// A grey scene ([`Scene::is_grey`]) renders one channel, a colour scene
/// three. Every call works for both: a grey output of a colour scene is its
/// luminance, a colour output of a grey scene repeats the grey.
#[derive(Clone, Debug)]
pub struct FrameOf<D> {
    data: D,
}

/// A frame of at most `N` spheres, stored inline (no heap, a `const`
/// capacity): what firmware renders. See [`FrameOf`] for the render calls.
pub type Frame<const N: usize> = FrameOf<Inline<N>>;

/// What a [`Frame<N>`] holds: its spheres prepared for the camera, inline,
/// and the SIMD kernel's screen and light bins. Opaque.
#[derive(Clone, Debug)]
pub struct Inline<const N: usize> {
    pre: Prepared<heapless::Vec<Ball, N>>,
    /// The SIMD kernel's search structures; without them it tests every
    /// sphere.
    bins: Option<Bins<N>>,
}

/// What each kind of frame gives the render calls: the prepared scene and
/// a way to render a span of a row with either kernel.
pub(crate) trait Search {
    /// Where the prepared spheres live (`()` where the frame keeps them
    /// apart from the scene's header).
    type Balls;
    /// What the spans of one row share (see [`kernel::RowState`]): made
    /// fresh for each row, handed to each of its spans.
    type Row: Default;
    /// The prepared scene.
    fn pre(&self) -> &Prepared<Self::Balls>;
    /// Pixels `x0 .. x0 + out.len()` of row `row` (`x0` a multiple of 8),
    /// or (returning [`Span::Background`]) none where every one is the
    /// background.
    fn span<P: Paint>(
        &self,
        kernel: Kernel,
        state: &mut Self::Row,
        row: u32,
        x0: u32,
        out: &mut [P],
    ) -> Span;
}

impl<const N: usize> Search for Inline<N> {
    type Balls = heapless::Vec<Ball, N>;
    type Row = RowState<N>;

    fn pre(&self) -> &Prepared<Self::Balls> {
        &self.pre
    }

    fn span<P: Paint>(
        &self,
        kernel: Kernel,
        state: &mut RowState<N>,
        row: u32,
        x0: u32,
        out: &mut [P],
    ) -> Span {
        kernel::render_span(kernel, &self.pre, self.bins.as_ref(), state, row, x0, out)
    }
}

impl<const N: usize> Frame<N> {
    /// Checks `scene` and prepares it for rendering with hit mode `hit`,
    /// for every kernel.
    ///
    /// # Errors
    /// The first invalid field of the scene (see [`SceneOf::validate`](crate::SceneOf::validate)).
    pub fn new(scene: &Scene<N>, hit: HitMode) -> Result<Self, Error> {
        Self::for_kernel(scene, hit, Kernel::Auto)
    }

    /// Like [`Frame::new`], but builds only what `kernel` needs: for
    /// [`Kernel::Scalar`] no bins (the other kernels still render such a
    /// frame, testing every sphere).
    ///
    /// # Errors
    /// As [`Frame::new`].
    pub fn for_kernel(scene: &Scene<N>, hit: HitMode, kernel: Kernel) -> Result<Self, Error> {
        let pre = Prepared::new(scene, hit)?;
        let bins = if kernel.needs_bins() {
            Some(Bins::new(&pre))
        } else {
            None
        };
        Ok(Self {
            data: Inline { pre, bins },
        })
    }

    /// The prepared scene, for the kernels' tests.
    #[cfg(test)]
    pub(crate) fn prepared(&self) -> &Prepared<heapless::Vec<Ball, N>> {
        &self.data.pre
    }

    /// The SIMD kernel's bins, for its tests.
    #[cfg(test)]
    pub(crate) fn bins(&self) -> Option<&Bins<N>> {
        self.data.bins.as_ref()
    }
}

impl<D> FrameOf<D> {
    /// A frame of `data`.
    pub(crate) fn of(data: D) -> Self {
        Self { data }
    }

    /// What the frame holds.
    pub(crate) fn data(&self) -> &D {
        &self.data
    }

    /// What the frame holds, to re-prepare in place.
    pub(crate) fn data_mut(&mut self) -> &mut D {
        &mut self.data
    }

    /// What the frame holds, taken back.
    pub(crate) fn into_data(self) -> D {
        self.data
    }
}

// The bound is the crate's own trait on purpose: the kinds of frame are
// the crate's (`Inline`, `Tiled`), and users name them through the
// `Frame` and `FrameIn` aliases.
#[allow(private_bounds)]
impl<D: Search> FrameOf<D> {
    fn pre(&self) -> &Prepared<D::Balls> {
        self.data.pre()
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.pre().width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.pre().height
    }

    /// Number of pixels.
    pub fn pixel_count(&self) -> usize {
        self.pre().width as usize * self.pre().height as usize
    }

    /// The hit mode this frame renders with.
    pub fn hit_mode(&self) -> HitMode {
        self.pre().hit
    }

    /// Rays per pixel along each axis (`samples^2` per pixel).
    pub fn samples(&self) -> u32 {
        self.pre().samples
    }

    /// Whether the scene renders as one channel (see [`Scene::is_grey`]).
    pub fn is_grey(&self) -> bool {
        self.pre().grey
    }

    /// The brightest value the scene can produce (the `bound` tone's white).
    pub fn white(&self) -> f32 {
        self.pre().white
    }

    /// The brightness of a miss: the background's luminance (for a grey
    /// scene the ambient `A` unless the scene sets another grey).
    pub fn background(&self) -> f32 {
        grey_of(self.pre().grey, self.pre().background)
    }

    /// The colour of a miss.
    pub fn background_rgb(&self) -> Rgb {
        self.pre().background
    }

    /// The `bound` tone map of this frame, linear.
    pub fn bound_tone(&self) -> ToneMap {
        ToneMap::bound(self.pre().white)
    }

    /// Renders row `row` as linear brightness into `out` (one value per
    /// column): the bounded unit of work for streaming to a display.
    ///
    /// # Errors
    /// [`Error::RowOutOfRange`] or [`Error::BufferSize`] (`out.len()` must
    /// be the width).
    pub fn render_row(&self, kernel: Kernel, row: u32, out: &mut [f32]) -> Result<(), Error> {
        self.check_row(row, out.len())?;
        self.row_into(kernel, row, out);
        Ok(())
    }

    /// Renders row `row` as linear colour into `out`.
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_rgb(&self, kernel: Kernel, row: u32, out: &mut [Rgb]) -> Result<(), Error> {
        self.check_row(row, out.len())?;
        self.row_into(kernel, row, out);
        Ok(())
    }

    /// Renders row `row` as pixels of any [`Pixel`] type toned by `map`,
    /// with no frame or row buffer of floats: brightness is produced in
    /// small chunks on the stack.
    ///
    /// Rows are toned by a map fixed in advance, which `bound`
    /// ([`Frame::bound_tone`]) is: `normalize` needs the brightness range
    /// of the whole frame. To stream a normalized image without a frame
    /// buffer, find its map first with [`Frame::normalize_tone`] (one extra
    /// pass).
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_pixels<P: Pixel>(
        &self,
        kernel: Kernel,
        row: u32,
        map: &ToneMap,
        out: &mut [P],
    ) -> Result<(), Error> {
        self.check_row(row, out.len())?;
        self.toned_row(kernel, row, out, map);
        Ok(())
    }

    /// Renders row `row` as 8-bit grey, `bound`-toned and linear (see
    /// [`Frame::render_row_pixels`]).
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_u8(&self, kernel: Kernel, row: u32, out: &mut [u8]) -> Result<(), Error> {
        self.render_row_pixels(kernel, row, &self.bound_tone(), out)
    }

    /// Renders row `row` as 16-bit grey, `bound`-toned and linear.
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_u16(&self, kernel: Kernel, row: u32, out: &mut [u16]) -> Result<(), Error> {
        self.render_row_pixels(kernel, row, &self.bound_tone(), out)
    }

    /// Renders row `row` as 8-bit RGB, `bound`-toned with `encoding`.
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_rgb8(
        &self,
        kernel: Kernel,
        row: u32,
        encoding: Encoding,
        out: &mut [[u8; 3]],
    ) -> Result<(), Error> {
        let map = self.bound_tone().with_encoding(encoding);
        self.render_row_pixels(kernel, row, &map, out)
    }

    /// Renders row `row` as RGB565 display words (red in the high bits),
    /// `bound`-toned with `encoding`: what a small colour display's
    /// controller takes.
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_rgb565(
        &self,
        kernel: Kernel,
        row: u32,
        encoding: Encoding,
        out: &mut [u16],
    ) -> Result<(), Error> {
        self.check_row(row, out.len())?;
        let map = self.bound_tone().with_encoding(encoding);
        // In three channels whatever the scene's: a grey scene's white
        // twin gives the same words, and a display firmware then carries
        // one kernel instead of two (2.3 KB of the minimal program's
        // Cortex-M4F flash; a grey scene's rows cost what its colour
        // twin's do).
        self.toned_with::<_, _, _, true>(
            kernel,
            row,
            out,
            move |b| Rgb565::from_grey(&map, b).0,
            #[inline(always)]
            move |c| Rgb565::from_rgb(&map, c).0,
        );
        Ok(())
    }

    /// Renders the whole frame as linear brightness, row-major.
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render(&self, kernel: Kernel, out: &mut [f32]) -> Result<(), Error> {
        self.check_frame(out.len())?;
        for (j, row) in out.chunks_exact_mut(self.pre().width as usize).enumerate() {
            self.row_into(kernel, j as u32, row);
        }
        Ok(())
    }

    /// Renders the whole frame as linear colour, row-major.
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render_rgb(&self, kernel: Kernel, out: &mut [Rgb]) -> Result<(), Error> {
        self.check_frame(out.len())?;
        for (j, row) in out.chunks_exact_mut(self.pre().width as usize).enumerate() {
            self.row_into(kernel, j as u32, row);
        }
        Ok(())
    }

    /// Renders the whole frame as pixels of any [`Pixel`] type, with tone
    /// `tone` and `encoding`.
    ///
    /// `normalize` needs the frame's brightness range before the first
    /// pixel can be written, and this call has no float buffer to keep it
    /// in, so it renders twice: once for the range, once for the pixels.
    /// Render to `f32` (or [`Rgb`]) and use [`ToneMap::normalize_frame`] to
    /// pay once.
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render_pixels<P: Pixel>(
        &self,
        kernel: Kernel,
        tone: Tone,
        encoding: Encoding,
        out: &mut [P],
    ) -> Result<(), Error> {
        self.check_frame(out.len())?;
        let map = match tone {
            Tone::Bound => self.bound_tone(),
            Tone::Normalize => self.normalize_tone(kernel),
        }
        .with_encoding(encoding);
        for (j, row) in out.chunks_exact_mut(self.pre().width as usize).enumerate() {
            self.toned_row(kernel, j as u32, row, &map);
        }
        Ok(())
    }

    /// Renders the whole frame as 8-bit grey with tone `tone`, linear (see
    /// [`Frame::render_pixels`] for `normalize`).
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render_u8(&self, kernel: Kernel, tone: Tone, out: &mut [u8]) -> Result<(), Error> {
        self.render_pixels(kernel, tone, Encoding::Linear, out)
    }

    /// Renders the whole frame as 16-bit grey with tone `tone`, linear.
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render_u16(&self, kernel: Kernel, tone: Tone, out: &mut [u16]) -> Result<(), Error> {
        self.render_pixels(kernel, tone, Encoding::Linear, out)
    }

    /// The `normalize` tone map of the frame (over every channel of a
    /// colour scene), found by rendering it once without storing it.
    pub fn normalize_tone(&self, kernel: Kernel) -> ToneMap {
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        let background = self.pre().background;
        let (bg_lo, bg_hi) = if self.pre().grey {
            (background.r, background.r)
        } else {
            (background.min_channel(), background.max_channel())
        };
        for j in 0..self.pre().height {
            self.for_each_chunk::<false>(kernel, j, |_, chunk| match chunk {
                Chunk::Background(_) => {
                    lo = lo.min(bg_lo);
                    hi = hi.max(bg_hi);
                }
                Chunk::Grey(values) => {
                    for &b in values {
                        lo = lo.min(b);
                        hi = hi.max(b);
                    }
                }
                Chunk::Rgb(values) => {
                    for &c in values {
                        lo = lo.min(c.min_channel());
                        hi = hi.max(c.max_channel());
                    }
                }
            });
        }
        ToneMap::normalize(lo, hi)
    }

    /// Fills `out` with row `row` in the output's own channels: directly
    /// when the scene has them, through a chunk of the scene's own kind
    /// otherwise.
    fn row_into<P: Output>(&self, kernel: Kernel, row: u32, out: &mut [P]) {
        if P::GREY == self.pre().grey {
            self.span(kernel, row, 0, out);
            return;
        }
        self.convert_row(kernel, row, out, P::from_grey, P::from_rgb);
    }

    fn toned_row<P: Pixel>(&self, kernel: Kernel, row: u32, out: &mut [P], map: &ToneMap) {
        let map = *map;
        if map.encoding() == Encoding::Linear {
            // The encoding a constant in the loop: the common linear map
            // takes no branch on it per pixel.
            let linear = move || map.with_encoding(Encoding::Linear);
            self.toned_with::<_, _, _, false>(
                kernel,
                row,
                out,
                move |b| P::from_grey(&linear(), b),
                move |c| P::from_rgb(&linear(), c),
            );
            return;
        }
        self.toned_with::<_, _, _, false>(
            kernel,
            row,
            out,
            move |b| P::from_grey(&map, b),
            move |c| P::from_rgb(&map, c),
        );
    }

    /// Fills `out` with row `row` toned by `grey` or `rgb` (whichever the
    /// scene's channels need; `rgb` alone with `THREE`).
    fn toned_with<T: Copy, G: Fn(f32) -> T + Copy, C: Fn(Rgb) -> T + Copy, const THREE: bool>(
        &self,
        kernel: Kernel,
        row: u32,
        out: &mut [T],
        grey: G,
        rgb: C,
    ) {
        // Runs of one value (the background above all, a flat shadow) are
        // common: a run is toned once. By bits, so a repeat gives exactly
        // what toning it again would.
        let (mut last_grey, mut last_rgb) = (Runs(None), Runs(None));
        let background = self.pre().background;
        let grey_scene = self.pre().grey;
        self.for_each_chunk::<THREE>(kernel, row, |x0, chunk| {
            // Copies, in registers: through the closure's captures, the
            // tone map was loaded again for every pixel, as each store to
            // `out` might have changed it.
            let (grey, rgb) = (grey, rgb);
            let out = &mut out[x0..];
            match chunk {
                Chunk::Grey(values) => last_grey.map(values, out, |b| b.to_bits(), |&b| grey(b)),
                Chunk::Rgb(values) => {
                    // Inlined into the loop: as a call it saved and restored
                    // the FP registers at every change of colour.
                    last_rgb.map(
                        values,
                        out,
                        RgbBits::of,
                        #[inline(always)]
                        |c| rgb(*c),
                    )
                }
                // One run: toned once (or not at all, after another).
                Chunk::Background(n) if grey_scene && !THREE => {
                    last_grey.fill(&background.r, &mut out[..n], |b| b.to_bits(), |&b| grey(b));
                }
                Chunk::Background(n) => {
                    last_rgb.fill(&background, &mut out[..n], RgbBits::of, |&c| rgb(c));
                }
            }
        });
    }

    /// Fills `out` with row `row` rendered in the scene's own channels,
    /// chunk by chunk, each value converted by `grey` or `rgb`.
    fn convert_row<T>(
        &self,
        kernel: Kernel,
        row: u32,
        out: &mut [T],
        mut grey: impl FnMut(f32) -> T,
        mut rgb: impl FnMut(Rgb) -> T,
    ) {
        self.for_each_chunk::<false>(kernel, row, |x0, chunk| {
            let out = &mut out[x0..];
            match chunk {
                Chunk::Grey(values) => {
                    for (o, &b) in out.iter_mut().zip(values) {
                        *o = grey(b);
                    }
                }
                Chunk::Rgb(values) => {
                    for (o, &c) in out.iter_mut().zip(values) {
                        *o = rgb(c);
                    }
                }
                Chunk::Background(n) => {
                    let (background, grey_scene) = (self.pre().background, self.pre().grey);
                    for o in &mut out[..n] {
                        *o = if grey_scene {
                            grey(background.r)
                        } else {
                            rgb(background)
                        };
                    }
                }
            }
        });
    }

    /// Renders row `row` in chunks of at most [`CHUNK`] pixels on the
    /// stack, in the scene's own channels, handing each to `f` with its
    /// first column.
    /// With `THREE`, in three channels whatever the scene's.
    fn for_each_chunk<const THREE: bool>(
        &self,
        kernel: Kernel,
        row: u32,
        mut f: impl FnMut(usize, Chunk<'_>),
    ) {
        let width = self.pre().width as usize;
        // One for the row's spans: the kernel keeps what they share.
        let state = &mut D::Row::default();
        if self.pre().grey && !THREE {
            let mut chunk = [0.0f32; CHUNK];
            for x0 in (0..width).step_by(CHUNK) {
                let values = &mut chunk[..CHUNK.min(width - x0)];
                f(
                    x0,
                    match self.data.span(kernel, state, row, x0 as u32, values) {
                        Span::Drawn => Chunk::Grey(values),
                        Span::Background => Chunk::Background(values.len()),
                    },
                );
            }
        } else {
            let mut chunk = [Rgb::default(); CHUNK];
            for x0 in (0..width).step_by(CHUNK) {
                let values = &mut chunk[..CHUNK.min(width - x0)];
                f(
                    x0,
                    match self.data.span(kernel, state, row, x0 as u32, values) {
                        Span::Drawn => Chunk::Rgb(values),
                        Span::Background => Chunk::Background(values.len()),
                    },
                );
            }
        }
    }

    /// Pixels `x0 .. x0 + out.len()` of row `row`: one ray per pixel, or
    /// the mean of the `n x n` samples.
    fn span<P: Paint>(&self, kernel: Kernel, row: u32, x0: u32, out: &mut [P]) {
        let state = &mut D::Row::default();
        if self.data.span(kernel, state, row, x0, out) == Span::Background {
            P::fill(out, P::background(self.pre()));
        }
    }

    fn check_row(&self, row: u32, len: usize) -> Result<(), Error> {
        if row >= self.pre().height {
            return Err(Error::RowOutOfRange {
                row,
                height: self.pre().height,
            });
        }
        if len != self.pre().width as usize {
            return Err(Error::BufferSize {
                expected: self.pre().width as usize,
                actual: len,
            });
        }
        Ok(())
    }

    fn check_frame(&self, len: usize) -> Result<(), Error> {
        if len == self.pixel_count() {
            Ok(())
        } else {
            Err(Error::BufferSize {
                expected: self.pixel_count(),
                actual: len,
            })
        }
    }
}

/// Pixels of brightness kept on the stack while toning a row: a multiple of
/// the SIMD width, small enough for a Cortex-M0's stack.
const CHUNK: usize = 64;

/// A chunk of a row in the scene's own channels.
enum Chunk<'a> {
    Grey(&'a [f32]),
    Rgb(&'a [Rgb]),
    /// This many pixels of the background (of either kind of scene): no
    /// sphere can be seen there, so none was rendered.
    Background(usize),
}

/// Linear outputs: brightness in one channel or three.
trait Output: Paint {
    const GREY: bool;
    fn from_grey(b: f32) -> Self;
    fn from_rgb(c: Rgb) -> Self;
}

impl Output for f32 {
    const GREY: bool = true;
    fn from_grey(b: f32) -> Self {
        b
    }
    fn from_rgb(c: Rgb) -> Self {
        c.luminance()
    }
}

impl Output for Rgb {
    const GREY: bool = false;
    fn from_grey(b: f32) -> Self {
        Rgb::grey(b)
    }
    fn from_rgb(c: Rgb) -> Self {
        c
    }
}

/// A colour's bits, compared as one (a tuple's or an array's `==`
/// compares channel by channel, or calls `memcmp`).
#[derive(Clone, Copy)]
struct RgbBits([u32; 3]);

impl RgbBits {
    #[inline(always)]
    fn of(c: &Rgb) -> Self {
        Self([c.r.to_bits(), c.g.to_bits(), c.b.to_bits()])
    }
}

impl PartialEq for RgbBits {
    #[inline(always)]
    fn eq(&self, o: &Self) -> bool {
        let ([a, b, c], [x, y, z]) = (self.0, o.0);
        (a ^ x) | (b ^ y) | (c ^ z) == 0
    }
}

/// The last input's key and value in a row converted run by run: a value
/// is converted once per run of inputs with equal keys.
struct Runs<K, T>(Option<(K, T)>);

impl<K: PartialEq + Copy, T: Copy> Runs<K, T> {
    /// Converts `values` into `out` with `f`, calling it only where the key
    /// changes (from the last chunk's last value on). The key and value
    /// are locals in the loop, so they stay in registers (held in `self`,
    /// a closure's capture, they went through memory at every pixel).
    #[inline(always)]
    fn map<V: Copy>(
        &mut self,
        values: &[V],
        out: &mut [T],
        key: impl Fn(&V) -> K,
        f: impl Fn(&V) -> T,
    ) {
        let Some(first) = values.first() else {
            return;
        };
        let (mut k, mut v) = self.0.unwrap_or_else(|| (key(first), f(first)));
        // `f` takes the input where it lies: by value, an `Rgb` was copied
        // to the stack at every pixel for the call that rarely comes.
        for (o, x) in out.iter_mut().zip(values) {
            let kx = key(x);
            if kx != k {
                (k, v) = (kx, f(x));
            }
            *o = v;
        }
        self.0 = Some((k, v));
    }

    /// Fills `out` with `x` converted by `f`: one run.
    #[inline(always)]
    fn fill<V>(&mut self, x: &V, out: &mut [T], key: impl Fn(&V) -> K, f: impl Fn(&V) -> T) {
        let kx = key(x);
        let v = match self.0 {
            Some((k, v)) if k == kx => v,
            _ => f(x),
        };
        out.fill(v);
        self.0 = Some((kx, v));
    }
}

/// The grey brightness of colour `c`: itself in a grey scene.
fn grey_of(grey: bool, c: Rgb) -> f32 {
    if grey { c.r } else { c.luminance() }
}
