//! The monitor's tests: its figures against the closed forms of docs/design.md §14, healthy
//! tables that must pass and faults that must be caught.

use super::thresholds::Thresholds;
use super::*;
use core::f64::consts::{PI, TAU};
use proptest::prelude::*;
use twinworm_profile::{ARGUMENT_GUARD, Harmonic, Profile};

/// The default model's figures, from the equations of docs/design.md §14 evaluated by hand.
#[test]
fn thresholds_match_the_closed_form() {
    let q = TAU / 200_000.0;
    let (t, j, ts, delta, kappa) = (1e-3, 1.62, (9.0 * 1.28 + 0.5) * 1.1, 0.1, 0.95);
    let reach = (180.0 + ts) / j * t * t / q;
    let m = Bounds::<f64>::default();
    assert!((m.reach_counts() - reach).abs() < 1e-12);
    assert!((reach - 3.7966).abs() < 1e-4);
    let th = Thresholds::of(&m);
    // The jump check: without known commands, ±(A·T²/q + 2); with `u` held, the range
    // of `(κu ± δ ∓ T_s⁺)·T²/(Jq) ± 2`.
    let c = t * t / (j * q);
    // The alarm thresholds are those bounds rounded outwards to whole counts.
    assert_eq!(th.jump_limits([f64::NAN; 2]), (-6, 6));
    assert!((reach + 2.0 - 5.7966).abs() < 1e-4);
    for u in [100.0, -37.5, 180.0] {
        let (low, high) = th.jump_limits([u, u]);
        let (small, large) = if u > 0.0 { (0.95, 1.05) } else { (1.05, 0.95) };
        let upper = c * ((large * u + delta).min(180.0) + ts) + 2.0;
        let lower = c * (small * u - delta - ts) - 2.0;
        assert_eq!(
            (low, high),
            (lower.floor() as i64, upper.ceil() as i64),
            "{u}"
        );
    }
    // At full torque a frozen reading (0) is beyond the lower bound: 0.95·180 − 0.1 −
    // 13.22 N·m leaves 3.10 − 2 = 1.10 counts.
    assert_eq!(th.jump_limits([180.0, 180.0]).0, 1);
    // The widest range: `κ⁺u + δ` reaches `T_max` at `u = (T_max − δ)/κ⁺`.
    let widest = 180.0 - (0.95 * (180.0 - delta) / 1.05 - delta);
    let least = c * (widest + 2.0 * ts) + 4.0;
    assert!((m.least_caught_jump() - least).abs() < 1e-9);
    assert!((least - 4.8602).abs() < 1e-4, "{least}");
    let g = |w: f64| w * w * t * t / (4.0 * q);
    let a1 = 2.0 / g(16.0);
    let expected = [2.0 / g(128.0), a1, 4.0 * a1, 16.0 * a1].map(|a| (j * a + ts + delta) / kappa);
    for (l, e) in m.levels().iter().zip(expected) {
        assert!((l - e).abs() < 1e-9, "{l} vs {e}");
    }
    assert!((m.levels()[1] - 15.697).abs() < 1e-3);
    // A frozen reading fails the 16-period window at L₁, the 8-period one at L₂ and the
    // 128-period one at L₀: the alarm bound there is 0 (to rounding).
    let l = m.levels();
    for (w, level) in [(16, l[1]), (8, l[2]), (128, l[0])] {
        let bound = th.alarm_bound(w, th.drive(level), ts).unwrap();
        assert!(bound.abs() < 1e-6, "W = {w}: {bound}");
    }
}

/// The nominal table's static friction: `9·[1 + 0.15 cos(θ − φ₁) + 0.10 cos(90θ − φ₉₀) +
/// 0.03 cos(180θ − φ₁₈₀)]` N·m with worm A's and worm B's phases, preload 0.5 N·m, 10 %
/// variation allowance.
fn nominal() -> BreakawayProfile<f64> {
    let worm = |p1: f64, p90: f64, p180: f64| {
        Profile::new(
            9.0,
            [
                Harmonic::new(1, 1.35, p1),
                Harmonic::new(90, 0.9, p90),
                Harmonic::new(180, 0.27, p180),
            ],
        )
    };
    BreakawayProfile {
        worm_a: worm(0.5, 1.2, 2.6),
        worm_b: worm(0.5 + PI, 2.9, 0.4),
        preload: 0.5,
        variation: 0.1,
        profile_error: 0.0,
    }
}

