//! System identification of the index table through the [`Hardware`] trait: the same code
//! runs on the simulator and on a board.
//!
//! The paper designs its controller "by using system parameters obtained from
//! identification" for the model `T_in = J·θ'' + T_fric(θ)`. Three experiments, in order, each
//! using what the previous one found:
//!
//! 1. **Inertia from torque pulses of two amplitudes.** From rest at the same position and in
//!    the same direction, constant torques `u₁ < u₂` until the wheel has travelled `s_max`.
//!    While sliding, `½J·ω(s)² = u·s − F(s)`, `F(s) = ∫₀ˢ T_d` being the same for both pulses
//!    over the same travel whatever the friction profile, so a straight-line fit
//!    `ω² = α·s + β` of each pulse over the common travel gives `J = 2(u₂ − u₁)/(α₂ − α₁)`.
//!    Velocities are count differences over one period at the mid-period position. Pairs at
//!    several positions in both directions are averaged; their spread is the standard error.
//! 2. **Dynamic friction from slow constant-velocity sweeps in both directions.** A PID
//!    tracking loop (triple pole, designed with the identified `J`) follows a ramp
//!    `θ_ref = θ₀ ± v·t` over a whole revolution; while sliding,
//!    `T_d(θ) = ±(u − J·θ̈)`, with `θ̈` from a wide second difference of the counts.
//!    Positive velocity identifies worm A (positive torque), negative worm B.
//! 3. **Static friction from torque ramps to breakaway at many positions.** From rest, a
//!    quick ramp to a fraction of the identified `T_d(θ)`, then a slow ramp (default 10 N·m/s)
//!    until the encoder moves; the breakaway period is located by fitting the motion onset
//!    (`0` before, `c·(k − k_b)²` after) and `T_s(θ)` is the torque there. The wheel is then
//!    pushed on by a small step and stopped; one revolution is covered per direction.
//!
//! Every profile is fitted by least squares with harmonics chosen from the data (see
//! [`fourier`]); the result is an [`IdentifiedModel`] with a goodness-of-fit [`Report`]. The
//! experiments are recorded in a [`Trace`] (and, optionally, an MCAP log: [`log`]), and the
//! analysis ([`analyze`]) needs nothing else, so a log read back gives the same model.
//!
//! Units: rad, rad/s, N·m, kg·m², s at the worm wheel; counts only at the encoder.
//!
//! [`Report`]: crate::model::Report

mod analysis;
pub mod compliance;
pub mod fourier;
pub mod log;
mod program;
mod trace;
pub mod trust;

pub use analysis::{InertiaEstimate, analyze};
pub use trace::{Segment, SegmentKind, Trace, TraceLog};

use crate::model::{IdentifiedModel, ModelError};
use serde::{Deserialize, Serialize};
use twinworm_control::hw::{ErrorKind, Hardware};
use twinworm_mcap::{TelemetryError, read::ReadError};

/// Torque pulses for the inertia.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PulseConfig {
    /// The two torques, N·m (`0 <` first `<` second `≤` torque limit). Default 60 and 120.
    pub amplitudes: [f64; 2],
    /// Travel of each pulse, rad (at most 2π). Default 0.1.
    pub travel: f64,
    /// Start positions (each in both directions). Default 3.
    pub positions: u32,
    /// Longest pulse, s (at most 60), before the experiment gives up. Default 0.5.
    pub max_duration: f64,
}

/// Constant-velocity sweeps for the dynamic friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SweepConfig {
    /// Sweep speed, rad/s, in `[10⁻³, 10]`. Default 0.1 (a revolution in 63 s).
    pub velocity: f64,
    /// Revolutions measured per direction, at most 100. Default 1.
    pub revolutions: f64,
    /// Time to reach the speed, s, at most 60. Default 0.5.
    pub ramp: f64,
    /// Time at speed before measuring, s, at most 60. Default 0.5.
    pub settle: f64,
    /// Triple pole of the PID tracking loop, rad/s. Default 50.
    pub pole: f64,
}

