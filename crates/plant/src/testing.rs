//! Helpers shared by the unit tests: parameter sets and references written out independently
//! of the crate's own evaluation code (std `cos`, the default profile formula of
//! [`FrictionParams::DEFAULT`](crate::FrictionParams::DEFAULT) typed in again).

use crate::{DacResolution, Params, Profile, Worm};

/// Flat profiles `T_s`, `T_d` on both worms, no preload, no variation, an ideal DAC.
pub(crate) fn flat(ts: f64, td: f64) -> Params {
    let mut p = Params::DEFAULT;
    for w in [&mut p.friction.worm_a, &mut p.friction.worm_b] {
        w.static_friction = Profile::constant(ts);
        w.dynamic_friction = Profile::constant(td);
    }
    p.friction.preload_drag = 0.0;
    p.friction.variation = 0.0;
    p.actuator.dac = DacResolution::Continuous;
    p
}

/// The default `T_s,w(θ) + T_pre`, typed in from the formula and phases documented on
/// [`FrictionParams::DEFAULT`](crate::FrictionParams::DEFAULT).
pub(crate) fn design_static(worm: Worm, theta: f64) -> f64 {
    let (p1, pz, p2z) = match worm {
        Worm::A => (0.5, 1.2, 2.6),
        Worm::B => (0.5 + core::f64::consts::PI, 2.9, 0.4),
    };
    9.0 * (1.0
        + 0.15 * (theta - p1).cos()
        + 0.10 * (90.0 * theta - pz).cos()
        + 0.03 * (180.0 * theta - p2z).cos())
        + 0.5
}

/// The default `T_d,w(θ) + T_pre`.
pub(crate) fn design_dynamic(worm: Worm, theta: f64) -> f64 {
    0.8 * (design_static(worm, theta) - 0.5) + 0.5
}

/// `∫ T_d,A dθ` of the default profile in closed form (an antiderivative).
pub(crate) fn design_dynamic_integral(theta: f64) -> f64 {
    let k = 0.8 * 9.0;
    (k + 0.5) * theta
        + k * (0.15 * (theta - 0.5).sin()
            + 0.10 / 90.0 * (90.0 * theta - 1.2).sin()
            + 0.03 / 180.0 * (180.0 * theta - 2.6).sin())
}

/// Fine RK4 reference of a forward slide on worm A's default dynamic friction (std `cos`),
/// valid while `ω > 0`: `(θ, ω)` after `t` s.
pub(crate) fn reference_slide(
    theta0: f64,
    omega0: f64,
    torque: f64,
    inertia: f64,
    t: f64,
    h: f64,
) -> (f64, f64) {
    let acc = |th: f64| (torque - design_dynamic(Worm::A, th)) / inertia;
    let n = (t / h).round() as u64;
    let h = t / n as f64;
    let (mut th, mut w) = (theta0, omega0);
    for _ in 0..n {
        let (k1x, k1v) = (w, acc(th));
        let (k2x, k2v) = (w + 0.5 * h * k1v, acc(th + 0.5 * h * k1x));
        let (k3x, k3v) = (w + 0.5 * h * k2v, acc(th + 0.5 * h * k2x));
        let (k4x, k4v) = (w + h * k3v, acc(th + h * k3x));
        th += h / 6.0 * (k1x + 2.0 * k2x + 2.0 * k3x + k4x);
        w += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
    }
    (th, w)
}
