//! Far and tiny spheres render as the exact mathematics says: every pixel
//! of scenes with a small angular radius (10^4 and 10^6 radii away, narrow
//! and wide lenses, panned and tilted views, the eye a hair from a surface,
//! specks 10^8 to 10^11 radii away) against an `f64` evaluation of the
//! model written here, independent of the kernels. `PRECISION_WORST=1`
//! prints each check's largest brightness error (`-- --nocapture`).
//!
//! The reference computes, per pixel ray, the exact distance `d` of each
//! sphere's centre from the ray. A kernel may disagree on hit or miss only
//! where `|d - r|` is within what `f32` rounding of the *result* allows:
//! `1e-4 r` plus a relative `f32` rounding of the centre's offset from the
//! view axis (its image position). Everywhere else hit and miss must match,
//! and away from the silhouette, the terminator and shadow edges the
//! brightness must match within `2e-3` of white (`1e-2` for the specks past
//! 10^9 radii, whose normals are off by some `eps^2 d / r`). The old
//! `b^2 - a2 c` form fails every scene here (the first one by 4 pixels of
//! width).

use glam::{DVec3, Vec3};
use spherecast_core::{Camera, Frame, HitMode, Kernel, Material, Scene, Sphere};

const EPS32: f64 = f32::EPSILON as f64 / 2.0;

#[derive(Clone, Copy)]
struct Ball {
    c: DVec3,
    r: f64,
    a: f64,
    s: f64,
    n: f64,
}

/// The model in `f64`, for one pixel ray.
struct Reference {
    eye: DVec3,
    cols: [DVec3; 3],
    f: f64,
    w: u32,
    h: u32,
    light: DVec3,
    ambient: f64,
    floor: f64,
    balls: Vec<Ball>,
}

/// What a pixel shows in exact arithmetic, and whether rounding may change
/// it.
struct Exact {
    /// The sphere seen, or `None` for the background.
    sphere: Option<usize>,
    /// Some sphere's silhouette passes within rounding of the ray: hit or
    /// miss may flip.
    edge: bool,
    /// The brightness, and whether rounding may move it across a branch
    /// (terminator, shadow edge, gloss cut-off).
    b: f64,
    smooth: bool,
}

impl Reference {
    fn new<const N: usize>(scene: &Scene<N>) -> Self {
        let cam = scene.camera;
        let (sp, cp) = f64::from(cam.pan).to_radians().sin_cos();
        let (st, ct) = f64::from(cam.tilt).to_radians().sin_cos();
        let cols = [
            DVec3::new(cp, 0.0, -sp),
            DVec3::new(st * sp, ct, st * cp),
            DVec3::new(ct * sp, -st, ct * cp),
        ];
        Self {
            eye: cam.eye.as_dvec3(),
            cols,
            f: f64::from(cam.focal_length),
            w: cam.width,
            h: cam.height,
            light: scene.light.as_dvec3().normalize(),
            ambient: f64::from(scene.ambient.ambient),
            floor: f64::from(scene.ambient.ambient * scene.ambient.surface_ambient),
            balls: scene
                .spheres
                .iter()
                .map(|s| Ball {
                    c: s.center.as_dvec3(),
                    r: f64::from(s.radius),
                    a: f64::from(s.material.albedo),
                    s: f64::from(s.material.specular),
                    n: f64::from(s.material.shininess),
                })
                .collect(),
        }
    }

    /// Rounding allowed in `|d - r|` for `ball`: relative `1e-4` of the
    /// radius, and a few `f32` roundings of the centre's offset from the
    /// view axis and of its distance (the sphere's place in the image).
    fn slack(&self, ball: &Ball) -> f64 {
        let oc = ball.c - self.eye;
        let forward = self.cols[2];
        let along = oc.dot(forward);
        let lateral = (oc - forward * along).length();
        1e-4 * ball.r + 8.0 * EPS32 * lateral + 8.0 * EPS32 * ball.r.max(1e-300)
    }

