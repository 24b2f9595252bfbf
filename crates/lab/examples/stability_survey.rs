//! The compensators weighed against the compliant drive's instability: the critical `Kp/Kp0`
//! of the sampled PD loop (`twinworm_lab::stability`) with each candidate filter on the torque
//! command or on the velocity estimate, printed. The module docs of `stability` quote its
//! findings (the lag on the torque command that `reproduce --compliance-filter lag` uses).
//!
//! ```text
//! cargo run -p twinworm-lab --release --example stability_survey
//! ```

use twinworm_control::{
    filter::{Coefficients, NotchConfig},
    pd,
};
use twinworm_lab::stability::{ChainModel, Compensation, SampledLoop, critical_kp_ratio};
use twinworm_plant::compliant;

fn main() {
    let model = ChainModel::compliant(&compliant::Params::default());
    let pd = pd::Config::<f64>::default();
    let Some(lp) = SampledLoop::new(&model, &pd) else {
        println!("the default drive's loop could not be discretised");
        std::process::exit(1);
    };
    survey_filters(&lp, &model, &pd);
    survey_lags(&lp, &model, &pd);
}

fn notch(w0: f64, zeta: f64, depth: f64) -> Coefficients<f64> {
    NotchConfig {
        frequency: w0,
        damping: zeta,
        depth,
    }
    .coefficients(1e-3)
}

/// First-order section of `(s/z + 1)/(s/p + 1)` (unit DC gain) by the bilinear transform.
fn lead_lag(zero: f64, pole: f64, t: f64) -> Coefficients<f64> {
    let c = 2.0 / t;
    let (n0, n1) = (c / zero + 1.0, 1.0 - c / zero);
    let (d0, d1) = (c / pole + 1.0, 1.0 - c / pole);
    Coefficients {
        b0: n0 / d0,
        b1: n1 / d0,
        b2: 0.0,
        a1: d1 / d0,
        a2: 0.0,
    }
}

/// Second-order low-pass `ωc²/(s² + 2ζωc·s + ωc²)`, bilinear, prewarped at `ωc`.
fn low_pass2(wc: f64, zeta: f64, t: f64) -> Coefficients<f64> {
    let k = wc / (0.5 * wc * t).tan();
    let d0 = k * k + 2.0 * zeta * wc * k + wc * wc;
    let w2 = wc * wc;
    Coefficients {
        b0: w2 / d0,
        b1: 2.0 * w2 / d0,
        b2: w2 / d0,
        a1: 2.0 * (w2 - k * k) / d0,
        a2: (k * k - 2.0 * zeta * wc * k + w2) / d0,
    }
}

