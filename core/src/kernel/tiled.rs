//! The eight-lane kernel for scenes of any size: the SIMD kernel's lane
//! groups and shared mathematics ([`trace`](super::trace)), with a search
//! that scales to millions of spheres and lives in storage the caller
//! owns (a [`FrameIn`](crate::FrameIn)).
//!
//! - [`screen_tiles`]: the image in tiles one group wide, each listing the
//!   spheres whose pixel box meets it in order of nearest depth. A group
//!   tests its tile's list front to back and stops at the first sphere
//!   that starts behind every lane's hit so far: with a dense cloud, a
//!   group tests the few spheres at the front, not the thousands behind.
//! - [`light_grid`]: the plane perpendicular to the light in cells, each
//!   listing the spheres whose shadow meets it, farthest toward the light
//!   first: a group's shadow rays sweep their cells and stop at the first
//!   sphere wholly behind them, or when every lane is blocked.
//!
//! Both are conservative for the kernel's own rounding (the screen tiles
//! with the SIMD bins' paddings, the light grid with the shadow test's
//! own error bounds: see `light_grid::shadow_radius`), and a tie in `t`
//! goes to the sphere first in the scene whatever the order of the
//! lists, so the image is the same bit for bit as the scalar kernel's,
//! which tests every sphere. A structure that did not
//! fit the words given is left out: that search tests every sphere.
//!
//! Both walks end at a sphere they do not test (the first behind every
//! hit, or wholly behind the shadow rays). The bound that ends a walk
//! comes from two compact arrays, each ball's `near` and each ball's
//! `l_hi`, kept as bits in the first words, which hold the builders'
//! records until the structures are built: read from the ball, each walk
//! ended on one more cache line of a sphere it would not test (in a
//! cloud of 2^20 spheres, a line that is seldom cached), and sixteen
//! bounds share a line of the arrays. For the same reason a ball's tight
//! spans (`screen_tiles::Fixed`), which spare a group the tests of a
//! small sphere whose box meets none of its open lanes, are two words of
//! their own array, written as the tiles are built: the words after the
//! records.
//!
//! On two threads, each pass of a structure's build is split between
//! them, or, with the words of
//! [`overlap_storage_words`], the
//! two structures' sorts, counts and lists run at once, one structure on
//! each thread ([`Search::overlapped`]).

pub(crate) mod light_grid;
mod lists;
pub(crate) mod screen_tiles;
mod sort;

pub(crate) use self::sort::sort_records_in;

use glam::Vec3;
use wide::{f32x8, i32x8, u32x8};

use self::light_grid::LightGrid;
use self::screen_tiles::{Candidates, Counts, Fit, ScreenTiles, entry_index};
use super::hit::{self, Origin, RowTerms};
use super::lanes::{Real, V3};
use super::ray::Rays;
use super::trace::surface;
use crate::fork::{Fork, Pass, Sequential};
use crate::prepared::{Ball, Balls, Prepared};
use crate::shade::{Paint, Samples, Surface};
use crate::storage::overlap_storage_words;

const LANES: usize = 8;

/// Balls below which a two-thread preparation does not overlap the two
/// structures' passes (see [`Search::overlapped`]).
const OVERLAP_AT: usize = 16 * 1024;

/// A frame's search structures: offsets into its words.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Search {
    pub screen: ScreenTiles,
    pub light: LightGrid,
    /// The balls the structures were built for: `words[..balls]` holds
    /// their `near`, `words[balls..2 * balls]` their `l_hi` (as bits).
    balls: usize,
}

impl Search {
    /// Neither structure: every ray tests every sphere.
    pub const NONE: Search = Search {
        screen: ScreenTiles::NONE,
        light: LightGrid::NONE,
        balls: 0,
    };

