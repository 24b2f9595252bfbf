//! (d): the board's faults, each provoked as it would happen: the host killed mid-move, a
//! line that corrupts and drops bytes, and settings that must be refused.

use super::{board_ok, cli, launcher::BoardSim, proxy::Proxy};
use std::{
    io::Read,
    process::{Command, Stdio},
    thread,
    time::{Duration, Instant},
};
use twinworm::{
    lab::{
        board::{Board, design},
        experiment::{ControllerKind, Controllers},
        model::IdentifiedModel,
    },
    link::{
        host::{Client, HostError},
        settings::{ControllerSettings, Settings},
        wire::{Command as Request, Fault, State},
    },
    plant::Params,
};

/// Opens `port` through a bad line: the handshake is retried, for up to 20 s, until one
/// gets through.
fn connect_through(port: &str) -> Option<Client> {
    let deadline = Instant::now() + Duration::from_secs(20);
    while Instant::now() < deadline {
        if let Ok(client) = Client::open(port, Board::BAUD) {
            return Some(client);
        }
        thread::sleep(Duration::from_millis(100));
    }
    None
}

/// Opens `port`, retrying for a few seconds while QEMU takes the last connection down; its
/// requests wait up to 30 s, as a loaded machine may starve QEMU.
fn connect(port: &str) -> Client {
    let deadline = Instant::now() + Duration::from_secs(10);
    loop {
        match Client::open(port, Board::BAUD) {
            Ok(mut c) => {
                c.timeout = Duration::from_secs(30);
                return c;
            }
            Err(_) if Instant::now() < deadline => {
                thread::sleep(Duration::from_millis(100));
            }
            Err(e) => panic!("cannot reconnect to the board: {e}"),
        }
    }
}

#[test]
fn a_host_killed_mid_move_leaves_the_board_stopped_with_link_lost() {
    let Some(sim) = BoardSim::start() else { return };
    // A 5 s move of 20°, watched: its live line on stderr says the move is under way.
    let mut host = Command::new(env!("CARGO_BIN_EXE_twinworm"))
        .args([
            "board",
            "--port",
            &sim.port,
            "watch",
            "--target-deg",
            "20",
            "--window",
            "5",
        ])
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut stderr = host.stderr.take().unwrap();
    let mut seen = Vec::new();
    let mut buf = [0u8; 256];
    while !String::from_utf8_lossy(&seen).contains("torque") {
        let n = stderr.read(&mut buf).unwrap();
        assert!(
            n > 0,
            "the move never started: {}",
            String::from_utf8_lossy(&seen)
        );
        seen.extend_from_slice(&buf[..n]);
    }
    host.kill().unwrap(); // SIGKILL: no goodbye, no stop
    host.wait().unwrap();
    // Any frame is a heartbeat, so a host back within the watchdog's time would keep the move
    // going: come back well after it (30 times it, as a QEMU starved by a loaded machine runs
    // its periods slower than the host's clock).
    thread::sleep(Duration::from_secs(3));

    let mut client = connect(&sim.port);
    let status = client.status().unwrap();
    let latched = status.fault.expect("a latched fault after the host died");
    let Fault::LinkLost {
        last_heard,
        timeout_ms,
    } = latched.fault
    else {
        panic!("{latched:?}");
    };
    assert_eq!(timeout_ms, 100, "the default watchdog");
    assert_eq!(
        latched.at.wrapping_sub(last_heard),
        100,
        "stopped 100 periods (100 ms) after the last frame"
    );
    assert_eq!(status.state, State::Idle);
    assert_eq!(
        status.torque, 0.0,
        "the board is at zero torque: {status:?}"
    );
    drop(client);

    // `info` reports it; nothing runs until `clear`.
    let (out, _) = board_ok(&sim.port, &["info"]);
    assert!(out.contains("link lost"), "{out}");
    let (ok, _, err) = cli(&["board", "--port", &sim.port, "move", "--target-deg", "1"]);
    assert!(!ok && err.contains("fault is latched"), "{err}");
    board_ok(&sim.port, &["clear"]);
    let (out, _) = board_ok(&sim.port, &["move", "--target-deg", "1"]);
    assert!(out.contains("final error"), "{out}");
    drop(sim);
}

