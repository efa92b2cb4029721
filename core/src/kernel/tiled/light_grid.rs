//! Which spheres a shadow ray can meet, for scenes of any size. Every
//! shadow ray runs parallel to the light `l`, so in the plane
//! perpendicular to `l` it is a point and each sphere a disc: the plane is
//! cut into square cells, each listing the spheres whose (padded) disc
//! meets it, in order of how far toward the light they reach (`l_hi`,
//! the largest `x . l` over the sphere), farthest first. A shadow ray
//! from `P` sweeps its cell's list and stops at the first sphere that
//! lies wholly behind `P` (`l_hi <= P . l`): all after it do too.
//!
//! The discs are padded for the rounding of the shadow test and of the
//! projections, by what the shadow test's own error bounds allow (see
//! [`shadow_radius`]: a few millionths of the frame, where the SIMD
//! kernel's light bins pad by the plain test's worst case), and each
//! disc's cell range by a hundredth of a cell more, far above the rounding
//! of a query's cell coordinate (`f32`, at most 4096 cells a side).

use core::ops::Range;

use glam::{DVec2, DVec3, Vec3};
use wide::{f32x8, i32x8};

use super::lists::{self, Enter};
use super::screen_tiles::KEY_LOW;
use crate::fork::{self, Fork, Pass};
use crate::kernel::simd::light_bins::SLACK;
use crate::math;
use crate::prepared::Ball;

/// Most cells along either axis.
const MAX_SIDE: u32 = 4096;

/// The finest cell, in mean disc diameters.
const CELL_PER_DIAMETER: f64 = 0.5;

/// A grid is tried when its lists are expected to take at most this
/// times the words left (they vary about the expectation with the discs'
/// places in the grid).
const TRY_ABOVE_EXPECTED: f64 = 1.05;

/// Cell-unit margin of every disc's cell range.
const CELL_MARGIN: f64 = 0.01;

/// A disc wider than this many mean diameters is a giant: it is in no
/// cell, the grid's bounds and cell size are those of the other discs, and
/// every shadow ray tests it. A ground sphere under a cloud of particles
/// spanned the grid otherwise: the cells, 1/4096 of its width, each held
/// hundreds of the particles. At most `n / GIANT` discs can be giants.
const GIANT: f64 = 256.0;

/// A giant's cell range: empty (`u0 > u1`, `w0 > w1`), which no real
/// range is.
const NO_CELLS: Cells = Cells {
    u0: 1,
    u1: 0,
    w0: 1,
    w1: 0,
};

/// The light grid of one frame: its plane, cells and offsets into the
/// frame's words.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LightGrid {
    /// Unit vectors spanning the plane perpendicular to the light.
    pub u: Vec3,
    /// See `u`.
    pub w: Vec3,
    /// The grid's corner in `(u, w)`.
    u0: f32,
    w0: f32,
    /// Cells per unit length.
    inv_cell: f32,
    nu: u32,
    nw: u32,
    /// `cells + 1` offsets relative to `entries`.
    table: usize,
    entries: usize,
    /// Where the giants start in the frame's words, and how many: the
    /// spheres in no cell, which every shadow ray tests (see [`GIANT`]).
    always: usize,
    always_len: usize,
    /// Whether the grid was built; without it a shadow ray tests every
    /// sphere.
    pub built: bool,
}

/// What [`LightGrid::discs`] found of the discs, for [`LightGrid::lists`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Discs {
    /// The light, and the plane's axes across it.
    l: DVec3,
    u: DVec3,
    w: DVec3,
    /// The bounds of the discs that are not giants (the third lane: the
    /// largest radius).
    lo: DVec3,
    hi: DVec3,
    /// The sum of those discs' diameters, and of their squares.
    diameters: DVec2,
    /// The diameter above which a disc is a giant (listed for every cell):
    /// [`GIANT`] times the mean diameter of all the discs.
    giant: f64,
    /// How many discs are giants.
    giants: usize,
    /// The balls.
    n: usize,
}

/// A cell range: columns `u0 ..= u1`, rows `w0 ..= w1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Cells {
    pub u0: u32,
    pub u1: u32,
    pub w0: u32,
    pub w1: u32,
}

impl LightGrid {
    /// No grid: every shadow ray tests every sphere.
    pub const NONE: LightGrid = LightGrid {
        u: Vec3::X,
        w: Vec3::Y,
        u0: 0.0,
        w0: 0.0,
        inv_cell: 0.0,
        nu: 1,
        nw: 1,
        table: 0,
        entries: 0,
        always: 0,
        always_len: 0,
        built: false,
    };

