//! The paper's two-input system: the normalised error `e = |error|/E_max ∈ [0, 1]` and the
//! normalised approach velocity `v = ω̂·sgn(error)/V_max ∈ [−1, 1]` give the normalised gain
//! change `δKp ∈ [0, 1]` (the controller scales it by `gain_step·Kp0` per tick).
//!
//! The example evaluates a few points three ways and checks that they agree:
//! - the fixed path `Fixed2` (the rule base as a compile-time constant, what a board runs);
//! - the general exact engine (`Mamdani2` over the same tables, built at run time);
//! - a sampled centroid over 200 001 points, an independent numerical integral.
//!
//! Run: `cargo run -p twinworm-fuzzy --example paper_system`

use twinworm_fuzzy::{Config, Defuzzifier, paper};

fn main() -> Result<(), twinworm_fuzzy::SystemError> {
    let fixed = paper::Fixed2;
    // The same system handed over as a plain `Mamdani2`: it takes the general path.
    let exact = paper::TwoInput::from_system(*paper::two_input::<f64>().system());
    let sampled = paper::TwoInput::<f64>::with_config(Config {
        defuzzifier: Defuzzifier::Sampled { points: 200_001 },
        ..Config::default()
    })?;

    println!("    e      v   δKp (fixed)     δKp (exact engine)   sampled, 200 001 points");
    let points = [
        (0.3, 0.6), // medium error, approaching: 631/1290 in closed form
        (0.1, -0.9),
        (0.5, 0.0),
        (0.9, 0.1),
        (1.0, 1.0),
        (0.0, 0.0), // at the target and still: no rule fires, no adjustment
    ];
    for (e, v) in points {
        let (f, x, s) = (
            fixed.evaluate(e, v),
            exact.evaluate(e, v),
            sampled.evaluate(e, v),
        );
        let show = |y: Option<f64>| y.map_or("no rule fired".into(), |y| format!("{y:.15}"));
        println!(
            "{e:5.2}  {v:5.2}   {:<17}  {:<19}  {}",
            show(f),
            show(x),
            show(s)
        );
        // The fixed path and the exact engine compute the same bits.
        assert_eq!(f.map(f64::to_bits), x.map(f64::to_bits), "at ({e}, {v})");
        // The sampled sum converges to the exact centroid, within about one sample spacing
        // (1e-5 of the universe) at these points.
        match (x, s) {
            (Some(x), Some(s)) => assert!((x - s).abs() < 1e-5, "at ({e}, {v}): {x} vs {s}"),
            (x, s) => assert_eq!(x, s, "at ({e}, {v})"),
        }
    }
    let closed_form: f64 = 631.0 / 1290.0;
    assert!(
        fixed
            .evaluate(0.3, 0.6)
            .is_some_and(|y| (y - closed_form).abs() < 1e-12)
    );
    println!("fixed = exact bit for bit; sampled within 1e-5; δKp(0.3, 0.6) = 631/1290");
    Ok(())
}
