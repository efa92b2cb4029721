//! Which spheres a shadow ray can meet. Every shadow ray runs parallel to
//! the light `l`, so it meets a sphere only where the sphere's shadow
//! falls: in the plane perpendicular to `l` the ray is a point and the
//! sphere a disc. Built once per frame, the discs' bounding squares are
//! kept sorted along one axis `u` of that plane (the one along which the
//! discs spread most); a group of shadow rays finds where its own `u`
//! range starts in a small table, then sweeps the squares eight at a time
//! with one `f32x8` comparison per bound (`u`, the other axis `w`, and the
//! depth along `l`) before testing a sphere for real.
//!
//! Like the screen bins, the bounds are conservative for the kernel's
//! `f32` arithmetic: the shadow test's `disc = b^2 - c` has a rounding
//! error below `13 eps |P - C|^2` with `|P - C| <= 1 + |C|` (hit points lie
//! in the frame's unit ball), so each disc is padded to
//! `sqrt(r^2 + 32 eps (1 + |C|)^2)`, and every bound gets `SLACK` more for
//! the rounding of the projections themselves (values below 2, errors
//! below `3 eps * 2`).

use glam::{DVec3, Vec3};
use heapless::Vec;
use wide::f32x8;

use super::order;
use super::screen_bins::PAD_DISC;
use crate::math;
use crate::prepared::Ball;

/// The widest spheres (at most this many) are checked by every group
/// instead of being swept, so that one huge sphere does not widen the
/// sweep for all the others.
const WIDE: usize = 8;

/// Absolute slack on every bound, in the frame's units (where all
/// coordinates are below 2): far above the rounding of a projection.
pub(crate) const SLACK: f64 = 4e-6;

/// Entries of the table that says where to start sweeping.
const BUCKETS: usize = 64;

/// Where a group of shadow rays starts, in the light's frame: the ranges
/// of `P . u` and `P . w` and the smallest `P . l` over its lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Query {
    /// Smallest `P . u`.
    pub u_lo: f32,
    /// Largest `P . u`.
    pub u_hi: f32,
    /// Smallest `P . w`.
    pub w_lo: f32,
    /// Largest `P . w`.
    pub w_hi: f32,
    /// Smallest `P . l`.
    pub l_lo: f32,
}

/// One entry of the bins: the bounds of a sphere's shadow, and the sphere.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Shadow {
    u_lo: f32,
    u_hi: f32,
    w_lo: f32,
    w_hi: f32,
    l_hi: f32,
    /// The sphere.
    pub index: u16,
}

impl Shadow {
    /// Whether a shadow ray of `q` may meet the sphere: the test the bins
    /// make.
    #[inline(always)]
    pub fn meets(&self, q: &Query) -> bool {
        self.u_lo <= q.u_hi
            && self.u_hi >= q.u_lo
            && self.w_lo <= q.w_hi
            && self.w_hi >= q.w_lo
            && self.l_hi >= q.l_lo
    }
}

/// The per-frame light-plane bins, structure of arrays: entry `k` is the
/// bounding square `[u_lo, u_hi] x [w_lo, w_hi]` of one sphere's shadow,
/// `l_hi` the largest `x . l` over the sphere (a shadow ray that starts
/// beyond it cannot meet it) and `index` the sphere. Entries past `len`
/// hold `+inf` in `u_lo`, which no query passes, so that a block of eight
/// can be read anywhere inside the arrays without a length check.
#[derive(Clone, Debug)]
pub(crate) struct LightBins<const N: usize> {
    /// Unit vectors spanning the plane perpendicular to the light.
    pub u: Vec3,
    /// See `u`.
    pub w: Vec3,
    u_lo: [f32; N],
    u_hi: [f32; N],
    w_lo: [f32; N],
    w_hi: [f32; N],
    l_hi: [f32; N],
    index: [u16; N],
    len: usize,
    /// Entries `..wide` (at most eight) are the widest spheres, in no
    /// order; the rest are sorted by `u_lo`.
    wide: usize,
    /// The largest `u_hi - u_lo` among the sorted entries.
    reach: f32,
    /// See [`margin`](Self::margin).
    margin: f32,
    /// `start[b]`: the first sorted entry whose `u_lo` is at least
    /// `bucket_lo(b)`, so that a sweep from `u` may begin there.
    start: [u16; BUCKETS],
    base: f32,
    inv_width: f32,
}

