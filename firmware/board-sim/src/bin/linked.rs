//! twinworm's board service as a board pays for it: the monitored controller image's board
//! with the link service beside its loop, streaming every period of a move job.
//!
//! The hardware is the one of `twinworm-controller` built with `monitor`
//! (`twinworm_firmware::mmio`: TIM2 and DAC register blocks, the encoder counter moved by the
//! rigid body of `twinworm_firmware::stimulus::Table` under the commanded torque), and the
//! settings are that image's: fuzzy-2 in `f32` with the fault monitor on the nominal table.
//! Around it, the service of `twinworm_link::board`:
//!
//! - the **control half** (`Control`) in SysTick at 1 kHz, timed around every call;
//! - the **link half** (`Link`) in the main loop, with the settings store (`FlashStore` over
//!   two 1 KiB pages of RAM standing in for a board's flash sectors). Its port is a scripted
//!   host: the requests a host would send, encoded by the build script with the link crate
//!   (a move job's `Start` for each move of the controller images, `twinworm_firmware::moves`,
//!   one every [`EVERY`] periods, and a heartbeat every [`HEARTBEAT_EVERY`]), and UART0 for
//!   what the board sends back (QEMU's `-serial`, `null` for this run): the samples of every
//!   period, the replies, the ends of the jobs.
//!
//! It prints the `budget` lines of the other images (`scripts/firmware` reads them all) for
//! the periods in which a job ran, the first (which builds the controller and its monitor)
//! and the last included, and for the link half:
//!
//! - `budget steady ...`: the periods between a job's first and last;
//! - `budget link ...`: bytes the board sent, samples streamed, and the link half's
//!   instructions (every `Link::poll`, the interrupts that preempted it subtracted);
//! - `budget throughput ...`: the bit rate that streaming at 1 kHz needs (10 bits a byte on
//!   the UART) against 921 600 baud.
//!
//! Then `ok`, if every job ran its periods with no sample dropped, no fault and no link error.
#![no_std]
#![no_main]

use core::{
    cell::Cell,
    sync::atomic::{AtomicU32, Ordering::Relaxed},
};
use cortex_m::{
    interrupt::{self as irq, Mutex},
    peripheral::SYST,
};
use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::debug;
use twinworm_board_sim::uart::{self, Uart};
use twinworm_control::hw::{ErrorKind, ErrorType, Hardware};
use twinworm_firmware::{
    console::{Line, fail},
    div::div,
    mmio, moves, stack, stimulus,
    ticks::{self, Stats},
};
use twinworm_link::{
    board::{
        Control, Link, Port, Queues, Shared, Simulate, Table,
        store::{FlashStore, RamFlash, SettingsStore},
    },
    settings::Settings,
    wire::{Capabilities, Float, Source, State},
};

mod requests {
    include!(concat!(env!("OUT_DIR"), "/requests.rs"));
}

/// SysTick period: 25 000 ticks of the 25 MHz core clock, 1 ms.
const RELOAD: u32 = 24_999;

/// The UART's baud rate, against which the stream's bit rate is checked.
const BAUD: u32 = 921_600;

/// UART bits per byte: start, eight data bits, stop.
const BITS_PER_BYTE: u64 = 10;

/// Samples the control half can queue for the link: a quarter of a second at 1 kHz.
const SAMPLES: usize = 256;

/// The period of the first move's request.
const FIRST: u32 = 10;

/// Periods from one move's request to the next: the move, then room for its last samples and
/// its end to go out (the link refuses a job while the last one's are not all sent).
const EVERY: u32 = moves::MOVE_TICKS + 50;

/// The scripted host's heartbeat period, in periods (the link watchdog trips after 100).
const HEARTBEAT_EVERY: u32 = 50;

/// Moves run.
const MOVES: u32 = requests::STARTS.len() as u32;

/// The period after which the run is over.
const END: u32 = FIRST + EVERY * MOVES;

/// The stand-in for two flash sectors.
type Flash = RamFlash<1024, 2>;

/// The controller image's board, remembering the torque it last applied: the rigid body's
/// input after each period.
struct Axis {
    board: mmio::RegisterBoard,
    torque: f32,
}