    fn pixel(&self, i: u32, j: u32) -> Exact {
        let q = DVec3::new(
            f64::from(i) + 0.5 - f64::from(self.w) / 2.0,
            f64::from(j) + 0.5 - f64::from(self.h) / 2.0,
            self.f,
        );
        let d = self.cols[0] * q.x + self.cols[1] * q.y + self.cols[2] * q.z;
        let a2 = d.dot(d);
        let mut best: Option<(usize, f64)> = None;
        let mut edge = false;
        for (k, ball) in self.balls.iter().enumerate() {
            let oc = self.eye - ball.c;
            let b = d.dot(oc);
            let perp = oc - d * (b / a2);
            let dist = perp.length();
            if (dist - ball.r).abs() <= self.slack(ball) {
                edge = true;
            }
            if dist > ball.r {
                continue;
            }
            let root = ((ball.r * ball.r - dist * dist) * a2).sqrt();
            let (t0, t1) = ((-b - root) / a2, (-b + root) / a2);
            let t = if t0 > 0.0 {
                t0
            } else if t1 > 0.0 {
                t1
            } else {
                continue;
            };
            if best.is_none_or(|(_, bt)| t < bt) {
                best = Some((k, t));
            }
        }
        let Some((k, t)) = best else {
            return Exact {
                sphere: None,
                edge,
                b: self.ambient,
                smooth: true,
            };
        };
        let ball = &self.balls[k];
        let p = self.eye + d * t;
        let m = (p - ball.c) / ball.r;
        let v = -d / a2.sqrt();
        let l = self.light;
        let (ml, mv, vl) = (m.dot(l), m.dot(v), v.dot(l));
        let mut smooth = ml.abs() > 1e-3 && mv.abs() > 1e-3;
        let mut lit = ml > 0.0 && mv >= 0.0;
        for (o, other) in self.balls.iter().enumerate() {
            if o == k || !lit {
                continue;
            }
            let w = p - other.c;
            let b = w.dot(l);
            let dist = (w - l * b).length();
            if (dist - other.r).abs() <= self.slack(other) + 1e-4 * other.r {
                smooth = false;
            }
            if dist <= other.r && -b + (other.r * other.r - dist * dist).sqrt() > 0.0 {
                lit = false;
            }
        }
        let b = if lit {
            let cgl = 2.0 * ml * mv - vl;
            let spec = if cgl > 0.0 {
                cgl.min(1.0).powf(ball.n)
            } else {
                0.0
            };
            if cgl.abs() < 1e-3 && ball.s > 0.0 {
                smooth = false;
            }
            self.floor + ball.a * (ball.s * spec + (1.0 - ball.s) * ml).min(1.0)
        } else {
            self.floor
        };
        Exact {
            sphere: Some(k),
            edge,
            b,
            smooth,
        }
    }
}

/// Renders `scene` with both kernels and checks every pixel; returns the
/// number of pixels the reference sees a sphere in.
fn check<const N: usize>(what: &str, scene: &Scene<N>) -> usize {
    check_within(what, scene, 2e-3)
}

