//! `FrameIn`, the frame for scenes of any size: its search (screen tiles
//! in depth order, the light grid) gives the same image bit for bit as
//! testing every sphere (the scalar kernel), on random scenes of up to
//! 4096 spheres: both hit modes, the eye outside and inside the cloud and
//! inside a sphere, spheres across the image border and behind the eye,
//! coincident spheres of different colours (the first-listed rule), with
//! samples, specks from afar (checked by their tight spans), every height
//! of tile, and with storage too small for the finest tiles or for any;
//! and a frame prepared on threads (a [`Fork`]) equals one prepared
//! without.

use spherecast_core::{
    Borrowed, Camera, Error, Field, Fork, Frame, FrameIn, HitMode, Kernel, Location, Material,
    Pass, PreparedSphere, Rgb, SceneOf, Sequential, Sphere, Storage, Vec3, min_storage_words,
    overlap_storage_words, storage_words,
};

/// A small xorshift generator: the scenes are seeded and reproducible.
struct Rng(u64);

impl Rng {
    fn next(&mut self) -> f32 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
    fn range(&mut self, lo: f32, hi: f32) -> f32 {
        lo + (hi - lo) * self.next()
    }
}

/// The benches' recipe: `n` spheres filling 30% of a ball of radius 400
/// at the origin, radii within 30% of `400 (0.3 / n)^(1/3)`.
fn bench_cloud(n: usize, seed: u64) -> Vec<Sphere> {
    let r = 400.0 * (0.3 / n as f32).cbrt();
    cloud(n, Vec3::ZERO, 400.0, (0.7 * r, 1.3 * r), seed)
}

/// `n` spheres in a ball of radius `spread` about `centre`, radii
/// `r_lo .. r_hi`, every third glossy, some coloured.
fn cloud(n: usize, centre: Vec3, spread: f32, (r_lo, r_hi): (f32, f32), seed: u64) -> Vec<Sphere> {
    let mut rng = Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1);
    (0..n)
        .map(|i| {
            let p = loop {
                let p = Vec3::new(
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                    rng.range(-1.0, 1.0),
                );
                if p.length_squared() <= 1.0 {
                    break p;
                }
            };
            let material = if i % 3 == 0 {
                Material::glossy(1.0, 0.7, 5.0)
            } else {
                Material::matte(rng.range(0.2, 1.0))
            };
            let color = Rgb::new(rng.next(), rng.next(), rng.next());
            Sphere::new(
                centre + p * spread,
                rng.range(r_lo, r_hi),
                material.with_color(color),
            )
        })
        .collect()
}

fn scene(spheres: Vec<Sphere>, camera: Camera, samples: u32) -> SceneOf<Vec<Sphere>> {
    let mut scene = SceneOf::with_spheres(camera, Vec3::new(-1.0, -0.8, -0.45), spheres);
    scene.samples = samples;
    scene
}

/// Growable storage, as a host would write it.
#[derive(Default)]
struct Owned {
    balls: Vec<PreparedSphere>,
    words: Vec<u32>,
    /// Words to give, or `storage_words` when `None`.
    words_for: Option<fn(usize) -> usize>,
}

impl Storage for Owned {
    fn make_room(&mut self, spheres: usize) -> Result<(), Error> {
        let words = self
            .words_for
            .map_or(storage_words(spheres), |f| f(spheres));
        self.balls.resize(spheres, PreparedSphere::default());
        self.words.resize(words, 0);
        Ok(())
    }
    fn parts(&self) -> (&[PreparedSphere], &[u32]) {
        (&self.balls, &self.words)
    }
    fn parts_mut(&mut self) -> (&mut [PreparedSphere], &mut [u32]) {
        (&mut self.balls, &mut self.words)
    }
}

/// Every row of `frame` with `kernel`, as RGB bits.
fn image<S: Storage>(frame: &FrameIn<S>, kernel: Kernel) -> Vec<[u32; 3]> {
    let mut row = vec![Rgb::default(); frame.width() as usize];
    let mut all = Vec::new();
    for j in 0..frame.height() {
        frame.render_row_rgb(kernel, j, &mut row).unwrap();
        all.extend(
            row.iter()
                .map(|c| [c.r.to_bits(), c.g.to_bits(), c.b.to_bits()]),
        );
    }
    all
}

