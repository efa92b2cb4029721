//! Semihosting without `core::fmt`: the command line, raw bytes to the
//! host's stdout, and numbers as text by hand. `hprintln!` formats through
//! `core::fmt`, which costs kilobytes of code that the minimal firmware
//! must not carry; the check and bench programs may use either.

use cortex_m_semihosting::{hio, nr, syscall1};

/// The semihosting command line, in `buf`; empty if the host has none.
pub fn cmdline(buf: &mut [u8]) -> &str {
    // SYS_GET_CMDLINE takes a block {buffer, length} and writes the length
    // it used back into the block.
    let mut block = [buf.as_mut_ptr() as usize, buf.len()];
    // SAFETY: the block and the buffer it points to outlive the call, and
    // the host writes at most `buf.len()` bytes into the buffer.
    let status = unsafe { syscall1(nr::GET_CMDLINE, (&raw mut block) as usize) };
    // SAFETY: the host may have written the block; read it back as such.
    let len = unsafe { core::ptr::read_volatile(&raw const block[1]) };
    if status != 0 || len > buf.len() {
        return "";
    }
    core::str::from_utf8(&buf[..len]).unwrap_or("")
}

/// Writes `parts` to the host's stdout, one after the other. Output is
/// best effort: a host without a console loses it, the program goes on.
pub fn print(parts: &[&[u8]]) {
    if let Ok(mut out) = hio::hstdout() {
        for part in parts {
            let _ = out.write_all(part);
        }
    }
}

/// `value` as `0x` and 8 lower-case hex digits.
pub fn hex(value: u32) -> [u8; 10] {
    let mut text = *b"0x00000000";
    for (i, digit) in text[2..].iter_mut().enumerate() {
        let nibble = (value >> (28 - 4 * i)) & 0xf;
        *digit = b"0123456789abcdef"[nibble as usize];
    }
    text
}

/// `value` in decimal, in the returned buffer from the given index on.
pub fn decimal(mut value: u32) -> ([u8; 10], usize) {
    let mut text = [0u8; 10];
    let mut start = text.len();
    loop {
        start -= 1;
        text[start] = b'0' + (value % 10) as u8;
        value /= 10;
        if value == 0 {
            return (text, start);
        }
    }
}
