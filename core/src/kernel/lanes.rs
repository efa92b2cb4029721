//! One arithmetic for both lane widths.
//!
//! The kernels' mathematics (ray generation, the hit test, shading) is
//! written once, generic over [`Real`]: `f32` is one ray, `f32x8` eight.
//! A comparison gives a [`Real::Mask`] (`bool` for one lane, an all-ones
//! lane pattern for eight) and a branch becomes a [`Real::select`]; with
//! `f32` the compiler turns those back into ordinary branches and moves.
//!
//! No operation here is fused or reassociated: both widths round every
//! step the same way, so the scalar and the SIMD kernel differ only where
//! the SIMD one takes a documented shortcut (its own `pow`).

use core::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

use glam::Vec3;
use wide::{f32x8, u32x8};

use super::pow;
use crate::math;

/// A lane group of `f32`: one value (`f32`) or eight (`f32x8`).
pub(crate) trait Real:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison, one flag per lane.
    type Mask: Copy
        + BitAnd<Output = Self::Mask>
        + BitOr<Output = Self::Mask>
        + Not<Output = Self::Mask>;
    /// A sphere index per lane (integer lanes).
    type Index: Copy;

    /// Lanes in a group.
    const LANES: usize;
    /// The lanes' offsets from the group's first column: `0, 1, .. LANES-1`.
    fn lane_offsets() -> Self;

    /// Every lane `x`.
    fn splat(x: f32) -> Self;
    /// Lane-wise `<`, `<=`, `>`, `>=`.
    fn lt(self, o: Self) -> Self::Mask;
    /// See [`Real::lt`].
    fn le(self, o: Self) -> Self::Mask;
    /// See [`Real::lt`].
    fn gt(self, o: Self) -> Self::Mask;
    /// See [`Real::lt`].
    fn ge(self, o: Self) -> Self::Mask;
    /// Lane-wise `self < inf`, for lanes that are never NaN and have the
    /// sign bit clear (hit distances: positive, or infinite for a miss).
    fn below_infinity(self) -> Self::Mask;
    /// `a` where `m`, else `b`.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// The smaller of the two, `o` not NaN (a NaN `self` gives `o`).
    fn min(self, o: Self) -> Self;
    /// The larger of the two, `o` not NaN.
    fn max(self, o: Self) -> Self;
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `self^n` for `self` in `(0, 1]`, `n >= 0` per lane.
    fn pow(self, n: Self) -> Self;
    /// `self^n` with one `n` for every lane.
    fn pow_uniform(self, n: f32) -> Self;

    /// Whether any lane of `m` is set.
    fn any(m: Self::Mask) -> bool;
    /// Whether no lane of `m` is set.
    fn none(m: Self::Mask) -> bool {
        !Self::any(m)
    }
    /// A mask with no lane set.
    fn no_lanes() -> Self::Mask;
    /// The smallest lane (lanes not NaN).
    fn lowest(self) -> f32;
    /// The smallest lane of each of `v` (lanes not NaN).
    #[inline]
    fn lowest4(v: [Self; 4]) -> [f32; 4] {
        v.map(Self::lowest)
    }

    /// Every lane `i`.
    fn splat_index(i: usize) -> Self::Index;
    /// `a` where `m`, else `b`.
    fn select_index(m: Self::Mask, a: Self::Index, b: Self::Index) -> Self::Index;
    /// Lane-wise `a != b`.
    fn index_ne(a: Self::Index, b: Self::Index) -> Self::Mask;
    /// Per lane `a < b`.
    fn index_lt(a: Self::Index, b: Self::Index) -> Self::Mask;
    /// The index of the first lane set in `m` (`m` not empty).
    fn first_index(index: Self::Index, m: Self::Mask) -> usize;
    /// Lane `k`'s index, for `k < LANES`.
    fn index_lane(index: Self::Index, k: usize) -> usize;
    /// A value built lane by lane.
    fn from_fn(f: impl FnMut(usize) -> f32) -> Self;
    /// Lane `k`.
    fn lane(self, k: usize) -> f32;
    /// Stores the first `out.len()` (at most `LANES`) lanes.
    fn store(self, out: &mut [f32]);
    /// Stores three channels, interleaved, into the first `out.len()` (at
    /// most `LANES`) pixels.
    #[inline]
    fn store_rgb(r: Self, g: Self, b: Self, out: &mut [crate::Rgb]) {
        for (k, o) in out.iter_mut().enumerate() {
            *o = crate::Rgb::new(r.lane(k), g.lane(k), b.lane(k));
        }
    }
}

impl Real for f32 {
    type Mask = bool;
    type Index = u32;
    const LANES: usize = 1;