    /// Builds both structures for `balls` (prepared for `head`) in
    /// `words`, which holds at least [`min_storage_words`] of them, on
    /// `fork`'s threads.
    ///
    /// [`min_storage_words`]: crate::storage::min_storage_words
    pub fn build<F: Fork>(
        fork: &F,
        head: &Prepared<()>,
        balls: &mut [Ball],
        words: &mut [u32],
    ) -> Self {
        let m = balls.len();
        let overlap =
            fork.width() >= 2 && m >= OVERLAP_AT && words.len() >= overlap_storage_words(m);
        let (records, rest) = words.split_at_mut(4 * m);
        // Each ball's two words of tight spans, then the screen tiles in
        // what they need of up to 40% of the words left (60% where less
        // holds none); the light grid, whose finer cells pay off at every
        // shadow ray, the rest. With no room for the spans, no tiles.
        let spans = 2 * m;
        if rest.len() < spans {
            let light = LightGrid::build(fork, head.light, balls, records, rest, 4 * m);
            return Self::finish(fork, (ScreenTiles::NONE, light), balls, words);
        }
        let (tight, rest) = rest.split_at_mut(spans);
        let base = 4 * m + spans;
        let kept = ScreenTiles::boxes(fork, head, balls, records, tight);
        // The tiles' counts, if a failed fit made them (a dense scene).
        let mut counts = None;
        if overlap {
            let (shared, light_records) = rest.split_at_mut(rest.len() - 4 * m);
            let limit = shared.len() / 5 * 2;
            match ScreenTiles::fit(fork, head, records, kept, limit) {
                Fit::Fits(counts) => {
                    let (tile_region, light_region) = shared.split_at_mut(limit);
                    let regions = (tile_region, light_region, light_records);
                    let boxed = (records, kept, counts);
                    let (screen, light) = Self::overlapped(fork, head, balls, boxed, regions, base);
                    return Self::finish(fork, (screen, light), balls, words);
                }
                Fit::Counted(made) => counts = Some(made),
                Fit::Uncounted => {}
            }
        }
        let (limit, most) = (rest.len() / 5 * 2, rest.len() / 5 * 3);
        let bounds = (base, limit, most);
        let at = (&mut *records, 4 * m);
        let screen = ScreenTiles::lists(fork, head, (kept, counts), at, rest, bounds);
        let used = screen.used;
        let light = LightGrid::build(
            fork,
            head.light,
            balls,
            records,
            &mut rest[used..],
            base + used,
        );
        Self::finish(fork, (screen, light), balls, words)
    }

    /// The rest of [`Search::build`] on two threads with the words of
    /// [`overlap_storage_words`], once the tile boxes are made and fit
    /// their share: the light discs split between the threads, then the
    /// sorts, counts and lists of the tiles on one thread and of the light
    /// grid on the other. Split pass by pass, those gain little on two
    /// threads: each pass reads what both threads wrote in the one before,
    /// and the lists' scatter has each thread read every record.
    /// Overlapped, each structure's passes stay on one thread.
    ///
    /// The light grid has its own records (the last `4 m` words) and the
    /// words past the tiles' share (`2/5` of the rest, as in `build`),
    /// whether or not the tiles fill it; the tiles' sort has that share for
    /// scratch, where `build` gives it every word after the spans.
    fn overlapped<F: Fork>(
        fork: &F,
        head: &Prepared<()>,
        balls: &mut [Ball],
        (records, kept, counts): (&mut [u32], usize, Counts),
        (tile_region, light_region, light_records): (&mut [u32], &mut [u32], &mut [u32]),
        base: usize,
    ) -> (ScreenTiles, LightGrid) {
        let m = balls.len();
        let limit = tile_region.len();
        let discs = LightGrid::discs(fork, head.light, balls, light_records);
        let balls: &[Ball] = balls;
        let tiles = || {
            let (at, bounds) = ((records, 4 * m), (base, limit, limit));
            ScreenTiles::lists(
                &Sequential,
                head,
                (kept, Some(counts)),
                at,
                tile_region,
                bounds,
            )
        };
        let light = || {
            let at = base + limit;
            LightGrid::lists(&Sequential, &discs, balls, light_records, light_region, at)
        };
        let both = fork.join(tiles, light);
        fork.passed(Pass::Overlapped);
        both
    }

