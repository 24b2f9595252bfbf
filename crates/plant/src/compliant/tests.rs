//! Tests of the compliant plant against independent results: closed-form eigenvalues, static
//! deflections, the energy balance, the dead band, the stick-slip slip, the rigid plant.

mod closed_loop;

use super::{Clutch, Params, Plant};
use crate::{Contact, DacResolution, FrictionParams, Profile, RAD_PER_COUNT, Worm};

/// No friction anywhere, no dead band, no damping, an ideal DAC.
fn frictionless() -> Params {
    let mut p = Params::DEFAULT;
    p.rigid.friction = FrictionParams::NONE;
    p.rigid.actuator.dac = DacResolution::Continuous;
    p.drive.rotor_friction = 0.0;
    p.drive.wheel_friction = 0.0;
    p.drive.damping_ratio = 0.0;
    p.drive.dead_band = 0.0;
    p
}

/// Flat friction `T_s`, `T_d` (before the shares), no preload, no variation, ideal DAC.
fn flat(ts: f64, td: f64) -> Params {
    let mut p = Params::DEFAULT;
    for w in [&mut p.rigid.friction.worm_a, &mut p.rigid.friction.worm_b] {
        w.static_friction = Profile::constant(ts);
        w.dynamic_friction = Profile::constant(td);
    }
    p.rigid.friction.preload_drag = 0.0;
    p.rigid.friction.variation = 0.0;
    p.rigid.actuator.dac = DacResolution::Continuous;
    p
}

fn inertias(p: &Params) -> [f64; 3] {
    [
        p.drive.rotor_inertia,
        p.drive.worm_inertia,
        p.wheel_inertia(),
    ]
}

/// Angular frequency of `signal` (sampled every `dt`) from its zero crossings, rad/s.
fn frequency(signal: &[f64], dt: f64) -> f64 {
    let mut crossings = Vec::new();
    for (k, w) in signal.windows(2).enumerate() {
        if (w[0] > 0.0) != (w[1] > 0.0) {
            crossings.push((k as f64 + w[0] / (w[0] - w[1])) * dt);
        }
    }
    assert!(crossings.len() > 40, "{} crossings", crossings.len());
    let n = crossings.len() - 1;
    core::f64::consts::PI * n as f64 / (crossings[n] - crossings[0])
}

/// Runs free vibration from `angles` at rest and returns the frequency of `θ_r − θ̄`, rad/s.
fn free_frequency(p: Params, angles: [f64; 3], steps: usize) -> f64 {
    let mut plant = Plant::new(p, 0).unwrap();
    plant.set_bodies(angles, [0.0; 3]);
    let signal: Vec<f64> = (0..steps)
        .map(|_| {
            plant.step(0.0);
            plant.rotor_angle()
        })
        .collect();
    frequency(&signal, p.rigid.period)
}

/// The nonzero eigenvalues `ω²` of the free three-mass chain: `det(K − λM) = −λ·q(λ)` with
/// `q(λ) = J_rJ_kJ_w λ² − (k₁J_w(J_r + J_k) + k₂J_r(J_k + J_w))λ + k₁k₂(J_r + J_k + J_w)`.
fn chain_eigenvalues(j: [f64; 3], k1: f64, k2: f64) -> (f64, f64) {
    let [jr, jk, jw] = j;
    let a = jr * jk * jw;
    let b = k1 * jw * (jr + jk) + k2 * jr * (jk + jw);
    let c = k1 * k2 * (jr + jk + jw);
    let r = (b * b - 4.0 * a * c).sqrt();
    ((b - r) / (2.0 * a), (b + r) / (2.0 * a))
}

/// The mode shape of `λ`, from the first and last rows of `(K − λM)v = 0`, scaled to `amp`
/// at the rotor.
fn mode_shape(j: [f64; 3], k1: f64, k2: f64, lambda: f64, amp: f64) -> [f64; 3] {
    let vk = amp * (k1 - lambda * j[0]) / k1;
    let vw = k2 * vk / (k2 - lambda * j[2]);
    [amp, vk, vw]
}

#[test]
fn three_mass_frequencies_match_the_characteristic_polynomial() {
    let mut p = frictionless();
    p.rigid.period = 1e-5;
    let (k1, k2) = (p.drive.shaft_stiffness, p.drive.mesh_stiffness);
    let j = inertias(&p);
    let (l1, l2) = chain_eigenvalues(j, k1, k2);
    for lambda in [l1, l2] {
        let shape = mode_shape(j, k1, k2, lambda, 1e-4);
        let w = free_frequency(p, shape, 20_000);
        let expected = lambda.sqrt();
        assert!((w / expected - 1.0).abs() < 5e-3, "{w} vs {expected}");
        // Far better than the ±0.5 % asked: the solution is exact, only sampling remains.
        assert!((w / expected - 1.0).abs() < 1e-5, "{w} vs {expected}");
    }
}

