//! twinworm's board link on an emulated Cortex-M4F: what a real board runs, with the
//! simulated table standing in for the encoder and the amplifier.
//!
//! - the **control half** of `twinworm_link::board` runs in SysTick's interrupt at 1 kHz of
//!   QEMU's virtual time (`scripts/board-sim` starts QEMU with `-icount shift=0,sleep=on`:
//!   1 ns per instruction while the core works, the host's clock while it sleeps, so the
//!   board slows down rather than bursting through missed periods when QEMU is starved);
//! - the **link half** runs in the main loop over UART0 (QEMU's first `-serial`, a TCP
//!   socket), and sleeps (`wfi`) whenever it has nothing to do: the UART's interrupts and
//!   SysTick wake it;
//! - the hardware is `twinworm_link::board::sim::SimTable` (the rigid wheel at start; the
//!   host selects the compliant drive or places a fresh table with a simulator command);
//! - the settings live in 32 KiB of RAM-backed flash (two 16 KiB pages, as two of an
//!   STM32F4's sectors) through the same record store a real board uses: saved settings
//!   survive until QEMU exits.
//!
//! It prints one line on the semihosting console at start, then serves the link until QEMU is
//! stopped. A panic or a HardFault prints and exits with status 1.
#![no_std]
#![no_main]

use core::cell::Cell;
use cortex_m::interrupt::{self as irq, Mutex};
use cortex_m_rt::{ExceptionFrame, entry, exception};
use twinworm_board_sim::uart::{self, Uart};
use twinworm_firmware::{
    console::{Line, fail},
    ticks,
};
use twinworm_link::{
    board::{
        Control, Link, Queues, Shared, Table,
        sim::SimTable,
        store::{FlashStore, RamFlash, SettingsStore},
    },
    settings::Settings,
    wire::{Capabilities, Float, Source},
};
use twinworm_plant::Params;

/// SysTick period: 25 000 ticks of the 25 MHz core clock, 1 ms.
const RELOAD: u32 = 24_999;

/// The UART's baud rate (QEMU does not pace the line by it; a real board's UART would).
const BAUD: u32 = 921_600;

/// Samples the control half can queue for the link: a quarter of a second at 1 kHz.
const SAMPLES: usize = 256;

/// The RAM-backed flash: two 16 KiB pages.
type Flash = RamFlash<16_384, 2>;

type BoardControl = Control<'static, 'static, 'static, SimTable>;

/// What the interrupt owns, in a `.bss` slot.
#[allow(clippy::large_enum_variant)] // the empty slot is the point: it is all zeros
#[repr(C, u8)]
enum Slot {
    Empty = 0,
    Full(BoardControl) = 1,
}

static SHARED: Shared = Shared::new();

/// The control half, handed from the thread to the interrupt once.
static HANDOFF: Mutex<Cell<Option<&'static mut Slot>>> = Mutex::new(Cell::new(None));

fn capabilities() -> Capabilities {
    let drive = twinworm_plant::compliant::Params::DEFAULT;
    Capabilities {
        float: Float::F32,
        period_ns: 1_000_000,
        counts_per_rev: Params::default().encoder.counts_per_rev,
        // The compliant drive's motor encoder, per wheel revolution; the rigid wheel has none
        // (its readings say so).
        motor_counts_per_rev: u64::from(drive.drive.motor_counts_per_rev)
            * drive.rigid.actuator.gear_ratio as u64,
        torque_limit: Params::default().actuator.torque_limit,
        simulated: true,
        sample_capacity: (SAMPLES - 1) as u32,
    }
}

