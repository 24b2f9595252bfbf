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
use twinworm_board_example::{
    board::Board,
    dac::{DacOutput, Scale, TorqueDac},
    encoder::{Encoder, QuadratureCounter},
    regs::bits,
};
use twinworm_control::{
    Controller,
    fuzzy2::{self, Fixed2},
    run::Runner,
};
#[cfg(feature = "monitor")]
use twinworm_control::{
    monitor::{Bounds, BreakawayProfile, Monitor},
    profile::{Harmonic, Profile},
    supervisor::{Limits, Supervisor},
};
use twinworm_firmware::{
    console::Line,
    div, stack,
    ticks::{self, Stats},
};

/// SysTick period: 25 000 ticks of the 25 MHz core clock, 1 ms.
const RELOAD: u32 = 24_999;

/// Ticks run before the report: 8 s of control, 8 moves of 1 s.
const TICKS: u32 = 8_000;

/// The memory-mapped registers the board's `Hardware` reads and writes.
pub mod mmio {
    use core::sync::atomic::{AtomicU32, Ordering::Relaxed};

    /// One 32-bit register. On QEMU it is RAM; an `AtomicU32` accessed `Relaxed` compiles to
    /// one `ldr` or `str`, as a volatile register access does, and can be shared with the
    /// interrupt without `unsafe`. A board uses its PAC's registers instead.
    #[repr(transparent)]
    pub struct Reg(AtomicU32);

    impl Reg {
        const fn new(value: u32) -> Self {
            Self(AtomicU32::new(value))
        }
        /// Reads the register.
        #[inline(always)]
        pub fn read(&self) -> u32 {
            self.0.load(Relaxed)
        }
        /// Writes the register.
        #[inline(always)]
        pub fn write(&self, value: u32) {
            self.0.store(value, Relaxed);
        }
        /// Read-modify-write (not atomic as a whole; only the thread writes it, at set-up).
        pub fn modify(&self, f: impl FnOnce(u32) -> u32) {
            self.write(f(self.read()));
        }
    }

    /// A general-purpose timer, STM32F4 TIM2 layout (RM0090 §18.4, offsets 0x00..=0x2C).
    #[repr(C)]
    #[allow(missing_docs)]
    pub struct Tim {
        pub cr1: Reg,
        pub cr2: Reg,
        pub smcr: Reg,
        pub dier: Reg,
        pub sr: Reg,
        pub egr: Reg,
        pub ccmr1: Reg,
        pub ccmr2: Reg,
        pub ccer: Reg,
        pub cnt: Reg,
        pub psc: Reg,
        pub arr: Reg,
    }

    /// The DAC, STM32F4 layout up to channel 1's 12-bit right-aligned holding register
    /// (RM0090 §14.5, offsets 0x00..=0x08).
    #[repr(C)]
    #[allow(missing_docs)]
    pub struct Dac {
        pub cr: Reg,
        pub swtrigr: Reg,
        pub dhr12r1: Reg,
    }

    // A constant on purpose: every use is a fresh register (the point of interior mutability
    // here is the register, not the constant).
    #[allow(clippy::declare_interior_mutable_const)]
    const ZERO: Reg = Reg::new(0);

    /// TIM2 (32-bit counter) in quadrature-encoder mode.
    pub static TIM2: Tim = Tim {
        cr1: ZERO,
        cr2: ZERO,
        smcr: ZERO,
        dier: ZERO,
        sr: ZERO,
        egr: ZERO,
        ccmr1: ZERO,
        ccmr2: ZERO,
        ccer: ZERO,
        cnt: ZERO,
        psc: ZERO,
        arr: ZERO,
    };

    /// The DAC.
    pub static DAC: Dac = Dac {
        cr: ZERO,
        swtrigr: ZERO,
        dhr12r1: ZERO,
    };
}

