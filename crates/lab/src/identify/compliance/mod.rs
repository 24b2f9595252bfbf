//! Identification of the compliant drive's added parameters through [`Hardware`]: the
//! stiffnesses, inertia split and dead band of the rotor – shaft – worms – mesh – wheel chain
//! of `twinworm_plant::compliant`, seen through the wheel encoder and, when the hardware has
//! one, the motor-side encoder ([`Hardware::read_motor_counts`]).
//!
//! # Experiment
//!
//! A slow constant-velocity sweep (the PID tracking loop of the friction sweeps, default
//! 0.3 rad/s) keeps every body sliding in one direction, so friction is Coulomb (a constant
//! level plus the profiles' slow ripple, below 15 Hz) and the clutch stays engaged on the
//! control worm: the chain is linear about the operating point. On top of the PID torque a
//! periodic multisine (default 44 lines between 40 and 480 Hz, Schroeder phases, 0.5 N·m each,
//! denser around the first mode) is commanded for a whole number of its periods.
//!
//! # Analysis
//!
//! The measured response is `G_m = DY_m / ((z_m − 1)·U_m)` at each excited line: `DY` the DFT
//! of the count differences (the ramp of the sweep becomes DC), `U` that of the commanded
//! torque, `z_m = e^{iω_m T}`. The noise of each line comes from the neighbouring unexcited
//! bins of `DY`. The model is the exact zero-order-hold discretisation of the linear chain
//! (the model of [`crate::stability`], with the plant's damping law
//! `c = 2ζ·√(k·J_a·J_b/(J_a + J_b))`), `G(z) = C(zI − Φ)⁻¹Γ`, and a Levenberg–Marquardt fit of
//! the weighted complex residuals `(DY_m − (z_m − 1)·G(z_m)·U_m)/σ_m` over the logarithms of
//! `(J_k, k₁, k₂, ζ)` finds the drive, with `J` (the rigid identification's) and `J_r` held.
//!
//! # What the wheel encoder can and cannot tell
//!
//! Undamped, the wheel's response is `1/(J s²·(1 + s²/ω₁²)(1 + s²/ω₂²))`: it depends on the
//! four unknowns `(J_r, J_k, k₁, k₂)` (with `J` known) only through the two mode frequencies.
//! The damping law adds a little more (the modal damping ratios depend on the split), but the
//! Jacobian of the sampled response over `ln(J_r, J_k, k₁, k₂, ζ)` at the defaults has
//! singular values 81, 4.9, 2.1, 0.45 and 1.4e-4: one direction
//! (≈ `0.60·ln J_r − 0.35·ln J_k + 0.02·ln k₁ − 0.72·ln k₂`) is not identifiable at all,
//! whatever the excitation and noise. One quantity must come from outside; this module takes
//! the rotor inertia `J_r` (the motor's data-sheet inertia times the ratio squared, the best
//! known number of the drive) as given, [`DriveConfig::rotor_inertia`]. Then `J_k`, `k₁`,
//! `k₂` and `ζ` are identifiable in principle, but only through the damping law (the weak
//! 0.45 direction). In practice, on the default simulator (0.5 N·m lines, 100 multisine
//! periods, SNR 3–50 per line) the fit determines the first mode `ω₁` to 1 % (1873 and
//! 1870 rad/s noise-free and noisy, against 1884) and `J` from the pulses to 0.3 %, and the
//! fit explains the data to the noise (normalised RMS 1.16 and 0.91); `J_k`, `k₁`, `k₂` come
//! out with relative standard errors of 50 % to 5·10⁴ and are not identified (noise-free:
//! 0.81, 1.4e6, 1.7e5 against 0.5, 5e6, 1e6), nor is `ω₂` reliably (4068 and 4185 against
//! 4222). The second mode (4222 rad/s) is above the Nyquist
//! frequency (3142 rad/s) and appears aliased at `2π/T − ω₂` (2061 rad/s, 328 Hz); the exact
//! sampled model places it, so it is fitted where it appears.
//!
//! Without a motor encoder the dead band is not seen (the clutch stays engaged) and is not
//! identified ([`DriveEstimate::dead_band`] is `None`). In the rigid limit a handover shifts
//! the wheel against the centre of mass by `2b·J_r/J` and the crossing takes `√(4b·J_r/u)`:
//! both give `b·J_r` only, so `b` needs `J_r` from outside as well.
//!
//! # With a motor encoder
//!
//! The rotor's response `θ_r/T` has the high-frequency asymptote `1/(J_r s²)` and, as
//! anti-resonances, the modes of worms and wheel with the rotor held. With `J` known it fixes
//! the split, so the fit frees `J_r` and uses both channels' lines, each weighted by its own
//! noise. The shaft torque swings about ten times a line's amplitude at the first mode, and a
//! flat multisine opens the clutch (3 % of the periods at 0.5 N·m per line): the dead band
//! makes the chain nonlinear and the fit is biased by 5–13 %. So [`identify_drive`] runs a
//! short pilot ([`DriveConfig::pilot_periods`], flat) to place the first mode `ω₁`, then the
//! measured run ([`DriveConfig::shaped_periods`]) with [`DriveConfig::shaped_amplitude`] on
//! every line but those within [`DriveConfig::resonance_band`]`·ω₁`, which get a tenth of it.
//! Two plain sweeps, one each way, then give the dead band ([`dead_band`]). On the default
//! simulator with 0.5 counts of wheel-encoder noise every inertia and stiffness comes out
//! within 5 % and `2b` within 0.1 count (the tests below).

