//! Design sweeps on tiny tables: keys, holding, the grid rule, parallel runs, the CSV.

use super::*;
use crate::defaults::DesignSource;
use crate::experiment::{Controllers, Protocol};

/// The rule bases are not in the serde form; holding parameters through it must keep a
/// rule base that is not the paper's (it used to come back as the paper's).
#[test]
fn holding_keeps_a_rule_base_that_is_not_the_papers() {
    use twinworm_fuzzy::{Config, paper};
    let other = paper::TwoInput::with_config(Config {
        fallback: Some(0.25),
        ..Config::default()
    })
    .unwrap();
    let mut given = Controllers::default();
    given.fuzzy2 = given.fuzzy2.with_rules(other);
    let held = hold_keys(&given, &given, &["fuzzy2.error_scale_counts"]).unwrap();
    assert_eq!(held.fuzzy2.rules, other);
    let (setup, _) = apply(
        &Setup {
            controllers: given,
            ..small()
        },
        &[Setting {
            key: "fuzzy2.gain_step".into(),
            value: 0.03,
        }],
    )
    .unwrap();
    assert_eq!(setup.controllers.fuzzy2.rules, other);
    assert_eq!(setup.controllers.fuzzy2.gain_step, 0.03);
}

fn small() -> Setup {
    Setup {
        protocol: Protocol {
            targets_per_class: 1,
            repeats: 1,
            ..Protocol::default()
        },
        design: DesignSource::TrueModel,
        ..Setup::default()
    }
}

fn s(key: &str, value: f64) -> Setting {
    Setting {
        key: key.into(),
        value,
    }
}

#[test]
fn grid_is_the_cartesian_product_first_axis_slowest() {
    let g = grid(&[
        ("a.x".into(), vec![1.0, 2.0]),
        ("b.y".into(), vec![3.0, 4.0, 5.0]),
    ])
    .unwrap();
    assert_eq!(g.len(), 6);
    assert_eq!(g[1], vec![s("a.x", 1.0), s("b.y", 4.0)]);
    assert_eq!(g[5], vec![s("a.x", 2.0), s("b.y", 5.0)]);
}

/// `--design pdf.pole=40 --design pdf.pole=60` ran only the second: a key given twice is
/// refused, as are two keys that reach the same parameter.
#[test]
fn a_key_given_twice_is_refused_not_dropped() {
    let e = grid(&[
        ("pdf.pole".into(), vec![40.0]),
        ("pdf.pole".into(), vec![60.0]),
    ])
    .unwrap_err();
    assert!(
        matches!(&e, DesignError::Repeated(k) if k == "pdf.pole"),
        "{e}"
    );
    assert!(e.to_string().contains("`pdf.pole` is given twice"), "{e}");
    let e = apply(
        &small(),
        &[s("fuzzy2.omega_n", 90.0), s("fuzzy2.pd.omega_n", 110.0)],
    )
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("`fuzzy2.pd.omega_n`") && e.contains("same parameter as `fuzzy2.omega_n`"),
        "{e}"
    );
}

/// 1000 × 1000 values made 10⁶ designs and ran for minutes: the count is checked against
/// `limits::DESIGNS` before a design is built, the product saturating.
#[test]
fn a_grid_past_the_design_cap_is_refused_before_it_is_built() {
    let values = vec![1.0; 1000];
    let axes = [
        ("pdf.pole".to_string(), values.clone()),
        ("pd.zeta".to_string(), values),
    ];
    let e = grid(&axes).unwrap_err().to_string();
    assert!(
        e.contains("`designs` = 1000000 is out of range (valid: 1 to 10000)"),
        "{e}"
    );
    assert!(e.contains("1000 pdf.pole x 1000 pd.zeta"), "{e}");
    let huge: Vec<(String, Vec<f64>)> = (0..40)
        .map(|i| (format!("k{i}.x"), vec![0.0; 1 << 10]))
        .collect();
    assert!(matches!(grid_size(&huge), Err(DesignError::TooMany(..))));
    let at_cap = [("pdf.pole".to_string(), vec![50.0; 10_000])];
    assert_eq!(grid_size(&at_cap).unwrap(), 10_000);
}

