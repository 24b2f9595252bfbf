use super::*;
use crate::System;

/// A two-input Mamdani system in the old spelling (comments, a stray fourth `trimf`
/// parameter, a foot outside `Range`, NOT, a don't-care and an OR rule).
const OLD: &str = "\
% tipper-like, old spelling
[System]
Name='tip'
Type='mamdani'
Version=2.0
NumInputs=2
NumOutputs=1
NumRules=3
AndMethod='min'
OrMethod='max'
ImpMethod='min'
AggMethod='max'
DefuzzMethod='centroid'

[Input1]
Name='service'
Range=[0 10]
NumMFs=2
MF1='poor':'trimf',[-10 0 10 0]   # the 4th parameter is ignored
MF2='good':'trimf',[0 10 20]

[Input2]
Name='food'
Range=[0 10]
NumMFs=2
MF1='bad':'trapmf',[-1 0 2 6]
MF2='tasty':'trapmf',[4 8 10 11]

[Output1]
Name='tip'
Range=[0 30]
NumMFs=2
MF1='low':'trimf',[0 5 10]
MF2='high':'trimf',[20 25 30]

[Rules]
1 0, 1 (1) : 1
2 -1, 2 (0.5) : 1
1 2, 2 (1) : 2
";

#[test]
fn old_spelling_by_hand() {
    let s = System::new(parse("t.fis", OLD).unwrap()).unwrap();
    // service 0, food 0: rule 1 fires 1 (poor = 1); rule 2: good = 0 → 0; rule 3:
    // poor OR tasty = max(1, 0) = 1 → high at 1. Set: full `low` and full `high`, both
    // symmetric with equal areas: centroid (5 + 25)/2 = 15.
    let y = s.evaluate(&[0.0, 0.0])[0].unwrap();
    assert!((y - 15.0).abs() < 1e-12, "{y}");
    // service 10, food 0: poor = 0, good = 1, NOT bad = 0 → rule 2 at 0; rule 3: max(0, 0)
    // = 0. Nothing fired.
    assert_eq!(s.evaluate(&[10.0, 0.0])[0], None);
    // service 10, food 7: NOT bad = 1 − (6 − 7)/... bad(7) = 0, so NOT bad = 1; rule 2:
    // 0.5·min(1, 1) = 0.5 → high clipped at 0.5; rule 3: max(0, tasty(7) = 0.75) → high at
    // 0.75. Only `high` (symmetric): centroid 25.
    let y = s.evaluate(&[10.0, 7.0])[0].unwrap();
    assert!((y - 25.0).abs() < 1e-12, "{y}");
}

const NEW: &str = "\
[System]
Name=\"sug\"
Type=\"sugeno\"
NumInputs=1
NumOutputs=1
AndMethod=\"prod\"
OrMethod=\"probor\"
DefuzzMethod=\"wtaver\"

[Input1]
Name=\"x\"
Range=[0 1]
NumMFs=2
MF1=\"lo\":\"trimf\",[0 0 1]
MF2=\"hi\":\"trimf\",[0 1 1]

[Output1]
Name=\"y\"
Range=[0 100]
NumMFs=2
MF1=\"a\":\"constant\",[10]
MF2=\"b\":\"linear\",[50 5]

[Rules]
1, 1 (1) : 1
2, 2 (1) : 1
";

#[test]
fn sugeno_new_spelling_by_hand() {
    let s = System::new(parse("s.fis", NEW).unwrap()).unwrap();
    // x = 0.2: lo 0.8 → 10, hi 0.2 → 50·0.2 + 5 = 15: (8 + 3)/1 = 11.
    let y = s.evaluate(&[0.2])[0].unwrap();
    assert!((y - 11.0).abs() < 1e-12, "{y}");
}

#[test]
fn errors_point_at_the_text() {
    let e = parse(
        "t.fis",
        &OLD.replace("'trapmf',[4 8 10 11]", "'trapmf',[4 8 x 11]"),
    )
    .unwrap_err();
    assert_eq!(e.line, 27);
    assert_eq!(e.found, "`x`");
    let e = parse(
        "t.fis",
        &OLD.replace("2 -1, 2 (0.5) : 1", "2 -3, 2 (0.5) : 1"),
    )
    .unwrap_err();
    assert_eq!((e.line, e.column), (38, 3));
    let e = parse(
        "t.fis",
        &OLD.replace("'gaussmf'", "'x'")
            .replace("'trimf',[0 5 10]", "'bogusmf',[0 5 10]"),
    )
    .unwrap_err();
    assert_eq!(e.line, 33);
    assert!(e.expected.starts_with("a membership type"), "{e}");
}

#[test]
fn round_trip_gives_the_same_model_and_bits() {
    for (name, text) in [("t.fis", OLD), ("s.fis", NEW)] {
        let m = parse(name, text).unwrap();
        let again = parse("w.fis", &write(&m).unwrap()).unwrap();
        // The stray trimf parameter and the spelling are not kept; the system is.
        assert_eq!(m, again);
        let (a, b) = (System::new(m).unwrap(), System::new(again).unwrap());
        for i in 0..=50 {
            let x = f64::from(i) / 5.0;
            let p = [x.min(1.0), x];
            let xs = &p[..a.model().inputs.len()];
            assert_eq!(
                a.evaluate(xs)[0].map(f64::to_bits),
                b.evaluate(xs)[0].map(f64::to_bits)
            );
        }
    }
}

#[test]
fn malformed_text_never_panics() {
    let mut seed = 0x9e37_79b9u64;
    for _ in 0..2000 {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        let cut = (seed as usize) % OLD.len();
        let junk = ["[", "]", "=", ":", ",", "-", "\n[Rules]\n", "1e999", "'"];
        let mut text = OLD.as_bytes()[..cut].to_vec();
        text.extend_from_slice(junk[(seed >> 20) as usize % junk.len()].as_bytes());
        text.extend_from_slice(&OLD.as_bytes()[cut..]);
        if let Ok(m) = parse("t.fis", &String::from_utf8_lossy(&text))
            && let Ok(s) = System::new(m)
        {
            let _ = s.evaluate(&[1.0, 2.0]);
        }
    }
}

#[test]
fn indices_out_of_order_are_errors_not_allocations() {
    let e = parse("t.fis", &OLD.replace("[Input2]", "[Input99999999999]")).unwrap_err();
    assert_eq!((e.line, e.expected.as_str()), (22, "[Input2] first"));
    let e = parse("t.fis", &OLD.replace("MF2='good'", "MF9999999999='good'")).unwrap_err();
    assert_eq!((e.line, e.expected.as_str()), (20, "MF2 first"));
}
