//! Timing the render alone: no parsing, no toning, no file output, just
//! the kernel filling a caller's `f32` frame buffer.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use spherecast_core::{Fork, Kernel, Pass};

use spherecast_core::Rgb;

use crate::render::{Threads, render_brightness, render_colour};
use crate::{Error, HostFrame};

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
    // into one of its three channels.
    let grey = frame.is_grey();
    let size = |yes: bool| if yes { frame.pixel_count() } else { 0 };
    let mut buffer = vec![0.0f32; size(grey)];
    let mut colour = vec![Rgb::default(); size(!grey)];
    let mut once = || -> Result<(), Error> {
        if grey {
            render_brightness(frame, kernel, threads, &mut buffer)?;
        } else {
            render_colour(frame, kernel, threads, &mut colour)?;
        }
        // Keep the optimiser from dropping a frame nobody reads.
        std::hint::black_box((&buffer, &colour));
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

/// A [`Fork`] that times the passes of a preparation it runs on
/// another fork: each pass from the end of the one before (or from the
/// start).
pub struct PassTimes<'f, F> {
    fork: &'f F,
    last: Mutex<(Instant, Vec<(Pass, Duration)>)>,
}

impl<'f, F: Fork> PassTimes<'f, F> {
    /// Starts the clock.
    pub fn new(fork: &'f F) -> Self {
        Self {
            fork,
            last: Mutex::new((Instant::now(), Vec::new())),
        }
    }

    /// The passes reported, in order, each with its time.
    pub fn into_times(self) -> Vec<(Pass, Duration)> {
        self.last
            .into_inner()
            .map_or_else(|e| e.into_inner().1, |(_, v)| v)
    }
}

impl<F: Fork> Fork for PassTimes<'_, F> {
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        self.fork.join(a, b)
    }

    fn width(&self) -> usize {
        self.fork.width()
    }

    fn passed(&self, pass: Pass) {
        let now = Instant::now();
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        let took = now - last.0;
        last.1.push((pass, took));
        last.0 = now;
    }
}

/// Each pass's shorter time of `best` and `passes`, two timings of the
/// same preparation (`best` empty at first).
pub fn best_passes(
    best: Vec<(Pass, Duration)>,
    passes: Vec<(Pass, Duration)>,
) -> Vec<(Pass, Duration)> {
    let same = best.len() == passes.len() && best.iter().zip(&passes).all(|(a, b)| a.0 == b.0);
    if !same {
        return passes;
    }
    best.into_iter()
        .zip(passes)
        .map(|((pass, a), (_, b))| (pass, a.min(b)))
        .collect()
}

/// The line `bench --passes` prints: each pass of one preparation and its
/// time, e.g. `prepare passes: validate 0.71 ms, curve order 1.52 ms, ...`.
pub fn passes_line(passes: &[(Pass, Duration)]) -> String {
    if passes.is_empty() {
        return "prepare passes: none (the scene is prepared inline, in one pass)".to_owned();
    }
    let each: Vec<String> = passes
        .iter()
        .map(|(pass, took)| format!("{} {:.2} ms", pass.name(), took.as_secs_f64() * 1e3))
        .collect();
    format!("prepare passes: {}", each.join(", "))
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

/// The one-line summary `bench` ends with, e.g.
/// `spherecast simd 1024x1024 spheres=16 samples=1 grey threads=1: median
/// 3.210 ms, 326.6 Mrays/s (best 3.100 ms, 338.2 Mrays/s); prepare
/// 0.012 ms [x86-64-v3]` (`samples^2` rays per pixel; `grey` or `rgb`;
/// `prepare` the time to prepare the scene for the camera, which a moving
/// camera pays every frame).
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
        kernel.resolve().name(),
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

#[cfg(test)]
mod tests {
    use super::*;

    fn ms(v: u64) -> Duration {
        Duration::from_millis(v)
    }

    #[test]
    fn best_passes_keeps_each_pass_shortest_time() {
        let first = best_passes(
            Vec::new(),
            vec![(Pass::Validate, ms(5)), (Pass::Spheres, ms(9))],
        );
        assert_eq!(first, vec![(Pass::Validate, ms(5)), (Pass::Spheres, ms(9))]);
        let both = best_passes(first, vec![(Pass::Validate, ms(7)), (Pass::Spheres, ms(4))]);
        assert_eq!(both, vec![(Pass::Validate, ms(5)), (Pass::Spheres, ms(4))]);
    }

    #[test]
    fn best_passes_takes_a_different_preparation_whole() {
        let best = vec![(Pass::Validate, ms(1)), (Pass::Spheres, ms(1))];
        let other = vec![(Pass::Validate, ms(3)), (Pass::CurveOrder, ms(8))];
        assert_eq!(best_passes(best, other.clone()), other);
    }
}
