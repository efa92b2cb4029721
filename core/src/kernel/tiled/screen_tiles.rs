//! Which spheres a camera ray can hit, by tile of the image, for scenes of
//! any size: each sphere's pixel box (the SIMD kernel's conservative box,
//! [`pixel_box_or_whole`](crate::kernel::simd::screen_bins::pixel_box_or_whole)) is entered in every tile it meets, the tiles'
//! lists in order of the spheres' nearest possible depth, so that a group
//! of rays can stop at the first candidate that lies behind everything it
//! has already hit.
//!
//! A tile is one lane group wide (8 columns) and `tile_h` rows tall
//! (one at the finest, doubled until the lists fit the words given); each
//! entry packs the sphere's index (24 bits) with a mask of the eighths of
//! the tile's rows the box covers (a bit a row in tiles of 8 rows or
//! fewer), so that a group skips the spheres that miss its row without
//! reading them. Tiles of fewer than 8 rows fit only where the boxes are
//! few or small: there a group's list holds little but its own row's.
//!
//! Where most boxes are small (a sphere a few pixels across or less, seen
//! from afar), a group also checks each ball's [`Fixed`] spans, its
//! slopes' exact extent, before testing it: the box is padded a pixel
//! each way for any sample in the pixel, and is mostly padding around
//! such a disc.
//!
//! A sphere whose box is the whole image and which reaches the eye plane
//! (one around the eye, or beside it and big) is in no tile: every group
//! tests it, from the `always` list. Any other sphere the eye plane cuts
//! has a box, the part of the image its lines of sight reach, and a
//! nearest depth of 0. Spheres wholly behind the eye are in no list at
//! all.

use core::ops::Range;

use super::lists::{self, Enter};
use crate::Camera;
use crate::fork::{self, Fork, Pass};
use crate::kernel::simd::screen_bins::{
    PAD_ANGLE, PAD_DISC, PAD_REL, PixelBox, Reach, SLIVER, View, behind, box_of, lines_defined,
    pixel_box_within, slopes, whole_box,
};
use crate::math;
use crate::prepared::{Ball, Prepared};
use wide::{f32x8, f64x4};

/// Columns of a tile: one lane group.
pub(crate) const TILE_W: u32 = 8;

/// Bits of an entry below the sphere's index: the row mask.
const MASK_BITS: u32 = 8;

/// The bits a sort key leaves out (see `classify`).
pub(crate) const KEY_LOW: u32 = 0xff;

/// Relative margin of a sphere's nearest depth, against the rounding of
/// the kernel's `t` (a few `eps` of the distance).
const NEAR_MARGIN: f64 = 1e-5;

/// The screen tiles of one frame: offsets into the frame's words.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ScreenTiles {
    /// Where the spheres every group tests start, and how many.
    always: usize,
    always_len: usize,
    /// `tiles + 1` offsets (relative to `entries`): tile `t`'s list is
    /// `entries + table[t] .. entries + table[t + 1]`.
    table: usize,
    entries: usize,
    tiles_x: u32,
    tile_h: u32,
    /// Rows per bit of an entry's row mask (`tile_h / 8`, at least 1).
    rows_per_bit: u32,
    /// Where each ball's [`Fixed`] spans start (two words a ball).
    spans: usize,
    /// A lane's coordinate in those units is `q * scale + origin`, with
    /// `q` its ray's `q.x` or `q.y` (one rounding: `scale` is a power of
    /// two).
    span_scale: f32,
    span_origin: [f32; 2],
    /// Whether the groups check the spans: most of the boxed balls are
    /// [`small`] (the rest have whole spans).
    pub spans_pay: bool,
    /// Whether the tiles were built; without them every group tests
    /// every sphere.
    pub built: bool,
    /// Words of the region the tiles take.
    pub used: usize,
}

/// What one group of rays tests: the spheres of `always`, then those of
/// `list` whose entries have `bit` set, in order of nearest depth.
pub(crate) struct Candidates<'w> {
    pub always: &'w [u32],
    pub list: &'w [u32],
    pub bit: u32,
}

/// What [`ScreenTiles::fit`] found.
pub(crate) enum Fit {
    /// The tiles fit, with these counts.
    Fits(Counts),
    /// They do not, with these counts.
    Counted(Counts),
    /// They do not: the spheres every group tests alone take more.
    Uncounted,
}

