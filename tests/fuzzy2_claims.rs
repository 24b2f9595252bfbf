//! The paper's main claim: the two-variable fuzzy adjustable PD reaches the encoder's
//! resolution (6.48″ = 1 count) and, unlike the one-variable one, shows no limit cycle.

use super::common::{random_targets, run_move};
use twinworm::control::fuzzy2;

#[test]
fn two_variable_fuzzy_pd_ends_within_one_count_without_limit_cycles() {
    let targets = random_targets(200, 11);
    let mut within = 0;
    for (i, &target) in targets.iter().enumerate() {
        let controller = fuzzy2::Config::<f64>::default().build().unwrap();
        let (result, _) = run_move(controller, target, 1000 + i as u64);
        assert!(!result.limit_cycle, "target {target}: limit cycle");
        assert!(
            result.fault.is_none(),
            "target {target}: {:?}",
            result.fault
        );
        if result.final_error.abs() <= 1 {
            within += 1;
        }
    }
    assert!(
        within >= 190,
        "within ±1 count at {within} of 200 targets (need ≥ 95 %)"
    );
}

#[test]
fn gain_stays_within_its_bound_and_returns_at_each_target() {
    let config = fuzzy2::Config::<f64>::default();
    let kp0 = config.pd.kp0();
    for (i, &target) in random_targets(20, 3).iter().enumerate() {
        let (result, _) = run_move(config.build().unwrap(), target, i as u64);
        assert!(result.final_kp <= config.kp_max_ratio * kp0 * (1.0 + 1e-12));
        assert!(result.final_kp >= kp0);
    }
}
