//! A scene prepared for one camera position: what every kernel needs,
//! computed once per frame, and nothing that only one kernel uses (the
//! SIMD kernel's bins are built from this, beside it).
//!
//! Everything is in **camera space**, relative to the eye and scaled by a
//! power of two into the unit ball: the model is invariant under the
//! translation, the rotation and the exact scaling, and in camera space a
//! ray's direction is its retina point `q` itself, exact in `f32` (pixel
//! coordinates), with no rotation rounded into it.
//!
//! # The hit test, well conditioned
//!
//! The textbook `disc = b^2 - a2 c` with `c = |oc|^2 - r^2` rounds `c` to
//! a multiple of `eps |oc|^2`, which swamps `r^2` for a sphere far from the
//! eye (at `10^4` radii, `r^2` is `10^-8 |oc|^2`): far spheres came out
//! fattened, thinned and banded. The kernels use the form of Haines et al.
//! ("Precision Improvements for Ray/Sphere Intersection", Ray Tracing Gems,
//! ch. 7): `disc' = r^2 - |perp|^2`, `perp` the centre's offset from the
//! ray. To form `perp` from small numbers, each sphere is given an *anchor*
//! depth `s = C.z / f` (rounded), and a ray `t q` is written with
//! `t = s + tau`:
//!
//! ```text
//! e     = C - s q = (C.x - s q.x, C.y - s q.y, C.z - s f)
//! tau   = (q.e -/+ sqrt(a2 disc')) / a2,   a2 = q.q
//! disc' = r^2 - |e|^2 + (q.e)^2 / a2
//! m     = (tau q - e) / r                         (the normal)
//! ```
//!
//! Every ray has `q.z = f`, so the depth of `e` cancels exactly (it is the
//! residual of the rounded `s`, kept per sphere), and what is left is the
//! lateral offset of the ray from the centre at the centre's depth: the
//! rounding of `disc'` and of the normal is that of the sphere's place in
//! the image (relative `eps` of its offset from the view axis), not of
//! `|oc|^2`. A sphere beside or behind the eye plane, or so near the eye
//! that `s` underflows, has `s = 0` (the eye as anchor): the plain Haines
//! form.

use core::ops::Deref;

use glam::{DMat3, DVec3, Vec3};
use heapless::Vec;

use crate::fork::{self, Fork};
use crate::math;
use crate::prefetch::prefetch;
use crate::scene::Palette;
use crate::{Error, HitMode, Rgb, Scene, SceneOf, Sphere};