impl ScreenTiles {
    /// No tiles: every group tests every sphere.
    pub const NONE: ScreenTiles = ScreenTiles {
        always: 0,
        always_len: 0,
        table: 0,
        entries: 0,
        tiles_x: 0,
        tile_h: 0,
        rows_per_bit: 0,
        spans: 0,
        span_scale: 0.0,
        span_origin: [0.0; 2],
        spans_pay: false,
        built: false,
        used: 0,
    };

    /// The tiles of `balls` (prepared for `head`'s camera) are built in
    /// two steps on `fork`'s threads: this one, then
    /// [`ScreenTiles::lists`], which reads only the records (and between
    /// them, on two threads, [`ScreenTiles::fit`]).
    ///
    /// Each ball's `near` is set to its nearest depth `t`, its [`Fixed`]
    /// spans to its two words of `tight`, and its record (four words) to
    /// `records`, dropping the balls no pixel sees; returns how many
    /// records it kept.
    pub fn boxes<F: Fork>(
        fork: &F,
        head: &Prepared<()>,
        balls: &mut [Ball],
        records: &mut [u32],
        tight: &mut [u32],
    ) -> usize {
        let view = View::of(head);
        // A product per sphere, not a division: the depth bound's margin
        // (NEAR_MARGIN) is far above the ulp this rounds differently.
        let inv_focal_q = 1.0 / f64::from(head.focal);
        let whole = whole_box(&view);
        let (records, _) = records.as_chunks_mut::<4>();
        // Classify: boxed (a record of depth key, index and box), always
        // (a record keyed to sort after every boxed one), or never.
        let fixed = Fixed::for_view(&view);
        let (tight, _) = tight.as_chunks_mut::<2>();
        let n = balls.len();
        let kept = fork::compact(
            fork,
            &mut records[..balls.len()],
            (&mut *balls, &mut tight[..n]),
            0,
            &|start, out, (piece, tight): (&mut [Ball], &mut [[u32; 2]])| {
                let mut k = 0;
                let mut keep = |rec: Option<[u32; 4]>| {
                    if let Some(rec) = rec {
                        out[k] = rec;
                        k += 1;
                    }
                };
                let (fours, rest) = piece.as_chunks_mut::<4>();
                let (tight4, tight_rest) = tight.as_chunks_mut::<4>();
                for (i, (four, tight)) in fours.iter_mut().zip(tight4).enumerate() {
                    let first = start + 4 * i;
                    for rec in classify4(four, tight, first, (&view, fixed), inv_focal_q, whole) {
                        keep(rec);
                    }
                }
                let first = start + 4 * fours.len();
                for (i, (ball, tight)) in rest.iter_mut().zip(tight_rest).enumerate() {
                    keep(classify(
                        ball,
                        tight,
                        first + i,
                        (&view, fixed),
                        inv_focal_q,
                        whole,
                    ));
                }
                k
            },
        );
        fork.passed(Pass::TileBoxes);
        kept
    }

    /// Whether the tiles of the `kept` records [`ScreenTiles::boxes`]
    /// left in `records` fit `limit` words at some height, with the tiles'
    /// counts (which [`ScreenTiles::lists`] would otherwise make again:
    /// they do not depend on the records' order), unless the records every
    /// group tests take more than `limit` on their own.
    pub fn fit<F: Fork>(
        fork: &F,
        head: &Prepared<()>,
        records: &[u32],
        kept: usize,
        limit: usize,
    ) -> Fit {
        let (records, _) = records.as_chunks::<4>();
        let records = &records[..kept];
        let always_len = records.iter().filter(|r| r[0] == ALWAYS).count();
        if always_len > limit {
            return Fit::Uncounted;
        }
        let counts = count_all(fork, records);
        match choose_height(head, &counts.0, limit - always_len) {
            Some(_) => Fit::Fits(counts),
            None => Fit::Counted(counts),
        }
    }

