//! The crate's fixed-size systems as [`Model`]s, so that they can be written to files and
//! turned into code (`twinworm fuzzy convert|codegen --paper`).

use twinworm_fuzzy::fis::{Method, SNorm, Shape, TNorm};
use twinworm_fuzzy::{And, Defuzzifier, Mamdani2, Term, Variable};

use crate::model::{
    BlockDef, ConclusionDef, Expr, InputDef, Model, OutputDef, RuleDef, ShapeDef, TermDef,
};

fn terms<const N: usize>(v: &Variable<f64, N>, names: &[&str]) -> Vec<TermDef> {
    v.terms()
        .iter()
        .enumerate()
        .map(|(k, t): (usize, &Term<f64>)| {
            let [a, b, c, d] = t.vertices();
            TermDef {
                name: names
                    .get(k)
                    .map_or_else(|| format!("t{k}"), |s| (*s).to_string()),
                shape: ShapeDef::Fixed(if b == c {
                    Shape::Triangle(a, b, d)
                } else {
                    Shape::Trapezoid(a, b, c, d)
                }),
                height: 1.0,
            }
        })
        .collect()
}

/// A two-input system as a model (inputs `a`, `b`, output `y` unless names are given; terms
/// named by `term_names`, per variable). `None` for options the general engine has no
/// counterpart of (the sampled centroid, a fallback value is kept as the default).
pub fn mamdani2<const NA: usize, const NB: usize, const M: usize>(
    name: &str,
    sys: &Mamdani2<f64, NA, NB, M>,
    var_names: [&str; 3],
    term_names: [&[&str]; 3],
) -> Option<Model> {
    let c = sys.config();
    let method = match c.defuzzifier {
        Defuzzifier::Centroid => Method::Centroid,
        _ => return None,
    };
    let and = match c.and {
        And::Min => TNorm::Minimum,
        And::Product => TNorm::Product,
    };
    let (a, b, y) = (sys.input_a(), sys.input_b(), sys.output());
    let mut rules = vec![];
    let table = sys.rules();
    for (i, row) in table.consequents().iter().enumerate() {
        for (j, cell) in row.iter().enumerate() {
            let Some(t) = *cell else { continue };
            let weight = table.weights().map_or(1.0, |w| w[i][j]);
            rules.push(RuleDef {
                antecedent: Expr::And(
                    Box::new(Expr::Is {
                        input: 0,
                        term: i,
                        hedges: vec![],
                    }),
                    Box::new(Expr::Is {
                        input: 1,
                        term: j,
                        hedges: vec![],
                    }),
                ),
                conclusions: vec![ConclusionDef {
                    output: 0,
                    term: usize::from(t),
                    hedges: vec![],
                    complement: false,
                }],
                weight,
            });
        }
    }
    Some(Model {
        name: name.to_string(),
        inputs: vec![
            InputDef {
                name: var_names[0].into(),
                range: (a.lo(), a.hi()),
                clamp: true,
                terms: terms(a, term_names[0]),
            },
            InputDef {
                name: var_names[1].into(),
                range: (b.lo(), b.hi()),
                clamp: true,
                terms: terms(b, term_names[1]),
            },
        ],
        outputs: vec![OutputDef {
            name: var_names[2].into(),
            range: (y.lo(), y.hi()),
            clamp: false,
            aggregation: SNorm::Maximum,
            method,
            default: c.fallback,
            terms: terms(y, term_names[2]),
        }],
        blocks: vec![BlockDef {
            name: String::new(),
            and,
            or: SNorm::Maximum,
            implication: TNorm::Minimum,
            rules,
        }],
    })
}

