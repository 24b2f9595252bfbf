//! Stack high-water mark by painting.
//!
//! At boot every word of free RAM below the stack pointer — from the end of the statics
//! (`__sheap`, there is no heap) up to the current stack pointer — is written with a pattern.
//! At the end, the lowest word that no longer holds the pattern is the deepest the stack ever
//! went. This measures what the code really used on this run, including the plant and the
//! semihosting formatting, with no instrumentation in the measured code.
#![allow(unsafe_code)] // Raw memory access is the point of this module; each use says why it is sound.

use core::ptr;

/// The paint: an odd pattern that no stack frame is likely to hold by chance.
const PAINT: u32 = 0x5EED_C0DE;

unsafe extern "C" {
    /// End of `.bss`/`.uninit`, 4-aligned (cortex-m-rt's `link.x`); nothing lives above it
    /// except the stack, since the firmware has no heap.
    static __sheap: u32;
    /// Initial stack pointer: the top of RAM (cortex-m-rt's `link.x`).
    static _stack_start: u32;
}

fn bottom() -> usize {
    // Only the address of the linker symbol is taken; the symbol itself is never read.
    (&raw const __sheap) as usize
}

fn top() -> usize {
    (&raw const _stack_start) as usize
}

/// Paints the free RAM below the current stack pointer; returns the number of bytes painted.
pub fn paint() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let (start, end) = (bottom(), sp & !3);
    let mut p = start;
    while p < end {
        // SAFETY: `p` is 4-aligned (`__sheap` is aligned by `link.x`, and it steps by 4) and in
        // `[__sheap, sp)`: RAM that holds no Rust object. Statics end at `__sheap`, there is no
        // heap, and the stack only occupies `[sp, _stack_start)`; the Arm ABI has no red zone
        // below `sp`, and no interrupt is enabled that could push a frame there meanwhile.
        unsafe { ptr::write_volatile(p as *mut u32, PAINT) };
        p += 4;
    }
    end.saturating_sub(start)
}

/// Bytes of stack used at the deepest point since [`paint`], measured from the top of RAM.
///
/// Saturates at the painted region: if the stack went below `__sheap` the statics were
/// overwritten, and the run cannot be trusted anyway.
pub fn high_water_mark() -> usize {
    let sp = cortex_m::register::msp::read() as usize;
    let (start, end) = (bottom(), sp & !3);
    let mut p = start;
    while p < end {
        // SAFETY: as in `paint`: `p` is 4-aligned and in `[__sheap, sp)`, memory below the
        // current stack pointer, which no live object occupies (the frames that used it have
        // returned). Reading it volatile observes whatever was left there.
        let word = unsafe { ptr::read_volatile(p as *const u32) };
        if word != PAINT {
            break;
        }
        p += 4;
    }
    top() - p
}
