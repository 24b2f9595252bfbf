//! One job at a time on the hardware: a [primitive experiment](crate::primitive) or a
//! supervised move, run one period per call, each period reported as a [`Sample`].
//!
//! This is the real-time half of every experiment: a board runs it from its control
//! interrupt (`twinworm-link`'s service), the laboratory runs it in a loop over the simulator.
//! The same [`Running::tick`] runs in both, so a job gives the same samples, bit for bit, on
//! the simulator in-process and on a board whose hardware is that simulator.
//!
//! Per period, for a primitive: read the encoders, let the primitive decide, then write its
//! torque (in the board's float `F`, clamped to the torque limit). A read or write error, a
//! non-finite torque or a reading beyond ±2⁵² counts stops the hardware
//! ([`Hardware::stop`]) and ends the job with [`End::Fault`]. A move is [`MoveRun`]'s period
//! under the caller's [`Runner`] (its supervisor, monitor included).

use crate::{
    Controller, Real,
    hash::TrajectoryHash,
    hw::{Error as _, Hardware},
    primitive::{
        self, Breakaway, Failure, Hold, InvalidPrimitive, Position, Pulse, Reading, Step, Track,
    },
    run::{MoveResult, MoveRun, Runner},
    supervisor::FaultCause,
};

/// Largest encoder reading a primitive accepts, counts (±2⁵²: any difference of two
/// readings, and its product with a direction, stays exact in `i64` and `f64`).
pub const MAX_COUNTS: i64 = 1 << 52;

/// A supervised move of the configured controller to `target` for `ticks` periods (the
/// Table 1 protocol's window).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub struct MoveJob {
    /// Target, counts.
    pub target: i64,
    /// Periods of the window (≥ 1).
    pub ticks: u32,
}

/// Something to run on the hardware.
#[derive(Debug, Clone, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
#[allow(clippy::large_enum_variant)] // jobs are few and short-lived; boxing needs an allocator
pub enum Job {
    /// Zero torque.
    Hold(Hold),
    /// PD positioning until still.
    Position(Position),
    /// A torque pulse with brake.
    Pulse(Pulse),
    /// A constant-velocity sweep, optionally with a multisine.
    Track(Track),
    /// A torque ramp to breakaway.
    Breakaway(Breakaway),
    /// A supervised move of the configured controller.
    Move(MoveJob),
}

impl Job {
    /// Checks the job's parameters (a move also needs a configured controller: the caller's).
    ///
    /// # Errors
    /// The first field out of its domain.
    pub fn validate(&self) -> Result<(), InvalidPrimitive> {
        match self {
            Self::Hold(p) => p.validate(),
            Self::Position(p) => p.validate(),
            Self::Pulse(p) => p.validate(),
            Self::Track(p) => p.validate(),
            Self::Breakaway(p) => p.validate(),
            Self::Move(m) => {
                primitive::ticks(m.ticks, "ticks")?;
                if m.target.unsigned_abs() > MAX_COUNTS as u64 {
                    return Err(InvalidPrimitive { field: "target" });
                }
                Ok(())
            }
        }
    }

    /// A one-word name for logs.
    pub const fn name(&self) -> &'static str {
        match self {
            Self::Hold(_) => "hold",
            Self::Position(_) => "position",
            Self::Pulse(_) => "pulse",
            Self::Track(_) => "track",
            Self::Breakaway(_) => "breakaway",
            Self::Move(_) => "move",
        }
    }
}

/// What the hardware is: its period, encoder resolution and torque limit, as a primitive
/// needs them.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setup {
    /// Control period, s.
    pub period: f64,
    /// Wheel encoder resolution, rad per count.
    pub rad_per_count: f64,
    /// Largest torque a primitive commands, N·m (its commands are clamped to `±` this).
    pub torque_limit: f64,
}