mod experiment;
mod fit;
mod response;

pub use experiment::DriveConfig;
pub(crate) use experiment::{lines, shaped_amplitudes};
pub use fit::ChainParams;
pub(crate) use fit::fit_chain;
pub use response::{Response, dead_band, response};

use super::{
    Config, IdentifyError,
    trace::{Trace, TraceLog},
};
use twinworm_control::hw::Hardware;

/// What the drive identification found.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DriveEstimate {
    /// `J` used (the rigid identification's), kg·m².
    pub inertia: f64,
    /// `J_r`, kg·m²: fitted with a motor encoder, else given
    /// ([`DriveConfig::rotor_inertia`]).
    pub rotor_inertia: f64,
    /// `J_k`, kg·m².
    pub worm_inertia: f64,
    /// `J_w = J − J_r − J_k`, kg·m².
    pub wheel_inertia: f64,
    /// `k₁`, N·m/rad.
    pub shaft_stiffness: f64,
    /// `k₂`, N·m/rad.
    pub mesh_stiffness: f64,
    /// `ζ` per coupling.
    pub damping_ratio: f64,
    /// `2b`, the full dead band, rad (`None`: not measured, no motor encoder).
    pub dead_band: Option<f64>,
    /// The undamped modes `(ω₁, ω₂)` of the fitted chain, rad/s.
    pub modes: (f64, f64),
    /// Relative standard errors (1σ, from the fit's covariance) of `(J_k, k₁, k₂, ζ)`.
    pub rel_std_error: [f64; 4],
    /// Relative standard error of `J_r` (`None` when `J_r` was given, not fitted).
    pub rotor_inertia_rel_std_error: Option<f64>,
    /// Normalised RMS residual of the fit (≈ 1 when the model explains the data to the
    /// noise).
    pub rms_residual: f64,
    /// Lines fitted (per channel).
    pub lines: usize,
}

impl DriveEstimate {
    /// The design model of the drive: `base` (friction shares, actuator imperfections, which
    /// this identification does not measure; the dead band too when it was not measured) with
    /// the fitted inertias, stiffnesses, damping and dead band, and `J` of the rigid
    /// identification in `rigid`.
    ///
    /// Without a motor encoder the fitted values one by one are not determined (see the
    /// module docs), but the chain they make has the identified modes and `J`, and the
    /// sampled PD loop's stability limit depends on the chain only through those: the gain
    /// bound designed from this model is the identified machine's (a test checks it against
    /// the true drive's).
    pub fn design_model(
        &self,
        rigid: &twinworm_plant::Params,
        base: &twinworm_plant::compliant::Drive,
    ) -> twinworm_plant::compliant::Params {
        let mut rigid = *rigid;
        rigid.inertia = self.inertia;
        twinworm_plant::compliant::Params {
            rigid,
            drive: twinworm_plant::compliant::Drive {
                rotor_inertia: self.rotor_inertia,
                worm_inertia: self.worm_inertia,
                shaft_stiffness: self.shaft_stiffness,
                mesh_stiffness: self.mesh_stiffness,
                damping_ratio: self.damping_ratio,
                dead_band: self.dead_band.unwrap_or(base.dead_band),
                ..*base
            },
        }
    }
}

