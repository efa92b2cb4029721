//! The firmware's drawing code on the desktop: `draw_frame` streams the
//! orbit around the gallery, 240 x 240 RGB565, into
//! embedded-graphics-simulator's display, and prints the frame rate.
//!
//! ```text
//! cargo run --release -p spherecast --features simulator --example simulator
//! cargo run --release -p spherecast --features simulator --example simulator -- --png frames --frames 48
//! ```
//!
//! With `--png DIR` no window opens: the frames (`--frames N`, default
//! 240, at `--fps F`, default 30) go to `DIR/frame-0001.png`, ... as the
//! simulator's output images. Without it the window plays the orbit in a
//! loop until it is closed (or for `--seconds S`).

use std::path::PathBuf;
use std::process::ExitCode;
use std::time::{Duration, Instant};

use embedded_graphics_simulator::{SimulatorEvent, Window};
use spherecast::simulator::{self, FrameTime, SIZE};

struct Options {
    png: Option<PathBuf>,
    frames: usize,
    fps: f64,
    seconds: Option<f64>,
}

fn options() -> Result<Options, String> {
    let mut options = Options {
        png: None,
        frames: 240,
        fps: 30.0,
        seconds: None,
    };
    let mut args = std::env::args().skip(1);
    while let Some(arg) = args.next() {
        let mut value = || args.next().ok_or(format!("{arg} needs a value"));
        match arg.as_str() {
            "--png" => options.png = Some(PathBuf::from(value()?)),
            "--frames" => {
                options.frames = value()?
                    .parse()
                    .ok()
                    .filter(|&n| n > 0)
                    .ok_or("--frames must be a positive integer")?;
            }
            "--fps" => {
                options.fps = value()?
                    .parse()
                    .ok()
                    .filter(|f: &f64| f.is_finite() && *f > 0.0)
                    .ok_or("--fps must be a positive number")?;
            }
            "--seconds" => {
                options.seconds = Some(
                    value()?
                        .parse()
                        .ok()
                        .filter(|s: &f64| s.is_finite() && *s > 0.0)
                        .ok_or("--seconds must be a positive number")?,
                );
            }
            other => {
                return Err(format!(
                    "unexpected argument `{other}`: use --png DIR, --frames N, --fps F, --seconds S"
                ));
            }
        }
    }
    Ok(options)
}

/// `N frames: prepare X us, draw_frame Y ms a frame (Z fps)`.
fn summary(times: &[FrameTime]) -> String {
    let n = times.len().max(1) as f64;
    let prepare: Duration = times.iter().map(|t| t.prepare).sum();
    let draw: Duration = times.iter().map(|t| t.draw).sum();
    let per_frame = (prepare + draw).as_secs_f64() / n;
    format!(
        "{} frames of {SIZE}x{SIZE}: Frame::new {:.1} us, draw_frame {:.3} ms a frame ({:.0} fps)",
        times.len(),
        prepare.as_secs_f64() / n * 1e6,
        draw.as_secs_f64() / n * 1e3,
        1.0 / per_frame.max(1e-9)
    )
}

fn run(options: Options) -> Result<(), String> {
    let animation = simulator::display_orbit().map_err(|e| e.report())?;
    if let Some(dir) = &options.png {
        std::fs::create_dir_all(dir).map_err(|e| format!("{}: {e}", dir.display()))?;
        let times = simulator::write_pngs(&animation, options.fps, options.frames, dir)
            .map_err(|e| e.report())?;
        println!("wrote {} frames into {}", times.len(), dir.display());
        println!("{}", summary(&times));
        return Ok(());
    }
    let mut display = simulator::display();
    let mut row = vec![[0u8; 3]; SIZE as usize];
    let mut window = Window::new(
        "spherecast: draw_frame 240x240 RGB565",
        &simulator::output_settings(),
    );
    let start = Instant::now();
    let mut times = Vec::new();
    let mut reported = Instant::now();
    'play: loop {
        let t = start.elapsed().as_secs_f64();
        if options.seconds.is_some_and(|s| t >= s) {
            break;
        }
        let time =
            simulator::draw_at(&animation, t, &mut display, &mut row).map_err(|e| e.report())?;
        times.push(time);
        window.update(&display);
        for event in window.events() {
            if matches!(event, SimulatorEvent::Quit) {
                break 'play;
            }
        }
        if reported.elapsed() >= Duration::from_secs(1) {
            let shown = times.len() as f64 / reported.elapsed().as_secs_f64();
            println!("{}; window {shown:.0} fps", summary(&times));
            times.clear();
            reported = Instant::now();
        }
    }
    if !times.is_empty() {
        println!("{}", summary(&times));
    }
    Ok(())
}

fn main() -> ExitCode {
    match options().and_then(run) {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("simulator: {message}");
            ExitCode::from(2)
        }
    }
}
