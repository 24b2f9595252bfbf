//! Files that are not systems, names that do not read back, and the bounds on a system's
//! size: each refused by every reader, at its position, within a second.

use std::time::Instant;

use super::*;
use crate::{System, fcl, fll, matlab};

const FLL: &str = "\
Engine: e
InputVariable: x
  range: 0 1
  term: low Triangle 0 0 1
  term: high Triangle 0 1 1
OutputVariable: y
  range: 0 1
  term: small Triangle 0 0 1
  term: large Triangle 0 1 1
RuleBlock: r
  rule: if x is low then y is small
  rule: if x is high then y is large
";

const FIS: &str = "\
[System]
Name='e'
[Input1]
Name='x'
Range=[0 1]
MF1='low':'trimf',[0 0 1]
MF2='high':'trimf',[0 1 1]
[Output1]
Name='y'
Range=[0 1]
MF1='small':'trimf',[0 0 1]
MF2='large':'trimf',[0 1 1]
[Rules]
1, 1 (1) : 1
2, 2 (1) : 1
";

const FCL: &str = "\
FUNCTION_BLOCK e
VAR_INPUT x : REAL; END_VAR
VAR_OUTPUT y : REAL; END_VAR
FUZZIFY x
  TERM low := trian 0 0 1;
  TERM high := trian 0 1 1;
  RANGE := (0 .. 1);
END_FUZZIFY
DEFUZZIFY y
  TERM small := trian 0 0 1;
  TERM large := trian 0 1 1;
  RANGE := (0 .. 1);
END_DEFUZZIFY
RULEBLOCK r
  RULE 1 : IF x IS low THEN y IS small;
  RULE 2 : IF x IS high THEN y IS large;
END_RULEBLOCK
END_FUNCTION_BLOCK
";

#[test]
fn the_three_examples_are_systems() {
    for m in [
        fll::parse("t.fll", FLL),
        matlab::parse("t.fis", FIS),
        fcl::parse("t.fcl", FCL),
    ] {
        let s = System::new(m.unwrap()).unwrap();
        assert!(s.evaluate(&[0.0])[0].is_some());
    }
}

#[test]
fn a_file_with_no_variables_is_no_system() {
    for text in [
        "",
        "# only a comment\n",
        "\r\r\r",
        "\r\n\r\n",
        "Engine: e\n",
    ] {
        let e = fll::parse("t.fll", text).unwrap_err();
        assert!(e.expected.contains("`InputVariable:`"), "{text:?}: {e}");
        assert_eq!(e.found, "0 inputs and 0 outputs", "{text:?}: {e}");
    }
    let e = fll::parse("t.fll", &FLL[..FLL.find("OutputVariable").unwrap()]).unwrap_err();
    assert_eq!(e.found, "1 inputs and 0 outputs", "{e}");
    let e = matlab::parse("t.fis", "[System]\nName='e'\n").unwrap_err();
    assert!(e.expected.contains("[Input1]"), "{e}");
    let e = fcl::parse("t.fcl", "FUNCTION_BLOCK e\nEND_FUNCTION_BLOCK\n").unwrap_err();
    assert!(e.expected.contains("FUZZIFY"), "{e}");
}

#[test]
fn a_second_variable_or_term_of_one_name_is_refused_where_it_stands() {
    let e = matlab::parse("t.fis", &FIS.replace("Name='y'", "Name='x'")).unwrap_err();
    assert_eq!((e.line, e.found.as_str()), (9, "`x` again"), "{e}");
    let e = matlab::parse("t.fis", &FIS.replace("'high':'trimf'", "'low':'trimf'")).unwrap_err();
    assert_eq!((e.line, e.found.as_str()), (7, "`low` again"), "{e}");
    // MF1 given twice replaces the first one: no second name.
    let twice = FIS.replace("MF2='high'", "MF1='low':'trimf',[0 0 1]\nMF2='high'");
    assert!(matlab::parse("t.fis", &twice).is_ok());
    let e = fll::parse(
        "t.fll",
        &FLL.replace("OutputVariable: y", "OutputVariable: x"),
    )
    .unwrap_err();
    assert_eq!((e.line, e.found.as_str()), (6, "`x` again"), "{e}");
    let e = fll::parse("t.fll", &FLL.replace("term: high", "term: low")).unwrap_err();
    assert_eq!((e.line, e.found.as_str()), (5, "`low` again"), "{e}");
    let e = fcl::parse("t.fcl", &FCL.replace("VAR_OUTPUT y", "VAR_OUTPUT x")).unwrap_err();
    assert_eq!(e.line, 3, "{e}");
    let e = fcl::parse("t.fcl", &FCL.replace("TERM high", "TERM low")).unwrap_err();
    assert_eq!((e.line, e.found.as_str()), (6, "`low`"), "{e}");
    let twice = FCL.replace(
        "END_FUZZIFY\n",
        "END_FUZZIFY\nFUZZIFY x TERM a := trian 0 0 1; END_FUZZIFY\n",
    );
    let e = fcl::parse("t.fcl", &twice).unwrap_err();
    assert!(e.expected.contains("not fuzzified before"), "{e}");
}

