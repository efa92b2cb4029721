//! The eight-lane kernel: eight consecutive pixels of a row per `f32x8`
//! group, structure of arrays, with masks and blends where the scalar
//! kernel branches. Read it next to `scalar.rs`: the steps are the same.
//!
//! Unlike the scalar reference it does not test every sphere with every
//! ray. Two per-frame structures, built by [`Frame::new`], narrow the
//! search, both conservative for the kernel's own rounding (a sphere is
//! left out only where it provably cannot be hit), so the image is the
//! same bit for bit as testing every sphere:
//!
//! - [`screen_bins`]: each sphere's bounding box on the image, sorted by
//!   first row. A row keeps the spheres whose box it crosses, a chunk of
//!   the row the ones that reach its columns, and a group of eight pixels
//!   tests only those that cover it. A group that no box covers is
//!   background without a single intersection test.
//! - [`light_bins`]: each sphere's shadow in the plane perpendicular to
//!   the light, sorted along one axis of that plane: a group's shadow rays
//!   test only the spheres whose shadow overlaps theirs. A row caches the
//!   candidates of a slightly wider query for the groups that follow
//!   ([`ShadowCache`]); with at most [`SHADOW_EVERY_MAX`] spheres, shadow
//!   rays test them all instead (measured crossover).
//!
//! Candidates are visited in sphere order, so an exact tie in `t` goes to
//! the first listed sphere, as in the reference. `tests.rs` checks the
//! binned search against [`Search::Every`] bit for bit.

pub(crate) mod light_bins;
pub(crate) mod screen_bins;
#[cfg(test)]
mod tests;

use heapless::Vec;
use wide::{f32x8, u32x8};

use self::light_bins::{LightBins, Query};
use self::screen_bins::RowSphere;
use super::pow::{pow, pow_uniform};
use super::vec3x8::Vec3x8;
use crate::frame::{Frame, HitMode, Prepared};
use crate::math::sqrt8 as sqrt;

const LANES: usize = 8;

/// Up to this many spheres, a group's shadow rays test every sphere
/// instead of querying the light bins (measured: with 1 to 4 spheres that
/// is 30 to 50% faster, at 5 even, beyond slower; see the README's
/// performance section).
const SHADOW_EVERY_MAX: usize = 4;

/// Pixels of a row that share one candidate list: the row's list is
/// filtered once per chunk, then each group filters the short result.
const CHUNK: usize = 64;

/// How a group finds the spheres to test.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Search {
    /// Through the screen and light bins.
    Binned,
    /// Every sphere of the frame, in order: the plain search, kept for
    /// checking the bins against.
    #[cfg_attr(not(test), allow(dead_code))]
    Every,
}

pub(crate) fn render_span<const N: usize>(frame: &Frame<N>, row: u32, x0: u32, out: &mut [f32]) {
    render_span_with(frame, row, x0, out, Search::Binned);
}

