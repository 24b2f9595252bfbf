//! [`reads_back_everywhere`] on random models: whatever a reader accepts, every writer either
//! refuses (naming what its format lacks) or writes a text that reads back as the same
//! model.

use proptest::prelude::*;

use super::*;
use crate::model::{BlockDef, ConclusionDef, Expr, InputDef, OutputDef, RuleDef, TermDef};

/// Names: most valid (made distinct by [`distinct`]), some that no format may take
/// (keywords, non-ASCII, spaces, empty, `dup` used twice).
fn name() -> impl Strategy<Value = String> {
    prop_oneof![
        30 => "[a-zA-Z_][a-zA-Z0-9_]{0,4}",
        1 => prop::sample::select(vec![
            "very", "IS", "and", "Not", "range", "x y", "bås", "", "2x", "a-b", "end_var", "dup",
        ])
        .prop_map(str::to_string),
    ]
}

/// Appends a serial to the names that collide by chance (all but `dup`), so that most
/// models have distinct names.
fn distinct(mut m: Model) -> Model {
    let mut k = 0;
    let mut fresh = |seen: &mut std::collections::HashSet<String>, name: &mut String| {
        if name != "dup" && !seen.insert(name.clone()) {
            k += 1;
            name.push_str(&format!("_{k}"));
            seen.insert(name.clone());
        }
    };
    let mut vars = std::collections::HashSet::new();
    for (name, terms) in m
        .inputs
        .iter_mut()
        .map(|v| (&mut v.name, &mut v.terms))
        .chain(m.outputs.iter_mut().map(|v| (&mut v.name, &mut v.terms)))
    {
        fresh(&mut vars, name);
        let mut seen = std::collections::HashSet::new();
        for t in terms {
            fresh(&mut seen, &mut t.name);
        }
    }
    m
}

fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => (-8i32..=8).prop_map(|k| f64::from(k) / 4.0),
        2 => -10.0f64..10.0,
        1 => prop::sample::select(vec![-1e300, 1e-300, 0.1, -0.0, 1e17, 123_456.789]),
    ]
}

fn sorted(n: usize) -> impl Strategy<Value = Vec<f64>> {
    prop::collection::vec(number(), n).prop_map(|mut v| {
        v.sort_by(f64::total_cmp);
        v
    })
}

/// Every shape a model can hold, with parameters that are often valid.
fn shape(inputs: usize) -> impl Strategy<Value = ShapeDef> {
    let fixed = |s: Shape<f64>| ShapeDef::Fixed(s);
    prop_oneof![
        sorted(3).prop_map(move |p| fixed(Shape::Triangle(p[0], p[1], p[2]))),
        sorted(4).prop_map(move |p| fixed(Shape::Trapezoid(p[0], p[1], p[2], p[3]))),
        sorted(2).prop_map(move |p| fixed(Shape::Rectangle(p[0], p[1]))),
        (number(), number()).prop_map(move |(a, b)| fixed(Shape::Ramp(a, b))),
        (number(), 0.1f64..2.0).prop_map(move |(m, s)| fixed(Shape::Gaussian(m, s))),
        (sorted(2), 0.1f64..2.0, 0.1f64..2.0)
            .prop_map(move |(m, s1, s2)| fixed(Shape::Gaussian2(m[0], s1, m[1], s2))),
        (number(), 0.1f64..2.0, 0.5f64..4.0).prop_map(move |(c, w, s)| fixed(Shape::Bell(c, w, s))),
        (number(), number()).prop_map(move |(i, s)| fixed(Shape::Sigmoid(i, s))),
        sorted(4).prop_map(move |p| fixed(Shape::SigmoidDifference(p[0], 2.0, p[2], p[3]))),
        sorted(4).prop_map(move |p| fixed(Shape::SigmoidProduct(p[0], 2.0, -2.0, p[3]))),
        sorted(2).prop_map(move |p| fixed(Shape::SShape(p[0], p[1]))),
        sorted(2).prop_map(move |p| fixed(Shape::ZShape(p[0], p[1]))),
        sorted(4).prop_map(move |p| fixed(Shape::PiShape(p[0], p[1], p[2], p[3]))),
        (number(), 0.1f64..2.0).prop_map(move |(c, w)| fixed(Shape::Cosine(c, w))),
        (number(), 0.1f64..2.0).prop_map(move |(c, w)| fixed(Shape::Spike(c, w))),
        (number(), number()).prop_map(move |(i, e)| fixed(Shape::Concave(i, e))),
        (number(), any::<bool>())
            .prop_map(move |(start, rising)| fixed(Shape::Binary { start, rising })),
        sorted(2).prop_map(move |p| fixed(Shape::SemiEllipse(p[0], p[1]))),
        (number(), number()).prop_map(move |(a, b)| fixed(Shape::Arc(a, b))),
        number().prop_map(move |x| fixed(Shape::Singleton(x))),
        number().prop_map(move |k| fixed(Shape::Constant(k))),
        prop::collection::vec(number(), inputs + 1).prop_map(ShapeDef::Linear),
        (sorted(4), prop::collection::vec(0.0f64..=1.0, 4)).prop_map(|(x, y)| ShapeDef::Points(
            x.into_iter().zip(y).map(|(x, y)| [x, y]).collect()
        )),
    ]
}

