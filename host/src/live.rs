//! The live view, `spherecast view SCENE` (feature `view`): a window that
//! re-renders the scene on every change of its camera.
//!
//! The window is [`minifb`]'s, which on Linux talks to X11 through
//! `x11-dl`: libX11 is loaded when the window opens, so building needs no
//! system library and a machine without a display only fails to open one.
//!
//! Keys ([`Action::for_key`]): W/S track forward and back, A/D left and
//! right (horizontally, along the view's pan), R/F up and down; the arrows
//! pan and tilt; `+`/`-` change the focal length; K toggles the kernel, N
//! cycles the samples (1, 2, 4), T toggles the tone; P prints the current
//! camera as a TOML `[camera]` table on stdout; Space plays or pauses the
//! camera path; Esc or Q quits. The title bar shows the last frame's time
//! and the frames per second.

use std::io::Write;
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use minifb::{InputCallback, Key, Window, WindowOptions};
use spherecast_core::{Camera, Encoding, HitMode, Kernel, Tone, Vec3};

use crate::path::CameraPath;
use crate::render::{self, Picture, Threads};
use crate::view::View;
use crate::{Error, HostFrame, HostScene, scene_file};

/// How the view renders, and when it stops.
pub struct Options {
    /// The kernel it starts with (K toggles).
    pub kernel: Kernel,
    /// Which intersection is shaded.
    pub hit: HitMode,
    /// The tone it starts with (T toggles).
    pub tone: Tone,
    /// How toned values are shown.
    pub encoding: Encoding,
    /// Samples over the scene's own (N cycles).
    pub samples: Option<u32>,
    /// The render threads.
    pub threads: Threads,
    /// Quit after this many seconds (for measurements and tests).
    pub quit_after: Option<f64>,
    /// The window's frame-rate cap, 0 for none.
    pub max_fps: usize,
    /// `--scale`, already applied to the scene; applied again to each
    /// camera of the path.
    pub scale: View,
    /// The scene's camera before the scale: the base the path moves.
    pub unscaled: Camera,
}

/// What a key does to the view.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action {
    /// Move the eye by this many steps right, down and forward, in the
    /// view's horizontal frame (forward follows the pan).
    Track(f32, f32, f32),
    /// Pan by this many degrees.
    Pan(f32),
    /// Tilt by this many degrees.
    Tilt(f32),
    /// Multiply the focal length.
    Zoom(f32),
    /// Toggle the kernel.
    Kernel,
    /// Cycle the samples.
    Samples,
    /// Toggle the tone.
    Tone,
    /// Print the camera.
    Print,
    /// Play or pause the camera path.
    Play,
    /// Close the window.
    Quit,
}

/// Degrees per arrow press.
pub const TURN: f32 = 5.0;
/// Focal-length factor per `+` press.
pub const ZOOM: f32 = 1.1;

impl Action {
    /// The action of `key`, if any.
    pub fn for_key(key: Key) -> Option<Action> {
        Some(match key {
            Key::W => Action::Track(0.0, 0.0, 1.0),
            Key::S => Action::Track(0.0, 0.0, -1.0),
            Key::A => Action::Track(-1.0, 0.0, 0.0),
            Key::D => Action::Track(1.0, 0.0, 0.0),
            Key::R => Action::Track(0.0, -1.0, 0.0),
            Key::F => Action::Track(0.0, 1.0, 0.0),
            Key::Left => Action::Pan(-TURN),
            Key::Right => Action::Pan(TURN),
            Key::Up => Action::Tilt(TURN),
            Key::Down => Action::Tilt(-TURN),
            Key::Equal | Key::NumPadPlus => Action::Zoom(ZOOM),
            Key::Minus | Key::NumPadMinus => Action::Zoom(1.0 / ZOOM),
            Key::K => Action::Kernel,
            Key::N => Action::Samples,
            Key::T => Action::Tone,
            Key::P => Action::Print,
            Key::Space => Action::Play,
            Key::Escape | Key::Q => Action::Quit,
            _ => return None,
        })
    }
}

/// The world-frame move of `steps` (right, down, forward) for a camera
/// panned by `pan` degrees: forward is the view's direction projected on
/// the horizontal plane, so W walks where the camera looks.
pub fn track_vector(pan: f32, (right, down, forward): (f32, f32, f32), step: f32) -> Vec3 {
    let (sin, cos) = pan.to_radians().sin_cos();
    let ahead = Vec3::new(sin, 0.0, cos);
    let side = Vec3::new(cos, 0.0, -sin);
    (side * right + Vec3::Y * down + ahead * forward) * step
}

/// A track step for `scene`: a twentieth of the median distance from the
/// eye to the spheres' centres (so a floor sphere far away does not
/// count), at least one unit.
pub fn track_step(scene: &HostScene) -> f32 {
    let mut distances: Vec<f32> = scene
        .spheres
        .iter()
        .map(|s| (s.center - scene.camera.eye).length_squared().sqrt())
        .collect();
    distances.sort_by(f32::total_cmp);
    let median = distances.get(distances.len() / 2).copied().unwrap_or(20.0);
    (median / 20.0).max(1.0)
}

