//! The command line: subcommands, their options, and how each runs.
//!
//! Exit status is 0 on success and 2 for every usage, input or output
//! error, each reported as one line on stderr.

use std::fmt;
use std::io::{self, IsTerminal, Read, Write};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::builder::{RangedU64ValueParser, TypedValueParser};
use clap::parser::ValueSource;
use clap::{Args, CommandFactory, FromArgMatches, Parser, Subcommand, ValueEnum};
use spherecast::image::{self, ContactSheet};
use spherecast::output::{self, Depth, Format};
use spherecast::render::{self, Threads};
use spherecast::view::View;
use spherecast::{Error, HostFrame, HostScene, bench, preset, scene_file};
use spherecast_core::{Encoding, HitMode, Kernel, Tone, ToneMap, Vec3};

mod motion;

/// The status of every failure: bad usage, bad input, or output that
/// cannot be written.
const FAILURE: u8 = 2;

/// Parses the command line, runs it, and reports a failure in one line.
pub fn main() -> ExitCode {
    let parsed = Cli::command()
        .try_get_matches()
        .and_then(|matches| Ok((Cli::from_arg_matches(&matches)?, matches)));
    let (cli, matches) = match parsed {
        Ok(parsed) => parsed,
        Err(e) => return usage_error(&e),
    };
    let given = Given(matches.subcommand().map(|(_, m)| m.clone()));
    let command = cli
        .command
        .unwrap_or_else(|| Command::Figures(FiguresArgs::default()));
    match run(command, &given) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            complain(format_args!("{}", e.report()));
            ExitCode::from(FAILURE)
        }
    }
}

/// Help and version go to stdout with status 0; anything else clap
/// rejects becomes one line on stderr, made from the error's kind and
/// context (not from clap's rendered text), pointing to the `--help` of
/// the subcommand it happened in; status 2.
fn usage_error(e: &clap::Error) -> ExitCode {
    use clap::error::ErrorKind;
    if matches!(e.kind(), ErrorKind::DisplayHelp | ErrorKind::DisplayVersion) {
        // Printing help can only fail on a closed stdout; nothing to add.
        let _ = e.print();
        return ExitCode::SUCCESS;
    }
    let help = match subcommand_in(std::env::args_os()) {
        Some(name) => format!("spherecast {name} --help"),
        None => "spherecast --help".to_owned(),
    };
    complain(format_args!("{} (see `{help}`)", usage_message(e)));
    ExitCode::from(FAILURE)
}

/// The subcommand a command line runs, if its first argument names one
/// (the top level has no options that take a value, so it comes first).
fn subcommand_in(mut args: impl Iterator<Item = std::ffi::OsString>) -> Option<String> {
    let first = args.nth(1)?;
    let cmd = Cli::command();
    let sub = cmd.find_subcommand(first.to_str()?)?;
    Some(sub.get_name().to_owned())
}

/// One line saying what clap rejected, from the error's kind and context.
fn usage_message(e: &clap::Error) -> String {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    let text = |kind| match e.get(kind) {
        Some(ContextValue::Strings(v)) => v.join(", "),
        Some(value) => value.to_string(),
        None => String::new(),
    };
    let arg = text(ContextKind::InvalidArg);
    let value = text(ContextKind::InvalidValue);
    let suggestion = [
        ContextKind::SuggestedArg,
        ContextKind::SuggestedSubcommand,
        ContextKind::SuggestedValue,
    ]
    .into_iter()
    .map(text)
    .find(|s| !s.is_empty())
    .map(|s| format!("; did you mean `{s}`?"))
    .unwrap_or_default();
    let message = match e.kind() {
        ErrorKind::InvalidValue if value.is_empty() => format!("{arg} needs a value"),
        ErrorKind::InvalidValue => {
            let valid = match e.get(ContextKind::ValidValue) {
                Some(ContextValue::Strings(v)) => alternatives(v),
                _ => "something else".to_owned(),
            };
            format!("invalid value `{value}` for {arg}: must be {valid}")
        }
        ErrorKind::ValueValidation => {
            let reason = match e.get(ContextKind::Custom) {
                Some(reason) => reason.to_string(),
                None => std::error::Error::source(e)
                    .map_or_else(|| "not accepted".to_owned(), ToString::to_string),
            };
            format!("invalid value `{value}` for {arg}: {reason}")
        }
        ErrorKind::UnknownArgument => format!("unexpected argument `{arg}`"),
        ErrorKind::InvalidSubcommand => format!(
            "unrecognized subcommand `{}`",
            text(ContextKind::InvalidSubcommand)
        ),
        ErrorKind::MissingRequiredArgument => format!("missing {arg}"),
        ErrorKind::MissingSubcommand => "a subcommand is needed".to_owned(),
        ErrorKind::ArgumentConflict => {
            format!("{arg} cannot be used with {}", text(ContextKind::PriorArg))
        }
        ErrorKind::NoEquals => format!("{arg} needs `=` before its value"),
        ErrorKind::TooManyValues => format!("unexpected value `{value}` for {arg}"),
        ErrorKind::TooFewValues | ErrorKind::WrongNumberOfValues => format!(
            "{arg} takes {} values, not {}",
            text(ContextKind::ExpectedNumValues),
            text(ContextKind::ActualNumValues)
        ),
        ErrorKind::InvalidUtf8 => "an argument is not valid UTF-8".to_owned(),
        kind => kind.as_str().unwrap_or("invalid command line").to_owned(),
    };
    message + &suggestion
}

