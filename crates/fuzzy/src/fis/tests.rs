//! The general engine against closed forms, the fixed engine and dense reference integrals.

use super::*;

const ONE: Hedges = Hedges::NONE;

fn is(input: u32, term: u32) -> Op {
    Op::Is {
        input,
        term,
        hedges: ONE,
    }
}

fn tri(a: f64, b: f64, c: f64) -> FisTerm<f64> {
    FisTerm {
        shape: Shape::Triangle(a, b, c),
        height: 1.0,
    }
}

fn output(first_term: u32, terms: u32, method: Method, aggregation: SNorm) -> Output<f64> {
    Output {
        lo: 0.0,
        hi: 1.0,
        first_term,
        terms,
        aggregation,
        method,
        default: None,
        clamp: false,
    }
}

/// One input `x ∈ [0, 1]` with terms low/high, one output with `out_terms`; rules
/// `low → 0`, `high → 1`.
struct Two {
    inputs: [Input<f64>; 1],
    outputs: [Output<f64>; 1],
    terms: [FisTerm<f64>; 4],
    blocks: [Block; 1],
    rules: [Rule<f64>; 2],
    program: [Op; 2],
    conclusions: [Conclusion; 2],
}

impl Two {
    fn new(out_terms: [FisTerm<f64>; 2], method: Method, agg: SNorm, imp: TNorm) -> Self {
        let c = |term| Conclusion {
            output: 0,
            term,
            hedges: ONE,
            complement: false,
        };
        let r = |k: u32| Rule {
            first_op: k,
            ops: 1,
            first_conclusion: k,
            conclusions: 1,
            weight: 1.0,
        };
        Self {
            inputs: [Input {
                lo: 0.0,
                hi: 1.0,
                first_term: 0,
                terms: 2,
                clamp: true,
            }],
            outputs: [output(2, 2, method, agg)],
            terms: [
                tri(0.0, 0.0, 1.0),
                tri(0.0, 1.0, 1.0),
                out_terms[0],
                out_terms[1],
            ],
            blocks: [Block {
                and: TNorm::Minimum,
                or: SNorm::Maximum,
                implication: imp,
                first_rule: 0,
                rules: 2,
            }],
            rules: [r(0), r(1)],
            program: [is(0, 0), is(0, 1)],
            conclusions: [c(0), c(1)],
        }
    }

    fn fis(&self) -> Fis<'_, f64> {
        Fis {
            inputs: &self.inputs,
            outputs: &self.outputs,
            terms: &self.terms,
            points: &[],
            params: &[],
            blocks: &self.blocks,
            rules: &self.rules,
            program: &self.program,
            conclusions: &self.conclusions,
        }
    }

    fn eval(&self, x: f64) -> Option<f64> {
        let f = self.fis();
        f.validate().unwrap();
        let mut scratch = vec![0.0; f.scratch_len()];
        f.evaluate1(&[x], &mut scratch)
    }
}

/// Midpoint rule with `n` cells of the aggregated set (an independent computation).
fn reference(f: &Fis<'_, f64>, x: f64, n: usize) -> (f64, f64) {
    let mut scratch = vec![0.0; f.scratch_len()];
    let (values, rest) = scratch.split_at_mut(1);
    let (degrees, _) = rest.split_at_mut(f.conclusions.len());
    f.fire(&[x], values, degrees);
    let o = f.outputs[0];
    let terms = f.output_terms(0);
    let imp = f.blocks[0].implication;
    let (mut a, mut m) = (0.0, 0.0);
    let h = (o.hi - o.lo) / n as f64;
    for i in 0..n {
        let y = o.lo + (i as f64 + 0.5) * h;
        let mut mu = 0.0;
        for (c, d) in f.conclusions.iter().zip(degrees.iter()) {
            let v = imp.apply(*d, terms[c.term as usize].membership(y, &[], &[], &[]));
            mu = o.aggregation.apply(mu, v);
        }
        a += mu;
        m += y * mu;
    }
    (m / a, a * h)
}

#[test]
fn triangles_match_the_fixed_engine() {
    use crate::{Config, Mamdani1, RuleTable1, Term, Variable};
    let s = Two::new(
        [tri(0.0, 0.0, 0.5), tri(0.25, 1.0, 1.0)],
        Method::Centroid,
        SNorm::Maximum,
        TNorm::Minimum,
    );
    let t = Term::<f64>::triangle;
    let fixed = Mamdani1::new(
        Variable::new(
            0.0,
            1.0,
            [t(0.0, 0.0, 1.0).unwrap(), t(0.0, 1.0, 1.0).unwrap()],
        )
        .unwrap(),
        Variable::new(
            0.0,
            1.0,
            [t(0.0, 0.0, 0.5).unwrap(), t(0.25, 1.0, 1.0).unwrap()],
        )
        .unwrap(),
        RuleTable1::new([Some(0), Some(1)]),
        Config::default(),
    )
    .unwrap();
    for i in 0..=100 {
        let x = f64::from(i) / 100.0;
        let (a, b) = (s.eval(x).unwrap(), fixed.evaluate(x).unwrap());
        assert!((a - b).abs() < 1e-14, "{x}: {a} vs {b}");
    }
}

