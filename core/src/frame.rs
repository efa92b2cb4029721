//! A scene prepared for rendering: everything the inner loops need,
//! computed once per frame, and the render calls that fill caller buffers.

use glam::{DVec3, Mat3, Vec3};
use heapless::Vec;

use crate::kernel::simd::light_bins::LightBins;
use crate::kernel::simd::screen_bins::{ScreenBins, View};
use crate::tone::{Tone, ToneMap};
use crate::{Error, Kernel, Scene, kernel};

/// Which intersection of a ray with a sphere is shaded.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum HitMode {
    /// The nearest intersection in front of the eye (the correct model).
    #[default]
    Near,
    /// The far intersection `t1`, shaded with the outward normal and no
    /// inside rule: the report's method, kept for comparison.
    Far,
}

/// One sphere as the kernels see it, in the frame's eye-relative, scaled
/// coordinates.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Prepared {
    /// `(E - C) / scale`.
    pub oc: Vec3,
    /// `oc.oc - r^2`, computed in f64 before rounding.
    pub c: f32,
    /// `r^2`.
    pub r2: f32,
    /// Shadow rays starting this close to the sphere's surface, in
    /// `c = |P - C|^2 - r^2`, start on it (see [`ON_SURFACE`]).
    pub surface_tol: f32,
    /// `1 / r`.
    pub inv_r: f32,
    /// Albedo `a`.
    pub albedo: f32,
    /// Specular proportion `s`.
    pub specular: f32,
    /// Shininess `n`.
    pub shininess: f32,
}

/// How close to a sphere's surface, relative to `r (1 + r)` in `c`, a
/// shadow ray's start counts as on it.
///
/// A point hit on one sphere is rounded by a few `f32` ulps of its
/// distance from the eye (below 1 in frame units), so for any other sphere
/// whose surface passes through it `c = |P - C|^2 - r^2` comes out as
/// noise of about `1e-6 r (1 + r)` around 0 instead of 0. Deciding "blocked"
/// on the sign of that noise speckles the shadows of touching and
/// coincident spheres. Within this band the ray is taken to start on the
/// surface (`c = 0`), where MODEL.md's rule reduces to "blocked if it heads
/// inside" (`b < 0`). The band is a distance of at most `4e-6` from the
/// surface, inside the light bins' slack.
pub(crate) const ON_SURFACE: f64 = 4e-6;

/// Spheres smaller than this, relative to the scene's extent, are not drawn:
/// the kernels form `r^2`, `c = |oc|^2 - r^2` and `a2 * c` (with `a2` down
/// to about `2^-42` for the narrowest retina), and below `2^-40` these
/// underflow `f32`, so that a sphere next to the eye would be "hit" by rays
/// that miss it (`c` rounded to 0).
const MIN_RELATIVE_RADIUS: f64 = 1.0 / (1u64 << 40) as f64;

/// A validated scene prepared for one camera position.
///
/// Building one checks the scene ([`Scene::validate`]) and precomputes what
/// the kernels need per frame: the camera rotation, the unit light vector,
/// eye-relative sphere centres, `r^2`, `1/r` and the tone's white. After
/// [`Frame::new`] succeeds, no render call panics; they return an error only
/// for a buffer of the wrong length or a row outside the image.
///
/// Internally the scene is translated to put the eye at the origin and
/// scaled by a power of two so that it fits in the unit ball: the model is
/// invariant under both, the power of two makes the scaling exact, and it
/// keeps every `f32` product far from overflow whatever the scene's units.
#[derive(Clone, Debug)]
pub struct Frame<const N: usize> {
    pub(crate) width: u32,
    pub(crate) height: u32,
    /// Columns of the camera rotation.
    pub(crate) rotation: Mat3,
    /// Retina points are scaled by this (a power of two) before rotation.
    pub(crate) retina_scale: f32,
    /// `f * retina_scale`.
    pub(crate) focal: f32,
    pub(crate) hit: HitMode,
    /// Unit vector toward the light.
    pub(crate) light: Vec3,
    /// `A`: the background.
    pub(crate) background: f32,
    /// `k * A`: a shadowed surface point.
    pub(crate) floor: f32,
    pub(crate) white: f32,
    /// The spheres in scene order (the too-small ones left out).
    pub(crate) spheres: Vec<Prepared, N>,
    /// For the SIMD kernel: which spheres each pixel's ray may hit.
    pub(crate) screen: ScreenBins<N>,
    /// For the SIMD kernel: which spheres a shadow ray may meet.
    pub(crate) shadow: LightBins<N>,
}

