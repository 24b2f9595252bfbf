//! `twinworm fuzzy` on hostile files and arguments: a clear error naming the input and its
//! range, or the right answer; never a hang.

use std::io::Read;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::reliability::{assert_refused, temp};

/// How long a run may take before it counts as hung: a guard against inputs that once made
/// the readers loop or read without end, not a speed check (each of these runs ends in well
/// under a second on a quiet machine).
const HANG: Duration = Duration::from_secs(120);

/// Runs the CLI with `args` like `reliability::cli`, killing it and failing if it has not
/// ended within [`HANG`].
fn bounded(args: &[&str]) -> Output {
    let mut child = Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the twinworm binary runs");
    // Drained while it runs, so that a full pipe never stalls it.
    let stdout = drain(child.stdout.take());
    let stderr = drain(child.stderr.take());
    let start = Instant::now();
    let status = loop {
        if let Some(status) = child.try_wait().expect("waiting for twinworm") {
            break status;
        }
        if start.elapsed() > HANG {
            let _ = child.kill();
            let _ = child.wait();
            panic!("{args:?} hung: still running after {HANG:?}");
        }
        std::thread::sleep(Duration::from_millis(10));
    };
    Output {
        status,
        stdout: stdout.join().unwrap_or_default(),
        stderr: stderr.join().unwrap_or_default(),
    }
}

/// Reads `pipe` to its end on a thread of its own.
fn drain<R: Read + Send + 'static>(pipe: Option<R>) -> std::thread::JoinHandle<Vec<u8>> {
    std::thread::spawn(move || {
        let mut bytes = Vec::new();
        if let Some(mut pipe) = pipe {
            let _ = pipe.read_to_end(&mut bytes);
        }
        bytes
    })
}

#[test]
fn an_endless_or_huge_fuzzy_file_is_refused_while_reading() {
    let out = bounded(&["fuzzy", "eval", "/dev/zero"]);
    assert_refused(&out, &["/dev/zero", "longer than 1048576 bytes"]);
    let big = temp("big.fll");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len(200_000_000))
        .unwrap();
    let path = big.to_string_lossy().into_owned();
    let out = bounded(&["fuzzy", "surface", &path]);
    assert_refused(&out, &[&path, "longer than 1048576 bytes"]);
    let _ = std::fs::remove_file(big);
}

/// Writes `text` to a fresh temporary file named `name`; its path as text.
fn file(name: &str, text: &str) -> String {
    let path = temp(name);
    std::fs::write(&path, text).unwrap();
    path.to_string_lossy().into_owned()
}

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

#[test]
fn surface_rows_and_columns_have_a_range() {
    for (flag, bad) in [
        ("--rows", "1000000000"),
        ("--columns", "1001"),
        ("--rows", "0"),
    ] {
        let out = bounded(&["fuzzy", "surface", "paper", flag, bad]);
        let text = crate::reliability::stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{text}");
        assert!(
            text.contains(flag) && text.contains("valid: 1 to 1000"),
            "{text}"
        );
    }
    let out = bounded(&[
        "fuzzy",
        "surface",
        "paper",
        "--rows",
        "1000",
        "--columns",
        "3",
    ]);
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1001);
}

#[test]
fn surface_labels_a_huge_range_with_finite_numbers() {
    let path = file(
        "huge.fll",
        &FLL.replace("range: 0 1\n  term: low", "range: 0 1e308\n  term: low"),
    );
    let out = bounded(&["fuzzy", "surface", &path, "--rows", "5"]);
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{}", crate::reliability::stderr(&out));
    let labels: Vec<&str> = text
        .lines()
        .skip(1)
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(
        labels,
        [
            "0.0000",
            "2.5000e307",
            "5.0000e307",
            "7.5000e307",
            "1.0000e308"
        ],
        "{text}"
    );
}

#[test]
fn files_that_are_no_systems_are_refused() {
    for (name, text) in [
        ("empty.fll", ""),
        ("comment.fll", "# nothing\n"),
        ("cr.fll", "\r\r\r"),
    ] {
        let path = file(name, text);
        let out = bounded(&["fuzzy", "eval", &path]);
        assert_refused(&out, &[&path, "`InputVariable:`", "0 inputs and 0 outputs"]);
    }
    let fis = "[System]\nName='e'\n[Input1]\nName='x'\nRange=[0 1]\nMF1='a':'trimf',[0 0 1]\n\
               [Input2]\nName='x'\nRange=[0 1]\nMF1='a':'trimf',[0 0 1]\n\
               [Output1]\nName='y'\nRange=[0 1]\nMF1='b':'trimf',[0 0 1]\n[Rules]\n1 1, 1 (1) : 1\n";
    let path = file("dup.fis", fis);
    let out = bounded(&[
        "fuzzy",
        "convert",
        &path,
        &temp("dup.fll").to_string_lossy(),
    ]);
    assert_refused(&out, &[&path, ":8:", "`x` again"]);
    let path = file(
        "accent.fll",
        &FLL.replace("term: low", "term: bås")
            .replace("is low", "is bås"),
    );
    let out = bounded(&["fuzzy", "eval", &path, "-i", "x=0.5"]);
    assert_refused(&out, &[&path, ":4:", "ASCII letters"]);
}

