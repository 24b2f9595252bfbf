//! Property tests of the invariants the fuzz targets (`fuzz/`) check, in `cargo test`:
//!
//! - a fuzzy system built through the public API returns `None` or a finite value inside its
//!   output universe, for any input (NaN and infinities included);
//! - the controllers under the `Runner` command a finite torque within their limit on any
//!   encoder stream, and zero from a fault on;
//! - the model file parser and the log reader return a value or an error on any text or bytes,
//!   never a panic.
//!
//! The strategies keep parameters within `±10⁶` (the fuzz targets draw whole `f64`s); the
//! shrunk counterexample of a failure is the regression test to add.

use proptest::prelude::*;
use std::sync::atomic::{AtomicUsize, Ordering};
use twinworm::control::{
    Controller, fuzzy1, fuzzy2,
    hw::{ErrorKind, ErrorType, Hardware},
    monitor::{Bounds, Monitor},
    pd, pdf,
    run::Runner,
    supervisor::{Limits, Supervisor},
};
use twinworm::fuzzy::{
    And, Config, Defuzzifier, Mamdani1, Mamdani2, RuleTable1, RuleTable2, Term, Variable,
};

/// A membership term from four sorted numbers: a triangle when `tri`, else a trapezoid.
fn term(mut v: [f64; 4], tri: bool) -> Option<Term<f64>> {
    v.sort_by(f64::total_cmp);
    if tri {
        Term::triangle(v[0], v[1], v[2]).ok()
    } else {
        Term::trapezoid(v[0], v[1], v[2], v[3]).ok()
    }
}

fn terms<const N: usize>(raw: &[([f64; 4], bool)]) -> Option<[Term<f64>; N]> {
    let mut out = [Term::triangle(0.0, 0.5, 1.0).ok()?; N];
    for (slot, &(v, tri)) in out.iter_mut().zip(raw) {
        *slot = term(v, tri)?;
    }
    Some(out)
}

/// A variable over `[lo, lo + width]` whose terms' vertices are the fractions `raw` of it
/// (in `[−0.5, 1.5]`: terms may reach past the universe).
fn variable<const N: usize>(
    lo: f64,
    width: f64,
    raw: &[([f64; 4], bool)],
) -> Option<Variable<f64, N>> {
    let scaled: Vec<([f64; 4], bool)> = raw
        .iter()
        .map(|&(v, tri)| (v.map(|f| lo + f * width), tri))
        .collect();
    Variable::new(lo, lo + width, terms::<N>(&scaled)?).ok()
}

fn config(defuzz: u8, points: u32, product: bool) -> Config<f64> {
    Config {
        and: if product { And::Product } else { And::Min },
        defuzzifier: match defuzz % 3 {
            0 => Defuzzifier::Centroid,
            1 => Defuzzifier::Sampled { points },
            _ => Defuzzifier::WeightedAverage,
        },
        fallback: None,
    }
}

fn finite_value() -> impl Strategy<Value = f64> {
    -1e6f64..1e6
}

fn raw_terms(n: usize) -> impl Strategy<Value = Vec<([f64; 4], bool)>> {
    proptest::collection::vec((proptest::array::uniform4(-0.5f64..1.5), any::<bool>()), n)
}

/// An input as a fraction of its universe (`[−0.2, 1.2]`), or a non-finite one.
fn input() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => -0.2f64..1.2,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
    ]
}

/// `None`, or a finite value within `[lo, hi]`.
fn in_universe(y: Option<f64>, lo: f64, hi: f64) -> bool {
    y.is_none_or(|y| y.is_finite() && lo <= y && y <= hi)
}

/// Replays an encoder stream and keeps every command written.
struct Stream {
    readings: Vec<Result<i64, ErrorKind>>,
    next: usize,
    written: Vec<f64>,
}

impl ErrorType for Stream {
    type Error = ErrorKind;
}

impl Hardware<f64> for Stream {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        let r = self.readings.get(self.next).copied().unwrap_or(Ok(0));
        self.next += 1;
        r
    }
    fn write_torque(&mut self, torque_nm: f64) -> Result<(), ErrorKind> {
        if !torque_nm.is_finite() {
            return Err(ErrorKind::InvalidCommand);
        }
        self.written.push(torque_nm);
        Ok(())
    }
}

