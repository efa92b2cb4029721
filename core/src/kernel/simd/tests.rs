//! The bins must never change a pixel: the SIMD kernel through the screen
//! and light bins against the same kernel testing every sphere, bit for
//! bit, on random scenes and on scenes built to put rays and shadow rays
//! within rounding of a sphere's silhouette (where a padding too thin
//! would show). The binned scalar kernel, the same search one ray at a
//! time, is held to the scalar reference on the same scenes, bit for bit.

use glam::{DVec3, Vec3};

use super::{CHUNK, RowState, Search, render_span_with};
use crate::kernel::{Span, binned, scalar};
use crate::shade::Paint;
use crate::{Camera, Frame, HitMode, Material, Scene, Sphere};

const N: usize = 48;
const MAX_WIDTH: usize = 64;

/// A small seeded generator (splitmix64), so that every run sees the
/// same scenes.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Uniform in `[lo, hi)`.
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        let unit = (self.next() >> 40) as f32 / (1u64 << 24) as f32;
        lo + (hi - lo) * unit
    }

    /// Log-uniform in `[lo, hi)`.
    fn log_range(&mut self, lo: f32, hi: f32) -> f32 {
        libm::expf(self.range(libm::logf(lo), libm::logf(hi)))
    }

    fn below(&mut self, n: u32) -> u32 {
        (self.next() % u64::from(n)) as u32
    }

    fn vec(&mut self, r: f32) -> Vec3 {
        Vec3::new(self.range(-r, r), self.range(-r, r), self.range(-r, r))
    }

    fn unit(&mut self) -> DVec3 {
        loop {
            let v = self.vec(1.0).as_dvec3();
            if v.length_squared() > 1e-3 && v.length_squared() <= 1.0 {
                return v.normalize();
            }
        }
    }

    fn material(&mut self) -> Material {
        let shininess = match self.below(4) {
            0 => self.below(9) as f32,
            1 => self.below(40) as f32 * 0.5,
            _ => self.range(0.0, 200.0),
        };
        Material::glossy(self.range(0.0, 4.0), self.range(0.0, 1.0), shininess)
    }
}

/// What the comparison saw, so that a test can check it was not vacuous.
#[derive(Default)]
struct Seen {
    pixels: usize,
    hit: usize,
    lit: usize,
}

/// Renders every row both ways and asserts equal bits.
fn assert_same(frame: &Frame<N>, what: impl core::fmt::Display, seen: &mut Seen) {
    let w = frame.width() as usize;
    let mut binned = [0.0f32; MAX_WIDTH];
    let mut every = [0.0f32; MAX_WIDTH];
    for j in 0..frame.height() {
        // Whole rows, and a span that starts mid-row (as the toned
        // renderers do), which clips the row's boxes.
        for x0 in [0, w / 3] {
            let (b, e) = (&mut binned[x0..w], &mut every[x0..w]);
            let (pre, bins) = (frame.prepared(), frame.bins().unwrap());
            render_span_with(pre, bins, j, x0 as u32, b, Search::Binned);
            render_span_with(pre, bins, j, x0 as u32, e, Search::Every);
            for (i, (b, e)) in b.iter().zip(e.iter()).enumerate() {
                assert!(
                    b.to_bits() == e.to_bits(),
                    "{what}: pixel ({}, {j}): binned {b}, every sphere {e}",
                    x0 + i
                );
            }
        }
        // The binned scalar kernel against the reference: each span with a
        // row state of its own, then the row's spans sharing one state as
        // the toned renderers share it (the span from w / 3 first, so that
        // the whole row's spans must find its spheres again).
        let mut one = [0.0f32; MAX_WIDTH];
        let mut reference = [0.0f32; MAX_WIDTH];
        let (pre, bins) = (frame.prepared(), frame.bins().unwrap());
        let shared = &mut RowState::default();
        let spans = (0..w).step_by(CHUNK).map(|x0| (x0, (x0 + CHUNK).min(w)));
        let fresh = [(0, w), (w / 3, w)].map(|s| (s, false));
        let in_turn = [((w / 3, w), true)]
            .into_iter()
            .chain(spans.map(|s| (s, true)));
        for ((x0, x1), share) in fresh.into_iter().chain(in_turn) {
            let (b, r) = (&mut one[x0..x1], &mut reference[x0..x1]);
            let state = if share {
                &mut *shared
            } else {
                &mut RowState::default()
            };
            if binned::render_span(pre, Some(bins), state, j, x0 as u32, b) == Span::Background {
                // Left to the caller: the background in every pixel.
                b.fill(<f32 as Paint>::background(pre));
            }
            scalar::render_span(pre, j, x0 as u32, r);
            for (i, (b, r)) in b.iter().zip(r.iter()).enumerate() {
                assert!(
                    b.to_bits() == r.to_bits(),
                    "{what}: pixel ({}, {j}): binned scalar {b}, scalar {r} (shared state {share})",
                    x0 + i
                );
            }
        }
        for &e in &every[..w] {
            seen.pixels += 1;
            seen.hit += usize::from(e != frame.prepared().background.r);
            seen.lit += usize::from(e > frame.prepared().floor);
        }
    }
}

