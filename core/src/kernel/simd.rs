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
//! binned search against [`Search::Every`] bit for bit. Without bins (a
//! frame prepared for the scalar kernel) the SIMD kernel tests every
//! sphere.

pub(crate) mod light_bins;
mod order;
pub(crate) mod screen_bins;
#[cfg(test)]
mod tests;

use heapless::Vec;
use wide::f32x8;

use self::light_bins::{LightBins, Query};
use self::screen_bins::{RowSphere, ScreenBins};
use super::hit::{self, Origin, RowTerms};
use super::lanes::{Real, V3};
use super::ray::Rays;
use super::trace::trace;
use super::{Span, VECTOR_REGISTERS, scalar};
use crate::prepared::{Ball, Prepared};
use crate::shade::{Paint, Samples, Surface};

/// Lanes of this kernel's groups.
const LANES: usize = 8;

/// Up to this many spheres, a group's shadow rays test every sphere
/// instead of querying the light bins (measured: with 1 to 4 spheres that
/// is 30 to 50% faster, at 5 even, beyond slower; see the benches' README).
const SHADOW_EVERY_MAX: usize = 4;

/// Pixels of a row that share one candidate list: the row's list is
/// filtered once per chunk, then each group filters the short result.
pub(crate) const CHUNK: usize = 64;

/// The SIMD kernel's search structures for one prepared frame.
#[derive(Clone, Debug)]
pub(crate) struct Bins<const N: usize> {
    /// Which spheres each pixel's ray may hit.
    pub screen: ScreenBins<N>,
    /// Which spheres a shadow ray may meet.
    pub shadow: LightBins<N>,
}

impl<const N: usize> Bins<N> {
    pub fn new(pre: &Prepared<Vec<Ball, N>>) -> Self {
        Self {
            screen: ScreenBins::new(pre),
            shadow: LightBins::new(&pre.spheres, pre.light),
        }
    }
}

/// How a group finds the spheres to test.
#[cfg(test)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Search {
    /// Through the screen and light bins.
    Binned,
    /// Every sphere of the frame, in order: the plain search, kept for
    /// checking the bins against and for frames without bins.
    Every,
}

// Out of line: inlined beside the other kernels into one caller, the
// kernels' row buffers can add up on the stack instead of sharing it
// (the micro:bit's 16 KiB has no room for that).
#[inline(never)]
pub(crate) fn render_span<const N: usize, P: Paint>(
    pre: &Prepared<Vec<Ball, N>>,
    bins: Option<&Bins<N>>,
    state: &mut RowState<N>,
    row: u32,
    x0: u32,
    out: &mut [P],
) -> Span {
    match bins {
        Some(bins) => render_groups::<f32x8, P, N, { CHUNK / LANES }>(
            pre,
            bins,
            SHADOW_EVERY_MAX,
            state,
            row,
            x0,
            out,
        ),
        None => {
            render_every(pre, row, x0, out);
            Span::Drawn
        }
    }
}

/// Every sphere, one group at a time: a frame without bins.
fn render_every<const N: usize, P: Paint>(
    pre: &Prepared<Vec<Ball, N>>,
    row: u32,
    x0: u32,
    out: &mut [P],
) {
    let mut cache = ShadowCache::new();
    scalar::every_sphere::<f32x8, _, P>(pre, row, x0, out, |o, active| {
        occluded(pre, None, SHADOW_EVERY_MAX, o, active, &mut cache)
    });
}

/// What the spans of one row share, kept by the caller from one span to
/// the next (a row is often rendered in short spans, into a small buffer):
/// the row's spheres, found once, and the shadow cache, which stays warm.
pub(crate) struct RowState<const N: usize> {
    /// The row `spheres` is for (`u32::MAX`: none yet), and from which
    /// column to the row's end.
    row: u32,
    x0: u32,
    /// The spheres whose box meets the row at `x0` or right of it. Filled
    /// in place: a `heapless::Vec` of capacity N is large, and returning
    /// one by value copies all of it. Its length a `u16` (sphere indices
    /// are): with a `usize` beside it, LLVM merged the zero length and the
    /// uninitialised buffer into one `memset` of the whole list (1.5 KiB
    /// at 256 spheres) for every row.
    spheres: Vec<RowSphere, N, u16>,
    cache: ShadowCache,
}

