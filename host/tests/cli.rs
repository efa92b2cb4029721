//! The `spherecast` binary, run for real: every bad input of issue 3's
//! list gets exit status 2, one line on stderr naming what to fix, no
//! panic and no file left behind; and the happy paths produce the images
//! MODEL.md describes.
//!
//! These tests live in the host package (not the root `tests/`) because
//! Cargo builds a package's binary for, and tells `CARGO_BIN_EXE_*` to,
//! that package's own integration tests only.

use std::collections::BTreeSet;
use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

use tempfile::TempDir;

mod common;

use common::{fails, listing, spherecast, succeeds, with_stdin};

/// A small valid scene: header tables, then `spheres` (TOML text).
fn scene_text(image: &str, camera: &str, light: &str, spheres: &str) -> String {
    format!("[image]\n{image}\n\n[camera]\n{camera}\n\n[light]\n{light}\n\n{spheres}")
}

const IMAGE: &str = "width = 40\nheight = 30";
const CAMERA: &str = "eye = [0.0, 0.0, -20.0]\nfocal_length = 30.0";
const LIGHT: &str = "direction = [1.0, -5.0, -2.0]";

/// Three spheres, so that an error in the last one shows its index is 2.
fn spheres(last: &str) -> String {
    format!(
        "[[sphere]]\ncenter = [-10.0, 0.0, 40.0]\nradius = 5.0\nalbedo = 1.0\n\n\
         [[sphere]]\ncenter = [10.0, 0.0, 40.0]\nradius = 5.0\nalbedo = 1.0\nspecular = 0.5\n\n\
         [[sphere]]\n{last}\n"
    )
}

const GOOD_SPHERE: &str = "center = [0.0, 5.0, 60.0]\nradius = 8.0\nalbedo = 2.0";

fn good_scene() -> String {
    scene_text(IMAGE, CAMERA, LIGHT, &spheres(GOOD_SPHERE))
}

/// A temporary directory holding `scene.toml` with `text`.
fn dir_with_scene(text: &str) -> TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("scene.toml"), text).unwrap();
    dir
}

/// Renders `text` as a scene and expects failure with `needles`.
fn bad_scene(text: &str, needles: &[&str]) -> String {
    let dir = dir_with_scene(text);
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png"],
        needles,
    )
}

fn decode_png(path: &Path) -> (u32, u32, png::BitDepth, Vec<u8>) {
    decode_png_of(path, png::ColorType::Grayscale)
}

fn decode_png_of(path: &Path, colour: png::ColorType) -> (u32, u32, png::BitDepth, Vec<u8>) {
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, colour);
    buf.truncate(info.buffer_size());
    (info.width, info.height, info.bit_depth, buf)
}

/// Parses a grayscale little-endian PFM into (width, height, rows top
/// first), checking the header as the format defines it.
fn decode_pfm(path: &Path) -> (usize, usize, Vec<f32>) {
    let bytes = fs::read(path).unwrap();
    let mut fields = Vec::new();
    let mut at = 0;
    // Three whitespace-terminated header fields: "Pf", "W H" and the scale.
    while fields.len() < 4 {
        let start = at;
        while !bytes[at].is_ascii_whitespace() {
            at += 1;
        }
        fields.push(String::from_utf8(bytes[start..at].to_vec()).unwrap());
        at += 1;
    }
    assert_eq!(fields[0], "Pf", "grayscale PFM");
    let (w, h): (usize, usize) = (fields[1].parse().unwrap(), fields[2].parse().unwrap());
    let scale: f32 = fields[3].parse().unwrap();
    assert!(scale < 0.0, "negative scale means little-endian");
    let data = &bytes[at..];
    assert_eq!(data.len(), w * h * 4);
    let file_rows: Vec<f32> = data
        .chunks_exact(4)
        .map(|c| f32::from_le_bytes(c.try_into().unwrap()))
        .collect();
    // File rows go bottom to top; return them top first.
    let top_first = file_rows.chunks_exact(w).rev().flatten().copied().collect();
    (w, h, top_first)
}

// ---------------------------------------------------------------- inputs

#[test]
fn missing_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    fails(
        dir.path(),
        &["render", "nothere.toml", "-o", "out.png"],
        &["cannot read scene file", "nothere.toml"],
    );
}

#[test]
fn unreadable_scene_file() {
    let dir = tempfile::tempdir().unwrap();
    // A directory cannot be read as a file, whoever runs the test.
    fs::create_dir(dir.path().join("adir.toml")).unwrap();
    fails(
        dir.path(),
        &["render", "adir.toml", "-o", "out.png"],
        &["cannot read scene file", "adir.toml"],
    );
    // Bytes that are not text.
    fs::write(dir.path().join("binary.toml"), [0xff, 0xfe, 0x00, 0x80]).unwrap();
    fails(
        dir.path(),
        &["render", "binary.toml", "-o", "out.png"],
        &["cannot read scene file", "binary.toml", "UTF-8"],
    );
    // No read permission stops everyone but a privileged user.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let locked = dir.path().join("locked.toml");
        fs::write(&locked, good_scene()).unwrap();
        fs::set_permissions(&locked, fs::Permissions::from_mode(0o000)).unwrap();
        if fs::read(&locked).is_err() {
            fails(
                dir.path(),
                &["render", "locked.toml", "-o", "out.png"],
                &["cannot read scene file", "locked.toml", "denied"],
            );
        }
        fs::set_permissions(&locked, fs::Permissions::from_mode(0o644)).unwrap();
    }
}

#[test]
fn invalid_toml_gives_line_and_column() {
    // Line 5 (the camera's eye): the value with no comma before it starts
    // at column 18.
    let text = "[image]\nwidth = 40\nheight = 30\n[camera]\neye = [0.0, 0.0, -20.0 1.0]\n";
    bad_scene(text, &["scene.toml", "line 5, column 18"]);
    // An unterminated table header on line 1.
    bad_scene("[image\nwidth = 4\n", &["line 1, column"]);
    // A string that never ends.
    bad_scene("[image]\nwidth = \"40\n", &["line 2, column"]);
}

