//! Properties of the rendering model, checked with `proptest` on random
//! valid scenes, for both kernels.
//!
//! Tolerances. A pixel whose exact value is far from every discontinuity
//! of the picture must come out the same, within rounding, however the
//! scene is written down; a pixel whose ray grazes a silhouette, a shadow
//! edge, the terminator, the gloss cut-off or a depth tie may flip to the
//! other side. `spherecast_testkit::reference` says which pixels are which,
//! from error bounds in units of `f32` rounding (see its docs), so every
//! comparison below is one of:
//!
//! - **exact**: where the change of the scene is exact in `f32` (a
//!   translation by a multiple of the grid the scene lies on, a scale by a
//!   power of two, a pan that gives the same rotation matrix, a permutation
//!   away from depth ties) the frame is prepared from the same numbers, so
//!   the images must be identical to the bit;
//! - **within the reference**: otherwise both images must satisfy the
//!   reference of the original scene, widened by the measured size of the
//!   perturbation ([`Slack`]): background pixels exactly `A`, clear hits
//!   within the reference's interval (so the two images differ by at most
//!   its width), and only edge pixels free to flip (within the range of
//!   the spheres they may show). Failures print the pixel and the expected
//!   outcome; the case prints as a scene file.
//!
//! Edge pixels. Every property that checks images against the reference
//! also bounds the edge pixels it declared ([`EdgeBudget`]): over the run,
//! the mean of each image's share of edge pixels stays under a bound. The
//! means were measured in six runs of 1,000 cases per property
//! (`PROPTEST_CASES=1000`); each budget says its range.
//!
//! `PROPTEST_CASES` sets the number of cases (default 256 per property).

use proptest::prelude::*;
use proptest::test_runner::TestCaseError;
use spherecast_core::{Frame, HitMode, Kernel, Material, Tone, ToneMap, Vec3, figure};
use spherecast_testkit::budget::EdgeBudget;
use spherecast_testkit::reference::{EPS, Expect, Reference, Slack};
use spherecast_testkit::scenes::{
    Case, GRID, TestScene, crowd_case, extreme_case, ordinary_case, uniform, view_case,
};

fn config() -> ProptestConfig {
    let cases = std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(256);
    ProptestConfig {
        cases,
        ..ProptestConfig::default()
    }
}

fn render(scene: &TestScene, hit: HitMode, kernel: Kernel) -> Vec<f32> {
    let frame = Frame::new(scene, hit).expect("generated scenes are valid");
    let mut out = vec![0.0; frame.pixel_count()];
    frame.render(kernel, &mut out).expect("buffer fits");
    out
}

/// Ordinary scenes, no perturbation (`pixels_match_the_reference`).
/// Measured: a mean share of 1.4-2.3% a run.
static EXACT_EDGES: EdgeBudget = EdgeBudget::new(0.05);

/// Ordinary scenes scaled by an arbitrary factor (the rounding widens the
/// reference a little). Measured: 3.5-4.4%.
static SCALE_EDGES: EdgeBudget = EdgeBudget::new(0.08);

/// Pans that do not give the same matrix back (an angle's worth of
/// rounding). Measured: 1.4-2.7%.
static PAN_EDGES: EdgeBudget = EdgeBudget::new(0.10);

/// Sphere order: the reference's edges (depth ties among them) of the
/// unpermuted scene, the same scenes as `EXACT_EDGES`. Measured:
/// 0.2-0.3%.
static ORDER_EDGES: EdgeBudget = EdgeBudget::new(0.05);

/// Sphere order on scenes with two coincident spheres (the generator's
/// exact depth ties, 15% of its cases): there every pixel of the pair is
/// an edge by rights. Measured: 8.9-12.8%.
static COINCIDENT_ORDER_EDGES: EdgeBudget = EdgeBudget::new(0.35);

/// Translations by up to 10^4 round every coordinate by up to 5e-4, as
/// large as a small sphere's features (radii go down to 1/64): whole
/// images may be edge pixels. Measured: 30.8-33.2%.
static TRANSLATION_EDGES: EdgeBudget = EdgeBudget::new(0.45);