#[test]
fn two_mass_limits_match_their_closed_forms() {
    let mut p = frictionless();
    p.rigid.period = 1e-5;
    let [jr, jk, jw] = inertias(&p);
    // A stiff shaft: rotor and worms move as one body on the mesh spring.
    let mut stiff_shaft = p;
    stiff_shaft.drive.shaft_stiffness = 1e10;
    let ja = jr + jk;
    let k2 = p.drive.mesh_stiffness;
    let w = free_frequency(stiff_shaft, [jw * 1e-4, jw * 1e-4, -ja * 1e-4], 20_000);
    let expected = (k2 * (ja + jw) / (ja * jw)).sqrt();
    assert!((w / expected - 1.0).abs() < 5e-3, "{w} vs {expected}");
    // A stiff mesh: the rotor on the shaft spring against worms and wheel.
    let mut stiff_mesh = p;
    stiff_mesh.drive.mesh_stiffness = 1e10;
    let jb = jk + jw;
    let k1 = p.drive.shaft_stiffness;
    let w = free_frequency(stiff_mesh, [jb * 1e-4, -jr * 1e-4, -jr * 1e-4], 20_000);
    let expected = (k1 * (jr + jb) / (jr * jb)).sqrt();
    assert!((w / expected - 1.0).abs() < 5e-3, "{w} vs {expected}");
}

/// The wheel held by its bearing friction, a steady torque on the rotor: after the damped
/// transient the shaft is wound `b + T/k₁` and the mesh `T/k₂`.
#[test]
fn held_wheel_deflects_by_torque_over_stiffness() {
    // T_s = 400 N·m: above the overshoot of the mesh torque when the rotor, having crossed
    // the dead band freely, winds the chain up (up to ~2·T).
    let mut p = flat(400.0, 300.0);
    p.drive.rotor_friction = 0.0;
    p.drive.wheel_friction = 1.0;
    // With the wheel held, rotor and worms swing together on the mesh spring, damped only by
    // c₂ (ζ ≈ 0.4 of the pair value): a ratio of 0.1 settles it to 1e-12 within 2 s.
    p.drive.damping_ratio = 0.1;
    let torque = 50.0;
    let mut plant = Plant::new(p, 0).unwrap();
    plant.reset_to(0.25);
    for _ in 0..2000 {
        plant.step(torque);
    }
    let [tr, tk, tw] = plant.angles();
    let b = 0.5 * p.drive.dead_band;
    assert_eq!(tw, 0.25);
    assert_eq!(plant.contacts()[2], Contact::Stuck);
    let shaft = b + torque / p.drive.shaft_stiffness;
    let mesh = torque / p.drive.mesh_stiffness;
    assert!(
        ((tr - tk) - shaft).abs() < 1e-9 * shaft,
        "{} vs {shaft}",
        tr - tk
    );
    assert!(
        ((tk - tw) - mesh).abs() < 1e-9 * mesh,
        "{} vs {mesh}",
        tk - tw
    );
    assert!((plant.shaft_torque() - torque).abs() < 1e-7);
    assert!((plant.mesh_torque() - torque).abs() < 1e-7);
}

/// A steady torque on the free chain: after the transient each coupling carries what the
/// bodies beyond it need for the common acceleration `a = T/J`.
#[test]
fn accelerating_chain_carries_the_inertial_torques() {
    let mut p = frictionless();
    p.drive.damping_ratio = 0.1;
    let torque = 30.0;
    let mut plant = Plant::new(p, 0).unwrap();
    for _ in 0..500 {
        plant.step(torque);
    }
    let [_, jk, jw] = inertias(&p);
    let a = torque / p.rigid.inertia;
    let (t1, t2) = ((jk + jw) * a, jw * a);
    assert!((plant.shaft_torque() - t1).abs() < 1e-9 * t1);
    assert!((plant.mesh_torque() - t2).abs() < 1e-9 * t2);
    let [tr, tk, tw] = plant.angles();
    let (c1, c2) = p.damping();
    let (k1, k2) = (p.drive.shaft_stiffness, p.drive.mesh_stiffness);
    // In steady acceleration the relative velocities are 0: the springs alone carry it.
    assert!(((tk - tw) - t2 / k2).abs() < 1e-8 * t2 / k2);
    assert!(((tr - tk) - t1 / k1).abs() < 1e-8 * t1 / k1);
    assert!(c1 > 0.0 && c2 > 0.0);
}

