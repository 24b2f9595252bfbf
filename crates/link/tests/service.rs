//! The board's service and the host's client, end to end over an in-memory byte stream: the
//! board's two halves run in a thread of their own at about 1 kHz, on the simulated table.

use std::{
    collections::VecDeque,
    io,
    sync::{
        Arc, Mutex,
        atomic::{AtomicBool, AtomicU32, Ordering},
    },
    thread,
    time::{Duration, Instant},
};
use twinworm_control::{
    job::{Job, MoveJob, Setup},
    primitive::Hold,
    sim::Sim,
};
use twinworm_link::{
    board::{
        Control, Link, Port, Queues, Shared, Table,
        sim::SimTable,
        store::{FlashStore, RamFlash},
    },
    host::{Client, HostError, JobEvent, Transport},
    settings::Settings,
    wire::{Capabilities, Command, Ending, Fault, Float, Source, State},
};
use twinworm_plant::{Params, Plant};

type Pipe = Arc<Mutex<VecDeque<u8>>>;

/// The host's end of an in-memory link.
struct HostEnd {
    to_board: Pipe,
    from_board: Pipe,
}

impl Transport for HostEnd {
    fn read(&mut self, buf: &mut [u8], deadline: Instant) -> io::Result<usize> {
        loop {
            {
                let mut q = self.from_board.lock().unwrap();
                if !q.is_empty() {
                    let n = buf.len().min(q.len());
                    for slot in buf.iter_mut().take(n) {
                        *slot = q.pop_front().unwrap();
                    }
                    return Ok(n);
                }
            }
            if Instant::now() >= deadline {
                return Ok(0);
            }
            thread::sleep(Duration::from_micros(200));
        }
    }

    fn write(&mut self, bytes: &[u8], _: Instant) -> io::Result<()> {
        self.to_board.lock().unwrap().extend(bytes);
        Ok(())
    }

    fn try_clone(&self) -> io::Result<Box<dyn Transport>> {
        Ok(Box::new(Self {
            to_board: self.to_board.clone(),
            from_board: self.from_board.clone(),
        }))
    }
}

/// The board's end.
struct BoardEnd {
    to_board: Pipe,
    from_board: Pipe,
}

impl Port for BoardEnd {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        let mut q = self.to_board.lock().unwrap();
        let n = buf.len().min(q.len());
        for slot in buf.iter_mut().take(n) {
            *slot = q.pop_front().unwrap();
        }
        n
    }

    fn write(&mut self, bytes: &[u8]) -> usize {
        self.from_board.lock().unwrap().extend(bytes);
        bytes.len()
    }
}

fn caps() -> Capabilities {
    Capabilities {
        float: Float::F32,
        period_ns: 1_000_000,
        counts_per_rev: 200_000,
        motor_counts_per_rev: 0,
        torque_limit: 180.0,
        simulated: false,
        sample_capacity: 255,
    }
}

/// Runs a board in a thread until `stop`; returns the host's client, its line, and the
/// periods the board has run (the test's view of board time).
fn board(stop: Arc<AtomicBool>) -> (Client, HostEnd, Arc<AtomicU32>, thread::JoinHandle<()>) {
    let board_ticks = Arc::new(AtomicU32::new(0));
    let published = board_ticks.clone();
    let to_board: Pipe = Arc::default();
    let from_board: Pipe = Arc::default();
    let mut port = BoardEnd {
        to_board: to_board.clone(),
        from_board: from_board.clone(),
    };
    let handle = thread::spawn(move || {
        let mut table = Table::new();
        let shared = Shared::new();
        let mut queues = Queues::<256>::new();
        let (c, l) = queues.split();
        let hw = SimTable::rigid(Params::default(), 1).unwrap();
        let mut control = Control::new(hw, &caps(), Settings::default(), c, &shared);
        let mut store = FlashStore::new(RamFlash::<1024, 2>::new(), 0..2048).unwrap();
        let mut link = Link::new(
            "test board",
            caps(),
            (Settings::default(), Source::Defaults),
            l,
            &shared,
            &mut table,
        )
        .with_store(&mut store);
        let mut next = Instant::now();
        while !stop.load(Ordering::Relaxed) {
            let now = Instant::now();
            if now >= next {
                // A period missed is missed, as a timer interrupt's would be.
                control.tick();
                published.store(shared.ticks(), Ordering::Relaxed);
                next = now + Duration::from_millis(1);
            }
            link.poll(&mut port);
            thread::yield_now();
        }
    });
    let line = HostEnd {
        to_board: to_board.clone(),
        from_board: from_board.clone(),
    };
    let client = Client::over(Box::new(HostEnd {
        to_board,
        from_board,
    }))
    .unwrap();
    (client, line, board_ticks, handle)
}