/// Extreme scenes: the eye on a sphere makes every pixel of it an edge
/// (its hit is within rounding of t = 0). Measured: 13.7-15.7%.
static EXTREME_EDGES: EdgeBudget = EdgeBudget::new(0.35);

/// Checks `image` against `reference` and charges its edge pixels to
/// `budget`.
fn check(
    reference: &Reference,
    image: &[f32],
    budget: &EdgeBudget,
    what: &str,
) -> Result<(), TestCaseError> {
    let edges = reference
        .check_frame(image)
        .map_err(|e| TestCaseError::fail(format!("{what}: {e}")))?;
    budget.charge(edges, image.len(), what)
}

fn bits(image: &[f32]) -> Vec<u32> {
    image.iter().map(|b| b.to_bits()).collect()
}

/// The two scenes must give the same picture: identical when `exact`,
/// else both within the reference of `original` widened by `slack`, its
/// edge pixels charged to `budget` (an exact comparison charges nothing).
fn same_picture(
    original: &Case,
    changed: &TestScene,
    exact: bool,
    slack: Slack,
    budget: &EdgeBudget,
) -> Result<(), TestCaseError> {
    let reference = Reference::new(&original.scene, original.hit, slack);
    for kernel in Kernel::ALL {
        let before = render(&original.scene, original.hit, kernel);
        let after = render(changed, original.hit, kernel);
        if exact {
            prop_assert_eq!(bits(&before), bits(&after), "{:?}: exact change", kernel);
        } else {
            check(&reference, &before, budget, &format!("{kernel:?} before"))?;
            check(
                &reference,
                &after,
                budget,
                &format!("{kernel:?} after {slack:?}"),
            )?;
        }
    }
    Ok(())
}

/// Every coordinate and radius of `scene` mapped by `to` (in `f64`,
/// rounded once to `f32`; the second argument is the axis, 3 for a
/// radius), and the largest rounding error in the original units, measured
/// through the inverse map `back`.
fn map_positions(
    scene: &TestScene,
    to: impl Fn(f64, usize) -> f64,
    back: impl Fn(f64, usize) -> f64,
) -> (TestScene, f64) {
    let mut worst = 0.0f64;
    let mut map = |x: f32, axis: usize| {
        let y = to(f64::from(x), axis) as f32;
        worst = worst.max((back(f64::from(y), axis) - f64::from(x)).abs());
        y
    };
    let mut out = scene.clone();
    let mut point = |v: Vec3| Vec3::new(map(v.x, 0), map(v.y, 1), map(v.z, 2));
    out.camera.eye = point(scene.camera.eye);
    for o in out.spheres.iter_mut() {
        o.center = point(o.center);
    }
    for o in out.spheres.iter_mut() {
        o.radius = map(o.radius, 3);
    }
    (out, worst)
}

/// The pan / tilt slack between two cameras: the largest difference of
/// their exact rotation matrices (a bound on the angle between rays).
fn rotation_slack(a: &TestScene, b: &TestScene) -> f64 {
    let angle = |s: &TestScene| (f64::from(s.camera.pan), f64::from(s.camera.tilt));
    let (ra, rb) = (
        spherecast_testkit::reference::rotation(angle(a).0, angle(a).1),
        spherecast_testkit::reference::rotation(angle(b).0, angle(b).1),
    );
    let mut worst = 0.0f64;
    for c in 0..3 {
        for k in 0..3 {
            worst = worst.max((ra[c][k] - rb[c][k]).abs());
        }
    }
    // Three columns can each add their difference to a ray.
    3.0 * worst
}

