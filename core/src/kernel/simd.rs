//! The eight-lane kernel: eight consecutive pixels of a row per `f32x8`
//! group, structure of arrays, with masks and blends where the scalar
//! kernel branches. Read it next to `scalar.rs`: the steps are the same.
//!
//! The mathematics is [`trace`](super::trace)'s, shared with the scalar
//! kernel; what is the SIMD kernel's own is the search. Unlike the scalar
//! reference it does not test every sphere with every ray. Two per-frame
//! structures, the [`Bins`] built beside the prepared scene, narrow the
//! search, both conservative for the kernel's own rounding (a sphere is
//! left out only where it provably cannot be hit), so the image is the
//! same bit for bit as testing every sphere:
//!
//! - screen tiles ([`bins`]): each sphere's bounding box on the image
//!   entered into the square tiles it meets, each tile's list sorted by a
//!   lower bound `t_near` of the sphere's hit `t`. A group of eight pixels
//!   walks its tile's list (two merged where it straddles tiles), tests the
//!   spheres whose box covers it, and stops at the first whose `t_near`
//!   exceeds its lanes' best hit. A group whose tiles are empty is
//!   background without a single intersection test; spheres whose image
//!   is unbounded (the prefix) are tested by every group.
//! - a light grid ([`bins`]): each sphere's shadow in the plane
//!   perpendicular to the light, a padded square entered into a uniform
//!   grid, each cell's list sorted by the sphere's reach toward the light
//!   (`l_hi`): a group's shadow rays walk the cell they start in (one walk
//!   per distinct cell) and stop at the first sphere wholly behind their
//!   starts. With at most [`SHADOW_EVERY_MAX`] spheres, shadow rays test
//!   them all instead (measured crossover).
//!
//! Candidates may come in any order: [`Nearest`] keeps per lane the
//! smallest `t` and, on an exact tie, the sphere listed first in the
//! scene (its `order`), as the reference's in-order search does.
//! `tests.rs` checks the binned search against [`Search::Every`] bit for
//! bit. Without bins (a frame prepared for the scalar kernel) the SIMD
//! kernel tests every sphere.

pub(crate) mod bins;
#[cfg(test)]
mod tests;

use wide::{f32x8, u32x8};

pub(crate) use self::bins::{Bins, Layout, PixelBox};
use super::hit::{self, Origin};
use super::lanes::{Real, V3};
use super::ray::{Rays, Sample};
use super::trace::{Nearest, trace};
use crate::prepared::Prepared;
use crate::shade::{Paint, Surface};

const LANES: usize = 8;

/// Up to this many spheres, a group's shadow rays test every sphere
/// instead of querying the light grid (measured: with 1 to 4 spheres that
/// is 30 to 50% faster, at 5 even, beyond slower; see the benches' README).
const SHADOW_EVERY_MAX: usize = 4;

/// How a group finds the spheres to test.
#[cfg(test)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Search {
    /// Through the screen tiles and the light grid.
    Binned,
    /// Every sphere of the frame, in order: the plain search, kept for
    /// checking the bins against and for frames without bins.
    Every,
}