fn random_camera(rng: &mut Rng) -> Camera {
    let w = 1 + rng.below(MAX_WIDTH as u32);
    let h = 1 + rng.below(40);
    // From a near-180-degree view to a telephoto one.
    let f = rng.log_range(1e-3, 400.0) * w.max(h) as f32;
    let mut camera = Camera::new(rng.vec(30.0), f, w, h);
    camera.pan(rng.range(-180.0, 180.0));
    camera.tilt(rng.range(-90.0, 90.0));
    camera
}

fn random_light(rng: &mut Rng) -> Vec3 {
    rng.unit().as_vec3()
}

#[test]
fn random_scenes_binned_equals_every_sphere() {
    let mut rng = Rng(0x5eed);
    let mut seen = Seen::default();
    for case in 0..1500 {
        let camera = random_camera(&mut rng);
        let mut scene: Scene<N> = Scene::new(camera, random_light(&mut rng));
        let count = 1 + rng.below(N as u32);
        for _ in 0..count {
            // Mostly in front of the eye, some around or behind it, radii
            // from specks to giants.
            let forward = camera.rotation() * Vec3::new(0.0, 0.0, 1.0);
            let centre = camera.eye + forward * rng.range(-20.0, 120.0) + rng.vec(60.0);
            let radius = rng.log_range(0.01, 60.0);
            let sphere = Sphere::new(centre, radius, rng.material());
            scene.push(sphere).unwrap();
        }
        for hit in [HitMode::Near, HitMode::Far] {
            let frame = Frame::new(&scene, hit).unwrap();
            assert_same(&frame, Label("random", case), &mut seen);
        }
    }
    // Not vacuous: many hits, some lit, some background.
    assert!(
        seen.hit * 10 > seen.pixels,
        "{} of {}",
        seen.hit,
        seen.pixels
    );
    assert!(
        seen.lit * 50 > seen.pixels,
        "{} of {}",
        seen.lit,
        seen.pixels
    );
    assert!(seen.hit < seen.pixels);
}

/// Spheres placed so that the ray of a chosen pixel is tangent to them:
/// `disc` is zero up to rounding, and either kernel may see a hit or a
/// miss, but the binned search must see the same as the plain one.
#[test]
fn grazing_camera_rays() {
    let mut rng = Rng(0x6a2e);
    let (mut grazed_hits, mut seen) = (0, Seen::default());
    for case in 0..400 {
        let camera = random_camera(&mut rng);
        let mut scene: Scene<N> = Scene::new(camera, random_light(&mut rng));
        for _ in 0..1 + rng.below(24) {
            let (i, j) = (rng.below(camera.width), rng.below(camera.height));
            let d = camera.ray_direction(i, j).as_dvec3().normalize();
            let r = f64::from(rng.log_range(0.05, 30.0));
            let along = r * 1.01 + f64::from(rng.range(0.0, 100.0));
            // Any direction perpendicular to the ray.
            let n = d.cross(rng.unit()).normalize();
            let centre = camera.eye.as_dvec3() + d * along + n * r;
            let sphere = Sphere::new(centre.as_vec3(), r as f32, rng.material());
            scene.push(sphere).unwrap();
        }
        let frame = Frame::new(&scene, HitMode::Near).unwrap();
        let before = seen.hit;
        assert_same(&frame, Label("grazing", case), &mut seen);
        grazed_hits += usize::from(seen.hit > before);
    }
    // The tangent rays do come out as hits in a good share of the scenes.
    assert!(grazed_hits > 100, "{grazed_hits}");
}

