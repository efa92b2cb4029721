//! Colour, anti-aliased goldens: `gallery-colour.png` and `marbles.png`
//! (RGB, 8-bit, linear, `bound` tone, rendered by the scalar kernel; see
//! `tests/golden/README.md` for the commands that made them). They show
//! what the grey goldens cannot: tinted ambient and diffuse light under
//! white highlights, cast shadows on coloured surfaces, and silhouettes
//! averaged over `n x n` samples.
//!
//! Each golden is checked three ways: the scalar kernel reproduces it
//! exactly, the SIMD kernel within one level, and every channel of every
//! pixel lies within one level of the independent `f64` reference's
//! interval for the mean of that pixel's samples
//! ([`Reference::expect_mean`]), with a bound on how many pixels have a
//! sample the reference cannot decide.

use std::path::{Path, PathBuf};

use spherecast::render::{self, Threads};
use spherecast::{HostScene, scene_file};
use spherecast_core::{Encoding, HitMode, Kernel, Tone};
use spherecast_testkit::reference::{Reference, Slack};

/// Pixels whose samples include one near a discontinuity (a silhouette,
/// a shadow edge, the terminator) are checked against every outcome those
/// samples may show. Measured (the test prints it): gallery 3.7%, marbles
/// 16.7% of pixel channels, most of them on the floor where the spheres'
/// shadows begin (the floor is a sphere of radius 10^5, and the
/// reference's bound on where a ray meets it is wide against the small
/// spheres'). The bounds leave room for neither to grow by half.
const EDGE_SHARE: [f64; 2] = [0.055, 0.25];

/// Levels a golden may lie outside the reference's interval (8-bit
/// rounding of a value at the interval's edge).
const LEVEL_TOLERANCE: f64 = 1.0;

/// A scene file of `host/scenes/` at half size, as
/// `spherecast render host/scenes/NAME.toml --scale 0.5` renders it.
fn scene(name: &str) -> HostScene {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scene = scene_file::load(&root.join(format!("host/scenes/{name}.toml"))).unwrap();
    spherecast::view::View {
        scale: Some(0.5),
        ..spherecast::view::View::default()
    }
    .apply(&mut scene)
    .unwrap();
    scene
}

const GOLDENS: [(&str, &str); 2] = [("gallery-colour", "gallery"), ("marbles", "marbles")];

/// The golden `name`: size and RGB samples.
fn golden(name: &str) -> (u32, u32, Vec<u8>) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}.png"));
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut reader = png::Decoder::new(std::io::BufReader::new(file))
        .read_info()
        .unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Rgb, "{name}");
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{name}");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// What the CLI writes: 8-bit RGB samples, `bound` tone, linear.
fn render(scene: &HostScene, kernel: Kernel) -> Vec<u8> {
    let frame = spherecast::HostFrame::new(scene, HitMode::Near).unwrap();
    let picture = render::render_picture(&frame, kernel, &Threads::new(2).unwrap()).unwrap();
    let map =
        render::picture_tone_map(&frame, Tone::Bound, &picture).with_encoding(Encoding::Linear);
    render::samples(&map, &picture, spherecast_core::ToneMap::to_u8)
}

#[test]
fn the_kernels_reproduce_the_colour_goldens() {
    for (name, file) in GOLDENS {
        let scene = scene(file);
        assert!(
            !scene.is_grey() && scene.samples > 1,
            "{name} is a colour, sampled scene"
        );
        let (w, h, want) = golden(name);
        assert_eq!((w, h), (scene.camera.width, scene.camera.height));
        assert_eq!(
            render(&scene, Kernel::Scalar),
            want,
            "{name}: scalar differs"
        );
        let simd = render(&scene, Kernel::Simd);
        for (k, (&a, &b)) in simd.iter().zip(&want).enumerate() {
            assert!(
                a.abs_diff(b) <= 1,
                "{name}: SIMD sample {k} = {a}, golden {b}"
            );
        }
    }
}

#[test]
fn every_channel_of_the_colour_goldens_matches_the_f64_reference() {
    for ((name, file), bound) in GOLDENS.into_iter().zip(EDGE_SHARE) {
        let scene = scene(file);
        let (w, h, golden) = golden(name);
        let white = f64::from(scene.white());
        let level = |b: f64| (b / white).clamp(0.0, 1.0) * 255.0;
        let mut edges = 0;
        for x in 0..3 {
            let reference = Reference::channel(&scene, HitMode::Near, Slack::default(), x);
            for j in 0..h {
                for i in 0..w {
                    let g = f64::from(golden[((j * w + i) * 3) as usize + x]);
                    let (lo, hi, edge) = reference.expect_mean(i, j, scene.samples);
                    edges += usize::from(edge);
                    let (lo, hi) = (level(lo), level(hi));
                    assert!(
                        g >= lo - LEVEL_TOLERANCE - 0.5 && g <= hi + LEVEL_TOLERANCE + 0.5,
                        "{name}: pixel ({i}, {j}) channel {x} = {g}, reference {lo:.2}..={hi:.2}"
                    );
                }
            }
        }
        let share = edges as f64 / f64::from(3 * w * h);
        println!(
            "{name}: {:.1}% of pixels have an undecided sample",
            share * 100.0
        );
        assert!(share <= bound, "{name}: {:.1}% edge pixels", share * 100.0);
    }
}

#[test]
fn the_colour_goldens_show_tint_under_white_highlights() {
    let (w, _, g) = golden("gallery-colour");
    let px = |i: u32, j: u32| {
        let k = ((j * w + i) * 3) as usize;
        [g[k], g[k + 1], g[k + 2]]
    };
    // The red matte sphere (left) is red; the sky is blue.
    let [r, gr, b] = px(45, 73);
    assert!(r > gr && r > b, "red sphere {:?}", [r, gr, b]);
    let [r, _, b] = px(5, 5);
    assert!(b > r, "sky {:?}", px(5, 5));
    // The highlights keep the light's white: somewhere all three channels
    // are high, where no tinted diffuse term could lift the weakest channel
    // above 0.3 of white (the palest sphere's weakest channel is 0.25).
    let whitest = (0..g.len() / 3)
        .map(|k| g[3 * k].min(g[3 * k + 1]).min(g[3 * k + 2]))
        .max()
        .unwrap();
    assert!(whitest > 150, "brightest grey-ish sample {whitest}");
}
