//! Animations: a scene's camera path rendered frame by frame into an
//! animated PNG (APNG) or a folder of numbered PNG files.
//!
//! Frame `k` shows the camera at time `k / fps` ([`CameraPath::camera_at`])
//! and is exactly what `spherecast render` makes of the scene with that
//! camera: the same [`Frame`](spherecast_core::Frame), kernel, `bound` tone
//! and encoding. Rendering runs on one thread (each frame prepared and
//! its rows rendered on the render threads, in one frame's storage reused
//! along the path) while other threads encode the frames already
//! rendered: one for an APNG, whose frames are one stream, several for a
//! folder.
//! Nothing is left behind by a failure: an APNG goes through
//! [`output::write_atomically`], a folder is filled under a temporary name
//! beside its target and renamed onto it when complete.

use std::fs;
use std::io::{self, BufWriter, IsTerminal, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, sync_channel};
use std::sync::{Arc, Mutex};
use std::thread;
use std::time::{Duration, Instant};

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use spherecast_core::{Encoding, HitMode, Kernel, Tone, ToneMap, Vec3};

use crate::path::{CameraPath, PathTable};
use crate::render::{self, Threads};
use crate::view::View;
use crate::{Error, HostFrame, HostScene, image, output, preset, scene_file};

/// The highest frame rate an animation may have.
pub const MAX_FPS: f64 = 240.0;

/// The most frames one animation may have.
pub const MAX_FRAMES: usize = 100_000;

/// The animation presets' names, in order.
pub const PRESETS: [&str; 2] = ["report", "orbit"];

/// A scene and the path its camera follows.
#[derive(Clone, Debug)]
pub struct Animation {
    /// The scene; its camera is the base the path moves.
    pub scene: HostScene,
    /// How the camera moves.
    pub path: CameraPath,
    /// What errors call the scene (a file name or a preset's).
    pub origin: String,
}

impl Animation {
    /// The scene with its camera where the path has it at `t` seconds,
    /// changed by `view` (`--scale`, as `render` applies it).
    ///
    /// # Errors
    /// [`Error::Scale`] when `view`'s scale gives a size out of range.
    pub fn scene_at(&self, t: f64, view: &View) -> Result<HostScene, Error> {
        let mut scene = self.scene.clone();
        scene.camera = self.path.camera_at(&self.scene.camera, t);
        view.apply(&mut scene)?;
        Ok(scene)
    }
}

/// The moves of `spherecast animate report`: the report's figures 1 to 6
/// as one camera move, half a second on each figure and a second between
/// two. The scene is fig 2's (the sphere where figs 2 to 6 have it), and
/// fig 1, whose sphere sits (50, -50, 0) away, is seen from an eye moved
/// by the same (50, -50, 0): the same picture, as the light is at infinity.
pub const REPORT_MOVES: &str = "\
# fig 1: the eye (50, -50, -20) sees the sphere as fig 1's eye sees it
[[move]]
seconds = 0.5
hold = true

# fig 1 -> fig 2: the sphere moved by (50, -50, 0), so the eye by the opposite
[[move]]
seconds = 1.0
track = [-50.0, 50.0, 0.0]

[[move]]
seconds = 0.5
hold = true

# fig 2 -> fig 3: pan +15, tilt -15
[[move]]
seconds = 1.0
pan = 15.0
tilt = -15.0

[[move]]
seconds = 0.5
hold = true

# fig 3 -> fig 4: track (0, 0, 100)
[[move]]
seconds = 1.0
track = [0.0, 0.0, 100.0]

[[move]]
seconds = 0.5
hold = true

# fig 4 -> fig 5: track (150, -150, 0)
[[move]]
seconds = 1.0
track = [150.0, -150.0, 0.0]

[[move]]
seconds = 0.5
hold = true

# fig 5 -> fig 6: tilt -50
[[move]]
seconds = 1.0
tilt = -50.0

[[move]]
seconds = 0.5
hold = true
";

/// The times (seconds) at which `spherecast animate report` shows figures
/// 1 to 6 exactly: the start of each half-second hold.
pub const REPORT_FIGURE_TIMES: [f64; 6] = [0.0, 1.5, 3.0, 4.5, 6.0, 7.5];

