//! (a) and (c): `board identify` on the QEMU board gives the model this process gives for the
//! same simulated table with the board's float, bit for bit, and agrees with the host's own
//! `f64` identification within the accuracy `identify` states; its log replays to the same
//! model and passes `inspect`.

use super::{board_ok, cli, launcher::BoardSim};
use twinworm::{
    control::{job::Setup, sim::Sim},
    lab::{
        identify::{self, Config},
        model::IdentifiedModel,
        rig::HardwareRig,
    },
    plant::{Params, Plant, Profile},
};

/// The QEMU board's setup: the default table's period, encoder and torque limit (its
/// capabilities say so; `board info` prints them).
fn board_setup(params: &Params) -> Setup {
    Setup {
        period: params.period,
        rad_per_count: core::f64::consts::TAU / f64::from(params.encoder.counts_per_rev),
        torque_limit: params.actuator.torque_limit,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

fn means(m: &IdentifiedModel) -> [(&'static str, &Profile); 4] {
    [
        ("worm A static", &m.worm_a.static_friction),
        ("worm A dynamic", &m.worm_a.dynamic_friction),
        ("worm B static", &m.worm_b.static_friction),
        ("worm B dynamic", &m.worm_b.dynamic_friction),
    ]
}

#[test]
fn board_identify_gives_the_model_of_this_process() {
    let Some(sim) = BoardSim::start() else { return };
    let dir = tempfile::tempdir().unwrap();
    let model_path = dir.path().join("board.toml");
    let log_path = dir.path().join("board.mcap");
    let (model, log) = (model_path.to_str().unwrap(), log_path.to_str().unwrap());
    let (info, _) = board_ok(&sim.port, &["info"]);
    assert!(info.contains("simulated table"), "{info}");
    board_ok(&sim.port, &["configure", "--watchdog-ms", "2000"]);
    let (out, err) = board_ok(
        &sim.port,
        &[
            "identify", "--plant", "rigid", "--seed", "1", "--quick", "--out", model, "--mcap", log,
        ],
    );
    assert!(out.contains("inertia J"), "{out}");
    assert!(err.contains("identified through the board"), "{err}");
    assert!(!err.contains("warning"), "a trusted model: {err}");
    let on_board = IdentifiedModel::load(&model_path).unwrap();

    // The same jobs on the same simulated table in this process, in the board's f32.
    let params = Params::default();
    let setup = board_setup(&params);
    let config = Config::for_setup(&setup, None).quick();
    let mut table = Sim::new(Plant::new(params, 1).unwrap());
    let mut rig = HardwareRig::<f32, _, _>::new(&mut table, setup, None);
    let here = identify::run_on(&mut rig, &config, None).unwrap();
    let same_path = dir.path().join("here.toml");
    here.model.save(&same_path).unwrap();
    assert_eq!(
        std::fs::read_to_string(&model_path).unwrap(),
        std::fs::read_to_string(&same_path).unwrap(),
        "the board's model differs from this process's with the board's float"
    );

    // The host's own identification, in f64: within the accuracy identify states (J to 2 %,
    // each friction profile's mean to 5 %, docs/design.md §5.3), and both near the truth.
    let host = identify::run_on_sim(&params, 1, &config, None)
        .unwrap()
        .model;
    let truth = IdentifiedModel::of_params(&params);
    eprintln!(
        "J: board {:.6}, host f64 {:.6}, true {:.6} kg·m²",
        on_board.inertia, host.inertia, truth.inertia
    );
    assert!(rel(on_board.inertia, host.inertia) < 0.02);
    assert!(rel(on_board.inertia, truth.inertia) < 0.02);
    for (((name, b), (_, h)), (_, t)) in means(&on_board)
        .into_iter()
        .zip(means(&host))
        .zip(means(&truth))
    {
        eprintln!(
            "{name}: board {:.4}, host f64 {:.4}, true {:.4} N·m",
            b.mean(),
            h.mean(),
            t.mean()
        );
        assert!(rel(b.mean(), h.mean()) < 0.05, "{name}");
        assert!(rel(b.mean(), t.mean()) < 0.05, "{name}");
    }

    // (c) The log: `inspect` reads it, `identify --from-mcap` replays it to the same model.
    let (ok, out, err) = cli(&["inspect", log]);
    assert!(ok, "{out}{err}");
    let replayed = dir.path().join("replayed.toml");
    let (ok, out, err) = cli(&[
        "identify",
        "--from-mcap",
        log,
        "--out",
        replayed.to_str().unwrap(),
    ]);
    assert!(ok, "{out}{err}");
    assert_eq!(
        std::fs::read_to_string(&model_path).unwrap(),
        std::fs::read_to_string(&replayed).unwrap(),
        "the board's log replays to another model"
    );
    drop(sim);
}