/// Input work = kinetic + spring energy + what dampers, viscous and Coulomb friction
/// dissipated. Sampled finely (2.5 µs) so that Simpson's rule integrates the damper powers to
/// ~1e-10; friction is flat and every body keeps sliding forwards, so its work is `T_d·Δθ`.
#[test]
fn energy_balance_holds() {
    // The dead band only in undamped cases: a damper's power jumps when the clutch engages,
    // and Simpson's rule across such a kink errs by ~h·jump (2e-7 of the work here).
    for (damping, viscous, friction, band) in [
        (0.0, 0.0, false, true),
        (0.0, 0.7, true, true),
        (0.08, 0.0, false, false),
        (0.05, 0.7, true, false),
    ] {
        let mut p = flat(10.0, 8.0);
        if !friction {
            p.rigid.friction = FrictionParams::NONE;
        }
        p.rigid.friction.viscous = viscous;
        p.rigid.period = 2.5e-6;
        p.drive.damping_ratio = damping;
        if !band {
            p.drive.dead_band = 0.0;
        }
        p.drive.rotor_friction = 0.2;
        p.drive.wheel_friction = 0.3;
        let mut plant = Plant::new(p, 0).unwrap();
        let j = inertias(&p);
        let (k1, k2) = (p.drive.shaft_stiffness, p.drive.mesh_stiffness);
        let (c1, c2) = p.damping();
        let b = 0.5 * p.drive.dead_band;
        let energy = |pl: &Plant| {
            let [tr, tk, tw] = pl.angles();
            let w = pl.velocities();
            let d = tr - tk;
            let dz = if d > b {
                d - b
            } else if d < -b {
                d + b
            } else {
                0.0
            };
            (0..3).map(|i| 0.5 * j[i] * w[i] * w[i]).sum::<f64>()
                + 0.5 * k1 * dz * dz
                + 0.5 * k2 * (tk - tw) * (tk - tw)
        };
        let power = |pl: &Plant| {
            let w = pl.velocities();
            let d1 = if pl.clutch() == Clutch::Gap {
                0.0
            } else {
                w[0] - w[1]
            };
            c1 * d1 * d1 + c2 * (w[1] - w[2]) * (w[1] - w[2]) + viscous * w[1] * w[1]
        };
        plant.set_bodies([0.0; 3], [5.0; 3]);
        let start = plant.angles();
        let e0 = energy(&plant);
        let mut work = 0.0;
        let mut powers = vec![power(&plant)];
        let n = 8000; // 20 ms, even
        for k in 0..n {
            let torque = 30.0 + 10.0 * (k as f64 * 0.01).sin();
            let before = plant.rotor_angle();
            plant.step(torque);
            work += torque * (plant.rotor_angle() - before);
            powers.push(power(&plant));
            if friction {
                assert!(plant.velocities().iter().all(|&w| w > 0.0));
            }
        }
        let h = p.rigid.period;
        let simpson: f64 = (0..n / 2)
            .map(|i| powers[2 * i] + 4.0 * powers[2 * i + 1] + powers[2 * i + 2])
            .sum::<f64>()
            * h
            / 3.0;
        let end = plant.angles();
        let coulomb = if friction {
            let levels = [0.2 * 8.0, 0.5 * 8.0, 0.3 * 8.0];
            (0..3).map(|i| levels[i] * (end[i] - start[i])).sum()
        } else {
            0.0
        };
        let balance = energy(&plant) - e0 + simpson + coulomb;
        assert!(
            (balance - work).abs() < 1e-8 * work,
            "ζ = {damping}: {balance} vs {work} (dampers {simpson}, Coulomb {coulomb})"
        );
    }
}

