//! Identification on the simulator with known parameters and encoder noise: the accuracy of
//! the identified model, the Table 1 it designs, and the CLI's model files.

use std::{path::PathBuf, process::Command, sync::OnceLock};
use twinworm::lab::{
    experiment::{self, Controllers, Protocol},
    identify::{self, Identification},
};
use twinworm::plant::{Params, Profile, Worm};

/// The simulated table: default parameters with 0.5 count (1σ) of encoder read noise.
fn plant() -> Params {
    let mut p = Params::default();
    p.encoder.noise = 0.5;
    p
}

/// One identification with the default experiments, shared by the tests.
fn identified() -> &'static Identification {
    static RUN: OnceLock<Identification> = OnceLock::new();
    RUN.get_or_init(|| {
        let p = plant();
        identify::run_on_sim(&p, 7, &identify::Config::for_plant(&p), None).unwrap()
    })
}

/// A true profile, N·m at θ rad.
type Truth<'a> = Box<dyn Fn(f64) -> f64 + 'a>;

/// RMS over a revolution of `model − truth`, N·m.
fn rms(model: &Profile, truth: impl Fn(f64) -> f64) -> f64 {
    let n = 10_000;
    let sq: f64 = (0..n)
        .map(|i| {
            let th = core::f64::consts::TAU * f64::from(i) / f64::from(n);
            (model.value(th) - truth(th)).powi(2)
        })
        .sum();
    (sq / f64::from(n)).sqrt()
}

#[test]
fn inertia_is_within_two_percent() {
    let id = identified();
    let error = id.model.inertia / plant().inertia - 1.0;
    assert!(
        error.abs() < 0.02,
        "J = {} ({:+.3} %)",
        id.model.inertia,
        100.0 * error
    );
    assert!(id.inertia.pairs >= 2 && id.inertia.std_error < 0.01 * id.model.inertia);
}

#[test]
fn friction_profiles_are_within_five_percent_rms_of_ts0() {
    let id = identified();
    let p = plant();
    let f = &p.friction;
    let ts0 = f.worm_a.static_friction.mean();
    let m = &id.model;
    let cases: [(&str, &Profile, Truth<'_>); 4] = [
        (
            "A static",
            &m.worm_a.static_friction,
            Box::new(|t| f.static_friction(Worm::A, t)),
        ),
        (
            "A dynamic",
            &m.worm_a.dynamic_friction,
            Box::new(|t| f.dynamic_friction(Worm::A, t)),
        ),
        (
            "B static",
            &m.worm_b.static_friction,
            Box::new(|t| f.static_friction(Worm::B, t)),
        ),
        (
            "B dynamic",
            &m.worm_b.dynamic_friction,
            Box::new(|t| f.dynamic_friction(Worm::B, t)),
        ),
    ];
    for (name, model, truth) in cases {
        let e = rms(model, truth) / ts0;
        assert!(e < 0.05, "{name}: {:.2} % of T_s0", 100.0 * e);
        // The harmonics the data shows: eccentricity, meshing, its second harmonic.
        let orders: Vec<u16> = model.harmonics().iter().map(|h| h.order).collect();
        for k in [1, p.teeth, 2 * p.teeth] {
            assert!(orders.contains(&k), "{name}: orders {orders:?} lack {k}");
        }
    }
    let report = m.report.as_ref().unwrap();
    for fit in [&report.worm_a_static, &report.worm_b_static] {
        assert!(fit.r_squared > 0.99, "{fit:?}");
        assert!(fit.samples > 500, "{fit:?}");
    }
}

#[test]
fn the_identified_model_table_is_within_one_count_of_the_true_model_table() {
    let truth = plant();
    let design = identified().model.to_params(&truth).unwrap();
    let protocol = Protocol {
        targets_per_class: 2,
        repeats: 2,
        ..Protocol::default()
    };
    let c = Controllers::default();
    let with_truth = experiment::run_table_with_design(&truth, &truth, &c, &protocol, &|| {});
    let with_model = experiment::run_table_with_design(&truth, &design, &c, &protocol, &|| {});
    let (a, b) = (with_truth.unwrap(), with_model.unwrap());
    assert_eq!(a.rows.len(), b.rows.len());
    for (x, y) in a.rows.iter().zip(&b.rows) {
        assert_eq!((x.class, x.controller), (y.class, y.controller));
        let (s, t) = (&x.stats, &y.stats);
        assert!((s.mean - t.mean).abs() <= 1.0, "{x:?}\n{y:?}");
        assert!(
            (s.average_deviation - t.average_deviation).abs() <= 1.0,
            "{x:?}\n{y:?}"
        );
        assert!(s.max_abs.abs_diff(t.max_abs) <= 1, "{x:?}\n{y:?}");
    }
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("twinworm-{}-{name}", std::process::id()))
}

