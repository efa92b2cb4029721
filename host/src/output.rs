//! Output files: the format chosen by extension, and writes that never
//! leave a partial file.
//!
//! An image is written to a temporary file beside its target and renamed
//! onto it only once complete, so the target either keeps its old contents
//! or gets the whole new image. Same directory means same file system, so
//! the rename is atomic.

use std::fs::{self, File, OpenOptions};
use std::io::{self, BufWriter};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU32, Ordering};

use spherecast_core::ToneMap;

use crate::{Error, image, render};

/// Sample depth of PNG output.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Depth {
    /// 8 bits per pixel, `round(255 * value)`.
    #[default]
    Eight,
    /// 16 bits per pixel, `round(65535 * value)`.
    Sixteen,
}

/// An output file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Grayscale PNG of toned pixel levels.
    Png(Depth),
    /// Grayscale PFM of linear brightness `B`, untouched by tone.
    Pfm,
}

impl Format {
    /// The format named by `path`'s extension (`.png` or `.pfm`, any
    /// case); `depth` applies to PNG.
    ///
    /// # Errors
    /// [`Error::Extension`] for any other extension, or none.
    pub fn for_path(path: &Path, depth: Depth) -> Result<Self, Error> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        if ext.eq_ignore_ascii_case("png") {
            Ok(Format::Png(depth))
        } else if ext.eq_ignore_ascii_case("pfm") {
            Ok(Format::Pfm)
        } else {
            Err(Error::Extension(path.to_owned()))
        }
    }

    /// Buffer bytes per pixel: the `f32` brightness plus the output
    /// samples (see [`render::MEMORY_CAP`]). A 16-bit PNG holds its `u16`
    /// levels and also their big-endian bytes for the encoder
    /// ([`image::write_png_u16`]): 4 + 2 + 2.
    pub fn bytes_per_pixel(self) -> usize {
        4 + match self {
            Format::Png(Depth::Eight) => 1,
            Format::Png(Depth::Sixteen) => 2 + 2,
            Format::Pfm => 0,
        }
    }
}

/// Writes a rendered frame to `path` in `format`, atomically: `map` tones
/// PNG pixels, PFM gets the brightness itself.
///
/// # Errors
/// [`Error::OutputPath`] or [`Error::Write`]; the target is then untouched
/// and no temporary file remains.
pub fn write_image(
    path: &Path,
    format: Format,
    (width, height): (u32, u32),
    map: &ToneMap,
    brightness: &[f32],
) -> Result<(), Error> {
    let mut file = PendingFile::create(path)?;
    let result = match format {
        Format::Png(Depth::Eight) => image::write_png_u8(
            file.writer(),
            width,
            height,
            &render::to_u8(map, brightness),
        ),
        Format::Png(Depth::Sixteen) => image::write_png_u16(
            file.writer(),
            width,
            height,
            &render::to_u16(map, brightness),
        ),
        Format::Pfm => image::write_pfm(file.writer(), width, height, brightness),
    };
    result.map_err(|source| Error::Write {
        path: path.to_owned(),
        source,
    })?;
    file.commit()
}

/// Checks that `path` can be an output file: its directory exists and
/// `path` is not itself a directory. (Whether the directory is writable
/// shows when the temporary file is created.)
///
/// # Errors
/// [`Error::OutputPath`] saying which.
pub fn check_target(path: &Path) -> Result<(), Error> {
    let bad = |reason: String| Error::OutputPath {
        path: path.to_owned(),
        reason,
    };
    let dir = directory_of(path);
    match fs::metadata(dir) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            Err(bad(format!("directory `{}` does not exist", dir.display())))
        }
        Err(e) => Err(bad(format!("directory `{}`: {e}", dir.display()))),
        Ok(meta) if !meta.is_dir() => Err(bad(format!("`{}` is not a directory", dir.display()))),
        Ok(_) if path.is_dir() => Err(bad("it is a directory".into())),
        Ok(_) => Ok(()),
    }
}

fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
    }
}

/// A temporary file beside its target, renamed onto the target by
/// [`PendingFile::commit`] and deleted if dropped before that.
struct PendingFile {
    target: PathBuf,
    temp: PathBuf,
    writer: Option<BufWriter<File>>,
}