/// The orbit of `spherecast animate orbit`, appended to
/// `host/scenes/gallery.toml`: one turn in eight seconds around the
/// middle of the spheres, starting from the gallery's own eye.
pub const ORBIT_PATH: &str = "
[camera_path.orbit]
center = [0.0, 0.0, 270.0]   # the middle of the five spheres
radius = 450.0               # the gallery's eye is 450 in front of it
height = -45.0               # and 45 above it (y is down)
turns = 1.0
seconds = 8.0
";

/// The text of `host/scenes/gallery.toml`.
const GALLERY: &str = include_str!("../scenes/gallery.toml");

/// The animation preset `name` (`report` or `orbit`).
///
/// # Errors
/// [`Error::Animation`] for any other name.
pub fn animation_preset(name: &str) -> Result<Animation, Error> {
    match name {
        "report" => {
            let mut scene = preset::preset("fig2")?;
            scene.camera.track(Vec3::new(50.0, -50.0, 0.0));
            let table: PathTable =
                toml::from_str(REPORT_MOVES).map_err(|e| Error::Animation(e.to_string()))?;
            let path = table.compile(&scene.camera).map_err(Error::Animation)?;
            Ok(Animation {
                scene,
                path,
                origin: name.to_owned(),
            })
        }
        "orbit" => {
            let text = format!("{GALLERY}{ORBIT_PATH}");
            let (scene, path) = scene_file::parse_animated(&text, name)?;
            let path = path.ok_or_else(|| Error::Animation("the orbit has no path".into()))?;
            Ok(Animation {
                scene,
                path,
                origin: name.to_owned(),
            })
        }
        _ => Err(Error::Animation(format!(
            "unknown animation preset `{name}`: the presets are {} (or give a scene file)",
            PRESETS.join(" and ")
        ))),
    }
}

/// Reads a scene file that must have a camera path.
///
/// # Errors
/// As [`scene_file::load_animated`], and [`Error::CameraPath`] when the
/// scene has no `[camera_path]`.
pub fn load(path: &Path) -> Result<Animation, Error> {
    let origin = path.display().to_string();
    let (scene, camera_path) = scene_file::load_animated(path)?;
    let path = camera_path.ok_or_else(|| Error::CameraPath {
        origin: origin.clone(),
        message: "has no [camera_path] to play: add one (see the README's camera paths) \
                  or use `spherecast render`"
            .to_owned(),
    })?;
    Ok(Animation {
        scene,
        path,
        origin,
    })
}

/// How many frames an animation has: `frames` if given, else
/// `round(seconds * fps)` (`seconds` defaulting to the path's duration),
/// at least one.
///
/// # Errors
/// [`Error::Animation`] when that is more than [`MAX_FRAMES`].
pub fn frame_count(
    duration: f64,
    fps: f64,
    seconds: Option<f64>,
    frames: Option<usize>,
) -> Result<usize, Error> {
    if let Some(n) = frames {
        return Ok(n);
    }
    let seconds = seconds.unwrap_or(duration);
    let count = (seconds * fps).round().max(1.0);
    if count > MAX_FRAMES as f64 {
        return Err(Error::Animation(format!(
            "{} frames ({} s at {} fps): at most {MAX_FRAMES} are supported; \
             lower --fps or --seconds",
            count,
            crate::error::number(seconds as f32),
            crate::error::number(fps as f32)
        )));
    }
    Ok(count as usize)
}

/// An APNG frame delay for `fps` as the `(numerator, denominator)` of
/// seconds that the format takes (`1/30` for 30 fps).
pub fn frame_delay(fps: f64) -> (u16, u16) {
    if fps.fract() == 0.0 && (1.0..=f64::from(u16::MAX)).contains(&fps) {
        return (1, fps as u16);
    }
    // In hundredths: 29.97 fps is 100/2997 s.
    let den = (fps * 100.0).round().clamp(1.0, f64::from(u16::MAX)) as u16;
    let divisor = gcd(100, den);
    (100 / divisor, den / divisor)
}

fn gcd(a: u16, b: u16) -> u16 {
    if b == 0 { a } else { gcd(b, a % b) }
}

