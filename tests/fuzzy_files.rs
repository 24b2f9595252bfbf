//! Fuzzy systems from files: the code `twinworm fuzzy codegen` generates is current, builds
//! for the board (`thumbv7em-none-eabihf`, `no_std`) and evaluates to the same bits as the
//! imported system on the host; and the imported paper system agrees with the built-in one.
//!
//! The generated modules in `fuzzy_files/` are compiled into this test crate as they are.
//! Hostile files and arguments of `twinworm fuzzy` are in `fuzzy_files_reliability.rs`.

use std::path::{Path, PathBuf};

use twinworm_fuzzy_io::System;
use twinworm_fuzzy_io::codegen::{self, Precision};

#[rustfmt::skip]
#[path = "fuzzy_files/paper.rs"]
mod paper;
#[rustfmt::skip]
#[path = "fuzzy_files/tipper_fis.rs"]
mod tipper_fis;
#[rustfmt::skip]
#[path = "fuzzy_files/gauss_fll.rs"]
mod gauss_fll;
#[rustfmt::skip]
#[path = "fuzzy_files/paper_f32.rs"]
mod paper_f32;
#[rustfmt::skip]
#[path = "fuzzy_files/tipper_fis_f32.rs"]
mod tipper_fis_f32;
#[rustfmt::skip]
#[path = "fuzzy_files/gauss_fll_f32.rs"]
mod gauss_fll_f32;
#[path = "fuzzy_files_reliability.rs"]
mod reliability;

fn dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fuzzy_files")
}

/// The three systems: the generated module's name, how to build it and its codegen title.
/// (`firmware.rs` evaluates them as the board's codegen image does.)
pub(crate) fn systems() -> Vec<(&'static str, System, String)> {
    let load = |f: &str| twinworm_fuzzy_io::load(&dir().join(f)).unwrap();
    vec![
        (
            "paper.rs",
            System::new(twinworm_fuzzy_io::fixed::paper_two_input()).unwrap(),
            "The fuzzy system `paper_two_input`.".into(),
        ),
        (
            "tipper_fis.rs",
            load("tipper.fis"),
            "The fuzzy system `tip`.".into(),
        ),
        (
            "gauss_fll.rs",
            load("gauss.fll"),
            "The fuzzy system `gauss`.".into(),
        ),
    ]
}

/// Every generated module: the three systems in `f64` (`NAME.rs`) and in `f32`
/// (`NAME_f32.rs`, `twinworm fuzzy codegen --float f32`).
fn modules() -> Vec<(String, System, String, Precision)> {
    systems()
        .into_iter()
        .flat_map(|(file, system, title)| {
            let f32_file = file.replace(".rs", "_f32.rs");
            [
                (
                    file.to_string(),
                    system.clone(),
                    title.clone(),
                    Precision::F64,
                ),
                (f32_file, system, title, Precision::F32),
            ]
        })
        .collect()
}

fn squeeze(s: &str) -> String {
    s.chars().filter(|c| !c.is_whitespace()).collect()
}

#[test]
fn generated_modules_are_current() {
    for (file, system, title, precision) in modules() {
        let want = codegen::rust_in(&system, &title, precision).expect("the fixtures fit in f32");
        let have = std::fs::read_to_string(dir().join(&file)).unwrap();
        // Layout aside (rustfmt may touch the files), the text is what codegen writes.
        assert_eq!(
            squeeze(&have),
            squeeze(&want),
            "{file}: run `twinworm fuzzy codegen` again"
        );
    }
}

/// A grid over the input ranges, edges and a little outside included.
fn grid(ranges: &[(f64, f64)], n: usize) -> Vec<Vec<f64>> {
    let mut points = vec![vec![]];
    for &(lo, hi) in ranges {
        let w = hi - lo;
        points = points
            .into_iter()
            .flat_map(|p| {
                (0..=n).map(move |k| {
                    let mut q = p.clone();
                    q.push(lo - 0.05 * w + 1.1 * w * k as f64 / n as f64);
                    q
                })
            })
            .collect();
    }
    points
}

fn bits(v: &[Option<f64>]) -> Vec<Option<u64>> {
    v.iter().map(|y| y.map(f64::to_bits)).collect()
}

