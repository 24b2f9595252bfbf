//! The experiments of the paper's Table 1, on the simulator (std).
//!
//! **Protocol** (`docs/design.md` §5). A move goes from `target − step` (1°, the index step) to the
//! target, at rest at both ends, and the final error is read at the end of a 1.5 s window.
//! Targets come in three position classes picked from the static friction profile `T_s(θ)` of
//! the control worm (see [`classes`]): where friction increases with position, where it
//! decreases, and at random. Each class has `K` targets, each target `M` repeated moves with
//! fresh per-move friction variation. Every controller sees exactly the same moves: the seed of
//! a move depends on the class, target and repeat, never on the controller or the thread.
//!
//! PDF is tuned as in the paper: its pole is chosen at one friction-increase position
//! ([`tune_pdf`]) and then used unchanged everywhere.

pub mod classes;
pub mod fault;
pub mod stats;
pub mod table;

use crate::limits::{self, OutOfRange};
use classes::PositionClass;
use rayon::prelude::*;
use twinworm_control::{
    Controller,
    filter::{LeadLagConfig, NotchConfig, TorqueFilter},
    fuzzy1, fuzzy2,
    hw::fault::Fault,
    monitor::{self, Monitor},
    pd, pdf,
    run::MoveResult,
    sim::{self, Move},
    supervisor::{Limits, Supervisor},
    telemetry::{Discard, Sink},
};
use twinworm_plant::{Karnopp, LuGre, ParamError, Params, Plant, Simulator, Stribeck};

pub use stats::Stats;
pub use table::Table;

/// The controllers compared in Table 1.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum ControllerKind {
    /// Fixed-gain PD with real-axis poles.
    Pd,
    /// One-variable fuzzy adjustable PD.
    Fuzzy1,
    /// Two-variable fuzzy adjustable PD (the paper's "Fuzzy").
    Fuzzy2,
    /// PDF, tuned at one friction-increase position.
    Pdf,
}

impl ControllerKind {
    /// All four, in table order.
    pub const ALL: [Self; 4] = [Self::Pd, Self::Fuzzy1, Self::Fuzzy2, Self::Pdf];

    /// Short name for tables and the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Pd => "pd",
            Self::Fuzzy1 => "fuzzy1",
            Self::Fuzzy2 => "fuzzy2",
            Self::Pdf => "pdf",
        }
    }
}

impl core::fmt::Display for ControllerKind {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

/// A name on the command line or in a file that names nothing known.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownName {
    /// What was asked for: `controller`, `friction model`.
    pub what: &'static str,
    /// The name given.
    pub name: String,
    /// The names that exist, as a sentence (`pd, fuzzy1, fuzzy2 or pdf`).
    pub expected: &'static str,
}

impl core::fmt::Display for UnknownName {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(
            f,
            "unknown {} `{}` (expected {})",
            self.what, self.name, self.expected
        )
    }
}

impl std::error::Error for UnknownName {}

impl core::str::FromStr for ControllerKind {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| UnknownName {
                what: "controller",
                name: s.to_string(),
                expected: "pd, fuzzy1, fuzzy2 or pdf",
            })
    }
}

/// The four controller configurations (f64 on the host).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Controllers {
    /// Fixed-gain PD.
    pub pd: pd::Config<f64>,
    /// One-variable fuzzy PD.
    pub fuzzy1: fuzzy1::Config<f64>,
    /// Two-variable fuzzy PD.
    pub fuzzy2: fuzzy2::Config<f64>,
    /// PDF (its pole is replaced by [`tune_pdf`] in [`run_table`]).
    pub pdf: pdf::Config<f64>,
    /// The bounds the fault monitor checks every move against: those of the model the
    /// controllers were designed for ([`Controllers::designed_for`]), or, when `None`, those
    /// of the simulated plant itself ([`monitor_model`]). Not part of the logged
    /// configuration.
    #[serde(skip)]
    pub monitor: Option<monitor::Model<f64>>,
}

impl Controllers {
    /// The same configurations designed for inertia `inertia` (kg·m²), e.g. an identified one.
    pub fn with_inertia(mut self, inertia: f64) -> Self {
        self.pd.inertia = inertia;
        self.fuzzy1.pd.inertia = inertia;
        self.fuzzy2.pd.inertia = inertia;
        self.pdf.inertia = inertia;
        self
    }