pub(crate) fn render_span_with<const N: usize>(
    frame: &Frame<N>,
    row: u32,
    x0: u32,
    out: &mut [f32],
    search: Search,
) {
    if search == Search::Every {
        let rays = RowRays::new(frame, row);
        let mut cache = ShadowCache::new();
        for (group, x) in out.chunks_mut(LANES).zip((x0..).step_by(LANES)) {
            store(
                group,
                trace(
                    frame,
                    rays.at(x),
                    0..frame.spheres.len(),
                    search,
                    &mut cache,
                ),
            );
        }
        return;
    }
    let background = frame.background;
    let last = x0 + out.len() as u32 - 1;
    // Both lists are filled in place: a `heapless::Vec` of capacity N is
    // large, and returning one by value copies all of it.
    let mut row_spheres: Vec<RowSphere, N> = Vec::new();
    frame.screen.row(row, x0, last, &mut row_spheres);
    if row_spheres.is_empty() {
        out.fill(background);
        return;
    }
    let rays = RowRays::new(frame, row);
    let mut cache = ShadowCache::new();
    let mut local: Vec<RowSphere, N> = Vec::new();
    let mut chunk_x = x0;
    for chunk in out.chunks_mut(CHUNK) {
        let chunk_last = chunk_x + chunk.len() as u32 - 1;
        local.clear();
        for s in &row_spheres {
            if u32::from(s.x0) <= chunk_last && chunk_x <= u32::from(s.x1) {
                // Cannot fail: a subset of the row's list.
                let _ = local.push(*s);
            }
        }
        if local.is_empty() {
            chunk.fill(background);
        } else {
            let mut x = chunk_x;
            // A last, partial group: the lanes past the end are real rays
            // just off the span (harmless to trace), and only the lanes
            // inside are stored.
            for group in chunk.chunks_mut(LANES) {
                let group_last = x + LANES as u32 - 1;
                let candidates = local
                    .iter()
                    .filter(move |s| u32::from(s.x0) <= group_last && x <= u32::from(s.x1))
                    .map(|s| usize::from(s.index));
                store(
                    group,
                    trace(frame, rays.at(x), candidates, search, &mut cache),
                );
                x += LANES as u32;
            }
        }
        chunk_x += chunk.len() as u32;
    }
}

