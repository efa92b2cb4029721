//! Tone mapping: linear brightness to pixel values.

use crate::{Encoding, Error, Rgb, math};

/// How linear brightness becomes a pixel value in `[0, 1]`.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Tone {
    /// `clamp(B / white, 0, 1)` with `white = max(A, k*A + max albedo)`:
    /// the same for every camera position, and computable row by row.
    #[default]
    Bound,
    /// The report's `mat2gray`: `(B - Bmin) / (Bmax - Bmin)` over the whole
    /// frame, 0 when the frame is flat. Needs the whole frame.
    Normalize,
}

/// The brightness range a tone maps onto `[0, 1]`, `(B - low) * scale`
/// clamped, and the encoding of the result.
///
/// Every channel of a colour pixel goes through the same map, so hues
/// survive toning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToneMap {
    low: f32,
    scale: f32,
    encoding: Encoding,
}

impl ToneMap {
    /// The `bound` map for a scene whose brightest possible value is `white`.
    pub fn bound(white: f32) -> Self {
        Self {
            low: 0.0,
            scale: if white > 0.0 { 1.0 / white } else { 0.0 },
            encoding: Encoding::Linear,
        }
    }

    /// The `normalize` map of a frame whose brightness spans `min..=max`.
    /// A flat frame (`max <= min`) maps everything to 0.
    pub fn normalize(min: f32, max: f32) -> Self {
        let span = max - min;
        Self {
            low: min,
            scale: if span > 0.0 { 1.0 / span } else { 0.0 },
            encoding: Encoding::Linear,
        }
    }

    /// The same map, encoding its values with `encoding`.
    pub const fn with_encoding(self, encoding: Encoding) -> Self {
        Self { encoding, ..self }
    }

    /// The encoding applied after the map.
    pub const fn encoding(&self) -> Encoding {
        self.encoding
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

    /// The `normalize` map of the colour frame `brightness`: the range
    /// over all three channels.
    pub fn normalize_rgb_frame(brightness: &[Rgb]) -> Self {
        let (min, max) = brightness
            .iter()
            .fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &c| {
                (lo.min(c.min_channel()), hi.max(c.max_channel()))
            });
        Self::normalize(min, max)
    }

    /// Maps one brightness to `[0, 1]`, encoded.
    #[inline]
    pub fn value(&self, b: f32) -> f32 {
        let v = (b - self.low) * self.scale;
        // Not `clamp`: `max` first turns a NaN into 0 instead of passing it on.
        let v = math::min(math::max(v, 0.0), 1.0);
        match self.encoding {
            Encoding::Linear => v,
            e => e.encode(v),
        }
    }

    /// `round(top * value(b))`, for a level `top` of at most 65535.
    #[inline(always)]
    fn level(&self, b: f32, top: f32) -> u32 {
        match self.encoding {
            // The clamp after the rounding, in integers: a float-to-u32
            // cast saturates (below 0 and NaN to 0, one instruction on
            // ARM), and for a value in [0, 1] the sum is the same as
            // through `value`. Each clamp of a float is a compare, a move
            // of the FPU's flags and a select on a Cortex-M4F.
            Encoding::Linear => {
                let v = (b - self.low) * self.scale;
                ((v * top + 0.5) as u32).min(top as u32)
            }
            // value in [0, 1], so the sum is in [0.5, top + 0.5];
            // truncation rounds.
            _ => (self.value(b) * top + 0.5) as u32,
        }
    }

    /// Maps one brightness to an 8-bit level, `round(255 * value)`.
    #[inline]
    pub fn to_u8(&self, b: f32) -> u8 {
        self.level(b, 255.0) as u8
    }

    /// Maps one brightness to a 16-bit level, `round(65535 * value)`.
    #[inline]
    pub fn to_u16(&self, b: f32) -> u16 {
        self.level(b, 65535.0) as u16
    }