/// How an animation is rendered and encoded.
#[derive(Clone, Copy)]
pub struct Settings<'a> {
    /// Which kernel renders.
    pub kernel: Kernel,
    /// Which intersection is shaded.
    pub hit: HitMode,
    /// How toned values are stored (the tone is always `bound`).
    pub encoding: Encoding,
    /// `--samples`, over the scene's own.
    pub samples: Option<u32>,
    /// The render threads for each frame's rows.
    pub threads: &'a Threads,
    /// The PNG compression ([`png::Compression::Fast`] by default).
    pub compression: png::Compression,
    /// `--scale`, applied to each frame's camera.
    pub view: View,
    /// Frames per second.
    pub fps: f64,
    /// How many frames.
    pub frames: usize,
}

/// Where an animation goes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// One animated PNG file.
    Apng(PathBuf),
    /// A folder of `frame-0001.png`, `frame-0002.png`, ... (more digits
    /// past 9999 frames).
    Frames(PathBuf),
}

impl Target {
    /// A folder for a path that ends in `/` or is an existing directory,
    /// else an APNG for a `.png` file.
    ///
    /// # Errors
    /// [`Error::Extension`] for a file name that does not end in `.png`.
    pub fn for_path(path: &Path) -> Result<Self, Error> {
        let text = path.as_os_str().to_string_lossy();
        if text.ends_with('/') || text.ends_with(std::path::MAIN_SEPARATOR) || path.is_dir() {
            return Ok(Target::Frames(path.to_owned()));
        }
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext.eq_ignore_ascii_case("png") {
            Ok(Target::Apng(path.to_owned()))
        } else {
            Err(Error::Animation(format!(
                "unsupported output `{}` for an animation: use a .png file (an animated PNG) \
                 or a folder ending in / (numbered PNG frames)",
                path.display()
            )))
        }
    }

    /// Checks that the target can be written before anything is rendered:
    /// an APNG as [`output::check_target`] checks a file; a folder must not
    /// exist or be empty, and its parent must exist.
    ///
    /// # Errors
    /// [`Error::OutputPath`] saying why.
    pub fn check(&self) -> Result<(), Error> {
        match self {
            Target::Apng(path) => output::check_target(path).map(|_| ()),
            Target::Frames(dir) => {
                let bad = |reason: String| Error::OutputPath {
                    path: dir.clone(),
                    reason,
                };
                match fs::read_dir(dir) {
                    Ok(mut entries) => {
                        if entries.next().is_some() {
                            return Err(bad("the folder is not empty: frames go into a new \
                                 or empty folder"
                                .into()));
                        }
                        Ok(())
                    }
                    Err(e) if e.kind() == io::ErrorKind::NotFound => {
                        let parent = parent_of(dir);
                        if parent.is_dir() {
                            Ok(())
                        } else {
                            Err(bad(format!(
                                "directory `{}` does not exist",
                                parent.display()
                            )))
                        }
                    }
                    Err(e) if e.kind() == io::ErrorKind::NotADirectory => {
                        Err(bad("it is a file, not a folder".into()))
                    }
                    Err(e) => Err(bad(e.to_string())),
                }
            }
        }
    }
}

/// The directory a folder target is made in.
fn parent_of(dir: &Path) -> &Path {
    match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => Path::new("."),
    }
}

/// The name of frame `index` (0-based) of `count`: `frame-0001.png` ...,
/// at least four digits, as many as the last frame needs.
pub fn frame_name(index: usize, count: usize) -> String {
    let digits = count.to_string().len().max(4);
    format!("frame-{:0digits$}.png", index + 1)
}

/// What an animation took.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Report {
    /// Frames written.
    pub frames: usize,
    /// Each frame's size in pixels.
    pub size: (u32, u32),
    /// Time spent preparing frames (the spheres in camera space and the
    /// search, for each camera).
    pub prepare: Duration,
    /// Time spent rendering and toning the frames.
    pub render: Duration,
    /// Time spent encoding them (added over the encoding threads).
    pub encode: Duration,
    /// From the first frame to the last byte written.
    pub wall: Duration,
}

/// One rendered frame's 8-bit PNG samples.
struct Rendered {
    index: usize,
    samples: Vec<u8>,
}

