//! Colour and anti-aliasing through the public API: a grey scene equals its
//! white-coloured twin in every channel, the colour terms are the model's,
//! samples average the model's sub-pixel rays, and the two kernels agree on
//! colour and samples as they do on grey.

use spherecast_core::{
    Camera, Encoding, Frame, HitMode, Kernel, Material, Rgb, Rgb565, Scene, Sphere, Tone, ToneMap,
    Vec3,
};

fn gallery(samples: u32) -> Scene<4> {
    let mut s = Scene::new(
        Camera::new(Vec3::new(0.0, -8.0, -60.0), 120.0, 61, 37),
        Vec3::new(-1.0, -2.0, -1.5),
    );
    s.samples = samples;
    s.push(Sphere::new(
        Vec3::new(-12.0, 0.0, 40.0),
        10.0,
        Material::glossy(1.0, 0.4, 12.0),
    ))
    .unwrap();
    s.push(Sphere::new(
        Vec3::new(12.0, 2.0, 45.0),
        9.0,
        Material::matte(0.8),
    ))
    .unwrap();
    s.push(Sphere::new(
        Vec3::new(0.0, 1010.0, 45.0),
        1000.0,
        Material::matte(0.7),
    ))
    .unwrap();
    s
}

fn tint(mut s: Scene<4>) -> Scene<4> {
    let colours = [
        Rgb::new(0.9, 0.2, 0.1),
        Rgb::new(0.1, 0.5, 0.9),
        Rgb::new(0.8, 0.8, 0.6),
    ];
    for (sphere, c) in s.spheres.iter_mut().zip(colours) {
        sphere.material.color = c;
    }
    s.background = Some(Rgb::new(0.05, 0.1, 0.3));
    s
}

fn rgb(frame: &Frame<4>, kernel: Kernel) -> Vec<Rgb> {
    let mut out = vec![Rgb::default(); frame.pixel_count()];
    frame.render_rgb(kernel, &mut out).unwrap();
    out
}

#[test]
fn a_grey_scene_equals_its_white_coloured_twin_bit_for_bit() {
    // The colour calls of a grey scene repeat its one channel exactly.
    for samples in [1, 2, 3] {
        let grey = gallery(samples);
        assert!(grey.is_grey());
        let frame = Frame::new(&grey, HitMode::Near).unwrap();
        for kernel in Kernel::ALL {
            let mut b = vec![0.0f32; frame.pixel_count()];
            frame.render(kernel, &mut b).unwrap();
            for (i, (c, &b)) in rgb(&frame, kernel).iter().zip(&b).enumerate() {
                assert_eq!(*c, Rgb::grey(b), "{kernel:?} samples {samples} pixel {i}");
            }
        }
    }
    // Through the colour kernel path: a scene whose only colour is one
    // tinted sphere renders every pixel off that sphere exactly as the grey
    // scene does (white colours change nothing, bit for bit).
    let grey = gallery(2);
    let mut one = grey.clone();
    one.spheres[1].material.color = Rgb::new(0.5, 0.25, 1.0);
    let (fg, fc) = (
        Frame::new(&grey, HitMode::Near).unwrap(),
        Frame::new(&one, HitMode::Near).unwrap(),
    );
    assert!(!fc.is_grey());
    for kernel in Kernel::ALL {
        let mut b = vec![0.0f32; fg.pixel_count()];
        fg.render(kernel, &mut b).unwrap();
        let c = rgb(&fc, kernel);
        let mut same = 0;
        for (i, (c, &b)) in c.iter().zip(&b).enumerate() {
            // Off the tinted sphere: equal; on it: red and green differ.
            assert!(
                *c == Rgb::grey(b) || c.r != c.g,
                "{kernel:?} pixel {i}: {c:?} vs {b}"
            );
            same += usize::from(*c == Rgb::grey(b));
        }
        assert!(same > c.len() / 2, "{kernel:?}: {same} of {}", c.len());
    }
}