/// `a`, `a or b`, `one of a, b, c`.
fn alternatives(values: &[String]) -> String {
    match values {
        [] => "something else".to_owned(),
        [one] => one.clone(),
        [a, b] => format!("{a} or {b}"),
        many => format!("one of {}", many.join(", ")),
    }
}

/// The options a subcommand's command line gave, as opposed to those
/// left at their defaults.
struct Given(Option<clap::ArgMatches>);

impl Given {
    /// Whether option `id` (its field name) was on the command line.
    fn has(&self, id: &str) -> bool {
        self.0.as_ref().and_then(|m| m.value_source(id)) == Some(ValueSource::CommandLine)
    }
}

/// Ray-casts shaded spheres: scene files in, PNG and PFM out.
///
/// With no subcommand, renders the report's figures fig1 .. fig10 into
/// `figures/`, with a contact sheet of all ten, `figures/figures.png`
/// (the same as `spherecast figures`).
#[derive(Parser)]
#[command(name = "spherecast", version, after_help = EXIT_STATUS)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
}

const EXIT_STATUS: &str = "Exit status: 0 on success, 2 for any usage, input or output error \
(one line on stderr; no output file is written).";

#[derive(Subcommand)]
enum Command {
    /// Render a scene file to a PNG (8- or 16-bit, grey or RGB) or PFM (float)
    /// image.
    ///
    /// Example: spherecast render host/scenes/gallery.toml -o gallery.png --scale 2
    Render(RenderArgs),
    /// Render the report's figures fig1 .. fig10 as PNG files, and
    /// figures.png, a contact sheet of all ten.
    ///
    /// Example: spherecast figures --out-dir figures --scale 2
    Figures(FiguresArgs),
    /// Print a preset's scene (fig1 .. fig10) as TOML, to edit and render.
    ///
    /// Example: spherecast scene fig8 > fig8.toml
    Scene {
        /// The preset: fig1 .. fig10.
        name: String,
    },
    /// Time the render alone (no parsing, no toning, no file output).
    ///
    /// The last line printed is the summary: kernel, size, spheres,
    /// samples, grey or rgb, threads, median and best time per frame,
    /// Mrays/s (pixels times samples squared, the rays cast), the time to
    /// prepare the frame, and the instruction set the binary was built
    /// for.
    ///
    /// Example: spherecast bench fig8 --scale 5 --threads 1
    Bench(BenchArgs),
    /// Render a scene's camera path (or a preset: report, orbit) as an
    /// animated PNG, or as numbered PNG frames in a folder.
    ///
    /// Example: spherecast animate orbit -o orbit.png --fps 30
    Animate(motion::AnimateArgs),
    /// Open a window on a scene and move its camera with the keyboard
    /// (W/A/S/D/R/F track, arrows pan and tilt, +/- focal length, K kernel,
    /// N samples, T tone, P prints the camera, Space plays or pauses the
    /// path, Esc quits).
    ///
    /// Example: spherecast view host/scenes/gallery.toml
    View(motion::LiveArgs),
    /// Print a shell completion script to standard output.
    ///
    /// Example: spherecast completions bash > ~/.local/share/bash-completion/completions/spherecast
    Completions {
        /// The shell to complete for.
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff) to standard output.
    ///
    /// Example: spherecast man > spherecast.1 && man ./spherecast.1
    Man,
}

#[derive(Args)]
struct RenderArgs {
    /// The scene file: TOML in MODEL.md's format (`spherecast scene fig1`
    /// prints a complete one), or a molecule (`.pdb`, `.cif`, `.xyz`:
    /// an atom a sphere, CPK colours, the camera framing it); `-` reads
    /// TOML from standard input.
    scene: PathBuf,
    /// The image to write; `.png` or `.pfm` picks the format. `-` writes
    /// it to standard output (then --format says which).
    #[arg(short, long, value_name = "FILE")]
    output: PathBuf,
    /// The output format, whatever the extension; needed with `-o -`.
    #[arg(long, value_enum)]
    format: Option<FormatArg>,
    #[command(flatten)]
    pixels: PixelArgs,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    view: ViewArgs,
}

