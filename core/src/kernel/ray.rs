//! Camera rays, for one or eight pixels at a time.

use super::lanes::{Real, V3};
use crate::prepared::{Balls, Prepared};

/// Where inside its pixel a ray passes, in pixel units from the pixel's
/// top-left corner: `((u + 0.5) / n, (v + 0.5) / n)` for sample `(u, v)`
/// of an `n x n` grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Sample {
    pub x: f32,
    pub y: f32,
}

impl Sample {
    /// The pixel's centre: the one ray of `samples = 1`.
    #[cfg(test)]
    pub const CENTRE: Sample = Sample { x: 0.5, y: 0.5 };

    /// Sample `(u, v)` of the `n x n` grid.
    pub fn grid(u: u32, v: u32, n: u32) -> Self {
        let n = n as f32;
        Self {
            x: (u as f32 + 0.5) / n,
            y: (v as f32 + 0.5) / n,
        }
    }
}

/// What every ray of one row (and one sample position) shares. The rays
/// are in camera space: pixel `(i, j)` looks along its retina point
/// `q = (i + sample.x - W/2, j + sample.y - H/2, f)`, scaled.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Rays {
    /// `sample.x - W/2`, scaled later with the column.
    x_origin: f32,
    /// The row's scaled `q.y`.
    qy: f32,
    /// The scaled focal length: every ray's `q.z`.
    qz: f32,
    scale: f32,
}

impl Rays {
    pub fn new<B: Balls>(pre: &Prepared<B>, row: u32, sample: Sample) -> Self {
        let scale = pre.retina_scale;
        Self {
            x_origin: sample.x - pre.width as f32 / 2.0,
            qy: (row as f32 + (sample.y - pre.height as f32 / 2.0)) * scale,
            qz: pre.focal,
            scale,
        }
    }

    /// The row's `q.y` and `q.z`, shared by all its rays.
    pub fn yz(&self) -> (f32, f32) {
        (self.qy, self.qz)
    }

    /// The rays of the `R::LANES` pixels after those of `q` (which
    /// [`Rays::at`] gave for some column): the same values as `at` gives
    /// for the next column group, for one addition. Exactly: every
    /// `q.x / scale` is a multiple of `1 / 32` below `2^15` (columns below
    /// 16384, at most 16 samples), as is the step, and the scale is a power
    /// of two, so no sum rounds.
    #[inline]
    pub fn next<R: Real>(&self, q: V3<R>) -> V3<R> {
        V3 {
            x: q.x + R::splat(R::LANES as f32 * self.scale),
            ..q
        }
    }

    /// The rays of the `R::LANES` pixels starting at column `x`.
    #[inline]
    pub fn at<R: Real>(&self, x: u32) -> V3<R> {
        let qx = (R::splat(x as f32) + R::lane_offsets() + R::splat(self.x_origin))
            * R::splat(self.scale);
        V3 {
            x: qx,
            y: R::splat(self.qy),
            z: R::splat(self.qz),
        }
    }
}
