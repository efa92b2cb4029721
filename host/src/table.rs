//! Sphere tables: the CSV files of MODEL.md's `[[sphere_table]]` entries,
//! read into plain [`Sphere`]s.
//!
//! A table has a header row naming its columns; `x, y, z, radius` are
//! required and `albedo, specular, shininess, r, g, b` optional (`r, g, b`
//! all three or none), in any order, with whitespace around names and
//! values ignored. Every other row is one sphere; a column the table lacks
//! takes the `[[sphere_table]]` entry's value ([`TableDefaults`]). Each
//! sphere is checked with [`Sphere::validate`], and every failure is one
//! [`Error::Table`] line naming the file, its line, the column and the
//! sphere's index:
//!
//! ```text
//! atoms.csv:12: column radius: -1 is out of range (sphere 42): must be > 0
//! ```
//!
//! Numbers are read as `f64` and rounded to `f32`, as a scene file's
//! TOML numbers are, so a sphere written in a table and the same sphere
//! written as a `[[sphere]]` entry are the same bits.
//!
//! Speed: the rows go through one reused [`csv::ByteRecord`] and the
//! standard library's float parser, nothing is allocated per row. A
//! 2^20-row table of `x,y,z,radius,albedo,specular,shininess` (48 MiB)
//! loads in about 0.30 s in a release build on the project's two-core
//! machine (the ignored test `a_million_rows_load_in_well_under_a_second`,
//! `cargo test --release -p spherecast --lib table -- --ignored --nocapture`).

use std::fs::File;
use std::io::Read as _;
use std::path::Path;

use spherecast_core::{Field, Material, Rgb, Sphere, Vec3};

use crate::Error;
use crate::error::number;

/// Defaults for the columns a table lacks, from the `[[sphere_table]]`
/// entry.
///
/// Only the material has defaults: `x, y, z` and `radius` must be columns
/// of every table. A scene file's entry is checked on its own as it is
/// read (`sphere_table[0].albedo = -1: ...`); here, a default that breaks
/// MODEL.md's ranges is reported on the first row that uses it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TableDefaults {
    /// The albedo, specular proportion, shininess and colour of a sphere
    /// whose row does not give them.
    pub material: Material,
}

/// The columns a table may have, in the order of a sphere's values.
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

/// Where the colour channels start in [`COLUMNS`].
const RED: usize = 7;