/// Stores the lanes of `b` that `group` (eight pixels or the last few of
/// a span) has room for.
#[inline]
fn store(group: &mut [f32], b: f32x8) {
    match <&mut [f32; LANES]>::try_from(&mut *group) {
        // A whole group: one store, not a call to `memcpy` of unknown size.
        Ok(whole) => *whole = b.to_array(),
        Err(_) => group.copy_from_slice(&b.as_array()[..group.len()]),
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

/// Brightness seen along eight directions `d` from the eye, testing the
/// spheres `candidates` (in sphere order) only.
#[inline]
fn trace<const N: usize>(
    frame: &Frame<N>,
    d: Vec3x8,
    candidates: impl Iterator<Item = usize>,
    search: Search,
    cache: &mut ShadowCache,
) -> f32x8 {
    let background = f32x8::splat(frame.background);
    let (index, t) = nearest_hit(frame, d, candidates);
    let hit = t.simd_lt(f32x8::splat(f32::INFINITY));
    let hit_bits = hit.to_bitmask();
    if hit_bits == 0 {
        return background;
    }
    // The sphere each lane sees. A lane that missed reads the first hit
    // lane's sphere and is blended away at the end.
    let first = index.as_array()[hit_bits.trailing_zeros() as usize];
    let index = hit.select(index, f32x8::splat(first));
    let uniform = index.simd_ne(f32x8::splat(first)).none();
    let sphere = if uniform {
        Lanes::splat(&frame.spheres[first as usize])
    } else {
        Lanes::gather(&frame.spheres, index)
    };

    let t = hit.select(t, f32x8::ZERO);
    let p = d * t; // hit points, relative to the eye
    let m = (p + sphere.oc) * sphere.inv_r;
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
    let floor = f32x8::splat(frame.floor);
    if facing.none() {
        return hit.select(floor, background);
    }
    let lit = facing & !occluded(frame, index, p, facing, search, cache);
    if lit.none() {
        return hit.select(floor, background);
    }

    // Shading, as in `shade::brightness`, with the same two clamps.
    let cgl = f32x8::splat(2.0) * ml * mv - vl;
    let glossy = lit & cgl.simd_gt(f32x8::ZERO) & sphere.specular.simd_gt(f32x8::ZERO);
    let spec = if glossy.none() {
        f32x8::ZERO
    } else {
        let x = cgl.fast_min(f32x8::ONE);
        let x_n = if uniform {
            pow_uniform(x, frame.spheres[first as usize].shininess)
        } else {
            pow(x, sphere.shininess)
        };
        glossy.select(x_n, f32x8::ZERO)
    };
    let reflectance =
        (sphere.specular * spec + (f32x8::ONE - sphere.specular) * ml).fast_min(f32x8::ONE);
    let b = lit.select(floor + sphere.albedo * reflectance, floor);
    hit.select(b, background)
}

/// Per lane: the index of the sphere with the smallest hit `t` (first
/// listed on a tie, given `candidates` in sphere order), and that `t`, or
/// infinity where nothing is hit.
#[inline]
fn nearest_hit<const N: usize>(
    frame: &Frame<N>,
    d: Vec3x8,
    candidates: impl Iterator<Item = usize>,
) -> (f32x8, f32x8) {
    let inf = f32x8::splat(f32::INFINITY);
    let a2 = d.dot(d);
    let inv_a2 = f32x8::ONE / a2;
    let mut best_t = inf;
    let mut best_index = f32x8::ZERO;
    for index in candidates {
        let sphere = &frame.spheres[index];
        let b = d.dot_one(sphere.oc);
        let disc = b * b - a2 * f32x8::splat(sphere.c);
        let grazing_or_hit = disc.simd_ge(f32x8::ZERO);
        if grazing_or_hit.none() {
            continue;
        }
        let root = sqrt(disc.fast_max(f32x8::ZERO));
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
/// meets a sphere other than the lane's own (`skip`, an index as `f32`).
///
/// `-b + sqrt(b^2 - c) > 0` is tested as `b < 0 or c < 0` (given
/// `disc >= 0`), the same condition without the square root. Where `p`
/// lies on the sphere's surface to within rounding (`|c| <= surface_tol`,
/// as in the scalar kernel) `c` is taken as 0: blocked only if `b < 0`.
#[inline]
fn occluded<const N: usize>(
    frame: &Frame<N>,
    skip: f32x8,
    p: Vec3x8,
    active: f32x8,
    search: Search,
    cache: &mut ShadowCache,
) -> f32x8 {
    let l = frame.light;
    let mut blocked = f32x8::ZERO;
    let test = |index: usize| {
        let sphere = &frame.spheres[index];
        let oc = p + Vec3x8::splat(sphere.oc); // P - C
        let b = oc.dot_one(l);
        let c = oc.dot(oc) - f32x8::splat(sphere.r2);
        let disc = b * b - c;
        let on_surface = c.abs().simd_le(f32x8::splat(sphere.surface_tol));
        let inward = b.simd_lt(f32x8::ZERO);
        let crosses = disc.simd_ge(f32x8::ZERO) & (inward | c.simd_lt(f32x8::ZERO));
        let meets = on_surface.select(inward, crosses) & skip.simd_ne(f32x8::splat(index as f32));
        blocked |= meets;
        (active & !blocked).none()
    };
    // Below the crossover, testing every sphere beats finding the few.
    let search = if frame.spheres.len() <= SHADOW_EVERY_MAX {
        Search::Every
    } else {
        search
    };
    match search {
        Search::Every => {
            let _ = (0..frame.spheres.len()).any(test);
        }
        Search::Binned => {
            let bins = &frame.shadow;
            let (inf, neg_inf) = (f32x8::splat(f32::INFINITY), f32x8::splat(f32::NEG_INFINITY));
            let pu = p.dot_one(bins.u);
            let pw = p.dot_one(bins.w);
            let query = Query {
                u_lo: lowest(active.select(pu, inf)),
                u_hi: highest(active.select(pu, neg_inf)),
                w_lo: lowest(active.select(pw, inf)),
                w_hi: highest(active.select(pw, neg_inf)),
                l_lo: lowest(active.select(p.dot_one(l), inf)),
            };
            if !cache.covers(query) {
                cache.refill(bins, query);
            }
            if cache.overflowed {
                bins.any(query, test);
            } else {
                let _ = cache.list.iter().map(|&i| usize::from(i)).any(test);
            }
        }
    }
    blocked
}

/// Most candidates a [`ShadowCache`] keeps.
const CACHED: usize = 16;

/// The shadow candidates of a region of the light's plane, reused by the
/// next groups of a row: neighbouring pixels' shadow rays start close
/// together, so a query a little wider than one group's serves several.
/// A superset of each group's own candidates, so nothing is lost.
struct ShadowCache {
    /// The region (and depth) the list is complete for; empty at first.
    bounds: Query,
    list: Vec<u16, CACHED>,
    /// More than `CACHED` candidates: query the bins for each group while
    /// inside `bounds`.
    overflowed: bool,
}

impl ShadowCache {
    fn new() -> Self {
        Self {
            bounds: Query {
                u_lo: f32::INFINITY,
                u_hi: f32::NEG_INFINITY,
                w_lo: f32::INFINITY,
                w_hi: f32::NEG_INFINITY,
                l_lo: f32::INFINITY,
            },
            list: Vec::new(),
            overflowed: false,
        }
    }

    #[inline]
    fn covers(&self, q: Query) -> bool {
        let b = &self.bounds;
        b.u_lo <= q.u_lo
            && q.u_hi <= b.u_hi
            && b.w_lo <= q.w_lo
            && q.w_hi <= b.w_hi
            && b.l_lo <= q.l_lo
    }

    /// Fills the list for `q` widened by the bins' margin.
    #[inline(never)]
    fn refill<const N: usize>(&mut self, bins: &LightBins<N>, q: Query) {
        let m = bins.margin();
        self.bounds = Query {
            u_lo: q.u_lo - m,
            u_hi: q.u_hi + m,
            w_lo: q.w_lo - m,
            w_hi: q.w_hi + m,
            l_lo: q.l_lo - m,
        };
        self.list.clear();
        let list = &mut self.list;
        self.overflowed = bins.any(self.bounds, |i| list.push(i as u16).is_err());
    }
}

/// The smallest lane, by halving with lane shuffles.
#[inline]
fn lowest(x: f32x8) -> f32 {
    let x = x.fast_min(x.shuffle(u32x8::new([4, 5, 6, 7, 0, 1, 2, 3])));
    let x = x.fast_min(x.shuffle(u32x8::new([2, 3, 0, 1, 2, 3, 0, 1])));
    let x = x.fast_min(x.shuffle(u32x8::new([1, 0, 1, 0, 1, 0, 1, 0])));
    x.as_array()[0]
}

/// The largest lane.
#[inline]
fn highest(x: f32x8) -> f32 {
    -lowest(-x)
}

/// The geometry and material of the sphere each lane sees.
struct Lanes {
    oc: Vec3x8,
    inv_r: f32x8,
    albedo: f32x8,
    specular: f32x8,
    shininess: f32x8,
}

impl Lanes {
    /// One sphere in every lane: the common case inside a sphere's image.
    #[inline]
    fn splat(s: &Prepared) -> Self {
        Self {
            oc: Vec3x8::splat(s.oc),
            inv_r: f32x8::splat(s.inv_r),
            albedo: f32x8::splat(s.albedo),
            specular: f32x8::splat(s.specular),
            shininess: f32x8::splat(s.shininess),
        }
    }

    /// Lane `k` from sphere `index[k]`.
    #[inline]
    fn gather(spheres: &[Prepared], index: f32x8) -> Self {
        let index = index.to_array().map(|i| i as usize);
        let at = |k: usize| &spheres[index[k]];
        Self {
            oc: Vec3x8::from(core::array::from_fn(|k| at(k).oc)),
            inv_r: f32x8::new(core::array::from_fn(|k| at(k).inv_r)),
            albedo: f32x8::new(core::array::from_fn(|k| at(k).albedo)),
            specular: f32x8::new(core::array::from_fn(|k| at(k).specular)),
            shininess: f32x8::new(core::array::from_fn(|k| at(k).shininess)),
        }
    }
}