fn with_profile() -> Bounds<f64> {
    Bounds {
        breakaway_profile: Some(nominal()),
        ..Bounds::default()
    }
}

/// The largest of `profile` over `n + 1` evenly spaced points of `[lo, hi]`.
fn brute_max(profile: &Profile<f64>, lo: f64, hi: f64, n: u32) -> f64 {
    (0..=n)
        .map(|i| profile.value(lo + (hi - lo) * f64::from(i) / f64::from(n)))
        .fold(f64::NEG_INFINITY, f64::max)
}

/// The reading of the lowest static friction of worm A (a 1-count grid over the wheel).
fn trough() -> i64 {
    let a = nominal().worm_a;
    (0..200_000i64)
        .min_by(|&x, &y| {
            let v = |n: i64| a.value(n as f64 * TAU / 200_000.0);
            v(x).total_cmp(&v(y))
        })
        .unwrap_or(0)
}

#[test]
fn the_local_bound_is_below_the_global_one_where_the_friction_is_low() {
    let m = with_profile();
    let n = trough();
    let local = m.breakaway_between(n, n, 1);
    // At the trough T_s,A is 9 − 1.35 − 0.9 − 0.27 at most (the terms need not align).
    let at = nominal().worm_a.value(n as f64 * TAU / 200_000.0);
    assert!(local < m.breakaway - 4.0, "{local}");
    assert!(local >= (at + 0.5) * 1.1, "{local} vs {at}");
    // Widened by the rounding and A·T²/(8q): at most a few counts of Lipschitz slope.
    let lipschitz = 1.35 + 0.9 * 90.0 + 0.27 * 180.0;
    let q = TAU / 200_000.0;
    assert!(
        local <= (at + 0.5 + lipschitz * 3.0 * q) * 1.1,
        "{local} vs {at}"
    );
    // Worm B meshes elsewhere; a whole revolution gives the global figure.
    assert!(m.breakaway_between(n, n, -1) > local);
    assert_eq!(m.breakaway_between(0, 200_000, 1), m.breakaway);
    // Without a profile, or on a compliant drive (both worms, each at least its mean).
    assert_eq!(
        Bounds::<f64>::default().breakaway_between(n, n, 1),
        m.breakaway
    );
    let compliant = Bounds {
        compliance_counts: 5.9,
        ..with_profile()
    };
    let c = compliant.breakaway_between(n, n, 1);
    assert!(c >= (9.0 + 0.5) * 1.1 && c < m.breakaway, "{c}");
}

#[test]
fn a_freeze_at_rest_above_the_local_bound_is_caught_within_sixteen_ticks() {
    let model = with_profile();
    let n = trough();
    let local = model.levels_between(n, n, 1)[1];
    let global = model.levels()[1];
    assert!(local < global - 4.0, "{local} vs {global}");
    for u in [local, 0.5 * (local + global), global - 0.01] {
        let mut m = Monitor::new(&model).unwrap();
        let found = feed(&mut m, 0..100, u, |_| n);
        assert!(
            matches!(found, Some((k, Implausibility::NoMotion)) if k <= 16),
            "{u}: {found:?}"
        );
        // The global bound alone sees nothing within 16 ticks (below L₀ never).
        let mut m = Monitor::default();
        assert_eq!(feed(&mut m, 0..17, u, |_| n), None, "{u}");
    }
    // In f32 too.
    let model32 = Bounds::<f32> {
        breakaway_profile: Some(BreakawayProfile {
            worm_a: nominal().worm_a.cast(),
            worm_b: Profile::constant(9.0),
            preload: 0.5,
            variation: 0.1,
            profile_error: 0.0,
        }),
        ..Bounds::default()
    };
    let mut m = Monitor::new(&model32).unwrap();
    let u = 0.5 * (local + global) as f32;
    let found = (0..100).find_map(|k| m.check(n, u).map(|w| (k, w)));
    assert!(matches!(found, Some((k, _)) if k <= 16), "{found:?}");
    // Just above the local L₀ the slow window catches it within 128 + 16 ticks.
    let slow = model.levels_between(n, n, 1)[0] + 1e-6;
    let mut m = Monitor::new(&model).unwrap();
    let found = feed(&mut m, 0..400, slow, |_| n);
    assert!(
        matches!(found, Some((k, Implausibility::NoMotion)) if k <= 144),
        "{found:?}"
    );
    // Below the local level no curvature is guaranteed: the reading may rest.
    let mut m = Monitor::new(&model).unwrap();
    let below = model.breakaway_between(n, n, 1) - 0.01;
    assert_eq!(feed(&mut m, 0..1000, below, |_| n), None);
}

