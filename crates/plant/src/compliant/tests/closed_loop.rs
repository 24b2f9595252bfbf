//! Closed-loop, determinism, parameter and actuator tests of the compliant plant.

use super::{flat, frictionless, inertias};
use crate::compliant::{Clutch, Params, Plant};
use crate::{ParamError, RAD_PER_COUNT, Simulator, Worm};

/// PD moves, `τ = Kp·e − Kd·ω̂` on the encoder (`Kp = J·100²`, critically damped); `after`
/// sees the simulator after every period. Returns each move's final error, counts.
fn pd_moves<S: Simulator>(sim: &mut S, mut after: impl FnMut(&S)) -> Vec<i64> {
    let j: f64 = 1.62;
    let kp = j * 100.0 * 100.0;
    let kd = 2.0 * (j * kp).sqrt();
    let q = RAD_PER_COUNT;
    let mut finals = Vec::new();
    for mv in 0..6 {
        let start = 0.37 * mv as f64;
        let target = start + if mv % 2 == 0 { 1.0 } else { -1.0 } * 1f64.to_radians();
        sim.reset_to(start);
        sim.begin_move();
        let mut c = sim.counts();
        let mut last = c;
        for _ in 0..400 {
            let omega = (c - last) as f64 * q / sim.period();
            let u = kp * (target - c as f64 * q) - kd * omega;
            Simulator::step(sim, u);
            after(sim);
            (last, c) = (c, sim.counts());
        }
        finals.push(c - (target / q).round() as i64);
    }
    finals
}

/// With stiff couplings, no dead band and all friction at the worm contact, the chain is the
/// rigid wheel: a PD loop stops within one count of where it stops on the rigid plant.
///
/// Two differences remain by design and are removed here. The rigid plant picks the control
/// worm by the sign of `T_in`, the compliant one by the sign of the shaft's deflection (which
/// lags while the rotor brakes), so both worms get the same profiles. And a compliant chain breaks away
/// `√(2J_r·T_s/(k₁T_in))` late (the shaft must wind up first), so the friction impulse of each
/// start differs by ~1e-5 N·m·s; the PD's count-quantised derivative amplifies such sub-count
/// differences into count flips, which is why the stiffness is 1e10 (3 µs) and not 1e8.
#[test]
fn stiff_limit_reproduces_the_rigid_plant() {
    let mut p = Params::DEFAULT;
    p.rigid.friction.worm_b = p.rigid.friction.worm_a;
    p.drive.shaft_stiffness = 1e10;
    p.drive.mesh_stiffness = 1e10;
    p.drive.dead_band = 0.0;
    p.drive.rotor_friction = 0.0;
    p.drive.wheel_friction = 0.0;
    let r = pd_moves(&mut crate::Plant::new(p.rigid, 5).unwrap(), |_| {});
    let c = pd_moves(&mut Plant::new(p, 5).unwrap(), |_| {});
    for (a, b) in r.iter().zip(&c) {
        assert!((a - b).abs() <= 1, "rigid {r:?} vs compliant {c:?}");
    }
    // The misses are real friction misses, not zeros on both.
    assert!(r.iter().any(|&e| e.abs() >= 3), "{r:?}");
}

/// Bits of every period's state over a few PD moves with noise, variation and imperfections.
fn trace(seed: u64) -> Vec<(u64, u64, u64, i64)> {
    let mut p = Params::DEFAULT;
    p.rigid.encoder.noise = 0.4;
    p.drive.amplifier_offset = 0.2;
    p.drive.cogging_amplitude = 0.1;
    let mut plant = Plant::new(p, seed).unwrap();
    let mut out = Vec::new();
    pd_moves(&mut plant, |pl| {
        let [tr, tk, tw] = pl.angles();
        out.push((tw.to_bits(), tr.to_bits(), tk.to_bits(), pl.counts()));
    });
    out
}

#[test]
fn same_seed_is_bit_identical_and_seeds_differ() {
    assert_eq!(trace(9), trace(9));
    assert_ne!(trace(9), trace(10));
}

#[test]
fn invalid_parameters_are_refused_by_name() {
    let mut p = Params::DEFAULT;
    p.drive.shaft_stiffness = f64::NAN;
    assert_eq!(
        Plant::new(p, 0).unwrap_err(),
        ParamError::NotFinite("drive.shaft_stiffness")
    );
    p.drive.shaft_stiffness = 1e15; // would need ~10⁵ sub-steps per period
    assert_eq!(
        Plant::new(p, 0).unwrap_err(),
        ParamError::StepTooLarge("drive.shaft_stiffness")
    );
    p = Params::DEFAULT;
    p.rigid.friction.variation = -0.1;
    assert_eq!(
        Plant::new(p, 0).unwrap_err(),
        ParamError::OutOfRange("friction.variation")
    );
}

