//! Colour and anti-aliasing from the command line: the scene keys, what the
//! files hold (RGB PNG at 8 and 16 bits tagged with their encoding, `PF`
//! PFM), `--samples` and `--encoding`, and every bad input of issue 9's
//! list: one line naming the field, exit 2, no file.

mod common;

use std::fs;
use std::path::Path;

use common::{fails, succeeds};

const COLOUR: &str = "[image]\nwidth = 24\nheight = 16\nbackground = [0.1, 0.2, 0.5]\n\n\
    [camera]\neye = [0.0, 0.0, -20.0]\nfocal_length = 20.0\n\n\
    [light]\ndirection = [-1.0, -2.0, -1.0]\n\n\
    [[sphere]]\ncenter = [0.0, 0.0, 10.0]\nradius = 8.0\nalbedo = 1.0\nspecular = 0.3\n\
    shininess = 8.0\ncolor = [1.0, 0.25, 0.0]\n";

fn dir_with(text: &str) -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("scene.toml"), text).unwrap();
    dir
}

/// Decodes a PNG: size, colour type, depth, the gamma and sRGB chunks, and
/// the samples.
struct Png {
    width: u32,
    height: u32,
    color: png::ColorType,
    depth: png::BitDepth,
    gamma: Option<f32>,
    srgb: bool,
    samples: Vec<u8>,
}

fn decode(path: &Path) -> Png {
    let decoder = png::Decoder::new(std::io::BufReader::new(fs::File::open(path).unwrap()));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    buf.truncate(info.buffer_size());
    let header = reader.info();
    Png {
        width: info.width,
        height: info.height,
        color: info.color_type,
        depth: info.bit_depth,
        gamma: header
            .gama_chunk
            .or(header.source_gamma)
            .map(|g| g.into_value()),
        srgb: header.srgb.is_some(),
        samples: buf,
    }
}

#[test]
fn a_colour_scene_writes_rgb_png_tagged_linear_by_default() {
    let dir = dir_with(COLOUR);
    succeeds(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    let png = decode(&dir.path().join("out.png"));
    assert_eq!((png.width, png.height), (24, 16));
    assert_eq!(
        (png.color, png.depth),
        (png::ColorType::Rgb, png::BitDepth::Eight)
    );
    assert_eq!((png.gamma, png.srgb), (Some(1.0), false));
    // The corner is background blue; the centre is the orange sphere.
    let px = |i: usize, j: usize| &png.samples[(j * 24 + i) * 3..][..3];
    assert!(px(0, 0)[2] > px(0, 0)[0], "{:?}", px(0, 0));
    let c = px(12, 8);
    assert!(c[0] > c[1] && c[1] > c[2], "{c:?}");
}

#[test]
fn srgb_encoding_is_tagged_and_brightens_the_midtones() {
    let dir = dir_with(COLOUR);
    succeeds(dir.path(), &["render", "scene.toml", "-o", "lin.png"]);
    succeeds(
        dir.path(),
        &[
            "render",
            "scene.toml",
            "-o",
            "srgb.png",
            "--encoding",
            "srgb",
        ],
    );
    let (lin, srgb) = (
        decode(&dir.path().join("lin.png")),
        decode(&dir.path().join("srgb.png")),
    );
    assert!(srgb.srgb, "an sRGB chunk");
    for (&l, &s) in lin.samples.iter().zip(&srgb.samples) {
        // The transfer function lifts every value in (0, 1).
        assert!(s >= l, "{l} -> {s}");
        let v = f64::from(l) / 255.0;
        let want = if v <= 0.0031308 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        };
        // Both were rounded from the same value: within the rounding of
        // the linear level, amplified by the curve's slope.
        assert!(
            (f64::from(s) - 255.0 * want).abs() <= 6.0,
            "{l} -> {s}, want {}",
            255.0 * want
        );
    }
}

#[test]
fn sixteen_bit_colour_and_three_channel_pfm() {
    let dir = dir_with(COLOUR);
    succeeds(
        dir.path(),
        &["render", "scene.toml", "-o", "out.png", "--depth", "16"],
    );
    let png = decode(&dir.path().join("out.png"));
    assert_eq!(
        (png.color, png.depth),
        (png::ColorType::Rgb, png::BitDepth::Sixteen)
    );
    assert_eq!(png.samples.len(), 24 * 16 * 3 * 2);
    succeeds(dir.path(), &["render", "scene.toml", "-o", "out.pfm"]);
    let bytes = fs::read(dir.path().join("out.pfm")).unwrap();
    assert!(
        bytes.starts_with(b"PF\n24 16\n-1.0\n"),
        "three-channel PFM header"
    );
    assert_eq!(bytes.len(), "PF\n24 16\n-1.0\n".len() + 24 * 16 * 12);
    // The first sample in the file is the bottom-left pixel's red: the
    // background's 0.1, untoned.
    let at = "PF\n24 16\n-1.0\n".len();
    let red = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!(red, 0.1);
}

