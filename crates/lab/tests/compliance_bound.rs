//! The fuzzy gain bound designed from the identified drive is the true drive's: a wheel
//! encoder at 1 kHz does not determine the inertia split and the stiffnesses one by one, but
//! it does determine `J` and the chain's modes, and the sampled loop's stability limit
//! depends on nothing else.

use twinworm_lab::identify::{Config, compliance};
use twinworm_lab::stability::{ChainModel, critical_kp_ratio};
use twinworm_plant::compliant;

#[test]
fn the_critical_gain_of_the_identified_drive_is_the_true_drives_within_ten_percent() {
    let truth = compliant::Params::default();
    let pd = twinworm_control::pd::Config::<f64>::default();
    let true_limit = critical_kp_ratio(&ChainModel::compliant(&truth), &pd).expect("a limit");
    for (seed, noise) in [(1, 0.0), (2, 0.5), (3, 0.5), (4, 0.5)] {
        let mut plant = truth;
        plant.rigid.encoder.noise = noise;
        let estimate =
            compliance::identify_drive_on_sim(&plant, seed, &Config::for_plant(&plant.rigid))
                .expect("the identification runs");
        let model = estimate.design_model(&truth.rigid, &truth.drive);
        let limit = critical_kp_ratio(&ChainModel::compliant(&model), &pd).expect("a limit");
        assert!(
            (limit / true_limit - 1.0).abs() < 0.10,
            "seed {seed}, noise {noise}: identified limit {limit:.3}·Kp0, true {true_limit:.3}·Kp0"
        );
    }
}
