//! What is rendered: spheres with their materials, a light at infinity,
//! ambient light and the camera, in fixed-capacity storage.

use glam::Vec3;
use heapless::Vec;

use crate::error::{Error, Field, Location};
use crate::{Camera, Rgb};

/// How a sphere's surface reflects light: the report's semi-gloss model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Albedo `a >= 0`: the brightness of a fully lit point.
    pub albedo: f32,
    /// Specular proportion `s` in `[0, 1]` (0 is Lambertian).
    pub specular: f32,
    /// Shininess `n >= 0`, the sharpness of the gloss highlight.
    pub shininess: f32,
    /// Colour of the ambient and diffuse light, each channel in `[0, 1]`
    /// (default white). The highlight keeps the light's white.
    pub color: Rgb,
}

impl Material {
    /// A Lambertian (matte) material of albedo `albedo`.
    pub const fn matte(albedo: f32) -> Self {
        Self {
            albedo,
            specular: 0.0,
            shininess: 1.0,
            color: Rgb::WHITE,
        }
    }

    /// A semi-gloss material.
    pub const fn glossy(albedo: f32, specular: f32, shininess: f32) -> Self {
        Self {
            albedo,
            specular,
            shininess,
            color: Rgb::WHITE,
        }
    }

    /// The same material in colour `color`.
    pub const fn with_color(self, color: Rgb) -> Self {
        Self { color, ..self }
    }
}

/// A sphere in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sphere {
    /// Centre.
    pub center: Vec3,
    /// Radius (`> 0`).
    pub radius: f32,
    /// Surface.
    pub material: Material,
}

impl Sphere {
    /// A sphere of the given centre, radius and material.
    pub const fn new(center: Vec3, radius: f32, material: Material) -> Self {
        Self {
            center,
            radius,
            material,
        }
    }

    /// Checks the sphere against MODEL.md's ranges; `index` is the sphere's
    /// place in its scene, reported in the error.
    pub fn validate(&self, index: usize) -> Result<(), Error> {
        let at = |field| Location {
            field,
            sphere: Some(index),
        };
        finite_vec(self.center, at(Field::Center))?;
        check(self.radius, at(Field::Radius), radius_ok)?;
        check(self.material.albedo, at(Field::Albedo), brightness_ok)?;
        check(self.material.specular, at(Field::Specular), unit_ok)?;
        check(self.material.shininess, at(Field::Shininess), shininess_ok)?;
        check_rgb(self.material.color, at(Field::Color), unit_ok)
    }

    /// Whether [`Sphere::validate`] passes, without the error it would
    /// build: the large-scene preparation asks it of every sphere, where
    /// the checks one field at a time, each with its location, took a
    /// sixteenth of the preparation's instructions. The same rules as
    /// `validate`'s, joined with `&`, not `&&`: no branch a field.
    #[inline]
    pub(crate) fn is_valid(&self) -> bool {
        let m = &self.material;
        let c = m.color;
        // The rules reject NaN themselves, and every infinity but the
        // two that the rules open above admit.
        self.center.is_finite()
            & radius_ok(self.radius)
            & (self.radius < f32::INFINITY)
            & brightness_ok(m.albedo)
            & unit_ok(m.specular)
            & shininess_ok(m.shininess)
            & (m.shininess < f32::INFINITY)
            & unit_ok(c.r)
            & unit_ok(c.g)
            & unit_ok(c.b)
    }
}

/// The ambient light: `A` lights the background, `k * A` a shadowed point.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ambient {
    /// Ambient brightness `A >= 0` (the report uses 0.9).
    pub ambient: f32,
    /// Surface ambient factor `k` in `[0, 1]` (default 0.5).
    pub surface_ambient: f32,
}

impl Default for Ambient {
    fn default() -> Self {
        Self {
            ambient: 0.9,
            surface_ambient: 0.5,
        }
    }
}

/// A scene of at most `N` spheres: the capacity is part of the type, so
/// the storage is inline and no heap is needed (what firmware uses).
pub type Scene<const N: usize> = SceneOf<Vec<Sphere, N>>;

/// A scene whose spheres live in `S`: any list that shows them as a slice
/// (`heapless::Vec` for [`Scene<N>`], a host's `Vec` for scenes of
/// millions of spheres, rendered with [`FrameIn`](crate::FrameIn)).
///
/// Fields are public plain data. Nothing is checked until
/// [`SceneOf::validate`] (which [`Frame::new`](crate::Frame::new) calls), except
/// that [`Scene::push`] checks each sphere as it is added.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneOf<S> {
    /// The camera.
    pub camera: Camera,
    /// Direction toward the light at infinity (any non-zero vector).
    pub light: Vec3,
    /// Ambient light.
    pub ambient: Ambient,
    /// The spheres, in order: on an exact depth tie the first one wins.
    pub spheres: S,
    /// The colour a ray that misses shows, each channel `>= 0`; `None`
    /// is the ambient grey `(A, A, A)`.
    pub background: Option<Rgb>,
    /// Rays per pixel along each axis, `1..=16`: `samples^2` rays on a
    /// regular grid are averaged (anti-aliasing). 1 is the pixel centre.
    pub samples: u32,
}