#[test]
fn the_engaged_clutch_picks_the_worm() {
    let mut plant = Plant::new(Params::DEFAULT, 0).unwrap();
    // The rotor needs about 1.1 ms to cross half the dead band.
    plant.step(-60.0);
    assert_eq!(plant.clutch(), Clutch::Gap);
    plant.step(-60.0);
    assert_eq!(plant.worm(), Worm::B);
    assert_eq!(plant.clutch(), Clutch::Engaged(Worm::B));
    assert!(plant.shaft_torque() < 0.0);
    plant.step(60.0);
    plant.step(60.0);
    assert_eq!(plant.clutch(), Clutch::Engaged(Worm::A));
    assert_eq!(plant.worm(), Worm::A);
    // The rotor rebounds into the gap: the worm that last drove stays in charge.
    plant.step(60.0);
    assert_eq!(plant.clutch(), Clutch::Gap);
    assert_eq!(plant.worm(), Worm::A);
}

/// Through the rattle of PD moves, sampled every 10 µs so that no engagement falls between
/// two looks:
/// - the clutch state agrees with the shaft deflection `Δ`: in the gap `|Δ| ≤ b`, engaged on
///   a side `±Δ ≥ b` (an edge located mid-step once chattered between engagement and release
///   at one instant and ended the step in the gap while the rotor drove on into the clutch);
/// - the control worm is always the engaged clutch's, and in the gap the one that drove last,
///   also after the looks where the shaft's damper pulls (`T₁` against the engaged side as
///   the deflection shrinks back towards the gap), where a rule by the sign of `T₁` hands the
///   drive to the other worm before every release.
#[test]
fn the_clutch_follows_the_deflection_and_picks_the_worm_while_the_damper_pulls() {
    let mut p = Params::DEFAULT;
    p.rigid.period = 1e-5;
    let mut plant = Plant::new(p, 3).unwrap();
    let b = 0.5 * p.drive.dead_band;
    let j = 1.62;
    let (kp, kd) = (j * 100.0 * 100.0, 2.0 * 1.62 * 100.0);
    let (mut engaged, mut gap, mut pulling) = (0, 0, 0);
    for mv in 0..4 {
        let start = 0.37 * f64::from(mv);
        let target = start + if mv % 2 == 0 { 1.0 } else { -1.0 } * 1f64.to_radians();
        plant.reset_to(start);
        plant.begin_move();
        let mut last = None;
        // Velocity from the wheel angle: at 10 µs a count difference would be all noise.
        let mut before = plant.wheel_angle();
        for _ in 0..40_000 {
            let theta = plant.wheel_angle();
            plant.step(kp * (target - theta) - kd * (theta - before) / 1e-5);
            before = theta;
            let delta = plant.rotor_angle() - plant.worm_angle();
            let slack = 1e-6 * b;
            match plant.clutch() {
                Clutch::Engaged(w) => {
                    let toward = if w == Worm::A { 1.0 } else { -1.0 };
                    assert!(
                        toward * delta >= b - slack,
                        "move {mv}: engaged {w:?} at Δ = {delta:e}"
                    );
                    assert_eq!(plant.worm(), w);
                    engaged += 1;
                    if toward * plant.shaft_torque() < 0.0 {
                        pulling += 1;
                    }
                    last = Some(w);
                }
                Clutch::Gap => {
                    assert!(
                        delta.abs() <= b + slack,
                        "move {mv}: in the gap at Δ = {delta:e}"
                    );
                    if let Some(w) = last {
                        assert_eq!(plant.worm(), w, "move {mv}, after {engaged} engaged looks");
                        gap += 1;
                    }
                }
            }
        }
    }
    assert!(
        engaged > 1000 && gap > 100,
        "{engaged} engaged, {gap} in the gap"
    );
    assert!(pulling > 0, "no look with the damper pulling in {engaged}");
}

#[test]
fn plant_and_params_are_send_and_sync() {
    fn check<T: Send + Sync>() {}
    check::<Plant>();
    check::<Params>();
    check::<crate::Measurement>();
}

/// A clone continues bit for bit like the original.
#[test]
fn clones_continue_identically() {
    let mut a = Plant::new(Params::DEFAULT, 3).unwrap();
    for _ in 0..50 {
        a.step(40.0);
    }
    let mut b = a.clone();
    for k in 0..200 {
        let u = if k % 7 < 3 { -25.0 } else { 30.0 };
        assert_eq!(a.step(u), b.step(u));
    }
    assert_eq!(a, b);
}

