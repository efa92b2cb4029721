//! The host's one error type: everything a user can get wrong, each told
//! in one line.
//!
//! `Display` says what went wrong in the host's words and leaves the cause
//! to [`source()`](std::error::Error::source), so a reporter that walks
//! the chain prints each part once. [`Error::report`] is that reporter:
//! the error and its causes joined with `": "` on one line, as the
//! `spherecast` binary prints them.

use std::io;
use std::path::PathBuf;

use spherecast_core::Field;

/// Everything that can go wrong between a command line and an image file.
///
/// Every variant displays as a single line that says what to fix; the
/// `spherecast` binary prints it with its causes ([`Error::report`]) on
/// stderr and exits with status 2.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// The scene file could not be read.
    #[error("cannot read scene file `{}`", path.display())]
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// The scene could not be read from standard input (`-` as the path).
    #[error("cannot read the scene from standard input")]
    Stdin(#[source] io::Error),
    /// The scene text is not valid TOML, or does not have the shape of a
    /// scene (unknown key, missing field, wrong type).
    #[error("{origin}: {}{}", at(*position), one_line(message))]
    Syntax {
        /// Where the text came from (a file path).
        origin: String,
        /// 1-based line and column, when known.
        position: Option<(usize, usize)>,
        /// What is wrong, starting with the field's path when known.
        message: String,
    },
    /// The scene is well formed but a value breaks MODEL.md's rules.
    ///
    /// The message is the kernel's, with the rejected number written as a
    /// person writes it (`-0.1`, `1e31`); so `error` is not also given
    /// as the `source()`.
    #[error("{origin}: {}", describe(error))]
    Scene {
        /// Where the scene came from (a file path or a preset name).
        origin: String,
        /// Which field, and why.
        error: spherecast_core::Error,
    },
    /// A `[[sphere_table]]` CSV file that cannot be read, or whose header
    /// or a row breaks the table rules (MODEL.md, "Scene files"); see
    /// [`crate::table`].
    ///
    /// Displays as `PATH:LINE: MESSAGE` (`PATH: MESSAGE` without a line),
    /// e.g. `atoms.csv:12: column radius: -1 is out of range (sphere 42):
    /// must be > 0`.
    #[error("{}{}: {}", path.display(), line_suffix(*line), one_line(message))]
    Table {
        /// The CSV file.
        path: PathBuf,
        /// 1-based line of the file, when the error has one.
        line: Option<u64>,
        /// What is wrong: the column and the sphere's index where they are
        /// known, and the rule broken.
        message: String,
    },
    /// A molecule file (PDB, mmCIF, XYZ) that cannot be read, is not a
    /// structure, is truncated or holds no atoms; see [`crate::molecule`].
    #[error("{}: {}", path.display(), one_line(message))]
    Molecule {
        /// The file.
        path: PathBuf,
        /// What is wrong (with the line, where known).
        message: String,
    },
    /// A preset name that is not one of `fig1` .. `fig10`.
    #[error("unknown preset `{0}`: the presets are fig1 .. fig10")]
    UnknownPreset(String),
    /// `--scale` would give an image size outside MODEL.md's range.
    #[error("--scale {}: {}", shortest(*scale), describe(error))]
    Scale {
        /// The factor given.
        scale: f64,
        /// The resulting size error.
        error: spherecast_core::Error,
    },
    /// `--pan`, `--tilt` or `--track` would take the camera out of
    /// MODEL.md's range (an eye beyond `f32`'s).
    #[error("{option}: {}", describe(error))]
    View {
        /// The option as given (`--track 0,0,3e38`).
        option: String,
        /// The camera field it broke.
        error: spherecast_core::Error,
    },
    /// `--fit` found no eye within `f32`'s range from which every sphere
    /// is in the image.
    #[error(
        "--fit: no eye within f32's range has every sphere in the image (the spheres reach too far for the view)"
    )]
    Fit,
    /// An output file name whose extension names no supported format.
    #[error(
        "unsupported output extension in `{}`: use .png or .pfm, or give --format",
        .0.display()
    )]
    Extension(PathBuf),
    /// Standard output (`-o -`) has no extension to pick the format from.
    #[error(
        "-o - (standard output) has no extension to pick the format: add --format png or --format pfm"
    )]
    FormatNeeded,
    /// An option that has no effect on the chosen output, given anyway.
    #[error("{option} does not apply to {output}: {why}")]
    Inapplicable {
        /// The option as given (`--depth 16`, `--tone`).
        option: String,
        /// The output it does not apply to (`PFM output`).
        output: &'static str,
        /// Why, and what to do instead.
        why: &'static str,
    },
    /// The output's directory does not exist, is not a directory, or the
    /// output path itself is a directory, a special file or a read-only
    /// file (or, for `-o -`, standard output is a terminal).
    #[error("cannot write `{}`: {reason}", path.display())]
    OutputPath {
        /// The output path.
        path: PathBuf,
        /// Why it cannot be written.
        reason: String,
    },
    /// Writing the output failed (the target is left untouched).
    #[error("cannot write `{}`", path.display())]
    Write {
        /// The output path.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// The image's buffers would exceed the memory cap.
    #[error(
        "image {width}x{height} needs {:.2} GiB of buffers ({bytes_per_pixel} bytes per pixel), \
         over the {} GiB memory cap: lower --scale or the image size",
        gib(u64::from(*width) * u64::from(*height) * *bytes_per_pixel as u64),
        gib(crate::MEMORY_CAP)
    )]
    TooLarge {
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
        /// Bytes of buffer per pixel for the chosen output.
        bytes_per_pixel: usize,
    },
    /// A kernel error after the scene was checked (a bug, not bad input).
    #[error("render failed")]
    Render(#[source] spherecast_core::Error),
    /// A worker thread pool could not be started.
    #[error("cannot start worker threads: {0}")]
    Threads(String),
    /// Standard output could not be written (other than by a reader
    /// that went away, which is not an error).
    #[error("cannot write to standard output")]
    Stdout(#[source] io::Error),
    /// A scene's `[camera_path]` breaks its rules, or an animation needs a
    /// path the scene does not have.
    #[error("{origin}: {message}")]
    CameraPath {
        /// Where the scene came from (a file path or a preset name).
        origin: String,
        /// Which field, and why (one line).
        message: String,
    },
    /// An animation's options, or its preset name, cannot be used.
    #[error("{0}")]
    Animation(String),
}

impl Error {
    /// The error and every cause under it, joined with `": "` on one
    /// line: what the `spherecast` binary prints after `spherecast: `.
    pub fn report(&self) -> String {
        let mut parts = vec![self.to_string()];
        let mut cause = std::error::Error::source(self);
        while let Some(e) = cause {
            parts.push(one_line(&e.to_string()));
            cause = e.source();
        }
        parts.join(": ")
    }
}

/// A kernel error as one line, with the rejected number as a person
/// writes it: the shortest text that reads back to the kernel's `f32`
/// (`-0.1`, `1e31`), or the whole number for an image size.
pub(crate) fn describe(error: &spherecast_core::Error) -> String {
    match *error {
        spherecast_core::Error::OutOfRange { at, value } => {
            let value = match at.field {
                Field::Width | Field::Height => integer(value),
                _ => number(value as f32),
            };
            format!("{at} = {value}: {}", at.field.rule())
        }
        other => other.to_string(),
    }
}

/// An `f32` in the shortest form that reads back to it, without a
/// trailing `.0` and with an exponent when that is shorter (`1e31`).
pub(crate) fn number(x: f32) -> String {
    let text = format!("{x:?}");
    match text.strip_suffix(".0") {
        Some(whole) => whole.to_owned(),
        None => text,
    }
}

/// An image size: a whole number in digits while that is short
/// (`99999999999`), else in the shortest `f64` form (`4e301`).
fn integer(x: f64) -> String {
    if x.fract() == 0.0 && x.abs() < 1e16 {
        format!("{}", x as i64)
    } else {
        shortest(x)
    }
}

/// An `f64` as [`number`] writes an `f32`.
fn shortest(x: f64) -> String {
    let text = format!("{x:?}");
    match text.strip_suffix(".0") {
        Some(whole) => whole.to_owned(),
        None => text,
    }
}

fn gib(bytes: u64) -> f64 {
    bytes as f64 / (1u64 << 30) as f64
}

/// `line L, column C: ` when known.
fn at(position: Option<(usize, usize)>) -> String {
    match position {
        Some((line, column)) => format!("line {line}, column {column}: "),
        None => String::new(),
    }
}

/// `:LINE` when known, for `PATH:LINE: message`.
fn line_suffix(line: Option<u64>) -> String {
    line.map(|l| format!(":{l}")).unwrap_or_default()
}

/// Keeps a message to one line, whatever a library put in it.
pub(crate) fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

#[cfg(test)]
mod tests {
    use super::*;
    use spherecast_core::Location;

    fn out_of_range(field: Field, value: f64) -> String {
        describe(&spherecast_core::Error::OutOfRange {
            at: Location {
                field,
                sphere: Some(2),
            },
            value,
        })
    }

    #[test]
    fn numbers_are_echoed_as_written() {
        assert_eq!(
            out_of_range(Field::Specular, f64::from(-0.1f32)),
            "sphere[2].specular = -0.1: must be in [0, 1]"
        );
        assert!(out_of_range(Field::Albedo, f64::from(1e31f32)).contains("albedo = 1e31:"));
        assert!(out_of_range(Field::Radius, -4.0).contains("radius = -4:"));
        assert!(out_of_range(Field::Width, 99_999_999_999.0).contains("= 99999999999:"));
        assert!(out_of_range(Field::Width, 4e301).contains("= 4e301:"));
        assert_eq!(number(0.25), "0.25");
        assert_eq!(number(16385.0), "16385");
    }

    #[test]
    fn tables_and_molecules_are_one_line_naming_the_file() {
        let table = |line| Error::Table {
            path: "dir/atoms.csv".into(),
            line,
            message: "column radius: -1 is out of range (sphere 42): must be > 0".into(),
        };
        assert_eq!(
            table(Some(12)).to_string(),
            "dir/atoms.csv:12: column radius: -1 is out of range (sphere 42): must be > 0"
        );
        assert_eq!(
            table(None).report(),
            "dir/atoms.csv: column radius: -1 is out of range (sphere 42): must be > 0"
        );
        let molecule = Error::Molecule {
            path: "ala.pdb".into(),
            message: "line 1: Line too short:\n  a library's\tmessage".into(),
        };
        assert_eq!(
            molecule.report(),
            "ala.pdb: line 1: Line too short: a library's message"
        );
    }

    #[test]
    fn display_leaves_the_cause_to_source_and_report_joins_them() {
        let e = Error::Write {
            path: "out.png".into(),
            source: io::Error::other("disk full"),
        };
        assert_eq!(e.to_string(), "cannot write `out.png`");
        assert_eq!(
            std::error::Error::source(&e).unwrap().to_string(),
            "disk full"
        );
        assert_eq!(e.report(), "cannot write `out.png`: disk full");
        // No variant with a source repeats it.
        let io = || io::Error::other("the cause");
        for e in [
            Error::Read {
                path: "a.toml".into(),
                source: io(),
            },
            Error::Stdin(io()),
            Error::Write {
                path: "a.png".into(),
                source: io(),
            },
            Error::Stdout(io()),
        ] {
            assert!(!e.to_string().contains("the cause"), "{e}");
            assert!(e.report().ends_with(": the cause"), "{}", e.report());
        }
        // Nothing of the cause in the message itself.
        let r = Error::Render(spherecast_core::Error::NoSpheres);
        assert!(!r.to_string().contains("sphere"), "{r}");
        assert!(r.report().contains("no sphere"), "{}", r.report());
    }
}