#[test]
fn unknown_keys_are_errors() {
    bad_scene(
        &format!("{}\n[extra]\n", good_scene()),
        &["unknown field `extra`", "line "],
    );
    bad_scene(
        &scene_text(
            "width = 40\nheight = 30\nambiant = 0.9",
            CAMERA,
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["image.ambiant", "unknown field `ambiant`"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            CAMERA,
            LIGHT,
            &spheres(&format!("{GOOD_SPHERE}\nradiuss = 3.0")),
        ),
        &["sphere[2].radiuss", "unknown field `radiuss`", "line 27"],
    );
}

#[test]
fn missing_required_fields() {
    bad_scene(
        &scene_text("height = 30", CAMERA, LIGHT, &spheres(GOOD_SPHERE)),
        &["image", "missing field `width`"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            "eye = [0.0, 0.0, -20.0]",
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["camera", "missing field `focal_length`"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            CAMERA,
            LIGHT,
            &spheres("center = [0.0, 5.0, 60.0]\nalbedo = 2.0"),
        ),
        &["sphere[2]", "missing field `radius`"],
    );
    // A whole table.
    bad_scene(
        &format!(
            "[image]\n{IMAGE}\n[camera]\n{CAMERA}\n{}",
            spheres(GOOD_SPHERE)
        ),
        &["missing field `light`"],
    );
    // No sphere at all is the kernel's rule, stated as such.
    bad_scene(
        &scene_text(IMAGE, CAMERA, LIGHT, ""),
        &["scene.toml", "no sphere", "at least one"],
    );
}

#[test]
fn wrong_types_name_the_field() {
    bad_scene(
        &scene_text(
            IMAGE,
            CAMERA,
            LIGHT,
            &spheres("center = [0.0, 5.0, 60.0]\nradius = \"big\"\nalbedo = 2.0"),
        ),
        &[
            "sphere[2].radius: must be a number, not the string \"big\"",
            "line 25",
        ],
    );
    bad_scene(
        &scene_text(
            "width = 40.5\nheight = 30",
            CAMERA,
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &[
            "image.width: must be an integer, not 40.5",
            "line 2, column 9",
        ],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            "eye = [0.0, -20.0]\nfocal_length = 30.0",
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["camera.eye: must be an array of 3 numbers, not 2 values"],
    );
    bad_scene(
        &scene_text(IMAGE, CAMERA, "direction = 5.0", &spheres(GOOD_SPHERE)),
        &["light.direction: must be an array of 3 numbers, not 5"],
    );
    bad_scene(
        &format!(
            "image = 3\n[camera]\n{CAMERA}\n[light]\n{LIGHT}\n{}",
            spheres(GOOD_SPHERE)
        ),
        &["image: must be a table, not 3"],
    );
}

#[test]
fn arrays_of_more_than_three_numbers_are_refused() {
    // serde's arrays read the first three values and dropped the rest:
    // these all rendered, the extra numbers ignored.
    bad_scene(
        &scene_text(
            IMAGE,
            CAMERA,
            LIGHT,
            &spheres(&format!("{GOOD_SPHERE}\ncolor = [0.5, 0.2, 0.1, 9.0]")),
        ),
        &["sphere[2].color: must be an array of 3 numbers, not 4 values"],
    );
    bad_scene(
        &scene_text(
            &format!("{IMAGE}\nbackground = [0.1, 0.2, 0.3, 0.4, 0.5]"),
            CAMERA,
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["image.background: must be an array of 3 numbers, not 5 values"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            CAMERA,
            "direction = [1.0, -5.0, -2.0, 0.0]",
            &spheres(GOOD_SPHERE),
        ),
        &["light.direction: must be an array of 3 numbers, not 4 values"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            "eye = [0.0]\nfocal_length = 30.0",
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["camera.eye: must be an array of 3 numbers, not 1 value"],
    );
    bad_scene(
        &format!(
            "{}[camera_path]\n[[camera_path.key]]\ntime = 0.0\neye = [0.0, 0.0, -20.0, 1.0]\n",
            good_scene()
        ),
        &["camera_path.key[0].eye: must be an array of 3 numbers, not 4 values"],
    );
}

#[test]
fn type_errors_use_no_rust_words_and_duplicate_keys_are_named() {
    for message in [
        bad_scene(
            &scene_text(
                "width = 99999999999999999999\nheight = 30",
                CAMERA,
                LIGHT,
                &spheres(GOOD_SPHERE),
            ),
            &["image.width: must be an integer: 99999999999999999999 is too large"],
        ),
        bad_scene(
            &scene_text(
                &format!("{IMAGE}\nambient = true"),
                CAMERA,
                LIGHT,
                &spheres(GOOD_SPHERE),
            ),
            &["image.ambient: must be a number, not true"],
        ),
        bad_scene(
            &scene_text(
                IMAGE,
                "eye = [0.0, \"a\", 1.0]\nfocal_length = 30.0",
                LIGHT,
                &spheres(GOOD_SPHERE),
            ),
            &["camera.eye[1]: must be a number, not the string \"a\""],
        ),
    ] {
        for rust in ["expected", "f64", "i64", "i128", "struct", "invalid type"] {
            assert!(!message.contains(rust), "{rust} in {message}");
        }
    }
    bad_scene(
        &scene_text(
            &format!("{IMAGE}\nwidth = 41"),
            CAMERA,
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["line 4, column 1: duplicate key `width`"],
    );
    bad_scene(
        &format!("{}\n[light]\n{LIGHT}\n", good_scene()),
        &["duplicate key `light`"],
    );
}

#[test]
fn non_finite_numbers_name_the_field() {
    for (value, needle) in [
        ("nan", "sphere[2].albedo"),
        ("inf", "sphere[2].albedo"),
        ("-inf", "sphere[2].albedo"),
    ] {
        let sphere = format!("center = [0.0, 5.0, 60.0]\nradius = 8.0\nalbedo = {value}");
        bad_scene(
            &scene_text(IMAGE, CAMERA, LIGHT, &spheres(&sphere)),
            &[needle, "must be a finite number"],
        );
    }
    bad_scene(
        &scene_text(
            IMAGE,
            "eye = [0.0, nan, -20.0]\nfocal_length = 30.0",
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["camera.eye", "must be a finite number"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            CAMERA,
            "direction = [1.0, inf, 0.0]",
            &spheres(GOOD_SPHERE),
        ),
        &["light.direction", "must be a finite number"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            &format!("{CAMERA}\npan = inf"),
            LIGHT,
            &spheres(GOOD_SPHERE),
        ),
        &["camera.pan", "must be a finite number"],
    );
    bad_scene(
        &scene_text(
            IMAGE,
            CAMERA,
            LIGHT,
            &spheres("center = [0.0, nan, 60.0]\nradius = 8.0\nalbedo = 1.0"),
        ),
        &["sphere[2].center", "must be a finite number"],
    );
}

#[test]
fn every_range_rule_names_the_field_and_the_sphere() {
    // (image, camera, light, last sphere, expected message parts)
    let image = |extra: &str| format!("width = 40\nheight = 30\n{extra}");
    let cases: Vec<(String, String, String, String, Vec<&str>)> = vec![
        (
            "width = 0\nheight = 30".into(),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["image.width = 0", "1..=16384"],
        ),
        (
            "width = 16385\nheight = 30".into(),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["image.width = 16385", "1..=16384"],
        ),
        (
            "width = -3\nheight = 30".into(),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["image.width = -3", "1..=16384"],
        ),
        (
            "width = 40\nheight = 0".into(),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["image.height = 0", "1..=16384"],
        ),
        (
            "width = 40\nheight = 99999999999".into(),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["image.height = 99999999999:", "1..=16384"],
        ),
        (
            image("ambient = -0.5"),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["image.ambient = -0.5"],
        ),
        (
            image("surface_ambient = 1.5"),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["image.surface_ambient = 1.5", "[0, 1]"],
        ),
        (
            image("surface_ambient = -0.1"),
            CAMERA.into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            // As written, not as the f64 of the f32 (-0.10000000149011612).
            vec!["image.surface_ambient = -0.1:", "[0, 1]"],
        ),
        (
            IMAGE.into(),
            "eye = [0.0, 0.0, -20.0]\nfocal_length = 0.0".into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["camera.focal_length = 0", "> 0"],
        ),
        (
            IMAGE.into(),
            "eye = [0.0, 0.0, -20.0]\nfocal_length = -4.0".into(),
            LIGHT.into(),
            GOOD_SPHERE.into(),
            vec!["camera.focal_length = -4", "> 0"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            "direction = [0.0, 0.0, 0.0]".into(),
            GOOD_SPHERE.into(),
            vec!["light.direction", "non-zero"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            LIGHT.into(),
            "center = [0.0, 5.0, 60.0]\nradius = -1.0\nalbedo = 2.0".into(),
            vec!["sphere[2].radius = -1", "> 0"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            LIGHT.into(),
            "center = [0.0, 5.0, 60.0]\nradius = 0.0\nalbedo = 2.0".into(),
            vec!["sphere[2].radius = 0", "> 0"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            LIGHT.into(),
            "center = [0.0, 5.0, 60.0]\nradius = 8.0\nalbedo = -2.0".into(),
            vec!["sphere[2].albedo = -2"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            LIGHT.into(),
            "center = [0.0, 5.0, 60.0]\nradius = 8.0\nalbedo = 1e31".into(),
            // Not thirty-two digits.
            vec!["sphere[2].albedo = 1e31:", "[0, 1e30]"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            LIGHT.into(),
            format!("{GOOD_SPHERE}\nspecular = 1.5"),
            vec!["sphere[2].specular = 1.5", "[0, 1]"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            LIGHT.into(),
            format!("{GOOD_SPHERE}\nspecular = -0.25"),
            vec!["sphere[2].specular = -0.25", "[0, 1]"],
        ),
        (
            IMAGE.into(),
            CAMERA.into(),
            LIGHT.into(),
            format!("{GOOD_SPHERE}\nshininess = -1.0"),
            vec!["sphere[2].shininess = -1", ">= 0"],
        ),
    ];
    for (image, camera, light, sphere, needles) in cases {
        let mut needles = needles;
        needles.push("scene.toml: ");
        bad_scene(
            &scene_text(&image, &camera, &light, &spheres(&sphere)),
            &needles,
        );
    }
}

/// A scene of `rows` spheres in a CSV table, in `dir`: a grid of small
/// spheres, in front of the camera, `x,y,z,radius` only.
fn table_scene(dir: &Path, rows: usize, image: &str) {
    let mut csv = String::from("x,y,z,radius\n");
    for i in 0..rows {
        let (x, y) = ((i % 64) as f32 - 32.0, (i / 64 % 64) as f32 - 32.0);
        csv.push_str(&format!("{x},{y},{},0.4\n", 80.0 + (i / 4096) as f32));
    }
    fs::write(dir.join("spheres.csv"), csv).unwrap();
    let table = "[[sphere_table]]\npath = \"spheres.csv\"\nspecular = 0.3\n";
    let camera = "eye = [0.0, 0.0, -20.0]\nfocal_length = 60.0";
    fs::write(
        dir.join("scene.toml"),
        scene_text(image, camera, LIGHT, table),
    )
    .unwrap();
}

#[test]
#[ignore = "writes and reads a table of 2^22 + 1 rows (about 60 MB); run with --ignored"]
fn too_many_spheres_states_the_limit() {
    let dir = tempfile::tempdir().unwrap();
    table_scene(
        dir.path(),
        spherecast::MAX_SPHERES + 1,
        "width = 8\nheight = 8",
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png"],
        &["too many spheres", "4194304"],
    );
}

#[test]
#[ignore = "renders 2^22 spheres from a 60 MB table; run with --ignored"]
fn the_capacity_itself_is_accepted() {
    let dir = tempfile::tempdir().unwrap();
    table_scene(dir.path(), spherecast::MAX_SPHERES, "width = 8\nheight = 8");
    succeeds(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert!(dir.path().join("out.png").is_file());
}

#[test]
fn a_sphere_table_renders_as_its_inline_twin() {
    // 5000 spheres from a table (beyond the inline frame's 1024: the
    // large scenes' frame) against the same spheres as [[sphere]] entries.
    let dir = tempfile::tempdir().unwrap();
    let image = "width = 48\nheight = 40";
    table_scene(dir.path(), 5000, image);
    let csv = fs::read_to_string(dir.path().join("spheres.csv")).unwrap();
    let inline: String = csv
        .lines()
        .skip(1)
        .map(|row| {
            let v: Vec<&str> = row.split(',').collect();
            format!(
                "[[sphere]]\ncenter = [{}, {}, {}]\nradius = {}\nalbedo = 1.0\nspecular = 0.3\n",
                v[0], v[1], v[2], v[3]
            )
        })
        .collect();
    let camera = "eye = [0.0, 0.0, -20.0]\nfocal_length = 60.0";
    fs::write(
        dir.path().join("inline.toml"),
        scene_text(image, camera, LIGHT, &inline),
    )
    .unwrap();
    for (scene, out) in [("scene.toml", "table.pfm"), ("inline.toml", "inline.pfm")] {
        succeeds(dir.path(), &["render", scene, "-o", out]);
    }
    let table = fs::read(dir.path().join("table.pfm")).unwrap();
    assert_eq!(table, fs::read(dir.path().join("inline.pfm")).unwrap());
    // Not a blank picture: many levels.
    let mut levels: Vec<&[u8]> = table[table.len() - 48 * 40 * 4..].chunks(4).collect();
    levels.sort();
    levels.dedup();
    assert!(levels.len() > 20, "{} levels", levels.len());
}

#[test]
fn bad_tables_name_the_file_line_and_column() {
    let cases: [(&str, &[&str]); 6] = [
        ("x,y,radius\n0,0,1\n", &["spheres.csv", "z"]),
        (
            "x,y,z,radius\n0,0,80,1\n0,zero,80,1\n",
            &["spheres.csv:3", "column y", "sphere 1"],
        ),
        (
            "x,y,z,radius\n0,0,80,NaN\n",
            &["spheres.csv:2", "radius", "sphere 0"],
        ),
        (
            "x,y,z,radius\n0,0,80,-1\n",
            &["spheres.csv:2", "radius", "sphere 0"],
        ),
        (
            "x,y,z,radius,albedo\n0,0,80,1,-0.5\n",
            &["spheres.csv:2", "albedo", "sphere 0"],
        ),
        ("x,y,z,radius\n0,0,80\n", &["spheres.csv:2"]),
    ];
    for (csv, needles) in cases {
        let dir = tempfile::tempdir().unwrap();
        table_scene(dir.path(), 1, IMAGE);
        fs::write(dir.path().join("spheres.csv"), csv).unwrap();
        fails(
            dir.path(),
            &["render", "scene.toml", "-o", "out.png"],
            needles,
        );
        assert!(!dir.path().join("out.png").exists());
    }
    // A missing table is named too.
    let dir = tempfile::tempdir().unwrap();
    table_scene(dir.path(), 1, IMAGE);
    fs::remove_file(dir.path().join("spheres.csv")).unwrap();
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png"],
        &["spheres.csv"],
    );
}

#[test]
fn molecules_render_framed_and_fit_frames_any_scene() {
    let dir = tempfile::tempdir().unwrap();
    // Water and methane, in XYZ.
    let xyz = "8\nwater and methane\nO 0.0 0.0 0.0\nH 0.96 0.0 0.0\nH -0.24 0.93 0.0\n\
               C 4.0 0.0 0.0\nH 4.63 0.63 0.63\nH 3.37 -0.63 0.63\nH 3.37 0.63 -0.63\nH 4.63 -0.63 -0.63\n";
    fs::write(dir.path().join("m.xyz"), xyz).unwrap();
    // A file on which the PDB parser panics (pdbtbx 0.12 `expect`s a
    // residue name): one line, exit 2, no file.
    let blank_residue =
        "ATOM      1  N       A   1      11.104   6.134  -6.504  1.00  0.00           N\n";
    fs::write(dir.path().join("bad.pdb"), blank_residue).unwrap();
    fails(
        dir.path(),
        &["render", "bad.pdb", "-o", "bad.png"],
        &["bad.pdb: not a structure pdbtbx can read (it gave up: "],
    );
    // A cut one (it panicked too, before the line check): the line named.
    fs::write(dir.path().join("cut.pdb"), "garbage\nATOM  xx\n").unwrap();
    fails(
        dir.path(),
        &["render", "cut.pdb", "-o", "cut.png"],
        &["cut.pdb: line 2: Line too short: the ATOM record ends at column 8"],
    );
    succeeds(dir.path(), &["render", "m.xyz", "-o", "m.png"]);
    let (w, h, _, pixels) = decode_png_of(&dir.path().join("m.png"), png::ColorType::Rgb);
    assert_eq!((w, h), (1024, 1024));
    // Colour (CPK: red oxygen, white hydrogen), and nothing touches the
    // border: the camera frames the whole structure.
    let px = |x: usize, y: usize| &pixels[(y * 1024 + x) * 3..][..3];
    let border = (0..1024).flat_map(|i| [(i, 0), (i, 1023), (0, i), (1023, i)]);
    let bg = px(0, 0).to_vec();
    assert!(border.into_iter().all(|(x, y)| px(x, y) == &bg[..]));
    assert!((0..1024 * 1024).any(|k| {
        let p = &pixels[k * 3..][..3];
        p[0] > p[1] + 40 && p[0] > p[2] + 40
    }));

    // --fit: a scene whose spheres spill over the image is pulled back
    // until they are inside: at most their tangent points lie in the
    // border pixels.
    let spill = scene_text(
        "width = 40\nheight = 30",
        "eye = [0.0, 0.0, -10.0]\nfocal_length = 30.0",
        LIGHT,
        "[[sphere]]\ncenter = [-16.0, 0.0, 20.0]\nradius = 6.0\nalbedo = 1.0\n\n\
         [[sphere]]\ncenter = [18.0, 6.0, 25.0]\nradius = 6.0\nalbedo = 1.0\n",
    );
    fs::write(dir.path().join("spill.toml"), spill).unwrap();
    for (args, spills) in [
        (&["-o", "a.pfm"][..], true),
        (&["-o", "b.pfm", "--fit"][..], false),
    ] {
        let mut all = vec!["render", "spill.toml"];
        all.extend_from_slice(args);
        succeeds(dir.path(), &all);
        let pfm = fs::read(dir.path().join(args[1])).unwrap();
        let values: Vec<f32> = pfm[pfm.len() - 40 * 30 * 4..]
            .chunks(4)
            .map(|b| f32::from_le_bytes([b[0], b[1], b[2], b[3]]))
            .collect();
        let edge = (0..40)
            .flat_map(|x| [x, 29 * 40 + x])
            .chain((0..30).flat_map(|y| [y * 40, y * 40 + 39]));
        let bg = 0.9;
        // Tangent to an edge, a silhouette still covers the centres of a
        // few border pixels; spilling over, many.
        let on_edge = edge.into_iter().filter(|&k| values[k] != bg).count();
        assert_eq!(
            on_edge > 10,
            spills,
            "{args:?}: {on_edge} border pixels covered"
        );
        assert!(values.iter().any(|&v| v != bg), "{args:?}: no sphere");
    }
}

#[test]
fn bench_prints_the_prepare_time() {
    let dir = tempfile::tempdir().unwrap();
    table_scene(dir.path(), 3000, "width = 64\nheight = 48");
    let run = succeeds(
        dir.path(),
        &["bench", "scene.toml", "--repeat", "2", "--threads", "1"],
    );
    let last = run.stdout.lines().last().unwrap().to_owned();
    assert!(last.contains("spheres=3000"), "{last}");
    let prepare = last
        .split("; prepare ")
        .nth(1)
        .unwrap_or_else(|| panic!("{last}"));
    let ms: f64 = prepare.split(" ms").next().unwrap().parse().unwrap();
    assert!(ms > 0.0 && prepare.ends_with(']'), "{last}");
}

/// The passes `bench --passes` names for the scene in `dir` on
/// `threads`, each checked to come with a time, and the summary checked
/// to stay the last line.
fn bench_pass_names(dir: &Path, threads: &str) -> Vec<String> {
    let args = [
        "bench",
        "scene.toml",
        "--repeat",
        "1",
        "--threads",
        threads,
        "--passes",
    ];
    let run = succeeds(dir, &args);
    let line = run
        .stdout
        .lines()
        .find_map(|l| l.strip_prefix("prepare passes: "))
        .unwrap_or_else(|| panic!("{}", run.stdout));
    let names = line
        .split(", ")
        .map(|each| {
            let (name, ms) = each.rsplit_once(' ').unwrap().0.rsplit_once(' ').unwrap();
            assert!(ms.parse::<f64>().unwrap() >= 0.0, "{line}");
            name.to_owned()
        })
        .collect();
    let last = run.stdout.lines().last().unwrap();
    assert!(last.starts_with("spherecast simd"), "{last}");
    names
}

#[test]
fn bench_passes_times_each_pass_of_a_large_prepare() {
    let dir = tempfile::tempdir().unwrap();
    table_scene(dir.path(), 3000, "width = 64\nheight = 48");
    // Every pass once, in the order they run.
    let expected: Vec<&str> = spherecast_core::Pass::ALL
        .iter()
        .filter(|&&p| p != spherecast_core::Pass::Overlapped)
        .map(|p| p.name())
        .collect();
    for threads in ["1", "2"] {
        assert_eq!(bench_pass_names(dir.path(), threads), expected, "{threads}");
    }
    // From 16,384 spheres on two threads, the two structures' sorts,
    // counts and lists overlap, one on each thread.
    let dir = tempfile::tempdir().unwrap();
    table_scene(dir.path(), 20_000, "width = 64\nheight = 48");
    let overlapped = [
        "validate",
        "curve order",
        "spheres",
        "tile boxes",
        "light discs",
        "overlapped lists",
    ];
    assert_eq!(bench_pass_names(dir.path(), "2"), overlapped);
    // A small scene is prepared inline: no passes to report.
    let small = dir_with_scene(&good_scene());
    let run = succeeds(
        small.path(),
        &["bench", "scene.toml", "--repeat", "1", "--passes"],
    );
    assert!(
        run.stdout.contains("prepare passes: none"),
        "{}",
        run.stdout
    );
}

#[test]
fn unknown_presets() {
    let dir = tempfile::tempdir().unwrap();
    for name in ["fig0", "fig11", "figure1", "Fig1"] {
        fails(
            dir.path(),
            &["scene", name],
            &["unknown preset", name, "fig1 .. fig10"],
        );
    }
    fails(
        dir.path(),
        &["bench", "fig11", "--repeat", "1"],
        &["unknown preset `fig11`"],
    );
}

// ---------------------------------------------------------------- outputs

#[test]
fn unsupported_output_extensions() {
    let dir = dir_with_scene(&good_scene());
    for out in ["out.jpg", "out", "out.png.bak", "out.pgm"] {
        fails(
            dir.path(),
            &["render", "scene.toml", "-o", out],
            &["unsupported output extension", out, ".png or .pfm"],
        );
    }
}

#[test]
fn output_directory_missing_or_not_a_directory() {
    let dir = dir_with_scene(&good_scene());
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "no/such/dir/out.png"],
        &["no/such/dir", "does not exist"],
    );
    // The parent is a file.
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "scene.toml/out.png"],
        &["not a directory"],
    );
    // The output itself is a directory.
    fs::create_dir(dir.path().join("taken.png")).unwrap();
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "taken.png"],
        &["taken.png", "is a directory"],
    );
}

#[test]
#[cfg(target_os = "linux")]
fn output_directory_not_writable() {
    let dir = dir_with_scene(&good_scene());
    // sysfs refuses new files even to root, so this holds in CI too.
    if Path::new("/sys/kernel").is_dir() {
        fails(
            dir.path(),
            &["render", "scene.toml", "-o", "/sys/spherecast-test.png"],
            &["cannot create a file in `/sys`"],
        );
    }
    // A read-only directory stops everyone but a privileged user.
    use std::os::unix::fs::PermissionsExt;
    let ro = dir.path().join("ro");
    fs::create_dir(&ro).unwrap();
    fs::set_permissions(&ro, fs::Permissions::from_mode(0o555)).unwrap();
    let privileged = fs::write(ro.join("probe"), b"").is_ok();
    if !privileged {
        fails(
            dir.path(),
            &["render", "scene.toml", "-o", "ro/out.png"],
            &["cannot create a file in `ro`"],
        );
    }
    let _ = fs::remove_file(ro.join("probe"));
    fs::set_permissions(&ro, fs::Permissions::from_mode(0o755)).unwrap();
}

#[test]
fn an_existing_output_survives_a_failed_render() {
    let dir = dir_with_scene(&good_scene());
    let out = dir.path().join("keep.png");
    fs::write(&out, b"precious").unwrap();
    fs::write(dir.path().join("bad.toml"), "[image]\nwidth = 0\n").unwrap();
    let big = good_scene().replace(IMAGE, "width = 16384\nheight = 16384");
    fs::write(dir.path().join("big.toml"), big).unwrap();
    for args in [
        vec!["render", "bad.toml", "-o", "keep.png"],
        vec!["render", "big.toml", "-o", "keep.png"],
        vec!["render", "scene.toml", "-o", "keep.png", "--scale", "1000"],
        vec!["render", "scene.toml", "-o", "keep.png", "--threads", "0"],
    ] {
        fails(dir.path(), &args, &[]);
        assert_eq!(fs::read(&out).unwrap(), b"precious", "{args:?}");
    }
}

#[test]
#[cfg(unix)]
fn the_scene_file_is_not_an_output() {
    use std::os::unix::fs::symlink;
    let dir = dir_with_scene(&good_scene());
    symlink("scene.toml", dir.path().join("link.png")).unwrap();
    for args in [
        vec![
            "render",
            "scene.toml",
            "-o",
            "scene.toml",
            "--format",
            "png",
        ],
        vec![
            "render",
            "scene.toml",
            "-o",
            "./scene.toml",
            "--format",
            "pfm",
        ],
        vec!["render", "scene.toml", "-o", "link.png"],
    ] {
        fails(
            dir.path(),
            &args,
            &["cannot write", "it is the input file `scene.toml`"],
        );
    }
}

#[test]
fn moves_and_fits_beyond_f32s_range_name_the_option() {
    let one = "[[sphere]]\ncenter = [0.0, 0.0, 0.0]\nradius = 1.0\nalbedo = 1.0\n";
    let far_eye = scene_text(
        IMAGE,
        "eye = [0.0, 0.0, 3e38]\nfocal_length = 30.0",
        LIGHT,
        one,
    );
    let long_lens = scene_text(
        IMAGE,
        "eye = [0.0, 0.0, -20.0]\nfocal_length = 3e38",
        LIGHT,
        one,
    );
    // The eye deep inside a sphere of radius 3e38: no eye within f32's
    // range sees all of it.
    let vast = scene_text(
        IMAGE,
        CAMERA,
        LIGHT,
        "[[sphere]]\ncenter = [0.0, 0.0, 3e38]\nradius = 3e38\nalbedo = 1.0\n",
    );
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    for (name, text) in [
        ("far.toml", &far_eye),
        ("lens.toml", &long_lens),
        ("vast.toml", &vast),
    ] {
        fs::write(d.join(name), text).unwrap();
    }
    let render = |scene: &'static str, extra: &[&'static str]| {
        let mut args = vec!["render", scene, "-o", "out.png"];
        args.extend_from_slice(extra);
        args
    };
    fails(
        d,
        &render("far.toml", &["--track", "0,0,3e38"]),
        &["--track 0,0,3e38: camera.eye: must be a finite number"],
    );
    fails(
        d,
        &render("lens.toml", &["--scale", "10"]),
        &["--scale 10: camera.focal_length: must be a finite number"],
    );
    fails(
        d,
        &render("vast.toml", &["--fit"]),
        &["--fit: no eye within f32's range has every sphere in the image"],
    );
    succeeds(d, &render("vast.toml", &[]));
}

#[test]
fn a_tables_own_defaults_are_checked_even_where_every_row_has_the_column() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    fs::write(d.join("t.csv"), "x,y,z,radius,albedo\n0,0,40,5,1\n").unwrap();
    for (entry, needle) in [
        (
            "albedo = -1.0",
            "scene.toml: sphere_table[1].albedo = -1: must be",
        ),
        (
            "specular = 2.0",
            "scene.toml: sphere_table[1].specular = 2: must be",
        ),
        (
            "color = [0.5, 1.5, 0.0]",
            "scene.toml: sphere_table[1].color",
        ),
    ] {
        let tables = format!(
            "[[sphere_table]]\npath = \"t.csv\"\n\n[[sphere_table]]\npath = \"t.csv\"\n{entry}\n"
        );
        fs::write(
            d.join("scene.toml"),
            scene_text(IMAGE, CAMERA, LIGHT, &tables),
        )
        .unwrap();
        fails(d, &["render", "scene.toml", "-o", "out.png"], &[needle]);
    }
}

#[test]
fn figures_check_every_file_before_writing_any() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("figs");
    fs::create_dir_all(out.join("fig5.png")).unwrap();
    for k in 1..=4 {
        fs::write(out.join(format!("fig{k}.png")), b"old").unwrap();
    }
    fails(
        dir.path(),
        &["figures", "--out-dir", "figs", "--scale", "0.1"],
        &["cannot write `figs/fig5.png`: it is a directory"],
    );
    for k in 1..=4 {
        assert_eq!(fs::read(out.join(format!("fig{k}.png"))).unwrap(), b"old");
    }
}

#[test]
fn a_successful_render_replaces_the_output_and_leaves_no_temporary_file() {
    let dir = dir_with_scene(&good_scene());
    let out = dir.path().join("out.png");
    fs::write(&out, b"old").unwrap();
    let before = listing(dir.path());
    let run = succeeds(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert!(run.stdout.contains("out.png"), "{}", run.stdout);
    assert_eq!(listing(dir.path()), before, "only out.png, replaced");
    assert_eq!(decode_png(&out).0, 40);
}

#[test]
#[cfg(unix)]
fn a_symlinked_output_replaces_the_links_target() {
    use std::os::unix::fs::symlink;
    let dir = dir_with_scene(&good_scene());
    fs::create_dir(dir.path().join("real")).unwrap();
    fs::write(dir.path().join("real/out.png"), b"old").unwrap();
    symlink("real/out.png", dir.path().join("link.png")).unwrap();
    succeeds(dir.path(), &["render", "scene.toml", "-o", "link.png"]);
    let link = dir.path().join("link.png");
    assert!(
        fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert_eq!(decode_png(&dir.path().join("real/out.png")).0, 40);
    assert_eq!(
        listing(dir.path()),
        ["link.png", "real", "real/out.png", "scene.toml"]
            .into_iter()
            .map(PathBuf::from)
            .collect()
    );
}

#[test]
#[cfg(unix)]
fn a_read_only_output_is_not_replaced() {
    use std::os::unix::fs::{PermissionsExt, symlink};
    let dir = dir_with_scene(&good_scene());
    let out = dir.path().join("kept.png");
    fs::write(&out, b"precious").unwrap();
    fs::set_permissions(&out, fs::Permissions::from_mode(0o444)).unwrap();
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "kept.png"],
        &["cannot write `kept.png`", "read-only"],
    );
    // Through a link, the message names the file it points to.
    symlink("kept.png", dir.path().join("link.png")).unwrap();
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "link.png"],
        &["`link.png`", "read-only", "target `./kept.png`"],
    );
    fs::set_permissions(&out, fs::Permissions::from_mode(0o644)).unwrap();
}

#[test]
fn the_output_path_is_a_directory() {
    let dir = dir_with_scene(&good_scene());
    fs::create_dir(dir.path().join("adir")).unwrap();
    // Said before the missing extension is.
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "adir"],
        &["cannot write `adir`: it is a directory"],
    );
}

#[test]
fn a_dash_reads_the_scene_from_stdin_and_writes_the_image_to_stdout() {
    let dir = dir_with_scene(&good_scene());
    let scene = good_scene();
    for (format, file) in [("png", "ref.png"), ("pfm", "ref.pfm")] {
        succeeds(dir.path(), &["render", "scene.toml", "-o", file]);
        let reference = fs::read(dir.path().join(file)).unwrap();
        let (code, stdout, stderr) = with_stdin(
            dir.path(),
            &["render", "-", "-o", "-", "--format", format],
            scene.as_bytes(),
        );
        assert_eq!(code, Some(0), "{stderr}");
        assert_eq!(stdout, reference, "{format} on stdout");
        assert_eq!(stderr, "");
    }
    // A scene from stdin to a file; its errors name <stdin>.
    let (code, _, stderr) = with_stdin(
        dir.path(),
        &["render", "-", "-o", "in.png"],
        scene.as_bytes(),
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert_eq!(decode_png(&dir.path().join("in.png")).0, 40);
    let bad = scene.replace("radius = 8.0", "radius = -8.0");
    let (code, stdout, stderr) = with_stdin(
        dir.path(),
        &["render", "-", "-o", "bad.png"],
        bad.as_bytes(),
    );
    assert_eq!(code, Some(2));
    assert_eq!(stdout, b"");
    assert_eq!(
        stderr,
        "spherecast: <stdin>: sphere[2].radius = -8: must be > 0\n"
    );
    assert!(!dir.path().join("bad.png").exists());
    let (code, _, stderr) =
        with_stdin(dir.path(), &["render", "-", "-o", "bad.png"], &[0xff, 0xfe]);
    assert_eq!(code, Some(2));
    assert!(
        stderr.starts_with("spherecast: cannot read the scene from standard input: "),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    // bench takes `-` too.
    let (code, stdout, stderr) = with_stdin(
        dir.path(),
        &["bench", "-", "--repeat", "1"],
        scene.as_bytes(),
    );
    assert_eq!(code, Some(0), "{stderr}");
    assert!(String::from_utf8_lossy(&stdout).contains("spheres=3"));
}

#[test]
fn stdout_needs_a_format_and_format_overrides_the_extension() {
    let dir = dir_with_scene(&good_scene());
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "-"],
        &["-o - (standard output)", "--format png or --format pfm"],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "-", "--format", "jpg"],
        &["invalid value `jpg` for --format", "must be png or pfm"],
    );
    succeeds(
        dir.path(),
        &["render", "scene.toml", "-o", "image.bin", "--format", "png"],
    );
    assert_eq!(decode_png(&dir.path().join("image.bin")).0, 40);
    succeeds(
        dir.path(),
        &["render", "scene.toml", "-o", "image.png", "--format", "pfm"],
    );
    assert!(
        fs::read(dir.path().join("image.png"))
            .unwrap()
            .starts_with(b"Pf\n40 30\n")
    );
}

