//! Scene files: MODEL.md's TOML format, read into a [`HostScene`] and
//! written back.
//!
//! The tables mirror the format one to one and deny unknown keys, so a
//! typo is an error, never a silently ignored line. The range rules are
//! not repeated here: the parsed scene goes through
//! [`Scene::validate`](spherecast_core::Scene::validate), whose errors
//! already name the field and the sphere's index.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use serde::Deserialize;
use spherecast_core::{Ambient, Camera, Field, Location, Material, Rgb, Sphere, SphereList, Vec3};

use crate::{Error, HostScene, HostSpheres, MAX_SPHERES};

/// Reads and checks the scene file at `path`.
///
/// # Errors
/// [`Error::Read`], [`Error::Syntax`] or [`Error::Scene`], naming the file.
pub fn load(path: &Path) -> Result<HostScene, Error> {
    let text = std::fs::read_to_string(path).map_err(|source| Error::Read {
        path: path.to_owned(),
        source,
    })?;
    let dir = path.parent().unwrap_or(Path::new(""));
    parse_in(&text, &path.display().to_string(), dir)
}

/// Parses and checks scene text; `origin` (a file name) starts every error
/// message.
///
/// # Errors
/// [`Error::Syntax`] for text that is not TOML or not a scene's shape,
/// [`Error::Scene`] for a value out of MODEL.md's ranges.
pub fn parse(text: &str, origin: &str) -> Result<HostScene, Error> {
    parse_in(text, origin, Path::new(""))
}

/// [`parse`] with the `[[sphere_table]]` paths relative to `dir` (the
/// scene file's folder; [`parse`] takes the current one).
///
/// # Errors
/// As [`parse`], and [`Error::Table`] for a table that cannot be read or
/// holds a bad header or row.
pub fn parse_in(text: &str, origin: &str, dir: &Path) -> Result<HostScene, Error> {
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
    let tables = std::mem::take(&mut file.sphere_table);
    let mut scene = file.into_scene().map_err(|error| Error::Scene {
        origin: origin.to_owned(),
        error,
    })?;
    for table in &tables {
        read_table(&dir.join(&table.path), table, &mut scene.spheres)?;
    }
    scene.validate().map_err(|error| Error::Scene {
        origin: origin.to_owned(),
        error,
    })?;
    Ok(scene)
}

/// The columns a sphere table may have.
const COLUMNS: [&str; 10] = [
    "x",
    "y",
    "z",
    "radius",
    "albedo",
    "specular",
    "shininess",
    "r",
    "g",
    "b",
];

/// How many of [`COLUMNS`] are required (the first ones).
const REQUIRED: usize = 4;

/// A column, the rule its values keep, and the rule in words.
type Range<'a> = (usize, &'a dyn Fn(f32) -> bool, &'static str);