/// One sphere's entry while the bins are built.
#[derive(Clone, Copy)]
struct Entry {
    u_lo: f32,
    u_hi: f32,
    w_lo: f32,
    w_hi: f32,
    l_hi: f32,
    index: u16,
}

impl<const N: usize> LightBins<N> {
    /// Bins `spheres` (eye-relative, scaled) for the unit light `light`.
    pub fn new(spheres: &[Ball], light: Vec3) -> Self {
        let l = light.as_dvec3();
        let (u, w) = spread_axes(spheres, l);

        let mut entries: Vec<Entry, N> = Vec::new();
        for (index, sphere) in spheres.iter().enumerate() {
            let centre = sphere.center.as_dvec3();
            let reach = 1.0 + math::length64(centre);
            let r = math::sqrt64(f64::from(sphere.r2) + PAD_DISC * reach * reach) + SLACK;
            let (cu, cw, cl) = (centre.dot(u), centre.dot(w), centre.dot(l));
            // Cannot fail: one entry per sphere.
            let pushed = entries.push(Entry {
                u_lo: (cu - r) as f32,
                u_hi: (cu + r) as f32,
                w_lo: (cw - r) as f32,
                w_hi: (cw + r) as f32,
                l_hi: (cl + r) as f32,
                index: index as u16,
            });
            debug_assert!(pushed.is_ok());
        }

        // The widest ones first: at most WIDE entries wider than the
        // (WIDE+1)-th widest; the rest by u_lo.
        let extent = |e: &Entry| e.u_hi - e.u_lo;
        let wide = if entries.len() <= WIDE {
            entries.len()
        } else {
            // The (WIDE+1)-th widest extent (there are more entries).
            let limit =
                order::nth_largest::<_, { WIDE + 1 }>(entries.iter().map(extent), |a, b| {
                    a.total_cmp(b).is_lt()
                })
                .unwrap_or(0.0);
            order::sort_by(&mut entries, |a, b| {
                (extent(b) > limit)
                    .cmp(&(extent(a) > limit))
                    .then(a.u_lo.total_cmp(&b.u_lo))
                    .is_lt()
            });
            entries.iter().take_while(|e| extent(e) > limit).count()
        };
        let sorted = &entries[wide..];
        let reach = sorted.iter().map(extent).fold(0.0f32, f32::max) + SLACK as f32;
        let margin = if sorted.is_empty() {
            // Every entry is checked by every query: no sweep to size the
            // margin by, so the smallest shadow does.
            entries.iter().map(extent).fold(f32::INFINITY, math::min)
        } else {
            reach * 0.5
        };

        // The start table spans the sorted entries' u_lo.
        let (base, top) = match (sorted.first(), sorted.last()) {
            (Some(a), Some(b)) => (a.u_lo, b.u_lo),
            _ => (0.0, 0.0),
        };
        let width = (top - base) / BUCKETS as f32;
        let inv_width = if width > 0.0 { 1.0 / width } else { 0.0 };
        let mut start = [0u16; BUCKETS];
        for (b, s) in start.iter_mut().enumerate() {
            let lo = bucket_lo(base, inv_width, b);
            *s = (wide + sorted.partition_point(|e| e.u_lo < lo)) as u16;
        }

        let column = |pick: fn(&Entry) -> f32, pad: f32| {
            let mut a = [pad; N];
            for (slot, e) in a.iter_mut().zip(&entries) {
                *slot = pick(e);
            }
            a
        };
        let mut index = [0u16; N];
        for (slot, e) in index.iter_mut().zip(&entries) {
            *slot = e.index;
        }
        Self {
            u: u.as_vec3(),
            w: w.as_vec3(),
            u_lo: column(|e| e.u_lo, f32::INFINITY),
            u_hi: column(|e| e.u_hi, f32::NEG_INFINITY),
            w_lo: column(|e| e.w_lo, f32::INFINITY),
            w_hi: column(|e| e.w_hi, f32::NEG_INFINITY),
            l_hi: column(|e| e.l_hi, f32::NEG_INFINITY),
            index,
            len: entries.len(),
            wide,
            reach,
            margin,
            start,
            base,
            inv_width,
        }
    }

