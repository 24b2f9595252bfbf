//! The sampled-loop bound against independent computations: the Jury test on the rigid wheel,
//! a fine integration of the chain, a direct simulation of the estimator, the chain's modes.

use super::*;
use twinworm_control::filter::{Coefficients, LeadLagConfig, NotchConfig, TorqueFilter};
use twinworm_control::pd::is_discrete_stable;
use twinworm_plant::compliant;

/// The rigid bound of `pd::is_discrete_stable` (Jury test), by bisection.
fn jury_ratio(pd: &pd::Config<f64>) -> f64 {
    let stable = |r: f64| {
        let kp = r * pd.kp0();
        is_discrete_stable(pd.inertia, kp, pd.kd_for(kp), pd.axis.period)
    };
    let (mut lo, mut hi) = (1.0, 1e5);
    assert!(stable(lo) && !stable(hi));
    while hi - lo > 1e-9 * hi {
        let mid = 0.5 * (lo + hi);
        if stable(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[test]
fn stability_rigid_bound_matches_the_jury_test() {
    for zeta in [1.0, 1.5, 3.0] {
        for period in [1e-3, 2e-4] {
            for inertia in [1.62, 0.5] {
                let mut pd = pd::Config::<f64> {
                    zeta,
                    inertia,
                    ..Default::default()
                };
                pd.axis.period = period;
                let ours = critical_kp_ratio(&ChainModel::Rigid { inertia }, &pd).unwrap();
                let jury = jury_ratio(&pd);
                assert!(
                    (ours / jury - 1.0).abs() < 1e-6,
                    "ζ {zeta}, T {period}, J {inertia}: {ours} vs {jury}"
                );
            }
        }
    }
    let pd = pd::Config::<f64>::default();
    let r = critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
    eprintln!("rigid critical Kp/Kp0 (J 1.62, T 1 ms, ζ 1): {r:.4}");
    assert!((r / jury_ratio(&pd) - 1.0).abs() < 0.01);
}

/// The zero-order-hold step agrees with a fine RK4 integration of the same chain.
#[test]
fn stability_discretisation_matches_fine_integration() {
    let p = compliant::Params::default();
    let pd = pd::Config::<f64>::default();
    let l = SampledLoop::new(&ChainModel::compliant(&p), &pd).unwrap();
    let (a, b) = ChainModel::compliant(&p).scaled(1e-3).unwrap();
    let f = |x: &[f64], u: f64| -> Vec<f64> {
        (0..6)
            .map(|i| (0..6).map(|j| a[(i, j)] * x[j]).sum::<f64>() + b[i] * u)
            .collect()
    };
    let x0 = [1e-3, -2e-3, 0.5e-3, 1e-3, 0.0, -1e-3];
    let u = 0.7;
    let steps = 20_000;
    let h = 1.0 / f64::from(steps);
    let mut x = x0.to_vec();
    for _ in 0..steps {
        let at = |k: &[f64], s: f64| -> Vec<f64> {
            x.iter().zip(k).map(|(xi, ki)| xi + s * h * ki).collect()
        };
        let k1 = f(&x, u);
        let k2 = f(&at(&k1, 0.5), u);
        let k3 = f(&at(&k2, 0.5), u);
        let k4 = f(&at(&k3, 1.0), u);
        x = (0..6)
            .map(|i| x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect();
    }
    for (i, xi) in x.iter().enumerate() {
        let zoh: f64 = (0..6).map(|j| l.phi[(i, j)] * x0[j]).sum::<f64>() + l.gamma[i] * u;
        assert!((zoh - xi).abs() < 1e-10, "state {i}: {zoh} vs {xi}");
    }
}

/// The filtered estimator lowers the rigid bound (phase lag), and the loop with the filter
/// agrees with a direct simulation of the estimator's recursion.
#[test]
fn stability_velocity_filter_is_modelled() {
    let mut pd = pd::Config::<f64>::default();
    pd.axis.velocity_filter_tau = 2e-3;
    let model = ChainModel::Rigid { inertia: 1.62 };
    let r = critical_kp_ratio(&model, &pd).unwrap();
    let plain = critical_kp_ratio(&model, &pd::Config::default()).unwrap();
    eprintln!("rigid critical with τ = 2 ms: {r:.3} (plain {plain:.3})");
    assert!(r < plain);
    let (t, j) = (pd.axis.period, 1.62);
    let beta = 1.0 - (-t / pd.axis.velocity_filter_tau).exp();
    let run = |ratio: f64| {
        let kp = ratio * pd.kp0();
        let kd = pd.kd_for(kp);
        let (mut th, mut om, mut prev, mut w) = (1e-3f64, 0.0f64, 1e-3f64, 0.0f64);
        let mut peak = [0.0f64; 2];
        for k in 0..4000 {
            w += beta * ((th - prev) / t - w);
            let u = -kp * th - kd * w;
            prev = th;
            th += t * om + t * t / (2.0 * j) * u;
            om += t / j * u;
            let half = usize::from(k >= 2000);
            peak[half] = peak[half].max(th.abs());
        }
        peak[1] / peak[0]
    };
    assert!(run(0.95 * r) < 1.0 && run(1.05 * r) > 1.0);
}

/// Sensitivity of the compliant bound to the drive estimates (reported, for the margin).
#[test]
fn stability_compliant_bound_and_its_sensitivity() {
    let pd = pd::Config::<f64>::default();
    let p = compliant::Params::default();
    let r = critical_kp_ratio(&ChainModel::compliant(&p), &pd).unwrap();
    eprintln!("compliant critical Kp/Kp0 (defaults): {r:.4}");
    let rigid = critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
    assert!(r > 1.0 && r < rigid);
    let lp = SampledLoop::new(&ChainModel::compliant(&p), &pd).unwrap();
    let rho_safe = lp.spectral_radius(GAIN_MARGIN * r * pd.kp0()).unwrap();
    let rho_kp0 = lp.spectral_radius(pd.kp0()).unwrap();
    eprintln!(
        "  ρ at the safe gain {:.3}: {rho_safe:.5}, at Kp0: {rho_kp0:.5}",
        GAIN_MARGIN * r
    );
    assert!(rho_safe < 0.95 && rho_kp0 < 0.95);
    let vary = |f: &dyn Fn(&mut compliant::Params)| {
        let mut q = p;
        f(&mut q);
        critical_kp_ratio(&ChainModel::compliant(&q), &pd).unwrap()
    };
    for (name, v) in [
        ("k2 0.5e6", vary(&|q| q.drive.mesh_stiffness = 0.5e6)),
        ("k2 3e6", vary(&|q| q.drive.mesh_stiffness = 3e6)),
        ("k2 0.7e6", vary(&|q| q.drive.mesh_stiffness = 0.7e6)),
        ("k2 1.3e6", vary(&|q| q.drive.mesh_stiffness = 1.3e6)),
        ("k1 1e6", vary(&|q| q.drive.shaft_stiffness = 1e6)),
        ("k1 1e8", vary(&|q| q.drive.shaft_stiffness = 1e8)),
        ("ζ 0.02", vary(&|q| q.drive.damping_ratio = 0.02)),
        ("ζ 0.1", vary(&|q| q.drive.damping_ratio = 0.1)),
    ] {
        eprintln!("  {name}: {v:.4}");
        assert!(v > 0.0 && v < rigid, "{name}");
    }
    // Stiff springs approach the rigid wheel.
    let stiff = vary(&|q| {
        q.drive.mesh_stiffness = 1e10;
        q.drive.shaft_stiffness = 1e10;
        q.drive.damping_ratio = 0.5;
    });
    eprintln!("  stiff (1e10): {stiff:.4}");
    assert!((stiff / rigid - 1.0).abs() < 0.05, "{stiff} vs {rigid}");
}

#[test]
fn stability_invalid_inputs_give_none() {
    let pd = pd::Config::<f64>::default();
    assert_eq!(
        critical_kp_ratio(&ChainModel::Rigid { inertia: -1.0 }, &pd),
        None
    );
    let mut p = compliant::Params::default();
    p.drive.mesh_stiffness = f64::NAN;
    assert_eq!(critical_kp_ratio(&ChainModel::compliant(&p), &pd), None);
    let mut bad = pd;
    bad.axis.period = 0.0;
    assert_eq!(
        critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &bad),
        None
    );
    let safe = safe_kp_max_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
    let crit = critical_kp_ratio(&ChainModel::Rigid { inertia: 1.62 }, &pd).unwrap();
    assert_eq!(safe, GAIN_MARGIN * crit);
}

#[test]
fn stability_compensated_loop_without_filters_is_the_plain_one() {
    let pd = pd::Config::<f64>::default();
    let model = ChainModel::compliant(&compliant::Params::default());
    let lp = SampledLoop::new(&model, &pd).unwrap();
    let kp = 3.0 * pd.kp0();
    assert_eq!(
        lp.closed_loop_compensated(kp, &Compensation::none()),
        lp.closed_loop(kp)
    );
    // A unit section (H = 1) on either path changes no eigenvalue.
    let unit = Coefficients {
        b0: 1.0,
        b1: 0.0,
        b2: 0.0,
        a1: 0.0,
        a2: 0.0,
    };
    let rho = lp.spectral_radius(kp).unwrap();
    for c in [Compensation::torque(unit), Compensation::derivative(unit)] {
        let r = lp.spectral_radius_compensated(kp, &c).unwrap();
        assert!((r - rho).abs() < 1e-12, "{r} vs {rho}");
    }
}

#[test]
fn stability_modes_of_the_default_chain() {
    let model = ChainModel::compliant(&compliant::Params::default());
    let w = model.modes();
    assert_eq!(w.len(), 2);
    // Independent: det(K − ω²M) = 0 at each mode.
    let (j, k1, k2) = ([0.8, 0.5, 0.32], 5e6, 1e6);
    for wi in &w {
        let l = wi * wi;
        let m = nalgebra::Matrix3::new(
            k1 - l * j[0],
            -k1,
            0.0,
            -k1,
            k1 + k2 - l * j[1],
            -k2,
            0.0,
            -k2,
            k2 - l * j[2],
        );
        assert!(
            m.determinant().abs() < 1e-9 * k1 * k1 * k2,
            "{wi}: {}",
            m.determinant()
        );
    }
    assert!(
        (w[0] - 1884.0).abs() < 1.0 && (w[1] - 4222.0).abs() < 1.0,
        "{w:?}"
    );
    assert!(ChainModel::Rigid { inertia: 1.62 }.modes().is_empty());
}

/// The lag raises the critical gain far more than the notch (the survey of the example
/// `stability_survey`), and `critical_kp_ratio` sees a configured `torque_filter`.
#[test]
fn stability_filters_raise_the_compliant_bound() {
    let model = ChainModel::compliant(&compliant::Params::default());
    let w1 = model.modes()[0];
    let plain = critical_kp_ratio(&model, &pd::Config::default()).unwrap();
    let with = |f: TorqueFilter<f64>| {
        let pd = pd::Config::<f64> {
            torque_filter: Some(f),
            ..Default::default()
        };
        let r = critical_kp_ratio(&model, &pd).unwrap();
        let lp = SampledLoop::new(&model, &pd).unwrap();
        assert_eq!(
            Some(r),
            lp.critical_kp_ratio_compensated(&Compensation::of_pd(&pd))
        );
        r
    };
    let notch = with(TorqueFilter::Notch(NotchConfig {
        frequency: w1,
        damping: 0.5,
        depth: 0.0,
    }));
    let lag = with(TorqueFilter::LeadLag(LeadLagConfig {
        zero: w1 / 4.0,
        pole: w1 / 12.0,
    }));
    eprintln!("compliant critical Kp/Kp0: plain {plain:.3}, notch {notch:.3}, lag {lag:.3}");
    assert!(notch > 1.3 * plain && lag > 6.0 * plain && lag > 4.0 * notch);
}
