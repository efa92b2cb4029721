//! The SIMD kernel's search structures, built per frame in the caller's
//! `u32` words, in time linear in the spheres plus two sorts.
//!
//! **Depth bounds.** Each sphere has a lower bound `t_near` of the hit `t`
//! any camera ray can have on it. A ray's search walks candidates by
//! `t_near` and stops at the first one beyond the ray's best hit so far:
//! no later candidate can be nearer, nor tie. The frame keeps its spheres
//! along a Morton curve of their image (their `order` field remembers the
//! scene's order for the tie rule), so that the spheres one group tests
//! lie close together in memory.
//!
//! **Screen tiles.** The image is cut into square tiles of `2^shift`
//! pixels (the smallest power of two, from 8, whose tiles and entries fit
//! the words given). Each sphere's conservative pixel box (see
//! [`pixel_box`]) is entered into every tile it meets, by a counting sort
//! over the spheres, and each tile's list is then sorted by `t_near`.
//! A group of eight pixels walks its tile's list (two, merged, where it
//! straddles tiles), tests the spheres whose box covers it and stops at the
//! depth bound. Spheres whose image is unbounded (they reach the eye
//! plane inside the view) come first in depth order, are in no tile and
//! are tested by every group.
//!
//! **Light grid.** Every shadow ray runs along the light `l`: in the plane
//! perpendicular to it a shadow ray is a point and a sphere a disc. The
//! discs' padded bounding squares are entered into a uniform grid of that
//! plane, each cell's list then sorted by the largest `x . l` over the sphere
//! (`l_hi`), descending: a shadow ray starting beyond it (`P . l > l_hi`)
//! cannot meet the sphere, so the walk stops there.
//!
//! Both are conservative for the kernel's `f32` arithmetic (the paddings
//! are those worked out in [`pixel_box`] and [`disc`]), so the image is
//! bit for bit that of testing every sphere (`tests.rs`).
//!
//! Layout of the words, `n` spheres: records `3n` (pixel box, two words,
//! and `t_near`), `l_hi` `n`, cell ends `n`, tile ends `n`, then the tile
//! entries and the light entries sharing the rest (each at least `n`).
//! The sorts' scratch (pairs of words) lives in the tile ends and tile
//! entries before those are filled.

use glam::{DVec3, Vec3};
use wide::f32x8;

use crate::math;
use crate::prepared::{Ball, Params};

/// The radius grows by this times the distance, to cover an angular error
/// of the ray direction (a few `eps`, held to `1e-6`).
pub(crate) const PAD_ANGLE: f64 = 1e-6;

/// Absolute slack on every light-plane bound, in the frame's units (where
/// all coordinates are below 2): far above the rounding of a projection.
const SLACK: f64 = 4e-6;

/// The relative margin of `t_near` below the exact nearest `t`: the
/// kernel's `t = s + tau` is off by a few `eps` of `(|C| + r) / f`, far
/// below this.
const T_MARGIN: f64 = 1e-4;

/// Smallest tile side, as a power of two (8 pixels: one lane group).
const MIN_SHIFT: u32 = 3;

/// Where the search data lives in the words, and the grids' shapes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Layout {
    /// Spheres.
    n: usize,
    /// Entries of the tile and the cell table each: the most tiles (cells).
    table: usize,
    /// Spheres tested by every group (the first `prefix` in depth order).
    pub prefix: usize,
    /// Tile side `2^shift` pixels.
    pub shift: u32,
    tiles_x: u32,
    tiles_y: u32,
    tile_entries: usize,
    light_entries: usize,
    /// Unit vectors spanning the plane perpendicular to the light.
    pub u: Vec3,
    /// See `u`.
    pub w: Vec3,
    u0: f32,
    w0: f32,
    u1: f32,
    w1: f32,
    inv_cell: f32,
    cells_u: u32,
    cells_w: u32,
}

const RECORDS: usize = 0;

impl Layout {
    fn l_hi(&self) -> usize {
        3 * self.n
    }
    fn cell_ends(&self) -> usize {
        4 * self.n
    }
    fn tile_ends(&self) -> usize {
        4 * self.n + self.table
    }
    fn tiles(&self) -> usize {
        4 * self.n + 2 * self.table
    }
    fn lights(&self) -> usize {
        self.tiles() + self.tile_entries
    }
}

