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
//! move ([`Move::fresh_plant`] for the rigid one), placed at rest one index step before the
//! target (`θ₀ = target·q − step`, `q` rad per count) with the move's friction variation drawn
//! ([`Move::place`]), then `ticks` control periods of the supervised loop ([`Move::drive`],
//! [`Runner::run_move`]) with a freshly built controller, under the [`Options`]' supervisor
//! and with their fault injected if there is one. The final error is read at the end of the
//! window. A failing telemetry sink never changes the move: the result is kept and the sink
//! keeps its error. The paper's step and window are [`PAPER_STEP`] and [`PAPER_WINDOW`]
//! ([`PAPER_WINDOW_TICKS`] periods at the default 1 ms).
//!
//! ```
//! use twinworm_control::{fuzzy2, sim::{self, Move, Options, Sim}, telemetry::Discard};
//! use twinworm_plant::{Karnopp, Params};
//!
//! let params = Params::default();
//! let one = Move { target: 50_000, step: sim::PAPER_STEP, ticks: sim::PAPER_WINDOW_TICKS, seed: 7 };
//! let mut plant = one.fresh_plant::<Karnopp>(&params)?;
//! let mut controller = fuzzy2::Config::<f64>::default().build()?;
//! let result = one.drive(&mut Sim::new(&mut plant), &mut controller, &mut Discard, Options::default());
//! assert!(result.final_error.abs() <= 1);
//! # Ok::<(), Box<dyn core::error::Error>>(())
//! ```

use crate::{
    Controller, Real,
    hw::{
        Disturb, Disturbance, ErrorKind, ErrorType, Hardware,
        fault::{Fault, FaultInjector},
    },
    run::{MoveResult, Runner},
    supervisor::Supervisor,
    telemetry::Sink,
};
use twinworm_plant::{Friction, Karnopp, ParamError, Params, Plant, Simulator};

/// The paper's index step before every target: 1°, rad.
pub const PAPER_STEP: f64 = core::f64::consts::PI / 180.0;

/// The paper's move window, s.
pub const PAPER_WINDOW: f64 = 1.5;

/// Control periods in [`PAPER_WINDOW`] at the default 1 ms period
/// (`window_ticks(PAPER_WINDOW, 1e-3)`).
pub const PAPER_WINDOW_TICKS: u32 = 1_500;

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

/// How a move is driven: under which supervisor, with which fault.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Options<F> {
    /// The loop's supervisor (with a monitor built for the plant's model, if any). Default:
    /// the default limits, no monitor.
    pub supervisor: Supervisor<F>,
    /// A fault injected from the given period on ([`FaultInjector`] around the hardware), or
    /// `None` (default): a healthy table.
    pub fault: Option<(Fault, u32)>,
}

impl<F: Real> Default for Options<F> {
    fn default() -> Self {
        Self {
            supervisor: Supervisor::default(),
            fault: None,
        }
    }
}

impl Move {
    /// The start angle of this move on an encoder of `rad_per_count`: `target·q − step`, rad.
    pub fn start(&self, rad_per_count: f64) -> f64 {
        self.target as f64 * rad_per_count - self.step
    }

    /// Puts `plant` (any [`Simulator`]: the rigid or the compliant one, freshly built with
    /// this move's seed) at the start of this move: at rest at `target·q − step`, the move's
    /// friction variation drawn.
    pub fn place<P: Simulator + ?Sized>(&self, plant: &mut P) {
        Self::place_at(plant, self.start(plant.rad_per_count()));
    }

    /// Puts `plant` at rest at another start angle `start` (rad), the move's friction
    /// variation drawn: how every move begins (the Python `simulate(start=…)`, a board's
    /// simulated table).
    pub fn place_at<P: Simulator + ?Sized>(plant: &mut P, start: f64) {
        plant.reset_to(start);
        plant.begin_move();
    }