    /// Builds the grid of `balls` for the unit light `light`, on `fork`'s
    /// threads.
    ///
    /// Each ball's `l_hi` is set; `records` (four words per ball) is
    /// scratch; `region` (at offset `base` of the frame's words) holds the
    /// lists.
    pub fn build<F: Fork>(
        fork: &F,
        light: Vec3,
        balls: &mut [Ball],
        records: &mut [u32],
        region: &mut [u32],
        base: usize,
    ) -> Self {
        let discs = Self::discs(fork, light, balls, records);
        Self::lists(fork, &discs, balls, records, region, base)
    }

    /// The first pass of [`LightGrid::build`]: each ball's disc into its
    /// record and its `l_hi` into the ball. The rest
    /// ([`LightGrid::lists`]) reads the balls but writes none, so it can
    /// run beside other work that reads them.
    pub fn discs<F: Fork>(fork: &F, light: Vec3, balls: &mut [Ball], records: &mut [u32]) -> Discs {
        let l = light.as_dvec3();
        let (u, w) = plane(l);
        let n = balls.len();
        let mut discs = Discs {
            l,
            u,
            w,
            lo: DVec3::ZERO,
            hi: DVec3::ZERO,
            diameters: DVec2::ZERO,
            giant: f64::INFINITY,
            giants: 0,
            n,
        };
        if n == 0 {
            return discs;
        }
        // Each disc's centre and padded radius, and the ball's sort key,
        // kept in the records (a pass over them reads a quarter of the
        // bytes of one over the balls' first lines); the bounds and
        // the sum of the diameters (summed in the same pieces whatever the
        // fork, so the same to the bit).
        let (records, _) = records.as_chunks_mut::<4>();
        let records = &mut records[..n];
        // (The bounds' third lane carries the largest radius.)
        let bounds = |lo: DVec3, hi: DVec3, (cu, cw, r): (f32, f32, f32)| {
            (
                lo.min(DVec3::new(f64::from(cu - r), f64::from(cw - r), 0.0)),
                hi.max(DVec3::new(
                    f64::from(cu + r),
                    f64::from(cw + r),
                    f64::from(r),
                )),
            )
        };
        let combine = |(lo_a, hi_a, d_a): (DVec3, DVec3, DVec2), (lo_b, hi_b, d_b)| {
            (lo_a.min(lo_b), hi_a.max(hi_b), d_a + d_b)
        };
        let none = (
            DVec3::splat(f64::INFINITY),
            DVec3::splat(f64::NEG_INFINITY),
            DVec2::ZERO,
        );
        let (lo, hi, diameters) = fork::reduce(
            fork,
            (&mut *balls, &mut *records),
            0,
            &|_, (balls, records)| {
                let (mut lo, mut hi, mut diameters) = none;
                for (ball, rec) in balls.iter_mut().zip(records.iter_mut()) {
                    let ((cu, cw, r), l_hi) = disc(ball, u, w, l);
                    ball.l_hi = l_hi;
                    (lo, hi) = bounds(lo, hi, (cu, cw, r));
                    // The sum of the diameters and of their squares.
                    let d = 2.0 * f64::from(r);
                    diameters += DVec2::new(d, d * d);
                    *rec = [
                        cu.to_bits(),
                        cw.to_bits(),
                        r.to_bits(),
                        !order_bits(ball.l_hi),
                    ];
                }
                (lo, hi, diameters)
            },
            &combine,
        );
        let kept = |rec: &[u32; 4]| {
            let f = |k: usize| f32::from_bits(rec[k]);
            (f(0), f(1), f(2))
        };
        // Giants: the bounds and sums of the other discs, found again from
        // the records, only in a scene that has any.
        let giant = GIANT * diameters.x / n as f64;
        let is_giant = move |r: f32| 2.0 * f64::from(r) > giant;
        let (lo, hi, diameters, giants) = if 2.0 * hi.z > giant {
            let (lo, hi, d) = fork::reduce(
                fork,
                &*records,
                0,
                &|_, records| {
                    let (mut lo, mut hi, mut diameters) = none;
                    for rec in records {
                        let disc = kept(rec);
                        if !is_giant(disc.2) {
                            (lo, hi) = bounds(lo, hi, disc);
                            let d = 2.0 * f64::from(disc.2);
                            diameters += DVec2::new(d, d * d);
                        }
                    }
                    (lo, hi, diameters)
                },
                &combine,
            );
            let giants = records.iter().filter(|r| is_giant(kept(r).2)).count();
            (lo, hi, d, giants)
        } else {
            (lo, hi, diameters, 0)
        };
        fork.passed(Pass::LightDiscs);
        (discs.lo, discs.hi, discs.diameters) = (lo, hi, diameters);
        (discs.giant, discs.giants) = (giant, giants);
        discs
    }