impl<const N: usize> Scene<N> {
    /// A scene with no spheres yet and the default ambient light.
    pub const fn new(camera: Camera, light: Vec3) -> Self {
        Self::with_spheres(camera, light, Vec::new())
    }

    /// Checks and appends a sphere.
    ///
    /// # Errors
    /// The sphere's first bad field (with its index), or
    /// [`Error::TooManySpheres`] when the storage is full.
    pub fn push(&mut self, sphere: Sphere) -> Result<(), Error> {
        sphere.validate(self.spheres.len())?;
        self.spheres
            .push(sphere)
            .map_err(|_| Error::TooManySpheres { capacity: N })
    }
}

impl<S> SceneOf<S> {
    /// A scene of `spheres` with the default ambient light.
    pub const fn with_spheres(camera: Camera, light: Vec3, spheres: S) -> Self {
        Self {
            camera,
            light,
            ambient: Ambient {
                ambient: 0.9,
                surface_ambient: 0.5,
            },
            spheres,
            background: None,
            samples: 1,
        }
    }
}

impl<S: AsRef<[Sphere]>> SceneOf<S> {
    /// The same scene with its spheres kept in `f(spheres)` (from a
    /// firmware-sized [`Scene<N>`] to a host's `Vec`, say).
    pub fn map_spheres<T>(&self, f: impl FnOnce(&[Sphere]) -> T) -> SceneOf<T> {
        SceneOf {
            camera: self.camera,
            light: self.light,
            ambient: self.ambient,
            spheres: f(self.spheres()),
            background: self.background,
            samples: self.samples,
        }
    }

    /// The most samples per pixel axis a scene may ask for
    /// ([`MAX_SAMPLES`]).
    pub const MAX_SAMPLES: u32 = MAX_SAMPLES;

    /// The spheres, in scene order.
    pub fn spheres(&self) -> &[Sphere] {
        self.spheres.as_ref()
    }

    /// The background colour, `(A, A, A)` unless set.
    pub fn background(&self) -> Rgb {
        self.background.unwrap_or(Rgb::grey(self.ambient.ambient))
    }

    /// Whether every channel renders the same: no sphere has a colour other
    /// than white and the background is grey. Such a scene renders as one
    /// channel, exactly as its colour twin would in each of three.
    pub fn is_grey(&self) -> bool {
        self.is_grey_with(Palette::of(self.spheres()))
    }

    /// [`SceneOf::is_grey`] with the spheres' `palette` already read.
    pub(crate) fn is_grey_with(&self, palette: Palette) -> bool {
        self.background().is_grey() && palette.all_white
    }

    /// Checks every field against MODEL.md: finite numbers, the ranges,
    /// at least one sphere, a non-zero light, the image size limits.
    ///
    /// # Errors
    /// The first bad field found, in file order.
    pub fn validate(&self) -> Result<(), Error> {
        self.validate_header()?;
        for (i, s) in self.spheres().iter().enumerate() {
            s.validate(i)?;
        }
        Ok(())
    }

    /// [`SceneOf::validate`] but for the spheres' own fields: the header,
    /// and that there is a sphere.
    pub(crate) fn validate_header(&self) -> Result<(), Error> {
        let at = |field| Location {
            field,
            sphere: None,
        };
        let size_ok = |v: f32| (1.0..=Camera::MAX_SIZE as f32).contains(&v);
        check(self.camera.width as f32, at(Field::Width), size_ok)?;
        check(self.camera.height as f32, at(Field::Height), size_ok)?;
        check(self.ambient.ambient, at(Field::Ambient), brightness_ok)?;
        check(
            self.ambient.surface_ambient,
            at(Field::SurfaceAmbient),
            unit_ok,
        )?;
        if let Some(bg) = self.background {
            check_rgb(bg, at(Field::Background), brightness_ok)?;
        }
        let samples_ok = |n: f32| (1.0..=Self::MAX_SAMPLES as f32).contains(&n);
        check(self.samples as f32, at(Field::Samples), samples_ok)?;
        finite_vec(self.camera.eye, at(Field::Eye))?;
        check(self.camera.focal_length, at(Field::FocalLength), |f| {
            f > 0.0
        })?;
        check(self.camera.pan, at(Field::Pan), |_| true)?;
        check(self.camera.tilt, at(Field::Tilt), |_| true)?;
        finite_vec(self.light, at(Field::LightDirection))?;
        // The length is taken in f64: a vector of tiny components is still
        // a direction, and one of huge components must not overflow to inf.
        let l = self.light.as_dvec3();
        if l.length_squared() == 0.0 {
            return Err(Error::OutOfRange {
                at: at(Field::LightDirection),
                value: 0.0,
            });
        }
        if self.spheres().is_empty() {
            return Err(Error::NoSpheres);
        }
        Ok(())
    }