    /// The fresh rigid plant of this move with friction law `M`: seeded, [placed](Move::place).
    ///
    /// Returning the plant costs a board one plant-sized (1 KB) stack slot more than building
    /// it in place: there, build it with `Plant::with_model_ref` into a local `Result`, call
    /// [`Move::place`] and drive it inside that `Result`
    /// (`Sim::new(built.as_mut().map_err(|e| *e)?)`).
    ///
    /// # Errors
    /// The plant's parameter error when `params` are invalid.
    pub fn fresh_plant<M: Friction>(&self, params: &Params) -> Result<Plant<M>, ParamError> {
        let mut built = Plant::<M>::with_model_ref(params, self.seed);
        if let Ok(plant) = &mut built {
            self.place(plant);
        }
        built
    }

    /// Runs `controller` for this move's window on `hw` (a [`Sim`] around a placed plant, or
    /// hardware wrapped around one to observe it) under a fresh [`Runner`] with `options`'
    /// supervisor, its fault injected ([`FaultInjector`] around `hw`) if it has one. A failing
    /// sink never changes the move: its error stays with the sink and the result is returned
    /// all the same.
    pub fn drive<F, H, C, S>(
        &self,
        hw: &mut H,
        controller: &mut C,
        sink: &mut S,
        options: Options<F>,
    ) -> MoveResult<F>
    where
        F: Real,
        H: Hardware<F> + Disturb + ?Sized,
        C: Controller<F>,
        S: Sink<F>,
    {
        let mut runner = Runner::new(options.supervisor);
        let run = match options.fault {
            None => runner.run_move(hw, controller, self.target, self.ticks, sink),
            Some((fault, at_period)) => runner.run_move(
                &mut FaultInjector::new(hw, fault, at_period),
                controller,
                self.target,
                self.ticks,
                sink,
            ),
        };
        match run {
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::telemetry::Discard;

    #[test]
    fn the_paper_window_is_its_ticks_at_the_default_period() {
        assert_eq!(
            window_ticks(PAPER_WINDOW, Params::default().period),
            PAPER_WINDOW_TICKS
        );
        assert_eq!(PAPER_STEP.to_bits(), 1f64.to_radians().to_bits());
        // The command line shows and takes the step in degrees: exactly 1 and back.
        assert_eq!(PAPER_STEP.to_degrees(), 1.0);
    }

    #[test]
    fn a_fresh_plant_is_at_rest_one_step_before_the_target() {
        let one = Move {
            target: 50_000,
            step: PAPER_STEP,
            ticks: 3,
            seed: 7,
        };
        let params = Params::default();
        let plant = one.fresh_plant::<Karnopp>(&params).unwrap();
        let q = params.encoder.rad_per_count();
        assert_eq!(plant.wheel_angle(), 50_000.0 * q - PAPER_STEP);
        assert_eq!(plant.wheel_angle(), one.start(q));
        // The same draw as placing a plant built by hand.
        let mut by_hand = Plant::<Karnopp>::new(params, 7).unwrap();
        one.place(&mut by_hand);
        assert_eq!(
            by_hand.static_friction_at(0.3),
            plant.static_friction_at(0.3)
        );
        assert!(
            one.fresh_plant::<Karnopp>(&Params {
                inertia: -1.0,
                ..params
            })
            .is_err()
        );
    }

    /// A fault in the options reaches the loop: a NaN command is latched, a healthy move
    /// is not.
    #[test]
    fn the_options_fault_is_injected() {
        let one = Move {
            target: 50_000,
            step: PAPER_STEP,
            ticks: PAPER_WINDOW_TICKS,
            seed: 7,
        };
        let params = Params::default();
        let run = |fault| {
            let mut plant = one.fresh_plant::<Karnopp>(&params).unwrap();
            let mut controller = crate::pd::Config::<f64>::default().build().unwrap();
            let options = Options {
                fault,
                ..Options::default()
            };
            one.drive(
                &mut Sim::new(&mut plant),
                &mut controller,
                &mut Discard,
                options,
            )
        };
        assert_eq!(run(None).fault, None);
        let nan = run(Some((Fault::NanCommand, 10)));
        assert_eq!(nan.fault.map(|(tick, _)| tick), Some(10), "{nan:?}");
    }
}