    #[inline]
    fn lane_offsets() -> Self {
        0.0
    }
    #[inline]
    fn splat(x: f32) -> Self {
        x
    }
    #[inline]
    fn lt(self, o: Self) -> bool {
        self < o
    }
    #[inline]
    fn le(self, o: Self) -> bool {
        self <= o
    }
    #[inline]
    fn gt(self, o: Self) -> bool {
        self > o
    }
    #[inline]
    fn ge(self, o: Self) -> bool {
        self >= o
    }
    /// By the bits, which order non-negative floats as integers: one
    /// integer comparison on a Cortex-M4F, where `t < inf` became `t !=
    /// inf` and two branches (equal or unordered).
    #[inline]
    fn below_infinity(self) -> bool {
        self.to_bits() < f32::INFINITY.to_bits()
    }
    #[inline]
    fn select(m: bool, a: Self, b: Self) -> Self {
        if m { a } else { b }
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        math::min(self, o)
    }
    #[inline]
    fn max(self, o: Self) -> Self {
        math::max(self, o)
    }
    #[inline]
    fn sqrt(self) -> Self {
        math::sqrt(self)
    }
    #[inline]
    fn abs(self) -> Self {
        math::abs(self)
    }
    #[inline]
    fn pow(self, n: Self) -> Self {
        math::powf(self, n)
    }
    #[inline]
    fn pow_uniform(self, n: f32) -> Self {
        math::powf(self, n)
    }
    #[inline]
    fn any(m: bool) -> bool {
        m
    }
    #[inline]
    fn no_lanes() -> bool {
        false
    }
    #[inline]
    fn lowest(self) -> f32 {
        self
    }
    #[inline]
    fn splat_index(i: usize) -> u32 {
        i as u32
    }
    #[inline]
    fn select_index(m: bool, a: u32, b: u32) -> u32 {
        if m { a } else { b }
    }
    #[inline]
    fn index_lt(a: u32, b: u32) -> bool {
        a < b
    }
    #[inline]
    fn index_ne(a: u32, b: u32) -> bool {
        a != b
    }
    #[inline]
    fn first_index(index: u32, _: bool) -> usize {
        index as usize
    }
    #[inline]
    fn index_lane(index: u32, _: usize) -> usize {
        index as usize
    }
    #[inline]
    fn from_fn(mut f: impl FnMut(usize) -> f32) -> Self {
        f(0)
    }
    #[inline]
    fn lane(self, _: usize) -> f32 {
        self
    }
    #[inline]
    fn store(self, out: &mut [f32]) {
        if let Some(o) = out.first_mut() {
            *o = self;
        }
    }
}

impl Real for f32x8 {
    type Mask = f32x8;
    type Index = u32x8;
    const LANES: usize = 8;