/// The SIMD image through the search equals, bit for bit, the SIMD
/// kernel testing every sphere (a frame prepared for the scalar kernel has
/// no search), and the scalar kernel's within its rounding; returns how
/// many pixels are not background (so that a case cannot pass by showing
/// nothing).
fn check(
    scene: &SceneOf<Vec<Sphere>>,
    hit: HitMode,
    words_for: Option<fn(usize) -> usize>,
) -> usize {
    let storage = Owned {
        words_for,
        ..Owned::default()
    };
    let frame = FrameIn::new(scene, hit, storage).unwrap();
    let every = FrameIn::for_kernel(scene, hit, Kernel::Scalar, Owned::default()).unwrap();
    let searched = image(&frame, Kernel::Simd);
    let plain = image(&every, Kernel::Simd);
    let scalar = image(&every, Kernel::Scalar);
    let w = frame.width() as usize;
    for (k, (a, b)) in searched.iter().zip(&plain).enumerate() {
        assert_eq!(a, b, "pixel ({}, {}) differs, {hit:?}", k % w, k / w);
    }
    assert_close(&searched, &scalar, w);
    // The scalar kernel on the searched frame, whose balls are in another
    // order: the same ties.
    assert_close(&searched, &image(&frame, Kernel::Scalar), w);
    let bg = frame.background_rgb();
    let bg = [bg.r.to_bits(), bg.g.to_bits(), bg.b.to_bits()];
    searched.iter().filter(|&&p| p != bg).count()
}

/// The two kernels' images agree within `f32` rounding of the shading
/// (they contract multiply-adds differently); a different sphere or
/// shadow would differ by far more.
fn assert_close(a: &[[u32; 3]], b: &[[u32; 3]], w: usize) {
    for (k, (a, b)) in a.iter().zip(b).enumerate() {
        for c in 0..3 {
            let (x, y) = (f32::from_bits(a[c]), f32::from_bits(b[c]));
            assert!(
                (x - y).abs() <= 1e-5 * x.abs().max(1.0),
                "pixel ({}, {}): {x} vs {y}",
                k % w,
                k / w
            );
        }
    }
}

fn camera(eye: Vec3, f: f32, w: u32, h: u32) -> Camera {
    Camera::new(eye, f, w, h)
}

#[test]
fn cloud_seen_from_outside_matches_every_sphere() {
    for (n, seed) in [(64, 1), (1000, 2), (4096, 3)] {
        let spheres = bench_cloud(n, seed);
        for hit in [HitMode::Near, HitMode::Far] {
            let s = scene(
                spheres.clone(),
                camera(Vec3::new(0.0, 0.0, -1200.0), 70.0, 61, 47),
                1,
            );
            assert!(check(&s, hit, None) > 500);
        }
    }
}

#[test]
fn eye_inside_the_cloud_and_inside_a_sphere() {
    let mut spheres = cloud(3000, Vec3::ZERO, 50.0, (0.5, 3.0), 4);
    // One sphere around the eye, one the eye plane cuts, one behind.
    spheres.push(Sphere::new(
        Vec3::new(0.1, 0.0, 0.2),
        1.0,
        Material::matte(0.8),
    ));
    spheres.push(Sphere::new(
        Vec3::new(3.0, 1.0, 0.0),
        2.0,
        Material::glossy(1.0, 0.5, 9.0),
    ));
    spheres.push(Sphere::new(
        Vec3::new(0.0, 0.0, -10.0),
        2.0,
        Material::matte(1.0),
    ));
    for hit in [HitMode::Near, HitMode::Far] {
        let s = scene(spheres.clone(), camera(Vec3::ZERO, 30.0, 64, 40), 1);
        assert!(check(&s, hit, None) > 500);
    }
}

#[test]
fn cloud_through_a_long_lens_matches_every_sphere() {
    // Ten and a thousand times as far, the lens as much longer: the same
    // framing, the spheres a few pixels across at 10^5 radii.
    let n = 4096;
    let spheres = bench_cloud(n, 8);
    for k in [10.0, 1000.0] {
        let s = scene(
            spheres.clone(),
            camera(Vec3::new(0.0, 0.0, -1200.0 * k), 70.0 * k, 61, 47),
            1,
        );
        assert!(check(&s, HitMode::Near, None) > 500);
    }
}

#[test]
fn specks_from_afar_match_every_sphere() {
    // The cloud from ten times as far through the same lens: each sphere a
    // tenth of a pixel across, its box four or five pixels a side, so the
    // groups check the balls' tight spans. With samples, the spans must
    // hold every sample's ray, not only the pixel's centre.
    let n = 4096;
    let spheres = bench_cloud(n, 10);
    for samples in [1, 3] {
        let mut cam = camera(Vec3::new(30.0, -20.0, -12000.0), 1000.0, 64, 48);
        cam.pan = 0.1;
        for hit in [HitMode::Near, HitMode::Far] {
            let s = scene(spheres.clone(), cam, samples);
            assert!(check(&s, hit, None) > 300);
        }
    }
}