    /// The rest of [`LightGrid::build`] after [`LightGrid::discs`], with
    /// the same `balls` and `records`.
    pub fn lists<F: Fork>(
        fork: &F,
        discs: &Discs,
        balls: &[Ball],
        records: &mut [u32],
        region: &mut [u32],
        base: usize,
    ) -> Self {
        let Discs {
            l,
            u,
            w,
            lo,
            hi,
            diameters,
            giant,
            giants,
            n,
        } = *discs;
        let mut grid = LightGrid {
            u: u.as_vec3(),
            w: w.as_vec3(),
            u0: 0.0,
            w0: 0.0,
            inv_cell: 0.0,
            nu: 1,
            nw: 1,
            table: base,
            entries: base,
            always: base,
            always_len: 0,
            built: false,
        };
        if n == 0 || giants == n || giants > region.len() {
            return grid;
        }
        let (records, _) = records.as_chunks_mut::<4>();
        let records = &mut records[..n];
        let kept = |rec: &[u32; 4]| {
            let f = |k: usize| f32::from_bits(rec[k]);
            (f(0), f(1), f(2))
        };
        // The giants `discs` counted: `diameters` leaves them out, so the
        // cut-off is not found again from it.
        let is_giant = move |r: f32| 2.0 * f64::from(r) > giant;
        // The giants' list first, then the table and the lists.
        let (always, region) = region.split_at_mut(giants);
        let base = base + giants;
        let n = n - giants;
        let kept = |rec: &[u32; 4]| {
            let (cu, cw, r) = kept(rec);
            (f64::from(cu), f64::from(cw), f64::from(r))
        };

        let (width, height) = (hi.x - lo.x, hi.y - lo.y);
        // A cell half as wide as the mean disc (the finest that pays: the
        // lists then hold few spheres that miss a point of the cell), or
        // wider where the plane is large for the count or the words few.
        let mut cell = (CELL_PER_DIAMETER * diameters.x / n as f64)
            .max(width.max(height) / f64::from(MAX_SIDE))
            .max(f64::MIN_POSITIVE);
        // The finest grid whose table and lists fit. Each try writes every
        // record's sort key and cell range over its disc and counts the
        // entries into the table; a try after one that did so finds the
        // discs again from the balls. A grid whose lists are expected to
        // take clearly more words than are left is not tried: a disc of
        // diameter `d` meets `(d / cell + 2 CELL_MARGIN + 1)^2` cells on
        // average over its place in the grid.
        let mut discs_kept = true;
        let b = 1.0 + 2.0 * CELL_MARGIN;
        let expected =
            |inv: f64| n as f64 * b * b + 2.0 * b * diameters.x * inv + diameters.y * inv * inv;
        let chosen = loop {
            let nu = (math::ceil64(width / cell) as u32).clamp(1, MAX_SIDE);
            let nw = (math::ceil64(height / cell) as u32).clamp(1, MAX_SIDE);
            let table_len = (nu * nw) as usize + 1;
            let inv = 1.0 / cell;
            if table_len <= region.len()
                && expected(inv) <= TRY_ABOVE_EXPECTED * (region.len() - table_len) as f64
            {
                // Farthest toward the light first, then sphere order.
                let entry = |(cu, cw, r): (f64, f64, f64), key: u32, index: usize| {
                    let cells = if is_giant(r as f32) {
                        NO_CELLS
                    } else {
                        range(cu, cw, r, lo, inv, nu, nw)
                    };
                    [
                        key,
                        index as u32,
                        cells.u0 | cells.u1 << 16,
                        cells.w0 | cells.w1 << 16,
                    ]
                };
                if discs_kept {
                    // The balls are not read again: the records hold the key.
                    fork::for_each(fork, &mut *records, &|start, records| {
                        for (i, rec) in records.iter_mut().enumerate() {
                            *rec = entry(kept(rec), rec[3], start + i);
                        }
                    });
                } else {
                    fork::for_each(fork, (balls, &mut *records), &|start, (balls, records)| {
                        for (i, (ball, rec)) in balls.iter().zip(records).enumerate() {
                            let ((cu, cw, r), _) = disc(ball, u, w, l);
                            let disc = (f64::from(cu), f64::from(cw), f64::from(r));
                            *rec = entry(disc, !order_bits(ball.l_hi), start + i);
                        }
                    });
                }
                discs_kept = false;
                let (table, spare) = region.split_at_mut(table_len);
                let entries = lists::count(fork, &Grid { nu }, records, (nu, nw), table, spare);
                if entries <= region.len() - table_len {
                    break Some((nu, nw, inv, table_len, entries));
                }
            }
            if nu == 1 && nw == 1 {
                break None;
            }
            cell *= 1.5;
        };
        let Some((nu, nw, inv, table_len, entries_len)) = chosen else {
            return grid;
        };
        fork.passed(Pass::LightCount);
        // The sort's scratch is the words past the table (the lists' to
        // be, and more than the records need in any grid that fits a
        // frame's words; with less, the sort sorts in place).
        let (table, rest) = region.split_at_mut(table_len);
        super::sort::sort_records_in(fork, records, rest);
        fork.passed(Pass::LightSort);
        grid.u0 = lo.x as f32;
        grid.w0 = lo.y as f32;
        grid.inv_cell = inv as f32;
        grid.nu = nu;
        grid.nw = nw;
        grid.table = base;
        grid.entries = base + table_len;
        grid.always_len = giants;
        grid.built = true;
        if giants > 0 {
            let no_cells = [
                NO_CELLS.u0 | NO_CELLS.u1 << 16,
                NO_CELLS.w0 | NO_CELLS.w1 << 16,
            ];
            let listed = records.iter().filter(|r| [r[2], r[3]] == no_cells);
            // Exactly the giants counted: a disc in no cell and not in
            // this list would cast no shadow.
            debug_assert_eq!(listed.clone().count(), giants);
            for (slot, rec) in always.iter_mut().zip(listed) {
                *slot = rec[1];
            }
        }
        lists::scatter(
            fork,
            &Grid { nu },
            records,
            (nu, nw),
            table,
            &mut rest[..entries_len],
        );
        fork.passed(Pass::LightLists);
        grid
    }