#[test]
fn generated_modules_evaluate_to_the_host_bits() {
    let s = systems();
    let ranges = |s: &System| s.model().inputs.iter().map(|v| v.range).collect::<Vec<_>>();
    let mut checked = 0;
    for x in grid(&ranges(&s[0].1), 40) {
        assert_eq!(
            bits(&paper::evaluate(&[x[0], x[1]])),
            bits(&s[0].1.evaluate(&x)),
            "{x:?}"
        );
        checked += 1;
    }
    for x in grid(&ranges(&s[1].1), 40) {
        assert_eq!(
            bits(&tipper_fis::evaluate(&[x[0], x[1]])),
            bits(&s[1].1.evaluate(&x)),
            "{x:?}"
        );
        checked += 1;
    }
    for x in grid(&ranges(&s[2].1), 20) {
        assert_eq!(
            bits(&gauss_fll::evaluate(&[x[0], x[1]])),
            bits(&s[2].1.evaluate(&x)),
            "{x:?}"
        );
        checked += 1;
    }
    assert_eq!(checked, 2 * 41 * 41 + 21 * 21);
}

fn bits32(v: &[Option<f32>]) -> Vec<Option<u32>> {
    v.iter().map(|y| y.map(f32::to_bits)).collect()
}

/// The `f32` modules evaluate to the bits of the systems' tables rounded to `f32` and run by
/// the engine in `f32` on the host, and stay within `1e-5` of the output range of the `f64`
/// system (`f32` carries 24 bits; the grid includes points outside the ranges).
#[test]
fn f32_modules_evaluate_to_the_host_f32_bits_near_the_f64_system() {
    type Module = fn(&[f32; 2]) -> [Option<f32>; 1];
    let s = systems();
    let modules: [(Module, usize); 3] = [
        (paper_f32::evaluate, 40),
        (tipper_fis_f32::evaluate, 40),
        (gauss_fll_f32::evaluate, 20),
    ];
    let mut checked = 0;
    for ((_, system, _), (module, n)) in s.iter().zip(modules) {
        let tables = system.tables_f32().expect("the fixtures fit in f32");
        let fis = tables.fis();
        let mut scratch = vec![0.0f32; fis.scratch_len()];
        let range = system.model().outputs[0].range;
        let ranges: Vec<_> = system.model().inputs.iter().map(|v| v.range).collect();
        for x in grid(&ranges, n) {
            let x32 = [x[0] as f32, x[1] as f32];
            let mut host = [None];
            let _ = fis.evaluate(&x32, &mut scratch, &mut host);
            let got = module(&x32);
            assert_eq!(bits32(&got), bits32(&host), "{x:?}");
            let wide = system.evaluate(&[f64::from(x32[0]), f64::from(x32[1])]);
            match (got[0], wide[0]) {
                (Some(a), Some(b)) => assert!(
                    (f64::from(a) - b).abs() <= 1e-5 * (range.1 - range.0),
                    "{x:?}: f32 {a}, f64 {b}"
                ),
                (a, b) => assert_eq!(a.is_some(), b.is_some(), "{x:?}"),
            }
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * 41 * 41 + 21 * 21);
}

#[test]
fn imported_paper_system_agrees_with_the_built_in_one() {
    let imported = System::new(twinworm_fuzzy_io::fixed::paper_two_input()).unwrap();
    let fixed = twinworm_fuzzy::paper::two_input::<f64>();
    let mut worst = 0.0f64;
    for x in grid(&[(0.0, 1.0), (-1.0, 1.0)], 60) {
        let (a, b) = (imported.evaluate(&x)[0], fixed.evaluate(x[0], x[1]));
        assert_eq!(a.is_some(), b.is_some(), "{x:?}");
        if let (Some(a), Some(b)) = (a, b) {
            worst = worst.max((a - b).abs());
        }
    }
    // Both are exact piecewise-linear centroids; only rounding (the general engine divides
    // where the fixed one multiplies by cached reciprocals) separates them.
    assert!(worst < 1e-14, "{worst}");
}

/// Builds the generated modules (`f64` and `f32`) in a `no_std` crate for the board target.
#[test]
fn generated_modules_build_for_the_board() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let work = Path::new(env!("CARGO_TARGET_TMPDIR")).join("fuzzy-codegen-board");
    let src = work.join("src");
    std::fs::create_dir_all(&src).unwrap();
    let fuzzy = root.join("crates/fuzzy");
    std::fs::write(
        work.join("Cargo.toml"),
        format!(
            "[package]\nname = \"fuzzy-codegen-board\"\nversion = \"0.0.0\"\nedition = \"2024\"\n\
             publish = false\n\n[dependencies]\ntwinworm-fuzzy = {{ path = {:?}, \
             default-features = false }}\n\n[workspace]\n",
            fuzzy.display().to_string()
        ),
    )
    .unwrap();
    // The workspace's lock file pins the same versions; no network is needed.
    std::fs::copy(root.join("Cargo.lock"), work.join("Cargo.lock")).unwrap();
    let mut lib = String::from("#![no_std]\n");
    for (file, _, _, _) in modules() {
        let name = file.trim_end_matches(".rs");
        std::fs::copy(dir().join(&file), src.join(&file)).unwrap();
        lib.push_str(&format!("pub mod {name};\n"));
    }
    std::fs::write(src.join("lib.rs"), lib).unwrap();
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let out = std::process::Command::new(cargo)
        .args([
            "build",
            "--offline",
            "--release",
            "--target",
            "thumbv7em-none-eabihf",
        ])
        .current_dir(&work)
        .env("CARGO_TARGET_DIR", work.join("target"))
        .env_remove("RUSTFLAGS")
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "the generated modules do not build for thumbv7em-none-eabihf:\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

/// The paper's system written as a `.fis` file and read back runs the fixed fast path
/// ([`twinworm_fuzzy_io::fixed::to_mamdani2`]) and gives the built-in system's bits.
#[test]
fn paper_system_through_a_fis_file_gives_the_built_in_bits() {
    let text =
        twinworm_fuzzy_io::matlab::write(&twinworm_fuzzy_io::fixed::paper_two_input()).unwrap();
    let model = twinworm_fuzzy_io::matlab::parse("paper.fis", &text).unwrap();
    let imported = twinworm_fuzzy_io::fixed::to_mamdani2::<3, 5, 3>(&model).unwrap();
    let built_in = twinworm_fuzzy::paper::two_input::<f64>();
    for x in grid(&[(0.0, 1.0), (-1.0, 1.0)], 80) {
        assert_eq!(
            imported.evaluate(x[0], x[1]).map(f64::to_bits),
            built_in.evaluate(x[0], x[1]).map(f64::to_bits),
            "{x:?}"
        );
    }
    // A system the fast path cannot run is refused, not approximated.
    let gauss = twinworm_fuzzy_io::load(&dir().join("gauss.fll")).unwrap();
    assert!(twinworm_fuzzy_io::fixed::to_mamdani2::<3, 2, 3>(gauss.model()).is_none());
}

/// Table 1 runs an imported rule base: the paper's system through a `.fis` file gives the
/// built-in table exactly, and the same file with its consequents changed gives another table
/// (so the imported rules are the ones that run).
#[test]
fn table1_runs_an_imported_rule_base() {
    use twinworm::lab::experiment::{Controllers, PlantModel, Protocol, run_table};
    use twinworm::plant::Params;

    let text =
        twinworm_fuzzy_io::matlab::write(&twinworm_fuzzy_io::fixed::paper_two_input()).unwrap();
    let rules_of = |text: &str| -> twinworm_fuzzy::paper::TwoInput<f64> {
        let model = twinworm_fuzzy_io::matlab::parse("paper.fis", text).unwrap();
        let system = twinworm_fuzzy_io::fixed::to_mamdani2::<3, 5, 3>(&model).unwrap();
        twinworm_fuzzy::paper::TwoInput::from_system(system)
    };
    // Every rule line of the `[Rules]` section with its output term index moved on by one.
    let changed = {
        let (head, rules) = text.split_once("[Rules]").unwrap();
        let lines: Vec<String> = rules
            .lines()
            .map(|line| match line.split_once(',') {
                Some((ante, rest)) => {
                    let (out, tail) = rest.trim_start().split_once(' ').unwrap();
                    let out: i64 = out.parse().unwrap();
                    format!("{ante}, {} {tail}", out % 3 + 1)
                }
                None => line.to_owned(),
            })
            .collect();
        format!("{head}[Rules]{}\n", lines.join("\n"))
    };
    assert_ne!(changed, text);

    let params = Params::default();
    let protocol = Protocol {
        targets_per_class: 3,
        repeats: 2,
        plant: PlantModel::Rigid,
        ..Protocol::default()
    };
    let table = |rules: twinworm_fuzzy::paper::TwoInput<f64>| {
        let mut controllers = Controllers::default();
        controllers.fuzzy2.rules = rules;
        run_table(&params, &controllers, &protocol, &|| {}).unwrap()
    };
    let built_in = table(twinworm_fuzzy::paper::TwoInput::default());
    let imported = table(rules_of(&text));
    let json = |t: &twinworm::lab::experiment::Table| serde_json::to_string(t).unwrap();
    assert_eq!(json(&imported), json(&built_in));
    let other = table(rules_of(&changed));
    assert_ne!(json(&other), json(&built_in));
}
