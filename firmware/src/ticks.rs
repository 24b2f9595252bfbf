//! Instruction counts from SysTick under QEMU's `-icount shift=0`.
//!
//! With `-icount shift=0` QEMU advances virtual time by exactly 1 ns per instruction, and the
//! mps2-an386 SysTick counts its 25 MHz core clock in that virtual time: one SysTick tick is
//! 40 instructions. [`Clock::calibrate`] checks that factor against `cortex_m::asm::delay`,
//! whose loop (`subs; bne`) is a known number of instructions. Without `-icount` the counts
//! follow the host's wall clock and mean nothing.
//!
//! SysTick is a 24-bit down-counter from its reload value to 0: an interval is
//! `(start − end) mod (reload + 1)` ticks, valid up to one period. The HIL image runs it free
//! (reload 2^24 − 1: 671 million instructions); the controller image at 1 kHz (reload 24 999:
//! one million instructions), far more than one controller update either way.

use crate::div::div;
use core::cell::Cell;
use cortex_m::peripheral::{SYST, syst::SystClkSource};
use twinworm_hil::Probe;

const RELOAD: u32 = 0x00FF_FFFF;

/// The SysTick counter.
pub struct Clock {
    syst: SYST,
    reload: u32,
}

/// Ticks from counter value `start` down to `now`, through at most one wrap at `reload`.
#[inline(always)]
pub fn elapsed(start: u32, now: u32, reload: u32) -> u32 {
    if now <= start {
        start - now
    } else {
        start.wrapping_add(reload).wrapping_add(1).wrapping_sub(now)
    }
}

/// Result of [`Clock::calibrate`]: a loop of `instructions` instructions took `ticks` ticks.
pub struct Calibration {
    /// Instructions executed by the calibration loop.
    pub instructions: u64,
    /// SysTick ticks it took.
    pub ticks: u64,
}

impl Calibration {
    /// Instructions per SysTick tick, ×1000 (40 000 expected under `-icount shift=0`).
    pub fn per_tick_x1000(&self) -> u64 {
        div(self.instructions * 1000, self.ticks.max(1))
    }

    /// `ticks` converted to instructions with the calibrated factor.
    pub fn instructions_of(&self, ticks: u64) -> u64 {
        div(ticks * self.instructions, self.ticks.max(1))
    }
}

impl Clock {
    /// Starts SysTick free-running on the core clock, without its interrupt.
    pub fn start(syst: SYST) -> Self {
        Self::start_periodic(syst, RELOAD)
    }

    /// Starts SysTick on the core clock with period `reload + 1` ticks (`reload` ≤ 2^24 − 1),
    /// its interrupt still off ([`Clock::enable_interrupt`]).
    pub fn start_periodic(mut syst: SYST, reload: u32) -> Self {
        let reload = reload & RELOAD;
        syst.disable_interrupt();
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(reload);
        syst.clear_current();
        syst.enable_counter();
        Self { syst, reload }
    }

    /// The reload value: the counter runs from it down to 0.
    pub fn reload(&self) -> u32 {
        self.reload
    }

    /// Lets SysTick raise its exception at every wrap.
    pub fn enable_interrupt(&mut self) {
        self.syst.enable_interrupt();
    }

    /// Stops the exception (the counter keeps running).
    pub fn disable_interrupt(&mut self) {
        self.syst.disable_interrupt();
    }

    /// The current counter value.
    #[inline(always)]
    pub fn now(&self) -> u32 {
        SYST::get_current()
    }

    /// Ticks elapsed from `start` (a [`Clock::now`] value) to now.
    #[inline(always)]
    pub fn since(&self, start: u32) -> u32 {
        elapsed(start, self.now(), self.reload)
    }

    /// Times `cortex_m::asm::delay(N)`: `N + 1` turns of a two-instruction loop, with
    /// `N = min(2 000 000, 8·reload)` so that the loop lasts less than one period. Call it with
    /// the interrupt off.
    pub fn calibrate(&self) -> Calibration {
        let n = if self.reload >= 250_000 {
            2_000_000
        } else {
            self.reload * 8
        };
        let start = self.now();
        cortex_m::asm::delay(n);
        let ticks = self.since(start);
        Calibration {
            instructions: 2 * (u64::from(n) + 1),
            ticks: u64::from(ticks),
        }
    }

    /// Average instructions of two SysTick reads back to back: what reading the counter around
    /// a piece of code adds to its figure. Call it with the interrupt off.
    pub fn reads_overhead(&self, calibration: &Calibration) -> u64 {
        const N: u32 = 10_000;
        let mut total = 0u64;
        for _ in 0..N {
            let start = core::hint::black_box(SYST::get_current());
            let now = core::hint::black_box(SYST::get_current());
            total += u64::from(elapsed(start, now, self.reload));
        }
        div(calibration.instructions_of(total), u64::from(N))
    }

    /// Average instructions of an empty measurement (the two SysTick reads and the
    /// bookkeeping of [`UpdateProbe`]), over many repetitions to beat the 40-instruction grain.
    pub fn probe_overhead(&self, calibration: &Calibration) -> u64 {
        const N: u64 = 10_000;
        let probe = UpdateProbe::new(self);
        for _ in 0..N {
            core::hint::black_box(&probe).start();
            core::hint::black_box(&probe).stop();
        }
        div(calibration.instructions_of(probe.stats().total_ticks), N)
    }
}