/// The most tiles (and light cells) beyond one per sphere that spare words
/// buy: enough for 16-pixel tiles on a 1024 x 1024 image.
pub(crate) const EXTRA_TABLE: usize = 4096;

/// The search data of a frame: the layout and the words it describes.
#[derive(Clone, Copy)]
pub(crate) struct Bins<'a> {
    pub layout: &'a Layout,
    pub words: &'a [u32],
}

/// A sphere's candidate pixels, inclusive on both ends; `y0 > y1` for
/// none.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct PixelBox {
    pub x0: u16,
    pub x1: u16,
    pub y0: u16,
    pub y1: u16,
}

impl PixelBox {
    const NONE: PixelBox = PixelBox {
        x0: 1,
        x1: 0,
        y0: 1,
        y1: 0,
    };

    fn is_none(self) -> bool {
        self.y0 > self.y1
    }
}

impl Bins<'_> {
    /// The pixel box and depth bound of the sphere at `pos`.
    #[inline]
    pub fn record(&self, pos: usize) -> (PixelBox, f32) {
        let r = &self.words[RECORDS + 3 * pos..RECORDS + 3 * pos + 3];
        (
            PixelBox {
                x0: r[0] as u16,
                x1: (r[0] >> 16) as u16,
                y0: r[1] as u16,
                y1: (r[1] >> 16) as u16,
            },
            f32::from_bits(r[2]),
        )
    }

    /// The sphere positions of tile `(tx, ty)`, by depth bound.
    #[cfg(test)]
    pub fn tile(&self, tx: u32, ty: u32) -> &[u32] {
        let l = self.layout;
        let k = (ty * l.tiles_x + tx) as usize;
        let ends = &self.words[l.tile_ends()..l.tile_ends() + l.table];
        let start = if k == 0 { 0 } else { ends[k - 1] as usize };
        &self.words[l.tiles() + start..l.tiles() + ends[k] as usize]
    }

    /// The tiles of tile row `ty`, for a span's groups to look up.
    #[inline]
    pub fn row(&self, ty: u32) -> TileRow<'_> {
        let l = self.layout;
        let first = (ty * l.tiles_x) as usize;
        let ends = &self.words[l.tile_ends()..l.tile_ends() + l.table];
        TileRow {
            before: if first == 0 { 0 } else { ends[first - 1] },
            ends: &ends[first..first + l.tiles_x as usize],
            entries: &self.words[l.tiles()..l.tiles() + l.tile_entries],
        }
    }

    /// Tile columns.
    #[inline]
    pub fn tiles_x(&self) -> u32 {
        self.layout.tiles_x
    }

    /// The tile column of pixel column `x` (clamped to the grid).
    #[inline]
    pub fn tile_x(&self, x: u32) -> u32 {
        (x >> self.layout.shift).min(self.layout.tiles_x - 1)
    }

    /// The tile row of pixel row `y`.
    #[inline]
    pub fn tile_y(&self, y: u32) -> u32 {
        (y >> self.layout.shift).min(self.layout.tiles_y - 1)
    }

    /// `l_hi` of the sphere at `pos`.
    #[inline]
    pub fn l_hi(&self, pos: usize) -> f32 {
        f32::from_bits(self.words[self.layout.l_hi() + pos])
    }

    /// The light cells of eight points with light-plane coordinates
    /// `(pu, pw)`: the lanes inside the grid (within every disc's square;
    /// a NaN is outside) and their cell column and row, whole numbers as
    /// `f32`, as [`cell_index`] computes them.
    #[inline]
    pub fn cells(&self, pu: f32x8, pw: f32x8) -> (f32x8, f32x8, f32x8) {
        let l = self.layout;
        let valid = pu.simd_ge(f32x8::splat(l.u0))
            & pu.simd_le(f32x8::splat(l.u1))
            & pw.simd_ge(f32x8::splat(l.w0))
            & pw.simd_le(f32x8::splat(l.w1));
        let index = |x: f32x8, lo: f32, count: u32| {
            ((x - f32x8::splat(lo)) * f32x8::splat(l.inv_cell))
                .fast_max(f32x8::ZERO)
                .fast_min(f32x8::splat((count - 1) as f32))
                .trunc()
        };
        (
            valid,
            index(pu, l.u0, l.cells_u),
            index(pw, l.w0, l.cells_w),
        )
    }

    /// The cell of column `cu` and row `cw` (as [`Bins::cells`] gives
    /// them).
    #[inline]
    pub fn cell_of(&self, cu: f32, cw: f32) -> usize {
        cw as usize * self.layout.cells_u as usize + cu as usize
    }

    /// The sphere positions of light cell `k`, by `l_hi` descending.
    #[inline]
    pub fn light_cell(&self, k: usize) -> &[u32] {
        let l = self.layout;
        let ends = &self.words[l.cell_ends()..l.cell_ends() + l.table];
        let start = if k == 0 { 0 } else { ends[k - 1] as usize };
        &self.words[l.lights() + start..l.lights() + ends[k] as usize]
    }
}

