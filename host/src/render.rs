//! Whole frames on many threads: rows shared out among workers, brightness
//! in one `f32` buffer, tone applied afterwards.
//!
//! Every pixel depends only on the frame and its own position, so the
//! split of rows among threads cannot change a single bit of the result;
//! `normalize` tone is a second pass over the finished buffer, so it sees
//! the same frame whatever the split.

use rayon::prelude::*;
use spherecast_core::{Fork, Kernel, Rgb, Tone, ToneMap};

use crate::{Error, HostFrame};

/// The most memory the image buffers of one render may take: 1 GiB.
///
/// Counted as `width * height * bytes_per_pixel`, where a pixel costs 4
/// bytes of brightness (`f32`) plus its output samples (1 byte for 8-bit
/// PNG; 4 for 16-bit, the `u16` levels and their big-endian bytes; none
/// for PFM, which is written from the brightness).
/// A larger image is refused before anything is allocated.
pub const MEMORY_CAP: u64 = 1 << 30;

/// Checks a `width x height` image of `bytes_per_pixel` against
/// [`MEMORY_CAP`].
///
/// # Errors
/// [`Error::TooLarge`] over the cap.
pub fn check_memory(width: u32, height: u32, bytes_per_pixel: usize) -> Result<(), Error> {
    let bytes = u64::from(width) * u64::from(height) * bytes_per_pixel as u64;
    if bytes <= MEMORY_CAP {
        Ok(())
    } else {
        Err(Error::TooLarge {
            width,
            height,
            bytes_per_pixel,
        })
    }
}

/// The worker threads rows are rendered on.
pub struct Threads {
    count: usize,
    /// `None` for one thread: the caller's own, with no pool to hand over to.
    pool: Option<rayon::ThreadPool>,
}

impl Threads {
    /// The most threads accepted.
    pub const MAX: usize = 1024;

    /// `count` worker threads (`1..=`[`Threads::MAX`]).
    ///
    /// # Errors
    /// [`Error::Threads`] when the count is out of range or the threads
    /// cannot be started.
    pub fn new(count: usize) -> Result<Self, Error> {
        if !(1..=Self::MAX).contains(&count) {
            return Err(Error::Threads(format!(
                "{count} threads asked for; use 1..={}",
                Self::MAX
            )));
        }
        let pool = if count == 1 {
            None
        } else {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(count)
                .thread_name(|i| format!("spherecast-{i}"))
                .build()
                .map_err(|e| Error::Threads(e.to_string()))?;
            Some(pool)
        };
        Ok(Self { count, pool })
    }

    /// One thread per core the system reports (at least one).
    ///
    /// # Errors
    /// As [`Threads::new`].
    pub fn all_cores() -> Result<Self, Error> {
        let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
        Self::new(cores.min(Self::MAX))
    }

    /// How many threads render.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Runs `f` with a [`Fork`] on these threads, for preparing a frame
    /// ([`HostFrame::new_on`]): rayon's join inside the pool, or one
    /// closure after the other on one thread.
    pub fn fork<R: Send>(&self, f: impl FnOnce(&PoolFork) -> R + Send) -> R {
        match &self.pool {
            None => f(&PoolFork { threads: 1 }),
            Some(pool) => pool.install(|| {
                f(&PoolFork {
                    threads: self.count,
                })
            }),
        }
    }
}

/// The [`Fork`] of [`Threads::fork`]: `rayon::join` in the pool it runs
/// in, or sequential for one thread.
#[derive(Clone, Copy, Debug)]
pub struct PoolFork {
    threads: usize,
}

impl Fork for PoolFork {
    fn join<A, B, RA, RB>(&self, a: A, b: B) -> (RA, RB)
    where
        A: FnOnce() -> RA + Send,
        B: FnOnce() -> RB + Send,
        RA: Send,
        RB: Send,
    {
        if self.threads > 1 {
            rayon::join(a, b)
        } else {
            (a(), b())
        }
    }

    fn width(&self) -> usize {
        self.threads
    }
}

/// Renders `frame` as linear brightness into `out` (row-major,
/// `width * height` values), rows spread over `threads`.
///
/// # Errors
/// [`Error::Render`] when `out` has the wrong length.
pub fn render_brightness(
    frame: &HostFrame,
    kernel: Kernel,
    threads: &Threads,
    out: &mut [f32],
) -> Result<(), Error> {
    render_rows(frame, threads, out, |j, row| {
        frame.render_row(kernel, j, row)
    })
}

/// Fills `out` (row-major, `width * height` pixels) with `row(j, ..)` for
/// every row `j`, rows spread over `threads`.
fn render_rows<T: Send>(
    frame: &HostFrame,
    threads: &Threads,
    out: &mut [T],
    row: impl Fn(u32, &mut [T]) -> Result<(), spherecast_core::Error> + Sync,
) -> Result<(), Error> {
    let width = frame.width() as usize;
    if out.len() != frame.pixel_count() {
        return Err(Error::Render(spherecast_core::Error::BufferSize {
            expected: frame.pixel_count(),
            actual: out.len(),
        }));
    }
    let row = |(j, r): (usize, &mut [T])| row(j as u32, r);
    match &threads.pool {
        None => out.chunks_exact_mut(width).enumerate().try_for_each(row),
        Some(pool) => pool.install(|| {
            out.par_chunks_exact_mut(width)
                .enumerate()
                .try_for_each(row)
        }),
    }
    .map_err(Error::Render)
}