#[test]
fn every_method_against_a_hand_computation() {
    // x = 0.5: both rules fire at 0.5. Output terms: rectangle [0, 0.5] and [0.5, 1] at
    // heights 0.5 (clipped) — the set is 0.5 on [0, 1]: centroid = bisector = MOM = 0.5,
    // SOM = 0, LOM = 1.
    let rect = |a, b| FisTerm {
        shape: Shape::Rectangle(a, b),
        height: 1.0,
    };
    for (m, want) in [
        (Method::Centroid, 0.5),
        (Method::Bisector, 0.5),
        (Method::MeanOfMaximum, 0.5),
        (Method::SmallestOfMaximum, 0.0),
        (Method::LargestOfMaximum, 1.0),
    ] {
        let s = Two::new(
            [rect(0.0, 0.5), rect(0.5, 1.0)],
            m,
            SNorm::Maximum,
            TNorm::Minimum,
        );
        let y = s.eval(0.5).unwrap();
        assert!((y - want).abs() < 1e-12, "{m:?}: {y}");
    }
    // x = 0.25: low fires 0.75, high 0.25. Set: 0.75 on [0, 0.5], 0.25 on (0.5, 1].
    // Area 0.5, moment 0.75·0.125 + 0.25·0.375 = 0.1875 → centroid 0.375; the bisector is
    // where 0.75·y = 0.25 → y = 1/3; the maximum is [0, 0.5], its mean 0.25.
    for (m, want) in [
        (Method::Centroid, 0.375),
        (Method::Bisector, 1.0 / 3.0),
        (Method::MeanOfMaximum, 0.25),
        (Method::LargestOfMaximum, 0.5),
    ] {
        let s = Two::new(
            [rect(0.0, 0.5), rect(0.5, 1.0)],
            m,
            SNorm::Maximum,
            TNorm::Minimum,
        );
        let y = s.eval(0.25).unwrap();
        assert!((y - want).abs() < 1e-12, "{m:?}: {y}");
    }
}

#[test]
fn smooth_and_mixed_sets_match_a_dense_integral() {
    let g = |m, s| FisTerm {
        shape: Shape::Gaussian(m, s),
        height: 1.0,
    };
    let bell = FisTerm {
        shape: Shape::Bell(0.7, 0.2, 2.0),
        height: 0.9,
    };
    let cases = [
        ([g(0.2, 0.1), g(0.8, 0.15)], SNorm::Maximum, TNorm::Minimum),
        ([g(0.3, 0.2), bell], SNorm::ProbabilisticSum, TNorm::Product),
        ([tri(0.0, 0.2, 0.6), bell], SNorm::Maximum, TNorm::Minimum),
        (
            [tri(0.0, 0.2, 0.6), tri(0.3, 0.9, 1.0)],
            SNorm::BoundedSum,
            TNorm::Product,
        ),
    ];
    let mut worst = 0.0f64;
    for (terms, agg, imp) in cases {
        let s = Two::new(terms, Method::Centroid, agg, imp);
        for i in 0..=20 {
            let x = f64::from(i) / 20.0;
            let y = s.eval(x).unwrap();
            let (r, _) = reference(&s.fis(), x, 1 << 20);
            worst = worst.max((y - r).abs());
        }
    }
    // The midpoint rule's own error is O(h²) on smooth pieces and O(h²) at the kinks too
    // (the set is continuous): about 1e-12 here.
    assert!(worst < 1e-10, "{worst}");
}

#[test]
fn sugeno_weighted_average_and_sum() {
    let c = |k| FisTerm {
        shape: Shape::Constant(k),
        height: 1.0,
    };
    let mut s = Two::new(
        [c(10.0), c(20.0)],
        Method::WeightedAverage,
        SNorm::UnboundedSum,
        TNorm::Minimum,
    );
    s.outputs[0].hi = 30.0;
    // x = 0.25: degrees 0.75, 0.25 → (7.5 + 5)/1 = 12.5.
    assert_eq!(s.eval(0.25), Some(12.5));
    s.outputs[0].method = Method::WeightedSum;
    assert_eq!(s.eval(0.25), Some(12.5));
    assert_eq!(s.eval(f64::NAN), None);
}