#[test]
fn a_million_terms_or_points_are_refused_naming_the_bound_at_once() {
    // What `save()` wrote for a system of a million terms, before the bounds: past the size
    // cap, and past the term bound when read as text.
    let mut text = String::from("Engine: big\nInputVariable: x\n  range: 0 1\n");
    for k in 0..1_000_000 {
        text.push_str(&format!("  term: t{k} Triangle 0.0 0.5 1.0\n"));
    }
    text.push_str(
        &FLL[FLL.find("OutputVariable").unwrap()..]
            .replace("is low", "is t0")
            .replace("is high", "is t1"),
    );
    let path = file("million.fll", &text);
    let out = bounded(&["fuzzy", "eval", &path, "-i", "x=0.5"]);
    assert_refused(&out, &[&path, "longer than 1048576 bytes"]);
    let e = twinworm_fuzzy_io::fll::parse("million.fll", &text).unwrap_err();
    assert!(e.to_string().contains("at most 4096 terms"), "{e}");
    // A point list of a million points: refused naming the bound of 65536.
    let points: String = (0..1_000_000).map(|k| format!(" {k} 1")).collect();
    let e = twinworm_fuzzy_io::fll::parse(
        "points.fll",
        &FLL.replace(
            "term: large Triangle 0 1 1",
            &format!("term: large Discrete{points}"),
        ),
    )
    .unwrap_err();
    assert!(e.to_string().contains("at most 65536 points"), "{e}");
    let _ = std::fs::remove_file(path);
}

#[test]
fn a_system_at_the_point_bound_evaluates_and_prints_a_surface() {
    let n = twinworm_fuzzy_io::MAX_POINTS;
    // Whole numbers, so that the file stays under the size cap.
    let points: String = (0..n).map(|k| format!(" {k} {}", k % 2)).collect();
    let system = FLL
        .replace(
            "range: 0 1\n  term: small Triangle 0 0 1",
            &format!("range: 0 {}\n  term: small Triangle 0 0 1", n - 1),
        )
        .replace(
            "term: large Triangle 0 1 1",
            &format!("term: large Discrete{points}"),
        );
    let path = file("points.fll", &system);
    let out = bounded(&["fuzzy", "eval", &path, "-i", "x=0.7"]);
    assert!(out.status.success(), "{}", crate::reliability::stderr(&out));
    let out = bounded(&["fuzzy", "surface", &path, "--rows", "11"]);
    assert!(out.status.success(), "{}", crate::reliability::stderr(&out));
}

#[test]
fn an_input_value_that_is_not_a_finite_number_is_refused() {
    // Rust's float parsing reads these; the readers' one number rule does not, and an input
    // of `inf` used to print a defuzzified value as if it were a number.
    for bad in ["inf", "-inf", "nan", "NaN", "infinity", "1e999", "0x1", ""] {
        let arg = format!("error={bad}");
        let out = bounded(&["fuzzy", "eval", "paper", "-i", &arg, "-i", "velocity=0"]);
        assert_refused(&out, &[&format!("`{arg}`"), "not a finite decimal number"]);
    }
    let out = bounded(&[
        "fuzzy",
        "eval",
        "paper",
        "-i",
        "error=0.5",
        "-i",
        "velocity=-0",
    ]);
    assert!(out.status.success(), "{}", crate::reliability::stderr(&out));
    assert_eq!(String::from_utf8_lossy(&out.stdout), "dkp = 0.5\n");
}

#[test]
fn codegen_in_f32_refuses_numbers_beyond_f32_naming_them() {
    // Each is a valid system in f64; in f32 the first holds a number that would become
    // infinite and the second a range whose ends would become one number.
    let wide = file(
        "wide.fll",
        &FLL.replace(
            "term: large Triangle 0 1 1",
            "term: large Triangle 0 1 1e39",
        ),
    );
    let out = bounded(&["fuzzy", "codegen", "--float", "f32", &wide]);
    assert_refused(
        &out,
        &[
            &wide,
            "term `large` of output `y`",
            "1e39",
            "beyond the range of f32",
        ],
    );
    assert!(out.stdout.is_empty(), "a module was written");
    let narrow = file(
        "narrow.fll",
        &FLL.replace(
            "range: 0 1\n  term: low",
            "range: 1 1.000000000001\n  term: low",
        )
        .replace(
            "Triangle 0 0 1\n  term: high Triangle 0 1 1",
            "Triangle 1 1 1.000000000001\n  term: high Triangle 1 1.000000000001 1.000000000001",
        ),
    );
    let out = bounded(&["fuzzy", "codegen", "--float", "f32", &narrow]);
    assert_refused(&out, &[&narrow, "in f32", "input `x`", "lo < hi"]);
    assert!(out.stdout.is_empty(), "a module was written");
    // The same files in f64 are fine.
    for path in [&wide, &narrow] {
        let out = bounded(&["fuzzy", "codegen", path]);
        assert!(out.status.success(), "{}", crate::reliability::stderr(&out));
    }
}
