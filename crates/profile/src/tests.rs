use super::*;
use proptest::prelude::*;

fn default_like() -> Profile {
    Profile::new(
        9.0,
        [
            Harmonic::new(1, 1.35, 0.3),
            Harmonic::new(90, 0.9, 1.1),
            Harmonic::new(180, 0.27, 2.0),
        ],
    )
}

/// The profile written out with std's cos: an independent reference.
fn reference(theta: f64) -> f64 {
    9.0 + 1.35 * (theta - 0.3).cos()
        + 0.9 * (90.0 * theta - 1.1).cos()
        + 0.27 * (180.0 * theta - 2.0).cos()
}

#[test]
fn value_matches_the_written_out_series() {
    let p = default_like();
    for i in 0..1000 {
        let theta = -7.0 + 0.0137 * f64::from(i);
        assert!((p.value(theta) - reference(theta)).abs() < 1e-12);
    }
}

/// `value` with `libm::cos` is `value` bit for bit below `2²⁰·π/2` of argument, and within
/// an ulp of the argument above it.
#[test]
fn value_with_libm_is_value_in_the_plant_range() {
    let p = default_like();
    for i in 0..20_000 {
        let theta = -5_000.0 + 0.5137 * f64::from(i);
        assert_eq!(
            p.value_with(libm::cos, theta).to_bits(),
            p.value(theta).to_bits(),
            "{theta}"
        );
    }
    let far = 2e4;
    assert!((p.value_with(libm::cos, far) - p.value(far)).abs() < 1e-9);
}

#[test]
fn slope_matches_a_central_difference_of_the_reference() {
    let p = default_like();
    let h = 1e-6;
    for i in 0..200 {
        let theta = 0.031 * f64::from(i);
        let fd = (reference(theta + h) - reference(theta - h)) / (2.0 * h);
        assert!(
            (p.slope(theta) - fd).abs() < 1e-5 * (1.0 + fd.abs()),
            "{theta}"
        );
    }
}

#[test]
fn bounds_enclose_the_profile() {
    let p = default_like();
    assert!((p.lower_bound() - (9.0 - 2.52)).abs() < 1e-12);
    for i in 0..10_000 {
        let v = p.value(f64::from(i) * 6.3e-4);
        assert!(p.lower_bound() <= v && v <= p.upper_bound());
    }
}

#[test]
fn the_harmonics_in_use_are_the_ones_given() {
    let p = default_like();
    assert_eq!(p.harmonics().len(), 3);
    assert_eq!(p.max_order(), 180);
    assert_eq!(Profile::constant(2.0).harmonics(), &[]);
    assert_eq!(Profile::constant(2.0).max_order(), 0);
    assert_eq!(Profile::<f64>::ZERO, Profile::constant(0.0));
    // A zero term that is not the filler (another order, phase or a −0 amplitude) is in use.
    for term in [
        Harmonic::new(2, 0.0, 0.0),
        Harmonic::new(1, 0.0, 0.5),
        Harmonic::new(1, -0.0, 0.0),
    ] {
        assert_eq!(Profile::new(1.0, [term]).harmonics(), &[term]);
    }
    // So is the filler itself when it is given, as a term of no weight.
    let gap = Profile::new(1.0, [Harmonic::UNUSED, Harmonic::new(3, 0.1, 0.0)]);
    assert_eq!(gap.harmonics().len(), 2);
    let given = Profile::new(1.0, [Harmonic::UNUSED]);
    assert_eq!(given.harmonics(), &[Harmonic::UNUSED]);
    assert_eq!(given.value(0.3), Profile::constant(1.0).value(0.3));
    let mut p = default_like();
    p.harmonics_mut()[2] = Harmonic::UNUSED;
    assert_eq!(p.harmonics().len(), 3);
    assert_eq!(p.with_mean(3.0).mean(), 3.0);
}

#[test]
fn from_slice_takes_up_to_the_capacity() {
    let h = Harmonic::new(3, 0.5, 0.25);
    let p = Profile::from_slice(2.0, &[h; MAX_HARMONICS]).unwrap();
    assert_eq!(p.harmonics(), &[h; MAX_HARMONICS]);
    assert_eq!(
        Profile::from_slice(2.0, &[h; MAX_HARMONICS + 1]),
        Err(TooManyHarmonics)
    );
    assert_eq!(
        Profile::from_slice(2.0, &[h]).unwrap(),
        Profile::new(2.0, [h])
    );
}

