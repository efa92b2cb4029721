//! The model's hit rule for one sphere, for one or eight rays, in the
//! well-conditioned form of [`prepared`](crate::prepared): camera rays
//! through the sphere's anchor, shadow rays by the plain test where it is
//! clearly decided and by the offset from the centre where it is not.

use glam::Vec3;

use super::lanes::{Real, V3};
use crate::HitMode;
use crate::prepared::{Ball, SLOP_REL};

/// The centre's offset from the anchor point `s q` of each ray, `C - s q`,
/// and the `s` used: the sphere's anchor, or the eye (`s = 0`, `e = C`)
/// for rays whose anchor lies farther from the centre than the eye does
/// (rays far off to the side of a very wide lens), where it would only add
/// rounding.
#[inline]
pub(crate) fn offset<R: Real>(ball: &Ball, q: V3<R>) -> (V3<R>, R) {
    if ball.depth == 0.0 {
        // The eye as anchor: e = C (its z is `resid_z`).
        return (V3::splat(ball.center), R::splat(0.0));
    }
    let s = R::splat(ball.depth);
    let e = V3 {
        x: R::splat(ball.center.x) - s * q.x,
        y: R::splat(ball.center.y) - s * q.y,
        z: R::splat(ball.resid_z),
    };
    // |e|^2 summed as the row terms sum it, so that every path decides the
    // anchor of a lane alike.
    if !ball.may_be_far {
        return (e, s);
    }
    let far = (e.x * e.x + (e.y * e.y + e.z * e.z)).gt(R::splat(ball.center2));
    if R::any(far) {
        let zero = R::splat(0.0);
        (
            V3::select(far, V3::splat(ball.center), e),
            R::select(far, zero, s),
        )
    } else {
        (e, s)
    }
}

/// `r^2 - |e|^2 + b^2 / a2` is within this times `|e|^2` of its value in
/// exact arithmetic (a first-order count gives about `6 eps`).
const UNSURE: f32 = 16.0 * f32::EPSILON / 2.0;

/// What the rays of one row (at one sample position) share for one
/// sphere: the parts of `e` and of the dot products that do not depend on
/// the column, `e.y`, `e.z`, `q.y e.y + q.z e.z` and `e.y^2 + e.z^2`.
/// Computed once per sphere per row chunk by the SIMD kernel.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RowTerms {
    ey: f32,
    ez: f32,
    k1: f32,
    k2: f32,
}

impl RowTerms {
    /// The terms of `ball` for rays with `q.y = qy`, `q.z = qz`.
    #[inline]
    pub fn new(ball: &Ball, qy: f32, qz: f32) -> Self {
        let ey = ball.center.y - ball.depth * qy;
        let ez = ball.resid_z;
        Self {
            ey,
            ez,
            k1: qy * ey + qz * ez,
            k2: ey * ey + ez * ez,
        }
    }
}

/// Where camera rays `t q` meet a sphere: per lane the hit `t` (infinity
/// for a miss) and `tau = t - s`, the distance from the anchor, from
/// which the normal is formed without cancellation.
#[derive(Clone, Copy)]
pub(crate) struct CameraHit<R: Real> {
    /// Lanes whose ray meets the sphere in front of the eye.
    pub mask: R::Mask,
    pub t: R,
    pub tau: R,
}