#[test]
fn png_options_with_a_pfm_output_are_errors() {
    let dir = dir_with_scene(&good_scene());
    for (extra, needles) in [
        (
            &["--depth", "16"][..],
            &["--depth 16 does not apply to PFM output", "32-bit float"][..],
        ),
        (
            &["--depth", "8"][..],
            &["--depth 8 does not apply to PFM output"][..],
        ),
        (
            &["--tone", "normalize"][..],
            &["--tone does not apply to PFM output", "untoned"][..],
        ),
        (
            &["--tone=bound"][..],
            &["--tone does not apply to PFM output"][..],
        ),
    ] {
        let mut args = vec!["render", "scene.toml", "-o", "out.pfm"];
        args.extend_from_slice(extra);
        fails(dir.path(), &args, needles);
        let mut args = vec!["render", "scene.toml", "-o", "out.png", "--format", "pfm"];
        args.extend_from_slice(extra);
        fails(dir.path(), &args, needles);
    }
    // The same options with a PNG are fine.
    succeeds(
        dir.path(),
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--depth",
            "16",
            "--tone",
            "normalize",
        ],
    );
}

// ---------------------------------------------------------------- options

#[test]
fn scale_out_of_range() {
    let dir = dir_with_scene(&good_scene());
    for k in ["0", "-1", "nan", "inf", "abc", ""] {
        fails(
            dir.path(),
            &["render", "scene.toml", "-o", "out.png", "--scale", k],
            &["--scale", "positive finite number"],
        );
    }
    // Valid factors whose image would have no pixels, or too many.
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--scale", "0.001"],
        &["--scale 0.001", "image.width = 0", "1..=16384"],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--scale", "1000"],
        &["--scale 1000", "image.width = 40000", "1..=16384"],
    );
    // Not three hundred digits.
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--scale", "1e300"],
        &["--scale 1e300: image.width = 4e301: must be in 1..=16384"],
    );
}

