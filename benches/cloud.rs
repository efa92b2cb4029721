//! Clouds of `2^10` to `2^20` spheres (`tests/host_support/cloud.rs`), one
//! thread: `render/<n>` renders a whole frame (camera and shadow rays),
//! rays per second, with the frame prepared outside the timing;
//! `prepare/<n>` prepares the scene for the camera (what a moving camera
//! pays per frame: the spheres in camera space, the screen tiles and the
//! light grid), reusing the frame's storage.
//!
//! `image/<n>/<t>` is the whole time to an image on `t` threads of a
//! rayon pool (one and two): prepare (split between the threads, see
//! `spherecast_core::Fork`; on two, the tiles and the light grid built at
//! once) and render, what a moving camera pays per frame.
//!
//! `inside/<n>` renders the `2^14` and `2^17` clouds from their centre
//! (`cloud::inside`): half the spheres behind the eye, a slab of them cut
//! by the eye plane. `far/<n>` renders the `2^17` and `2^20` clouds from
//! ten times as far through the same lens (`cloud::far`): a disc of
//! about 73 pixels, its spheres a pixel or less across.
//!
//! `load/1048576` reads the `2^20` cloud's scene file and its
//! `[[sphere_table]]` CSV of 47 MB (`cloud::write`, in a temporary
//! folder): parse, check and build the scene, spheres per second.
//!
//! The scenes take a while to draw (a second for `2^20`); filter to what
//! is needed, e.g. `cargo bench --bench cloud -- render/1048576`.

use std::time::Duration;

use criterion::measurement::WallTime;
use criterion::{
    BenchmarkGroup, BenchmarkId, Criterion, Throughput, criterion_group, criterion_main,
};
use spherecast::HostFrame;
use spherecast::render::{Threads, render_brightness};
use spherecast_core::{HitMode, Kernel};
use spherecast_tests::cloud::{SIZES, cloud, far, inside, write};

fn clouds(c: &mut Criterion) {
    for n in SIZES {
        let scene = cloud(n, 1);
        if n == 1 << 20 {
            load(c, &scene);
        }
        let mut frame = HostFrame::new(&scene, HitMode::Near).expect("a valid cloud");
        let mut out = vec![0.0f32; frame.pixel_count()];
        frames(c, "render", n, &frame, &mut out);
        let mut group = new_group(c, "prepare", 3, n);
        group.bench_function(BenchmarkId::from_parameter(n), |b| {
            b.iter(|| frame.update(&scene, HitMode::Near).expect("a valid cloud"));
        });
        group.finish();
        let mut group = new_group(c, "image", 3, frame.pixel_count());
        for t in [1, 2] {
            let threads = Threads::new(t).expect("a pool of two threads");
            // Made on its threads: on two, its storage has the words to
            // build the tiles and the light grid at once.
            let mut frame = HostFrame::new_on(&scene, HitMode::Near, &threads).expect("valid");
            group.bench_function(BenchmarkId::new(n.to_string(), t), |b| {
                b.iter(|| {
                    frame
                        .update_on(&scene, HitMode::Near, &threads)
                        .expect("a valid cloud");
                    render_brightness(&frame, Kernel::Simd, &threads, &mut out)
                        .expect("right size");
                });
            });
        }
        group.finish();
        if n == 1 << 14 || n == 1 << 17 {
            let scene = inside(scene.clone());
            frame.update(&scene, HitMode::Near).expect("a valid cloud");
            frames(c, "inside", n, &frame, &mut out);
        }
        if n == 1 << 17 || n == 1 << 20 {
            let scene = far(scene);
            frame.update(&scene, HitMode::Near).expect("a valid cloud");
            frames(c, "far", n, &frame, &mut out);
        }
    }
}

/// Group `load`: the scene file of `scene` and its table, read from disk
/// (from the page cache after the first of criterion's warm-up runs).
fn load(c: &mut Criterion, scene: &spherecast::HostScene) {
    let dir = tempfile::tempdir().expect("a temporary folder");
    let path = write(scene, dir.path()).expect("the cloud's files written");
    let n = scene.spheres.len();
    let mut group = new_group(c, "load", 5, n);
    group.bench_function(BenchmarkId::from_parameter(n), |b| {
        b.iter(|| {
            let loaded = spherecast::scene_file::load(&path).expect("the cloud loads");
            assert_eq!(loaded.spheres.len(), n);
            loaded
        });
    });
    group.finish();
}

/// Group `name`'s benchmark `n`: frames of `frame` (prepared outside the
/// timing), rays per second.
fn frames(c: &mut Criterion, name: &str, n: usize, frame: &HostFrame, out: &mut [f32]) {
    let mut group = new_group(c, name, 3, frame.pixel_count());
    group.bench_function(BenchmarkId::from_parameter(n), |b| {
        b.iter(|| frame.render(Kernel::Simd, out).expect("right size"));
    });
    group.finish();
}

/// A group of ten samples over `seconds`, its throughput in `elements`
/// (spheres or pixels) an iteration: the scenes are too large for
/// criterion's default hundred.
fn new_group<'c>(
    c: &'c mut Criterion,
    name: &str,
    seconds: u64,
    elements: usize,
) -> BenchmarkGroup<'c, WallTime> {
    let mut group = c.benchmark_group(name);
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(seconds));
    group.throughput(Throughput::Elements(elements as u64));
    group
}

criterion_group!(benches, clouds);
criterion_main!(benches);