    /// The same configurations designed from a model (nominal or identified), as the paper
    /// designs "by using system parameters obtained from identification": the inertia sets
    /// `Kp0 = J·ωn²` and `Kd`; the friction level sets the fuzzy error scale
    /// `E_max = max_θ T_s(θ) / (Kp0·q)` (counts), the largest stop error a PD with `Kp0` can be
    /// left with on this model, so "error is large" means "as far as friction can hold a PD".
    /// With the default model that is ≈ 23.6 counts (the hand-tuned default of the configuration: 20).
    pub fn designed_for(self, design: &Params) -> Self {
        let mut c = self.with_inertia(design.inertia);
        let f = &design.friction;
        let ts_max = f
            .worm_a
            .static_friction
            .upper_bound()
            .max(f.worm_b.static_friction.upper_bound())
            + f.preload_drag;
        let q = core::f64::consts::TAU / f64::from(design.encoder.counts_per_rev);
        let e_max = ts_max / (c.pd.kp0() * q);
        if e_max.is_finite() && e_max > 0.0 {
            c.fuzzy1.error_scale_counts = e_max;
            c.fuzzy2.error_scale_counts = e_max;
        }
        c.monitor = Some(monitor_model(design));
        c
    }

    /// The same configurations with the fuzzy controllers' gain bound made safe on `chain`
    /// (the machine the controllers will run on, rigid or compliant): `Kp_max` becomes the
    /// smaller of the configured bound and [`stability::safe_kp_max_ratio`] — the sampled
    /// loop's critical gain with the margin [`stability::GAIN_MARGIN`] — but never below
    /// `Kp0` (the fuzzy controllers start there). Unchanged when the limit cannot be found.
    ///
    /// [`stability::safe_kp_max_ratio`]: crate::stability::safe_kp_max_ratio
    /// [`stability::GAIN_MARGIN`]: crate::stability::GAIN_MARGIN
    pub fn bounded_for(mut self, chain: &crate::stability::ChainModel) -> Self {
        if let Some(safe) = crate::stability::safe_kp_max_ratio(chain, &self.fuzzy2.pd) {
            let bound = |configured: f64| configured.min(safe).max(1.0);
            self.fuzzy1.kp_max_ratio = bound(self.fuzzy1.kp_max_ratio);
            self.fuzzy2.kp_max_ratio = bound(self.fuzzy2.kp_max_ratio);
        }
        self
    }

    /// The same configurations with a torque filter against the compliance of `chain` on
    /// the PD family (PD, fuzzy-1, fuzzy-2; PDF unchanged), designed from the chain's first
    /// undamped mode `ω₁` ([`ChainModel::modes`](crate::stability::ChainModel::modes)), and
    /// the fuzzy gain bounds re-derived with the filter in the sampled loop
    /// ([`Controllers::bounded_for`], which sees `pd.torque_filter`):
    ///
    /// - [`ComplianceFilter::Notch`]: a full notch at `ω₁`, pole damping 0.5;
    /// - [`ComplianceFilter::Lag`]: the lag `(s/ω_z + 1)/(s/ω_p + 1)` with `ω_z = ω₁/4`,
    ///   `ω_p = ω_z/3`: the DC stiffness `Kp` against friction is kept, the loop gain at and
    ///   above the mode is cut to a third.
    ///
    /// Call it before any [`Controllers::bounded_for`]: the bound is the smaller of the
    /// configured one and the filtered loop's safe one.
    ///
    /// Unchanged (no filter) when the chain has no mode (the rigid wheel) or the mode is not
    /// below the Nyquist frequency.
    pub fn with_compliance_filter(
        mut self,
        chain: &crate::stability::ChainModel,
        filter: ComplianceFilter,
    ) -> Self {
        let period = self.fuzzy2.pd.axis.period;
        let Some(&w1) = chain.modes().first() else {
            return self;
        };
        let design = match filter {
            ComplianceFilter::None => return self,
            ComplianceFilter::Notch => TorqueFilter::Notch(NotchConfig {
                frequency: w1,
                damping: 0.5,
                depth: 0.0,
            }),
            ComplianceFilter::Lag => TorqueFilter::LeadLag(LeadLagConfig {
                zero: w1 / 4.0,
                pole: w1 / 12.0,
            }),
        };
        if design.validate(period).is_err() {
            return self;
        }
        self.pd.torque_filter = Some(design);
        self.fuzzy1.pd.torque_filter = Some(design);
        self.fuzzy2.pd.torque_filter = Some(design);
        self.bounded_for(chain)
    }

    /// Checks every configuration.
    pub fn validate(&self) -> Result<(), twinworm_control::ConfigError> {
        self.pd.validate()?;
        self.fuzzy1.validate()?;
        self.fuzzy2.validate()?;
        self.pdf.validate()
    }
}