impl<const N: usize> Frame<N> {
    /// Checks `scene` and prepares it for rendering with hit mode `hit`.
    ///
    /// # Errors
    /// The first invalid field of the scene (see [`Scene::validate`]).
    pub fn new(scene: &Scene<N>, hit: HitMode) -> Result<Self, Error> {
        scene.validate()?;
        let cam = &scene.camera;
        let eye = cam.eye.as_dvec3();

        // Scene extent seen from the eye, rounded up to a power of two.
        let extent = scene
            .spheres
            .iter()
            .map(|s| (s.center.as_dvec3() - eye).length() + f64::from(s.radius))
            .fold(f64::MIN_POSITIVE, f64::max);
        let inv_scale = 1.0 / pow2_at_least(extent);

        let mut spheres = Vec::new();
        for s in &scene.spheres {
            let oc: DVec3 = (eye - s.center.as_dvec3()) * inv_scale;
            let r = f64::from(s.radius) * inv_scale;
            if r < MIN_RELATIVE_RADIUS {
                continue;
            }
            let prepared = Prepared {
                oc: oc.as_vec3(),
                c: (oc.length_squared() - r * r) as f32,
                r2: (r * r) as f32,
                surface_tol: (ON_SURFACE * r * (1.0 + r)) as f32,
                inv_r: (1.0 / r) as f32,
                albedo: s.material.albedo,
                specular: s.material.specular,
                shininess: s.material.shininess,
            };
            // Cannot fail: it has the scene's capacity.
            let _ = spheres.push(prepared);
        }

        // The retina: scale q so its largest component is at most 1. A
        // focal length far below the image size would underflow the centre
        // ray's z, so f is held at 1e-6 of the half-size (a 179.9999 degree
        // view; the difference is below f32's resolution of a direction).
        let half = f64::from(cam.width.max(cam.height)) / 2.0;
        let f = f64::from(cam.focal_length).max(half * 1e-6);
        let retina_scale = 1.0 / pow2_at_least(f.max(half));

        let light = scene.light.as_dvec3();
        let light = (light / light.length()).as_vec3();

        let rotation = cam.rotation();
        let focal = (f * retina_scale) as f32;
        let view = View {
            cols: [rotation.x_axis, rotation.y_axis, rotation.z_axis]
                .map(|c| c.as_dvec3().to_array()),
            // Exact: the scale is a power of two.
            focal: f64::from(focal) / retina_scale,
            width: cam.width,
            height: cam.height,
        };
        let screen = ScreenBins::new(&spheres, &view);
        let shadow = LightBins::new(&spheres, light);

        Ok(Self {
            width: cam.width,
            height: cam.height,
            rotation,
            retina_scale: retina_scale as f32,
            focal,
            hit,
            light,
            background: scene.ambient.ambient,
            floor: scene.ambient.surface_ambient * scene.ambient.ambient,
            white: scene.white(),
            spheres,
            screen,
            shadow,
        })
    }

    /// Image width in pixels.
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Image height in pixels.
    pub fn height(&self) -> u32 {
        self.height
    }

