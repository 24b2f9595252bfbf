//! The critical `Kp` of `twinworm_lab::stability` with a torque filter in the loop, against
//! the compliant simulator run with the controller crate's own running filter: on the
//! frictionless chain (as in `stability_sim.rs`) a fixed-gain PD whose command goes through
//! the notch or the lag decays at 0.9× the predicted critical gain and grows at 1.1×.

use twinworm_control::filter::{LeadLagConfig, NotchConfig, TorqueFilter};
use twinworm_control::pd;
use twinworm_lab::stability::{ChainModel, Compensation, SampledLoop, critical_kp_ratio};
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
/// 1e-4 rad step, with `τ = F(z)·(Kp·e − Kd·ω̂)`.
fn envelopes(p: &Params, pd: &pd::Config<f64>, kp: f64, periods: usize) -> (f64, f64) {
    let mut plant = Plant::new(*p, 1).unwrap();
    plant.reset_to(0.0);
    let mut filter = pd.torque_filter.unwrap().build(pd.axis.period).unwrap();
    let kd = pd.kd_for(kp);
    let (t, target) = (plant.period(), 1e-4);
    let mut last = plant.wheel_angle();
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for k in 0..periods {
        let y = plant.wheel_angle();
        let e = target - y;
        let m = plant.step(filter.update(kp * e - kd * (y - last) / t));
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
fn stability_with_a_torque_filter_matches_the_compliant_simulator() {
    let p = frictionless();
    let model = ChainModel::compliant(&p);
    let w1 = model.modes()[0];
    let plain = critical_kp_ratio(&model, &pd::Config::default()).unwrap();
    for (name, filter, periods) in [
        (
            "notch",
            TorqueFilter::Notch(NotchConfig {
                frequency: w1,
                damping: 0.5,
                depth: 0.0,
            }),
            500,
        ),
        (
            "lag",
            TorqueFilter::LeadLag(LeadLagConfig {
                zero: w1 / 4.0,
                pole: w1 / 12.0,
            }),
            300,
        ),
    ] {
        let pd = pd::Config::<f64> {
            torque_filter: Some(filter),
            ..Default::default()
        };
        let critical = critical_kp_ratio(&model, &pd).unwrap();
        let lp = SampledLoop::new(&model, &pd).unwrap();
        eprintln!("{name}: critical {critical:.3}·Kp0 (plain {plain:.3})");
        assert!(critical > plain, "{name}");
        for factor in [0.9, 1.1] {
            let kp = factor * critical * pd.kp0();
            let (early, late) = envelopes(&p, &pd, kp, periods);
            let rho = lp
                .spectral_radius_compensated(kp, &Compensation::of_pd(&pd))
                .unwrap();
            let sim_rho = (late / early).powf(1.0 / (periods - 200) as f64);
            eprintln!(
                "  {factor}×: envelope {early:.3e} → {late:.3e}, per period simulated \
                 {sim_rho:.5}, predicted ρ {rho:.5}"
            );
            if factor < 1.0 {
                assert!(late < 0.5 * early, "{name} {factor}: {early} → {late}");
            } else {
                assert!(late > 2.0 * early, "{name} {factor}: {early} → {late}");
            }
            // The lag's growth is measured over 100 periods only (it would leave f64's range),
            // where the other modes still show: a looser 3e-3.
            assert!((sim_rho - rho).abs() < 3e-3, "{name}: {sim_rho} vs {rho}");
        }
    }
}
