//! What one group of camera rays sees, written once for both lane widths:
//! the nearest hit among some candidate spheres, then the shading of the
//! hit points. The kernels differ only in which spheres they offer as
//! candidates and how they search for shadowing spheres.

use super::hit::{self, Origin};
use super::lanes::{Real, V3};
use crate::HitMode;
use crate::prepared::Prepared;
use crate::shade::{self, Geometry, Lanes, Surface};

/// Per lane, the nearest hit so far: the sphere with the smallest hit `t`
/// and, on an exact tie in `t`, the one listed first in the scene (the
/// smallest [`order`](crate::prepared::Ball)). The result does not depend
/// on the order the candidates are offered in, so a search may visit them
/// in any order (the SIMD kernel's go by depth).
pub(crate) struct Nearest<R: Real> {
    /// `1 / q.q` of the rays.
    pub inv_a2: R,
    /// The rays.
    pub q: V3<R>,
    /// Per lane the hit `t` (infinity while nothing is hit).
    pub t: R,
    tau: R,
    order: R,
    index: R::Index,
}

impl<R: Real> Nearest<R> {
    fn new(q: V3<R>, inv_a2: R) -> Self {
        Self {
            inv_a2,
            q,
            t: R::splat(f32::INFINITY),
            tau: R::splat(0.0),
            order: R::splat(f32::INFINITY),
            index: R::splat_index(0),
        }
    }

    /// Tests sphere `index` of `pre`; says whether any lane's nearest hit
    /// changed.
    #[inline]
    pub fn test(&mut self, pre: &Prepared<'_>, index: usize) -> bool {
        let ball = &pre.spheres[index];
        let Some(h) = hit::camera_ray(ball, self.q, self.inv_a2, pre.hit) else {
            return false;
        };
        let order = R::splat(ball.order);
        let mut closer = h.mask & h.t.lt(self.t);
        // Exact ties are rare: the order decides them only where one is.
        let tie = h.mask & h.t.le(self.t) & !closer;
        if R::any(tie) {
            closer = closer | (tie & order.lt(self.order));
        }
        if R::none(closer) {
            return false;
        }
        self.t = R::select(closer, h.t, self.t);
        self.tau = R::select(closer, h.tau, self.tau);
        self.order = R::select(closer, order, self.order);
        self.index = R::select_index(closer, R::splat_index(index), self.index);
        true
    }
}

/// The sphere (its position in the frame) and the `t` that rays `q` see,
/// testing every sphere: for the tests of `t` itself.
#[cfg(test)]
pub(crate) fn nearest_every<R: Real>(pre: &Prepared<'_>, q: V3<R>) -> (R::Index, R) {
    let mut n = Nearest::new(q, R::splat(1.0) / q.dot(q));
    for index in 0..pre.spheres.len() {
        n.test(pre, index);
    }
    (n.index, n.t)
}

/// Shades what rays `q` see among the spheres `search` offers to a
/// [`Nearest`] (it calls [`Nearest::test`] on each candidate).
///
/// `occluded(index, origin, active)` says, for the lanes of `active`,
/// whether the shadow ray from the hit point `origin` (on sphere `index`)
/// toward the light meets another sphere.
#[inline]
pub(crate) fn trace<R: Real>(
    pre: &Prepared<'_>,
    q: V3<R>,
    search: impl FnOnce(&mut Nearest<R>),
    occluded: impl FnOnce(R::Index, &Origin<R>, R::Mask) -> R::Mask,
) -> Surface<R> {
    let zero = R::splat(0.0);
    let a2 = q.dot(q);
    let inv_a2 = R::splat(1.0) / a2;
    let mut nearest = Nearest::new(q, inv_a2);
    search(&mut nearest);
    let (index, t, tau) = (nearest.index, nearest.t, nearest.tau);
    let hit = t.lt(R::splat(f32::INFINITY));
    if R::none(hit) {
        return Surface::miss();
    }
    // The sphere each lane sees. A lane that missed takes the first hit
    // lane's sphere, and is blended away when painted.
    let first = R::first_index(index, hit);
    let index = R::select_index(hit, index, R::splat_index(first));
    let uniform = R::none(R::index_ne(index, R::splat_index(first)));
    let balls = pre.spheres;
    let (material, e, inv_r, base, lo) = if uniform {
        let ball = &balls[first];
        (
            Lanes::splat(ball),
            hit::offset(ball, q).0,
            R::splat(ball.inv_r),
            V3::splat(ball.center),
            V3::splat(ball.center_lo),
        )
    } else {
        let at = |k: usize| &balls[R::index_lane(index, k)];
        let e = V3::from_fn(|k| {
            let (e, _) = hit::offset::<f32>(at(k), q_lane(q, k));
            glam::Vec3::new(e.x, e.y, e.z)
        });
        (
            Lanes::gather(balls, index),
            e,
            R::from_fn(|k| at(k).inv_r),
            V3::from_fn(|k| at(k).center),
            V3::from_fn(|k| at(k).center_lo),
        )
    };

    let tau = R::select(hit, tau, zero);
    let from_centre = q * tau - e; // P - C, from the anchor
    let m = from_centre * inv_r;
    let v = shade::toward_eye(q, a2);
    let l = pre.light;
    let g = Geometry {
        ml: m.dot_one(l),
        mv: m.dot(v),
        vl: v.dot_one(l),
    };
    let seen_from_inside = match pre.hit {
        HitMode::Near => g.mv.lt(zero),
        HitMode::Far => zero.lt(zero),
    };
    let facing = hit & !seen_from_inside & g.ml.gt(zero);
    let mut surface = Surface {
        hit,
        lit: facing,
        index,
        uniform,
        albedo: material.albedo,
        gloss: zero,
        diffuse: zero,
    };
    if R::none(facing) {
        return surface;
    }
    let origin = Origin {
        p: q * R::select(hit, t, zero), // hit points, relative to the eye
        base,
        rel: lo + from_centre,
    };
    let lit = facing & !occluded(index, &origin, facing);
    surface.lit = lit;
    if R::none(lit) {
        return surface;
    }
    (surface.gloss, surface.diffuse) = shade::reflectance(g, lit, &material);
    surface
}

/// Lane `k` of a lane group of vectors, as one vector.
#[inline]
fn q_lane<R: Real>(q: V3<R>, k: usize) -> V3<f32> {
    V3 {
        x: q.x.lane(k),
        y: q.y.lane(k),
        z: q.z.lane(k),
    }
}