fn cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(args)
        .output()
        .expect("the twinworm binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// What the identification's own checks make of a good run: nothing to report.
#[test]
fn an_identification_within_its_stated_accuracy_is_trusted() {
    let report = identified().model.report.as_ref().expect("a report");
    assert!(report.untrusted.is_empty(), "{:?}", report.untrusted);
}

/// `identify --noise 30` was accepted silently, J 43 % off (and 76 % at `--noise 100`): the
/// fit's own residuals and standard errors now flag it, on stderr and in the model file's
/// `report.untrusted`, which `reproduce --model` repeats.
#[test]
fn an_identification_its_residuals_cannot_support_is_flagged() {
    let model = temp("noisy.toml");
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let (ok, _, err) = cli(&["identify", "--out", &s(&model), "--noise", "30"]);
    assert!(ok, "{err}");
    assert!(
        err.contains("warning: the identification cannot be trusted"),
        "{err}"
    );
    let m = twinworm::lab::model::IdentifiedModel::load(&model).unwrap();
    let untrusted = &m.report.as_ref().expect("a report").untrusted;
    for quantity in [
        "inertia:",
        "worm_a.static_friction:",
        "worm_b.dynamic_friction:",
    ] {
        assert!(
            untrusted.iter().any(|w| w.starts_with(quantity)),
            "{quantity} {untrusted:?}"
        );
        assert!(err.contains(quantity), "{err}");
    }
    assert!(
        untrusted[0].contains("(trusted up to 2 %)"),
        "{untrusted:?}"
    );
    let text = std::fs::read_to_string(&model).unwrap();
    assert!(text.contains("untrusted = ["), "{text}");
    // `reproduce --model` repeats the warning before it designs (this model then fails the
    // design's own checks: its dynamic friction exceeds its static somewhere).
    let (_, _, err) = cli(&[
        "reproduce",
        "--model",
        &s(&model),
        "--quiet",
        "--targets",
        "1",
        "--repeats",
        "1",
        "--plant",
        "rigid",
    ]);
    assert!(err.contains("report.untrusted: inertia:"), "{err}");
    std::fs::remove_file(&model).unwrap();
}

#[test]
fn the_cli_identifies_replays_and_reproduces_with_the_model() {
    let (model, replayed, log) = (temp("model.toml"), temp("replayed.toml"), temp("id.mcap"));
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let (ok, out, err) = cli(&["identify", "--out", &s(&model), "--mcap", &s(&log)]);
    assert!(ok, "{err}");
    assert!(out.contains("inertia J"), "{out}");
    // The logged run analyses to the same model file.
    let (ok, _, err) = cli(&["identify", "--from-mcap", &s(&log), "--out", &s(&replayed)]);
    assert!(ok, "{err}");
    let text = std::fs::read_to_string(&model).unwrap();
    assert_eq!(text, std::fs::read_to_string(&replayed).unwrap());
    // A clean run says so too: nothing untrusted.
    assert!(text.contains("untrusted = []"), "{text}");
    assert!(!err.contains("warning"), "{err}");
    // reproduce designs from it.
    let small = ["--quiet", "--targets", "1", "--repeats", "1"];
    let (ok, out, err) = cli(&[&["reproduce", "--model", &s(&model)], &small[..]].concat());
    assert!(ok, "{err}");
    assert!(out.contains("Friction increase"), "{out}");
    assert!(err.contains("design: model file"), "{err}");

    // Bad model files: the error names the field.
    let nan = text.replace(
        &text
            .lines()
            .find(|l| l.starts_with("inertia"))
            .unwrap()
            .to_string(),
        "inertia = nan",
    );
    std::fs::write(&replayed, nan).unwrap();
    let (ok, _, err) = cli(&[&["reproduce", "--model", &s(&replayed)], &small[..]].concat());
    assert!(!ok);
    assert!(err.contains("`inertia` is not finite"), "{err}");
    let missing: String = text
        .lines()
        .filter(|l| !l.starts_with("teeth"))
        .map(|l| format!("{l}\n"))
        .collect();
    std::fs::write(&replayed, missing).unwrap();
    let (ok, _, err) = cli(&[&["reproduce", "--model", &s(&replayed)], &small[..]].concat());
    assert!(!ok);
    assert!(err.contains("missing field `teeth`"), "{err}");
    // A log without the identification channels.
    let (ok, _, err) = cli(&[
        "identify",
        "--from-mcap",
        &s(&model),
        "--out",
        &s(&replayed),
    ]);
    assert!(!ok);
    assert!(err.contains("not an MCAP file"), "{err}");
    for p in [model, replayed, log] {
        std::fs::remove_file(p).unwrap();
    }
}

/// `identify --plant compliant` fits the drive through the motor encoder and writes it as the
/// model file's `[drive]`; its MCAP log replays to the same file; `reproduce --model` designs
/// the compliant chain from it, and the model's drive is what the compliant design uses (its
/// bound is the true drive's within 5 %).
#[test]
fn the_cli_identifies_the_compliant_drive_and_designs_from_it() {
    let (model, replayed, log) = (
        temp("drive.toml"),
        temp("drive-replayed.toml"),
        temp("drive.mcap"),
    );
    let s = |p: &PathBuf| p.to_str().unwrap().to_string();
    let (ok, out, err) = cli(&[
        "identify",
        "--plant",
        "compliant",
        "--noise",
        "0.5",
        "--out",
        &s(&model),
        "--mcap",
        &s(&log),
    ]);
    assert!(ok, "{err}");
    assert!(
        out.contains("shaft k1") && out.contains("dead band 2b"),
        "{out}"
    );
    // The log holds the drive's run with the motor readings: the same file, `[drive]` too.
    let (ok, replay_out, err) = cli(&["identify", "--from-mcap", &s(&log), "--out", &s(&replayed)]);
    assert!(ok, "{err}");
    assert!(err.contains("with the motor encoder"), "{err}");
    assert_eq!(replay_out, out);
    assert_eq!(
        std::fs::read_to_string(&model).unwrap(),
        std::fs::read_to_string(&replayed).unwrap()
    );
    for p in [&replayed, &log] {
        std::fs::remove_file(p).unwrap();
    }
    let m = twinworm::lab::model::IdentifiedModel::load(&model).unwrap();
    let drive = m.drive.expect("a [drive] section");
    let truth = twinworm::plant::compliant::Params::DEFAULT;
    let rel = |a: f64, b: f64| (a / b - 1.0).abs();
    assert!(
        rel(drive.mesh_stiffness, truth.drive.mesh_stiffness) < 0.05,
        "{drive:?}"
    );
    assert!(
        rel(drive.shaft_stiffness, truth.drive.shaft_stiffness) < 0.05,
        "{drive:?}"
    );
    assert!(
        rel(drive.rotor_inertia, truth.drive.rotor_inertia) < 0.05,
        "{drive:?}"
    );
    let q = truth.rigid.encoder.rad_per_count();
    assert!(
        (drive.dead_band - truth.drive.dead_band).abs() < q,
        "{drive:?}"
    );
    let pd = twinworm::control::pd::Config::<f64>::default();
    let limit = |p: &twinworm::plant::compliant::Params| {
        twinworm::lab::stability::critical_kp_ratio(
            &twinworm::lab::stability::ChainModel::compliant(p),
            &pd,
        )
        .expect("a limit")
    };
    let designed = m.to_compliant_params(&truth).unwrap();
    assert!(rel(limit(&designed), limit(&truth)) < 0.05);
    let small = [
        "--quiet",
        "--targets",
        "1",
        "--repeats",
        "1",
        "--plant",
        "compliant",
    ];
    let (ok, out, err) = cli(&[&["reproduce", "--model", &s(&model)], &small[..]].concat());
    assert!(ok, "{err}");
    assert!(out.contains("compliant drive"), "{out}");
    std::fs::remove_file(model).unwrap();
}