/// One row of tiles: [`Bins::tile`] for each of its columns, with the
/// row's bounds found once.
#[derive(Clone, Copy)]
pub(crate) struct TileRow<'a> {
    before: u32,
    ends: &'a [u32],
    entries: &'a [u32],
}

impl<'a> TileRow<'a> {
    /// The list of tile column `tx` (`tx < tiles_x`).
    #[inline]
    pub fn tile(&self, tx: u32) -> &'a [u32] {
        let tx = tx as usize;
        let start = if tx == 0 {
            self.before
        } else {
            self.ends[tx - 1]
        };
        self.entries
            .get(start as usize..self.ends[tx] as usize)
            .unwrap_or_default()
    }

    /// Whether tile columns `tx0 ..= tx1` have no entries at all.
    #[inline]
    pub fn empty(&self, tx0: u32, tx1: u32) -> bool {
        let start = if tx0 == 0 {
            self.before
        } else {
            self.ends[tx0 as usize - 1]
        };
        self.ends[tx1 as usize] == start
    }
}

/// `floor((x - lo) * inv)` clamped to `0 .. count`: monotone in `x`, so a
/// point inside a square lands in one of the square's cells. The same
/// steps as [`Bins::cells`]: the product clamped to `[0, count - 1]`, then
/// truncated.
#[inline]
fn cell_index(x: f32, lo: f32, inv: f32, count: u32) -> u32 {
    let c = (x - lo) * inv;
    c.clamp(0.0, (count - 1) as f32) as u32
}

/// Where a ball goes in the frame's order, for the camera of `params`:
/// the spheres with an unbounded image first (they are the prefix every
/// group tests), then the others along a Morton curve of their box
/// centres (so that the spheres a group tests lie close together in
/// memory), the unseen last.
pub(crate) fn order_key(params: &Params) -> impl Fn(&Ball) -> u32 {
    let view = View {
        focal: f64::from(params.focal) / f64::from(params.retina_scale),
        scaled_focal: f64::from(params.focal),
        width: params.width,
        height: params.height,
    };
    move |ball| {
        let (b, _, whole) = classify(ball, &view);
        if b.is_none() {
            3 << 30
        } else if whole {
            0
        } else {
            let cx = (u32::from(b.x0) + u32::from(b.x1)) >> 2;
            let cy = (u32::from(b.y0) + u32::from(b.y1)) >> 2;
            1 << 30 | morton(cx) | morton(cy) << 1
        }
    }
}

/// The order-preserving `u32` of an `f32` (negative below positive).
fn ordered(x: f32) -> u32 {
    let b = x.to_bits();
    if b >> 31 == 1 { !b } else { b | 0x8000_0000 }
}

