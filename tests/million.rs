//! The cloud of 2^20 spheres (`benches/cloud.rs`) through the host
//! frame (caller storage, tiles, light grid), at sampled pixels against
//! the independent `f64` reference, which tests every sphere for every
//! ray and shadow ray. The reference costs two million sphere tests per
//! pixel, so the sample is small (96 pixels, most of them on the cloud)
//! but spread over the whole image. The cloud's spheres overlap, and the
//! reference calls most of these pixels edges (two or three spheres within
//! its error bounds of the nearest), where it checks the brightness range
//! and the miss or hit, not the exact shading.

use spherecast::HostFrame;
use spherecast_core::{HitMode, Kernel};
use spherecast_testkit::reference::{Expect, Reference, Slack};

#[test]
fn the_million_sphere_cloud_matches_the_reference_at_sampled_pixels() {
    let scene = spherecast_tests::cloud::scene(1 << 20, spherecast_tests::cloud::SEED);
    let frame = HostFrame::new(&scene, HitMode::Near).unwrap();
    let reference = Reference::new(&scene, HitMode::Near, Slack::default());
    let (w, h) = (frame.width(), frame.height());
    let mut row = vec![0.0f32; w as usize];
    let (mut hits, mut lit, mut checked) = (0, 0, 0);
    // A seeded spread of pixels: rows and columns by a Weyl sequence,
    // three quarters of them within the cloud's image (its radius is
    // about 370 pixels around the centre).
    let mut state = 0.5f64;
    let mut next = || {
        state = (state + 0.618_033_988_749_895) % 1.0;
        state
    };
    for k in 0..96 {
        let span = if k % 4 == 3 { 1.0 } else { 0.7 };
        let j = ((0.5 + (next() - 0.5) * span) * f64::from(h)) as u32;
        let i = ((0.5 + (next() - 0.5) * span) * f64::from(w)) as u32;
        frame.render_row(Kernel::Simd, j, &mut row).unwrap();
        let b = row[i as usize];
        match reference.check(i, j, b) {
            // A sphere, clearly or within rounding of an edge.
            Ok(Expect::Hit { .. } | Expect::Edge { .. })
                if b != reference_background(&reference) =>
            {
                hits += 1;
                lit += usize::from(f64::from(b) > 0.5 * 0.9 + 1e-3);
            }
            Ok(_) => {}
            Err(e) => panic!("{e}"),
        }
        checked += 1;
    }
    assert_eq!(checked, 96);
    // Not vacuous: most samples see a sphere, some of them lit.
    assert!(hits >= 48, "{hits} of {checked} samples hit a sphere");
    assert!(lit >= 3, "{lit} lit");
}

/// The brightness of a miss (the scene's ambient `A`).
fn reference_background(_: &Reference) -> f32 {
    0.9
}
