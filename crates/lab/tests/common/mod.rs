//! What the simulation checks of the stability analysis share: the frictionless compliant
//! chain and the error envelopes of a fixed-gain PD on it.

use twinworm_control::pd;
use twinworm_plant::compliant::{Params, Plant};
use twinworm_plant::{DacResolution, FrictionParams};

/// The default drive with everything nonlinear switched off: no friction profiles, shares or
/// preload, no dead band, a continuous DAC and no saturation.
pub fn frictionless() -> Params {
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
/// 1e-4 rad step, with `τ = shape(Kp·e − Kd·ω̂)`, `ω̂` the backward difference of the exact
/// wheel angle (the controller's estimator without quantisation) and `shape` the command
/// path (the identity, or a running torque filter).
pub fn envelopes(
    p: &Params,
    pd: &pd::Config<f64>,
    kp: f64,
    periods: usize,
    mut shape: impl FnMut(f64) -> f64,
) -> (f64, f64) {
    let mut plant = Plant::new(*p, 1).unwrap();
    plant.reset_to(0.0);
    let kd = pd.kd_for(kp);
    let (t, target) = (plant.period(), 1e-4);
    let mut last = plant.wheel_angle();
    let (mut early, mut late) = (0.0f64, 0.0f64);
    for k in 0..periods {
        let y = plant.wheel_angle();
        let e = target - y;
        let m = plant.step(shape(kp * e - kd * (y - last) / t));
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