/// The amplifier offset is a torque on the rotor even at a zero command: the free chain's
/// centre of mass accelerates at `T_off/J`.
#[test]
fn amplifier_offset_drives_the_rotor() {
    let mut p = frictionless();
    p.drive.amplifier_offset = 0.3;
    p.drive.damping_ratio = 0.05;
    let mut plant = Plant::new(p, 0).unwrap();
    let j = inertias(&p);
    for k in 1..=500 {
        let m = plant.step(0.0);
        assert_eq!(m.torque, 0.3);
        let t = f64::from(k) * p.rigid.period;
        let com: f64 = (0..3).map(|i| j[i] * plant.angles()[i]).sum::<f64>() / p.rigid.inertia;
        let expected = 0.3 * t * t / (2.0 * p.rigid.inertia);
        assert!(
            (com - expected).abs() < 1e-9 * expected,
            "{k}: {com} vs {expected}"
        );
    }
}

/// Cogging is a torque on the rotor periodic in its angle: against a held wheel the chain
/// settles where the shaft and mesh carry `T_c·sin(P·N·θ_r)`.
#[test]
fn cogging_loads_the_chain_by_the_rotor_angle() {
    let mut p = flat(400.0, 300.0);
    p.drive.rotor_friction = 0.0;
    p.drive.wheel_friction = 1.0;
    p.drive.damping_ratio = 0.1;
    p.drive.dead_band = 0.0;
    p.drive.cogging_amplitude = 0.4;
    let order = f64::from(p.drive.cogging_periods) * p.rigid.actuator.gear_ratio;
    let start = 1.0 / order; // P·N·θ = 1 rad: sin = 0.84
    let mut plant = Plant::new(p, 0).unwrap();
    plant.reset_to(start);
    for _ in 0..2000 {
        plant.step(0.0);
    }
    let cog = 0.4 * (order * plant.rotor_angle()).sin();
    assert!(cog > 0.3);
    assert!(
        (plant.mesh_torque() - cog).abs() < 1e-9,
        "{} vs {cog}",
        plant.mesh_torque()
    );
    assert!((plant.shaft_torque() - cog).abs() < 1e-9);
    assert_eq!(plant.wheel_angle(), start);
}

proptest::proptest! {
    #![proptest_config(proptest::prelude::ProptestConfig::with_cases(24))]
    /// Any parameter set inside the documented ranges, driven by arbitrary commands (NaN and
    /// infinities included), runs without panicking and keeps a finite state.
    #[test]
    fn documented_ranges_run_finite(
        jr in 0.4f64..1.2, jk in 0.2f64..0.8, k1 in 1e6f64..1e8, k2 in 0.5e6f64..3e6,
        zeta in 0.02f64..0.1, band in 0.6f64..12.0, rho_r in 0.0f64..0.3, rho_w in 0.0f64..0.2,
        offset in -0.4f64..0.4, cog in 0.0f64..0.5, seed in 0u64..1000,
        commands in proptest::collection::vec(
            proptest::prop_oneof![
                -200.0f64..200.0,
                proptest::strategy::Just(f64::NAN),
                proptest::strategy::Just(f64::INFINITY),
            ],
            1..40,
        ),
    ) {
        let mut p = Params::DEFAULT;
        p.drive.rotor_inertia = jr;
        p.drive.worm_inertia = jk;
        p.rigid.inertia = jr + jk + 0.3;
        p.drive.shaft_stiffness = k1;
        p.drive.mesh_stiffness = k2;
        p.drive.damping_ratio = zeta;
        p.drive.dead_band = band * RAD_PER_COUNT;
        p.drive.rotor_friction = rho_r;
        p.drive.wheel_friction = rho_w;
        p.drive.amplifier_offset = offset;
        p.drive.cogging_amplitude = cog;
        let mut plant = Plant::new(p, seed).unwrap();
        plant.begin_move();
        for (k, &u) in commands.iter().cycle().take(300).enumerate() {
            let m = plant.step(u);
            proptest::prop_assert!(m.theta.is_finite() && m.omega.is_finite(), "{k}");
            proptest::prop_assert!(plant.angles().iter().chain(&plant.velocities()).all(|v| v.is_finite()));
            proptest::prop_assert!(plant.shaft_torque().is_finite() && plant.mesh_torque().is_finite());
        }
    }
}