    /// The cells, as `cw * nu + cu`, of the points with `(P . u, P . w) =
    /// (pu, pw)` in each lane, clamped to the grid: the cell of `(cu, cw)`
    /// with `cu = floor((pu - u0) / cell)`, negatives (and NaN) to 0.
    ///
    /// Clamped as floats before the conversion, eight lanes at once: one
    /// lane at a time, the saturating `as u32` took about eight
    /// instructions a coordinate, a seventh of a shadowed group's work in a
    /// cloud of 2^14 spheres.
    #[inline]
    pub fn cells(&self, pu: f32x8, pw: f32x8) -> i32x8 {
        let at = |v: f32x8, origin: f32, n: u32| {
            let c = (v - f32x8::splat(origin)) * f32x8::splat(self.inv_cell);
            // `max` takes 0 where `c` is NaN; the clamped value (below
            // 4096) truncates as `as u32` would have.
            let c = c.max(f32x8::ZERO).min(f32x8::splat((n - 1) as f32));
            c.fast_trunc_int()
        };
        let nu = i32x8::splat(self.nu as i32);
        at(pw, self.w0, self.nw) * nu + at(pu, self.u0, self.nu)
    }

    /// The giants, which every shadow ray tests (none in most scenes).
    #[inline]
    pub fn always<'w>(&self, words: &'w [u32]) -> &'w [u32] {
        &words[self.always..self.always + self.always_len]
    }

    /// The spheres of cell `id` (`cw * nu + cu`, as [`cells`](Self::cells)
    /// gives it), reaching farthest toward the light first.
    #[inline]
    pub fn list<'w>(&self, words: &'w [u32], id: i32) -> &'w [u32] {
        let t = id as usize;
        let table = &words[self.table..];
        &words[self.entries + table[t] as usize..self.entries + table[t + 1] as usize]
    }
}

/// Unit vectors `u`, `w` spanning the plane perpendicular to the unit
/// light `l`.
fn plane(l: DVec3) -> (DVec3, DVec3) {
    let helper = if l.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = math::normalize64(helper - l * helper.dot(l));
    (u, math::normalize64(l.cross(u)))
}