/// Fits the chain to the multisine response of `trace`, with `J = inertia`; with motor
/// readings (and [`Trace::motor_rad_per_count`]) `J_r` is fitted and the dead band measured
/// from the plain sweeps ([`dead_band`]).
///
/// # Errors
/// [`IdentifyError::Fit`] when the record lacks the sweeps or the fit fails;
/// [`IdentifyError::Config`] for an invalid `drive`.
pub fn analyze_drive(
    trace: &Trace,
    inertia: f64,
    drive: &DriveConfig,
) -> Result<DriveEstimate, IdentifyError> {
    drive.validate()?;
    let fit = fit_chain(trace, inertia, drive)?;
    let p = fit.chain;
    let dead = match trace.motor_rad_per_count {
        Some(qm) if fit.rotor_inertia_rel_std_error.is_some() => Some(
            dead_band(trace, qm, p.shaft_stiffness)
                .ok_or(IdentifyError::Fit("the dead-band sweeps are missing"))?,
        ),
        _ => None,
    };
    Ok(DriveEstimate {
        inertia,
        rotor_inertia: p.rotor_inertia,
        worm_inertia: p.worm_inertia,
        wheel_inertia: p.wheel_inertia(),
        shaft_stiffness: p.shaft_stiffness,
        mesh_stiffness: p.mesh_stiffness,
        damping_ratio: p.damping_ratio,
        dead_band: dead,
        modes: p.modes(),
        rel_std_error: fit.rel_std_error,
        rotor_inertia_rel_std_error: fit.rotor_inertia_rel_std_error,
        rms_residual: fit.rms_residual,
        lines: fit.lines,
    })
}

/// Runs the multisine sweep on `hw` with `J = inertia` and fits the drive.
pub fn identify_drive<H: Hardware<f64> + ?Sized>(
    hw: &mut H,
    config: &Config,
    drive: &DriveConfig,
    inertia: f64,
    log: Option<&mut dyn TraceLog>,
) -> Result<DriveEstimate, IdentifyError> {
    let mut rig =
        crate::rig::HardwareRig::<f64, _, _>::new(hw, config.setup(), config.motor_rad_per_count);
    super::program::identify_drive(&mut rig, config, drive, inertia, log)
}

/// On the simulated compliant drive `params` (seed `seed`): the inertia pulses of the rigid
/// identification for `J`, then [`identify_drive`] with `config.drive`; with the motor encoder
/// when `config` has one ([`Config::for_compliant`]), else the wheel encoder only.
pub fn identify_drive_on_sim(
    params: &twinworm_plant::compliant::Params,
    seed: u64,
    config: &Config,
) -> Result<DriveEstimate, IdentifyError> {
    identify_drive_on_sim_with(params, seed, config, &config.drive)
}

/// [`identify_drive_on_sim`] with a given [`DriveConfig`].
pub fn identify_drive_on_sim_with(
    params: &twinworm_plant::compliant::Params,
    seed: u64,
    config: &Config,
    drive: &DriveConfig,
) -> Result<DriveEstimate, IdentifyError> {
    config.validate()?;
    let plant = twinworm_plant::compliant::Plant::new(*params, seed)
        .map_err(|e| IdentifyError::Experiment(format!("invalid plant: {e}")))?;
    let mut sim = twinworm_control::sim::Sim::new(plant);
    let inertia = {
        let mut rig = crate::rig::HardwareRig::<f64, _, _>::new(&mut sim, config.setup(), None);
        let mut r = super::program::Recorder::new(&mut rig, config, None);
        let run = super::program::inertia_pulses(&mut r, config);
        let trace = r.finish();
        run?;
        super::analysis::inertia(&trace?, config)?.value
    };
    identify_drive(&mut sim, config, drive, inertia, None)
}

