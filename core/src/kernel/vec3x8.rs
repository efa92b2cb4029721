//! `Vec3x8`: eight 3-vectors in structure-of-arrays form, the lane twin of
//! `glam::Vec3`.

use core::ops::{Add, Mul, Neg};

use glam::Vec3;
use wide::f32x8;

/// Eight vectors, one per lane: `x`, `y` and `z` each hold eight lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Vec3x8 {
    pub x: f32x8,
    pub y: f32x8,
    pub z: f32x8,
}

impl Vec3x8 {
    /// The same vector in every lane.
    #[inline]
    pub fn splat(v: Vec3) -> Self {
        Self {
            x: f32x8::splat(v.x),
            y: f32x8::splat(v.y),
            z: f32x8::splat(v.z),
        }
    }

    /// Lane-wise dot product.
    #[inline]
    pub fn dot(self, o: Self) -> f32x8 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }

    /// Lane-wise dot product with one vector.
    #[inline]
    pub fn dot_one(self, o: Vec3) -> f32x8 {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
}

/// Array of structures to structure of arrays.
impl From<[Vec3; 8]> for Vec3x8 {
    #[inline]
    fn from(v: [Vec3; 8]) -> Self {
        Self {
            x: f32x8::new(v.map(|v| v.x)),
            y: f32x8::new(v.map(|v| v.y)),
            z: f32x8::new(v.map(|v| v.z)),
        }
    }
}

impl Add for Vec3x8 {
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

impl Mul<f32x8> for Vec3x8 {
    type Output = Self;
    #[inline]
    fn mul(self, s: f32x8) -> Self {
        Self {
            x: self.x * s,
            y: self.y * s,
            z: self.z * s,
        }
    }
}

impl Neg for Vec3x8 {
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