/// The hit of rays `q` (with `inv_a2 = 1 / q.q`, and `terms` of their
/// row) on `ball`, or `None` when no lane's ray meets its sphere. `t0` if
/// it is in front of the eye, else `t1`; the far mode takes `t1` alone. A
/// grazing ray (`disc = 0`) hits.
///
/// The common case, a ray that clearly misses, costs a dozen operations:
/// `r^2 - |e|^2 + b^2 / a2` is off by at most a few `eps |e|^2` (see
/// [`UNSURE`]), so a value below `-16 eps |e|^2` is a miss whatever the
/// anchor. Lanes that may hit go on to the anchor check and the exact
/// roots ([`camera_ray_general`] when some lane needs the eye as anchor).
#[inline(always)]
pub(crate) fn camera_ray<R: Real>(
    ball: &Ball,
    terms: &RowTerms,
    q: V3<R>,
    a2: R,
    inv_a2: R,
    mode: HitMode,
) -> Option<CameraHit<R>> {
    if ball.plain {
        // The eye as anchor (e = C, s = 0), and the textbook discriminant,
        // exact enough this near the sphere.
        let b = q.x * R::splat(ball.center.x) + R::splat(terms.k1);
        let d = b * b - a2 * R::splat(ball.c);
        if R::none(d.ge(R::splat(0.0))) {
            return None;
        }
        return roots_from_eye(d, b, inv_a2, mode);
    }
    let ex = R::splat(ball.center.x) - R::splat(ball.depth) * q.x;
    let ee = ex * ex + R::splat(terms.k2);
    let b = q.x * ex + R::splat(terms.k1);
    let r2 = R::splat(ball.r2);
    // quick >= -slack, as b^2 / a2 >= (1 - UNSURE) |e|^2 - r^2: a clear miss
    // in every lane is decided here.
    let b2 = b * b * inv_a2;
    if R::none(b2.ge(ee * R::splat(1.0 - UNSURE) - r2)) {
        return None;
    }
    let quick = (r2 - ee) + b2;
    let slack = ee * R::splat(UNSURE);
    if ball.may_be_far && R::any(ee.gt(R::splat(ball.center2))) {
        return camera_ray_general(ball, q.x, q.y, q.z, inv_a2, mode);
    }
    let e = V3 {
        x: ex,
        y: R::splat(terms.ey),
        z: R::splat(terms.ez),
    };
    let unsure = quick.abs().le(slack);
    let disc = if ball.needs_perp && R::any(unsure) {
        R::select(unsure, r2 - perp2(ball, e, q, b, inv_a2), quick)
    } else {
        quick
    };
    roots(disc, b, R::splat(ball.depth), inv_a2, mode)
}

/// `|perp|^2`, `perp = e - (b / a2) q` the offset of the sphere's centre
/// from the ray, for the lanes the quick form leaves unsure.
///
/// As a vector, `perp`'s components are off by a few `eps |e|`. Where the
/// anchor's residual depth `e.z` dwarfs the radius (`far_anchor`: a sphere
/// more than about `1/eps` radii from the eye, through the long lens that
/// makes it visible), `e.z - q.z (b / a2)` cancels to a fraction of `r`
/// and that error, `eps |e.z|`, outgrows `r` itself: such a sphere came
/// out blank or as a blob. `|q x e|^2 / a2` is the same quantity with
/// `e.z` multiplied only by the retina's `q.x` and `q.y`, so off by a few
/// `eps` of itself.
#[inline(always)]
fn perp2<R: Real>(ball: &Ball, e: V3<R>, q: V3<R>, b: R, inv_a2: R) -> R {
    if ball.far_anchor {
        let c = q.cross(e);
        c.dot(c) * inv_a2
    } else {
        let perp = e - q * (b * inv_a2);
        perp.dot(perp)
    }
}

/// [`roots`] for the eye as anchor (`s = 0`, so `tau = t`), from the plain
/// `d = b^2 - a2 c`: `t = (b -/+ sqrt(d)) / a2`.
#[inline]
fn roots_from_eye<R: Real>(d: R, b: R, inv_a2: R, mode: HitMode) -> Option<CameraHit<R>> {
    let zero = R::splat(0.0);
    let inf = R::splat(f32::INFINITY);
    // One ray only gets here with `d >= 0` (and `d` is never -0: `b^2`
    // is not), where the `max` changes nothing: it only keeps the lanes
    // that miss from a NaN.
    let root = if R::LANES == 1 { d } else { d.max(zero) }.sqrt();
    let t0 = (b - root) * inv_a2;
    let t1 = (b + root) * inv_a2;
    let far_ok = t1.gt(zero);
    let t = match mode {
        HitMode::Near => R::select(t0.gt(zero), t0, R::select(far_ok, t1, inf)),
        HitMode::Far => R::select(far_ok, t1, inf),
    };
    Some(CameraHit {
        mask: d.ge(zero) & t.lt(inf),
        t,
        tau: t,
    })
}

