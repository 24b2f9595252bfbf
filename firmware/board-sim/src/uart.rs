//! The mps2-an386's CMSDK APB UART0 (0x4000_4000) as the link's byte stream.
//!
//! QEMU connects UART0 to its first `-serial` backend (`-serial tcp:127.0.0.1:PORT,server=on`
//! for the board link). Registers (Arm CMSDK APB UART, as QEMU models it): `DATA` (0x00),
//! `STATE` (0x04: bit 0 TX full, bit 1 RX full), `CTRL` (0x08: TX/RX enable and their
//! interrupts), `INTSTATUS`/`INTCLEAR` (0x0C), `BAUDDIV` (0x10, at least 16). QEMU passes the
//! baud rate to the backend and does not pace the line by it; the receive register holds one
//! byte, and QEMU hands over the next only when it has been read, so nothing overruns.
//!
//! The receive and transmit interrupts (IRQ 0 and 1) only wake the core from `wfi`; the main
//! loop moves the bytes ([`Uart::read`], [`Uart::write`]). [`Uart::acknowledge`] clears them.

use twinworm_link::board::Port;

const BASE: usize = 0x4000_4000;
const DATA: usize = BASE;
const STATE: usize = BASE + 0x04;
const CTRL: usize = BASE + 0x08;
const INTCLEAR: usize = BASE + 0x0C;
const BAUDDIV: usize = BASE + 0x10;

const TX_FULL: u32 = 1;
const RX_FULL: u32 = 1 << 1;
const TX_EN: u32 = 1;
const RX_EN: u32 = 1 << 1;
const TX_INTEN: u32 = 1 << 2;
const RX_INTEN: u32 = 1 << 3;

/// The UART0 interrupts: receive, then transmit.
pub const IRQS: [i16; 2] = [0, 1];

/// Reads a UART0 register.
#[inline(always)]
fn read(register: usize) -> u32 {
    // SAFETY: `register` is one of the five UART0 registers above, word-aligned device
    // registers of the mps2-an386 that exist for the whole run; a volatile read of one has no
    // effect on any Rust object (it may pop the receive register, which only this module reads).
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::read_volatile(register as *const u32)
    }
}

/// Writes a UART0 register.
#[inline(always)]
fn write(register: usize, value: u32) {
    // SAFETY: as in `read`: a device register, not memory any Rust object lives in; only this
    // module writes the UART.
    #[allow(unsafe_code)]
    unsafe {
        core::ptr::write_volatile(register as *mut u32, value);
    }
}

/// UART0, enabled, its interrupts on.
pub struct Uart(());

impl Uart {
    /// Sets UART0 up for `baud` on the 25 MHz peripheral clock (QEMU requires a divider of at
    /// least 16: 921 600 baud gives 27) and enables it with both interrupts.
    pub fn init(baud: u32) -> Self {
        let divider = (25_000_000 / baud.max(1)).max(16);
        write(BAUDDIV, divider);
        write(CTRL, TX_EN | RX_EN | TX_INTEN | RX_INTEN);
        Self(())
    }

    /// Clears UART0's pending interrupts (from the interrupt handler).
    pub fn acknowledge() {
        write(INTCLEAR, 0xF);
    }
}

impl Port for Uart {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        let mut n = 0;
        for slot in buf.iter_mut() {
            if read(STATE) & RX_FULL == 0 {
                break;
            }
            *slot = read(DATA) as u8;
            n += 1;
        }
        n
    }

    fn write(&mut self, bytes: &[u8]) -> usize {
        let mut n = 0;
        for &b in bytes {
            if read(STATE) & TX_FULL != 0 {
                break;
            }
            write(DATA, u32::from(b));
            n += 1;
        }
        n
    }
}