    /// How much wider than one group's query a cached query is: half the
    /// widest swept shadow, a few groups' worth of hit points (measured:
    /// a quarter refills too often on small spheres, a whole one lists
    /// too many candidates). With at most [`WIDE`] spheres, which are not
    /// swept, the narrowest shadow's width (on the Cortex-M4F's shadows
    /// scene a half or a double of it costs 0.2 to 1% more; without a
    /// margin the cache refilled at every pixel).
    pub fn margin(&self) -> f32 {
        self.margin
    }

    /// Calls `f` with the index of every sphere a shadow ray of `q` may
    /// meet, in no particular order, until `f` returns `true`; says whether
    /// it did. `one_by_one` tests the bounds entry by entry instead of
    /// eight at a time: the same entries, in the same order, for less
    /// where eight lanes are eight times one (no vector registers, or a
    /// query that is one point and rarely passes).
    #[inline]
    pub fn any(&self, q: Query, one_by_one: bool, mut f: impl FnMut(usize) -> bool) -> bool {
        self.any_entry(q, one_by_one, |e| f(usize::from(self.index[e])))
    }

    /// [`any`](Self::any), handing `f` the position of the entry (see
    /// [`entry`](Self::entry)) rather than its sphere.
    #[inline]
    pub fn any_entry(&self, q: Query, one_by_one: bool, mut f: impl FnMut(usize) -> bool) -> bool {
        #[cfg(target_pointer_width = "64")]
        return self.sweep(q, one_by_one, &mut f);
        #[cfg(not(target_pointer_width = "64"))]
        return self.any_dyn(q, one_by_one, &mut f);
    }

    /// [`any_entry`](Self::any_entry) for any `f`, compiled once, on 32-bit
    /// targets (the microcontrollers, and 32-bit hosts): a copy of the
    /// sweep for each caller (a cache refill, a query past the cache) cost
    /// the minimal Cortex-M4F program 328 bytes of flash. 64-bit targets
    /// take a copy each, with `f` inlined.
    #[cfg(not(target_pointer_width = "64"))]
    #[inline(never)]
    fn any_dyn(&self, q: Query, one_by_one: bool, f: &mut dyn FnMut(usize) -> bool) -> bool {
        self.sweep(q, one_by_one, f)
    }

    /// The sweep of [`any_entry`](Self::any_entry).
    #[inline]
    fn sweep<F: FnMut(usize) -> bool + ?Sized>(
        &self,
        q: Query,
        one_by_one: bool,
        f: &mut F,
    ) -> bool {
        if self.wide > 0 && self.block(0, 0, self.wide, q, one_by_one, f) {
            return true;
        }
        if self.wide == self.len {
            // Nothing to sweep (at most `WIDE` spheres).
            return false;
        }
        let from = q.u_lo - self.reach;
        // Not `f32::max`, a library call on Cortex-M.
        let bucket = math::max((from - self.base) * self.inv_width, 0.0);
        // A NaN (a degenerate table) falls to 0 in `max`: sweep all.
        let bucket = if bucket < BUCKETS as f32 {
            bucket as usize
        } else {
            BUCKETS - 1
        };
        let mut k = usize::from(self.start[bucket]).max(self.wide);
        while k < self.len {
            if self.block(k, k, self.len, q, one_by_one, f) {
                return true;
            }
            // Sorted: once the block's last u_lo is past the query, so are
            // all later ones (the padding is +inf).
            let last = (k + 7).min(N - 1);
            if self.u_lo[last] > q.u_hi {
                break;
            }
            k += 8;
        }
        false
    }

    /// Entry `e`.
    #[inline(always)]
    pub fn entry(&self, e: usize) -> Shadow {
        Shadow {
            u_lo: self.u_lo[e],
            u_hi: self.u_hi[e],
            w_lo: self.w_lo[e],
            w_hi: self.w_hi[e],
            l_hi: self.l_hi[e],
            index: self.index[e],
        }
    }

