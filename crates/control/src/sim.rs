//! The twin-worm simulator as [`Hardware`], and the one move protocol every experiment runs.
//!
//! A write holds the torque for one control period and advances the plant by that period; the
//! next read returns the encoder at the end of it. A non-finite command is refused with
//! [`ErrorKind::InvalidCommand`] and leaves the plant untouched, as the trait's contract says
//! (the loop's supervisor never writes one: it latches a fault and stops instead).
//!
//! # The move protocol
//!
//! A [`Move`] is the unit of every experiment (Table 1, the Python `simulate`, the
//! hardware-in-the-loop scenario, the integration tests): a **fresh** plant seeded for the
//! move, at rest one index step before the target (`θ₀ = target·q − step`, `q` rad per
//! count), the move's friction variation drawn ([`Plant::begin_move`]), then `ticks` control
//! periods of the supervised loop ([`Runner::run_move`]) with a freshly built controller. The
//! final error is read at the end of the window. A failing telemetry sink never changes the
//! move: the result is kept and the sink keeps its error.
//!
//! ```
//! use twinworm_control::{fuzzy2, sim::Move, telemetry::Discard};
//! use twinworm_plant::{Karnopp, Params};
//!
//! let params = Params::default();
//! let step = 1f64.to_radians();
//! let one = Move { target: 50_000, step, ticks: 1500, seed: 7 };
//! let mut controller = fuzzy2::Config::<f64>::default().build()?;
//! let result = one.run::<Karnopp, _, _, _>(&params, &mut controller, &mut Discard)?;
//! assert!(result.final_error.abs() <= 1);
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```

use crate::{
    Controller, Real,
    hw::{Disturb, Disturbance, ErrorKind, ErrorType, Hardware},
    run::{MoveResult, Runner},
    supervisor::Supervisor,
    telemetry::Sink,
};
use twinworm_plant::{Friction, Karnopp, ParamError, Params, Plant, Simulator};

/// One move of the protocol: where it goes, from how far, for how long, with which seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Move {
    /// Target, encoder counts.
    pub target: i64,
    /// Index step: the move starts at rest at `target·q − step`, rad (positive: the table
    /// approaches the target from below).
    pub step: f64,
    /// Control periods in the move window.
    pub ticks: u32,
    /// Seed of the plant for this move (its per-move friction variation).
    pub seed: u64,
}

impl Move {
    /// The fresh plant of this move: seeded, at rest at `target·q − step`, the move's
    /// friction variation drawn.
    ///
    /// # Errors
    /// The plant's parameter error when `params` are invalid.
    pub fn plant<M: Friction>(&self, params: &Params) -> Result<Plant<M>, ParamError> {
        let start = self.target as f64 * params.encoder.rad_per_count() - self.step;
        self.plant_from(params, start)
    }

    /// [`Move::plant`] at rest at another start angle `start` (rad) instead of one step
    /// before the target (the Python `simulate(start=…)`).
    ///
    /// # Errors
    /// The plant's parameter error when `params` are invalid.
    pub fn plant_from<M: Friction>(
        &self,
        params: &Params,
        start: f64,
    ) -> Result<Plant<M>, ParamError> {
        let mut plant = Plant::<M>::with_model_ref(params, self.seed)?;
        plant.reset_to(start);
        plant.begin_move();
        Ok(plant)
    }

    /// Runs `controller` for this move on a fresh plant with friction law `M`, recording
    /// every period into `sink`.
    ///
    /// # Errors
    /// The plant's parameter error when `params` are invalid.
    pub fn run<M, F, C, S>(
        &self,
        params: &Params,
        controller: &mut C,
        sink: &mut S,
    ) -> Result<MoveResult<F>, ParamError>
    where
        M: Friction,
        F: Real,
        C: Controller<F>,
        S: Sink<F>,
    {
        // The plant runs where it was built, inside its `Result`: moving it into a `Sim`
        // costs a second plant-sized (1 KB) stack slot on a microcontroller.
        let mut built = Plant::<M>::with_model_ref(params, self.seed);
        match &mut built {
            Ok(plant) => Ok(self.run_plant(plant, controller, sink)),
            Err(e) => Err(*e),
        }
    }

    /// [`Move::run`] on a plant of any kind ([`Simulator`]: the rigid or the compliant one),
    /// freshly built for this move's seed: places it one step before the target, draws the
    /// move's friction variation, and runs the window.
    pub fn run_plant<P, F, C, S>(&self, plant: P, controller: &mut C, sink: &mut S) -> MoveResult<F>
    where
        P: Simulator,
        F: Real,
        C: Controller<F>,
        S: Sink<F>,
    {
        self.run_plant_supervised(plant, Supervisor::default(), None, controller, sink)
    }

    /// [`Move::run_plant`] under `supervisor` (its monitor built for the plant's model), with
    /// `fault` injected from its period on if given ([`FaultInjector`]): what the loop and
    /// its supervisor make of a failing table.
    ///
    /// [`FaultInjector`]: crate::hw::fault::FaultInjector
    pub fn run_plant_supervised<P, F, C, S>(
        &self,
        plant: P,
        supervisor: Supervisor<F>,
        fault: Option<(crate::hw::fault::Fault, u32)>,
        controller: &mut C,
        sink: &mut S,
    ) -> MoveResult<F>
    where
        P: Simulator,
        F: Real,
        C: Controller<F>,
        S: Sink<F>,
    {
        let mut sim = Sim::new(plant);
        self.prepare(sim.plant_mut());
        self.drive_faulty(&mut sim, supervisor, fault, controller, sink)
    }

    /// At rest at `target·q − step`, the move's friction variation drawn.
    fn prepare<P: Simulator>(&self, plant: &mut P) {
        plant.reset_to(self.target as f64 * plant.rad_per_count() - self.step);
        plant.begin_move();
    }

    /// Runs `controller` for this move's window on `hw` (a [`Sim`] made by [`Move::plant`],
    /// or one wrapped to observe it) under a fresh [`Runner`]. A failing sink never changes
    /// the move: its error stays with the sink and the result is returned all the same.
    pub fn drive<F, H, C, S>(&self, hw: &mut H, controller: &mut C, sink: &mut S) -> MoveResult<F>
    where
        F: Real,
        H: Hardware<F> + ?Sized,
        C: Controller<F>,
        S: Sink<F>,
    {
        self.drive_supervised(hw, Supervisor::default(), controller, sink)
    }

    /// [`Move::drive_supervised`] with `fault` injected from its period on if given
    /// ([`FaultInjector`] around `hw`).
    ///
    /// [`FaultInjector`]: crate::hw::fault::FaultInjector
    pub fn drive_faulty<F, H, C, S>(
        &self,
        hw: &mut H,
        supervisor: Supervisor<F>,
        fault: Option<(crate::hw::fault::Fault, u32)>,
        controller: &mut C,
        sink: &mut S,
    ) -> MoveResult<F>
    where
        F: Real,
        H: Hardware<F> + crate::hw::Disturb,
        C: Controller<F>,
        S: Sink<F>,
    {
        match fault {
            None => self.drive_supervised(hw, supervisor, controller, sink),
            Some((fault, at_period)) => self.drive_supervised(
                &mut crate::hw::fault::FaultInjector::new(hw, fault, at_period),
                supervisor,
                controller,
                sink,
            ),
        }
    }

    /// [`Move::drive`] under `supervisor` instead of the default one.
    pub fn drive_supervised<F, H, C, S>(
        &self,
        hw: &mut H,
        supervisor: Supervisor<F>,
        controller: &mut C,
        sink: &mut S,
    ) -> MoveResult<F>
    where
        F: Real,
        H: Hardware<F> + ?Sized,
        C: Controller<F>,
        S: Sink<F>,
    {
        match Runner::new(supervisor).run_move(hw, controller, self.target, self.ticks, sink) {
            Ok(result) => result,
            Err(failure) => failure.result,
        }
    }
}

/// The position classes of the paper's Table 1, where the targets of the moves lie.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum PositionClass {
    /// Where the static friction rises with position (`dT_s/dθ > 0`), steepest.
    FrictionIncrease,
    /// Where it falls (`dT_s/dθ < 0`), steepest.
    FrictionDecrease,
    /// Uniformly random.
    Random,
}

impl PositionClass {
    /// All three, in table order.
    pub const ALL: [Self; 3] = [Self::FrictionIncrease, Self::FrictionDecrease, Self::Random];

    /// Column title, as in the paper.
    pub fn title(self) -> &'static str {
        match self {
            Self::FrictionIncrease => "Friction increase",
            Self::FrictionDecrease => "Friction decrease",
            Self::Random => "Random position",
        }
    }

    /// The kebab-case name of files and the command line: `friction-increase`, ….
    pub fn name(self) -> &'static str {
        match self {
            Self::FrictionIncrease => "friction-increase",
            Self::FrictionDecrease => "friction-decrease",
            Self::Random => "random",
        }
    }

    /// One word, for console lines: `increase`, `decrease`, `random`.
    pub fn word(self) -> &'static str {
        match self {
            Self::FrictionIncrease => "increase",
            Self::FrictionDecrease => "decrease",
            Self::Random => "random",
        }
    }
}

/// Control periods in a move window of `window` s at period `period` s, rounded to nearest.
#[inline]
pub fn window_ticks(window: f64, period: f64) -> u32 {
    libm::round(window / period) as u32
}

/// The simulated index table as [`Hardware`]: the rigid [`Plant`] with Karnopp friction by
/// default, or any other [`Simulator`] (another friction law, the compliant drive).
#[derive(Debug, Clone)]
pub struct Sim<P = Plant<Karnopp>> {
    plant: P,
}

impl<P> Sim<P> {
    /// Wraps a plant.
    pub fn new(plant: P) -> Self {
        Self { plant }
    }
    /// The plant.
    pub fn plant(&self) -> &P {
        &self.plant
    }
    /// The plant, to move it or change its state between moves.
    pub fn plant_mut(&mut self) -> &mut P {
        &mut self.plant
    }
    /// Gives the plant back.
    pub fn into_inner(self) -> P {
        self.plant
    }
}

impl<P: Simulator> ErrorType for Sim<P> {
    type Error = ErrorKind;
}

impl<F: Real, P: Simulator> Hardware<F> for Sim<P> {
    /// Never fails.
    #[inline]
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        Ok(self.plant.counts())
    }

    /// Applies `torque_nm` for one period; a non-finite torque is refused with
    /// [`ErrorKind::InvalidCommand`] and the plant does not move.
    #[inline]
    fn write_torque(&mut self, torque_nm: F) -> Result<(), ErrorKind> {
        let torque = torque_nm.to_f64();
        if !torque.is_finite() {
            return Err(ErrorKind::InvalidCommand);
        }
        self.plant.step(torque);
        Ok(())
    }

    /// The plant's motor encoder (the compliant drive's rotor), if it has one; never fails.
    #[inline]
    fn read_motor_counts(&mut self) -> Option<Result<i64, ErrorKind>> {
        self.plant.motor_counts().map(|(counts, _)| Ok(counts))
    }
}

impl<P: Simulator> Disturb for Sim<P> {
    fn disturb(&mut self, disturbance: Disturbance) {
        match disturbance {
            Disturbance::FrictionScale(scale) => self.plant.scale_friction(scale),
        }
    }
}
