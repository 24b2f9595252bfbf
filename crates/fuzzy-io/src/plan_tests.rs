//! The plan compiled at load ([`twinworm_fuzzy::fis::plan`]) gives the bits of the general
//! path: on the shipped systems over grids, on random piecewise-linear systems (the straight
//! path, with ties, signed zeros and kinks outside the universe), and on any random system a
//! reader accepts (the fallbacks), in `f64` and in `f32`.

use proptest::prelude::*;

use super::*;
use crate::model::{BlockDef, ConclusionDef, Expr, InputDef, OutputDef, RuleDef, TermDef};
use crate::roundtrip_tests::model;

fn bits<F: Into<f64> + Copy>(v: &[Option<F>]) -> Vec<Option<u64>> {
    v.iter().map(|y| y.map(|y| y.into().to_bits())).collect()
}

/// Both paths at `x`, in `f64` and on the tables rounded to `f32`; `Err` says where they part.
fn same_bits(s: &System, x: &[f64]) -> Result<(), String> {
    fn both<F: twinworm_fuzzy::fis::Float + Into<f64>>(
        t: &Tables<F>,
        x: &[F],
    ) -> (Vec<Option<u64>>, Vec<Option<u64>>) {
        let (fis, planned) = (t.fis(), t.planned());
        let mut general = vec![None; fis.outputs.len()];
        let mut plan = general.clone();
        let mut scratch = vec![F::zero(); fis.scratch_len()];
        let _ = fis.evaluate(x, &mut scratch, &mut general);
        let mut scratch = vec![F::zero(); planned.scratch_len()];
        let _ = planned.evaluate(x, &mut scratch, &mut plan);
        (bits(&general), bits(&plan))
    }
    let (g, p) = both(s.tables(), x);
    if g != p {
        return Err(format!("f64 at {x:?}: general {g:?}, plan {p:?}"));
    }
    #[allow(clippy::cast_possible_truncation)]
    let x32: Vec<f32> = x.iter().map(|&v| v as f32).collect();
    // Unchecked, so that the engine also meets the tables `to_f32` refuses (a `no_std` user
    // can build them), with their plan compiled as `to_f32` would.
    let mut t32 = s.tables().rounded().0;
    t32.plan();
    let (g, p) = both(&t32, &x32);
    if g != p {
        return Err(format!("f32 at {x32:?}: general {g:?}, plan {p:?}"));
    }
    Ok(())
}

fn grid(ranges: &[(f64, f64)], n: usize) -> Vec<Vec<f64>> {
    let mut points = vec![vec![]];
    for &(lo, hi) in ranges {
        let w = hi - lo;
        points = points
            .into_iter()
            .flat_map(|p| {
                (0..=n).map(move |k| {
                    let mut q = p.clone();
                    q.push(lo - 0.05 * w + 1.1 * w * k as f64 / n as f64);
                    q
                })
            })
            .collect();
    }
    points
}

#[test]
fn shipped_systems_plan_to_the_general_bits() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../tests/fuzzy_files");
    let mut systems = vec![System::new(fixed::paper_two_input()).unwrap()];
    for f in ["tipper.fis", "tipper.fcl", "gauss.fll", "sugeno.fis"] {
        systems.push(load(&dir.join(f)).unwrap());
    }
    let paper = &systems[0].planned().plan;
    assert!(paper.chains && paper.outputs[0].straight, "{paper:?}");
    for s in &systems {
        let ranges: Vec<_> = s.model().inputs.iter().map(|v| v.range).collect();
        for x in grid(&ranges, 60) {
            same_bits(s, &x).unwrap();
        }
    }
}

/// Quarter steps, so that kinks coincide, and a negative zero.
fn q() -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => (-8i32..=8).prop_map(|k| f64::from(k) / 4.0),
        1 => Just(-0.0),
        2 => -2.0f64..2.0,
    ]
}

fn sorted(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(q(), n).prop_map(|mut v| {
        v.sort_by(f64::total_cmp);
        v
    })
}