impl ErrorType for Axis {
    type Error = ErrorKind;
}

impl Hardware<f32> for Axis {
    #[inline(always)]
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        self.board.read_counts()
    }

    #[inline(always)]
    fn write_torque(&mut self, torque_nm: f32) -> Result<(), ErrorKind> {
        self.board.write_torque(torque_nm)?;
        self.torque = torque_nm;
        Ok(())
    }
}

/// A real board's hardware: no simulator commands.
impl Simulate for Axis {}

type BoardControl = Control<'static, 'static, 'static, Axis>;
type BoardLink = Link<'static, 'static, 'static>;

/// What the interrupt owns.
struct Interrupt {
    control: BoardControl,
    table: stimulus::Table,
    running: bool,
}

/// A place for the [`Interrupt`]'s state whose empty value is all zeros (so it lives in
/// `.bss`, not in `.data` copied from flash).
#[allow(clippy::large_enum_variant)] // the empty slot is the point: it is all zeros
#[repr(C, u8)]
enum Slot {
    Empty = 0,
    Full(Interrupt) = 1,
}

/// What the interrupt reports to the thread.
#[derive(Clone, Copy)]
struct Report {
    /// Periods in which a job ran (its first and last included).
    job: Stats,
    /// Periods between a job's first and last.
    steady: Stats,
    /// Jobs started.
    jobs: u32,
    /// Periods a job ran.
    job_ticks: u32,
    /// The encoder's last reading, counts.
    counts: i64,
}

static SHARED: Shared = Shared::new();

/// The interrupt's state, handed from the thread once.
static HANDOFF: Mutex<Cell<Option<&'static mut Slot>>> = Mutex::new(Cell::new(None));

static REPORT: Mutex<Cell<Report>> = Mutex::new(Cell::new(Report {
    job: Stats::new(),
    steady: Stats::new(),
    jobs: 0,
    job_ticks: 0,
    counts: 0,
}));

/// SysTick ticks spent in the SysTick handler since boot (the link half's figure excludes
/// them).
static IN_SYSTICK: AtomicU32 = AtomicU32::new(0);

fn capabilities() -> Capabilities {
    Capabilities {
        float: Float::F32,
        period_ns: 1_000_000,
        counts_per_rev: 200_000,
        motor_counts_per_rev: 0,
        torque_limit: 180.0,
        simulated: false,
        sample_capacity: (SAMPLES - 1) as u32,
    }
}

/// The scripted host: it sends [`requests`] on schedule and takes what the board sends
/// through UART0.
struct ScriptedHost {
    uart: Uart,
    pending: &'static [u8],
    moves: u32,
    next_heartbeat: u32,
    frames: u32,
    sent: u64,
}

impl Port for ScriptedHost {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        if self.pending.is_empty() {
            let now = SHARED.ticks();
            let start = requests::STARTS.get(self.moves as usize);
            if let Some(&frame) = start
                && now >= FIRST + EVERY * self.moves
            {
                self.pending = frame;
                self.moves += 1;
                self.frames += 1;
            } else if now >= self.next_heartbeat {
                self.pending = requests::HEARTBEAT;
                self.next_heartbeat = now + HEARTBEAT_EVERY;
                self.frames += 1;
            }
        }
        let n = buf.len().min(self.pending.len());
        let (now, later) = self.pending.split_at(n);
        for (slot, &b) in buf.iter_mut().zip(now) {
            *slot = b;
        }
        self.pending = later;
        n
    }

    fn write(&mut self, bytes: &[u8]) -> usize {
        let n = self.uart.write(bytes);
        self.sent += n as u64;
        n
    }
}

