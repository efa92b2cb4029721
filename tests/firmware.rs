//! The firmware's renders (Cortex-M4F, Cortex-M33 and Cortex-M0 under
//! QEMU) against the host's: the same scenes
//! (`tests/firmware/src/scenes.rs`, compiled here too), the same checksums.
//!
//! `bash tests/firmware/run.sh` runs the firmware, writes what it printed
//! to `tests/firmware/target/output/<machine>.txt` (and
//! `<machine>-minimal.txt`) and then runs these tests with
//! `--include-ignored`. They are `#[ignore]`d otherwise: a plain
//! `cargo test` has no board output, and a comparison that passes without
//! comparing anything would be a lie. Run with `--include-ignored` but
//! without the output, each fails and says how to produce it.
//!
//! Output of another build is rejected: the firmware prints the
//! fingerprint of the sources it was built from (`build source=...`,
//! baked in by its `build.rs`), and each test computes the fingerprint of
//! the sources it sees, with the same code (`source_hash.rs`).
//!
//! - Scalar kernel: the firmware's checksums must equal the host's, both
//!   of the 8-bit pixels and of the bits of the `f32` brightness. Both use
//!   `libm` (or an IEEE square root) and no fused multiply-adds, so the
//!   renders are bit-identical.
//! - SIMD kernel: the firmware lists every pixel where its SIMD render
//!   differs from its scalar one (with the values). Since the scalar images
//!   are identical, the test rebuilds the firmware's SIMD image, checks it
//!   against the firmware's SIMD checksum, and compares it with the host's
//!   SIMD image pixel by pixel: at most 1 level apart (MODEL.md's contract
//!   between kernels); the measured difference is printed. Its `f32`
//!   checksum is compared with the host's and the result printed, not
//!   asserted: the kernels' contract allows the SIMD kernel to round
//!   differently per architecture (say, a fused multiply-add on x86-64),
//!   within the 8-bit tolerance checked above.
//! - The minimal program's checksum of its 16-bit rows must equal the
//!   host's.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use spherecast_core::{Encoding, Frame, HitMode, Kernel};

#[path = "firmware/src/scenes.rs"]
mod scenes;
#[path = "firmware/src/source_hash.rs"]
mod source_hash;

use scenes::{Fnv1a, SIDE};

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

/// The f32 brightness of the case rendered on the host row by row, as the
/// firmware does, as its checksum.
fn render_f32(case: &scenes::Case, kernel: Kernel) -> u32 {
    let frame = Frame::new(&case.scene, case.hit).expect("the firmware's scenes are valid");
    let mut row = vec![0f32; SIDE as usize];
    let mut sum = Fnv1a::new();
    for j in 0..SIDE {
        frame
            .render_row(kernel, j, &mut row)
            .expect("a row of the image");
        sum.add_f32(&row);
    }
    sum.0
}

/// Where run.sh writes; `SPHERECAST_FIRMWARE_OUTPUT` points elsewhere.
fn output_dir() -> PathBuf {
    std::env::var_os("SPHERECAST_FIRMWARE_OUTPUT")
        .map(PathBuf::from)
        .unwrap_or_else(|| {
            PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/firmware/target/output")
        })
}

/// What `machine` printed, which must come from a firmware built from the
/// sources here; panics with what to do otherwise.
fn board_output(machine: &str, file: &str) -> Output {
    let dir = output_dir();
    let output = Output::read(&dir, file).unwrap_or_else(|| {
        panic!(
            "no firmware output {}/{file}.txt for {machine}: run `bash tests/firmware/run.sh` \
             (needs qemu-system-arm and the rustup targets; see tests/firmware/README.md)",
            dir.display()
        )
    });
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let here = source_hash::source_hash(root).expect("hash the core's sources");
    let built = output
        .lines
        .iter()
        .find(|(first, _)| first == "build")
        .and_then(|(_, f)| f.get("source").cloned());
    assert_eq!(
        built.as_deref(),
        Some(here.as_str()),
        "{machine}: {file}.txt comes from a firmware built from other sources \
         (its fingerprint {built:?}, the sources here {here}): stale output; \
         run `bash tests/firmware/run.sh` again"
    );
    output
}

