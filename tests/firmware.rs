//! The firmware's renders (Cortex-M4F and Cortex-M0 under QEMU) against
//! the host's: the same scenes (`tests/firmware/src/scenes.rs`, compiled
//! here too), the same checksum.
//!
//! `bash tests/firmware/run.sh` runs the firmware, writes what it printed
//! to `tests/firmware/target/output/<board>.txt` and then runs this test.
//! Without those files (no QEMU here) the test says so loudly and passes,
//! except under CI (`CI` set), where a missing firmware run is a failure:
//! `.ci/run` runs `run.sh` before `cargo test`.
//!
//! - Scalar kernel: the firmware's checksum must equal the host's. Both
//!   use `libm` (or an IEEE square root) and no fused multiply-adds, so the
//!   pixels are bit-identical.
//! - SIMD kernel: the firmware lists every pixel where its SIMD render
//!   differs from its scalar one (with the values). Since the scalar images
//!   are identical, the test rebuilds the firmware's SIMD image, checks it
//!   against the firmware's SIMD checksum, and compares it with the host's
//!   SIMD image pixel by pixel: at most 1 level apart (MODEL.md's contract
//!   between kernels); the measured difference is printed.

use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

use spherecast_core::{Frame, Kernel};

#[path = "firmware/src/scenes.rs"]
mod scenes;

use scenes::{Fnv1a, SIDE};

const BOARDS: [&str; 2] = ["mps2-an386", "microbit"];

/// What one board printed, parsed.
struct Output {
    /// `key=value` fields of every line, by the line's first word.
    lines: Vec<(String, BTreeMap<String, String>)>,
}

impl Output {
    fn read(dir: &Path, board: &str) -> Option<Self> {
        let text = std::fs::read_to_string(dir.join(format!("{board}.txt"))).ok()?;
        let lines = text
            .lines()
            .map(|line| {
                let mut words = line.split_whitespace();
                let first = words.next().unwrap_or("").to_owned();
                let fields = line
                    .split_whitespace()
                    .filter_map(|w| w.split_once('='))
                    .map(|(k, v)| (k.to_owned(), v.to_owned()))
                    .collect();
                (first, fields)
            })
            .collect();
        Some(Self { lines })
    }

    /// The fields of the line about `case` and `kernel` (not a draw line).
    fn render(&self, case: &str, kernel: Kernel) -> &BTreeMap<String, String> {
        self.lines
            .iter()
            .map(|(_, f)| f)
            .find(|f| {
                f.get("case").map(String::as_str) == Some(case)
                    && f.get("kernel").map(String::as_str) == Some(kernel.name())
                    && !f.contains_key("calls") // a draw_frame line
            })
            .unwrap_or_else(|| panic!("no `case={case} kernel={}` line", kernel.name()))
    }

    /// The firmware's list of pixels where its kernels disagree, as
    /// `(x, y, simd value)`.
    fn diffs(&self, case: &str) -> Vec<(usize, usize, u8)> {
        self.lines
            .iter()
            .filter(|(first, f)| first == "diff" && f["case"] == case)
            .map(|(_, f)| {
                let n = |k: &str| f[k].parse::<usize>().expect("a number");
                (n("x"), n("y"), n("simd") as u8)
            })
            .collect()
    }

    fn has_line(&self, pred: impl Fn(&str, &BTreeMap<String, String>) -> bool) -> bool {
        self.lines.iter().any(|(first, f)| pred(first, f))
    }
}

fn fnv(pixels: &[u8]) -> u32 {
    let mut sum = Fnv1a::new();
    sum.add(pixels);
    sum.0
}

fn hex(value: u32) -> String {
    format!("{value:#010x}")
}

/// The case rendered on the host row by row, as the firmware does.
fn render(case: &scenes::Case, kernel: Kernel) -> Vec<u8> {
    let frame = Frame::new(&case.scene, case.hit).expect("the firmware's scenes are valid");
    let mut image = vec![0u8; (SIDE * SIDE) as usize];
    for (j, row) in image.chunks_exact_mut(SIDE as usize).enumerate() {
        frame
            .render_row_u8(kernel, j as u32, row)
            .expect("a row of the image");
    }
    image
}

