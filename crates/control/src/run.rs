//! The closed loop: one tick, and one move of a given length.
//!
//! A tick reads the encoder, runs the controller, lets the [`Supervisor`] check the result and
//! writes the torque, or zero once a fault is latched (in the same tick). A move sets the
//! target, runs a window of ticks and summarises it in a [`MoveResult`].
//!
//! **Limit cycle rule.** In the second half of the window, take the sign of the error at
//! every tick where `|e| ≥ 2` counts; a limit cycle is two or more changes of that sign: the
//! table crossed the target band and came back, still oscillating late in the move. A single
//! late overshoot that then settles is not one.

use crate::{
    Real,
    controller::{Controller, Output},
    hw::{Error as _, Hardware},
    supervisor::{FaultCause, Supervisor},
    telemetry::{Sample, Sink},
};

/// What one tick did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Tick<F> {
    /// Encoder reading, counts (the last good one if the read failed).
    pub counts: i64,
    /// The motor encoder's reading, on hardware that has one (`None` in a period that
    /// latched a fault).
    pub motor: Option<i64>,
    /// The controller's output; `torque` is what was commanded (0 under a fault).
    pub output: Output<F>,
    /// The latched fault, if any.
    pub fault: Option<FaultCause>,
}

/// Summary of one move.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveResult<F> {
    /// Target, counts.
    pub target: i64,
    /// Encoder reading at the end of the window, counts.
    pub final_counts: i64,
    /// `target − final_counts`, counts.
    pub final_error: i64,
    /// First tick from which `|e| ≤ 1` count held to the end of the window; `None` if never.
    pub settling_tick: Option<u32>,
    /// Largest travel past the target, counts (≥ 0).
    pub overshoot: i64,
    /// Whether the limit cycle rule of this module fired.
    pub limit_cycle: bool,
    /// Proportional gain at the end of the window, N·m/rad.
    pub final_kp: F,
    /// The first tick at which a fault was latched, and its cause.
    pub fault: Option<(u32, FaultCause)>,
    /// Ticks run.
    pub ticks: u32,
}

/// A sink error, with the result of the move that went on regardless.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SinkFailure<E, F> {
    /// The first error the sink returned.
    pub error: E,
    /// The move, which was completed: control never depends on logging.
    pub result: MoveResult<F>,
}

impl<E: core::fmt::Display, F> core::fmt::Display for SinkFailure<E, F> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "telemetry sink failed: {}", self.error)
    }
}

impl<E: core::fmt::Display + core::fmt::Debug, F: core::fmt::Debug> core::error::Error
    for SinkFailure<E, F>
{
}

/// Drives hardware with a controller under a supervisor.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Runner<F> {
    /// The fault latch and its limits.
    pub supervisor: Supervisor<F>,
    last_counts: i64,
}

impl<F: Real> Default for Runner<F> {
    fn default() -> Self {
        Self::new(Supervisor::default())
    }
}

impl<F: Real> Runner<F> {
    /// A runner with the given supervisor.
    pub const fn new(supervisor: Supervisor<F>) -> Self {
        Self {
            supervisor,
            last_counts: 0,
        }
    }

    /// One control period.
    pub fn tick<H, C>(&mut self, hw: &mut H, controller: &mut C) -> Tick<F>
    where
        H: Hardware<F> + ?Sized,
        C: Controller<F> + ?Sized,
    {
        if let Some(fault) = self.supervisor.fault() {
            return self.stopped(hw, Output::default(), fault);
        }
        let counts = match hw.read_counts() {
            Ok(counts) => counts,
            Err(e) => {
                let fault = self.supervisor.latch(FaultCause::Hardware(e.kind()));
                return self.stopped(hw, Output::default(), fault);
            }
        };
        self.last_counts = counts;
        // The motor's own encoder, on hardware that has one (never on the default path).
        let motor = match hw.read_motor_counts() {
            None => None,
            Some(Ok(motor)) => Some(motor),
            Some(Err(e)) => {
                let fault = self.supervisor.latch(FaultCause::Hardware(e.kind()));
                return self.stopped(hw, Output::default(), fault);
            }
        };
        let output = controller.update(counts);
        if let Some(fault) = self.supervisor.check(controller.target(), counts, &output) {
            return self.stopped(hw, output, fault);
        }
        // After the wheel's own checks, so that a jump is reported as one.
        if let Some(fault) = motor.and_then(|m| self.supervisor.check_motor(counts, m)) {
            return self.stopped(hw, output, fault);
        }
        if let Err(e) = hw.write_torque(output.torque) {
            let fault = self.supervisor.latch(FaultCause::Hardware(e.kind()));
            return self.stopped(hw, output, fault);
        }
        Tick {
            counts,
            motor,
            output,
            fault: None,
        }
    }