    #[inline]
    fn lane_offsets() -> Self {
        f32x8::from_array([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0])
    }
    #[inline]
    fn splat(x: f32) -> Self {
        f32x8::splat(x)
    }
    #[inline]
    fn lt(self, o: Self) -> Self {
        self.simd_lt(o)
    }
    #[inline]
    fn le(self, o: Self) -> Self {
        self.simd_le(o)
    }
    #[inline]
    fn gt(self, o: Self) -> Self {
        self.simd_gt(o)
    }
    #[inline]
    fn ge(self, o: Self) -> Self {
        self.simd_ge(o)
    }
    #[inline]
    fn below_infinity(self) -> Self {
        self.simd_lt(f32x8::splat(f32::INFINITY))
    }
    #[inline]
    fn select(m: Self, a: Self, b: Self) -> Self {
        m.select(a, b)
    }
    #[inline]
    fn min(self, o: Self) -> Self {
        self.fast_min(o)
    }
    #[inline]
    fn max(self, o: Self) -> Self {
        self.fast_max(o)
    }
    #[inline]
    fn sqrt(self) -> Self {
        math::sqrt8(self)
    }
    #[inline]
    fn abs(self) -> Self {
        f32x8::abs(self)
    }
    #[inline]
    fn pow(self, n: Self) -> Self {
        pow::pow(self, n)
    }
    #[inline]
    fn pow_uniform(self, n: f32) -> Self {
        pow::pow_uniform(self, n)
    }
    #[inline]
    fn any(m: Self) -> bool {
        m.to_bitmask() != 0
    }
    #[inline]
    fn no_lanes() -> Self {
        f32x8::ZERO
    }
    /// By halving with lane shuffles. Not `wide`'s `reduce_min`: that one
    /// shuffles with a legacy-SSE `pshufd` in inline assembly, which
    /// between AVX instructions cost most of a 2^10-cloud frame on a Zen 3
    /// (see `math`'s module note).
    #[inline]
    fn lowest(self) -> f32 {
        let x = self;
        let x = x.fast_min(x.shuffle(u32x8::from_array([4, 5, 6, 7, 0, 1, 2, 3])));
        let x = x.fast_min(x.shuffle(u32x8::from_array([2, 3, 0, 1, 2, 3, 0, 1])));
        let x = x.fast_min(x.shuffle(u32x8::from_array([1, 0, 1, 0, 1, 0, 1, 0])));
        x.as_array()[0]
    }
    /// Four reductions in one: each step halves the lanes a value spans
    /// and packs two values' halves into one vector by a blend, so that
    /// the three steps of `lowest` serve all four (17 operations, not 28,
    /// and one chain of latency, not four side by side). The light bins'
    /// query takes four of its five bounds so: callgrind counts 1.7% fewer
    /// instructions a grid256 frame.
    #[inline]
    fn lowest4([a, b, c, d]: [f32x8; 4]) -> [f32; 4] {
        if !super::VECTOR_REGISTERS {
            // Lanes in memory: shuffles and blends are loops.
            return [a, b, c, d].map(Self::lowest);
        }
        let swap = |v: f32x8, idx: [u32; 8]| v.shuffle(u32x8::from_array(idx));
        let mask = |bits: [bool; 8]| {
            f32x8::from_array(bits.map(|b| if b { -1.0 } else { 0.0 })).simd_lt(f32x8::ZERO)
        };
        // Pairs of lanes: `ab` holds a's pair minima in even lanes, b's in odd.
        let pairs = [1, 0, 3, 2, 5, 4, 7, 6];
        let odd = mask([false, true, false, true, false, true, false, true]);
        let ab = odd.select(b.fast_min(swap(b, pairs)), a.fast_min(swap(a, pairs)));
        let cd = odd.select(d.fast_min(swap(d, pairs)), c.fast_min(swap(c, pairs)));
        // Quads: lanes 0-3 and 4-7 each hold a, b, c, d of their half.
        let quads = [2, 3, 0, 1, 6, 7, 4, 5];
        let high = mask([false, false, true, true, false, false, true, true]);
        let abcd = high.select(cd.fast_min(swap(cd, quads)), ab.fast_min(swap(ab, quads)));
        let all = abcd.fast_min(swap(abcd, [4, 5, 6, 7, 0, 1, 2, 3]));
        let all = all.as_array();
        [all[0], all[1], all[2], all[3]]
    }
    #[inline]
    fn splat_index(i: usize) -> u32x8 {
        u32x8::splat(i as u32)
    }
    #[inline]
    fn select_index(m: Self, a: u32x8, b: u32x8) -> u32x8 {
        m.to_bits().select(a, b)
    }
    #[inline]
    fn index_lt(a: u32x8, b: u32x8) -> Self {
        f32x8::from_bits(a.simd_lt(b))
    }
    #[inline]
    fn index_ne(a: u32x8, b: u32x8) -> Self {
        f32x8::from_bits(!a.simd_eq(b))
    }
    /// In vector registers, by a lane shuffle to lane 0: indexing the
    /// array stored the vector and loaded one lane back, a wait at every
    /// group's shading (perf: a tenth of the tiled kernel's own time in a
    /// 2^10 cloud). In memory the lane is a load either way.
    #[inline]
    fn first_index(index: u32x8, m: Self) -> usize {
        let k = m.to_bitmask().trailing_zeros();
        if !super::VECTOR_REGISTERS {
            return index.as_array()[k as usize] as usize;
        }
        let v: f32x8 = bytemuck::cast(index);
        let v: u32x8 = bytemuck::cast(v.shuffle(u32x8::splat(k)));
        v.as_array()[0] as usize
    }
    #[inline]
    fn index_lane(index: u32x8, k: usize) -> usize {
        index.as_array()[k] as usize
    }
    #[inline]
    fn from_fn(f: impl FnMut(usize) -> f32) -> Self {
        f32x8::from_array(core::array::from_fn(f))
    }
    #[inline]
    fn lane(self, k: usize) -> f32 {
        self.as_array()[k]
    }
    #[inline]
    fn store_rgb(r: Self, g: Self, b: Self, out: &mut [crate::Rgb]) {
        let Ok(whole) = <&mut [crate::Rgb; 8]>::try_from(&mut *out) else {
            for (k, o) in out.iter_mut().enumerate() {
                *o = crate::Rgb::new(r.lane(k), g.lane(k), b.lane(k));
            }
            return;
        };
        // Interleave with three permutes and two blends per output vector:
        // output lane k holds channel k % 3 of pixel k / 3.
        let permute = |v: f32x8, idx: [u32; 8]| v.shuffle(u32x8::from_array(idx));
        // Lanes i where channel (first + i) % 3 is `want`.
        let channel = |first: u32, want: u32| {
            let lanes = core::array::from_fn(|i| {
                if (first + i as u32) % 3 == want {
                    -1.0
                } else {
                    0.0
                }
            });
            f32x8::from_array(lanes).simd_lt(f32x8::ZERO)
        };
        let interleave = |idx: [u32; 8], first: u32| {
            let (pr, pg, pb) = (permute(r, idx), permute(g, idx), permute(b, idx));
            channel(first, 0).select(pr, channel(first, 1).select(pg, pb))
        };
        let flat: &mut [f32; 24] = bytemuck::cast_mut(whole);
        let (a, rest) = flat.split_at_mut(8);
        let (b2, c) = rest.split_at_mut(8);
        a.copy_from_slice(interleave([0, 0, 0, 1, 1, 1, 2, 2], 0).as_array());
        b2.copy_from_slice(interleave([2, 3, 3, 3, 4, 4, 4, 5], 2).as_array());
        c.copy_from_slice(interleave([5, 5, 6, 6, 6, 7, 7, 7], 1).as_array());
    }

