//! The firmware's drawing code on the desktop (feature `simulator`):
//! [`draw_frame`] streams RGB565 rows of a 240 x 240 frame into
//! embedded-graphics-simulator's display, as it streams them into a
//! display controller on the device. `host/examples/simulator.rs` plays
//! the orbit in the simulator's window (SDL2) or writes the frames to PNG
//! files without one ([`write_pngs`]).

use std::path::Path;
use std::time::{Duration, Instant};

use embedded_graphics::pixelcolor::{Rgb565, Rgb888};
use embedded_graphics::prelude::{Point, Size};
use embedded_graphics_simulator::{OutputSettings, OutputSettingsBuilder, SimulatorDisplay};
use spherecast_core::{DrawError, Encoding, HitMode, Kernel, draw_frame};

use crate::animate::{self, Animation};
use crate::view::View;
use crate::{CoreFrame, Error, HostFrame};

/// The display's width and height in pixels.
pub const SIZE: u32 = 240;

/// What a display shows: sRGB-encoded values, as its panel expects.
pub const ENCODING: Encoding = Encoding::Srgb;

/// The orbit preset ([`animate::ORBIT_PATH`] around the gallery) framed
/// for the 240 x 240 display: the gallery's horizontal field of view
/// (its 480 pixels at focal length 380 become 240 at 190).
///
/// # Errors
/// None in practice (the preset is built in).
pub fn display_orbit() -> Result<Animation, Error> {
    let mut animation = animate::animation_preset("orbit")?;
    let camera = &mut animation.scene.camera;
    camera.focal_length *= SIZE as f32 / camera.width as f32;
    camera.width = SIZE;
    camera.height = SIZE;
    Ok(animation)
}

/// A blank display of [`SIZE`].
pub fn display() -> SimulatorDisplay<Rgb565> {
    SimulatorDisplay::new(Size::new(SIZE, SIZE))
}

/// What drawing one frame took: preparing the [`HostFrame`] for the
/// moved camera, and [`draw_frame`] itself.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct FrameTime {
    /// `Frame::new` for this frame's camera.
    pub prepare: Duration,
    /// `draw_frame` into the display.
    pub draw: Duration,
}

/// Draws `animation` at `t` seconds into `display` with `draw_frame`,
/// one row at a time through `row` (the frame's width of pixels).
///
/// # Errors
/// The scene's error at that camera, or the draw error (a row of the
/// wrong width).
pub fn draw_at(
    animation: &Animation,
    t: f64,
    display: &mut SimulatorDisplay<Rgb565>,
    row: &mut [[u8; 3]],
) -> Result<FrameTime, Error> {
    let scene = animation.scene_at(t, &View::default())?;
    let start = Instant::now();
    let frame = HostFrame::new(&scene, HitMode::Near).map_err(|error| Error::Scene {
        origin: animation.origin.clone(),
        error,
    })?;
    let prepare = start.elapsed();
    let start = Instant::now();
    // The host frame holds one of the kernel's two kinds of frame.
    let drawn = match frame.core() {
        CoreFrame::Inline(small) => {
            draw_frame(small, Kernel::Simd, ENCODING, Point::zero(), row, display)
        }
        CoreFrame::Large(large) => {
            draw_frame(large, Kernel::Simd, ENCODING, Point::zero(), row, display)
        }
    };
    drawn.map_err(|e| {
        Error::Render(match e {
            DrawError::Render(e) => e,
            // The simulator's display never fails.
            DrawError::Target(never) => match never {},
        })
    })?;
    Ok(FrameTime {
        prepare,
        draw: start.elapsed(),
    })
}

/// The simulator's output settings: one screen pixel per display pixel.
pub fn output_settings() -> OutputSettings {
    OutputSettingsBuilder::new().scale(1).build()
}

/// Writes `frames` frames of `animation` at `fps` into `dir` (which must
/// exist) as `frame-0001.png`, ..., each the simulator's output image of
/// the display, with no window; returns the time of each frame.
///
/// # Errors
/// A frame's error, or [`Error::Write`] when a PNG cannot be saved.
pub fn write_pngs(
    animation: &Animation,
    fps: f64,
    frames: usize,
    dir: &Path,
) -> Result<Vec<FrameTime>, Error> {
    let mut display = display();
    let mut row = vec![[0u8; 3]; SIZE as usize];
    let settings = output_settings();
    let mut times = Vec::with_capacity(frames);
    for index in 0..frames {
        let time = draw_at(animation, index as f64 / fps, &mut display, &mut row)?;
        times.push(time);
        let path = dir.join(animate::frame_name(index, frames));
        let image = display.to_rgb_output_image(&settings);
        image.save_png(&path).map_err(|e| Error::Write {
            path: path.clone(),
            source: std::io::Error::other(e.to_string()),
        })?;
    }
    Ok(times)
}

/// An 8-bit RGB colour as the display shows it: rounded to RGB565 by
/// embedded-graphics' conversion, then widened back to 8 bits as the
/// simulator's output image widens it.
pub fn as_displayed([r, g, b]: [u8; 3]) -> [u8; 3] {
    let shown = Rgb888::from(Rgb565::from(Rgb888::new(r, g, b)));
    use embedded_graphics::pixelcolor::RgbColor;
    [shown.r(), shown.g(), shown.b()]
}
