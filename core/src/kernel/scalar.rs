//! The reference kernel: one ray at a time, every sphere tested, with the
//! shared mathematics of [`trace`](super::trace) at `f32`.

use super::hit::{self, Origin};
use super::lanes::Real;
use super::ray::{Rays, Sample};
use super::trace::{Nearest, trace};
use crate::prepared::Prepared;
use crate::shade::Paint;

pub(crate) fn render_span<P: Paint>(
    pre: &Prepared<'_>,
    row: u32,
    x0: u32,
    sample: Sample,
    out: &mut [P],
) {
    let rays = Rays::new(pre, row, sample);
    for (i, px) in (x0..).zip(out.iter_mut()) {
        let every = |n: &mut Nearest<f32>| {
            for index in 0..pre.spheres.len() {
                n.test(pre, index);
            }
        };
        let surface = trace::<f32>(pre, rays.at(i), every, |skip, o, _| occluded(pre, skip, o));
        P::paint(pre, &surface, core::slice::from_mut(px));
    }
}

/// Whether the shadow ray from `o` toward the light meets a sphere other
/// than the one hit, `skip`.
fn occluded(pre: &Prepared<'_>, skip: u32, o: &Origin<f32>) -> bool {
    let l = pre.light;
    pre.spheres
        .iter()
        .enumerate()
        .any(|(index, ball)| index != skip as usize && f32::any(hit::shadow_ray(ball, o, l)))
}
