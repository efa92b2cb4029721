//! The reference kernel: one ray at a time, MODEL.md line by line.

use glam::Vec3;

use crate::frame::{Frame, HitMode, Prepared};
use crate::math;
use crate::shade::{self, Geometry};

pub(crate) fn render_span<const N: usize>(frame: &Frame<N>, row: u32, x0: u32, out: &mut [f32]) {
    for (i, px) in (x0..).zip(out.iter_mut()) {
        *px = trace(frame, frame.ray(i, row));
    }
}

/// Brightness seen along direction `d` from the eye (the origin).
fn trace<const N: usize>(frame: &Frame<N>, d: Vec3) -> f32 {
    let Some((index, t)) = nearest_hit(frame, d) else {
        return frame.background;
    };
    let sphere = &frame.spheres[index];
    let p = d * t; // the hit point, relative to the eye
    let m = (p + sphere.oc) * sphere.inv_r; // (P - C) / r
    let v = -d / math::sqrt(d.dot(d));
    let l = frame.light;
    let g = Geometry {
        ml: m.dot(l),
        mv: m.dot(v),
        vl: v.dot(l),
    };
    let seen_from_inside = frame.hit == HitMode::Near && g.mv < 0.0;
    let lit = !seen_from_inside && g.ml > 0.0 && !occluded(frame, index, p);
    shade::brightness(
        g,
        lit,
        sphere.albedo,
        sphere.specular,
        sphere.shininess,
        frame.floor,
    )
}

/// The sphere with the smallest hit `t` along `d`, first listed on a tie.
pub(super) fn nearest_hit<const N: usize>(frame: &Frame<N>, d: Vec3) -> Option<(usize, f32)> {
    let a2 = d.dot(d);
    // Hits are finite, so the first one is below infinity.
    let (mut best_index, mut best_t) = (None, f32::INFINITY);
    for (index, sphere) in frame.spheres.iter().enumerate() {
        let Some(t) = hit(sphere, d, a2, frame.hit) else {
            continue;
        };
        if t < best_t {
            (best_index, best_t) = (Some(index), t);
        }
    }
    best_index.map(|index| (index, best_t))
}

/// MODEL.md's hit rule for one sphere: `t0` if it is in front of the eye,
/// else `t1`; the far mode takes `t1` alone. A grazing ray (`disc = 0`) hits.
fn hit(sphere: &Prepared, d: Vec3, a2: f32, mode: HitMode) -> Option<f32> {
    let b = d.dot(sphere.oc);
    let disc = b * b - a2 * sphere.c;
    if disc < 0.0 {
        return None;
    }
    let root = math::sqrt(disc);
    let t0 = (-b - root) / a2;
    let t1 = (-b + root) / a2;
    match mode {
        HitMode::Near if t0 > 0.0 => Some(t0),
        _ if t1 > 0.0 => Some(t1),
        _ => None,
    }
}

/// Whether the shadow ray from `p` (eye-relative) toward the light meets a
/// sphere other than the one hit, `skip`. Grazing (`disc = 0`) blocks.
fn occluded<const N: usize>(frame: &Frame<N>, skip: usize, p: Vec3) -> bool {
    let l = frame.light;
    frame.spheres.iter().enumerate().any(|(index, sphere)| {
        if index == skip {
            return false;
        }
        let oc = p + sphere.oc; // P - C
        let b = l.dot(oc);
        let c = oc.dot(oc) - sphere.r2;
        if c.abs() <= sphere.surface_tol {
            // `p` lies on this sphere's surface to within rounding (the
            // spheres touch or coincide there): with c = 0 the roots are
            // 0 and -2b, so the ray is blocked only if it heads inside.
            return b < 0.0;
        }
        let disc = b * b - c;
        disc >= 0.0 && -b + math::sqrt(disc) > 0.0
    })
}
