use super::*;
use crate::System;

const TIP: &str = "\
(* a tipper in IEC 61131-7 FCL *)
FUNCTION_BLOCK tipper

VAR_INPUT
    service : REAL;
    food : REAL;
END_VAR

VAR_OUTPUT
    tip : REAL;
END_VAR

FUZZIFY service
    TERM poor := (0, 1) (4, 0);
    TERM good := (1, 0) (4, 1) (6, 1) (9, 0);
    TERM excellent := (6, 0) (9, 1);
END_FUZZIFY

FUZZIFY food
    TERM rancid := (0, 1) (1, 1) (3, 0);
    TERM delicious := trape 7 9 10 10;  // jFuzzyLogic function
    RANGE := (0 .. 10);
END_FUZZIFY

DEFUZZIFY tip
    TERM cheap := (0, 0) (5, 1) (10, 0);
    TERM average := (10, 0) (15, 1) (20, 0);
    TERM generous := (20, 0) (25, 1) (30, 0);
    METHOD : COG;
    DEFAULT := 0;
    RANGE := (0 .. 30);
END_DEFUZZIFY

RULEBLOCK No1
    AND : MIN;
    ACT : MIN;
    ACCU : MAX;
    RULE 1 : IF service IS poor OR food IS rancid THEN tip IS cheap;
    RULE 2 : IF service IS good THEN tip IS average;
    RULE 3 : IF service IS excellent AND food IS NOT rancid THEN tip IS generous WITH 0.5;
END_RULEBLOCK

END_FUNCTION_BLOCK
";

#[test]
fn tipper_by_hand() {
    let s = System::new(parse("t.fcl", TIP).unwrap()).unwrap();
    assert_eq!(s.model().inputs[0].range, (0.0, 9.0));
    // service 5, food 5: poor 0, rancid 0 → rule 1 at 0; good 1 → `average` whole
    // (symmetric, centroid 15); excellent 0. Result 15.
    let y = s.evaluate(&[5.0, 5.0])[0].unwrap();
    assert!((y - 15.0).abs() < 1e-12, "{y}");
    // service 9, food 10: excellent 1, NOT rancid 1, weight 0.5 → generous clipped at 0.5,
    // symmetric about 25.
    let y = s.evaluate(&[9.0, 10.0])[0].unwrap();
    assert!((y - 25.0).abs() < 1e-12, "{y}");
    // service 2, food 5: poor 0.5 (rule 1 → cheap at 0.5), good 1/3 (average at 1/3).
    // A symmetric triangle of half-width w clipped at h has area h·w·(2 − h), centroid at
    // its peak: cheap 0.5·5·1.5 = 3.75 at 5, average (1/3)·5·(5/3) = 25/9 at 15.
    let a = 25.0 / 9.0;
    let want = (3.75 * 5.0 + a * 15.0) / (3.75 + a);
    let y = s.evaluate(&[2.0, 5.0])[0].unwrap();
    assert!((y - want).abs() < 1e-12, "{y} vs {want}");
    assert_eq!(s.model().outputs[0].default, Some(0.0));
}

#[test]
fn singletons_are_a_weighted_average() {
    let text = "FUNCTION_BLOCK s VAR_INPUT x : REAL; END_VAR VAR_OUTPUT y : REAL; END_VAR \
        FUZZIFY x TERM lo := (0, 1) (1, 0); TERM hi := (0, 0) (1, 1); END_FUZZIFY \
        DEFUZZIFY y TERM a := 10; TERM b := 20; METHOD : COGS; DEFAULT := NC; END_DEFUZZIFY \
        RULEBLOCK r AND : MIN; RULE 1 : IF x IS lo THEN y IS a; RULE 2 : IF x IS hi THEN y IS b; \
        END_RULEBLOCK END_FUNCTION_BLOCK";
    let s = System::new(parse("s.fcl", text).unwrap()).unwrap();
    // x = 0.25: 0.75·10 + 0.25·20 = 12.5.
    assert_eq!(s.evaluate(&[0.25])[0], Some(12.5));
}

#[test]
fn errors_point_at_the_text() {
    let e = parse(
        "t.fcl",
        &TIP.replace("TERM poor := (0, 1) (4, 0);", "TERM poor := (0, 1) (4 0);"),
    )
    .unwrap_err();
    assert_eq!((e.line, e.column, e.expected.as_str()), (14, 28, "`,`"));
    let e = parse(
        "t.fcl",
        &TIP.replace("THEN tip IS average;", "THEN tip IS averge;"),
    )
    .unwrap_err();
    assert_eq!(e.line, 39);
    assert_eq!(e.found, "`averge`");
    let e = parse("t.fcl", "FUNCTION_BLOCK x\n  (* open").unwrap_err();
    assert_eq!((e.line, e.column), (2, 3));
    assert_eq!(e.expected, "the end of the comment");
}

#[test]
fn round_trip_gives_the_same_model_and_bits() {
    let m = parse("t.fcl", TIP).unwrap();
    let text = write(&m).unwrap();
    let again = parse("w.fcl", &text).unwrap();
    assert_eq!(m, again);
    let (a, b) = (System::new(m).unwrap(), System::new(again).unwrap());
    for i in 0..=30 {
        for j in 0..=10 {
            let x = [f64::from(i) * 0.3, f64::from(j)];
            assert_eq!(
                a.evaluate(&x)[0].map(f64::to_bits),
                b.evaluate(&x)[0].map(f64::to_bits)
            );
        }
    }
}

#[test]
fn malformed_text_never_panics() {
    let mut seed = 0x51ed_270bu64;
    for _ in 0..2000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let cut = (seed as usize) % TIP.len();
        let junk = ["(", ")", ";", ":=", "..", "(*", "NOT", "1e999", "END_VAR"];
        let mut text = TIP.as_bytes()[..cut].to_vec();
        text.extend_from_slice(junk[(seed >> 20) as usize % junk.len()].as_bytes());
        text.extend_from_slice(&TIP.as_bytes()[cut..]);
        if let Ok(m) = parse("t.fcl", &String::from_utf8_lossy(&text))
            && let Ok(s) = System::new(m)
        {
            let _ = s.evaluate(&[1.0, 2.0]);
        }
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep = TIP.replace(
        "IF service IS good THEN",
        &format!(
            "IF {}service IS good{} THEN",
            "(".repeat(100_000),
            ")".repeat(100_000)
        ),
    );
    let e = parse("t.fcl", &deep).unwrap_err();
    assert_eq!(e.expected, "at most 32 nested parentheses");
}
