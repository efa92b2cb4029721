//! The motion subcommands: `animate` (a camera path to an APNG or
//! numbered PNG frames) and `view` (a live window).

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use spherecast::animate::{self, Animation, MAX_FPS, MAX_FRAMES, Settings, Target};
use spherecast::view::View;
use spherecast::{Error, output, preset, scene_file};

use super::{EncodingArg, Given, LookArgs, ScaleArgs, ToneArg, Whole, say};

#[derive(Args)]
pub(super) struct AnimateArgs {
    /// A scene file with a [camera_path], `-` for standard input, or a
    /// preset: `report` (the report's figures 1 to 6 as one camera move)
    /// or `orbit` (one turn around host/scenes/gallery.toml).
    scene: String,
    /// An animated PNG (`.png`), or a folder ending in `/` for numbered
    /// frames (frame-0001.png, ...); a folder must be new or empty.
    #[arg(short, long, value_name = "FILE|DIR/")]
    output: PathBuf,
    /// Frames per second, a positive number up to 240.
    #[arg(long, value_name = "FPS", default_value = "30", allow_negative_numbers = true,
          value_parser = parse_fps)]
    fps: f64,
    /// Length in seconds [default: the camera path's].
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = parse_seconds,
          conflicts_with = "frames")]
    seconds: Option<f64>,
    /// Number of frames, 1 ..= 100000 (instead of --seconds).
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = Whole::new(1, MAX_FRAMES))]
    frames: Option<usize>,
    /// PNG compression: fast (the default) keeps encoding from holding up
    /// the render; balanced and high make smaller files, slower.
    #[arg(long, value_enum, default_value_t)]
    compression: CompressionArg,
    /// How brightness becomes pixel levels; only bound is possible for an
    /// animation (normalize would flicker).
    #[arg(long, value_enum, default_value_t)]
    tone: ToneArg,
    /// How toned values are stored: as they are, or sRGB-encoded.
    #[arg(long, value_enum, default_value_t)]
    encoding: EncodingArg,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    scale: ScaleArgs,
}

#[derive(Clone, Copy, Default, ValueEnum)]
enum CompressionArg {
    /// fdeflate, tuned for PNG: fast, decent size.
    #[default]
    Fast,
    /// smaller files, slower to encode.
    Balanced,
    /// the smallest files, the slowest (more than rendering).
    High,
}

impl CompressionArg {
    fn compression(self) -> png::Compression {
        match self {
            CompressionArg::Fast => png::Compression::Fast,
            CompressionArg::Balanced => png::Compression::Balanced,
            CompressionArg::High => png::Compression::High,
        }
    }
}

fn parse_fps(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(fps) if fps.is_finite() && fps > 0.0 && fps <= MAX_FPS => Ok(fps),
        _ => Err(format!(
            "must be a positive number of frames per second, at most {MAX_FPS}"
        )),
    }
}

fn parse_seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t.is_finite() && t > 0.0 => Ok(t),
        _ => Err("must be a positive number of seconds".into()),
    }
}

/// An animation: a preset by name, else a scene file (or `-`). A word
/// that is neither and does not look like a path is an unknown preset.
fn animation(target: &str) -> Result<Animation, Error> {
    if animate::PRESETS.contains(&target) {
        return animate::animation_preset(target);
    }
    if target == "-" {
        use std::io::Read;
        let mut text = String::new();
        std::io::stdin()
            .lock()
            .read_to_string(&mut text)
            .map_err(Error::Stdin)?;
        let (scene, path) = scene_file::parse_animated(&text, super::STDIN)?;
        let path = path.ok_or_else(|| Error::CameraPath {
            origin: super::STDIN.to_owned(),
            message: "has no [camera_path] to play".to_owned(),
        })?;
        return Ok(Animation {
            scene,
            path,
            origin: super::STDIN.to_owned(),
        });
    }
    let path = Path::new(target);
    if looks_like_path(target) {
        animate::load(path)
    } else {
        animate::animation_preset(target)
    }
}

fn looks_like_path(target: &str) -> bool {
    let path = Path::new(target);
    path.exists()
        || path.extension().is_some()
        || target.contains(std::path::MAIN_SEPARATOR)
        || target.contains('/')
}