/// How far from a sphere's centre a shadow ray it blocks can pass,
/// measured across the light: the radius of its shadow's disc.
///
/// The shadow test reports "blocked" only where the disc it decided on is
/// not negative (or where the ray starts on the sphere and heads in):
///
/// - the plain `b^2 - c` from the rounded point, where it is clear of its
///   rounding bound: then the exact disc of that point and the ball's
///   `f32` centre is not negative either, and the ray passes within `r`;
/// - else the split origin's `r^2 - |perp|^2`: its `perp` is off by a few
///   `eps |P - C|` (below `1e-6` in the frame's unit ball), and its
///   origin and centre lie within a few `eps` of the rounded point and
///   centre, so the ray passes within `r (1 + eps) + 1e-6`;
/// - a start on the surface, within `ON_SURFACE r` of it.
///
/// So `r (1 + 1e-5)` and two `SLACK`s (`8e-6`, with the projections'
/// rounding) hold every blocked ray. The SIMD kernel's light bins pad for
/// the plain test alone, `sqrt(r^2 + 32 eps (1 + |C|)^2)`: for the
/// spheres of a million-sphere cloud (`r` about `1e-3` in frame units)
/// that is twice the radius, and a sweep met four times as many spheres
/// that do not block (counted in `benches/README.md`). `shadow_discs_hold_every_blocked_ray` checks the
/// bound against the shadow test near the edge of the disc: the farthest
/// blocked ray it finds passes 5e-8 beyond `r`.
fn shadow_radius(ball: &Ball) -> f64 {
    math::sqrt64(f64::from(ball.r2)) * (1.0 + SHADOW_REL) + 2.0 * SLACK
}

/// Relative margin of a shadow's disc (see [`shadow_radius`]).
const SHADOW_REL: f64 = 1e-5;

/// The disc of `ball` in the plane of `u` and `w` (perpendicular to the
/// light `l`), padded, in `f32`: centre `(cu, cw)` and radius; and the
/// ball's `l_hi`.
#[inline(always)]
fn disc(ball: &Ball, u: DVec3, w: DVec3, l: DVec3) -> ((f32, f32, f32), f32) {
    let c = ball.center.as_dvec3();
    let r = shadow_radius(ball);
    let (cu, cw, cl) = (c.dot(u), c.dot(w), c.dot(l));
    // In f32 the disc grows by the rounding of its centre (below 1.2e-7 in
    // the frame's unit ball), so a tenth of SLACK more.
    let (cu, cw, r) = (cu as f32, cw as f32, (r + SLACK / 10.0) as f32);
    // Rounded up to a multiple of 256 in the order of the floats' bits
    // (still an upper bound, by 3e-5 of itself at most): the sort's keys
    // then share their lowest byte, a radix pass fewer.
    let l_hi = from_order_bits(order_bits((cl + r as f64) as f32) | KEY_LOW);
    ((cu, cw, r), l_hi)
}

/// The light grid as a grid of cells for [`lists`]: rows of `nu`
/// cells.
struct Grid {
    nu: u32,
}

impl Enter for Grid {
    #[inline]
    fn enter(&self, rec: &[u32; 4], (lo, hi): (u32, u32), mut emit: impl FnMut(Range<usize>, u32)) {
        let (u0, u1) = (rec[2] & 0xffff, rec[2] >> 16);
        let (w0, w1) = (rec[3] & 0xffff, rec[3] >> 16);
        // A giant's empty range (`u0 > u1`) enters no cell (and would make
        // a reversed run).
        if u0 > u1 {
            return;
        }
        // Half-open: the bounds are 16-bit, so `+ 1` cannot wrap.
        for cw in w0.max(lo)..(w1 + 1).min(hi) {
            let row = (cw * self.nu) as usize;
            emit(row + u0 as usize..row + u1 as usize + 1, rec[1]);
        }
    }
}

/// The cells a disc of centre `(cu, cw)` and radius `r` meets, with the
/// margin.
#[inline(always)]
fn range(cu: f64, cw: f64, r: f64, lo: DVec3, inv: f64, nu: u32, nw: u32) -> Cells {
    let at = |v: f64, origin: f64, n: u32| {
        // `as` truncates, which is the floor for the non-negative (and
        // the rest go to 0 either way).
        let c = (v - origin) * inv;
        (c.max(0.0) as u32).min(n - 1)
    };
    Cells {
        u0: at(cu - r - CELL_MARGIN / inv, lo.x, nu),
        u1: at(cu + r + CELL_MARGIN / inv, lo.x, nu),
        w0: at(cw - r - CELL_MARGIN / inv, lo.y, nw),
        w1: at(cw + r + CELL_MARGIN / inv, lo.y, nw),
    }
}

/// The bits of `x` as an unsigned integer in the order of the floats.
fn order_bits(x: f32) -> u32 {
    let b = x.to_bits();
    if b >> 31 == 1 { !b } else { b | 1 << 31 }
}

