//! Replays the fuzz targets' seeds and every input they ever failed on
//! (`host/fuzz/seeds/` and `host/fuzz/regressions/`) through the same
//! checks (`spherecast_tests::fuzz`), so that a fixed crash stays fixed
//! under a plain `cargo test`, without nightly or libFuzzer.

use std::fs;
use std::panic;
use std::path::{Path, PathBuf};

use spherecast_tests::fuzz;

fn inputs(target: &str) -> Vec<PathBuf> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("host/fuzz");
    let mut files = Vec::new();
    for kind in ["seeds", "regressions"] {
        let Ok(entries) = fs::read_dir(root.join(kind).join(target)) else {
            continue;
        };
        for entry in entries {
            let path = entry.expect("readable directory").path();
            let hidden = path
                .file_name()
                .is_some_and(|n| n.to_string_lossy().starts_with('.'));
            if path.is_file() && !hidden {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

fn replay(target: &str, check: fn(&[u8])) {
    let files = inputs(target);
    assert!(!files.is_empty(), "no seeds found for {target}");
    let failed: Vec<String> = files
        .iter()
        .filter(|path| {
            let data = fs::read(path).expect("readable input");
            panic::catch_unwind(|| check(&data)).is_err()
        })
        .map(|path| path.display().to_string())
        .collect();
    assert!(failed.is_empty(), "{target}: failing inputs {failed:#?}");
}

#[test]
fn kernel_inputs_replay_cleanly() {
    replay("kernel", fuzz::kernel);
}

#[test]
fn scene_file_inputs_replay_cleanly() {
    replay("scene_file", fuzz::scene_file);
}

/// Inputs the kernel target must survive however libFuzzer mutates them:
/// nothing, one byte, every number NaN, every number infinite.
#[test]
fn kernel_survives_degenerate_inputs() {
    fuzz::kernel(&[]);
    fuzz::kernel(&[2]);
    let mut nan = vec![0u8, 5, 5];
    nan.extend(std::iter::repeat_n(f32::NAN.to_le_bytes(), 30).flatten());
    fuzz::kernel(&nan);
    let mut inf = vec![1u8, 5, 5];
    inf.extend(std::iter::repeat_n(f32::INFINITY.to_le_bytes(), 30).flatten());
    fuzz::kernel(&inf);
}