/// Reads the sphere table at `path`: one sphere per row, numbered from
/// `first_index` (the index of the table's first sphere in its scene,
/// which error messages report).
///
/// The spheres come back in file order, each already checked with
/// [`Sphere::validate`]. A table with a header and no rows gives no
/// spheres; whether the scene as a whole has one is the scene's check.
///
/// # Errors
/// [`Error::Table`], one line naming the file and, where there is one, the
/// line, the column and the sphere's index: a file that cannot be opened
/// or read, an empty file, a header with an unknown, repeated or missing
/// column (or only some of `r, g, b`), a row with another number of
/// fields than the header, a value that is not a number or not finite (in
/// `f32`), and a sphere out of MODEL.md's ranges.
pub fn read_table(
    path: &Path,
    defaults: &TableDefaults,
    first_index: usize,
) -> Result<Vec<Sphere>, Error> {
    // The line a csv position is on, counted from its byte offset: the
    // csv reader's own line numbers are short by one for each CRLF line
    // and each blank line before the position (rust-csv issues 395, 208).
    let fail = |at: Option<&csv::Position>, message: String| Error::Table {
        path: path.to_owned(),
        line: at.map(|at| line_of(path, at.byte()).unwrap_or(at.line())),
        message,
    };
    let file =
        File::open(path).map_err(|e| fail(None, format!("cannot open the sphere table: {e}")))?;
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(true)
        .buffer_capacity(1 << 16)
        .from_reader(file);
    // The sphere index a csv error belongs to (the row being read).
    let csv_error = |e: csv::Error, index: usize| {
        let line = e.position().cloned();
        let message = match e.kind() {
            csv::ErrorKind::UnequalLengths {
                expected_len, len, ..
            } => format!(
                "the row has {len} field{}, the header {expected_len} (sphere {index})",
                if *len == 1 { "" } else { "s" }
            ),
            csv::ErrorKind::Io(io) => format!("cannot read the sphere table: {io}"),
            _ => crate::error::one_line(&e.to_string()),
        };
        fail(line.as_ref(), message)
    };

    let header = reader
        .byte_headers()
        .map_err(|e| csv_error(e, first_index))?;
    let header_at = header
        .position()
        .cloned()
        .unwrap_or_else(csv::Position::new);
    let at = columns(header).map_err(|message| fail(Some(&header_at), message))?;
    // The columns present as (place in COLUMNS, place in a row), in the
    // row's order, so that a row's first bad field is the one reported.
    let mut present: Vec<(usize, usize)> = at
        .iter()
        .enumerate()
        .filter_map(|(c, k)| k.map(|k| (c, k)))
        .collect();
    present.sort_unstable_by_key(|&(_, k)| k);

    let m = defaults.material;
    let mut base = [0.0f32; COLUMNS.len()];
    base[4..].copy_from_slice(&[
        m.albedo,
        m.specular,
        m.shininess,
        m.color.r,
        m.color.g,
        m.color.b,
    ]);

    let mut spheres = Vec::new();
    let mut record = csv::ByteRecord::new();
    loop {
        let index = first_index + spheres.len();
        if !reader
            .read_byte_record(&mut record)
            .map_err(|e| csv_error(e, index))?
        {
            break;
        }
        let line = record.position();
        let mut v = base;
        for &(c, k) in &present {
            // Trimmed here rather than by the reader, which would copy
            // every record to trim it.
            let text = record[k].trim_ascii();
            v[c] = parse(text).map_err(|why| {
                let text = String::from_utf8_lossy(text).escape_debug().to_string();
                fail(
                    line,
                    format!("column {}: {} (sphere {index})", COLUMNS[c], why.say(&text)),
                )
            })?;
        }
        let material = Material::glossy(v[4], v[5], v[6]).with_color(Rgb::new(v[7], v[8], v[9]));
        let sphere = Sphere::new(Vec3::new(v[0], v[1], v[2]), v[3], material);
        if let Err(error) = sphere.validate(index) {
            let c = culprit(&error, &v);
            let name = COLUMNS[c];
            let rule = if c >= RED {
                "must be in [0, 1]".to_owned()
            } else {
                field_of(c).rule().to_string()
            };
            let message = match at[c] {
                Some(k) => format!(
                    "column {name}: {} is out of range (sphere {index}): {rule}",
                    String::from_utf8_lossy(record[k].trim_ascii()).escape_debug()
                ),
                None => format!(
                    "{name} (the [[sphere_table]] default, the table has no such column): {} \
                     is out of range (sphere {index}): {rule}",
                    number(v[c])
                ),
            };
            return Err(fail(line, message));
        }
        spheres.push(sphere);
    }
    Ok(spheres)
}

/// The 1-based line of the record the csv reader placed at byte
/// `offset` of the file at `path`: one more than the line ends before
/// it, a line ending in `\n`, `\r\n` or a lone `\r` (the reader's
/// three). The reader's offset is where it began to read the record, so
/// before any blank lines it skipped: those are counted too, up to the
/// record's first byte. Read again from the start, which only an error
/// pays for; `None` if the file cannot be read.
fn line_of(path: &Path, offset: u64) -> Option<u64> {
    let mut file = std::io::BufReader::new(File::open(path).ok()?);
    let (mut at, mut ends, mut after_cr) = (0u64, 0u64, false);
    let mut chunk = [0u8; 1 << 16];
    loop {
        let n = file.read(&mut chunk).ok()?;
        if n == 0 {
            return Some(ends + 1);
        }
        for &b in &chunk[..n] {
            let end = b == b'\r' || b == b'\n';
            if at >= offset && !end {
                return Some(ends + 1);
            }
            // A `\r\n` ends its line at the `\r`.
            ends += u64::from(b == b'\r' || (b == b'\n' && !after_cr));
            after_cr = b == b'\r';
            at += 1;
        }
    }
}