/// The float whose [`order_bits`] are `k`.
fn from_order_bits(k: u32) -> f32 {
    f32::from_bits(if k >> 31 == 1 { k & !(1 << 31) } else { !k })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fork::Sequential;

    /// The cell of one coordinate as one lane at a time found it (before
    /// `cells` clamped eight at once): `as u32` saturating, then clamped.
    fn one_lane(v: f32, origin: f32, inv_cell: f32, n: u32) -> u32 {
        (((v - origin) * inv_cell) as u32).min(n - 1)
    }

    /// `from_order_bits` undoes `order_bits`, and rounding the bits up
    /// to a multiple of 256 never lowers a bound.
    #[test]
    fn order_bits_round_trip_and_round_up() {
        for x in [
            0.0f32, -0.0, 1.0, -1.0, 1e-30, -1e-30, 0.3, -0.3, 1e30, -1e30,
        ] {
            assert_eq!(from_order_bits(order_bits(x)).to_bits(), x.to_bits());
            let up = from_order_bits(order_bits(x) | KEY_LOW);
            assert!(
                up >= x && (up - x).abs() <= 3.1e-5 * x.abs().max(1e-37),
                "{x} -> {up}"
            );
        }
    }

    #[test]
    fn cells_match_the_one_lane_saturating_cell() {
        let grid = LightGrid {
            u0: -3.25,
            w0: 0.5,
            inv_cell: 7.3,
            nu: 40,
            nw: 4096,
            ..LightGrid::NONE
        };
        // Inside, on the corner, just below it, far out either way or not
        // a number (saturated by `as`), among random points in and around
        // the grid.
        let special = [
            -3.25,
            -3.250_000_2,
            0.5,
            0.499_999_97,
            -1e30,
            1e30,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -0.0,
            561.5,
        ];
        let mut x = 0x9e37_79b9u32;
        let mut random = move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            (x as f32 / u32::MAX as f32) * 1200.0 - 300.0
        };
        for round in 0..20_000 {
            let pu = f32x8::from_array(core::array::from_fn(|k| {
                if (round + k) % 5 == 0 {
                    special[(round + k) % special.len()]
                } else {
                    random() / 100.0
                }
            }));
            let pw = f32x8::from_array(core::array::from_fn(|k| {
                if (round + 3 * k) % 4 == 0 {
                    special[(round / 3 + k) % special.len()]
                } else {
                    random()
                }
            }));
            let got = grid.cells(pu, pw).to_array();
            let (pu, pw) = (pu.to_array(), pw.to_array());
            for k in 0..8 {
                let cu = one_lane(pu[k], grid.u0, grid.inv_cell, grid.nu);
                let cw = one_lane(pw[k], grid.w0, grid.inv_cell, grid.nw);
                assert_eq!(
                    got[k] as u32,
                    cw * grid.nu + cu,
                    "lane {k}: pu {} pw {}",
                    pu[k],
                    pw[k]
                );
            }
        }
    }
    /// Balls of a cloud in a unit ball: centres and radii from `seed`.
    fn cloud<const N: usize>(seed: u32) -> [Ball; N] {
        let mut x = seed;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            x as f32 / u32::MAX as f32 * 2.0 - 1.0
        };
        core::array::from_fn(|_| {
            let center = Vec3::new(next(), next(), next()) * 0.5;
            let r = 0.01 + 0.02 * next().abs();
            Ball {
                center,
                r2: r * r,
                ..Ball::EMPTY
            }
        })
    }

    /// Every ball is listed in the cells of points well inside its
    /// shadow's disc, and each list runs from the farthest toward the
    /// light: in a grid built at once and in one whose first try did not
    /// fit its words (the records then no longer hold the discs, and the
    /// next try finds them again from the balls).
    #[test]
    fn lists_hold_each_disc_also_after_a_try_that_did_not_fit() {
        const N: usize = 1500;
        let light = Vec3::new(-1.0, -0.8, -0.45).normalize();
        let mut records = [0u32; 4 * N];
        let mut region = [0u32; 40 * N];
        let mut balls = cloud::<N>(0x2545_f491);
        let roomy = LightGrid::build(&Sequential, light, &mut balls, &mut records, &mut region, 0);
        assert!(roomy.built);
        let cells = (roomy.nu * roomy.nw) as usize;
        let used = roomy.entries + region[cells] as usize;
        for words in [40 * N, used, used - 1, used * 2 / 3] {
            let mut balls = cloud::<N>(0x2545_f491);
            let region = &mut region[..words];
            region.fill(0);
            let grid = LightGrid::build(&Sequential, light, &mut balls, &mut records, region, 0);
            assert!(grid.built, "{words} words");
            if words < used {
                assert!(grid.nu < roomy.nu, "{words} words: a coarser grid");
            }
            let (u, w) = (grid.u.as_dvec3(), grid.w.as_dvec3());
            for (i, ball) in balls.iter().enumerate() {
                let c = ball.center.as_dvec3();
                let (cu, cw) = (c.dot(u), c.dot(w));
                // Seven points on a circle of 0.99 r, and the centre.
                let r = math::sqrt64(f64::from(ball.r2)) * 0.99;
                let at = |k: usize| {
                    let a = k as f64 * core::f64::consts::TAU / 7.0;
                    let s = if k == 7 { 0.0 } else { r };
                    (
                        (cu + s * libm::cos(a)) as f32,
                        (cw + s * libm::sin(a)) as f32,
                    )
                };
                let pu = f32x8::from_array(core::array::from_fn(|k| at(k).0));
                let pw = f32x8::from_array(core::array::from_fn(|k| at(k).1));
                for id in grid.cells(pu, pw).to_array() {
                    let list = grid.list(region, id);
                    assert!(
                        list.contains(&(i as u32)),
                        "{words} words: ball {i} not in cell {id}"
                    );
                    assert!(
                        list.windows(2)
                            .all(|p| balls[p[0] as usize].l_hi >= balls[p[1] as usize].l_hi),
                        "{words} words: cell {id} out of order"
                    );
                }
            }
        }
    }

    /// A giant (a ground sphere under a cloud) is in the giants' list and
    /// in no cell, and the grid's cells are sized and bounded by the
    /// other discs, each of which is still listed where its disc is.
    #[test]
    fn a_giant_is_listed_apart_and_leaves_the_cells_fine() {
        const N: usize = 1500;
        let light = Vec3::new(-1.0, -0.8, -0.45).normalize();
        let mut records = [0u32; 4 * (N + 1)];
        let mut region = [0u32; 40 * N];
        let cloud = cloud::<N>(0x2545_f491);
        let mut balls = [Ball::EMPTY; N + 1];
        balls[..N].copy_from_slice(&cloud);
        let r = 1000.0f32;
        balls[N] = Ball {
            center: Vec3::new(0.0, r + 0.6, 0.0),
            r2: r * r,
            ..Ball::EMPTY
        };
        let grid = LightGrid::build(&Sequential, light, &mut balls, &mut records, &mut region, 0);
        assert!(grid.built);
        assert_eq!(grid.always(&region), [N as u32]);
        // The cloud is 1.04 wide across the light; cells of half a mean
        // diameter (0.02 to 0.06) make dozens of them, where the giant's
        // extent would have made 2 or 3.
        assert!(grid.nu >= 20 && grid.nw >= 20, "{} x {}", grid.nu, grid.nw);
        let (u, w) = (grid.u.as_dvec3(), grid.w.as_dvec3());
        for (i, ball) in balls[..N].iter().enumerate() {
            let c = ball.center.as_dvec3();
            let id = grid
                .cells(f32x8::splat(c.dot(u) as f32), f32x8::splat(c.dot(w) as f32))
                .to_array()[0];
            let list = grid.list(&region, id);
            assert!(list.contains(&(i as u32)), "ball {i} not in cell {id}");
            assert!(!list.contains(&(N as u32)), "the giant in cell {id}");
        }
    }
}

