//! Where the laboratory's jobs run: a [`Rig`] runs one real-time job (a primitive of
//! `twinworm_control::primitive`, or a supervised move) to its end and hands back every period.
//!
//! Two rigs give the same samples for the same job on the same table:
//! - [`HardwareRig`]: any [`Hardware`] in this process (the simulator, a test double), the job
//!   run by `twinworm_control::job::Running`, period after period;
//! - a board through the link (`twinworm_link::host`), where the same `Running` runs in the
//!   board's control interrupt.
//!
//! The identification ([`crate::identify`]) and the board's Table 1 are sequences of jobs on a
//! `&mut dyn Rig`, so the host-side logic (what to run next, the fits, the logs) is one code
//! path for both.

use twinworm_control::{
    Controller, Real,
    hw::{Error as _, ErrorKind, Hardware},
    job::{Job, NoController, Outcome, Running, Sample, Setup, Ticked},
    primitive::{InvalidPrimitive, MAX_MULTISINE_LEN},
    run::{MoveResult, Runner},
};

/// Why a rig could not run a job.
#[derive(Debug, Clone, PartialEq)]
pub enum RigError {
    /// The job's parameters are out of their domain (named).
    Invalid(InvalidPrimitive),
    /// The rig cannot run this kind of job (a move without a configured controller).
    Unsupported(&'static str),
    /// Stopping the hardware failed.
    Hardware(ErrorKind),
    /// The link to a board failed (what was happening, and why).
    Link(String),
    /// Asked to stop before this job started (the job named): the table is idle.
    Interrupted(&'static str),
}

impl core::fmt::Display for RigError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Invalid(e) => e.fmt(f),
            Self::Unsupported(why) => f.write_str(why),
            Self::Hardware(kind) => write!(f, "the hardware failed to stop: {kind}"),
            Self::Link(why) => f.write_str(why),
            Self::Interrupted(job) => {
                write!(
                    f,
                    "interrupted before a {job} job started: the table is idle"
                )
            }
        }
    }
}

impl std::error::Error for RigError {}

impl From<InvalidPrimitive> for RigError {
    fn from(e: InvalidPrimitive) -> Self {
        Self::Invalid(e)
    }
}

/// Runs jobs on a table.
pub trait Rig {
    /// The table's period, encoder resolution and torque limit.
    fn setup(&self) -> Setup;

    /// The wheel-side angle of one motor-encoder count, rad, when the table has one.
    fn motor_rad_per_count(&self) -> Option<f64>;

    /// Runs `job` to its end, handing every period to `sample` in order.
    ///
    /// # Errors
    /// A job the rig refuses, or a failed link. A job that starts and then fails (a fault,
    /// a pulse that did not travel) is not an error: its [`Outcome`] says how it ended.
    fn run(&mut self, job: &Job, sample: &mut dyn FnMut(&Sample))
    -> Result<Outcome<f64>, RigError>;

    /// Stops the table: zero torque, and the actuator disabled where the hardware can (the
    /// next job enables it again).
    ///
    /// # Errors
    /// The hardware or the link failed.
    fn stop(&mut self) -> Result<(), RigError>;
}

/// One period of a track's multisine, tabulated for the run (empty without one).
///
/// # Errors
/// A multisine longer than a board's table ([`MAX_MULTISINE_LEN`]).
pub fn excitation(job: &Job) -> Result<Vec<f64>, RigError> {
    let Job::Track(track) = job else {
        return Ok(Vec::new());
    };
    let Some(m) = &track.multisine else {
        return Ok(Vec::new());
    };
    m.validate()?;
    let n = (m.len as usize).min(MAX_MULTISINE_LEN);
    let mut table = vec![0.0; n];
    m.fill(0, &mut table);
    Ok(table)
}

/// The same summary in `f64` (exact: every `f32` is an `f64`).
pub fn widen<F: Real>(o: Outcome<F>) -> Outcome<f64> {
    Outcome {
        ticks: o.ticks,
        last: o.last,
        end: o.end,
        summary: o.summary.map(|s| MoveResult {
            target: s.target,
            final_counts: s.final_counts,
            final_error: s.final_error,
            settling_tick: s.settling_tick,
            overshoot: s.overshoot,
            limit_cycle: s.limit_cycle,
            final_kp: s.final_kp.to_f64(),
            fault: s.fault,
            ticks: s.ticks,
        }),
        hash: o.hash,
    }
}

/// A [`Rig`] over hardware in this process, with the board's float `F` (`f64` on the host,
/// `f32` to reproduce a board bit for bit) and, for moves, a controller under `runner`.
pub struct HardwareRig<'h, F: Real, H: Hardware<F> + ?Sized, C: Controller<F>> {
    hw: &'h mut H,
    setup: Setup,
    motor_rad_per_count: Option<f64>,
    /// The loop of moves: its supervisor.
    pub runner: Runner<F>,
    /// The controller of moves.
    pub controller: Option<C>,
    idle: NoController,
}

impl<'h, F: Real, H: Hardware<F> + ?Sized> HardwareRig<'h, F, H, NoController> {
    /// A rig for primitives only (moves are refused).
    pub fn new(hw: &'h mut H, setup: Setup, motor_rad_per_count: Option<f64>) -> Self {
        Self {
            hw,
            setup,
            motor_rad_per_count,
            runner: Runner::default(),
            controller: None,
            idle: NoController,
        }
    }
}

impl<'h, F: Real, H: Hardware<F> + ?Sized, C: Controller<F>> HardwareRig<'h, F, H, C> {
    /// A rig whose moves run `controller` under `runner`.
    pub fn with_controller(
        hw: &'h mut H,
        setup: Setup,
        motor_rad_per_count: Option<f64>,
        runner: Runner<F>,
        controller: C,
    ) -> Self {
        Self {
            hw,
            setup,
            motor_rad_per_count,
            runner,
            controller: Some(controller),
            idle: NoController,
        }
    }

    /// The hardware.
    pub fn hardware(&mut self) -> &mut H {
        self.hw
    }
}

impl<F: Real, H: Hardware<F> + ?Sized, C: Controller<F>> Rig for HardwareRig<'_, F, H, C> {
    fn setup(&self) -> Setup {
        self.setup
    }

    fn motor_rad_per_count(&self) -> Option<f64> {
        self.motor_rad_per_count
    }

    fn run(
        &mut self,
        job: &Job,
        sample: &mut dyn FnMut(&Sample),
    ) -> Result<Outcome<f64>, RigError> {
        let table = excitation(job)?;
        let mut running = Running::<F>::start(job, &self.setup)?;
        let controller: &mut dyn Controller<F> = match (&mut self.controller, job) {
            (Some(c), _) => c,
            (None, Job::Move(_)) => {
                return Err(RigError::Unsupported(
                    "a move needs a configured controller",
                ));
            }
            // Primitives never call the controller.
            (None, _) => &mut self.idle,
        };
        loop {
            match running.tick(self.hw, &mut self.runner, controller, &table) {
                Ticked::Sample(s) => sample(&s),
                Ticked::Finished(outcome) => return Ok(widen(outcome)),
            }
        }
    }

    fn stop(&mut self) -> Result<(), RigError> {
        self.hw.stop().map_err(|e| RigError::Hardware(e.kind()))
    }
}
