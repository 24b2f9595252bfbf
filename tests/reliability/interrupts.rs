//! Logs that survive: SIGINT and SIGTERM during `reproduce --mcap` close the log (last
//! chunk, summary, footer); after SIGKILL, `inspect` says what was recovered from the
//! partial log left beside the log's path.

use super::{cli, stderr, temp};
use std::process::{Child, Command, Stdio};
use twinworm::mcap::read::Recording;

/// Starts a long logged `reproduce` (6,000 moves on the rigid wheel, no identification).
fn start_logged_run(path: &std::path::Path) -> Child {
    Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(["reproduce", "--plant", "rigid", "--true-model", "--quiet"])
        .args(["--targets", "50", "--repeats", "10", "--mcap"])
        .arg(path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the twinworm binary starts")
}

/// Waits until the log being written for `path` (its partial file, renamed over `path`
/// when finished) holds more than its configuration (a few moves written), and returns it.
fn wait_for_moves(path: &std::path::Path, child: &mut Child) -> std::path::PathBuf {
    super::outputs::wait_for_partial(path, 200_000, child)
}

pub fn signal(child: &Child, name: &str) {
    let status = Command::new("kill")
        .args([&format!("-{name}"), &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
}

fn interrupted_run_leaves_a_complete_log(name: &str, status: i32) {
    let path = temp(&format!("{name}.mcap"));
    let mut child = start_logged_run(&path);
    wait_for_moves(&path, &mut child);
    signal(&child, name);
    let out = child.wait_with_output().unwrap();
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(status), "{text}");
    assert!(text.contains("interrupted by a signal"), "{text}");
    let bytes = std::fs::read(&path).unwrap();
    // A complete file: data end, summary, footer, closing magic.
    assert!(bytes.ends_with(b"\x89MCAP0\r\n"));
    let log = Recording::from_bytes(&bytes).unwrap();
    assert_eq!(log.truncated, None);
    assert!(
        !log.moves.is_empty() && log.moves.len() < 6000,
        "{}",
        log.moves.len()
    );
    assert!(
        text.contains(&format!("the {} moves", log.moves.len())),
        "{text}"
    );
    let _ = std::fs::remove_file(&path);
}

#[test]
fn sigint_during_a_logged_run_closes_the_log() {
    interrupted_run_leaves_a_complete_log("INT", 130);
}

#[test]
fn sigterm_during_a_logged_run_closes_the_log() {
    interrupted_run_leaves_a_complete_log("TERM", 130);
}

#[test]
fn after_sigkill_inspect_says_what_was_recovered() {
    let target = temp("KILL.mcap");
    let mut child = start_logged_run(&target);
    let path = wait_for_moves(&target, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
    // Nothing was renamed over the log's path: the killed run's log is its partial file.
    assert!(!target.exists());
    let out = cli(&["inspect", path.to_str().unwrap()]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(text.contains("TRUNCATED"), "{text}");
    assert!(text.contains("recovered"), "{text}");
    let log = Recording::open(&path).unwrap();
    assert!(!log.moves.is_empty());
    assert!(
        text.contains(&format!("{} moves", log.moves.len())),
        "{text}"
    );
    let _ = std::fs::remove_file(&path);
}

/// SIGINT or SIGTERM (`name`) during `identify --mcap`: the log is closed with the periods
/// recorded (summary, footer: the PyPI reader reads it whole), the status is 130, and no
/// model file is written.
fn interrupted_identification_leaves_a_complete_log(name: &str) {
    let path = temp(&format!("identify-{name}.mcap"));
    let model = temp(&format!("identify-{name}.toml"));
    let mut child = Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(["identify", "--out", model.to_str().unwrap(), "--mcap"])
        .arg(&path)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .expect("the twinworm binary starts");
    super::outputs::wait_for_partial(&path, 50_000, &mut child);
    signal(&child, name);
    let out = child.wait_with_output().unwrap();
    let text = stderr(&out);
    assert_eq!(out.status.code(), Some(130), "{text}");
    assert!(text.contains("interrupted by a signal"), "{text}");
    assert!(!model.exists(), "{text}");
    let bytes = std::fs::read(&path).unwrap();
    assert!(bytes.ends_with(b"\x89MCAP0\r\n"));
    let run = twinworm::lab::identify::log::read_run(&bytes).unwrap();
    assert_eq!(run.truncated, None);
    let periods = run.trace.counts.len();
    assert!(periods > 0);
    assert!(
        text.contains(&format!("the {periods} periods recorded")),
        "{periods}: {text}"
    );
    assert!(super::partials(&path).is_empty());
    let _ = std::fs::remove_file(&path);
}

#[test]
fn sigint_during_a_logged_identification_closes_the_log() {
    interrupted_identification_leaves_a_complete_log("INT");
}

#[test]
fn sigterm_during_a_logged_identification_closes_the_log() {
    interrupted_identification_leaves_a_complete_log("TERM");
}