/// How brightness becomes PNG samples; shared by `render` and `figures`.
#[derive(Args, Default)]
struct PixelArgs {
    /// PNG sample depth in bits (PFM is always 32-bit float).
    #[arg(long, value_name = "BITS", value_enum, default_value_t)]
    depth: DepthArg,
    /// How brightness becomes pixel levels (PNG only; PFM stores it as is).
    #[arg(long, value_enum, default_value_t)]
    tone: ToneArg,
    /// How toned values are stored: as they are, or sRGB-encoded for
    /// displays (PNG only; tagged gAMA 1.0 or sRGB in the file).
    #[arg(long, value_enum, default_value_t)]
    encoding: EncodingArg,
}

#[derive(Clone, Copy, Default, ValueEnum)]
enum EncodingArg {
    /// the toned value itself (the report's look).
    #[default]
    Linear,
    /// the sRGB transfer function (IEC 61966-2-1).
    Srgb,
}

impl EncodingArg {
    fn encoding(self) -> Encoding {
        match self {
            EncodingArg::Linear => Encoding::Linear,
            EncodingArg::Srgb => Encoding::Srgb,
        }
    }
}

#[derive(Args)]
struct FiguresArgs {
    /// Directory for fig1.png .. fig10.png and figures.png (created if
    /// missing).
    #[arg(long, value_name = "DIR", default_value = FIGURES_DIR)]
    out_dir: PathBuf,
    #[command(flatten)]
    pixels: PixelArgs,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    scale: ScaleArgs,
}

/// Where `figures` (and a bare `spherecast`) writes.
const FIGURES_DIR: &str = "figures";

impl Default for FiguresArgs {
    /// What clap gives `spherecast figures` with no options.
    fn default() -> Self {
        Self {
            out_dir: FIGURES_DIR.into(),
            pixels: PixelArgs::default(),
            look: LookArgs::default(),
            scale: ScaleArgs::default(),
        }
    }
}

#[derive(Args)]
struct BenchArgs {
    /// A scene file path (TOML or a molecule, as for `render`), a preset
    /// name (fig1 .. fig10), or `-` to read the scene from standard input.
    scene: String,
    /// Frames to time (after one untimed warm-up frame).
    #[arg(long, value_name = "R", default_value = "10", allow_negative_numbers = true,
          value_parser = Whole::new(1, MAX_REPEAT))]
    repeat: usize,
    /// Time each pass of a few more preparations and print each pass's
    /// best, on a line before the summary (a scene prepared for the
    /// large-scene search; an inline scene is one pass).
    #[arg(long)]
    passes: bool,
    #[command(flatten)]
    look: LookArgs,
    #[command(flatten)]
    scale: ScaleArgs,
}

/// `--scale`, shared by `render`, `figures` and `bench`.
#[derive(Args, Default)]
struct ScaleArgs {
    /// Multiply width, height and focal length by K (a positive number):
    /// same framing, more pixels.
    #[arg(long, value_name = "K", allow_negative_numbers = true, value_parser = parse_scale)]
    scale: Option<f64>,
}

/// How pixels are computed: the options every rendering command shares.
#[derive(Args, Default)]
struct LookArgs {
    /// Which kernel renders: eight rays at a time, the scalar reference, or the
    /// reference's arithmetic through the SIMD kernel's bins.
    #[arg(long, value_enum, default_value_t)]
    kernel: KernelArg,
    /// Which intersection is shaded: the nearest (correct) or the far one
    /// (the report's method, for comparison).
    #[arg(long, value_enum, default_value_t)]
    hit: HitArg,
    /// Worker threads for the rows, 1 ..= 1024 [default: all cores].
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = Whole::new(1, Threads::MAX))]
    threads: Option<usize>,
    /// Anti-aliasing: N x N rays per pixel, 1 ..= 16, averaged
    /// [default: the scene's `samples`, else 1].
    #[arg(long, value_name = "N", allow_negative_numbers = true,
          value_parser = Whole::new(1, HostScene::MAX_SAMPLES as usize))]
    samples: Option<usize>,
}

/// Camera changes on top of the scene file's camera, applied in the order
/// listed (scale, pan, tilt, track).
#[derive(Args)]
struct ViewArgs {
    #[command(flatten)]
    scale: ScaleArgs,
    /// Turn the camera by D degrees (positive: right).
    #[arg(long, value_name = "D", allow_hyphen_values = true, value_parser = parse_degrees)]
    pan: Option<f32>,
    /// Turn the camera by D degrees (positive: up).
    #[arg(long, value_name = "D", allow_hyphen_values = true, value_parser = parse_degrees)]
    tilt: Option<f32>,
    /// Move the eye by X,Y,Z in world coordinates (x right, y down, z
    /// forward). The moves apply after --scale, in the order pan, tilt,
    /// track, on top of the file's camera.
    #[arg(long, value_name = "X,Y,Z", allow_hyphen_values = true, value_parser = parse_track)]
    track: Option<Vec3>,
    /// Move the eye back along the view axis (after the other moves) just
    /// far enough that every sphere lies wholly inside the image.
    #[arg(long)]
    fit: bool,
}