fn linear() -> impl Strategy<Value = TermDef> {
    let f = |s: Shape<f64>| ShapeDef::Fixed(s);
    let shape = prop_oneof![
        4 => sorted(3).prop_map(move |p| f(Shape::Triangle(p[0], p[1], p[2]))),
        2 => sorted(4).prop_map(move |p| f(Shape::Trapezoid(p[0], p[1], p[2], p[3]))),
        1 => sorted(2).prop_map(move |p| f(Shape::Rectangle(p[0], p[1]))),
        1 => (q(), q()).prop_map(move |(a, b)| f(Shape::Ramp(a, b))),
        1 => q().prop_map(move |x| f(Shape::Singleton(x))),
        1 => (q(), any::<bool>()).prop_map(move |(start, rising)| f(Shape::Binary { start, rising })),
        1 => (sorted(4), prop::collection::vec(0.0f64..=1.0, 4))
            .prop_map(|(x, y)| ShapeDef::Points(x.into_iter().zip(y).map(|(x, y)| [x, y]).collect())),
    ];
    (shape, prop_oneof![4 => Just(1.0), 1 => 0.0f64..=1.0]).prop_map(|(shape, height)| TermDef {
        name: String::new(),
        shape,
        height,
    })
}

fn is(input: usize, terms: usize) -> BoxedStrategy<Expr> {
    (
        any::<prop::sample::Index>(),
        prop_oneof![3 => Just(vec![]), 1 => Just(vec![Hedge::Very])],
    )
        .prop_map(move |(t, hedges)| Expr::Is {
            input,
            term: t.index(terms),
            hedges,
        })
        .boxed()
}