    /// Entries `from..to` of the eight starting at `k` (read from
    /// `N - 8` when the arrays end sooner), passed to `f` where their
    /// bounds meet `q`, in entry order.
    #[inline]
    fn block<F: FnMut(usize) -> bool + ?Sized>(
        &self,
        k: usize,
        from: usize,
        to: usize,
        q: Query,
        one_by_one: bool,
        f: &mut F,
    ) -> bool {
        if one_by_one {
            let end = (k + 8).min(to);
            return (from.max(k)..end).any(|e| self.entry(e).meets(&q) && f(e));
        }
        let at = if N >= 8 { k.min(N - 8) } else { 0 };
        let near = load(&self.u_lo, at).simd_le(f32x8::splat(q.u_hi))
            & load(&self.u_hi, at).simd_ge(f32x8::splat(q.u_lo))
            & load(&self.w_lo, at).simd_le(f32x8::splat(q.w_hi))
            & load(&self.w_hi, at).simd_ge(f32x8::splat(q.w_lo))
            & load(&self.l_hi, at).simd_ge(f32x8::splat(q.l_lo));
        // Lanes of entries from..to only.
        let lanes = |i: usize| {
            if i > at {
                (1u32 << (i - at).min(8)) - 1
            } else {
                0
            }
        };
        let mut bits = near.to_bitmask() & lanes(to) & !lanes(from);
        while bits != 0 {
            let lane = bits.trailing_zeros() as usize;
            if f(at + lane) {
                return true;
            }
            bits &= bits - 1;
        }
        false
    }
}

/// Eight entries of `v` from `at` (`at + 8 <= N`), or for `N < 8` all of
/// them, padded with `+inf`.
#[inline]
fn load<const N: usize>(v: &[f32; N], at: usize) -> f32x8 {
    if N >= 8 {
        let mut a = [0.0f32; 8];
        a.copy_from_slice(&v[at..at + 8]);
        f32x8::from_array(a)
    } else {
        f32x8::from_array(core::array::from_fn(|j| {
            v.get(j).copied().unwrap_or(f32::INFINITY)
        }))
    }
}

/// The lower edge of bucket `b`, a thousandth of a bucket low so that a
/// query that rounds into bucket `b` never starts past an entry it needs.
fn bucket_lo(base: f32, inv_width: f32, b: usize) -> f32 {
    if inv_width > 0.0 {
        base + (b as f32 - 1e-3) / inv_width
    } else {
        f32::NEG_INFINITY
    }
}

/// Two unit vectors spanning the plane perpendicular to `l`, the first
/// along the direction in which the spheres' centres spread most there
/// (the principal axis of their projections), so that a sweep along it
/// meets few of them.
fn spread_axes(spheres: &[Ball], l: DVec3) -> (DVec3, DVec3) {
    let helper = if l.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let a = math::normalize64(helper - l * helper.dot(l));
    let b = math::normalize64(l.cross(a));
    let n = spheres.len() as f64;
    let mean = spheres
        .iter()
        .fold(DVec3::ZERO, |s, p| s + p.center.as_dvec3())
        / n;
    let (mut saa, mut sab, mut sbb) = (0.0, 0.0, 0.0);
    for p in spheres {
        let d = p.center.as_dvec3() - mean;
        let (x, y) = (d.dot(a), d.dot(b));
        saa += x * x;
        sab += x * y;
        sbb += y * y;
    }
    // The principal axis of [[saa, sab], [sab, sbb]] is at angle theta
    // with tan(2 theta) = 2 sab / (saa - sbb).
    // Its cosine and sine from those of 2 theta, with square roots only
    // (an axis, not an angle, is what is wanted).
    let half = 0.5 * (saa - sbb);
    let h = math::sqrt64(half * half + sab * sab);
    let (c, s) = if h > 0.0 {
        let cos2 = half / h;
        let s = math::sqrt64(((1.0 - cos2) * 0.5).max(0.0));
        (
            math::sqrt64(((1.0 + cos2) * 0.5).max(0.0)),
            if sab < 0.0 { -s } else { s },
        )
    } else {
        (1.0, 0.0)
    };
    let u = math::normalize64(a * c + b * s);
    let w = math::normalize64(l.cross(u));
    if u.is_finite() && w.is_finite() {
        (u, w)
    } else {
        (a, b)
    }
}
