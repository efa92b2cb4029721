//! The kernel's x86-64 code holds no legacy-SSE instructions.
//!
//! The host builds for x86-64-v3, where the compiler writes every SSE
//! operation in its VEX (AVX) encoding. Inline assembly is not rewritten:
//! `libm`'s x86 `sqrt` and `sqrtf` and `wide`'s integer shuffles are
//! written as `sqrtsd` and `pshufd`. Between AVX instructions one of those
//! stalled a Zen 3 machine for most of a frame (`benches/README.md`, "A
//! square root in the AVX encoding"), so `spherecast-core` takes its square
//! roots and reductions elsewhere. This test disassembles the CLI and
//! lists any instruction of the core's (or `wide`'s) functions that
//! touches an `xmm` register without the VEX `v` prefix.

// Only where the build uses AVX (x86-64-v3, as `.cargo/config.toml` sets):
// an SSE-only build is all legacy encoding, and has no AVX state to stall.
#![cfg(all(target_arch = "x86_64", target_feature = "avx"))]

use std::process::Command;

#[test]
fn kernel_code_is_vex_encoded() {
    let exe = env!("CARGO_BIN_EXE_spherecast");
    let out = Command::new("objdump")
        .args(["-d", "--no-show-raw-insn", exe])
        .output()
        .expect("objdump (binutils) runs: the check needs a disassembler");
    assert!(out.status.success(), "objdump -d {exe} failed");
    let text = String::from_utf8_lossy(&out.stdout);
    let mut function = "";
    let mut checked = 0usize;
    let mut legacy = Vec::new();
    for line in text.lines() {
        // `0000000000123abc <symbol>:` starts a function.
        if let Some(name) = line.strip_suffix(">:").and_then(|l| l.split_once(" <")) {
            function = name.1;
            continue;
        }
        // Mangled names: `..15spherecast_core..`, and `wide`'s own
        // functions `_ZN4wide..` or its impls `..$LT$wide..simd..`.
        if !(function.contains("spherecast_core")
            || function.contains("4wide")
            || function.contains("wide.."))
        {
            continue;
        }
        // `  123abc:\tmnemonic operands`
        let Some((_, insn)) = line.split_once(":\t") else {
            continue;
        };
        checked += 1;
        let mnemonic = insn.split_whitespace().next().unwrap_or("");
        if insn.contains("%xmm") && !mnemonic.starts_with('v') {
            legacy.push(format!("{function}: {insn}"));
        }
    }
    // A disassembly that found none of the core's code would pass
    // vacuously.
    assert!(
        checked > 10_000,
        "only {checked} instructions of the core and wide found in {exe}"
    );
    assert!(
        legacy.is_empty(),
        "{} legacy-SSE instructions in the kernel's code, e.g.\n{}",
        legacy.len(),
        legacy[..legacy.len().min(10)].join("\n")
    );
}