/// Sorts the first `len` balls of a frame into depth order and builds the
/// search data in `words` (`words.len() >= 8 len`). The balls' `order`
/// keeps their scene order.
pub(crate) fn build(params: &Params, balls: &mut [Ball], words: &mut [u32]) -> Layout {
    let n = balls.len();
    debug_assert!(words.len() >= 8 * n);
    let spare = words.len() - 8 * n;
    let table = n + EXTRA_TABLE.min(spare / 4);
    let entries = words.len() - 4 * n - 2 * table;
    let light_entries = (entries * 3 / 7).max(n);
    let mut layout = Layout {
        n,
        table,
        prefix: 0,
        shift: MIN_SHIFT,
        tiles_x: 1,
        tiles_y: 1,
        tile_entries: entries - light_entries,
        light_entries,
        u: Vec3::X,
        w: Vec3::Y,
        u0: 0.0,
        w0: 0.0,
        u1: 0.0,
        w1: 0.0,
        inv_cell: 0.0,
        cells_u: 1,
        cells_w: 1,
    };
    if n == 0 {
        return layout;
    }
    let view = View {
        focal: f64::from(params.focal) / f64::from(params.retina_scale),
        scaled_focal: f64::from(params.focal),
        width: params.width,
        height: params.height,
    };

    // The records, in the order `order_key` gave the balls: the spheres
    // with an unbounded image first (the prefix).
    for (i, ball) in balls.iter().enumerate() {
        let (b, t_near, whole) = classify(ball, &view);
        words[3 * i] = u32::from(b.x0) | u32::from(b.x1) << 16;
        words[3 * i + 1] = u32::from(b.y0) | u32::from(b.y1) << 16;
        words[3 * i + 2] = if whole { f32::NEG_INFINITY } else { t_near }.to_bits();
        if whole {
            layout.prefix += 1;
        }
    }

    build_light(&mut layout, params.light, balls, words);
    build_tiles(&mut layout, words, params.width, params.height);
    layout
}

/// The screen tiles, from the records of the depth-sorted spheres.
fn build_tiles(layout: &mut Layout, words: &mut [u32], width: u32, height: u32) {
    let n = layout.n;
    let tiles_of = |shift: u32| ((width - 1) >> shift) + 1;
    let mut shift = MIN_SHIFT;
    while (tiles_of(shift) as usize) * (((height - 1) >> shift) + 1) as usize > layout.table {
        shift += 1;
    }
    let record = |words: &[u32], p: usize| (words[3 * p], words[3 * p + 1]);
    let count = |words: &[u32], shift: u32| -> usize {
        (layout.prefix..n)
            .map(|p| {
                let (bx, by) = record(words, p);
                let (x0, x1, y0, y1) = (bx & 0xffff, bx >> 16, by & 0xffff, by >> 16);
                if y0 > y1 {
                    0
                } else {
                    (((x1 >> shift) - (x0 >> shift) + 1) * ((y1 >> shift) - (y0 >> shift) + 1))
                        as usize
                }
            })
            .sum()
    };
    while count(words, shift) > layout.tile_entries {
        shift += 1;
    }
    layout.shift = shift;
    layout.tiles_x = tiles_of(shift);
    layout.tiles_y = ((height - 1) >> shift) + 1;
    let tiles = (layout.tiles_x * layout.tiles_y) as usize;
    let (head, tail) = words.split_at_mut(layout.tiles());
    let (records, head) = head.split_at_mut(3 * n);
    let ends = &mut head[n + layout.table..n + 2 * layout.table];
    let entries = &mut tail[..layout.tile_entries];
    ends.fill(0);
    let each = |p: usize, f: &mut dyn FnMut(usize)| {
        let (bx, by) = (records[3 * p], records[3 * p + 1]);
        let (x0, x1, y0, y1) = (bx & 0xffff, bx >> 16, by & 0xffff, by >> 16);
        if y0 > y1 {
            return;
        }
        for ty in (y0 >> shift)..=(y1 >> shift) {
            for tx in (x0 >> shift)..=(x1 >> shift) {
                f((ty * layout.tiles_x + tx) as usize);
            }
        }
    };
    for p in layout.prefix..n {
        each(p, &mut |k| ends[k] += 1);
    }
    // Exclusive prefix sums: each tile's start, which the scatter moves to
    // its end.
    let mut sum = 0;
    for e in &mut ends[..tiles] {
        let c = *e;
        *e = sum;
        sum += c;
    }
    for p in layout.prefix..n {
        each(p, &mut |k| {
            entries[ends[k] as usize] = p as u32;
            ends[k] += 1;
        });
    }
    // Each tile's list by depth bound: a group walks it front to back.
    let mut start = 0;
    for &end in &ends[..tiles] {
        let list = &mut entries[start as usize..end as usize];
        list.sort_unstable_by_key(|&p| ordered(f32::from_bits(records[3 * p as usize + 2])));
        start = end;
    }
}

