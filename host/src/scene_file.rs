//! Scene files: MODEL.md's TOML format, read into a [`HostScene`] and
//! written back.
//!
//! The tables mirror the format one to one and deny unknown keys, so a
//! typo is an error, never a silently ignored line. The range rules are
//! not repeated here: the parsed scene goes through
//! [`Scene::validate`](spherecast_core::Scene::validate), whose errors
//! already name the field and the sphere's index.

use std::fmt::Write as _;
use std::path::Path;

use serde::Deserialize;
use spherecast_core::{Ambient, Camera, Field, Location, Material, Rgb, Sphere, Vec3};

use crate::path::{CameraPath, PathTable};
use crate::{Error, HostScene, MAX_SPHERES};

pub(crate) mod three;

/// Reads and checks the scene file at `path`.
///
/// # Errors
/// [`Error::Read`], [`Error::Syntax`] or [`Error::Scene`], naming the file.
pub fn load(path: &Path) -> Result<HostScene, Error> {
    load_animated(path).map(|(scene, _)| scene)
}

/// Parses and checks scene text; `origin` (a file name) starts every error
/// message.
///
/// # Errors
/// [`Error::Syntax`] for text that is not TOML or not a scene's shape,
/// [`Error::Scene`] for a value out of MODEL.md's ranges.
pub fn parse(text: &str, origin: &str) -> Result<HostScene, Error> {
    parse_animated(text, origin).map(|(scene, _)| scene)
}

/// The folder a scene's `[[sphere_table]]` paths are relative to: the
/// scene file's own, or the working directory for text from elsewhere.
fn folder_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// Reads and checks the scene file at `path` with its camera path, if it
/// has one (see [`crate::path`]).
///
/// # Errors
/// As [`load`], and [`Error::CameraPath`] for a bad `[camera_path]`.
pub fn load_animated(path: &Path) -> Result<(HostScene, Option<CameraPath>), Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_owned(),
        source,
    })?;
    parse_in(&text, &path.display().to_string(), folder_of(path))
}

/// Parses and checks scene text with its camera path, if it has one.
///
/// # Errors
/// As [`parse`], and [`Error::CameraPath`] for a bad `[camera_path]`.
pub fn parse_animated(text: &str, origin: &str) -> Result<(HostScene, Option<CameraPath>), Error> {
    parse_in(text, origin, Path::new("."))
}

/// [`parse_animated`], with `[[sphere_table]]` paths relative to `folder`.
fn parse_in(
    text: &str,
    origin: &str,
    folder: &Path,
) -> Result<(HostScene, Option<CameraPath>), Error> {
    let syntax = |error: toml::de::Error, path: Option<String>| {
        let position = error.span().map(|span| line_column(text, span.start));
        let key = error.span().and_then(|span| text.get(span));
        let message = reword(error.message(), key);
        let message = match path {
            Some(path) if path != "." => format!("{path}: {message}"),
            _ => message,
        };
        Error::Syntax {
            origin: origin.to_owned(),
            position,
            message,
        }
    };
    let document = toml::Deserializer::parse(text).map_err(|e| syntax(e, None))?;
    let mut file: SceneFile = serde_path_to_error::deserialize(document).map_err(|e| {
        let path = e.path().to_string();
        syntax(e.into_inner(), Some(path))
    })?;
    file.check_narrowing().map_err(|message| Error::Syntax {
        origin: origin.to_owned(),
        position: None,
        message,
    })?;
    let camera_path = file.camera_path.take();
    let tables = std::mem::take(&mut file.sphere_table);
    let scene_error = |error| Error::Scene {
        origin: origin.to_owned(),
        error,
    };
    let mut scene = file.into_scene().map_err(scene_error)?;
    // The tables' spheres after the [[sphere]] entries, in file order.
    for (k, table) in tables.iter().enumerate() {
        let defaults = table.defaults();
        // The entry's own values are checked even where every row has the
        // column (the rows would not show a bad default).
        let probe = Sphere::new(Vec3::ZERO, 1.0, defaults.material);
        if let Err(error) = probe.validate(0) {
            let message = crate::error::describe(&error).replacen(
                "sphere[0]",
                &format!("sphere_table[{k}]"),
                1,
            );
            return Err(Error::Syntax {
                origin: origin.to_owned(),
                position: None,
                message,
            });
        }
        let path = folder.join(&table.path);
        let rows = crate::table::read_table(&path, &defaults, scene.spheres.len())?;
        scene.spheres.extend(rows);
        if scene.spheres.len() > MAX_SPHERES {
            return Err(scene_error(spherecast_core::Error::TooManySpheres {
                capacity: MAX_SPHERES,
            }));
        }
    }
    scene.validate().map_err(scene_error)?;
    let camera_path = camera_path
        .map(|table| table.compile(&scene.camera))
        .transpose()
        .map_err(|message| Error::CameraPath {
            origin: origin.to_owned(),
            message,
        })?;
    Ok((scene, camera_path))
}

