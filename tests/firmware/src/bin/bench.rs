//! The measured renders: `bench CASE KERNEL COLOUR FRAMES` renders scene
//! CASE (`scenes.rs`) with KERNEL FRAMES times, whole frames of rows, and
//! exits. `run.sh --measure` counts what runs between the two marker calls
//! with a QEMU TCG plugin (`plugin/cycles.c`).
//!
//! The figures must not move when unrelated code changes, so:
//! - this program holds nothing but the measured loop: the checks are
//!   another program (`src/main.rs`), so no edit there changes the code
//!   generated here (with LTO, another caller of a core function can change
//!   what gets inlined where: this is how an unrelated edit once moved
//!   fig 8 by 15%);
//! - the loop is three `#[inline(never)]` functions, [`measured`] (the
//!   frames), [`new_frame`] and [`rows`], in a link section of their own,
//!   called between [`spherecast_measure_start`] and
//!   [`spherecast_measure_stop`], whose addresses the plugin is given: the
//!   start-up, the argument parsing and the exit are not counted, so no
//!   frame-count subtraction is needed;
//! - the measured functions are the only callers of the row render, with the
//!   kernel and colour passed in as values.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use panic_semihosting as _;
use spherecast_core::{Encoding, Frame, Kernel};
use spherecast_firmware::scenes::{self, CAPACITY, Case, SIDE};
use spherecast_firmware::semihost;

/// The only pixel memory: one row of the display.
const ROW: usize = SIDE as usize;

/// The pixel format of the rows rendered.
#[derive(Clone, Copy, PartialEq)]
enum Colour {
    /// 8-bit grey, `Frame::render_row_u8`.
    Grey,
    /// RGB565 display words of the scene's colour twin (`scenes::tint`),
    /// `Frame::render_row_rgb565`, linear encoding
    /// (what a small colour display takes).
    Rgb565,
    /// No rows: `Frame::new` alone, the per-frame cost of a moving camera.
    Prepare,
}

impl Colour {
    const ALL: [(&'static str, Colour); 3] = [
        ("grey", Colour::Grey),
        ("rgb565", Colour::Rgb565),
        ("prepare", Colour::Prepare),
    ];
}

#[entry]
fn main() -> ! {
    let mut args = [0u8; 64];
    let ok = match parse(semihost::cmdline(&mut args)) {
        Some((case, kernel, colour, frames)) => {
            spherecast_measure_start();
            let ok = measured(&case, kernel, colour, frames);
            spherecast_measure_stop();
            ok
        }
        None => {
            semihost::print(&[
                b"usage: bench fig1|fig8|fig8-far|shadows scalar|binned|simd|auto grey|rgb565|prepare FRAMES\n",
            ]);
            false
        }
    };
    semihost::print(&[if ok {
        b"result=ok\n"
    } else {
        b"result=FAILED\n"
    }]);
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::bkpt();
    }
}

/// `argv[0]` is the program (QEMU passes the ELF path or the first `arg=`);
/// then `bench CASE KERNEL COLOUR FRAMES`.
fn parse(cmdline: &str) -> Option<(Case, Kernel, Colour, u32)> {
    let mut words = cmdline.split_ascii_whitespace().skip(1);
    if words.next()? != "bench" {
        return None;
    }
    let name = words.next()?;
    let mut case = scenes::case(scenes::NAMES.iter().position(|&n| n == name)?)?;
    let kernel_name = words.next()?;
    let kernel = Kernel::ALL
        .into_iter()
        .chain([Kernel::Auto])
        .find(|k| k.name() == kernel_name)?;
    let colour_name = words.next()?;
    let colour = Colour::ALL.iter().find(|(n, _)| *n == colour_name)?.1;
    if colour == Colour::Rgb565 {
        // The colour runs render the scene's colour twin.
        scenes::tint(&mut case.scene);
    }
    let frames = words.next()?.parse().ok()?;
    Some((case, kernel, colour, frames))
}

/// Where counting starts. Not inlined and not empty (an empty function's
/// call could be removed), and different from the stop marker so that the
/// two cannot be merged into one address.
#[inline(never)]
#[unsafe(no_mangle)]
pub extern "C" fn spherecast_measure_start() {
    // SAFETY: a no-op; it only gives the function a body.
    unsafe { core::arch::asm!("nop", options(nomem, nostack, preserves_flags)) };
}

/// Where counting stops; see [`spherecast_measure_start`].
#[inline(never)]
#[unsafe(no_mangle)]
pub extern "C" fn spherecast_measure_stop() {
    // SAFETY: a no-op; it only gives the function a body.
    unsafe { core::arch::asm!("nop", "nop", options(nomem, nostack, preserves_flags)) };
}

/// Renders `case` `frames` times with `kernel` in `colour`: what is
/// measured.
#[inline(never)]
#[unsafe(link_section = ".text.spherecast_measured")]
fn measured(case: &Case, kernel: Kernel, colour: Colour, frames: u32) -> bool {
    for _ in 0..frames {
        // A moving camera needs a new Frame every frame; count it.
        let Some(frame) = new_frame(case) else {
            return false;
        };
        if colour != Colour::Prepare && !rows(&frame, kernel, colour) {
            return false;
        }
        core::hint::black_box(&frame);
    }
    true
}

/// `Frame::new`, kept out of line: inlined into `measured`, its 9 KiB of
/// locals would stay on the stack under `rows` and the render, which
/// overflows the micro:bit's 16 KiB with the shadows scene.
#[inline(never)]
#[unsafe(link_section = ".text.spherecast_measured")]
fn new_frame(case: &Case) -> Option<Frame<CAPACITY>> {
    Frame::new(&case.scene, case.hit).ok()
}

/// The rows of one frame. A function of its own so that its row buffers
/// are not on the stack while `Frame::new` runs (the deepest call): on the
/// micro:bit's 16 KiB the two together overflow with the shadows scene.
#[inline(never)]
#[unsafe(link_section = ".text.spherecast_measured")]
fn rows(frame: &Frame<CAPACITY>, kernel: Kernel, colour: Colour) -> bool {
    let mut row = [0u8; ROW];
    let mut row565 = [0u16; ROW];
    for j in 0..frame.height() {
        let rendered = match colour {
            Colour::Grey => frame.render_row_u8(kernel, j, &mut row),
            Colour::Rgb565 => frame.render_row_rgb565(kernel, j, Encoding::Linear, &mut row565),
            Colour::Prepare => Ok(()),
        };
        if rendered.is_err() {
            return false;
        }
        // Where a driver would send the row to the display; only the
        // render is counted.
        core::hint::black_box(&mut row);
        core::hint::black_box(&mut row565);
    }
    true
}