/// The hit of `t0`/`t1` from `disc' = r^2 - |perp|^2` and `b = q.e`
/// around the anchor `s`.
#[inline]
fn roots<R: Real>(disc: R, b: R, s: R, inv_a2: R, mode: HitMode) -> Option<CameraHit<R>> {
    let zero = R::splat(0.0);
    let meets = disc.ge(zero);
    if R::none(meets) {
        return None;
    }
    let root = (disc.max(zero) * inv_a2).sqrt();
    let mid = b * inv_a2;
    let inf = R::splat(f32::INFINITY);
    let (tau0, tau1) = (mid - root, mid + root);
    let (t0, t1) = (s + tau0, s + tau1);
    let far_ok = t1.gt(zero);
    let (t, tau) = match mode {
        HitMode::Near => {
            let near_ok = t0.gt(zero);
            (
                R::select(near_ok, t0, R::select(far_ok, t1, inf)),
                R::select(near_ok, tau0, tau1),
            )
        }
        HitMode::Far => (R::select(far_ok, t1, inf), tau1),
    };
    Some(CameraHit {
        mask: meets & t.lt(inf),
        t,
        tau,
    })
}

/// [`camera_ray`] for any rays (`q = (qx, qy, qz)`), with the anchor
/// chosen per lane by [`offset`]. The rays come as three values: as one
/// `V3` passed by value, the caller kept a copy of it in memory for every
/// ray (on the Cortex-M4F), for this rare call.
#[inline]
pub(crate) fn camera_ray_general<R: Real>(
    ball: &Ball,
    qx: R,
    qy: R,
    qz: R,
    inv_a2: R,
    mode: HitMode,
) -> Option<CameraHit<R>> {
    let q = V3 {
        x: qx,
        y: qy,
        z: qz,
    };
    let (e, s) = offset(ball, q);
    let b = q.dot(e);
    let ee = e.dot(e);
    let r2 = R::splat(ball.r2);
    // r^2 - |perp|^2, perp = e - (b / a2) q: as r^2 - |e|^2 + b^2 / a2, off
    // by at most a few eps |e|^2. That is small wherever a ray passes near
    // the sphere, but the anchor of a ray far off to the side of a very
    // wide lens lies far from the sphere (|e| >> |perp|): there, and at the
    // silhouette, the offset itself decides.
    let quick = (r2 - ee) + b * b * inv_a2;
    let unsure = quick.abs().le(ee * R::splat(UNSURE));
    let disc = if R::any(unsure) {
        R::select(unsure, r2 - perp2(ball, e, q, b, inv_a2), quick)
    } else {
        quick
    };
    roots(disc, b, s, inv_a2, mode)
}

/// Where shadow rays start: the hit points, plainly (`p`, eye-relative),
/// and the sphere each lane hit with the point's offset from its centre
/// (`from_centre = P - C_i`, formed from the anchor), so that where the
/// plain test is unsure the offset to another sphere can be formed as
/// `(C_i - C) + (C_i,lo - C_lo) + (P - C_i)`, without the rounding of
/// either point's distance from the eye.
#[derive(Clone, Copy)]
pub(crate) struct Origin<R: Real> {
    pub p: V3<R>,
    pub index: R::Index,
    pub from_centre: V3<R>,
}