/// The bits of `x` (below 2^15) spread to the even bit positions.
fn morton(x: u32) -> u32 {
    let mut x = x & 0x7fff;
    x = (x | x << 8) & 0x00ff_00ff;
    x = (x | x << 4) & 0x0f0f_0f0f;
    x = (x | x << 2) & 0x3333_3333;
    (x | x << 1) & 0x5555_5555
}

/// The light grid.
fn build_light(layout: &mut Layout, light: Vec3, balls: &[Ball], words: &mut [u32]) {
    let n = layout.n;
    let l = light.as_dvec3();
    let helper = if l.x.abs() < 0.9 { DVec3::X } else { DVec3::Y };
    let u = (helper - l * helper.dot(l)).normalize();
    let w = l.cross(u).normalize();
    layout.u = u.as_vec3();
    layout.w = w.as_vec3();

    let (mut u0, mut w0, mut u1, mut w1) = (
        f32::INFINITY,
        f32::INFINITY,
        f32::NEG_INFINITY,
        f32::NEG_INFINITY,
    );
    let mut diameters = 0.0f64;
    for (p, ball) in balls.iter().enumerate() {
        let d = disc(ball, u, w, l);
        u0 = u0.min(d.u_lo);
        w0 = w0.min(d.w_lo);
        u1 = u1.max(d.u_hi);
        w1 = w1.max(d.w_hi);
        diameters += f64::from(d.u_hi - d.u_lo);
        words[layout.l_hi() + p] = d.l_hi.to_bits();
    }
    layout.u0 = u0;
    layout.w0 = w0;
    layout.u1 = u1;
    layout.w1 = w1;
    let (du, dw) = (f64::from(u1 - u0).max(1e-30), f64::from(w1 - w0).max(1e-30));
    let mean = diameters / n as f64;
    // About (1 + mean / cell)^2 cells per disc: start where that fills
    // the entries.
    let per_disc = layout.light_entries as f64 / n as f64;
    let fit = if per_disc > 1.05 {
        mean / (math::sqrt64(per_disc) - 1.0)
    } else {
        du.max(dw)
    };
    let mut cell = fit
        .max(mean)
        .max(math::sqrt64(du * dw / layout.table as f64))
        .max(1e-30);
    let shape = |cell: f64| -> (u32, u32) {
        let c = |d: f64| (math::ceil64(d / cell).clamp(1.0, 65536.0)) as u32;
        (c(du), c(dw))
    };
    loop {
        let (cu, cw) = shape(cell);
        if (cu as usize) * (cw as usize) <= layout.table {
            break;
        }
        cell *= 1.25;
    }
    let range = |d: &Disc, inv: f32, cu: u32, cw: u32| {
        (
            cell_index(d.u_lo, u0, inv, cu),
            cell_index(d.u_hi, u0, inv, cu),
            cell_index(d.w_lo, w0, inv, cw),
            cell_index(d.w_hi, w0, inv, cw),
        )
    };
    let (mut cu, mut cw, mut inv);
    loop {
        (cu, cw) = shape(cell);
        inv = (1.0 / cell) as f32;
        let total: usize = balls
            .iter()
            .map(|b| {
                let (a, b2, c, d) = range(&disc(b, u, w, l), inv, cu, cw);
                ((b2 - a + 1) * (d - c + 1)) as usize
            })
            .sum();
        if total <= layout.light_entries || (cu == 1 && cw == 1) {
            break;
        }
        cell *= 1.5;
    }
    layout.inv_cell = inv;
    layout.cells_u = cu;
    layout.cells_w = cw;

    // Scatter in position order (reading the balls in sequence), then
    // sort each cell's short list by l_hi, descending.
    let (head, tail) = words.split_at_mut(layout.lights());
    let cells = (cu * cw) as usize;
    let ends = &mut head[layout.cell_ends()..layout.cell_ends() + layout.table];
    ends.fill(0);
    let each = |p: usize, f: &mut dyn FnMut(usize)| {
        let (a, b, c, d) = range(&disc(&balls[p], u, w, l), inv, cu, cw);
        for y in c..=d {
            for x in a..=b {
                f((y * cu + x) as usize);
            }
        }
    };
    for p in 0..n {
        each(p, &mut |c| ends[c] += 1);
    }
    let mut sum = 0;
    for e in &mut ends[..cells] {
        let c = *e;
        *e = sum;
        sum += c;
    }
    let lights = &mut tail[..layout.light_entries];
    for p in 0..n {
        each(p, &mut |c| {
            lights[ends[c] as usize] = p as u32;
            ends[c] += 1;
        });
    }
    let (l_his, ends) = (
        &head[layout.l_hi()..layout.l_hi() + n],
        &head[layout.cell_ends()..],
    );
    let mut start = 0;
    for &end in &ends[..cells] {
        let list = &mut lights[start as usize..end as usize];
        list.sort_unstable_by_key(|&p| ordered(-f32::from_bits(l_his[p as usize])));
        start = end;
    }
}

