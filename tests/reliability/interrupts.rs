//! Logs that survive: SIGINT and SIGTERM during `reproduce --mcap` close the log (last
//! chunk, summary, footer); after SIGKILL, `inspect` says what was recovered.

use super::{cli, stderr, temp};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};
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

/// Waits until the log at `path` holds more than its configuration (a few moves written).
fn wait_for_moves(path: &std::path::Path, child: &mut Child) {
    let started = Instant::now();
    while std::fs::metadata(path).map_or(0, |m| m.len()) < 200_000 {
        assert!(
            child.try_wait().unwrap().is_none(),
            "the run ended before it was signalled"
        );
        assert!(
            started.elapsed() < Duration::from_secs(300),
            "no moves logged"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn signal(child: &Child, name: &str) {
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
    let path = temp("KILL.mcap");
    let mut child = start_logged_run(&path);
    wait_for_moves(&path, &mut child);
    child.kill().unwrap();
    child.wait().unwrap();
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