/// One period of a job, as recorded.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Period within the job, from 0.
    pub tick: u32,
    /// What the encoders read.
    pub reading: Reading,
    /// The torque written, N·m (exactly the value in the board's float; 0 under a fault).
    pub torque: f64,
    /// The controller's `Kp` in force, N·m/rad (moves), or 0 (primitives).
    pub kp: f64,
    /// The primitive's phase (0 for a move).
    pub phase: u8,
    /// The loop's latched fault, if any.
    pub fault: Option<FaultCause>,
}

/// How a job ended.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "serde", derive(serde::Serialize, serde::Deserialize))]
pub enum End {
    /// It ran to its end.
    Completed,
    /// A primitive could not be carried out.
    Failed(Failure),
    /// The hardware or the supervisor stopped it.
    Fault(FaultCause),
    /// An encoder read `counts`, beyond ±[`MAX_COUNTS`] (the hardware was stopped).
    Beyond {
        /// The reading, counts.
        counts: i64,
    },
}

/// What a finished job reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome<F> {
    /// Periods that wrote a command.
    pub ticks: u32,
    /// The reading of the period that ended the job (nothing was written in it; the next job
    /// starts from here).
    pub last: Reading,
    /// How it ended.
    pub end: End,
    /// A move's summary.
    pub summary: Option<MoveResult<F>>,
    /// The trajectory's [`TrajectoryHash`].
    pub hash: u64,
}

/// What one call to [`Running::tick`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Ticked<F> {
    /// A period ran.
    Sample(Sample),
    /// The job is over (in this period, nothing was written).
    Finished(Outcome<F>),
}

/// A primitive under way.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one job at a time, in place; no allocator to box it
enum Primitive {
    Hold(primitive::Holding),
    Position(primitive::Positioning),
    Pulse(primitive::Pulsing),
    Track(primitive::Tracking),
    Breakaway(primitive::Breaking),
}

#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)]
enum Kind<F> {
    Primitive(Primitive),
    Move(MoveRun<F>),
}

/// A job under way.
#[derive(Debug, Clone, PartialEq)]
pub struct Running<F> {
    kind: Kind<F>,
    setup: Setup,
    ticks: u32,
    hash: TrajectoryHash,
    last: Reading,
    finished: Option<Outcome<F>>,
}

impl<F: Real> Running<F> {
    /// Starts `job` on hardware described by `setup` (a move sets its controller's target in
    /// its first period).
    ///
    /// # Errors
    /// The job's first field out of its domain.
    pub fn start(job: &Job, setup: &Setup) -> Result<Self, InvalidPrimitive> {
        job.validate()?;
        let (t, q) = (setup.period, setup.rad_per_count);
        let primitive = |p| Kind::Primitive(p);
        let kind = match job {
            Job::Hold(p) => primitive(Primitive::Hold(primitive::Holding::new(p))),
            Job::Position(p) => {
                primitive(Primitive::Position(primitive::Positioning::new(p, t, q)))
            }
            Job::Pulse(p) => primitive(Primitive::Pulse(primitive::Pulsing::new(p))),
            Job::Track(p) => primitive(Primitive::Track(primitive::Tracking::new(p, t, q))),
            Job::Breakaway(p) => primitive(Primitive::Breakaway(primitive::Breaking::new(p, q))),
            Job::Move(m) => Kind::Move(MoveRun::start(m.target, m.ticks)),
        };
        Ok(Self {
            kind,
            setup: *setup,
            ticks: 0,
            hash: TrajectoryHash::new(),
            last: Reading::default(),
            finished: None,
        })
    }

    /// Whether the job is over.
    pub const fn is_finished(&self) -> bool {
        self.finished.is_some()
    }

    /// Periods run so far.
    pub const fn ticks(&self) -> u32 {
        self.ticks
    }