/// One sphere as the kernels see it, in the frame's camera-space units:
/// the unit of a [`FrameIn`](crate::FrameIn)'s storage, public as
/// [`PreparedSphere`](crate::PreparedSphere) and opaque.
///
/// The fields the hit tests read come first. On 64-bit targets (hosts,
/// with caches) a ball takes two whole cache lines, so that a camera or
/// shadow ray's test of a sphere reads one: the `2^20` cloud rendered 5%
/// faster (65 -> 61 ms, `benches/README.md`, "A million spheres"), where
/// the render waits on memory more than it computes.
/// Microcontrollers have no cache to align to, and keep the RAM.
#[derive(Clone, Copy, Debug)]
#[repr(C)]
#[cfg_attr(target_pointer_width = "64", repr(align(64)))]
pub struct Ball {
    /// `C - E`, rotated into camera space and scaled.
    pub(crate) center: Vec3,
    /// `r^2`.
    pub(crate) r2: f32,
    /// The anchor's depth scale `s` (0 for a sphere with no anchor).
    pub(crate) depth: f32,
    /// `C.z - s f`, exactly the residual of the rounded `s` (`C.z` when
    /// `s = 0`).
    pub(crate) resid_z: f32,
    /// A [`FrameIn`](crate::FrameIn)'s screen tiles: a lower bound on the
    /// `t` of any camera ray's hit (infinity for a sphere in no tile).
    /// Set while the tiles are built; the render reads its copy in the
    /// search's words (see `kernel/tiled.rs`).
    pub(crate) near: f32,
    /// A `FrameIn`'s light grid: an upper bound on `x . l` over the
    /// sphere (a shadow ray starting beyond it cannot meet it). Like
    /// `near`, the render reads its copy.
    pub(crate) l_hi: f32,
    /// `|C|^2 - r^2`, rounded once from `f64`.
    pub(crate) c: f32,
    /// `|center|^2`: a ray whose anchor lies farther than this from the
    /// centre (far off to the side of a very wide lens) uses the eye as its
    /// anchor instead.
    pub(crate) center2: f32,
    /// `32 D^2`, `D = 2 eps (1 + |C|)` the rounding of `P - C` (hit points
    /// lie in the unit ball): a shadow ray's plain `b^2 - c` is off by less
    /// than `4 D |oc| + 8 eps |oc|^2`, whose square is below
    /// `oc2 (shadow_slop + SLOP_REL oc2)`. Within that, the
    /// well-conditioned form decides.
    pub(crate) shadow_slop: f32,
    /// A shadow ray whose plain `c = |P - C|^2 - r^2` is within this of 0
    /// may start on the surface: the split origin decides (see
    /// [`ON_SURFACE`]).
    pub(crate) surface_tol: f32,
    /// `(ON_SURFACE r)^2`: from the split origin, a start with
    /// `c^2 <= surface_tol2 |P - C|^2` is on the surface.
    pub(crate) surface_tol2: f32,
    /// The sphere's index in its scene: a `FrameIn` keeps its balls in
    /// space-filling-curve order, and an exact tie in `t` still goes to
    /// the first listed sphere.
    pub(crate) order: u32,
    /// A sphere the eye is near (within [`NEAR`] radii of its centre): its
    /// camera rays take the plain `disc = b^2 - a2 c`, whose rounding is
    /// below `NEAR^2 eps` of `r^2` there, with the eye as anchor.
    pub(crate) plain: bool,
    /// Whether any ray of the image can have such an anchor; when not, the
    /// kernels skip the check.
    pub(crate) may_be_far: bool,
    /// Whether `r^2 - |e|^2 + (q.e)^2 / a2` can lose more than a few `eps`
    /// of `r^2` at the silhouette, so that the kernels must form `perp` as
    /// a vector there: with the eye as anchor, or through a lens so wide
    /// that `|q|^2 / f^2` exceeds [`WIDE`] (the error is at most that
    /// factor times a few `eps r^2` otherwise, `e` lying across the view).
    pub(crate) needs_perp: bool,
    /// Whether the anchor's residual depth `resid_z` exceeds the radius (a
    /// sphere more than about `1/eps` radii from the eye, seen through a
    /// long lens): the kernels then form `|perp|^2` from a cross product
    /// (see `hit::perp2`), and `needs_perp` is set.
    pub(crate) far_anchor: bool,
    /// `1 / r`.
    pub(crate) inv_r: f32,
    /// What `center` leaves out of the exact centre (its rounding error),
    /// so that the offset between two spheres' centres is accurate even
    /// where both are far from the eye.
    pub(crate) center_lo: Vec3,
    /// Albedo `a`.
    pub(crate) albedo: f32,
    /// Specular proportion `s`.
    pub(crate) specular: f32,
    /// Shininess `n`.
    pub(crate) shininess: f32,
    /// Colour of the ambient and diffuse terms.
    pub(crate) color: Rgb,
}

impl Ball {
    /// An unused slot.
    pub const EMPTY: Ball = Ball {
        center: Vec3::ZERO,
        center_lo: Vec3::ZERO,
        center2: 0.0,
        may_be_far: false,
        needs_perp: false,
        far_anchor: false,
        plain: false,
        c: 0.0,
        depth: 0.0,
        resid_z: 0.0,
        r2: 0.0,
        inv_r: 0.0,
        surface_tol: 0.0,
        surface_tol2: 0.0,
        shadow_slop: 0.0,
        albedo: 0.0,
        specular: 0.0,
        shininess: 0.0,
        color: Rgb::WHITE,
        near: 0.0,
        l_hi: 0.0,
        order: 0,
    };
}

impl Default for Ball {
    fn default() -> Self {
        Self::EMPTY
    }
}