/// [`check`] with the brightness of smooth pixels within `tolerance` of
/// white.
fn check_within<const N: usize>(what: &str, scene: &Scene<N>, tolerance: f64) -> usize {
    let reference = Reference::new(scene);
    let frame = Frame::new(scene, HitMode::Near).unwrap();
    let white = f64::from(frame.white());
    let (w, h) = (scene.camera.width, scene.camera.height);
    let mut hits = 0;
    for kernel in Kernel::ALL {
        let mut out = vec![0.0f32; frame.pixel_count()];
        frame.render(kernel, &mut out).unwrap();
        let (mut flips, mut edges, mut compared) = (0, 0, 0);
        let mut worst = 0.0f64;
        hits = 0;
        for j in 0..h {
            for i in 0..w {
                let got = f64::from(out[(j * w + i) as usize]);
                let exact = reference.pixel(i, j);
                hits += usize::from(exact.sphere.is_some());
                edges += usize::from(exact.edge);
                let got_hit = got != reference.ambient;
                if got_hit != exact.sphere.is_some() {
                    assert!(
                        exact.edge,
                        "{what}, {kernel:?}: pixel ({i}, {j}) = {got}, exact {} ({:?})",
                        exact.b, exact.sphere
                    );
                    flips += 1;
                    continue;
                }
                if exact.smooth && !exact.edge {
                    compared += 1;
                    worst = worst.max((got - exact.b).abs() / white);
                    assert!(
                        (got - exact.b).abs() <= tolerance * white,
                        "{what}, {kernel:?}: pixel ({i}, {j}) = {got}, exact {}: off by {:.2e} of white",
                        exact.b,
                        (got - exact.b).abs() / white
                    );
                }
            }
        }
        // The allowance is for rounding, not a licence: a handful of
        // pixels at most sit within it.
        assert!(
            edges * 50 <= (w * h) as usize,
            "{what}: {edges} edge pixels of {}",
            w * h
        );
        assert!(compared > 0, "{what}: nothing compared");
        let _ = flips;
        if std::env::var_os("PRECISION_WORST").is_some() {
            eprintln!("{what}, {kernel:?}: worst {worst:.2e} of white, {edges} edges");
        }
    }
    hits
}

fn scene(camera: Camera, light: Vec3, ambient: f32) -> Scene<4> {
    let mut s = Scene::new(camera, light);
    s.ambient.ambient = ambient;
    s
}

/// The telephoto view of a distant ball: 2000 radii away.
#[test]
fn telephoto_ball_is_not_fattened() {
    for radius in [5.0, 1.0] {
        let mut s = scene(
            Camera::new(Vec3::ZERO, 40000.0, 61, 61),
            Vec3::new(-1.0, -1.0, -2.0),
            1.0,
        );
        s.push(Sphere::new(
            Vec3::new(0.0, 0.0, 10000.0),
            radius,
            Material::matte(0.4),
        ))
        .unwrap();
        let hits = check("telephoto", &s);
        let frame = Frame::new(&s, HitMode::Near).unwrap();
        for kernel in Kernel::ALL {
            let mut row = vec![0.0f32; 61];
            frame.render_row(kernel, 6, &mut row).unwrap();
            assert_eq!(
                row[30], 1.0,
                "r = {radius}, {kernel:?}: pixel (30, 6) is background"
            );
        }
        if radius == 1.0 {
            assert_eq!(hits, 49, "the exact picture has 49 sphere pixels");
        }
    }
}

/// Spheres 10^4 and 10^6 radii away, under lenses that make them some ten
/// pixels wide (narrow) or about one pixel (wide), on and off the axis,
/// with the camera panned and tilted toward them.
#[test]
fn far_spheres_under_narrow_and_wide_lenses() {
    for distance in [1e4f32, 1e6] {
        for (pixels, name) in [(12.0f32, "narrow"), (1.5, "wide")] {
            for (pan, tilt) in [(0.0f32, 0.0f32), (23.0, -11.0)] {
                let r = 0.5f32;
                // The lens that makes the sphere `pixels` across.
                let f = pixels / (2.0 * r / distance);
                let mut camera = Camera::new(Vec3::new(3.0, -2.0, 1.0), f, 48, 40);
                camera.pan(pan);
                camera.tilt(tilt);
                let forward = (camera.rotation() * Vec3::Z).as_dvec3();
                let right = (camera.rotation() * Vec3::X).as_dvec3();
                let eye = camera.eye.as_dvec3();
                let d = f64::from(distance);
                let mut s = scene(camera, Vec3::new(-0.3, -1.0, -0.4), 0.9);
                // One on the axis, one off it by a third of the image.
                let off = f64::from(48.0 / 3.0 / f) * d;
                for (k, c) in [eye + forward * d, eye + forward * d + right * off]
                    .into_iter()
                    .enumerate()
                {
                    let m = Material::glossy(1.0, 0.4 * k as f32, 6.0);
                    s.push(Sphere::new(c.as_vec3(), r, m)).unwrap();
                }
                let what = format!("{name} lens, {distance} radii, pan {pan}, tilt {tilt}");
                let hits = check(&what, &s);
                assert!(hits > 0, "{what}: the spheres are in view");
            }
        }
    }
}

