//! spherecast-core on a Cortex-M, under QEMU: renders the scenes of
//! `scenes.rs` at 240 x 240, one row at a time into a single row buffer
//! (as a display driver would), with both kernels, and prints what the
//! host test compares (`tests/firmware.rs`): per scene and kernel, the
//! FNV-1a checksum of the 8-bit pixels and of the bits of the `f32`
//! brightness rows; how many pixels the two kernels disagree on, and by
//! how much; the checksum of what an embedded-graphics display received
//! (which must equal the direct render's); the stack high-water mark of a
//! row render and of the whole run; the sizes of `Scene` and `Frame`; and
//! the fingerprint of the sources it was built from, so that the host test
//! can reject output of another build. Exits 0, or 1 on a failed check, a
//! panic or a fault.
//!
//! The measured renders are a program of their own (`src/bin/bench.rs`),
//! so that changes here cannot move the figures.
//!
//! No heap and no global allocator: any use of `alloc` fails to link.
#![no_std]
#![no_main]

mod display;

use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::{debug, hprintln};
use panic_semihosting as _;
use spherecast_core::{Encoding, Frame, Kernel, Scene, draw_frame};
use spherecast_firmware::scenes::{self, CAPACITY, Case, Fnv1a, NAMES, SIDE};
use spherecast_firmware::{semihost, stack};

use display::ChecksumDisplay;

/// The only pixel memory: one row of the display.
const ROW: usize = SIDE as usize;

/// Pixels where the kernels disagree that are listed one by one, per case.
const MAX_DIFFS: u32 = 100;

#[entry]
fn main() -> ! {
    // Everything below the current stack pointer is unused so far; paint
    // it once so that the whole run's high-water mark can be read at the
    // end.
    stack::paint();
    let mut args = [0u8; 64];
    // `argv[0]` is the program (QEMU passes the ELF path or the first
    // `arg=`); nothing may follow.
    let ok = if semihost::cmdline(&mut args)
        .split_ascii_whitespace()
        .nth(1)
        .is_none()
    {
        check()
    } else {
        hprintln!("usage: no arguments (the measured renders are the bench program)");
        false
    };
    if ok {
        hprintln!("result=ok");
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        hprintln!("result=FAILED");
        debug::exit(debug::EXIT_FAILURE);
    }
    loop {
        cortex_m::asm::bkpt();
    }
}

/// A fault (a bad memory access, an undefined instruction...) fails the run
/// instead of hanging it.
#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    hprintln!("HardFault at pc={:#010x}", frame.pc());
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::bkpt();
    }
}

/// Stack high-water marks of the calls measured, over all cases.
#[derive(Default)]
struct Stacks {
    row: usize,
    frame_new: usize,
}

/// The check mode; prints its findings and says whether all checks passed.
fn check() -> bool {
    // First, so that output cut short still says which build it came from.
    hprintln!("build source={}", env!("SPHERECAST_SOURCE_HASH"));
    let mut ok = true;
    let mut stacks = Stacks::default();
    for index in 0..NAMES.len() {
        match check_case(index, &mut stacks) {
            Some(good) => ok &= good,
            None => return false,
        }
    }
    hprintln!(
        "memory row_buffer={} row_render_stack={} frame_new_stack={} stack_high_water={} ram_static={}",
        ROW,
        stacks.row,
        stacks.frame_new,
        stack::high_water(),
        stack::statics()
    );
    // The stack grows down into the statics without a fault; the paint
    // shows it. (Nothing of the firmware's lies there: 8 bytes of statics.)
    if stack::overflowed() {
        hprintln!("stack overflow: the paint is gone down to the statics");
        ok = false;
    }
    hprintln!(
        "memory scene={} frame={} scene_per_sphere={} frame_per_sphere={}",
        core::mem::size_of::<Scene<CAPACITY>>(),
        core::mem::size_of::<Frame<CAPACITY>>(),
        core::mem::size_of::<Scene<2>>() - core::mem::size_of::<Scene<1>>(),
        core::mem::size_of::<Frame<2>>() - core::mem::size_of::<Frame<1>>(),
    );
    hprintln!(
        "memory scene1={} frame1={} scene32={} frame32={}",
        core::mem::size_of::<Scene<1>>(),
        core::mem::size_of::<Frame<1>>(),
        core::mem::size_of::<Scene<32>>(),
        core::mem::size_of::<Frame<32>>(),
    );
    ok
}

/// One case: its `Frame`, then the comparisons. `Frame::new` is the
/// deepest call of the run, so it runs here, where none of the row buffers
/// of `compare` and `draw` is on the stack: on the micro:bit's 16 KiB the
/// two together would not fit. `None` when something could not render.
#[inline(never)]
fn check_case(index: usize, stacks: &mut Stacks) -> Option<bool> {
    let case = scenes::case(index)?;
    let frame = match Frame::new(&case.scene, case.hit) {
        Ok(frame) => frame,
        Err(e) => {
            hprintln!("case={} error={}", case.name, e);
            return None;
        }
    };
    stacks.frame_new = stacks.frame_new.max(stack::used_by(|| {
        let _ = core::hint::black_box(Frame::new(&case.scene, case.hit));
    }));
    let (scalar, binned, simd, mut ok) = compare(&case, &frame, stacks)?;
    // The same frame through embedded-graphics must arrive unchanged.
    for (kernel, want) in [
        (Kernel::Scalar, scalar),
        (Kernel::Binned, binned),
        (Kernel::Simd, simd),
    ] {
        ok &= draw(&case, &frame, kernel, want);
    }
    Some(ok)
}