/// The scene as TOML text in MODEL.md's format, every field written, so
/// that [`parse`] gives back exactly `scene`.
pub fn to_toml(scene: &HostScene) -> String {
    let cam = &scene.camera;
    let mut out = String::new();
    // Writing to a String cannot fail.
    let _ = write!(
        out,
        "[image]\nwidth = {}\nheight = {}\nambient = {}\nsurface_ambient = {}\n\n\
         [camera]\neye = {}\nfocal_length = {}\npan = {}\ntilt = {}\n\n\
         [light]\ndirection = {}\n",
        cam.width,
        cam.height,
        number(scene.ambient.ambient),
        number(scene.ambient.surface_ambient),
        vector(cam.eye),
        number(cam.focal_length),
        number(cam.pan),
        number(cam.tilt),
        vector(scene.light),
    );
    // Colour and samples only where set: a grey scene's text is as before.
    let mut extra = String::new();
    if let Some(bg) = scene.background {
        let _ = writeln!(extra, "background = {}", rgb(bg));
    }
    if scene.samples != 1 {
        let _ = writeln!(extra, "samples = {}", scene.samples);
    }
    if !extra.is_empty() {
        let at = out.find("\n\n[camera]").unwrap_or(out.len());
        out.insert_str(at + 1, &extra);
    }
    for s in &scene.spheres {
        let _ = write!(
            out,
            "\n[[sphere]]\ncenter = {}\nradius = {}\nalbedo = {}\nspecular = {}\nshininess = {}\n",
            vector(s.center),
            number(s.radius),
            number(s.material.albedo),
            number(s.material.specular),
            number(s.material.shininess),
        );
        if s.material.color != Rgb::WHITE {
            let _ = writeln!(out, "color = {}", rgb(s.material.color));
        }
    }
    out
}

fn rgb(c: Rgb) -> String {
    format!("[{}, {}, {}]", number(c.r), number(c.g), number(c.b))
}

/// An `f32` as a TOML float that reads back to the same bits.
fn number(x: f32) -> String {
    if x.is_nan() {
        return "nan".into();
    }
    if x.is_infinite() {
        return if x > 0.0 { "inf" } else { "-inf" }.into();
    }
    // The shortest form that round-trips as f32 is what people wrote; it
    // is read as f64 and then rounded to f32, which almost always lands
    // on the same value. When it does not, write the exact value instead.
    let short = format!("{x:?}");
    if short.parse::<f64>().map(|v| v as f32) == Ok(x) {
        short
    } else {
        format!("{:?}", f64::from(x))
    }
}

fn vector(v: Vec3) -> String {
    format!("[{}, {}, {}]", number(v.x), number(v.y), number(v.z))
}

