//! Reliability: hostile inputs at every boundary give a clear error or the right answer, never
//! a panic, an abort, a hang or an unbounded allocation; logs survive interrupts.

mod cli_limits;
mod corrupt_logs;
mod interrupts;
mod outputs;
mod validation;

use std::path::PathBuf;
use std::process::{Command, Output};

/// A fresh path in the temporary directory for this test process.
pub fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!(
        "twinworm-reliability-{}-{name}",
        std::process::id()
    ))
}

/// The partial files of an output at `path` (`NAME.XXXXXX.part` beside `NAME`): what a
/// command writes into until its output is complete.
pub fn partials(path: &std::path::Path) -> Vec<PathBuf> {
    let (Some(dir), Some(name)) = (path.parent(), path.file_name()) else {
        return Vec::new();
    };
    let prefix = format!("{}.", name.to_string_lossy());
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .map(|entries| {
            entries
                .filter_map(Result::ok)
                .map(|e| e.path())
                .filter(|p| {
                    p.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .is_some_and(|n| n.starts_with(&prefix) && n.ends_with(".part"))
                })
                .collect()
        })
        .unwrap_or_default();
    found.sort();
    found
}

/// Runs the `twinworm` binary with `args`.
pub fn cli(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(args)
        .output()
        .expect("the twinworm binary runs")
}

/// Stderr of a run as text.
pub fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Asserts that the process ended by itself with status 1 (a reported error, not a signal or
/// a panic's 101) and that stderr names every one of `words`.
pub fn assert_refused(out: &Output, words: &[&str]) {
    let text = stderr(out);
    assert_eq!(
        out.status.code(),
        Some(1),
        "status {:?}: {text}",
        out.status
    );
    assert!(!text.contains("panicked"), "{text}");
    for w in words {
        assert!(text.contains(w), "`{w}` missing from: {text}");
    }
}
