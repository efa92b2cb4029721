//! Analytic checks of the model through the public API, for both kernels:
//! each expected value is worked out by hand from MODEL.md's equations.

use spherecast_core::{
    Camera, Frame, HitMode, Kernel, Material, Scene, Sphere, Tone, Vec3, figure,
};
use spherecast_testkit::assert_close;

type Scene8 = Scene<8>;

fn render(scene: &Scene8, hit: HitMode, kernel: Kernel) -> Vec<f32> {
    let frame = Frame::new(scene, hit).expect("valid scene");
    let mut out = vec![0.0; frame.pixel_count()];
    frame.render(kernel, &mut out).unwrap();
    out
}

fn scene(camera: Camera, light: Vec3, spheres: &[Sphere]) -> Scene8 {
    let mut s = Scene::new(camera, light);
    for &sphere in spheres {
        s.push(sphere).unwrap();
    }
    s
}

/// Brightness of the centre pixel of a 3x3 image looking at a sphere
/// straight ahead: its ray is the axis, which meets the sphere where the
/// normal points back at the eye (m = v = (0, 0, -1)).
fn centre_pixel(light: Vec3, material: Material, kernel: Kernel) -> f32 {
    let s = scene(
        Camera::new(Vec3::ZERO, 10.0, 3, 3),
        light,
        &[Sphere::new(Vec3::new(0.0, 0.0, 50.0), 10.0, material)],
    );
    render(&s, HitMode::Near, kernel)[4]
}

#[test]
fn lambert_brightness_at_sixty_degrees() {
    // l at 60 degrees from the normal m = (0, 0, -1): m.l = 1/2, so
    // B = k*A + a * (m.l) = 0.45 + 2 * 0.5.
    let light = Vec3::new(3f32.sqrt() / 2.0, 0.0, -0.5);
    for kernel in Kernel::ALL {
        let b = centre_pixel(light, Material::matte(2.0), kernel);
        assert_close!(b, 1.45, 1e-5, "{kernel:?}: B");
    }
}

#[test]
fn gloss_brightness_at_sixty_degrees() {
    // m.l = 1/2, m.v = 1, v.l = 1/2: Cgl = 2 * 1/2 * 1 - 1/2 = 1/2, so with
    // s = 0.6, n = 3: B = 0.45 + 2 * (0.6 * 1/8 + 0.4 * 1/2) = 1.0.
    let light = Vec3::new(3f32.sqrt() / 2.0, 0.0, -0.5);
    for kernel in Kernel::ALL {
        let b = centre_pixel(light, Material::glossy(2.0, 0.6, 3.0), kernel);
        assert_close!(b, 1.0, 1e-5, "{kernel:?}: B");
    }
}

#[test]
fn point_facing_away_from_the_light_gets_the_surface_ambient() {
    let light = Vec3::new(0.0, 0.0, 1.0); // behind the sphere
    for kernel in Kernel::ALL {
        let b = centre_pixel(light, Material::matte(2.0), kernel);
        assert_eq!(b, 0.45, "{kernel:?}");
    }
}

#[test]
fn sphere_behind_the_eye_is_invisible() {
    let s = scene(
        Camera::new(Vec3::ZERO, 20.0, 21, 13),
        Vec3::new(0.0, 0.0, -1.0),
        &[Sphere::new(
            Vec3::new(0.0, 0.0, -50.0),
            30.0,
            Material::matte(1.0),
        )],
    );
    for kernel in Kernel::ALL {
        let image = render(&s, HitMode::Near, kernel);
        assert!(image.iter().all(|&b| b == 0.9), "{kernel:?}: {image:?}");
    }
}

