//! The interrupt part of the vector table, sized for QEMU's mps2-an386: 32 external
//! interrupts instead of cortex-m-rt's generic 240.
//!
//! Without its `device` feature cortex-m-rt fills the table with 240 entries pointing to
//! `DefaultHandler`, 960 bytes of flash, an eighth of the controller image's budget. With the
//! feature on (Cargo.toml) the application supplies `__INTERRUPTS`; the mps2-an386's NVIC has
//! 32 external interrupts, so 32 entries (128 bytes) cover every interrupt the chip can raise.
//! Neither image enables any: they all go to `DefaultHandler` (cortex-m-rt's, or the image's
//! own `#[exception] DefaultHandler`). `device.x`, which cortex-m-rt's `link.x` includes in this
//! mode, is empty: there are no named handlers to alias.

/// One entry: the address of a handler.
#[derive(Clone, Copy)]
#[repr(transparent)]
pub struct Vector(unsafe extern "C" fn());

// Declaring the symbol is `unsafe` only because calling it would be; it is never called here.
#[allow(unsafe_code)]
unsafe extern "C" {
    /// cortex-m-rt's catch-all handler (the image's `#[exception] fn DefaultHandler`, or
    /// cortex-m-rt's default loop).
    fn DefaultHandler();
}

/// The mps2-an386's 32 external interrupts, all to `DefaultHandler`.
// `no_mangle` and the section are what cortex-m-rt's `link.x` looks for; the items are plain
// data (a table of function addresses), nothing is called through them from Rust.
#[allow(unsafe_code)]
#[unsafe(link_section = ".vector_table.interrupts")]
#[unsafe(no_mangle)]
#[used]
pub static __INTERRUPTS: [Vector; 32] = [Vector(DefaultHandler); 32];
