//! Properties of colour and anti-aliased renders, on random scenes from the
//! testkit's generators with random colours, backgrounds and 1 to 3
//! samples per pixel axis (`spherecast_testkit::scenes::coloured`):
//!
//! - every channel of both kernels lies within the independent `f64`
//!   reference's interval for the mean of the pixel's samples;
//! - the kernels agree with each other within `1e-4` of white wherever
//!   the reference decides every sample of the pixel;
//! - an exact translation, a 360-degree pan and a reordering of spheres
//!   (at one sample, away from depth ties) leave the picture identical;
//! - a grey scene's colour render repeats its grey render in every channel,
//!   bit for bit, at any sample count.
//!
//! `PROPTEST_CASES` sets the number of cases (default 64 here: each case
//! renders three channels of up to nine samples against the reference).

use proptest::prelude::*;
use spherecast_core::{Frame, HitMode, Kernel, Rgb};
use spherecast_testkit::budget::EdgeBudget;
use spherecast_testkit::reference::{Expect, Reference, Slack};
use spherecast_testkit::scenes::{
    Case, GRID, TestScene, coloured, crowd_case, ordinary_case, view_case,
};

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

fn rgb(scene: &TestScene, hit: HitMode, kernel: Kernel) -> Vec<Rgb> {
    let frame = Frame::new(scene, hit).expect("generated scenes are valid");
    let mut out = vec![Rgb::default(); frame.pixel_count()];
    frame.render_rgb(kernel, &mut out).expect("buffer fits");
    out
}

fn bits(image: &[Rgb]) -> Vec<[u32; 3]> {
    image
        .iter()
        .map(|c| c.to_array().map(f32::to_bits))
        .collect()
}

/// Colour scenes' images, every channel counted (a pixel is an edge in
/// a channel when a sample of it is undecided there, so a 3 x 3 pixel is
/// an edge more often). Measured: a mean share of 2.6-2.9% in six runs
/// of 1,000 cases (`PROPTEST_CASES=1000`).
static COLOUR_EDGES: EdgeBudget = EdgeBudget::new(0.1);