pub(super) fn animate_command(args: &AnimateArgs, given: &Given) -> Result<(), Error> {
    if given.has("tone") && matches!(args.tone, ToneArg::Normalize) {
        return Err(Error::Inapplicable {
            option: "--tone normalize".into(),
            output: "animations",
            why: "it tones each frame by its own brightest and darkest pixels, so the \
                  brightness would flicker from frame to frame; use --tone bound (the default)",
        });
    }
    let target = Target::for_path(&args.output)?;
    target.check()?;
    output::check_not_input(&args.output, Path::new(&args.scene))?;
    let animation = animation(&args.scene)?;
    let frames = animate::frame_count(
        animation.path.duration(),
        args.fps,
        args.seconds,
        args.frames,
    )?;
    let threads = args.look.threads()?;
    let settings = Settings {
        kernel: args.look.kernel(),
        hit: args.look.hit(),
        encoding: args.encoding.encoding(),
        samples: args.look.samples(),
        threads: &threads,
        compression: args.compression.compression(),
        view: View {
            scale: args.scale.scale,
            ..View::default()
        },
        fps: args.fps,
        frames,
    };
    let report = animate::write(&animation, &settings, &target, true)?;
    let (what, name) = match &target {
        Target::Apng(path) => ("APNG", path.display().to_string()),
        Target::Frames(dir) => ("PNG frames", dir.display().to_string()),
    };
    let secs = |d: std::time::Duration| d.as_secs_f64();
    say(format_args!(
        "wrote {name} ({} frames of {}x{} at {} fps, {what}): {:.2} s in all; \
         prepare {:.3} s, render {:.2} s, encode {:.2} s (on {} encoder thread{})\n",
        report.frames,
        report.size.0,
        report.size.1,
        args.fps,
        secs(report.wall),
        secs(report.prepare),
        secs(report.render),
        secs(report.encode),
        encoder_threads(&target, threads.count()),
        if encoder_threads(&target, threads.count()) == 1 {
            ""
        } else {
            "s"
        },
    ))
}

fn encoder_threads(target: &Target, render_threads: usize) -> usize {
    match target {
        Target::Apng(_) => 1,
        Target::Frames(_) => render_threads.clamp(1, 8),
    }
}

#[derive(Args)]
pub(super) struct LiveArgs {
    /// A scene file (its [camera_path] plays, if it has one), a figure
    /// (fig1 .. fig10), or an animation preset (report, orbit).
    scene: String,
    /// Quit after S seconds (and print the frame statistics on stderr).
    #[arg(long, value_name = "S", allow_negative_numbers = true, value_parser = parse_seconds)]
    quit_after: Option<f64>,
    /// The window's frame-rate cap; 0 for none.
    #[arg(long, value_name = "FPS", default_value = "60",
          value_parser = Whole::new(0, 1000))]
    max_fps: usize,
    /// How brightness becomes pixel levels (T toggles it).
    #[arg(long, value_enum, default_value_t)]
    tone: ToneArg,
    /// How toned values are shown: as they are, or sRGB-encoded.
    #[arg(long, value_enum, default_value_t)]
    encoding: EncodingArg,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    scale: ScaleArgs,
}

pub(super) fn view_command(args: &LiveArgs) -> Result<(), Error> {
    let (mut scene, path, origin) = if animate::PRESETS.contains(&args.scene.as_str()) {
        let a = animate::animation_preset(&args.scene)?;
        (a.scene, Some(a.path), a.origin)
    } else if let Ok(scene) = preset::preset(&args.scene) {
        (scene, None, args.scene.clone())
    } else if looks_like_path(&args.scene) {
        let (scene, path) = scene_file::load_animated(Path::new(&args.scene))?;
        (scene, path, args.scene.clone())
    } else {
        return Err(Error::Animation(format!(
            "unknown preset `{}`: view takes a scene file, fig1 .. fig10, report or orbit",
            args.scene
        )));
    };
    let scale = View {
        scale: args.scale.scale,
        ..View::default()
    };
    let unscaled = scene.camera;
    scale.apply(&mut scene)?;
    let options = live::Options {
        kernel: args.look.kernel(),
        hit: args.look.hit(),
        tone: args.tone.tone(),
        encoding: args.encoding.encoding(),
        samples: args.look.samples(),
        threads: args.look.threads()?,
        quit_after: args.quit_after,
        max_fps: args.max_fps,
        scale,
        unscaled,
    };
    live::run(scene, path, &origin, options)
}

#[cfg(feature = "view")]
use spherecast::live;

/// Without the `view` feature: the command exists and says so.
#[cfg(not(feature = "view"))]
mod live {
    use spherecast::path::CameraPath;
    use spherecast::render::Threads;
    use spherecast::{Error, HostScene};
    use spherecast_core::{Encoding, HitMode, Kernel, Tone};

    use spherecast::view::View;

    #[allow(dead_code)]
    pub struct Options {
        pub kernel: Kernel,
        pub hit: HitMode,
        pub tone: Tone,
        pub encoding: Encoding,
        pub samples: Option<u32>,
        pub threads: Threads,
        pub quit_after: Option<f64>,
        pub max_fps: usize,
        pub scale: View,
        pub unscaled: spherecast_core::Camera,
    }

    pub fn run(_: HostScene, _: Option<CameraPath>, _: &str, _: Options) -> Result<(), Error> {
        Err(Error::Animation(
            "this spherecast was built without the live view: build it with the \
             `view` feature (on by default)"
                .into(),
        ))
    }
}