impl Clock {
    #[cfg(feature = "profile")]
    /// Average instructions of one call of `f`, from `n` calls in a loop, less the loop itself
    /// (the same loop around an empty closure). `f` gets the iteration number; pass it through
    /// `black_box` so the calls cannot be folded.
    pub fn cost_of(&self, calibration: &Calibration, n: u32, mut f: impl FnMut(u32)) -> u64 {
        let start = self.now();
        for i in 0..n {
            f(core::hint::black_box(i));
        }
        let with = u64::from(self.since(start));
        let start = self.now();
        for i in 0..n {
            core::hint::black_box(i);
        }
        let without = u64::from(self.since(start));
        div(
            calibration.instructions_of(with.saturating_sub(without)),
            u64::from(n.max(1)),
        )
    }
}

/// Totals of the measured updates, in SysTick ticks.
#[derive(Clone, Copy)]
pub struct Stats {
    /// Updates measured.
    pub updates: u64,
    /// Sum of their ticks.
    pub total_ticks: u64,
    /// Fewest ticks of one update.
    pub min_ticks: u64,
    /// Most ticks of one update.
    pub max_ticks: u64,
}

/// Reads SysTick around a piece of code, many times, and keeps the totals.
///
/// It works through `&self` (the counters are [`Cell`]s) so that a closure given to the
/// controller as its rule base can time the rule base alone.
pub struct UpdateProbe<'a> {
    clock: &'a Clock,
    start: Cell<u32>,
    stats: Cell<Stats>,
}

impl Stats {
    /// Nothing measured yet.
    pub const fn new() -> Self {
        Self {
            updates: 0,
            total_ticks: 0,
            min_ticks: u64::MAX,
            max_ticks: 0,
        }
    }

    /// Adds one measurement of `ticks`.
    #[inline(always)]
    pub fn add(&mut self, ticks: u32) {
        let ticks = u64::from(ticks);
        self.updates += 1;
        self.total_ticks += ticks;
        self.min_ticks = self.min_ticks.min(ticks);
        self.max_ticks = self.max_ticks.max(ticks);
    }

    /// The totals, with `min_ticks` 0 rather than `u64::MAX` when nothing was measured.
    pub fn finished(self) -> Self {
        let mut s = self;
        if s.updates == 0 {
            s.min_ticks = 0;
        }
        s
    }
}

impl Default for Stats {
    fn default() -> Self {
        Self::new()
    }
}

impl<'a> UpdateProbe<'a> {
    /// A probe with nothing measured yet.
    pub fn new(clock: &'a Clock) -> Self {
        Self {
            clock,
            start: Cell::new(0),
            stats: Cell::new(Stats::new()),
        }
    }

    /// What was measured.
    pub fn stats(&self) -> Stats {
        self.stats.get().finished()
    }

    /// Starts one measurement.
    #[inline(always)]
    pub fn start(&self) {
        self.start.set(self.clock.now());
    }

    /// Ends it.
    #[inline(always)]
    pub fn stop(&self) {
        // Read the clock first: the bookkeeping below is outside the measured interval.
        let ticks = self.clock.since(self.start.get());
        let mut s = self.stats.get();
        s.add(ticks);
        self.stats.set(s);
    }
}

impl Probe for UpdateProbe<'_> {
    #[inline(always)]
    fn enter(&mut self) {
        self.start();
    }
    #[inline(always)]
    fn leave(&mut self) {
        self.stop();
    }
}

/// Prints the two budget lines `scripts/firmware` reads: the SysTick calibration and the
/// instructions per controller tick (mean, min, max) with the probe's own overhead.
pub fn print_budget(calibration: &Calibration, stats: &Stats, probe_overhead: u64) {
    print_calibration(calibration);
    print_stats(
        crate::console::Line::new().str("budget tick"),
        calibration,
        stats,
        probe_overhead,
    );
}

/// Prints the `budget systick` line: the calibration loop, its ticks and the factor.
pub fn print_calibration(calibration: &Calibration) {
    use crate::console::Line;
    Line::new()
        .str("budget systick loop_instructions=")
        .uint(calibration.instructions)
        .str(" ticks=")
        .uint(calibration.ticks)
        .str(" instructions_per_tick_x1000=")
        .uint(calibration.per_tick_x1000())
        .print();
}

/// Ends `line` (its label) with ` updates=... mean=... min=... max=... probe_overhead=...` and
/// prints it: the measured pieces of code in instructions, the probe's own overhead included
/// (and printed).
pub fn print_stats(
    line: &mut crate::console::Line,
    calibration: &Calibration,
    stats: &Stats,
    probe_overhead: u64,
) {
    line.str(" updates=")
        .uint(stats.updates)
        .str(" mean=")
        .uint(div(
            calibration.instructions_of(stats.total_ticks),
            stats.updates.max(1),
        ))
        .str(" min=")
        .uint(calibration.instructions_of(stats.min_ticks))
        .str(" max=")
        .uint(calibration.instructions_of(stats.max_ticks))
        .str(" probe_overhead=")
        .uint(probe_overhead)
        .str(" (instructions)")
        .print();
}