/// Runs `controller` over `readings`; checks every tick's command and every write.
fn check_loop<C: Controller<f64>>(
    controller: &mut C,
    limit: f64,
    monitored: bool,
    target: i64,
    readings: Vec<Result<i64, ErrorKind>>,
) -> Result<(), TestCaseError> {
    let supervisor = if monitored {
        Supervisor::with_monitor(Limits::default(), Monitor::new(&Bounds::default()).unwrap())
    } else {
        Supervisor::default()
    };
    let mut runner = Runner::new(supervisor);
    let ticks = readings.len();
    let mut hw = Stream {
        readings,
        next: 0,
        written: Vec::new(),
    };
    controller.set_target(target);
    let mut faulted_at = None;
    for k in 0..ticks {
        let before = hw.written.len();
        let t = runner.tick(&mut hw, controller);
        prop_assert!(
            t.output.torque.is_finite() && t.output.torque.abs() <= limit,
            "tick {k}: {t:?}"
        );
        if t.fault.is_some() {
            faulted_at.get_or_insert(k);
        }
        if faulted_at.is_some() {
            prop_assert_eq!(t.output.torque, 0.0);
            prop_assert!(hw.written[before..].iter().all(|&w| w == 0.0), "tick {}", k);
        }
    }
    Ok(())
}

fn encoder_stream() -> impl Strategy<Value = Vec<Result<i64, ErrorKind>>> {
    let reading = prop_oneof![
        8 => (-2_000i64..2_000).prop_map(Ok),
        1 => any::<i64>().prop_map(Ok),
        1 => Just(Err(ErrorKind::Encoder)),
    ];
    proptest::collection::vec(reading, 1..200).prop_map(|mut v| {
        // Mostly smooth: integrate small steps, as an encoder would.
        let mut position = 0i64;
        for r in v.iter_mut() {
            if let Ok(step) = r {
                position = if step.unsigned_abs() < 2_000 {
                    position.saturating_add(*step / 64)
                } else {
                    *step
                };
                *r = Ok(position);
            }
        }
        v
    })
}

/// Evaluations that returned a value, over all cases (the tests below check they are many).
static ANSWERED_1: AtomicUsize = AtomicUsize::new(0);
static ANSWERED_2: AtomicUsize = AtomicUsize::new(0);

