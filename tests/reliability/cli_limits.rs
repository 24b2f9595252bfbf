//! Command-line arguments outside their range: a clear error naming the argument and its
//! range (shared with Python through `lab::limits`), before any work is done.

use super::{assert_refused, cli, temp};
use twinworm::lab::limits;

/// A usage error from the argument parser: status 2, the flag and the range named.
fn assert_usage_error(args: &[&str], words: &[&str]) {
    let out = cli(args);
    let text = super::stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {text}");
    for w in words {
        assert!(text.contains(w), "{args:?}: `{w}` missing from {text}");
    }
}

#[test]
fn counts_past_their_limits_are_refused_by_the_parser() {
    let range = limits::TARGETS_PER_CLASS.range();
    for bad in [
        "4294967296",
        "18446744073709551615",
        "0",
        "-1",
        "1e3",
        "ten",
    ] {
        let arg = format!("--targets={bad}");
        assert_usage_error(&["reproduce", &arg], &["--targets", &range]);
    }
    let range = limits::REPEATS.range();
    for bad in ["100001", "99999999999999999999999999"] {
        assert_usage_error(&["reproduce", "--repeats", bad], &["--repeats", &range]);
    }
    assert_usage_error(&["sweep", "--seeds", "10001"], &["--seeds", "1 to 10000"]);
    assert_usage_error(&["sweep", "--steps", "42"], &["--steps", "1 to 41"]);
    assert_usage_error(&["sweep", "--targets", "4294967296"], &["--targets"]);
}

#[test]
fn encoder_noise_outside_its_range_is_refused_by_the_parser() {
    // The range of Python's `Plant(encoder_noise=…)`, with the same words.
    let range = limits::ENCODER_NOISE.range();
    for bad in ["1e300", "200001", "-1", "nan", "inf", "ten"] {
        let arg = format!("--noise={bad}");
        assert_usage_error(
            &["identify", "--out", "/dev/null", &arg],
            &["--noise", "`encoder_noise`", &range],
        );
    }
}

#[test]
fn too_many_moves_per_class_are_refused_before_any_move() {
    let out = cli(&["reproduce", "--targets", "2000", "--repeats", "1000"]);
    assert_refused(&out, &["targets_per_class x repeats", "1 to 1000000 moves"]);
}

#[test]
fn too_many_moves_per_sweep_point_are_refused_before_any_move() {
    let out = cli(&["sweep", "--targets", "100000", "--repeats", "100000"]);
    assert_refused(&out, &["--targets x --repeats", "1 to 1000000 moves"]);
}

#[test]
fn an_endless_model_file_is_refused_without_reading_it() {
    let out = cli(&["reproduce", "--model", "/dev/zero", "--plant", "rigid"]);
    assert_refused(&out, &["/dev/zero", "longer than 1048576 bytes"]);
}

#[test]
fn output_paths_are_checked_before_the_computation() {
    let missing = temp("no-such-dir/out");
    let p = missing.to_str().unwrap();
    // The default reproduce would identify and run 1,200 moves first: it must fail at once,
    // so the whole run is bounded by the test harness' patience, and stderr shows no design.
    for (args, flag) in [
        (vec!["reproduce", "--json", p], "--json"),
        (vec!["reproduce", "--mcap", p], "--mcap"),
        (vec!["sweep", "--csv", p], "--csv"),
        (vec!["identify", "--out", p], "--out"),
    ] {
        let out = cli(&args);
        assert_refused(&out, &[flag, "cannot create the file"]);
        let text = super::stderr(&out);
        assert!(!text.contains("design:"), "{args:?} ran first: {text}");
    }
    // `sweep` has no SVG output any more (Python's `plot.sweep_figure` draws the figure).
    assert_usage_error(&["sweep", "--svg", p], &["--svg"]);
}

#[test]
fn a_move_shorter_than_one_tick_is_refused() {
    let out = cli(&["simulate", "--window", "1e-4"]);
    assert_refused(&out, &["window / period", "1 to 10000000 periods"]);
    let out = cli(&["simulate", "--window", "1e9"]);
    assert_refused(&out, &["`window`", "3600 s"]);
}

#[test]
fn angles_beyond_exact_counts_are_refused() {
    let out = cli(&["simulate", "--target-deg", "1e300"]);
    assert_refused(&out, &["--target-deg", "-1000000000 to 1000000000 rad"]);
    let out = cli(&["simulate", "--step-deg", "1e300"]);
    assert_refused(&out, &["step"]);
}