/// How close to a sphere's surface, relative to its radius, a shadow ray's
/// start counts as on it.
///
/// A point hit on one sphere is rounded, so for any other sphere whose
/// surface passes through it `c = |P - C|^2 - r^2` comes out as noise
/// around 0 instead of 0. Deciding "blocked" on the sign of that noise
/// speckles the shadows of touching and coincident spheres. Within this
/// band the ray is taken to start on the surface (`c = 0`), where the
/// model's rule reduces to "blocked if it heads inside" (`b < 0`).
///
/// The plain origin's noise is a few `f32` ulps of its distance from the
/// eye (below 1 in frame units), about `1e-6 r (1 + r)` in `c`: that wide a
/// band only sends a start to the split origin, whose noise is relative to
/// the radii, and there the band is `|c| <= 4e-6 r |P - C|`: a distance of
/// `2e-6 r` from the surface, inside the light bins' slack.
pub(crate) const ON_SURFACE: f64 = 4e-6;

/// Spheres read together when a frame prepares them out of scene order.
const BATCH: usize = 32;

/// `f32`'s unit roundoff.
const EPS: f64 = 1.0 / (1u64 << 24) as f64;

/// The part of the shadow test's rounding bound relative to `|oc|^4`
/// (`2 (8 eps)^2`, see [`Ball::shadow_slop`]).
pub(crate) const SLOP_REL: f32 = (128.0 * EPS * EPS) as f32;

/// Spheres smaller than this, relative to the scene's extent, are not
/// drawn: their `r^2` would underflow `f32` in frame units.
const MIN_RELATIVE_RADIUS: f64 = 1.0 / (1u64 << 40) as f64;

/// How many radii from a sphere's centre the eye may be for the plain hit
/// test (its `disc` then loses at most `NEAR^2 eps = 1.5e-5` of `r^2`).
const NEAR: f64 = 16.0;

/// `|q|^2 / f^2` above which a view counts as wide (a field of view of
/// about 150 degrees across the diagonal).
const WIDE: f64 = 16.0;

/// A sphere whose centre lies less than this far in front of the eye
/// plane, relative to its distance, is not anchored on a retina point
/// (its projection would be huge): it keeps `s = 0`.
const MIN_ANCHOR_DEPTH: f64 = 1.0 / (1u64 << 20) as f64;

/// Where a prepared frame keeps its spheres: anything that shows them as
/// a slice (inline for [`crate::Frame`], the caller's storage for
/// [`crate::FrameIn`]). The kernels are generic over it.
pub(crate) trait Balls: Deref<Target = [Ball]> {
    /// Whether the balls are in scene order, so that testing them in turn
    /// with a strict `<` already gives an exact tie to the first listed
    /// (a `FrameIn`'s are not, and compare the scene index).
    const SCENE_ORDER: bool;
}

impl<const N: usize> Balls for Vec<Ball, N> {
    const SCENE_ORDER: bool = true;
}

impl Balls for &[Ball] {
    const SCENE_ORDER: bool = false;
}

/// A validated scene prepared for one camera position; `B` holds the
/// spheres (`()` while they are being prepared).
#[derive(Clone, Debug)]
pub(crate) struct Prepared<B> {
    pub width: u32,
    pub height: u32,
    /// Retina points are scaled by this (a power of two).
    pub retina_scale: f32,
    /// `f * retina_scale`: every ray's `q.z`.
    pub focal: f32,
    /// Rays per pixel along each axis.
    pub samples: u32,
    pub hit: HitMode,
    /// Unit vector toward the light, in camera space.
    pub light: Vec3,
    /// What a miss shows.
    pub background: Rgb,
    /// `k * A`: the ambient part of a surface point.
    pub floor: f32,
    pub white: f32,
    /// Whether every channel renders the same (see [`Scene::is_grey`]).
    pub grey: bool,
    /// The spheres in scene order (the too-small ones left out).
    pub spheres: B,
}

impl<const N: usize> Prepared<Vec<Ball, N>> {
    /// Checks `scene` and prepares it for hit mode `hit`.
    pub fn new(scene: &Scene<N>, hit: HitMode) -> Result<Self, Error> {
        let mut spheres = Vec::new();
        let head = Prepared::prepare(scene, hit, |ball| {
            // Cannot fail: at most one ball per sphere of the scene, whose
            // storage has the same capacity.
            let pushed = spheres.push(ball);
            debug_assert!(pushed.is_ok());
        })?;
        Ok(head.with(spheres))
    }
}