#[test]
fn eye_inside_a_sphere_sees_it_in_shadow() {
    // The eye sits inside; every ray hits the far wall from inside, where
    // m.v < 0: shadowed, B = k*A, even though the light (along +z, the way
    // the eye looks) shines on the outside of that wall.
    let s = scene(
        Camera::new(Vec3::new(1.0, 2.0, 3.0), 10.0, 19, 11),
        Vec3::new(0.0, 0.0, 1.0),
        &[Sphere::new(Vec3::ZERO, 40.0, Material::matte(3.0))],
    );
    for kernel in Kernel::ALL {
        let image = render(&s, HitMode::Near, kernel);
        assert!(image.iter().all(|&b| b == 0.45), "{kernel:?}: {image:?}");
        // The far mode has no inside rule: the lit part of the wall shows.
        let far = render(&s, HitMode::Far, kernel);
        assert!(
            far.iter().any(|&b| b > 0.45),
            "{kernel:?}: far mode all dark"
        );
    }
}

/// A sphere ahead, lit from 45 degrees to the right and from the eye's
/// side; `blocker` is placed on the shadow ray of the centre pixel's point.
fn shadow_scene(blocker_offset: Vec3) -> Scene8 {
    let light = Vec3::new(1.0, 0.0, -1.0);
    let seen = Vec3::new(0.0, 0.0, 80.0); // the point the centre ray meets
    let blocker = seen + light.normalize() * 30.0 + blocker_offset;
    scene(
        Camera::new(Vec3::ZERO, 10.0, 3, 3),
        light,
        &[
            Sphere::new(Vec3::new(0.0, 0.0, 100.0), 20.0, Material::matte(1.0)),
            Sphere::new(blocker, 5.0, Material::matte(1.0)),
        ],
    )
}

#[test]
fn sphere_between_the_light_and_another_casts_a_shadow() {
    for kernel in Kernel::ALL {
        let shadowed = render(&shadow_scene(Vec3::ZERO), HitMode::Near, kernel)[4];
        assert_eq!(shadowed, 0.45, "{kernel:?}: the blocker should shadow");
        // Moved aside (20 units, four radii), it no longer does:
        // B = k*A + a * cos 45.
        let lit = render(
            &shadow_scene(Vec3::new(0.0, 20.0, 0.0)),
            HitMode::Near,
            kernel,
        )[4];
        let expected = 0.45 + std::f32::consts::FRAC_1_SQRT_2;
        assert_close!(lit, expected, 1e-5, "{kernel:?}: B");
    }
}

/// Mean column and row of the pixels that show a sphere.
fn centroid(image: &[f32], width: usize, background: f32) -> (f32, f32) {
    let (mut sx, mut sy, mut n) = (0.0, 0.0, 0.0);
    for (k, &b) in image.iter().enumerate() {
        if b != background {
            sx += (k % width) as f32;
            sy += (k / width) as f32;
            n += 1.0;
        }
    }
    assert!(n > 0.0, "nothing visible");
    (sx / n, sy / n)
}

#[test]
fn pan_right_brings_an_object_on_the_right_toward_the_centre() {
    let size = 101; // centre column and row: 50
    let base = scene(
        Camera::new(Vec3::ZERO, 50.0, size, size),
        Vec3::new(0.0, 0.0, -1.0),
        &[Sphere::new(
            Vec3::new(30.0, 0.0, 100.0),
            5.0,
            Material::matte(1.0),
        )],
    );
    for kernel in Kernel::ALL {
        let (x0, _) = centroid(&render(&base, HitMode::Near, kernel), size as usize, 0.9);
        assert!(
            x0 > 60.0,
            "{kernel:?}: object starts right of centre, at {x0}"
        );
        let mut panned = base.clone();
        panned.camera.pan(10.0);
        let (x1, _) = centroid(&render(&panned, HitMode::Near, kernel), size as usize, 0.9);
        assert!(
            x1 < x0 && x1 > 50.0,
            "{kernel:?}: pan 10 moved it from {x0} to {x1}"
        );
        // Panning by its bearing, atan(30 / 100), centres it.
        let mut centred = base.clone();
        centred.camera.pan(0.3f32.atan().to_degrees());
        let (x2, y2) = centroid(&render(&centred, HitMode::Near, kernel), size as usize, 0.9);
        assert_close!(x2, 50.0, 0.5, "{kernel:?}: centroid column");
        assert_close!(y2, 50.0, 0.5, "{kernel:?}: centroid row");
    }
}