#[test]
fn unstable_and_overflowing_pdf_poles_are_refused() {
    for pole in ["5000", "1e103", "1e308"] {
        let out = cli(&["simulate", "--controller", "pdf", "--pdf-pole", pole]);
        assert_refused(&out, &["`pole`", "unstable"]);
    }
    let out = cli(&["simulate", "--controller", "pdf", "--pdf-pole", "400"]);
    assert!(out.status.success(), "{}", super::stderr(&out));
}

#[test]
fn inspect_of_a_missing_or_foreign_file_is_an_error_naming_it() {
    let out = cli(&["inspect", "/nonexistent.mcap"]);
    assert_refused(&out, &["/nonexistent.mcap", "cannot read"]);
    let out = cli(&["inspect", "Cargo.toml"]);
    assert_refused(&out, &["Cargo.toml", "not an MCAP file"]);
    let out = cli(&["identify", "--from-mcap", "/dev/zero", "--out", "/dev/null"]);
    assert_refused(&out, &["/dev/zero", "not an MCAP file"]);
}

#[test]
fn injected_faults_are_named_and_timed_or_refused() {
    assert_usage_error(
        &["simulate", "--fault", "frozen"],
        &["--fault", "unknown fault `frozen`", "stuck-encoder"],
    );
    assert_usage_error(
        &["simulate", "--fault", "encoder-jump=0"],
        &["--fault", "out of range"],
    );
    assert_usage_error(&["simulate", "--fault-at", "0.3"], &["--fault"]);
    let out = cli(&["simulate", "--fault", "stuck-encoder", "--fault-at", "9"]);
    assert_refused(&out, &["--fault-at", "`fault_at`", "0 to 1.499 s"]);
    // The move's last period is 1499: a fault at 1.5 s (period 1500) would never strike, yet
    // was reported as "injected ... (tick 1500)" beside "fault none".
    let out = cli(&["simulate", "--fault", "read-error", "--fault-at", "1.5"]);
    assert_refused(&out, &["--fault-at", "`fault_at` = 1.5", "0 to 1.499 s"]);
    assert!(
        out.stdout.is_empty(),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    let out = cli(&["simulate", "--fault", "read-error", "--fault-at", "1.499"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("(tick 1499)") && text.contains("encoder read failed at tick 1499"),
        "{text}"
    );
    // A jump of 20 counts is beyond what any torque does in a period: caught in its tick.
    let out = cli(&[
        "simulate",
        "--fault",
        "encoder-jump=20",
        "--fault-at",
        "0.1",
    ]);
    assert!(out.status.success(), "{}", super::stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.contains("injected        encoder-jump at 0.100 s (tick 100)")
            && text.contains("encoder jump at tick 100, 0 ticks after the injection"),
        "{text}"
    );
}

/// 1000 × 1000 design values made 10⁶ designs that ran for minutes without a word: the grid
/// is refused at once, its count and the cap named.
#[test]
fn a_design_grid_past_the_cap_is_refused_at_once() {
    let values = |from: f64, step: f64| {
        (0..1000)
            .map(|i| (from + step * f64::from(i)).to_string())
            .collect::<Vec<_>>()
            .join(",")
    };
    let poles = format!("pdf.pole={}", values(20.0, 0.1));
    let zetas = format!("pd.zeta={}", values(0.8, 0.001));
    let started = std::time::Instant::now();
    let out = cli(&["sweep", "--design", &poles, "--design", &zetas]);
    assert_refused(
        &out,
        &[
            "--design",
            &format!(
                "`designs` = 1000000 is out of range (valid: {})",
                limits::DESIGNS.range()
            ),
            "1000 pdf.pole x 1000 pd.zeta",
        ],
    );
    assert!(started.elapsed().as_secs() < 30, "{:?}", started.elapsed());
}

/// `--design pdf.pole=40 --design pdf.pole=60` ran the second design only: a key given twice
/// is refused, with how to give its values.
#[test]
fn a_design_key_given_twice_is_refused() {
    let out = cli(&[
        "sweep",
        "--design",
        "pdf.pole=40",
        "--design",
        "pdf.pole=60",
    ]);
    assert_refused(&out, &["`pdf.pole` is given twice", "pdf.pole=V1,V2"]);
}
