//! The report's semi-gloss shading equation, in colour, for one or eight
//! surface points, and how a shaded point becomes brightness.
//!
//! Shading stops at a [`Surface`]: which lanes hit, which are lit, and the
//! two reflectance terms `s Cgl^n` and `(1 - s) m.l`. Painting then forms
//! each channel `x` of a hit pixel:
//!
//! ```text
//! lit:      B_x = c_x k A + a min(s spec + c_x (1 - s) m.l, 1)
//! shadowed: B_x = c_x k A
//! ```
//!
//! which is the model's `c_x (k A + a (1 - s) m.l) + a s spec` with the
//! reflectance clamp of the grey equation kept (it only absorbs rounding).
//! With `c_x = 1` each step is the grey equation's own, so a grey scene
//! painted in one channel equals its white-coloured twin in each of three,
//! bit for bit.

use crate::Rgb;
use crate::kernel::lanes::{Real, V3};
use crate::kernel::ray::Sample;
use crate::prepared::{Ball, Balls, Prepared};

/// The quantities at surface points that the shading equation needs,
/// all dot products of unit vectors: `m` the outward normal, `v` toward
/// the eye, `l` toward the light.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Geometry<R> {
    /// `m . l`
    pub ml: R,
    /// `m . v`
    pub mv: R,
    /// `v . l`
    pub vl: R,
}

/// The material of the sphere each lane sees.
#[derive(Clone, Copy)]
pub(crate) struct Lanes<R> {
    pub albedo: R,
    pub specular: R,
    pub shininess: R,
    /// One shininess for every lane, when every lane sees one sphere.
    pub uniform_shininess: Option<f32>,
}

impl<R: Real> Lanes<R> {
    /// One sphere in every lane: the common case inside a sphere's image.
    #[inline]
    pub fn splat(b: &Ball) -> Self {
        Self {
            albedo: R::splat(b.albedo),
            specular: R::splat(b.specular),
            shininess: R::splat(b.shininess),
            uniform_shininess: Some(b.shininess),
        }
    }

    /// `a` in the lanes of `m`, `b` elsewhere.
    #[inline]
    pub fn select(m: R::Mask, a: Self, b: Self) -> Self {
        Self {
            albedo: R::select(m, a.albedo, b.albedo),
            specular: R::select(m, a.specular, b.specular),
            shininess: R::select(m, a.shininess, b.shininess),
            uniform_shininess: None,
        }
    }

    /// Lane `k` from sphere `index[k]`.
    #[inline]
    pub fn gather(balls: &[Ball], index: R::Index) -> Self {
        let at = |k: usize| &balls[R::index_lane(index, k)];
        Self {
            albedo: R::from_fn(|k| at(k).albedo),
            specular: R::from_fn(|k| at(k).specular),
            shininess: R::from_fn(|k| at(k).shininess),
            uniform_shininess: None,
        }
    }
}

/// Shaded surface points, per lane: what painting needs.
#[derive(Clone, Copy)]
pub(crate) struct Surface<R: Real> {
    /// Lanes whose ray hit a sphere.
    pub hit: R::Mask,
    /// Hit lanes that are lit (facing the light, seen from outside,
    /// nothing in the way).
    pub lit: R::Mask,
    /// The sphere each lane sees (any sphere where nothing is hit).
    pub index: R::Index,
    /// Whether every lane sees the sphere `index` holds in its first lane.
    pub uniform: bool,
    /// Whether any lane is lit (else `gloss` and `diffuse` are unset).
    pub any_lit: bool,
    /// Albedo `a` per lane.
    pub albedo: R,
    /// `s Cgl^n` (0 where `Cgl <= 0`), where lit.
    pub gloss: R,
    /// `(1 - s) m.l`, where lit.
    pub diffuse: R,
}

impl<R: Real> Surface<R> {
    /// Rays that hit nothing.
    #[inline]
    pub fn miss() -> Self {
        let zero = R::splat(0.0);
        let none = zero.lt(zero);
        Self {
            hit: none,
            lit: none,
            index: R::splat_index(0),
            uniform: true,
            any_lit: false,
            albedo: zero,
            gloss: zero,
            diffuse: zero,
        }
    }
}