    #[inline]
    fn store(self, out: &mut [f32]) {
        match <&mut [f32; 8]>::try_from(&mut *out) {
            // A whole group: one store, not a call to `memcpy` of unknown size.
            Ok(whole) => *whole = self.to_array(),
            Err(_) => out.copy_from_slice(&self.as_array()[..out.len()]),
        }
    }
}

/// A 3-vector of lane groups, structure of arrays: the lane twin of
/// `glam::Vec3` (`V3<f32>` is one vector).
#[derive(Clone, Copy, Debug)]
pub(crate) struct V3<R> {
    pub x: R,
    pub y: R,
    pub z: R,
}

impl<R: Real> V3<R> {
    /// The same vector in every lane.
    #[inline]
    pub fn splat(v: Vec3) -> Self {
        Self {
            x: R::splat(v.x),
            y: R::splat(v.y),
            z: R::splat(v.z),
        }
    }

    /// Lane-wise dot product.
    #[inline]
    pub fn dot(self, o: Self) -> R {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Lane-wise cross product.
    #[inline]
    pub fn cross(self, o: Self) -> Self {
        Self {
            x: self.y * o.z - self.z * o.y,
            y: self.z * o.x - self.x * o.z,
            z: self.x * o.y - self.y * o.x,
        }
    }

    /// Lane-wise dot product with one vector.
    #[inline]
    pub fn dot_one(self, o: Vec3) -> R {
        self.x * R::splat(o.x) + self.y * R::splat(o.y) + self.z * R::splat(o.z)
    }

    /// `a` where `m`, else `b`, lane by lane.
    #[inline]
    pub fn select(m: R::Mask, a: Self, b: Self) -> Self {
        Self {
            x: R::select(m, a.x, b.x),
            y: R::select(m, a.y, b.y),
            z: R::select(m, a.z, b.z),
        }
    }

    /// Built lane by lane from one vector per lane.
    #[inline]
    pub fn from_fn(mut f: impl FnMut(usize) -> Vec3) -> Self {
        let mut lanes = [Vec3::ZERO; 8];
        for (k, v) in lanes.iter_mut().enumerate().take(R::LANES) {
            *v = f(k);
        }
        Self {
            x: R::from_fn(|k| lanes[k].x),
            y: R::from_fn(|k| lanes[k].y),
            z: R::from_fn(|k| lanes[k].z),
        }
    }
}

impl<R: Real> Add for V3<R> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self {
            x: self.x + o.x,
            y: self.y + o.y,
            z: self.z + o.z,
        }
    }
}

impl<R: Real> Sub for V3<R> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self {
            x: self.x - o.x,
            y: self.y - o.y,
            z: self.z - o.z,
        }
    }
}

impl<R: Real> Mul<R> for V3<R> {
    type Output = Self;
    #[inline]
    fn mul(self, s: R) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl<R: Real> Neg for V3<R> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self {
            x: -self.x,
            y: -self.y,
            z: -self.z,
        }
    }
}

#[cfg(test)]
mod tests {
    use wide::f32x8;

    use super::Real;

    /// The packed reduction finds each vector's smallest lane wherever it
    /// lies, as the one-vector reduction does.
    #[test]
    fn lowest4_is_four_lowests() {
        for at in 0..8 {
            let v = |k: usize, low: f32| {
                f32x8::from_array(core::array::from_fn(|i| {
                    if i == (at + 3 * k) % 8 {
                        low
                    } else {
                        10.0 + (i * 7 % 5) as f32
                    }
                }))
            };
            let vs = [v(0, -1.5), v(1, 2.0), v(2, f32::NEG_INFINITY), v(3, 9.0)];
            assert_eq!(f32x8::lowest4(vs), vs.map(f32x8::lowest), "low lane {at}");
            assert_eq!(f32x8::lowest4(vs), [-1.5, 2.0, f32::NEG_INFINITY, 9.0]);
        }
        let inf = f32x8::splat(f32::INFINITY);
        assert_eq!(f32x8::lowest4([inf; 4]), [f32::INFINITY; 4]);
    }
}
