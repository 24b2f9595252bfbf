//! twinworm on an emulated Cortex-M4F: the two-variable fuzzy adjustable PD drives the
//! twin-worm plant simulated on the chip, through the same `Hardware` trait a board implements.
//!
//! It runs the scenario of `twinworm_hil` (12 moves of the Table 1 protocol, `f32`
//! controller), prints one line per move and a summary line — integers and hexadecimal only,
//! exactly the lines the host prints for the same scenario — then its measurements:
//!
//! - `budget stack ...`: the stack high-water mark (the free RAM is painted at boot and scanned
//!   at the end);
//! - `budget systick ...`: the SysTick calibration against a loop of known length;
//! - `budget tick ...`: instructions per controller update (fuzzy-2 + PD, without the plant),
//!   from SysTick read around every update. They are instructions only under QEMU's
//!   `-icount shift=0` (the runner in `.cargo/config.toml` sets it).
//!
//! QEMU exits with status 0 when every move ran without a latched fault, 1 otherwise, on a
//! panic, or on a HardFault.
//!
//! The default build does not format with `core::fmt` (3.5 KB of flash saved): lines are
//! built by `twinworm_firmware::console::Line`, and the panic handler prints the location and a literal
//! message only.
//! The `profile` build still formats with `hprintln!`.
#![no_std]
#![no_main]

mod report;

#[cfg(feature = "profile")]
use core::hint::black_box;
use cortex_m_rt::{ExceptionFrame, entry, exception};
use cortex_m_semihosting::debug;
#[cfg(feature = "profile")]
use cortex_m_semihosting::hprintln;
use twinworm_control::fuzzy2::{self, Fixed2};
use twinworm_firmware::{
    console::{Line, fail},
    stack, ticks,
};
use twinworm_hil as hil;

#[entry]
fn main() -> ! {
    let painted = stack::paint();
    let Some(peripherals) = cortex_m::Peripherals::take() else {
        fail("core peripherals already taken");
    };
    let clock = ticks::Clock::start(peripherals.SYST);
    let calibration = clock.calibrate();

    Line::new()
        .str("twinworm firmware: ")
        .uint(hil::MOVES.len() as u64)
        .str(" moves of the Table 1 protocol, fuzzy-2 PD in f32")
        .print();
    let mut probe = ticks::UpdateProbe::new(&clock);
    // The paper's rules as a compile-time constant (`Fixed2`): the bits of the default
    // configuration, with nothing built at run time and the constants folded into the code.
    let config = fuzzy2::Config::<f32, Fixed2>::fixed();
    let summary = match hil::run_moves_with(&hil::MOVES, config, &mut probe, report::move_line) {
        Ok(summary) => summary,
        // Without `core::fmt` the error's details are not printed here; the host runs the same
        // scenario with the same code (tests/firmware.rs) and shows them.
        Err(hil::Error::Plant(_)) => fail("the plant parameters were refused"),
        Err(hil::Error::Controller(_)) => fail("the controller configuration was refused"),
    };
    report::scenario_line(&summary);

    let used = stack::high_water_mark();
    Line::new()
        .str("budget stack used=")
        .uint(used as u64)
        .str(" painted=")
        .uint(painted as u64)
        .print();
    let probe_overhead = clock.probe_overhead(&calibration);
    let stats = probe.stats();
    ticks::print_budget(&calibration, &stats, probe_overhead);

    #[cfg(feature = "profile")]
    profile(&clock, &calibration, &summary);

    if summary.faults == 0 {
        Line::new().str("ok").print();
        debug::exit(debug::EXIT_SUCCESS);
    } else {
        fail("a move latched a fault");
    }
    // Only reached when not under a semihosting debugger (a real board): park.
    loop {
        cortex_m::asm::wfi();
    }
}

