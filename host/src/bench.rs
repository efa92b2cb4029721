//! Timing the render alone: no parsing, no toning, no file output, just
//! the kernel filling a caller's `f32` frame buffer.

use std::time::{Duration, Instant};

use spherecast_core::{HitMode, Kernel};

use crate::render::{Threads, render_brightness, render_picture};
use crate::{Error, HostFrame, HostScene};

/// Times of the frames of one benchmark run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Timing {
    /// The median time per frame.
    pub median: Duration,
    /// The shortest time per frame.
    pub best: Duration,
    /// Frames timed.
    pub frames: usize,
}

/// Renders `frame` once untimed (to fault in the buffer and wake the
/// threads), then `repeat` times, timing each.
///
/// # Errors
/// [`Error::Render`] (not expected: the buffer is made to measure).
pub fn time_frames(
    frame: &HostFrame,
    kernel: Kernel,
    threads: &Threads,
    repeat: usize,
) -> Result<Timing, Error> {
    // A grey scene renders into one reused buffer of f32, a colour scene
    // in its own three channels (a new buffer each frame, as `render`
    // makes one).
    let mut buffer = vec![
        0.0f32;
        if frame.is_grey() {
            frame.pixel_count()
        } else {
            0
        }
    ];
    let mut once = || -> Result<(), Error> {
        if frame.is_grey() {
            render_brightness(frame, kernel, threads, &mut buffer)?;
            // Keep the optimiser from dropping a frame nobody reads.
            std::hint::black_box(&buffer);
        } else {
            std::hint::black_box(render_picture(frame, kernel, threads)?);
        }
        Ok(())
    };
    once()?;
    let mut times = Vec::with_capacity(repeat.max(1));
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        once()?;
        times.push(start.elapsed());
    }
    times.sort_unstable();
    let n = times.len();
    let median = if n % 2 == 1 {
        times[n / 2]
    } else {
        (times[n / 2 - 1] + times[n / 2]) / 2
    };
    Ok(Timing {
        median,
        best: times[0],
        frames: n,
    })
}

/// The instruction set this binary was compiled for, as the x86-64
/// micro-architecture levels name it (`x86-64-v3` is AVX2 + FMA, the level
/// at which one `f32x8` is one register), or the target architecture.
pub fn isa() -> &'static str {
    if cfg!(all(
        target_arch = "x86_64",
        target_feature = "avx2",
        target_feature = "fma"
    )) {
        "x86-64-v3"
    } else if cfg!(all(
        target_arch = "x86_64",
        target_feature = "sse4.2",
        target_feature = "popcnt"
    )) {
        "x86-64-v2"
    } else if cfg!(target_arch = "x86_64") {
        "x86-64"
    } else {
        std::env::consts::ARCH
    }
}

/// Re-prepares `frame` for `scene` `repeat` times in its own storage (as
/// a moving camera does each frame) and returns the median time: the
/// prepare step alone (validation, camera space, depth sort, tiles and
/// light grid), with no allocation.
///
/// # Errors
/// [`Error::Scene`] (not expected: `frame` was prepared from `scene`).
pub fn time_prepare(
    frame: &mut HostFrame,
    scene: &HostScene,
    hit: HitMode,
    kernel: Kernel,
    repeat: usize,
) -> Result<Duration, Error> {
    let mut times = Vec::with_capacity(repeat.max(1));
    for _ in 0..repeat.max(1) {
        let start = Instant::now();
        frame
            .update(scene, hit, kernel)
            .map_err(|error| Error::Scene {
                origin: "bench".to_owned(),
                error,
            })?;
        times.push(start.elapsed());
    }
    times.sort_unstable();
    Ok(times[times.len() / 2])
}

/// The one-line summary `bench` ends with, e.g.
/// `spherecast simd 1024x1024 spheres=16 samples=1 grey threads=1: median
/// 3.210 ms, 326.6 Mrays/s (best 3.100 ms, 338.2 Mrays/s); prepare 0.052 ms
/// [x86-64-v3]` (`samples^2` rays per pixel; `grey` or `rgb`; the prepare
/// time is [`time_prepare`]'s median).
pub fn summary(
    frame: &HostFrame,
    spheres: usize,
    kernel: Kernel,
    threads: usize,
    t: &Timing,
    prepare: Duration,
) -> String {
    let n = frame.samples();
    let rays = frame.pixel_count() as f64 * f64::from(n * n);
    let kind = if frame.is_grey() { "grey" } else { "rgb" };
    let mrays = |d: Duration| rays / d.as_secs_f64().max(1e-12) / 1e6;
    let ms = |d: Duration| d.as_secs_f64() * 1e3;
    format!(
        "spherecast {} {}x{} spheres={spheres} samples={n} {kind} threads={threads}: \
         median {:.3} ms, {:.1} Mrays/s (best {:.3} ms, {:.1} Mrays/s); prepare {:.3} ms [{}]",
        kernel.name(),
        frame.width(),
        frame.height(),
        ms(t.median),
        mrays(t.median),
        ms(t.best),
        mrays(t.best),
        ms(prepare),
        isa()
    )
}