#[entry]
fn main() -> ! {
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        fail("core peripherals already taken");
    };
    let mut clock = ticks::Clock::start_periodic(peripherals.SYST, RELOAD);
    let mut nvic = peripherals.NVIC;
    let caps = capabilities();

    let (Some(table), Some(queues), Some(flash), Some(slot)) = (
        cortex_m::singleton!(: Table = Table::new()),
        cortex_m::singleton!(: Queues<'static, SAMPLES> = Queues::new()),
        cortex_m::singleton!(: Option<FlashStore<Flash>> = None),
        cortex_m::singleton!(: Slot = Slot::Empty),
    ) else {
        fail("a static was taken twice");
    };
    *flash = FlashStore::new(Flash::new(), 0..32_768);
    let Some(store) = flash.as_mut() else {
        fail("the flash range does not hold two pages");
    };
    let settings = match store.load() {
        Ok(Some(saved)) => (saved, Source::Flash),
        _ => (Settings::default(), Source::Defaults),
    };
    let Ok(table_hw) = SimTable::rigid(Params::default(), 1) else {
        fail("the default table was refused");
    };
    let (control_ends, link_ends) = queues.split();
    *slot = Slot::Full(Control::new(
        table_hw,
        &caps,
        settings.0,
        control_ends,
        &SHARED,
    ));
    irq::free(|cs| HANDOFF.borrow(cs).set(Some(slot)));
    let mut link = Link::new(
        concat!("twinworm-board-sim ", env!("CARGO_PKG_VERSION")),
        caps,
        settings,
        link_ends,
        &SHARED,
        table,
    )
    .with_store(store);

    let mut port = Uart::init(BAUD);
    for irqn in uart::IRQS {
        // SAFETY: unmasking an interrupt is unsafe only because it can break a critical
        // section that relies on it being masked; nothing here relies on that, and the
        // handler (DefaultHandler below) only clears the UART's interrupt flags.
        #[allow(unsafe_code)]
        unsafe {
            nvic.set_priority(Irq(irqn), 0x80);
            cortex_m::peripheral::NVIC::unmask(Irq(irqn));
        }
    }
    Line::new()
        .str("twinworm board: link on UART0 at ")
        .uint(u64::from(BAUD))
        .str(" baud, control at 1 kHz on SysTick")
        .print();
    clock.enable_interrupt();
    loop {
        if !link.poll(&mut port) {
            cortex_m::asm::wfi();
        }
    }
}

/// An external interrupt of the mps2-an386, by number (for the NVIC).
#[derive(Clone, Copy)]
struct Irq(i16);

// SAFETY: `number` returns the interrupt's position in the vector table, which is what the
// trait requires; the UART's interrupts are 0 and 1 on the mps2-an386.
#[allow(unsafe_code)]
unsafe impl cortex_m::interrupt::InterruptNumber for Irq {
    fn number(self) -> u16 {
        self.0 as u16
    }
}

/// The 1 kHz control period: the control half's tick.
#[exception]
fn SysTick() {
    static mut CONTROL: Option<&'static mut Slot> = None;
    if CONTROL.is_none() {
        *CONTROL = irq::free(|cs| HANDOFF.borrow(cs).take());
    }
    if let Some(Slot::Full(control)) = CONTROL {
        control.tick();
    }
}

/// UART0's interrupts wake the main loop; anything else is a failure.
// cortex-m-rt requires the handler to be declared `unsafe fn`; its body does nothing unsafe.
#[allow(unsafe_code)]
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if uart::IRQS.contains(&irqn) {
        Uart::acknowledge();
        return;
    }
    Line::new()
        .str("unexpected exception ")
        .int(i64::from(irqn))
        .print();
    fail("unexpected exception");
}

// As for `DefaultHandler`: `unsafe fn` is the macro's required signature.
#[allow(unsafe_code)]
#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    Line::new()
        .str("HardFault at pc=")
        .hex(u64::from(frame.pc()), 8)
        .print();
    fail("hard fault");
}

#[panic_handler]
fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
    let mut line = Line::new();
    line.str("panicked");
    if let Some(at) = info.location() {
        line.str(" at ")
            .str(at.file())
            .str(":")
            .uint(u64::from(at.line()));
    }
    line.print();
    fail("panic");
}
