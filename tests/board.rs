//! The board over its link: the QEMU board of `scripts/board-sim` (the board service on an
//! emulated Cortex-M4F, the simulated table behind its `Hardware`) driven by the CLI and the
//! library exactly as a user drives a real one.
//!
//! Each test starts its own board ([`BoardSim`]) and stops it when it ends, also on failure.
//! QEMU runs with `-icount shift=0,sleep=on` (see `scripts/board-sim`): the board's 1 kHz and
//! its watchdog are the host's milliseconds while QEMU has a core, and slow down (never speed
//! up) when a loaded machine starves it. The tests that run long jobs still set a 2 s watchdog
//! first (`board configure --watchdog-ms`) and a 30 s reply timeout, so a host stalled by a
//! loaded machine trips neither; the watchdog test keeps the
//! default 100 ms. Without `qemu-system-arm` the tests say so on stderr and pass without
//! running (`scripts/test` installs it first, as for `tests/firmware.rs`).

mod faults;
mod identify;
mod launcher;
mod proxy;
mod table;

use std::process::Command;

/// Runs the `twinworm` binary; its success, stdout and stderr.
fn cli(args: &[&str]) -> (bool, String, String) {
    let out = Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(args)
        .output()
        .expect("the twinworm binary runs");
    (
        out.status.success(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

/// `twinworm board --port PORT --quiet ARGS…`, which must succeed; its stdout and stderr.
fn board_ok(port: &str, args: &[&str]) -> (String, String) {
    let mut all = vec!["board", "--port", port, "--timeout", "30", "--quiet"];
    all.extend_from_slice(args);
    let (ok, out, err) = cli(&all);
    assert!(
        ok,
        "twinworm {}\nstdout:\n{out}\nstderr:\n{err}",
        all.join(" ")
    );
    (out, err)
}
