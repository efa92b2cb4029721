//! What one group of camera rays sees, written once for both lane widths:
//! the nearest hit among some candidate spheres, then the shading of the
//! hit points. The kernels differ only in which spheres they offer as
//! candidates and how they search for shadowing spheres.

use super::hit::{self, Origin, RowTerms};
use super::lanes::{Real, V3};
use crate::HitMode;
use crate::prepared::{Ball, Balls, Prepared};
use crate::shade::{self, Geometry, Lanes, Surface};

/// Per lane: the sphere with the smallest hit `t` among `candidates` (an
/// exact tie to the one first in the scene, whatever the order; each its
/// index, its ball, so that the search indexes no slice per candidate,
/// and its [`RowTerms`] for these rays), its `t` and its `tau` (see
/// [`hit::CameraHit`]); `t` is infinity for a miss.
#[inline]
pub(crate) fn nearest<'a, R: Real, B: Balls>(
    pre: &Prepared<B>,
    q: V3<R>,
    a2: R,
    inv_a2: R,
    candidates: impl Iterator<Item = (usize, &'a Ball, RowTerms)>,
) -> (R::Index, R, R) {
    let mut best_t = R::splat(f32::INFINITY);
    // Any value: a miss's `tau` is never used (see `surface`), and 1 is
    // an immediate on the Cortex-M4F where 0 is a load.
    let mut best_tau = R::splat(1.0);
    let mut best_index = R::splat_index(0);
    let mut best_order = R::splat_index(0);
    for (index, ball, terms) in candidates {
        let Some(h) = hit::camera_ray(ball, &terms, q, a2, inv_a2, pre.hit) else {
            continue;
        };
        // An exact tie goes to the sphere first in the scene: with the
        // balls in scene order (and candidates in turn) that is the strict
        // `<`; a `FrameIn`'s balls are not, and compare the scene index.
        let sooner = if B::SCENE_ORDER {
            h.t.lt(best_t)
        } else {
            let order = R::splat_index(ball.order as usize);
            let sooner = h.t.lt(best_t) | (h.t.le(best_t) & R::index_lt(order, best_order));
            best_order = R::select_index(h.mask & sooner, order, best_order);
            sooner
        };
        // One ray only gets a hit with a root (`camera_ray` returns
        // `None` otherwise), so its mask is `t < inf`, which `t < best_t`
        // implies: the branch on the mask is left out.
        let closer = if R::LANES == 1 && B::SCENE_ORDER {
            sooner
        } else {
            h.mask & sooner
        };
        best_t = R::select(closer, h.t, best_t);
        best_tau = R::select(closer, h.tau, best_tau);
        best_index = R::select_index(closer, R::splat_index(index), best_index);
    }
    (best_index, best_t, best_tau)
}

/// Shades what rays `q` see among `candidates`.
///
/// `occluded(origin, active)` says, for the lanes of `active`, whether the
/// shadow ray from the hit point `origin` toward the light meets another
/// sphere than the one it lies on.
#[inline]
pub(crate) fn trace<'a, R: Real, B: Balls>(
    pre: &Prepared<B>,
    q: V3<R>,
    candidates: impl Iterator<Item = (usize, &'a Ball, RowTerms)>,
    occluded: impl FnOnce(&Origin<R>, R::Mask) -> R::Mask,
) -> Surface<R> {
    let a2 = q.dot(q);
    let inv_a2 = R::splat(1.0) / a2;
    let (index, t, tau) = nearest(pre, q, a2, inv_a2, candidates);
    surface(pre, q, a2, (index, t, tau), occluded)
}

