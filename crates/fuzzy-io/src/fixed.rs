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