/// Where the instructions of an update go: the scenario once more with the rule base timed on
/// its own (its bits must not change), and the cost of single operations of the tick.
///
/// Only with the `profile` feature: the second scenario is a second copy of the whole loop in
/// flash, which would distort the flash budget of the default build.
#[cfg(feature = "profile")]
fn profile(clock: &ticks::Clock, calibration: &ticks::Calibration, summary: &hil::ScenarioReport) {
    let rules = twinworm_fuzzy::paper::two_input::<f32>();
    let probe = ticks::UpdateProbe::new(clock);
    let timed = |e: f32, v: f32| {
        probe.start();
        let out = evaluate_out_of_line(e, v);
        probe.stop();
        out
    };
    let config = fuzzy2::Config::<f32, Fixed2>::fixed().with_rules(timed);
    match hil::run_moves_with(&hil::MOVES, config, &mut hil::NoProbe, |_| ()) {
        Ok(again) if again == *summary => {}
        _ => fail("timing the rule base changed the scenario"),
    }
    let fuzzy = probe.stats();
    let levels = clock.cost_of(calibration, 1000, |i| {
        let e = (i % 100) as f32 * 0.01;
        black_box(rules.system().levels(black_box(e), black_box(0.5 - e)));
    });
    let evaluate = clock.cost_of(calibration, 1000, |i| {
        let e = (i % 100) as f32 * 0.01;
        black_box(Fixed2.evaluate(black_box(e), black_box(0.5 - e)));
    });
    let built = clock.cost_of(calibration, 1000, |i| {
        let e = (i % 100) as f32 * 0.01;
        black_box(rules.evaluate(black_box(e), black_box(0.5 - e)));
    });
    let sqrtf = clock.cost_of(calibration, 1000, |i| {
        black_box(libm::sqrtf(black_box(i as f32 + 1.0e4)));
    });
    let i64_to_f32 = clock.cost_of(calibration, 1000, |i| {
        black_box(black_box(i64::from(i) - 500) as f32);
    });
    let i32_to_f32 = clock.cost_of(calibration, 1000, |i| {
        black_box(black_box(i as i32 - 500) as f32);
    });
    hprintln!(
        "profile fuzzy_evaluate_in_scenario mean={} max={}; sweep: evaluate={} (built rule base: {}, of which levels={}) (instructions)",
        div::div(
            calibration.instructions_of(fuzzy.total_ticks),
            fuzzy.updates.max(1)
        ),
        calibration.instructions_of(fuzzy.max_ticks),
        evaluate,
        built,
        levels
    );
    hprintln!(
        "profile sqrtf={} i64_to_f32={} i32_to_f32={} (instructions)",
        sqrtf,
        i64_to_f32,
        i32_to_f32
    );
}

/// The rule base the image runs ([`Fixed2`]) as a real call, so that the probe around it
/// times it alone.
#[cfg(feature = "profile")]
#[inline(never)]
fn evaluate_out_of_line(e: f32, v: f32) -> Option<f32> {
    Fixed2.evaluate(e, v)
}

/// A HardFault (bad memory access, undefined instruction, ...) ends the run with failure instead
/// of spinning forever (the default handler's behaviour).
// cortex-m-rt requires the handler to be declared `unsafe fn`; its body does nothing unsafe.
#[allow(unsafe_code)]
#[exception]
unsafe fn HardFault(frame: &ExceptionFrame) -> ! {
    Line::new()
        .str("HardFault at pc=")
        .hex(u64::from(frame.pc()), 8)
        .str(" lr=")
        .hex(u64::from(frame.lr()), 8)
        .print();
    fail("hard fault");
}

/// Any other exception or interrupt: none is enabled, so one firing is a failure.
// As for `HardFault`: `unsafe fn` is the macro's required signature, the body is safe.
#[allow(unsafe_code)]
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    Line::new()
        .str("unexpected exception ")
        .int(i64::from(irqn))
        .print();
    fail("unexpected exception");
}

/// A panic prints `panicked at FILE:LINE:COLUMN` and its message when the message is a plain
/// literal (a formatted message would need `core::fmt`), then ends the run with failure.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
    let mut line = Line::new();
    line.str("panicked");
    if let Some(at) = info.location() {
        line.str(" at ")
            .str(at.file())
            .str(":")
            .uint(u64::from(at.line()))
            .str(":")
            .uint(u64::from(at.column()));
    }
    if let Some(message) = info.message().as_str() {
        line.str(": ").str(message);
    }
    line.print();
    fail("panic");
}