fn terms(inputs: usize) -> impl Strategy<Value = Vec<TermDef>> {
    prop::collection::vec(
        (
            name(),
            shape(inputs),
            prop_oneof![4 => Just(1.0), 1 => 0.0f64..=1.0],
        )
            .prop_map(|(name, shape, height)| TermDef {
                name,
                shape,
                height,
            }),
        1..4,
    )
}

fn tnorm() -> impl Strategy<Value = TNorm> {
    prop::sample::select(vec![
        TNorm::Minimum,
        TNorm::Product,
        TNorm::BoundedDifference,
        TNorm::DrasticProduct,
        TNorm::EinsteinProduct,
        TNorm::HamacherProduct,
        TNorm::NilpotentMinimum,
    ])
}

fn snorm() -> impl Strategy<Value = SNorm> {
    prop::sample::select(vec![
        SNorm::Maximum,
        SNorm::ProbabilisticSum,
        SNorm::BoundedSum,
        SNorm::DrasticSum,
        SNorm::EinsteinSum,
        SNorm::HamacherSum,
        SNorm::NilpotentMaximum,
        SNorm::NormalizedSum,
        SNorm::UnboundedSum,
    ])
}

fn method() -> impl Strategy<Value = Method> {
    prop::sample::select(vec![
        Method::Centroid,
        Method::Bisector,
        Method::MeanOfMaximum,
        Method::SmallestOfMaximum,
        Method::LargestOfMaximum,
        Method::WeightedAverage,
        Method::WeightedSum,
    ])
}

fn hedges() -> impl Strategy<Value = Vec<Hedge>> {
    prop_oneof![
        4 => Just(vec![]),
        1 => prop::collection::vec(
            prop::sample::select(vec![
                Hedge::Not,
                Hedge::Very,
                Hedge::Somewhat,
                Hedge::Extremely,
                Hedge::Seldom,
                Hedge::Any,
            ]),
            1..3,
        ),
    ]
}

/// An antecedent over `inputs` (each with its term count), `depth` joins at most.
fn expr(inputs: Vec<usize>, depth: u32) -> BoxedStrategy<Expr> {
    let leaf = (0..inputs.len(), any::<prop::sample::Index>(), hedges()).prop_map({
        let inputs = inputs.clone();
        move |(input, t, hedges)| Expr::Is {
            input,
            term: t.index(inputs[input]),
            hedges,
        }
    });
    leaf.prop_recursive(depth, 8, 2, |inner| {
        prop_oneof![
            (inner.clone(), inner.clone()).prop_map(|(a, b)| Expr::And(Box::new(a), Box::new(b))),
            (inner.clone(), inner).prop_map(|(a, b)| Expr::Or(Box::new(a), Box::new(b))),
        ]
    })
    .boxed()
}

pub(crate) fn model() -> impl Strategy<Value = Model> {
    (1usize..=2, 1usize..=2)
        .prop_flat_map(|(n_in, n_out)| {
            (
                name(),
                prop::collection::vec((name(), sorted(2), any::<bool>(), terms(n_in)), n_in),
                prop::collection::vec(
                    (
                        name(),
                        sorted(2),
                        any::<bool>(),
                        snorm(),
                        method(),
                        prop::option::of(number()),
                        terms(n_in),
                    ),
                    n_out,
                ),
            )
        })
        .prop_flat_map(|(system, ins, outs)| {
            let inputs: Vec<InputDef> = ins
                .into_iter()
                .map(|(name, r, clamp, terms)| InputDef {
                    name,
                    range: (r[0], r[1]),
                    clamp,
                    terms,
                })
                .collect();
            let outputs: Vec<OutputDef> = outs
                .into_iter()
                .map(
                    |(name, r, clamp, aggregation, method, default, terms)| OutputDef {
                        name,
                        range: (r[0], r[1]),
                        clamp,
                        aggregation,
                        method,
                        default,
                        terms,
                    },
                )
                .collect();
            let in_terms: Vec<usize> = inputs.iter().map(|v| v.terms.len()).collect();
            let out_terms: Vec<usize> = outputs.iter().map(|v| v.terms.len()).collect();
            let conclusion = (
                0..out_terms.len(),
                any::<prop::sample::Index>(),
                hedges(),
                prop_oneof![5 => Just(false), 1 => Just(true)],
            )
                .prop_map(move |(output, t, hedges, complement)| ConclusionDef {
                    output,
                    term: t.index(out_terms[output]),
                    hedges,
                    complement,
                });
            let rule = (
                expr(in_terms, 2),
                prop::collection::vec(conclusion, 1..3),
                prop_oneof![4 => Just(1.0), 1 => 0.0f64..=1.0],
            )
                .prop_map(|(antecedent, conclusions, weight)| RuleDef {
                    antecedent,
                    conclusions,
                    weight,
                });
            let block = (
                name(),
                tnorm(),
                snorm(),
                tnorm(),
                prop::collection::vec(rule, 0..4),
            )
                .prop_map(|(name, and, or, implication, rules)| BlockDef {
                    name,
                    and,
                    or,
                    implication,
                    rules,
                });
            (
                Just((system, inputs, outputs)),
                prop::collection::vec(block, 1..3),
            )
        })
        .prop_map(|((name, inputs, outputs), blocks)| Model {
            name,
            inputs,
            outputs,
            blocks,
        })
        .prop_flat_map(|m| {
            (
                Just(m),
                prop::sample::select(vec![Plain::No, Plain::Fis, Plain::Fcl]),
            )
        })
        .prop_map(|(m, plain)| distinct(plain.apply(m)))
}