pub(crate) fn render_span<P: Paint>(
    pre: &Prepared<'_>,
    bins: Option<Bins<'_>>,
    row: u32,
    x0: u32,
    sample: Sample,
    out: &mut [P],
) {
    let rays = Rays::new(pre, row, sample);
    let Some(bins) = bins else {
        for (group, x) in out.chunks_mut(LANES).zip((x0..).step_by(LANES)) {
            let every = |n: &mut Nearest<f32x8>| {
                for index in 0..pre.spheres.len() {
                    n.test(pre, index);
                }
            };
            let s = trace_group(pre, None, rays.at(x), every);
            P::paint(pre, &s, group);
        }
        return;
    };
    let ty = bins.tile_y(row);
    let background = P::background(pre);
    let tiles = bins.row(ty);
    let prefix = bins.layout.prefix;
    // A row whose tiles under the span are all empty: background.
    let span_last = x0 + out.len() as u32 - 1;
    if prefix == 0 && tiles.empty(bins.tile_x(x0), bins.tile_x(span_last)) {
        out.fill(background);
        return;
    }
    // A last, partial group: the lanes past the end are real rays just off
    // the span (harmless to trace), and only the lanes inside are stored.
    // Groups in a run of empty tiles are background, filled at once.
    let mut blank_until = x0;
    for (group, x) in out.chunks_mut(LANES).zip((x0..).step_by(LANES)) {
        let last = x + LANES as u32 - 1;
        if last < blank_until {
            group.fill(background);
            continue;
        }
        let (tx0, tx1) = (bins.tile_x(x), bins.tile_x(last));
        let (a, b) = (
            tiles.tile(tx0),
            if tx1 != tx0 { tiles.tile(tx1) } else { &[][..] },
        );
        if prefix == 0 && a.is_empty() && b.is_empty() {
            // The empty tiles from tx1 on: background up to their end.
            let mut tx = tx1 + 1;
            while tx < bins.tiles_x() && tiles.tile(tx).is_empty() {
                tx += 1;
            }
            blank_until = tx << bins.layout.shift;
            group.fill(background);
            continue;
        }
        let mut merged = Merged {
            bins,
            a,
            b,
            i: 0,
            j: 0,
        };
        let covers = |bx: PixelBox| {
            u32::from(bx.y0) <= row
                && row <= u32::from(bx.y1)
                && u32::from(bx.x0) <= last
                && x <= u32::from(bx.x1)
        };
        // The first sphere whose box covers the group; none (and nothing
        // tested by every group): background, without a single test.
        let first = merged.by_ref().find(|&(_, bx, _)| covers(bx));
        if prefix == 0 && first.is_none() {
            group.fill(background);
            continue;
        }
        let search = |n: &mut Nearest<f32x8>| {
            for index in 0..prefix {
                n.test(pre, index);
            }
            let Some((first, _, _)) = first else { return };
            // The lanes' farthest best hit, found only when a candidate
            // needs it (a NaN until then: no comparison with it is true).
            let mut limit = f32::NAN;
            let mut changed = n.test(pre, first);
            for (pos, bx, t_near) in merged {
                if changed {
                    limit = highest(n.t);
                    changed = false;
                }
                if t_near > limit {
                    break;
                }
                if covers(bx) {
                    changed = n.test(pre, pos);
                }
            }
        };
        let s = trace_group(pre, Some(bins), rays.at(x), search);
        P::paint(pre, &s, group);
    }
}

/// Two tile lists merged by depth bound (each is sorted by it): the
/// spheres with their boxes and bounds, in order of `t_near`. A sphere in
/// both lists may come twice (testing it again changes nothing).
struct Merged<'a> {
    bins: Bins<'a>,
    a: &'a [u32],
    b: &'a [u32],
    i: usize,
    j: usize,
}

impl Iterator for Merged<'_> {
    type Item = (usize, PixelBox, f32);

    #[inline]
    fn next(&mut self) -> Option<Self::Item> {
        let at = |list: &[u32], k: usize| {
            list.get(k).map(|&p| {
                let (bx, t) = self.bins.record(p as usize);
                (p as usize, bx, t)
            })
        };
        match (at(self.a, self.i), at(self.b, self.j)) {
            (Some(p), Some(q)) => {
                if p.2 <= q.2 {
                    self.i += 1;
                    Some(p)
                } else {
                    self.j += 1;
                    Some(q)
                }
            }
            (Some(p), None) => {
                self.i += 1;
                Some(p)
            }
            (None, Some(q)) => {
                self.j += 1;
                Some(q)
            }
            (None, None) => None,
        }
    }
}

/// Renders with `search` regardless of the frame's bins, for the tests
/// that compare the two searches.
#[cfg(test)]
pub(crate) fn render_span_with<P: Paint>(
    pre: &Prepared<'_>,
    bins: Bins<'_>,
    row: u32,
    x0: u32,
    out: &mut [P],
    search: Search,
) {
    match search {
        Search::Binned => render_span(pre, Some(bins), row, x0, Sample::CENTRE, out),
        Search::Every => render_span(pre, None, row, x0, Sample::CENTRE, out),
    }
}

