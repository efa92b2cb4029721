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
use crate::prepared::{Ball, Prepared};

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
/// for grey scenes) or three ([`Rgb`]).
pub(crate) trait Paint: Copy + Default {
    /// Paints the `out.len()` (at most `R::LANES`) first lanes of `s`.
    fn paint<R: Real>(pre: &Prepared<'_>, s: &Surface<R>, out: &mut [Self]);
    /// The pixel of a ray that hits nothing.
    fn background(pre: &Prepared<'_>) -> Self;
    /// `self += o`, channel by channel.
    fn add(&mut self, o: Self);
    /// `self *= k`, channel by channel.
    fn scale(&mut self, k: f32);
}

/// One channel of colour `c` (per lane) over background `bg`.
#[inline]
fn channel<R: Real>(s: &Surface<R>, floor: R, c: R, bg: f32) -> R {
    let one = R::splat(1.0);
    let ambient = c * floor;
    let lit = ambient + s.albedo * (s.gloss + c * s.diffuse).min(one);
    R::select(s.hit, R::select(s.lit, lit, ambient), R::splat(bg))
}

impl Paint for f32 {
    #[inline]
    fn paint<R: Real>(pre: &Prepared<'_>, s: &Surface<R>, out: &mut [f32]) {
        // `channel` with c = 1, whose multiplications by 1 are exact.
        let one = R::splat(1.0);
        let floor = R::splat(pre.floor);
        let lit = floor + s.albedo * (s.gloss + s.diffuse).min(one);
        let b = R::select(
            s.hit,
            R::select(s.lit, lit, floor),
            R::splat(pre.background.r),
        );
        b.store(out);
    }

    fn background(pre: &Prepared<'_>) -> f32 {
        pre.background.r
    }

    #[inline]
    fn add(&mut self, o: f32) {
        *self += o;
    }

    #[inline]
    fn scale(&mut self, k: f32) {
        *self *= k;
    }
}

impl Paint for Rgb {
    #[inline]
    fn paint<R: Real>(pre: &Prepared<'_>, s: &Surface<R>, out: &mut [Rgb]) {
        let balls = &pre.spheres;
        let color = |pick: fn(&Rgb) -> f32| {
            if s.uniform {
                R::splat(pick(&balls[R::index_lane(s.index, 0)].color))
            } else {
                R::from_fn(|k| pick(&balls[R::index_lane(s.index, k)].color))
            }
        };
        let floor = R::splat(pre.floor);
        let bg = pre.background;
        let r = channel(s, floor, color(|c| c.r), bg.r);
        let g = channel(s, floor, color(|c| c.g), bg.g);
        let b = channel(s, floor, color(|c| c.b), bg.b);
        for (k, o) in out.iter_mut().enumerate() {
            *o = Rgb::new(r.lane(k), g.lane(k), b.lane(k));
        }
    }

    fn background(pre: &Prepared<'_>) -> Rgb {
        pre.background
    }

    #[inline]
    fn add(&mut self, o: Rgb) {
        self.r += o.r;
        self.g += o.g;
        self.b += o.b;
    }

    #[inline]
    fn scale(&mut self, k: f32) {
        self.r *= k;
        self.g *= k;
        self.b *= k;
    }
}

/// The unit vector toward the eye from points seen along `q`.
#[inline]
pub(crate) fn toward_eye<R: Real>(q: V3<R>, a2: R) -> V3<R> {
    -q * (R::splat(1.0) / a2.sqrt())
}