    /// The tiles of the `kept` records [`ScreenTiles::boxes`] left in
    /// `records` (scratch from here on), the spans at offset `spans` of the
    /// frame's words. The lists go in `region` (at offset `base`), all of
    /// which is scratch for the sort: the finest tiles that fit its first
    /// `limit` words, or, when none do, its first `most`. `counts`, when
    /// given, are [`ScreenTiles::fit`]'s.
    pub fn lists<F: Fork>(
        fork: &F,
        head: &Prepared<()>,
        (kept, counts): (usize, Option<Counts>),
        (records, spans): (&mut [u32], usize),
        region: &mut [u32],
        (base, limit, most): (usize, usize, usize),
    ) -> Self {
        let fixed = Fixed::for_view(&View::of(head));
        let (records, _) = records.as_chunks_mut::<4>();
        let records = &mut records[..kept];
        super::sort::sort_records_in(fork, records, region);
        fork.passed(Pass::TileSort);
        let boxed = records.partition_point(|r| r[0] != ALWAYS);
        let always_len = kept - boxed;
        let mut tiles = ScreenTiles {
            always: base,
            always_len,
            table: base + always_len,
            entries: 0,
            tiles_x: head.width.div_ceil(TILE_W),
            tile_h: 0,
            rows_per_bit: 0,
            spans,
            // Exact: the units and the retina scale are powers of two.
            span_scale: fixed.scale() / head.retina_scale,
            span_origin: [head.width, head.height]
                .map(|size| (size as f32 / 2.0 + 1.5) * fixed.scale()),
            spans_pay: false,
            built: false,
            used: 0,
        };
        if always_len > most.min(region.len()) {
            return tiles;
        }
        for (slot, rec) in region.iter_mut().zip(&records[boxed..]) {
            *slot = rec[1];
        }
        let records = &records[..boxed];

        // The finest tiles whose table and lists fit: the entries of every
        // height of tile found in one pass. Where none fit the share the
        // tiles are meant to have, they may take more (a dense scene, its
        // spheres many tiles wide): without tiles every camera ray tests
        // every sphere, and the light grid can coarsen instead.
        let region_len = region.len();
        // Zero where the giants' list alone takes more than `words`: then no
        // height fits (a table takes two words at least).
        let room = |words: usize| words.min(region_len).saturating_sub(always_len);
        let tiles_x = tiles.tiles_x;
        let (heights, smalls) = counts.unwrap_or_else(|| count_all(fork, records));
        let region = &mut region[always_len..];
        // The spans pay where most boxes are small.
        tiles.spans_pay = 2 * smalls >= records.len();
        let chosen = choose_height(head, &heights, room(limit))
            .or_else(|| choose_height(head, &heights, room(most.max(limit))));
        let Some((tile_h, rows, table_len, entries_len)) = chosen else {
            return tiles;
        };
        tiles.used = always_len + table_len + entries_len;
        tiles.tile_h = tile_h;
        tiles.rows_per_bit = (tile_h / MASK_BITS).max(1);
        tiles.entries = tiles.table + table_len;
        tiles.built = true;

        let (table, rest) = region.split_at_mut(table_len);
        let grid = Tiles { tile_h, tiles_x };
        let counted = lists::count(fork, &grid, records, (tiles_x, rows), table, rest);
        debug_assert_eq!(counted, entries_len);
        fork.passed(Pass::TileCount);
        lists::scatter(
            fork,
            &grid,
            records,
            (tiles_x, rows),
            table,
            &mut rest[..entries_len],
        );
        fork.passed(Pass::TileLists);
        tiles
    }

    /// The tiles of row `row`, from the frame's `words`: what the row's
    /// groups look up their candidates in.
    #[inline]
    pub fn row<'w>(&self, words: &'w [u32], row: u32) -> TileRow<'w> {
        // Two divisions a row, not a group (as a group's, with the lookup
        // out of line, they were about 60 instructions a group).
        let ty = row / self.tile_h;
        let first = (ty * self.tiles_x) as usize;
        TileRow {
            always: &words[self.always..self.always + self.always_len],
            table: &words[self.table + first..self.table + first + self.tiles_x as usize + 1],
            entries: &words[self.entries..],
            bit: 1 << ((row - ty * self.tile_h) / self.rows_per_bit),
        }
    }

    /// Every ball's [`Fixed`] spans, two words a ball, from the frame's
    /// `words`.
    #[inline]
    pub fn spans<'w>(&self, words: &'w [u32]) -> &'w [u32] {
        &words[self.spans..]
    }

    /// The coordinates of a group's lanes, for the [`Fixed`] spans: those
    /// of its rays' `q.x`, and that of their shared `q.y`.
    #[inline]
    pub fn lanes(&self, qx: f32x8, qy: f32) -> (f32x8, f32) {
        let [ox, oy] = self.span_origin;
        (
            qx * f32x8::splat(self.span_scale) + f32x8::splat(ox),
            qy * self.span_scale + oy,
        )
    }
}