#[test]
fn a_corrupting_line_is_counted_and_never_reaches_a_sample() {
    let Some(sim) = BoardSim::start() else { return };
    let proxy = Proxy::start(&sim.port);
    let dir = tempfile::tempdir().unwrap();
    board_ok(&proxy.port, &["configure", "--watchdog-ms", "2000"]);
    let model = dir.path().join("rigid.toml");
    IdentifiedModel::of_params(&Params::default())
        .save(&model)
        .unwrap();
    let model = model.to_str().unwrap();
    let log = dir.path().join("harmed.mcap");
    let reproduce = |port: &str, log: &str| {
        cli(&[
            "board",
            "--port",
            port,
            "--quiet",
            "reproduce",
            "--model",
            model,
            "--plant",
            "rigid",
            "--targets",
            "1",
            "--repeats",
            "1",
            "--mcap",
            log,
        ])
    };

    // A bad line from the board while it streams: a bit flipped in one byte of 4000 and a
    // byte dropped in one of 8000 (the samples are about 7 kB/s at 1 kHz).
    proxy.harm.from_board.set(4000, 8000);
    let (ok, out, err) = reproduce(&proxy.port, log.to_str().unwrap());
    eprintln!(
        "harmed run: from the board {:?} (bits flipped, bytes dropped); ok {ok}; {}",
        proxy.harm.from_board.harmed(),
        err.lines().last().unwrap_or("")
    );
    if ok {
        // Every move arrived whole: each was checked against this process, bit for bit.
        assert!(err.contains("bit-identical"), "{out}{err}");
    } else {
        // A clear error naming what was happening, never a panic.
        assert!(err.contains("error: "), "{err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    // A host that stays connected a while through a line that harms what it sends: a bit
    // flipped in one byte of 100 hits its heartbeats (8 bytes every 20 ms), which the board
    // must count and drop.
    proxy.harm.to_board.set(100, 0);
    {
        let idle = connect_through(&proxy.port);
        assert!(
            idle.is_some(),
            "no handshake got through a line that harms one byte in 100"
        );
        thread::sleep(Duration::from_secs(2));
    }
    let (flipped, _) = proxy.harm.to_board.harmed();
    assert!(flipped > 0, "the line harmed none of the idle host's bytes");
    // Whatever arrived is in the log, footer written; every move in it was checked first. A
    // run that failed before its first move (a request lost on the way) has no log at all.
    if log.exists() {
        let (ok_log, out_log, err_log) = cli(&["inspect", log.to_str().unwrap()]);
        assert!(ok_log, "{out_log}{err_log}");
    } else {
        assert!(!ok && err.contains("while"), "a run without a log: {err}");
    }

    // Healed: the board counted the harmed frames, and the session recovers.
    proxy.harm.heal();
    let (info, _) = board_ok(&proxy.port, &["info"]);
    let mut client = connect(&proxy.port);
    let status = client.status().unwrap();
    assert!(
        status.link.crc_errors + status.link.malformed > 0,
        "the board counted no bad frame: {info}"
    );
    if status.fault.is_some() {
        client.request(Request::ClearFault, "clearing").unwrap();
    }
    drop(client);
    let healed = dir.path().join("healed.mcap");
    let (ok, out, err) = reproduce(&proxy.port, healed.to_str().unwrap());
    assert!(ok && err.contains("bit-identical"), "{out}{err}");
    drop(proxy);
    drop(sim);
}

#[test]
fn bad_settings_are_refused_by_field_and_the_old_ones_kept() {
    let Some(sim) = BoardSim::start() else { return };
    let mut client = connect(&sim.port);
    let model = IdentifiedModel::of_params(&Params::default());
    let d = design(&model, &Params::default(), &Controllers::default(), None).unwrap();
    let good = d.settings(ControllerKind::Fuzzy2, None);
    client
        .request(Request::SetSettings(good), "configuring")
        .unwrap();
    let refused = |client: &mut Client, bad: Settings| -> String {
        match client.request(Request::SetSettings(bad), "configuring") {
            Err(HostError::Refused(_, why)) => why,
            other => panic!("{bad:?} was not refused: {other:?}"),
        }
    };

    // A NaN gain: the PD's natural frequency, which sets Kp0.
    let mut nan = good;
    if let ControllerSettings::Fuzzy2(c) = &mut nan.controller {
        c.pd.omega_n = f32::NAN;
    }
    let why = refused(&mut client, nan);
    assert!(why.contains("omega_n") && why.contains("finite"), "{why}");
    // An unstable PDF pole: 1000 rad/s at 1 ms (the sampled loop's limit is 418 rad/s).
    let why = refused(&mut client, d.settings(ControllerKind::Pdf, Some(1000.0)));
    assert!(why.contains("pole") && why.contains("unstable"), "{why}");
    // A fuzzy gain bound above the identified limit.
    let mut above = good;
    if let ControllerSettings::Fuzzy2(c) = &mut above.controller {
        c.kp_max_ratio = 2.0 * good.gain_limit;
    }
    let why = refused(&mut client, above);
    assert!(why.contains("kp_max_ratio"), "{why}");

    assert_eq!(
        client.settings().unwrap(),
        good,
        "the old settings are kept"
    );
    drop(client);
    drop(sim);
}