/// The paper's two-input system (`error`, `velocity` → `dkp`) as a model.
pub fn paper_two_input() -> Model {
    let sys = twinworm_fuzzy::paper::two_input::<f64>();
    // The paper's system is min/max/centroid with no fallback: always representable.
    mamdani2(
        "paper_two_input",
        sys.system(),
        ["error", "velocity", "dkp"],
        [
            &["small", "medium", "large"],
            &["NL", "NM", "S", "PM", "PL"],
            &["small", "medium", "large"],
        ],
    )
    .unwrap_or_else(|| Model {
        name: String::new(),
        inputs: vec![],
        outputs: vec![],
        blocks: vec![],
    })
}

fn fixed_terms<const N: usize>(terms: &[TermDef]) -> Option<[Term<f64>; N]> {
    let v: Vec<Term<f64>> = terms
        .iter()
        .map(|t| match (&t.shape, t.height) {
            (ShapeDef::Fixed(Shape::Triangle(a, b, c)), 1.0) => Term::triangle(*a, *b, *c).ok(),
            (ShapeDef::Fixed(Shape::Trapezoid(a, b, c, d)), 1.0) => {
                Term::trapezoid(*a, *b, *c, *d).ok()
            }
            _ => None,
        })
        .collect::<Option<_>>()?;
    v.try_into().ok()
}

/// The crate's fixed two-input system for `model`, when it is one: two clamped inputs with
/// `NA`, `NB` triangles/trapezoids, one output with `M`, one block of `a is i AND b is j`
/// rules (at most one per pair) with minimum (or product) AND, minimum implication, maximum
/// aggregation and the centroid. That system runs the fast, allocation-free path of
/// [`Mamdani2`]; its results agree with the general engine's to rounding.
pub fn to_mamdani2<const NA: usize, const NB: usize, const M: usize>(
    model: &Model,
) -> Option<Mamdani2<f64, NA, NB, M>> {
    let ([a, b], [y], [block]) = (
        model.inputs.as_slice(),
        model.outputs.as_slice(),
        model.blocks.as_slice(),
    ) else {
        return None;
    };
    let fits = a.clamp
        && b.clamp
        && !y.clamp
        && y.method == Method::Centroid
        && y.aggregation == SNorm::Maximum
        && block.implication == TNorm::Minimum;
    if !fits {
        return None;
    }
    let and = match block.and {
        TNorm::Minimum => And::Min,
        TNorm::Product => And::Product,
        _ => return None,
    };
    let mut table = [[None; NB]; NA];
    let mut weights = [[1.0; NB]; NA];
    for r in &block.rules {
        let Expr::And(p, q) = &r.antecedent else {
            return None;
        };
        let (
            Expr::Is {
                input: 0,
                term: i,
                hedges: h0,
            },
            Expr::Is {
                input: 1,
                term: j,
                hedges: h1,
            },
        ) = (p.as_ref(), q.as_ref())
        else {
            return None;
        };
        let [c] = r.conclusions.as_slice() else {
            return None;
        };
        if !h0.is_empty() || !h1.is_empty() || !c.hedges.is_empty() || c.complement || c.output != 0
        {
            return None;
        }
        let cell = table.get_mut(*i)?.get_mut(*j)?;
        if cell.is_some() {
            return None;
        }
        *cell = Some(twinworm_fuzzy::TermIndex::try_from(c.term).ok()?);
        weights[*i][*j] = r.weight;
    }
    let weighted = block.rules.iter().any(|r| r.weight != 1.0);
    let mut rules = twinworm_fuzzy::RuleTable2::new(table);
    if weighted {
        rules = rules.with_weights(weights);
    }
    let va = Variable::new(a.range.0, a.range.1, fixed_terms::<NA>(&a.terms)?).ok()?;
    let vb = Variable::new(b.range.0, b.range.1, fixed_terms::<NB>(&b.terms)?).ok()?;
    let vy = Variable::new(y.range.0, y.range.1, fixed_terms::<M>(&y.terms)?).ok()?;
    let config = twinworm_fuzzy::Config {
        and,
        defuzzifier: Defuzzifier::Centroid,
        fallback: y.default,
    };
    Mamdani2::new(va, vb, vy, rules, config).ok()
}