/// Torque ramps to breakaway for the static friction.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BreakawayConfig {
    /// Nominal push between tests, rad. Default 0.005 (the wheel slides a little further:
    /// ≈ 750 tests per revolution).
    pub spacing: f64,
    /// Revolutions covered per direction, at most 100. Default 1.
    pub revolutions: f64,
    /// Slope of the slow ramp, N·m/s, in `[0.1, 10⁴]`. Default 10. `T_s` comes out high by
    /// this times the creep between exceeding `T_s` and sliding visibly (≈ 5 ms in the
    /// simulator's Karnopp band: +0.05 N·m).
    pub ramp_rate: f64,
    /// The quick ramp goes to this fraction of the identified `T_d(θ)`, in `[0, 1)`.
    /// Default 0.9.
    pub start_fraction: f64,
    /// Motion that counts as breakaway (twice in a row), counts. Default 6.
    pub motion_counts: u32,
    /// Periods at rest before each ramp. Default 30.
    pub rest_ticks: u32,
    /// Periods at zero torque after each push. Default 100.
    pub stop_ticks: u32,
    /// Most tests per direction. Default 3000.
    pub max_tests: u32,
}

/// Harmonic selection and fitting.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FitConfig {
    /// Most harmonics per profile (at most `MAX_HARMONICS` = 4). Default 4.
    pub max_harmonics: usize,
    /// Highest order scanned, cycles per revolution. Default 400.
    pub max_order: u16,
    /// An order is chosen when its amplitude exceeds this many noise floors. Default 8.
    pub threshold: f64,
    /// ... and this fraction of the mean level. Default 0.002.
    pub min_relative: f64,
}

impl Default for FitConfig {
    fn default() -> Self {
        Self {
            max_harmonics: 4,
            max_order: 400,
            threshold: 8.0,
            min_relative: 0.002,
        }
    }
}

/// Everything the identification needs to know and may be told.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Control period, s, at most 1. Default 1 ms.
    pub period: f64,
    /// Encoder resolution, rad per count (16 to 2⁴⁰ counts per revolution). Default
    /// `2π/200 000`.
    pub rad_per_count: f64,
    /// Largest torque commanded, N·m. Default 180.
    pub torque_limit: f64,
    /// A rough inertia for positioning before `J` is known, kg·m² (a factor of 2 off is
    /// fine). Default 1.0.
    pub inertia_guess: f64,
    /// Teeth of the wheel, copied into the model (hardware data). Default 90.
    pub teeth: u16,
    /// The wheel-side angle of one count of the motor-side encoder, rad
    /// (`2π/(N·counts per motor revolution)`), for hardware that has one
    /// ([`Hardware::read_motor_counts`]); then [`run`] also identifies the compliant drive
    /// ([`compliance`]). Default `None`: the wheel encoder only.
    #[serde(default)]
    pub motor_rad_per_count: Option<f64>,
    /// The drive identification's experiment and fit (used with a motor encoder).
    #[serde(default)]
    pub drive: compliance::DriveConfig,
    /// Inertia pulses.
    pub pulse: PulseConfig,
    /// Dynamic friction sweeps.
    pub sweep: SweepConfig,
    /// Static friction ramps.
    pub breakaway: BreakawayConfig,
    /// Profile fits.
    pub fit: FitConfig,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            period: 1e-3,
            rad_per_count: core::f64::consts::TAU / 200_000.0,
            torque_limit: 180.0,
            inertia_guess: 1.0,
            teeth: 90,
            motor_rad_per_count: None,
            drive: compliance::DriveConfig::default(),
            pulse: PulseConfig {
                amplitudes: [60.0, 120.0],
                travel: 0.1,
                positions: 3,
                max_duration: 0.5,
            },
            sweep: SweepConfig {
                velocity: 0.1,
                revolutions: 1.0,
                ramp: 0.5,
                settle: 0.5,
                pole: 50.0,
            },
            breakaway: BreakawayConfig {
                spacing: 0.005,
                revolutions: 1.0,
                ramp_rate: 10.0,
                start_fraction: 0.9,
                motion_counts: 6,
                rest_ticks: 30,
                stop_ticks: 100,
                max_tests: 3000,
            },
            fit: FitConfig::default(),
        }
    }
}

