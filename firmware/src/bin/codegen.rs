//! The rule bases `twinworm fuzzy codegen --float f32` generates, measured on the board beside
//! the paper's hand-written compile-time rule base.
//!
//! Four two-input rule bases in `f32` evaluate the points of the rule-base sweep
//! (`twinworm_hil::sweep`: a 19 × 19 grid over the input ranges, their edges and just outside,
//! then 640 seeded points), each point timed alone from SysTick:
//!
//! - `fixed2`: `twinworm_fuzzy::paper::Fixed2`, the rule base every controller image runs (the
//!   yardstick);
//! - `paper_f32`: the paper's system generated from its file (`tests/fuzzy_files/paper_f32.rs`);
//! - `tipper_fis_f32`: a MATLAB `.fis` fixture (`tipper_fis_f32.rs`);
//! - `gauss_fll_f32`: a Gaussian `.fll` system (`gauss_fll_f32.rs`).
//!
//! The generated modules are the files the root workspace's `tests/fuzzy_files.rs` checks
//! current against the generator, compiled here as they are. For each rule base the image
//! prints `sweep NAME points=... fired=... hash=...` (`twinworm_hil::SweepReport`'s text:
//! `tests/firmware.rs` compares it with the host's `f32` engine on the same points) and
//! `budget eval NAME ...`, the instructions per evaluation under QEMU's `-icount shift=0`;
//! then the stack high-water mark. `scripts/firmware` gates the figures (`[codegen]` of
//! `budgets.toml`).
//!
//! **No panic path**, as in the controller image: the panic handler calls a symbol defined
//! nowhere, so the release build links only if no panic is reachable in the generated modules
//! and the engine they run.
#![no_std]
#![no_main]

use cortex_m_rt::entry;
use cortex_m_semihosting::debug;
use twinworm_firmware::{
    console::{Line, fail},
    stack, ticks,
};
use twinworm_fuzzy::{fis::Fis, paper::Fixed2};
use twinworm_hil::sweep::{self, SweepReport};

#[rustfmt::skip]
#[path = "../../../tests/fuzzy_files/paper_f32.rs"]
mod paper_f32;
#[rustfmt::skip]
#[path = "../../../tests/fuzzy_files/tipper_fis_f32.rs"]
mod tipper_fis_f32;
#[rustfmt::skip]
#[path = "../../../tests/fuzzy_files/gauss_fll_f32.rs"]
mod gauss_fll_f32;

/// The input ranges of a generated system (the sweep's points are fractions of them).
fn ranges(system: &Fis<'_, f32>) -> [(f32, f32); 2] {
    let range = |i: usize| system.inputs.get(i).map_or((0.0, 1.0), |v| (v.lo, v.hi));
    [range(0), range(1)]
}

#[entry]
fn main() -> ! {
    let painted = stack::paint();
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        fail("core peripherals already taken");
    };
    let clock = ticks::Clock::start(peripherals.SYST);
    let calibration = clock.calibrate();
    let overhead = clock.probe_overhead(&calibration);

    Line::new()
        .str("twinworm codegen: 4 rule bases in f32, ")
        .uint(u64::from(sweep::POINTS))
        .str(" points each")
        .print();
    ticks::print_calibration(&calibration);
    // Fixed2 runs the paper's ranges, which are those of the system generated from its file.
    let paper = ranges(&paper_f32::SYSTEM);
    let bench = Bench {
        clock: &clock,
        calibration: &calibration,
        overhead,
    };
    let all = [
        bench.measure("fixed2", paper, |x| Fixed2.evaluate(x[0], x[1])),
        bench.measure("paper_f32", paper, |x| paper_f32::evaluate(x)[0]),
        bench.measure("tipper_fis_f32", ranges(&tipper_fis_f32::SYSTEM), |x| {
            tipper_fis_f32::evaluate(x)[0]
        }),
        bench.measure("gauss_fll_f32", ranges(&gauss_fll_f32::SYSTEM), |x| {
            gauss_fll_f32::evaluate(x)[0]
        }),
    ];

    let used = stack::high_water_mark();
    Line::new()
        .str("budget stack used=")
        .uint(used as u64)
        .str(" painted=")
        .uint(painted as u64)
        .print();
    if all.iter().all(|&whole| whole) {
        Line::new().str("ok").print();
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        fail("a sweep stopped short");
    }
    loop {
        cortex_m::asm::wfi();
    }
}

/// What timing a rule base needs.
struct Bench<'a> {
    clock: &'a ticks::Clock,
    calibration: &'a ticks::Calibration,
    overhead: u64,
}

impl Bench<'_> {
    /// Sweeps `evaluate` over `ranges`, each evaluation timed, and prints its two lines;
    /// `false` if the sweep stopped short. Generic, so that each rule base is called directly
    /// (`Fixed2` inlined, as in the controller images), not through a pointer.
    fn measure(
        &self,
        name: &'static str,
        ranges: [(f32, f32); 2],
        evaluate: impl FnMut(&[f32; 2]) -> Option<f32>,
    ) -> bool {
        let mut probe = ticks::UpdateProbe::new(self.clock);
        let report = sweep::sweep(name, &ranges, &mut probe, evaluate);
        sweep_line(&report);
        ticks::print_stats(
            Line::new().str("budget eval ").str(name),
            self.calibration,
            &probe.stats(),
            self.overhead,
        );
        report.points == sweep::POINTS
    }
}

/// `twinworm_hil::SweepReport`'s `Display`: `sweep NAME points=... fired=... hash=0x...`.
fn sweep_line(report: &SweepReport) {
    Line::new()
        .str("sweep ")
        .str(report.name)
        .str(" points=")
        .uint(u64::from(report.points))
        .str(" fired=")
        .uint(u64::from(report.fired))
        .str(" hash=")
        .hex(report.hash, 16)
        .print();
}

twinworm_firmware::no_panic_path!();
