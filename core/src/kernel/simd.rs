//! The eight-lane kernel: eight consecutive pixels of a row per `f32x8`
//! group, structure of arrays, with masks and blends where the scalar
//! kernel branches. Read it next to `scalar.rs`: the steps are the same.

use wide::f32x8;

use super::pow::pow;
use super::vec3x8::Vec3x8;
use crate::frame::{Frame, HitMode};
use crate::math::sqrt8 as sqrt;

const LANES: usize = 8;

pub(crate) fn render_span<const N: usize>(frame: &Frame<N>, row: u32, x0: u32, out: &mut [f32]) {
    let rays = RowRays::new(frame, row);
    let mut groups = out.chunks_exact_mut(LANES);
    let mut x = x0;
    for group in &mut groups {
        group.copy_from_slice(trace(frame, rays.at(x)).as_array());
        x += LANES as u32;
    }
    // A last, partial group: the lanes past the end are real rays just off
    // the image (harmless to trace), and only the lanes inside are stored.
    let tail = groups.into_remainder();
    if !tail.is_empty() {
        let b = trace(frame, rays.at(x));
        tail.copy_from_slice(&b.as_array()[..tail.len()]);
    }
}

/// What every ray of one row shares.
struct RowRays {
    /// Rotation columns.
    cols: [Vec3x8; 3],
    /// Retina y and z of the row (scaled), the same in every lane.
    qy: f32x8,
    qz: f32x8,
    /// Offsets of the lanes from the group's first column.
    lane_x: f32x8,
    /// `0.5 - W/2`, scaled later with the column.
    x_origin: f32,
    scale: f32x8,
}

impl RowRays {
    fn new<const N: usize>(frame: &Frame<N>, row: u32) -> Self {
        let r = frame.rotation;
        let scale = frame.retina_scale;
        Self {
            cols: [r.x_axis, r.y_axis, r.z_axis].map(Vec3x8::splat),
            qy: f32x8::splat((row as f32 + 0.5 - frame.height as f32 / 2.0) * scale),
            qz: f32x8::splat(frame.focal),
            lane_x: f32x8::new([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]),
            x_origin: 0.5 - frame.width as f32 / 2.0,
            scale: f32x8::splat(scale),
        }
    }

    /// Directions of the eight rays starting at column `x`, computed as
    /// the scalar kernel does (`R q`, columns summed in the same order).
    #[inline]
    fn at(&self, x: u32) -> Vec3x8 {
        let qx = (f32x8::splat(x as f32) + self.lane_x + f32x8::splat(self.x_origin)) * self.scale;
        let [cx, cy, cz] = self.cols;
        cx * qx + cy * self.qy + cz * self.qz
    }
}

/// Brightness seen along eight directions `d` from the eye.
#[inline]
fn trace<const N: usize>(frame: &Frame<N>, d: Vec3x8) -> f32x8 {
    let background = f32x8::splat(frame.background);
    let (index, t) = nearest_hit(frame, d);
    let hit = t.simd_lt(f32x8::splat(f32::INFINITY));
    if hit.none() {
        return background;
    }
    // Gather the material and geometry of the sphere each lane sees. A lane
    // that missed reads sphere 0 and is blended away at the end.
    let index = index.to_array().map(|i| i as usize);
    let sphere = |k: usize| {
        &frame.spheres[if hit.as_array()[k] != 0.0 {
            index[k]
        } else {
            0
        }]
    };
    let oc = Vec3x8::from(core::array::from_fn(|k| sphere(k).oc));
    let inv_r = f32x8::new(core::array::from_fn(|k| sphere(k).inv_r));
    let albedo = f32x8::new(core::array::from_fn(|k| sphere(k).albedo));
    let specular = f32x8::new(core::array::from_fn(|k| sphere(k).specular));
    let shininess = f32x8::new(core::array::from_fn(|k| sphere(k).shininess));

    let t = hit.select(t, f32x8::ZERO);
    let p = d * t; // hit points, relative to the eye
    let m = (p + oc) * inv_r;
    let v = -d * (f32x8::ONE / sqrt(d.dot(d)));
    let l = frame.light;
    let ml = m.dot_one(l);
    let mv = m.dot(v);
    let vl = v.dot_one(l);

    let seen_from_inside = match frame.hit {
        HitMode::Near => mv.simd_lt(f32x8::ZERO),
        HitMode::Far => f32x8::ZERO,
    };
    let facing = hit & !seen_from_inside & ml.simd_gt(f32x8::ZERO);
    let lit = if facing.none() {
        facing
    } else {
        facing & !occluded(frame, &index, p, facing)
    };

    // Shading, as in `shade::brightness`, with the same two clamps.
    let floor = f32x8::splat(frame.floor);
    let cgl = f32x8::splat(2.0) * ml * mv - vl;
    let glossy = lit & cgl.simd_gt(f32x8::ZERO) & specular.simd_gt(f32x8::ZERO);
    let spec = if glossy.none() {
        f32x8::ZERO
    } else {
        glossy.select(pow(cgl.min(f32x8::ONE), shininess), f32x8::ZERO)
    };
    let reflectance = (specular * spec + (f32x8::ONE - specular) * ml).min(f32x8::ONE);
    let b = lit.select(floor + albedo * reflectance, floor);
    hit.select(b, background)
}

