//! The supervisor tripping on injected faults, and what the loop does then.
//!
//! The crate's `FaultInjector` wraps the board (here the `table_model` stand-in) and breaks
//! it from a chosen period on. For each fault a 1° move of the fuzzy adjustable PD starts
//! healthy; the supervisor latches the fault in the period it shows, and from that period on
//! the loop commands zero torque (`Hardware::stop`) without asking the controller. Zero torque
//! is not a brake: the wheel coasts until friction stops it, which the table shows as the
//! true wheel position against the last reading. Finally the operator clears the fault and
//! the same loop finishes the move on healthy hardware.
//!
//! Run: `cargo run -p twinworm-control --example supervisor_fault`

mod table_model;

use table_model::TableModel;
use twinworm_control::{
    ConfigError, fuzzy2,
    hw::{
        ErrorKind,
        fault::{Fault, FaultInjector},
    },
    run::{MoveRun, Runner},
    supervisor::FaultCause,
};

/// 1° of wheel angle, counts (200 000 counts per turn).
const ONE_DEGREE: i64 = 200_000 / 360;
/// The move's window: 3 s of 1 ms periods, long enough for a wheel at full speed to coast to
/// rest once a fault has removed the torque.
const TICKS: u32 = 3_000;
/// The period the fault starts in: 20 ms into the move, the wheel at speed.
const AT_PERIOD: u32 = 20;

/// What a move on a broken board left: the runner with its latch, the board, the period
/// the fault was latched in, and the last reading the loop took (counts).
struct Aftermath {
    runner: Runner<f32>,
    board: FaultInjector<TableModel>,
    latched_at: Option<u32>,
    last_reading: i64,
}

/// Runs a 1° move of the fuzzy adjustable PD on a board that `fault` breaks from
/// [`AT_PERIOD`] on.
fn faulty_move(fault: Fault) -> Result<Aftermath, ConfigError> {
    let mut controller = fuzzy2::Config::<f32>::default().build()?;
    let mut board = FaultInjector::new(TableModel::at_counts(0), fault, AT_PERIOD);
    let mut runner = Runner::default();
    let mut run = MoveRun::start(ONE_DEGREE, TICKS);
    let mut latched_at = None;
    while let Some((tick, t)) = run.tick(&mut runner, &mut board, &mut controller) {
        if t.fault.is_some() {
            latched_at.get_or_insert(tick);
            // Under a latched fault the loop commands zero torque, every period.
            assert_eq!(
                t.output.torque,
                0.0,
                "{}: torque under a fault",
                fault.name()
            );
        }
    }
    Ok(Aftermath {
        runner,
        board,
        latched_at,
        last_reading: run.finish().final_counts,
    })
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cases = [
        // The encoder bus fails: the read returns an error.
        (Fault::ReadError, FaultCause::Hardware(ErrorKind::Encoder)),
        // The counter freezes: the torque saturates while the reading stays put (50 periods).
        (Fault::StuckEncoder, FaultCause::Stall),
        // 25 000 counts appear at once: the error leaves its ±20 000-count bound.
        (Fault::EncoderJump(25_000), FaultCause::Runaway),
        // Swapped motor phases: the loop pushes away from the target until a bound trips.
        (Fault::ReversedMotor, FaultCause::Runaway),
    ];
    println!(
        "fault           latched cause                              at tick  last reading  wheel at rest"
    );
    for (fault, expected) in cases {
        let Aftermath {
            runner,
            board,
            latched_at,
            last_reading,
        } = faulty_move(fault)?;
        let wheel = board.inner();
        let cause = runner.supervisor.fault();
        println!(
            "{:<15} {:<42} {:>7}  {:>12}  {:>13}",
            fault.name(),
            cause.map(|c| c.to_string()).unwrap_or_default(),
            latched_at.map_or(-1, i64::from),
            last_reading,
            wheel.counts()
        );
        // What the example shows: the expected cause is latched once the fault has started,
        // and the wheel has coasted to rest with no torque applied.
        assert_eq!(cause, Some(expected), "{}", fault.name());
        assert!(
            latched_at.is_some_and(|k| k >= AT_PERIOD),
            "{}",
            fault.name()
        );
        assert_eq!(
            (wheel.velocity, wheel.torque),
            (0.0, 0.0),
            "{}",
            fault.name()
        );
    }

    // The encoder's bus is fixed: the application clears the latch, re-arms the actuator and
    // runs the move again with a fresh controller, from where the wheel came to rest.
    let Aftermath {
        mut runner, board, ..
    } = faulty_move(Fault::ReadError)?;
    let mut board = board.into_inner();
    let coasted_to = board.counts();
    runner.supervisor.clear();
    let Ok(()) = twinworm_control::hw::Hardware::<f32>::arm(&mut board);
    let mut controller = fuzzy2::Config::<f32>::default().build()?;
    let mut run = MoveRun::start(ONE_DEGREE, TICKS);
    while run.tick(&mut runner, &mut board, &mut controller).is_some() {}
    let result = run.finish();
    println!(
        "after clear(): from {coasted_to} back to {ONE_DEGREE} counts, final error {} counts, fault {:?}",
        result.final_error, result.fault
    );
    assert!(result.final_error.abs() <= 1 && result.fault.is_none());
    Ok(())
}