/// Where each of [`COLUMNS`] is in a row, from the header; the message
/// says what is wrong with the header.
fn columns(header: &csv::ByteRecord) -> Result<[Option<usize>; COLUMNS.len()], String> {
    let required = "x, y, z and radius are required";
    if header.iter().all(|name| name.trim_ascii().is_empty()) {
        return Err(format!(
            "no header row: the first line must name the columns ({required})"
        ));
    }
    let mut at = [None::<usize>; COLUMNS.len()];
    for (k, name) in header.iter().enumerate() {
        // A spreadsheet's byte order mark before the first name.
        let name = if k == 0 {
            name.strip_prefix(b"\xef\xbb\xbf").unwrap_or(name)
        } else {
            name
        };
        let name = String::from_utf8_lossy(name);
        let name = name.trim();
        let Some(c) = COLUMNS.iter().position(|&c| c == name) else {
            return Err(format!(
                "column `{}` is unknown: the columns are {}",
                name.escape_debug(),
                COLUMNS.join(", ")
            ));
        };
        if at[c].replace(k).is_some() {
            return Err(format!("column {name} is given twice"));
        }
    }
    if let Some(c) = (0..REQUIRED).find(|&c| at[c].is_none()) {
        return Err(format!("column {} is missing: {required}", COLUMNS[c]));
    }
    let rgb = &at[RED..];
    if rgb.iter().any(Option::is_some)
        && let Some(c) = rgb.iter().position(Option::is_none)
    {
        return Err(format!(
            "column {} is missing: r, g and b come all three or none",
            COLUMNS[RED + c]
        ));
    }
    Ok(at)
}

/// Why a field is not a number a sphere can have.
enum NotANumber {
    Empty,
    Text,
    NotFinite,
    TooLarge,
}

impl NotANumber {
    /// The reason in words, with the field's text.
    fn say(&self, text: &str) -> String {
        match self {
            NotANumber::Empty => "the value is missing".to_owned(),
            NotANumber::Text => format!("`{text}` is not a number"),
            NotANumber::NotFinite => format!("`{text}` is not a finite number"),
            NotANumber::TooLarge => format!("`{text}` is too large for a 32-bit float"),
        }
    }
}

/// A field as a finite `f32` (read as `f64` and rounded, as the scene
/// file's TOML numbers are).
fn parse(text: &[u8]) -> Result<f32, NotANumber> {
    if text.is_empty() {
        return Err(NotANumber::Empty);
    }
    let x: f64 = std::str::from_utf8(text)
        .ok()
        .and_then(|t| t.parse().ok())
        .ok_or(NotANumber::Text)?;
    if !x.is_finite() {
        return Err(NotANumber::NotFinite);
    }
    let x = x as f32;
    if x.is_finite() {
        Ok(x)
    } else {
        Err(NotANumber::TooLarge)
    }
}

/// The kernel's field of a material column (`radius` .. `shininess`).
fn field_of(c: usize) -> Field {
    match c {
        3 => Field::Radius,
        4 => Field::Albedo,
        5 => Field::Specular,
        _ => Field::Shininess,
    }
}

