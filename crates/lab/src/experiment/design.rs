//! What the experimenter designs from a model (nominal or identified): the controllers'
//! inertia, fuzzy error scale and gain bound, the torque filter against compliance, the
//! fault monitor's bounds and the supervisor every laboratory move runs under.

use super::{ComplianceFilter, ExperimentError, PlantModel};
use twinworm_control::{
    filter::{LeadLagConfig, NotchConfig, TorqueFilter},
    fuzzy1, fuzzy2,
    monitor::{self, Monitor},
    pd, pdf,
    supervisor::{Limits, Supervisor},
};
use twinworm_plant::Params;

/// The four controller configurations (f64 on the host).
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Controllers {
    /// Fixed-gain PD.
    pub pd: pd::Config<f64>,
    /// One-variable fuzzy PD.
    pub fuzzy1: fuzzy1::Config<f64>,
    /// Two-variable fuzzy PD.
    pub fuzzy2: fuzzy2::Config<f64>,
    /// PDF (its pole is replaced by [`tune_pdf`](super::tune_pdf) in
    /// [`run_table`](super::run_table)).
    pub pdf: pdf::Config<f64>,
    /// The bounds the fault monitor checks every move against: those of the model the
    /// controllers were designed for ([`Controllers::designed_for`]), or, when `None`, those
    /// of the simulated plant itself ([`monitor_model`]). Not part of the logged
    /// configuration.
    #[serde(skip)]
    pub monitor: Option<monitor::Bounds<f64>>,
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
pub fn monitor_model(design: &Params) -> monitor::Bounds<f64> {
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
    // The same series with the phases reduced to one turn (the monitor bounds `|φ|`).
    let profile = |p: &twinworm_plant::Profile| {
        let mut reduced = *p;
        for h in reduced.harmonics_mut() {
            h.phase = h.phase.rem_euclid(core::f64::consts::TAU);
        }
        reduced
    };
    let means = f
        .worm_a
        .static_friction
        .mean()
        .max(f.worm_b.static_friction.mean());
    monitor::Bounds {
        inertia: design.inertia,
        breakaway: (peak + f.preload_drag) * (1.0 + 5.0 * f.variation),
        torque_resolution: dac_step + 0.01,
        max_torque: a.torque_limit,
        period: design.period,
        rad_per_count: design.encoder.rad_per_count(),
        noise_counts: 5.0 * design.encoder.noise,
        breakaway_profile: Some(monitor::BreakawayProfile {
            worm_a: profile(&f.worm_a.static_friction),
            worm_b: profile(&f.worm_b.static_friction),
            preload: f.preload_drag,
            variation: 5.0 * f.variation,
            profile_error: 0.05 * means,
        }),
        ..monitor::Bounds::default()
    }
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
    design: Option<monitor::Bounds<f64>>,
    plant: PlantModel,
) -> Result<Supervisor<f64>, ExperimentError> {
    let bounds = monitor::Bounds {
        compliance_counts: plant.compliance_counts(params),
        ..design.unwrap_or_else(|| monitor_model(params))
    };
    let supervisor = Supervisor::with_monitor(Limits::default(), Monitor::new(&bounds)?);
    Ok(match plant.crosscheck(params) {
        Some(m) => supervisor.with_crosscheck(twinworm_control::crosscheck::CrossCheck::new(&m)?),
        None => supervisor,
    })
}

impl PlantModel {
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
    pub fn crosscheck(
        &self,
        rigid: &Params,
    ) -> Option<twinworm_control::crosscheck::Encoders<f64>> {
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
        Some(twinworm_control::crosscheck::Encoders {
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
}
