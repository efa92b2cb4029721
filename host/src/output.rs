//! Output files: the format chosen by extension, and writes that never
//! leave a partial file.
//!
//! An image is written to a temporary file beside its target (tempfile's
//! [`NamedTempFile`](tempfile::NamedTempFile)) and persisted onto it only
//! once complete and synced, then the directory is synced; so the target
//! either keeps its old contents or gets the whole new image. Same
//! directory means same file system, so the rename is atomic. A symbolic
//! link is followed: the file it points to is replaced, the link stays.

use std::fs::{self, File};
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use spherecast_core::ToneMap;

use crate::render::Picture;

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
    /// PNG of toned, encoded pixel levels: grey for a grey scene, RGB for
    /// a colour scene.
    Png(Depth),
    /// PFM of linear brightness `B`, untouched by tone and encoding: `Pf`
    /// for a grey scene, `PF` for a colour scene.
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

    /// Buffer bytes per pixel of a grey image: the `f32` brightness plus
    /// the output samples (see [`render::MEMORY_CAP`]). A 16-bit PNG holds
    /// its `u16` levels and also their big-endian bytes for the encoder
    /// ([`image::write_png16`]): 4 + 2 + 2.
    pub fn bytes_per_pixel(self) -> usize {
        4 + match self {
            Format::Png(Depth::Eight) => 1,
            Format::Png(Depth::Sixteen) => 2 + 2,
            Format::Pfm => 0,
        }
    }

    /// Buffer bytes per pixel with `channels` channels (1 or 3): each
    /// channel takes what a grey pixel does.
    pub fn bytes_per_pixel_in(self, channels: usize) -> usize {
        self.bytes_per_pixel() * channels
    }
}

/// Encodes a rendered frame in `format` into `out`: `map` tones and
/// encodes PNG pixels, PFM gets the brightness itself. This is what
/// [`write_image`] writes into its temporary file, and what `-o -` writes
/// to stdout.
///
/// # Errors
/// Any I/O or encoder error.
pub fn encode(
    out: impl Write,
    format: Format,
    (width, height): (u32, u32),
    map: &ToneMap,
    picture: &Picture,
) -> io::Result<()> {
    let kind = image::PngKind {
        rgb: picture.is_rgb(),
        encoding: map.encoding(),
    };
    match (format, picture) {
        (Format::Png(Depth::Eight), _) => {
            let samples = render::samples(map, picture, ToneMap::to_u8);
            image::write_png8(out, width, height, kind, &samples)
        }
        (Format::Png(Depth::Sixteen), _) => {
            let samples = render::samples(map, picture, ToneMap::to_u16);
            image::write_png16(out, width, height, kind, &samples)
        }
        (Format::Pfm, Picture::Grey(b)) => image::write_pfm(out, width, height, b),
        (Format::Pfm, Picture::Rgb(c)) => image::write_pfm_rgb(out, width, height, c),
    }
}

/// Writes a rendered frame to `path` in `format` (see [`encode`]),
/// atomically: into a temporary file beside the target, synced, renamed
/// onto the target, and the directory synced. A symbolic link at `path`
/// keeps being a link: the file it points to is the one replaced.
///
/// # Errors
/// [`Error::OutputPath`] (see [`check_target`]) or [`Error::Write`]; the
/// target is then untouched and no temporary file remains.
pub fn write_image(
    path: &Path,
    format: Format,
    size: (u32, u32),
    map: &ToneMap,
    picture: &Picture,
) -> Result<(), Error> {
    write_atomically(path, |out| encode(out, format, size, map, picture))
}

/// Writes a file the way [`write_image`] does, atomically, with whatever
/// `encode` writes into the temporary file.
///
/// # Errors
/// As [`write_image`].
pub fn write_atomically(
    path: &Path,
    encode: impl FnOnce(&mut dyn Write) -> io::Result<()>,
) -> Result<(), Error> {
    let target = check_target(path)?;
    let dir = directory_of(&target);
    let write_error = |source| Error::Write {
        path: path.to_owned(),
        source,
    };
    let name = target.file_name().unwrap_or_default().to_string_lossy();
    let temp = temp_builder(&target)
        .prefix(&format!(".{name}."))
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(|e| Error::OutputPath {
            path: path.to_owned(),
            reason: format!("cannot create a file in `{}`: {e}", dir.display()),
        })?;
    // From here on, an error drops `temp`, which deletes the file.
    let mut writer = BufWriter::new(temp);
    encode(&mut writer).map_err(write_error)?;
    let temp = writer
        .into_inner()
        .map_err(|e| write_error(e.into_error()))?;
    // On disk before the rename, so a crash cannot expose an empty file.
    temp.as_file().sync_all().map_err(write_error)?;
    temp.persist(&target).map_err(|e| write_error(e.error))?;
    sync_directory(dir).map_err(write_error)
}

