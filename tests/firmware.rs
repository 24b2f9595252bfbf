//! The firmware and the host compute the same bits.
//!
//! The scenario of `twinworm_hil` (12 moves of the Table 1 protocol, fuzzy-2 PD in
//! `f32`, plant in `f64`) runs here on the host and, in `firmware/`, on QEMU's emulated
//! Cortex-M4F. Both print the same lines — per move the final error in counts, the final `Kp`
//! as `f32` bits and an FNV-1a hash of every tick's counts and torque bits; then a hash of the
//! whole scenario — and this test checks that they are equal, character for character.
//!
//! Where the firmware's output comes from, in order:
//! 1. the file named by `TWINWORM_FIRMWARE_OUTPUT`, if set (it must exist);
//! 2. otherwise, when `qemu-system-arm` is installed: `cargo build --release` in `firmware/`
//!    (a no-op when `scripts/firmware` has just built it), then `firmware/target/qemu.out`
//!    if `scripts/firmware` wrote it with exit status 0 after the ELF was last built, else a
//!    fresh QEMU run (same command line as `scripts/firmware`), whose output is kept there;
//! 3. without QEMU the comparison is skipped with a message on stderr (`scripts/firmware`
//!    installs QEMU, and the README's test command runs it first); the host half still runs.
//!
//! The same holds for the generated rule bases' image (`twinworm-codegen`): the `f32` modules
//! of `twinworm fuzzy codegen` and `paper::Fixed2` over the points of `twinworm_hil::sweep`,
//! whose `sweep` lines must equal the host's `f32` engine on the same points
//! (`TWINWORM_CODEGEN_OUTPUT`, else `firmware/target/qemu-codegen.out`, else a fresh run).

use std::{
    fs,
    path::{Path, PathBuf},
    process::{Command, Stdio},
    time::SystemTime,
};
use twinworm::lab::experiment::{Protocol, classes::PositionClass, plan};
use twinworm_hil as hil;
use twinworm_plant::{Params, Plant};

/// The lines the host prints for the scenario: one per move, then the summary.
fn host_lines() -> Vec<String> {
    let mut lines = Vec::new();
    let summary = hil::run_scenario(|m| lines.push(m.to_string())).expect("the scenario runs");
    lines.push(summary.to_string());
    lines
}

/// The comparable lines of a firmware console: moves and summary, without the measurements.
fn result_lines(console: &str) -> Vec<String> {
    console
        .lines()
        .filter(|l| l.starts_with("move ") || l.starts_with("scenario "))
        .map(str::to_owned)
        .collect()
}

#[test]
fn the_scenario_is_the_start_of_the_table_1_plan() {
    let params = Params::default();
    let specs = plan(&params, &Protocol::default()).expect("default plan");
    let q = Plant::new(params, 0)
        .expect("default plant")
        .rad_per_count();
    let mut expected = Vec::new();
    for class in PositionClass::ALL {
        for s in specs
            .iter()
            .filter(|s| s.class == class && s.repeat == 0)
            .take(4)
        {
            let target = (s.target / q).round() as i64;
            expected.push(hil::ScenarioMove {
                class,
                target,
                seed: s.seed,
            });
        }
    }
    let listing: String = expected
        .iter()
        .map(|m| {
            format!(
                "    ScenarioMove {{ class: PositionClass::{:?}, target: {}, seed: {:#018x} }},\n",
                m.class, m.target, m.seed
            )
        })
        .collect();
    assert!(
        hil::MOVES.as_slice() == expected.as_slice(),
        "hil::MOVES no longer matches the Table 1 plan; paste into crates/hil/src/lib.rs:\n{listing}"
    );
    // The scenario runs the paper's window in ticks; the protocol derives its ticks from the
    // window in seconds and the period.
    assert_eq!(
        Protocol::default().ticks(params.period),
        Ok(twinworm::control::sim::PAPER_WINDOW_TICKS)
    );
}

#[test]
fn the_host_scenario_runs_without_faults_and_reaches_the_targets() {
    let mut reports = Vec::new();
    let summary = hil::run_scenario(|m| reports.push(*m)).expect("the scenario runs");
    assert_eq!(
        (summary.moves, summary.faults),
        (hil::MOVES.len() as u32, 0)
    );
    for r in &reports {
        assert!(r.final_error.abs() <= 2, "{r}");
    }
    // Deterministic: a second run gives the same bits.
    assert_eq!(hil::run_scenario(|_| ()).expect("runs again"), summary);
}

#[test]
fn firmware_output_is_bit_identical_to_the_host() {
    let Some(console) = firmware_console(&HIL) else {
        eprintln!(
            "firmware comparison skipped: qemu-system-arm is not installed \
             (scripts/firmware installs it; the README's test command runs scripts/firmware)"
        );
        return;
    };
    let host = host_lines();
    let firmware = result_lines(&console);
    assert!(
        console.lines().any(|l| l == "ok"),
        "the firmware did not finish cleanly:\n{console}"
    );
    assert_eq!(firmware.len(), host.len(), "firmware console:\n{console}");
    for (i, (f, h)) in firmware.iter().zip(&host).enumerate() {
        assert_eq!(f, h, "line {i} differs (firmware first, host second)");
    }
}