    /// Maps a colour to a display's RGB565 word:
    /// `round(31 r) << 11 | round(63 g) << 5 | round(31 b)`.
    // Always inlined: as a call on the Cortex-M4F it saved and restored
    // six FP register pairs for every pixel (shadows scene: 592 cycles a
    // pixel against 471 in grey).
    #[inline(always)]
    pub fn to_rgb565(&self, c: Rgb) -> u16 {
        let level = |v: f32, top: f32| self.level(v, top) as u16;
        (level(c.r, 31.0) << 11) | (level(c.g, 63.0) << 5) | level(c.b, 31.0)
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

/// A pixel value that toned brightness can be stored as: grey levels
/// (`u8`, `u16`) or colour (`[u8; 3]`, `[u16; 3]`, [`Rgb565`]).
///
/// A grey pixel of a colour scene holds the colour's
/// [luminance](Rgb::luminance); a colour pixel of a grey scene holds the
/// grey in each channel.
pub trait Pixel: Copy {
    /// The pixel of brightness `b` under `map`.
    fn from_grey(map: &ToneMap, b: f32) -> Self;
    /// The pixel of colour `c` under `map`.
    fn from_rgb(map: &ToneMap, c: Rgb) -> Self;
}

impl Pixel for u8 {
    #[inline]
    fn from_grey(map: &ToneMap, b: f32) -> Self {
        map.to_u8(b)
    }
    #[inline]
    fn from_rgb(map: &ToneMap, c: Rgb) -> Self {
        map.to_u8(c.luminance())
    }
}

impl Pixel for u16 {
    #[inline]
    fn from_grey(map: &ToneMap, b: f32) -> Self {
        map.to_u16(b)
    }
    #[inline]
    fn from_rgb(map: &ToneMap, c: Rgb) -> Self {
        map.to_u16(c.luminance())
    }
}

impl Pixel for [u8; 3] {
    #[inline]
    fn from_grey(map: &ToneMap, b: f32) -> Self {
        [map.to_u8(b); 3]
    }
    #[inline]
    fn from_rgb(map: &ToneMap, c: Rgb) -> Self {
        c.to_array().map(|v| map.to_u8(v))
    }
}

impl Pixel for [u16; 3] {
    #[inline]
    fn from_grey(map: &ToneMap, b: f32) -> Self {
        [map.to_u16(b); 3]
    }
    #[inline]
    fn from_rgb(map: &ToneMap, c: Rgb) -> Self {
        c.to_array().map(|v| map.to_u16(v))
    }
}

/// A 16-bit display word: 5 bits of red, 6 of green, 5 of blue, red in
/// the high bits.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[repr(transparent)]
pub struct Rgb565(pub u16);

impl Pixel for Rgb565 {
    #[inline]
    fn from_grey(map: &ToneMap, b: f32) -> Self {
        Rgb565(map.to_rgb565(Rgb::grey(b)))
    }
    #[inline]
    fn from_rgb(map: &ToneMap, c: Rgb) -> Self {
        Rgb565(map.to_rgb565(c))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The linear levels clamp after rounding, in integers: the same level
    /// as rounding the clamped value, for every input (below 0, above 1,
    /// NaN, the infinities, and a sweep across both edges).
    #[test]
    fn linear_levels_equal_rounding_the_clamped_value() {
        let map = ToneMap::normalize(0.25, 1.75);
        let clamped = |b: f32, top: f32| {
            let v = math::min(math::max((b - map.low) * map.scale, 0.0), 1.0);
            (v * top + 0.5) as u32
        };
        let check = |b: f32| {
            for top in [31.0, 63.0, 255.0, 65535.0] {
                assert_eq!(map.level(b, top), clamped(b, top), "b = {b:e}, top = {top}");
            }
        };
        for b in [
            f32::NAN,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::MAX,
            -f32::MAX,
        ] {
            check(b);
        }
        // Steps of an eighth of a 16-bit level, from well below the range
        // to well above it, and every float near both edges.
        for k in -40_000..600_000 {
            check(-0.5 + k as f32 * (1.5 / 65535.0 / 8.0));
        }
        for edge in [0.25f32, 1.75] {
            for d in 1..2000 {
                check(f32::from_bits(edge.to_bits() + d));
                check(f32::from_bits(edge.to_bits() - d));
            }
        }
    }
}
