//! The fingerprint of the sources a firmware run depends on, so that the
//! host test can reject output of a firmware built from other sources.
//!
//! Compiled twice from this one file, so that the two sides cannot compute
//! it differently: by the firmware's `build.rs` (which bakes it into the
//! firmware, and the firmware prints it) and by `tests/firmware.rs`
//! (through `#[path]`). It needs `std`, so the firmware itself never
//! compiles it.
//!
//! What is hashed: every `.rs` file under `core/src`, `core/Cargo.toml`,
//! and the scenes (`tests/firmware/src/scenes.rs`), in the order of their
//! paths relative to the repository root. Each file contributes its path,
//! a zero byte, its length as 8 little-endian bytes and its bytes, so that
//! moving text between files changes the hash too.
//!
//! The hash is 64-bit FNV-1a: this guards against stale output (an old run
//! left behind, a firmware built before an edit), not against anyone
//! forging a collision, and it needs no dependency on either side.

use std::io;
use std::path::{Path, PathBuf};

/// The files hashed, relative to the repository root, sorted.
pub fn inputs(root: &Path) -> io::Result<Vec<PathBuf>> {
    let mut files = vec![
        PathBuf::from("core/Cargo.toml"),
        PathBuf::from("tests/firmware/src/scenes.rs"),
    ];
    collect_rs(root, Path::new("core/src"), &mut files)?;
    files.sort();
    Ok(files)
}

fn collect_rs(root: &Path, dir: &Path, out: &mut Vec<PathBuf>) -> io::Result<()> {
    for entry in std::fs::read_dir(root.join(dir))? {
        let entry = entry?;
        let relative = dir.join(entry.file_name());
        if entry.file_type()?.is_dir() {
            collect_rs(root, &relative, out)?;
        } else if relative.extension().is_some_and(|e| e == "rs") {
            out.push(relative);
        }
    }
    Ok(())
}

/// The fingerprint of the sources under `root`, as 16 hex digits.
pub fn source_hash(root: &Path) -> io::Result<String> {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    let mut add = |bytes: &[u8]| {
        for &b in bytes {
            h = (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3);
        }
    };
    for relative in inputs(root)? {
        let bytes = std::fs::read(root.join(&relative))?;
        // Forward slashes whatever the host, so that every host agrees.
        let name = relative.to_string_lossy().replace('\\', "/");
        add(name.as_bytes());
        add(&[0]);
        add(&(bytes.len() as u64).to_le_bytes());
        add(&bytes);
    }
    Ok(format!("{h:016x}"))
}