impl ViewArgs {
    fn view(&self) -> View {
        View {
            scale: self.scale.scale,
            pan: self.pan.unwrap_or(0.0),
            tilt: self.tilt.unwrap_or(0.0),
            track: self.track.unwrap_or(Vec3::ZERO),
        }
    }
}

#[derive(Clone, Copy, Default, ValueEnum)]
enum KernelArg {
    /// wide::f32x8, eight rays at once.
    #[default]
    Simd,
    /// one ray at a time: the reference.
    Scalar,
    /// one ray at a time through the SIMD kernel's bins (the kernel of
    /// microcontrollers without vector registers).
    Binned,
    /// the fastest kernel on this machine (simd here).
    Auto,
}

#[derive(Clone, Copy, ValueEnum)]
enum FormatArg {
    /// PNG of toned levels (--depth, --tone): grey, or RGB for a colour
    /// scene.
    Png,
    /// PFM of the linear brightness, 32-bit float: one channel (`Pf`), or
    /// three for a colour scene (`PF`).
    Pfm,
}

#[derive(Clone, Copy, Default, ValueEnum)]
enum DepthArg {
    #[default]
    #[value(name = "8")]
    Eight,
    #[value(name = "16")]
    Sixteen,
}

impl DepthArg {
    fn depth(self) -> Depth {
        match self {
            DepthArg::Eight => Depth::Eight,
            DepthArg::Sixteen => Depth::Sixteen,
        }
    }
}

#[derive(Clone, Copy, Default, ValueEnum)]
enum ToneArg {
    /// B / white, white the brightest value the scene can produce.
    #[default]
    Bound,
    /// (B - min) / (max - min) over the frame (the report's mat2gray).
    Normalize,
}

#[derive(Clone, Copy, Default, ValueEnum)]
enum HitArg {
    /// the nearest intersection in front of the eye.
    #[default]
    Near,
    /// the far intersection, as the report computed it.
    Far,
}

impl LookArgs {
    fn kernel(&self) -> Kernel {
        match self.kernel {
            KernelArg::Simd => Kernel::Simd,
            KernelArg::Scalar => Kernel::Scalar,
            KernelArg::Binned => Kernel::Binned,
            KernelArg::Auto => Kernel::Auto,
        }
    }

    fn hit(&self) -> HitMode {
        match self.hit {
            HitArg::Near => HitMode::Near,
            HitArg::Far => HitMode::Far,
        }
    }

    fn samples(&self) -> Option<u32> {
        self.samples.map(|n| n as u32)
    }

    fn threads(&self) -> Result<Threads, Error> {
        match self.threads {
            Some(n) => Threads::new(n),
            None => Threads::all_cores(),
        }
    }
}

impl ToneArg {
    fn tone(self) -> Tone {
        match self {
            ToneArg::Bound => Tone::Bound,
            ToneArg::Normalize => Tone::Normalize,
        }
    }
}

fn run(command: Command, given: &Given) -> Result<(), Error> {
    match command {
        Command::Render(args) => render_command(&args, given),
        Command::Figures(args) => figures_command(&args),
        Command::Scene { name } => {
            let scene = preset::preset(&name)?;
            say(format_args!(
                "# The report's {name} (spherecast scene {name}).\n\n{}",
                scene_file::to_toml(&scene)
            ))
        }
        Command::Bench(args) => bench_command(&args),
        Command::Animate(args) => motion::animate_command(&args, given),
        Command::View(args) => motion::view_command(&args),
        Command::Completions { shell } => {
            let mut script = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "spherecast", &mut script);
            say_bytes(&script)
        }
        Command::Man => {
            let mut page = Vec::new();
            clap_mangen::Man::new(Cli::command())
                .render(&mut page)
                .map_err(Error::Stdout)?;
            say_bytes(&page)
        }
    }
}