/// The temporary file's permissions: an existing target's own (so that
/// replacing a file keeps its mode), else those of a newly created file
/// (`0o666` less the umask), not tempfile's private `0o600`.
fn temp_builder(target: &Path) -> tempfile::Builder<'static, 'static> {
    let mut builder = tempfile::Builder::new();
    match fs::metadata(target) {
        Ok(meta) => {
            builder.permissions(meta.permissions());
        }
        Err(_) => {
            #[cfg(unix)]
            {
                use std::os::unix::fs::PermissionsExt;
                builder.permissions(fs::Permissions::from_mode(0o666));
            }
        }
    }
    builder
}

/// Makes the rename itself durable. File systems that cannot sync a
/// directory say so with `InvalidInput` or `Unsupported`; that is no
/// failure of the write.
fn sync_directory(dir: &Path) -> io::Result<()> {
    #[cfg(unix)]
    match File::open(dir).and_then(|d| d.sync_all()) {
        Err(e)
            if matches!(
                e.kind(),
                io::ErrorKind::InvalidInput | io::ErrorKind::Unsupported
            ) => {}
        other => return other,
    }
    #[cfg(not(unix))]
    let _ = dir;
    Ok(())
}

/// Checks that `path` can be an output file and returns the file that
/// will be replaced: `path` itself, or the file a symbolic link at `path`
/// points to (through any chain of links; it need not exist yet). Its
/// directory must exist, and it must not be a directory, a device, pipe
/// or socket, nor an existing read-only file. (Whether the directory is writable shows when the
/// temporary file is created.)
///
/// # Errors
/// [`Error::OutputPath`] saying which.
pub fn check_target(path: &Path) -> Result<PathBuf, Error> {
    let bad = |reason: String| Error::OutputPath {
        path: path.to_owned(),
        reason,
    };
    let target = follow_links(path).map_err(|e| bad(format!("cannot follow the link: {e}")))?;
    let linked = if target == path {
        String::new()
    } else {
        format!(" (the link's target `{}`)", target.display())
    };
    let dir = directory_of(&target);
    match fs::metadata(dir) {
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            return Err(bad(format!(
                "directory `{}` does not exist{linked}",
                dir.display()
            )));
        }
        Err(e) => return Err(bad(format!("directory `{}`: {e}", dir.display()))),
        Ok(meta) if !meta.is_dir() => {
            return Err(bad(format!("`{}` is not a directory", dir.display())));
        }
        Ok(_) => {}
    }
    match fs::metadata(&target) {
        Ok(meta) if meta.is_dir() => Err(bad(format!("it is a directory{linked}"))),
        // A rename would put a regular file in place of a device, pipe or
        // socket (`-o /dev/null` as root would replace /dev/null).
        Ok(meta) if !meta.is_file() => Err(bad(format!(
            "it is not a regular file{linked} (a device, pipe or socket), so it is not \
             replaced: to write to a pipe, use -o - with --format"
        ))),
        Ok(meta) if meta.permissions().readonly() => Err(bad(format!(
            "it is read-only{linked}, so it is not replaced: make it writable or choose another name"
        ))),
        _ => Ok(target),
    }
}

/// Refuses an output that is the file `input` (a scene or table the
/// command reads), under any name or through any link: writing it would
/// replace what was read with an image. An output or input that does not
/// exist (a preset name, `-`) is no such file.
///
/// # Errors
/// [`Error::OutputPath`] naming the input.
pub fn check_not_input(output: &Path, input: &Path) -> Result<(), Error> {
    let (Ok(out), Ok(read)) = (fs::canonicalize(output), fs::canonicalize(input)) else {
        return Ok(());
    };
    if out == read {
        return Err(Error::OutputPath {
            path: output.to_owned(),
            reason: format!(
                "it is the input file `{}`, which would be replaced by the image",
                input.display()
            ),
        });
    }
    Ok(())
}

/// The path a chain of symbolic links at `path` ends in (`path` itself
/// when it is no link). A relative link is read from the link's own
/// directory, as the system does.
fn follow_links(path: &Path) -> io::Result<PathBuf> {
    // As many links as Linux follows before it gives up (ELOOP).
    const MAX_LINKS: usize = 40;
    let mut current = path.to_owned();
    for _ in 0..MAX_LINKS {
        match fs::symlink_metadata(&current) {
            Ok(meta) if meta.file_type().is_symlink() => {
                let next = fs::read_link(&current)?;
                current = directory_of(&current).join(next);
            }
            _ => return Ok(current),
        }
    }
    Err(io::Error::other("too many levels of symbolic links"))
}