/// `Ok` for a finite positive `x`, else the configuration error naming `field`.
pub(crate) fn positive(x: f64, field: &'static str) -> Result<(), IdentifyError> {
    if x.is_finite() && x > 0.0 {
        Ok(())
    } else {
        Err(IdentifyError::Config(field))
    }
}

impl Config {
    /// The period, encoder resolution and torque limit the experiments' jobs run with.
    pub const fn setup(&self) -> twinworm_control::job::Setup {
        twinworm_control::job::Setup {
            period: self.period,
            rad_per_count: self.rad_per_count,
            torque_limit: self.torque_limit,
        }
    }

    /// The same identification, shortened for a first look at a table (about three minutes
    /// at 1 kHz on the rigid table, against about a quarter of an hour): one pulse position;
    /// the sweeps at 0.5 rad/s; a breakaway test every 0.02 rad (still more than two per
    /// period of the mesh's order-90 harmonic) on a ramp of 30 N·m/s; a quarter of the
    /// multisine periods. Each profile still covers a whole revolution per direction; the
    /// faster ramp reads the static friction higher by its rate times the creep before the
    /// wheel slides visibly (about 0.15 N·m on the simulator, three times the default's).
    #[must_use]
    pub const fn quick(mut self) -> Self {
        self.pulse.positions = 1;
        self.sweep.velocity = 0.5;
        self.breakaway.spacing = 0.02;
        self.breakaway.ramp_rate = 30.0;
        self.drive.pilot_periods = 5;
        self.drive.shaped_periods = 50;
        self.drive.multisine_periods = 25;
        self.drive.dead_band_periods = 500;
        self
    }

    /// The defaults for the plant `params` (its period, encoder, torque limit and teeth).
    pub fn for_plant(params: &twinworm_plant::Params) -> Self {
        Self {
            period: params.period,
            rad_per_count: core::f64::consts::TAU / f64::from(params.encoder.counts_per_rev.max(1)),
            torque_limit: params.actuator.torque_limit,
            teeth: params.teeth,
            ..Self::default()
        }
    }

    /// The defaults for a rig of `setup` (a board's period, encoder and torque limit), with
    /// the motor encoder of `motor_rad_per_count` read where the table has one (rad per
    /// count at the wheel).
    pub fn for_setup(
        setup: &twinworm_control::job::Setup,
        motor_rad_per_count: Option<f64>,
    ) -> Self {
        Self {
            period: setup.period,
            rad_per_count: setup.rad_per_count,
            torque_limit: setup.torque_limit,
            motor_rad_per_count,
            ..Self::default()
        }
    }

