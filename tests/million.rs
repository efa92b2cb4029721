//! The cloud of 2^20 spheres (`tests/host_support/cloud.rs`) through the
//! host's frame (a `FrameIn`: caller storage, screen tiles, light grid):
//!
//! at sampled pixels against the independent `f64` reference, which tests
//! every sphere for the camera ray and the shadow ray: two million sphere
//! tests a pixel (14 ms), so 600 pixels, spread over the cloud's image.
//! (Bit-for-bit equality with testing every sphere is checked on scenes
//! of up to 4096 spheres, `core/tests/large.rs`: at a million, the SIMD
//! kernel testing every sphere takes minutes a row.)

use spherecast::HostFrame;
use spherecast::render::{self, Threads};
use spherecast_core::{HitMode, Kernel};
use spherecast_testkit::reference::{Expect, Reference, Slack};

#[test]
fn the_million_sphere_cloud_matches_the_reference_and_every_sphere() {
    let scene = spherecast_tests::cloud::cloud(1 << 20, 1);
    let frame = HostFrame::new(&scene, HitMode::Near).unwrap();
    let (w, h) = (frame.width(), frame.height());
    let mut row = vec![0.0f32; w as usize];

    let reference = Reference::new(&scene, HitMode::Near, Slack::default());
    let background = scene.ambient.ambient;
    let (mut hits, mut lit) = (0, 0);
    // A seeded spread of pixels (a Weyl sequence), most of them inside
    // the cloud's image (a disc of about 370 pixels' radius).
    let mut state = 0.5f64;
    let mut next = || {
        state = (state + 0.618_033_988_749_895) % 1.0;
        state
    };
    const SAMPLES: usize = 600;
    for k in 0..SAMPLES {
        let span = if k % 4 == 3 { 1.0 } else { 0.65 };
        let j = ((0.5 + (next() - 0.5) * span) * f64::from(h)) as u32;
        let i = ((0.5 + (next() - 0.5) * span) * f64::from(w)) as u32;
        frame.render_row(Kernel::Simd, j, &mut row).unwrap();
        let b = row[i as usize];
        match reference.check(i, j, b) {
            Ok(Expect::Background) => {}
            Ok(_) if b != background => {
                hits += 1;
                lit += usize::from(b > 0.5 * background + 1e-3);
            }
            Ok(_) => {}
            Err(e) => panic!("{e}"),
        }
    }
    // Not vacuous: most samples see a sphere, some of them lit.
    assert!(
        hits >= SAMPLES / 2,
        "{hits} of {SAMPLES} samples hit a sphere"
    );
    assert!(lit >= 5, "{lit} of them lit");
}

#[test]
fn a_frame_prepared_on_two_threads_renders_the_same_image() {
    // 2^17 spheres: every pass of the preparation splits between the
    // threads (the sorts and the lists from 16 Ki records).
    let mut scene = spherecast_tests::cloud::cloud(1 << 17, 2);
    scene.camera.width = 256;
    scene.camera.height = 192;
    scene.camera.focal_length /= 4.0;
    let one = HostFrame::new(&scene, HitMode::Near).unwrap();
    let threads = Threads::new(2).unwrap();
    let mut two = HostFrame::new_on(&scene, HitMode::Near, &threads).unwrap();
    let image = |frame: &HostFrame| render::render(frame, Kernel::Simd, &threads).unwrap();
    let expected = image(&one);
    let background = scene.ambient.ambient;
    assert!(expected.iter().filter(|&&b| b != background).count() > 20_000);
    assert!(image(&two) == expected, "prepared on two threads");
    // Updated on two threads for a moved camera: as a new frame.
    scene.camera.eye.x += 40.0;
    two.update_on(&scene, HitMode::Near, &threads).unwrap();
    let moved = HostFrame::new(&scene, HitMode::Near).unwrap();
    assert!(image(&two) == image(&moved), "updated on two threads");
    assert!(image(&moved) != expected);
}