#[test]
fn terms_outside_the_universe_fire_nothing() {
    let s = Two::new(
        [tri(2.0, 3.0, 4.0), tri(2.0, 3.0, 4.0)],
        Method::Centroid,
        SNorm::Maximum,
        TNorm::Minimum,
    );
    assert_eq!(s.eval(0.3), None);
    let mut s = s;
    s.outputs[0].default = Some(0.25);
    assert_eq!(s.eval(0.3), Some(0.25));
}

#[test]
fn malformed_systems_are_rejected_not_panicking() {
    let mut s = Two::new(
        [tri(0.0, 0.5, 1.0), tri(0.0, 0.5, 1.0)],
        Method::Centroid,
        SNorm::Maximum,
        TNorm::Minimum,
    );
    s.program[1] = Op::Is {
        input: 3,
        term: 0,
        hedges: ONE,
    };
    assert!(matches!(
        s.fis().validate(),
        Err(Error::Rule { rule: 1, .. })
    ));
    let f = s.fis();
    let mut scratch = vec![0.0; f.scratch_len()];
    let _ = f.evaluate1(&[0.5], &mut scratch);
    assert_eq!(f.evaluate1(&[0.5], &mut [0.0; 1]), None);
    s.terms[2].shape = Shape::Triangle(1.0, 0.0, 2.0);
    assert!(matches!(
        s.fis().validate(),
        Err(Error::Term { index: 2, .. })
    ));
}

/// One input `x ∈ [0, 1]` (a triangle peaking at 1), one rule `x is a → y is b`, the output
/// `y ∈ [lo, hi]` with the point list `points` as its only term.
fn one_point_list(points: &[[f64; 2]], lo: f64, hi: f64, x: f64) -> Option<f64> {
    let inputs = [Input {
        lo: 0.0,
        hi: 1.0,
        first_term: 0,
        terms: 1,
        clamp: true,
    }];
    let outputs = [Output {
        lo,
        hi,
        ..output(1, 1, Method::Centroid, SNorm::Maximum)
    }];
    let terms = [
        tri(0.0, 1.0, 1.0),
        FisTerm {
            shape: Shape::Points {
                first: 0,
                len: points.len() as u32,
            },
            height: 1.0,
        },
    ];
    let blocks = [Block {
        and: TNorm::Minimum,
        or: SNorm::Maximum,
        implication: TNorm::Minimum,
        first_rule: 0,
        rules: 1,
    }];
    let rules = [Rule {
        first_op: 0,
        ops: 1,
        first_conclusion: 0,
        conclusions: 1,
        weight: 1.0,
    }];
    let conclusions = [Conclusion {
        output: 0,
        term: 0,
        hedges: ONE,
        complement: false,
    }];
    let f = Fis {
        inputs: &inputs,
        outputs: &outputs,
        terms: &terms,
        points,
        params: &[],
        blocks: &blocks,
        rules: &rules,
        program: &[is(0, 0)],
        conclusions: &conclusions,
    };
    f.validate().unwrap();
    let mut scratch = vec![0.0; f.scratch_len()];
    f.evaluate1(&[x], &mut scratch)
}

/// A zigzag of `n − 1` segments over `[0, 1]` (membership 0, 1, 0, …), clipped at ½, has
/// two pieces per segment; a flat tail at 1 over `[1, 2]` follows. With 32,770 points that
/// is more than the 65,536 pieces at which the walk used to stop, silently dropping the
/// tail. Each clipped rising segment of width `h` has area `3h/8` and centroid `x + 11h/18`,
/// a falling one `x + 7h/18`; the tail area ½ and centroid 3/2: the exact centroid in closed
/// form, independent of the engine.
#[test]
fn every_piece_of_a_long_point_list_is_integrated() {
    for n in [32_760usize, 32_770, 65_536] {
        let segments = (n - 1) as f64;
        let mut points: Vec<[f64; 2]> = (0..n)
            .map(|k| [k as f64 / segments, (k % 2) as f64])
            .collect();
        points.push([2.0, 1.0]);
        let (mut area, mut moment) = (0.0, 0.0);
        for k in 0..n - 1 {
            let (x, h) = (k as f64 / segments, 1.0 / segments);
            let c = if k % 2 == 0 { 11.0 / 18.0 } else { 7.0 / 18.0 };
            area += 3.0 * h / 8.0;
            moment += 3.0 * h / 8.0 * (x + c * h);
        }
        area += 0.5;
        moment += 0.5 * 1.5;
        let exact = moment / area;
        let t = std::time::Instant::now();
        let y = one_point_list(&points, 0.0, 2.0, 0.5).unwrap();
        assert!((y - exact).abs() < 1e-9, "{n} points: {y} != {exact}");
        // Far from the 0.5 of the zigzag alone, which a cut walk gives.
        assert!(y > 1.0, "{y}");
        assert!(
            t.elapsed().as_secs_f64() < 2.0,
            "{n} points: {:?}",
            t.elapsed()
        );
    }
}