    /// One period on `hw`: a move runs through `runner` with `controller`; a track's
    /// multisine takes its values from `excitation` (one period of it, indexed modulo its
    /// length; an empty table gives 0). Once finished, every call returns the outcome again.
    pub fn tick<H, C>(
        &mut self,
        hw: &mut H,
        runner: &mut Runner<F>,
        controller: &mut C,
        excitation: &[f64],
    ) -> Ticked<F>
    where
        H: Hardware<F> + ?Sized,
        C: Controller<F> + ?Sized,
    {
        if let Some(outcome) = self.finished {
            return Ticked::Finished(outcome);
        }
        match &mut self.kind {
            Kind::Move(run) => match run.tick(runner, hw, controller) {
                Some((tick, t)) => {
                    let torque = t.output.torque.to_f64();
                    self.hash.observe(t.counts, torque);
                    self.ticks += 1;
                    self.last = Reading {
                        counts: t.counts,
                        motor: t.motor,
                    };
                    Ticked::Sample(Sample {
                        tick,
                        reading: self.last,
                        torque,
                        kp: t.output.kp.to_f64(),
                        phase: 0,
                        fault: t.fault,
                    })
                }
                None => {
                    // A move leaves its last command applied: the table idles at zero torque.
                    let _ = hw.write_torque(F::zero());
                    let summary = run.finish();
                    let end = match summary.fault {
                        Some((_, cause)) => End::Fault(cause),
                        None => End::Completed,
                    };
                    self.finish(end, Some(summary))
                }
            },
            Kind::Primitive(_) => self.primitive_tick(hw, excitation),
        }
    }

    fn primitive_tick<H: Hardware<F> + ?Sized>(
        &mut self,
        hw: &mut H,
        excitation: &[f64],
    ) -> Ticked<F> {
        let reading = match read(hw) {
            Ok(r) => r,
            Err(end) => {
                let _ = hw.stop();
                return self.finish(end, None);
            }
        };
        self.last = reading;
        let Kind::Primitive(p) = &mut self.kind else {
            return self.finish(End::Completed, None);
        };
        let step = match p {
            Primitive::Hold(p) => p.step(),
            Primitive::Position(p) => p.step(&reading),
            Primitive::Pulse(p) => p.step(&reading),
            Primitive::Track(p) => p.step(&reading, |k| excitation_at(excitation, k)),
            Primitive::Breakaway(p) => p.step(&reading),
        };
        let (torque, phase) = match step {
            Step::Command { torque, phase } => (torque, phase),
            Step::Done => return self.finish(End::Completed, None),
            Step::Failed(why) => return self.finish(End::Failed(why), None),
        };
        if !torque.is_finite() {
            let _ = hw.stop();
            return self.finish(End::Fault(FaultCause::NonFinite), None);
        }
        let limit = self.setup.torque_limit;
        let command = F::of(primitive::clamp(torque, -limit, limit));
        if let Err(e) = hw.write_torque(command) {
            let _ = hw.stop();
            return self.finish(End::Fault(FaultCause::Hardware(e.kind())), None);
        }
        let torque = command.to_f64();
        self.hash.observe(reading.counts, torque);
        let tick = self.ticks;
        self.ticks += 1;
        Ticked::Sample(Sample {
            tick,
            reading,
            torque,
            kp: 0.0,
            phase,
            fault: None,
        })
    }

    fn finish(&mut self, end: End, summary: Option<MoveResult<F>>) -> Ticked<F> {
        let outcome = Outcome {
            ticks: self.ticks,
            last: self.last,
            end,
            summary,
            hash: self.hash.finish(),
        };
        self.finished = Some(outcome);
        Ticked::Finished(outcome)
    }

    /// Ends the job now (a stop from the host, the link's watchdog): the caller has stopped
    /// the hardware. Returns the outcome, ending in `end`.
    pub fn abort(&mut self, end: End) -> Outcome<F> {
        if let Some(outcome) = self.finished {
            return outcome;
        }
        let summary = match &self.kind {
            Kind::Move(run) => Some(run.finish()),
            Kind::Primitive(_) => None,
        };
        let outcome = Outcome {
            ticks: self.ticks,
            last: self.last,
            end,
            summary,
            hash: self.hash.finish(),
        };
        self.finished = Some(outcome);
        outcome
    }
}

