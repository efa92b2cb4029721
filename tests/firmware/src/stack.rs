//! Stack measurement by painting: fill the unused stack with a pattern,
//! run something, then find the lowest word that no longer holds it.
//!
//! cortex-m-rt puts the stack at the top of RAM, growing down toward the
//! end of the statics (`__sheap`, where a heap would start; this firmware
//! has none).

/// A word that rendering code is unlikely to leave on the stack.
const PAINT: u32 = 0x5EED_F00D;

unsafe extern "C" {
    /// The start of RAM (cortex-m-rt's `ORIGIN(RAM)`): 0x2000_0000 on the
    /// mps2-an386 and the microbit, 0x3800_0000 on the mps2-an505.
    static _ram_start: u32;
    /// End of `.data`, `.bss` and `.uninit`: the lowest address the stack
    /// may grow to.
    static __sheap: u32;
    /// The initial stack pointer: the top of RAM.
    static _stack_start: u32;
}

fn bottom() -> *mut u32 {
    (&raw const __sheap).cast_mut()
}

fn top() -> usize {
    (&raw const _stack_start) as usize
}

/// The stack pointer of the caller, give or take this function's frame.
#[inline(always)]
fn sp() -> usize {
    cortex_m::register::msp::read() as usize
}

/// Paints every word from the end of the statics up to a little below the
/// current stack pointer.
#[inline(never)]
pub fn paint() {
    paint_below(sp() - 64);
}

fn paint_below(limit: usize) {
    let mut p = bottom();
    while (p as usize) < limit {
        // SAFETY: [__sheap, limit) lies below the live stack and above the
        // statics: memory that nothing else uses (there is no heap).
        unsafe { p.write_volatile(PAINT) };
        p = p.wrapping_add(1);
    }
}

/// The lowest address that no longer holds the paint.
fn lowest_touched() -> usize {
    let mut p = bottom();
    // SAFETY: reads words of RAM between the statics and the stack.
    while (p as usize) < top() && unsafe { p.read_volatile() } == PAINT {
        p = p.wrapping_add(1);
    }
    p as usize
}

/// Bytes of stack used since `paint` (by everything, startup included):
/// from the top of RAM to the lowest word that was written.
pub fn high_water() -> usize {
    top() - lowest_touched()
}

/// Whether the stack grew down to the statics since `paint` (the lowest
/// painted word was written).
pub fn overflowed() -> bool {
    lowest_touched() <= bottom() as usize
}

/// Bytes of RAM taken by statics (`.data`, `.bss`, `.uninit`).
pub fn statics() -> usize {
    bottom() as usize - (&raw const _ram_start) as usize
}

/// Bytes of stack that `f` uses below its caller's stack pointer.
///
/// The paint is renewed for the call, so the whole run's high-water mark
/// stays valid only if `f` runs shallower than the deepest point before;
/// call [`high_water`] first where that matters.
#[inline(never)]
pub fn used_by(f: impl FnOnce()) -> usize {
    let before = lowest_touched();
    let here = sp();
    paint_below(here - 16);
    run(f);
    let lowest = lowest_touched();
    // Put back what the earlier, deeper calls had left, so `high_water`
    // still reports the deepest point of the run.
    let deepest = before.min(lowest);
    // SAFETY: below `deepest` the paint is intact; one word at `deepest`
    // marks it as used.
    if deepest < lowest {
        unsafe { (deepest as *mut u32).write_volatile(!PAINT) };
    }
    here - lowest
}

#[inline(never)]
fn run(f: impl FnOnce()) {
    f();
}