    /// The search of `screen` and `light`, with each ball's bounds written
    /// over the records, which are done with.
    ///
    /// On `fork`'s threads: a read of every ball, which on one thread was
    /// a twentieth of a two-thread preparation of the 2^17 cloud.
    fn finish<F: Fork>(
        fork: &F,
        (screen, light): (ScreenTiles, LightGrid),
        balls: &[Ball],
        words: &mut [u32],
    ) -> Self {
        let m = balls.len();
        let (nears, l_his) = words[..2 * m].split_at_mut(m);
        crate::fork::for_each(
            fork,
            (balls, (nears, l_his)),
            &|_, (balls, (nears, l_his))| {
                for ((near, l_hi), ball) in nears.iter_mut().zip(l_his).zip(balls) {
                    (*near, *l_hi) = (ball.near.to_bits(), ball.l_hi.to_bits());
                }
            },
        );
        Self {
            screen,
            light,
            balls: m,
        }
    }

    /// Each ball's `near`, as bits (see [`Search::balls`]).
    #[inline]
    fn nears<'w>(&self, words: &'w [u32]) -> &'w [u32] {
        &words[..self.balls]
    }

    /// Each ball's `l_hi`, as bits (see [`Search::balls`]).
    #[inline]
    fn l_his<'w>(&self, words: &'w [u32]) -> &'w [u32] {
        &words[self.balls..2 * self.balls]
    }
}

/// Renders pixels `x0 .. x0 + out.len()` of row `row` (`x0` a multiple
/// of 8) with the search of `search` in `words`.
pub(crate) fn render_span<B: Balls, P: Paint>(
    pre: &Prepared<B>,
    search: &Search,
    words: &[u32],
    row: u32,
    x0: u32,
    out: &mut [P],
) {
    let samples = Samples::new(pre.samples);
    let bg = P::background_lanes::<f32x8, _>(pre);
    let tiles = search.screen.built.then(|| search.screen.row(words, row));
    for (group, x) in out.chunks_mut(LANES).zip((x0..).step_by(LANES)) {
        let candidates = tiles.as_ref().map(|t| t.candidates(x));
        if let Some(c) = &candidates
            && c.always.is_empty()
            && c.list.is_empty()
        {
            // The background lanes as one group's store: `fill` on eight
            // pixels was a general loop (perf: 1.9% of a 2^10 cloud's run).
            P::store(bg, group);
            continue;
        }
        let mut acc = bg;
        for (k, sample) in samples.positions().enumerate() {
            let rays = Rays::new(pre, row, sample);
            let s = trace_group(pre, search, words, &rays, x, candidates.as_ref());
            acc = samples.add::<P, f32x8>(k, acc, P::paint(pre, &s), bg);
        }
        P::store(samples.mean::<P, f32x8>(acc, bg), group);
    }
}

/// What the group of rays at column `x` sees: its tile's candidates, or
/// every sphere without tiles.
#[inline]
fn trace_group<B: Balls>(
    pre: &Prepared<B>,
    search: &Search,
    words: &[u32],
    rays: &Rays,
    x: u32,
    candidates: Option<&Candidates<'_>>,
) -> Surface<f32x8> {
    let q = rays.at::<f32x8>(x);
    let a2 = q.dot(q);
    let inv_a2 = f32x8::ONE / a2;
    let (qy, qz) = rays.yz();
    let found = nearest_sorted(pre, (search, words), q, a2, inv_a2, (qy, qz), candidates);
    surface(pre, q, a2, found, |o, active| {
        occluded(pre, search, words, o, active)
    })
}