proptest! {
    #![proptest_config(config())]

    /// No NaN or infinity, background exactly `A`, every hit within the
    /// range of its sphere, for extreme but valid scenes of any size.
    #[test]
    fn extreme_scenes_are_finite_and_in_range(case in extreme_case()) {
        let reference = Reference::new(&case.scene, case.hit, Slack::default());
        for kernel in Kernel::ALL {
            let image = render(&case.scene, case.hit, kernel);
            prop_assert!(image.iter().all(|b| b.is_finite()), "{:?}: non-finite pixel", kernel);
            check(&reference, &image, &EXTREME_EDGES, &format!("{kernel:?}"))?;
        }
    }

    /// Background pixels are exactly `A`, hit pixels lie in
    /// `[k*A, k*A + a]` of the sphere they show (and within rounding of the
    /// `f64` model where nothing is close to an edge).
    #[test]
    fn pixels_match_the_reference(case in ordinary_case()) {
        let reference = Reference::new(&case.scene, case.hit, Slack::default());
        for kernel in Kernel::ALL {
            let image = render(&case.scene, case.hit, kernel);
            check(&reference, &image, &EXACT_EDGES, &format!("{kernel:?}"))?;
        }
    }

    /// Moving the eye and every sphere by a multiple of the grid the scene
    /// lies on is exact in `f32`, so the image is identical.
    #[test]
    fn exact_translation_leaves_the_image_identical(
        case in ordinary_case(),
        v in (-(1i32 << 23)..(1 << 23), -(1i32 << 23)..(1 << 23), -(1i32 << 23)..(1 << 23)),
    ) {
        let v = [v.0, v.1, v.2].map(|k| f64::from(k) * f64::from(GRID));
        let (moved, error) = map_positions(
            &case.scene,
            |x, axis| if axis < 3 { x + v[axis] } else { x },
            |y, axis| if axis < 3 { y - v[axis] } else { y },
        );
        prop_assert_eq!(error, 0.0, "a translation by grid multiples must be exact");
        same_picture(&case, &moved, true, Slack::default(), &EXACT_EDGES)?;
    }

    /// A translation by any vector rounds the new coordinates; the image
    /// stays within the reference widened by that rounding.
    #[test]
    fn translation_leaves_the_image_unchanged(
        case in ordinary_case(),
        v in (uniform(-1.0e4, 1.0e4), uniform(-1.0e4, 1.0e4), uniform(-1.0e4, 1.0e4)),
    ) {
        let v = [v.0, v.1, v.2];
        let (moved, error) = map_positions(
            &case.scene,
            |x, axis| if axis < 3 { x + v[axis] } else { x },
            |y, axis| if axis < 3 { y - v[axis] } else { y },
        );
        // Eye and centres both moved: their difference is off by twice
        // the worst rounding of one coordinate, in each of three axes.
        let slack = Slack { relative: 0.0, absolute: 2.0 * 3f64.sqrt() * error };
        same_picture(&case, &moved, false, slack, &TRANSLATION_EDGES)?;
    }

    /// Multiplying every position, radius and the eye by a power of two is
    /// exact, so the image is identical.
    #[test]
    fn power_of_two_scale_leaves_the_image_identical(case in ordinary_case(), e in -60i32..=60) {
        let k = 2.0f64.powi(e);
        let (scaled, error) = map_positions(&case.scene, |x, _| x * k, |y, _| y / k);
        prop_assert_eq!(error, 0.0);
        same_picture(&case, &scaled, true, Slack::default(), &EXACT_EDGES)?;
    }

    /// Any other factor rounds every coordinate once; the image stays
    /// within the reference widened by that rounding.
    #[test]
    fn scale_leaves_the_image_unchanged(
        case in ordinary_case(),
        k in uniform(-3.0, 3.0).prop_map(|e| 10f64.powf(e)),
    ) {
        let (scaled, error) = map_positions(&case.scene, |x, _| x * k, |y, _| y / k);
        let slack = Slack { relative: 0.0, absolute: 2.0 * 3f64.sqrt() * error };
        same_picture(&case, &scaled, false, slack, &SCALE_EDGES)?;
    }

    /// Permuting the spheres changes nothing, except where two spheres are
    /// at the same depth within rounding: there the first listed wins.
    #[test]
    fn sphere_order_does_not_matter(
        (case, order) in ordinary_case().prop_flat_map(|c| {
            let n = c.scene.spheres.len();
            (Just(c), Just((0..n).collect::<Vec<_>>()).prop_shuffle())
        })
    ) {
        let mut permuted = case.scene.clone();
        for (slot, &from) in permuted.spheres.iter_mut().zip(&order) {
            *slot = case.scene.spheres[from];
        }
        let reference = Reference::new(&case.scene, case.hit, Slack::default());
        let w = case.scene.camera.width;
        for kernel in Kernel::ALL {
            let before = render(&case.scene, case.hit, kernel);
            let after = render(&permuted, case.hit, kernel);
            // The exemption below trusts the reference's depth ties: it
            // must hold on the image and declare few edges.
            let coincident = case.scene.spheres.iter().enumerate().any(|(i, a)| {
                case.scene.spheres[..i]
                    .iter()
                    .any(|b| a.center == b.center && a.radius == b.radius)
            });
            let budget = if coincident { &COINCIDENT_ORDER_EDGES } else { &ORDER_EDGES };
            check(&reference, &before, budget, &format!("{kernel:?}"))?;
            for (k, (b, a)) in before.iter().zip(&after).enumerate() {
                if b.to_bits() == a.to_bits() {
                    continue;
                }
                let (i, j) = (k as u32 % w, k as u32 / w);
                let tie = matches!(
                    reference.expect(i, j),
                    Expect::Edge { spheres, .. } if spheres.len() >= 2
                );
                prop_assert!(tie, "{:?}: pixel ({}, {}) {} -> {} away from a depth tie (order {:?})",
                    kernel, i, j, b, a, order);
            }
        }
    }

    /// Panning by 360 degrees, or by `d` and back by `-d`, gives back the
    /// same rotation (to the bit when the angles add exactly) and so the
    /// same image.
    #[test]
    fn pan_round_trips_leave_the_image_unchanged(
        case in ordinary_case(),
        pan in prop_oneof![Just(None), uniform(-1.0e4, 1.0e4).prop_map(|p| Some(p as f32))],
        d in prop_oneof![Just(360.0f32), Just(-360.0), uniform(-720.0, 720.0).prop_map(|d| d as f32)],
    ) {
        let mut case = case;
        if let Some(p) = pan {
            case.scene.camera.pan = p;
        }
        let mut turned = case.scene.clone();
        if d.abs() == 360.0 {
            turned.camera.pan(d);
        } else {
            turned.camera.pan(d);
            turned.camera.pan(-d);
        }
        // The frame rotates the spheres with the rotation of the angles
        // reduced modulo 360 in f64: the same angles there, the same frame.
        let reduced = |c: &spherecast_core::Camera| {
            (f64::from(c.pan) % 360.0, f64::from(c.tilt) % 360.0)
        };
        let same_matrix = reduced(&turned.camera) == reduced(&case.scene.camera);
        let slack = Slack { relative: rotation_slack(&case.scene, &turned), absolute: 0.0 };
        // The angles differ by the rounding of one or two f32 additions.
        let step = (f64::from(case.scene.camera.pan.abs()) + f64::from(d.abs())) * EPS * 4.0;
        prop_assert!(slack.relative <= 3.0 * step.to_radians() + 1e-15,
            "pan drifted: {} vs {}", case.scene.camera.pan, turned.camera.pan);
        same_picture(&case, &turned, same_matrix, slack, &PAN_EDGES)?;
    }

    /// Rendering row by row gives exactly the pixels of the whole frame, in
    /// brightness and in both integer formats of the `bound` tone.
    #[test]
    fn row_streaming_equals_whole_frame(
        case in prop_oneof![view_case(), crowd_case(), extreme_case()]
    ) {
        let frame = Frame::new(&case.scene, case.hit).expect("valid");
        let (w, n) = (frame.width() as usize, frame.pixel_count());
        let tone = frame.bound_tone();
        prop_assert_eq!(tone, ToneMap::bound(case.scene.white()));
        for kernel in Kernel::ALL {
            let mut whole = vec![0.0f32; n];
            frame.render(kernel, &mut whole).unwrap();
            let (mut u8s, mut u16s) = (vec![0u8; n], vec![0u16; n]);
            frame.render_u8(kernel, Tone::Bound, &mut u8s).unwrap();
            frame.render_u16(kernel, Tone::Bound, &mut u16s).unwrap();
            let (mut row, mut row8, mut row16) = (vec![0.0f32; w], vec![0u8; w], vec![0u16; w]);
            for j in 0..frame.height() {
                let at = j as usize * w..(j as usize + 1) * w;
                frame.render_row(kernel, j, &mut row).unwrap();
                frame.render_row_u8(kernel, j, &mut row8).unwrap();
                frame.render_row_u16(kernel, j, &mut row16).unwrap();
                prop_assert_eq!(bits(&row), bits(&whole[at.clone()]), "{:?} row {}", kernel, j);
                let expect8: Vec<u8> = row.iter().map(|&b| tone.to_u8(b)).collect();
                let expect16: Vec<u16> = row.iter().map(|&b| tone.to_u16(b)).collect();
                prop_assert_eq!(&row8, &expect8, "{:?} row {} (u8)", kernel, j);
                prop_assert_eq!(&row8[..], &u8s[at.clone()], "{:?} row {} (frame u8)", kernel, j);
                prop_assert_eq!(&row16, &expect16, "{:?} row {} (u16)", kernel, j);
                prop_assert_eq!(&row16[..], &u16s[at], "{:?} row {} (frame u16)", kernel, j);
            }
        }
    }

    /// `normalize` maps the darkest pixel to 0 and the brightest to full
    /// scale, unless the frame is flat (then everything is 0).
    #[test]
    fn normalize_spans_the_full_range(case in prop_oneof![view_case(), extreme_case()]) {
        let frame = Frame::new(&case.scene, case.hit).expect("valid");
        let n = frame.pixel_count();
        for kernel in Kernel::ALL {
            let mut b = vec![0.0f32; n];
            frame.render(kernel, &mut b).unwrap();
            let lo = b.iter().copied().fold(f32::INFINITY, f32::min);
            let hi = b.iter().copied().fold(f32::NEG_INFINITY, f32::max);
            let (mut u8s, mut u16s) = (vec![0u8; n], vec![0u16; n]);
            frame.render_u8(kernel, Tone::Normalize, &mut u8s).unwrap();
            frame.render_u16(kernel, Tone::Normalize, &mut u16s).unwrap();
            if lo < hi {
                prop_assert_eq!(u8s.iter().min(), Some(&0), "{:?}", kernel);
                prop_assert_eq!(u8s.iter().max(), Some(&255), "{:?}", kernel);
                prop_assert_eq!(u16s.iter().min(), Some(&0), "{:?}", kernel);
                prop_assert_eq!(u16s.iter().max(), Some(&65535), "{:?}", kernel);
            } else {
                prop_assert!(u8s.iter().all(|&p| p == 0), "{:?}: flat frame", kernel);
                prop_assert!(u16s.iter().all(|&p| p == 0), "{:?}: flat frame", kernel);
            }
            let map = ToneMap::normalize_frame(&b);
            let expect: Vec<u8> = b.iter().map(|&x| map.to_u8(x)).collect();
            prop_assert_eq!(u8s, expect, "{:?}: two-pass normalize equals the f32 one", kernel);
        }
    }
}