/// Spheres 10^8 to 10^11 radii away, ten pixels wide through the lens that
/// makes them so, on and off the axis, in units from 1e-15 to 1e15: past
/// about `1/eps` radii the anchor's residual depth outgrows the radius,
/// and the kernels drew such a sphere as nothing, a blob with a hole, or
/// the whole frame (`hit::perp2`).
#[test]
fn specks_past_a_million_radii_through_very_long_lenses() {
    for unit in [1e-15f64, 1.0, 1e15] {
        for radii in [1e8f64, 1e9, 1e10, 1e11] {
            let r = 0.5 * unit;
            let d = radii * r;
            let f = (10.0 / (2.0 / radii)) as f32;
            let mut s = scene(
                Camera::new(Vec3::ZERO, f, 40, 32),
                Vec3::new(-0.3, -1.0, -0.4),
                0.9,
            );
            let off = 40.0 / 3.0 / f64::from(f) * d;
            for (k, c) in [DVec3::new(0.0, 0.0, d), DVec3::new(off, 0.0, d)]
                .into_iter()
                .enumerate()
            {
                let m = Material::glossy(1.0, 0.4 * k as f32, 6.0);
                s.push(Sphere::new(c.as_vec3(), r as f32, m)).unwrap();
            }
            let what = format!("{radii:e} radii, unit {unit:e}");
            // Past 10^9 radii the normal, formed from the anchor's f32
            // residual, is off by some eps^2 radii / r (PRECISION_WORST:
            // up to 6.2e-3 of white at 10^10, 9.5e-4 at 10^11).
            let tolerance = if radii > 1e9 { 1e-2 } else { 2e-3 };
            let hits = check_within(&what, &s, tolerance);
            // Two discs about ten pixels across: some 150 pixels.
            assert!((100..=200).contains(&hits), "{what}: {hits} sphere pixels");
        }
    }
}

/// Two far spheres, one shadowing the other: the shadow's edge is where the
/// exact mathematics puts it.
#[test]
fn far_shadow_edges() {
    let d = 2e4f32;
    let r = 1.0f32;
    let f = 30.0 / (2.0 * r / d);
    let mut s = scene(
        Camera::new(Vec3::ZERO, f, 64, 64),
        Vec3::new(0.3, -0.2, -1.0),
        0.9,
    );
    let light = s.light.as_dvec3().normalize();
    let target = DVec3::new(0.0, 0.0, f64::from(d));
    s.push(Sphere::new(target.as_vec3(), r, Material::matte(1.0)))
        .unwrap();
    // A blocker toward the light, offset so its shadow cuts the target.
    let blocker = target + light * 3.0 + DVec3::new(0.6, 0.3, 0.0);
    s.push(Sphere::new(
        blocker.as_vec3(),
        0.5 * r,
        Material::matte(1.0),
    ))
    .unwrap();
    check("far shadow", &s);
}

/// The eye a millionth of a radius outside and inside a sphere's surface.
#[test]
fn eye_a_hair_from_the_surface() {
    for (gap, name) in [(1e-6f64, "outside"), (-1e-6, "inside")] {
        let r = 10.0f64;
        let mut s = scene(
            Camera::new(Vec3::ZERO, 20.0, 40, 30),
            Vec3::new(0.2, -1.0, -0.5),
            0.9,
        );
        let c = DVec3::new(0.0, 0.0, r * (1.0 + gap));
        s.push(Sphere::new(
            c.as_vec3(),
            r as f32,
            Material::glossy(1.0, 0.3, 4.0),
        ))
        .unwrap();
        s.push(Sphere::new(
            Vec3::new(6.0, 2.0, 40.0),
            3.0,
            Material::matte(1.0),
        ))
        .unwrap();
        check(name, &s);
    }
}
