//! # twinworm-hil
//!
//! Hardware in the loop: one fixed scenario, run bit for bit alike on the host and on a
//! Cortex-M4F. Not public API: the firmware (`firmware/`) and the facade's bit-identity
//! test (`tests/firmware.rs`) share it, and it changes whenever they need it to.
//!
//! The scenario is a fixed list of [`MOVES`] ([`ScenarioMove`]) of the Table 1 protocol, each
//! run by the one move protocol ([`sim::Move`]): a fresh plant seeded for that move, at rest
//! one index step before its target ([`sim::PAPER_STEP`], 1°), then the paper's 1.5 s window
//! at a 1 ms period ([`sim::PAPER_WINDOW_TICKS`], 1 500 ticks).
//! The controller is the two-variable fuzzy adjustable PD ([`fuzzy2`], default configuration)
//! **in `f32`**, as on the microcontroller; the simulated table ([`sim::Sim`], `f64` inside)
//! is driven through the same [`Hardware`](twinworm_control::hw::Hardware) trait a board
//! implements, under the loop's `Runner` and its supervisor.
//!
//! Each move yields a [`MoveReport`]: the final error in counts, the final `Kp` as `f32` bits,
//! and a 64-bit FNV-1a hash of its whole trajectory (every tick's encoder counts as `i64` and
//! commanded torque as `f32` bits, little-endian). The [`ScenarioReport`] hashes the per-move
//! results in order. Both print as integers and hexadecimal only (their [`Display`]
//! implementations), so a firmware needs no float formatting and its output can be compared
//! with the host's line by line: the `twinworm-firmware` crate prints exactly these lines from
//! QEMU, and the facade's `tests/firmware.rs` checks that they equal the host's.
//!
//! Nothing here allocates; the whole scenario lives on the stack (about the size of one
//! [`Plant`](twinworm_plant::Plant) and one controller).
//!
//! ```
//! use twinworm_hil as hil;
//!
//! let first = &hil::MOVES[..1];
//! let mut lines = Vec::new();
//! let summary = hil::run_moves(first, &mut hil::NoProbe, |m| lines.push(m.to_string()))?;
//! assert_eq!((summary.moves, summary.faults), (1, 0));
//! assert!(lines[0].starts_with("move  0 increase"));
//! # Ok::<(), hil::Error>(())
//! ```
//!
//! [`Display`]: core::fmt::Display

#![cfg_attr(not(test), no_std)]

pub mod sweep;

use core::convert::Infallible;
use twinworm_control::{
    ConfigError, Controller, Output, fuzzy2,
    schedule::Schedule2,
    sim::{self, PositionClass},
    supervisor::FaultCause,
    telemetry::{Sample, Sink},
};
use twinworm_plant::{Karnopp, ParamError, Params};

/// One move of the scenario: where it goes and the plant it runs on ([`sim::Move`] runs it).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScenarioMove {
    /// Position class of the target.
    pub class: PositionClass,
    /// Target, encoder counts (the protocol's target angle rounded to the nearest count).
    pub target: i64,
    /// Seed of the plant for this move (its per-move friction variation).
    pub seed: u64,
}

/// The scenario: the first four targets of each position class of the Table 1 plan
/// (the laboratory's `experiment::plan` with default plant parameters and protocol, first
/// repeat), with their seeds. `tests/firmware.rs` checks that they still are.
pub const MOVES: [ScenarioMove; 12] = [
    ScenarioMove {
        class: PositionClass::FrictionIncrease,
        target: 188993,
        seed: 0xe4d971771b652c20,
    },
    ScenarioMove {
        class: PositionClass::FrictionIncrease,
        target: 37882,
        seed: 0xeb29b9e7717c5856,
    },
    ScenarioMove {
        class: PositionClass::FrictionIncrease,
        target: 153438,
        seed: 0x6a0f2ab8f01a288a,
    },
    ScenarioMove {
        class: PositionClass::FrictionIncrease,
        target: 13438,
        seed: 0x8012e556796f4352,
    },
    ScenarioMove {
        class: PositionClass::FrictionDecrease,
        target: 63021,
        seed: 0xbeeb8da1658eec67,
    },
    ScenarioMove {
        class: PositionClass::FrictionDecrease,
        target: 118576,
        seed: 0x46e538622227ed58,
    },
    ScenarioMove {
        class: PositionClass::FrictionDecrease,
        target: 187465,
        seed: 0x48bad9426337c31d,
    },
    ScenarioMove {
        class: PositionClass::FrictionDecrease,
        target: 23021,
        seed: 0x1f8a9604d093bf0a,
    },
    ScenarioMove {
        class: PositionClass::Random,
        target: 126147,
        seed: 0x382ff84cb27281e9,
    },
    ScenarioMove {
        class: PositionClass::Random,
        target: 7633,
        seed: 0xa508a16505731f5e,
    },
    ScenarioMove {
        class: PositionClass::Random,
        target: 34249,
        seed: 0x71e9aa1924215ff7,
    },
    ScenarioMove {
        class: PositionClass::Random,
        target: 123322,
        seed: 0x218bc92c37556ad3,
    },
];