/// The figures at awkward sizes (one pixel, widths that are not a multiple
/// of eight) render finite pixels that satisfy the reference.
#[test]
fn figures_at_awkward_sizes() {
    let (mut edges, mut pixels) = (0, 0);
    for n in spherecast_core::FIGURES {
        for (w, h) in [(1, 1), (7, 3), (9, 1), (1, 9), (17, 5), (31, 33)] {
            let mut scene: TestScene = figure(n).unwrap();
            // Keep the field of view: scale the focal length with the width.
            scene.camera.focal_length *= w as f32 / 200.0;
            scene.camera.width = w;
            scene.camera.height = h;
            for hit in [HitMode::Near, HitMode::Far] {
                let reference = Reference::new(&scene, hit, Slack::default());
                for kernel in Kernel::ALL {
                    let image = render(&scene, hit, kernel);
                    match reference.check_frame(&image) {
                        Ok(e) => edges += e,
                        Err(e) => panic!("fig{n} {w}x{h} {hit:?} {kernel:?}: {e}"),
                    }
                    pixels += image.len();
                }
            }
        }
    }
    println!("{edges} edge pixels of {pixels}");
    // Measured: no edge pixel in 45,920 (one sphere per figure, and no
    // ray of these sizes grazes it within rounding). A few may appear if
    // a kernel change moves the figures' framing; many would mean the
    // reference stopped deciding.
    assert!(edges <= 16, "{edges} edge pixels of {pixels}");
}