    /// The defaults for the compliant drive `params`: [`Config::for_plant`] of its rigid part
    /// with the motor encoder it has (`None` without one).
    pub fn for_compliant(params: &twinworm_plant::compliant::Params) -> Self {
        let d = &params.drive;
        Self {
            motor_rad_per_count: (d.motor_counts_per_rev > 0).then(|| {
                core::f64::consts::TAU
                    / (f64::from(d.motor_counts_per_rev) * params.rigid.actuator.gear_ratio)
            }),
            ..Self::for_plant(&params.rigid)
        }
    }

    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), IdentifyError> {
        positive(self.period, "period")?;
        if self.period > 1.0 {
            return Err(IdentifyError::Config("period"));
        }
        positive(self.rad_per_count, "rad_per_count")?;
        if let Some(q) = self.motor_rad_per_count {
            positive(q, "motor_rad_per_count")?;
            // Finer than the wheel encoder, and at most 2⁴⁰ counts per wheel revolution.
            if q > self.rad_per_count || core::f64::consts::TAU / q > (1u64 << 40) as f64 {
                return Err(IdentifyError::Config("motor_rad_per_count"));
            }
        }
        self.drive.validate()?;
        // Between 16 and 2⁴⁰ counts per revolution: every count arithmetic stays in range.
        let per_rev = core::f64::consts::TAU / self.rad_per_count;
        if !(16.0..=(1u64 << 40) as f64).contains(&per_rev) {
            return Err(IdentifyError::Config("rad_per_count"));
        }
        positive(self.torque_limit, "torque_limit")?;
        positive(self.inertia_guess, "inertia_guess")?;
        if self.teeth == 0 {
            return Err(IdentifyError::Config("teeth"));
        }
        let [a, b] = self.pulse.amplitudes;
        positive(a, "pulse.amplitudes")?;
        if !(b.is_finite() && b > a && b <= self.torque_limit) {
            return Err(IdentifyError::Config("pulse.amplitudes"));
        }
        positive(self.pulse.travel, "pulse.travel")?;
        if self.pulse.travel > core::f64::consts::TAU {
            return Err(IdentifyError::Config("pulse.travel"));
        }
        positive(self.pulse.max_duration, "pulse.max_duration")?;
        if !(0.0..=60.0).contains(&self.pulse.max_duration) {
            return Err(IdentifyError::Config("pulse.max_duration"));
        }
        if self.pulse.positions == 0 {
            return Err(IdentifyError::Config("pulse.positions"));
        }
        positive(self.sweep.velocity, "sweep.velocity")?;
        if !(1e-3..=10.0).contains(&self.sweep.velocity) {
            return Err(IdentifyError::Config("sweep.velocity"));
        }
        positive(self.sweep.revolutions, "sweep.revolutions")?;
        if self.sweep.revolutions > 100.0 {
            return Err(IdentifyError::Config("sweep.revolutions"));
        }
        positive(self.sweep.ramp, "sweep.ramp")?;
        if !(0.0..=60.0).contains(&self.sweep.ramp) {
            return Err(IdentifyError::Config("sweep.ramp"));
        }
        positive(self.sweep.settle, "sweep.settle")?;
        if !(0.0..=60.0).contains(&self.sweep.settle) {
            return Err(IdentifyError::Config("sweep.settle"));
        }
        positive(self.sweep.pole, "sweep.pole")?;
        positive(self.breakaway.spacing, "breakaway.spacing")?;
        positive(self.breakaway.revolutions, "breakaway.revolutions")?;
        if self.breakaway.revolutions > 100.0 {
            return Err(IdentifyError::Config("breakaway.revolutions"));
        }
        positive(self.breakaway.ramp_rate, "breakaway.ramp_rate")?;
        if !(0.1..=1e4).contains(&self.breakaway.ramp_rate) {
            return Err(IdentifyError::Config("breakaway.ramp_rate"));
        }
        if !(0.0..1.0).contains(&self.breakaway.start_fraction) {
            return Err(IdentifyError::Config("breakaway.start_fraction"));
        }
        if self.breakaway.motion_counts == 0 {
            return Err(IdentifyError::Config("breakaway.motion_counts"));
        }
        if self.breakaway.rest_ticks == 0 {
            return Err(IdentifyError::Config("breakaway.rest_ticks"));
        }
        if self.breakaway.max_tests == 0 {
            return Err(IdentifyError::Config("breakaway.max_tests"));
        }
        if self.fit.max_harmonics > twinworm_plant::MAX_HARMONICS {
            return Err(IdentifyError::Config("fit.max_harmonics"));
        }
        if self.fit.max_order == 0 {
            return Err(IdentifyError::Config("fit.max_order"));
        }
        positive(self.fit.threshold, "fit.threshold")?;
        if !(self.fit.min_relative.is_finite() && self.fit.min_relative >= 0.0) {
            return Err(IdentifyError::Config("fit.min_relative"));
        }
        Ok(())
    }
}