#[test]
fn tilt_up_brings_an_object_above_toward_the_centre() {
    let size = 101;
    // y is down, so an object above the axis has y < 0.
    let base = scene(
        Camera::new(Vec3::ZERO, 50.0, size, size),
        Vec3::new(0.0, 0.0, -1.0),
        &[Sphere::new(
            Vec3::new(0.0, -30.0, 100.0),
            5.0,
            Material::matte(1.0),
        )],
    );
    for kernel in Kernel::ALL {
        let (_, y0) = centroid(&render(&base, HitMode::Near, kernel), size as usize, 0.9);
        assert!(
            y0 < 40.0,
            "{kernel:?}: object starts above centre, at row {y0}"
        );
        let mut tilted = base.clone();
        tilted.camera.tilt(10.0);
        let (_, y1) = centroid(&render(&tilted, HitMode::Near, kernel), size as usize, 0.9);
        assert!(
            y1 > y0 && y1 < 50.0,
            "{kernel:?}: tilt 10 moved it from {y0} to {y1}"
        );
        let mut centred = base.clone();
        centred.camera.tilt(0.3f32.atan().to_degrees());
        let (x2, y2) = centroid(&render(&centred, HitMode::Near, kernel), size as usize, 0.9);
        assert_close!(x2, 50.0, 0.5, "{kernel:?}: centroid column");
        assert_close!(y2, 50.0, 0.5, "{kernel:?}: centroid row");
    }
}

#[test]
fn track_moves_the_eye_and_the_retina_together() {
    // Tracking the eye and the sphere by the same vector changes nothing.
    let base = figure::<8>(1).unwrap();
    let mut moved = base.clone();
    let v = Vec3::new(64.0, -32.0, 128.0); // powers of two: exact sums
    moved.camera.track(v);
    moved.spheres[0].center += v;
    for kernel in Kernel::ALL {
        assert_eq!(
            render(&base, HitMode::Near, kernel),
            render(&moved, HitMode::Near, kernel),
            "{kernel:?}"
        );
    }
}

#[test]
fn far_mode_differs_from_near_on_a_glossy_sphere() {
    let fig8 = figure::<8>(8).unwrap();
    for kernel in Kernel::ALL {
        let near = render(&fig8, HitMode::Near, kernel);
        let far = render(&fig8, HitMode::Far, kernel);
        // Near: no visible point is lit (MODEL.md's figure notes), so the
        // disc is flat k*A; far: the back wall faces the light and shines.
        assert!(near.iter().all(|&b| b == 0.9 || b == 0.45), "{kernel:?}");
        let lit = far.iter().filter(|&&b| b > 0.45 && b != 0.9).count();
        assert!(lit > 1000, "{kernel:?}: only {lit} lit pixels in far mode");
    }
}

#[test]
fn figure_nine_equals_figure_eight() {
    let fig8 = figure::<8>(8).unwrap();
    let fig9 = figure::<8>(9).unwrap();
    assert_eq!(fig8, fig9);
    for kernel in Kernel::ALL {
        let a = Frame::new(&fig8, HitMode::Near).unwrap();
        let b = Frame::new(&fig9, HitMode::Near).unwrap();
        let mut pa = vec![0u8; a.pixel_count()];
        let mut pb = vec![0u8; b.pixel_count()];
        a.render_u8(kernel, Tone::Bound, &mut pa).unwrap();
        b.render_u8(kernel, Tone::Bound, &mut pb).unwrap();
        assert_eq!(pa, pb, "{kernel:?}");
    }
}