fn render_command(args: &RenderArgs, given: &Given) -> Result<(), Error> {
    let (mut scene, origin) = load_scene(&args.scene)?;
    let to_stdout = args.output.as_os_str() == "-";
    if to_stdout {
        if io::stdout().is_terminal() {
            return Err(Error::OutputPath {
                path: args.output.clone(),
                reason: "standard output is a terminal: redirect it to a file or a pipe".into(),
            });
        }
    } else {
        // First, so that `-o adir` says it is a directory.
        output::check_target(&args.output)?;
        output::check_not_input(&args.output, &args.scene)?;
    }
    let depth = args.pixels.depth.depth();
    let format = match args.format {
        Some(FormatArg::Png) => Format::Png(depth),
        Some(FormatArg::Pfm) => Format::Pfm,
        None if to_stdout => return Err(Error::FormatNeeded),
        None => Format::for_path(&args.output, depth)?,
    };
    if format == Format::Pfm {
        let pfm = |option: String, why| Error::Inapplicable {
            option,
            output: "PFM output",
            why,
        };
        if given.has("depth") {
            let bits = match depth {
                Depth::Eight => 8,
                Depth::Sixteen => 16,
            };
            return Err(pfm(
                format!("--depth {bits}"),
                "PFM is always 32-bit float; --depth is for PNG",
            ));
        }
        if given.has("tone") {
            return Err(pfm(
                "--tone".into(),
                "PFM holds the linear brightness, untoned; --tone is for PNG",
            ));
        }
        if given.has("encoding") {
            return Err(pfm(
                "--encoding".into(),
                "PFM holds the linear brightness, unencoded; --encoding is for PNG",
            ));
        }
    }
    args.view.view().apply(&mut scene)?;
    if args.view.fit {
        scene.camera = spherecast::fit::fit(&scene.camera, &scene.spheres).ok_or(Error::Fit)?;
    }
    let renderer = Renderer::new(&args.look, &args.pixels)?;
    if to_stdout {
        let image = renderer.render(&scene, &origin, format)?;
        let mut out = io::BufWriter::new(io::stdout().lock());
        let written = image.encode(&mut out, format).and_then(|()| out.flush());
        match written {
            Err(e) if e.kind() != io::ErrorKind::BrokenPipe => Err(Error::Stdout(e)),
            _ => Ok(()),
        }
    } else {
        let written = renderer.to_file(&scene, &origin, format, &args.output)?;
        say(format_args!("wrote {written}\n"))
    }
}

/// The scene at `path` with the name its errors start with: a file, or
/// standard input for `-`.
fn load_scene(path: &Path) -> Result<(HostScene, String), Error> {
    if path.as_os_str() == "-" {
        let mut text = String::new();
        io::stdin()
            .lock()
            .read_to_string(&mut text)
            .map_err(Error::Stdin)?;
        Ok((scene_file::parse(&text, STDIN)?, STDIN.to_owned()))
    } else if spherecast::molecule::is_molecule(path) {
        Ok((
            spherecast::molecule::load(path)?,
            path.display().to_string(),
        ))
    } else {
        Ok((scene_file::load(path)?, path.display().to_string()))
    }
}

/// How errors in a scene read from standard input name it.
const STDIN: &str = "<stdin>";

fn figures_command(args: &FiguresArgs) -> Result<(), Error> {
    let view = View {
        scale: args.scale.scale,
        ..View::default()
    };
    let scenes = preset::names()
        .map(|name| {
            let mut scene = preset::preset(&name)?;
            view.apply(&mut scene)?;
            Ok((name, scene))
        })
        .collect::<Result<Vec<_>, Error>>()?;
    let format = Format::Png(args.pixels.depth.depth());
    // Every figure and the sheet are checked before anything is written.
    let cell = scenes.iter().fold((0, 0), |(w, h), (_, scene)| {
        (w.max(scene.camera.width), h.max(scene.camera.height))
    });
    let tiles = scenes.len() as u32;
    let sheet_size = ContactSheet::<u8>::size(tiles, cell, SHEET_COLUMNS, SHEET_GAP)
        .unwrap_or((u32::MAX, u32::MAX));
    // The sheet holds output samples only: no f32 brightness.
    let sample_bytes = format.bytes_per_pixel() - 4;
    render::check_memory(sheet_size.0, sheet_size.1, sample_bytes)?;
    let renderer = Renderer::new(&args.look, &args.pixels)?;
    std::fs::create_dir_all(&args.out_dir).map_err(|e| Error::OutputPath {
        path: args.out_dir.clone(),
        reason: format!("cannot create the directory: {e}"),
    })?;
    // Every file's place too (a folder named `fig5.png`, a read-only file):
    // a failure after the first figures were written would leave a mix.
    for name in preset::names()
        .map(|name| format!("{name}.png"))
        .chain([SHEET.to_owned()])
    {
        output::check_target(&args.out_dir.join(name))?;
    }
    let dir = args.out_dir.display().to_string();
    let dir = dir.trim_end_matches(std::path::MAIN_SEPARATOR);
    say(format_args!(
        "spherecast: rendering the report's ten figures into {dir}/ \
         (fig1.png .. fig10.png, {SHEET})\n"
    ))?;
    let job = Figures {
        renderer: &renderer,
        scenes: &scenes,
        out_dir: &args.out_dir,
        format,
        cell,
    };
    let kind = image::PngKind {
        rgb: false,
        encoding: renderer.encoding,
    };
    match format {
        Format::Png(Depth::Sixteen) => job.run(ToneMap::to_u16, |out, w, h, p| {
            image::write_png16(out, w, h, kind, p)
        }),
        _ => job.run(ToneMap::to_u8, |out, w, h, p| {
            image::write_png8(out, w, h, kind, p)
        }),
    }
}