/// One row's tiles (see [`ScreenTiles::row`]).
pub(crate) struct TileRow<'w> {
    always: &'w [u32],
    /// The offsets of the row's tiles' lists, and the one after them.
    table: &'w [u32],
    entries: &'w [u32],
    bit: u32,
}

impl<'w> TileRow<'w> {
    /// The candidates of the group of rays at column `x` (a multiple of
    /// 8).
    #[inline]
    pub fn candidates(&self, x: u32) -> Candidates<'w> {
        let t = (x / TILE_W) as usize;
        let (from, to) = (self.table[t] as usize, self.table[t + 1] as usize);
        Candidates {
            always: self.always,
            list: &self.entries[from..to],
            bit: self.bit,
        }
    }
}

/// The index an entry names.
#[inline]
pub(crate) fn entry_index(entry: u32) -> usize {
    (entry >> MASK_BITS) as usize
}

/// Heights of tile tried: 1 row, doubled up to `1 << (TILE_HEIGHTS - 1)`,
/// the most rows an image has.
const TILE_HEIGHTS: usize = (Camera::MAX_SIZE.trailing_zeros() + 1) as usize;

/// The entries tiles of each height would take, and how many of the
/// boxes are small (see [`count_entries`]).
pub(crate) type Counts = ([usize; TILE_HEIGHTS], usize);

/// [`count_entries`] of the boxed ones of `records` (not those every
/// group tests), on `fork`'s threads.
fn count_all<F: Fork>(fork: &F, records: &[[u32; 4]]) -> Counts {
    fork::reduce(
        fork,
        records,
        0,
        &|_, piece| count_entries(piece.iter().filter(|r| r[0] != ALWAYS)),
        &|(a, sa), (b, sb)| (core::array::from_fn(|k| a[k] + b[k]), sa + sb),
    )
}

/// The finest height of tile (`1 << k` rows, `k` the index into
/// `heights`, the entries each would take) whose table and lists fit
/// `room` words: the height, the rows of tiles, the table's words and the
/// entries.
fn choose_height(
    head: &Prepared<()>,
    heights: &[usize; TILE_HEIGHTS],
    room: usize,
) -> Option<(u32, u32, usize, usize)> {
    let tiles_x = head.width.div_ceil(TILE_W);
    for (k, &entries) in heights.iter().enumerate() {
        let tile_h = 1u32 << k;
        let rows = head.height.div_ceil(tile_h);
        let table_len = (tiles_x * rows) as usize + 1;
        if table_len <= room && entries <= room - table_len {
            return Some((tile_h, rows, table_len, entries));
        }
        if tile_h >= head.height.next_power_of_two() {
            break;
        }
    }
    None
}

/// The entries tiles of `1 << k` rows would take, for each `k`, and how
/// many of the balls are [`small`].
fn count_entries<'r>(
    records: impl Iterator<Item = &'r [u32; 4]>,
) -> ([usize; TILE_HEIGHTS], usize) {
    let mut sums = [0usize; TILE_HEIGHTS];
    let mut smalls = 0;
    for r in records {
        let (x0, x1) = (r[2] & 0xffff, r[2] >> 16);
        let (y0, y1) = (r[3] & 0xffff, r[3] >> 16);
        smalls += usize::from(small_box((x0, x1), (y0, y1)));
        let across = (x1 / TILE_W - x0 / TILE_W + 1) as usize;
        for (k, sum) in sums.iter_mut().enumerate() {
            let shift = k as u32;
            *sum += across * ((y1 >> shift) - (y0 >> shift) + 1) as usize;
        }
    }
    (sums, smalls)
}

/// The key of a record of a sphere every group tests: after every
/// depth (a finite `t`'s bits are below it).
const ALWAYS: u32 = u32::MAX;

/// Sets `ball.near` and returns its record: `[t_near bits, index, x0 |
/// x1 << 16, y0 | y1 << 16]` for a sphere with a box, `[ALWAYS, index, ..]`
/// for one whose box is the whole image and which reaches the eye plane,
/// `None` for one no pixel sees (wholly behind the eye, or off the
/// image).
#[inline(always)]
fn classify(
    ball: &mut Ball,
    tight: &mut [u32; 2],
    index: usize,
    (view, fixed): (&View, Fixed),
    inv_focal_q: f64,
    whole: PixelBox,
) -> Option<[u32; 4]> {
    ball.near = f32::INFINITY;
    let reach = Reach::of(ball);
    let b = pixel_box_within(ball, view, reach)?;
    *tight = if small(&b) {
        tight_of(ball, view, reach, fixed)
    } else {
        [WHOLE_SPAN; 2]
    };
    Some(record(ball, index, b, reach, inv_focal_q, whole))
}