/// The reference is not vacuous: on fig 1 almost every pixel is decided
/// (background or a hit with a narrow interval), and an image of the wrong
/// model (the far hit) fails it.
#[test]
fn reference_decides_most_pixels_and_rejects_a_wrong_image() {
    let scene: TestScene = figure(1).unwrap();
    let reference = Reference::new(&scene, HitMode::Near, Slack::default());
    let (mut background, mut hits, mut edges) = (0, 0, 0);
    for j in 0..200 {
        for i in 0..200 {
            match reference.expect(i, j) {
                Expect::Background => background += 1,
                Expect::Hit { lo, hi, .. } => {
                    assert!(
                        hi - lo < 1e-3 * f64::from(scene.white()),
                        "wide interval {lo}..{hi}"
                    );
                    hits += 1;
                }
                Expect::Edge { .. } => edges += 1,
            }
        }
    }
    // Fig 1's sphere covers about 400 pixels of its wide-angle view.
    assert!(
        background > 39_000 && hits > 350,
        "{background} background, {hits} hits"
    );
    assert!(edges < 20, "{edges} edge pixels of 40000");
    for kernel in Kernel::ALL {
        let near = render(&scene, HitMode::Near, kernel);
        assert_eq!(reference.check_frame(&near), Ok(edges), "{kernel:?}");
        let far = render(&scene, HitMode::Far, kernel);
        assert!(
            reference.check_frame(&far).is_err(),
            "{kernel:?}: far image passed"
        );
    }
}