/// A sphere's shadow in the light's plane: the padded disc's bounding
/// square and the largest `x . l` over the padded sphere.
struct Disc {
    u_lo: f32,
    u_hi: f32,
    w_lo: f32,
    w_hi: f32,
    l_hi: f32,
}

/// How far beyond `r` a shadow ray the kernel counts as meeting a sphere
/// can pass from its centre, in units of `eps (1 + |C|)`.
///
/// The kernel decides with the plain `disc = b^2 - c` only where that is
/// clear of its rounding bound (`SHADOW_SLOP`): there a meeting ray truly
/// meets. Elsewhere the offset form decides, `r^2 - |perp|^2` with `perp`
/// formed from the split origin, whose error is a few `eps |P - C|` in
/// distance, `|P - C| <= 1 + |C|`; and a start on the surface (within
/// `2 ON_SURFACE r` of it) that heads inside lies within `r (1 + 1e-5)` of
/// the centre. So the disc `r (1 + 1e-5) + 64 eps (1 + |C|)`, plus `SLACK`
/// for the projections, holds every ray that can be blocked.
const DISC_PAD: f64 = 64.0 / (1u64 << 24) as f64;

fn disc(ball: &Ball, u: DVec3, w: DVec3, l: DVec3) -> Disc {
    let centre = ball.center.as_dvec3();
    let reach = 1.0 + centre.length();
    let r = math::sqrt64(f64::from(ball.r2)) * (1.0 + 1e-5) + DISC_PAD * reach + SLACK;
    let (cu, cw, cl) = (centre.dot(u), centre.dot(w), centre.dot(l));
    Disc {
        u_lo: (cu - r) as f32,
        u_hi: (cu + r) as f32,
        w_lo: (cw - r) as f32,
        w_hi: (cw + r) as f32,
        l_hi: (cl + r) as f32,
    }
}

/// The camera, as far as the boxes need it.
struct View {
    /// Focal length in pixels.
    focal: f64,
    /// The focal length in the frame's units (a ray's `q.z`).
    scaled_focal: f64,
    width: u32,
    height: u32,
}

/// The sphere's pixel box, a lower bound of the `t` of its hits and
/// whether its box is the whole image (its image is unbounded).
fn classify(ball: &Ball, view: &View) -> (PixelBox, f32, bool) {
    let c = ball.center.as_dvec3();
    let r = math::sqrt64(f64::from(ball.r2));
    let t = (c.z - r - T_MARGIN * (c.length() + r)) / view.scaled_focal;
    let t_near = (t - t.abs() * 1e-6) as f32;
    match pixel_box(ball, view) {
        Some(b) => (b, t_near, false),
        None if outside_view(ball, view) => (PixelBox::NONE, t_near, false),
        None => (
            PixelBox {
                x0: 0,
                x1: (view.width - 1) as u16,
                y0: 0,
                y1: (view.height - 1) as u16,
            },
            t_near,
            true,
        ),
    }
}