/// A camera somewhere near the origin, `w x h` through a lens of `f`
/// pixels, turned by up to `pan` and `tilt` degrees either way.
fn turned_camera(rng: &mut Rng, (w, h): (u32, u32), f: f32, (pan, tilt): (f32, f32)) -> Camera {
    let mut camera = Camera::new(rng.vec(10.0), f, w, h);
    camera.pan(rng.range(-pan, pan));
    camera.tilt(rng.range(-tilt, tilt));
    camera
}

/// Specks and far spheres through long lenses, up to a pixel of `1e-8`
/// radians, where the box's pixel of margin is smallest against the
/// sphere. (This passes even with no padding of the radius: the anchored
/// test rounds in proportion to a ray's offset from the centre, not to the
/// distance, so a pixel still covers it. The padding is the bound of the
/// `screen_bins` module's note.)
#[test]
fn specks_through_long_lenses_keep_every_hit() {
    let mut rng = Rng(0x59ec);
    let mut seen = Seen::default();
    for case in 0..600 {
        let (w, h) = (16 + rng.below(48), 8 + rng.below(24));
        let f = rng.log_range(1e3, 1e8);
        let camera = turned_camera(&mut rng, (w, h), f, (30.0, 30.0));
        let mut scene: Scene<N> = Scene::new(camera, random_light(&mut rng));
        for _ in 0..1 + rng.below(6) {
            let (i, j) = (rng.below(w), rng.below(h));
            let d = camera.ray_direction(i, j).as_dvec3().normalize();
            let distance = f64::from(rng.log_range(10.0, 1e6));
            // From a thousandth of a pixel to several pixels across.
            let r = distance * f64::from(rng.log_range(1e-3, 30.0)) / f64::from(f);
            let centre = camera.eye.as_dvec3() + d * distance;
            let sphere = Sphere::new(centre.as_vec3(), r as f32, rng.material());
            scene.push(sphere).unwrap();
        }
        let frame = Frame::new(&scene, HitMode::Near).unwrap();
        assert_same(&frame, Label("speck", case), &mut seen);
    }
    // Not vacuous: the specks do show.
    assert!(seen.hit > 1000, "{}", seen.hit);
}

/// Spheres the eye is near (within 16 radii: the plain `disc`), their
/// silhouettes through long lenses: the padding of the plain test's
/// rounding keeps the pixels where the silhouette's rounding falls.
#[test]
fn near_silhouettes_through_long_lenses() {
    let mut rng = Rng(0x51e7);
    let mut seen = Seen::default();
    for case in 0..400 {
        let (w, h) = (8 + rng.below(40), 8 + rng.below(24));
        let f = rng.log_range(1e4, 1e8);
        let camera = turned_camera(&mut rng, (w, h), f, (180.0, 60.0));
        let mut scene: Scene<N> = Scene::new(camera, random_light(&mut rng));
        let (i, j) = (rng.below(w), rng.below(h));
        let d = camera.ray_direction(i, j).as_dvec3().normalize();
        let r = f64::from(rng.log_range(0.1, 100.0));
        let distance = r * f64::from(rng.range(1.5, 16.0));
        // The centre off the ray by the radius: the ray grazes.
        let n = d.cross(rng.unit()).normalize();
        let along = (distance * distance - r * r).sqrt();
        let centre = camera.eye.as_dvec3() + d * along + n * r;
        let sphere = Sphere::new(centre.as_vec3(), r as f32, rng.material());
        scene.push(sphere).unwrap();
        let frame = Frame::new(&scene, HitMode::Near).unwrap();
        assert_same(&frame, Label("near silhouette", case), &mut seen);
    }
    assert!(
        seen.hit * 5 > seen.pixels,
        "{} of {}",
        seen.hit,
        seen.pixels
    );
    assert!(
        seen.hit * 5 < seen.pixels * 4,
        "{} of {}",
        seen.hit,
        seen.pixels
    );
}