/// Found by `extreme_scenes_are_finite_and_in_range` (shrunk): a sphere of
/// radius 2.4 next to the eye, inside a sphere of radius `1e30`. Scaled
/// into the unit ball the small sphere's `c = |oc|^2 - r^2` is about
/// `1e-60`, which rounds to 0 in `f32`, and a ray that misses it "hit" it
/// at `t ~ 1e-30`. Spheres that small relative to the scene are not drawn
/// (`Frame::new`'s limit); the pixel shows the big sphere.
#[test]
fn a_sphere_too_small_for_f32_is_not_hit() {
    let mut scene: TestScene = spherecast_core::Scene::new(
        spherecast_core::Camera {
            tilt: -33.125,
            ..spherecast_core::Camera::new(Vec3::ZERO, 0.25, 1, 1)
        },
        Vec3::new(0.0, 0.0, 1.0),
    );
    let center = Vec3::new(0.0, 1.09375, 1.671875);
    for (center, radius, material) in [
        (
            Vec3::new(-2.5625, 1.09375, 1.671875),
            2.4375,
            Material::matte(0.0),
        ),
        (center, 1e30, Material::glossy(0.125, 0.0625, 1.0)),
    ] {
        scene
            .push(spherecast_core::Sphere::new(center, radius, material))
            .unwrap();
    }
    let reference = Reference::new(&scene, HitMode::Far, Slack::default());
    assert!(matches!(
        reference.expect(0, 0),
        Expect::Hit { sphere: 1, .. }
    ));
    for kernel in Kernel::ALL {
        let image = render(&scene, HitMode::Far, kernel);
        // One pixel, decided: no edge.
        assert_eq!(reference.check_frame(&image), Ok(0), "{kernel:?}");
    }
}
