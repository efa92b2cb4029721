//! Which spheres a camera ray can hit, by pixel: each sphere's bounding
//! box on the image, and the boxes in order of their first row. Built once
//! per frame; the SIMD kernel then tests an eight-ray group only against
//! the spheres whose box covers it.
//!
//! The boxes are conservative: a sphere left out of a pixel's candidates
//! provably gives `disc < 0` for that pixel's ray *as the kernel computes
//! it in `f32`*, not only in exact arithmetic. Three paddings make sure:
//!
//! - the kernel's `disc = b^2 - a2 c` has a rounding error below
//!   `13 eps |D|^2 |oc|^2` (`eps = 2^-24`, three-term dot products, one
//!   product and one difference), so a ray whose exact distance to the
//!   centre exceeds `sqrt(r^2 + 32 eps |oc|^2)` cannot come out with
//!   `disc >= 0`;
//! - the kernel's ray direction `R q` (and the camera-space centre used
//!   here) are off the exact pixel direction by a few `eps` in angle, which
//!   moves the ray by at most `|oc| * 1e-6` at the sphere;
//! - the box edges are rounded outward to whole pixels, plus one pixel.
//!
//! A row finds the boxes it crosses without a per-row table: the boxes are
//! sorted by first row, and only those starting at most the tallest box's
//! height above the row can reach it (the few tallest boxes are kept
//! apart and checked on every row).
//!
//! A sphere that reaches the eye plane (so its image is unbounded, or it
//! contains the eye) is given the whole image: it is always tested.

use heapless::Vec;

use super::order;
use crate::math;
use crate::prepared::{Ball, Prepared};

/// A sphere's candidate pixels, inclusive on both ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PixelBox {
    /// First column.
    pub x0: u16,
    /// Last column.
    pub x1: u16,
    /// First row.
    pub y0: u16,
    /// Last row.
    pub y1: u16,
}

impl PixelBox {
    /// The box of a sphere that no pixel's ray can hit: no row lies in it.
    const NONE: PixelBox = PixelBox {
        x0: 1,
        x1: 0,
        y0: 1,
        y1: 0,
    };
}

/// A sphere that can be hit in one row, with its columns.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RowSphere {
    /// Index into the frame's spheres.
    pub index: u16,
    /// First candidate column.
    pub x0: u16,
    /// Last candidate column.
    pub x1: u16,
}

/// The per-frame screen-space bins: 10 bytes per sphere, whatever the
/// image size.
#[derive(Clone, Debug)]
pub(crate) struct ScreenBins<const N: usize> {
    /// One box per sphere of the frame, in the frame's order.
    boxes: Vec<PixelBox, N>,
    /// The spheres that some pixel may see: first the `tall` tallest boxes
    /// (at most [`TALL`]), then the others by their first row, so that
    /// the boxes a row meets are a short run found by binary search.
    by_top: Vec<u16, N>,
    tall: usize,
    /// The most rows a box of the sorted run spans, minus one.
    reach: u16,
}

/// The tallest boxes (a sphere filling the view, one around the eye) are
/// checked on every row, so that they do not lengthen every row's run.
const TALL: usize = 8;

/// The camera, as far as the boxes need it.
pub(crate) struct View {
    /// Focal length in pixels.
    pub focal: f64,
    /// Image width in pixels.
    pub width: u32,
    /// Image height in pixels.
    pub height: u32,
}

impl<const N: usize> ScreenBins<N> {
    /// Bins the spheres of `pre` for its camera.
    pub fn new(pre: &Prepared<Vec<Ball, N>>) -> Self {
        const { assert!(N <= 1 << 16, "sphere indices are stored as u16") };
        let view = &View {
            // Exact: the retina scale is a power of two.
            focal: f64::from(pre.focal) / f64::from(pre.retina_scale),
            width: pre.width,
            height: pre.height,
        };
        let spheres = &pre.spheres;
        let mut boxes = Vec::new();
        let mut by_top: Vec<u16, N> = Vec::new();
        for (index, sphere) in spheres.iter().enumerate() {
            // Neither push can fail: one entry per sphere, at most N.
            let b = pixel_box(sphere, view);
            if b.y0 <= b.y1 {
                let pushed = by_top.push(index as u16);
                debug_assert!(pushed.is_ok());
            }
            let pushed = boxes.push(b);
            debug_assert!(pushed.is_ok());
        }
        let height = |i: &u16| {
            let b: &PixelBox = &boxes[usize::from(*i)];
            b.y1 - b.y0
        };
        // The TALL tallest first (those taller than the (TALL+1)-th), then
        // the rest by first row.
        let tall = if by_top.len() <= TALL {
            by_top.len()
        } else {
            // The (TALL+1)-th tallest height (there are more boxes).
            let limit =
                order::nth_largest::<_, { TALL + 1 }>(by_top.iter().map(height), |a, b| a < b)
                    .unwrap_or(0);
            let key = |i: &u16| (height(i) <= limit, boxes[usize::from(*i)].y0, *i);
            order::sort_by(&mut by_top, |a, b| key(a) < key(b));
            by_top.iter().take_while(|i| height(i) > limit).count()
        };
        let reach = by_top[tall..].iter().map(height).max().unwrap_or(0);
        Self {
            boxes,
            by_top,
            tall,
            reach,
        }
    }