/// [`nearest`](super::trace::nearest) over a tile: the `always` spheres,
/// then the list in order of nearest depth until every lane's hit lies in
/// front of the next sphere; every ball without tiles. An exact tie in
/// `t` goes to the sphere first in the scene, whatever the order tested.
#[inline]
fn nearest_sorted<B: Balls>(
    pre: &Prepared<B>,
    (search, words): (&Search, &[u32]),
    q: V3<f32x8>,
    a2: f32x8,
    inv_a2: f32x8,
    (qy, qz): (f32, f32),
    candidates: Option<&Candidates<'_>>,
) -> (u32x8, f32x8, f32x8) {
    let balls = &pre.spheres[..];
    let mut best = Best {
        t: f32x8::splat(f32::INFINITY),
        tau: f32x8::ZERO,
        index: u32x8::ZERO,
        order: u32x8::ZERO,
    };
    let group = Group {
        q,
        a2,
        inv_a2,
        qy,
        qz,
        mode: pre.hit,
    };
    let Some(c) = candidates else {
        for index in 0..balls.len() {
            best.consider(&group, balls, index);
        }
        return (best.index, best.t, best.tau);
    };
    for &index in c.always {
        best.consider(&group, balls, index as usize);
    }
    let (screen, nears) = (&search.screen, search.nears(words));
    if screen.spans_pay {
        let spans = (screen.spans(words), screen.lanes(q.x, qy));
        best = walk::<true>(best, &group, balls, nears, c, spans);
    } else {
        best = walk::<false>(best, &group, balls, nears, c, (&[], (f32x8::ZERO, 0.0)));
    }
    (best.index, best.t, best.tau)
}

/// The walk of [`nearest_sorted`] down a tile's list: with `SPANS`, a
/// ball is tested only for the open lanes inside its tight spans
/// (`screen_tiles::Fixed`; `(u, v)` the lanes' coordinates in their
/// units).
#[inline(always)]
fn walk<const SPANS: bool>(
    mut best: Best,
    group: &Group,
    balls: &[Ball],
    nears: &[u32],
    c: &Candidates<'_>,
    (spans, (u, v)): (&[u32], (f32x8, f32)),
) -> Best {
    let span = |s: u32| (f32::from(s as u16), f32::from((s >> 16) as u16));
    let v = f32x8::splat(v);
    for &entry in c.list {
        if entry & c.bit == 0 {
            continue;
        }
        let index = entry_index(entry);
        // The list is in order of nearest depth: once every lane's hit is
        // in front of this sphere, it is in front of all the rest. The
        // lanes whose hit is not are open.
        let ahead = best.t.simd_lt(f32x8::splat(f32::from_bits(nears[index])));
        if ahead.all() {
            break;
        }
        if SPANS {
            // Only an open lane inside both of the ball's spans can
            // change (most of a small sphere's box is padding, which the
            // spans leave out). The row's span is checked in the lanes
            // too, so that one branch decides, and seldom for the test: a
            // branch on the row alone went either way at random.
            let open = !ahead;
            let (y0, y1) = span(spans[2 * index + 1]);
            let (x0, x1) = span(spans[2 * index]);
            let row = v.simd_ge(f32x8::splat(y0)) & v.simd_le(f32x8::splat(y1));
            let inside = u.simd_ge(f32x8::splat(x0)) & u.simd_le(f32x8::splat(x1));
            if (row & inside & open).none() {
                continue;
            }
        }
        best.consider(group, balls, index);
    }
    best
}

/// The nearest hit so far, per lane: `index` the ball's place in the
/// frame, `order` its sphere's in the scene.
struct Best {
    t: f32x8,
    tau: f32x8,
    index: u32x8,
    order: u32x8,
}

/// A group's rays as the camera-ray test takes them.
struct Group {
    q: V3<f32x8>,
    a2: f32x8,
    inv_a2: f32x8,
    qy: f32,
    qz: f32,
    mode: crate::HitMode,
}

impl Best {
    /// Tests ball `index` and keeps its hits where nearer (an exact tie to
    /// the sphere first in the scene). Inlined at each of its three call
    /// sites: as a call, the lanes of `self` went through memory.
    #[inline(always)]
    fn consider(&mut self, g: &Group, balls: &[Ball], index: usize) {
        let ball = &balls[index];
        let terms = RowTerms::new(ball, g.qy, g.qz);
        let Some(h) = hit::camera_ray(ball, &terms, g.q, g.a2, g.inv_a2, g.mode) else {
            return;
        };
        let order = u32x8::splat(ball.order);
        let sooner = h.t.lt(self.t) | (h.t.le(self.t) & f32x8::index_lt(order, self.order));
        let closer = h.mask & sooner;
        self.t = closer.select(h.t, self.t);
        self.tau = closer.select(h.tau, self.tau);
        self.index = f32x8::select_index(closer, u32x8::splat(index as u32), self.index);
        self.order = f32x8::select_index(closer, order, self.order);
    }
}

