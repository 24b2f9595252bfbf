//! (b) and (c): `board configure` and `board reproduce` on the QEMU board, on the rigid wheel
//! and on the compliant drive: every move's trajectory hash equals this process's run of the
//! same move with the same `f32` controller (the CLI checks each and counts them), and the log
//! passes `inspect`.

use super::{board_ok, cli, launcher::BoardSim};
use twinworm::{
    lab::model::IdentifiedModel,
    plant::{Params, compliant},
};

/// "`n` of `n` bit-identical" lines of `reproduce`'s stderr: the checked counts.
fn checked(err: &str) -> Vec<(usize, usize)> {
    err.lines()
        .filter_map(|l| {
            let (_, tail) = l.split_once("; ")?;
            let (same, rest) = tail.split_once(" of ")?;
            let (n, _) = rest.split_once(" bit-identical")?;
            Some((same.parse().ok()?, n.parse().ok()?))
        })
        .collect()
}

#[test]
fn board_moves_are_bit_identical_to_this_process_on_both_plants() {
    let Some(sim) = BoardSim::start() else { return };
    let dir = tempfile::tempdir().unwrap();
    board_ok(&sim.port, &["configure", "--watchdog-ms", "2000"]);

    // The rigid wheel, from its true model.
    let rigid = dir.path().join("rigid.toml");
    IdentifiedModel::of_params(&Params::default())
        .save(&rigid)
        .unwrap();
    let rigid = rigid.to_str().unwrap();
    let (out, _) = board_ok(&sim.port, &["configure", "--model", rigid]);
    assert!(out.contains("design: the paper's law"), "{out}");
    assert!(out.contains("uploaded: fuzzy2"), "{out}");
    let (shown, _) = board_ok(&sim.port, &["configure", "--show"]);
    assert!(
        shown.contains("watchdog_ms: 2000"),
        "a design keeps the watchdog: {shown}"
    );
    let log = dir.path().join("rigid.mcap");
    let (out, err) = board_ok(
        &sim.port,
        &[
            "reproduce",
            "--model",
            rigid,
            "--plant",
            "rigid",
            "--targets",
            "1",
            "--repeats",
            "1",
            "--mcap",
            log.to_str().unwrap(),
        ],
    );
    assert!(out.contains("Friction increase"), "{out}");
    assert!(out.starts_with("Table 1, on the board:"), "{out}");
    let counts = checked(&err);
    assert!(
        counts.len() == 1 && counts[0].0 == counts[0].1 && counts[0].1 > 0,
        "{err}"
    );
    let (ok, out, err) = cli(&["inspect", log.to_str().unwrap()]);
    assert!(ok, "{out}{err}");
    assert!(out.contains("fuzzy2"), "{out}");

    // The compliant drive, from its true model: `auto` runs the paper's law and the lag
    // design side by side, every move checked.
    let params = compliant::Params::DEFAULT;
    let model = IdentifiedModel {
        drive: Some(params.drive),
        ..IdentifiedModel::of_params(&params.rigid)
    };
    let drive = dir.path().join("compliant.toml");
    model.save(&drive).unwrap();
    let drive = drive.to_str().unwrap();
    let (out, _) = board_ok(&sim.port, &["configure", "--model", drive]);
    assert!(out.contains("design: the lag compliance filter"), "{out}");
    let (out, err) = board_ok(
        &sim.port,
        &[
            "reproduce",
            "--model",
            drive,
            "--plant",
            "compliant",
            "--targets",
            "1",
            "--repeats",
            "1",
        ],
    );
    assert!(out.contains("side by side"), "{out}");
    let counts = checked(&err);
    assert!(
        counts.len() == 2 && counts.iter().all(|&(same, n)| same == n && n > 0),
        "{err}"
    );
    drop(sim);
}