/// The camera as the `[camera]` table of a scene file, as
/// [`scene_file::to_toml`] writes it (so a view can be saved as a scene).
pub fn camera_toml(scene: &HostScene) -> String {
    let text = scene_file::to_toml(scene);
    let start = text.find("[camera]").unwrap_or(0);
    let end = text[start..]
        .find("\n\n")
        .map_or(text.len(), |at| start + at + 1);
    text[start..end].to_owned()
}

/// Every key press, in order, as the window reports it: a press and its
/// release between two frames still counts (polling the keys that are
/// down would miss it), and a held key repeats as the system repeats it.
struct Presses(Arc<Mutex<Vec<Key>>>);

impl InputCallback for Presses {
    fn add_char(&mut self, _: u32) {}

    fn set_key_state(&mut self, key: Key, down: bool) {
        if down && let Ok(mut keys) = self.0.lock() {
            keys.push(key);
        }
    }
}

/// `0x00RRGGBB` window pixels of a picture toned by `map`.
fn window_pixels(picture: &Picture, map: &spherecast_core::ToneMap, out: &mut [u32]) {
    match picture {
        Picture::Grey(b) => {
            for (o, &b) in out.iter_mut().zip(b) {
                *o = u32::from(map.to_u8(b)) * 0x01_01_01;
            }
        }
        Picture::Rgb(c) => {
            for (o, c) in out.iter_mut().zip(c) {
                let [r, g, b] = c.to_array().map(|v| u32::from(map.to_u8(v)));
                *o = (r << 16) | (g << 8) | b;
            }
        }
    }
}