impl<B> Prepared<B> {
    /// The same frame with its spheres in `spheres`.
    pub fn with<C>(&self, spheres: C) -> Prepared<C> {
        Prepared {
            width: self.width,
            height: self.height,
            retina_scale: self.retina_scale,
            focal: self.focal,
            samples: self.samples,
            hit: self.hit,
            light: self.light,
            background: self.background,
            floor: self.floor,
            white: self.white,
            grey: self.grey,
            spheres,
        }
    }
}

impl Prepared<()> {
    /// Checks `scene` and prepares it for hit mode `hit`, handing each
    /// prepared sphere, in order, to `push` (the too-small ones left out).
    pub fn prepare<S: AsRef<[Sphere]>>(
        scene: &SceneOf<S>,
        hit: HitMode,
        mut push: impl FnMut(Ball),
    ) -> Result<Self, Error> {
        scene.validate()?;
        let spheres = scene.spheres();
        let setup = Setup::new(scene, extent_of(scene.camera.eye.as_dvec3(), spheres));
        for (i, s) in spheres.iter().enumerate() {
            if let Some(ball) = setup.ball(i, s) {
                push(ball);
            }
        }
        Ok(Self::head(scene, hit, &setup, Palette::of(spheres)))
    }

    /// [`Prepared::prepare`] for a scene already validated, into `balls`
    /// (room for every sphere), on `fork`'s threads, with the spheres in
    /// the order of `order` (records whose second word is a sphere's
    /// index) when given; `far` is the scene's
    /// [`SceneBounds::extent`] and `palette` its [`SceneBounds::palette`].
    /// Returns the header and how many balls it wrote. Each ball keeps its
    /// sphere's index.
    pub fn prepare_in<S: AsRef<[Sphere]>, F: Fork>(
        fork: &F,
        scene: &SceneOf<S>,
        hit: HitMode,
        (far, palette): (f64, Palette),
        order: Option<&[[u32; 2]]>,
        balls: &mut [Ball],
    ) -> (Self, usize) {
        let spheres = scene.spheres();
        let setup = Setup::new(scene, far);
        let balls = &mut balls[..spheres.len()];
        let len = match order {
            Some(order) => fork::compact(fork, balls, order, 0, &|_, out, piece| {
                let mut k = 0;
                setup.gather(spheres, piece, |ball| {
                    out[k] = ball;
                    k += 1;
                });
                k
            }),
            None => fork::compact(fork, balls, spheres, 0, &|start, out, piece| {
                let mut k = 0;
                for (i, s) in piece.iter().enumerate() {
                    if let Some(ball) = setup.ball(start + i, s) {
                        out[k] = ball;
                        k += 1;
                    }
                }
                k
            }),
        };
        (Self::head(scene, hit, &setup, palette), len)
    }

    /// The header of a frame prepared with `setup`, the spheres' palette
    /// `palette`.
    fn head<S: AsRef<[Sphere]>>(
        scene: &SceneOf<S>,
        hit: HitMode,
        setup: &Setup,
        palette: Palette,
    ) -> Self {
        let cam = &scene.camera;
        let light = setup.to_camera * scene.light.as_dvec3();
        let light = (light / math::length64(light)).as_vec3();
        Self {
            width: cam.width,
            height: cam.height,
            retina_scale: setup.retina_scale as f32,
            focal: setup.focal,
            samples: scene.samples,
            hit,
            light,
            background: scene.background(),
            floor: scene.ambient.surface_ambient * scene.ambient.ambient,
            white: scene.white_with(palette),
            grey: scene.is_grey_with(palette),
            spheres: (),
        }
    }
}

/// How far the scene reaches from the eye, in the spheres of `spheres`:
/// their farthest point's distance (at least the smallest normal `f64`).
fn extent_of(eye: DVec3, spheres: &[Sphere]) -> f64 {
    // Not through `SceneBounds`: the inline frames of microcontrollers
    // would compute its box for nothing (16 bytes more of the M4F's
    // minimal program).
    spheres
        .iter()
        .map(|s| farthest(eye, s))
        .fold(f64::MIN_POSITIVE, f64::max)
}

/// The distance from `eye` of the point of `s` farthest from it.
#[inline]
fn farthest(eye: DVec3, s: &Sphere) -> f64 {
    math::length64(s.center.as_dvec3() - eye) + f64::from(s.radius)
}