/// The fault monitor's bounds of a rigid table with parameters `design` (nominal or
/// identified): its inertia `J`; the breakaway bound `T_s⁺ = (max_θ T_s(θ) + T_pre)·(1 + 5v)`,
/// the larger worm's static-friction peak and the preload drag with five standard deviations
/// `v` of the per-move variation; the actuator's saturation; the DAC step plus 0.01 N·m as
/// resolution; the torque constant within ±5 %; period and encoder resolution; five standard
/// deviations of the encoder's read noise. A compliant drive adds its allowance
/// ([`PlantModel::compliance_counts`]).
///
/// The design's static-friction profiles go with it (`breakaway_profile`: both worms, the
/// preload, `v⁺ = 5v`), so the curvature checks bound the friction where the table is, with
/// an allowance `e_p = 0.05·max(m_A, m_B)` for the profiles' error against the true friction:
/// the identification's stated accuracy (5 % of the mean static friction). The fault-monitor
/// tests measure the identified profiles against the truth on the default table: they read
/// high everywhere (the breakaway ramp's creep), by at least 0.04 N·m, so their largest
/// shortfall is below zero, well within the 0.48 N·m allowance.
pub fn monitor_model(design: &Params) -> monitor::Model<f64> {
    let f = &design.friction;
    let peak = f
        .worm_a
        .static_friction
        .upper_bound()
        .max(f.worm_b.static_friction.upper_bound());
    let a = &design.actuator;
    let dac_step = match a.dac {
        twinworm_plant::DacResolution::Bits(n) => {
            a.motor_gain * a.gear_ratio * (a.dac_max_v - a.dac_min_v) / f64::from(1u32 << n.min(24))
        }
        twinworm_plant::DacResolution::Continuous => 0.0,
    };
    // The profiles in the monitor's form (the same series; phases reduced to one turn).
    let profile = |p: &twinworm_plant::Profile| {
        let mut out = monitor::Profile::constant(p.mean());
        for (slot, h) in out.harmonics.iter_mut().zip(p.harmonics()) {
            *slot = monitor::Harmonic {
                order: h.order,
                amplitude: h.amplitude,
                phase: h.phase.rem_euclid(core::f64::consts::TAU),
            };
        }
        out
    };
    let means = f
        .worm_a
        .static_friction
        .mean()
        .max(f.worm_b.static_friction.mean());
    monitor::Model {
        inertia: design.inertia,
        breakaway: (peak + f.preload_drag) * (1.0 + 5.0 * f.variation),
        torque_resolution: dac_step + 0.01,
        max_torque: a.torque_limit,
        period: design.period,
        rad_per_count: design.encoder.rad_per_count(),
        noise_counts: 5.0 * design.encoder.noise,
        breakaway_profile: Some(monitor::Breakaway {
            worm_a: profile(&f.worm_a.static_friction),
            worm_b: profile(&f.worm_b.static_friction),
            preload: f.preload_drag,
            variation: 5.0 * f.variation,
            profile_error: 0.05 * means,
        }),
        ..monitor::Model::default()
    }
}

/// Which filter [`Controllers::with_compliance_filter`] puts on the torque command.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum ComplianceFilter {
    /// None: the paper's law.
    #[default]
    None,
    /// A notch at the chain's first mode.
    Notch,
    /// A lag whose corners sit below the chain's first mode.
    Lag,
}

/// Move geometry and repetition counts of the protocol.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Protocol {
    /// Index step before each target, rad. Default 1° (π/180).
    pub step: f64,
    /// Move window, s. Default 1.5.
    pub window: f64,
    /// Targets per class (`K`). Default 10.
    pub targets_per_class: usize,
    /// Moves per target (`M`). Default 10.
    pub repeats: usize,
    /// Seed of target selection and of every move's friction variation.
    pub seed: u64,
    /// Friction model of the simulated plant. Default Karnopp (the paper's).
    #[serde(default)]
    pub friction: FrictionModel,
    /// Which simulator runs the moves: the rigid wheel (default) or the compliant drive.
    /// Left out of the JSON when rigid, so rigid tables read as before.
    #[serde(default, skip_serializing_if = "PlantModel::is_rigid")]
    pub plant: PlantModel,
}

/// The simulator a move runs on.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PlantModel {
    /// The rigid wheel `J·θ'' = T_in − T_fric` (`twinworm_plant::Plant`).
    #[default]
    Rigid,
    /// The three-body compliant drive (`twinworm_plant::compliant::Plant`) with these drive
    /// parameters on top of the rigid plant's; Karnopp friction.
    Compliant(twinworm_plant::compliant::Drive),
}

impl PlantModel {
    /// The compliant drive with its documented defaults.
    pub const COMPLIANT: Self = Self::Compliant(twinworm_plant::compliant::Drive::DEFAULT);

    /// Whether this is the rigid wheel.
    pub fn is_rigid(&self) -> bool {
        matches!(self, Self::Rigid)
    }

    /// The linear chain of this plant for the sampled-loop analysis, with the inertia and
    /// friction of `rigid` (a design model) and, for the compliant drive, its drive.
    pub fn chain(&self, rigid: &Params) -> crate::stability::ChainModel {
        match self {
            Self::Rigid => crate::stability::ChainModel::rigid(rigid),
            Self::Compliant(drive) => {
                crate::stability::ChainModel::compliant(&twinworm_plant::compliant::Params {
                    rigid: *rigid,
                    drive: *drive,
                })
            }
        }
    }