#[test]
fn the_fuzzy_properties_see_answers() {
    // Run the two properties here too, so that the counters are theirs whatever the order.
    a_one_input_fuzzy_system_answers_none_or_a_value_in_its_universe();
    a_two_input_fuzzy_system_answers_none_or_a_value_in_its_universe();
    assert!(
        ANSWERED_1.load(Ordering::Relaxed) > 200,
        "one input: few answers"
    );
    assert!(
        ANSWERED_2.load(Ordering::Relaxed) > 200,
        "two inputs: few answers"
    );
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn a_one_input_fuzzy_system_answers_none_or_a_value_in_its_universe(
        lo in finite_value(), width in 1e-3f64..1e6, out_lo in finite_value(), out_width in 1e-3f64..1e6,
        inputs in raw_terms(3), outputs in raw_terms(3),
        rules in proptest::array::uniform3(proptest::option::of(0u8..4)),
        defuzz in any::<u8>(), points in 2u32..300, product in any::<bool>(),
        xs in proptest::collection::vec(input(), 1..8),
    ) {
        let x = variable::<3>(lo, width, &inputs);
        let y = variable::<3>(out_lo, out_width, &outputs);
        let (Some(x), Some(y)) = (x, y) else {
            return Err(TestCaseError::reject("invalid variable"));
        };
        let Ok(sys) = Mamdani1::new(x, y, RuleTable1::new(rules), config(defuzz, points, product)) else {
            return Err(TestCaseError::reject("invalid system"));
        };
        let mut answered = 0;
        for f in xs {
            let x = lo + f * width;
            let out = sys.evaluate(x);
            answered += usize::from(out.is_some());
            prop_assert!(in_universe(out, y.lo(), y.hi()), "x = {x}: {out:?}");
        }
        ANSWERED_1.fetch_add(answered, Ordering::Relaxed);
    }

    #[test]
    fn a_two_input_fuzzy_system_answers_none_or_a_value_in_its_universe(
        lo in finite_value(), width in 1e-3f64..1e6, out_lo in finite_value(), out_width in 1e-3f64..1e6,
        first in raw_terms(2), second in raw_terms(2), outputs in raw_terms(3),
        rules in proptest::array::uniform2(proptest::array::uniform2(proptest::option::of(0u8..4))),
        defuzz in any::<u8>(), points in 2u32..300, product in any::<bool>(),
        xs in proptest::collection::vec((input(), input()), 1..8),
    ) {
        let parts = (
            variable::<2>(lo, width, &first),
            variable::<2>(lo, width, &second),
            variable::<3>(out_lo, out_width, &outputs),
        );
        let (Some(a), Some(b), Some(y)) = parts else {
            return Err(TestCaseError::reject("invalid variable"));
        };
        let Ok(sys) = Mamdani2::new(a, b, y, RuleTable2::new(rules), config(defuzz, points, product)) else {
            return Err(TestCaseError::reject("invalid system"));
        };
        let mut answered = 0;
        for (f1, f2) in xs {
            let (x1, x2) = (lo + f1 * width, lo + f2 * width);
            let out = sys.evaluate(x1, x2);
            answered += usize::from(out.is_some());
            prop_assert!(in_universe(out, y.lo(), y.hi()), "({x1}, {x2}): {out:?}");
        }
        ANSWERED_2.fetch_add(answered, Ordering::Relaxed);
    }

    #[test]
    fn every_controller_commands_a_bounded_torque_and_zero_after_a_fault(
        kind in 0u8..4, inertia in 0.01f64..100.0, omega_n in 1.0f64..400.0, zeta in 1.0f64..3.0,
        limit in 0.1f64..1e4, pole in 1.0f64..300.0, kp_max_ratio in 1.0f64..20.0,
        monitored in any::<bool>(), target in -5_000i64..5_000, readings in encoder_stream(),
    ) {
        let axis = twinworm::control::Axis { torque_limit: limit, ..Default::default() };
        let pd = pd::Config { inertia, omega_n, zeta, axis, ..pd::Config::default() };
        let invalid = || TestCaseError::reject("invalid configuration");
        match kind {
            0 => check_loop(&mut pd.build().map_err(|_| invalid())?, limit, monitored, target, readings)?,
            1 => {
                let c = fuzzy1::Config { pd, kp_max_ratio, ..fuzzy1::Config::default() };
                check_loop(&mut c.build().map_err(|_| invalid())?, limit, monitored, target, readings)?;
            }
            2 => {
                let c = fuzzy2::Config { pd, kp_max_ratio, ..fuzzy2::Config::default() };
                check_loop(&mut c.build().map_err(|_| invalid())?, limit, monitored, target, readings)?;
            }
            _ => {
                let c = pdf::Config { inertia, pole, axis };
                check_loop(&mut c.build().map_err(|_| invalid())?, limit, monitored, target, readings)?;
            }
        }
    }

    #[test]
    fn the_model_file_parser_never_panics(text in "(?s).{0,400}") {
        if let Ok(model) = twinworm::lab::model::IdentifiedModel::from_toml_str(&text) {
            let _ = model.validate();
            let _ = model.to_params(&twinworm::plant::Params::default());
        }
    }

    #[test]
    fn a_model_file_with_any_numbers_gives_valid_params_or_an_error(
        inertia in any::<f64>(), mean in any::<f64>(), amplitude in any::<f64>(),
        order in any::<u16>(), teeth in any::<u16>(),
    ) {
        use twinworm::lab::model::IdentifiedModel;
        let mut model = IdentifiedModel::of_params(&twinworm::plant::Params::default());
        model.inertia = inertia;
        model.teeth = teeth;
        model.worm_a.static_friction = model.worm_a.static_friction.with_mean(mean);
        model.worm_b.dynamic_friction = twinworm::plant::Profile::new(
            model.worm_b.dynamic_friction.mean(),
            [twinworm::plant::Harmonic::new(order, amplitude, 0.5)],
        );
        // Through the text, as a file would come.
        let text = match model.to_toml_string() {
            Ok(text) => text,
            Err(_) => return Ok(()),
        };
        if let Ok(read) = IdentifiedModel::from_toml_str(&text)
            && let Ok(params) = read.to_params(&twinworm::plant::Params::default())
        {
            prop_assert!(params.validate().is_ok(), "{text}");
        }
    }

    #[test]
    fn the_log_reader_never_panics_on_random_bytes(
        tail in proptest::collection::vec(any::<u8>(), 0..512), magic in any::<bool>(),
    ) {
        let mut bytes = if magic { b"\x89MCAP0\r\n".to_vec() } else { Vec::new() };
        bytes.extend_from_slice(&tail);
        let _ = twinworm::mcap::read::Recording::from_bytes(&bytes);
    }

    /// The encoder cross-check never panics, and it alarms exactly when the envelope of the
    /// readings' difference (computed here in exact rationals) is wider than its span.
    #[test]
    fn the_encoder_crosscheck_alarms_exactly_beyond_its_span(
        wheel_per_rev in 1u64..=1 << 24, motor_per_rev in 1u64..=1 << 30,
        span in 0.001f64..1e6,
        readings in proptest::collection::vec((any::<i32>(), any::<i32>()), 1..64),
    ) {
        use twinworm::control::crosscheck::{CrossCheck, Encoders};
        let model = Encoders { wheel_counts_per_rev: wheel_per_rev, motor_counts_per_rev: motor_per_rev, span_counts: span };
        let mut check = CrossCheck::new(&model).unwrap();
        let (w0, m0) = (i128::from(readings[0].0), i128::from(readings[0].1));
        let (mut low, mut high) = (0i128, 0i128);
        let limit = (span * motor_per_rev as f64).ceil() as i128;
        for &(w, m) in &readings {
            // d·N_m, in units of 1/N_m wheel counts.
            let d = (i128::from(m) - m0) * i128::from(wheel_per_rev)
                - (i128::from(w) - w0) * i128::from(motor_per_rev);
            low = low.min(d);
            high = high.max(d);
            let alarm = check.check(i64::from(w), i64::from(m)).is_some();
            prop_assert_eq!(alarm, high - low > limit);
        }
    }
}