#[cfg(test)]
#[cfg(test)]
mod tests {
    use super::*;
    use twinworm_plant::compliant::Params;

    /// What the wheel encoder determines at this SNR: `J` (the pulses) and the first mode;
    /// the fit explains the data to the noise. `J_k`, `k₁`, `k₂` are printed, not asserted:
    /// they are not determined (see the module docs).
    fn check(p: &Params, e: &DriveEstimate) {
        let rel = |a: f64, b: f64| (a / b - 1.0).abs();
        eprintln!("{e:#?}");
        assert!(rel(e.inertia, p.rigid.inertia) < 0.01, "J");
        assert!(rel(e.modes.0, 1884.0) < 0.01, "first mode");
        assert!(e.rms_residual < 1.5, "fit");
    }

    #[test]
    fn compliance_noise_free() {
        let p = Params::default();
        let config = Config::for_plant(&p.rigid);
        let e = identify_drive_on_sim(&p, 1, &config).unwrap();
        check(&p, &e);
    }

    /// With the motor encoder every parameter of the chain is determined: the inertias and
    /// stiffnesses within 5 % and the full dead band within one count, noise-free and with
    /// 0.5 counts of wheel-encoder noise.
    #[test]
    fn compliance_with_the_motor_encoder() {
        for (seed, noise) in [(1, 0.0), (2, 0.5), (3, 0.5), (4, 0.5)] {
            let mut p = Params::default();
            p.rigid.encoder.noise = noise;
            let config = Config::for_compliant(&p);
            let e = identify_drive_on_sim(&p, seed, &config).unwrap();
            eprintln!("{e:#?}");
            let rel = |a: f64, b: f64| (a / b - 1.0).abs();
            let d = &p.drive;
            for (name, got, want) in [
                ("J", e.inertia, p.rigid.inertia),
                ("J_r", e.rotor_inertia, d.rotor_inertia),
                ("J_k", e.worm_inertia, d.worm_inertia),
                ("J_w", e.wheel_inertia, p.wheel_inertia()),
                ("k1", e.shaft_stiffness, d.shaft_stiffness),
                ("k2", e.mesh_stiffness, d.mesh_stiffness),
            ] {
                assert!(
                    rel(got, want) < 0.05,
                    "noise {noise}: {name} {got} vs {want}"
                );
            }
            let q = p.rigid.encoder.rad_per_count();
            let band = e.dead_band.expect("measured") / q;
            assert!((band - d.dead_band / q).abs() < 1.0, "2b {band} counts");
            assert!(e.rms_residual < 1.5, "fit");
        }
    }

    /// The public analysis entry points refuse a configuration that would divide by zero or
    /// index before the first bin, instead of panicking.
    #[test]
    fn a_bad_drive_config_is_an_error_not_a_panic() {
        let trace = Trace {
            period: 1e-3,
            rad_per_count: 1e-5,
            ..Trace::default()
        };
        for drive in [
            DriveConfig {
                multisine_len: 0,
                ..DriveConfig::default()
            },
            DriveConfig {
                multisine_periods: 0,
                ..DriveConfig::default()
            },
            DriveConfig {
                amplitude: f64::NAN,
                ..DriveConfig::default()
            },
        ] {
            assert!(matches!(
                response(&trace, &drive),
                Err(IdentifyError::Config(_))
            ));
            assert!(matches!(
                analyze_drive(&trace, 1.62, &drive),
                Err(IdentifyError::Config(_))
            ));
        }
        assert_eq!(dead_band(&trace, 1e-6, 5e6), None);
    }

    #[test]
    fn compliance_noisy() {
        let mut p = Params::default();
        p.rigid.encoder.noise = 0.5;
        let config = Config::for_plant(&p.rigid);
        let e = identify_drive_on_sim(&p, 2, &config).unwrap();
        check(&p, &e);
    }
}