impl PendingFile {
    fn create(target: &Path) -> Result<Self, Error> {
        check_target(target)?;
        // Unique per process and per call; `create_new` refuses to reuse
        // a name, so a stale file from a killed run is never overwritten.
        static NEXT: AtomicU32 = AtomicU32::new(0);
        let name = target.file_name().unwrap_or_default().to_string_lossy();
        let temp = directory_of(target).join(format!(
            ".{name}.{}-{}.tmp",
            std::process::id(),
            NEXT.fetch_add(1, Ordering::Relaxed)
        ));
        let file = OpenOptions::new()
            .write(true)
            .create_new(true)
            .open(&temp)
            .map_err(|e| Error::OutputPath {
                path: target.to_owned(),
                reason: format!(
                    "cannot create a file in `{}`: {e}",
                    directory_of(target).display()
                ),
            })?;
        Ok(Self {
            target: target.to_owned(),
            temp,
            writer: Some(BufWriter::new(file)),
        })
    }

    fn writer(&mut self) -> &mut BufWriter<File> {
        // Only `commit` takes the writer, and it consumes `self`.
        self.writer.as_mut().expect("writer present until commit")
    }

    fn commit(mut self) -> Result<(), Error> {
        let write_error = |source| Error::Write {
            path: self.target.clone(),
            source,
        };
        let writer = self.writer.take().expect("writer present until commit");
        let file = writer
            .into_inner()
            .map_err(|e| write_error(e.into_error()))?;
        // On disk before the rename, so a crash cannot expose an empty file.
        file.sync_all().map_err(write_error)?;
        drop(file);
        fs::rename(&self.temp, &self.target).map_err(write_error)
        // Drop then finds no temporary file left to remove, or removes it
        // when the rename failed.
    }
}

impl Drop for PendingFile {
    fn drop(&mut self) {
        drop(self.writer.take());
        // Gone already after a successful rename; nothing to report then.
        let _ = fs::remove_file(&self.temp);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn names(dir: &Path) -> Vec<String> {
        let mut names: Vec<String> = fs::read_dir(dir)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        names.sort();
        names
    }

    #[test]
    fn a_write_that_fails_midway_keeps_the_old_file_and_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.pfm");
        fs::write(&target, b"old").unwrap();
        // Too few samples for 4 x 4: the temporary file is created, then
        // the encoder fails.
        let map = ToneMap::bound(1.0);
        for format in [
            Format::Pfm,
            Format::Png(Depth::Eight),
            Format::Png(Depth::Sixteen),
        ] {
            let err = write_image(&target, format, (4, 4), &map, &[0.5; 3]).unwrap_err();
            assert!(matches!(err, Error::Write { .. }), "{err}");
            assert_eq!(fs::read(&target).unwrap(), b"old");
            assert_eq!(names(dir.path()), ["out.pfm"]);
        }
    }

    #[test]
    fn a_dropped_pending_file_leaves_nothing() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.png");
        let mut pending = PendingFile::create(&target).unwrap();
        std::io::Write::write_all(pending.writer(), b"partial").unwrap();
        assert_eq!(names(dir.path()).len(), 1, "the temporary file exists");
        drop(pending);
        assert!(names(dir.path()).is_empty());
    }

    #[test]
    fn a_commit_renames_onto_the_target() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.pfm");
        fs::write(&target, b"old").unwrap();
        write_image(&target, Format::Pfm, (1, 1), &ToneMap::bound(1.0), &[2.0]).unwrap();
        assert!(fs::read(&target).unwrap().starts_with(b"Pf\n1 1\n"));
        assert_eq!(names(dir.path()), ["out.pfm"]);
    }

    #[test]
    fn the_memory_estimate_counts_every_buffer() {
        assert_eq!(Format::Pfm.bytes_per_pixel(), 4);
        assert_eq!(Format::Png(Depth::Eight).bytes_per_pixel(), 5);
        // f32 brightness, u16 levels, and the levels' big-endian copy.
        assert_eq!(Format::Png(Depth::Sixteen).bytes_per_pixel(), 8);
        // 16384 x 9000: 6 bytes a pixel would pass the 1 GiB cap, 8 do not.
        let bpp = Format::Png(Depth::Sixteen).bytes_per_pixel();
        assert!(render::check_memory(16384, 9000, bpp).is_err());
        assert!(render::check_memory(16384, 9000, 6).is_ok());
    }

    #[test]
    fn formats_by_extension() {
        let f = |p: &str| Format::for_path(Path::new(p), Depth::Sixteen).ok();
        assert_eq!(f("a.png"), Some(Format::Png(Depth::Sixteen)));
        assert_eq!(f("dir.x/A.PNG"), Some(Format::Png(Depth::Sixteen)));
        assert_eq!(f("a.pfm"), Some(Format::Pfm));
        for bad in ["a.jpg", "a", "png", "a.png.tmp", ".png"] {
            assert_eq!(f(bad), None, "{bad}");
        }
    }
}