/// TIM2's counter as the board example's [`QuadratureCounter`].
struct Tim2Counter(&'static mmio::Tim);

impl Tim2Counter {
    /// The set-up of `twinworm_board_example::regs::TimCounter::init`, on these registers.
    fn init(tim: &'static mmio::Tim) -> Self {
        tim.cr1.modify(|v| v & !bits::CR1_CEN);
        tim.ccmr1
            .write(bits::CCMR1_CC1S_TI1 | bits::CCMR1_CC2S_TI2 | bits::CCMR1_IC_FILTER_8);
        tim.ccer.write(bits::CCER_NON_INVERTED);
        tim.smcr
            .modify(|v| (v & !0b111) | bits::SMCR_SMS_ENCODER_MODE_3);
        tim.arr.write(u32::MAX);
        tim.cnt.write(0);
        tim.cr1.modify(|v| v | bits::CR1_CEN);
        Self(tim)
    }
}

impl QuadratureCounter for Tim2Counter {
    const BITS: u32 = 32;
    #[inline(always)]
    fn count(&self) -> u32 {
        self.0.cnt.read()
    }
}

/// DAC channel 1 as the board example's [`DacOutput`].
struct Dac1(&'static mmio::Dac);

impl Dac1 {
    /// Mid-scale (zero torque) first, then the channel on.
    fn init(dac: &'static mmio::Dac) -> Self {
        dac.dhr12r1.write(2048);
        dac.cr.modify(|v| v | bits::DAC_CR_EN1);
        Self(dac)
    }
}

impl DacOutput for Dac1 {
    #[inline(always)]
    fn write_code(&mut self, code: u16) {
        self.0.dhr12r1.write(u32::from(code & 0x0FFF));
    }
}

type MyBoard = Board<Tim2Counter, Dac1>;

/// Everything the interrupt owns.
struct State {
    board: MyBoard,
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

/// The encoder's motion: a scripted trajectory, not a model of the table. The counter
/// approaches each move's target by 1/64 of the remaining distance per tick with ±1 count of
/// jitter (a deterministic xorshift), so the controller sees large, small and never-quite-zero
/// errors and velocities, as during real moves, and the supervisor's runaway and stall checks
/// stay quiet (at most ~70 counts per tick, about 2 rad/s).
mod stimulus {
    /// Targets of the moves, counts (within ±5 000 of each other: under the supervisor's
    /// 20 000-count error limit).
    pub const TARGETS: [i64; 8] = [4_000, 1_000, -3_000, 500, 5_000, 2_000, -1_500, 0];

    /// Ticks per move.
    pub const MOVE_TICKS: u32 = 1_000;

    /// The target of tick `tick`.
    pub fn target(tick: u32) -> i64 {
        let i = (tick / MOVE_TICKS) as usize % TARGETS.len();
        TARGETS.get(i).copied().unwrap_or(0)
    }

    /// The trajectory's state.
    #[cfg(not(feature = "monitor"))]
    pub struct Script {
        position: i64,
        rng: u32,
    }

    #[cfg(not(feature = "monitor"))]
    impl Script {
        /// At rest at 0.
        pub const fn new() -> Self {
            Self {
                position: 0,
                rng: 0x9E37_79B9,
            }
        }

        /// Moves one tick towards `target` (the torque is ignored); returns the new position
        /// (counts).
        pub fn step(&mut self, target: i64, _torque: f32) -> i64 {
            self.rng ^= self.rng << 13;
            self.rng ^= self.rng >> 17;
            self.rng ^= self.rng << 5;
            let jitter = i64::from(self.rng % 3) - 1;
            // `>> 6`, not `/ 64`: at opt-level "z" the division is a call to `__aeabi_ldivmod`.
            self.position += ((target - self.position) >> 6) + jitter;
            self.position
        }
    }

    /// The monitored image's table: a rigid body `J·θ'' = T − T_f` under the commanded torque
    /// `T`, with Coulomb friction `T_c` = 6 N·m (below the lowest breakaway bound the
    /// monitor allows, 8.2 N·m) that also holds it at rest while `|T| ≤ T_c`. Integrated in
    /// closed form over each period with the torque held, in counts:
    /// `θ'' = (T − T_f)·T_s²/(J·q)` counts per period² (`T_s` = 1 ms, `J` = 1.62 kg·m²,
    /// `q = 2π/200 000` rad). The monitor's model holds exactly (`κ` = 1, `|T_f| ≤ T_c`), so
    /// a fault latched here is a false alarm and fails the run.
    #[cfg(feature = "monitor")]
    pub struct Table {
        position: f32,
        speed: f32,
    }

    #[cfg(feature = "monitor")]
    impl Table {
        /// Counts per period² per N·m: `T_s²/(J·q)`.
        const PER_NM: f32 = 1e-6 / (1.62 * (core::f32::consts::TAU / 200_000.0));
        /// `T_c`, N·m.
        const COULOMB: f32 = 6.0;

        /// At rest at 0.
        pub const fn new() -> Self {
            Self {
                position: 0.0,
                speed: 0.0,
            }
        }

        /// One period under `torque` (N·m); returns the reading `⌊θ⌋` (counts).
        pub fn step(&mut self, _target: i64, torque: f32) -> i64 {
            let (mut left, mut position, mut speed) = (1.0f32, self.position, self.speed);
            if speed != 0.0 {
                let a = (torque - Self::COULOMB.copysign(speed)) * Self::PER_NM;
                // Friction against the motion may stop the body within the period.
                let stop = -speed / a;
                if stop > 0.0 && stop < 1.0 {
                    position += speed * stop + 0.5 * a * stop * stop;
                    speed = 0.0;
                    left = 1.0 - stop;
                } else {
                    position += speed + 0.5 * a;
                    speed += a;
                    left = 0.0;
                }
            }
            if speed == 0.0 && left > 0.0 && torque.abs() > Self::COULOMB {
                let a = (torque - Self::COULOMB.copysign(torque)) * Self::PER_NM;
                position += 0.5 * a * left * left;
                speed = a * left;
            }
            self.position = position;
            self.speed = speed;
            // `⌊θ⌋` without libm: truncate, then step down for a negative fraction.
            let truncated = position as i64;
            if (truncated as f32) > position {
                truncated - 1
            } else {
                truncated
            }
        }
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
    let overhead = probe_overhead(&clock, &calibration);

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
    let Ok(conversion) = Scale::default().build() else {
        fail("the DAC scale was refused");
    };
    let Ok(controller) = fuzzy2::Config::<f32, Fixed2>::fixed().build() else {
        fail("the controller configuration was refused");
    };
    let board = Board::new(
        Encoder::new(Tim2Counter::init(&mmio::TIM2)),
        TorqueDac::new(Dac1::init(&mmio::DAC), conversion),
    );
    #[cfg(not(feature = "monitor"))]
    let runner = Runner::default();
    #[cfg(feature = "monitor")]
    let runner = {
        let Ok(monitor) = Monitor::new(&monitor_model()) else {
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
    let target = stimulus::target(state.tick);
    if state.tick.is_multiple_of(stimulus::MOVE_TICKS) {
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

/// The nominal table's bounds (`Bounds::default`) with its static-friction profile: both worms
/// `9·[1 + 0.15 cos(θ − φ₁) + 0.10 cos(90θ − φ₉₀) + 0.03 cos(180θ − φ₁₈₀)]` N·m, preload
/// 0.5 N·m, 10 % variation, 0.45 N·m profile error.
#[cfg(feature = "monitor")]
fn monitor_model() -> Bounds<f32> {
    let worm = |phases: [f32; 3]| {
        Profile::new(
            9.0,
            [
                Harmonic::new(1, 1.35, phases[0]),
                Harmonic::new(90, 0.9, phases[1]),
                Harmonic::new(180, 0.27, phases[2]),
            ],
        )
    };
    Bounds {
        breakaway_profile: Some(BreakawayProfile {
            worm_a: worm([0.5, 1.2, 2.6]),
            worm_b: worm([3.64, 2.9, 0.4]),
            preload: 0.5,
            variation: 0.1,
            profile_error: 0.45,
        }),
        ..Bounds::default()
    }
}

/// Average instructions of the two SysTick reads around a tick (the interrupt off).
fn probe_overhead(clock: &ticks::Clock, calibration: &ticks::Calibration) -> u64 {
    const N: u32 = 10_000;
    let mut total = 0u64;
    for _ in 0..N {
        let start = core::hint::black_box(SYST::get_current());
        let now = core::hint::black_box(SYST::get_current());
        total += u64::from(ticks::elapsed(start, now, clock.reload()));
    }
    div::div(calibration.instructions_of(total), u64::from(N))
}

/// Prints `why` and ends the run with failure.
fn fail(why: &str) -> ! {
    Line::new().str("FAILED: ").str(why).print();
    debug::exit(debug::EXIT_FAILURE);
    loop {
        cortex_m::asm::wfi();
    }
}

// Declaring the symbol is `unsafe` only because calling it is; it is never called at run time.
#[allow(unsafe_code)]
unsafe extern "C" {
    /// Defined nowhere, on purpose: see the crate docs ("No panic path").
    fn twinworm_panic_is_reachable() -> !;
}

/// Makes a reachable panic a link error.
#[panic_handler]
fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
    // SAFETY: never executed. The symbol has no definition, so an image in which this handler
    // survives dead-code elimination does not link; an image that links contains no call to it.
    #[allow(unsafe_code)]
    unsafe {
        twinworm_panic_is_reachable()
    }
}