    /// The largest brightness the scene can produce,
    /// `max(max background channel, k*A + max albedo)` (for a grey scene
    /// `max(A, k*A + max albedo)`): the `bound` tone's white.
    pub fn white(&self) -> f32 {
        self.white_with(Palette::of(self.spheres()))
    }

    /// [`SceneOf::white`] with the spheres' `palette` already read.
    pub(crate) fn white_with(&self, palette: Palette) -> f32 {
        let Ambient {
            ambient: a,
            surface_ambient: k,
        } = self.ambient;
        self.background()
            .max_channel()
            .max(k * a + palette.brightest)
    }
}

/// What a frame's header needs of every sphere's material: the brightest
/// albedo and whether every colour is white. A large frame gathers it in
/// the pass that validates the spheres, not in two more reads of them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Palette {
    /// The largest albedo (0 for no spheres).
    pub brightest: f32,
    /// Whether no sphere has a colour other than white.
    pub all_white: bool,
}

impl Palette {
    /// No spheres.
    pub const EMPTY: Palette = Palette {
        brightest: 0.0,
        all_white: true,
    };

    /// The palette of `spheres`.
    pub fn of(spheres: &[Sphere]) -> Palette {
        spheres.iter().fold(Palette::EMPTY, Palette::with)
    }

    /// With sphere `s`.
    #[inline]
    pub fn with(self, s: &Sphere) -> Palette {
        Palette {
            brightest: self.brightest.max(s.material.albedo),
            all_white: self.all_white && s.material.color == Rgb::WHITE,
        }
    }

    /// Both palettes in one (exact, in any order: a maximum and a
    /// conjunction).
    pub fn join(self, other: Palette) -> Palette {
        Palette {
            brightest: self.brightest.max(other.brightest),
            all_white: self.all_white && other.all_white,
        }
    }
}

/// The most samples per pixel axis a scene may ask for (`16 x 16` rays per
/// pixel).
pub const MAX_SAMPLES: u32 = 16;

/// The largest ambient or albedo accepted. MODEL.md only asks for `>= 0`;
/// this bound keeps `k*A + a` (and so every brightness) a finite `f32`.
pub const MAX_BRIGHTNESS: f32 = 1e30;

#[inline]
fn brightness_ok(v: f32) -> bool {
    (0.0..=MAX_BRIGHTNESS).contains(&v)
}

#[inline]
fn unit_ok(v: f32) -> bool {
    (0.0..=1.0).contains(&v)
}

#[inline]
fn radius_ok(r: f32) -> bool {
    r > 0.0
}

#[inline]
fn shininess_ok(n: f32) -> bool {
    n >= 0.0
}

fn check(value: f32, at: Location, ok: impl Fn(f32) -> bool) -> Result<(), Error> {
    if !value.is_finite() {
        Err(Error::NotFinite(at))
    } else if ok(value) {
        Ok(())
    } else {
        Err(Error::OutOfRange {
            at,
            value: f64::from(value),
        })
    }
}

fn check_rgb(c: Rgb, at: Location, ok: impl Fn(f32) -> bool) -> Result<(), Error> {
    for v in c.to_array() {
        check(v, at, &ok)?;
    }
    Ok(())
}

fn finite_vec(v: Vec3, at: Location) -> Result<(), Error> {
    if v.is_finite() {
        Ok(())
    } else {
        Err(Error::NotFinite(at))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// `is_valid` agrees with `validate` on spheres whose fields are now
    /// and then values at and around the edges of their ranges.
    #[test]
    fn is_valid_agrees_with_validate() {
        let edges = [
            f32::NAN,
            f32::NEG_INFINITY,
            -1.0,
            -0.0,
            0.0,
            1e-30,
            1.0,
            1.0 + f32::EPSILON,
            7.0,
            MAX_BRIGHTNESS,
            f32::MAX,
            f32::INFINITY,
        ];
        let mut next = crate::testing::uniform(0x5eed_0f5f_e7e5);
        // A field is an edge value one time in four, else `ok`: spheres
        // with one bad field, several, and none.
        let mut value = |ok: f32| {
            if next() < 0.25 {
                edges[(next() * edges.len() as f64) as usize % edges.len()]
            } else {
                ok
            }
        };
        let (mut valid, mut invalid) = (0, 0);
        for _ in 0..100_000 {
            let material = Material::glossy(value(0.5), value(0.3), value(20.0))
                .with_color(Rgb::new(value(0.2), value(0.9), value(1.0)));
            let center = Vec3::new(value(1.0), value(-2.0), value(3.0));
            let sphere = Sphere::new(center, value(0.5), material);
            let want = sphere.validate(3).is_ok();
            assert_eq!(sphere.is_valid(), want, "{sphere:?}");
            if want {
                valid += 1;
            } else {
                invalid += 1;
            }
        }
        assert!(
            valid > 1000 && invalid > 1000,
            "{valid} valid, {invalid} not"
        );
    }
}
