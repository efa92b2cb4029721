//! The host's one error type: everything a user can get wrong, each told
//! in one line.

use std::fmt;
use std::io;
use std::path::PathBuf;

/// Everything that can go wrong between a command line and an image file.
///
/// Every variant displays as a single line that says what to fix; the
/// `spherecast` binary prints it on stderr and exits with status 2.
#[derive(Debug)]
pub enum Error {
    /// The scene file could not be read.
    Read {
        /// The file.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// The scene text is not valid TOML, or does not have the shape of a
    /// scene (unknown key, missing field, wrong type).
    Syntax {
        /// Where the text came from (a file path).
        origin: String,
        /// 1-based line and column, when known.
        position: Option<(usize, usize)>,
        /// What is wrong, starting with the field's path when known.
        message: String,
    },
    /// The scene is well formed but a value breaks MODEL.md's rules.
    Scene {
        /// Where the scene came from (a file path or a preset name).
        origin: String,
        /// Which field, and why.
        error: spherecast_core::Error,
    },
    /// A preset name that is not one of `fig1` .. `fig10`.
    UnknownPreset(String),
    /// `--scale` would give an image size outside MODEL.md's range.
    Scale {
        /// The factor given.
        scale: f64,
        /// The resulting size error.
        error: spherecast_core::Error,
    },
    /// An output file name whose extension names no supported format.
    Extension(PathBuf),
    /// The output's directory does not exist, is not a directory, or the
    /// output path itself is a directory.
    OutputPath {
        /// The output path.
        path: PathBuf,
        /// Why it cannot be written.
        reason: String,
    },
    /// Writing the output failed (the target is left untouched).
    Write {
        /// The output path.
        path: PathBuf,
        /// Why.
        source: io::Error,
    },
    /// The image's buffers would exceed the memory cap.
    TooLarge {
        /// Image width.
        width: u32,
        /// Image height.
        height: u32,
        /// Bytes of buffer per pixel for the chosen output.
        bytes_per_pixel: usize,
    },
    /// A kernel error after the scene was checked (a bug, not bad input).
    Render(spherecast_core::Error),
    /// A worker thread pool could not be started.
    Threads(String),
    /// Standard output could not be written (other than by a reader
    /// that went away, which is not an error).
    Stdout(io::Error),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Read { path, source } => {
                write!(f, "cannot read scene file `{}`: {source}", path.display())
            }
            Error::Syntax {
                origin,
                position,
                message,
            } => match position {
                Some((line, column)) => write!(
                    f,
                    "{origin}: line {line}, column {column}: {}",
                    one_line(message)
                ),
                None => write!(f, "{origin}: {}", one_line(message)),
            },
            Error::Scene { origin, error } => write!(f, "{origin}: {error}"),
            Error::UnknownPreset(name) => {
                write!(f, "unknown preset `{name}`: the presets are fig1 .. fig10")
            }
            Error::Scale { scale, error } => write!(f, "--scale {scale}: {error}"),
            Error::Extension(path) => write!(
                f,
                "unsupported output extension in `{}`: use .png or .pfm",
                path.display()
            ),
            Error::OutputPath { path, reason } => {
                write!(f, "cannot write `{}`: {reason}", path.display())
            }
            Error::Write { path, source } => {
                write!(f, "cannot write `{}`: {source}", path.display())
            }
            Error::TooLarge {
                width,
                height,
                bytes_per_pixel,
            } => {
                let bytes = u64::from(*width) * u64::from(*height) * *bytes_per_pixel as u64;
                write!(
                    f,
                    "image {width}x{height} needs {:.2} GiB of buffers \
                     ({bytes_per_pixel} bytes per pixel), over the {} GiB memory cap: \
                     lower --scale or the image size",
                    bytes as f64 / GIB,
                    crate::MEMORY_CAP as f64 / GIB
                )
            }
            Error::Render(error) => write!(f, "render failed: {error}"),
            Error::Threads(reason) => write!(f, "cannot start worker threads: {reason}"),
            Error::Stdout(source) => write!(f, "cannot write to standard output: {source}"),
        }
    }
}

const GIB: f64 = (1u64 << 30) as f64;

/// Keeps a message to one line, whatever a library put in it.
fn one_line(message: &str) -> String {
    message.split_whitespace().collect::<Vec<_>>().join(" ")
}

impl std::error::Error for Error {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Error::Read { source, .. } | Error::Write { source, .. } | Error::Stdout(source) => {
                Some(source)
            }
            Error::Scene { error, .. } | Error::Scale { error, .. } | Error::Render(error) => {
                Some(error)
            }
            _ => None,
        }
    }
}
