//! The reference kernel: one ray at a time, every sphere tested, with the
//! shared mathematics of [`trace`](super::trace) at `f32`.

use super::hit::{self, Origin, RowTerms};
use super::lanes::Real;
use super::ray::Rays;
use super::trace::trace;
use crate::prepared::{Balls, Prepared};
use crate::shade::{Paint, Samples};

pub(crate) fn render_span<B: Balls, P: Paint>(pre: &Prepared<B>, row: u32, x0: u32, out: &mut [P]) {
    let samples = Samples::new(pre.samples);
    let bg = P::background_lanes::<f32, B>(pre);
    for (i, px) in (x0..).zip(out.iter_mut()) {
        let mut acc = bg;
        for (k, sample) in samples.positions().enumerate() {
            let rays = Rays::new(pre, row, sample);
            let (qy, qz) = rays.yz();
            let every = pre
                .spheres
                .iter()
                .enumerate()
                .map(|(index, ball)| (index, RowTerms::new(ball, qy, qz)));
            let surface = trace::<f32, B>(pre, rays.at(i), every, |o, _| occluded(pre, o));
            acc = samples.add::<P, f32>(k, acc, P::paint(pre, &surface), bg);
        }
        P::store(samples.mean::<P, f32>(acc, bg), core::slice::from_mut(px));
    }
}

/// Whether the shadow ray from `o` toward the light meets a sphere other
/// than the one hit.
fn occluded<B: Balls>(pre: &Prepared<B>, o: &Origin<f32>) -> bool {
    let l = pre.light;
    (0..pre.spheres.len()).any(|j| f32::any(hit::shadow_ray(&pre.spheres, j, o, l)))
}