/// A cloud of particles over a ground sphere 10^4 times their radius (a
/// giant for the light grid: every shadow ray tests it), and a camera
/// looking down at them.
fn particles_over_a_ground() -> (Vec<Sphere>, Camera) {
    let mut spheres = cloud(3000, Vec3::ZERO, 50.0, (0.5, 1.5), 9);
    spheres.push(Sphere::new(
        Vec3::new(0.0, 1e4 + 55.0, 0.0),
        1e4,
        Material::matte(0.9),
    ));
    let mut cam = camera(Vec3::new(0.0, -30.0, -150.0), 60.0, 64, 48);
    cam.tilt = -15.0;
    (spheres, cam)
}

#[test]
fn cloud_over_a_ground_sphere_matches_every_sphere() {
    // The cells are those of the particles. Light from above, and from
    // below the ground (which then shadows the particles' lit undersides).
    let (spheres, cam) = particles_over_a_ground();
    for light in [Vec3::new(-1.0, -0.8, -0.45), Vec3::new(0.4, 0.9, -0.3)] {
        let mut s = scene(spheres.clone(), cam, 1);
        s.light = light.normalize();
        for hit in [HitMode::Near, HitMode::Far] {
            assert!(check(&s, hit, None) > 500);
        }
    }
}

#[test]
fn a_sphere_just_below_the_giants_still_casts_its_shadow() {
    // Beside a ground giant, a sphere of radius 400, which the grid's
    // giant cut-off (256 times the mean disc, ground included) leaves in
    // the cells. A cut-off found again from the other discs alone (the
    // ground left out) made it a giant that no list held: its shadow on
    // the cloud was lost.
    let (mut spheres, cam) = particles_over_a_ground();
    let light = Vec3::new(-1.0, -0.8, -0.45).normalize();
    spheres.push(Sphere::new(
        light * 520.0 + Vec3::new(0.0, 0.0, 250.0),
        400.0,
        Material::matte(0.9),
    ));
    let mut s = scene(spheres, cam, 1);
    s.light = light;
    assert!(check(&s, HitMode::Near, None) > 500);
}

#[test]
fn spheres_many_tiles_wide_match_every_sphere() {
    // Spheres so large on the image that the tiles' lists need more than
    // the two fifths of the words meant for them: they take up to three
    // fifths (here with fewer words than `storage_words`, so that a small
    // scene shows it).
    let spheres = cloud(2000, Vec3::ZERO, 100.0, (20.0, 30.0), 4);
    let s = scene(
        spheres,
        camera(Vec3::new(0.0, 0.0, -300.0), 60.0, 64, 48),
        1,
    );
    let fewer = (|n| 11 * n + 2000) as fn(usize) -> usize;
    for hit in [HitMode::Near, HitMode::Far] {
        assert!(check(&s, hit, Some(fewer)) > 2000);
    }
    // On two threads with the words to overlap, where the tiles do not
    // fit their share there, the structures are built one after the
    // other: the same frame as on one thread.
    let spheres = cloud(60_000, Vec3::ZERO, 60.0, (150.0, 180.0), 4);
    let s = scene(
        spheres,
        camera(Vec3::new(0.0, 0.0, -300.0), 40.0, 64, 48),
        1,
    );
    let one = FrameIn::new(&s, HitMode::Near, Owned::default()).unwrap();
    let watch = Watch::default();
    let storage = Owned {
        words_for: Some(overlap_storage_words),
        ..Owned::default()
    };
    let two = FrameIn::for_kernel_on(&watch, &s, HitMode::Near, Kernel::Simd, storage).unwrap();
    assert!(image(&two, Kernel::Simd) == image(&one, Kernel::Simd));
    let passes = watch.passes.lock().unwrap();
    assert!(!passes.contains(&Pass::Overlapped), "{passes:?}");
    assert!(passes.contains(&Pass::TileSort), "{passes:?}");
}