    /// Commands zero torque (best effort: a failing actuator cannot be helped from here).
    fn stopped<H: Hardware<F> + ?Sized>(
        &mut self,
        hw: &mut H,
        output: Output<F>,
        fault: FaultCause,
    ) -> Tick<F> {
        let _ = hw.stop();
        Tick {
            counts: self.last_counts,
            motor: None,
            output: Output {
                torque: F::zero(),
                ..output
            },
            fault: Some(fault),
        }
    }

    /// Runs a move to `target` for `ticks` periods, recording every tick into `sink`.
    ///
    /// The move always runs to its end; a sink error is returned with the completed result.
    pub fn run_move<H, C, S>(
        &mut self,
        hw: &mut H,
        controller: &mut C,
        target: i64,
        ticks: u32,
        sink: &mut S,
    ) -> Result<MoveResult<F>, SinkFailure<S::Error, F>>
    where
        H: Hardware<F> + ?Sized,
        C: Controller<F> + ?Sized,
        S: Sink<F> + ?Sized,
    {
        let mut run = MoveRun::start(target, ticks);
        let mut sink_error = None;
        while let Some((tick, t)) = run.tick(self, hw, controller) {
            if sink_error.is_none() {
                let sample = Sample {
                    tick,
                    target,
                    counts: t.counts,
                    output: t.output,
                    fault: t.fault,
                };
                sink_error = sink.record(&sample).err();
            }
        }
        let result = run.finish();
        match sink_error {
            None => Ok(result),
            Some(error) => Err(SinkFailure { error, result }),
        }
    }
}

/// A move under way, one period at a time: what [`Runner::run_move`] loops over, for a
/// caller that must return between periods (a board's timer interrupt).
///
/// ```
/// use twinworm_control::{fuzzy2, hw::mock::{Mock, Transaction}, run::{MoveRun, Runner}};
///
/// let mut controller = fuzzy2::Config::<f32>::default().build()?;
/// let expected = [Transaction::read(0), Transaction::write(0.0)];
/// let mut board = Mock::new(&expected);
/// let mut runner = Runner::default();
/// let mut run = MoveRun::start(0, 1);
/// while run.tick(&mut runner, &mut board, &mut controller).is_some() {}
/// assert_eq!(run.finish().final_error, 0);
/// # Ok::<(), twinworm_control::ConfigError>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveRun<F> {
    summary: Summary<F>,
    next: u32,
}

impl<F: Real> MoveRun<F> {
    /// A move of `ticks` periods to `target` (counts); its first period sets the
    /// controller's target.
    pub fn start(target: i64, ticks: u32) -> Self {
        Self {
            summary: Summary::new(target, ticks),
            next: 0,
        }
    }

    /// Runs the next period through `runner`; `None` once the window is over.
    pub fn tick<H, C>(
        &mut self,
        runner: &mut Runner<F>,
        hw: &mut H,
        controller: &mut C,
    ) -> Option<(u32, Tick<F>)>
    where
        H: Hardware<F> + ?Sized,
        C: Controller<F> + ?Sized,
    {
        if self.next >= self.summary.ticks {
            return None;
        }
        let tick = self.next;
        if tick == 0 {
            controller.set_target(self.summary.target);
        }
        let t = runner.tick(hw, controller);
        self.summary.observe(tick, &t);
        self.next += 1;
        Some((tick, t))
    }

    /// Periods run so far.
    pub const fn ticks_run(&self) -> u32 {
        self.next
    }

    /// The move's summary (of the periods run so far, if it is cut short).
    pub fn finish(&self) -> MoveResult<F> {
        let mut summary = self.summary;
        summary.ticks = self.next;
        summary.finish()
    }
}

/// Online bookkeeping of a move.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Summary<F> {
    target: i64,
    ticks: u32,
    start: Option<i64>,
    /// The last period's reading and `Kp` (what the summary reports of it; a copy of the
    /// whole period would cost every tick a copy of the controller's output).
    last: Option<(i64, F)>,
    last_outside_band: Option<u32>,
    overshoot: i64,
    late_sign: i8,
    late_reversals: u32,
    fault: Option<(u32, FaultCause)>,
}

impl<F: Real> Summary<F> {
    fn new(target: i64, ticks: u32) -> Self {
        Self {
            target,
            ticks,
            start: None,
            last: None,
            last_outside_band: None,
            overshoot: 0,
            late_sign: 0,
            late_reversals: 0,
            fault: None,
        }
    }

    fn observe(&mut self, tick: u32, t: &Tick<F>) {
        let start = *self.start.get_or_insert(t.counts);
        let error = self.target.saturating_sub(t.counts);
        if error.unsigned_abs() > 1 {
            self.last_outside_band = Some(tick);
        }
        let direction = self.target.saturating_sub(start).signum();
        self.overshoot = self.overshoot.max(
            t.counts
                .saturating_sub(self.target)
                .saturating_mul(direction),
        );
        if tick >= self.ticks / 2 && error.unsigned_abs() >= 2 {
            let sign = error.signum() as i8;
            if self.late_sign != 0 && sign != self.late_sign {
                self.late_reversals += 1;
            }
            self.late_sign = sign;
        }
        if self.fault.is_none() {
            self.fault = t.fault.map(|cause| (tick, cause));
        }
        self.last = Some((t.counts, t.output.kp));
    }