    /// Fills `out` with the spheres whose box meets row `row` between
    /// columns `x0` and `x1` (inclusive), in sphere order, with their
    /// columns clipped to that span.
    pub fn row(&self, row: u32, x0: u32, x1: u32, out: &mut Vec<RowSphere, N, u16>) {
        out.clear();
        let (tall, sorted) = self.by_top.split_at(self.tall);
        // Boxes that start more than `reach` rows above cannot reach `row`.
        let from = row.saturating_sub(u32::from(self.reach));
        let start = sorted.partition_point(|&i| u32::from(self.boxes[usize::from(i)].y0) < from);
        let run = sorted[start..]
            .iter()
            .take_while(|&&i| u32::from(self.boxes[usize::from(i)].y0) <= row);
        for &index in tall.iter().chain(run) {
            let b = self.boxes[usize::from(index)];
            if u32::from(b.y0) <= row
                && row <= u32::from(b.y1)
                && u32::from(b.x0) <= x1
                && x0 <= u32::from(b.x1)
            {
                // Cannot fail: at most one entry per sphere.
                let pushed = out.push(RowSphere {
                    index,
                    x0: b.x0.max(x0 as u16),
                    x1: b.x1.min(x1 as u16),
                });
                debug_assert!(pushed.is_ok());
            }
        }
        // Sphere order, for the first-listed rule on exact ties. The run is
        // short (the spheres one row crosses), so this is an insertion sort.
        order::sort_by(out, |a, b| a.index < b.index);
    }
}

/// The box of pixels whose rays may hit `sphere`; [`PixelBox::NONE`] when
/// none can.
fn pixel_box(sphere: &Ball, view: &View) -> PixelBox {
    pixel_box_or_whole(sphere, view).unwrap_or(PixelBox::NONE)
}

/// The box, `None` when no pixel can see the sphere.
pub(crate) fn pixel_box_or_whole(sphere: &Ball, view: &View) -> Option<PixelBox> {
    pixel_box_within(sphere, view, Reach::of(sphere))
}

/// A sphere's distance from the eye and its radius padded for the
/// rounding of the kernels' tests, in `f64`: what its pixel box and the
/// screen tiles' depth bound both start from (found once for the two).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Reach {
    /// `|C|`, the centre's distance from the eye.
    pub distance: f64,
    /// The padded radius.
    pub radius: f64,
}

impl Reach {
    #[inline]
    pub fn of(sphere: &Ball) -> Self {
        let distance2 = sphere.center.as_dvec3().length_squared();
        let distance = math::sqrt64(distance2);
        let r2 = f64::from(sphere.r2);
        Reach {
            distance,
            radius: math::sqrt64(r2 + PAD_DISC * distance2) + PAD_ANGLE * distance,
        }
    }
}

/// [`pixel_box_or_whole`] for a sphere of reach `reach`.
#[inline]
pub(crate) fn pixel_box_within(sphere: &Ball, view: &View, reach: Reach) -> Option<PixelBox> {
    let whole = whole_box(view);
    // The centre relative to the eye, in camera space.
    let (cx, cy, cz) = (
        f64::from(sphere.center.x),
        f64::from(sphere.center.y),
        f64::from(sphere.center.z),
    );
    let r = reach.radius;

    // Tangent planes through the eye containing the camera's y axis bound
    // the columns (x = k z); those containing the x axis bound the rows.
    let denom = cz * cz - r * r;
    if !(cz > r && denom > 0.0 && denom.is_finite()) {
        return Some(whole);
    }
    // One division for the four slopes: the box's margin of a pixel each
    // way is far above the few ulps this rounds differently (and in
    // software `f64`, on the Cortex-M, a division costs several products).
    let inv = 1.0 / denom;
    let slopes = |c: f64| {
        let root = math::sqrt64(c * c + denom);
        ((c * cz - r * root) * inv, (c * cz + r * root) * inv)
    };
    let span = |c: f64, size: u32| {
        let (lo, hi) = slopes(c);
        // Pixel i looks along q.x = i + 0.5 - size/2 = k f.
        let half = f64::from(size) / 2.0 - 0.5;
        let first = math::floor64(lo * view.focal + half) - 1.0;
        let last = math::ceil64(hi * view.focal + half) + 1.0;
        span_of(first, last, size)
    };
    let (Some(xs), Some(ys)) = (span(cx, view.width), span(cy, view.height)) else {
        return Some(whole);
    };
    let ((x0, x1), (y0, y1)) = (xs?, ys?);
    Some(PixelBox { x0, x1, y0, y1 })
}

/// The whole image of `view` as a box.
pub(crate) fn whole_box(view: &View) -> PixelBox {
    PixelBox {
        x0: 0,
        x1: (view.width - 1) as u16,
        y0: 0,
        y1: (view.height - 1) as u16,
    }
}

/// One axis of [`pixel_box_within`]'s box from the first and last pixel
/// of its span (unclamped) along an axis of `size` pixels: `None` where
/// an end is not finite (the box is then the whole image), `Some(None)`
/// where the span misses the image.
#[inline(always)]
pub(crate) fn span_of(first: f64, last: f64, size: u32) -> Option<Option<(u16, u16)>> {
    if !(first.is_finite() && last.is_finite()) {
        return None;
    }
    if last < 0.0 || first > f64::from(size - 1) {
        return Some(None);
    }
    Some(Some((
        first.max(0.0) as u16,
        last.min(f64::from(size - 1)) as u16,
    )))
}

/// `r^2` grows by this times `|oc|^2` to cover the rounding of `disc`
/// (`32 eps`, against the `13 eps` bound worked out above).
pub(crate) const PAD_DISC: f64 = 32.0 / (1u64 << 24) as f64;

/// The radius grows by this times the distance, to cover an angular error
/// of the ray direction (a few `eps`, held to `1e-6`).
pub(crate) const PAD_ANGLE: f64 = 1e-6;