/// The column of `values` that made [`Sphere::validate`] fail.
fn culprit(error: &spherecast_core::Error, values: &[f32; COLUMNS.len()]) -> usize {
    let field = match *error {
        spherecast_core::Error::OutOfRange { at, .. } | spherecast_core::Error::NotFinite(at) => {
            at.field
        }
        _ => Field::Color,
    };
    let first_bad = |range: std::ops::Range<usize>, ok: fn(f32) -> bool| {
        let start = range.start;
        range.clone().find(|&c| !ok(values[c])).unwrap_or(start)
    };
    match field {
        Field::Center => first_bad(0..3, f32::is_finite),
        Field::Radius => 3,
        Field::Albedo => 4,
        Field::Specular => 5,
        Field::Shininess => 6,
        _ => first_bad(RED..RED + 3, |x| (0.0..=1.0).contains(&x)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::fmt::Write as _;

    const DEFAULTS: TableDefaults = TableDefaults {
        material: Material::glossy(2.0, 0.25, 8.0),
    };

    /// `text` as `atoms.csv` in a new folder.
    fn table(text: &str) -> (tempfile::TempDir, std::path::PathBuf) {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("atoms.csv");
        std::fs::write(&path, text).unwrap();
        (dir, path)
    }

    fn read(text: &str, first_index: usize) -> Result<Vec<Sphere>, Error> {
        let (_dir, path) = table(text);
        read_table(&path, &DEFAULTS, first_index)
    }

    /// The error's message, with the folder taken off the path.
    fn error(text: &str, first_index: usize) -> String {
        let (dir, path) = table(text);
        let e = read_table(&path, &DEFAULTS, first_index).expect_err(text);
        let message = e.to_string();
        assert!(!message.contains('\n'), "{message}");
        let folder = format!("{}/", dir.path().display());
        message.replacen(&folder, "", 1)
    }

    #[test]
    fn columns_in_any_order_with_spaces_and_defaults() {
        let spheres = read(
            " radius , z,x,y,  specular\n8.0, 60 ,0,5, 0.5\n3,50,-12,-6e0,0\n",
            0,
        )
        .unwrap();
        let d = DEFAULTS.material;
        assert_eq!(
            spheres,
            [
                Sphere::new(
                    Vec3::new(0.0, 5.0, 60.0),
                    8.0,
                    Material::glossy(d.albedo, 0.5, d.shininess)
                ),
                Sphere::new(
                    Vec3::new(-12.0, -6.0, 50.0),
                    3.0,
                    Material::glossy(d.albedo, 0.0, d.shininess)
                ),
            ]
        );
    }

    #[test]
    fn every_column_is_read_and_colours_come_whole() {
        let spheres = read(
            "b,g,r,shininess,specular,albedo,radius,z,y,x\n0.3,0.2,0.1,40,1,0.7,2,3,4,5\n",
            0,
        )
        .unwrap();
        let m = Material::glossy(0.7, 1.0, 40.0).with_color(Rgb::new(0.1, 0.2, 0.3));
        assert_eq!(spheres, [Sphere::new(Vec3::new(5.0, 4.0, 3.0), 2.0, m)]);
        // The defaults' colour where the table has none.
        let tinted = TableDefaults {
            material: DEFAULTS.material.with_color(Rgb::new(1.0, 0.5, 0.0)),
        };
        let (_dir, path) = table("x,y,z,radius\n0,0,0,1\n");
        let s = read_table(&path, &tinted, 0).unwrap();
        assert_eq!(s[0].material, tinted.material);
    }

    #[test]
    fn numbers_round_as_the_scene_files_do() {
        // Just below the midpoint of 1 + 2^-23 and 1 + 2^-22: straight to
        // f32 it is the lower one, but through f64 (as TOML's numbers
        // go) it becomes the midpoint and rounds to the even upper one.
        let text = "1.0000001788139343261718749";
        let s = read(&format!("x,y,z,radius\n{text},0,0,1\n"), 0).unwrap();
        let via_f64 = text.parse::<f64>().unwrap() as f32;
        assert_eq!(via_f64, 1.0 + 2f32.powi(-22));
        assert_ne!(text.parse::<f32>().unwrap(), via_f64);
        assert_eq!(s[0].center.x.to_bits(), via_f64.to_bits());
        for text in ["0.1", "16777217", "1e-40", "-0"] {
            let s = read(&format!("x,y,z,radius\n{text},0,0,1\n"), 0).unwrap();
            let want = text.parse::<f64>().unwrap() as f32;
            assert_eq!(s[0].center.x.to_bits(), want.to_bits(), "{text}");
        }
    }

    #[test]
    fn a_header_only_table_has_no_spheres() {
        assert_eq!(read("x,y,z,radius\n", 0).unwrap(), []);
        // Blank lines are not rows.
        assert_eq!(read("x,y,z,radius\n\n1,2,3,4\n\n", 0).unwrap().len(), 1);
    }

    #[test]
    fn a_byte_order_mark_and_crlf_lines_are_fine() {
        let s = read("\u{feff}x,y,z,radius\r\n1,2,3,4\r\n", 0).unwrap();
        assert_eq!(s[0].center, Vec3::new(1.0, 2.0, 3.0));
    }

    #[test]
    fn lines_are_counted_across_crlf_blank_lines_and_quoted_line_ends() {
        // The csv reader's own line numbers were one short for each CRLF
        // line and each blank line before the row.
        let bad = "6,0,10,-3";
        for (text, line) in [
            (format!("x,y,z,radius\r\n0,0,10,5\r\n{bad}\r\n"), 3),
            (format!("x,y,z,radius\r\n0,0,10,5\r\n\r\n{bad}\r\n"), 4),
            (format!("x,y,z,radius\n0,0,10,5\n\n\n{bad}\n"), 5),
            (format!("x,y,z,radius\n\n0,0,10,5\n{bad}"), 4),
            (format!("\n\nx,y,z,radius\n{bad}\n"), 4),
            (format!("x,y,z,radius\r0,0,10,5\r\r{bad}\r"), 4),
            (format!("x,y,z,radius\n0,0,10,\"5\n\"\n{bad}\n"), 4),
        ] {
            let message = error(&text, 0);
            assert!(
                message.starts_with(&format!("atoms.csv:{line}: column radius: -3")),
                "{text:?}: {message}"
            );
        }
        let text = "\r\n\r\nx,y,z,radius,spin\r\n1,2,3,4,5\r\n";
        assert!(error(text, 0).starts_with("atoms.csv:3: column `spin`"));
    }

    #[test]
    fn bad_headers_are_one_line_naming_the_column() {
        let cases = [
            (
                "x,y,radius\n1,2,3\n",
                "atoms.csv:1: column z is missing: x, y, z and radius are required",
            ),
            (
                "",
                "atoms.csv:1: no header row: the first line must name the columns (x, y, z and radius are required)",
            ),
            (
                "x,y,z,radius,spin\n1,2,3,4,5\n",
                "atoms.csv:1: column `spin` is unknown: the columns are x, y, z, radius, albedo, specular, shininess, r, g, b",
            ),
            (
                "x,y,z,radius,X\n1,2,3,4,5\n",
                "atoms.csv:1: column `X` is unknown",
            ),
            (
                "x,y,z,radius,x\n1,2,3,4,5\n",
                "atoms.csv:1: column x is given twice",
            ),
            (
                "x,y,z,radius,r,b\n1,2,3,4,5,6\n",
                "atoms.csv:1: column g is missing: r, g and b come all three or none",
            ),
            (
                "x,y,z,radius,\n1,2,3,4,5\n",
                "atoms.csv:1: column `` is unknown",
            ),
            (
                "x,y,z,radius,\"a\tb\"\n1,2,3,4,5\n",
                "atoms.csv:1: column `a\\tb` is unknown",
            ),
        ];
        for (text, want) in cases {
            let got = error(text, 0);
            assert!(got.starts_with(want), "{text:?}:\n got {got}\nwant {want}");
        }
    }

    #[test]
    fn bad_rows_name_the_line_column_and_sphere() {
        let cases = [
            (
                "x,y,z,radius\n1,2,3,4\n0,0,9,-1\n",
                "atoms.csv:3: column radius: -1 is out of range (sphere 41): must be > 0",
            ),
            (
                "x,y,z,radius\n1,2,3,4\n1,2,oops,4\n",
                "atoms.csv:3: column z: `oops` is not a number (sphere 41)",
            ),
            (
                "x,y,z,radius\n1,2,3,NaN\n",
                "atoms.csv:2: column radius: `NaN` is not a finite number (sphere 40)",
            ),
            (
                "x,y,z,radius\n1,2,-inf,1\n",
                "atoms.csv:2: column z: `-inf` is not a finite number (sphere 40)",
            ),
            (
                "x,y,z,radius\n1,2,1e39,1\n",
                "atoms.csv:2: column z: `1e39` is too large for a 32-bit float (sphere 40)",
            ),
            (
                "x,y,z,radius\n1,2, ,1\n",
                "atoms.csv:2: column z: the value is missing (sphere 40)",
            ),
            (
                "x,y,z,radius\n1,2,3,4\n1,2,3\n",
                "atoms.csv:3: the row has 3 fields, the header 4 (sphere 41)",
            ),
            (
                "x,y,z,radius\n1,2,3,4,5\n",
                "atoms.csv:2: the row has 5 fields, the header 4 (sphere 40)",
            ),
            (
                "x,y,z,radius,specular\n1,2,3,4,1.5\n",
                "atoms.csv:2: column specular: 1.5 is out of range (sphere 40): must be in [0, 1]",
            ),
            (
                "x,y,z,radius,albedo\n1,2,3,4,-0.0001\n",
                "atoms.csv:2: column albedo: -0.0001 is out of range (sphere 40): must be in [0, 1e30]",
            ),
            (
                "x,y,z,radius,shininess\n1,2,3,4,-2\n",
                "atoms.csv:2: column shininess: -2 is out of range (sphere 40): must be >= 0",
            ),
            (
                "x,y,z,radius,r,g,b\n1,2,3,4,0.5,1.25,0\n",
                "atoms.csv:2: column g: 1.25 is out of range (sphere 40): must be in [0, 1]",
            ),
            (
                "z,y,x,radius\n\n1,2,3,4\n1,2,3,0\n",
                "atoms.csv:4: column radius: 0 is out of range (sphere 41): must be > 0",
            ),
        ];
        for (text, want) in cases {
            let got = error(text, 40);
            assert_eq!(got, want, "{text:?}");
        }
    }

    #[test]
    fn the_first_bad_field_of_a_row_is_reported() {
        let got = error("radius,x,y,z\n-1,1,2,oops\n", 0);
        // `oops` is not a number before the radius's range is checked.
        assert_eq!(
            got,
            "atoms.csv:2: column z: `oops` is not a number (sphere 0)"
        );
    }

    #[test]
    fn a_bad_default_is_named_as_the_default() {
        let bad = TableDefaults {
            material: Material::glossy(1.0, 2.0, 1.0),
        };
        let (dir, path) = table("x,y,z,radius\n1,2,3,4\n");
        let got = read_table(&path, &bad, 7).unwrap_err().to_string();
        let got = got.replacen(&format!("{}/", dir.path().display()), "", 1);
        assert_eq!(
            got,
            "atoms.csv:2: specular (the [[sphere_table]] default, the table has no such column): \
             2 is out of range (sphere 7): must be in [0, 1]"
        );
        // A default the table overrides is never used.
        let (_dir, path) = table("x,y,z,radius,specular\n1,2,3,4,0\n");
        assert!(read_table(&path, &bad, 7).is_ok());
    }

    #[test]
    fn a_missing_file_is_one_line() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("none.csv");
        let e = read_table(&path, &DEFAULTS, 0).unwrap_err();
        let message = e.to_string();
        assert!(
            message.starts_with(&format!(
                "{}: cannot open the sphere table: ",
                path.display()
            )),
            "{message}"
        );
        assert!(!message.contains('\n'), "{message}");
        assert!(matches!(e, Error::Table { line: None, .. }), "{e:?}");
    }

    /// `rows` rows of x,y,z,radius,albedo,specular,shininess, written
    /// as a generator would.
    fn big_table(rows: usize) -> String {
        let mut text = String::with_capacity(rows * 48 + 64);
        text.push_str("x,y,z,radius,albedo,specular,shininess\n");
        for k in 0..rows {
            let _ = writeln!(
                text,
                "{:.4},{:.4},{:.4},{:.5},1.0,{:.3},{}",
                (k % 1024) as f32 * 0.37 - 190.0,
                (k / 1024) as f32 * 0.41 - 210.0,
                200.0 + (k % 17) as f32 * 1.25,
                0.05 + (k % 7) as f32 * 0.01,
                (k % 5) as f32 * 0.2,
                k % 50,
            );
        }
        text
    }

    #[test]
    fn many_rows_come_back_in_order_and_numbered() {
        let rows = 1 << 12;
        let spheres = read(&big_table(rows), 3).unwrap();
        assert_eq!(spheres.len(), rows);
        for (k, s) in spheres.iter().enumerate() {
            let x: f32 = format!("{:.4}", (k % 1024) as f32 * 0.37 - 190.0)
                .parse()
                .unwrap();
            assert_eq!(s.center.x, x, "row {k}");
            assert_eq!(s.material.shininess, (k % 50) as f32, "row {k}");
        }
        // The last row's sphere index is first_index + rows - 1.
        let mut text = big_table(rows);
        text.push_str("0,0,0,-1,1,0,0\n");
        let got = error(&text, 3);
        assert!(
            got.starts_with(&format!("atoms.csv:{}: column radius: -1 ", rows + 2)),
            "{got}"
        );
        assert!(got.contains(&format!("(sphere {})", rows + 3)), "{got}");
    }
}