    /// The wheel-against-motor encoder check of this plant (`twinworm_control::crosscheck`):
    /// for the compliant drive with a motor encoder and a whole gear ratio; `None` otherwise.
    ///
    /// The span `S` of `δ = θ_r − θ_w`: at most `b + T/k₁` on the shaft (its dead band and
    /// spring) and `T/k₂` on the mesh either way, for a torque `T` through the chain. The
    /// torque is bounded as `T = 2·(T_max + T_s⁺)`: the actuator's saturation and the largest
    /// friction reaction, doubled for the overshoot of a spring loaded by a step (an undamped
    /// spring swings to twice its static deflection). Then `S = 2(b + T/k₁ + T/k₂)/q`, plus 2
    /// counts for the two encoders' rounding and `2ν` for the wheel encoder's noise (`ν = 5σ`).
    /// Resonant pumping beyond a step's overshoot is not bounded by this argument; the
    /// fault-monitor tests run Table 1 and 10,000 random moves on the compliant drive
    /// without an alarm.
    pub fn crosscheck(&self, rigid: &Params) -> Option<twinworm_control::crosscheck::Model<f64>> {
        let Self::Compliant(d) = self else {
            return None;
        };
        let gear = rigid.actuator.gear_ratio;
        if d.motor_counts_per_rev == 0 || gear.fract() != 0.0 || !(1.0..=1e6).contains(&gear) {
            return None;
        }
        let motor_counts_per_rev = u64::from(d.motor_counts_per_rev).checked_mul(gear as u64)?;
        let breakaway = monitor_model(rigid).breakaway;
        let torque = 2.0 * (rigid.actuator.torque_limit + breakaway);
        let deflection = 0.5 * d.dead_band + torque / d.shaft_stiffness + torque / d.mesh_stiffness;
        let q = rigid.encoder.rad_per_count();
        Some(twinworm_control::crosscheck::Model {
            wheel_counts_per_rev: u64::from(rigid.encoder.counts_per_rev),
            motor_counts_per_rev,
            span_counts: 2.0 * deflection / q + 2.0 + 2.0 * 5.0 * rigid.encoder.noise,
        })
    }

    /// The fault monitor's compliance allowance `ε` on this plant, counts (0 for the rigid
    /// wheel): the wheel's offset from the drive's centre of mass under the actuator's full
    /// torque `T`, `((J_r + J_k)/J)·T/k₂ + (J_r/J)·(T/k₁ + b)` rad over `q` (see
    /// `twinworm_control::monitor`).
    pub fn compliance_counts(&self, rigid: &Params) -> f64 {
        match self {
            Self::Rigid => 0.0,
            Self::Compliant(d) => {
                let j = rigid.inertia;
                let t = rigid.actuator.torque_limit;
                let offset = (d.rotor_inertia + d.worm_inertia) / j * t / d.mesh_stiffness
                    + d.rotor_inertia / j * (t / d.shaft_stiffness + d.dead_band / 2.0);
                offset / rigid.encoder.rad_per_count()
            }
        }
    }

    /// Name on the command line and in tables: `rigid` or `compliant`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Rigid => "rigid",
            Self::Compliant(_) => "compliant",
        }
    }
}

/// Which friction law the simulated plant runs (all share the position-dependent profiles).
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, Default, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionModel {
    /// Karnopp stick-slip with Coulomb sliding friction: the paper's simulation model.
    #[default]
    Karnopp,
    /// Karnopp sticking with a Stribeck curve while sliding (friction falls with speed).
    Stribeck,
    /// LuGre (Canudas de Wit 1995): bristle presliding, Stribeck, frictional memory.
    LuGre,
}

impl FrictionModel {
    /// Name on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Self::Karnopp => "karnopp",
            Self::Stribeck => "stribeck",
            Self::LuGre => "lugre",
        }
    }
}

impl core::str::FromStr for FrictionModel {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        [Self::Karnopp, Self::Stribeck, Self::LuGre]
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| UnknownName {
                what: "friction model",
                name: s.to_string(),
                expected: "karnopp, stribeck or lugre",
            })
    }
}

impl Default for Protocol {
    fn default() -> Self {
        Self {
            step: core::f64::consts::PI / 180.0,
            window: 1.5,
            targets_per_class: 10,
            repeats: 10,
            seed: 1,
            friction: FrictionModel::Karnopp,
            plant: PlantModel::Rigid,
        }
    }
}

