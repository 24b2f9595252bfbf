//! `twinworm fuzzy` on hostile files and arguments: a clear error naming the input and its
//! range, or the right answer, within a second or two.

use std::time::{Duration, Instant};

use crate::reliability::{assert_refused, cli, temp};

/// Runs the CLI and checks it took less than `seconds`.
fn timed(args: &[&str], seconds: f64) -> std::process::Output {
    let t = Instant::now();
    let out = cli(args);
    assert!(
        t.elapsed() < Duration::from_secs_f64(seconds),
        "{args:?} took {:?}",
        t.elapsed()
    );
    out
}

#[test]
fn an_endless_or_huge_fuzzy_file_is_refused_while_reading() {
    let out = timed(&["fuzzy", "eval", "/dev/zero"], 5.0);
    assert_refused(&out, &["/dev/zero", "longer than 1048576 bytes"]);
    let big = temp("big.fll");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len(200_000_000))
        .unwrap();
    let path = big.to_string_lossy().into_owned();
    let out = timed(&["fuzzy", "surface", &path], 5.0);
    assert_refused(&out, &[&path, "longer than 1048576 bytes"]);
    let _ = std::fs::remove_file(big);
}