/// What one move ended with.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct MoveReport {
    /// Position of the move in the list, from 0.
    pub index: u32,
    /// The move.
    pub spec: ScenarioMove,
    /// `target − counts` at the end of the window, counts.
    pub final_error: i64,
    /// `Kp` at the end of the window, as the bits of its `f32` value (N·m/rad).
    pub final_kp_bits: u32,
    /// FNV-1a 64 of every tick's counts (`i64`) and commanded torque (`f32` bits).
    pub hash: u64,
    /// The fault the supervisor latched, if any (a healthy scenario has none).
    pub fault: Option<FaultCause>,
}

impl MoveReport {
    /// The final `Kp`, N·m/rad.
    pub fn final_kp(&self) -> f32 {
        f32::from_bits(self.final_kp_bits)
    }
}

impl core::fmt::Display for MoveReport {
    /// `move  3 increase target=123456 error=0 kp=0x47a3c000 hash=0x0123456789abcdef fault=none`
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "move {:2} {} target={} error={} kp={:#010x} hash={:#018x} fault=",
            self.index,
            self.spec.class.word(),
            self.spec.target,
            self.final_error,
            self.final_kp_bits,
            self.hash
        )?;
        match self.fault {
            None => f.write_str("none"),
            Some(cause) => write!(f, "{cause}"),
        }
    }
}

/// The whole scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ScenarioReport {
    /// Moves run.
    pub moves: u32,
    /// Moves that ended with a latched fault.
    pub faults: u32,
    /// FNV-1a 64 over each move's `hash`, `final_error` (`i64`) and `final_kp_bits`, in order.
    pub hash: u64,
}

impl core::fmt::Display for ScenarioReport {
    /// `scenario moves=12 faults=0 hash=0x0123456789abcdef`
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "scenario moves={} faults={} hash={:#018x}",
            self.moves, self.faults, self.hash
        )
    }
}

/// Why the scenario could not run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Error {
    /// The plant parameters were refused.
    Plant(ParamError),
    /// The controller configuration was refused.
    Controller(ConfigError),
}

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Plant(e) => write!(f, "plant: {e}"),
            Self::Controller(e) => write!(f, "controller: {e}"),
        }
    }
}

impl core::error::Error for Error {}

impl From<ParamError> for Error {
    fn from(e: ParamError) -> Self {
        Self::Plant(e)
    }
}

impl From<ConfigError> for Error {
    fn from(e: ConfigError) -> Self {
        Self::Controller(e)
    }
}

/// Hooks around every controller update, for measuring it on a target (the firmware reads
/// SysTick in them). The plant, the supervisor and the hashing stay outside the hooks.
pub trait Probe {
    /// Called right before the controller computes a tick.
    fn enter(&mut self);
    /// Called right after.
    fn leave(&mut self);
}

/// A probe that does nothing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoProbe;

impl Probe for NoProbe {
    #[inline(always)]
    fn enter(&mut self) {}
    #[inline(always)]
    fn leave(&mut self) {}
}

/// Runs the whole scenario, calling `on_move` after each move.
pub fn run_scenario(on_move: impl FnMut(&MoveReport)) -> Result<ScenarioReport, Error> {
    run_moves(&MOVES, &mut NoProbe, on_move)
}

/// Runs `moves` in order with `probe` around every controller update, calling `on_move`
/// after each move.
///
/// Every move gets a fresh plant (default [`Params`], the move's seed) and a freshly built
/// controller: the one protocol of [`sim::Move`].
pub fn run_moves<P: Probe + ?Sized>(
    moves: &[ScenarioMove],
    probe: &mut P,
    on_move: impl FnMut(&MoveReport),
) -> Result<ScenarioReport, Error> {
    run_moves_with(moves, fuzzy2::Config::<f32>::default(), probe, on_move)
}

/// [`run_moves`] with another configuration of the fuzzy-2 PD, e.g. a rule base wrapped to
/// time it, or a different tuning.
///
/// ```
/// use twinworm_control::fuzzy2;
/// use twinworm_hil as hil;
///
/// // The paper's rules behind a closure: the same bits as the default configuration.
/// let rules = twinworm_fuzzy::paper::two_input::<f32>();
/// let config = fuzzy2::Config::<f32>::default().with_rules(|e: f32, v: f32| rules.evaluate(e, v));
/// let moves = &hil::MOVES[..1];
/// let wrapped = hil::run_moves_with(moves, config, &mut hil::NoProbe, |_| ())?;
/// assert_eq!(wrapped, hil::run_moves(moves, &mut hil::NoProbe, |_| ())?);
/// # Ok::<(), hil::Error>(())
/// ```
pub fn run_moves_with<R: Schedule2<f32> + Clone, P: Probe + ?Sized>(
    moves: &[ScenarioMove],
    config: fuzzy2::Config<f32, R>,
    probe: &mut P,
    mut on_move: impl FnMut(&MoveReport),
) -> Result<ScenarioReport, Error> {
    let params = Params::default();
    let mut scenario = Fnv1a::new();
    let mut summary = ScenarioReport {
        moves: 0,
        faults: 0,
        hash: 0,
    };
    for (index, spec) in moves.iter().enumerate() {
        let report = run_move(index as u32, spec, &params, config.clone(), probe)?;
        scenario.write(&report.hash.to_le_bytes());
        scenario.write(&report.final_error.to_le_bytes());
        scenario.write(&report.final_kp_bits.to_le_bytes());
        summary.moves += 1;
        summary.faults += u32::from(report.fault.is_some());
        on_move(&report);
    }
    summary.hash = scenario.finish();
    Ok(summary)
}