/// A sphere in front of the eye, and blockers tangent to the shadow rays
/// of some of its visible points: the light bins' padding is what keeps
/// those blockers in the sweep.
#[test]
fn grazing_shadow_rays() {
    let mut rng = Rng(0x5ad0);
    let mut seen = Seen::default();
    for case in 0..400 {
        let w = 8 + rng.below(MAX_WIDTH as u32 - 8);
        let h = 8 + rng.below(24);
        let camera = Camera::new(Vec3::ZERO, w.max(h) as f32 * rng.range(0.5, 2.0), w, h);
        let target = Vec3::new(0.0, 0.0, rng.range(40.0, 80.0));
        let radius = rng.range(10.0, 30.0);
        // Light from the eye's side, so that much of the visible cap is lit.
        let l = (DVec3::new(0.0, 0.0, -1.0) + rng.unit() * 0.6).normalize();
        let mut scene: Scene<N> = Scene::new(camera, l.as_vec3());
        scene
            .push(Sphere::new(target, radius, Material::matte(1.0)))
            .unwrap();
        for _ in 0..1 + rng.below(20) {
            // A point of the target's visible cap (exact geometry).
            let (i, j) = (rng.below(w), rng.below(h));
            let d = camera.ray_direction(i, j).as_dvec3().normalize();
            let oc = -target.as_dvec3();
            let b = d.dot(oc);
            let disc = b * b - (oc.length_squared() - f64::from(radius) * f64::from(radius));
            if disc < 0.0 {
                continue;
            }
            let p = d * (-b - libm::sqrt(disc));
            let r = f64::from(rng.log_range(0.2, 8.0));
            let along = r * 1.01 + f64::from(rng.range(0.0, 40.0));
            let n = l.cross(rng.unit()).normalize();
            let centre = p + l * along + n * r;
            let sphere = Sphere::new(centre.as_vec3(), r as f32, Material::matte(1.0));
            scene.push(sphere).unwrap();
        }
        let frame = Frame::new(&scene, HitMode::Near).unwrap();
        assert_same(&frame, Label("shadow", case), &mut seen);
    }
    assert!(
        seen.lit * 10 > seen.pixels,
        "{} of {}",
        seen.lit,
        seen.pixels
    );
}

/// Exact ties: every sphere twice, same centre and radius, different
/// materials, in shuffled order. The binned search must visit candidates in
/// sphere order, so the first copy wins as with every sphere.
#[test]
fn exact_ties_go_to_the_first_listed_copy() {
    let mut rng = Rng(0x71e5);
    let mut seen = Seen::default();
    for case in 0..200 {
        let camera = random_camera(&mut rng);
        let mut scene: Scene<N> = Scene::new(camera, random_light(&mut rng));
        let forward = camera.rotation() * Vec3::new(0.0, 0.0, 1.0);
        let mut geometry = [(Vec3::ZERO, 0.0f32); N / 2];
        let count = 1 + rng.below(N as u32 / 2) as usize;
        for g in &mut geometry[..count] {
            let centre = camera.eye + forward * rng.range(10.0, 120.0) + rng.vec(40.0);
            *g = (centre, rng.log_range(0.5, 30.0));
        }
        // Each geometry twice, the copies at random places in the list.
        let mut order = [0usize; N];
        for (k, o) in order[..2 * count].iter_mut().enumerate() {
            *o = k % count;
        }
        for k in (1..2 * count).rev() {
            order.swap(k, rng.below(k as u32 + 1) as usize);
        }
        for &g in &order[..2 * count] {
            let (centre, radius) = geometry[g];
            let sphere = Sphere::new(centre, radius, rng.material());
            scene.push(sphere).unwrap();
        }
        let frame = Frame::new(&scene, HitMode::Near).unwrap();
        assert_same(&frame, Label("ties", case), &mut seen);
    }
    assert!(
        seen.hit * 10 > seen.pixels,
        "{} of {}",
        seen.hit,
        seen.pixels
    );
}