/// What a large frame's preparation needs from a first read of the
/// spheres, gathered in the pass that validates them (at a million
/// spheres, each read of the scene is a pass over memory): the centres'
/// bounding box, the scene's extent from the eye and its palette.
#[derive(Clone, Copy, Debug)]
pub(crate) struct SceneBounds {
    /// The centres' lowest and highest coordinates.
    pub lo: Vec3,
    pub hi: Vec3,
    /// The farthest distance of a sphere's point from the eye (at least
    /// the smallest normal `f64`).
    pub extent: f64,
    /// The spheres' brightest albedo and whether all are white.
    pub palette: Palette,
}

impl SceneBounds {
    /// No spheres.
    pub const EMPTY: SceneBounds = SceneBounds {
        lo: Vec3::INFINITY,
        hi: Vec3::NEG_INFINITY,
        extent: f64::MIN_POSITIVE,
        palette: Palette::EMPTY,
    };

    /// With sphere `s`, for the eye at `eye`.
    #[inline]
    pub fn with(self, eye: DVec3, s: &Sphere) -> SceneBounds {
        SceneBounds {
            lo: self.lo.min(s.center),
            hi: self.hi.max(s.center),
            extent: self.extent.max(farthest(eye, s)),
            palette: self.palette.with(s),
        }
    }

    /// Both bounds in one (exact: minima and maxima, in any order).
    pub fn join(self, other: SceneBounds) -> SceneBounds {
        SceneBounds {
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
            extent: self.extent.max(other.extent),
            palette: self.palette.join(other.palette),
        }
    }
}

/// What preparing each sphere needs of the scene's header.
struct Setup {
    eye: DVec3,
    /// Camera space: the transpose of the camera-to-world rotation.
    to_camera: DMat3,
    /// One over the scene's extent seen from the eye, rounded up to a power
    /// of two.
    inv_scale: f64,
    retina_scale: f64,
    focal: f32,
    /// The corners of the retina, scaled: every ray's q lies between.
    retina: [DVec3; 4],
    wide: bool,
}

impl Setup {
    /// The set-up of `scene`'s camera, for spheres reaching `extent` from
    /// the eye.
    fn new<S: AsRef<[Sphere]>>(scene: &SceneOf<S>, extent: f64) -> Self {
        let cam = &scene.camera;
        let inv_scale = 1.0 / pow2_at_least(extent);

        // The retina: scale q so its largest component is at most 1. A
        // focal length far below the image size would underflow the centre
        // ray's z, so f is held at 1e-6 of the half-size (a 179.9999 degree
        // view; the difference is below f32's resolution of a direction).
        let half = f64::from(cam.width.max(cam.height)) / 2.0;
        let f = f64::from(cam.focal_length).max(half * 1e-6);
        let retina_scale = 1.0 / pow2_at_least(f.max(half));
        let focal = (f * retina_scale) as f32;
        let (hw, hh) = (
            f64::from(cam.width) / 2.0 * retina_scale,
            f64::from(cam.height) / 2.0 * retina_scale,
        );
        let retina = [(-hw, -hh), (hw, -hh), (-hw, hh), (hw, hh)]
            .map(|(x, y)| DVec3::new(x, y, f64::from(focal)));
        let focal2 = f64::from(focal) * f64::from(focal);
        let wide = retina[0].length_squared() > WIDE * focal2;
        Self {
            eye: cam.eye.as_dvec3(),
            to_camera: cam.rotation_f64().transpose(),
            inv_scale,
            retina_scale,
            focal,
            retina,
            wide,
        }
    }

