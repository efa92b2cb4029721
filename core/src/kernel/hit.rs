//! The model's hit rule for one sphere, for one or eight rays, in the
//! well-conditioned form of [`prepared`](crate::prepared): camera rays
//! through the sphere's anchor, shadow rays by the plain test where it is
//! clearly decided and by the offset from the centre where it is not.

use glam::Vec3;

use super::lanes::{Real, V3};
use crate::HitMode;
use crate::prepared::Ball;

/// The centre's offset from the anchor point `s q` of each ray: `C - s q`.
#[inline]
pub(crate) fn offset<R: Real>(ball: &Ball, q: V3<R>) -> V3<R> {
    let s = R::splat(ball.depth);
    V3 {
        x: s * (R::splat(ball.proj[0]) - q.x) + R::splat(ball.resid.x),
        y: s * (R::splat(ball.proj[1]) - q.y) + R::splat(ball.resid.y),
        z: R::splat(ball.resid.z),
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
    let e = offset(ball, q);
    let b = q.dot(e);
    // r^2 - |perp|^2, perp = e - (b / a2) q.
    let disc = (R::splat(ball.r2) - e.dot(e)) + b * b * inv_a2;
    let meets = disc.ge(R::splat(0.0));
    if R::none(meets) {
        return None;
    }
    let root = (disc.max(R::splat(0.0)) * inv_a2).sqrt();
    let mid = b * inv_a2;
    let s = R::splat(ball.depth);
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

/// Whether shadow rays from `p` toward the unit light `l` meet `ball`
/// (`u > 0`; grazing blocks).
///
/// `-b + sqrt(b^2 - c) > 0` is tested as `b < 0 or c < 0` (given
/// `disc >= 0`), the same condition without the square root. Where `p`
/// lies on the sphere's surface to within rounding (`|c| <= surface_tol`)
/// `c` is taken as 0: blocked only if the ray heads inside. Where the plain
/// `disc = b^2 - c` is within its rounding error of 0, the well-conditioned
/// `r^2 - |oc - b l|^2` decides.
#[inline]
pub(crate) fn shadow_ray<R: Real>(ball: &Ball, p: V3<R>, l: Vec3) -> R::Mask {
    let zero = R::splat(0.0);
    let oc = p - V3::splat(ball.center); // P - C
    let b = oc.dot_one(l);
    let c = oc.dot(oc) - R::splat(ball.r2);
    let plain = b * b - c;
    let unsure = plain.abs().le(R::splat(ball.shadow_slop));
    let disc = if R::any(unsure) {
        let perp = oc - V3::splat(l) * b;
        R::select(unsure, R::splat(ball.r2) - perp.dot(perp), plain)
    } else {
        plain
    };
    let inward = b.lt(zero);
    let on_surface = c.abs().le(R::splat(ball.surface_tol));
    let crosses = disc.ge(zero) & (inward | c.lt(zero));
    (on_surface & inward) | (!on_surface & crosses)
}