/// An invalid experiment setup.
#[derive(Debug, Clone, PartialEq)]
pub enum ExperimentError {
    /// A plant parameter is invalid.
    Plant(twinworm_plant::ParamError),
    /// A controller parameter is invalid.
    Controller(twinworm_control::ConfigError),
    /// A protocol field is out of range (named).
    Protocol(&'static str),
    /// A count or length outside its [`crate::limits`] range (named, with the range).
    Limit(crate::limits::OutOfRange),
}

impl core::fmt::Display for ExperimentError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Plant(e) => write!(f, "{e}"),
            Self::Controller(e) => write!(f, "{e}"),
            Self::Protocol(field) => write!(f, "invalid protocol parameter `{field}`"),
            Self::Limit(e) => write!(f, "invalid protocol parameter: {e}"),
        }
    }
}

impl std::error::Error for ExperimentError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Plant(e) => Some(e),
            Self::Controller(e) => Some(e),
            Self::Protocol(_) => None,
            Self::Limit(e) => Some(e),
        }
    }
}

impl From<twinworm_plant::ParamError> for ExperimentError {
    fn from(e: twinworm_plant::ParamError) -> Self {
        Self::Plant(e)
    }
}

impl From<twinworm_control::ConfigError> for ExperimentError {
    fn from(e: twinworm_control::ConfigError) -> Self {
        Self::Controller(e)
    }
}

impl Protocol {
    /// Checks the geometry and counts.
    pub fn validate(&self) -> Result<(), ExperimentError> {
        if !(self.step.is_finite() && self.step > 0.0 && self.step <= limits::ANGLE.max) {
            return Err(ExperimentError::Protocol("step"));
        }
        if !self.window.is_finite() {
            return Err(ExperimentError::Protocol("window"));
        }
        limits::WINDOW
            .check(self.window)
            .map_err(ExperimentError::Limit)?;
        let k = limits::TARGETS_PER_CLASS
            .check_usize(self.targets_per_class)
            .map_err(ExperimentError::Limit)?;
        let m = limits::REPEATS
            .check_usize(self.repeats)
            .map_err(ExperimentError::Limit)?;
        // Both at most 1e5: the product fits in u64.
        limits::MOVES_PER_CLASS
            .check(k as u64 * m as u64)
            .map_err(ExperimentError::Limit)?;
        if !self.plant.is_rigid() && self.friction != FrictionModel::Karnopp {
            // The compliant drive has Karnopp contacts only.
            return Err(ExperimentError::Protocol("friction"));
        }
        Ok(())
    }

    /// Control periods in a move window at period `period` (s): `round(window / period)`,
    /// within [`limits::WINDOW_TICKS`] (a window shorter than half a period has no tick, and
    /// no result to report).
    ///
    /// # Errors
    /// [`ExperimentError::Limit`] naming `window / period` and its range.
    pub fn ticks(&self, period: f64) -> Result<u32, ExperimentError> {
        let ticks = (self.window / period).round();
        let text = |t: f64| OutOfRange {
            name: limits::WINDOW_TICKS.name,
            value: format!("{t} (window {} s, period {period} s)", self.window),
            range: limits::WINDOW_TICKS.range(),
        };
        if !(ticks >= limits::WINDOW_TICKS.min as f64 && ticks <= limits::WINDOW_TICKS.max as f64) {
            return Err(ExperimentError::Limit(text(ticks)));
        }
        Ok(sim::window_ticks(self.window, period))
    }

    /// The protocol move of `spec` on a plant with control period `period` (s) and encoder
    /// resolution `rad_per_count`: the target rounded to the nearest count.
    pub fn move_of(&self, spec: &MoveSpec, period: f64, rad_per_count: f64) -> Move {
        Move {
            target: (spec.target / rad_per_count).round() as i64,
            step: self.step,
            ticks: sim::window_ticks(self.window, period),
            seed: spec.seed,
        }
    }
}

/// One planned move: where, and with which seed.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MoveSpec {
    /// Position class of the target.
    pub class: PositionClass,
    /// Index of the target within its class.
    pub target_index: usize,
    /// Repeat number.
    pub repeat: usize,
    /// Target angle, rad.
    pub target: f64,
    /// Seed of the plant for this move.
    pub seed: u64,
}

/// A seed for each move that depends only on its coordinates: SplitMix64's mixer of the
/// run's seed and the coordinates, each scaled by an odd constant.
pub fn mix_seed(seed: u64, a: u64, b: u64, c: u64) -> u64 {
    twinworm_plant::mix64(
        seed ^ a.wrapping_mul(0x9E37_79B9_7F4A_7C15)
            ^ b.wrapping_mul(0xBF58_476D_1CE4_E5B9)
            ^ c.wrapping_mul(0x94D0_49BB_1331_11EB),
    )
}

/// Runs one move of `kind` on a fresh plant, recording into `sink`.
pub fn run_move<S: Sink<f64>>(
    params: &Params,
    controllers: &Controllers,
    kind: ControllerKind,
    protocol: &Protocol,
    spec: &MoveSpec,
    sink: &mut S,
) -> Result<MoveResult<f64>, ExperimentError> {
    run_faulty_move(params, controllers, kind, protocol, spec, None, sink)
}