#[test]
fn figures_one_to_six_light_the_lower_side() {
    // L = (1, 5, 0) points down (+y) and a little right: on every visible
    // lit point m.l > 0, so lit pixels lie below the disc's centroid row.
    // Rendered at 4x (800 x 800, f x 4, the same framing): in fig 6 the lit
    // sliver is thinner than one pixel of the 200 x 200 figure.
    for n in 1..=6 {
        let mut s = figure::<8>(n).unwrap();
        s.camera.width *= 4;
        s.camera.height *= 4;
        s.camera.focal_length *= 4.0;
        let image = render(&s, HitMode::Near, Kernel::Scalar);
        let (_, cy) = centroid(&image, 800, 0.9);
        let lit: Vec<usize> = (0..image.len())
            .filter(|&k| image[k] > 0.45 && image[k] != 0.9)
            .collect();
        assert!(!lit.is_empty(), "fig {n}: nothing lit");
        let mean_row = lit.iter().map(|&k| (k / 800) as f32).sum::<f32>() / lit.len() as f32;
        assert!(
            mean_row > cy,
            "fig {n}: lit rows average {mean_row}, disc centre {cy}"
        );
    }
}

#[test]
fn figures_seven_to_ten_show_no_lit_point() {
    for n in 7..=10 {
        let s = figure::<8>(n).unwrap();
        for kernel in Kernel::ALL {
            let image = render(&s, HitMode::Near, kernel);
            assert!(
                image.iter().all(|&b| b == 0.9 || b == 0.45),
                "fig {n} {kernel:?}"
            );
            assert!(
                image.contains(&0.45),
                "fig {n} {kernel:?}: sphere not visible"
            );
        }
    }
}

#[test]
fn coincident_spheres_tie_to_the_first_listed_without_shadow_acne() {
    // Two spheres in the same place: every ray ties and the first listed
    // one's material shows. Each lit point of one also lies on the other's
    // surface, where the shadow ray leaves it (roots 0 and -2b): not
    // blocked, so the pair must render exactly as the first sphere alone.
    let bright = Sphere::new(
        Vec3::new(3.0, -2.0, 60.0),
        25.0,
        Material::glossy(4.0, 0.5, 3.0),
    );
    let dim = Sphere {
        material: Material::matte(0.5),
        ..bright
    };
    let light = Vec3::new(0.3, -0.5, -1.0);
    let camera = Camera::new(Vec3::ZERO, 20.0, 29, 17);
    for kernel in Kernel::ALL {
        for hit in [HitMode::Near, HitMode::Far] {
            for (first, second) in [(bright, dim), (dim, bright)] {
                let alone = render(&scene(camera, light, &[first]), hit, kernel);
                let pair = render(&scene(camera, light, &[first, second]), hit, kernel);
                assert!(alone.iter().any(|&b| b > 0.45 && b != 0.9), "nothing lit");
                assert_eq!(alone, pair, "{kernel:?} {hit:?}");
            }
        }
    }
}

#[test]
fn a_sphere_resting_on_another_keeps_its_lit_side() {
    // A small sphere resting on a large one, lit from straight above
    // (-y is up): the shadow ray of the small sphere's lit top never meets
    // the large sphere, so its lit pixels match the small sphere alone.
    let floor = Sphere::new(Vec3::new(0.0, 1030.0, 100.0), 1000.0, Material::matte(1.0));
    let ball = Sphere::new(
        Vec3::new(0.0, 20.0, 100.0),
        10.0,
        Material::glossy(2.0, 0.4, 7.0),
    );
    let light = Vec3::new(0.2, -1.0, 0.1);
    let camera = Camera::new(Vec3::ZERO, 60.0, 64, 48);
    for kernel in Kernel::ALL {
        let alone = render(&scene(camera, light, &[ball]), HitMode::Near, kernel);
        let resting = render(&scene(camera, light, &[floor, ball]), HitMode::Near, kernel);
        let mut compared = 0;
        for (k, (&a, &r)) in alone.iter().zip(&resting).enumerate() {
            if a > 0.45 && a != 0.9 {
                // Not bit-equal: the floor changes the frame's scale.
                assert_close!(r, a, 1e-5, "{kernel:?}: lit pixel {k} resting vs alone");
                compared += 1;
            }
        }
        assert!(compared > 50, "{kernel:?}: only {compared} lit pixels");
    }
}