/// Opens the window on `scene` and runs until it is closed, Esc or Q is
/// pressed, or `quit_after` has passed; plays `path` (looping) from the
/// start, if given. On exit prints the number of frames, their mean
/// render time and the frames per second on stderr.
///
/// # Errors
/// [`Error::Animation`] when the window cannot be opened (no display);
/// a scene error if a move made the camera invalid is shown in the
/// title instead, and the last good picture stays.
pub fn run(
    scene: HostScene,
    path: Option<CameraPath>,
    origin: &str,
    options: Options,
) -> Result<(), Error> {
    let (width, height) = (scene.camera.width as usize, scene.camera.height as usize);
    let mut window = Window::new(
        &format!("spherecast view - {origin}"),
        width,
        height,
        WindowOptions::default(),
    )
    .map_err(|e| Error::Animation(format!("cannot open a window: {e}")))?;
    window.set_target_fps(options.max_fps);
    let presses = Arc::new(Mutex::new(Vec::new()));
    window.set_input_callback(Box::new(Presses(Arc::clone(&presses))));
    let base = options.unscaled;
    let step = track_step(&scene);
    let mut view = scene;
    let mut kernel = options.kernel;
    let mut tone = options.tone;
    let samples_given = options.samples.unwrap_or(view.samples);
    let mut samples = samples_given;
    let mut playing = path.is_some();
    let mut clock = 0.0f64;
    let mut buffer = vec![0u32; width * height];
    let start = Instant::now();
    let mut last_tick = Instant::now();
    let mut dirty = true;
    let mut kept: Option<HostFrame> = None;
    let mut frames = 0u64;
    let mut render_time = Duration::ZERO;
    let mut window_frames = 0u32;
    let mut window_start = Instant::now();
    let mut last_frame = Duration::ZERO;
    let mut problem: Option<String> = None;
    while window.is_open() {
        if options
            .quit_after
            .is_some_and(|s| start.elapsed().as_secs_f64() >= s)
        {
            break;
        }
        let mut print = false;
        let mut quit = false;
        let keys: Vec<Key> = match presses.lock() {
            Ok(mut keys) => keys.drain(..).collect(),
            Err(_) => Vec::new(),
        };
        for key in keys {
            let Some(action) = Action::for_key(key) else {
                continue;
            };
            let camera: &mut Camera = &mut view.camera;
            match action {
                Action::Track(x, y, z) => camera.track(track_vector(camera.pan, (x, y, z), step)),
                Action::Pan(d) => camera.pan(d),
                Action::Tilt(d) => camera.tilt(d),
                Action::Zoom(k) => camera.focal_length *= k,
                Action::Kernel => {
                    kernel = match kernel {
                        Kernel::Simd => Kernel::Scalar,
                        _ => Kernel::Simd,
                    }
                }
                Action::Samples => {
                    samples = match samples {
                        1 => 2,
                        2 => 4,
                        _ => 1,
                    }
                }
                Action::Tone => {
                    tone = match tone {
                        Tone::Bound => Tone::Normalize,
                        _ => Tone::Bound,
                    }
                }
                Action::Print => print = true,
                Action::Play => playing = !playing && path.is_some(),
                Action::Quit => quit = true,
            }
            // A camera move takes over from the path.
            if matches!(
                action,
                Action::Track(..) | Action::Pan(_) | Action::Tilt(_) | Action::Zoom(_)
            ) {
                playing = false;
            }
            if !matches!(action, Action::Print | Action::Quit) {
                dirty = true;
            }
        }
        if quit {
            break;
        }
        let now = Instant::now();
        if playing && let Some(path) = &path {
            clock += (now - last_tick).as_secs_f64();
            let length = path.duration();
            let t = if length > 0.0 { clock % length } else { 0.0 };
            let before = view.camera;
            view.camera = path.camera_at(&base, t);
            // A scale that fits the scene fits every camera of its path.
            if options.scale.apply(&mut view).is_err() {
                view.camera = before;
            }
            dirty = true;
        }
        last_tick = now;
        if dirty {
            let began = Instant::now();
            view.samples = samples;
            // The frame of the last camera, prepared again in place on the
            // render threads (its storage reused), or made the first time.
            match HostFrame::update_in_slot(&mut kept, &view, options.hit, &options.threads) {
                Ok(frame) => {
                    let picture = render::render_picture(frame, kernel, &options.threads)?;
                    let map = render::picture_tone_map(frame, tone, &picture)
                        .with_encoding(options.encoding);
                    window_pixels(&picture, &map, &mut buffer);
                    problem = None;
                }
                Err(e) => problem = Some(e.to_string()),
            }
            last_frame = began.elapsed();
            render_time += last_frame;
            frames += 1;
            window_frames += 1;
            dirty = false;
            window
                .update_with_buffer(&buffer, width, height)
                .map_err(|e| Error::Animation(format!("cannot draw the window: {e}")))?;
        } else {
            window.update();
        }
        if print {
            let mut out = std::io::stdout().lock();
            let _ = writeln!(out, "{}", camera_toml(&view)).and_then(|()| out.flush());
        }
        let since = window_start.elapsed();
        if since >= Duration::from_millis(500) {
            let fps = f64::from(window_frames) / since.as_secs_f64();
            window_frames = 0;
            window_start = Instant::now();
            let state = if playing { "playing" } else { "paused" };
            let status = match &problem {
                Some(p) => format!(" - {p}"),
                None => String::new(),
            };
            window.set_title(&format!(
                "spherecast view - {origin} - {:.2} ms/frame, {fps:.0} fps - {} n={samples} {} - {}{status}",
                last_frame.as_secs_f64() * 1e3,
                kernel.resolve().name(),
                match tone {
                    Tone::Bound => "bound",
                    _ => "normalize",
                },
                if path.is_some() { state } else { "no path" },
            ));
        }
    }
    let seconds = start.elapsed().as_secs_f64();
    let mean = if frames > 0 {
        render_time.as_secs_f64() * 1e3 / frames as f64
    } else {
        0.0
    };
    let _ = writeln!(
        std::io::stderr().lock(),
        "spherecast view: {frames} frames in {seconds:.2} s ({:.1} fps), render {mean:.3} ms a frame",
        frames as f64 / seconds.max(1e-9)
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keys_do_what_the_readme_says() {
        assert_eq!(Action::for_key(Key::Right), Some(Action::Pan(TURN)));
        assert_eq!(Action::for_key(Key::Up), Some(Action::Tilt(TURN)));
        assert_eq!(Action::for_key(Key::R), Some(Action::Track(0.0, -1.0, 0.0)));
        assert_eq!(Action::for_key(Key::P), Some(Action::Print));
        assert_eq!(Action::for_key(Key::Z), None);
    }

    #[test]
    fn forward_follows_the_pan_in_the_horizontal_plane() {
        let v = track_vector(0.0, (0.0, 0.0, 1.0), 2.0);
        assert_eq!(v, Vec3::new(0.0, 0.0, 2.0));
        let v = track_vector(90.0, (0.0, 0.0, 1.0), 1.0);
        assert!((v - Vec3::X).length() < 1e-6, "{v}");
        let v = track_vector(90.0, (1.0, 0.0, 0.0), 1.0);
        assert!((v - Vec3::new(0.0, 0.0, -1.0)).length() < 1e-6, "{v}");
        assert_eq!(
            track_vector(30.0, (0.0, -1.0, 0.0), 3.0),
            Vec3::new(0.0, -3.0, 0.0)
        );
    }

    #[test]
    fn the_printed_camera_reads_back_as_the_scenes_camera() {
        let mut scene = crate::preset::preset("fig3").unwrap();
        scene.camera.eye = Vec3::new(0.1, -2.5, 7.0);
        let table = camera_toml(&scene);
        assert!(
            table.starts_with("[camera]\n") && table.ends_with('\n'),
            "{table}"
        );
        let mut text = scene_file::to_toml(&scene);
        let at = text.find("[camera]").unwrap();
        let end = at + text[at..].find("\n\n").unwrap() + 1;
        text.replace_range(at..end, &table);
        assert_eq!(scene_file::parse(&text, "t").unwrap(), scene);
    }
}