/// The supervisor of every laboratory move on `plant` with parameters `params`: the default
/// limits, the fault monitor on the design's bounds (`design`, as `Controllers::monitor`
/// holds them; else [`monitor_model`] of `params`) with the plant's compliance allowance,
/// and the wheel-against-motor cross-check on a drive with a motor encoder.
///
/// # Errors
/// Bounds the monitor or the cross-check refuses.
pub fn supervisor(
    params: &Params,
    design: Option<monitor::Model<f64>>,
    plant: PlantModel,
) -> Result<Supervisor<f64>, ExperimentError> {
    let bounds = monitor::Model {
        compliance_counts: plant.compliance_counts(params),
        ..design.unwrap_or_else(|| monitor_model(params))
    };
    let supervisor = Supervisor::with_monitor(Limits::default(), Monitor::new(&bounds)?);
    Ok(match plant.crosscheck(params) {
        Some(m) => supervisor.with_crosscheck(twinworm_control::crosscheck::CrossCheck::new(&m)?),
        None => supervisor,
    })
}

/// [`run_move`] with `fault` injected from the given period on
/// ([`twinworm_control::hw::fault::FaultInjector`]; `None`: a healthy table).
pub fn run_faulty_move<S: Sink<f64>>(
    params: &Params,
    controllers: &Controllers,
    kind: ControllerKind,
    protocol: &Protocol,
    spec: &MoveSpec,
    fault: Option<(Fault, u32)>,
    sink: &mut S,
) -> Result<MoveResult<f64>, ExperimentError> {
    protocol.ticks(params.period)?;
    let seed = spec.seed;
    let on = MoveOn {
        one: protocol.move_of(spec, params.period, params.encoder.rad_per_count()),
        controllers,
        kind,
        supervisor: supervisor(params, controllers.monitor, protocol.plant)?,
        fault,
    };
    match (protocol.plant, protocol.friction) {
        (PlantModel::Compliant(drive), _) => {
            let compliant = twinworm_plant::compliant::Params {
                rigid: *params,
                drive,
            };
            on.run(
                || twinworm_plant::compliant::Plant::new(compliant, seed),
                sink,
            )
        }
        (PlantModel::Rigid, FrictionModel::Karnopp) => {
            on.run(|| Plant::<Karnopp>::with_model(*params, seed), sink)
        }
        (PlantModel::Rigid, FrictionModel::Stribeck) => {
            on.run(|| Plant::<Stribeck>::with_model(*params, seed), sink)
        }
        (PlantModel::Rigid, FrictionModel::LuGre) => {
            on.run(|| Plant::<LuGre>::with_model(*params, seed), sink)
        }
    }
}

/// One protocol move of one controller, to be run on a plant of any kind.
struct MoveOn<'a> {
    one: Move,
    controllers: &'a Controllers,
    kind: ControllerKind,
    /// The loop's supervisor for this move's plant ([`supervisor`]).
    supervisor: Supervisor<f64>,
    /// A fault to inject, and its period.
    fault: Option<(Fault, u32)>,
}

impl MoveOn<'_> {
    /// Builds the plant with `fresh` and the controller of `kind`, and runs the move.
    fn run<P: Simulator, S: Sink<f64>>(
        &self,
        fresh: impl FnOnce() -> Result<P, ParamError>,
        sink: &mut S,
    ) -> Result<MoveResult<f64>, ExperimentError> {
        let plant = fresh()?;
        let c = self.controllers;
        // The arms differ only in which configuration is built; the controller types differ,
        // so each arm monomorphises `Move::run_plant` for its own controller.
        Ok(match self.kind {
            ControllerKind::Pd => self.drive(plant, &mut c.pd.build()?, sink),
            ControllerKind::Fuzzy1 => self.drive(plant, &mut c.fuzzy1.build()?, sink),
            ControllerKind::Fuzzy2 => self.drive(plant, &mut c.fuzzy2.build()?, sink),
            ControllerKind::Pdf => self.drive(plant, &mut c.pdf.build()?, sink),
        })
    }

    /// The move on `plant` with `controller`, the fault injected if there is one.
    fn drive<P: Simulator, C: Controller<f64>, S: Sink<f64>>(
        &self,
        plant: P,
        controller: &mut C,
        sink: &mut S,
    ) -> MoveResult<f64> {
        self.one
            .run_plant_supervised(plant, self.supervisor, self.fault, controller, sink)
    }
}