/// The `sweep` lines the host computes for the codegen image: the three systems of
/// `fuzzy_files` with their tables rounded to `f32` and run by the engine in `f32` (what the
/// generated `f32` modules hold and run), and `Fixed2` on the paper's ranges.
fn host_sweep_lines() -> Vec<String> {
    use twinworm_fuzzy::{fis::Fis, paper::Fixed2};
    use twinworm_hil::{NoProbe, sweep};
    let ranges = |fis: &Fis<'_, f32>| [0, 1].map(|i| (fis.inputs[i].lo, fis.inputs[i].hi));
    let systems = crate::fuzzy_files::systems();
    let paper = systems[0]
        .1
        .tables_f32()
        .expect("the paper's system fits in f32");
    let mut lines = vec![
        sweep::sweep("fixed2", &ranges(&paper.fis()), &mut NoProbe, |x| {
            Fixed2.evaluate(x[0], x[1])
        })
        .to_string(),
    ];
    let names = ["paper_f32", "tipper_fis_f32", "gauss_fll_f32"];
    for ((file, system, _), name) in systems.iter().zip(names) {
        assert_eq!(
            file.replace(".rs", "_f32"),
            name,
            "the image's module names"
        );
        let tables = system.tables_f32().expect("the fixtures fit in f32");
        let fis = tables.fis();
        let mut scratch = vec![0.0f32; fis.scratch_len()];
        let report = sweep::sweep(name, &ranges(&fis), &mut NoProbe, |x| {
            let mut out = [None];
            fis.evaluate(x, &mut scratch, &mut out).ok()?;
            out[0]
        });
        lines.push(report.to_string());
    }
    lines
}

#[test]
fn generated_rule_bases_on_the_board_give_the_host_f32_bits() {
    let Some(console) = firmware_console(&CODEGEN) else {
        eprintln!("codegen image comparison skipped: qemu-system-arm is not installed");
        return;
    };
    assert!(
        console.lines().any(|l| l == "ok"),
        "the codegen image did not finish cleanly:\n{console}"
    );
    let board: Vec<&str> = console
        .lines()
        .filter(|l| l.starts_with("sweep "))
        .collect();
    let host = host_sweep_lines();
    assert_eq!(board.len(), host.len(), "codegen console:\n{console}");
    for (b, h) in board.iter().zip(&host) {
        assert_eq!(b, h, "board first, host second");
    }
}

fn firmware_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("firmware")
}

/// A QEMU image of `firmware/` and where its console is kept.
struct Image {
    /// The binary's name.
    bin: &'static str,
    /// Its console's file in `firmware/target/` (`scripts/firmware` writes it, and its exit
    /// status beside it as `.status`).
    out: &'static str,
    /// The variable that names a console file to read instead.
    env: &'static str,
}

const HIL: Image = Image {
    bin: "twinworm-firmware",
    out: "qemu.out",
    env: "TWINWORM_FIRMWARE_OUTPUT",
};

const CODEGEN: Image = Image {
    bin: "twinworm-codegen",
    out: "qemu-codegen.out",
    env: "TWINWORM_CODEGEN_OUTPUT",
};

/// The console output of `image` (see the module docs), or `None` without QEMU.
fn firmware_console(image: &Image) -> Option<String> {
    if let Some(path) = std::env::var_os(image.env) {
        let text = fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("reading {}: {e}", path.to_string_lossy()));
        return Some(text);
    }
    if !on_path("qemu-system-arm") {
        return None;
    }
    let dir = firmware_dir();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut build = Command::new(cargo);
    build
        .args(["build", "--release", "--locked"])
        .current_dir(&dir);
    // The firmware workspace has its own target and flags; nothing of this build may leak in.
    for var in [
        "CARGO_TARGET_DIR",
        "CARGO_BUILD_TARGET",
        "RUSTFLAGS",
        "CARGO_ENCODED_RUSTFLAGS",
        "CARGO_MAKEFLAGS",
        "MAKEFLAGS",
        "MFLAGS",
    ] {
        build.env_remove(var);
    }
    let status = build.status().expect("running cargo for the firmware");
    assert!(status.success(), "building the firmware failed: {status}");

    let elf = dir
        .join("target/thumbv7em-none-eabihf/release")
        .join(image.bin);
    let out = dir.join("target").join(image.out);
    let status_file = out.with_extension("status");
    let built = modified(&elf).expect("the firmware ELF exists after the build");
    let fresh = |p: &Path| modified(p).is_some_and(|t| t >= built);
    if fresh(&out)
        && fresh(&status_file)
        && fs::read_to_string(&status_file).is_ok_and(|s| s.trim() == "0")
    {
        return Some(fs::read_to_string(&out).expect("reading the console file"));
    }

    let console = fs::File::create(&out).expect("creating the console file");
    let status = Command::new("timeout")
        .arg("240")
        .args([
            "qemu-system-arm",
            "-cpu",
            "cortex-m4",
            "-machine",
            "mps2-an386",
            "-nographic",
        ])
        .args([
            "-icount",
            "shift=0",
            "-semihosting-config",
            "enable=on,target=native",
            "-kernel",
        ])
        .arg(&elf)
        .stdin(Stdio::null())
        .stdout(console.try_clone().expect("dup the console file"))
        .stderr(console)
        .status()
        .expect("running qemu-system-arm");
    let code = status.code().unwrap_or(-1);
    fs::write(&status_file, format!("{code}\n")).expect("writing the status file");
    let text = fs::read_to_string(&out).expect("reading the console file");
    assert_eq!(
        code, 0,
        "QEMU exited with status {code} (124: timed out); console:\n{text}"
    );
    Some(text)
}

fn modified(path: &Path) -> Option<SystemTime> {
    fs::metadata(path).and_then(|m| m.modified()).ok()
}

fn on_path(program: &str) -> bool {
    std::env::var_os("PATH")
        .is_some_and(|paths| std::env::split_paths(&paths).any(|dir| dir.join(program).is_file()))
}
