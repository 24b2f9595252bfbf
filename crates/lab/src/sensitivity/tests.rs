//! The study end to end on tiny configurations, and its comparison with the paper.

use super::*;
use crate::experiment::{self, ControllerKind, Controllers, PDF_POLES, PlantModel, Stats};
use twinworm_control::sim::PositionClass;
use twinworm_plant::{Params, compliant::Drive};

/// A tiny configuration for debug-build tests.
fn small() -> Config {
    Config {
        targets_per_class: 2,
        repeats: 2,
        seeds: 1,
        ..Config::default()
    }
}

#[test]
fn same_point_same_numbers() {
    let config = small();
    let p = Point {
        parameter: Parameter::DeadBand,
        value: 3.9,
        seed: 7,
    };
    let a = run_point(&p, &config).unwrap();
    let b = run_point(&p, &config).unwrap();
    assert_eq!(a, b);
    // Through the parallel driver, in order, and the same again.
    let points = [p, Point { seed: 8, ..p }, p];
    let all = run(&points, &config, &|| ()).unwrap();
    assert_eq!(all[0], a);
    assert_eq!(all[2], a);
    assert_eq!(all[1].point.seed, 8);
}

/// The pole parameter at the pole Table 1 tunes reproduces Table 1's fuzzy2 and PDF rows of the
/// same (reduced) plan, on both plants; and a non-pole parameter at its default reproduces the
/// default compliant Table 1 with its tuned pole.
#[test]
fn pole_axis_at_the_tuned_pole_is_table_1() {
    let config = small();
    for (parameter, model) in [
        (Parameter::PoleRigid, PlantModel::Rigid),
        (Parameter::PoleCompliant, PlantModel::COMPLIANT),
    ] {
        let params = Params::default();
        let protocol = config.protocol(3, model);
        let table = experiment::run_table_with_design(
            &params,
            &params,
            &Controllers::default(),
            &protocol,
            &|| (),
        )
        .unwrap();
        let point = Point {
            parameter,
            value: table.pdf_pole,
            seed: 3,
        };
        let o = run_point(&point, &config).unwrap();
        for class in PositionClass::ALL {
            for kind in [ControllerKind::Fuzzy2, ControllerKind::Pdf] {
                assert_eq!(
                    o.stats(kind, class),
                    table.get(class, kind),
                    "{parameter} {kind}"
                );
            }
        }
        if parameter == Parameter::PoleCompliant {
            let k2 = Point {
                parameter: Parameter::MeshStiffness,
                value: Drive::DEFAULT.mesh_stiffness,
                seed: 3,
            };
            let tuned = run_point(&k2, &config).unwrap();
            assert_eq!(tuned.pdf_pole, table.pdf_pole);
            assert_eq!((tuned.fuzzy2, tuned.pdf), (o.fuzzy2, o.pdf));
        }
    }
}

#[test]
fn values_outside_the_sane_range_are_refused_by_name() {
    let config = small();
    for (parameter, bad) in [
        (Parameter::PoleRigid, 10.0),
        (Parameter::PoleCompliant, 500.0),
        (Parameter::MeshStiffness, 1e9),
        (Parameter::DeadBand, -1.0),
        (Parameter::DynamicRatio, 1.04),
        (Parameter::DynamicRatio, f64::NAN),
    ] {
        let p = Point {
            parameter,
            value: bad,
            seed: 1,
        };
        let err = run_point(&p, &config).unwrap_err();
        assert!(
            matches!(err, SensitivityError::OutOfRange { parameter: a, .. } if a == parameter),
            "{err}"
        );
        assert!(err.to_string().contains(parameter.name()), "{err}");
        assert!(run(&[p], &config, &|| ()).is_err());
    }
    let bad = Config { seeds: 0, ..config };
    assert_eq!(
        bad.points(&Parameter::ALL),
        Err(SensitivityError::Config("seeds"))
    );
    let bad = Config {
        span: 2.0,
        ..config
    };
    assert_eq!(bad.validate(), Err(SensitivityError::Config("span")));
}

#[test]
fn default_values_span_thirty_percent_and_clip_at_the_range() {
    let k2 = Parameter::MeshStiffness.values(0.3, 5);
    assert_eq!(k2.len(), 5);
    assert!((k2[0] - 0.7e6).abs() < 1e-6 && (k2[4] - 1.3e6).abs() < 1e-6);
    assert_eq!(k2[2], 1e6);
    let ratio = Parameter::DynamicRatio.values(0.3, 5);
    assert!((ratio[0] - 0.56).abs() < 1e-12);
    assert_eq!(*ratio.last().unwrap(), 1.0); // 1.04 clipped
    assert_eq!(Parameter::PoleRigid.values(0.3, 5), PDF_POLES.to_vec());
    let config = Config::default();
    let points = config.points(&Parameter::ALL).unwrap();
    assert_eq!(points.len(), (11 + 11 + 5 + 5 + 5) * 3);
    assert!(points.iter().all(|p| p.parameter.check(p.value).is_ok()));
}

#[test]
fn summary_averages_seeds_and_measures_the_distance_from_the_paper() {
    let mut o = Outcome {
        point: Point {
            parameter: Parameter::DeadBand,
            value: 3.0,
            seed: 1,
        },
        pdf_pole: 30.0,
        fuzzy2: [Stats::default(); 3],
        pdf: [Stats::default(); 3],
    };
    // The paper's table exactly, then a second seed 2 counts lower on PDF's random average.
    for (i, class) in PositionClass::ALL.into_iter().enumerate() {
        let (fm, fd) = paper(ControllerKind::Fuzzy2, class).unwrap();
        let (pm, pd) = paper(ControllerKind::Pdf, class).unwrap();
        (o.fuzzy2[i].mean, o.fuzzy2[i].average_deviation) = (fm, fd);
        (o.pdf[i].mean, o.pdf[i].average_deviation) = (pm, pd);
    }
    assert!(Verdicts::of(&o).all_hold());
    let mut o2 = o;
    o2.point.seed = 2;
    o2.pdf[2].mean -= 2.0;
    let s = &summarize(&[o, o2])[0];
    assert_eq!(s.seeds, 2);
    assert_eq!(s.pdf[2].mean.mean, -18.0);
    assert_eq!(s.pdf[2].mean.half_range(), 1.0);
    assert_eq!(s.distances()[1][2].0, -1.0);
    assert!((s.rms_distance() - (1.0f64 / 12.0).sqrt()).abs() < 1e-12);
    assert_eq!(s.pdf_in_paper_range(), (1, 2)); // −18 is outside −17..−9
    assert_eq!(s.verdicts.tables, 2);
    assert!(s.verdicts.all_hold());
    let csv = to_csv(&[o, o2]);
    assert_eq!(csv.lines().count(), 3);
    assert!(render(core::slice::from_ref(s), &Config::default()).contains("dead band"));
}
