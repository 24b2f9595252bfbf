use super::*;
use crate::System;

const TIPPER: &str = "\
Engine: tipper
# a comment
InputVariable: service
  enabled: true
  range: 0.000 10.000
  lock-range: true
  term: poor Trapezoid 0.000 0.000 2.500 5.000
  term: good Triangle 2.500 5.000 7.500
  term: excellent Trapezoid 5.000 7.500 10.000 10.000
OutputVariable: tip
  enabled: true
  range: 0.000 30.000
  lock-range: false
  aggregation: Maximum
  defuzzifier: Centroid 100
  default: nan
  lock-previous: false
  term: cheap Triangle 0.000 5.000 10.000
  term: generous Triangle 20.000 25.000 30.000
RuleBlock: r
  enabled: true
  conjunction: Minimum
  disjunction: Maximum
  implication: Minimum
  activation: General
  rule: if service is poor then tip is cheap
  rule: if service is very excellent then tip is generous with 0.5
";

#[test]
fn reads_and_evaluates_a_small_system() {
    let s = System::new(parse("t.fll", TIPPER).unwrap()).unwrap();
    // service = 0: only `poor` fires at 1 → the whole `cheap` triangle, centroid 5.
    let y = s.evaluate(&[0.0])[0].unwrap();
    assert!((y - 5.0).abs() < 1e-12, "{y}");
    // service = 10: very excellent = 1, weight 0.5 → `generous` clipped at 0.5; symmetric,
    // centroid 25.
    let y = s.evaluate(&[10.0])[0].unwrap();
    assert!((y - 25.0).abs() < 1e-12, "{y}");
    // service = 5: nothing the rules use fires.
    assert_eq!(s.evaluate(&[5.0])[0], None);
}

#[test]
fn errors_name_line_column_and_what_was_expected() {
    let bad = TIPPER.replace(
        "term: good Triangle 2.500 5.000 7.500",
        "term: good Triangel 2.5 5 7.5",
    );
    let e = parse("t.fll", &bad).unwrap_err();
    assert_eq!((e.line, e.column), (8, 14));
    assert!(e.expected.starts_with("a term type"), "{e}");
    let bad = TIPPER.replace("if service is poor then", "if service is pooor then");
    let e = parse("t.fll", &bad).unwrap_err();
    assert_eq!(e.line, 26);
    assert_eq!(e.found, "`pooor`");
    assert!(e.to_string().starts_with("t.fll:26:"), "{e}");
    let bad = TIPPER.replace("range: 0.000 30.000", "range: 0.000 x");
    assert_eq!(parse("t.fll", &bad).unwrap_err().line, 12);
}

#[test]
fn malformed_text_never_panics() {
    let mut seed = 0x1234_5678u64;
    for _ in 0..2000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let bytes = TIPPER.as_bytes();
        let cut = (seed as usize) % bytes.len();
        let junk = [
            "(", ")", " and ", "term:", "is", "1e999", "-", "\n", "rule: if",
        ];
        let text = format!(
            "{}{}{}",
            String::from_utf8_lossy(&bytes[..cut]),
            junk[(seed >> 20) as usize % junk.len()],
            String::from_utf8_lossy(&bytes[cut..])
        );
        if let Ok(m) = parse("t.fll", &text)
            && let Ok(s) = System::new(m)
        {
            let _ = s.evaluate(&[3.0]);
        }
    }
}

#[test]
fn round_trip_gives_the_same_model_and_bits() {
    let m = parse("t.fll", TIPPER).unwrap();
    let text = write(&m).unwrap();
    let again = parse("w.fll", &text).unwrap();
    assert_eq!(m, again);
    let (a, b) = (System::new(m).unwrap(), System::new(again).unwrap());
    for i in 0..=100 {
        let x = f64::from(i) / 10.0;
        assert_eq!(
            a.evaluate(&[x])[0].map(f64::to_bits),
            b.evaluate(&[x])[0].map(f64::to_bits)
        );
    }
}

#[test]
fn a_term_name_twice_is_ambiguous() {
    let twice = TIPPER.replace("term: good Triangle", "term: poor Triangle");
    let e = parse("t.fll", &twice).unwrap_err();
    assert_eq!((e.line, e.column), (8, 9));
    assert_eq!(e.found, "`poor` again");
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep = TIPPER.replace(
        "if service is poor then",
        &format!(
            "if {}service is poor{} then",
            "( ".repeat(100_000),
            " )".repeat(100_000)
        ),
    );
    let e = parse("t.fll", &deep).unwrap_err();
    assert_eq!(e.expected, "at most 32 nested parentheses");
}

#[test]
fn very_long_rules_are_refused() {
    let long = TIPPER.replace(
        "if service is poor then",
        &format!(
            "if service is poor{} then",
            " and service is poor".repeat(100_000)
        ),
    );
    let e = parse("t.fll", &long).unwrap_err();
    assert_eq!(e.expected, "at most 256 `and`/`or` in a rule");
}

#[test]
fn long_chains_need_only_a_short_stack() {
    // 100 propositions joined by `and`: a left-deep tree, a postfix program of depth 2.
    let long = TIPPER.replace(
        "if service is poor then",
        &format!(
            "if service is poor{} then",
            " and service is poor".repeat(99)
        ),
    );
    let s = System::new(parse("t.fll", &long).unwrap()).unwrap();
    let y = s.evaluate(&[0.0])[0].unwrap();
    assert!((y - 5.0).abs() < 1e-12, "{y}");
}

/// fuzzylite spells a Binary term's direction `inf`/`-inf` and "no default" `nan`: the only
/// words read as numbers, and only there.
#[test]
fn the_words_fuzzylite_writes_are_read_where_it_writes_them() {
    let text = TIPPER
        .replace(
            "term: cheap Triangle 0.000 5.000 10.000",
            "term: cheap Binary 5 -inf",
        )
        .replace(
            "term: generous Triangle 20.000 25.000 30.000",
            "term: generous Binary 20 inf",
        );
    let m = parse("t.fll", &text).unwrap();
    let shapes: Vec<_> = m.outputs[0].terms.iter().map(|t| t.shape.clone()).collect();
    assert_eq!(
        shapes,
        [
            ShapeDef::Fixed(Shape::Binary {
                start: 5.0,
                rising: false
            }),
            ShapeDef::Fixed(Shape::Binary {
                start: 20.0,
                rising: true
            }),
        ]
    );
    assert_eq!(m.outputs[0].default, None);
    assert_eq!(parse("t.fll", &write(&m).unwrap()).unwrap(), m);
    let e = parse("t.fll", &text.replace("Binary 5 -inf", "Binary -inf 5")).unwrap_err();
    assert_eq!(e.found, "`-inf`", "{e}");
    let e = parse("t.fll", &text.replace("default: nan", "default: inf")).unwrap_err();
    assert_eq!(e.expected, "a number or `nan`", "{e}");
}
