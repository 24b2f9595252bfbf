//! The critical `Kp` of `twinworm_lab::stability` with a torque filter in the loop, against
//! the compliant simulator run with the controller crate's own running filter: on the
//! frictionless chain (as in `stability_sim.rs`) a fixed-gain PD whose command goes through
//! the notch or the lag decays at 0.9× the predicted critical gain and grows at 1.1×.

use twinworm_control::filter::{LeadLagConfig, NotchConfig, TorqueFilter};
use twinworm_control::pd;
use twinworm_lab::stability::{ChainModel, Compensation, SampledLoop, critical_kp_ratio};
mod common;

use common::{envelopes, frictionless};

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
            // The controller crate's own running filter on the command path.
            let mut running = pd.torque_filter.unwrap().build(pd.axis.period).unwrap();
            let (early, late) = envelopes(&p, &pd, kp, periods, |u| running.update(u));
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
