//! The crate's one error type.

use core::fmt;

/// A field of a scene, named as it is written in a scene file.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[non_exhaustive]
pub enum Field {
    /// `image.width`
    Width,
    /// `image.height`
    Height,
    /// `image.ambient`
    Ambient,
    /// `image.surface_ambient`
    SurfaceAmbient,
    /// `image.background`
    Background,
    /// `image.samples`
    Samples,
    /// `camera.eye`
    Eye,
    /// `camera.focal_length`
    FocalLength,
    /// `camera.pan`
    Pan,
    /// `camera.tilt`
    Tilt,
    /// `light.direction`
    LightDirection,
    /// `sphere[i].center`
    Center,
    /// `sphere[i].radius`
    Radius,
    /// `sphere[i].albedo`
    Albedo,
    /// `sphere[i].specular`
    Specular,
    /// `sphere[i].shininess`
    Shininess,
    /// `sphere[i].color`
    Color,
}

impl Field {
    /// The field's key inside its table (`radius`, `focal_length`, ...).
    pub const fn key(self) -> &'static str {
        match self {
            Field::Width => "width",
            Field::Height => "height",
            Field::Ambient => "ambient",
            Field::SurfaceAmbient => "surface_ambient",
            Field::Background => "background",
            Field::Samples => "samples",
            Field::Eye => "eye",
            Field::FocalLength => "focal_length",
            Field::Pan => "pan",
            Field::Tilt => "tilt",
            Field::LightDirection => "direction",
            Field::Center => "center",
            Field::Radius => "radius",
            Field::Albedo => "albedo",
            Field::Specular => "specular",
            Field::Shininess => "shininess",
            Field::Color => "color",
        }
    }

    /// The table the field lives in (`image`, `camera`, `light`, `sphere`).
    pub const fn table(self) -> &'static str {
        match self {
            Field::Width
            | Field::Height
            | Field::Ambient
            | Field::SurfaceAmbient
            | Field::Background
            | Field::Samples => "image",
            Field::Eye | Field::FocalLength | Field::Pan | Field::Tilt => "camera",
            Field::LightDirection => "light",
            Field::Center
            | Field::Radius
            | Field::Albedo
            | Field::Specular
            | Field::Shininess
            | Field::Color => "sphere",
        }
    }

    /// The range the model allows, in words (written from the constants
    /// that define it: [`Camera::MAX_SIZE`](crate::Camera::MAX_SIZE),
    /// [`MAX_BRIGHTNESS`](crate::MAX_BRIGHTNESS),
    /// [`MAX_SAMPLES`](crate::MAX_SAMPLES)).
    pub const fn rule(self) -> Rule {
        Rule(self)
    }
}

/// The range a [`Field`] must lie in; its `Display` is the words of an
/// error message, e.g. `must be in 1..=16384`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Rule(Field);

impl fmt::Display for Rule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use crate::{Camera, MAX_BRIGHTNESS, MAX_SAMPLES};
        match self.0 {
            Field::Width | Field::Height => write!(f, "must be in 1..={}", Camera::MAX_SIZE),
            Field::Ambient | Field::Albedo => write!(f, "must be in [0, {MAX_BRIGHTNESS:e}]"),
            Field::Background => write!(f, "each channel must be in [0, {MAX_BRIGHTNESS:e}]"),
            Field::Samples => write!(f, "must be in 1..={MAX_SAMPLES}"),
            Field::Color => f.write_str("each channel must be in [0, 1]"),
            Field::Shininess => f.write_str("must be >= 0"),
            Field::SurfaceAmbient | Field::Specular => f.write_str("must be in [0, 1]"),
            Field::FocalLength | Field::Radius => f.write_str("must be > 0"),
            Field::LightDirection => f.write_str("must be a non-zero vector"),
            Field::Eye | Field::Pan | Field::Tilt | Field::Center => f.write_str("must be finite"),
        }
    }
}

/// Where a bad value was found: the field, and the sphere's index when the
/// field belongs to a sphere.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Location {
    /// The field.
    pub field: Field,
    /// Index of the sphere (in file order, from 0) for sphere fields.
    pub sphere: Option<usize>,
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.sphere {
            Some(i) => write!(f, "sphere[{i}].{}", self.field.key()),
            None => write!(f, "{}.{}", self.field.table(), self.field.key()),
        }
    }
}

/// Everything that can go wrong in `spherecast-core`.
///
/// Small and `Copy`: no strings, no allocation. Scene errors name the field
/// (and the sphere's index) in the form a scene file writes it.
#[derive(Clone, Copy, Debug, PartialEq)]
#[non_exhaustive]
pub enum Error {
    /// A number is NaN or infinite.
    NotFinite(Location),
    /// A number is outside the range MODEL.md allows; `value` is what was
    /// given (for vectors, the offending component or length).
    OutOfRange {
        /// Where.
        at: Location,
        /// The rejected value.
        value: f64,
    },
    /// A scene needs at least one sphere.
    NoSpheres,
    /// The fixed sphere storage is full.
    TooManySpheres {
        /// The storage's capacity.
        capacity: usize,
    },
    /// An output buffer does not have the length the image needs.
    BufferSize {
        /// The length required.
        expected: usize,
        /// The length given.
        actual: usize,
    },
    /// A row index at or past the image height.
    RowOutOfRange {
        /// The row asked for.
        row: u32,
        /// The image height.
        height: u32,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Error::NotFinite(at) => write!(f, "{at}: must be a finite number"),
            Error::OutOfRange { at, value } => {
                write!(f, "{at} = {value}: {}", at.field.rule())
            }
            Error::NoSpheres => f.write_str("scene has no sphere: at least one is needed"),
            Error::TooManySpheres { capacity } => {
                write!(f, "too many spheres: at most {capacity} are supported")
            }
            Error::BufferSize { expected, actual } => write!(
                f,
                "output buffer holds {actual} pixels but the image needs {expected}"
            ),
            Error::RowOutOfRange { row, height } => {
                write!(f, "row {row} is outside an image of height {height}")
            }
        }
    }
}

impl core::error::Error for Error {}