/// The moves of the protocol, in table order: class, target, repeat.
pub fn plan(params: &Params, protocol: &Protocol) -> Result<Vec<MoveSpec>, ExperimentError> {
    protocol.validate()?;
    params.validate()?;
    let mut specs = Vec::new();
    for (ci, class) in PositionClass::ALL.into_iter().enumerate() {
        let targets = classes::select(
            params,
            class,
            protocol.targets_per_class,
            mix_seed(protocol.seed, 0xC1A55, ci as u64, 0),
        );
        for (ti, &target) in targets.iter().enumerate() {
            for repeat in 0..protocol.repeats {
                let seed = mix_seed(protocol.seed, ci as u64 + 1, ti as u64, repeat as u64);
                specs.push(MoveSpec {
                    class,
                    target_index: ti,
                    repeat,
                    target,
                    seed,
                });
            }
        }
    }
    Ok(specs)
}

/// Candidate PDF poles searched by [`tune_pdf`], rad/s.
pub const PDF_POLES: [f64; 11] = [
    20.0, 30.0, 40.0, 50.0, 60.0, 70.0, 80.0, 90.0, 100.0, 110.0, 120.0,
];

/// Tunes the PDF pole at the first friction-increase target, as the paper tuned PDF "for
/// that position": each candidate of [`PDF_POLES`] runs the `M` repeats there, and the pole with
/// the smallest `mean|e| + average deviation` wins (ties: the smaller pole).
pub fn tune_pdf(
    params: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
) -> Result<f64, ExperimentError> {
    tune_pdf_with_design(params, params, controllers, protocol)
}

/// [`tune_pdf`] with the tuning position picked from the design model `design` (e.g. an
/// identified one) while the moves run on the true `plant`.
pub fn tune_pdf_with_design(
    plant: &Params,
    design: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
) -> Result<f64, ExperimentError> {
    let params = plant;
    let specs: Vec<MoveSpec> = plan(design, protocol)?
        .into_iter()
        .filter(|s| s.class == PositionClass::FrictionIncrease && s.target_index == 0)
        .collect();
    let scores: Vec<(f64, f64)> = PDF_POLES
        .par_iter()
        .map(|&pole| {
            let mut c = *controllers;
            c.pdf.pole = pole;
            let errors: Result<Vec<i64>, ExperimentError> = specs
                .iter()
                .map(|s| {
                    run_move(params, &c, ControllerKind::Pdf, protocol, s, &mut Discard)
                        .map(|r| r.final_error)
                })
                .collect();
            errors.map(|e| {
                let s = Stats::from_errors(&e);
                (pole, s.mean_abs + s.average_deviation)
            })
        })
        .collect::<Result<_, _>>()?;
    let best = scores
        .iter()
        .fold(scores[0], |best, &c| if c.1 < best.1 { c } else { best });
    Ok(best.0)
}

/// Runs the whole Table 1: tunes PDF, then every move of every controller, in parallel.
///
/// `progress` is called once per finished move (from worker threads). The result is the same
/// whatever the number of threads.
pub fn run_table(
    params: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    run_designed_table(params, params, controllers, protocol, progress)
}

/// Table 1 as the paper ran it: the moves run on the true `plant`, but everything the
/// experimenter chooses comes from the design model `design` (an identified model, see
/// `crate::model`): the position classes from its static friction profile, the controllers'
/// inertia and friction level ([`Controllers::designed_for`]), the fuzzy gain bound of the
/// sampled loop on the protocol's plant ([`Controllers::bounded_for`]), and the PDF tuning
/// position.
pub fn run_table_with_design(
    plant: &Params,
    design: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    let controllers = controllers
        .designed_for(design)
        .bounded_for(&protocol.plant.chain(design));
    run_designed_table(plant, design, &controllers, protocol, progress)
}

fn run_designed_table(
    plant: &Params,
    design: &Params,
    controllers: &Controllers,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    let plan = TablePlan::new(plant, design, controllers, protocol)?;
    run_plan(plant, &plan, protocol, progress)
}