/// Notches, lead/lag sections, velocity filters and second-order low-passes on either path.
fn survey_filters(lp: &SampledLoop, model: &ChainModel, pd: &pd::Config<f64>) {
    let modes = model.modes();
    println!("modes {modes:?} rad/s");
    let w1 = modes[0];
    let t = 1e-3;
    let crit = |c: &Compensation| lp.critical_kp_ratio_compensated(c).unwrap_or(f64::NAN);
    println!("plain {:.3}", crit(&Compensation::none()));
    let aliased = 2.0 * core::f64::consts::PI / t - modes[1];
    println!("second mode aliased to {aliased:.0} rad/s");
    for &w in &[0.8 * w1, 0.9 * w1, w1, 1.1 * w1, aliased] {
        for &z in &[0.1, 0.2, 0.3, 0.5, 0.7, 1.0] {
            for &d in &[0.0, 0.1] {
                let n = notch(w, z, d);
                println!(
                    "notch ω {w:.0} ζ {z} d {d}: torque {:.3}, derivative {:.3}",
                    crit(&Compensation::torque(n)),
                    crit(&Compensation::derivative(n))
                );
            }
        }
    }
    for &(z, pl) in &[
        (50.0, 500.0),
        (100.0, 1000.0),
        (300.0, 3000.0),
        (500.0, 1500.0),
        (1000.0, 300.0),
        (2000.0, 500.0),
        (1500.0, 700.0),
        (3000.0, 1000.0),
    ] {
        let l = lead_lag(z, pl, t);
        println!(
            "lead/lag zero {z} pole {pl}: derivative {:.3}, torque {:.3}",
            crit(&Compensation::derivative(l)),
            crit(&Compensation::torque(l))
        );
    }
    for &tau in &[1e-4, 3e-4, 5e-4, 1e-3, 2e-3] {
        let mut q = *pd;
        q.axis.velocity_filter_tau = tau;
        println!(
            "velocity τ {tau}: {:.3}",
            critical_kp_ratio(model, &q).unwrap_or(f64::NAN)
        );
    }
    for &wc in &[300.0, 600.0, 1000.0, 1500.0, 2500.0] {
        for &z in &[0.5, 0.7, 1.0] {
            let l = low_pass2(wc, z, t);
            println!(
                "2nd-order low-pass ωc {wc} ζ {z}: derivative {:.3}, torque {:.3}",
                crit(&Compensation::derivative(l)),
                crit(&Compensation::torque(l))
            );
        }
    }
    let both = Compensation {
        torque: vec![notch(w1, 0.5, 0.0), notch(aliased, 0.3, 0.0)],
        derivative: vec![],
    };
    println!("two notches (ω1, aliased ω2) on torque: {:.3}", crit(&both));
}

/// Lags on the torque command (alone, with a notch, on the derivative path), and where the
/// unstable pole sits at the critical gain.
fn survey_lags(lp: &SampledLoop, model: &ChainModel, pd: &pd::Config<f64>) {
    let w1 = model.modes()[0];
    let t = 1e-3;
    let crit = |c: &Compensation| lp.critical_kp_ratio_compensated(c).unwrap_or(f64::NAN);
    for &zero in &[500.0, 700.0, 1000.0, 1500.0, 2000.0, 3000.0] {
        for &ratio in &[0.1, 0.2, 0.3, 0.5] {
            let l = lead_lag(zero, ratio * zero, t);
            let c = Compensation::torque(l);
            let r = crit(&c);
            let rho20 = lp
                .spectral_radius_compensated(20.0 * pd.kp0(), &c)
                .unwrap_or(f64::NAN);
            let cn = Compensation {
                torque: vec![l, notch(w1, 0.5, 0.0)],
                derivative: vec![],
            };
            let cd = Compensation::derivative(l);
            println!(
                "lag z {zero} p {:.0}: torque {r:.2} (ρ@20 {rho20:.4}), +notch {:.2}, on derivative {:.2}",
                ratio * zero,
                crit(&cn),
                crit(&cd)
            );
        }
    }
    for &(wc, z) in &[(1000.0, 0.5), (1500.0, 0.3), (800.0, 0.7)] {
        let l = low_pass2(wc, z, t);
        let c = Compensation {
            torque: vec![l],
            derivative: vec![],
        };
        println!("lp2 torque {wc} {z}: {:.2}", crit(&c));
    }
    // Where the instability is: eigenvalue angle at the critical gain.
    for (name, c) in [
        ("plain", Compensation::none()),
        ("notch", Compensation::torque(notch(w1, 0.5, 0.0))),
        (
            "lag 1000/300",
            Compensation::torque(lead_lag(1000.0, 300.0, t)),
        ),
    ] {
        let r = crit(&c);
        let m = lp.closed_loop_compensated(r * pd.kp0() * 1.001, &c);
        let ev = m.complex_eigenvalues();
        let worst = ev
            .iter()
            .max_by(|a, b| a.norm().total_cmp(&b.norm()))
            .unwrap();
        println!(
            "{name}: critical {r:.2}, unstable pole |z| {:.4} at {:.0} rad/s",
            worst.norm(),
            worst.arg().abs() / t
        );
    }
}