#[test]
fn settings_reach_the_setup_by_full_path_or_unique_leaf() {
    let (setup, held) = apply(
        &small(),
        &[
            s("fuzzy2.gain_step", 0.03),
            s("fuzzy2.omega_n", 120.0),
            s("pdf.pole", 45.0),
            s("fuzzy1.error_scale_counts", 12.0),
            s("plant.friction.preload_drag", 0.7),
        ],
    )
    .unwrap();
    let c: Controllers = setup.controllers;
    assert_eq!(c.fuzzy2.gain_step, 0.03);
    assert_eq!(c.fuzzy2.pd.omega_n, 120.0);
    assert_eq!(c.fuzzy1.error_scale_counts, 12.0);
    assert_eq!(setup.pdf_pole, Some(45.0));
    assert_eq!(setup.plant.friction.preload_drag, 0.7);
    assert_eq!(
        held,
        vec![vec!["fuzzy1".to_string(), "error_scale_counts".to_string()]]
    );
    for (key, why) in [
        ("fuzzy3.gain_step", "expected controller"),
        ("fuzzy2.gain_stride", "no such"),
        ("pd.inertia.x", "no such"),
    ] {
        let e = apply(&small(), &[s(key, 1.0)]).unwrap_err().to_string();
        assert!(e.contains(key) && e.contains(why), "{e}");
    }
    // `inertia` is a leaf of every controller: under `fuzzy2` it is unique.
    assert!(apply(&small(), &[s("fuzzy2.inertia", 2.0)]).is_ok());
}

#[test]
fn a_held_parameter_survives_the_design_and_the_pole_is_fixed() {
    let base = small();
    let table = run_design(&base, &[s("pdf.pole", 45.0)]).unwrap();
    assert_eq!(table.pdf_pole, 45.0);
    // Holding the error scale at the value the design gives changes nothing.
    let designed = base.design().unwrap().controllers.fuzzy2.error_scale_counts;
    let same = run_design(&base, &[s("fuzzy2.error_scale_counts", designed)]).unwrap();
    let plain = run_design(&base, &[]).unwrap();
    assert_eq!(same, plain);
    let held = run_design(&base, &[s("fuzzy2.error_scale_counts", 5.0)]).unwrap();
    assert_ne!(held, plain);
}

#[test]
fn hold_keys_restores_only_what_the_design_overwrites() {
    let given = Controllers::default();
    let mut designed = given.designed_for(&twinworm_plant::Params {
        inertia: 2.0,
        ..twinworm_plant::Params::DEFAULT
    });
    designed.fuzzy2.gain_step = 0.5;
    let held = hold_keys(
        &designed,
        &given,
        &[
            "fuzzy2.inertia",
            "fuzzy1.error_scale_counts",
            "fuzzy2.gain_step",
        ],
    )
    .unwrap();
    assert_eq!(held.fuzzy2.pd.inertia, given.fuzzy2.pd.inertia);
    assert_eq!(
        held.fuzzy1.error_scale_counts,
        given.fuzzy1.error_scale_counts
    );
    // Not overwritten by a design, so not held: the designed value stays.
    assert_eq!(held.fuzzy2.gain_step, 0.5);
    assert_eq!(held.pd.inertia, 2.0);
    assert!(hold_keys(&designed, &given, &["fuzzy2.nothing"]).is_err());
    assert!(hold_keys(&designed, &given, &["plant.inertia"]).is_err());
}

#[test]
fn parallel_tables_are_the_serial_ones_and_the_csv_has_a_line_per_row() {
    let base = small();
    let designs = grid(&[("fuzzy2.gain_step".into(), vec![0.02, 0.06])]).unwrap();
    // Progress comes per move, not per design: a sweep shows it within its first table.
    let moves = std::sync::atomic::AtomicU64::new(0);
    let tables = run(&base, &designs, &|| {
        moves.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    })
    .unwrap();
    assert_eq!(moves.into_inner(), move_count(&base, designs.len()));
    assert_eq!(move_count(&base, designs.len()), 2 * 12);
    for (d, t) in designs.iter().zip(&tables) {
        assert_eq!(&run_design(&base, d).unwrap(), t);
    }
    let csv = to_csv(&designs, &tables);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 1 + 2 * 12);
    assert!(lines[0].starts_with("fuzzy2.gain_step,design,class,controller,pdf_pole,moves,"));
    assert!(
        lines[1].starts_with("0.02,0,friction-increase,pd,"),
        "{}",
        lines[1]
    );
}
