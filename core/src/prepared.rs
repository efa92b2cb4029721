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
//! ray. To form `perp` from small numbers, each sphere's centre is kept as
//! an *anchor* on the ray through the pixel it projects to:
//! `C = s q_c + d`, with `q_c = (proj, f)` the retina point of the centre,
//! `s` its depth scale and `d` a residual (zero across, a rounding's worth
//! along the view). For the ray `t q`, write `t = s + tau`; then
//!
//! ```text
//! e     = C - s q = (s (proj - q.xy), 0) + d      (small, accurate)
//! tau   = (q.e -/+ sqrt(a2 disc')) / a2,   a2 = q.q
//! disc' = r^2 - |e|^2 + (q.e)^2 / a2
//! m     = (tau q - e) / r                         (the normal)
//! ```
//!
//! Every term is a difference of nearby pixel coordinates or a product of
//! accurate factors, so `disc'` and the normal carry `f32` rounding of the
//! result (relative `eps` of the sphere's angular offset from the ray),
//! not of `|oc|^2`. A sphere with no useful projection (beside or behind
//! the eye plane) has `s = 0` and `d = C`: the plain Haines form.

use core::ops::Deref;

use glam::{DVec3, Vec3};

use crate::{Error, HitMode, Rgb, SceneOf, SphereList};

/// One sphere prepared for one camera position: what the kernels read of
/// it, in the frame's camera-space units. Opaque: the public API only
/// hands out storage for it (see [`FrameIn`](crate::FrameIn)).
#[derive(Clone, Copy, Debug, Default)]
pub struct Ball {
    /// `C - E`, rotated into camera space and scaled.
    pub(crate) center: Vec3,
    /// What `center` leaves out of the exact centre (its rounding error),
    /// so that the offset between two spheres' centres is accurate even
    /// where both are far from the eye.
    pub(crate) center_lo: Vec3,
    /// `|center|^2`: a ray whose anchor lies farther than this from the
    /// centre (far off to the side of a very wide lens) uses the eye as its
    /// anchor instead.
    pub(crate) center2: f32,
    /// The anchor's depth scale `s` (0 for a sphere with no projection).
    pub(crate) depth: f32,
    /// The centre's retina point, `(C.x, C.y) / s` (0 when `s = 0`).
    pub(crate) proj: [f32; 2],
    /// `C - s (proj, f)`: zero across, a residual along z; `C` when `s = 0`.
    pub(crate) resid: Vec3,
    /// `r^2`.
    pub(crate) r2: f32,
    /// `1 / r`.
    pub(crate) inv_r: f32,
    /// A shadow ray whose plain `c = |P - C|^2 - r^2` is within this of 0
    /// may start on the surface: the split origin decides (see
    /// [`ON_SURFACE`]).
    pub(crate) surface_tol: f32,
    /// `(ON_SURFACE r)^2`: from the split origin, a start with
    /// `c^2 <= surface_tol2 |P - C|^2` is on the surface.
    pub(crate) surface_tol2: f32,
    /// The sphere's place in the scene, as an `f32` (exact below 2^24):
    /// the tie rule's "first listed", whatever order the frame keeps its
    /// spheres in.
    pub(crate) order: f32,
    /// The rounding error bound of a shadow ray's plain `b^2 - c` for
    /// this sphere: within it, the well-conditioned form decides.
    pub(crate) shadow_slop: f32,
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
    pub(crate) const EMPTY: Ball = Ball {
        center: Vec3::ZERO,
        center_lo: Vec3::ZERO,
        center2: 0.0,
        depth: 0.0,
        proj: [0.0; 2],
        resid: Vec3::ZERO,
        r2: 0.0,
        inv_r: 0.0,
        surface_tol: 0.0,
        surface_tol2: 0.0,
        order: 0.0,
        shadow_slop: 0.0,
        albedo: 0.0,
        specular: 0.0,
        shininess: 0.0,
        color: Rgb::new(0.0, 0.0, 0.0),
    };
}

/// The most spheres a frame takes: their places are kept exactly in `f32`.
pub const MAX_FRAME_SPHERES: usize = 1 << 24;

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

