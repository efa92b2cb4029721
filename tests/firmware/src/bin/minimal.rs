//! The smallest useful spherecast firmware: one 240 x 240 frame of the
//! report's fig 8 in colour (`scenes::minimal`), streamed row by row as
//! RGB565 display words (a 480-byte row) to a colour display (here a
//! stand-in that checksums them), then exit.
//!
//! It measures two floors: the `.text` that linking the kernel costs a
//! program (run.sh --measure prints it; the target is 32 KiB on the M4F),
//! and the RAM a program with room for 16 spheres needs (it prints its
//! stack high-water mark; the micro:bit has 16 KiB). So it carries no
//! `core::fmt`: checksums and numbers are written as text by hand
//! (`semihost`), and the panic handler prints nothing. (A formatting panic
//! handler alone links `f32` formatting through core's panic messages.)
//!
//! `Kernel::Auto`: on these MCUs the binned kernel, one ray at a time
//! through the bins, because the SIMD kernel's `f32x8` is eight lanes in
//! memory here (tests/firmware/README.md, "The binned kernel" and "Size").
//!
//! Prints the fingerprint of its sources (`build source=...`) and
//! `minimal fnv=0x........ stack=N`, which the host test compares
//! with its own render (and, on the micro:bit, checks
//! that `N` leaves at least 4 KiB of its RAM).
#![no_std]
#![no_main]

use core::panic::PanicInfo;

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use spherecast_core::{Encoding, Frame, HitMode, Kernel};
use spherecast_firmware::scenes::{self, Fnv1a};
use spherecast_firmware::{semihost, stack};

/// The row width; the report's 200 x 200 figure is re-framed for it.
const SIDE: u32 = 240;

#[entry]
fn main() -> ! {
    stack::paint();
    let Some(scene) = scenes::minimal() else {
        fail()
    };
    let Ok(frame) = Frame::new(&scene, HitMode::Far) else {
        fail()
    };

    // The only pixel memory: one row of RGB565 display words.
    let mut row = [0u16; SIDE as usize];
    let mut sum = Fnv1a::new();
    for j in 0..frame.height() {
        // The board's fastest kernel: the binned one on these MCUs.
        if frame
            .render_row_rgb565(Kernel::Auto, j, Encoding::Linear, &mut row)
            .is_err()
        {
            fail();
        }
        send_to_display(&row, &mut sum);
    }
    let (stack, from) = semihost::decimal(stack::high_water() as u32);
    semihost::print(&[
        // Which sources it was built from, for the host test's check.
        b"build source=",
        env!("SPHERECAST_SOURCE_HASH").as_bytes(),
        b"\n",
        b"minimal fnv=",
        &semihost::hex(sum.0),
        b" stack=",
        &stack[from..],
        b"\n",
    ]);
    debug::exit(debug::EXIT_SUCCESS);
    loop {
        cortex_m::asm::wfi();
    }
}

fn fail() -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

/// Stands in for a display driver's "write this row" call.
#[inline(never)]
fn send_to_display(pixels: &[u16], sum: &mut Fnv1a) {
    sum.add_u16(pixels);
}

/// A panic exits with a failure and prints nothing: formatting its message
/// would link `core::fmt`, float formatting included.
#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    fail()
}