    fn finish(self) -> MoveResult<F> {
        let (final_counts, final_kp) = self.last.unwrap_or((self.start.unwrap_or(0), F::zero()));
        let final_error = self.target.saturating_sub(final_counts);
        let settling_tick = match self.last_outside_band {
            _ if final_error.unsigned_abs() > 1 => None,
            None => Some(0),
            Some(k) => Some(k + 1),
        };
        MoveResult {
            target: self.target,
            final_counts,
            final_error,
            settling_tick,
            overshoot: self.overshoot,
            limit_cycle: self.late_reversals >= 2,
            final_kp,
            fault: self.fault,
            ticks: self.ticks,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        hw::{
            ErrorKind,
            mock::{Mock, Transaction},
        },
        pd,
        telemetry::Discard,
    };

    #[test]
    fn a_read_error_commands_zero_in_the_same_tick_and_after() {
        let expected = [
            Transaction::read(0),
            Transaction::write_near(0.0, 1e3), // healthy tick: some torque
            Transaction::Read(Err(ErrorKind::Encoder)),
            Transaction::write(0.0), // same tick: zero
            Transaction::write(0.0), // latched: zero, without reading
        ];
        let mut hw = Mock::<f64>::new(&expected);
        let mut pd = pd::Config::default().build().unwrap();
        pd.set_target(0);
        let mut runner = Runner::default();
        assert_eq!(runner.tick(&mut hw, &mut pd).fault, None);
        assert_eq!(
            runner.tick(&mut hw, &mut pd).fault,
            Some(FaultCause::Hardware(ErrorKind::Encoder))
        );
        let t = runner.tick(&mut hw, &mut pd);
        assert_eq!(
            (t.fault, t.output.torque),
            (Some(FaultCause::Hardware(ErrorKind::Encoder)), 0.0)
        );
        assert_eq!(hw.done(), Ok(()));
    }

    #[test]
    fn a_nan_command_is_never_written() {
        let expected = [Transaction::read(0), Transaction::write(0.0)];
        let mut hw = Mock::<f64>::new(&expected);
        struct Broken;
        impl Controller<f64> for Broken {
            fn set_target(&mut self, _: i64) {}
            fn target(&self) -> i64 {
                0
            }
            fn update(&mut self, _: i64) -> Output<f64> {
                Output {
                    torque: f64::NAN,
                    ..Output::default()
                }
            }
        }
        let mut runner = Runner::default();
        let t = runner.tick(&mut hw, &mut Broken);
        assert_eq!(t.fault, Some(FaultCause::NonFinite));
        assert_eq!(hw.done(), Ok(()));
    }

    #[test]
    fn summary_detects_sustained_oscillation_but_not_one_overshoot() {
        let run = |errors: &[i64]| {
            let mut s = Summary::<f64>::new(0, errors.len() as u32);
            for (k, e) in errors.iter().enumerate() {
                let t = Tick {
                    counts: -e,
                    motor: None,
                    output: Output::default(),
                    fault: None,
                };
                s.observe(k as u32, &t);
            }
            s.finish()
        };
        let oscillating = [5, 5, 5, 5, 3, -3, 3, -3];
        assert!(run(&oscillating).limit_cycle);
        let one_overshoot = [5, 5, 5, 5, 3, -3, 0, 0];
        let r = run(&one_overshoot);
        assert!(!r.limit_cycle);
        assert_eq!(r.settling_tick, Some(6));
        assert_eq!(r.final_error, 0);
    }

    #[test]
    fn a_failing_sink_does_not_stop_the_move() {
        struct Full;
        impl Sink<f64> for Full {
            type Error = &'static str;
            fn record(&mut self, _: &Sample<f64>) -> Result<(), &'static str> {
                Err("disk full")
            }
        }
        let expected = [
            Transaction::read(0),
            Transaction::write(0.0),
            Transaction::read(0),
            Transaction::write(0.0),
        ];
        let mut hw = Mock::<f64>::new(&expected);
        let mut pd = pd::Config::default().build().unwrap();
        let mut runner = Runner::default();
        let err = runner
            .run_move(&mut hw, &mut pd, 0, 2, &mut Full)
            .unwrap_err();
        assert_eq!((err.error, err.result.ticks), ("disk full", 2));
        assert_eq!(hw.done(), Ok(()));
        let ok = runner.run_move(
            &mut Mock::<f64>::new(&expected),
            &mut pd,
            0,
            2,
            &mut Discard,
        );
        assert!(ok.is_ok());
    }
}