#[test]
fn eye_plane_cuts_spheres_through_a_wide_lens() {
    // At 5 image half-widths per focal length a sphere beside the eye,
    // cut by the eye plane, shows at the image's edges: the tiles give it
    // the part of the image its lines of sight reach.
    let spheres = cloud(3000, Vec3::ZERO, 30.0, (0.5, 3.0), 7);
    for (f, pan, tilt) in [(6.0, 0.0, 0.0), (12.0, 35.0, -20.0)] {
        let mut cam = camera(Vec3::new(0.3, -0.2, 0.1), f, 64, 40);
        cam.pan = pan;
        cam.tilt = tilt;
        for hit in [HitMode::Near, HitMode::Far] {
            let s = scene(spheres.clone(), cam, 1);
            assert!(check(&s, hit, None) > 500);
        }
    }
}

#[test]
fn spheres_across_the_border_with_pan_tilt_and_samples() {
    let spheres = cloud(2500, Vec3::new(0.0, 0.0, 100.0), 120.0, (1.0, 6.0), 5);
    let mut cam = camera(Vec3::new(10.0, -5.0, -60.0), 45.0, 53, 37);
    cam.pan = 10.0;
    cam.tilt = -7.0;
    let s = scene(spheres, cam, 2);
    assert!(check(&s, HitMode::Near, None) > 500);
}

#[test]
fn coincident_spheres_keep_the_first_listed() {
    // Each sphere twice, the copy in another colour: the first must win
    // everywhere, which the scalar kernel's order guarantees.
    let base = cloud(600, Vec3::ZERO, 60.0, (2.0, 5.0), 6);
    let mut spheres = base.clone();
    for s in &base {
        let mut copy = *s;
        copy.material.color = Rgb::new(1.0, 0.0, 0.0);
        spheres.push(copy);
    }
    let s = scene(
        spheres,
        camera(Vec3::new(0.0, 0.0, -200.0), 50.0, 48, 48),
        1,
    );
    assert!(check(&s, HitMode::Near, None) > 500);
}

#[test]
fn small_storage_coarsens_or_drops_the_search() {
    let spheres = cloud(2000, Vec3::ZERO, 300.0, (4.0, 20.0), 7);
    let s = scene(
        spheres,
        camera(Vec3::new(0.0, 0.0, -900.0), 60.0, 64, 64),
        1,
    );
    // Room for coarse tiles only, for nothing but the keys, and between.
    for words in [|n| 8 * n + 2000, |n| min_storage_words(n), |n| 5 * n] as [fn(usize) -> usize; 3]
    {
        assert!(check(&s, HitMode::Near, Some(words)) > 500);
    }
}

#[test]
fn many_spheres_around_the_eye_in_little_storage() {
    // 130 spheres around the eye, tested by every group, and 70 more,
    // with words for little more than the records: the list of those
    // every group tests outgrows the tiles' share of the words (104
    // words) but not the larger share dense scenes may take (156; the
    // room left for the lists once went below zero).
    let mut spheres = cloud(130, Vec3::ZERO, 4.0, (50.0, 60.0), 3);
    spheres.extend(cloud(70, Vec3::new(0.0, 0.0, 300.0), 100.0, (2.0, 5.0), 5));
    let s = scene(spheres, camera(Vec3::ZERO, 40.0, 32, 24), 1);
    let little = (|n| 7 * n + 64) as fn(usize) -> usize;
    assert!(check(&s, HitMode::Near, Some(little)) > 100);
}

#[test]
fn every_height_of_tile_matches_every_sphere() {
    // Words from little more than the records and spans up to plenty:
    // tiles of 64 rows down to one, each with its own rows to a bit of an
    // entry's mask.
    let spheres = cloud(3000, Vec3::ZERO, 300.0, (1.0, 6.0), 11);
    let s = scene(
        spheres,
        camera(Vec3::new(0.0, 0.0, -900.0), 60.0, 64, 64),
        2,
    );
    for words in [
        |n| 6 * n + 1500,
        |n| 6 * n + 3000,
        |n| 6 * n + 5000,
        |n| 6 * n + 8000,
        |n| 6 * n + 12_000,
        |n| 6 * n + 18_000,
        |n| 6 * n + 27_000,
        |n| 6 * n + 40_000,
    ] as [fn(usize) -> usize; 8]
    {
        assert!(check(&s, HitMode::Near, Some(words)) > 500);
    }
}

