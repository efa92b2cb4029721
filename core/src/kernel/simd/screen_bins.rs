//! Which spheres a camera ray can hit, by pixel: each sphere's bounding
//! box on the image, and the boxes in order of their first row. Built once
//! per frame; the SIMD kernel then tests an eight-ray group only against
//! the spheres whose box covers it.
//!
//! The boxes are conservative: a sphere left out of a pixel's candidates
//! provably gives `disc < 0` for that pixel's ray *as the kernel computes
//! it in `f32`*, not only in exact arithmetic. The sphere's radius is
//! padded for the form of the hit test its rays take (see
//! [`prepared`](crate::prepared) and `kernel/hit.rs`), then the box's
//! edges are rounded outward to whole pixels, plus one pixel:
//!
//! - an anchored sphere (the common case) decides a ray by
//!   `r^2 - |e|^2 + b^2 / a2`, within `UNSURE |e|^2` (about `8 eps |e|^2`,
//!   `eps = 2^-23`) of its exact value `r^2 - |perp|^2`, and `|e|` is at
//!   most `4 |perp|` through a lens that is not wide; inside that margin,
//!   and through wide lenses, it forms `perp` as a vector, off by a few
//!   `eps |C|`. So a ray farther than `r (1 + 2^-14) + 4e-6 |C|` from the
//!   centre cannot come out with `disc >= 0`: the padding grows with the
//!   radius and, slowly, with the distance (the camera-space centre's own
//!   rounding is in the second term too);
//! - a sphere the eye is near (`Ball::plain`,
//!   within 16 radii) takes the textbook `disc = b^2 - a2 c`, whose
//!   rounding is below `13 eps |q|^2 |oc|^2`: padded to
//!   `sqrt(r^2 + 32 eps |oc|^2) + 4e-6 |C|`, at most `5e-4 r` more.
//!
//! The old padding of every sphere by the textbook form's `sqrt(32 eps)
//! |oc|` (from before the anchored test) made a small sphere's box three
//! times as wide through a long lens: the 2^17 cloud seen from ten times
//! as far with a ten times longer lens filled the screen tiles' storage,
//! and the frame fell back to testing every sphere.
//!
//! A row finds the boxes it crosses without a per-row table: the boxes are
//! sorted by first row, and only those starting at most the tallest box's
//! height above the row can reach it (the few tallest boxes are kept
//! apart and checked on every row).
//!
//! A sphere the eye plane cuts has an unbounded image, but the image is
//! not the whole retina: its box is the part of the image its lines of
//! sight can reach (see [`pixel_box_within`]), and a sphere wholly behind
//! the eye has no box. A sphere around the eye is given the whole image:
//! it is always tested.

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

impl View {
    /// The view of the frame `pre` was prepared for.
    pub fn of<B>(pre: &Prepared<B>) -> Self {
        View {
            // Exact: the retina scale is a power of two.
            focal: f64::from(pre.focal) / f64::from(pre.retina_scale),
            width: pre.width,
            height: pre.height,
        }
    }
}

impl<const N: usize> ScreenBins<N> {
    /// Bins the spheres of `pre` for its camera.
    pub fn new(pre: &Prepared<Vec<Ball, N>>) -> Self {
        const { assert!(N <= 1 << 16, "sphere indices are stored as u16") };
        let view = &View::of(pre);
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
        // The module's note: the plain test's padding, or the anchored one.
        let radius = if sphere.plain {
            math::sqrt64(r2 + PAD_DISC * distance2)
        } else {
            math::sqrt64(r2) * PAD_REL
        };
        Reach {
            distance,
            radius: radius + PAD_ANGLE * distance,
        }
    }
}