/// Per lane: the index of the sphere with the smallest hit `t` (first
/// listed on a tie), and that `t`, or infinity where nothing is hit.
#[inline]
fn nearest_hit<const N: usize>(frame: &Frame<N>, d: Vec3x8) -> (f32x8, f32x8) {
    let inf = f32x8::splat(f32::INFINITY);
    let a2 = d.dot(d);
    let inv_a2 = f32x8::ONE / a2;
    let mut best_t = inf;
    let mut best_index = f32x8::ZERO;
    for (index, sphere) in frame.spheres.iter().enumerate() {
        let b = d.dot_one(sphere.oc);
        let disc = b * b - a2 * f32x8::splat(sphere.c);
        let grazing_or_hit = disc.simd_ge(f32x8::ZERO);
        if grazing_or_hit.none() {
            continue;
        }
        let root = sqrt(disc.max(f32x8::ZERO));
        let t0 = (-b - root) * inv_a2;
        let t1 = (-b + root) * inv_a2;
        let t1 = t1.simd_gt(f32x8::ZERO).select(t1, inf);
        let t = match frame.hit {
            HitMode::Near => t0.simd_gt(f32x8::ZERO).select(t0, t1),
            HitMode::Far => t1,
        };
        let closer = grazing_or_hit & t.simd_lt(best_t);
        best_t = closer.select(t, best_t);
        best_index = closer.select(f32x8::splat(index as f32), best_index);
    }
    (best_index, best_t)
}

/// Per lane of `active`: whether the shadow ray from `p` toward the light
/// meets a sphere other than the lane's own (`skip`).
///
/// `-b + sqrt(b^2 - c) > 0` is tested as `b < 0 or c < 0` (given
/// `disc >= 0`), the same condition without the square root.
#[inline]
fn occluded<const N: usize>(
    frame: &Frame<N>,
    skip: &[usize; LANES],
    p: Vec3x8,
    active: f32x8,
) -> f32x8 {
    let l = frame.light;
    let skip = f32x8::new(skip.map(|i| i as f32));
    let mut blocked = f32x8::ZERO;
    for (index, sphere) in frame.spheres.iter().enumerate() {
        let oc = p + Vec3x8::splat(sphere.oc); // P - C
        let b = oc.dot_one(l);
        let c = oc.dot(oc) - f32x8::splat(sphere.r2);
        let disc = b * b - c;
        let meets = disc.simd_ge(f32x8::ZERO)
            & (b.simd_lt(f32x8::ZERO) | c.simd_lt(f32x8::ZERO))
            & skip.simd_ne(f32x8::splat(index as f32));
        blocked |= meets;
        if (active & !blocked).none() {
            break;
        }
    }
    blocked
}