impl<const N: usize> Default for RowState<N> {
    fn default() -> Self {
        Self {
            row: u32::MAX,
            x0: 0,
            spheres: Vec::new(),
            cache: ShadowCache::new(),
        }
    }
}

/// The binned search at lane width `R`: groups of `R::LANES` pixels, `G`
/// of them to a chunk (`G * R::LANES == CHUNK`), shadow rays testing every
/// sphere when there are at most `every_max` (0: never). Written once for
/// this kernel and the binned scalar one ([`super::binned`]).
#[inline(always)]
pub(crate) fn render_groups<R: Real, P: Paint, const N: usize, const G: usize>(
    pre: &Prepared<Vec<Ball, N>>,
    bins: &Bins<N>,
    every_max: usize,
    state: &mut RowState<N>,
    row: u32,
    x0: u32,
    out: &mut [P],
) -> Span {
    debug_assert_eq!(G * R::LANES, CHUNK);
    let lanes = R::LANES;
    let samples = Samples::new(pre.samples);
    let bg = P::background_lanes::<R, _>(pre);
    let background = P::background(pre);
    let last = x0 + out.len() as u32 - 1;
    if state.row != row || x0 < state.x0 {
        // The rest of the row, for the spans that follow.
        bins.screen.row(row, x0, pre.width - 1, &mut state.spheres);
        (state.row, state.x0) = (row, x0);
    }
    let row_spheres = &state.spheres;
    if !row_spheres
        .iter()
        .any(|s| u32::from(s.x0) <= last && x0 <= u32::from(s.x1))
    {
        return Span::Background;
    }
    // A local copy for the span, handed back at its end: through the
    // state's reference (which the stores to `out` might alias, as far as
    // the compiler knows) every pixel loaded it again.
    let mut local_cache = state.cache.clone();
    let cache = &mut local_cache;
    // The chunk's spheres with their balls and terms, side by side: as
    // two lists zipped, each pixel of the one-ray kernel took the shorter
    // length and rebuilt both pointers per candidate, and by index alone
    // it checked the index and multiplied it out per candidate.
    let mut terms: Vec<(RowSphere, &Ball, RowTerms), N> = Vec::new();
    let mut chunk_x = x0;
    for chunk in out.chunks_mut(CHUNK) {
        let chunk_last = chunk_x + chunk.len() as u32 - 1;
        let in_chunk =
            move |s: &&RowSphere| u32::from(s.x0) <= chunk_last && chunk_x <= u32::from(s.x1);
        if !row_spheres.iter().any(|s| in_chunk(&s)) {
            P::fill(chunk, background);
            chunk_x += chunk.len() as u32;
            continue;
        }
        // Samples outside, groups inside: each sample position's row terms
        // are computed once per chunk, and the shadow cache follows the
        // row as at one sample. A group's sum waits in `acc` (empty, and
        // free, with one sample).
        let mut acc: Vec<P::Lanes<R>, G> = Vec::new();
        for (k, sample) in samples.positions().enumerate() {
            let rays = Rays::new(pre, row, sample);
            let (qy, qz) = rays.yz();
            terms.clear();
            // A subset of the row's list, which has room for every sphere.
            terms.extend(row_spheres.iter().filter(in_chunk).map(|s| {
                let ball = &pre.spheres[usize::from(s.index)];
                (*s, ball, RowTerms::new(ball, qy, qz))
            }));
            // A last, partial group: the lanes past the end are real rays
            // just off the span (harmless to trace), and only the lanes
            // inside are stored.
            let mut x = chunk_x;
            let mut q = rays.at::<R>(x);
            for (g, group) in chunk.chunks_mut(lanes).enumerate() {
                let group_last = x + lanes as u32 - 1;
                let candidates = terms
                    .iter()
                    .filter(move |(s, _, _)| u32::from(s.x0) <= group_last && x <= u32::from(s.x1))
                    .map(|&(s, ball, t)| (usize::from(s.index), ball, t));
                let s = trace_group(pre, Some(bins), every_max, q, candidates, cache);
                let v = P::paint(pre, &s);
                if samples.single() {
                    // One sample: straight to the output, as it is.
                    P::store(v, group);
                } else if k == 0 {
                    // Room for every group of the chunk.
                    let pushed = acc.push(samples.add::<P, R>(0, bg, v, bg));
                    debug_assert!(pushed.is_ok());
                } else {
                    acc[g] = samples.add::<P, R>(k, acc[g], v, bg);
                }
                x += lanes as u32;
                q = rays.next(q);
            }
        }
        if !samples.single() {
            for (group, &acc) in chunk.chunks_mut(lanes).zip(&acc) {
                P::store(samples.mean::<P, R>(acc, bg), group);
            }
        }
        chunk_x += chunk.len() as u32;
    }
    state.cache = local_cache;
    Span::Drawn
}