#[test]
fn threads_out_of_range() {
    let dir = dir_with_scene(&good_scene());
    for n in ["0", "1025", "-1", "two", "1.5"] {
        fails(
            dir.path(),
            &["render", "scene.toml", "-o", "out.png", "--threads", n],
            &[
                &format!("invalid value `{n}` for --threads"),
                "must be an integer in 1..=1024",
            ],
        );
    }
}

#[test]
fn repeat_out_of_range() {
    let dir = tempfile::tempdir().unwrap();
    for r in ["0", "100001", "-2", "many"] {
        fails(
            dir.path(),
            &["bench", "fig1", "--repeat", r],
            &[
                &format!("invalid value `{r}` for --repeat"),
                "must be an integer in 1..=100000",
            ],
        );
    }
}

#[test]
fn over_the_memory_cap() {
    let big = good_scene().replace(IMAGE, "width = 16384\nheight = 16384");
    let dir = dir_with_scene(&big);
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png"],
        &["16384x16384", "memory cap", "1 GiB"],
    );
    // --scale can push a small scene over it too (16-bit: 8 bytes a pixel).
    let dir = dir_with_scene(&good_scene());
    fails(
        dir.path(),
        &[
            "render",
            "scene.toml",
            "-o",
            "out.png",
            "--depth",
            "16",
            "--scale",
            "409",
        ],
        &["16360x12270", "(8 bytes per pixel)", "memory cap"],
    );
}

