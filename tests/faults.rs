//! Every injected fault ends in the fault state with zero torque, and nothing panics.
//!
//! Hardware errors and NaN commands are caught in the tick they happen; a frozen encoder and a
//! seized mechanism are caught by the stall rule (saturated torque, no encoder motion) after
//! `stall_ticks`. From the tick of detection on, every command written to the actuator is 0.

use super::common::plant_before;
use twinworm::control::sim::PAPER_WINDOW_TICKS as WINDOW_TICKS;
use twinworm::control::{
    Controller, Real, fuzzy2,
    hw::{
        Disturb, Disturbance, ErrorKind, ErrorType, Hardware,
        fault::{Fault, FaultInjector},
    },
    run::Runner,
    sim::Sim,
    supervisor::FaultCause,
};

/// Records every command that reaches the actuator.
struct Recorder<H> {
    inner: H,
    written: Vec<f64>,
}

impl<H: ErrorType> ErrorType for Recorder<H> {
    type Error = H::Error;
}

impl<F: Real, H: Hardware<F>> Hardware<F> for Recorder<H> {
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        self.inner.read_counts()
    }
    fn write_torque(&mut self, torque_nm: F) -> Result<(), Self::Error> {
        self.written.push(torque_nm.to_f64());
        self.inner.write_torque(torque_nm)
    }
}

impl<H: Disturb> Disturb for Recorder<H> {
    fn disturb(&mut self, d: Disturbance) {
        self.inner.disturb(d);
    }
}

/// Period at which faults are injected: 10 ms into the move, while the table still travels.
const AT: u32 = 10;

/// Runs a fuzzy-2 move with `fault` injected at period [`AT`].
fn run_with(fault: Fault) -> (Option<(u32, FaultCause)>, Vec<f64>) {
    let target = 50_000;
    let sim = Recorder {
        inner: Sim::new(plant_before(target, 5)),
        written: Vec::new(),
    };
    // The recorder sits between the injector and the plant: it sees what the actuator gets.
    let mut hw = FaultInjector::new(sim, fault, AT);
    let mut controller = fuzzy2::Config::<f64>::default().build().unwrap();
    controller.set_target(target);
    let result = Runner::default()
        .run_move(
            &mut hw,
            &mut controller,
            target,
            WINDOW_TICKS,
            &mut twinworm::control::telemetry::Discard,
        )
        .unwrap_or_else(|f| match f.error {});
    (result.fault, hw.into_inner().written)
}

fn assert_stopped(fault: Fault, expected: FaultCause, detect_within: u32) {
    let (latched, written) = run_with(fault);
    let (tick, cause) = latched.unwrap_or_else(|| panic!("{fault:?}: no fault latched"));
    assert_eq!(cause, expected, "{fault:?}");
    assert!(
        (AT..=AT + detect_within).contains(&tick),
        "{fault:?}: detected at tick {tick}"
    );
    // Every tick writes once (a refused command is not written, the stop that follows is), so
    // the last `WINDOW_TICKS − tick` commands are those from the detection tick on.
    assert_eq!(
        written.len(),
        WINDOW_TICKS as usize,
        "{fault:?}: one command per tick"
    );
    let from = (tick as usize).min(written.len());
    assert!(
        written[..from].iter().any(|&t| t != 0.0),
        "{fault:?}: the move was driven"
    );
    assert!(
        written[from..].iter().all(|&t| t == 0.0),
        "{fault:?}: nonzero torque after the fault: {:?}",
        &written[from..from + 5]
    );
}

#[test]
fn encoder_read_error_stops_in_the_same_tick() {
    assert_stopped(
        Fault::ReadError,
        FaultCause::Hardware(ErrorKind::Encoder),
        0,
    );
}

#[test]
fn actuator_write_error_is_latched_in_the_same_tick() {
    let (latched, _) = run_with(Fault::WriteError);
    assert_eq!(
        latched,
        Some((AT, FaultCause::Hardware(ErrorKind::Actuator)))
    );
}

#[test]
fn nan_command_path_stops_in_the_same_tick() {
    assert_stopped(
        Fault::NanCommand,
        FaultCause::Hardware(ErrorKind::InvalidCommand),
        0,
    );
}

#[test]
fn stuck_encoder_is_caught_as_a_stall() {
    assert_stopped(Fault::StuckEncoder, FaultCause::Stall, 60);
}

#[test]
fn seized_mechanism_is_caught_as_a_stall() {
    // Friction × 30: T_s ≈ 270 N·m, beyond the 180 N·m the drive can give.
    assert_stopped(Fault::FrictionJump(30.0), FaultCause::Stall, 200);
}