/// [`pixel_box_or_whole`] for a sphere of reach `reach`.
///
/// Each axis is bounded on its own, by the lines through the eye in the
/// plane of that axis and the view axis (`x = k z` for the columns) that
/// meet the sphere's cross-section there: a ray through a pixel lies on
/// one such line for each axis. Lines, not rays: a line through a
/// sphere beside the eye plane meets it on one side of the eye or the
/// other, and whether the kernel's rounded `t` comes out positive is not
/// this box's to decide. The slopes that meet a disc are one interval
/// when the disc lies wholly in front of the eye plane or wholly behind it,
/// and the two outer ends of the slopes when the plane cuts it (a sphere
/// beside the eye: its lines are nearly perpendicular to the view, and most
/// such spheres are seen by no pixel). A sphere wholly behind the eye
/// has no pixel at all: every ray's `t` is negative where it meets it.
#[inline]
pub(crate) fn pixel_box_within(sphere: &Ball, view: &View, reach: Reach) -> Option<PixelBox> {
    // The centre relative to the eye, in camera space.
    let (cx, cy, cz) = (
        f64::from(sphere.center.x),
        f64::from(sphere.center.y),
        f64::from(sphere.center.z),
    );
    let r = reach.radius;
    if behind(cz, r) {
        return None;
    }
    let denom = cz * cz - r * r;
    // One division shared by the axes' larger slopes (in software `f64`,
    // on the Cortex-M, a division costs several products).
    let inv = 1.0 / denom;
    let axis = |c: f64, size: u32| {
        let (radicand, m) = (c * c + denom, c * cz);
        let rr = r * math::sqrt64(radicand);
        let (k1, k2) = slopes(c, m, rr, r, inv);
        let ends = pixel_ends(k1.min(k2), k1.max(k2), view.focal, size);
        (lines_defined(denom, radicand, c, cz, r), ends)
    };
    box_of(
        denom > 0.0,
        axis(cx, view.width),
        axis(cy, view.height),
        view,
    )
}

/// The box of a sphere `front` of the eye plane or not, from each axis's
/// [`lines_defined`] and [`pixel_ends`] (see [`axis_span`]); `None` when
/// no pixel is left.
#[inline(always)]
pub(crate) fn box_of(
    front: bool,
    (x_defined, x_ends): (bool, [f64; 4]),
    (y_defined, y_ends): (bool, [f64; 4]),
    view: &View,
) -> Option<PixelBox> {
    let (x0, x1) = axis_span(x_defined, front, x_ends, view.width)?;
    let (y0, y1) = axis_span(y_defined, front, y_ends, view.height)?;
    Some(PixelBox { x0, x1, y0, y1 })
}

/// Whether a sphere of centre depth `cz` and padded radius `r` lies wholly
/// behind the eye. No ray's `t` then comes out positive in the kernel's
/// `f32` either: a ray whose computed `disc` is not negative passes within
/// the padded radius (the module's note), so its farther root lies behind
/// the eye by at least the padding's `4e-6 |C|` ([`PAD_ANGLE`]), far above
/// the few `eps |C|` the root rounds by.
#[inline(always)]
pub(crate) fn behind(cz: f64, r: f64) -> bool {
    cz + r < 0.0
}

/// The two slopes `k` of the lines `x = k z` through the eye tangent to
/// the disc of centre `(c, cz)` and radius `r` (`rr = r sqrt(c^2 + cz^2 -
/// r^2)`, `m = c cz`, `inv = 1 / (cz^2 - r^2)`), in either order. The
/// textbook `(m -/+ rr) inv` loses the smaller slope to cancellation when
/// `m` and `rr` are close, which they are for a disc that nearly touches
/// the eye plane; the larger one's numerator adds like signs, and the
/// smaller is the product of the two (`(c^2 - r^2) inv`) over it.
#[inline(always)]
pub(crate) fn slopes(c: f64, m: f64, rr: f64, r: f64, inv: f64) -> (f64, f64) {
    let big = if m < 0.0 { m - rr } else { m + rr };
    (big * inv, (c * c - r * r) / big)
}