#[test]
fn other_usage_errors_are_one_line_too() {
    let dir = dir_with_scene(&good_scene());
    // Outside any subcommand: the top-level help.
    fails(
        dir.path(),
        &["paint"],
        &[
            "unrecognized subcommand `paint`",
            "(see `spherecast --help`)",
        ],
    );
    fails(
        dir.path(),
        &["rendr"],
        &["did you mean `render`?", "(see `spherecast --help`)"],
    );
    // Inside one: that subcommand's help.
    let render_help = "(see `spherecast render --help`)";
    fails(
        dir.path(),
        &["render", "scene.toml"],
        &["missing --output", render_help],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--kernel", "gpu"],
        &[
            "invalid value `gpu` for --kernel",
            "must be one of simd, scalar, binned, auto",
            render_help,
        ],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--depth", "12"],
        &[
            "invalid value `12` for --depth",
            "must be 8 or 16",
            render_help,
        ],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--track", "1,2"],
        &["--track", "X,Y,Z", render_help],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--pan", "nan"],
        &["--pan", "finite", render_help],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--tones", "bound"],
        &["unexpected argument `--tones`", "did you mean `--tone`?"],
    );
    fails(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--tone"],
        &["--tone", "needs a value", render_help],
    );
    fails(
        dir.path(),
        &["figures", "--out-dir"],
        &["--out-dir", "(see `spherecast figures --help`)"],
    );
    fails(
        dir.path(),
        &["bench", "fig1", "--frames", "3"],
        &["`--frames`", "(see `spherecast bench --help`)"],
    );
}