#[test]
fn a_name_that_would_not_read_back_is_refused_by_every_reader() {
    for bad in [
        "tempé",
        "my_input2 x",
        "2x",
        "very",
        "AND",
        "Is",
        "end_var",
        "x-y",
        "x.y",
    ] {
        let fis = FIS.replace("Name='x'", &format!("Name='{bad}'"));
        let fll = FLL
            .replace("InputVariable: x", &format!("InputVariable: {bad}"))
            .replace("if x is", &format!("if {bad} is"));
        let fcl = FCL
            .replace("VAR_INPUT x", &format!("VAR_INPUT {bad}"))
            .replace("FUZZIFY x", &format!("FUZZIFY {bad}"))
            .replace("IF x IS", &format!("IF {bad} IS"));
        assert!(matlab::parse("t.fis", &fis).is_err(), "{bad}");
        assert!(fll::parse("t.fll", &fll).is_err(), "{bad}");
        assert!(fcl::parse("t.fcl", &fcl).is_err(), "{bad}");
        assert!(!is_name(bad), "{bad}");
    }
    let e = fll::parse("t.fll", &FLL.replace("term: low", "term: bås")).unwrap_err();
    assert_eq!((e.line, e.expected.as_str()), (4, NAME), "{e}");
    // A model built in a program is checked by System::new and by every writer.
    let mut m = fll::parse("t.fll", FLL).unwrap();
    m.inputs[0].terms[0].name = "bås".into();
    let e = System::new(m.clone()).unwrap_err().to_string();
    assert!(e.contains("term `bås`"), "{e}");
    for write in [fll::write, matlab::write, fcl::write] {
        assert!(write(&m).unwrap_err().contains("term `bås`"));
    }
    for good in ["x", "_x", "X2", "service_quality", "ifx", "nan"] {
        assert!(is_name(good), "{good}");
    }
}

/// A variable's terms, `n` of them, as FLL lines (what `save()` writes for such a system).
fn fll_terms(n: usize) -> String {
    let mut text = String::from("Engine: big\nInputVariable: x\n  range: 0 1\n");
    for k in 0..n {
        text.push_str(&format!("  term: t{k} Triangle 0.0 0.5 1.0\n"));
    }
    text.push_str("OutputVariable: y\n  range: 0 1\n  term: a Triangle 0 0.5 1\n");
    text.push_str("RuleBlock: r\n  rule: if x is t0 then y is a\n");
    text
}

#[test]
fn a_million_terms_are_refused_at_the_first_past_the_bound_in_linear_time() {
    let text = fll_terms(1_000_000);
    let t = Instant::now();
    let e = fll::parse("big.fll", &text).unwrap_err();
    assert!(t.elapsed().as_secs_f64() < 2.0, "{:?}", t.elapsed());
    assert_eq!(e.line, 4 + MAX_TERMS, "{e}");
    assert!(e.expected.contains("at most 4096 terms"), "{e}");
    // At the bound: read, in linear time (each term looked up by name once).
    let text = fll_terms(MAX_TERMS);
    let t = Instant::now();
    let s = System::new(fll::parse("big.fll", &text).unwrap()).unwrap();
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
    assert_eq!(s.model().inputs[0].terms.len(), MAX_TERMS);
    let mut fis = String::from("[System]\nName='big'\n[Input1]\nName='x'\nRange=[0 1]\n");
    for k in 0..=MAX_TERMS {
        fis.push_str(&format!("MF{}='t{k}':'trimf',[0 0.5 1]\n", k + 1));
    }
    let e = matlab::parse("big.fis", &fis).unwrap_err();
    assert!(e.expected.contains("at most 4096 terms"), "{e}");
}

#[test]
fn rules_and_points_past_their_bounds_are_refused() {
    let mut fll = FLL.to_string();
    for _ in 0..MAX_RULES {
        fll.push_str("  rule: if x is low then y is small\n");
    }
    let t = Instant::now();
    let e = fll::parse("t.fll", &fll).unwrap_err();
    assert!(e.expected.contains("at most 65536 rules"), "{e}");
    assert_eq!(e.line, 12 + MAX_RULES - 1, "{e}");
    let mut fis = FIS.to_string();
    for _ in 0..MAX_RULES {
        fis.push_str("1, 1 (1) : 1\n");
    }
    let e = matlab::parse("t.fis", &fis).unwrap_err();
    assert!(e.expected.contains("at most 65536 rules"), "{e}");
    let rule = "  RULE 1 : IF x IS low THEN y IS small;\n";
    let fcl = FCL.replace(rule, &rule.repeat(MAX_RULES + 1));
    let e = fcl::parse("t.fcl", &fcl).unwrap_err();
    assert!(e.expected.contains("at most 65536 rules"), "{e}");
    let points: String = (0..=MAX_POINTS).map(|k| format!(" {k} 0.5")).collect();
    let fll = FLL.replace(
        "term: large Triangle 0 1 1",
        &format!("term: large Discrete{points}"),
    );
    let e = fll::parse("t.fll", &fll).unwrap_err();
    assert!(e.expected.contains("at most 65536 points"), "{e}");
    let points: String = (0..=MAX_POINTS).map(|k| format!(" ({k}, 0.5)")).collect();
    let fcl = FCL.replace(
        "TERM large := trian 0 1 1",
        &format!("TERM large :={points}"),
    );
    let e = fcl::parse("t.fcl", &fcl).unwrap_err();
    assert!(e.expected.contains("at most 65536 points"), "{e}");
    assert!(t.elapsed().as_secs_f64() < 5.0, "{:?}", t.elapsed());
}