/// A system the straight path takes (mostly: a few have a product AND, an OR, a nested
/// antecedent, a second implication or another method, which the general path keeps).
fn straight() -> impl Strategy<Value = Model> {
    let input = (
        sorted(2),
        prop::collection::vec(linear(), 1..4),
        any::<bool>(),
    );
    let output = (sorted(2), prop::collection::vec(linear(), 1..5));
    (
        prop::collection::vec(input, 1..3),
        prop::collection::vec(output, 1..3),
    )
        .prop_flat_map(|(ins, outs)| {
            let in_terms: Vec<usize> = ins.iter().map(|i| i.1.len()).collect();
            let out_terms: Vec<usize> = outs.iter().map(|o| o.1.len()).collect();
            let a = is(0, in_terms[0]);
            let b = is(in_terms.len() - 1, in_terms[in_terms.len() - 1]);
            let antecedent = prop_oneof![
                2 => a.clone(),
                6 => (a.clone(), b.clone()).prop_map(|(x, y)| Expr::And(Box::new(x), Box::new(y))),
                1 => (a.clone(), b.clone()).prop_map(|(x, y)| Expr::Or(Box::new(x), Box::new(y))),
                1 => (a.clone(), b.clone(), a).prop_map(|(x, y, z)| {
                    Expr::And(Box::new(x), Box::new(Expr::Or(Box::new(y), Box::new(z))))
                }),
            ];
            let conclusion =
                (0..out_terms.len(), any::<prop::sample::Index>()).prop_map(move |(output, t)| {
                    ConclusionDef {
                        output,
                        term: t.index(out_terms[output]),
                        hedges: vec![],
                        complement: false,
                    }
                });
            let rule = (
                antecedent,
                prop::collection::vec(conclusion, 1..3),
                prop_oneof![3 => Just(1.0), 1 => 0.0f64..=1.0],
            )
                .prop_map(|(antecedent, conclusions, weight)| RuleDef {
                    antecedent,
                    conclusions,
                    weight,
                });
            let norms = prop::sample::select(vec![TNorm::Minimum, TNorm::Minimum, TNorm::Product]);
            let block = (norms.clone(), norms, prop::collection::vec(rule, 1..8));
            (
                Just((ins, outs)),
                prop::collection::vec(block, 1..3),
                prop_oneof![6 => Just(Method::Centroid), 1 => Just(Method::Bisector)],
            )
        })
        .prop_map(|((ins, outs), blocks, method)| {
            let named = |terms: Vec<TermDef>| -> Vec<TermDef> {
                terms
                    .into_iter()
                    .enumerate()
                    .map(|(k, t)| TermDef {
                        name: format!("t{k}"),
                        ..t
                    })
                    .collect()
            };
            let widen = |r: Vec<f64>| {
                if r[0] < r[1] {
                    (r[0], r[1])
                } else {
                    (r[0], r[0] + 1.0)
                }
            };
            Model {
                name: "s".into(),
                inputs: ins
                    .into_iter()
                    .enumerate()
                    .map(|(k, (r, terms, clamp))| InputDef {
                        name: format!("i{k}"),
                        range: widen(r),
                        clamp,
                        terms: named(terms),
                    })
                    .collect(),
                outputs: outs
                    .into_iter()
                    .enumerate()
                    .map(|(k, (r, terms))| OutputDef {
                        name: format!("o{k}"),
                        range: widen(r),
                        clamp: false,
                        aggregation: SNorm::Maximum,
                        method,
                        default: None,
                        terms: named(terms),
                    })
                    .collect(),
                blocks: blocks
                    .into_iter()
                    .enumerate()
                    .map(|(k, (and, implication, rules))| BlockDef {
                        name: format!("b{k}"),
                        and,
                        or: SNorm::Maximum,
                        implication,
                        rules,
                    })
                    .collect(),
            }
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn straight_systems_plan_to_the_general_bits(
        m in straight(),
        xs in prop::collection::vec(prop::collection::vec(q(), 2), 1..12),
    ) {
        let Ok(s) = System::new(m) else { return Ok(()) };
        for x in xs {
            let x = &x[..s.model().inputs.len()];
            if let Err(e) = same_bits(&s, x) {
                prop_assert!(false, "{e}\n{:?}", s.model());
            }
        }
    }

}

proptest! {
    // Random systems with smooth terms may each cost up to the engine's bound: few cases.
    #![proptest_config(ProptestConfig { cases: 40, ..ProptestConfig::default() })]

    #[test]
    fn any_system_plans_to_the_general_bits(
        m in model(),
        xs in prop::collection::vec(prop::collection::vec(-12.0f64..12.0, 2), 1..3),
    ) {
        let Ok(s) = System::new(m) else { return Ok(()) };
        for x in xs {
            let x = &x[..s.model().inputs.len()];
            if let Err(e) = same_bits(&s, x) {
                prop_assert!(false, "{e}\n{:?}", s.model());
            }
        }
    }
}

/// An output universe finite in `f64` but not in `f32` (`−10³⁰⁰`): the tables rounded to `f32`
/// evaluate and end. Their quadrature once bisected its NaN estimates on the piece from `−∞`
/// towards 2⁴⁸ pieces.
#[test]
fn tables_whose_universe_overflows_f32_end() {
    let low = format!("-1{}", "0".repeat(300));
    let text = format!(
        "Engine: wide\nInputVariable: x\n  range: 0.000 1.000\n  term: up Sigmoid 0.500 10.000\n\
         OutputVariable: y\n  range: {low} 0.000\n  aggregation: Maximum\n  defuzzifier: Bisector\n\
         default: nan\n  term: dip SigmoidDifference -1.750 2.000 2.000 6.350\n\
         RuleBlock: rules\n  conjunction: Minimum\n  disjunction: Maximum\n  implication: Minimum\n\
         rule: if x is up then y is dip\n"
    );
    let system = System::new(crate::fll::parse("wide.fll", &text).unwrap()).unwrap();
    let (done, result) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let _ = done.send(same_bits(&system, &[0.7]));
    });
    let same = result
        .recv_timeout(std::time::Duration::from_secs(120))
        .expect("the f32 tables' evaluation did not end");
    assert!(same.is_ok(), "{same:?}");
}