/// The tight spans of a ball in front of the eye plane (see [`Fixed`]):
/// [`pixel_box_within`]'s slopes, the same operations, as pixel
/// coordinates.
fn tight_of(ball: &Ball, view: &View, reach: Reach, fixed: Fixed) -> [u32; 2] {
    let c = ball.center.as_dvec3();
    let r = reach.radius;
    let denom = c.z * c.z - r * r;
    let inv = 1.0 / denom;
    let axis = |c: f64, cz: f64, size: u32| {
        let (radicand, m) = (c * c + denom, c * cz);
        let rr = r * math::sqrt64(radicand);
        let (k1, k2) = slopes(c, m, rr, r, inv);
        let half = f64::from(size) / 2.0 - 0.5;
        let ends = (
            k1.min(k2) * view.focal + half,
            k1.max(k2) * view.focal + half,
        );
        (lines_defined(denom, radicand, c, cz, r), ends)
    };
    let front = denom > 0.0;
    let (x, y) = (axis(c.x, c.z, view.width), axis(c.y, c.z, view.height));
    [fixed.span(front && x.0, x.1), fixed.span(front && y.0, y.1)]
}

/// Each ball's tight spans, `[x, y]`, kept beside the tiles: the pixel
/// coordinates (pixel `i`'s centre at `i`, a sample's offset in its pixel
/// added) between which a ray can meet the ball's padded sphere, in
/// units of `1 / scale` pixel from `-2`, rounded out by a unit more, as
/// `lo | hi << 16`. A group tests a ball only for the lanes inside both
/// (see `tiled::nearest_sorted`): the pixel box, padded a pixel each way
/// for any sample in the pixel, is four or five pixels a side for a
/// sphere of half a pixel, of which the disc covers about a hundredth.
///
/// A ray meets the sphere only if its projection on each axis's plane
/// (`x`-`z`, `y`-`z`) meets the sphere's disc there, so only if its
/// slope `q.x / q.z` lies between that disc's tangents' (for a disc wholly
/// in front of the eye plane); the slope's pixel coordinate is `q.x /
/// scale + W / 2 - 0.5` exactly (`q.z` is the focal length in the same
/// scaled units). The unit of margin covers the `f64` slopes' rounding
/// and the one rounding of a lane's coordinate in `f32` (below `2^-10`
/// pixel at 16,384 pixels across, against a unit of at least `1 / 2`).
/// An axis whose box is not bounded by its slopes (not defined, not
/// finite, or the eye plane cutting the disc) is whole.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Fixed {
    scale: f64,
}

/// The widest pixel box (in each axis, pixels less one) whose ball gets
/// tight spans: a larger sphere's box is little more than its disc, and
/// checking the spans cost more than the tests they saved (5% of a frame's
/// instructions on the 2^14 and 2^17 clouds, all spans kept).
const SMALL_BOX: u16 = 7;

/// Whether a ball of box `b` gets tight spans (see [`SMALL_BOX`]).
#[inline(always)]
fn small(b: &PixelBox) -> bool {
    small_box((b.x0.into(), b.x1.into()), (b.y0.into(), b.y1.into()))
}

/// [`small`] of a box by its columns and rows: the rule the frame's
/// choice to check the spans counts by, from the records.
#[inline(always)]
fn small_box((x0, x1): (u32, u32), (y0, y1): (u32, u32)) -> bool {
    let most = u32::from(SMALL_BOX);
    x1 - x0 <= most && y1 - y0 <= most
}

/// A tight span that every lane is inside.
pub(crate) const WHOLE_SPAN: u32 = 0xffff << 16;

impl Fixed {
    /// The finest units (at most 1/64 pixel) in which every coordinate of
    /// `view`'s pixels fits 16 bits.
    pub fn for_view(view: &View) -> Self {
        let size = f64::from(view.width.max(view.height)) + 4.0;
        let mut scale = 64.0;
        while size * scale > f64::from(u16::MAX) {
            scale /= 2.0;
        }
        Self { scale }
    }

    /// Units per pixel.
    pub fn scale(self) -> f32 {
        self.scale as f32
    }