/// Whether [`slopes`] are defined and well rounded: the eye plane is not
/// within `2^-32` (relative) of grazing the disc (a slope near infinity),
/// and the eye is not within as much of the disc's edge or inside it (the
/// square root's argument near 0 or below, where it would amplify
/// rounding, or where every line meets the disc). Otherwise the axis is
/// whole, and `false` for a NaN.
#[inline(always)]
pub(crate) fn lines_defined(denom: f64, radicand: f64, c: f64, cz: f64, r: f64) -> bool {
    let (zz, rr2) = (cz * cz, r * r);
    denom.abs() > SLIVER * (zz + rr2) && radicand > SLIVER * (c * c + zz + rr2)
}

/// The relative margin of [`lines_defined`].
pub(crate) const SLIVER: f64 = 1.0 / (1u64 << 32) as f64;

/// The pixel ends of slopes `lo <= hi` along an axis of `size` pixels:
/// `[floor(lo) - 1, ceil(lo) + 1, floor(hi) - 1, ceil(hi) + 1]` in pixels,
/// a pixel of margin each way.
#[inline(always)]
pub(crate) fn pixel_ends(lo: f64, hi: f64, focal: f64, size: u32) -> [f64; 4] {
    // Pixel i looks along q.x = i + 0.5 - size/2 = k f.
    let half = f64::from(size) / 2.0 - 0.5;
    let (lo, hi) = (lo * focal + half, hi * focal + half);
    [
        math::floor64(lo) - 1.0,
        math::ceil64(lo) + 1.0,
        math::floor64(hi) - 1.0,
        math::ceil64(hi) + 1.0,
    ]
}

/// One axis of a box: the pixels between the slopes' ends when the disc
/// is `front` of (or wholly behind) the eye plane, those outside them when
/// the plane cuts it (the hull of the two runs: the whole axis when both
/// are on the image), the whole axis when the slopes are not `defined` or
/// not finite; `None` when no pixel of the axis is left.
#[inline]
pub(crate) fn axis_span(
    defined: bool,
    front: bool,
    [lo_first, lo_last, hi_first, hi_last]: [f64; 4],
    size: u32,
) -> Option<(u16, u16)> {
    let (before, after) = (-1.0, f64::from(size));
    // One span for `span_of` (one call is less code on a microcontroller,
    // where these comparisons are software `f64`).
    let (first, last) = if !defined {
        (f64::NAN, f64::NAN)
    } else if front {
        (lo_first, hi_last)
    } else if !(lo_last.is_finite() && hi_first.is_finite()) {
        (before, after)
    } else {
        // The runs [.., lo_last] and [hi_first, ..], or their hull.
        match (lo_last >= 0.0, hi_first <= after - 1.0) {
            (true, true) => (before, after),
            (true, false) => (before, lo_last),
            (false, true) => (hi_first, after),
            (false, false) => return None,
        }
    };
    span_of(first, last, size)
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

/// The pixels from `first` to `last` (unclamped) along an axis of `size`
/// pixels: all of them where an end is not finite, `None` where the span
/// misses the axis.
#[inline(always)]
pub(crate) fn span_of(first: f64, last: f64, size: u32) -> Option<(u16, u16)> {
    if !(first.is_finite() && last.is_finite()) {
        return Some((0, (size - 1) as u16));
    }
    if last < 0.0 || first > f64::from(size - 1) {
        return None;
    }
    Some((first.max(0.0) as u16, last.min(f64::from(size - 1)) as u16))
}

/// `r^2` grows by this times `|oc|^2` to cover the rounding of the plain
/// `disc` (`32 eps`, against the `13 eps` bound of the module's note).
pub(crate) const PAD_DISC: f64 = 32.0 / (1u64 << 24) as f64;

/// An anchored sphere's radius grows by this factor, for the rounding of
/// its `disc` (`1 + 2^-14`, against about `1 + 8 UNSURE = 1 + 8e-6`).
pub(crate) const PAD_REL: f64 = 1.0 + 1.0 / (1u64 << 14) as f64;

/// The radius grows by this times the distance, for an offset of the
/// centre from a ray that is rounding, not geometry: the camera-space
/// centre's own, and the `perp` vector's (a few `eps |C|` each, `eps =
/// 2^-23`), held to `4e-6`.
pub(crate) const PAD_ANGLE: f64 = 4e-6;
