//! The smallest useful spherecast firmware, and the README's example: one
//! 240 x 240 frame of the report's fig 8, streamed row by row to a display
//! (here a stand-in that adds the pixels up), then exit.
//!
//! Its `.text` is what linking the kernel costs a program; run.sh reports
//! it and runs it on both boards.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hprintln};
use panic_semihosting as _;
use spherecast_core::{Frame, HitMode, Kernel, figure};

#[entry]
fn main() -> ! {
    // Room for 4 spheres, stored inline; the report's 200 x 200 figure
    // re-framed for a 240 x 240 display.
    let Some(mut scene) = figure::<4>(8) else {
        fail()
    };
    scene.camera.focal_length *= 240.0 / 200.0;
    scene.camera.width = 240;
    scene.camera.height = 240;
    // Errors are handled without formatting them: printing an `f64`
    // would add 10 KiB of `core::fmt` to the program.
    let Ok(frame) = Frame::new(&scene, HitMode::Far) else {
        fail()
    };

    // The only pixel memory: one row.
    let mut row = [0u8; 240];
    let mut sum = 0u32;
    for j in 0..frame.height() {
        if frame.render_row_u8(Kernel::Simd, j, &mut row).is_err() {
            fail();
        }
        sum = send_to_display(j, &row, sum);
    }
    hprintln!("minimal sum={}", sum);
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
fn send_to_display(_row: u32, pixels: &[u8], sum: u32) -> u32 {
    pixels
        .iter()
        .fold(sum, |s, &p| s.wrapping_add(u32::from(p)))
}