/// The contact sheet of the figures, written beside them.
const SHEET: &str = "figures.png";
/// Figures to a row of the sheet: five, so ten make two rows.
const SHEET_COLUMNS: u32 = 5;
/// Background pixels between and around the sheet's figures.
const SHEET_GAP: u32 = 4;

/// The figures' job: each figure to its file and onto the sheet.
struct Figures<'a> {
    renderer: &'a Renderer,
    scenes: &'a [(String, HostScene)],
    out_dir: &'a Path,
    format: Format,
    cell: (u32, u32),
}

impl Figures<'_> {
    /// Renders every figure to `NAME.png` with samples of type `T`
    /// (`levels` tones them, `png` encodes them), then the sheet, on a
    /// white background.
    fn run<T: Copy + Bounded>(
        &self,
        level: fn(&ToneMap, f32) -> T,
        png: impl Fn(&mut dyn Write, u32, u32, &[T]) -> io::Result<()>,
    ) -> Result<(), Error> {
        let tiles = self.scenes.len() as u32;
        let mut sheet = ContactSheet::new(tiles, self.cell, SHEET_COLUMNS, SHEET_GAP, T::MAX);
        for (index, (name, scene)) in (0..).zip(self.scenes) {
            let image = self.renderer.render(scene, name, self.format)?;
            // The figures are grey scenes: one sample per pixel.
            let pixels = render::samples(&image.map, &image.picture, level);
            let (width, height) = image.size;
            let path = self.out_dir.join(format!("{name}.png"));
            output::write_atomically(&path, |out| png(out, width, height, &pixels))?;
            say(format_args!(
                "wrote {}\n",
                describe_output(&path, image.size, self.format)
            ))?;
            sheet.place(index, image.size, &pixels);
        }
        let path = self.out_dir.join(SHEET);
        let (width, height) = sheet.dimensions();
        output::write_atomically(&path, |out| png(out, width, height, sheet.pixels()))?;
        say(format_args!(
            "wrote {}: all ten on one sheet, to open first\n",
            describe_output(&path, (width, height), self.format)
        ))
    }
}

/// The white level of a sample type.
trait Bounded {
    /// The largest sample.
    const MAX: Self;
}

impl Bounded for u8 {
    const MAX: Self = u8::MAX;
}

impl Bounded for u16 {
    const MAX: Self = u16::MAX;
}

/// `PATH (WxH KIND)`, as `render` and `figures` report what they wrote.
fn describe_output(path: &Path, (width, height): (u32, u32), format: Format) -> String {
    let kind = match format {
        Format::Png(Depth::Eight) => "8-bit PNG",
        Format::Png(Depth::Sixteen) => "16-bit PNG",
        Format::Pfm => "PFM",
    };
    format!("{} ({width}x{height} {kind})", path.display())
}

/// How `render` and `figures` turn a scene into an image file.
struct Renderer {
    kernel: Kernel,
    hit: HitMode,
    tone: Tone,
    encoding: Encoding,
    samples: Option<u32>,
    threads: Threads,
}

impl Renderer {
    fn new(look: &LookArgs, pixels: &PixelArgs) -> Result<Self, Error> {
        Ok(Self {
            kernel: look.kernel(),
            hit: look.hit(),
            tone: pixels.tone.tone(),
            encoding: pixels.encoding.encoding(),
            samples: look.samples(),
            threads: look.threads()?,
        })
    }

    /// Renders `scene` for `format` (checking the memory cap first).
    fn render(&self, scene: &HostScene, origin: &str, format: Format) -> Result<Image, Error> {
        let mut scene = scene.clone();
        if let Some(n) = self.samples {
            scene.samples = n;
        }
        let frame = prepare(&scene, origin, self.hit, &self.threads)?;
        let (width, height) = (frame.width(), frame.height());
        let channels = if frame.is_grey() { 1 } else { 3 };
        render::check_memory(width, height, format.bytes_per_pixel_in(channels))?;
        let picture = render::render_picture(&frame, self.kernel, &self.threads)?;
        let map =
            render::picture_tone_map(&frame, self.tone, &picture).with_encoding(self.encoding);
        Ok(Image {
            size: (width, height),
            map,
            picture,
        })
    }