#[test]
fn a_grey_scene_still_writes_one_channel() {
    let grey = COLOUR
        .replace("background = [0.1, 0.2, 0.5]\n", "")
        .replace("color = [1.0, 0.25, 0.0]\n", "");
    let dir = dir_with(&grey);
    succeeds(dir.path(), &["render", "scene.toml", "-o", "out.png"]);
    assert_eq!(
        decode(&dir.path().join("out.png")).color,
        png::ColorType::Grayscale
    );
    succeeds(dir.path(), &["render", "scene.toml", "-o", "out.pfm"]);
    assert!(
        fs::read(dir.path().join("out.pfm"))
            .unwrap()
            .starts_with(b"Pf\n")
    );
}

#[test]
fn samples_from_the_file_or_the_command_line_smooth_the_silhouette() {
    let dir = dir_with(COLOUR);
    let levels = |args: &[&str]| {
        let mut all = vec!["render", "scene.toml", "-o", "out.png"];
        all.extend_from_slice(args);
        succeeds(dir.path(), &all);
        let png = decode(&dir.path().join("out.png"));
        // Distinct levels of the green channel along the middle row.
        let row: std::collections::BTreeSet<u8> =
            (0..24).map(|i| png.samples[(8 * 24 + i) * 3 + 1]).collect();
        row.len()
    };
    let hard = levels(&[]);
    let soft = levels(&["--samples", "4"]);
    assert!(
        soft > hard,
        "4x4 samples add in-between levels: {hard} -> {soft}"
    );
    let in_file = COLOUR.replace("height = 16\n", "height = 16\nsamples = 4\n");
    fs::write(dir.path().join("scene.toml"), in_file).unwrap();
    assert_eq!(levels(&[]), soft, "samples = 4 in the file is --samples 4");
    assert_eq!(
        levels(&["--samples", "1"]),
        hard,
        "--samples overrides the file"
    );
}

#[test]
fn bench_reports_samples_and_the_kind_of_scene() {
    let dir = dir_with(COLOUR);
    let run = succeeds(
        dir.path(),
        &[
            "bench",
            "scene.toml",
            "--samples",
            "2",
            "--threads",
            "1",
            "--repeat",
            "2",
        ],
    );
    let last = run.stdout.lines().last().unwrap();
    assert!(
        last.starts_with("spherecast simd 24x16 spheres=1 samples=2 rgb threads=1: median "),
        "{last}"
    );
}

#[test]
fn bad_colour_input_names_the_field() {
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "color = [1.0, 0.25, 0.0]",
            "color = [1.5, 0.25, 0.0]",
            &["sphere[0].color", "1.5", "[0, 1]"],
        ),
        (
            "color = [1.0, 0.25, 0.0]",
            "color = [1.0, -0.25, 0.0]",
            &["sphere[0].color", "-0.25"],
        ),
        (
            "color = [1.0, 0.25, 0.0]",
            "color = [1.0, 0.25]",
            &["sphere[0].color", "3"],
        ),
        (
            "background = [0.1, 0.2, 0.5]",
            "background = [0.1, -0.2, 0.5]",
            &["image.background", "-0.2"],
        ),
        (
            "background = [0.1, 0.2, 0.5]",
            "samples = 0",
            &["image.samples", "0", "1..=16"],
        ),
        (
            "background = [0.1, 0.2, 0.5]",
            "samples = 17",
            &["image.samples", "17", "1..=16"],
        ),
    ];
    for (from, to, needles) in cases {
        let dir = dir_with(&COLOUR.replace(from, to));
        fails(
            dir.path(),
            &["render", "scene.toml", "-o", "out.png"],
            needles,
        );
    }
}

#[test]
fn bad_options_are_one_line_and_no_file() {
    let dir = dir_with(COLOUR);
    let render = |extra: &[&str], needles: &[&str]| {
        let mut args = vec!["render", "scene.toml"];
        args.extend_from_slice(extra);
        fails(dir.path(), &args, needles);
    };
    render(
        &["-o", "out.png", "--encoding", "gamma"],
        &["--encoding", "gamma", "linear", "srgb"],
    );
    render(&["-o", "out.png", "--samples", "0"], &["--samples", "0"]);
    render(&["-o", "out.png", "--samples", "17"], &["--samples", "17"]);
    render(
        &["-o", "out.pfm", "--encoding", "srgb"],
        &["--encoding", "PFM"],
    );
    fails(
        dir.path(),
        &["figures", "--samples", "99"],
        &["--samples", "99"],
    );
    fails(
        dir.path(),
        &["bench", "fig1", "--samples", "-1"],
        &["--samples"],
    );
}