fn directory_of(path: &Path) -> &Path {
    match path.parent() {
        Some(dir) if !dir.as_os_str().is_empty() => dir,
        _ => Path::new("."),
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
            let err = write_image(&target, format, (4, 4), &map, &Picture::Grey(vec![0.5; 3]))
                .unwrap_err();
            assert!(matches!(err, Error::Write { .. }), "{err}");
            assert_eq!(fs::read(&target).unwrap(), b"old");
            assert_eq!(names(dir.path()), ["out.pfm"]);
        }
    }

    #[test]
    fn a_write_replaces_the_target_and_leaves_no_temporary() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.pfm");
        fs::write(&target, b"old").unwrap();
        write_image(
            &target,
            Format::Pfm,
            (1, 1),
            &ToneMap::bound(1.0),
            &Picture::Grey(vec![2.0]),
        )
        .unwrap();
        assert!(fs::read(&target).unwrap().starts_with(b"Pf\n1 1\n"));
        assert_eq!(names(dir.path()), ["out.pfm"]);
    }

    #[cfg(unix)]
    #[test]
    fn a_symlink_keeps_being_a_link_and_its_target_is_replaced() {
        use std::os::unix::fs::symlink;
        let dir = tempfile::tempdir().unwrap();
        let sub = dir.path().join("sub");
        fs::create_dir(&sub).unwrap();
        let real = sub.join("real.pfm");
        fs::write(&real, b"old").unwrap();
        // A relative link in another directory: read from the link's own.
        let link = dir.path().join("link.pfm");
        symlink("sub/real.pfm", &link).unwrap();
        assert_eq!(
            check_target(&link).unwrap(),
            dir.path().join("sub/real.pfm")
        );
        write_image(
            &link,
            Format::Pfm,
            (1, 1),
            &ToneMap::bound(1.0),
            &Picture::Grey(vec![2.0]),
        )
        .unwrap();
        assert!(
            fs::symlink_metadata(&link)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        assert!(fs::read(&real).unwrap().starts_with(b"Pf\n1 1\n"));
        assert_eq!(names(dir.path()), ["link.pfm", "sub"]);
        assert_eq!(names(&sub), ["real.pfm"]);
        // A dangling link: the file it names is created.
        let dangling = dir.path().join("dangling.pfm");
        symlink(sub.join("new.pfm"), &dangling).unwrap();
        write_image(
            &dangling,
            Format::Pfm,
            (1, 1),
            &ToneMap::bound(1.0),
            &Picture::Grey(vec![2.0]),
        )
        .unwrap();
        assert!(sub.join("new.pfm").is_file());
        assert!(
            fs::symlink_metadata(&dangling)
                .unwrap()
                .file_type()
                .is_symlink()
        );
        // A loop is an error, not a hang.
        symlink("loop.pfm", dir.path().join("loop.pfm")).unwrap();
        let err = check_target(&dir.path().join("loop.pfm")).unwrap_err();
        assert!(err.to_string().contains("symbolic links"), "{err}");
    }

    #[cfg(unix)]
    #[test]
    fn a_read_only_file_is_not_replaced_and_modes_are_kept() {
        use std::os::unix::fs::PermissionsExt;
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("out.pfm");
        fs::write(&target, b"old").unwrap();
        fs::set_permissions(&target, fs::Permissions::from_mode(0o444)).unwrap();
        // Refused even for root, who could rename over it.
        let err = write_image(
            &target,
            Format::Pfm,
            (1, 1),
            &ToneMap::bound(1.0),
            &Picture::Grey(vec![2.0]),
        )
        .unwrap_err();
        assert!(err.to_string().contains("read-only"), "{err}");
        assert_eq!(fs::read(&target).unwrap(), b"old");
        // A writable file keeps its own mode; a new one is not 0o600.
        fs::set_permissions(&target, fs::Permissions::from_mode(0o640)).unwrap();
        write_image(
            &target,
            Format::Pfm,
            (1, 1),
            &ToneMap::bound(1.0),
            &Picture::Grey(vec![2.0]),
        )
        .unwrap();
        let mode = |p: &Path| fs::metadata(p).unwrap().permissions().mode() & 0o777;
        assert_eq!(mode(&target), 0o640);
        let new = dir.path().join("new.pfm");
        write_image(
            &new,
            Format::Pfm,
            (1, 1),
            &ToneMap::bound(1.0),
            &Picture::Grey(vec![2.0]),
        )
        .unwrap();
        let probe = dir.path().join("probe");
        fs::write(&probe, b"").unwrap();
        assert_eq!(mode(&new), mode(&probe), "not as a new file's");
        assert_eq!(names(dir.path()), ["new.pfm", "out.pfm", "probe"]);
    }

    #[cfg(unix)]
    #[test]
    fn a_special_file_is_not_replaced() {
        let dir = tempfile::tempdir().unwrap();
        // A socket stands for every special file (devices need root to
        // make); were it replaced, only this directory would change.
        let socket = dir.path().join("out.png");
        let _listener = std::os::unix::net::UnixListener::bind(&socket).unwrap();
        let err = write_image(
            &socket,
            Format::Pfm,
            (1, 1),
            &ToneMap::bound(1.0),
            &Picture::Grey(vec![2.0]),
        )
        .unwrap_err();
        assert!(err.to_string().contains("not a regular file"), "{err}");
        assert!(!fs::symlink_metadata(&socket).unwrap().is_file());
        assert_eq!(names(dir.path()), ["out.png"]);
        // Checked without writing anything.
        #[cfg(target_os = "linux")]
        assert!(check_target(Path::new("/dev/null")).is_err());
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