#[test]
fn help_teaches_and_exits_zero() {
    let dir = tempfile::tempdir().unwrap();
    let run = succeeds(dir.path(), &["--help"]);
    for word in [
        "render",
        "figures",
        "scene",
        "bench",
        "completions",
        "man",
        "Exit status",
    ] {
        assert!(run.stdout.contains(word), "--help lacks {word}");
    }
    let run = succeeds(dir.path(), &["render", "--help"]);
    for word in [
        "--kernel",
        "--tone",
        "--hit",
        "--threads",
        "--scale",
        "--pan",
        "--tilt",
        "--track",
        "--depth",
    ] {
        assert!(run.stdout.contains(word), "render --help lacks {word}");
    }
}

#[test]
fn completions_and_the_man_page_name_every_subcommand() {
    let dir = tempfile::tempdir().unwrap();
    let subcommands = ["render", "figures", "scene", "bench", "completions", "man"];
    for shell in ["bash", "zsh", "fish", "elvish", "powershell"] {
        let run = succeeds(dir.path(), &["completions", shell]);
        for name in subcommands {
            assert!(run.stdout.contains(name), "{shell} completions lack {name}");
        }
        assert_eq!(run.stderr, "");
    }
    assert!(
        succeeds(dir.path(), &["completions", "bash"])
            .stdout
            .contains("--depth")
    );
    let man = succeeds(dir.path(), &["man"]).stdout;
    assert!(man.starts_with(".ie") || man.starts_with(".TH"), "{man}");
    assert!(man.contains(".TH spherecast"), "{man}");
    for name in subcommands {
        assert!(man.contains(name), "man page lacks {name}");
    }
    fails(
        dir.path(),
        &["completions", "tcsh"],
        &[
            "invalid value `tcsh` for <SHELL>",
            "(see `spherecast completions --help`)",
        ],
    );
    assert!(listing(dir.path()).is_empty(), "wrote files");
}

// ------------------------------------------------------------ happy paths

/// Renders preset `name` through its printed TOML with `extra` options and
/// returns the decoded 8-bit PNG.
fn render_preset(dir: &Path, name: &str, extra: &[&str]) -> (u32, u32, Vec<u8>) {
    let toml = succeeds(dir, &["scene", name]).stdout;
    let file = format!("{name}.toml");
    fs::write(dir.join(&file), toml).unwrap();
    let out = format!("{name}-{}.png", extra.join("_").replace(['/', ','], "-"));
    let mut args = vec!["render", file.as_str(), "-o", out.as_str()];
    args.extend_from_slice(extra);
    succeeds(dir, &args);
    let (w, h, depth, pixels) = decode_png(&dir.join(out));
    assert_eq!(depth, png::BitDepth::Eight);
    (w, h, pixels)
}