#[test]
fn a_healthy_start_at_the_trough_is_plausible() {
    // The true friction at the trough (nominal, no variation), the table from rest.
    let n = trough();
    let q = TAU / 200_000.0;
    let at = nominal().worm_a.value(n as f64 * q) + 0.5;
    let model = with_profile();
    for u in [
        at + 0.01,
        model.levels_between(n, n, 1)[1],
        12.0,
        30.0,
        180.0,
    ] {
        let mut m = Monitor::new(&model).unwrap();
        let a = (0.95 * u - at) / 1.62;
        let motion = |k: i64| n + (a * (k as f64 * 1e-3).powi(2) / 2.0 / q).floor() as i64;
        assert_eq!(feed(&mut m, 0..300, u, motion), None, "u = {u}");
    }
}

proptest! {
    /// Each term's bound is its exact maximum over the interval (a fine grid's maximum,
    /// up to the grid's spacing), and a profile's bound covers its grid maximum and is
    /// never above the Lipschitz bound `T(c) + h·Σ|aᵢ|kᵢ`.
    #[test]
    fn the_interval_bound_against_a_fine_grid(
        terms in proptest::collection::vec((1u16..200, -3.0f64..3.0, -10.0f64..10.0), 1..=4),
        centre in -10.0f64..10.0,
        half in 0.0f64..0.05,
    ) {
        let terms: Vec<_> = terms.iter().map(|&(order, amplitude, phase)| Harmonic::new(order, amplitude, phase)).collect();
        let profile = Profile::from_slice(20.0, &terms).unwrap();
        let n = 20_000;
        let spacing = 2.0 * half / f64::from(n);
        for h in profile.harmonics() {
            let single = Profile::new(0.0, [*h]);
            let exact = brute_max(&single, centre - half, centre + half, n);
            let bound = single.upper_bound_near(centre, half);
            // The grid misses the peak by at most half a spacing; the bound widens each
            // term's reach by ARGUMENT_GUARD.
            let slack = h.amplitude.abs()
                * ((f64::from(h.order) * spacing).powi(2) + ARGUMENT_GUARD);
            prop_assert!(bound >= exact - 1e-12, "{bound} < {exact}");
            prop_assert!(bound <= exact + slack + 1e-12, "{bound} > {exact}");
        }
        let bound = profile.upper_bound_near(centre, half);
        prop_assert!(bound >= brute_max(&profile, centre - half, centre + half, n) - 1e-12);
        let lipschitz: f64 = profile.harmonics().iter().map(|h| h.amplitude.abs() * f64::from(h.order)).sum();
        prop_assert!(bound <= profile.value(centre) + half * lipschitz + 1e-9);
        prop_assert!(bound <= profile.upper_bound() + 1e-12);
    }

    /// The window bound covers the profile at every position a window can visit, and is
    /// never above the global bound.
    #[test]
    fn the_window_bound_covers_the_profile_over_the_widened_span(
        lowest in -1_000_000i64..1_000_000,
        width in 0i64..3000,
        sign in prop_oneof![Just(1i8), Just(-1i8)],
    ) {
        let m = with_profile();
        let bound = m.breakaway_between(lowest, lowest + width, sign);
        prop_assert!(bound <= m.breakaway);
        let p = nominal();
        let worm = if sign > 0 { p.worm_a } else { p.worm_b };
        let q = TAU / 200_000.0;
        // Widening of the rigid default: ⌈A·T²/(8q)⌉ = 1 count each side, + 1 rounding.
        let seen = brute_max(&worm, (lowest - 1) as f64 * q, (lowest + width + 2) as f64 * q, 4 * (width as u32 + 3));
        prop_assert!(bound >= (seen + 0.5) * 1.1 - 1e-9 || bound == m.breakaway, "{bound} vs {seen}");
    }
}