    /// Number of pixels.
    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }

    /// The hit mode this frame renders with.
    pub fn hit_mode(&self) -> HitMode {
        self.hit
    }

    /// The brightest value the scene can produce (the `bound` tone's white).
    pub fn white(&self) -> f32 {
        self.white
    }

    /// The background brightness `A`.
    pub fn background(&self) -> f32 {
        self.background
    }

    /// The `bound` tone map of this frame.
    pub fn bound_tone(&self) -> ToneMap {
        ToneMap::bound(self.white)
    }

    /// The world-space direction of the ray through pixel `(i, j)`, in the
    /// frame's scaled units (`R q * retina_scale`).
    #[inline]
    pub(crate) fn ray(&self, i: u32, j: u32) -> Vec3 {
        let q = Vec3::new(
            (i as f32 + 0.5 - self.width as f32 / 2.0) * self.retina_scale,
            (j as f32 + 0.5 - self.height as f32 / 2.0) * self.retina_scale,
            self.focal,
        );
        self.rotation * q
    }

    /// Renders row `row` as linear brightness into `out` (one value per
    /// column): the bounded unit of work for streaming to a display.
    ///
    /// # Errors
    /// [`Error::RowOutOfRange`] or [`Error::BufferSize`] (`out.len()` must
    /// be the width).
    pub fn render_row(&self, kernel: Kernel, row: u32, out: &mut [f32]) -> Result<(), Error> {
        self.check_row(row, out.len())?;
        kernel::render_span(kernel, self, row, 0, out);
        Ok(())
    }

    /// Renders row `row` as 8-bit `bound`-toned pixels, with no frame or
    /// row buffer of floats: brightness is produced in small chunks on the
    /// stack.
    ///
    /// Rows are toned with `bound`, the one tone a single row determines:
    /// `normalize` needs the brightness range of the whole frame, so it has
    /// no row call. To stream a normalized image without a frame buffer,
    /// find its map first with [`Frame::normalize_tone`] (one extra pass),
    /// then tone each row of [`Frame::render_row`] with [`ToneMap::map_u8`].
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_u8(&self, kernel: Kernel, row: u32, out: &mut [u8]) -> Result<(), Error> {
        self.check_row(row, out.len())?;
        self.toned_row(kernel, row, out, self.bound_tone(), ToneMap::to_u8);
        Ok(())
    }

    /// Renders row `row` as 16-bit `bound`-toned pixels.
    ///
    /// # Errors
    /// As [`Frame::render_row`].
    pub fn render_row_u16(&self, kernel: Kernel, row: u32, out: &mut [u16]) -> Result<(), Error> {
        self.check_row(row, out.len())?;
        self.toned_row(kernel, row, out, self.bound_tone(), ToneMap::to_u16);
        Ok(())
    }

    /// Renders the whole frame as linear brightness, row-major.
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render(&self, kernel: Kernel, out: &mut [f32]) -> Result<(), Error> {
        self.check_frame(out.len())?;
        for (j, row) in out.chunks_exact_mut(self.width as usize).enumerate() {
            kernel::render_span(kernel, self, j as u32, 0, row);
        }
        Ok(())
    }

    /// Renders the whole frame as 8-bit pixels with tone `tone`.
    ///
    /// `normalize` needs the frame's brightness range before the first
    /// pixel can be written, and this call has no float buffer to keep it
    /// in, so it renders twice: once for the range, once for the pixels.
    /// Render to `f32` and use [`ToneMap::normalize_frame`] to pay once.
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render_u8(&self, kernel: Kernel, tone: Tone, out: &mut [u8]) -> Result<(), Error> {
        self.toned_frame(kernel, tone, out, ToneMap::to_u8)
    }

    /// Renders the whole frame as 16-bit pixels with tone `tone` (see
    /// [`Frame::render_u8`] for `normalize`).
    ///
    /// # Errors
    /// [`Error::BufferSize`] unless `out.len()` is `width * height`.
    pub fn render_u16(&self, kernel: Kernel, tone: Tone, out: &mut [u16]) -> Result<(), Error> {
        self.toned_frame(kernel, tone, out, ToneMap::to_u16)
    }

    /// The `normalize` tone map of the frame, found by rendering it once
    /// without storing it.
    pub fn normalize_tone(&self, kernel: Kernel) -> ToneMap {
        let mut chunk = [0.0f32; CHUNK];
        let (mut lo, mut hi) = (f32::INFINITY, f32::NEG_INFINITY);
        for j in 0..self.height {
            self.for_each_chunk(kernel, j, &mut chunk, |_, values| {
                for &b in values.iter() {
                    lo = lo.min(b);
                    hi = hi.max(b);
                }
            });
        }
        ToneMap::normalize(lo, hi)
    }

    fn toned_frame<P>(
        &self,
        kernel: Kernel,
        tone: Tone,
        out: &mut [P],
        to_pixel: fn(&ToneMap, f32) -> P,
    ) -> Result<(), Error> {
        self.check_frame(out.len())?;
        let map = match tone {
            Tone::Bound => self.bound_tone(),
            Tone::Normalize => self.normalize_tone(kernel),
        };
        for (j, row) in out.chunks_exact_mut(self.width as usize).enumerate() {
            self.toned_row(kernel, j as u32, row, map, to_pixel);
        }
        Ok(())
    }

    fn toned_row<P>(
        &self,
        kernel: Kernel,
        row: u32,
        out: &mut [P],
        map: ToneMap,
        to_pixel: fn(&ToneMap, f32) -> P,
    ) {
        let mut chunk = [0.0f32; CHUNK];
        self.for_each_chunk(kernel, row, &mut chunk, |x0, values| {
            for (o, &b) in out[x0..x0 + values.len()].iter_mut().zip(values) {
                *o = to_pixel(&map, b);
            }
        });
    }

    /// Renders row `row` in chunks of at most [`CHUNK`] pixels into
    /// `chunk`, handing each to `f` with its first column.
    fn for_each_chunk(
        &self,
        kernel: Kernel,
        row: u32,
        chunk: &mut [f32; CHUNK],
        mut f: impl FnMut(usize, &[f32]),
    ) {
        let width = self.width as usize;
        let mut x0 = 0;
        while x0 < width {
            let n = CHUNK.min(width - x0);
            let values = &mut chunk[..n];
            kernel::render_span(kernel, self, row, x0 as u32, values);
            f(x0, values);
            x0 += n;
        }
    }

    fn check_row(&self, row: u32, len: usize) -> Result<(), Error> {
        if row >= self.height {
            return Err(Error::RowOutOfRange {
                row,
                height: self.height,
            });
        }
        if len != self.width as usize {
            return Err(Error::BufferSize {
                expected: self.width as usize,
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

/// The smallest power of two `>= x` (for `x > 0`), as an `f64`.
fn pow2_at_least(x: f64) -> f64 {
    let (mantissa, exp) = libm::frexp(x);
    // x = mantissa * 2^exp with mantissa in [0.5, 1); exactly 0.5 is 2^(exp-1).
    if mantissa == 0.5 {
        libm::ldexp(1.0, exp - 1)
    } else {
        libm::ldexp(1.0, exp)
    }
}