#[entry]
fn main() -> ! {
    let painted = stack::paint();
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        fail("core peripherals already taken");
    };
    let mut clock = ticks::Clock::start_periodic(peripherals.SYST, RELOAD);
    let calibration = clock.calibrate();
    let overhead = clock.reads_overhead(&calibration);
    let mut nvic = peripherals.NVIC;

    let link = init();
    // The set-up builds both halves in place through temporaries: paint again, so that the
    // figure below is the running stack (the main loop's poll, the interrupt, the tick).
    let init_used = stack::high_water_mark();
    stack::paint();

    let mut host = ScriptedHost {
        uart: Uart::init(BAUD),
        pending: &[],
        moves: 0,
        next_heartbeat: 0,
        frames: 0,
        sent: 0,
    };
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
        .str("twinworm linked: the board service beside fuzzy-2 with the fault monitor, ")
        .uint(u64::from(MOVES))
        .str(" move jobs streamed on UART0")
        .print();
    clock.enable_interrupt();
    let (mut link_ticks, mut polls) = (0u64, 0u64);
    loop {
        let (t0, s0) = irq::free(|_| (SYST::get_current(), IN_SYSTICK.load(Relaxed)));
        let busy = link.poll(&mut host);
        let (s1, t1) = irq::free(|_| (IN_SYSTICK.load(Relaxed), SYST::get_current()));
        let spent = ticks::elapsed(t0, t1, RELOAD).saturating_sub(s1.wrapping_sub(s0));
        link_ticks += u64::from(spent);
        polls += 1;
        if !busy {
            if SHARED.ticks() >= END {
                break;
            }
            cortex_m::asm::wfi();
        }
    }
    clock.disable_interrupt();

    let report = irq::free(|cs| REPORT.borrow(cs).get());
    let status = link.status();
    let samples = u64::from(report.job_ticks).saturating_sub(u64::from(status.samples_dropped));
    let errors = status.link.crc_errors
        + status.link.malformed
        + status.link.oversized
        + status.link.undecodable
        + status.link.unsent;
    Line::new()
        .str("linked jobs=")
        .uint(u64::from(report.jobs))
        .str(" ticks=")
        .uint(u64::from(report.job_ticks))
        .str(" samples=")
        .uint(samples)
        .str(" dropped=")
        .uint(u64::from(status.samples_dropped))
        .str(" faults=")
        .uint(u64::from(status.fault.is_some()))
        .str(" frames=")
        .uint(u64::from(status.link.frames))
        .str(" link_errors=")
        .uint(u64::from(errors))
        .str(" counts=")
        .int(report.counts)
        .print();
    let used = stack::high_water_mark();
    Line::new()
        .str("budget stack used=")
        .uint(used as u64)
        .str(" init=")
        .uint(init_used as u64)
        .str(" painted=")
        .uint(painted as u64)
        .print();
    ticks::print_budget(&calibration, &report.job.finished(), overhead);
    let steady = report.steady.finished();
    Line::new()
        .str("budget steady updates=")
        .uint(steady.updates)
        .str(" mean=")
        .uint(div(
            calibration.instructions_of(steady.total_ticks),
            steady.updates.max(1),
        ))
        .str(" max=")
        .uint(calibration.instructions_of(steady.max_ticks))
        .str(" (instructions)")
        .print();
    let link_instructions = calibration.instructions_of(link_ticks);
    Line::new()
        .str("budget link bytes=")
        .uint(host.sent)
        .str(" samples=")
        .uint(samples)
        .str(" bytes_per_sample_x1000=")
        .uint(div(host.sent * 1000, samples.max(1)))
        .str(" instructions=")
        .uint(link_instructions)
        .str(" per_sample=")
        .uint(div(link_instructions, samples.max(1)))
        .str(" polls=")
        .uint(polls)
        .print();
    // At 1 kHz a run of `samples` periods lasts `samples` ms: the stream's rate is its bytes
    // per sample times 1 000 samples a second.
    let bits_per_s = div(host.sent * BITS_PER_BYTE * 1000, samples.max(1));
    Line::new()
        .str("budget throughput bits_per_s=")
        .uint(bits_per_s)
        .str(" baud=")
        .uint(u64::from(BAUD))
        .str(" margin_x100=")
        .uint(div(u64::from(BAUD) * 100, bits_per_s.max(1)))
        .print();

    let complete = report.jobs == MOVES
        && report.job_ticks == MOVES * moves::MOVE_TICKS
        && status.samples_dropped == 0
        && status.fault.is_none()
        && errors == 0
        && status.link.frames == host.frames
        && matches!(status.state, State::Idle);
    if complete {
        Line::new().str("ok").print();
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        fail("a job did not run whole, or the link saw an error");
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// Builds both halves, hands the control half to the interrupt and returns the link half.
/// Out of line, so that its temporaries are not part of `main`'s frame for the whole run.
#[inline(never)]
fn init() -> &'static mut BoardLink {
    let (Some(table), Some(queues), Some(store), Some(slot), Some(link)) = (
        cortex_m::singleton!(: Table = Table::new()),
        cortex_m::singleton!(: Queues<'static, SAMPLES> = Queues::new()),
        cortex_m::singleton!(: Option<FlashStore<Flash>> = None),
        cortex_m::singleton!(: Slot = Slot::Empty),
        cortex_m::singleton!(: Option<BoardLink> = None),
    ) else {
        fail("a static was taken twice");
    };
    *store = FlashStore::new(Flash::new(), 0..2048);
    let Some(store) = store.as_mut() else {
        fail("the flash range does not hold two pages");
    };
    let settings = match store.load() {
        Ok(Some(saved)) => (saved, Source::Flash),
        _ => (
            Settings {
                monitor: Some(stimulus::monitor_model()),
                ..Settings::default()
            },
            Source::Defaults,
        ),
    };
    if settings.0.validate().is_err() {
        fail("the settings were refused");
    }
    let Some(board) = mmio::board() else {
        fail("the DAC scale was refused");
    };
    let caps = capabilities();
    let (control_ends, link_ends) = queues.split();
    *slot = Slot::Full(Interrupt {
        control: Control::new(
            Axis { board, torque: 0.0 },
            &caps,
            settings.0,
            control_ends,
            &SHARED,
        ),
        table: stimulus::Table::new(),
        running: false,
    });
    irq::free(|cs| HANDOFF.borrow(cs).set(Some(slot)));
    *link = Some(
        Link::new(
            concat!("twinworm-linked ", env!("CARGO_PKG_VERSION")),
            caps,
            settings,
            link_ends,
            &SHARED,
            table,
        )
        .with_store(store),
    );
    let Some(link) = link.as_mut() else {
        fail("the link half was not built");
    };
    link
}

/// The 1 kHz control period: the control half's tick, timed, then the table's next position.
#[exception]
fn SysTick() {
    static mut STATE: Option<&'static mut Slot> = None;
    let entered = SYST::get_current();
    if STATE.is_none() {
        *STATE = irq::free(|cs| HANDOFF.borrow(cs).take());
    }
    let Some(Slot::Full(state)) = STATE else {
        return;
    };
    let start = SYST::get_current();
    state.control.tick();
    let spent = ticks::elapsed(start, SYST::get_current(), RELOAD);

    let running = !state.control.is_idle();
    let was = core::mem::replace(&mut state.running, running);
    let torque = state.control.hardware().torque;
    let position = state.table.step(0, torque);
    mmio::TIM2.cnt.write(position as u32);
    irq::free(|cs| {
        let cell = REPORT.borrow(cs);
        let mut r = cell.get();
        if running || was {
            r.job.add(spent);
        }
        if running && was {
            r.steady.add(spent);
        }
        r.jobs += u32::from(running && !was);
        r.job_ticks += u32::from(running);
        r.counts = position;
        cell.set(r);
    });
    let total = IN_SYSTICK.load(Relaxed);
    IN_SYSTICK.store(
        total.wrapping_add(ticks::elapsed(entered, SYST::get_current(), RELOAD)),
        Relaxed,
    );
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

/// UART0's interrupts wake the main loop; anything else is a failure.
// cortex-m-rt requires the handler to be declared `unsafe fn`; its body does nothing unsafe.
#[allow(unsafe_code)]
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if uart::IRQS.contains(&irqn) {
        Uart::acknowledge();
        return;
    }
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

/// A panic ends the run with failure. Its location is not printed: the image keeps panic
/// paths (the flash store's futures, postcard's bounds checks), and printing their locations
/// would keep their source paths in flash.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    fail("panic");
}