/// Feeds `n` ticks of a constant command `u` to a table whose reading follows `reading(k)`.
fn feed(
    monitor: &mut Monitor<f64>,
    ticks: core::ops::Range<i64>,
    u: f64,
    reading: impl Fn(i64) -> i64,
) -> Option<(i64, Implausibility)> {
    ticks
        .into_iter()
        .find_map(|k| monitor.check(reading(k), u).map(|w| (k, w)))
}

/// The rigid table under torque `u` from rest at 0: `θ = a·(kT)²/2`, `a = (u − T_s)/J`
/// with the true friction 9 N·m.
fn parabola(u: f64) -> impl Fn(i64) -> i64 {
    let q = core::f64::consts::TAU / 200_000.0;
    let a = (u - 9.0) / 1.62;
    move |k| (a * (k as f64 * 1e-3).powi(2) / 2.0 / q).floor() as i64
}

#[test]
fn a_healthy_acceleration_is_plausible() {
    for u in [0.0f64, 5.0, 14.0, 16.0, 21.0, 60.0, 180.0] {
        let mut m = Monitor::default();
        let motion = parabola(u.max(9.0));
        assert_eq!(feed(&mut m, 0..300, u, &motion), None, "u = {u}");
    }
}

#[test]
fn a_frozen_reading_under_torque_is_caught_by_the_end_of_its_window() {
    let l = Bounds::<f64>::default().levels();
    for (u, within) in [(l[1], 16), (l[2], 8), (l[0] + 1e-6, 144), (180.0, 8)] {
        let mut m = Monitor::default();
        // Commands from tick 0; the first interval ends at tick 1.
        let found = feed(&mut m, 0..400, u, |_| 1234);
        let (tick, what) = found.unwrap_or_else(|| panic!("u = {u}: not caught"));
        assert_eq!(what, Implausibility::NoMotion);
        assert!(tick <= within, "u = {u}: caught at {tick}");
    }
    // Below the breakaway bound a reading at rest is plausible.
    let mut m = Monitor::default();
    assert_eq!(feed(&mut m, 0..1000, 13.0, |_| 1234), None);
}

#[test]
fn motion_against_the_torque_is_caught() {
    let mut m = Monitor::default();
    let away = parabola(40.0);
    let found = feed(&mut m, 0..100, -40.0, away);
    assert_eq!(found.map(|f| f.1), Some(Implausibility::AgainstTorque));
    assert!(found.is_some_and(|f| f.0 <= 8), "{found:?}");
}

#[test]
fn a_jump_is_caught_in_its_tick() {
    let motion = parabola(60.0);
    for size in [5, -5, 12, 500, -100_000, i64::MAX / 4] {
        let mut m = Monitor::default();
        let found = feed(&mut m, 0..300, 60.0, |k| {
            motion(k) + if k >= 150 { size } else { 0 }
        });
        assert_eq!(found, Some((150, Implausibility::Jump)), "size {size}");
    }
}

#[test]
fn reset_forgets_the_history() {
    let mut m = Monitor::default();
    assert_eq!(feed(&mut m, 0..10, 0.0, |k| 100 * k), None);
    m.reset();
    // A new start far away is not a jump.
    assert_eq!(m.check(1_000_000, 0.0), None);
    assert_eq!(m.check(1_000_000, 0.0), None);
}

/// The state's size, measured: readings (17 + 9 × 4 B), the last 16 commands, eight slow
/// blocks (12 B each), the thresholds with the two worms' profiles, the cached bound of each
/// fast window and the last commands. The module docs state this figure; it is quoted nowhere
/// else.
#[test]
fn the_state_is_small() {
    let size = core::mem::size_of::<Monitor<f32>>();
    assert_eq!(size, STATE_BYTES);
    let stated = format!("The state is {STATE_BYTES} bytes in `f32`");
    let docs = include_str!("mod.rs").replace("\n//! ", " ");
    assert!(docs.contains(&stated), "the module docs must say: {stated}");
}

/// `size_of::<Monitor<f32>>()`, bytes.
const STATE_BYTES: usize = 656;