/// Why an identification failed.
#[derive(Debug)]
pub enum IdentifyError {
    /// A configuration field is out of its domain (named).
    Config(&'static str),
    /// The hardware failed (the table was told to stop).
    Hardware(ErrorKind),
    /// An experiment could not be carried out (why, and where).
    Experiment(String),
    /// The data did not support a fit.
    Fit(&'static str),
    /// A recorded run is inconsistent (why).
    Inconsistent(&'static str),
    /// Writing the log failed.
    Log(TelemetryError),
    /// Reading the log failed.
    Read(ReadError),
    /// The identified model is not usable.
    Model(ModelError),
}

impl core::fmt::Display for IdentifyError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Config(field) => write!(f, "invalid identification parameter `{field}`"),
            Self::Hardware(kind) => write!(f, "identification stopped: {kind}"),
            Self::Experiment(why) => write!(f, "identification experiment failed: {why}"),
            Self::Fit(why) => write!(f, "identification fit failed: {why}"),
            Self::Inconsistent(why) => write!(f, "identification record is inconsistent: {why}"),
            Self::Log(e) => write!(f, "identification log: {e}"),
            Self::Read(e) => write!(f, "identification log: {e}"),
            Self::Model(e) => write!(f, "identified model: {e}"),
        }
    }
}

impl std::error::Error for IdentifyError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Hardware(kind) => Some(kind),
            Self::Log(e) => Some(e),
            Self::Read(e) => Some(e),
            Self::Model(e) => Some(e),
            Self::Config(_) | Self::Experiment(_) | Self::Fit(_) | Self::Inconsistent(_) => None,
        }
    }
}

impl From<ReadError> for IdentifyError {
    fn from(e: ReadError) -> Self {
        Self::Read(e)
    }
}

/// What an identification found.
#[derive(Debug, Clone, PartialEq)]
pub struct Identification {
    /// The model (with its goodness-of-fit report), ready for a model file.
    pub model: IdentifiedModel,
    /// The inertia estimate in detail.
    pub inertia: InertiaEstimate,
    /// The compliant drive's estimate in detail, when it was identified (a motor encoder,
    /// [`Config::motor_rad_per_count`]).
    pub drive: Option<compliance::DriveEstimate>,
}

/// Runs the three experiments on `hw` and identifies the model; `log` receives every period.
/// With a motor encoder ([`Config::motor_rad_per_count`]) the drive identification of
/// [`compliance`] follows (its measured run logged too) and the model gets its `drive`
/// section.
///
/// The table must be free to turn (several revolutions each way). It is left at rest with
/// zero torque, also after an error.
///
/// # Errors
/// A bad `config`, a hardware error, an experiment that could not be done (a pulse that did
/// not move, no breakaway below the torque limit), a failed fit or a failed log write.
pub fn run<H: Hardware<f64> + ?Sized>(
    hw: &mut H,
    config: &Config,
    log: Option<&mut dyn TraceLog>,
) -> Result<Identification, IdentifyError> {
    let mut rig =
        crate::rig::HardwareRig::<f64, _, _>::new(hw, config.setup(), config.motor_rad_per_count);
    run_on(&mut rig, config, log)
}