#[test]
fn firmware_renders_match_the_host() {
    // Where run.sh writes; `SPHERECAST_FIRMWARE_OUTPUT` points elsewhere.
    let dir = std::env::var_os("SPHERECAST_FIRMWARE_OUTPUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/firmware/target/output")
        });
    let outputs: Vec<_> = BOARDS.iter().map(|b| (*b, Output::read(&dir, b))).collect();
    if outputs.iter().any(|(_, o)| o.is_none()) {
        let message = format!(
            "no firmware output in {}: run `bash tests/firmware/run.sh` (needs qemu-system-arm)",
            dir.display()
        );
        if std::env::var_os("CI").is_some() {
            panic!("{message}");
        }
        // Straight to the stream, past the test harness's capture, so that
        // the skip is seen even when the test passes.
        let _ = writeln!(
            std::io::stderr(),
            "\n*** SKIPPED firmware comparison: {message} ***\n"
        );
        return;
    }

    for case in (0..scenes::NAMES.len()).filter_map(scenes::case) {
        let scalar = render(&case, Kernel::Scalar);
        let simd = render(&case, Kernel::Simd);
        for (board, output) in &outputs {
            let output = output.as_ref().expect("checked above");
            let name = case.name;

            let got = &output.render(name, Kernel::Scalar)["fnv"];
            assert_eq!(
                got,
                &hex(fnv(&scalar)),
                "{board} {name} scalar: firmware checksum {got}, host {}",
                hex(fnv(&scalar))
            );

            // The firmware's SIMD image, rebuilt from its scalar image (the
            // host's, as just checked) and its list of differing pixels.
            let line = output.render(name, Kernel::Simd);
            let listed = output.diffs(name);
            assert_eq!(
                line["differ"].parse::<usize>().expect("a count"),
                listed.len(),
                "{board} {name}: the firmware did not list every differing pixel"
            );
            let mut theirs = scalar.clone();
            for &(x, y, value) in &listed {
                theirs[y * SIDE as usize + x] = value;
            }
            assert_eq!(
                line["fnv"],
                hex(fnv(&theirs)),
                "{board} {name}: rebuilt SIMD image does not match its checksum"
            );
            let apart: Vec<u8> = theirs
                .iter()
                .zip(&simd)
                .map(|(a, b)| a.abs_diff(*b))
                .collect();
            let differ = apart.iter().filter(|&&d| d != 0).count();
            let worst = apart.iter().copied().max().unwrap_or(0);
            eprintln!(
                "{board} {name}: scalar bit-identical; simd {} ({differ} pixels differ from the host's, by at most {worst})",
                if differ == 0 {
                    "bit-identical"
                } else {
                    "within tolerance"
                }
            );
            assert!(
                worst <= 1,
                "{board} {name}: SIMD pixels {worst} levels apart from the host's"
            );

            // embedded-graphics delivered the same pixels, in whole rows.
            for kernel in Kernel::ALL {
                let image = if kernel == Kernel::Scalar {
                    &scalar
                } else {
                    &theirs
                };
                let want = hex(fnv(image));
                let drawn = output.has_line(|_, f| {
                    f.get("case").map(String::as_str) == Some(name)
                        && f.get("kernel").map(String::as_str) == Some(kernel.name())
                        && f.get("calls") == Some(&SIDE.to_string())
                        && f.get("fnv") == Some(&want)
                });
                assert!(
                    drawn,
                    "{board} {name} {}: no draw_frame line with {SIDE} calls and checksum {want}",
                    kernel.name()
                );
            }
        }
    }
    for (board, output) in &outputs {
        let output = output.as_ref().expect("checked above");
        assert!(
            output.has_line(|first, _| first == "result=ok"),
            "{board}: the firmware did not finish with result=ok"
        );
    }
}