    /// Renders `scene` and writes it to `path`; says what was written.
    fn to_file(
        &self,
        scene: &HostScene,
        origin: &str,
        format: Format,
        path: &Path,
    ) -> Result<String, Error> {
        let image = self.render(scene, origin, format)?;
        output::write_image(path, format, image.size, &image.map, &image.picture)?;
        Ok(describe_output(path, image.size, format))
    }
}

/// A rendered frame and its tone map.
struct Image {
    size: (u32, u32),
    map: ToneMap,
    picture: render::Picture,
}

impl Image {
    fn encode(&self, out: impl Write, format: Format) -> io::Result<()> {
        output::encode(out, format, self.size, &self.map, &self.picture)
    }
}

fn bench_command(args: &BenchArgs) -> Result<(), Error> {
    let (mut scene, origin) = bench_scene(&args.scene)?;
    View {
        scale: args.scale.scale,
        ..View::default()
    }
    .apply(&mut scene)?;
    if let Some(n) = args.look.samples() {
        scene.samples = n;
    }
    let channels = if scene.is_grey() { 1 } else { 3 };
    render::check_memory(scene.camera.width, scene.camera.height, 4 * channels)?;
    let threads = args.look.threads()?;
    // The prepare time, on the same threads as the frames: the best of a
    // few (the first one also allocates the frame's storage, which a
    // moving camera's frames reuse).
    let start = std::time::Instant::now();
    let mut frame = prepare(&scene, &origin, args.look.hit(), &threads)?;
    let mut prepare_time = start.elapsed();
    for _ in 0..PREPARE_REPEAT {
        let start = std::time::Instant::now();
        frame
            .update_on(&scene, args.look.hit(), &threads)
            .map_err(|error| Error::Scene {
                origin: origin.clone(),
                error,
            })?;
        prepare_time = prepare_time.min(start.elapsed());
    }
    if args.passes {
        // Each pass's best over a few more preparations: one alone swings
        // by a third on a shared machine.
        let mut best = Vec::new();
        for _ in 0..PREPARE_REPEAT {
            let passes = frame
                .update_timed(&scene, args.look.hit(), &threads)
                .map_err(|error| Error::Scene {
                    origin: origin.clone(),
                    error,
                })?;
            best = bench::best_passes(best, passes);
        }
        say(format_args!("{}\n", bench::passes_line(&best)))?;
    }
    let kernel = args.look.kernel();
    say(format_args!(
        "timing {} frames of {origin} ({}x{}) after one warm-up frame\n",
        args.repeat,
        frame.width(),
        frame.height()
    ))?;
    let timing = bench::time_frames(&frame, kernel, &threads, args.repeat)?;
    let summary = bench::summary(
        &frame,
        scene.spheres.len(),
        kernel,
        threads.count(),
        &timing,
        prepare_time,
    );
    say(format_args!("{summary}\n"))
}

/// How many more times `bench` prepares the frame to time it.
const PREPARE_REPEAT: usize = 3;

/// A bench target: a preset by name, else a scene file. A word that is
/// neither a preset nor an existing file and does not look like a path is
/// reported as an unknown preset.
fn bench_scene(target: &str) -> Result<(HostScene, String), Error> {
    if target == "-" {
        return load_scene(Path::new(target));
    }
    if let Ok(scene) = preset::preset(target) {
        return Ok((scene, target.to_owned()));
    }
    let path = Path::new(target);
    let looks_like_path = path.exists()
        || path.extension().is_some()
        || target.contains(std::path::MAIN_SEPARATOR)
        || target.contains('/');
    if looks_like_path {
        Ok((load_scene(path)?.0, target.to_owned()))
    } else {
        Err(Error::UnknownPreset(target.to_owned()))
    }
}

fn prepare(
    scene: &HostScene,
    origin: &str,
    hit: HitMode,
    threads: &Threads,
) -> Result<HostFrame, Error> {
    HostFrame::new_on(scene, hit, threads).map_err(|error| Error::Scene {
        origin: origin.to_owned(),
        error,
    })
}

/// Writes to stdout. A reader that has gone away (`| head`) is not an
/// error: it has what it wanted. Any other failure is.
fn say(text: fmt::Arguments) -> Result<(), Error> {
    let mut out = io::stdout().lock();
    match out.write_fmt(text).and_then(|()| out.flush()) {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => Err(Error::Stdout(e)),
        _ => Ok(()),
    }
}

/// Writes bytes to stdout, as [`say`] does text.
fn say_bytes(bytes: &[u8]) -> Result<(), Error> {
    let mut out = io::stdout().lock();
    match out.write_all(bytes).and_then(|()| out.flush()) {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => Err(Error::Stdout(e)),
        _ => Ok(()),
    }
}