/// Shades what rays `q` see, given per lane the nearest sphere, its `t`
/// and `tau` (as [`nearest`] finds them; `t` infinite for a miss), with
/// `a2 = q.q`. `occluded` as for [`trace`].
#[inline]
pub(crate) fn surface<R: Real, B: Balls>(
    pre: &Prepared<B>,
    q: V3<R>,
    a2: R,
    (index, t, tau): (R::Index, R, R),
    occluded: impl FnOnce(&Origin<R>, R::Mask) -> R::Mask,
) -> Surface<R> {
    let zero = R::splat(0.0);
    // `t` is positive or infinite, never NaN.
    let hit = t.below_infinity();
    if R::none(hit) {
        return Surface::miss();
    }
    // The sphere each lane sees. A lane that missed takes the first hit
    // lane's sphere, and is blended away when painted.
    let first = R::first_index(index, hit);
    let index = R::select_index(hit, index, R::splat_index(first));
    let uniform = R::none(R::index_ne(index, R::splat_index(first)));
    let balls = &pre.spheres[..];
    let (material, e, inv_r): (Lanes<R>, _, _) = if uniform {
        let ball = &balls[first];
        (
            Lanes::splat(ball),
            hit::offset(ball, q).0,
            R::splat(ball.inv_r),
        )
    } else if let Some(blended) = blended(balls, index, first, q) {
        blended
    } else {
        let at = |k: usize| &balls[R::index_lane(index, k)];
        let e = if (0..R::LANES).any(|k| at(k).may_be_far) {
            V3::from_fn(|k| {
                let (e, _) = hit::offset::<f32>(at(k), q_lane(q, k));
                glam::Vec3::new(e.x, e.y, e.z)
            })
        } else {
            // hit::offset with the spheres' anchors gathered per lane.
            let s = R::from_fn(|k| at(k).depth);
            let c: V3<R> = V3::from_fn(|k| at(k).center);
            V3 {
                x: c.x - s * q.x,
                y: c.y - s * q.y,
                z: R::from_fn(|k| at(k).resid_z),
            }
        };
        (Lanes::gather(balls, index), e, R::from_fn(|k| at(k).inv_r))
    };

    let tau = R::select(hit, tau, zero);
    let from_centre = q * tau - e; // P - C, from the anchor
    let m = from_centre * inv_r;
    let l = pre.light;
    let ml = m.dot_one(l);
    let g = if R::none(material.specular.gt(zero)) {
        // A matte point's shade does not depend on `v`, only on whether
        // `m.v < 0`: the unit `v` (a square root and a division) is left
        // out. (The Far mode does not ask, but a branch on the mode would
        // cost the Near mode more than the test costs the Far.)
        Geometry {
            ml,
            mv: sign_of_mv(m, q, a2, hit),
            vl: zero,
        }
    } else {
        let v = shade::toward_eye(q, a2);
        Geometry {
            ml,
            mv: m.dot(v),
            vl: v.dot_one(l),
        }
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
        any_lit: false,
        albedo: material.albedo,
        gloss: zero,
        diffuse: zero,
    };
    if R::none(facing) {
        return surface;
    }
    let origin = Origin {
        p: q * R::select(hit, t, zero), // hit points, relative to the eye
        index,
        from_centre,
    };
    let lit = facing & !occluded(&origin, facing);
    surface.lit = lit;
    if R::none(lit) {
        return surface;
    }
    (surface.gloss, surface.diffuse) = shade::reflectance(g, lit, &material);
    surface.any_lit = true;
    surface
}

/// `m.v` where its sign is all that is needed (`v` the unit vector toward
/// the eye, [`shade::toward_eye`]): a value below zero exactly where
/// `m.v`, computed, is.
///
/// As `v = -q / |q|`, `m.v` has the sign of `-m.q`. Computed, the two can
/// differ only near zero: `m.v` is within `4 u` (`u = eps / 2`) times
/// `|q|^-1 sum |m_i q_i|` of its exact value, and `m.q` within `3 u sum
/// |m_i q_i|`, so where `|m.q|` exceeds `16 eps` times that sum (with
/// rounding of the sum itself, above `13 u` of it) both have the exact
/// sign. The retina is scaled so that `|q|^2 <= 3` (and `|q|^-1 >= 0.57`):
/// underflow adds absolute errors near `2^-149`, which the `2^-100` added
/// to the bound leaves far behind. A lane short of the bound (a ray
/// grazing its sphere) gets `m.v` itself.
#[inline]
pub(crate) fn sign_of_mv<R: Real>(m: V3<R>, q: V3<R>, a2: R, hit: R::Mask) -> R {
    let (x, y, z) = (m.x * q.x, m.y * q.y, m.z * q.z);
    let mq = x + y + z;
    let size = x.abs() + y.abs() + z.abs();
    let bound = size * R::splat(16.0 * f32::EPSILON) + R::splat(MQ_MIN);
    if R::none(hit & !mq.abs().gt(bound)) {
        return -mq;
    }
    m.dot(shade::toward_eye(q, a2))
}

/// `2^-100`, see [`sign_of_mv`].
const MQ_MIN: f32 = 1.0 / (1u128 << 100) as f32;

/// Spheres a group's shading data are blended from before a gather lane
/// by lane is cheaper.
const MAX_BLENDED: usize = 3;

/// The material, anchor offset and `1 / r` of each lane's sphere
/// (`index`, the first lane's `first`), formed a sphere at a time and
/// blended into its lanes, as the one-sphere path forms them; `None` for
/// a group that sees more than [`MAX_BLENDED`] spheres. Most groups that
/// see two spheres lie across a silhouette: there a splat and a blend per
/// sphere cost less than loading eight lanes of each field.
#[inline]
fn blended<R: Real>(
    balls: &[Ball],
    index: R::Index,
    first: usize,
    q: V3<R>,
) -> Option<(Lanes<R>, V3<R>, R)> {
    let ball = &balls[first];
    let mut material = Lanes::splat(ball);
    material.uniform_shininess = None;
    let mut e = hit::offset(ball, q).0;
    let mut inv_r = R::splat(ball.inv_r);
    let mut left = R::index_ne(index, R::splat_index(first));
    for _ in 1..MAX_BLENDED {
        let next = R::first_index(index, left);
        let ball = &balls[next];
        let lanes = !R::index_ne(index, R::splat_index(next));
        material = Lanes::select(lanes, Lanes::splat(ball), material);
        e = V3::select(lanes, hit::offset(ball, q).0, e);
        inv_r = R::select(lanes, R::splat(ball.inv_r), inv_r);
        left = left & !lanes;
        if R::none(left) {
            return Some((material, e, inv_r));
        }
    }
    None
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