/// One frame of an animation as 8-bit PNG samples.
#[derive(Clone, Debug, PartialEq)]
pub struct FramePixels {
    /// One sample per pixel for a grey scene, three for a colour scene.
    pub samples: Vec<u8>,
    /// Width and height.
    pub size: (u32, u32),
    /// Whether the samples are RGB.
    pub rgb: bool,
    /// The time taken preparing the frame (on the render threads).
    pub prepare: Duration,
}

/// Renders frame `index` of `animation` (at time `index / fps`) as 8-bit
/// samples, as `spherecast render` would the scene at that time.
///
/// # Errors
/// The scene's or the scale's error for this frame's camera.
pub fn render_frame(
    animation: &Animation,
    settings: &Settings,
    index: usize,
) -> Result<FramePixels, Error> {
    next_frame(animation, settings, index, &mut None)
}

/// [`render_frame`] into `kept`: the frame prepared again in place (or
/// made, the first time) on the render threads.
fn next_frame(
    animation: &Animation,
    settings: &Settings,
    index: usize,
    kept: &mut Option<HostFrame>,
) -> Result<FramePixels, Error> {
    let t = index as f64 / settings.fps;
    let mut scene = animation.scene_at(t, &settings.view)?;
    if let Some(n) = settings.samples {
        scene.samples = n;
    }
    let start = Instant::now();
    let named = |error| Error::Scene {
        origin: format!("{} at {} s", animation.origin, t),
        error,
    };
    let frame =
        HostFrame::update_in_slot(kept, &scene, settings.hit, settings.threads).map_err(named)?;
    let prepare = start.elapsed();
    let picture = render::render_picture(frame, settings.kernel, settings.threads)?;
    let map =
        render::picture_tone_map(frame, Tone::Bound, &picture).with_encoding(settings.encoding);
    Ok(FramePixels {
        samples: render::samples(&map, &picture, ToneMap::to_u8),
        size: (frame.width(), frame.height()),
        rgb: picture.is_rgb(),
        prepare,
    })
}

/// The progress bar: hidden until the animation has taken a second, and
/// for good when stderr is not a terminal.
struct Progress {
    bar: ProgressBar,
    start: Instant,
    can_show: bool,
    shown: AtomicBool,
}

impl Progress {
    fn new(frames: usize, allowed: bool) -> Self {
        let bar = ProgressBar::with_draw_target(Some(frames as u64), ProgressDrawTarget::hidden());
        if let Ok(style) =
            ProgressStyle::with_template("{bar:30} {pos}/{len} frames, {fps}, {eta} left")
        {
            let style = style.with_key(
                "fps",
                |state: &indicatif::ProgressState, out: &mut dyn std::fmt::Write| {
                    let _ = write!(out, "{:.1} frames/s", state.per_sec());
                },
            );
            bar.set_style(style);
        }
        Self {
            bar,
            start: Instant::now(),
            can_show: allowed && io::stderr().is_terminal(),
            shown: AtomicBool::new(false),
        }
    }

    /// One more frame written.
    fn tick(&self) {
        self.bar.inc(1);
        if self.can_show
            && self.start.elapsed() > Duration::from_secs(1)
            && !self.shown.swap(true, Ordering::Relaxed)
        {
            self.bar.set_draw_target(ProgressDrawTarget::stderr());
        }
    }

    fn finish(&self) {
        self.bar.finish_and_clear();
    }
}