/// Whether shadow rays from `o` toward the unit light `l` meet sphere `j`
/// of `balls` (`u > 0`; grazing blocks), for the lanes whose hit point is
/// on another sphere: a lane never shadows itself.
///
/// `-b + sqrt(b^2 - c) > 0` is tested as `b < 0 or c < 0` (given
/// `disc >= 0`), the same condition without the square root. The plain
/// `disc = b^2 - c` from `p` decides where it is clear of its rounding
/// error and `p` clearly off the surface (a clear miss, the common case,
/// costs a score of operations); elsewhere the well-conditioned form does,
/// from the split origin, `disc = r^2 - |oc - b l|^2`, and where that
/// origin lies on the surface to within rounding `c` is taken as 0:
/// blocked only if the ray heads inside (see
/// [`ON_SURFACE`](crate::prepared::ON_SURFACE)).
#[inline(always)]
pub(crate) fn shadow_ray<R: Real>(balls: &[Ball], j: usize, o: &Origin<R>, l: Vec3) -> R::Mask {
    let ball = &balls[j];
    let other = R::index_ne(o.index, R::splat_index(j));
    let zero = R::splat(0.0);
    if R::LANES > 1 && R::none(other) {
        // Every lane is on this sphere: a group of one sphere's points
        // meets that sphere's own disc in every shadow search. (One ray's
        // searches leave its own sphere out before they get here.)
        return zero.lt(zero);
    }
    let center = V3::splat(ball.center);
    let oc = o.p - center; // P - C
    let b = oc.dot_one(l);
    let oc2 = oc.dot(oc);
    let c = oc2 - R::splat(ball.r2);
    let plain = b * b - c;
    // plain^2 against the square of its rounding bound: no square root.
    let bound = oc2 * (R::splat(ball.shadow_slop) + R::splat(SLOP_REL) * oc2);
    let near_surface = c.abs().le(R::splat(ball.surface_tol));
    let unsure = ((plain * plain).le(bound) | near_surface) & other;
    if R::none((plain.ge(zero) & other) | unsure) {
        // A clear miss in every lane.
        return zero.lt(zero);
    }
    let (b, c, disc, on_surface) = if R::any(unsure) {
        let f = o.from_centre;
        let split = shadow_split(balls, ball, o.index, f.x, f.y, f.z, l);
        (
            R::select(unsure, split.0, b),
            R::select(unsure, split.1, c),
            R::select(unsure, split.2, plain),
            unsure & split.3,
        )
    } else {
        (b, c, plain, zero.lt(zero))
    };
    let inward = b.lt(zero);
    let crosses = disc.ge(zero) & (inward | c.lt(zero));
    ((on_surface & inward) | (!on_surface & crosses)) & other
}

/// `(b, c, disc, on_surface)` of a shadow ray from the split origin (the
/// origin's sphere `index`, its offset from that centre `(fx, fy, fz)`):
/// the rare case, out of line so that the common one stays small enough
/// to inline into the shadow search. The origin comes as values: by
/// reference, the caller kept it in memory for every ray.
#[cold]
#[inline(never)]
fn shadow_split<R: Real>(
    balls: &[Ball],
    ball: &Ball,
    index: R::Index,
    fx: R,
    fy: R,
    fz: R,
    l: Vec3,
) -> (R, R, R, R::Mask) {
    let at = |k: usize| &balls[R::index_lane(index, k)];
    let base: V3<R> = V3::from_fn(|k| at(k).center);
    let lo: V3<R> = V3::from_fn(|k| at(k).center_lo);
    let from_centre = V3 {
        x: fx,
        y: fy,
        z: fz,
    };
    let oc = (base - V3::splat(ball.center)) + ((lo - V3::splat(ball.center_lo)) + from_centre);
    let oc2 = oc.dot(oc);
    let b = oc.dot_one(l);
    let perp = oc - V3::splat(l) * b;
    let c = oc2 - R::splat(ball.r2);
    let on_surface = (c * c).le(R::splat(ball.surface_tol2) * oc2);
    (b, c, R::splat(ball.r2) - perp.dot(perp), on_surface)
}
