//! The predicted critical `Kp` of `twinworm_lab::stability` against the compliant simulator
//! itself: the frictionless chain (no friction profiles, shares or preload, no dead band,
//! continuous DAC, no saturation) under a fixed-gain PD decays at 0.9× the prediction and
//! grows at 1.1×, at the rate the predicted spectral radius gives.

use twinworm_control::pd;
use twinworm_lab::stability::{ChainModel, SampledLoop, critical_kp_ratio};
use twinworm_plant::compliant::{Params, Plant};
use twinworm_plant::{DacResolution, FrictionParams};

/// The default drive with everything nonlinear switched off.
fn frictionless() -> Params {
    let mut p = Params::default();
    p.rigid.friction = FrictionParams::NONE;
    p.drive.rotor_friction = 0.0;
    p.drive.wheel_friction = 0.0;
    p.drive.dead_band = 0.0;
    p.rigid.actuator.dac = DacResolution::Continuous;
    p.rigid.actuator.dac_min_v = -1e9;
    p.rigid.actuator.dac_max_v = 1e9;
    p.rigid.actuator.torque_limit = 1e12;
    p
}

/// Envelope of the error over `[100, 200)` and over the last 100 of `periods` periods after a
/// 1e-4 rad step, with `τ = Kp·e − Kd·ω̂`, `ω̂` the backward difference of the exact wheel
/// angle (the controller's estimator without quantisation).
fn envelopes(p: &Params, pd: &pd::Config<f64>, kp: f64, periods: usize) -> (f64, f64) {
    let mut plant = Plant::new(*p, 1).unwrap();
    plant.reset_to(0.0);
    let kd = pd.kd_for(kp);
    let (t, target) = (plant.period(), 1e-4);
    let mut last = plant.wheel_angle();
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for k in 0..periods {
        let y = plant.wheel_angle();
        let e = target - y;
        let m = plant.step(kp * e - kd * (y - last) / t);
        assert!(!m.saturated);
        last = y;
        if (100..200).contains(&k) {
            early = early.max(e.abs());
        } else if k >= periods - 100 {
            late = late.max(e.abs());
        }
    }
    (early, late)
}

#[test]
fn stability_prediction_matches_the_compliant_simulator() {
    let p = frictionless();
    let pd = pd::Config::<f64>::default();
    let model = ChainModel::compliant(&p);
    let critical = critical_kp_ratio(&model, &pd).unwrap();
    let lp = SampledLoop::new(&model, &pd).unwrap();
    let periods = 600;
    for factor in [0.9, 1.1] {
        let kp = factor * critical * pd.kp0();
        let (early, late) = envelopes(&p, &pd, kp, periods);
        let ratio = late / early;
        // Over the (periods − 200) periods between the windows' starts, the dominant mode
        // scales by ρ^(periods − 200).
        let rho = lp.spectral_radius(kp).unwrap();
        let sim_rho = ratio.powf(1.0 / (periods - 200) as f64);
        eprintln!(
            "Kp = {factor}× critical ({:.3}·Kp0): envelope {early:.3e} → {late:.3e} \
             (×{ratio:.3e}), per period: simulated {sim_rho:.5}, predicted ρ {rho:.5}",
            factor * critical
        );
        if factor < 1.0 {
            assert!(late < 0.5 * early, "{factor}: {early} → {late}");
        } else {
            assert!(late > 2.0 * early, "{factor}: {early} → {late}");
        }
        assert!((sim_rho - rho).abs() < 2e-3, "{sim_rho} vs {rho}");
    }
}
