//! The reference kernel: one ray at a time, every sphere tested, with the
//! shared mathematics of [`trace`](super::trace) at `f32`.

use super::hit::{self, Origin, RowTerms};
use super::lanes::Real;
use super::ray::Rays;
use super::trace::trace;
use crate::prepared::{Balls, Prepared};
use crate::shade::{Paint, Samples};

pub(crate) fn render_span<B: Balls, P: Paint>(pre: &Prepared<B>, row: u32, x0: u32, out: &mut [P]) {
    every_sphere::<f32, B, P>(pre, row, x0, out, |o, _| occluded(pre, o));
}

/// Groups of `R::LANES` pixels whose rays test every sphere, shadows by
/// `occluded` (as [`trace`] takes it): the reference at `f32`, and the
/// SIMD kernel's search for a frame without bins at `f32x8`.
#[inline(always)]
pub(crate) fn every_sphere<R: Real, B: Balls, P: Paint>(
    pre: &Prepared<B>,
    row: u32,
    x0: u32,
    out: &mut [P],
    mut occluded: impl FnMut(&Origin<R>, R::Mask) -> R::Mask,
) {
    let samples = Samples::new(pre.samples);
    let bg = P::background_lanes::<R, B>(pre);
    for (group, x) in out.chunks_mut(R::LANES).zip((x0..).step_by(R::LANES)) {
        let mut acc = bg;
        for (k, sample) in samples.positions().enumerate() {
            let rays = Rays::new(pre, row, sample);
            let (qy, qz) = rays.yz();
            let every = pre
                .spheres
                .iter()
                .enumerate()
                .map(|(index, ball)| (index, ball, RowTerms::new(ball, qy, qz)));
            let surface = trace::<R, B>(pre, rays.at(x), every, &mut occluded);
            acc = samples.add::<P, R>(k, acc, P::paint(pre, &surface), bg);
        }
        P::store(samples.mean::<P, R>(acc, bg), group);
    }
}

/// Whether the shadow ray from `o` toward the light meets a sphere other
/// than the one hit.
fn occluded<B: Balls>(pre: &Prepared<B>, o: &Origin<f32>) -> bool {
    let l = pre.light;
    (0..pre.spheres.len()).any(|j| f32::any(hit::shadow_ray(&pre.spheres, j, o, l)))
}