/// The shared trace, with this kernel's shadow search.
#[inline]
fn trace_group(
    pre: &Prepared<'_>,
    bins: Option<Bins<'_>>,
    q: V3<f32x8>,
    search: impl FnOnce(&mut Nearest<f32x8>),
) -> Surface<f32x8> {
    trace(pre, q, search, |skip, o, active| {
        occluded(pre, bins, skip, o, active)
    })
}

/// Per lane of `active`: whether the shadow ray from `o` toward the light
/// meets a sphere other than the lane's own (`skip`).
#[inline]
fn occluded(
    pre: &Prepared<'_>,
    bins: Option<Bins<'_>>,
    skip: u32x8,
    o: &Origin<f32x8>,
    active: f32x8,
) -> f32x8 {
    let l = pre.light;
    let mut blocked = f32x8::ZERO;
    // Below the crossover, testing every sphere beats finding the few.
    let bins = bins.filter(|_| pre.spheres.len() > SHADOW_EVERY_MAX);
    let Some(bins) = bins else {
        for index in 0..pre.spheres.len() {
            let meets = hit::shadow_ray(&pre.spheres[index], o, l)
                & f32x8::index_ne(skip, f32x8::splat_index(index));
            blocked |= meets;
            if (active & !blocked).none() {
                break;
            }
        }
        return blocked;
    };
    let p = o.p;
    let (valid, cu, cw) = bins.cells(p.dot_one(bins.layout.u), p.dot_one(bins.layout.w));
    let valid = valid & active;
    if valid.none() {
        return blocked;
    }
    let pl = p.dot_one(l);
    let (cu, cw) = (cu.to_array(), cw.to_array());
    let bits = valid.to_bitmask();
    let first = bits.trailing_zeros() as usize;
    // Most groups' shadow rays all start in one cell: one walk. Otherwise
    // one walk per cell, for the lanes starting in it.
    let same = valid
        & f32x8::from_array(cu).simd_eq(f32x8::splat(cu[first]))
        & f32x8::from_array(cw).simd_eq(f32x8::splat(cw[first]));
    let mut todo = bits;
    let mut mask = if same.to_bitmask() == bits {
        valid
    } else {
        f32x8::ZERO
    };
    let mut k = first;
    loop {
        if mask.none() {
            // The lanes of lane k's cell.
            let lanes: [f32; LANES] = core::array::from_fn(|m| {
                let in_cell = todo & (1 << m) != 0 && cu[m] == cu[k] && cw[m] == cw[k];
                if in_cell {
                    f32::from_bits(u32::MAX)
                } else {
                    0.0
                }
            });
            mask = f32x8::from_array(lanes);
        }
        todo &= !mask.to_bitmask();
        let cell = bins.cell_of(cu[k], cw[k]);
        let l_lo = lowest(mask.select(pl, f32x8::splat(f32::INFINITY)));
        for &pos in bins.light_cell(cell) {
            let pos = pos as usize;
            if bins.l_hi(pos) < l_lo {
                break;
            }
            let meets = hit::shadow_ray(&pre.spheres[pos], o, l)
                & f32x8::index_ne(skip, f32x8::splat_index(pos))
                & mask;
            blocked |= meets;
            if (mask & !blocked).none() {
                break;
            }
        }
        if todo == 0 {
            return blocked;
        }
        k = todo.trailing_zeros() as usize;
        mask = f32x8::ZERO;
    }
}

/// The smallest lane, by halving with lane shuffles.
#[inline]
fn lowest(x: f32x8) -> f32 {
    let x = x.fast_min(x.shuffle(u32x8::from_array([4, 5, 6, 7, 0, 1, 2, 3])));
    let x = x.fast_min(x.shuffle(u32x8::from_array([2, 3, 0, 1, 2, 3, 0, 1])));
    let x = x.fast_min(x.shuffle(u32x8::from_array([1, 0, 1, 0, 1, 0, 1, 0])));
    x.as_array()[0]
}

/// The largest lane.
#[inline]
fn highest(x: f32x8) -> f32 {
    -lowest(-x)
}