/// toml's and serde's wording in the scene format's terms: serde's
/// `invalid type: X, expected f64` becomes `must be a number, not X`
/// (`must be an integer` for `i64`, `must be a table` for a struct), and
/// a duplicate key is named (`key` is the text the error points at).
fn reword(message: &str, key: Option<&str>) -> String {
    if message == "duplicate key" {
        return match key {
            Some(key) => format!("duplicate key `{key}`: a key or table may be given only once"),
            None => message.to_owned(),
        };
    }
    // serde's invalid_type, invalid_value and invalid_length messages.
    let parts = ["invalid type: ", "invalid value: ", "invalid length "]
        .into_iter()
        .find_map(|head| message.strip_prefix(head))
        .and_then(|rest| rest.rsplit_once(", expected "));
    let Some((found, expected)) = parts else {
        return message.to_owned();
    };
    let wanted = match expected {
        "f32" | "f64" => "a number".to_owned(),
        "i8" | "i16" | "i32" | "i64" | "i128" | "isize" | "u8" | "u16" | "u32" | "u64" | "u128"
        | "usize" => "an integer".to_owned(),
        "a sequence" => "an array of tables ([[...]])".to_owned(),
        _ if expected.starts_with("struct ") => "a table".to_owned(),
        _ => match expected.strip_prefix("an array of length ") {
            Some(n) => format!("an array of {n} numbers"),
            None => expected.to_owned(),
        },
    };
    // What was found, without serde's Rust words.
    let found = if let Some(big) = found
        .strip_prefix("integer `")
        .and_then(|f| f.strip_suffix("` as i128"))
    {
        return format!("must be {wanted}: {big} is too large");
    } else if let Ok(length) = found.parse::<usize>() {
        let values = if length == 1 { "value" } else { "values" };
        format!("{length} {values}")
    } else if let Some(v) = found.strip_prefix("floating point ") {
        v.trim_matches('`').to_owned()
    } else if let Some(v) = found.strip_prefix("integer ") {
        v.trim_matches('`').to_owned()
    } else if let Some(v) = found.strip_prefix("boolean ") {
        v.trim_matches('`').to_owned()
    } else if let Some(v) = found.strip_prefix("string ") {
        format!("the string {v}")
    } else {
        match found {
            "sequence" => "an array".to_owned(),
            "map" => "a table".to_owned(),
            other => other.to_owned(),
        }
    };
    format!("must be {wanted}, not {found}")
}

/// 1-based line and column (in characters) of byte `offset` in `text`.
fn line_column(text: &str, offset: usize) -> (usize, usize) {
    let offset = offset.min(text.len());
    let before = text.get(..offset).unwrap_or(text);
    let line = before.matches('\n').count() + 1;
    let line_start = before.rfind('\n').map_or(0, |i| i + 1);
    let column = before[line_start..].chars().count() + 1;
    (line, column)
}