#[test]
fn figures_writes_ten_pngs_and_is_the_default_command() {
    let dir = tempfile::tempdir().unwrap();
    // No arguments at all: what `cargo run --release` does.
    let run = succeeds(dir.path(), &[] as &[&str]);
    let other = dir.path().join("other");
    let explicit = succeeds(dir.path(), &["figures", "--out-dir", "other"]);
    for n in 1..=10 {
        let name = format!("fig{n}.png");
        assert!(
            run.stdout.contains(&format!("figures/{name}")),
            "{}",
            run.stdout
        );
        assert!(explicit.stdout.contains(&name));
        let (w, h, _, default_pixels) = decode_png(&dir.path().join("figures").join(&name));
        assert_eq!((w, h), (200, 200));
        assert_eq!(decode_png(&other.join(&name)).3, default_pixels);
    }
}

#[test]
fn a_bare_run_says_what_it_does_and_writes_a_contact_sheet() {
    let dir = tempfile::tempdir().unwrap();
    let run = succeeds(dir.path(), &[] as &[&str]);
    assert_eq!(
        run.stdout.lines().next(),
        Some(
            "spherecast: rendering the report's ten figures into figures/ \
             (fig1.png .. fig10.png, figures.png)"
        ),
        "{}",
        run.stdout
    );
    assert!(
        run.stdout
            .contains("wrote figures/figures.png (1024x412 8-bit PNG)")
    );
    // Five 200 x 200 figures to a row, two rows, 4 white pixels between
    // and around them.
    let (w, h, _, sheet) = decode_png(&dir.path().join("figures/figures.png"));
    assert_eq!((w, h), (5 * 200 + 6 * 4, 2 * 200 + 3 * 4));
    for n in 1..=10usize {
        let (_, _, _, figure) = decode_png(&dir.path().join(format!("figures/fig{n}.png")));
        let (x0, y0) = (4 + (n - 1) % 5 * 204, 4 + (n - 1) / 5 * 204);
        for j in 0..200 {
            let row = &sheet[(y0 + j) * w as usize + x0..][..200];
            assert_eq!(row, &figure[j * 200..][..200], "fig{n} row {j}");
        }
    }
    for (x, y) in [(0, 0), (204, 100), (207, 100), (100, 204), (1023, 411)] {
        assert_eq!(sheet[y * w as usize + x], 255, "gap at ({x}, {y})");
    }
    // A figures run that cannot start says nothing on stdout and writes nothing.
    fs::write(dir.path().join("afile"), b"").unwrap();
    fails(
        dir.path(),
        &["figures", "--out-dir", "afile/figs"],
        &["cannot create the directory"],
    );
    // Nor one whose sheet would be over the memory cap (each figure alone
    // is not).
    fails(
        dir.path(),
        &["figures", "--out-dir", "big", "--scale", "80"],
        &["80024x32012", "memory cap"],
    );
}

#[test]
fn a_printed_preset_renders_back_to_the_same_image() {
    let dir = tempfile::tempdir().unwrap();
    succeeds(dir.path(), &["figures", "--out-dir", "figs"]);
    for n in 1..=10 {
        let name = format!("fig{n}");
        let (_, _, pixels) = render_preset(dir.path(), &name, &[]);
        let (_, _, _, figure) = decode_png(&dir.path().join("figs").join(format!("{name}.png")));
        assert_eq!(pixels, figure, "{name}");
    }
}

#[test]
fn camera_moves_follow_the_reports_figure_sequence() {
    // MODEL.md's table: fig3 = fig2 + pan 15, tilt -15; fig4 = fig3 +
    // track (0, 0, 100); fig5 = fig4 + track (150, -150, 0); fig6 = fig5 +
    // tilt -50; fig10 = fig9 + pan 20, tilt -30.
    let dir = tempfile::tempdir().unwrap();
    let steps: [(&str, &str, &[&str]); 5] = [
        ("fig2", "fig3", &["--pan", "15", "--tilt", "-15"]),
        ("fig3", "fig4", &["--track", "0,0,100"]),
        ("fig4", "fig5", &["--track", "150,-150,0"]),
        ("fig5", "fig6", &["--tilt=-50"]),
        ("fig9", "fig10", &["--pan", "20", "--tilt", "-30"]),
    ];
    for (from, to, moves) in steps {
        let moved = render_preset(dir.path(), from, moves);
        let target = render_preset(dir.path(), to, &[]);
        assert_eq!(moved, target, "{from} {moves:?} should be {to}");
        assert_ne!(
            moved,
            render_preset(dir.path(), from, &[]),
            "{from}: the move changed nothing"
        );
    }
}

#[test]
fn scale_multiplies_the_resolution_and_keeps_the_framing() {
    let dir = tempfile::tempdir().unwrap();
    let (w, h, small) = render_preset(dir.path(), "fig1", &[]);
    let (w2, h2, big) = render_preset(dir.path(), "fig1", &["--scale", "2"]);
    assert_eq!((w, h, w2, h2), (200, 200, 400, 400));
    // Same framing: each small pixel's centre is the shared corner of four
    // big pixels, so it lies within one level of one of them wherever the
    // image is smooth; count the places that differ more.
    let mut far_off = 0;
    for j in 0..200usize {
        for i in 0..200usize {
            let s = i32::from(small[j * 200 + i]);
            let near = [
                (2 * i, 2 * j),
                (2 * i + 1, 2 * j),
                (2 * i, 2 * j + 1),
                (2 * i + 1, 2 * j + 1),
            ]
            .iter()
            .map(|&(x, y)| (i32::from(big[y * 400 + x]) - s).abs())
            .min()
            .unwrap();
            if near > 2 {
                far_off += 1;
            }
        }
    }
    // Only along the sphere's silhouette (a circle of about 50 pixels).
    assert!(far_off < 100, "{far_off} pixels changed framing");
}

#[test]
fn sixteen_bit_png_agrees_with_eight_bit() {
    let dir = dir_with_scene(&good_scene());
    succeeds(dir.path(), &["render", "scene.toml", "-o", "a.png"]);
    succeeds(
        dir.path(),
        &["render", "scene.toml", "-o", "b.png", "--depth", "16"],
    );
    let (_, _, d8, p8) = decode_png(&dir.path().join("a.png"));
    let (w, h, d16, p16) = decode_png(&dir.path().join("b.png"));
    assert_eq!(
        (d8, d16, w, h),
        (png::BitDepth::Eight, png::BitDepth::Sixteen, 40, 30)
    );
    let mut distinct = BTreeSet::new();
    for (k, &v8) in p8.iter().enumerate() {
        let v16 = u16::from_be_bytes([p16[2 * k], p16[2 * k + 1]]);
        distinct.insert(v16);
        // round(255 x) and round(65535 x) of the same x: v16 / 257 is
        // 255 x to within 0.002, so within half a level and a bit of v8.
        let diff = (f64::from(v16) / 257.0 - f64::from(v8)).abs();
        assert!(diff <= 0.51, "pixel {k}: {v16} vs {v8}");
    }
    assert!(distinct.len() > 10, "a shaded scene has many levels");
}

#[test]
fn pfm_holds_the_linear_brightness_bottom_row_first() {
    let dir = tempfile::tempdir().unwrap();
    // Fig 7 is a flat disc of k*A = 0.45 on a background of A = 0.9
    // (MODEL.md). Pixel (118, 118) looks at the sphere's centre; pixel
    // (118, 81), mirrored about the middle row, misses it.
    fs::write(
        dir.path().join("fig7.toml"),
        succeeds(dir.path(), &["scene", "fig7"]).stdout,
    )
    .unwrap();
    succeeds(dir.path(), &["render", "fig7.toml", "-o", "fig7.pfm"]);
    let (w, h, b) = decode_pfm(&dir.path().join("fig7.pfm"));
    assert_eq!((w, h), (200, 200));
    assert!(
        (b[118 * 200 + 118] - 0.45).abs() < 1e-6,
        "{}",
        b[118 * 200 + 118]
    );
    assert!(
        (b[81 * 200 + 118] - 0.9).abs() < 1e-6,
        "{}",
        b[81 * 200 + 118]
    );
    assert!((b[0] - 0.9).abs() < 1e-6);
    assert!(
        b.iter()
            .all(|&v| (v - 0.45).abs() < 1e-6 || (v - 0.9).abs() < 1e-6)
    );

    // Fig 1 is lit: the PNG is the PFM toned by white = max(A, k*A + a)
    // = 5.45, level round(255 * B / white).
    fs::write(
        dir.path().join("fig1.toml"),
        succeeds(dir.path(), &["scene", "fig1"]).stdout,
    )
    .unwrap();
    succeeds(dir.path(), &["render", "fig1.toml", "-o", "fig1.pfm"]);
    succeeds(dir.path(), &["render", "fig1.toml", "-o", "fig1.png"]);
    let (_, _, b) = decode_pfm(&dir.path().join("fig1.pfm"));
    let (_, _, _, p) = decode_png(&dir.path().join("fig1.png"));
    let mut lit = 0;
    for (&bright, &level) in b.iter().zip(&p) {
        let expected = (255.0 * (f64::from(bright) / 5.45).clamp(0.0, 1.0)).round();
        assert!(
            (expected - f64::from(level)).abs() <= 1.0,
            "{bright} -> {level}"
        );
        if bright > 0.45 + 1e-3 && bright < 0.9 - 1e-3 || bright > 0.9 + 1e-3 {
            lit += 1;
        }
    }
    assert!(lit > 10, "fig 1's sphere is partly lit");
}