/// Renders with `search` regardless of the frame's bins, for the tests
/// that compare the two searches.
#[cfg(test)]
pub(crate) fn render_span_with<const N: usize, P: Paint>(
    pre: &Prepared<Vec<Ball, N>>,
    bins: &Bins<N>,
    row: u32,
    x0: u32,
    out: &mut [P],
    search: Search,
) {
    let state = &mut RowState::default();
    let span = match search {
        Search::Binned => render_span(pre, Some(bins), state, row, x0, out),
        Search::Every => render_span(pre, None, state, row, x0, out),
    };
    if span == Span::Background {
        P::fill(out, P::background(pre));
    }
}

/// The shared trace, with this kernel's shadow search.
#[inline]
fn trace_group<'a, R: Real, const N: usize>(
    pre: &Prepared<Vec<Ball, N>>,
    bins: Option<&Bins<N>>,
    every_max: usize,
    q: V3<R>,
    candidates: impl Iterator<Item = (usize, &'a Ball, RowTerms)>,
    cache: &mut ShadowCache,
) -> Surface<R> {
    trace(pre, q, candidates, |o, active| {
        occluded(pre, bins, every_max, o, active, cache)
    })
}

/// Per lane of `active`: whether the shadow ray from `o` toward the light
/// meets a sphere other than the lane's own.
#[inline(always)]
fn occluded<R: Real, const N: usize>(
    pre: &Prepared<Vec<Ball, N>>,
    bins: Option<&Bins<N>>,
    every_max: usize,
    o: &Origin<R>,
    active: R::Mask,
    cache: &mut ShadowCache,
) -> R::Mask {
    // Below the crossover, testing every sphere beats finding the few.
    // (`every_max == 0` is decided at compile time: a kernel without a
    // crossover compiles no every-sphere search.)
    let bins = bins.filter(|_| every_max == 0 || pre.spheres.len() > every_max);
    let Some(bins) = bins else {
        return blocked_by(pre, 0..pre.spheres.len(), o, active);
    };
    let bins = &bins.shadow;
    let l = pre.light;
    let inf = R::splat(f32::INFINITY);
    let p = o.p;
    let pu = p.dot_one(bins.u);
    let pw = p.dot_one(bins.w);
    // The largest of a lane as minus the smallest of minus it.
    let [u_lo, minus_u_hi, w_lo, minus_w_hi] = R::lowest4([
        R::select(active, pu, inf),
        R::select(active, -pu, inf),
        R::select(active, pw, inf),
        R::select(active, -pw, inf),
    ]);
    let query = Query {
        u_lo,
        u_hi: -minus_u_hi,
        w_lo,
        w_hi: -minus_w_hi,
        l_lo: R::select(active, p.dot_one(l), inf).lowest(),
    };
    // The bins' bounds eight at a time pay off where that is one vector
    // operation; a one-ray kernel, or lanes kept in memory, test them
    // one by one (the same entries, in the same order).
    let one_by_one = R::LANES == 1 || !VECTOR_REGISTERS;
    // One ray's own sphere is left out of the list (the floor's pixels
    // then mostly find it empty); lanes on several spheres keep them all.
    let skip = if R::LANES == 1 {
        R::index_lane(o.index, 0)
    } else {
        usize::MAX
    };
    // One ray's cache lists its region's entries whatever their depth
    // along the light (each entry's depth is checked below anyway): one
    // comparison fewer per pixel, and the cache seldom holds more.
    let depth = R::LANES > 1;
    if !cache.covers(query, skip, depth) {
        cache.refill(bins, query, one_by_one, skip, depth);
    }
    // With room for every sphere the cache cannot overflow: a frame of a
    // small capacity (firmware's) compiles no second shadow search.
    if N > CACHED && cache.overflowed {
        return blocked_in_bins(pre, bins, query, one_by_one, o, active);
    }
    // The cache lists the entries of a wider region: their bounds against
    // this query first, as the bins would check them. A plain loop, so
    // that nothing of `o` has to be kept in memory for a closure; and not
    // `blocked_by` over a filtering iterator, which measured 494 cycles a
    // pixel against 471 on the M4F's shadows scene.
    let mut blocked = R::no_lanes();
    for &e in &cache.list {
        let shadow = bins.entry(usize::from(e));
        if shadow.meets(&query) {
            blocked = blocked | hit::shadow_ray(&pre.spheres, usize::from(shadow.index), o, l);
            if R::none(active & !blocked) {
                break;
            }
        }
    }
    blocked
}