/// Renders `animation` and writes it to `target`, encoding on other
/// threads while it renders; shows progress on stderr when `progress` is
/// set, the animation takes more than a second and stderr is a terminal.
///
/// # Errors
/// Any error of a frame's scene, [`Error::OutputPath`] or [`Error::Write`];
/// then nothing is left at the target.
pub fn write(
    animation: &Animation,
    settings: &Settings,
    target: &Target,
    progress: bool,
) -> Result<Report, Error> {
    target.check()?;
    let start = Instant::now();
    // The first frame says the size and channels, and is checked against
    // the memory cap before anything is written. Its frame is kept for
    // the rest of the path, prepared again for each camera on the render
    // threads: its storage is reused, where a new frame for each camera
    // allocated it (a million spheres take about 200 MB) and prepared it
    // on one thread.
    let mut kept: Option<HostFrame> = None;
    let FramePixels {
        samples: first,
        size,
        rgb,
        prepare,
    } = next_frame(animation, settings, 0, &mut kept)?;
    let first_render = start.elapsed() - prepare;
    let channels = if rgb { 3 } else { 1 };
    render::check_memory(size.0, size.1, (4 + 1) * channels)?;
    let progress = Progress::new(settings.frames, progress);
    let first = Rendered {
        index: 0,
        samples: first,
    };
    let kind = image::PngKind {
        rgb,
        encoding: settings.encoding,
    };
    let mut report = Report {
        frames: settings.frames,
        size,
        prepare,
        render: first_render,
        ..Report::default()
    };
    // The renderer's error, if it stopped the encoders early.
    let render_error: Mutex<Option<Error>> = Mutex::new(None);
    let produce = |tx: SyncSender<Rendered>| -> (Duration, Duration) {
        let (mut prepare, mut render) = (Duration::ZERO, Duration::ZERO);
        if tx.send(first).is_err() {
            return (prepare, render);
        }
        let mut frame = kept;
        for index in 1..settings.frames {
            let began = Instant::now();
            match next_frame(animation, settings, index, &mut frame) {
                Ok(frame) if frame.size != size || frame.rgb != rgb => {
                    // A size that changed along the path cannot happen
                    // (the size is the scene's); stop rather than mix.
                    set_error(&render_error, Error::Animation("frame size changed".into()));
                    break;
                }
                Ok(frame) => {
                    prepare += frame.prepare;
                    render += began.elapsed() - frame.prepare;
                    let samples = frame.samples;
                    if tx.send(Rendered { index, samples }).is_err() {
                        break;
                    }
                }
                Err(e) => {
                    set_error(&render_error, e);
                    break;
                }
            }
        }
        (prepare, render)
    };
    let result = match target {
        Target::Apng(path) => {
            let mut encode_time = Duration::ZERO;
            let mut times = (Duration::ZERO, Duration::ZERO);
            let written = output::write_atomically(path, |out| {
                thread::scope(|s| {
                    let (tx, rx) = sync_channel(QUEUE);
                    let producer = s.spawn(move || produce(tx));
                    let encoded = encode_apng(out, rx, settings, size, kind, &progress);
                    times = producer.join().unwrap_or_default();
                    encoded.map(|t| encode_time = t)
                })
            });
            report.prepare += times.0;
            report.render += times.1;
            report.encode = encode_time;
            written
        }
        Target::Frames(dir) => {
            let written = write_frames(dir, settings, kind, size, &progress, produce);
            written.map(|(times, encode)| {
                report.prepare += times.0;
                report.render += times.1;
                report.encode = encode;
            })
        }
    };
    progress.finish();
    // A render error is the real cause of an encoder that ran short.
    if let Some(e) = render_error.into_inner().unwrap_or_else(|p| p.into_inner()) {
        return Err(e);
    }
    result?;
    report.wall = start.elapsed();
    Ok(report)
}

/// Frames rendered ahead of the encoders, at most.
const QUEUE: usize = 4;

fn set_error(slot: &Mutex<Option<Error>>, e: Error) {
    let mut slot = slot.lock().unwrap_or_else(|p| p.into_inner());
    slot.get_or_insert(e);
}

/// A PNG encoder for 8-bit samples of `kind`, tagged as `image` tags them.
fn png_encoder<W: Write>(
    out: W,
    (width, height): (u32, u32),
    kind: image::PngKind,
    compression: png::Compression,
) -> png::Encoder<'static, W> {
    let mut encoder = png::Encoder::new(out, width, height);
    encoder.set_color(if kind.rgb {
        png::ColorType::Rgb
    } else {
        png::ColorType::Grayscale
    });
    encoder.set_depth(png::BitDepth::Eight);
    match kind.encoding {
        Encoding::Srgb => encoder.set_source_srgb(png::SrgbRenderingIntent::Perceptual),
        _ => encoder.set_source_gamma(png::ScaledFloat::new(1.0)),
    }
    encoder.set_compression(compression);
    encoder
}

