//! The paper's starting point: a PD loop with real-axis poles stops short of the target by
//! `E = T_fric/Kp` under stick-slip friction.
//!
//! Physics of the claim: approaching from far, the critically damped wheel slides towards the
//! point where `Kp·e` balances the sliding friction `T_d`, and sticks there since
//! `Kp·e ≤ T_s`; so `T_d/Kp ≤ |e| ≤ T_s/Kp`, with `T_d = 0.8·T_s` by default. The test checks
//! that band (one count of encoder quantisation each side) at the stop position's own friction.

use super::common::{random_targets, run_move};
use twinworm::control::pd;
use twinworm::plant::Worm;

#[test]
fn fixed_gain_pd_stops_short_by_friction_over_kp() {
    let config = pd::Config::<f64>::default();
    let kp = config.kp0();
    let targets = random_targets(40, 7);
    let mut nonzero = 0;
    for (i, &target) in targets.iter().enumerate() {
        let (result, plant) = run_move(config.build().unwrap(), target, 100 + i as u64);
        let theta = plant.state().theta;
        let q = plant.rad_per_count();
        assert_eq!(
            plant.worm(),
            Worm::A,
            "held against the target by positive torque"
        );
        let ts = plant.static_friction_at(theta);
        let td = plant.dynamic_friction_at(theta);
        let e = result.final_error as f64;
        assert!(
            result.fault.is_none(),
            "target {target}: {:?}",
            result.fault
        );
        assert!(
            e > 0.0,
            "target {target}: PD stops short, never past ({e} counts)"
        );
        let (lo, hi) = (td / kp / q - 1.0, ts / kp / q + 1.0);
        assert!(
            lo <= e && e <= hi,
            "target {target}: e = {e} counts outside [T_d/Kp, T_s/Kp] = [{lo:.1}, {hi:.1}]"
        );
        if result.final_error != 0 {
            nonzero += 1;
        }
    }
    assert!(
        nonzero >= 36,
        "nonzero error at most targets: {nonzero} of 40"
    );
}