/// The two reflectance terms of lit points, `(s Cgl^n, (1 - s) m.l)`.
///
/// `Cgl = R.v` is at most 1 in exact arithmetic; the clamp keeps `Cgl^n`
/// from blowing up on rounding for a huge `n`.
#[inline]
pub(crate) fn reflectance<R: Real>(g: Geometry<R>, lit: R::Mask, m: &Lanes<R>) -> (R, R) {
    let zero = R::splat(0.0);
    let one = R::splat(1.0);
    let cgl = R::splat(2.0) * g.ml * g.mv - g.vl;
    let glossy = lit & cgl.gt(zero) & m.specular.gt(zero);
    let spec = if R::none(glossy) {
        zero
    } else {
        let x = cgl.min(one);
        let x_n = match m.uniform_shininess {
            Some(n) => x.pow_uniform(n),
            None => x.pow(m.shininess),
        };
        R::select(glossy, x_n, zero)
    };
    (m.specular * spec, (one - m.specular) * g.ml)
}

/// Something a kernel writes per pixel: brightness in one channel (`f32`,
/// for grey scenes) or three ([`Rgb`]). A kernel paints a lane group into
/// [`Paint::Lanes`], adds up the samples of a pixel there, then stores.
pub(crate) trait Paint: Copy + Default {
    /// One lane group of pixel values.
    type Lanes<R: Real>: Copy;
    /// The pixels of shaded points `s`.
    fn paint<R: Real, B: Balls>(pre: &Prepared<B>, s: &Surface<R>) -> Self::Lanes<R>;
    /// Zero in every lane and channel.
    fn zero<R: Real>() -> Self::Lanes<R>;
    /// The background in every lane.
    fn background_lanes<R: Real, B: Balls>(pre: &Prepared<B>) -> Self::Lanes<R>;
    /// The pixel of a ray that hits nothing.
    fn background<B>(pre: &Prepared<B>) -> Self;
    /// `a + (b - c)`, channel by channel.
    fn add_offset<R: Real>(
        a: Self::Lanes<R>,
        b: Self::Lanes<R>,
        c: Self::Lanes<R>,
    ) -> Self::Lanes<R>;
    /// `max(a + k d, 0)`, channel by channel: a sample mean (see
    /// [`Samples::mean`]).
    fn mul_add<R: Real>(d: Self::Lanes<R>, k: f32, a: Self::Lanes<R>) -> Self::Lanes<R>;
    /// Stores the first `out.len()` (at most `R::LANES`) lanes.
    fn store<R: Real>(v: Self::Lanes<R>, out: &mut [Self]);
    /// Fills `out` with `v`.
    #[inline]
    fn fill(out: &mut [Self], v: Self) {
        out.fill(v);
    }
}

/// One channel of colour `c` (per lane) over background `bg`, with
/// `diffuse` zero where a lane is not lit (where `gloss` is zero too):
/// there `lit` adds `a * 0` to the ambient term, exactly, and only the
/// miss needs a select, none at all when every lane hits.
#[inline]
fn channel<R: Real>(s: &Surface<R>, diffuse: R, every_hit: bool, floor: R, c: R, bg: f32) -> R {
    let one = R::splat(1.0);
    let lit = c * floor + s.albedo * (s.gloss + c * diffuse).min(one);
    if every_hit {
        lit
    } else {
        R::select(s.hit, lit, R::splat(bg))
    }
}