/// Reports a failure on stderr, in one line. If stderr itself is gone
/// there is nowhere left to say it; the exit status still tells.
fn complain(message: fmt::Arguments) {
    let _ = writeln!(io::stderr().lock(), "spherecast: {message}");
}

fn parse_scale(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(k) if k.is_finite() && k > 0.0 => Ok(k),
        _ => Err("must be a positive finite number".into()),
    }
}

/// The most frames `bench --repeat` times.
const MAX_REPEAT: usize = 100_000;

/// An integer option in `low..=high`: clap's ranged parser does the check;
/// every rejection, of a number out of range or of no number at all, gets
/// the one reason `must be an integer in low..=high`.
#[derive(Clone, Copy)]
struct Whole {
    low: usize,
    high: usize,
}

impl Whole {
    const fn new(low: usize, high: usize) -> Self {
        Self { low, high }
    }
}

impl TypedValueParser for Whole {
    type Value = usize;

    fn parse_ref(
        &self,
        cmd: &clap::Command,
        arg: Option<&clap::Arg>,
        value: &std::ffi::OsStr,
    ) -> Result<usize, clap::Error> {
        use clap::error::{ContextKind, ContextValue};
        let range = self.low as u64..=self.high as u64;
        RangedU64ValueParser::<usize>::new()
            .range(range)
            .parse_ref(cmd, arg, value)
            .map_err(|e| {
                let mut error = clap::Error::new(e.kind()).with_cmd(cmd);
                for kind in [ContextKind::InvalidArg, ContextKind::InvalidValue] {
                    if let Some(v) = e.get(kind) {
                        error.insert(kind, v.clone());
                    }
                }
                let reason = format!("must be an integer in {}..={}", self.low, self.high);
                error.insert(ContextKind::Custom, ContextValue::String(reason));
                error
            })
    }
}

fn parse_degrees(s: &str) -> Result<f32, String> {
    finite_f32(s).ok_or_else(|| "must be a finite number of degrees".into())
}

fn parse_track(s: &str) -> Result<Vec3, String> {
    let parts: Vec<Option<f32>> = s.split(',').map(finite_f32).collect();
    match parts[..] {
        [Some(x), Some(y), Some(z)] => Ok(Vec3::new(x, y, z)),
        _ => Err("must be three finite numbers X,Y,Z (e.g. 0,0,100)".into()),
    }
}

fn finite_f32(s: &str) -> Option<f32> {
    s.trim().parse::<f32>().ok().filter(|v| v.is_finite())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_error(args: &[&str]) -> clap::Error {
        match Cli::try_parse_from(args) {
            Err(e) => e,
            Ok(_) => panic!("{args:?} parsed"),
        }
    }

    #[test]
    fn the_subcommand_is_the_first_argument_when_it_names_one() {
        let of = |args: &[&str]| subcommand_in(args.iter().map(std::ffi::OsString::from));
        assert_eq!(
            of(&["spherecast", "render", "x"]).as_deref(),
            Some("render")
        );
        assert_eq!(of(&["spherecast", "man"]).as_deref(), Some("man"));
        assert_eq!(of(&["spherecast", "paint"]), None);
        assert_eq!(of(&["spherecast", "--help"]), None);
        assert_eq!(of(&["spherecast"]), None);
    }

    #[test]
    fn messages_come_from_the_errors_context() {
        let message = |args: &[&str]| usage_message(&parse_error(args));
        assert_eq!(
            message(&["spherecast", "bench", "fig1", "--threads", "0"]),
            "invalid value `0` for --threads <N>: must be an integer in 1..=1024"
        );
        assert_eq!(
            message(&[
                "spherecast",
                "render",
                "a.toml",
                "-o",
                "a.png",
                "--hit",
                "mid"
            ]),
            "invalid value `mid` for --hit <HIT>: must be near or far"
        );
        assert_eq!(
            message(&["spherecast", "figures", "--scale", "-2"]),
            "invalid value `-2` for --scale <K>: must be a positive finite number"
        );
        assert_eq!(message(&["spherecast", "completions"]), "missing <SHELL>");
        for args in [
            &["spherecast", "render"][..],
            &["spherecast", "scene", "fig1", "fig2"],
            &["spherecast", "bench", "fig1", "--kernel"],
        ] {
            let m = message(args);
            assert!(
                !m.contains('\n') && !m.contains("error:") && !m.contains("Usage"),
                "{m}"
            );
        }
    }

    #[test]
    fn alternatives_read_as_words() {
        let words = |v: &[&str]| alternatives(&v.iter().map(|s| s.to_string()).collect::<Vec<_>>());
        assert_eq!(words(&["8", "16"]), "8 or 16");
        assert_eq!(words(&["a", "b", "c"]), "one of a, b, c");
        assert_eq!(words(&["a"]), "a");
    }
}
