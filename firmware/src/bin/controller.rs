//! twinworm's controller alone, as a board runs it: the two-variable fuzzy adjustable PD in
//! `f32` (`twinworm_control::fuzzy2`, with the paper's rules as the compile-time constant
//! `fuzzy2::Fixed2`: the default configuration's bits), the loop's `Runner` and its
//! supervisor, over an encoder timer and a DAC reached through memory-mapped registers, called
//! from a 1 kHz SysTick interrupt. No simulated plant: this image is what a board pays for the controller.
//!
//! It prints its measurements in the HIL image's format (`scripts/firmware` reads both):
//!
//! - `controller ticks=... faults=... counts=... kp=...`: what the loop did;
//! - `budget stack used=... init=...`: the stack high-water mark of the running loop (free RAM
//!   painted again once the controller is built; the interrupt's frames included), and that
//!   of the set-up (`init`, which builds the controller and fills the interrupt's slot);
//! - `budget systick ...`: the SysTick calibration against a loop of known length;
//! - `budget tick ...`: instructions per `Runner::tick` (encoder read, fuzzy-2 + PD update,
//!   supervisor, DAC write), from SysTick read around every call inside the interrupt;
//!   instructions only under QEMU's `-icount shift=0`.
//!
//! **No panic path.** The panic handler calls a symbol that is defined nowhere
//! ([`twinworm_panic_is_reachable`]): the release build (fat LTO, `panic = "abort"`) links only
//! if the optimiser proved every panic unreachable and dropped the handler. A bounds check, an
//! `unwrap` or an assertion left anywhere in the crates makes the link fail, naming that
//! symbol. The debug build keeps its panics, so it is not built.
//!
//! **With the fault monitor** (feature `monitor`, built apart by `scripts/firmware`: a feature
//! is shared by every binary of the package it is built for): the supervisor runs
//! `twinworm_control::monitor` on the nominal table's bounds and friction profile, and the
//! encoder counter follows a rigid body driven by the commanded torque
//! ([`stimulus::Table`]) instead of the script, since a scripted motion does not obey the
//! torque and the monitor would rightly refuse it. Its `budget` lines are what the monitor
//! adds to a board.
//!
//! **The registers.** QEMU's mps2-an386 has neither an STM32 timer nor a DAC, so the register
//! blocks ([`mmio`]) are statics in RAM laid out like the STM32F4's TIM2 and DAC, and the
//! interrupt moves the encoder counter along a scripted trajectory after each measured tick
//! ([`stimulus`]), as the quadrature decoder would. A real board reads the chip's registers
//! instead: `firmware/stm32f4-rtic` is that application.
#![no_std]
#![no_main]

use core::cell::Cell;
use cortex_m::interrupt::{self as irq, Mutex};
use cortex_m::peripheral::SYST;
use cortex_m_rt::{entry, exception};
use cortex_m_semihosting::debug;
use twinworm_control::{
    Controller,
    fuzzy2::{self, Fixed2},
    run::Runner,
};
#[cfg(feature = "monitor")]
use twinworm_control::{
    monitor::Monitor,
    supervisor::{Limits, Supervisor},
};
use twinworm_firmware::{
    console::{Line, fail},
    mmio, moves, stack, stimulus,
    ticks::{self, Stats},
};

/// SysTick period: 25 000 ticks of the 25 MHz core clock, 1 ms.
const RELOAD: u32 = 24_999;

/// Ticks run before the report: 8 s of control, 8 moves of 1 s.
const TICKS: u32 = 8_000;

/// Everything the interrupt owns.
struct State {
    board: mmio::RegisterBoard,
    controller: fuzzy2::FuzzyPd2<f32, Fixed2>,
    runner: Runner<f32>,
    stimulus: Stimulus,
    tick: u32,
}

/// What the interrupt reports to the thread.
#[derive(Clone, Copy)]
struct Report {
    stats: Stats,
    ticks: u32,
    faults: u32,
    counts: i64,
    kp_bits: u32,
}

/// A place for the [`State`]. Not an `Option`: `None` of an `Option<State>` is a niche value
/// that is not all zeros, so the ~300 B static would go to `.data`, copied from flash at boot
/// (the flash budget would pay for it). With `repr(C, u8)` the empty slot is zeros and the
/// static lives in `.bss`.
#[repr(C, u8)]
#[allow(clippy::large_enum_variant)] // the empty slot is the point: it is all zeros
enum Slot {
    Empty = 0,
    Full(State) = 1,
}

/// The state (in its `singleton!` slot), handed from the thread to the interrupt once, before
/// the interrupt is enabled.
static HANDOFF: Mutex<Cell<Option<&'static mut Slot>>> = Mutex::new(Cell::new(None));