#[test]
fn an_off_monitor_checks_nothing() {
    let mut m = Monitor::<f64>::off();
    assert!(!m.is_enabled());
    assert_eq!(feed(&mut m, 0..100, 180.0, |k| k * k * 1000), None);
    m.reset();
    assert!(!m.is_enabled());
}

#[test]
fn validation_names_the_field() {
    let bad = Bounds {
        inertia: 0.0,
        ..Bounds::<f32>::default()
    };
    assert_eq!(Monitor::new(&bad).unwrap_err().field, "inertia");
    let bad = Bounds {
        torque_gain_max: 0.5,
        ..Bounds::<f64>::default()
    };
    assert_eq!(bad.validate().unwrap_err().field, "torque_gain_max");
    let bad = Bounds {
        compliance_counts: f64::NAN,
        ..Bounds::<f64>::default()
    };
    assert_eq!(bad.validate().unwrap_err().field, "compliance_counts");
    assert!(Bounds::<f32>::default().validate().is_ok());
    assert!(with_profile().validate().is_ok());
    let mut p = nominal();
    p.worm_b.harmonics_mut()[0].order = 0;
    let bad = Bounds {
        breakaway_profile: Some(p),
        ..Bounds::default()
    };
    assert_eq!(
        bad.validate().unwrap_err().field,
        "breakaway_profile.worm_b"
    );
    let mut p = nominal();
    p.worm_a = p.worm_a.with_mean(1.0); // below its amplitudes: negative friction somewhere
    let bad = Bounds {
        breakaway_profile: Some(p),
        ..Bounds::default()
    };
    assert_eq!(
        bad.validate().unwrap_err().field,
        "breakaway_profile.worm_a"
    );
    let mut p = nominal();
    p.variation = -0.5;
    let bad = Bounds {
        breakaway_profile: Some(p),
        ..Bounds::default()
    };
    assert_eq!(
        bad.validate().unwrap_err().field,
        "breakaway_profile.variation"
    );
    // A revolution that is not a whole number of counts.
    let bad = Bounds {
        rad_per_count: 1e-5,
        ..with_profile()
    };
    assert_eq!(bad.validate().unwrap_err().field, "rad_per_count");
}