/// Which lanes of `active` the spheres `candidates` block, stopping when
/// all are.
#[inline(always)]
fn blocked_by<R: Real, const N: usize>(
    pre: &Prepared<Vec<Ball, N>>,
    candidates: impl IntoIterator<Item = usize>,
    o: &Origin<R>,
    active: R::Mask,
) -> R::Mask {
    let mut blocked = R::no_lanes();
    for index in candidates {
        blocked = blocked | hit::shadow_ray(&pre.spheres, index, o, pre.light);
        if R::none(active & !blocked) {
            break;
        }
    }
    blocked
}

/// [`blocked_by`] the bins' candidates for `query`: where the cache
/// overflowed, out of line.
#[inline(never)]
fn blocked_in_bins<R: Real, const N: usize>(
    pre: &Prepared<Vec<Ball, N>>,
    bins: &LightBins<N>,
    query: Query,
    one_by_one: bool,
    o: &Origin<R>,
    active: R::Mask,
) -> R::Mask {
    let own = R::index_lane(o.index, 0);
    let mut blocked = R::no_lanes();
    bins.any(query, one_by_one, |index| {
        if R::LANES > 1 || index != own {
            blocked = blocked | hit::shadow_ray(&pre.spheres, index, o, pre.light);
        }
        R::none(active & !blocked)
    });
    blocked
}

/// Most candidates a [`ShadowCache`] keeps.
const CACHED: usize = 16;

/// The shadow candidates of a region of the light's plane, reused by the
/// next groups of a row: neighbouring pixels' shadow rays start close
/// together, so a query a little wider than one group's serves several.
/// A superset of each group's own candidates, so nothing is lost.
#[derive(Clone)]
struct ShadowCache {
    /// The region (and depth) the list is complete for; empty at first.
    bounds: Query,
    /// Entries of the bins (see [`LightBins::entry`]).
    list: Vec<u16, CACHED>,
    /// More than `CACHED` candidates: query the bins for each group while
    /// inside `bounds`.
    overflowed: bool,
    /// The sphere left out of `list` (`usize::MAX`: none).
    skip: usize,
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
            skip: usize::MAX,
        }
    }

    /// Whether the list serves `q` with sphere `skip` left out (`depth`:
    /// and `q`'s depth, as the list was filled with `depth`).
    #[inline]
    fn covers(&self, q: Query, skip: usize, depth: bool) -> bool {
        let b = &self.bounds;
        self.skip == skip
            && b.u_lo <= q.u_lo
            && q.u_hi <= b.u_hi
            && b.w_lo <= q.w_lo
            && q.w_hi <= b.w_hi
            && (!depth || b.l_lo <= q.l_lo)
    }

    /// Fills the list for `q` widened by the bins' margin, leaving out
    /// sphere `skip`; without `depth`, for any depth along the light.
    #[inline(never)]
    fn refill<const N: usize>(
        &mut self,
        bins: &LightBins<N>,
        q: Query,
        one_by_one: bool,
        skip: usize,
        depth: bool,
    ) {
        self.skip = skip;
        let m = bins.margin();
        self.bounds = Query {
            u_lo: q.u_lo - m,
            u_hi: q.u_hi + m,
            w_lo: q.w_lo - m,
            w_hi: q.w_hi + m,
            l_lo: if depth { q.l_lo - m } else { f32::NEG_INFINITY },
        };
        self.list.clear();
        let list = &mut self.list;
        self.overflowed = bins.any_entry(self.bounds, one_by_one, |e| {
            usize::from(bins.entry(e).index) != skip && list.push(e as u16).is_err()
        });
    }
}
