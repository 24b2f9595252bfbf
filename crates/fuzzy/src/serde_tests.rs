//! Round trips of the configuration types through JSON (feature `serde`).

use crate::{And, Config, Defuzzifier, Term, Trapezoid, Triangle, paper};

fn round_trip<T>(x: &T) -> T
where
    T: serde::Serialize + serde::de::DeserializeOwned,
{
    let json = serde_json::to_string(x).expect("serialises");
    serde_json::from_str(&json).expect("reads back")
}

#[test]
fn config_round_trips() {
    for and in [And::Min, And::Product] {
        for defuzzifier in [
            Defuzzifier::Centroid,
            Defuzzifier::Sampled { points: 1001 },
            Defuzzifier::WeightedAverage,
        ] {
            for fallback in [None, Some(0.25f64)] {
                let c = Config {
                    and,
                    defuzzifier,
                    fallback,
                };
                assert_eq!(round_trip(&c), c);
            }
        }
    }
    let c32 = Config::<f32> {
        fallback: Some(0.1),
        ..Config::default()
    };
    assert_eq!(round_trip(&c32), c32);
}

#[test]
fn terms_round_trip_as_parameter_tuples() {
    let t = Term::<f64>::triangle(0.0, 0.5, 1.0).unwrap();
    assert_eq!(serde_json::to_string(&t).unwrap(), "[0.0,0.5,0.5,1.0]");
    assert_eq!(round_trip(&t), t);
    for t in paper::velocity::<f64>().terms() {
        assert_eq!(round_trip(t), *t);
    }
    let tri = Triangle::new(-1.0f32, 0.0, 1.0).unwrap();
    assert_eq!(serde_json::to_string(&tri).unwrap(), "[-1.0,0.0,1.0]");
    assert_eq!(round_trip(&tri), tri);
    let trap = Trapezoid::new(0.0f64, 0.0, 0.25, 1.0).unwrap();
    assert_eq!(round_trip(&trap), trap);
}

#[test]
fn invalid_terms_are_rejected_when_read() {
    let bad: Result<Term<f64>, _> = serde_json::from_str("[0.0, 1.0, 0.5, 2.0]");
    let msg = bad.unwrap_err().to_string();
    assert!(msg.contains('c'), "{msg}");
    assert!(serde_json::from_str::<Triangle<f64>>("[0.0, 1.0]").is_err());
}
