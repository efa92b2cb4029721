//! Tone mapping: linear brightness to pixel values.

use crate::{Error, math};

/// How linear brightness becomes a pixel value in `[0, 1]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum Tone {
    /// `clamp(B / white, 0, 1)` with `white = max(A, k*A + max albedo)`:
    /// the same for every camera position, and computable row by row.
    #[default]
    Bound,
    /// The report's `mat2gray`: `(B - Bmin) / (Bmax - Bmin)` over the whole
    /// frame, 0 when the frame is flat. Needs the whole frame.
    Normalize,
}

/// The brightness range a tone maps onto `[0, 1]`: `value = (B - low) * scale`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToneMap {
    low: f32,
    scale: f32,
}

impl ToneMap {
    /// The `bound` map for a scene whose brightest possible value is `white`.
    pub fn bound(white: f32) -> Self {
        Self {
            low: 0.0,
            scale: if white > 0.0 { 1.0 / white } else { 0.0 },
        }
    }

    /// The `normalize` map of a frame whose brightness spans `min..=max`.
    /// A flat frame (`max <= min`) maps everything to 0.
    pub fn normalize(min: f32, max: f32) -> Self {
        let span = max - min;
        Self {
            low: min,
            scale: if span > 0.0 { 1.0 / span } else { 0.0 },
        }
    }

    /// The `normalize` map of the frame `brightness`.
    pub fn normalize_frame(brightness: &[f32]) -> Self {
        let (min, max) = brightness
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &b| {
                (lo.min(b), hi.max(b))
            });
        Self::normalize(min, max)
    }

    /// Maps one brightness to `[0, 1]`.
    #[inline]
    pub fn value(&self, b: f32) -> f32 {
        let v = (b - self.low) * self.scale;
        // Not `clamp`: `max` first turns a NaN into 0 instead of passing it on.
        math::min(math::max(v, 0.0), 1.0)
    }

    /// Maps one brightness to an 8-bit level, `round(255 * value)`.
    #[inline]
    pub fn to_u8(&self, b: f32) -> u8 {
        // value in [0, 1], so the sum is in [0.5, 255.5]; truncation rounds.
        // Through u32: a float-to-u8 cast saturates with two compares that
        // this range never needs; to u32 it is one instruction on ARM.
        (self.value(b) * 255.0 + 0.5) as u32 as u8
    }

    /// Maps one brightness to a 16-bit level, `round(65535 * value)`.
    #[inline]
    pub fn to_u16(&self, b: f32) -> u16 {
        (self.value(b) * 65535.0 + 0.5) as u16
    }

    /// Maps a slice of brightness to 8-bit levels.
    ///
    /// # Errors
    /// [`Error::BufferSize`] when the lengths differ.
    pub fn map_u8(&self, brightness: &[f32], out: &mut [u8]) -> Result<(), Error> {
        same_len(brightness.len(), out.len())?;
        for (o, &b) in out.iter_mut().zip(brightness) {
            *o = self.to_u8(b);
        }
        Ok(())
    }

    /// Maps a slice of brightness to 16-bit levels.
    ///
    /// # Errors
    /// [`Error::BufferSize`] when the lengths differ.
    pub fn map_u16(&self, brightness: &[f32], out: &mut [u16]) -> Result<(), Error> {
        same_len(brightness.len(), out.len())?;
        for (o, &b) in out.iter_mut().zip(brightness) {
            *o = self.to_u16(b);
        }
        Ok(())
    }
}

fn same_len(expected: usize, actual: usize) -> Result<(), Error> {
    if expected == actual {
        Ok(())
    } else {
        Err(Error::BufferSize { expected, actual })
    }
}