/// The file as written. Numbers are read as `f64` (TOML's float) and
/// rounded to the kernel's `f32`; integers are accepted where floats are.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    image: ImageTable,
    camera: CameraTable,
    light: LightTable,
    /// Missing means none; the kernel's check then says one is needed.
    #[serde(default)]
    sphere: Vec<SphereTable>,
    /// CSV tables of more spheres, after the `[[sphere]]` entries.
    #[serde(default)]
    sphere_table: Vec<TableEntry>,
    /// How the camera moves, for `animate` and `view` (see [`crate::path`]).
    camera_path: Option<PathTable>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ImageTable {
    /// Signed, so that a negative size is reported as a range error of the
    /// field rather than as a type error.
    width: i64,
    height: i64,
    #[serde(default = "default_ambient")]
    ambient: f64,
    #[serde(default = "default_surface_ambient")]
    surface_ambient: f64,
    /// Missing means the ambient grey.
    #[serde(default, with = "three::option")]
    background: Option<[f64; 3]>,
    /// Signed, as `width` is.
    #[serde(default = "default_samples")]
    samples: i64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
    #[serde(with = "three")]
    eye: [f64; 3],
    focal_length: f64,
    #[serde(default)]
    pan: f64,
    #[serde(default)]
    tilt: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct LightTable {
    #[serde(with = "three")]
    direction: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereTable {
    #[serde(with = "three")]
    center: [f64; 3],
    radius: f64,
    albedo: f64,
    #[serde(default = "default_specular")]
    specular: f64,
    #[serde(default = "default_shininess")]
    shininess: f64,
    #[serde(default = "default_color", with = "three")]
    color: [f64; 3],
}

/// A `[[sphere_table]]`: the CSV file and the material of the columns it
/// lacks. MODEL.md gives no default albedo for a table; 1 is the model's
/// fully lit white (written in core/MODEL.md).
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableEntry {
    path: std::path::PathBuf,
    #[serde(default = "default_table_albedo")]
    albedo: f64,
    #[serde(default = "default_specular")]
    specular: f64,
    #[serde(default = "default_shininess")]
    shininess: f64,
    #[serde(default = "default_color", with = "three")]
    color: [f64; 3],
}

impl TableEntry {
    fn defaults(&self) -> crate::table::TableDefaults {
        crate::table::TableDefaults {
            material: Material::glossy(
                self.albedo as f32,
                self.specular as f32,
                self.shininess as f32,
            )
            .with_color(color(self.color)),
        }
    }
}

fn default_table_albedo() -> f64 {
    1.0
}

fn default_samples() -> i64 {
    1
}

fn default_color() -> [f64; 3] {
    Rgb::WHITE.to_array().map(f64::from)
}

fn default_ambient() -> f64 {
    f64::from(Ambient::default().ambient)
}

fn default_surface_ambient() -> f64 {
    f64::from(Ambient::default().surface_ambient)
}

fn default_specular() -> f64 {
    f64::from(Material::matte(0.0).specular)
}

fn default_shininess() -> f64 {
    f64::from(Material::matte(0.0).shininess)
}

impl SceneFile {
    /// Refuses a number that the `f32` of the kernels cannot hold: one
    /// beyond its range (which would become infinite, and be refused as
    /// "not a finite number" though it was written finite), and a radius
    /// or focal length that rounds to 0 (refused as "= 0"). The message
    /// gives the number as written. (The light's direction is scaled
    /// instead: see [`direction`].)
    fn check_narrowing(&self) -> Result<(), String> {
        let check = |field, sphere, x: f64| {
            let at = Location { field, sphere };
            // (As f32 rounds: 3.4028235e38, f32::MAX as written, is not
            // beyond it.)
            if x.is_finite() && (x as f32).is_infinite() {
                return Err(format!(
                    "{at} = {x:e}: too large for a 32-bit float (at most 3.4e38)"
                ));
            }
            let positive = matches!(field, Field::Radius | Field::FocalLength);
            if positive && x > 0.0 && x as f32 == 0.0 {
                return Err(format!(
                    "{at} = {x:e}: rounds to 0 in a 32-bit float (the smallest is {:e})",
                    f32::from_bits(1)
                ));
            }
            Ok(())
        };
        let each = |field, sphere, v: &[f64]| v.iter().try_for_each(|&x| check(field, sphere, x));
        let (image, camera) = (&self.image, &self.camera);
        check(Field::Ambient, None, image.ambient)?;
        check(Field::SurfaceAmbient, None, image.surface_ambient)?;
        each(
            Field::Background,
            None,
            image.background.as_ref().map_or(&[], |b| &b[..]),
        )?;
        each(Field::Eye, None, &camera.eye)?;
        check(Field::FocalLength, None, camera.focal_length)?;
        check(Field::Pan, None, camera.pan)?;
        check(Field::Tilt, None, camera.tilt)?;
        for (i, s) in self.sphere.iter().enumerate() {
            let i = Some(i);
            each(Field::Center, i, &s.center)?;
            check(Field::Radius, i, s.radius)?;
            check(Field::Albedo, i, s.albedo)?;
            check(Field::Specular, i, s.specular)?;
            check(Field::Shininess, i, s.shininess)?;
            each(Field::Color, i, &s.color)?;
        }
        Ok(())
    }

    fn into_scene(self) -> Result<HostScene, spherecast_core::Error> {
        let size = |value: i64, field| {
            u32::try_from(value).map_err(|_| spherecast_core::Error::OutOfRange {
                at: Location {
                    field,
                    sphere: None,
                },
                value: value as f64,
            })
        };
        let mut camera = Camera::new(
            vec3(self.camera.eye),
            self.camera.focal_length as f32,
            size(self.image.width, Field::Width)?,
            size(self.image.height, Field::Height)?,
        );
        camera.pan = self.camera.pan as f32;
        camera.tilt = self.camera.tilt as f32;
        let mut scene =
            HostScene::with_spheres(camera, direction(self.light.direction), Vec::new());
        scene.ambient = Ambient {
            ambient: self.image.ambient as f32,
            surface_ambient: self.image.surface_ambient as f32,
        };
        scene.background = self.image.background.map(color);
        scene.samples = size(self.image.samples, Field::Samples)?;
        if self.sphere.len() > MAX_SPHERES {
            return Err(spherecast_core::Error::TooManySpheres {
                capacity: MAX_SPHERES,
            });
        }
        for s in self.sphere {
            let material = Material::glossy(s.albedo as f32, s.specular as f32, s.shininess as f32)
                .with_color(color(s.color));
            let sphere = Sphere::new(vec3(s.center), s.radius as f32, material);
            scene.spheres.push(sphere);
        }
        // Validated once the tables are read too.
        Ok(scene)
    }
}

fn color(c: [f64; 3]) -> Rgb {
    Rgb::new(c[0] as f32, c[1] as f32, c[2] as f32)
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
}

/// The light's direction in `f32`. Where `f32` would round it to the zero
/// vector or make a component infinite (any non-zero vector is a
/// direction in MODEL.md), it is scaled first by a power of two, which is
/// exact and changes no direction, to a largest component in `(1/2, 1]`.
/// Every other vector is kept as written, so that a file written from a
/// scene reads back to the same scene.
fn direction(v: [f64; 3]) -> Vec3 {
    let plain = vec3(v);
    let largest = v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if (plain.is_finite() && plain != Vec3::ZERO) || !(largest.is_finite() && largest > 0.0) {
        return plain;
    }
    // In two halves: a power of two for a subnormal `largest` overflows.
    let e = -(largest.log2().ceil() as i32);
    let (a, b) = (2f64.powi(e / 2), 2f64.powi(e - e / 2));
    vec3(v.map(|x| x * a * b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_say_what_a_value_must_be() {
        let cases = [
            (
                "invalid type: string \"big\", expected f64",
                "must be a number, not the string \"big\"",
            ),
            (
                "invalid type: floating point `40.5`, expected i64",
                "must be an integer, not 40.5",
            ),
            (
                "invalid type: integer `99999999999999999999` as i128, expected i64",
                "must be an integer: 99999999999999999999 is too large",
            ),
            (
                "invalid type: boolean `true`, expected f64",
                "must be a number, not true",
            ),
            (
                "invalid type: sequence, expected f64",
                "must be a number, not an array",
            ),
            (
                "invalid type: integer `5`, expected an array of length 3",
                "must be an array of 3 numbers, not 5",
            ),
            (
                "invalid length 2, expected an array of length 3",
                "must be an array of 3 numbers, not 2 values",
            ),
            (
                "invalid length 1, expected an array of length 3",
                "must be an array of 3 numbers, not 1 value",
            ),
            (
                "invalid type: integer `3`, expected struct ImageTable",
                "must be a table, not 3",
            ),
            (
                "invalid value: integer `-3`, expected u32",
                "must be an integer, not -3",
            ),
            (
                "unknown field `x`, expected one of `a`, `b`",
                "unknown field `x`, expected one of `a`, `b`",
            ),
        ];
        for (toml, ours) in cases {
            assert_eq!(reword(toml, None), ours, "{toml}");
        }
        assert_eq!(
            reword("duplicate key", Some("width")),
            "duplicate key `width`: a key or table may be given only once"
        );
    }

    #[test]
    fn a_duplicate_key_is_named_where_it_is() {
        let text = "[image]\nwidth = 4\nheight = 4\nwidth = 5\n";
        let message = parse(text, "t.toml").unwrap_err().to_string();
        assert!(
            message.starts_with("t.toml: line 4, column 1: duplicate key `width`"),
            "{message}"
        );
    }

    #[test]
    fn line_column_counts_from_one() {
        let text = "a = 1\nbé = x\n";
        assert_eq!(line_column(text, 0), (1, 1));
        assert_eq!(line_column(text, 6), (2, 1));
        // `x` follows "bé = ": five characters, six bytes.
        assert_eq!(line_column(text, text.find('x').unwrap()), (2, 6));
    }

    #[test]
    fn written_scenes_parse_back_to_the_same_scene() {
        let mut scenes: Vec<HostScene> = crate::preset::names()
            .map(|name| crate::preset::preset(&name).unwrap())
            .collect();
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
        for name in ["gallery.toml", "ring.toml"] {
            scenes.push(load(&dir.join(name)).unwrap());
        }
        for scene in scenes {
            let text = to_toml(&scene);
            assert_eq!(parse(&text, "written").unwrap(), scene, "{text}");
        }
    }

    #[test]
    fn defaults_are_model_md_s() {
        let text = "[image]\nwidth = 2\nheight = 1\n[camera]\neye = [0, 0, 0]\n\
                    focal_length = 1\n[light]\ndirection = [0, 0, -1]\n\
                    [[sphere]]\ncenter = [0, 0, 5]\nradius = 1\nalbedo = 2\n";
        let scene = parse(text, "t").unwrap();
        assert_eq!(
            (scene.ambient.ambient, scene.ambient.surface_ambient),
            (0.9, 0.5)
        );
        assert_eq!((scene.camera.pan, scene.camera.tilt), (0.0, 0.0));
        let m = scene.spheres[0].material;
        assert_eq!((m.albedo, m.specular, m.shininess), (2.0, 0.0, 1.0));
    }

    #[test]
    fn a_light_of_tiny_or_huge_components_keeps_its_direction() {
        let light = |d: &str| {
            let text = format!(
                "[image]\nwidth = 2\nheight = 1\n[camera]\neye = [0, 0, 0]\n\
                 focal_length = 1\n[light]\ndirection = {d}\n\
                 [[sphere]]\ncenter = [0, 0, 5]\nradius = 1\nalbedo = 2\n"
            );
            parse(&text, "t").map(|scene| scene.light)
        };
        // f32 would have made these 0 (refused) and infinite.
        let same = |a: Vec3, b: Vec3| (a.normalize() - b.normalize()).length() < 1e-6;
        let tiny = light("[1e-46, 0, -3e-46]").unwrap();
        assert!(same(tiny, Vec3::new(1.0, 0.0, -3.0)), "{tiny}");
        assert!(tiny.abs().max_element() > 0.5 && tiny.abs().max_element() <= 1.0);
        let huge = light("[1e300, -2e300, 0]").unwrap();
        assert!(same(huge, Vec3::new(1.0, -2.0, 0.0)), "{huge}");
        assert_eq!(light("[5e-324, 0, 0]").unwrap(), Vec3::X);
        // Vectors f32 holds as written, however large or small, and zero
        // still refused.
        assert_eq!(light("[1, -5, -2]").unwrap(), Vec3::new(1.0, -5.0, -2.0));
        assert_eq!(
            light("[1.1534845e18, 0, 1e-40]").unwrap(),
            Vec3::new(1.1534845e18, 0.0, 1e-40)
        );
        assert!(light("[0, 0, 0]").is_err());
    }

    #[test]
    fn numbers_f32_cannot_hold_are_named_as_written() {
        let scene = |camera: &str, sphere: &str| {
            format!(
                "[image]\nwidth = 2\nheight = 1\n[camera]\neye = [0, 0, 0]\n{camera}\n\
                 [light]\ndirection = [0, 0, -1]\n\
                 [[sphere]]\ncenter = [0, 0, 5]\nradius = 1\nalbedo = 2\n\
                 [[sphere]]\n{sphere}\n"
            )
        };
        let lens = "focal_length = 1";
        for (text, wanted) in [
            (
                scene(lens, "center = [0, 1e39, 5]\nradius = 1\nalbedo = 1"),
                "sphere[1].center = 1e39: too large for a 32-bit float (at most 3.4e38)",
            ),
            (
                scene(lens, "center = [0, 0, 5]\nradius = 1e-50\nalbedo = 1"),
                "sphere[1].radius = 1e-50: rounds to 0 in a 32-bit float (the smallest is 1e-45)",
            ),
            (
                scene(
                    "focal_length = 1e-46",
                    "center = [0, 0, 5]\nradius = 1\nalbedo = 1",
                ),
                "camera.focal_length = 1e-46: rounds to 0",
            ),
            (
                scene(lens, "center = [0, 0, 5]\nradius = 1\nalbedo = 4e38"),
                "sphere[1].albedo = 4e38: too large",
            ),
        ] {
            let message = parse(&text, "t").unwrap_err().to_string();
            assert!(message.starts_with(&format!("t: {wanted}")), "{message}");
        }
        // What f32 holds, however small or large, is read as written.
        let largest = scene(
            lens,
            "center = [0, 0, 3.4028235e38]\nradius = 1\nalbedo = 1",
        );
        assert!(parse(&largest, "t").is_ok());
        let tiny = scene(lens, "center = [0, 0, 5]\nradius = 1e-45\nalbedo = 1");
        assert!(parse(&tiny, "t").is_ok());
    }

    #[test]
    fn numbers_read_back_to_the_same_bits() {
        for x in [0.7f32, 1e30, -0.0, 16777217.0, f32::MIN_POSITIVE, 0.1 + 0.2] {
            let back = number(x).parse::<f64>().unwrap() as f32;
            assert_eq!(back.to_bits(), x.to_bits(), "{x} written as {}", number(x));
        }
    }
}
