//! The golden images of `tests/golden/` (see its README): the report's ten
//! figures and a small render of `host/scenes/gallery.toml`, the glossy,
//! lit, shadowed scene that exercises every term of the shading equation
//! (figs 7 to 10 are flat discs with no lit point, figs 1 to 6 matte).
//!
//! Three checks, each able to fail on its own:
//!
//! - **Kernels against the goldens**: the scalar kernel, which follows
//!   MODEL.md line by line and made the goldens, reproduces them exactly;
//!   the SIMD kernel within one level (its different, equally valid float
//!   operations may round a pixel the other way).
//! - **Goldens against the model**: every golden is checked against the
//!   independent `f64` reference (`spherecast_testkit::reference`), so a
//!   golden made by a wrong kernel fails even when both kernels agree with
//!   it. Background pixels must be exactly the level of `A`; a pixel the
//!   reference decides must lie within [`LEVEL_TOLERANCE`] level of the
//!   reference's brightness interval (as levels before rounding); a pixel
//!   the reference flags as near a discontinuity (silhouette, shadow edge,
//!   terminator, gloss cut-off) must be a level that some sphere it may
//!   show can produce. So that this says something, each golden bounds how
//!   many of its pixels are edge pixels and how many decided pixels have an
//!   interval wider than one level ([`Limits`], measured, with headroom).
//!   Changing the gloss term to `Cgl = 2 (m.l)(m.v) - 0.9 (v.l)` in both
//!   kernels and regenerating the gallery golden with them made this test
//!   fail (pixel (123, 26): level 108, the reference 106.7 ..= 106.8).
//! - **What MODEL.md predicts of the pictures**: figs 7 to 10 are a flat
//!   disc, fig 9 equals fig 8, fig 1 is lit from below, the gallery has
//!   highlights.

use std::path::{Path, PathBuf};

use spherecast::render::{self, Threads};
use spherecast::{HostScene, preset, scene_file};
use spherecast_core::{HitMode, Kernel, Tone};
use spherecast_testkit::assert_close;
use spherecast_testkit::reference::{Expect, Reference, Slack};

/// A golden pixel may be this many levels outside the reference's
/// interval: the rounding to a level (half a level) and a margin for the
/// reference's own rounding of the level. Measured: the farthest any
/// golden pixel lies outside is 0.497 levels (the gallery; 0.486 on the
/// figures), i.e. every golden is a correct rounding.
const LEVEL_TOLERANCE: f64 = 1.0;

/// How much of a golden the reference may leave open.
#[derive(Clone, Copy, Debug)]
struct Limits {
    /// Edge pixels (checked against ranges only).
    edges: usize,
    /// Decided pixels whose interval is wider than one level.
    loose: usize,
}

/// The figures: one sphere, no cast shadow. Measured: at most one edge
/// pixel (figs 2, 4 and 10) and no interval wider than 0.34 levels.
const FIGURE_LIMITS: Limits = Limits { edges: 4, loose: 0 };

/// The gallery. Measured: 1,153 edge pixels of 36,000 (3.2%): 1,132 are
/// floor pixels in rows 76 to 94, around where the five spheres rest on
/// the floor and their shadows start, whose shadow test the reference
/// leaves open (its bound on where a ray meets the floor, a sphere of
/// radius 10^5, is wide next to spheres of radius 18 to 70); 21 are on
/// silhouettes. 80 decided pixels are more than one level open: 13 near
/// the matte sphere's rim and 42 on the n = 10 sphere's (the bound on the
/// hit point grows as a ray grazes; at most 6.1 levels), 25 in the
/// highlight of the n = 60 sphere (at most 21.9 levels: the bound on the
/// normal raised to the 60th power). About 20% headroom on both.
const GALLERY_LIMITS: Limits = Limits {
    edges: 1_400,
    loose: 100,
};

/// The goldens: file stem, scene and limits.
fn goldens() -> Vec<(String, HostScene, Limits)> {
    let mut all: Vec<(String, HostScene, Limits)> = (1..=10)
        .map(|n| {
            let name = format!("fig{n}");
            let scene = preset::preset(&name).unwrap();
            (name, scene, FIGURE_LIMITS)
        })
        .collect();
    all.push(("gallery".into(), gallery(), GALLERY_LIMITS));
    all
}

/// `host/scenes/gallery.toml` at half its size (240 x 150), in grey: with
/// its colours, background and samples taken out, what
/// `spherecast render host/scenes/gallery.toml --scale 0.5` rendered before
/// the scene gained colour (its colour golden is `tests/golden_colour.rs`'s).
fn gallery() -> HostScene {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut scene = scene_file::load(&root.join("host/scenes/gallery.toml")).unwrap();
    for s in scene.spheres.iter_mut() {
        s.material.color = spherecast_core::Rgb::WHITE;
    }
    scene.background = None;
    scene.samples = 1;
    spherecast::view::View {
        scale: Some(0.5),
        ..spherecast::view::View::default()
    }
    .apply(&mut scene)
    .unwrap();
    scene
}