/// The comparisons for one board.
fn compare(machine: &str) {
    let output = board_output(machine, machine);
    for case in (0..scenes::NAMES.len()).filter_map(scenes::case) {
        let scalar = render(&case, Kernel::Scalar);
        let simd = render(&case, Kernel::Simd);
        let name = case.name;

        let line = output.render(name, Kernel::Scalar);
        assert_eq!(
            line["fnv"],
            hex(fnv(&scalar)),
            "{machine} {name} scalar: firmware checksum {}, host {}",
            line["fnv"],
            hex(fnv(&scalar))
        );
        let host_f32 = hex(render_f32(&case, Kernel::Scalar));
        assert_eq!(
            line["f32"], host_f32,
            "{machine} {name} scalar: firmware f32 checksum {}, host {host_f32}: \
             the brightness differs although the 8-bit pixels may not",
            line["f32"]
        );
        let scalar_f32 = line["f32"].clone();

        // The binned kernel rounds as the reference does: the same bits.
        let line = output.render(name, Kernel::Binned);
        assert_eq!(
            (line["fnv"].as_str(), line["f32"].as_str()),
            (hex(fnv(&scalar)).as_str(), host_f32.as_str()),
            "{machine} {name} binned: firmware checksums (8-bit, f32) against the host's scalar ones"
        );
        assert_eq!(
            line["differ"], "0",
            "{machine} {name}: binned pixels differ from scalar"
        );

        // The firmware's SIMD image, rebuilt from its scalar image (the
        // host's, as just checked) and its list of differing pixels.
        let line = output.render(name, Kernel::Simd);
        let listed = output.diffs(name);
        assert_eq!(
            line["differ"].parse::<usize>().expect("a count"),
            listed.len(),
            "{machine} {name}: the firmware did not list every differing pixel"
        );
        let mut theirs = scalar.clone();
        for &(x, y, value) in &listed {
            theirs[y * SIDE as usize + x] = value;
        }
        assert_eq!(
            line["fnv"],
            hex(fnv(&theirs)),
            "{machine} {name}: rebuilt SIMD image does not match its checksum"
        );
        let apart: Vec<u8> = theirs
            .iter()
            .zip(&simd)
            .map(|(a, b)| a.abs_diff(*b))
            .collect();
        let differ = apart.iter().filter(|&&d| d != 0).count();
        let worst = apart.iter().copied().max().unwrap_or(0);
        let host_simd_f32 = hex(render_f32(&case, Kernel::Simd));
        eprintln!(
            "{machine} {name}: scalar and binned bit-identical (8-bit and f32); simd {} ({differ} pixels \
             differ from the host's, by at most {worst}); simd f32 {}",
            if differ == 0 {
                "bit-identical"
            } else {
                "within tolerance"
            },
            simd_f32(&line["f32"], &host_simd_f32, &scalar_f32),
        );
        assert!(
            worst <= 1,
            "{machine} {name}: SIMD pixels {worst} levels apart from the host's"
        );

        // embedded-graphics delivered the same pixels, in whole rows.
        for kernel in Kernel::ALL {
            let image = if kernel == Kernel::Simd {
                &theirs
            } else {
                &scalar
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
                "{machine} {name} {}: no draw_frame line with {SIDE} calls and checksum {want}",
                kernel.name()
            );
        }
    }
    assert!(
        output.has_line(|first, _| first == "result=ok"),
        "{machine}: the firmware did not finish with result=ok"
    );
    compare_minimal(machine);
}

/// How the firmware's SIMD `f32` checksum relates to the host's and to the
/// firmware's scalar one, for the report. Not asserted: the SIMD kernel
/// may round differently per architecture (a fused multiply-add on x86-64,
/// none on the Cortex-M), within the 8-bit contract checked above.
fn simd_f32(firmware: &str, host: &str, firmware_scalar: &str) -> &'static str {
    match (firmware == host, firmware == firmware_scalar) {
        (true, true) => "equal to the host's and to the scalar kernel's",
        (true, false) => "equal to the host's",
        (false, true) => "equal to the scalar kernel's, not the host's SIMD",
        (false, false) => "differs from the host's and from the scalar kernel's",
    }
}

/// The minimal program (`src/bin/minimal.rs`): fig 8 in colour in the
/// `far` look, scalar kernel, RGB565 rows (linear encoding).
fn compare_minimal(machine: &str) {
    // Read whole again for its text; `board_output` checks its build.
    let file = format!("{machine}-minimal");
    board_output(machine, &file);
    let text = std::fs::read_to_string(output_dir().join(format!("{file}.txt")))
        .expect("board_output read it");
    let scene = scenes::minimal().expect("fig 8 exists");
    assert!(!scene.is_grey(), "the minimal program renders colour");
    let frame = Frame::new(&scene, HitMode::Far).expect("fig 8 is valid");
    let mut row = vec![0u16; SIDE as usize];
    let mut sum = Fnv1a::new();
    for j in 0..SIDE {
        frame
            .render_row_rgb565(Kernel::Scalar, j, Encoding::Linear, &mut row)
            .expect("a row");
        sum.add_u16(&row);
    }
    let want = format!("minimal fnv={}", hex(sum.0));
    let line = text
        .lines()
        .find(|l| l.starts_with(&want))
        .unwrap_or_else(|| {
            panic!("{machine} minimal: want a line starting `{want}`, got {text:?}")
        });
    // A 480-byte row and a Frame for 16 spheres must leave the micro:bit's
    // 16 KiB room for a display driver and an application: at least 4 KiB.
    let stack: usize = line
        .split_once("stack=")
        .and_then(|(_, n)| n.trim().parse().ok())
        .unwrap_or_else(|| panic!("{machine} minimal: no stack=N in {line:?}"));
    eprintln!(
        "{machine} minimal: checksum equal to the host's; stack high-water mark {stack} bytes"
    );
    if machine == "microbit" {
        assert!(
            stack <= 12 * 1024,
            "microbit minimal: stack high-water mark {stack} bytes leaves less than 4 KiB of its 16 KiB"
        );
    }
}

#[test]
#[ignore = "needs tests/firmware/run.sh output"]
fn m4f_mps2_an386_matches_the_host() {
    compare("mps2-an386");
}

#[test]
#[ignore = "needs tests/firmware/run.sh output"]
fn m33_mps2_an505_matches_the_host() {
    compare("mps2-an505");
}

#[test]
#[ignore = "needs tests/firmware/run.sh output"]
fn m0_microbit_matches_the_host() {
    compare("microbit");
}