/// Inside the dead band the rotor runs free (`θ_r = T·t²/(2J_r)`) and nothing reaches the
/// worms; past its edge the shaft takes the load. Both directions.
#[test]
fn no_torque_passes_inside_the_dead_band() {
    for (sign, worm) in [(1.0, Worm::A), (-1.0, Worm::B)] {
        let mut p = frictionless();
        p.drive.dead_band = 12.0 * RAD_PER_COUNT;
        let b = 0.5 * p.drive.dead_band;
        let torque = sign * 2.0;
        let jr = p.drive.rotor_inertia;
        let mut plant = Plant::new(p, 0).unwrap();
        plant.reset_to(0.3);
        assert_eq!(plant.clutch(), Clutch::Gap);
        let mut inside = 0;
        let mut engaged = None;
        for k in 1..=40 {
            plant.step(torque);
            let t = k as f64 * p.rigid.period;
            let free = torque * t * t / (2.0 * jr);
            if free.abs() < b {
                inside += 1;
                assert_eq!(plant.clutch(), Clutch::Gap);
                assert_eq!((plant.worm_angle(), plant.wheel_angle()), (0.3, 0.3));
                assert_eq!((plant.shaft_torque(), plant.mesh_torque()), (0.0, 0.0));
                let moved = plant.rotor_angle() - 0.3;
                assert!(
                    (moved - free).abs() < 1e-9 * free.abs(),
                    "{moved} vs {free}"
                );
            } else if engaged.is_none() {
                engaged = Some((plant.clutch(), plant.worm()));
            }
        }
        assert!(inside >= 10);
        // Undamped, the worms may later run ahead and reopen the gap; the first engagement
        // is on the side of the torque.
        assert_eq!(engaged, Some((Clutch::Engaged(worm), worm)));
        assert!(sign * (plant.wheel_angle() - 0.3) > 0.0);
    }
}

/// The wheel held by Karnopp friction under the mesh spring loaded just past `T_s`, worms held
/// by theirs: it breaks free, swings half a cycle about the Coulomb level and sticks again,
/// `2(k₂δ − T_d)/k₂` further on (→ `2(T_s − T_d)/k₂` as the overload vanishes).
#[test]
fn breakaway_slips_twice_the_friction_drop_over_the_stiffness() {
    let mut p = flat(100.0, 80.0);
    p.drive.rotor_friction = 0.0;
    p.drive.wheel_friction = 0.1; // wheel: T_s = 10, T_d = 8; worms: 90, 72
    p.drive.damping_ratio = 0.0;
    p.drive.dead_band = 0.0;
    let k2 = p.drive.mesh_stiffness;
    let (ts, td) = (10.0, 8.0);
    let overload = 1e-3;
    let delta = (ts + overload) / k2;
    let mut plant = Plant::new(p, 0).unwrap();
    plant.set_bodies([0.0, 0.0, -delta], [0.0; 3]);
    for _ in 0..10 {
        plant.step(0.0);
    }
    // The frictionless rotor counts as sliding (nothing holds it) but feels no torque.
    assert_eq!(plant.contacts()[1..], [Contact::Stuck; 2]);
    assert_eq!(plant.velocities()[1..], [0.0; 2]);
    assert!(plant.velocities()[0].abs() < 1e-15);
    let slip = plant.wheel_angle() + delta;
    let expected = 2.0 * (k2 * delta - td) / k2;
    assert!(
        (slip - expected).abs() < 1e-9 * expected,
        "{slip} vs {expected}"
    );
    let limit = 2.0 * (ts - td) / k2;
    assert!((slip - limit).abs() <= 2.0 * overload / k2 * 1.000_001);
    assert_eq!(plant.worm_angle(), 0.0);
    assert!(plant.rotor_angle().abs() < 1e-15);
}

/// The free chain's modal damping ratios `ζᵢ = φᵢᵀCφᵢ/(2ωᵢ·φᵢᵀMφᵢ)` (undamped mode shapes,
/// light damping) stay in the documented 0.02–0.1 for the default ζ = 0.05.
#[test]
fn modal_damping_ratios_are_near_the_pair_ratio() {
    let p = Params::DEFAULT;
    let j = inertias(&p);
    let (k1, k2) = (p.drive.shaft_stiffness, p.drive.mesh_stiffness);
    let (c1, c2) = p.damping();
    let (l1, l2) = chain_eigenvalues(j, k1, k2);
    for lambda in [l1, l2] {
        let v = mode_shape(j, k1, k2, lambda, 1.0);
        let mass: f64 = (0..3).map(|i| j[i] * v[i] * v[i]).sum();
        let damp = c1 * (v[0] - v[1]).powi(2) + c2 * (v[1] - v[2]).powi(2);
        let zeta = damp / (2.0 * lambda.sqrt() * mass);
        println!("ω = {:.0} rad/s, ζ = {zeta:.4}", lambda.sqrt());
        assert!((0.02..=0.1).contains(&zeta), "{zeta}");
    }
}