fn run_move<R: Schedule2<f32>, P: Probe + ?Sized>(
    index: u32,
    spec: &ScenarioMove,
    params: &Params,
    config: fuzzy2::Config<f32, R>,
    probe: &mut P,
) -> Result<MoveReport, Error> {
    let one = sim::Move {
        target: spec.target,
        step: sim::PAPER_STEP,
        ticks: sim::PAPER_WINDOW_TICKS,
        seed: spec.seed,
    };
    let mut controller = Probed {
        inner: config.build()?,
        probe,
    };
    let mut hash = TrajectoryHash(Fnv1a::new());
    // The plant is built, placed and driven inside one local `Result`: returning it from
    // `Move::fresh_plant` or moving it out would cost the board a second plant-sized stack slot.
    let mut built = twinworm_plant::Plant::<Karnopp>::with_model_ref(params, spec.seed);
    let plant = built.as_mut().map_err(|e| *e)?;
    one.place(plant);
    let result = one.drive(
        &mut sim::Sim::new(plant),
        &mut controller,
        &mut hash,
        sim::Options::default(),
    );
    Ok(MoveReport {
        index,
        spec: *spec,
        final_error: result.final_error,
        final_kp_bits: result.final_kp.to_bits(),
        hash: hash.0.finish(),
        fault: result.fault.map(|(_, cause)| cause),
    })
}

/// A controller with the probe's hooks around its update.
struct Probed<'a, C, P: ?Sized> {
    inner: C,
    probe: &'a mut P,
}

impl<C: Controller<f32>, P: Probe + ?Sized> Controller<f32> for Probed<'_, C, P> {
    fn set_target(&mut self, target: i64) {
        self.inner.set_target(target);
    }
    fn target(&self) -> i64 {
        self.inner.target()
    }
    #[inline(always)]
    fn update(&mut self, counts: i64) -> Output<f32> {
        self.probe.enter();
        let output = update_out_of_line(&mut self.inner, counts);
        self.probe.leave();
        output
    }
}

/// The controller update as a real call: the compiler cannot move any of its work across the
/// probe's hooks (which read a hardware timer), so the probe measures exactly one update.
#[inline(never)]
fn update_out_of_line<C: Controller<f32>>(controller: &mut C, counts: i64) -> Output<f32> {
    controller.update(counts)
}

/// Hashes the trajectory of a move: counts and commanded torque of every tick.
struct TrajectoryHash(Fnv1a);

impl Sink<f32> for TrajectoryHash {
    type Error = Infallible;
    #[inline]
    fn record(&mut self, sample: &Sample<f32>) -> Result<(), Infallible> {
        self.0.write(&sample.counts.to_le_bytes());
        self.0.write(&sample.output.torque.to_bits().to_le_bytes());
        Ok(())
    }
}

/// 64-bit FNV-1a, the control crate's: the scenario's and the trajectory's fingerprint.
pub use twinworm_control::hash::Fnv1a;

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        let hash = |s: &[u8]| {
            let mut h = Fnv1a::new();
            h.write(s);
            h.finish()
        };
        assert_eq!(hash(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(hash(b"foobar"), 0x8594_4171_f739_67e8);
    }

    #[test]
    fn reports_print_integers_only() {
        let report = MoveReport {
            index: 3,
            spec: ScenarioMove {
                class: PositionClass::Random,
                target: -12,
                seed: 7,
            },
            final_error: -1,
            final_kp_bits: 0x4000_0000,
            hash: 0xabc,
            fault: Some(FaultCause::Stall),
        };
        assert_eq!(
            report.to_string(),
            "move  3 random target=-12 error=-1 kp=0x40000000 hash=0x0000000000000abc fault=stall: saturated torque without motion"
        );
        assert_eq!(report.final_kp(), 2.0);
        let summary = ScenarioReport {
            moves: 12,
            faults: 0,
            hash: 1,
        };
        assert_eq!(
            summary.to_string(),
            "scenario moves=12 faults=0 hash=0x0000000000000001"
        );
    }
}
