//! A board in this process, for the tests: the board's service of `twinworm-link` (its control
//! half at 1 kHz, its link half between periods) over a TCP socket on loopback, standing on
//! the simulated rigid wheel but reporting real hardware (it refuses simulator commands as a
//! real board does). `pytwinworm._testing.serve_board()` starts one and gives its port.

use std::io::{ErrorKind, Read, Write};
use std::net::{TcpListener, TcpStream};
use std::thread;
use std::time::{Duration, Instant};
use twinworm_control::hw::{ErrorType, Hardware};
use twinworm_link::{
    board::{Control, Link, Port, Queues, Shared, Simulate, Table, sim::SimTable},
    settings::Settings,
    wire::{Capabilities, Float, Source},
};
use twinworm_plant::Params;

/// The simulated wheel behind a board that says it drives real hardware: simulator commands
/// are refused, as on a real board.
struct Real(SimTable);

impl ErrorType for Real {
    type Error = twinworm_control::hw::ErrorKind;
}

impl Hardware<f32> for Real {
    fn read_counts(&mut self) -> Result<i64, Self::Error> {
        self.0.read_counts()
    }
    fn write_torque(&mut self, torque_nm: f32) -> Result<(), Self::Error> {
        self.0.write_torque(torque_nm)
    }
}

impl Simulate for Real {}

/// The connection, as the board's port: what has arrived, and what the socket takes now.
struct Socket {
    stream: TcpStream,
    closed: bool,
}

impl Port for Socket {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        match self.stream.read(buf) {
            Ok(0) => {
                self.closed = true;
                0
            }
            Ok(n) => n,
            Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => 0,
            Err(_) => {
                self.closed = true;
                0
            }
        }
    }

    fn write(&mut self, bytes: &[u8]) -> usize {
        match self.stream.write(bytes) {
            Ok(n) => n,
            Err(e) if e.kind() == ErrorKind::WouldBlock || e.kind() == ErrorKind::Interrupted => 0,
            Err(_) => {
                self.closed = true;
                0
            }
        }
    }
}

/// The board's capabilities: the default table's, as real hardware.
fn capabilities() -> Capabilities {
    let p = Params::DEFAULT;
    Capabilities {
        float: Float::F32,
        period_ns: (p.period * 1e9).round() as u32,
        counts_per_rev: p.encoder.counts_per_rev,
        motor_counts_per_rev: 0,
        torque_limit: p.actuator.torque_limit,
        simulated: false,
        sample_capacity: 255,
    }
}

/// Serves one connection on `stream` until the host closes it.
fn serve(stream: TcpStream) -> std::io::Result<()> {
    stream.set_nonblocking(true)?;
    let _ = stream.set_nodelay(true);
    let mut port = Socket {
        stream,
        closed: false,
    };
    let hw = SimTable::rigid(Params::DEFAULT, 1).map_err(std::io::Error::other)?;
    let caps = capabilities();
    let mut table = Table::new();
    let shared = Shared::new();
    let mut queues = Queues::<256>::new();
    let (control_ends, link_ends) = queues.split();
    let settings = Settings::default();
    let mut control = Control::new(Real(hw), &caps, settings, control_ends, &shared);
    let mut link = Link::new(
        "in-process test board",
        caps,
        (settings, Source::Defaults),
        link_ends,
        &shared,
        &mut table,
    );
    let period = Duration::from_nanos(u64::from(caps.period_ns));
    let mut next = Instant::now();
    while !port.closed {
        let now = Instant::now();
        if now >= next {
            // A period missed is missed, as a timer interrupt's would be.
            control.tick();
            next = now + period;
        }
        link.poll(&mut port);
        thread::sleep(Duration::from_micros(100));
    }
    Ok(())
}

/// Starts a board on a free port of 127.0.0.1 (one connection, then it ends); returns the
/// port.
///
/// # Errors
/// No port could be bound.
pub fn start() -> std::io::Result<u16> {
    let listener = TcpListener::bind("127.0.0.1:0")?;
    let port = listener.local_addr()?.port();
    thread::Builder::new()
        .name("twinworm-test-board".into())
        .spawn(move || {
            if let Ok((stream, _)) = listener.accept() {
                let _ = serve(stream);
            }
        })?;
    Ok(port)
}

/// Test support: starts a board in this process that reports real hardware (it refuses
/// simulator commands), serving one connection on 127.0.0.1; returns its port
/// (``Board(f"tcp:127.0.0.1:{port}")``).
#[pyo3::pyfunction]
pub fn serve_board() -> pyo3::PyResult<u16> {
    start().map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("serving a test board: {e}")))
}