/// The golden image `name`: its size and 8-bit grey levels.
fn golden(name: &str) -> (u32, u32, Vec<u8>) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(format!("tests/golden/{name}.png"));
    let file = std::fs::File::open(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let decoder = png::Decoder::new(std::io::BufReader::new(file));
    let mut reader = decoder.read_info().unwrap();
    let mut buf = vec![0; reader.output_buffer_size().unwrap()];
    let info = reader.next_frame(&mut buf).unwrap();
    assert_eq!(info.color_type, png::ColorType::Grayscale, "{name}");
    assert_eq!(info.bit_depth, png::BitDepth::Eight, "{name}");
    buf.truncate(info.buffer_size());
    (info.width, info.height, buf)
}

/// Renders `scene` as the CLI does: 8-bit, `bound` tone, near hits.
fn render(scene: &HostScene, kernel: Kernel) -> Vec<u8> {
    let frame = spherecast::HostFrame::new(scene, HitMode::Near).unwrap();
    let threads = Threads::new(2).unwrap();
    let brightness = render::render(&frame, kernel, &threads).unwrap();
    render::to_u8(
        &render::tone_map(&frame, Tone::Bound, &brightness),
        &brightness,
    )
}

#[test]
fn the_scalar_kernel_reproduces_the_goldens_exactly() {
    for (name, scene, _) in goldens() {
        let (w, h, want) = golden(&name);
        assert_eq!((w, h), (scene.camera.width, scene.camera.height), "{name}");
        let got = render(&scene, Kernel::Scalar);
        let wrong = want.iter().zip(&got).filter(|(a, b)| a != b).count();
        assert_eq!(
            wrong, 0,
            "{name}: {wrong} pixels differ from the golden image"
        );
    }
}

#[test]
fn the_simd_kernel_is_within_one_level_of_the_goldens() {
    for (name, scene, _) in goldens() {
        let (w, _, want) = golden(&name);
        let got = render(&scene, Kernel::Simd);
        for (k, (&a, &b)) in want.iter().zip(&got).enumerate() {
            assert_close!(
                b,
                a,
                1,
                "{name} pixel ({}, {}): simd level vs golden",
                k % w as usize,
                k / w as usize
            );
        }
    }
}

#[test]
fn the_goldens_match_the_f64_reference() {
    for (name, scene, limits) in goldens() {
        let (_, _, levels) = golden(&name);
        let reference = Reference::new(&scene, HitMode::Near, Slack::default());
        let report = reference
            .check_levels(scene.white(), &levels, LEVEL_TOLERANCE)
            .unwrap_or_else(|e| panic!("{name}: {e}"));
        println!("{name}: {report:?}");
        assert!(
            report.edges <= limits.edges && report.loose <= limits.loose,
            "{name}: the reference leaves too much open: {report:?}, limits {limits:?}"
        );
    }
}

#[test]
fn the_goldens_show_what_model_md_says() {
    // Figs 7 to 10: no visible point is lit, so a flat disc of k*A = 0.45
    // on the background A = 0.9, white = k*A + a = 6.45: levels 18 and 36.
    for n in 7..=10 {
        let levels: std::collections::BTreeSet<u8> =
            golden(&format!("fig{n}")).2.into_iter().collect();
        assert_eq!(levels.into_iter().collect::<Vec<_>>(), [18, 36], "fig{n}");
    }
    // Fig 9 is the same scene as fig 8.
    assert_eq!(golden("fig8"), golden("fig9"));
    // Fig 1 is lit from below (light toward +y, y down): its brightest
    // pixel lies below the sphere's centre, near (109, 109).
    let fig1 = golden("fig1").2;
    let brightest = (0..fig1.len()).max_by_key(|&k| fig1[k]).unwrap();
    assert!(brightest / 200 > 109, "brightest row {}", brightest / 200);
}

/// The gallery golden puts the gloss term under the reference check: many
/// of its decided pixels are lit points of glossy spheres (`s > 0`), some
/// of them in a highlight (`Cgl` near 1, where the gloss term dominates).
#[test]
fn the_gallery_golden_exercises_the_gloss_term() {
    let scene = gallery();
    let reference = Reference::new(&scene, HitMode::Near, Slack::default());
    let floor = f64::from(scene.ambient.surface_ambient * scene.ambient.ambient);
    let (mut lit_glossy, mut highlight) = (0, 0);
    for j in 0..scene.camera.height {
        for i in 0..scene.camera.width {
            if let Expect::Hit { sphere, lo, .. } = reference.expect(i, j) {
                let m = scene.spheres[sphere].material;
                if m.specular > 0.0 && lo > floor {
                    lit_glossy += 1;
                    // Brighter than the diffuse term alone can make it.
                    let diffuse_max = floor + f64::from(m.albedo * (1.0 - m.specular));
                    highlight += usize::from(lo > diffuse_max);
                }
            }
        }
    }
    println!("gallery: {lit_glossy} lit glossy pixels, {highlight} in a highlight");
    assert!(
        lit_glossy > 2_000 && highlight > 300,
        "{lit_glossy}, {highlight}"
    );
}