/// The plain shadow `disc = b^2 - c` has a rounding error below
/// `13 eps |P - C|^2`, and hit points lie in the frame's unit ball, so
/// `|P - C| <= 1 + |C|`; this is `32 eps`, with room.
pub(crate) const SHADOW_SLOP: f64 = 32.0 / (1u64 << 24) as f64;

/// Spheres smaller than this, relative to the scene's extent, are not
/// drawn: their `r^2` would underflow `f32` in frame units.
const MIN_RELATIVE_RADIUS: f64 = 1.0 / (1u64 << 40) as f64;

/// A sphere whose centre lies less than this far in front of the eye
/// plane, relative to its distance, is not anchored on a retina point
/// (its projection would be huge): it keeps `s = 0`.
const MIN_ANCHOR_DEPTH: f64 = 1.0 / (1u64 << 20) as f64;

/// The per-frame numbers of a prepared scene (everything but the spheres).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Params {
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
    /// Whether every channel renders the same (see [`SceneOf::is_grey`]).
    pub grey: bool,
}

impl Params {
    /// A placeholder before the first prepare.
    pub const EMPTY: Params = Params {
        width: 1,
        height: 1,
        retina_scale: 1.0,
        focal: 1.0,
        samples: 1,
        hit: HitMode::Near,
        light: Vec3::Z,
        background: Rgb::new(0.0, 0.0, 0.0),
        floor: 0.0,
        white: 1.0,
        grey: true,
    };
}

/// A validated scene prepared for one camera position, as the kernels
/// read it: the numbers and the spheres (in the frame's order, see
/// [`Ball::order`]).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Prepared<'a> {
    pub params: &'a Params,
    pub spheres: &'a [Ball],
}

impl Deref for Prepared<'_> {
    type Target = Params;
    fn deref(&self) -> &Params {
        self.params
    }
}

