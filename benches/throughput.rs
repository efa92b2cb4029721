//! Scalar vs SIMD throughput on the benchmark scenes of `benches/scenes/`.
//!
//! Each measurement renders one whole frame as linear brightness into a
//! caller buffer (ray generation, intersection, shadows, shading); the
//! frame is prepared once, outside the timing, as a renderer does per camera
//! position (`prepare` times that step on its own). Criterion reports
//! elements per second: rays per second, one ray per pixel.
//!
//! Groups:
//! - `scene/<name>`: `scalar` and `simd` side by side, one thread;
//! - `resolution/gloss-1024`: the same scene at 256² .. 2048² (the focal
//!   length scaled with the image, so the picture is the same);
//! - `threads/<name>`: each kernel on 1 thread (the caller's) and 2 threads
//!   (a rayon pool, bands of rows);
//! - `prepare/<name>`: building the `Frame` (validation, culling data);
//! - `cloud/<N>` for N = 2^10, 2^14, 2^17, 2^20 (the clouds,
//!   `benches/cloud.rs`): `prepare` (re-preparing the frame in its own
//!   storage, as a moving camera does), `render` (the SIMD kernel, one
//!   thread) and `frame` (both: the time to an image);
//! - `cloud-threads/131072`: prepare and render of the 2^17 cloud on one
//!   and on two threads.
//!
//! The machine these run on is shared: compare figures of one run, and
//! filter to what is needed, e.g. `cargo bench --bench throughput -- scene/grid16`.

use std::path::{Path, PathBuf};
use std::time::Duration;

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use rayon::prelude::*;
use spherecast::{HostFrame, HostScene, scene_file};
use spherecast_core::{HitMode, Kernel};

/// The benchmark scenes, in the order of the table.
const SCENES: [&str; 6] = [
    "fig8-1024",
    "gloss-1024",
    "grid4",
    "grid16",
    "grid64",
    "grid256",
];

/// Rows per rayon task: large enough that scheduling is negligible next to
/// rendering, small enough to balance two threads.
const ROWS_PER_TASK: usize = 8;

fn scene_path(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("benches/scenes")
        .join(format!("{name}.toml"))
}