/// The colours of the spheres the lanes of `s` see, channel by channel:
/// a splat per sphere blended into its lanes (a group sees one or two
/// spheres far more often than eight), not a load per lane and channel.
#[inline]
fn lane_colors<R: Real>(balls: &[Ball], s: &Surface<R>) -> [R; 3] {
    let first = R::index_lane(s.index, 0);
    let mut color = balls[first].color.to_array().map(R::splat);
    if s.uniform {
        return color;
    }
    let mut left = R::index_ne(s.index, R::splat_index(first));
    // At most one pass per lane: each takes at least one lane off `left`.
    for _ in 1..R::LANES {
        if R::none(left) {
            break;
        }
        let next = R::first_index(s.index, left);
        let lanes = !R::index_ne(s.index, R::splat_index(next));
        let c = balls[next].color.to_array();
        color = core::array::from_fn(|k| R::select(lanes, R::splat(c[k]), color[k]));
        left = left & !lanes;
    }
    color
}

impl Paint for f32 {
    type Lanes<R: Real> = R;

    #[inline]
    fn paint<R: Real, B: Balls>(pre: &Prepared<B>, s: &Surface<R>) -> R {
        let floor = R::splat(pre.floor);
        let background = R::splat(pre.background.r);
        if !s.any_lit {
            return R::select(s.hit, floor, background);
        }
        // `channel` with c = 1, whose multiplications by 1 are exact.
        let one = R::splat(1.0);
        let lit = floor + s.albedo * (s.gloss + s.diffuse).min(one);
        R::select(s.hit, R::select(s.lit, lit, floor), background)
    }

    #[inline]
    fn zero<R: Real>() -> R {
        R::splat(0.0)
    }

    #[inline]
    fn background_lanes<R: Real, B: Balls>(pre: &Prepared<B>) -> R {
        R::splat(pre.background.r)
    }

    fn background<B>(pre: &Prepared<B>) -> f32 {
        pre.background.r
    }

    #[inline]
    fn add_offset<R: Real>(a: R, b: R, c: R) -> R {
        a + (b - c)
    }

    #[inline]
    fn mul_add<R: Real>(d: R, k: f32, a: R) -> R {
        (a + d * R::splat(k)).max(R::splat(0.0))
    }

    #[inline]
    fn store<R: Real>(v: R, out: &mut [f32]) {
        v.store(out);
    }
}

impl Paint for Rgb {
    type Lanes<R: Real> = [R; 3];

    #[inline(always)]
    fn paint<R: Real, B: Balls>(pre: &Prepared<B>, s: &Surface<R>) -> [R; 3] {
        // Misses and points in shadow, as `channel` paints them with no
        // lane lit: the background, or the colour times the ambient.
        if R::none(s.hit) {
            return Self::background_lanes(pre);
        }
        let [r, g, b] = lane_colors(&pre.spheres[..], s);
        let floor = R::splat(pre.floor);
        let bg = pre.background;
        if !s.any_lit {
            let dim = |c: R, bg: f32| R::select(s.hit, c * floor, R::splat(bg));
            return [dim(r, bg.r), dim(g, bg.g), dim(b, bg.b)];
        }
        let diffuse = R::select(s.lit, s.diffuse, R::splat(0.0));
        let every_hit = R::none(!s.hit);
        [
            channel(s, diffuse, every_hit, floor, r, bg.r),
            channel(s, diffuse, every_hit, floor, g, bg.g),
            channel(s, diffuse, every_hit, floor, b, bg.b),
        ]
    }

    #[inline]
    fn zero<R: Real>() -> [R; 3] {
        [R::splat(0.0); 3]
    }

    #[inline]
    fn background_lanes<R: Real, B: Balls>(pre: &Prepared<B>) -> [R; 3] {
        pre.background.to_array().map(R::splat)
    }

    fn background<B>(pre: &Prepared<B>) -> Rgb {
        pre.background
    }

    #[inline]
    fn add_offset<R: Real>(a: [R; 3], b: [R; 3], c: [R; 3]) -> [R; 3] {
        [
            a[0] + (b[0] - c[0]),
            a[1] + (b[1] - c[1]),
            a[2] + (b[2] - c[2]),
        ]
    }

    #[inline]
    fn mul_add<R: Real>(d: [R; 3], k: f32, a: [R; 3]) -> [R; 3] {
        let (k, zero) = (R::splat(k), R::splat(0.0));
        [
            (a[0] + d[0] * k).max(zero),
            (a[1] + d[1] * k).max(zero),
            (a[2] + d[2] * k).max(zero),
        ]
    }