#[test]
fn scaled_and_cast_keep_the_filler() {
    let p = default_like();
    let half = p.scaled(0.5);
    assert_eq!(half.mean(), 4.5);
    assert_eq!(half.harmonics().len(), 3);
    assert_eq!(half.harmonics()[1].amplitude, 0.45);
    let f = p.cast::<f32>();
    assert_eq!(f.harmonics().len(), 3);
    assert_eq!(f.mean(), 9.0f32);
    assert_eq!(f.cast::<f64>().harmonics()[0].amplitude, f64::from(1.35f32));
}

#[test]
fn the_local_bound_lies_between_the_profile_and_its_global_bound() {
    let p = default_like();
    for i in 0..2_000 {
        let centre = -3.0 + 0.003 * f64::from(i);
        for half in [0.0, 1e-4, 3e-3, 0.02, 4.0] {
            let bound = p.upper_bound_near(centre, half);
            assert!(bound >= p.value(centre) - 1e-12, "{centre} {half}");
            assert!(bound <= p.upper_bound() + 1e-12, "{centre} {half}");
        }
    }
    // Wide enough, every term reaches its peak.
    assert_eq!(p.upper_bound_near(0.4, 4.0), p.upper_bound());
}

proptest! {
    #[test]
    fn profile_is_two_pi_periodic(theta in -100.0f64..100.0) {
        let p = default_like();
        let tau = core::f64::consts::TAU;
        prop_assert!((p.value(theta + tau) - p.value(theta)).abs() < 1e-9);
    }
}

#[cfg(feature = "serde")]
mod serde_forms {
    use super::*;

    #[test]
    fn the_listed_form_holds_the_harmonics_in_use() {
        let p = Profile::new(9.0, [Harmonic::new(90, 0.9, 1.2)]);
        let json = serde_json::to_string(&p).unwrap();
        assert_eq!(
            json,
            r#"{"mean":9.0,"harmonics":[{"order":90,"amplitude":0.9,"phase":1.2}]}"#
        );
        assert_eq!(serde_json::from_str::<Profile>(&json).unwrap(), p);
        let flat = serde_json::to_string(&Profile::constant(2.0)).unwrap();
        assert_eq!(flat, r#"{"mean":2.0,"harmonics":[]}"#);
        for bad in [
            r#"{"mean":2.0}"#,
            r#"{"harmonics":[]}"#,
            r#"{"mean":2.0,"harmonics":[],"extra":1}"#,
            r#"{"mean":2.0,"harmonics":[{"order":1,"amplitude":0.1,"phase":0.0,"x":0}]}"#,
        ] {
            assert!(serde_json::from_str::<Profile>(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn more_harmonics_than_a_profile_holds_are_refused() {
        let h = r#"{"order": 1, "amplitude": 0.1, "phase": 0.0}"#;
        let list = [h; MAX_HARMONICS + 1].join(",");
        let json = format!(r#"{{"mean": 9.0, "harmonics": [{list}]}}"#);
        let e = serde_json::from_str::<Profile>(&json).unwrap_err();
        assert!(e.to_string().contains("invalid length"), "{e}");
        let json = format!(
            r#"{{"mean": 9.0, "harmonics": [{}]}}"#,
            [h; MAX_HARMONICS].join(",")
        );
        let p: Profile = serde_json::from_str(&json).unwrap();
        assert_eq!(p.harmonics().len(), MAX_HARMONICS);
    }

    #[derive(Debug, PartialEq, serde::Serialize, serde::Deserialize)]
    struct Fixed {
        #[serde(with = "crate::slots")]
        p: Profile<f32>,
    }

    #[test]
    fn the_slots_form_holds_every_slot() {
        let one = Fixed {
            p: Profile::new(9.0, [Harmonic::new(90, 0.5, 1.0)]),
        };
        let json = serde_json::to_string(&one).unwrap();
        let unused = r#"{"order":1,"amplitude":0.0,"phase":0.0}"#;
        assert_eq!(
            json,
            format!(
                r#"{{"p":{{"mean":9.0,"harmonics":[{{"order":90,"amplitude":0.5,"phase":1.0}},{unused},{unused},{unused}]}}}}"#
            )
        );
        assert_eq!(serde_json::from_str::<Fixed>(&json).unwrap(), one);
        // The fixed form has no count: a given filler at the end is not in use once read.
        let filled = Fixed {
            p: Profile::new(9.0, [Harmonic::new(90, 0.5, 1.0), Harmonic::UNUSED]),
        };
        let back = serde_json::from_str::<Fixed>(&serde_json::to_string(&filled).unwrap());
        assert_eq!(back.unwrap(), one);
        let three = json.replace(&format!(",{unused}]"), "]");
        assert!(serde_json::from_str::<Fixed>(&three).is_err(), "{three}");
    }
}