    /// The span from pixel coordinate `lo` to `hi`, rounded out, when
    /// `bounded` and both are finite; the whole span otherwise.
    #[inline(always)]
    fn span(self, bounded: bool, (lo, hi): (f64, f64)) -> u32 {
        if !(bounded && lo.is_finite() && hi.is_finite()) {
            return WHOLE_SPAN;
        }
        // Clamped to 16 bits, which keeps the order (a lane's coordinate
        // always fits).
        let lo = (math::floor64((lo + 2.0) * self.scale) - 1.0).clamp(0.0, 65535.0);
        let hi = (math::ceil64((hi + 2.0) * self.scale) + 1.0).clamp(0.0, 65535.0);
        lo as u32 | (hi as u32) << 16
    }
}

/// `2^52`: below it, an `f64`'s units are whole.
const TWO_52: f64 = (1u64 << 52) as f64;

/// [`Fixed::span`] of four balls' slopes' pixel coordinates `(lo, hi)`,
/// the same operations, for the lanes of `bounded` (the rest whole).
#[inline(always)]
fn spans4(fixed: Fixed, bounded: f64x4, (lo, hi): (f64x4, f64x4)) -> [u32; 4] {
    let bounded = (bounded & lo.is_finite() & hi.is_finite()).to_bitmask();
    let (units, most) = (f64x4::splat(fixed.scale), f64x4::splat(65535.0));
    let lo = ((lo + 2.0) * units).floor() - 1.0;
    let hi = ((hi + 2.0) * units).ceil() + 1.0;
    // Whole numbers in 0 ..= 65535, so `2^52` more has them as its low
    // bits: the conversion, without `as`'s checks for the out of range.
    let bits = |v: f64x4| -> [u64; 4] {
        bytemuck::cast(v.fast_max(f64x4::ZERO).fast_min(most) + f64x4::splat(TWO_52))
    };
    let (lo, hi) = (bits(lo), bits(hi));
    core::array::from_fn(|lane| {
        if bounded >> lane & 1 == 1 {
            (lo[lane] & 0xffff) as u32 | ((hi[lane] & 0xffff) as u32) << 16
        } else {
            WHOLE_SPAN
        }
    })
}

/// The end of [`classify`], for a ball of box `b` and reach `reach` (a
/// ball wholly behind the eye has no box, so never gets here).
#[inline(always)]
fn record(
    ball: &mut Ball,
    index: usize,
    b: PixelBox,
    reach: Reach,
    inv_focal_q: f64,
    whole: PixelBox,
) -> [u32; 4] {
    let c = ball.center.as_dvec3();
    let (d, r) = (reach.distance, reach.radius);
    let is_whole = b == whole;
    if is_whole && c.z <= r {
        // Reaches the eye plane: tested everywhere.
        return [ALWAYS, index as u32, 0, 0];
    }
    let t_near = ((c.z - r - NEAR_MARGIN * d) * inv_focal_q).max(0.0) as f32;
    // Rounded down to 15 bits of mantissa (a non-negative float's bits
    // order as the floats, and clearing low bits moves toward zero): the
    // bound stays a lower bound, 3e-5 looser, and the sort's keys share
    // their lowest byte, a radix pass fewer.
    let t_near = f32::from_bits(t_near.to_bits() & !KEY_LOW);
    ball.near = t_near;
    // Non-negative floats sort as their bits.
    [
        t_near.to_bits(),
        index as u32,
        u32::from(b.x0) | u32::from(b.x1) << 16,
        u32::from(b.y0) | u32::from(b.y1) << 16,
    ]
}