#[test]
fn matches_the_inline_frame() {
    // The same scene through Frame<N> and FrameIn: equal bit for bit.
    let spheres = cloud(200, Vec3::ZERO, 100.0, (3.0, 9.0), 8);
    let cam = camera(Vec3::new(0.0, 0.0, -300.0), 60.0, 40, 30);
    let large = scene(spheres.clone(), cam, 1);
    let mut small: spherecast_core::Scene<200> = spherecast_core::Scene::new(cam, large.light);
    for s in spheres {
        small.push(s).unwrap();
    }
    let inline = Frame::new(&small, HitMode::Near).unwrap();
    let frame = FrameIn::new(&large, HitMode::Near, Owned::default()).unwrap();
    let w = frame.width() as usize;
    let (mut a, mut b) = (vec![Rgb::default(); w], vec![Rgb::default(); w]);
    for j in 0..frame.height() {
        inline.render_row_rgb(Kernel::Simd, j, &mut a).unwrap();
        frame.render_row_rgb(Kernel::Simd, j, &mut b).unwrap();
        assert_eq!(a, b, "row {j}");
    }
}

#[test]
fn borrowed_storage_too_small_is_an_error_and_update_reuses_it() {
    let spheres = cloud(100, Vec3::ZERO, 50.0, (1.0, 3.0), 9);
    let mut s = scene(
        spheres,
        camera(Vec3::new(0.0, 0.0, -150.0), 50.0, 32, 32),
        1,
    );
    let mut balls = vec![PreparedSphere::default(); 99];
    let mut words = vec![0; storage_words(100)];
    let err = FrameIn::new(&s, HitMode::Near, Borrowed::new(&mut balls, &mut words)).unwrap_err();
    assert_eq!(err, Error::TooManySpheres { capacity: 99 });

    let mut balls = vec![PreparedSphere::default(); 100];
    let mut frame = FrameIn::new(&s, HitMode::Near, Borrowed::new(&mut balls, &mut words)).unwrap();
    let before = image(&frame, Kernel::Simd);
    s.camera.eye = Vec3::new(20.0, 0.0, -150.0);
    frame.update(&s, HitMode::Near).unwrap();
    let moved = image(&frame, Kernel::Simd);
    assert_ne!(before, moved);
    assert_close(&moved, &image(&frame, Kernel::Scalar), 32);
    // A bad scene leaves the frame as it was.
    s.spheres[3].radius = -1.0;
    assert!(frame.update(&s, HitMode::Near).is_err());
    assert_eq!(moved, image(&frame, Kernel::Simd));
}

/// A fork on real threads: `b` on a scoped thread of its own, `a` here.
struct Spawn;

impl Fork for Spawn {
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        std::thread::scope(|scope| {
            let b = scope.spawn(b);
            let ra = a();
            (ra, b.join().expect("no panic in a preparing pass"))
        })
    }
    fn width(&self) -> usize {
        2
    }
}

/// [`Spawn`], keeping the passes it is told of.
#[derive(Default)]
struct Watch {
    passes: std::sync::Mutex<Vec<Pass>>,
}

impl Fork for Watch {
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        Spawn.join(a, b)
    }
    fn width(&self) -> usize {
        2
    }
    fn passed(&self, pass: Pass) {
        self.passes.lock().unwrap().push(pass);
    }
}

/// Runs `b` before `a` on one thread, claiming four threads: the sorts and
/// lists split two levels deep, in the other order.
struct Backwards;

impl Fork for Backwards {
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        let rb = b();
        (a(), rb)
    }
    fn width(&self) -> usize {
        4
    }
}