#[test]
fn normalize_spans_the_full_range_and_bound_does_not() {
    let dir = tempfile::tempdir().unwrap();
    let (_, _, normal) = render_preset(dir.path(), "fig1", &["--tone", "normalize"]);
    let (_, _, bound) = render_preset(dir.path(), "fig1", &[]);
    assert_eq!(normal.iter().min(), Some(&0));
    assert_eq!(normal.iter().max(), Some(&255));
    // Background A = 0.9 of white 5.45: level 42.
    assert_eq!(bound[0], 42);
}

#[test]
fn far_hit_mode_shades_fig8_as_the_report_did() {
    let dir = tempfile::tempdir().unwrap();
    let (_, _, near) = render_preset(dir.path(), "fig8", &[]);
    let (_, _, far) = render_preset(dir.path(), "fig8", &["--hit", "far"]);
    let levels = |p: &[u8]| p.iter().copied().collect::<BTreeSet<u8>>().len();
    // Near: the flat disc and the background. Far: a shaded sphere.
    assert_eq!(levels(&near), 2);
    assert!(levels(&far) > 20, "{}", levels(&far));
}

#[test]
fn rows_on_any_number_of_threads_are_bit_identical() {
    let scene =
        fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes/ring.toml")).unwrap();
    let dir = dir_with_scene(&scene);
    for (ext, extra) in [
        ("pfm", &[][..]),
        ("png", &["--tone", "normalize"][..]),
        ("png", &["--kernel", "scalar"][..]),
    ] {
        let mut outputs = Vec::new();
        for threads in ["1", "2", "3", "8"] {
            let out = format!("t{threads}.{ext}");
            let mut args = vec![
                "render",
                "scene.toml",
                "-o",
                out.as_str(),
                "--scale",
                "0.5",
                "--threads",
                threads,
            ];
            args.extend_from_slice(extra);
            succeeds(dir.path(), &args);
            outputs.push(fs::read(dir.path().join(&out)).unwrap());
        }
        assert!(
            outputs.windows(2).all(|w| w[0] == w[1]),
            "{ext} {extra:?} differs across thread counts"
        );
    }
}

#[test]
fn the_showcase_scenes_render() {
    let scenes = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenes");
    let dir = tempfile::tempdir().unwrap();
    let mut count = 0;
    for entry in fs::read_dir(&scenes).unwrap() {
        let path = entry.unwrap().path();
        if path.extension() != Some(OsStr::new("toml")) {
            continue;
        }
        count += 1;
        let out = dir.path().join("out.png");
        let args: Vec<&OsStr> = vec![
            "render".as_ref(),
            path.as_os_str(),
            "-o".as_ref(),
            out.as_os_str(),
            "--scale".as_ref(),
            "0.25".as_ref(),
        ];
        let run = spherecast(dir.path(), args);
        assert_eq!(run.code, Some(0), "{}: {}", path.display(), run.stderr);
        // The showcase scenes are in colour: any colour type.
        let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(&out).unwrap()));
        let mut reader = decoder.read_info().unwrap();
        let mut pixels = vec![0; reader.output_buffer_size().unwrap()];
        let info = reader.next_frame(&mut pixels).unwrap();
        pixels.truncate(info.buffer_size());
        let levels: BTreeSet<u8> = pixels.into_iter().collect();
        assert!(levels.len() > 20, "{} is nearly flat", path.display());
    }
    assert!(count >= 2, "showcase scenes missing");
}

#[test]
fn bench_ends_with_its_summary_line() {
    let dir = dir_with_scene(&good_scene());
    for (target, kernel, spheres) in [("fig8", "scalar", 1), ("scene.toml", "simd", 3)] {
        let run = succeeds(
            dir.path(),
            &[
                "bench",
                target,
                "--kernel",
                kernel,
                "--threads",
                "1",
                "--repeat",
                "3",
                "--scale",
                "0.5",
            ],
        );
        let last = run.stdout.lines().last().unwrap();
        let (w, h) = if target == "fig8" {
            (100, 100)
        } else {
            (20, 15)
        };
        let head = format!(
            "spherecast {kernel} {w}x{h} spheres={spheres} samples=1 grey threads=1: median "
        );
        assert!(last.starts_with(&head), "{last}");
        // "... median 1.234 ms, 5.6 Mrays/s (best 1.000 ms, 7.0 Mrays/s);
        // prepare 0.012 ms [isa]"
        let rest = &last[head.len()..];
        let words: Vec<&str> = rest.split_whitespace().collect();
        assert_eq!(words.len(), 13, "{last}");
        let shape = [1, 3, 4, 6, 8, 9, 11].map(|k| words[k]);
        assert_eq!(
            shape,
            [
                "ms,",
                "Mrays/s",
                "(best",
                "ms,",
                "Mrays/s);",
                "prepare",
                "ms"
            ],
            "{last}"
        );
        assert!(words[10].parse::<f64>().unwrap() > 0.0, "{last}");
        let number = |k: usize| words[k].parse::<f64>().unwrap();
        let (median, median_rate, best, best_rate) = (number(0), number(2), number(5), number(7));
        assert!(0.0 < best && best <= median, "{last}");
        // Rays are pixels: Mrays/s = pixels / seconds / 1e6, to the
        // printed precision.
        let pixels = f64::from(w * h);
        for (ms, rate) in [(median, median_rate), (best, best_rate)] {
            let expected = pixels / (ms / 1e3) / 1e6;
            assert!(
                (rate - expected).abs() <= 0.05 + expected * 1e-3 / ms,
                "{last}"
            );
        }
        let tag = words[12];
        assert!(tag.starts_with('[') && tag.ends_with(']'), "{last}");
        let isa = &tag[1..tag.len() - 1];
        assert!(
            ["x86-64-v3", "x86-64-v2", "x86-64"].contains(&isa) || isa == std::env::consts::ARCH,
            "{isa}"
        );
    }
}

#[test]
#[cfg(target_os = "linux")]
fn a_full_stdout_is_an_error_and_a_closed_one_is_not() {
    use std::process::Stdio;
    let dir = tempfile::tempdir().unwrap();
    // /dev/full refuses every write: the printed scene is lost, so fail.
    let full = fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_spherecast"))
        .args(["scene", "fig1"])
        .current_dir(dir.path())
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("spherecast: cannot write to standard output"),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    // So is an image that cannot be written there.
    fs::write(
        dir.path().join("fig1.toml"),
        succeeds(dir.path(), &["scene", "fig1"]).stdout,
    )
    .unwrap();
    let full = fs::OpenOptions::new()
        .write(true)
        .open("/dev/full")
        .unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_spherecast"))
        .args(["render", "fig1.toml", "-o", "-", "--format", "png"])
        .current_dir(dir.path())
        .stdout(full)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.starts_with("spherecast: cannot write to standard output: "),
        "{stderr}"
    );
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    // A reader that stops early (`| head`) is normal use, not a panic.
    let mut child = Command::new(env!("CARGO_BIN_EXE_spherecast"))
        .args(["figures", "--out-dir", "figs"])
        .current_dir(dir.path())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{stderr}");
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(dir.path().join("figs/fig10.png").is_file());
}
