//! MCAP telemetry end to end: a logged Table 1 read back, and the CLI's logs inspected.

use std::{path::PathBuf, process::Command};
use twinworm::lab::{
    experiment::{self, ControllerKind, Controllers, Protocol},
    log::{self, RunConfig},
};
use twinworm::mcap::{McapSink, read::Recording};
use twinworm::plant::Params;

/// Ticks of the default 1.5 s window.
const TICKS: usize = twinworm::control::sim::PAPER_WINDOW_TICKS as usize;

/// A fresh path in the temporary directory for this test process.
fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("twinworm-{}-{name}", std::process::id()))
}

fn cli(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args(args)
        .output()
        .expect("the twinworm binary runs")
}

#[test]
fn a_logged_table_holds_every_move_and_sample_of_the_table() {
    let protocol = Protocol {
        targets_per_class: 1,
        repeats: 2,
        ..Protocol::default()
    };
    let params = Params::default();
    let table = experiment::run_table_with_design(
        &params,
        &params,
        &Controllers::default(),
        &protocol,
        &|| {},
    )
    .unwrap();
    // The same plan, every move run once more into the log.
    let controllers = Controllers::default().designed_for(&params);
    let plan = experiment::TablePlan::new(&params, &params, &controllers, &protocol).unwrap();
    assert_eq!(plan.controllers.pdf.pole, table.pdf_pole);
    let path = temp("table.mcap");
    let config = RunConfig::new("test").with_plant(&params);
    let mut sink = McapSink::create(&path, &config).unwrap();
    let results = log::log_table(&mut sink, &params, &plan, &protocol, &|| {}).unwrap();
    sink.finish().unwrap().persist().unwrap();
    // The logged moves give the same table as the unlogged run.
    assert_eq!(plan.table(&results, &protocol, params.period), table);
    let log = Recording::open(&path).unwrap();
    std::fs::remove_file(&path).unwrap();

    let moves = experiment::move_count(&protocol) as usize;
    assert_eq!((results.len(), log.moves.len()), (moves, moves));
    assert_eq!(log.truncated, None);
    assert_eq!(log.samples.len(), moves * TICKS);
    for (k, s) in log.samples.iter().enumerate() {
        assert_eq!(
            (s.move_index as usize, s.tick as usize),
            (k / TICKS, k % TICKS)
        );
    }
    assert!(log.samples.windows(2).all(|w| w[0].time < w[1].time));
    // The logged moves are the table's moves: same statistics, row by row.
    for row in &table.rows {
        let class = serde_json::to_value(row.class).unwrap();
        let errors: Vec<i64> = log
            .moves
            .iter()
            .filter(|m| {
                m.controller == row.controller.name() && m.class.as_deref() == class.as_str()
            })
            .map(|m| m.final_error)
            .collect();
        let stats = experiment::Stats::from_errors(&errors);
        assert_eq!(stats.moves, row.stats.moves, "{row:?}");
        assert_eq!(stats.mean, row.stats.mean, "{row:?}");
        assert_eq!(stats.max_abs, row.stats.max_abs, "{row:?}");
    }
    assert!(
        ControllerKind::ALL
            .iter()
            .all(|k| log.moves.iter().any(|m| m.controller == k.name()))
    );
}

#[test]
fn the_cli_writes_a_log_that_inspect_summarises() {
    let path = temp("simulate.mcap");
    let p = path.to_str().unwrap();
    let out = cli(&["simulate", "--controller", "pdf", "--mcap", p]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = cli(&["inspect", p]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8_lossy(&out.stdout);
    for needle in [
        "/twinworm/sample",
        "/twinworm/move",
        "/twinworm/config",
        "moves: 1",
        "time span: 0.000 s to 1.500 s",
        "run: simulate",
    ] {
        assert!(text.contains(needle), "`{needle}` missing from:\n{text}");
    }
    assert!(text.contains(&format!(" {TICKS} ")), "{text}");
    assert!(!text.contains("TRUNCATED"), "{text}");

    // A copy cut short still inspects, and says so.
    let bytes = std::fs::read(&path).unwrap();
    let cut = temp("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() - 100]).unwrap();
    let out = cli(&["inspect", cut.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("TRUNCATED"));

    // Not an MCAP file at all: a clear error.
    std::fs::write(&cut, b"# not a log\n").unwrap();
    let out = cli(&["inspect", cut.to_str().unwrap()]);
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("not an MCAP file"), "{err}");
    std::fs::remove_file(&cut).unwrap();
    std::fs::remove_file(&path).unwrap();
}