/// [`run`] as jobs on `rig`: in this process ([`crate::rig::HardwareRig`]) or on a board
/// ([`crate::board::BoardRig`]). With a motor encoder on the rig's table
/// ([`Config::motor_rad_per_count`]) the drive identification follows.
///
/// # Errors
/// As [`run`].
pub fn run_on(
    rig: &mut dyn crate::rig::Rig,
    config: &Config,
    log: Option<&mut dyn TraceLog>,
) -> Result<Identification, IdentifyError> {
    config.validate()?;
    let mut log = log;
    let mut rec = program::Recorder::new(
        rig,
        config,
        log.as_deref_mut().map(|l| l as &mut dyn TraceLog),
    );
    let result = (|| {
        program::inertia_pulses(&mut rec, config)?;
        let inertia = analysis::inertia(&rec.trace, config)?;
        program::sweeps(&mut rec, config, inertia.value)?;
        let dynamic = analysis::dynamic(&rec.trace, inertia.value, &config.fit)?;
        program::breakaways(&mut rec, config, [&dynamic[0].profile, &dynamic[1].profile])?;
        Ok::<(), IdentifyError>(())
    })();
    if let Err(e) = result {
        let _ = rec.finish();
        return Err(e);
    }
    let trace = rec.finish()?;
    let mut id = analyze(&trace, config)?;
    if config.motor_rad_per_count.is_some() {
        let e = program::identify_drive(rig, config, &config.drive, id.model.inertia, log)?;
        with_drive(&mut id, e)?;
    }
    Ok(id)
}

/// Puts the drive estimate `e` into the identification and its model's `drive` section.
fn with_drive(id: &mut Identification, e: compliance::DriveEstimate) -> Result<(), IdentifyError> {
    let dead_band = e
        .dead_band
        .ok_or(IdentifyError::Fit("the dead band was not measured"))?;
    id.model.drive = Some(twinworm_plant::compliant::Drive {
        rotor_inertia: e.rotor_inertia,
        worm_inertia: e.worm_inertia,
        shaft_stiffness: e.shaft_stiffness,
        mesh_stiffness: e.mesh_stiffness,
        damping_ratio: e.damping_ratio,
        dead_band,
        ..twinworm_plant::compliant::Drive::DEFAULT
    });
    id.model.validate().map_err(IdentifyError::Model)?;
    id.drive = Some(e);
    Ok(())
}

/// The analysis of a logged run ([`log::read_run`]): [`analyze`] of its experiments and,
/// when the log holds the drive identification's run, the drive's
/// ([`compliance::analyze_drive`]). The records are those the live run analysed, so the
/// result is the same.
///
/// # Errors
/// As [`analyze`] and [`compliance::analyze_drive`].
pub fn analyze_run(run: &log::LoggedRun) -> Result<Identification, IdentifyError> {
    let mut id = analyze(&run.trace, &run.config)?;
    if let Some(drive) = &run.drive {
        let e = compliance::analyze_drive(drive, id.model.inertia, &run.config.drive)?;
        with_drive(&mut id, e)?;
    }
    Ok(id)
}

/// Identifies the simulated plant `params` (seed `seed`, friction at its nominal level: no
/// per-move variation is drawn) with the experiments of `config` (see [`Config::for_plant`]).
pub fn run_on_sim(
    params: &twinworm_plant::Params,
    seed: u64,
    config: &Config,
    log: Option<&mut dyn TraceLog>,
) -> Result<Identification, IdentifyError> {
    let plant = twinworm_plant::Plant::new(*params, seed)
        .map_err(|e| IdentifyError::Experiment(format!("invalid plant: {e}")))?;
    let mut sim = twinworm_control::sim::Sim::new(plant);
    run(&mut sim, config, log)
}

/// [`run_on_sim`] on the compliant drive `params` (the rigid model's experiments, seeing the
/// drive's compliance only through the encoder on the wheel, as a real table would).
pub fn run_on_compliant_sim(
    params: &twinworm_plant::compliant::Params,
    seed: u64,
    config: &Config,
    log: Option<&mut dyn TraceLog>,
) -> Result<Identification, IdentifyError> {
    let plant = twinworm_plant::compliant::Plant::new(*params, seed)
        .map_err(|e| IdentifyError::Experiment(format!("invalid plant: {e}")))?;
    let mut sim = twinworm_control::sim::Sim::new(plant);
    run(&mut sim, config, log)
}

#[cfg(test)]
mod tests;