static REPORT: Mutex<Cell<Report>> = Mutex::new(Cell::new(Report {
    stats: Stats::new(),
    ticks: 0,
    faults: 0,
    counts: 0,
    kp_bits: 0,
}));

/// What moves the encoder counter: the script, or (with the monitor) the rigid body.
#[cfg(not(feature = "monitor"))]
type Stimulus = stimulus::Script;
#[cfg(feature = "monitor")]
type Stimulus = stimulus::Table;

#[entry]
fn main() -> ! {
    let painted = stack::paint();
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        fail("core peripherals already taken");
    };
    let mut clock = ticks::Clock::start_periodic(peripherals.SYST, RELOAD);
    let calibration = clock.calibrate();
    let overhead = clock.reads_overhead(&calibration);

    init();
    // The controller is built by value (a few hundred bytes; the rule base is `Fixed2`, a
    // static, so nothing of it is built) in `init`'s frame, which is gone now: paint again, so
    // that the figure below is the stack of the running loop (thread + interrupt + tick) and the
    // first one that of the set-up.
    let init_used = stack::high_water_mark();
    stack::paint();

    Line::new()
        .str(if cfg!(feature = "monitor") {
            "twinworm controller: fuzzy-2 PD in f32 with the fault monitor, "
        } else {
            "twinworm controller: fuzzy-2 PD in f32, "
        })
        .uint(u64::from(TICKS))
        .str(" ticks at 1 kHz from SysTick")
        .print();
    clock.enable_interrupt();
    let report = loop {
        cortex_m::asm::wfi();
        let report = irq::free(|cs| REPORT.borrow(cs).get());
        if report.ticks >= TICKS {
            break report;
        }
    };
    clock.disable_interrupt();

    Line::new()
        .str("controller ticks=")
        .uint(u64::from(report.ticks))
        .str(" faults=")
        .uint(u64::from(report.faults))
        .str(" counts=")
        .int(report.counts)
        .str(" kp=")
        .hex(u64::from(report.kp_bits), 8)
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
    let stats = report.stats.finished();
    ticks::print_budget(&calibration, &stats, overhead);
    if report.faults == 0 {
        Line::new().str("ok").print();
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        fail("the supervisor latched a fault");
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// Builds the controller and the board and hands them to the interrupt. Out of line, so that
/// its large frame is not part of `main`'s for the whole run.
#[inline(never)]
fn init() {
    let Ok(controller) = fuzzy2::Config::<f32, Fixed2>::fixed().build() else {
        fail("the controller configuration was refused");
    };
    let Some(board) = mmio::board() else {
        fail("the DAC scale was refused");
    };
    #[cfg(not(feature = "monitor"))]
    let runner = Runner::default();
    #[cfg(feature = "monitor")]
    let runner = {
        let Ok(monitor) = Monitor::new(&stimulus::monitor_model()) else {
            fail("the monitor's model was refused");
        };
        Runner::new(Supervisor::with_monitor(Limits::default(), monitor))
    };
    let state = State {
        board,
        controller,
        runner,
        stimulus: Stimulus::new(),
        tick: 0,
    };
    // The slot is a static, reached once (`singleton!` returns `None` on a second call).
    let Some(slot) = cortex_m::singleton!(: Slot = Slot::Empty) else {
        fail("the state slot was already taken");
    };
    *slot = Slot::Full(state);
    irq::free(|cs| HANDOFF.borrow(cs).set(Some(slot)));
}

/// The 1 kHz control interrupt: one `Runner::tick`, timed, then the encoder's next position.
#[exception]
fn SysTick() {
    // A reference (4 bytes): moving the ~300 B state itself would reserve room for it in this
    // frame, on every tick.
    static mut STATE: Option<&'static mut Slot> = None;
    if STATE.is_none() {
        *STATE = irq::free(|cs| HANDOFF.borrow(cs).take());
    }
    let Some(Slot::Full(state)) = STATE else {
        return;
    };
    if state.tick >= TICKS {
        return;
    }
    let target = moves::target(state.tick);
    if state.tick.is_multiple_of(moves::MOVE_TICKS) {
        state.controller.set_target(target);
    }

    let start = SYST::get_current();
    let tick = state.runner.tick(&mut state.board, &mut state.controller);
    let ticks = ticks::elapsed(start, SYST::get_current(), RELOAD);

    let position = state.stimulus.step(target, tick.output.torque);
    mmio::TIM2.cnt.write(position as u32);
    state.tick += 1;
    let done = state.tick;
    irq::free(|cs| {
        let cell = REPORT.borrow(cs);
        let mut r = cell.get();
        r.stats.add(ticks);
        r.ticks = done;
        r.faults += u32::from(tick.fault.is_some());
        r.counts = tick.counts;
        r.kp_bits = state.controller.kp().to_bits();
        cell.set(r);
    });
}

twinworm_firmware::no_panic_path!();
