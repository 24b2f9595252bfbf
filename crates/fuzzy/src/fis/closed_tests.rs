//! Sets of Gaussians (the closed forms of `closed`) against a dense midpoint integral of the
//! aggregated set, computed here from the memberships and the connectives alone.

use super::*;

const ONE: Hedges = Hedges::NONE;

fn is(input: u32, term: u32) -> Op {
    Op::Is {
        input,
        term,
        hedges: ONE,
    }
}

fn term(shape: Shape<f64>, height: f64) -> FisTerm<f64> {
    FisTerm { shape, height }
}

/// The shape of the system of `tests/fuzzy_files/gauss.fll`: position (three Gaussians) and
/// speed (two bells) in `[-1, 1]`, force in `[-1, 1]` with three output terms; rules
/// `left → pull`, `right → push`, `centre ∧ slow → hold`, `centre ∧ fast → push` (weight
/// 0.5), AND the product.
struct Gauss {
    inputs: [Input<f64>; 2],
    outputs: [Output<f64>; 1],
    terms: [FisTerm<f64>; 8],
    blocks: [Block; 1],
    rules: [Rule<f64>; 4],
    program: [Op; 8],
    conclusions: [Conclusion; 4],
}

impl Gauss {
    fn new(out: [FisTerm<f64>; 3], aggregation: SNorm, implication: TNorm) -> Self {
        let input = |first_term, terms| Input {
            lo: -1.0,
            hi: 1.0,
            first_term,
            terms,
            clamp: true,
        };
        let g = |m, s| term(Shape::Gaussian(m, s), 1.0);
        let bell = |c| term(Shape::Bell(c, 0.5, 2.0), 1.0);
        let rule = |first_op, ops, k, weight| Rule {
            first_op,
            ops,
            first_conclusion: k,
            conclusions: 1,
            weight,
        };
        let then = |term| Conclusion {
            output: 0,
            term,
            hedges: ONE,
            complement: false,
        };
        Self {
            inputs: [input(0, 3), input(3, 2)],
            outputs: [Output {
                lo: -1.0,
                hi: 1.0,
                first_term: 5,
                terms: 3,
                aggregation,
                method: Method::Centroid,
                default: None,
                clamp: false,
            }],
            terms: [
                g(-0.8, 0.4),
                g(0.0, 0.3),
                g(0.8, 0.4),
                bell(0.0),
                bell(1.0),
                out[0],
                out[1],
                out[2],
            ],
            blocks: [Block {
                and: TNorm::Product,
                or: SNorm::ProbabilisticSum,
                implication,
                first_rule: 0,
                rules: 4,
            }],
            rules: [
                rule(0, 1, 0, 1.0),
                rule(1, 1, 1, 1.0),
                rule(2, 3, 2, 1.0),
                rule(5, 3, 3, 0.5),
            ],
            program: [
                is(0, 0),
                is(0, 2),
                is(0, 1),
                is(1, 0),
                Op::And,
                is(0, 1),
                is(1, 1),
                Op::And,
            ],
            conclusions: [then(2), then(0), then(1), then(0)],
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

    fn eval(&self, x: [f64; 2]) -> Option<f64> {
        let f = self.fis();
        f.validate().unwrap();
        let mut scratch = vec![0.0; f.scratch_len()];
        f.evaluate1(&x, &mut scratch)
    }
}

/// The centroid of the aggregated set by the midpoint rule with `n` cells, from the degrees
/// of the conclusions, the memberships of the output terms and the connectives.
fn reference(f: &Fis<'_, f64>, x: [f64; 2], n: usize) -> Option<f64> {
    let mut scratch = vec![0.0; f.scratch_len()];
    let degrees = f.degrees(&x, &mut scratch).unwrap().to_vec();
    let o = f.outputs[0];
    let terms = f.output_terms(0);
    let imp = f.blocks[0].implication;
    let (mut a, mut m) = (0.0, 0.0);
    let h = (o.hi - o.lo) / n as f64;
    for i in 0..n {
        let y = o.lo + (i as f64 + 0.5) * h;
        let mut mu = 0.0;
        for (c, &d) in f.conclusions.iter().zip(&degrees) {
            let v = imp.apply(d, terms[c.term as usize].membership(y, &[], &[], &[]));
            mu = o.aggregation.apply(mu, v);
        }
        a += mu;
        m += y * mu;
    }
    (a > 0.0).then(|| m / a)
}

/// Seeded inputs over `[-1, 1]²` (a fixed linear congruential sequence) and the corners.
fn inputs(count: usize) -> Vec<[f64; 2]> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    let mut next = || {
        state = state
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        (state >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let mut xs: Vec<[f64; 2]> = (0..count).map(|_| [next(), next()]).collect();
    xs.extend([[-1.0, -1.0], [1.0, 1.0], [0.0, 0.0], [0.8, 1.0]]);
    xs
}

fn worst(s: &Gauss, count: usize) -> f64 {
    let mut worst = 0.0f64;
    for x in inputs(count) {
        let (y, r) = (s.eval(x), reference(&s.fis(), x, 1 << 20));
        assert_eq!(y.is_some(), r.is_some(), "{x:?}");
        if let (Some(y), Some(r)) = (y, r) {
            worst = worst.max((y - r).abs());
        }
    }
    worst
}

const G: fn(f64, f64) -> FisTerm<f64> = |m, s| term(Shape::Gaussian(m, s), 1.0);

#[test]
fn the_gauss_system_matches_a_dense_integral() {
    let s = Gauss::new(
        [G(-0.6, 0.25), G(0.0, 0.2), G(0.6, 0.25)],
        SNorm::ProbabilisticSum,
        TNorm::Product,
    );
    // The midpoint rule's own error is O(h²): about 1e-13 here. The range is 2.
    let w = worst(&s, 24);
    assert!(w < 2e-10, "{w}");
}

#[test]
fn gaussian_sets_under_each_closed_form_match_a_dense_integral() {
    let g2 = term(Shape::Gaussian2(-0.1, 0.15, 0.2, 0.3), 0.8);
    let cases = [
        // Sums and products of Gaussians, heights below 1, one term wider than the universe.
        (
            [
                G(-0.6, 0.25),
                term(Shape::Gaussian(0.1, 0.2), 0.7),
                G(0.9, 2.0),
            ],
            SNorm::UnboundedSum,
            TNorm::Product,
        ),
        // Clipped Gaussians: plateaus between closed-form clip points, and their tails.
        (
            [G(-0.6, 0.25), G(0.0, 0.2), G(0.6, 0.25)],
            SNorm::ProbabilisticSum,
            TNorm::Minimum,
        ),
        (
            [G(-0.6, 0.25), G(0.0, 0.2), G(0.6, 0.25)],
            SNorm::Maximum,
            TNorm::Minimum,
        ),
        // Maximum of scaled Gaussians: cut where two of them cross.
        (
            [G(-0.6, 0.25), G(0.0, 0.2), G(0.6, 0.25)],
            SNorm::Maximum,
            TNorm::Product,
        ),
        (
            [G(-0.6, 0.25), g2, G(0.6, 0.05)],
            SNorm::ProbabilisticSum,
            TNorm::Minimum,
        ),
        (
            [G(-0.6, 0.25), g2, G(0.6, 0.05)],
            SNorm::Maximum,
            TNorm::Product,
        ),
    ];
    for (out, agg, imp) in cases {
        let s = Gauss::new(out, agg, imp);
        let w = worst(&s, 8);
        assert!(w < 2e-10, "{agg:?} {imp:?}: {w}");
    }
}

#[test]
fn edge_degrees_of_a_gaussian_set() {
    let out = [G(-0.6, 0.25), G(0.0, 0.2), G(0.6, 0.25)];
    for (agg, imp) in [
        (SNorm::ProbabilisticSum, TNorm::Product),
        (SNorm::Maximum, TNorm::Minimum),
    ] {
        let mut s = Gauss::new(out, agg, imp);
        // No rule fired: every weight 0.
        s.rules.iter_mut().for_each(|r| r.weight = 0.0);
        assert_eq!(s.eval([0.3, 0.2]), None);
        // One active term at degree 1 (position at the mean of `centre`, speed at `slow`'s
        // centre): `hold`, a Gaussian centred in the universe, exactly.
        s.rules[2].weight = 1.0;
        assert_eq!(s.eval([0.0, 0.0]), Some(0.0));
        // One active term off centre, and every term at degree 1 at once.
        s.rules[2].weight = 0.0;
        s.rules[0].weight = 1.0;
        for x in [[-0.8, 0.0], [-0.3, 0.4]] {
            let (y, r) = (s.eval(x).unwrap(), reference(&s.fis(), x, 1 << 20).unwrap());
            assert!((y - r).abs() < 2e-10, "{x:?}: {y} vs {r}");
        }
        // Every input term centred at 0: at the origin every degree is exactly 1.
        s.rules.iter_mut().for_each(|r| r.weight = 1.0);
        for t in &mut s.terms[..3] {
            *t = G(0.0, 0.3);
        }
        s.terms[4] = term(Shape::Bell(0.0, 0.5, 2.0), 1.0);
        let mut scratch = vec![0.0; s.fis().scratch_len()];
        assert_eq!(
            s.fis().degrees(&[0.0, 0.0], &mut scratch).unwrap(),
            [1.0; 4]
        );
        let (y, r) = (
            s.eval([0.0, 0.0]).unwrap(),
            reference(&s.fis(), [0.0, 0.0], 1 << 20).unwrap(),
        );
        assert!((y - r).abs() < 2e-10, "{y} vs {r}");
    }
}