#[test]
fn a_frame_prepared_on_threads_is_the_same_frame() {
    // Enough spheres that every pass splits: the sorts and the lists split
    // at 16 Ki records.
    let n = 70_000;
    let spheres = bench_cloud(n, 10);
    let mut s = scene(
        spheres,
        camera(Vec3::new(0.0, 0.0, -1200.0), 120.0, 96, 80),
        1,
    );
    let one = FrameIn::new(&s, HitMode::Near, Owned::default()).unwrap();
    let expected = image(&one, Kernel::Simd);
    let bg = one.background_rgb();
    let bg = [bg.r.to_bits(), bg.g.to_bits(), bg.b.to_bits()];
    assert!(expected.iter().filter(|&&p| p != bg).count() > 3000);
    assert_close(&expected, &image(&one, Kernel::Scalar), 96);
    let fewer = (|n| 8 * n + 2000) as fn(usize) -> usize;
    let overlap = overlap_storage_words as fn(usize) -> usize;
    for (words_for, overlaps) in [(None, false), (Some(fewer), false), (Some(overlap), true)] {
        let storage = || Owned {
            words_for,
            ..Owned::default()
        };
        let sequential = FrameIn::new(&s, HitMode::Near, storage()).unwrap();
        let want = image(&sequential, Kernel::Simd);
        let watch = Watch::default();
        let threads =
            FrameIn::for_kernel_on(&watch, &s, HitMode::Near, Kernel::Simd, storage()).unwrap();
        assert!(image(&threads, Kernel::Simd) == want, "two threads");
        // With the words for it, the two structures' passes overlap.
        let overlapped = watch.passes.lock().unwrap().contains(&Pass::Overlapped);
        assert_eq!(overlapped, overlaps);
        let backwards =
            FrameIn::for_kernel_on(&Backwards, &s, HitMode::Near, Kernel::Simd, storage()).unwrap();
        assert!(
            image(&backwards, Kernel::Simd) == want,
            "four ways, backwards"
        );
        assert_eq!(threads.sphere_count(), sequential.sphere_count());
    }

    // Update on threads: a moved camera, the same as a new frame.
    let mut frame =
        FrameIn::for_kernel_on(&Spawn, &s, HitMode::Near, Kernel::Simd, Owned::default()).unwrap();
    // The eye inside the cloud: half the spheres are behind it, in no tile.
    s.camera.eye = Vec3::new(30.0, 10.0, 0.0);
    frame.update_on(&Spawn, &s, HitMode::Near).unwrap();
    let moved = FrameIn::for_kernel_on(
        &Sequential,
        &s,
        HitMode::Near,
        Kernel::Simd,
        Owned::default(),
    )
    .unwrap();
    let got = image(&frame, Kernel::Simd);
    assert!(got == image(&moved, Kernel::Simd));
    // And the same as testing every sphere (no search at all).
    let every = FrameIn::for_kernel(&s, HitMode::Near, Kernel::Scalar, Owned::default()).unwrap();
    assert!(got == image(&every, Kernel::Simd), "eye inside the cloud");

    // The error names the first bad sphere, whichever thread finds it.
    s.spheres[61_000].radius = -1.0;
    s.spheres[40_000].material.albedo = f32::NAN;
    let err = frame.update_on(&Spawn, &s, HitMode::Near).unwrap_err();
    let first = Location {
        field: Field::Albedo,
        sphere: Some(40_000),
    };
    assert_eq!(err, Error::NotFinite(first));
}

#[test]
fn the_palette_read_while_validating_is_the_scenes() {
    // The header's white and its grey flag come from the pass that
    // validates the spheres, piece by piece on the fork's threads: one
    // sphere, coloured and the brightest, is placed first, in the middle
    // and last, on one thread and on two (10,000 spheres split in pieces
    // of 4096 at most).
    let n = 10_000;
    let base: Vec<Sphere> = bench_cloud(n, 12)
        .into_iter()
        .map(|s| Sphere::new(s.center, s.radius, Material::matte(0.5)))
        .collect();
    let cam = camera(Vec3::new(0.0, 0.0, -1200.0), 120.0, 16, 16);
    let grey = scene(base.clone(), cam, 1);
    let frame = FrameIn::new(&grey, HitMode::Near, Owned::default()).unwrap();
    assert!(grey.is_grey() && frame.is_grey());
    assert_eq!(frame.white(), grey.white());
    for at in [0, n / 2 + 1, n - 1] {
        let mut spheres = base.clone();
        let s = &mut spheres[at];
        s.material = Material::matte(3.0).with_color(Rgb::new(1.0, 0.5, 1.0));
        let s = scene(spheres, cam, 1);
        assert!(!s.is_grey());
        let white = s.white();
        assert!(white > grey.white(), "the sphere at {at} is the brightest");
        let one = FrameIn::new(&s, HitMode::Near, Owned::default()).unwrap();
        let two = FrameIn::for_kernel_on(&Spawn, &s, HitMode::Near, Kernel::Simd, Owned::default())
            .unwrap();
        for frame in [&one, &two] {
            assert!(!frame.is_grey(), "coloured sphere at {at}");
            assert_eq!(frame.white(), white, "brightest sphere at {at}");
        }
    }
    // Black spheres of albedo -0.0 (>= 0, so valid) in a black scene:
    // the zero of white is the scene's, to the bit.
    let mut dark = scene(
        base.iter()
            .map(|s| Sphere::new(s.center, s.radius, Material::matte(-0.0)))
            .collect(),
        cam,
        1,
    );
    dark.ambient.ambient = 0.0;
    let frame = FrameIn::new(&dark, HitMode::Near, Owned::default()).unwrap();
    assert_eq!(frame.white().to_bits(), dark.white().to_bits());
}