/// A rendered frame's linear brightness: one channel for a grey scene,
/// three for a colour scene.
#[derive(Clone, Debug, PartialEq)]
pub enum Picture {
    /// One value per pixel, row-major.
    Grey(Vec<f32>),
    /// One colour per pixel, row-major.
    Rgb(Vec<Rgb>),
}

impl Picture {
    /// Whether the picture has three channels.
    pub fn is_rgb(&self) -> bool {
        matches!(self, Picture::Rgb(_))
    }
}

/// Renders `frame` in its own channels (see [`Picture`]), rows spread over
/// `threads`.
///
/// # Errors
/// As [`render_brightness`] (never, for a buffer made here).
pub fn render_picture(
    frame: &HostFrame,
    kernel: Kernel,
    threads: &Threads,
) -> Result<Picture, Error> {
    if frame.is_grey() {
        return render(frame, kernel, threads).map(Picture::Grey);
    }
    let mut out = vec![Rgb::default(); frame.pixel_count()];
    render_colour(frame, kernel, threads, &mut out)?;
    Ok(Picture::Rgb(out))
}

/// Renders `frame` as linear colour into `out` (row-major), rows spread
/// over `threads`.
///
/// # Errors
/// [`Error::Render`] when `out` has the wrong length.
pub fn render_colour(
    frame: &HostFrame,
    kernel: Kernel,
    threads: &Threads,
    out: &mut [Rgb],
) -> Result<(), Error> {
    render_rows(frame, threads, out, |j, row| {
        frame.render_row_rgb(kernel, j, row)
    })
}

/// The tone map of a rendered picture: `bound` from the scene, `normalize`
/// from the range of the picture's values (over every channel).
pub fn picture_tone_map(frame: &HostFrame, tone: Tone, picture: &Picture) -> ToneMap {
    match (tone, picture) {
        (Tone::Normalize, Picture::Grey(b)) => ToneMap::normalize_frame(b),
        (Tone::Normalize, Picture::Rgb(c)) => ToneMap::normalize_rgb_frame(c),
        _ => frame.bound_tone(),
    }
}

/// Renders `frame` into a new brightness buffer (see [`render_brightness`]).
///
/// # Errors
/// As [`render_brightness`] (never, for a buffer made here).
pub fn render(frame: &HostFrame, kernel: Kernel, threads: &Threads) -> Result<Vec<f32>, Error> {
    let mut out = vec![0.0; frame.pixel_count()];
    render_brightness(frame, kernel, threads, &mut out)?;
    Ok(out)
}

/// The tone map of a rendered frame: `bound` from the scene, `normalize`
/// from the brightness range of `brightness`.
pub fn tone_map(frame: &HostFrame, tone: Tone, brightness: &[f32]) -> ToneMap {
    match tone {
        Tone::Bound => frame.bound_tone(),
        Tone::Normalize => ToneMap::normalize_frame(brightness),
        // A tone added to the core later: its bound map until the host learns it.
        _ => frame.bound_tone(),
    }
}

/// A picture's PNG samples: one per pixel for grey, three for colour.
pub fn samples<T>(map: &ToneMap, picture: &Picture, level: impl Fn(&ToneMap, f32) -> T) -> Vec<T> {
    match picture {
        Picture::Grey(b) => b.iter().map(|&b| level(map, b)).collect(),
        Picture::Rgb(c) => c
            .iter()
            .flat_map(|c| c.to_array())
            .map(|v| level(map, v))
            .collect(),
    }
}

/// Brightness to 8-bit pixel levels.
pub fn to_u8(map: &ToneMap, brightness: &[f32]) -> Vec<u8> {
    brightness.iter().map(|&b| map.to_u8(b)).collect()
}

/// Brightness to 16-bit pixel levels.
pub fn to_u16(map: &ToneMap, brightness: &[f32]) -> Vec<u16> {
    brightness.iter().map(|&b| map.to_u16(b)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_cap_is_inclusive_and_counts_every_byte() {
        // 16384 x 16384 f32 is exactly 1 GiB: allowed; one more byte per
        // pixel is not.
        assert!(check_memory(16384, 16384, 4).is_ok());
        assert!(check_memory(16384, 16384, 5).is_err());
        assert!(check_memory(16384, 16383, 4).is_ok());
    }

    #[test]
    fn thread_counts_outside_the_range_are_refused() {
        assert!(Threads::new(0).is_err());
        assert!(Threads::new(Threads::MAX + 1).is_err());
        assert_eq!(Threads::new(3).unwrap().count(), 3);
    }
}
