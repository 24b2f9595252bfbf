//! Every term of a board's move from its readings: the same controller and supervisor, in the
//! board's float, run again on the host over the readings the board streamed.
//!
//! A board streams what it read and what it commanded; the logs keep every term of the law
//! (`twinworm-mcap`'s sample schema). The controllers are deterministic functions of their
//! readings, so the host runs the same `f32` loop over the streamed readings and gets every
//! term, bit for bit, checking on the way that each commanded torque (and latched fault) is
//! the board's.

use twinworm_control::{
    Controller, Output,
    hw::{ErrorKind, ErrorType, Hardware},
    job::Sample,
    run::{MoveRun, Runner},
    telemetry,
};
use twinworm_link::settings::Settings;

/// The readings of a move, as hardware.
struct Readings<'s> {
    samples: &'s [Sample],
    at: usize,
}

impl ErrorType for Readings<'_> {
    type Error = ErrorKind;
}

impl Hardware<f32> for Readings<'_> {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        self.samples
            .get(self.at)
            .map(|s| s.reading.counts)
            .ok_or(ErrorKind::Encoder)
    }
    fn write_torque(&mut self, _: f32) -> Result<(), ErrorKind> {
        Ok(())
    }
    fn read_motor_counts(&mut self) -> Option<Result<i64, ErrorKind>> {
        self.samples
            .get(self.at)
            .and_then(|s| s.reading.motor)
            .map(Ok)
    }
}

/// The full log samples of a move to `target` whose board samples are `samples`, or the
/// first period where the host's replay disagrees with the board.
///
/// # Errors
/// A period whose command or fault the replay does not reproduce (the board does not run the
/// settings it was given), or settings that do not build.
pub fn replay(
    settings: &Settings,
    target: i64,
    samples: &[Sample],
) -> Result<Vec<telemetry::Sample<f64>>, String> {
    let mut controller = settings
        .controller
        .build()
        .map_err(|e| format!("the settings do not build: {e}"))?;
    let supervisor = settings
        .supervisor()
        .map_err(|e| format!("the settings do not build: {e}"))?;
    let mut runner = Runner::new(supervisor);
    let mut hw = Readings { samples, at: 0 };
    let mut run = MoveRun::start(target, samples.len() as u32);
    let mut out = Vec::with_capacity(samples.len());
    while let Some((tick, t)) = run.tick(&mut runner, &mut hw, &mut controller) {
        let board = samples
            .get(tick as usize)
            .ok_or("a period past the samples")?;
        if f64::from(t.output.torque).to_bits() != board.torque.to_bits() || t.fault != board.fault
        {
            return Err(format!(
                "the host's replay of the board's move disagrees at period {tick}: torque {} \
                 against the board's {}, fault {:?} against {:?}",
                t.output.torque, board.torque, t.fault, board.fault
            ));
        }
        out.push(telemetry::Sample {
            tick,
            target,
            counts: t.counts,
            output: widen(&t.output),
            fault: t.fault,
        });
        hw.at += 1;
    }
    let _ = controller.target();
    Ok(out)
}

/// An `f32` output in `f64` (exact).
fn widen(o: &Output<f32>) -> Output<f64> {
    Output {
        torque: o.torque.into(),
        error: o.error.into(),
        velocity: o.velocity.into(),
        p: o.p.into(),
        d: o.d.into(),
        i: o.i.into(),
        delta_kp: o.delta_kp.into(),
        kp: o.kp.into(),
        kd: o.kd.into(),
        saturation: o.saturation,
    }
}