/// Most random models have something one of FIS and FCL cannot write: make two in three
/// plain enough for one of them (one block, clamped inputs, no defaults, heights 1, the
/// norms and shapes it has), so that every writer is exercised.
#[derive(Debug, Clone, Copy)]
enum Plain {
    No,
    Fis,
    Fcl,
}

impl Plain {
    fn apply(self, mut m: Model) -> Model {
        if let Self::No = self {
            return m;
        }
        m.blocks.truncate(1);
        for b in &mut m.blocks {
            b.and = TNorm::Minimum;
            b.or = SNorm::Maximum;
            b.implication = TNorm::Product;
            for r in &mut b.rules {
                for c in &mut r.conclusions {
                    c.hedges.clear();
                    c.complement &= matches!(self, Self::Fis);
                }
                let mut per_output = std::collections::HashSet::new();
                r.conclusions.retain(|c| per_output.insert(c.output));
                plain_hedges(&mut r.antecedent);
            }
        }
        let plain_term = |t: &mut TermDef, out: bool| {
            t.height = 1.0;
            let keep = match (&t.shape, self) {
                (
                    ShapeDef::Fixed(
                        Shape::Triangle(..)
                        | Shape::Trapezoid(..)
                        | Shape::Gaussian(..)
                        | Shape::Bell(..)
                        | Shape::Sigmoid(..),
                    ),
                    _,
                ) => true,
                (
                    ShapeDef::Fixed(
                        Shape::Gaussian2(..)
                        | Shape::SShape(..)
                        | Shape::ZShape(..)
                        | Shape::PiShape(..)
                        | Shape::SigmoidDifference(..)
                        | Shape::SigmoidProduct(..),
                    ),
                    Self::Fis,
                ) => true,
                (ShapeDef::Points(_) | ShapeDef::Fixed(Shape::Singleton(_)), Self::Fcl) => !out,
                _ => false,
            };
            if !keep {
                t.shape = ShapeDef::Fixed(Shape::Triangle(-1.0, 0.0, 1.0));
            }
        };
        for v in &mut m.inputs {
            v.clamp = true;
            v.terms.iter_mut().for_each(|t| plain_term(t, false));
        }
        for v in &mut m.outputs {
            v.clamp = false;
            v.default = None;
            v.method = Method::Centroid;
            v.aggregation = SNorm::Maximum;
            v.terms.iter_mut().for_each(|t| plain_term(t, true));
        }
        m
    }
}

/// Hedges FIS and FCL have: NOT alone.
fn plain_hedges(e: &mut Expr) {
    match e {
        Expr::Is { hedges, .. } => {
            if hedges.as_slice() != [Hedge::Not] {
                hedges.clear();
            }
        }
        Expr::And(a, b) | Expr::Or(a, b) => {
            plain_hedges(a);
            plain_hedges(b);
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 3000, ..ProptestConfig::default() })]

    /// A model each writer writes is read back by its reader as itself; what that reader
    /// accepted is then written by every format and read back the same.
    #[test]
    fn what_a_reader_accepts_reads_back_in_every_format(m in model()) {
        for format in Format::ALL {
            let Ok(text) = format.write(&m) else { continue };
            let read = format.parse("t", &text);
            prop_assert!(read.is_ok(), "{format:?} refuses what it wrote: {read:?}\n{text}");
            if let Ok(read) = read
                && let Err(e) = reads_back_everywhere(&read)
            {
                prop_assert!(false, "{format:?} wrote\n{text}\n{e}");
            }
        }
    }
}
