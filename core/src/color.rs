//! Colour: linear RGB brightness, and how a pixel value is encoded.

use crate::math;

/// Linear brightness in three channels (red, green, blue).
///
/// A sphere's [`color`](crate::Material::color) tints its ambient and
/// diffuse light; a pixel of a colour render is one `Rgb` of brightness
/// `B_x` per channel (see the crate's [model](crate::model)).
#[derive(Clone, Copy, Debug, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
#[repr(C)]
pub struct Rgb {
    /// Red.
    pub r: f32,
    /// Green.
    pub g: f32,
    /// Blue.
    pub b: f32,
}

impl Rgb {
    /// White, `(1, 1, 1)`: the default sphere colour.
    pub const WHITE: Rgb = Rgb::grey(1.0);

    /// A colour of the three channels.
    pub const fn new(r: f32, g: f32, b: f32) -> Self {
        Self { r, g, b }
    }

    /// The same value in every channel.
    pub const fn grey(v: f32) -> Self {
        Self { r: v, g: v, b: v }
    }

    /// The channels as an array, red first.
    pub const fn to_array(self) -> [f32; 3] {
        [self.r, self.g, self.b]
    }

    /// Whether every channel holds the same value.
    pub fn is_grey(self) -> bool {
        self.r == self.g && self.g == self.b
    }

    /// The largest channel.
    pub fn max_channel(self) -> f32 {
        math::max(math::max(self.r, self.g), self.b)
    }

    /// The smallest channel.
    pub fn min_channel(self) -> f32 {
        math::min(math::min(self.r, self.g), self.b)
    }

    /// Relative luminance of linear sRGB primaries (Rec. 709 weights):
    /// how the grey render calls show a colour scene.
    pub fn luminance(self) -> f32 {
        0.2126 * self.r + 0.7152 * self.g + 0.0722 * self.b
    }
}

impl From<[f32; 3]> for Rgb {
    fn from([r, g, b]: [f32; 3]) -> Self {
        Self { r, g, b }
    }
}

/// How a toned value in `[0, 1]` is stored in a pixel.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Encoding {
    /// The value itself (the report's look).
    #[default]
    Linear,
    /// The sRGB transfer function of IEC 61966-2-1, for displays and
    /// viewers that expect sRGB.
    Srgb,
}

impl Encoding {
    /// Both encodings, the default first.
    pub const ALL: [Encoding; 2] = [Encoding::Linear, Encoding::Srgb];

    /// The encoding's name as the CLI spells it (`linear`, `srgb`).
    pub const fn name(self) -> &'static str {
        match self {
            Encoding::Linear => "linear",
            Encoding::Srgb => "srgb",
        }
    }

    /// Encodes a value in `[0, 1]`.
    #[inline]
    pub fn encode(self, v: f32) -> f32 {
        match self {
            Encoding::Linear => v,
            Encoding::Srgb => {
                if v <= 0.003_130_8 {
                    12.92 * v
                } else {
                    1.055 * math::powf(v, 1.0 / 2.4) - 0.055
                }
            }
        }
    }
}