/// Reads the CSV sphere table at `path` with the defaults of `entry`,
/// appending its rows to `spheres` (checked like `[[sphere]]` entries).
fn read_table(path: &Path, entry: &TableEntry, spheres: &mut HostSpheres) -> Result<(), Error> {
    let fail = |line: Option<u64>, column: Option<&str>, message: String| Error::Table {
        path: path.to_owned(),
        line,
        column: column.map(str::to_owned),
        message,
    };
    let csv_error = |e: csv::Error| {
        let line = e.position().map(|p| p.line());
        let message = match e.kind() {
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            } => {
                format!("the row has {len} fields, the header {expected_len}")
            }
            csv::ErrorKind::Io(io) => format!("cannot read: {io}"),
            csv::ErrorKind::Utf8 { .. } => "not UTF-8 text".to_owned(),
            _ => one_line(&e.to_string()),
        };
        fail(line, None, message)
    };
    let file = std::fs::File::open(path)
        .map_err(|e| fail(None, None, format!("cannot open the sphere table: {e}")))?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .trim(csv::Trim::All)
        .from_reader(std::io::BufReader::with_capacity(1 << 16, file));
    // Where each of COLUMNS is in a row, if present.
    let mut at = [None::<usize>; COLUMNS.len()];
    let headers = reader.byte_headers().map_err(csv_error)?.clone();
    for (k, name) in headers.iter().enumerate() {
        let name = String::from_utf8_lossy(name);
        let Some(c) = COLUMNS.iter().position(|&c| c == name) else {
            return Err(fail(
                Some(1),
                Some(&name),
                format!("unknown column; the columns are {}", COLUMNS.join(", ")),
            ));
        };
        if at[c].replace(k).is_some() {
            return Err(fail(
                Some(1),
                Some(&name),
                "the column is given twice".into(),
            ));
        }
    }
    if let Some(missing) = (0..REQUIRED).find(|&c| at[c].is_none()) {
        return Err(fail(
            Some(1),
            Some(COLUMNS[missing]),
            "missing required column (x, y, z and radius are required)".into(),
        ));
    }
    let color = entry.color.map(|c| c as f32);
    let defaults = [
        0.0,
        0.0,
        0.0,
        0.0,
        entry.albedo as f32,
        entry.specular as f32,
        entry.shininess as f32,
        color[0],
        color[1],
        color[2],
    ];
    let mut record = csv::ByteRecord::new();
    let mut rows = 0usize;
    while reader.read_byte_record(&mut record).map_err(csv_error)? {
        let line = record.position().map(|p| p.line());
        let mut v = defaults;
        for (c, slot) in v.iter_mut().enumerate() {
            let Some(k) = at[c] else { continue };
            let field = record.get(k).unwrap_or_default();
            let text = std::str::from_utf8(field).unwrap_or("");
            let number = text.parse::<f64>().map_err(|_| {
                fail(
                    line,
                    Some(COLUMNS[c]),
                    format!("must be a number, not `{}`", String::from_utf8_lossy(field)),
                )
            })?;
            let x = number as f32;
            if !x.is_finite() {
                return Err(fail(
                    line,
                    Some(COLUMNS[c]),
                    format!("must be a finite number, not `{text}`"),
                ));
            }
            *slot = x;
        }
        let unit = |x: f32| (0.0..=1.0).contains(&x);
        let ranges: [Range; 7] = [
            (3, &|r| r > 0.0, "> 0"),
            (
                4,
                &|a| (0.0..=spherecast_core::MAX_BRIGHTNESS).contains(&a),
                "in 0 ..= 1e30",
            ),
            (5, &unit, "in 0 ..= 1"),
            (6, &|n| n >= 0.0, ">= 0"),
            (7, &unit, "in 0 ..= 1"),
            (8, &unit, "in 0 ..= 1"),
            (9, &unit, "in 0 ..= 1"),
        ];
        for (c, ok, want) in ranges {
            if !ok(v[c]) {
                let from = if at[c].is_some() {
                    ""
                } else {
                    " (the table's default)"
                };
                return Err(fail(
                    line,
                    Some(COLUMNS[c]),
                    format!("must be {want}, not {}{from}", v[c]),
                ));
            }
        }
        let material = Material::glossy(v[4], v[5], v[6]).with_color(Rgb::new(v[7], v[8], v[9]));
        let sphere = Sphere::new(Vec3::new(v[0], v[1], v[2]), v[3], material);
        if spheres.try_push(sphere).is_err() {
            return Err(fail(
                line,
                None,
                format!("too many spheres: a scene holds at most {MAX_SPHERES}"),
            ));
        }
        rows += 1;
    }
    if rows == 0 {
        return Err(fail(
            Some(2),
            None,
            "the table has no rows: a sphere table needs at least one".into(),
        ));
    }
    Ok(())
}

fn one_line(s: &str) -> String {
    s.split_whitespace().collect::<Vec<_>>().join(" ")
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
        format!("{length} values")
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
}

/// A `[[sphere_table]]` entry: the CSV's path and the defaults of the
/// columns it lacks.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TableEntry {
    path: PathBuf,
    #[serde(default = "default_albedo")]
    albedo: f64,
    #[serde(default = "default_specular")]
    specular: f64,
    #[serde(default = "default_shininess")]
    shininess: f64,
    #[serde(default = "default_color")]
    color: [f64; 3],
}

fn default_albedo() -> f64 {
    1.0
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
    background: Option<[f64; 3]>,
    /// Signed, as `width` is.
    #[serde(default = "default_samples")]
    samples: i64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraTable {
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
    direction: [f64; 3],
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SphereTable {
    center: [f64; 3],
    radius: f64,
    albedo: f64,
    #[serde(default = "default_specular")]
    specular: f64,
    #[serde(default = "default_shininess")]
    shininess: f64,
    #[serde(default = "default_color")]
    color: [f64; 3],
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
        let mut scene = HostScene::new(camera, vec3(self.light.direction));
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
        scene.spheres.reserve(self.sphere.len());
        for s in self.sphere {
            let material = Material::glossy(s.albedo as f32, s.specular as f32, s.shininess as f32)
                .with_color(color(s.color));
            let sphere = Sphere::new(vec3(s.center), s.radius as f32, material);
            // Checked against the capacity above.
            scene.spheres.push(sphere);
        }
        Ok(scene)
    }
}

fn color(c: [f64; 3]) -> Rgb {
    Rgb::new(c[0] as f32, c[1] as f32, c[2] as f32)
}

fn vec3(v: [f64; 3]) -> Vec3 {
    Vec3::new(v[0] as f32, v[1] as f32, v[2] as f32)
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
    fn numbers_read_back_to_the_same_bits() {
        for x in [0.7f32, 1e30, -0.0, 16777217.0, f32::MIN_POSITIVE, 0.1 + 0.2] {
            let back = number(x).parse::<f64>().unwrap() as f32;
            assert_eq!(back.to_bits(), x.to_bits(), "{x} written as {}", number(x));
        }
    }
}