proptest! {
    /// Any reading stream and finite command stream: no panic, and once a cause is
    /// reported it is one of the three.
    #[test]
    fn never_panics_on_any_stream(
        readings in proptest::collection::vec(any::<i64>(), 0..300),
        torques in proptest::collection::vec(-1e6f64..1e6, 1..300),
    ) {
        let mut m = Monitor::<f64>::default();
        for (k, &n) in readings.iter().enumerate() {
            let _ = m.check(n, torques[k % torques.len()]);
        }
    }

    /// The same with the nominal profiles, in f32 and f64, and any window span.
    #[test]
    fn never_panics_with_a_profile(
        readings in proptest::collection::vec(any::<i64>(), 0..300),
        torques in proptest::collection::vec(-1e6f64..1e6, 1..300),
        lowest in any::<i64>(),
        highest in any::<i64>(),
    ) {
        let model = with_profile();
        let mut m = Monitor::new(&model).unwrap();
        for (k, &n) in readings.iter().enumerate() {
            let _ = m.check(n, torques[k % torques.len()]);
        }
        let _ = model.breakaway_between(lowest, highest, 0);
        let bound = model.breakaway_between(lowest, highest, 1);
        prop_assert!(bound.is_finite() && bound <= model.breakaway);
        let mut m32 = Monitor::<f32>::new(&Bounds {
            breakaway_profile: Some(BreakawayProfile {
                worm_a: Profile::constant(7.0),
                worm_b: Profile::constant(8.0),
                preload: 0.5,
                variation: 0.1,
                profile_error: 0.2,
            }),
            ..Bounds::default()
        })
        .unwrap();
        for (k, &n) in readings.iter().enumerate() {
            let _ = m32.check(n, torques[k % torques.len()] as f32);
        }
    }

    /// A rigid body under random commands (each tick's torque anywhere in its
    /// `[κ⁻u − δ, κ⁺u + δ]`, the friction anywhere in `±T_s⁺`, both held over the period
    /// and integrated in closed form), read through a floor with a random offset: no
    /// alarm while healthy, and a jump of at least `least_caught_jump` counts caught in
    /// the tick it happens.
    #[test]
    fn every_jump_above_the_stated_size_is_caught_in_its_tick(
        seed in any::<u64>(),
        offset in 0.0f64..1.0,
        at in 3usize..60,
        extra in 0i64..40,
        negative in any::<bool>(),
    ) {
        let m = Bounds::<f64>::default();
        let mut monitor = Monitor::new(&m).unwrap();
        // The board's monitor in `f32` sees the same readings and commands.
        let mut board = Monitor::<f32>::default();
        let (t, j, q) = (m.period, m.inertia, m.rad_per_count);
        let mut rng = seed | 1;
        let mut uniform = move || {
            // xorshift64: a stream independent of the monitor's arithmetic.
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng >> 11) as f64 / (1u64 << 53) as f64
        };
        let least = m.least_caught_jump().ceil() as i64;
        prop_assert!(least == 5);
        let size = (least + extra) * if negative { -1 } else { 1 };
        let (mut angle, mut speed) = (0.0f64, 0.0f64);
        let mut command = 0.0;
        for k in 0..80usize {
            let reading = (angle / q + offset).floor() as i64
                + if k >= at { size } else { 0 };
            // This tick's command anywhere in ±T_max (and beyond), sometimes held.
            if uniform() < 0.7 {
                command = f64::from(((2.0 * uniform() - 1.0) * 190.0) as f32);
            }
            let found = monitor.check(reading, command);
            let found_on_board = board.check(reading, command as f32);
            if k == at {
                prop_assert_eq!(found, Some(Implausibility::Jump), "size {}", size);
                prop_assert_eq!(found_on_board, Some(Implausibility::Jump), "f32, size {}", size);
                break;
            }
            prop_assert_eq!(found, None, "healthy tick {}", k);
            prop_assert_eq!(found_on_board, None, "f32, healthy tick {}", k);
            let gain = 0.95 + 0.1 * uniform();
            let torque = (gain * command + (2.0 * uniform() - 1.0) * m.torque_resolution)
                .clamp(-m.max_torque, m.max_torque);
            let friction = (2.0 * uniform() - 1.0) * m.breakaway;
            let a = (torque - friction) / j;
            angle += speed * t + a * t * t / 2.0;
            speed += a * t;
        }
    }

    /// The jump check's rounding to whole counts gives what `floor`/`ceil` and the saturating
    /// conversion give, in `f32` and `f64`, across the `i32` edge, beyond `2⁶³`, at NaN and ∞.
    #[test]
    fn whole_counts_are_those_of_floor_and_ceil(
        bits in any::<u32>(),
        wide in any::<u64>(),
        near in -3.0e9f64..3.0e9,
    ) {
        use super::thresholds::{ceil_i64, floor_i64, saturating_i64};
        let single = f32::from_bits(bits);
        prop_assert_eq!(floor_i64(single, 7), saturating_i64(single.floor(), 7), "{}", single);
        prop_assert_eq!(ceil_i64(single, 7), saturating_i64(single.ceil(), 7), "{}", single);
        for x in [f64::from_bits(wide), near, near.round(), near as f32 as f64] {
            prop_assert_eq!(floor_i64(x, 7), saturating_i64(x.floor(), 7), "{}", x);
            prop_assert_eq!(ceil_i64(x, 7), saturating_i64(x.ceil(), 7), "{}", x);
        }
        for x in [f32::NAN, f32::INFINITY, -f32::INFINITY, -0.0, 2_147_483_648.0, -2_147_483_648.0, -2_147_483_904.0, -0.5, 0.5] {
            prop_assert_eq!(floor_i64(x, 7), saturating_i64(x.floor(), 7), "{}", x);
            prop_assert_eq!(ceil_i64(x, 7), saturating_i64(x.ceil(), 7), "{}", x);
        }
    }

    /// A healthy rigid table under any constant command never alarms.
    #[test]
    fn a_healthy_parabola_never_alarms(u in -180.0f64..180.0, start in -1_000_000i64..1_000_000) {
        let mut m = Monitor::<f64>::default();
        let motion = parabola(u.abs().max(9.0));
        let sign = if u < 0.0 { -1 } else { 1 };
        prop_assert_eq!(feed(&mut m, 0..200, u, |k| start + sign * motion(k)), None);
    }
}
