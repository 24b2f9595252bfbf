//! A rule base of your own, built with the crate's public constructors: membership terms
//! (`Term::triangle`, `Term::trapezoid`), variables on their universes (`Variable::new`),
//! rules with optional antecedents and weights (`Rule::new(..).with_weight(..)`) in a
//! `RuleList`, and the system (`MamdaniN::new`, which checks every index and weight).
//!
//! The rules schedule a gain change from the normalised error `e ∈ [0, 1]` and approach
//! velocity `v ∈ [−1, 1]` as a control engineer might write them for a table with stiction:
//! when the table is stuck away from the target, raise the gain, the more the larger the
//! error; while it approaches quickly, leave the gain low and let the motion finish.
//!
//! Run: `cargo run -p twinworm-fuzzy --example custom_rules`

use twinworm_fuzzy::{And, Config, MamdaniN, Rule, RuleList, Term, TermIndex, Variable};

/// Term indices of the three variables, for readable rules.
const SMALL: TermIndex = 0;
const MEDIUM: TermIndex = 1;
const LARGE: TermIndex = 2;
const RECEDING: TermIndex = 0;
const STILL: TermIndex = 1;
const APPROACHING: TermIndex = 2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let tri = Term::<f64>::triangle;
    let trap = Term::<f64>::trapezoid;
    // Error small/medium/large on [0, 1]: a flat top for "large" from e = 0.7 on.
    let error = Variable::new(
        0.0,
        1.0,
        [
            tri(0.0, 0.0, 0.4)?,
            tri(0.1, 0.4, 0.7)?,
            trap(0.4, 0.7, 1.0, 1.0)?,
        ],
    )?;
    // Velocity receding/still/approaching on [−1, 1], "still" narrow around 0.
    let velocity = Variable::new(
        -1.0,
        1.0,
        [
            trap(-1.0, -1.0, -0.3, 0.0)?,
            tri(-0.3, 0.0, 0.3)?,
            trap(0.0, 0.3, 1.0, 1.0)?,
        ],
    )?;
    // Gain change small/medium/large on [0, 1].
    let gain = Variable::new(
        0.0,
        1.0,
        [
            tri(0.0, 0.0, 0.5)?,
            tri(0.0, 0.5, 1.0)?,
            tri(0.5, 1.0, 1.0)?,
        ],
    )?;
    let rules = RuleList::new([
        // Stuck: the larger the error, the larger the gain change.
        Rule::new([Some(LARGE), Some(STILL)], LARGE),
        Rule::new([Some(MEDIUM), Some(STILL)], MEDIUM),
        // Near the target the gain needs only a nudge; half weight keeps it gentle.
        Rule::new([Some(SMALL), Some(STILL)], SMALL).with_weight(0.5),
        // Approaching (any error): small change, the motion will finish on its own.
        Rule::new([None, Some(APPROACHING)], SMALL),
        // Moving away from the target: the gain is too low, raise it.
        Rule::new([None, Some(RECEDING)], LARGE),
    ]);
    // The product AND, and "no rule fired" reported as "no adjustment" (0).
    let config = Config {
        and: And::Product,
        fallback: Some(0.0),
        ..Config::default()
    };
    let system = MamdaniN::new([error, velocity], gain, rules, config)?;

    println!("    e      v    δKp   rule strengths");
    let at = |e: f64, v: f64| {
        let trace = system.trace([e, v]);
        let y = trace.output.unwrap_or(f64::NAN);
        println!("{e:5.2}  {v:5.2}  {y:.3}  {:.2?}", trace.strengths);
        y
    };
    let stuck = [at(0.1, 0.0), at(0.4, 0.0), at(0.9, 0.0)];
    let approaching = at(0.9, 0.8);
    let receding = at(0.1, -0.8);

    // What the rules promise: stuck, the gain change grows with the error; approaching
    // fast it stays small even far from the target; receding it is large even near it.
    assert!(stuck[0] < stuck[1] && stuck[1] < stuck[2], "{stuck:?}");
    assert!(
        approaching < 0.3 && receding > 0.7,
        "{approaching} {receding}"
    );
    // A rule that names a term the variable lacks is refused when the system is built.
    let bad = RuleList::new([Rule::new([Some(3), None], SMALL)]);
    assert!(MamdaniN::new([error, velocity], gain, bad, config).is_err());
    println!("the gain change grows with a stuck error; the builder refused a rule on term 3");
    Ok(())
}