#[test]
fn a_job_streams_every_period_and_matches_the_same_job_in_process() {
    let stop = Arc::new(AtomicBool::new(false));
    let (mut client, _line, _ticks, handle) = board(stop.clone());
    assert_eq!(client.info().firmware_name(), "test board");

    let job = Job::Hold(Hold { ticks: 300 });
    client
        .request(Command::Start(job.clone()), "starting a hold")
        .unwrap();
    let mut samples = Vec::new();
    let finished = loop {
        match client.next_event(Duration::from_secs(2)).unwrap() {
            Some(JobEvent::Samples { samples: s, .. }) => samples.extend(s),
            Some(JobEvent::Finished(f)) => break f,
            None => panic!("no event"),
        }
    };
    assert_eq!(samples.len(), 300, "{finished:?}");
    assert_eq!((finished.ticks, finished.dropped), (300, 0));
    assert_eq!(
        finished.end,
        Ending::Job(twinworm_control::job::End::Completed)
    );
    // The same job on the same table in this process: the same hash.
    let mut sim = Sim::new(Plant::new(Params::default(), 1).unwrap());
    let setup = Setup {
        period: 1e-3,
        rad_per_count: caps().rad_per_count(),
        torque_limit: 180.0,
    };
    let mut running = twinworm_control::job::Running::<f32>::start(&job, &setup).unwrap();
    let mut runner = twinworm_control::run::Runner::default();
    let outcome = loop {
        if let twinworm_control::job::Ticked::Finished(o) = running.tick(
            &mut sim,
            &mut runner,
            &mut twinworm_control::job::NoController,
            &[],
        ) {
            break o;
        }
    };
    assert_eq!(outcome.hash, finished.hash);
    stop.store(true, Ordering::Relaxed);
    handle.join().unwrap();
}

#[test]
fn refused_settings_name_the_field_and_keep_the_old_ones() {
    let stop = Arc::new(AtomicBool::new(false));
    let (mut client, _line, _ticks, handle) = board(stop.clone());
    let bad = Settings {
        watchdog_ms: 5,
        ..Settings::default()
    };
    let e = client
        .request(Command::SetSettings(bad), "setting the watchdog")
        .unwrap_err();
    assert!(
        matches!(&e, HostError::Refused(_, why) if why.contains("settings.watchdog_ms")),
        "{e}"
    );
    assert_eq!(client.settings().unwrap(), Settings::default());
    stop.store(true, Ordering::Relaxed);
    handle.join().unwrap();
}

#[test]
fn settings_are_saved_only_while_no_job_runs() {
    let stop = Arc::new(AtomicBool::new(false));
    let (mut client, _line, _ticks, handle) = board(stop.clone());
    client
        .request(
            Command::Start(Job::Hold(Hold { ticks: 300 })),
            "starting a hold",
        )
        .unwrap();
    let e = client
        .request(Command::SaveSettings, "saving the settings")
        .unwrap_err();
    assert!(
        matches!(&e, HostError::Refused(_, why) if why.contains("only while no job runs")),
        "{e}"
    );
    assert_eq!(client.status().unwrap().settings, Source::Defaults);
    // Once the job and its samples are out, the same request writes the record.
    loop {
        match client.next_event(Duration::from_secs(2)).unwrap() {
            Some(JobEvent::Finished(_)) => break,
            Some(JobEvent::Samples { .. }) => {}
            None => panic!("no event"),
        }
    }
    client
        .request(Command::SaveSettings, "saving the settings")
        .unwrap();
    assert_eq!(client.status().unwrap().settings, Source::Flash);
    stop.store(true, Ordering::Relaxed);
    handle.join().unwrap();
}

#[test]
fn a_silent_host_trips_the_watchdog_and_only_a_clear_re_arms() {
    let stop = Arc::new(AtomicBool::new(false));
    let (mut client, line, ticks, handle) = board(stop.clone());
    // A move of 10° (5556 counts) over 5 s: torque on the table when the host goes.
    client
        .request(
            Command::Start(Job::Move(MoveJob {
                target: 5_556,
                ticks: 5_000,
            })),
            "starting a move",
        )
        .unwrap();
    let moving = Instant::now() + Duration::from_secs(60);
    loop {
        let s = client.status().unwrap();
        if matches!(s.state, State::Running { tick, .. } if tick >= 20) {
            assert!(s.torque != 0.0, "the move drives the table: {s:?}");
            break;
        }
        assert!(Instant::now() < moving, "the move does not run: {s:?}");
    }
    drop(client); // the host is gone: no more heartbeats
    // Wait 300 periods of board time (however long the machine takes to run them).
    let from = ticks.load(Ordering::Relaxed);
    let give_up = Instant::now() + Duration::from_secs(60);
    while ticks.load(Ordering::Relaxed).wrapping_sub(from) < 300 {
        assert!(Instant::now() < give_up, "the board thread does not run");
        thread::sleep(Duration::from_millis(5));
    }
    let mut client = Client::over(Box::new(line)).unwrap();
    let status = client.status().unwrap();
    let latched = status.fault.expect("a latched fault");
    let Fault::LinkLost {
        last_heard,
        timeout_ms,
    } = latched.fault
    else {
        panic!("{latched:?}");
    };
    assert_eq!(timeout_ms, 100);
    assert_eq!(
        latched.at - last_heard,
        100,
        "tripped 100 periods after the last frame"
    );
    assert_eq!(
        status.torque, 0.0,
        "the watchdog stopped the table: {status:?}"
    );
    assert_eq!(status.state, State::Idle);
    let e = client
        .request(
            Command::Start(Job::Hold(Hold { ticks: 5 })),
            "starting again",
        )
        .unwrap_err();
    assert!(e.to_string().contains("fault is latched"), "{e}");
    client.request(Command::ClearFault, "clearing").unwrap();
    assert!(client.status().unwrap().fault.is_none());
    stop.store(true, Ordering::Relaxed);
    handle.join().unwrap();
}