/// Renders `frame` with the three kernels, row by row, as 8-bit pixels
/// and as `f32` brightness; prints the checksums and every pixel where the
/// SIMD kernel differs from the scalar one. Returns the three 8-bit
/// checksums (scalar, binned, SIMD) and whether the kernels kept their
/// contract (the binned kernel is the scalar one's bit for bit).
#[inline(never)]
fn compare(
    case: &Case,
    frame: &Frame<CAPACITY>,
    stacks: &mut Stacks,
) -> Option<(Fnv1a, Fnv1a, Fnv1a, bool)> {
    let (mut scalar, mut binned, mut simd) = (Fnv1a::new(), Fnv1a::new(), Fnv1a::new());
    let (mut scalar_f32, mut binned_f32, mut simd_f32) = (Fnv1a::new(), Fnv1a::new(), Fnv1a::new());
    let mut binned_differ = 0u32;
    // One row of linear brightness, reused for both kernels.
    let mut linear = [0f32; ROW];
    let (mut differ, mut worst) = (0u32, 0u8);
    let mut a = [0u8; ROW];
    let mut b = [0u8; ROW];
    for j in 0..frame.height() {
        let rendered = frame.render_row_u8(Kernel::Scalar, j, &mut a).is_ok()
            && frame.render_row_u8(Kernel::Simd, j, &mut b).is_ok();
        if !rendered {
            hprintln!("case={} row={} render failed", case.name, j);
            return None;
        }
        scalar.add(&a);
        simd.add(&b);
        // The unrounded brightness, which toning to 8 bits would hide.
        for (kernel, sum) in [
            (Kernel::Scalar, &mut scalar_f32),
            (Kernel::Binned, &mut binned_f32),
            (Kernel::Simd, &mut simd_f32),
        ] {
            if frame.render_row(kernel, j, &mut linear).is_err() {
                hprintln!("case={} row={} render failed", case.name, j);
                return None;
            }
            sum.add_f32(&linear);
        }
        for (i, (&x, &y)) in a.iter().zip(&b).enumerate() {
            let d = x.abs_diff(y);
            if d != 0 && differ < MAX_DIFFS {
                // Enough for the host to rebuild this SIMD image from
                // the scalar one, which it reproduces bit for bit.
                hprintln!(
                    "diff case={} x={} y={} scalar={} simd={}",
                    case.name,
                    i,
                    j,
                    x,
                    y
                );
            }
            differ += u32::from(d != 0);
            worst = worst.max(d);
        }
        // The binned kernel, into the SIMD row's buffer (the micro:bit's
        // stack has no room for a third).
        if frame.render_row_u8(Kernel::Binned, j, &mut b).is_err() {
            hprintln!("case={} row={} render failed", case.name, j);
            return None;
        }
        binned.add(&b);
        binned_differ += a.iter().zip(&b).filter(|(x, y)| x != y).count() as u32;
    }
    hprintln!(
        "case={} kernel=scalar fnv={:#010x} f32={:#010x}",
        case.name,
        scalar.0,
        scalar_f32.0
    );
    hprintln!(
        "case={} kernel=binned fnv={:#010x} f32={:#010x} differ={}",
        case.name,
        binned.0,
        binned_f32.0,
        binned_differ
    );
    hprintln!(
        "case={} kernel=simd fnv={:#010x} f32={:#010x} differ={} worst={}",
        case.name,
        simd.0,
        simd_f32.0,
        differ,
        worst
    );
    // MODEL.md's contract between the kernels: at most one level apart;
    // the binned kernel rounds as the reference does.
    let ok = worst <= 1 && binned_differ == 0 && binned_f32.0 == scalar_f32.0;
    if !ok {
        hprintln!(
            "case={} kernels differ: simd by {} levels, binned in {} pixels",
            case.name,
            worst,
            binned_differ
        );
    }
    for kernel in Kernel::ALL {
        stacks.row = stacks.row.max(stack::used_by(|| {
            let _ = frame.render_row_u8(kernel, SIDE / 2, &mut a);
        }));
    }
    Some((scalar, binned, simd, ok))
}

/// Draws `frame` with `kernel` through `draw_frame` into a checksumming
/// display and says whether it received the 8-bit render (checksum
/// `want`) in whole rows. `draw_frame` sends RGB888, which for these grey
/// scenes (linear encoding) must be the 8-bit pixels in all three channels.
#[inline(never)]
fn draw(case: &Case, frame: &Frame<CAPACITY>, kernel: Kernel, want: Fnv1a) -> bool {
    let mut rgb_row = [[0u8; 3]; ROW];
    let mut display = ChecksumDisplay::new(SIDE, SIDE);
    let drawn = draw_frame(
        frame,
        kernel,
        Encoding::Linear,
        embedded_graphics_core::geometry::Point::zero(),
        &mut rgb_row,
        &mut display,
    );
    let good = drawn.is_ok() && display.is_complete() && display.checksum() == want.0;
    hprintln!(
        "case={} kernel={} draw fnv={:#010x} calls={} {}",
        case.name,
        kernel.name(),
        display.checksum(),
        display.calls(),
        if good { "same" } else { "DIFFERENT" }
    );
    good
}
