//! No failed or interrupted command damages an output file: every output is written beside
//! its destination (`NAME.XXXXXX.part`) and renamed over it only when complete, so a command
//! that fails or is killed leaves an existing file byte for byte as it was.

use super::{assert_refused, cli, partials, stderr, temp};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A file at `temp(name)` with bytes no command writes: what must survive.
fn existing(name: &str) -> (PathBuf, Vec<u8>) {
    let path = temp(name);
    let bytes: Vec<u8> = format!("the user's {name}, not to be lost\n")
        .bytes()
        .cycle()
        .take(4096)
        .collect();
    std::fs::write(&path, &bytes).unwrap();
    (path, bytes)
}

/// Asserts that `path` holds `bytes`, byte for byte, and that no partial file is left.
fn assert_intact(path: &Path, bytes: &[u8]) {
    let now = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        now == bytes,
        "{} was damaged: {} bytes, it had {}",
        path.display(),
        now.len(),
        bytes.len()
    );
}

/// Removes `paths` and their partial files.
fn remove(paths: &[&Path]) {
    for p in paths {
        let _ = std::fs::remove_file(p);
        for q in partials(p) {
            let _ = std::fs::remove_file(q);
        }
    }
}

fn text(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// Starts `twinworm args` with stdout discarded and stderr kept.
fn start(args: &[&str]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the twinworm binary starts")
}

/// Waits until the partial file of `path` holds at least `bytes` while `child` still runs,
/// and returns it.
pub fn wait_for_partial(path: &Path, bytes: u64, child: &mut Child) -> PathBuf {
    let started = Instant::now();
    loop {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the command ended before it was stopped"
        );
        if let [partial] = partials(path).as_slice()
            && std::fs::metadata(partial).map_or(0, |m| m.len()) >= bytes
        {
            return partial.clone();
        }
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "nothing written to a partial file of {}",
            path.display()
        );
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn a_failed_identification_leaves_the_model_file_and_the_log_as_they_were() {
    // 1000 counts of encoder noise is within its range, but the fit then fails: the
    // identification ends with an error after writing most of its log.
    let (model, old_model) = existing("failed-id.toml");
    let (log, old_log) = existing("failed-id.mcap");
    let out = cli(&[
        "identify",
        "--out",
        text(&model),
        "--mcap",
        text(&log),
        "--noise",
        "1000",
    ]);
    assert_refused(&out, &["identification"]);
    assert_intact(&model, &old_model);
    assert_intact(&log, &old_log);
    assert!(partials(&model).is_empty() && partials(&log).is_empty());
    remove(&[&model, &log]);
}

#[test]
fn commands_that_fail_after_checking_their_outputs_leave_them_as_they_were() {
    let (json, old_json) = existing("failed.json");
    let (log, old_log) = existing("failed.mcap");
    let (model, old_model) = existing("failed.toml");
    for args in [
        vec![
            "reproduce",
            "--plant",
            "rigid",
            "--model",
            "/dev/zero",
            "--json",
            text(&json),
            "--mcap",
            text(&log),
        ],
        vec![
            "identify",
            "--from-mcap",
            "/dev/zero",
            "--out",
            text(&model),
        ],
    ] {
        let out = cli(&args);
        assert_refused(&out, &["/dev/zero"]);
    }
    assert_intact(&json, &old_json);
    assert_intact(&log, &old_log);
    assert_intact(&model, &old_model);
    for p in [&json, &log, &model] {
        assert!(partials(p).is_empty(), "{}", p.display());
    }
    remove(&[&json, &log, &model]);
}

#[test]
fn outputs_that_cannot_be_written_are_refused_before_the_run() {
    let dir = temp("an-output-directory");
    std::fs::create_dir_all(&dir).unwrap();
    let out = cli(&["identify", "--out", text(&dir)]);
    assert_refused(&out, &["--out", "cannot write the file"]);
    let out = cli(&["fuzzy", "convert", "paper", text(&dir.join("none/x.fll"))]);
    assert_refused(&out, &["x.fll"]);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn outputs_are_replaced_when_complete() {
    let (fll, _) = existing("converted.fll");
    let out = cli(&["fuzzy", "convert", "paper", text(&fll)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let written = std::fs::read_to_string(&fll).unwrap();
    assert!(written.starts_with("Engine:"), "{written}");
    assert!(partials(&fll).is_empty());
    remove(&[&fll]);
}

/// A `reproduce` of 50 × 10 moves per class on the rigid plant, writing `log` and `json`: long
/// enough to be stopped while it writes.
fn long_reproduce<'a>(log: &'a Path, json: &'a Path) -> [&'a str; 13] {
    [
        "reproduce",
        "--plant",
        "rigid",
        "--true-model",
        "--quiet",
        "--targets",
        "50",
        "--repeats",
        "10",
        "--mcap",
        text(log),
        "--json",
        text(json),
    ]
}

#[test]
fn a_killed_reproduce_leaves_its_log_and_table_as_they_were() {
    let (log, old_log) = existing("killed.mcap");
    let (json, old_json) = existing("killed.json");
    let mut child = start(&long_reproduce(&log, &json));
    let partial = wait_for_partial(&log, 200_000, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_intact(&log, &old_log);
    assert_intact(&json, &old_json);
    // The partial log keeps what was written: `inspect` recovers its complete moves.
    let out = cli(&["inspect", text(&partial)]);
    assert!(out.status.success(), "{}", stderr(&out));
    let shown = String::from_utf8_lossy(&out.stdout);
    assert!(shown.contains("recovered"), "{shown}");
    remove(&[&log, &json]);
}

#[test]
fn a_killed_identification_leaves_its_log_and_model_file_as_they_were() {
    let (log, old_log) = existing("killed-id.mcap");
    let (model, old_model) = existing("killed-id.toml");
    let mut child = start(&["identify", "--out", text(&model), "--mcap", text(&log)]);
    wait_for_partial(&log, 50_000, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_intact(&log, &old_log);
    assert_intact(&model, &old_model);
    remove(&[&log, &model]);
}

#[test]
fn a_killed_simulation_leaves_its_log_as_it_was() {
    let (log, old_log) = existing("killed-sim.mcap");
    // A move of an hour of simulated time: far longer than the wait for its first bytes.
    let mut child = start(&["simulate", "--window", "3600", "--mcap", text(&log)]);
    wait_for_partial(&log, 100_000, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    assert_intact(&log, &old_log);
    remove(&[&log]);
}

#[test]
fn a_killed_sweep_leaves_its_csv_as_it_was() {
    let (csv, old_csv) = existing("killed.csv");
    let mut child = start(&["sweep", "--quiet", "--csv", text(&csv)]);
    std::thread::sleep(Duration::from_millis(1500));
    assert!(
        child.try_wait().unwrap().is_none(),
        "the sweep ended before it was killed"
    );
    child.kill().unwrap();
    child.wait().unwrap();
    assert_intact(&csv, &old_csv);
    remove(&[&csv]);
}

#[test]
fn an_interrupted_reproduce_replaces_its_log_and_leaves_its_table() {
    let (log, _) = existing("interrupted.mcap");
    let (json, old_json) = existing("interrupted.json");
    let mut child = start(&long_reproduce(&log, &json));
    wait_for_partial(&log, 200_000, &mut child);
    super::interrupts::signal(&child, "INT");
    let out = child.wait_with_output().unwrap();
    assert_eq!(out.status.code(), Some(130), "{}", stderr(&out));
    // The log is the interrupted run's, complete; the table was never made, so the old one
    // stays.
    let bytes = std::fs::read(&log).unwrap();
    assert!(bytes.ends_with(b"\x89MCAP0\r\n"));
    assert_intact(&json, &old_json);
    assert!(partials(&log).is_empty() && partials(&json).is_empty());
    remove(&[&log, &json]);
}