/// [`classify`] of four balls at once: the square roots and divisions of
/// their [`Reach`] and [`pixel_box_within`] in `f64x4` lanes, the same
/// operations in the same order (so the same to the bit, which
/// `classify4_equals_classify` checks), then each ball's decisions on its
/// own ([`box_of`], [`record`]). One ball at a time, those roots and the
/// division were a chain the processor waited on, about 40 ns a ball at a
/// million spheres.
fn classify4(
    balls: &mut [Ball; 4],
    tight: &mut [[u32; 2]; 4],
    first: usize,
    (view, fixed): (&View, Fixed),
    inv_focal_q: f64,
    whole: PixelBox,
) -> [Option<[u32; 4]>; 4] {
    let lanes = |f: &dyn Fn(&Ball) -> f32| f64x4::from(balls.each_ref().map(|b| f64::from(f(b))));
    let (cx, cy, cz) = (
        lanes(&|b| b.center.x),
        lanes(&|b| b.center.y),
        lanes(&|b| b.center.z),
    );
    // Reach::of.
    let distance2 = cx * cx + cy * cy + cz * cz;
    let distance = distance2.sqrt();
    let r2 = lanes(&|b| b.r2);
    let plain = lanes(&|b| f32::from(u8::from(b.plain))).simd_gt(f64x4::ZERO);
    let r = plain.select((r2 + PAD_DISC * distance2).sqrt(), r2.sqrt() * PAD_REL)
        + PAD_ANGLE * distance;
    // pixel_box_within: the slopes and the spans' ends.
    let denom = cz * cz - r * r;
    let inv = f64x4::ONE / denom;
    let (zero, sliver) = (f64x4::ZERO, f64x4::splat(SLIVER));
    let front = denom.simd_gt(zero);
    let (zz, rr2) = (cz * cz, r * r);
    let axis = |c: f64x4, size: u32| {
        let (radicand, m) = (c * c + denom, c * cz);
        let rr = r * radicand.sqrt();
        // slopes, lines_defined and pixel_ends, the same operations.
        let big = m.simd_lt(zero).select(m - rr, m + rr);
        let (k1, k2) = (big * inv, (c * c - rr2) / big);
        let defined = denom.abs().simd_gt(sliver * (zz + rr2))
            & radicand.simd_gt(sliver * (c * c + zz + rr2));
        let (lo, hi) = (k1.min(k2), k1.max(k2));
        let half = f64::from(size) / 2.0 - 0.5;
        let (lo, hi) = (lo * view.focal + half, hi * view.focal + half);
        let ends = [
            lo.floor() - 1.0,
            lo.ceil() + 1.0,
            hi.floor() - 1.0,
            hi.ceil() + 1.0,
        ]
        .map(|e| e.to_array());
        (defined, ends, (lo, hi))
    };
    let (x, y) = (axis(cx, view.width), axis(cy, view.height));
    let lanes = |(defined, ends, _): (f64x4, [[f64; 4]; 4], _)| {
        let defined = defined.to_bitmask();
        (
            core::array::from_fn::<_, 4, _>(|lane| defined >> lane & 1 == 1),
            core::array::from_fn::<_, 4, _>(|lane| ends.map(|e| e[lane])),
        )
    };
    let (xs, ys) = (lanes(x), lanes(y));
    let (cz, r, distance, denom) = (
        cz.to_array(),
        r.to_array(),
        distance.to_array(),
        denom.to_array(),
    );
    // A loop, not `array::from_fn`: its closure was a call per ball.
    let mut out = [None; 4];
    let mut smalls = 0;
    for (lane, (ball, out)) in balls.iter_mut().zip(&mut out).enumerate() {
        ball.near = f32::INFINITY;
        if behind(cz[lane], r[lane]) {
            continue;
        }
        let reach = Reach {
            distance: distance[lane],
            radius: r[lane],
        };
        let (x_, y_) = ((xs.0[lane], xs.1[lane]), (ys.0[lane], ys.1[lane]));
        *out = box_of(denom[lane] > 0.0, x_, y_, view).map(|b| {
            smalls |= u32::from(small(&b)) << lane;
            record(ball, first + lane, b, reach, inv_focal_q, whole)
        });
    }
    *tight = [[WHOLE_SPAN; 2]; 4];
    if smalls != 0 {
        let spans = [
            spans4(fixed, front & x.0, x.2),
            spans4(fixed, front & y.0, y.2),
        ];
        for (lane, tight) in tight.iter_mut().enumerate() {
            if smalls >> lane & 1 == 1 {
                *tight = [spans[0][lane], spans[1][lane]];
            }
        }
    }
    out
}

/// The tiles as a grid of cells for [`lists`]: rows of tiles.
struct Tiles {
    tile_h: u32,
    tiles_x: u32,
}