    /// Sphere `index` of the scene, `s`, in camera space; `None` when it
    /// is too small for `f32` in the frame's units.
    #[inline(always)]
    fn ball(&self, index: usize, s: &Sphere) -> Option<Ball> {
        let center: DVec3 = self.to_camera * (s.center.as_dvec3() - self.eye) * self.inv_scale;
        let r = f64::from(s.radius) * self.inv_scale;
        if r < MIN_RELATIVE_RADIUS {
            return None;
        }
        let distance = math::length64(center);
        let reach = 1.0 + distance;
        // Near a sphere, the plain form is as good as the anchored one
        // and cheaper: the eye as anchor.
        let near = distance <= NEAR * r;
        let (depth, resid_z) = if near {
            (0.0, center.z as f32)
        } else {
            anchor(center, distance, f64::from(self.focal))
        };
        let may_be_far = may_be_far(center, f64::from(depth), &self.retina);
        let far_anchor = depth != 0.0 && f64::from(resid_z).abs() > r;
        let needs_perp = depth == 0.0 || may_be_far || self.wide || far_anchor;
        Some(Ball {
            center: center.as_vec3(),
            center_lo: (center - center.as_vec3().as_dvec3()).as_vec3(),
            center2: center.length_squared() as f32,
            may_be_far,
            needs_perp,
            far_anchor,
            plain: near,
            c: (center.length_squared() - r * r) as f32,
            depth,
            resid_z,
            r2: (r * r) as f32,
            inv_r: (1.0 / r) as f32,
            surface_tol: (ON_SURFACE * r * (1.0 + r)) as f32,
            surface_tol2: ((ON_SURFACE * r) * (ON_SURFACE * r)) as f32,
            shadow_slop: (32.0 * (2.0 * EPS * reach) * (2.0 * EPS * reach)) as f32,
            albedo: s.material.albedo,
            specular: s.material.specular,
            shininess: s.material.shininess,
            color: s.material.color,
            near: 0.0,
            l_hi: 0.0,
            order: index as u32,
        })
    }

    /// The spheres that the records of `order` name, prepared in that
    /// order, each handed to `push`.
    #[inline(always)]
    fn gather(&self, spheres: &[Sphere], order: &[[u32; 2]], mut push: impl FnMut(Ball)) {
        // Read at random, so in batches: a tight loop of copies keeps a
        // batch's loads in flight together, where one load before each
        // sphere's long computation waits alone. The spheres of the batch
        // after next are prefetched meanwhile, so that their loads overlap
        // the computing of this batch's balls too (the 2^20 cloud's
        // spheres pass took about 0.8x the time, `benches/README.md`,
        // "Prefetching the sorts' runs and the spheres").
        let mut batch = [Sphere::new(glam::Vec3::ZERO, 1.0, crate::Material::matte(0.0)); BATCH];
        for (k, chunk) in order.chunks(BATCH).enumerate() {
            for (slot, rec) in batch.iter_mut().zip(chunk) {
                *slot = spheres[rec[1] as usize];
            }
            let ahead = (k + 2) * BATCH;
            for rec in order.get(ahead..).unwrap_or_default().iter().take(BATCH) {
                // Both ends: a sphere may straddle two cache lines.
                let first = spheres.as_ptr().wrapping_add(rec[1] as usize);
                prefetch(first);
                prefetch(first.cast::<u8>().wrapping_add(size_of::<Sphere>() - 1));
            }
            for (s, rec) in batch.iter().zip(chunk) {
                if let Some(ball) = self.ball(rec[1] as usize, s) {
                    push(ball);
                }
            }
        }
    }
}

/// The anchor of a camera-space centre: the depth scale `s = C.z / f`
/// rounded to `f32`, and what it leaves of `C.z`, so that `C - s q` has an
/// exactly cancelled depth; `(0, C.z)` (the eye) for a centre with no
/// useful anchor. `distance` is `|C|`, which the caller has already taken.
#[inline]
fn anchor(center: DVec3, distance: f64, focal: f64) -> (f32, f32) {
    let eye = (0.0, center.z as f32);
    if center.z <= MIN_ANCHOR_DEPTH * distance {
        return eye;
    }
    let s = (center.z / focal) as f32;
    // A centre so close to the eye that its depth scale underflows has no
    // useful anchor either.
    if s < f32::MIN_POSITIVE || s.is_nan() {
        return eye;
    }
    (s, (center.z - f64::from(s) * focal) as f32)
}

/// Whether some ray `q` of the retina has its anchor farther from the
/// centre than the eye is: `|C - s q|^2 - |C|^2 = s (s |q|^2 - 2 q.C)`, a
/// convex function of `q`, so largest at a corner. Kept clear of the
/// boundary by a thousandth of `|C|^2`, far beyond `f32` rounding.
///
/// The corners `(+-hw, +-hh, f)` share `|q|^2`, so the largest is the one
/// whose `x` and `y` have the signs opposite to `C`'s (smallest `q.C`).
/// Only that one is evaluated: its rounded `q.C` is the smallest of the
/// four rounded ones too (each is the same sum in the same order of terms
/// that differ only in sign, and rounding is monotone), so the answer is
/// that of testing every corner, to the bit (`far_corner_decides` checks
/// it), at a quarter of the work (once per sphere of a large frame).
fn may_be_far(center: DVec3, s: f64, corners: &[DVec3; 4]) -> bool {
    if s == 0.0 {
        return false;
    }
    // The anchor's depth scale is positive (see `anchor`): `s (..)` grows
    // with `(..)`.
    debug_assert!(s > 0.0);
    // `corners` are (-x, -y), (x, -y), (-x, y), (x, y).
    let q = corners[usize::from(center.x < 0.0) + 2 * usize::from(center.y < 0.0)];
    let c2 = center.length_squared();
    s * (s * q.length_squared() - 2.0 * q.dot(center)) > -1e-3 * c2
}