/// Per lane of `active`: whether the shadow ray from `o` toward the light
/// meets a sphere other than the lane's own.
#[inline]
fn occluded<B: Balls>(
    pre: &Prepared<B>,
    search: &Search,
    words: &[u32],
    o: &Origin<f32x8>,
    active: f32x8,
) -> f32x8 {
    let l = pre.light;
    let balls = &pre.spheres[..];
    let grid = &search.light;
    let mut blocked = f32x8::ZERO;
    if !grid.built {
        for j in 0..balls.len() {
            blocked |= hit::shadow_ray(balls, j, o, l);
            if (active & !blocked).none() {
                break;
            }
        }
        return blocked;
    }
    let pl = o.p.dot_one(l);
    let l_his = search.l_his(words);
    // The giants (in no cell) first, for every lane.
    let giants = grid.always(words);
    if !giants.is_empty() {
        let floor = active.select(pl, f32x8::splat(f32::INFINITY)).lowest();
        for &j in giants {
            let j = j as usize;
            if f32::from_bits(l_his[j]) > floor {
                blocked |= hit::shadow_ray(balls, j, o, l) & active;
            }
        }
    }
    let cells = grid.cells(o.p.dot_one(grid.u), o.p.dot_one(grid.w));
    let ids = cells.to_array();
    // The lanes by cell: each sweep serves the lanes whose points lie in
    // one cell (two or three cells for a group, typically). A sphere that
    // one cell's sweep tests blocks any lane of the group whose ray meets
    // it, whatever its cell (the test is exact for every lane, and computed
    // for all eight anyway): a later cell's sweep then has fewer lanes to
    // serve, and may end sooner, or is skipped. (Before, 17% of the 2^20
    // cloud's shadow tests repeated one an earlier cell's sweep had made;
    // 10% still do, where the later cell's lanes are open when its walk
    // reaches that sphere.)
    let mut left = active & !blocked;
    while let first @ 0..LANES = left.to_bitmask().trailing_zeros() as usize {
        let id = ids[first];
        let same: f32x8 = bytemuck::cast(cells.simd_eq(i32x8::splat(id)));
        let mask = same & left;
        let lanes = (mask, active);
        sweep(grid, words, l_his, balls, id, pl, o, l, lanes, &mut blocked);
        left &= !mask & !blocked;
    }
    blocked
}

/// Tests the spheres of cell `id` against the shadow rays of `active`
/// (whose points lie `pl` along the light), until no lane of `active` that
/// is still open lies behind the next sphere's reach toward the light
/// (`l_hi`): the list reaches farthest first, so the rest lie behind too.
/// The lanes of `keep` that a tested sphere blocks go into `blocked`:
/// the group's lanes under test (`occluded`'s `active`), which hold
/// this `active`.
///
/// The end is decided in the lanes, not against the lowest `pl`: that
/// horizontal minimum, formed per cell, was a chain of shuffles the first
/// comparison waited on (a fifth of the shadow search's time in a 2^10
/// cloud, `perf annotate`), and a lane blocked already no longer holds
/// the walk open.
#[allow(clippy::too_many_arguments)]
#[inline]
fn sweep(
    grid: &LightGrid,
    words: &[u32],
    l_his: &[u32],
    balls: &[Ball],
    id: i32,
    pl: f32x8,
    o: &Origin<f32x8>,
    l: Vec3,
    (active, keep): (f32x8, f32x8),
    blocked: &mut f32x8,
) {
    for &j in grid.list(words, id) {
        let j = j as usize;
        let reach = f32x8::splat(f32::from_bits(l_his[j]));
        if (reach.simd_gt(pl) & active & !*blocked).none() {
            break;
        }
        *blocked |= hit::shadow_ray(balls, j, o, l) & keep;
    }
}