/// The radius padded for the kernel's rounding (see [`pixel_box`]).
///
/// The kernel's camera-ray test (`hit::camera_ray`) decides with
/// `r^2 - |e|^2 + b^2 / a2` only where that is clear of its rounding bound
/// (a few `eps |e|^2`, `e` the centre's offset from the ray's anchor, no
/// longer than the centre's distance): there a hit is a true hit. Elsewhere
/// `r^2 - |perp|^2` decides, `perp` formed with an error of a few
/// `eps |e|`; the anchor form itself holds the centre to `eps |C|`. So a
/// ray the kernel counts as a hit passes within `r + 64 eps |C|` of the
/// centre, and `PAD_ANGLE |C|` more covers the pixel directions.
fn padded_radius(ball: &Ball) -> f64 {
    let distance = math::sqrt64(ball.center.as_dvec3().length_squared());
    math::sqrt64(f64::from(ball.r2)) * (1.0 + 1e-5) + (PAD_HIT + PAD_ANGLE) * distance
}

/// See [`padded_radius`]: `64 eps`.
const PAD_HIT: f64 = 64.0 / (1u64 << 24) as f64;

/// Whether the padded sphere lies wholly outside the view's pyramid (one
/// pixel wider on every side) or behind the eye: no ray can hit it.
fn outside_view(ball: &Ball, view: &View) -> bool {
    let c = ball.center.as_dvec3();
    let r = padded_radius(ball) * (1.0 + 1e-9);
    if c.z < -r {
        return true;
    }
    let (x, y, f) = (
        f64::from(view.width) / 2.0 + 1.0,
        f64::from(view.height) / 2.0 + 1.0,
        view.focal,
    );
    // Inward normals of the four side planes through the eye.
    let planes = [
        DVec3::new(-f, 0.0, x),
        DVec3::new(f, 0.0, x),
        DVec3::new(0.0, -f, y),
        DVec3::new(0.0, f, y),
    ];
    planes.iter().any(|n| n.normalize().dot(c) < -r)
}

/// The box of pixels whose rays may hit `sphere`: `Some(NONE)` when none
/// can, `None` when the image is unbounded (or the geometry degenerate):
/// the whole image.
///
/// The boxes are conservative: a sphere left out of a pixel's candidates
/// provably gives `disc < 0` for that pixel's ray *as the kernel computes
/// it in `f32`*, not only in exact arithmetic. Three paddings make sure:
///
/// - the kernel's `disc` has a rounding error below `13 eps |D|^2 |oc|^2`
///   (`eps = 2^-24`), so a ray whose exact distance to the centre exceeds
///   `sqrt(r^2 + 32 eps |oc|^2)` cannot come out with `disc >= 0`;
/// - the kernel's ray direction and the camera-space centre are off the
///   exact pixel direction by a few `eps` in angle, which moves the ray by
///   at most `|oc| * 1e-6` at the sphere;
/// - the box edges are rounded outward to whole pixels, plus one pixel
///   (which also covers the sub-pixel samples of anti-aliasing).
fn pixel_box(sphere: &Ball, view: &View) -> Option<PixelBox> {
    let centre = sphere.center.as_dvec3();
    let (cx, cy, cz) = (centre.x, centre.y, centre.z);
    let r = padded_radius(sphere);

    // Tangent planes through the eye containing the camera's y axis bound
    // the columns (x = k z); those containing the x axis bound the rows.
    let denom = cz * cz - r * r;
    if !(cz > r && denom > 0.0 && denom.is_finite()) {
        return None;
    }
    let slopes = |c: f64| {
        let root = math::sqrt64(c * c + denom);
        ((c * cz - r * root) / denom, (c * cz + r * root) / denom)
    };
    let span = |c: f64, size: u32| -> Option<Option<(u16, u16)>> {
        let (lo, hi) = slopes(c);
        // Pixel i looks along q.x = i + 0.5 - size/2 = k f.
        let half = f64::from(size) / 2.0 - 0.5;
        let first = math::floor64(lo * view.focal + half) - 1.0;
        let last = math::ceil64(hi * view.focal + half) + 1.0;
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
    };
    let (xs, ys) = (span(cx, view.width)?, span(cy, view.height)?);
    Some(match (xs, ys) {
        (Some((x0, x1)), Some((y0, y1))) => PixelBox { x0, x1, y0, y1 },
        _ => PixelBox::NONE,
    })
}