/// The smallest power of two `>= x` (for `x > 0`), as an `f64`.
fn pow2_at_least(x: f64) -> f64 {
    let (mantissa, exp) = crate::math::frexp(x);
    // x = mantissa * 2^exp with mantissa in [0.5, 1); exactly 0.5 is 2^(exp-1).
    if mantissa == 0.5 {
        crate::math::ldexp(1.0, exp - 1)
    } else {
        crate::math::ldexp(1.0, exp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    use crate::Material;

    #[test]
    fn far_corner_decides() {
        // The rule before: any corner. Centres of every sign (and zero)
        // around the boundary, over narrow and wide retinas.
        let any_corner = |c: DVec3, s: f64, corners: &[DVec3; 4]| {
            let c2 = c.length_squared();
            corners
                .iter()
                .any(|q| s * (s * q.length_squared() - 2.0 * q.dot(c)) > -1e-3 * c2)
        };
        let mut next = crate::testing::uniform(0x9e37_79b9_7f4a_7c15);
        let mut far = 0;
        for _ in 0..200_000 {
            let (hw, hh, f) = (next(), next(), 0.05 + next());
            let corners =
                [(-hw, -hh), (hw, -hh), (-hw, hh), (hw, hh)].map(|(x, y)| DVec3::new(x, y, f));
            let pick = |r: f64| match (r * 8.0) as u32 {
                0 => 0.0,
                1 => -0.0,
                _ => (r - 0.5) * 4.0,
            };
            let c = DVec3::new(pick(next()), pick(next()), 0.01 + next() * 3.0);
            // Scales about where the answer turns: |q|^2 s ~ 2 q.C.
            let s = (0.2 + 2.0 * next()) * 2.0 * c.z * f / corners[0].length_squared();
            let want = any_corner(c, s, &corners);
            far += usize::from(want);
            assert_eq!(may_be_far(c, s, &corners), want, "{c} {s} {hw} {hh} {f}");
        }
        // Both answers occur often.
        assert!((20_000..180_000).contains(&far), "{far}");
    }

    #[test]
    fn scene_bounds_are_the_box_and_the_farthest_point_whatever_the_split() {
        let eye = DVec3::new(1.0, -2.0, -30.0);
        let spheres: [Sphere; 5] = core::array::from_fn(|i| {
            let t = i as f32;
            Sphere::new(
                Vec3::new(3.0 - t * t, 2.0 * t - 1.0, 5.0 + t),
                0.5 + t,
                Material::matte(1.0),
            )
        });
        let far = |s: &Sphere| (s.center.as_dvec3() - eye).length() + f64::from(s.radius);
        let all = spheres
            .iter()
            .fold(SceneBounds::EMPTY, |r, s| r.with(eye, s));
        assert_eq!(all.lo, Vec3::new(-13.0, -1.0, 5.0));
        assert_eq!(all.hi, Vec3::new(3.0, 7.0, 9.0));
        let farthest = spheres.iter().map(far).fold(0.0, f64::max);
        assert_eq!(all.extent, farthest);
        for cut in 0..=spheres.len() {
            let (a, b) = spheres.split_at(cut);
            let part = |p: &[Sphere]| p.iter().fold(SceneBounds::EMPTY, |r, s| r.with(eye, s));
            let joined = part(a).join(part(b));
            assert_eq!((joined.lo, joined.hi), (all.lo, all.hi), "cut at {cut}");
            assert_eq!(joined.extent, all.extent, "cut at {cut}");
        }
        assert_eq!(extent_of(eye, &[]), f64::MIN_POSITIVE);
    }
}
