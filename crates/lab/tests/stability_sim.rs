//! The predicted critical `Kp` of `twinworm_lab::stability` against the compliant simulator
//! itself: the frictionless chain (no friction profiles, shares or preload, no dead band,
//! continuous DAC, no saturation) under a fixed-gain PD decays at 0.9× the prediction and
//! grows at 1.1×, at the rate the predicted spectral radius gives.

use twinworm_control::pd;
use twinworm_lab::stability::{ChainModel, SampledLoop, critical_kp_ratio};
mod common;

use common::{envelopes, frictionless};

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
        let (early, late) = envelopes(&p, &pd, kp, periods, |u| u);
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