#[test]
fn a_point_list_at_the_bound_evaluates_within_a_second() {
    let points: String = (0..MAX_POINTS)
        .map(|k| format!(" {} {}", k as f64 / (MAX_POINTS - 1) as f64, k % 2))
        .collect();
    let fll = FLL.replace(
        "term: large Triangle 0 1 1",
        &format!("term: large Discrete{points}"),
    );
    let s = System::new(fll::parse("t.fll", &fll).unwrap()).unwrap();
    let t = Instant::now();
    let y = s.evaluate(&[0.75])[0].unwrap();
    assert!(t.elapsed().as_secs_f64() < 1.0, "{:?}", t.elapsed());
    assert!((0.0..=1.0).contains(&y), "{y}");
}

#[test]
fn a_system_too_costly_to_evaluate_is_refused_naming_the_bound() {
    // 600 rules under a bounded sum, each its own implied set: about 4.4e7 steps.
    let mut fll = FLL.replace(
        "  range: 0 1\n  term: small",
        "  range: 0 1\n  aggregation: BoundedSum\n  term: small",
    );
    for _ in 0..600 {
        fll.push_str("  rule: if x is low then y is small\n");
    }
    let e = System::new(fll::parse("t.fll", &fll).unwrap())
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("output `y`: one evaluation may take"), "{e}");
    assert!(e.contains("more than the bound of 16777216"), "{e}");
    // The same rules under maximum aggregation are two implied sets: cheap.
    let max = fll.replace("aggregation: BoundedSum", "aggregation: Maximum");
    assert!(System::new(fll::parse("t.fll", &max).unwrap()).is_ok());
}

/// Found by the fuzz target: an FLL variable without `range:` was read with a NaN range,
/// which the `.fis` writer wrote as `NaN` and its reader refused.
#[test]
fn a_variable_without_a_range_is_refused_where_it_starts() {
    let e = fll::parse(
        "t.fll",
        &FLL.replace("  range: 0 1\n  term: small", "  term: small"),
    )
    .unwrap_err();
    assert_eq!((e.line, e.expected.as_str()), (6, "`range:` in `y`"), "{e}");
}

/// Found by the fuzz target: a Takagi–Sugeno output of no term read from `.fis` was written
/// to `.fcl` as `METHOD : COGS`, which reads back as a centroid. An output with no term has
/// no value: every reader refuses it.
#[test]
fn an_output_without_terms_is_refused() {
    let fll = FLL.replace(
        "  term: small Triangle 0 0 1\n  term: large Triangle 0 1 1\n",
        "",
    );
    let e = fll::parse("t.fll", &fll).unwrap_err();
    assert_eq!(e.line, 6, "{e}");
    assert!(e.expected.contains("an output with no term"), "{e}");
    let fis = FIS.replace(
        "MF1='small':'trimf',[0 0 1]\nMF2='large':'trimf',[0 1 1]\n",
        "",
    );
    let fis = &fis[..fis.find("[Rules]").unwrap()];
    let e = matlab::parse("t.fis", fis).unwrap_err();
    assert!(e.expected.contains("MF1= in [Output1]"), "{e}");
    let fcl = FCL.replace(
        "  TERM small := trian 0 0 1;\n  TERM large := trian 0 1 1;\n",
        "",
    );
    let fcl = fcl.replace(
        "  RULE 1 : IF x IS low THEN y IS small;\n  RULE 2 : IF x IS high THEN y IS large;\n",
        "",
    );
    let e = fcl::parse("t.fcl", &fcl).unwrap_err();
    assert!(e.expected.contains("a TERM in `y`"), "{e}");
}

/// Found by the fuzz target: a `.fis` Sugeno output with a `trapmf` term was read, and its
/// `.fcl` (`METHOD : COGS` over a trapezoid) read back as a centroid. An output's method and
/// its terms must agree in every format.
#[test]
fn an_output_whose_method_and_terms_disagree_is_refused() {
    let fis = FIS.replace("Name='e'", "Name='e'\nType='sugeno'");
    let e = matlab::parse("t.fis", &fis).unwrap_err();
    assert_eq!(
        (e.line, e.expected.as_str()),
        (12, "constant or linear (the terms of a Sugeno output)"),
        "{e}"
    );
    let fll = FLL.replace(
        "  range: 0 1\n  term: small",
        "  range: 0 1\n  defuzzifier: WeightedAverage\n  term: small",
    );
    let e = fll::parse("t.fll", &fll).unwrap_err();
    assert!(e.found.contains("needs constant or linear terms"), "{e}");
}
