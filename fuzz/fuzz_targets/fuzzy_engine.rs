//! Fuzzy systems built through the public API from arbitrary parameters, evaluated at
//! arbitrary inputs. Property: `None`, or a finite value inside the output universe.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use twinworm_fuzzy::{
    And, Config, Defuzzifier, Mamdani1, Mamdani2, RuleTable1, RuleTable2, Term, Variable,
};

/// A term: four vertices (sorted before use) and its shape.
#[derive(Debug, Arbitrary)]
struct RawTerm {
    vertices: [f64; 4],
    triangle: bool,
}

#[derive(Debug, Arbitrary)]
struct RawVariable<const N: usize> {
    lo: f64,
    hi: f64,
    terms: [RawTerm; N],
}

#[derive(Debug, Arbitrary)]
struct RawConfig {
    product: bool,
    defuzzifier: u8,
    points: u16,
    fallback: Option<f64>,
}

#[derive(Debug, Arbitrary)]
enum System {
    One {
        input: RawVariable<3>,
        output: RawVariable<3>,
        rules: [Option<u8>; 3],
        config: RawConfig,
        xs: Vec<f64>,
    },
    Two {
        first: RawVariable<2>,
        second: RawVariable<3>,
        output: RawVariable<3>,
        rules: [[Option<u8>; 3]; 2],
        config: RawConfig,
        xs: Vec<(f64, f64)>,
    },
}

fn term(raw: &RawTerm) -> Option<Term<f64>> {
    let mut v = raw.vertices;
    v.sort_by(f64::total_cmp);
    if raw.triangle {
        Term::triangle(v[0], v[1], v[2]).ok()
    } else {
        Term::trapezoid(v[0], v[1], v[2], v[3]).ok()
    }
}

fn variable<const N: usize>(raw: &RawVariable<N>) -> Option<Variable<f64, N>> {
    let mut terms = [Term::triangle(0.0, 0.5, 1.0).ok()?; N];
    for (slot, t) in terms.iter_mut().zip(&raw.terms) {
        *slot = term(t)?;
    }
    Variable::new(raw.lo, raw.hi, terms).ok()
}

fn config(raw: &RawConfig) -> Config<f64> {
    Config {
        and: if raw.product { And::Product } else { And::Min },
        defuzzifier: match raw.defuzzifier % 3 {
            0 => Defuzzifier::Centroid,
            1 => Defuzzifier::Sampled {
                points: u32::from(raw.points),
            },
            _ => Defuzzifier::WeightedAverage,
        },
        fallback: raw.fallback,
    }
}

/// `None`, a finite value in `[lo, hi]`, or the configured fallback.
fn check(
    y: Option<f64>,
    output: &Variable<f64, 3>,
    fallback: Option<f64>,
    what: &dyn Fn() -> String,
) {
    let Some(y) = y else { return };
    let in_universe = y.is_finite() && output.lo() <= y && y <= output.hi();
    assert!(in_universe || Some(y) == fallback, "{}: {y}", what());
}

fuzz_target!(|system: System| {
    match system {
        System::One {
            input,
            output,
            rules,
            config: c,
            xs,
        } => {
            let (Some(x), Some(y)) = (variable(&input), variable(&output)) else {
                return;
            };
            let cfg = config(&c);
            let Ok(sys) = Mamdani1::new(x, y, RuleTable1::new(rules), cfg) else {
                return;
            };
            for x in xs.into_iter().take(16) {
                check(sys.evaluate(x), &y, cfg.fallback, &|| {
                    format!("{sys:?} at {x}")
                });
            }
        }
        System::Two {
            first,
            second,
            output,
            rules,
            config: c,
            xs,
        } => {
            let (Some(a), Some(b), Some(y)) =
                (variable(&first), variable(&second), variable(&output))
            else {
                return;
            };
            let cfg = config(&c);
            let Ok(sys) = Mamdani2::new(a, b, y, RuleTable2::new(rules), cfg) else {
                return;
            };
            for (x1, x2) in xs.into_iter().take(16) {
                check(sys.evaluate(x1, x2), &y, cfg.fallback, &|| {
                    format!("{sys:?} at ({x1}, {x2})")
                });
            }
        }
    }
});