/// The bins do cull: in a 6 x 6 grid of small spheres, a row sees only
/// a fraction of the spheres, and so does a shadow query.
#[test]
fn bins_cull_most_spheres_of_a_grid() {
    let camera = Camera::new(Vec3::new(0.0, 0.0, -100.0), 60.0, 60, 60);
    let mut scene: Scene<N> = Scene::new(camera, Vec3::new(-1.0, -0.8, -0.45));
    for k in 0..36 {
        let (x, y) = ((k % 6) as f32, (k / 6) as f32);
        let centre = Vec3::new(x * 30.0 - 75.0, y * 30.0 - 75.0, 50.0);
        scene
            .push(Sphere::new(centre, 10.0, Material::matte(1.0)))
            .unwrap();
    }
    let frame = Frame::new(&scene, HitMode::Near).unwrap();
    let mut row = heapless::Vec::new();
    let mut listed = 0;
    for j in 0..frame.height() {
        frame
            .bins()
            .unwrap()
            .screen
            .row(j, 0, frame.width() - 1, &mut row);
        listed += row.len();
    }
    assert!(listed > 0);
    assert!(listed * 4 < 36 * frame.height() as usize, "{listed}");
    assert_same(&frame, Label("grid", 0), &mut Seen::default());
}

/// Spheres the eye plane cuts, beside the eye, and spheres just behind
/// it or just short of the plane, through wide lenses (where a cut sphere
/// shows at the image's edges): their boxes, the outer slopes of their
/// lines of sight or none, change no pixel, and they still leave most of
/// those spheres out of most rows.
#[test]
fn spheres_at_the_eye_plane() {
    let mut rng = Rng(0xe7e9);
    let mut seen = Seen::default();
    let (mut cut_rows, mut cut_listed) = (0, 0);
    for case in 0..600 {
        let (w, h) = (1 + rng.below(MAX_WIDTH as u32), 1 + rng.below(40));
        let f = rng.log_range(0.05, 3.0) * w.max(h) as f32;
        let mut camera = Camera::new(rng.vec(30.0), f, w, h);
        camera.pan(rng.range(-180.0, 180.0));
        camera.tilt(rng.range(-90.0, 90.0));
        let rotation = camera.rotation();
        let axes = [Vec3::X, Vec3::Y, Vec3::Z].map(|a| rotation * a);
        let mut scene: Scene<N> = Scene::new(camera, random_light(&mut rng));
        let mut cut = [false; N];
        for is_cut in cut.iter_mut().take(1 + rng.below(N as u32) as usize) {
            let r = rng.log_range(0.1, 10.0);
            // The centre's depth in radii: mostly across the plane, else
            // within rounding of behind the eye or of touching the plane.
            let tiny = [0.0, 1e-7, 1e-5, 1e-3][rng.below(4) as usize];
            let depth = match rng.below(6) {
                0..=2 => rng.range(-1.2, 1.2),
                3 => -1.0 - tiny,
                4 => -1.0 + tiny,
                _ => 1.0 + tiny * rng.range(-1.0, 1.0),
            };
            let (angle, lateral) = (rng.range(0.0, 6.3), rng.log_range(0.3, 20.0));
            let (sin, cos) = (libm::sinf(angle), libm::cosf(angle));
            let side = (axes[0] * cos + axes[1] * sin) * lateral;
            let centre = camera.eye + (axes[2] * depth + side) * r;
            *is_cut = depth.abs() < 0.99 && lateral > 1.01;
            scene.push(Sphere::new(centre, r, rng.material())).unwrap();
        }
        for hit in [HitMode::Near, HitMode::Far] {
            let frame = Frame::new(&scene, hit).unwrap();
            assert_same(&frame, Label("eye plane", case), &mut seen);
            let mut row = heapless::Vec::new();
            for j in 0..frame.height() {
                let bins = frame.bins().unwrap();
                bins.screen.row(j, 0, frame.width() - 1, &mut row);
                let cuts = cut.iter().filter(|&&c| c).count();
                cut_rows += cuts;
                cut_listed += row.iter().filter(|s| cut[usize::from(s.index)]).count();
            }
        }
    }
    // Not vacuous: pixels hit, and cut spheres listed in some rows, but in
    // far fewer than all.
    assert!(
        seen.hit * 10 > seen.pixels,
        "{} of {}",
        seen.hit,
        seen.pixels
    );
    assert!(cut_listed * 50 > cut_rows, "{cut_listed} of {cut_rows}");
    assert!(cut_listed * 3 < cut_rows, "{cut_listed} of {cut_rows}");
}

/// An assertion label without allocation (core has no `format!`).
struct Label(&'static str, usize);

impl core::fmt::Display for Label {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "{} case {}", self.0, self.1)
    }
}