proptest! {
    #![proptest_config(config())]

    /// Every channel, both kernels, against the reference's mean.
    #[test]
    fn colour_pixels_match_the_reference(case in coloured(prop_oneof![ordinary_case(), view_case()].boxed())) {
        let (w, h) = (case.scene.camera.width, case.scene.camera.height);
        for kernel in Kernel::ALL {
            let image = rgb(&case.scene, case.hit, kernel);
            let mut edges = 0;
            for x in 0..3 {
                let reference = Reference::channel(&case.scene, case.hit, Slack::default(), x);
                let channel: Vec<f32> = image.iter().map(|c| c.to_array()[x]).collect();
                edges += reference
                    .check_mean_frame(case.scene.samples, &channel)
                    .map_err(|e| TestCaseError::fail(format!("{kernel:?} channel {x}: {e}")))?;
            }
            COLOUR_EDGES.charge(edges, 3 * (w * h) as usize, &format!("{kernel:?}"))?;
        }
    }

    /// Scalar and SIMD agree on every decided pixel of a colour scene.
    #[test]
    fn kernels_agree_in_colour(case in coloured(crowd_case())) {
        let scalar = rgb(&case.scene, case.hit, Kernel::Scalar);
        let simd = rgb(&case.scene, case.hit, Kernel::Simd);
        let white = Frame::new(&case.scene, case.hit).unwrap().white();
        let w = case.scene.camera.width;
        let reference: Vec<Reference> = (0..3)
            .map(|x| Reference::channel(&case.scene, case.hit, Slack::default(), x))
            .collect();
        for (k, (a, b)) in scalar.iter().zip(&simd).enumerate() {
            let (i, j) = (k as u32 % w, k as u32 / w);
            for (x, reference) in reference.iter().enumerate() {
                let (p, q) = (a.to_array()[x], b.to_array()[x]);
                if (p - q).abs() <= 1e-4 * white {
                    continue;
                }
                let (_, _, edge) = reference.expect_mean(i, j, case.scene.samples);
                prop_assert!(edge, "pixel ({}, {}) channel {}: scalar {} SIMD {}", i, j, x, p, q);
            }
        }
    }

    /// Moving everything by grid multiples is exact: the same bits.
    #[test]
    fn exact_translation_leaves_the_colour_picture_identical(
        case in coloured(view_case()),
        v in (-(1i32 << 20)..(1 << 20), -(1i32 << 20)..(1 << 20), -(1i32 << 20)..(1 << 20)),
    ) {
        let v = spherecast_core::Vec3::new(v.0 as f32, v.1 as f32, v.2 as f32) * GRID;
        let mut moved = case.scene.clone();
        moved.camera.eye += v;
        for s in moved.spheres.iter_mut() {
            s.center += v;
        }
        // Only when every addition was exact is the scene the same.
        let exact = moved.camera.eye - v == case.scene.camera.eye
            && moved.spheres.iter().zip(&case.scene.spheres).all(|(m, s)| m.center - v == s.center);
        prop_assume!(exact);
        for kernel in Kernel::ALL {
            prop_assert_eq!(
                bits(&rgb(&case.scene, case.hit, kernel)),
                bits(&rgb(&moved, case.hit, kernel))
            );
        }
    }

    /// A pan of exactly 360 degrees gives back the same rotation, so the
    /// same picture.
    #[test]
    fn a_full_turn_leaves_the_colour_picture_identical(case in coloured(ordinary_case())) {
        let mut turned = case.scene.clone();
        // Away from zero: `%` keeps the sign, so -10 and 350 are not the
        // same angle to the frame, and a turn toward zero was rejected by
        // the check below in about half the cases (more than proptest's
        // 1,024 rejects from 2,000 cases on).
        turned.camera.pan(if case.scene.camera.pan < 0.0 { -360.0 } else { 360.0 });
        // The same angles modulo 360 (in f64, as the frame reduces them):
        // the same frame.
        prop_assume!(f64::from(turned.camera.pan) % 360.0 == f64::from(case.scene.camera.pan) % 360.0);
        for kernel in Kernel::ALL {
            prop_assert_eq!(
                bits(&rgb(&case.scene, case.hit, kernel)),
                bits(&rgb(&turned, case.hit, kernel))
            );
        }
    }

    /// Sphere order changes a colour pixel only at a depth tie.
    #[test]
    fn sphere_order_does_not_change_the_colour_picture(
        (case, order) in coloured(ordinary_case()).prop_flat_map(|c| {
            let n = c.scene.spheres.len();
            (Just(c), Just((0..n).collect::<Vec<_>>()).prop_shuffle())
        })
    ) {
        let mut case = case;
        case.scene.samples = 1;
        let mut permuted = case.scene.clone();
        for (slot, &from) in permuted.spheres.iter_mut().zip(&order) {
            *slot = case.scene.spheres[from];
        }
        let reference = Reference::new(&case.scene, case.hit, Slack::default());
        let w = case.scene.camera.width;
        for kernel in Kernel::ALL {
            let before = bits(&rgb(&case.scene, case.hit, kernel));
            let after = bits(&rgb(&permuted, case.hit, kernel));
            for (k, (b, a)) in before.iter().zip(&after).enumerate() {
                if b == a {
                    continue;
                }
                let (i, j) = (k as u32 % w, k as u32 / w);
                let tie = matches!(
                    reference.expect(i, j),
                    Expect::Edge { spheres, .. } if spheres.len() >= 2
                );
                prop_assert!(tie, "{:?}: pixel ({}, {}) changed away from a depth tie", kernel, i, j);
            }
        }
    }

    /// A grey scene in colour is its grey picture in each channel.
    #[test]
    fn a_grey_scene_is_its_own_colour_twin(case in prop_oneof![ordinary_case(), crowd_case()], samples in 1u32..=3) {
        let mut case: Case = case;
        case.scene.samples = samples;
        prop_assert!(case.scene.is_grey());
        let frame = Frame::new(&case.scene, case.hit).unwrap();
        for kernel in Kernel::ALL {
            let mut grey = vec![0.0f32; frame.pixel_count()];
            frame.render(kernel, &mut grey).unwrap();
            let colour = rgb(&case.scene, case.hit, kernel);
            for (c, &b) in colour.iter().zip(&grey) {
                prop_assert_eq!(c.to_array().map(f32::to_bits), [b.to_bits(); 3]);
            }
        }
    }
}

/// A channel that every sample gives as 0 stays within rounding of 0 in
/// the pixel (the f32 sum of up to 256 offsets of -0.7: a bound of 1e-6
/// failed at 13 x 13 with 1.1e-6) and never goes below it, at any sample
/// count and on every kernel: the mean adds the samples as offsets from the background,
/// whose rounding once left such a pixel a few `eps` below zero (`-3e-7`
/// at 7 x 7 samples on a background of 0.7), and a brightness is never
/// negative.
#[test]
fn a_black_channel_never_goes_below_zero_under_any_samples() {
    use spherecast_core::{Ambient, Camera, Material, Sphere, Vec3};
    for samples in 1..=TestScene::MAX_SAMPLES {
        // A matte red sphere with no green filling the image, on a bright
        // background; no ambient on the surface, so its green is 0 (a
        // highlight would be white).
        let camera = Camera::new(Vec3::ZERO, 8.0, 8, 8);
        let mut scene = TestScene::new(camera, Vec3::new(-1.0, -1.0, -2.0));
        scene.ambient = Ambient {
            ambient: 1.0,
            surface_ambient: 0.0,
        };
        scene.background = Some(Rgb::new(0.7, 0.7, 0.7));
        scene.samples = samples;
        let red = Material::matte(1.0).with_color(Rgb::new(1.0, 0.0, 0.3));
        scene
            .push(Sphere::new(Vec3::new(0.0, 0.0, 10.0), 8.0, red))
            .unwrap();
        for kernel in [Kernel::Scalar, Kernel::Simd, Kernel::Binned] {
            let image = rgb(&scene, HitMode::Near, kernel);
            for (k, c) in image.iter().enumerate() {
                assert!(
                    (0.0..=1e-5).contains(&c.g) && c.r >= 0.0 && c.b >= 0.0,
                    "{kernel:?}, {samples} x {samples} samples, pixel {k}: {c:?}"
                );
            }
        }
    }
}