/// Encodes the frames from `rx`, in order, as one APNG that loops for
/// ever; returns the time spent encoding.
fn encode_apng(
    out: &mut dyn Write,
    rx: Receiver<Rendered>,
    settings: &Settings,
    size: (u32, u32),
    kind: image::PngKind,
    progress: &Progress,
) -> io::Result<Duration> {
    let frames = u32::try_from(settings.frames).map_err(io::Error::other)?;
    let mut encoder = png_encoder(out, size, kind, settings.compression);
    encoder.set_animated(frames, 0).map_err(io::Error::other)?;
    let (num, den) = frame_delay(settings.fps);
    encoder
        .set_frame_delay(num, den)
        .map_err(io::Error::other)?;
    let mut writer = encoder.write_header().map_err(io::Error::other)?;
    let mut spent = Duration::ZERO;
    let mut written = 0u32;
    for frame in rx {
        let began = Instant::now();
        writer
            .write_image_data(&frame.samples)
            .map_err(io::Error::other)?;
        spent += began.elapsed();
        written += 1;
        progress.tick();
    }
    // Short of frames (the renderer stopped): an error, so the file is not
    // kept. Counted here: the encoder's `finish` does not check the count
    // unless told to validate the sequence.
    if written != frames {
        return Err(io::Error::other(format!(
            "{written} of {frames} frames were rendered"
        )));
    }
    writer.finish().map_err(io::Error::other)?;
    Ok(spent)
}

/// Writes the frames into a temporary folder beside `dir`, renamed onto
/// it when all are written; `produce` renders into the channel on another
/// thread while encoders (one per render thread, at least one) write.
fn write_frames(
    dir: &Path,
    settings: &Settings,
    kind: image::PngKind,
    size: (u32, u32),
    progress: &Progress,
    produce: impl FnOnce(SyncSender<Rendered>) -> (Duration, Duration) + Send,
) -> Result<((Duration, Duration), Duration), Error> {
    let trimmed = PathBuf::from(
        dir.as_os_str()
            .to_string_lossy()
            .trim_end_matches(['/', std::path::MAIN_SEPARATOR])
            .to_owned(),
    );
    let target = if trimmed.as_os_str().is_empty() {
        dir.to_owned()
    } else {
        trimmed
    };
    let parent = parent_of(&target);
    let name = target.file_name().unwrap_or_default().to_string_lossy();
    let write_error = |source| Error::Write {
        path: dir.to_owned(),
        source,
    };
    let temp = tempfile::Builder::new()
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempdir_in(parent)
        .map_err(|e| Error::OutputPath {
            path: dir.to_owned(),
            reason: format!("cannot create a folder in `{}`: {e}", parent.display()),
        })?;
    let encoders = settings.threads.count().clamp(1, 8);
    let (tx, rx) = sync_channel::<Rendered>(QUEUE.max(encoders));
    let rx = Arc::new(Mutex::new(rx));
    let failed = AtomicBool::new(false);
    let (times, encoded) = thread::scope(|s| {
        let producer = s.spawn(move || produce(tx));
        let workers: Vec<_> = (0..encoders)
            .map(|_| {
                let rx = Arc::clone(&rx);
                let folder = temp.path();
                let failed = &failed;
                s.spawn(move || -> io::Result<Duration> {
                    let mut spent = Duration::ZERO;
                    loop {
                        let next = rx
                            .lock()
                            .map_err(|_| io::Error::other("lost a worker"))?
                            .recv();
                        let Ok(frame) = next else { break };
                        if failed.load(Ordering::Relaxed) {
                            break;
                        }
                        let began = Instant::now();
                        let path = folder.join(frame_name(frame.index, settings.frames));
                        let written = write_png_file(&path, size, kind, settings, &frame.samples);
                        if let Err(e) = written {
                            failed.store(true, Ordering::Relaxed);
                            return Err(e);
                        }
                        spent += began.elapsed();
                        progress.tick();
                    }
                    Ok(spent)
                })
            })
            .collect();
        let mut encoded: io::Result<Duration> = Ok(Duration::ZERO);
        for worker in workers {
            let result = worker
                .join()
                .unwrap_or_else(|_| Err(io::Error::other("an encoder failed")));
            encoded = match (encoded, result) {
                (Ok(a), Ok(b)) => Ok(a + b),
                (Err(e), _) | (_, Err(e)) => Err(e),
            };
        }
        // The encoders are gone: a renderer still sending stops.
        drop(rx);
        (producer.join().unwrap_or_default(), encoded)
    });
    let encode = encoded.map_err(write_error)?;
    let written = fs::read_dir(temp.path()).map_err(write_error)?.count();
    if written != settings.frames {
        // The renderer stopped early; its error is reported by the caller.
        return Err(Error::Animation(format!(
            "{written} of {} frames rendered",
            settings.frames
        )));
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        fs::set_permissions(temp.path(), fs::Permissions::from_mode(0o755)).map_err(write_error)?;
    }
    // An empty folder at the target is replaced by the rename.
    let kept = temp.keep();
    if let Err(e) = fs::rename(&kept, &target) {
        let _ = fs::remove_dir_all(&kept);
        return Err(write_error(e));
    }
    Ok((times, encode))
}