#[cfg(test)]
mod shadow_tests {
    use super::*;
    use crate::kernel::hit::{self, Origin, RowTerms};
    use crate::kernel::ray::{Rays, Sample};
    use crate::kernel::trace;
    use crate::prepared::Prepared;
    use crate::{Camera, HitMode, Material, Scene, Sphere};

    /// Where the centre ray of a 1x1 image (along the view axis) hits,
    /// as the shadow test gets it, when the point faces the light.
    fn origin(scene: &Scene<3>) -> Option<(Origin<f32>, Prepared<heapless::Vec<Ball, 3>>)> {
        let pre = Prepared::new(scene, HitMode::Near).unwrap();
        let q = Rays::new(&pre, 0, Sample::CENTRE).at::<f32>(0);
        let a2 = q.dot(q);
        let every = pre
            .spheres
            .iter()
            .enumerate()
            .map(|(k, ball)| (k, ball, RowTerms::new(ball, q.y, q.z)));
        let found = trace::nearest(&pre, q, a2, 1.0 / a2, every);
        let mut seen = None;
        trace::surface(&pre, q, a2, found, |o, _| {
            seen = Some(*o);
            false
        });
        seen.map(|o| (o, pre))
    }

    /// Spheres placed across the light from a shaded point by their radius
    /// and a few millionths of the frame more or less: wherever the shadow
    /// test says blocked, the point lies inside the sphere's shadow disc
    /// (as the grid pads it) and in front of its `l_hi`, so the grid lists
    /// the sphere in the point's cell and the sweep reaches it.
    #[test]
    fn shadow_discs_hold_every_blocked_ray() {
        let mut x = 0x2545_f491_9e37_79b9u64;
        let mut next = move || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 40) as f64 / (1u64 << 24) as f64
        };
        let mut range = move |lo: f64, hi: f64| lo + (hi - lo) * next();
        let (mut blocked, mut beyond_r, mut tried) = (0, 0, 0);
        for _ in 0..200_000 {
            let ra = range(0.5, 8.0);
            let a = DVec3::new(
                range(-0.4, 0.4) * ra,
                range(-0.4, 0.4) * ra,
                range(10.0, 40.0),
            );
            let light = DVec3::new(range(-1.0, 1.0), range(-1.0, 1.0), range(-1.0, -0.2));
            let mut scene = Scene::<3>::new(Camera::new(Vec3::ZERO, 1.0, 1, 1), light.as_vec3());
            let push = |scene: &mut Scene<3>, c: DVec3, r: f64| {
                let sphere = Sphere::new(c.as_vec3(), r as f32, Material::matte(1.0));
                scene.push(sphere).unwrap();
            };
            push(&mut scene, a, ra);
            // Pins the frame's scale (a power of two) whatever the rest.
            push(&mut scene, DVec3::new(0.0, 0.0, 60.0), 1.0);
            let Some((_, pre)) = origin(&scene) else {
                continue;
            };
            let scale = f64::from(pre.spheres[1].center.length()) / 60.0;
            // The hit point and the light in world units, in f64.
            let sphere_a = scene.spheres[0];
            let (ac, ar) = (sphere_a.center.as_dvec3(), f64::from(sphere_a.radius));
            let p = DVec3::new(
                0.0,
                0.0,
                ac.z - (ar * ar - ac.x * ac.x - ac.y * ac.y).sqrt(),
            );
            let l = scene.light.as_dvec3().normalize();
            let (u, w) = plane(l);
            let turn = range(0.0, core::f64::consts::TAU);
            let across = u * turn.cos() + w * turn.sin();
            // Radii from a millionth of the frame to a hundredth of it, the
            // centre across the light by the radius and -1e-6 to 3e-6 of
            // the frame more (where the shadow test's rounding decides).
            let rb = 10f64.powf(range(-6.0, -2.0)) / scale;
            let margin = range(-1e-6, 3e-6) / scale;
            let along = range(-2.0 * rb, 40.0);
            push(&mut scene, p + l * along + across * (rb + margin), rb);
            let Some((o, pre)) = origin(&scene) else {
                continue;
            };
            if o.index != 0 {
                continue;
            }
            tried += 1;
            let lf = pre.light;
            if !hit::shadow_ray(&pre.spheres, 2, &o, lf) {
                continue;
            }
            blocked += 1;
            // As the grid places the point and the disc.
            let (u, w) = plane(lf.as_dvec3());
            let ball = pre.spheres[2];
            let ((cu, cw, r), l_hi) = disc(&ball, u, w, lf.as_dvec3());
            let pu = o.p.dot_one(u.as_vec3());
            let pw = o.p.dot_one(w.as_vec3());
            let pl = o.p.dot_one(lf);
            let (du, dw) = (f64::from(pu) - f64::from(cu), f64::from(pw) - f64::from(cw));
            let d = (du * du + dw * dw).sqrt();
            assert!(
                d <= f64::from(r),
                "blocked {d:e} from the centre, disc {r:e} (r {:e})",
                f64::from(ball.r2).sqrt()
            );
            assert!(pl < l_hi, "blocked from {pl} beyond l_hi {l_hi}");
            beyond_r += usize::from(d > f64::from(ball.r2).sqrt());
        }
        // The cases mean something: many shadow tests, many blocked, and
        // some blocked rays pass outside the sphere's own radius (where the
        // padding decides).
        // (Seen: 195,098 tried, 48,290 blocked, 214 beyond r, the farthest
        // 5e-8 beyond it; the disc allows 8e-6 more.)
        assert!(
            tried > 150_000 && blocked > 30_000,
            "{tried} tried, {blocked} blocked"
        );
        assert!(beyond_r > 100, "{beyond_r} blocked rays passed beyond r");
    }
}
