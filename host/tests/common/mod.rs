//! Running the `spherecast` binary in tests: a finished run, the checks
//! every failure must pass (status 2, one line, no file touched) and what
//! a directory holds before and after.
#![allow(dead_code)] // each test file uses some of these

use std::collections::BTreeSet;
use std::ffi::OsStr;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// A finished run of the binary.
pub struct Run {
    pub code: Option<i32>,
    pub stdout: String,
    pub stderr: String,
}

pub fn spherecast<I, S>(dir: &Path, args: I) -> Run
where
    I: IntoIterator<Item = S>,
    S: AsRef<OsStr>,
{
    let out = Command::new(env!("CARGO_BIN_EXE_spherecast"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("the spherecast binary runs");
    Run {
        code: out.status.code(),
        stdout: String::from_utf8_lossy(&out.stdout).into_owned(),
        stderr: String::from_utf8_lossy(&out.stderr).into_owned(),
    }
}

/// Every file under `dir`, relative, recursively (to see what a run left).
pub fn listing(dir: &Path) -> BTreeSet<PathBuf> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeSet<PathBuf>) {
        for entry in fs::read_dir(dir).unwrap() {
            let path = entry.unwrap().path();
            out.insert(path.strip_prefix(root).unwrap().to_owned());
            if path.is_dir() {
                walk(root, &path, out);
            }
        }
    }
    let mut out = BTreeSet::new();
    walk(dir, dir, &mut out);
    out
}

/// Runs a command that must fail: status 2, exactly one line on stderr
/// starting `spherecast: ` and containing every `needle`, nothing on
/// stdout, no panic, and no file created (nor changed) in `dir`.
/// Returns the message.
pub fn fails(dir: &Path, args: &[&str], needles: &[&str]) -> String {
    let before = snapshot(dir);
    let run = spherecast(dir, args);
    let message = run.stderr.clone();
    assert_eq!(run.code, Some(2), "{args:?}: status; stderr: {message}");
    assert!(
        !message.contains("panicked"),
        "{args:?} panicked: {message}"
    );
    assert!(
        message.ends_with('\n') && message.trim_end().lines().count() == 1,
        "{args:?}: not one line: {message:?}"
    );
    assert!(message.starts_with("spherecast: "), "{args:?}: {message}");
    for needle in needles {
        assert!(
            message.contains(needle),
            "{args:?}: message lacks {needle:?}: {message}"
        );
    }
    assert_eq!(run.stdout, "", "{args:?}: printed on stdout");
    assert_eq!(snapshot(dir), before, "{args:?}: files changed");
    message.trim_end().to_owned()
}

/// Each file under `dir` with its contents.
pub fn snapshot(dir: &Path) -> Vec<(PathBuf, Option<Vec<u8>>)> {
    listing(dir)
        .into_iter()
        .map(|p| {
            let bytes = fs::read(dir.join(&p)).ok();
            (p, bytes)
        })
        .collect()
}

/// Runs the binary with `input` on its stdin; returns the status, the raw
/// stdout and stderr.
pub fn with_stdin(dir: &Path, args: &[&str], input: &[u8]) -> (Option<i32>, Vec<u8>, String) {
    use std::io::Write;
    use std::process::Stdio;
    let mut child = Command::new(env!("CARGO_BIN_EXE_spherecast"))
        .args(args)
        .current_dir(dir)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // The binary may refuse before it reads everything: a closed pipe then.
    let _ = child.stdin.take().unwrap().write_all(input);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    (out.status.code(), out.stdout, stderr)
}

pub fn succeeds(dir: &Path, args: &[&str]) -> Run {
    let run = spherecast(dir, args);
    assert_eq!(run.code, Some(0), "{args:?} failed: {}", run.stderr);
    run
}