/// One frame as its own PNG file, synced.
fn write_png_file(
    path: &Path,
    size: (u32, u32),
    kind: image::PngKind,
    settings: &Settings,
    samples: &[u8],
) -> io::Result<()> {
    let file = fs::File::create(path)?;
    let mut out = BufWriter::new(file);
    {
        let encoder = png_encoder(&mut out, size, kind, settings.compression);
        let mut writer = encoder.write_header().map_err(io::Error::other)?;
        writer.write_image_data(samples).map_err(io::Error::other)?;
        writer.finish().map_err(io::Error::other)?;
    }
    let file = out.into_inner().map_err(|e| e.into_error())?;
    file.sync_all()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_delays_are_exact_fractions() {
        assert_eq!(frame_delay(30.0), (1, 30));
        assert_eq!(frame_delay(240.0), (1, 240));
        assert_eq!(frame_delay(29.97), (100, 2997));
        assert_eq!(frame_delay(12.5), (2, 25));
        assert_eq!(frame_delay(0.5), (2, 1));
    }

    #[test]
    fn frame_names_have_four_digits_or_as_many_as_needed() {
        assert_eq!(frame_name(0, 10), "frame-0001.png");
        assert_eq!(frame_name(9998, 9999), "frame-9999.png");
        assert_eq!(frame_name(0, 12000), "frame-00001.png");
    }

    #[test]
    fn frame_counts_come_from_frames_seconds_or_the_path() {
        assert_eq!(frame_count(8.0, 30.0, None, None).unwrap(), 240);
        assert_eq!(frame_count(8.0, 30.0, Some(1.0), None).unwrap(), 30);
        assert_eq!(frame_count(8.0, 30.0, None, Some(7)).unwrap(), 7);
        // A path of no length still has its one frame.
        assert_eq!(frame_count(0.0, 30.0, None, None).unwrap(), 1);
        assert!(frame_count(1e9, 240.0, None, None).is_err());
    }

    #[test]
    fn the_report_preset_passes_through_figures_one_to_six() {
        let animation = animation_preset("report").unwrap();
        for (n, t) in (1..=6).zip(REPORT_FIGURE_TIMES) {
            let figure = preset::preset(&format!("fig{n}")).unwrap();
            let camera = animation.path.camera_at(&animation.scene.camera, t);
            if n == 1 {
                // The eye moved with the sphere: the same eye-to-sphere
                // vector as fig 1's.
                let fig = figure.camera.eye - figure.spheres[0].center;
                let ours = camera.eye - animation.scene.spheres[0].center;
                assert_eq!(fig, ours);
            } else {
                assert_eq!(camera, figure.camera, "fig{n}");
                assert_eq!(animation.scene.spheres[0], figure.spheres[0]);
            }
        }
        assert_eq!(animation.path.duration(), 8.0);
    }

    #[test]
    fn the_orbit_preset_circles_the_gallery_from_its_eye() {
        let animation = animation_preset("orbit").unwrap();
        let gallery = scene_file::parse(GALLERY, "gallery").unwrap();
        let start = animation.path.camera_at(&animation.scene.camera, 0.0);
        assert_eq!(start.eye, gallery.camera.eye);
        assert_eq!(animation.path.duration(), 8.0);
        assert!(matches!(
            animation_preset("spin"),
            Err(Error::Animation(m)) if m.contains("unknown animation preset `spin`")
        ));
    }
}