/// Checks `scene` and prepares it for hit mode `hit` into `balls` (the
/// too-small spheres left out), in scene order, or with `order` (scratch
/// words, at least four per sphere) in the SIMD search's order
/// ([`order_key`](crate::kernel::order_key)); returns the numbers and how
/// many balls were written.
///
/// # Errors
/// The scene's first invalid field, or [`Error::TooManySpheres`] when
/// `balls` is too short.
pub(crate) fn prepare<L: SphereList>(
    scene: &SceneOf<L>,
    hit: HitMode,
    balls: &mut [Ball],
    order: Option<&mut [u32]>,
) -> Result<(Params, usize), Error> {
    scene.validate()?;
    let list = scene.spheres.as_slice();
    if list.len() > balls.len() || list.len() > MAX_FRAME_SPHERES {
        return Err(Error::TooManySpheres {
            capacity: balls.len().min(MAX_FRAME_SPHERES),
        });
    }
    let cam = &scene.camera;
    let eye = cam.eye.as_dvec3();
    // Camera space: the transpose of the camera-to-world rotation.
    let to_camera = cam.rotation_f64().transpose();

    // Scene extent seen from the eye, rounded up to a power of two.
    let extent = list
        .iter()
        .map(|s| (s.center.as_dvec3() - eye).length() + f64::from(s.radius))
        .fold(f64::MIN_POSITIVE, f64::max);
    let inv_scale = 1.0 / pow2_at_least(extent);

    // The retina: scale q so its largest component is at most 1. A
    // focal length far below the image size would underflow the centre
    // ray's z, so f is held at 1e-6 of the half-size (a 179.9999 degree
    // view; the difference is below f32's resolution of a direction).
    let half = f64::from(cam.width.max(cam.height)) / 2.0;
    let f = f64::from(cam.focal_length).max(half * 1e-6);
    let retina_scale = 1.0 / pow2_at_least(f.max(half));
    let focal = (f * retina_scale) as f32;

    let make = |order: usize| -> Option<Ball> {
        let s = &list[order];
        let center: DVec3 = to_camera * (s.center.as_dvec3() - eye) * inv_scale;
        let r = f64::from(s.radius) * inv_scale;
        if r < MIN_RELATIVE_RADIUS {
            return None;
        }
        let distance = center.length();
        let reach = 1.0 + distance;
        let (depth, proj, resid) = anchor(center, f64::from(focal));
        Some(Ball {
            center: center.as_vec3(),
            center_lo: (center - center.as_vec3().as_dvec3()).as_vec3(),
            center2: center.length_squared() as f32,
            depth,
            proj,
            resid,
            r2: (r * r) as f32,
            inv_r: (1.0 / r) as f32,
            surface_tol: (ON_SURFACE * r * (1.0 + r)) as f32,
            surface_tol2: ((ON_SURFACE * r) * (ON_SURFACE * r)) as f32,
            order: order as f32,
            shadow_slop: (SHADOW_SLOP * reach * reach) as f32,
            albedo: s.material.albedo,
            specular: s.material.specular,
            shininess: s.material.shininess,
            color: s.material.color,
        })
    };
    let light = to_camera * scene.light.as_dvec3();
    let light = (light / light.length()).as_vec3();

    let params = Params {
        width: cam.width,
        height: cam.height,
        retina_scale: retina_scale as f32,
        focal,
        samples: scene.samples,
        hit,
        light,
        background: scene.background(),
        floor: scene.ambient.surface_ambient * scene.ambient.ambient,
        white: scene.white(),
        grey: scene.is_grey(),
    };

    let mut len = 0;
    match order {
        // Scene order.
        None => {
            for k in 0..list.len() {
                if let Some(ball) = make(k) {
                    balls[len] = ball;
                    len += 1;
                }
            }
        }
        // The search's order: keys of the balls made once, then a
        // counting sort by their top bits (enough for the order's purpose:
        // the prefix first, neighbours on the image close in memory), then
        // the balls made again in that order (reading the scene's spheres
        // out of order costs less than moving the made balls).
        Some(words) => {
            let count = list.len();
            let (keys, rest) = words.split_at_mut(2 * count);
            let (keys, _) = keys.as_chunks_mut::<2>();
            let (perm, rest) = rest.split_at_mut(count);
            // Buckets: a power of two, at most 2^16, within the words left.
            let bits = (usize::BITS - 1 - rest.len().clamp(1, 1 << 16).leading_zeros()).min(16);
            let counts = &mut rest[..1 << bits];
            counts.fill(0);
            let bucket = |key: u32| (u64::from(key) >> (32 - bits)) as usize;
            let key = crate::kernel::order_key(&params);
            for k in 0..count {
                if let Some(ball) = make(k) {
                    let b = key(&ball);
                    keys[len] = [b, k as u32];
                    counts[bucket(b)] += 1;
                    len += 1;
                }
            }
            let mut sum = 0;
            for c in counts.iter_mut() {
                let n = *c;
                *c = sum;
                sum += n;
            }
            for &[b, k] in &keys[..len] {
                let at = &mut counts[bucket(b)];
                perm[*at as usize] = k;
                *at += 1;
            }
            for (slot, &k) in balls.iter_mut().zip(&perm[..len]) {
                // Made before, so made again.
                *slot = make(k as usize).unwrap_or_default();
            }
        }
    }
    Ok((params, len))
}

/// The anchor form `C = s (proj, f) + resid` of a camera-space centre.
fn anchor(center: DVec3, focal: f64) -> (f32, [f32; 2], Vec3) {
    if center.z <= MIN_ANCHOR_DEPTH * center.length() {
        return (0.0, [0.0; 2], center.as_vec3());
    }
    let s = (center.z / focal) as f32;
    let s64 = f64::from(s);
    let proj = [(center.x / s64) as f32, (center.y / s64) as f32];
    // A centre so close to the eye that its depth scale underflows has no
    // useful anchor either.
    if !(s >= f32::MIN_POSITIVE && proj[0].is_finite() && proj[1].is_finite()) {
        return (0.0, [0.0; 2], center.as_vec3());
    }
    // What the rounded s and proj leave: exactly zero across would move the
    // centre by their rounding; keeping the residual keeps it in place.
    let resid = center - DVec3::new(f64::from(proj[0]), f64::from(proj[1]), focal) * s64;
    (s, proj, resid.as_vec3())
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