    #[inline]
    fn store<R: Real>([r, g, b]: [R; 3], out: &mut [Rgb]) {
        R::store_rgb(r, g, b, out);
    }

    #[inline]
    fn fill(out: &mut [Rgb], v: Rgb) {
        if !crate::kernel::VECTOR_REGISTERS {
            // Without vector stores the blocks below are a memcpy call per
            // eight pixels; three stores a pixel are cheaper. As words in
            // locals: `out.fill(v)` read `v` back from the stack for every
            // pixel.
            let words: &mut [[u32; 3]] = bytemuck::cast_slice_mut(out);
            let v = v.to_array().map(f32::to_bits);
            for w in words {
                *w = v;
            }
            return;
        }
        fill_blocks(bytemuck::cast_slice_mut(out), v);
    }
}

/// Fills the channels `flat` with colour `v`, 24 at a time (eight
/// colours): three vector stores, not three scalar ones per pixel. Not
/// inlined: inside a kernel's span LLVM split each block into 24 scalar
/// stores (perf: a third of a mostly-background colour frame).
#[inline(never)]
fn fill_blocks(flat: &mut [f32], v: Rgb) {
    let block: [f32; 24] = core::array::from_fn(|k| v.to_array()[k % 3]);
    let mut blocks = flat.chunks_exact_mut(24);
    for b in &mut blocks {
        b.copy_from_slice(&block);
    }
    for (k, x) in blocks.into_remainder().iter_mut().enumerate() {
        *x = block[k];
    }
}

/// The samples of a pixel: `n x n` positions, and how their values are
/// averaged. The sum runs over the differences from the background, so a
/// pixel whose samples all miss is the background exactly, whatever `n`.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Samples {
    n: u32,
    inv: f32,
}

impl Samples {
    pub fn new(n: u32) -> Self {
        Self {
            n,
            inv: 1.0 / (n * n) as f32,
        }
    }

    /// Whether a pixel is one ray (`n = 1`).
    #[inline]
    pub fn single(self) -> bool {
        self.n == 1
    }

    /// The positions, `v` then `u`.
    pub fn positions(self) -> impl Iterator<Item = Sample> {
        let n = self.n;
        (0..n).flat_map(move |v| (0..n).map(move |u| Sample::grid(u, v, n)))
    }

    /// Adds the value `v` of sample `k` to `acc`: with one sample, `acc`
    /// becomes `v`; else `acc` is the sum of `v - bg` (started at 0 by the
    /// first sample).
    #[inline]
    pub fn add<P: Paint, R: Real>(
        self,
        k: usize,
        acc: P::Lanes<R>,
        v: P::Lanes<R>,
        bg: P::Lanes<R>,
    ) -> P::Lanes<R> {
        if self.n == 1 {
            v
        } else {
            let from = if k == 0 { P::zero() } else { acc };
            P::add_offset(from, v, bg)
        }
    }

    /// The pixel from the sum of [`Samples::add`]: `bg + sum / n^2`, and
    /// never below 0. The offsets from the background keep a pixel that
    /// every sample misses exactly at the background, but where every
    /// sample is 0 (a black channel, no ambient) the rounding of `bg` in
    /// `sum` and in `1 / n^2` left a few `eps bg` below 0, which MODEL.md's
    /// brightness never is.
    #[inline]
    pub fn mean<P: Paint, R: Real>(self, acc: P::Lanes<R>, bg: P::Lanes<R>) -> P::Lanes<R> {
        if self.n == 1 {
            acc
        } else {
            P::mul_add(acc, self.inv, bg)
        }
    }
}

/// The unit vector toward the eye from points seen along `q`.
#[inline]
pub(crate) fn toward_eye<R: Real>(q: V3<R>, a2: R) -> V3<R> {
    -q * (R::splat(1.0) / a2.sqrt())
}