impl Enter for Tiles {
    /// Each tile of the band that the box of `rec` meets, with the mask of
    /// the eighths of its rows the box covers.
    #[inline]
    fn enter(&self, rec: &[u32; 4], (lo, hi): (u32, u32), mut emit: impl FnMut(Range<usize>, u32)) {
        let (x0, x1) = (rec[2] & 0xffff, rec[2] >> 16);
        let (y0, y1) = (rec[3] & 0xffff, rec[3] >> 16);
        // Boxed records have `x0 <= x1`; an empty one would enter nothing.
        if x0 > x1 {
            return;
        }
        // Shifts, not divisions: a tile's height is a power of two.
        debug_assert!(self.tile_h.is_power_of_two());
        let shift = self.tile_h.trailing_zeros();
        // A row a bit in tiles of up to 8 rows.
        let bit_shift = shift.saturating_sub(MASK_BITS.trailing_zeros());
        let last = self.tile_h - 1;
        // Half-open: the bounds are 16-bit, so `+ 1` cannot wrap.
        for ty in (y0 >> shift).max(lo)..((y1 >> shift) + 1).min(hi) {
            let top = ty << shift;
            let from = y0.max(top) - top;
            let to = y1.min(top + last) - top;
            let (b0, b1) = (from >> bit_shift, to >> bit_shift);
            let mask = ((1u32 << (b1 + 1)) - 1) & !((1u32 << b0) - 1);
            let row = (ty * self.tiles_x) as usize;
            emit(
                row + (x0 / TILE_W) as usize..row + (x1 / TILE_W) as usize + 1,
                rec[1] << MASK_BITS | mask,
            );
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::Vec3;

    /// Four lanes at once give each ball the record and depth bound one
    /// ball at a time gives it, to the bit: balls in front of the eye,
    /// behind it, around the eye plane, off the image and covering it,
    /// through narrow and wide lenses.
    #[test]
    fn classify4_equals_classify() {
        let mut next = crate::testing::uniform(0x9e37_79b9_7f4a_7c15);
        let (mut compared, mut cut, mut bounded) = (0, 0, 0);
        for (focal, width, height) in [(1098.0, 1024, 1024), (40.0, 640, 480), (4e4, 61, 61)] {
            let view = View {
                focal,
                width,
                height,
            };
            let inv_focal_q = 1.0 / (focal / 2048.0);
            let whole = whole_box(&view);
            for round in 0..20_000 {
                let mut ball = |_| {
                    let spread = [1e-3, 0.1, 1.0][round % 3];
                    let center = Vec3::new(
                        ((next() - 0.5) * spread) as f32,
                        ((next() - 0.5) * spread) as f32,
                        ((next() - 0.3) * spread) as f32,
                    );
                    // Radii from far below the spread to above it, and now
                    // and then exactly the depth (the eye plane).
                    let mut r = (spread * 1e-4 * 1e4f64.powf(next())) as f32;
                    if round % 97 == 0 {
                        r = center.z.abs();
                    }
                    Ball {
                        center,
                        r2: r * r,
                        // Both paddings (the eye near or not).
                        plain: round % 5 == 0,
                        ..Ball::EMPTY
                    }
                };
                let mut four: [Ball; 4] = core::array::from_fn(&mut ball);
                let mut one = four;
                let mut tight = [[0; 2]; 4];
                let fixed = Fixed::for_view(&view);
                let got = classify4(&mut four, &mut tight, 8, (&view, fixed), inv_focal_q, whole);
                for (k, ball) in one.iter_mut().enumerate() {
                    let mut tight_one = [0; 2];
                    let want = classify(
                        ball,
                        &mut tight_one,
                        8 + k,
                        (&view, fixed),
                        inv_focal_q,
                        whole,
                    );
                    assert_eq!(got[k], want, "lane {k} of round {round}: {:?}", ball.center);
                    assert_eq!(four[k].near.to_bits(), ball.near.to_bits());
                    if want.is_some() {
                        assert_eq!(tight[k], tight_one, "spans of lane {k}, round {round}");
                        bounded += usize::from(tight_one != [WHOLE_SPAN; 2]);
                    }
                    compared += usize::from(want.is_some());
                    let c = ball.center.as_dvec3();
                    let r = f64::from(ball.r2).sqrt();
                    cut += usize::from(c.z.abs() < r && want.is_some_and(|w| w[0] != ALWAYS));
                }
            }
        }
        // Most of the 120,000 balls are kept (in front of the eye, on the
        // image), and some the eye plane cuts are kept with a part of
        // the image (not the whole, not none).
        assert!(compared > 80_000, "{compared}");
        assert!(cut > 500, "{cut}");
        // The small balls (about 30% of those kept) have spans bounded
        // on some axis.
        assert!(bounded > compared / 5, "{bounded} of {compared}");
    }
}