#[test]
fn colour_tints_ambient_and_diffuse_but_not_the_highlight() {
    // One sphere straight ahead, lit from the eye: the centre pixel has
    // m.l = m.v = v.l = 1, so Cgl = 1 and spec = 1.
    let mut s: Scene<1> = Scene::new(
        Camera::new(Vec3::ZERO, 10.0, 1, 1),
        Vec3::new(0.0, 0.0, -1.0),
    );
    let c = Rgb::new(0.5, 0.25, 1.0);
    let (a, sp) = (0.8f32, 0.3f32);
    s.push(Sphere::new(
        Vec3::new(0.0, 0.0, 20.0),
        5.0,
        Material::glossy(a, sp, 4.0).with_color(c),
    ))
    .unwrap();
    let frame = Frame::new(&s, HitMode::Near).unwrap();
    let ka = s.ambient.ambient * s.ambient.surface_ambient;
    for kernel in Kernel::ALL {
        let got = rgb_one(&frame, kernel);
        for (x, cx) in [(got.r, c.r), (got.g, c.g), (got.b, c.b)] {
            // B_x = c_x (kA + a (1 - s) m.l) + a s spec
            let want = cx * (ka + a * (1.0 - sp)) + a * sp;
            assert!((x - want).abs() < 1e-5, "{kernel:?}: {x} vs {want}");
        }
    }
}

fn rgb_one(frame: &Frame<1>, kernel: Kernel) -> Rgb {
    let mut out = [Rgb::default()];
    frame.render_rgb(kernel, &mut out).unwrap();
    out[0]
}

#[test]
fn samples_average_the_sub_pixel_rays() {
    // A 1x1 image whose pixel is cut by a silhouette: with n x n samples the
    // pixel is the mean of the n^2 one-ray renders of the sub-pixel grid,
    // each rendered as its own 1-pixel image on the shifted retina point.
    let base = |samples: u32| {
        let mut s: Scene<1> = Scene::new(
            Camera::new(Vec3::ZERO, 2.0, 1, 1),
            Vec3::new(-0.3, -1.0, -1.0),
        );
        s.samples = samples;
        s.push(Sphere::new(
            Vec3::new(5.0, 0.4, 10.0),
            5.3,
            Material::glossy(1.0, 0.5, 3.0),
        ))
        .unwrap();
        s
    };
    for n in [2u32, 3, 4] {
        let frame = Frame::new(&base(n), HitMode::Near).unwrap();
        let mut mean = 0.0f64;
        let mut misses = 0;
        for v in 0..n {
            for u in 0..n {
                // Sample (u, v) looks along q = ((u + 0.5)/n - 1/2, ..., f);
                // pixel (u, v) of an n x n image at focal length n f looks
                // along n q: the same ray.
                let mut fine = base(1);
                fine.camera.width = n;
                fine.camera.height = n;
                fine.camera.focal_length = 2.0 * n as f32;
                let f = Frame::new(&fine, HitMode::Near).unwrap();
                let mut row = vec![0.0f32; n as usize];
                f.render_row(Kernel::Scalar, v, &mut row).unwrap();
                mean += f64::from(row[u as usize]);
                misses += usize::from(row[u as usize] == 0.9);
            }
        }
        mean /= f64::from(n * n);
        for kernel in Kernel::ALL {
            let mut px = [0.0f32];
            frame.render(kernel, &mut px).unwrap();
            assert!(
                (f64::from(px[0]) - mean).abs() < 1e-5,
                "n = {n}, {kernel:?}: {} vs {mean}",
                px[0]
            );
        }
        // The pixel is cut by the silhouette: some samples hit, some miss.
        let all = (n * n) as usize;
        assert!(
            0 < misses && misses < all,
            "n = {n}: {misses} of {all} samples miss"
        );
    }
}

#[test]
fn kernels_agree_on_colour_and_samples() {
    for samples in [1, 2, 4] {
        let frame = Frame::new(&tint(gallery(samples)), HitMode::Near).unwrap();
        let (s, v) = (rgb(&frame, Kernel::Scalar), rgb(&frame, Kernel::Simd));
        let white = frame.white();
        let mut worst = 0.0f32;
        for (a, b) in s.iter().zip(&v) {
            for (x, y) in [(a.r, b.r), (a.g, b.g), (a.b, b.b)] {
                worst = worst.max((x - y).abs() / white);
            }
        }
        assert!(worst < 1e-4, "samples {samples}: worst {worst:e} of white");
    }
}