/// Runs every move of `plan` on the true `plant` in parallel and tabulates them; `progress` is
/// called once per finished move (from worker threads).
pub fn run_plan(
    plant: &Params,
    plan: &TablePlan,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, ExperimentError> {
    let results: Vec<MoveResult<f64>> = plan
        .jobs
        .par_iter()
        .map(|(kind, spec)| {
            let r = run_move(
                plant,
                &plan.controllers,
                *kind,
                protocol,
                spec,
                &mut Discard,
            );
            progress();
            r
        })
        .collect::<Result<_, _>>()?;
    Ok(plan.table(&results, protocol, plant.period))
}

/// A Table 1 run ready to go: the controllers with the PDF pole tuned, and every move of
/// every controller in table order (controller, then class, target, repeat).
///
/// [`run_table_with_design`] runs the jobs in parallel and forgets their samples; the
/// laboratory's `log::log_table` runs the same jobs once each and writes them to a log too,
/// and both give the same [`Table`].
#[derive(Debug, Clone, PartialEq)]
pub struct TablePlan {
    /// The configurations every move is run with (PDF pole tuned).
    pub controllers: Controllers,
    /// The moves, in table order.
    pub jobs: Vec<(ControllerKind, MoveSpec)>,
}

impl TablePlan {
    /// Validates `controllers` (already designed), tunes the PDF pole at the first
    /// friction-increase target of `design` on the true `plant`, and plans the moves from
    /// `design`.
    pub fn new(
        plant: &Params,
        design: &Params,
        controllers: &Controllers,
        protocol: &Protocol,
    ) -> Result<Self, ExperimentError> {
        controllers.validate()?;
        protocol.validate()?;
        protocol.ticks(plant.period)?;
        let mut controllers = *controllers;
        controllers.pdf.pole = tune_pdf_with_design(plant, design, &controllers, protocol)?;
        let specs = plan(design, protocol)?;
        let jobs = ControllerKind::ALL
            .into_iter()
            .flat_map(|k| specs.iter().map(move |s| (k, *s)))
            .collect();
        Ok(Self { controllers, jobs })
    }

    /// The table of `results`, one per job in order, for a plant of control period `period`.
    pub fn table(&self, results: &[MoveResult<f64>], protocol: &Protocol, period: f64) -> Table {
        Table::from_results(
            &self.jobs,
            results,
            protocol,
            self.controllers.pdf.pole,
            period,
        )
    }
}

/// Number of moves [`run_table`] runs (for a progress bar), including the PDF tuning.
pub fn move_count(protocol: &Protocol) -> u64 {
    let per_controller = PositionClass::ALL.len() * protocol.targets_per_class * protocol.repeats;
    (per_controller * ControllerKind::ALL.len()) as u64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn design_sets_inertia_and_the_fuzzy_error_scale_from_the_model() {
        let design = Params {
            inertia: 2.0,
            ..Params::default()
        };
        let c = Controllers::default().designed_for(&design);
        assert_eq!(
            (c.pd.inertia, c.fuzzy2.pd.inertia, c.pdf.inertia),
            (2.0, 2.0, 2.0)
        );
        // Independent computation: the default profile's peak, A's and B's alike, over Kp0·q.
        let ts_max = 9.0 * (1.0 + 0.15 + 0.10 + 0.03) + 0.5;
        let e_max = ts_max / (2.0 * 100.0 * 100.0 * (core::f64::consts::TAU / 200_000.0));
        assert!(
            (c.fuzzy2.error_scale_counts - e_max).abs() < 1e-9,
            "{}",
            c.fuzzy2.error_scale_counts
        );
        assert_eq!(c.fuzzy1.error_scale_counts, c.fuzzy2.error_scale_counts);
    }

    #[test]
    fn move_seeds_depend_on_coordinates_only() {
        assert_eq!(mix_seed(1, 2, 3, 4), mix_seed(1, 2, 3, 4));
        assert_ne!(mix_seed(1, 2, 3, 4), mix_seed(1, 2, 4, 3));
    }

    #[test]
    fn protocol_errors_name_the_field() {
        let p = Protocol {
            repeats: 0,
            ..Protocol::default()
        };
        assert!(
            matches!(p.validate(), Err(ExperimentError::Limit(ref e)) if e.name == "repeats"),
            "{:?}",
            p.validate()
        );
        let p = Protocol {
            window: f64::NAN,
            ..Protocol::default()
        };
        assert_eq!(p.validate(), Err(ExperimentError::Protocol("window")));
        for (targets_per_class, repeats, name) in [
            (100_001, 1, "targets_per_class"),
            (usize::MAX, 1, "targets_per_class"),
            (1, 1 << 32, "repeats"),
            (2_000, 1_000, "targets_per_class x repeats"),
        ] {
            let p = Protocol {
                targets_per_class,
                repeats,
                ..Protocol::default()
            };
            let e = p.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("`{name}`")), "{e}");
            assert!(e.contains("valid: 1 to "), "{e}");
        }
    }

    #[test]
    fn a_window_shorter_than_a_period_is_refused() {
        let p = Protocol {
            window: 4e-4,
            ..Protocol::default()
        };
        assert!(p.validate().is_ok());
        let e = p.ticks(1e-3).unwrap_err().to_string();
        assert!(e.contains("window / period"), "{e}");
        assert_eq!(Protocol::default().ticks(1e-3).unwrap(), 1500);
        let e = run_move(
            &Params::default(),
            &Controllers::default(),
            ControllerKind::Pd,
            &p,
            &MoveSpec {
                class: PositionClass::Random,
                target_index: 0,
                repeat: 0,
                target: 1.0,
                seed: 1,
            },
            &mut twinworm_control::telemetry::Discard,
        )
        .unwrap_err();
        assert!(matches!(e, ExperimentError::Limit(_)), "{e}");
    }
}