/// The controller of jobs that need none: primitives never call it, and a move with it does
/// nothing (zero torque).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct NoController;

impl<F: Real> Controller<F> for NoController {
    fn set_target(&mut self, _: i64) {}
    fn target(&self) -> i64 {
        0
    }
    fn update(&mut self, _: i64) -> crate::Output<F> {
        crate::Output::default()
    }
}

/// The multisine's `k`-th value from one period of it (0 for an empty table).
fn excitation_at(table: &[f64], k: usize) -> f64 {
    match table.len() {
        0 => 0.0,
        n => table.get(k % n).copied().unwrap_or(0.0),
    }
}

/// Reads both encoders, each within ±[`MAX_COUNTS`].
fn read<F: Real, H: Hardware<F> + ?Sized>(hw: &mut H) -> Result<Reading, End> {
    let hardware = |e: H::Error| End::Fault(FaultCause::Hardware(e.kind()));
    let checked = |c: i64| {
        if c.unsigned_abs() > MAX_COUNTS as u64 {
            Err(End::Beyond { counts: c })
        } else {
            Ok(c)
        }
    };
    let counts = checked(hw.read_counts().map_err(hardware)?)?;
    let motor = match hw.read_motor_counts() {
        None => None,
        Some(m) => Some(checked(m.map_err(hardware)?)?),
    };
    Ok(Reading { counts, motor })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::hw::{
        ErrorKind,
        mock::{Mock, Transaction},
    };

    fn setup() -> Setup {
        Setup {
            period: 1e-3,
            rad_per_count: core::f64::consts::TAU / 200_000.0,
            torque_limit: 180.0,
        }
    }

    #[test]
    fn a_hold_writes_zero_then_ends_on_the_next_reading() {
        let expected = [
            Transaction::read(5),
            Transaction::write(0.0),
            Transaction::read(5),
            Transaction::write(0.0),
            Transaction::read(6),
        ];
        let mut hw = Mock::<f64>::new(&expected);
        let mut pd = crate::pd::Config::<f64>::default().build().unwrap();
        let job = Job::Hold(Hold { ticks: 2 });
        let mut run = Running::<f64>::start(&job, &setup()).unwrap();
        let mut runner = Runner::default();
        let mut samples = 0;
        let outcome = loop {
            match run.tick(&mut hw, &mut runner, &mut pd, &[]) {
                Ticked::Sample(_) => samples += 1,
                Ticked::Finished(o) => break o,
            }
        };
        assert_eq!((samples, outcome.ticks, outcome.last.counts), (2, 2, 6));
        assert_eq!(outcome.end, End::Completed);
        assert_eq!(hw.done(), Ok(()));
    }

    #[test]
    fn a_failed_read_stops_the_hardware_and_ends_the_job() {
        let expected = [
            Transaction::Read(Err(ErrorKind::Encoder)),
            Transaction::write(0.0),
        ];
        let mut hw = Mock::<f64>::new(&expected);
        let mut pd = crate::pd::Config::<f64>::default().build().unwrap();
        let job = Job::Hold(Hold { ticks: 5 });
        let mut run = Running::<f64>::start(&job, &setup()).unwrap();
        let t = run.tick(&mut hw, &mut Runner::default(), &mut pd, &[]);
        assert!(matches!(
            t,
            Ticked::Finished(Outcome {
                end: End::Fault(FaultCause::Hardware(ErrorKind::Encoder)),
                ..
            })
        ));
        assert_eq!(hw.done(), Ok(()));
    }

    #[test]
    fn a_bad_job_is_refused_with_its_field() {
        let job = Job::Hold(Hold { ticks: 0 });
        let e = Running::<f64>::start(&job, &setup()).unwrap_err();
        assert_eq!(e.field, "ticks");
    }
}