#[test]
fn pixels_are_toned_encoded_and_packed_as_the_model_says() {
    let frame = Frame::new(&tint(gallery(1)), HitMode::Near).unwrap();
    let map = frame.bound_tone().with_encoding(Encoding::Srgb);
    let mut raw = vec![Rgb::default(); 61];
    frame.render_row_rgb(Kernel::Simd, 20, &mut raw).unwrap();
    let mut px8 = vec![[0u8; 3]; 61];
    frame
        .render_row_rgb8(Kernel::Simd, 20, Encoding::Srgb, &mut px8)
        .unwrap();
    let mut px565 = vec![0u16; 61];
    frame
        .render_row_rgb565(Kernel::Simd, 20, Encoding::Linear, &mut px565)
        .unwrap();
    let linear = frame.bound_tone();
    let srgb = |v: f64| {
        if v <= 0.0031308 {
            12.92 * v
        } else {
            1.055 * v.powf(1.0 / 2.4) - 0.055
        }
    };
    for i in 0..61 {
        let c = raw[i].to_array();
        for k in 0..3 {
            let v = (f64::from(c[k]) / f64::from(frame.white())).clamp(0.0, 1.0);
            let want = (255.0 * srgb(v)).round();
            assert!(
                (f64::from(px8[i][k]) - want).abs() <= 1.0,
                "pixel {i} channel {k}"
            );
        }
        let w = px565[i];
        let (r, g, b) = (w >> 11, (w >> 5) & 63, w & 31);
        let lv = |x: f32| f64::from(linear.value(x));
        assert!((f64::from(r) - (31.0 * lv(c[0])).round()).abs() <= 1.0);
        assert!((f64::from(g) - (63.0 * lv(c[1])).round()).abs() <= 1.0);
        assert!((f64::from(b) - (31.0 * lv(c[2])).round()).abs() <= 1.0);
        assert_eq!(Rgb565::default().0, 0);
    }
    // The same through render_pixels and a normalize map spans every
    // channel's range.
    let mut all = vec![[0u8; 3]; frame.pixel_count()];
    frame
        .render_pixels(Kernel::Simd, Tone::Normalize, Encoding::Linear, &mut all)
        .unwrap();
    let lo = all.iter().flatten().min().unwrap();
    let hi = all.iter().flatten().max().unwrap();
    assert_eq!((*lo, *hi), (0, 255));
    assert_eq!(map.encoding(), Encoding::Srgb);
    let _: ToneMap = linear;
}

/// A grey scene's RGB565 rows are rendered in three channels (one kernel
/// for a display firmware): every word must be the one its grey
/// brightness, rendered in one channel and toned on its own, packs to.
/// The background chunks are toned once, so the floor is left out: rows
/// above and below the two balls show none, and rows with and without
/// spheres are both checked, with every kernel.
#[test]
fn a_grey_scenes_rgb565_rows_pack_its_grey_brightness() {
    let mut scene = gallery(1);
    scene.spheres.pop();
    scene.background = Some(Rgb::grey(0.3));
    let frame = Frame::new(&scene, HitMode::Near).unwrap();
    assert!(frame.is_grey());
    let (w, h) = (frame.width() as usize, frame.height());
    let map = frame.bound_tone();
    for kernel in Kernel::ALL {
        for row in 0..h {
            let mut grey = vec![0.0f32; w];
            frame.render_row(kernel, row, &mut grey).unwrap();
            let mut words = vec![0u16; w];
            frame
                .render_row_rgb565(kernel, row, Encoding::Linear, &mut words)
                .unwrap();
            for (i, (&b, &word)) in grey.iter().zip(&words).enumerate() {
                assert_eq!(
                    word,
                    map.to_rgb565(Rgb::grey(b)),
                    "{kernel:?}: pixel ({i}, {row}), brightness {b}"
                );
            }
        }
    }
}
