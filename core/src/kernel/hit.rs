//! The model's hit rule for one sphere, for one or eight rays, in the
//! well-conditioned form of [`prepared`](crate::prepared): camera rays
//! through the sphere's anchor, shadow rays by the plain test where it is
//! clearly decided and by the offset from the centre where it is not.

use glam::Vec3;

use super::lanes::{Real, V3};
use crate::HitMode;
use crate::prepared::Ball;

/// The centre's offset from the anchor point `s q` of each ray, `C - s q`,
/// and the `s` used: the sphere's anchor, or the eye (`s = 0`, `e = C`)
/// for rays whose anchor lies farther from the centre than the eye does
/// (rays far off to the side of a very wide lens), where it would only add
/// rounding.
#[inline]
pub(crate) fn offset<R: Real>(ball: &Ball, q: V3<R>) -> (V3<R>, R) {
    let s = R::splat(ball.depth);
    let e = V3 {
        x: s * (R::splat(ball.proj[0]) - q.x) + R::splat(ball.resid.x),
        y: s * (R::splat(ball.proj[1]) - q.y) + R::splat(ball.resid.y),
        z: R::splat(ball.resid.z),
    };
    let far = e.dot(e).gt(R::splat(ball.center2));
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

/// The hit of rays `q` (with `inv_a2 = 1 / q.q`) on `ball`, or `None`
/// when no lane's ray meets its sphere. `t0` if it is in front of the eye,
/// else `t1`; the far mode takes `t1` alone. A grazing ray (`disc = 0`)
/// hits.
#[inline]
pub(crate) fn camera_ray<R: Real>(
    ball: &Ball,
    q: V3<R>,
    inv_a2: R,
    mode: HitMode,
) -> Option<CameraHit<R>> {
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
        let perp = e - q * (b * inv_a2);
        R::select(unsure, r2 - perp.dot(perp), quick)
    } else {
        quick
    };
    let meets = disc.ge(R::splat(0.0));
    if R::none(meets) {
        return None;
    }
    let root = (disc.max(R::splat(0.0)) * inv_a2).sqrt();
    let mid = b * inv_a2;
    let inf = R::splat(f32::INFINITY);
    let (tau0, tau1) = (mid - root, mid + root);
    let (t0, t1) = (s + tau0, s + tau1);
    let zero = R::splat(0.0);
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

/// Where shadow rays start: the hit points, plainly (`p`, eye-relative)
/// and split as `base + rel` with `base` the hit sphere's rounded centre
/// and `rel` the small rest (its centre's rounding error plus `r m`), so
/// that the offset to a nearby sphere is formed without the rounding of
/// either point's distance from the eye.
#[derive(Clone, Copy)]
pub(crate) struct Origin<R> {
    pub p: V3<R>,
    pub base: V3<R>,
    pub rel: V3<R>,
}

/// Whether shadow rays from `o` toward the unit light `l` meet `ball`
/// (`u > 0`; grazing blocks).
///
/// `-b + sqrt(b^2 - c) > 0` is tested as `b < 0 or c < 0` (given
/// `disc >= 0`), the same condition without the square root. The plain
/// `disc = b^2 - c` from `p` decides where it is clear of its rounding
/// error and `p` clearly off the surface; elsewhere the well-conditioned
/// form does, from the split origin: `oc = (base - C) + (rel - C_lo)`,
/// `disc = r^2 - |oc - b l|^2`, and where that origin lies on the surface to
/// within rounding `c` is taken as 0: blocked only if the ray heads inside
/// (see [`ON_SURFACE`](crate::prepared::ON_SURFACE)).
#[inline]
pub(crate) fn shadow_ray<R: Real>(ball: &Ball, o: &Origin<R>, l: Vec3) -> R::Mask {
    let zero = R::splat(0.0);
    let center = V3::splat(ball.center);
    let oc = o.p - center; // P - C
    let b = oc.dot_one(l);
    let c = oc.dot(oc) - R::splat(ball.r2);
    let plain = b * b - c;
    let unsure =
        plain.abs().le(R::splat(ball.shadow_slop)) | c.abs().le(R::splat(ball.surface_tol));
    let (b, c, disc, on_surface) = if R::any(unsure) {
        let oc = (o.base - center) + (o.rel - V3::splat(ball.center_lo));
        let oc2 = oc.dot(oc);
        let b_split = oc.dot_one(l);
        let perp = oc - V3::splat(l) * b_split;
        let c_split = oc2 - R::splat(ball.r2);
        let on_surface = (c_split * c_split).le(R::splat(ball.surface_tol2) * oc2);
        (
            R::select(unsure, b_split, b),
            R::select(unsure, c_split, c),
            R::select(unsure, R::splat(ball.r2) - perp.dot(perp), plain),
            unsure & on_surface,
        )
    } else {
        (b, c, plain, zero.lt(zero))
    };
    let inward = b.lt(zero);
    let crosses = disc.ge(zero) & (inward | c.lt(zero));
    (on_surface & inward) | (!on_surface & crosses)
}