/// A benchmark scene, read with the CLI's own scene-file reader.
fn load(name: &str) -> HostScene {
    let path = scene_path(name);
    scene_file::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn frame(scene: &HostScene) -> Box<HostFrame> {
    Box::new(HostFrame::new(scene, HitMode::Near).expect("benchmark scene is valid"))
}

/// Renders the whole frame on `pool` (or the calling thread when `None`).
fn render(frame: &HostFrame, kernel: Kernel, pool: Option<&rayon::ThreadPool>, out: &mut [f32]) {
    match pool {
        None => frame.render(kernel, out).expect("buffer fits the frame"),
        Some(pool) => {
            let width = frame.width() as usize;
            pool.install(|| {
                out.par_chunks_mut(width * ROWS_PER_TASK)
                    .enumerate()
                    .for_each(|(band, rows)| {
                        for (k, row) in rows.chunks_exact_mut(width).enumerate() {
                            let j = (band * ROWS_PER_TASK + k) as u32;
                            frame.render_row(kernel, j, row).expect("row fits");
                        }
                    });
            });
        }
    }
}

fn configure(c: &mut Criterion) -> Criterion {
    std::mem::take(c)
        .sample_size(10)
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
}

fn scenes(c: &mut Criterion) {
    for name in SCENES {
        let frame = frame(&load(name));
        let mut out = vec![0.0f32; frame.pixel_count()];
        let mut group = c.benchmark_group(format!("scene/{name}"));
        group.throughput(Throughput::Elements(frame.pixel_count() as u64));
        for kernel in Kernel::ALL {
            group.bench_function(BenchmarkId::from_parameter(kernel.name()), |b| {
                b.iter(|| render(&frame, kernel, None, &mut out));
            });
        }
        group.finish();
    }
}

fn resolution(c: &mut Criterion) {
    let base = load("gloss-1024");
    let mut group = c.benchmark_group("resolution/gloss-1024");
    for size in [256u32, 512, 1024, 2048] {
        let mut scene = base.clone();
        let scale = size as f32 / base.camera.width as f32;
        scene.camera.width = size;
        scene.camera.height = size;
        scene.camera.focal_length *= scale;
        let frame = frame(&scene);
        let mut out = vec![0.0f32; frame.pixel_count()];
        group.throughput(Throughput::Elements(frame.pixel_count() as u64));
        for kernel in Kernel::ALL {
            group.bench_with_input(BenchmarkId::new(kernel.name(), size), &size, |b, _| {
                b.iter(|| render(&frame, kernel, None, &mut out));
            });
        }
    }
    group.finish();
}

fn threads(c: &mut Criterion) {
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a pool of two threads");
    for name in SCENES {
        let frame = frame(&load(name));
        let mut out = vec![0.0f32; frame.pixel_count()];
        let mut group = c.benchmark_group(format!("threads/{name}"));
        group.throughput(Throughput::Elements(frame.pixel_count() as u64));
        for kernel in Kernel::ALL {
            for (threads, pool) in [(1, None), (2, Some(&two))] {
                group.bench_with_input(
                    BenchmarkId::new(kernel.name(), threads),
                    &threads,
                    |b, _| {
                        b.iter(|| render(&frame, kernel, pool, &mut out));
                    },
                );
            }
        }
        group.finish();
    }
}

fn prepare(c: &mut Criterion) {
    for name in SCENES {
        let scene = load(name);
        c.bench_function(&format!("prepare/{name}"), |b| {
            b.iter(|| frame(std::hint::black_box(&scene)));
        });
    }
}

/// The clouds' sizes.
const CLOUDS: [usize; 4] = [1 << 10, 1 << 14, 1 << 17, 1 << 20];

fn clouds(c: &mut Criterion) {
    for n in CLOUDS {
        let scene = spherecast_tests::cloud::scene(n, spherecast_tests::cloud::SEED);
        let mut frame = frame(&scene);
        let mut out = vec![0.0f32; frame.pixel_count()];
        let mut group = c.benchmark_group(format!("cloud/{n}"));
        // The 2^20 cloud takes a fraction of a second a frame.
        group.sample_size(10);
        group.measurement_time(Duration::from_secs(if n >= 1 << 20 { 6 } else { 3 }));
        group.throughput(Throughput::Elements(frame.pixel_count() as u64));
        group.bench_function("prepare", |b| {
            b.iter(|| {
                frame
                    .update(&scene, HitMode::Near, Kernel::Simd)
                    .expect("valid")
            });
        });
        group.bench_function("render", |b| {
            b.iter(|| render(&frame, Kernel::Simd, None, &mut out));
        });
        group.bench_function("frame", |b| {
            b.iter(|| {
                frame
                    .update(&scene, HitMode::Near, Kernel::Simd)
                    .expect("valid");
                render(&frame, Kernel::Simd, None, &mut out);
            });
        });
        group.finish();
    }
}

fn cloud_threads(c: &mut Criterion) {
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .expect("a pool of two threads");
    let n = 1 << 17;
    let scene = spherecast_tests::cloud::scene(n, spherecast_tests::cloud::SEED);
    let mut frame = frame(&scene);
    let mut out = vec![0.0f32; frame.pixel_count()];
    let mut group = c.benchmark_group(format!("cloud-threads/{n}"));
    group.sample_size(10);
    group.throughput(Throughput::Elements(frame.pixel_count() as u64));
    for (threads, pool) in [(1, None), (2, Some(&two))] {
        group.bench_with_input(BenchmarkId::new("frame", threads), &threads, |b, _| {
            b.iter(|| {
                frame
                    .update(&scene, HitMode::Near, Kernel::Simd)
                    .expect("valid");
                render(&frame, Kernel::Simd, pool, &mut out);
            });
        });
    }
    group.finish();
}

fn benches(c: &mut Criterion) {
    let mut c = configure(c);
    scenes(&mut c);
    resolution(&mut c);
    threads(&mut c);
    prepare(&mut c);
    clouds(&mut c);
    cloud_threads(&mut c);
}

criterion_group!(throughput, benches);
criterion_main!(throughput);
