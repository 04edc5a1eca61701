//! Stack high-water mark by painting: at start-up every word between the end of the static data
//! (`_stack_end`, where cortex-m-rt ends `.bss`/`.uninit`) and a little below the current stack
//! pointer is filled with a pattern; at the end, the lowest word that no longer holds it is the
//! deepest the stack ever reached. RAM use = `.data` + `.bss` + this high-water mark.
#![allow(unsafe_code)]

use core::ptr;

const PAINT: u32 = 0xC0DE_57AC;
/// Words left unpainted below the stack pointer at painting time (the painter's own frame).
const GUARD_WORDS: usize = 16;

unsafe extern "C" {
    /// Lowest stack address: end of `.bss`/`.uninit` (cortex-m-rt's linker script).
    static _stack_end: u32;
    /// Initial stack pointer: top of RAM.
    static _stack_start: u32;
}

fn bounds() -> (usize, usize) {
    // Only the symbols' addresses are taken; they are never read as values.
    (
        (&raw const _stack_end) as usize,
        (&raw const _stack_start) as usize,
    )
}

/// Paints the unused stack. Call once, first thing in `main`.
pub fn paint() {
    let (bottom, _) = bounds();
    let sp = cortex_m::register::msp::read() as usize;
    let limit = sp.saturating_sub(GUARD_WORDS * 4);
    let mut addr = bottom;
    while addr + 4 <= limit {
        // SAFETY: [bottom, limit) lies between the end of the statics and below the live stack
        // frames (the stack grows down from `_stack_start` and is now above `limit`), so nothing
        // else uses these words; `bottom` is 4-aligned (asserted by cortex-m-rt's link.x).
        unsafe { ptr::write_volatile(addr as *mut u32, PAINT) };
        addr += 4;
    }
}

/// Stack bytes ever used (from the top of RAM down to the deepest overwritten word), and the
/// stack region's size. A high-water mark equal to the size means the stack reached `.bss`.
pub fn high_water_mark() -> (usize, usize) {
    let (bottom, top) = bounds();
    let mut addr = bottom;
    while addr + 4 <= top {
        // SAFETY: reading RAM words inside the stack region, 4-aligned.
        let w = unsafe { ptr::read_volatile(addr as *const u32) };
        if w != PAINT {
            break;
        }
        addr += 4;
    }
    (top - addr, top - bottom)
}
