//! The host's client of a board (feature `std`): one request at a time, every wait bounded by
//! a deadline, every error naming what was happening.
//!
//! [`Client::open`] takes `tcp:HOST:PORT` (QEMU's `-serial tcp:…`, a serial-to-network
//! bridge) or a serial device path (`/dev/ttyACM0`; the baud rate matters only to a real
//! UART). It asks for [`Info`] first and refuses a board on another
//! protocol version or interface hash, naming both. [`Client::request`] sends a command and
//! waits for its reply (events that arrive meanwhile are kept); during a job,
//! [`Client::next_event`] hands out its samples and its end. A thread of the client writes a
//! heartbeat every 20 ms for as long as it lives, so the board's link watchdog trips when the
//! host is gone, not when it is merely busy. A lost connection or a timeout is an error; the
//! client does not reconnect on its own ([`Client::reconnect`] does, when told to).

use crate::{
    frame::{self, Counters, Decoder, Fed, MAX_FRAME, MAX_PAYLOAD},
    samples::BatchReader,
    settings::Settings,
    wire::{
        Command, Event, Finished, INTERFACE_HASH, Info, Message, PROTOCOL_VERSION, Reply, Request,
        Status,
    },
};
use std::{
    collections::VecDeque,
    io::{self, Read, Write},
    net::{TcpStream, ToSocketAddrs},
    sync::{
        Arc, Mutex,
        atomic::{AtomicBool, Ordering},
    },
    thread,
    time::{Duration, Instant},
};
use twinworm_control::job::Sample;

/// Why talking to the board failed.
#[derive(Debug)]
pub enum HostError {
    /// The port could not be opened, read or written (what was happening, and the error).
    Io(String, io::Error),
    /// No answer in time (what was awaited, and for how long).
    Timeout(String, Duration),
    /// The board closed the connection (or was reset) while `what`.
    Closed(String),
    /// The board speaks another protocol.
    Version {
        /// The board's protocol version and interface hash.
        board: (u16, u64),
        /// The host's.
        host: (u16, u64),
        /// The board's firmware.
        firmware: String,
    },
    /// The board refused the request (what, and why in its words).
    Refused(String, String),
    /// The board sent something this host cannot make sense of.
    Protocol(String),
}

impl core::fmt::Display for HostError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Io(what, e) => write!(f, "{what}: {e}"),
            Self::Timeout(what, after) => {
                write!(
                    f,
                    "no answer from the board after {:.1} s while {what}",
                    after.as_secs_f64()
                )
            }
            Self::Closed(what) => write!(f, "the board closed the link while {what}"),
            Self::Version {
                board,
                host,
                firmware,
            } => write!(
                f,
                "the board ({firmware}) speaks protocol {} (interface {:016x}); this host speaks \
                 protocol {} (interface {:016x}): update the firmware or the host",
                board.0, board.1, host.0, host.1
            ),
            Self::Refused(what, why) => {
                write!(f, "the board refused the request while {what}: {why}")
            }
            Self::Protocol(why) => write!(f, "link protocol error: {why}"),
        }
    }
}

impl std::error::Error for HostError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Io(_, e) => Some(e),
            _ => None,
        }
    }
}

/// A byte stream to a board, with bounded waits.
pub trait Transport: Send {
    /// Reads what has arrived, waiting at most until `deadline`; `Ok(0)` means nothing came
    /// in time. A closed stream is an error of kind `UnexpectedEof`.
    ///
    /// # Errors
    /// The stream failed or was closed.
    fn read(&mut self, buf: &mut [u8], deadline: Instant) -> io::Result<usize>;

    /// Writes all of `bytes`, waiting at most until `deadline`.
    ///
    /// # Errors
    /// The stream failed, was closed, or did not take the bytes in time (`TimedOut`).
    fn write(&mut self, bytes: &[u8], deadline: Instant) -> io::Result<()>;

    /// A second handle on the same stream, for the heartbeat thread's writes.
    ///
    /// # Errors
    /// The stream cannot be shared.
    fn try_clone(&self) -> io::Result<Box<dyn Transport>>;
}

/// The time left until `deadline`, at least 1 ms (a zero timeout means "none" to the OS).
fn left(deadline: Instant) -> Duration {
    deadline
        .saturating_duration_since(Instant::now())
        .max(Duration::from_millis(1))
}

fn would_block(e: &io::Error) -> bool {
    matches!(
        e.kind(),
        io::ErrorKind::WouldBlock | io::ErrorKind::TimedOut | io::ErrorKind::Interrupted
    )
}

impl Transport for TcpStream {
    fn read(&mut self, buf: &mut [u8], deadline: Instant) -> io::Result<usize> {
        self.set_read_timeout(Some(left(deadline)))?;
        match Read::read(self, buf) {
            Ok(0) => Err(io::Error::new(
                io::ErrorKind::UnexpectedEof,
                "connection closed",
            )),
            Ok(n) => Ok(n),
            Err(e) if would_block(&e) => Ok(0),
            Err(e) => Err(e),
        }
    }

    fn write(&mut self, bytes: &[u8], deadline: Instant) -> io::Result<()> {
        let mut at = 0;
        while at < bytes.len() {
            if Instant::now() >= deadline {
                return Err(io::Error::new(io::ErrorKind::TimedOut, "write timed out"));
            }
            self.set_write_timeout(Some(left(deadline)))?;
            match Write::write(self, &bytes[at..]) {
                Ok(0) => {
                    return Err(io::Error::new(
                        io::ErrorKind::WriteZero,
                        "connection closed",
                    ));
                }
                Ok(n) => at += n,
                Err(e) if would_block(&e) => {}
                Err(e) => return Err(e),
            }
        }
        Ok(())
    }

    fn try_clone(&self) -> io::Result<Box<dyn Transport>> {
        Ok(Box::new(TcpStream::try_clone(self)?))
    }
}

/// A serial device.
struct Serial(Box<dyn serialport::SerialPort>);

impl Transport for Serial {
    fn read(&mut self, buf: &mut [u8], deadline: Instant) -> io::Result<usize> {
        self.0
            .set_timeout(left(deadline))
            .map_err(io::Error::other)?;
        match self.0.read(buf) {
            Ok(n) => Ok(n),
            Err(e) if would_block(&e) => Ok(0),
            Err(e) => Err(e),
        }
    }

    fn write(&mut self, bytes: &[u8], deadline: Instant) -> io::Result<()> {
        self.0
            .set_timeout(left(deadline))
            .map_err(io::Error::other)?;
        self.0.write_all(bytes)
    }

    fn try_clone(&self) -> io::Result<Box<dyn Transport>> {
        Ok(Box::new(Self(
            self.0.try_clone().map_err(io::Error::other)?,
        )))
    }
}

/// Where a board is: `tcp:HOST:PORT`, or a serial device at a baud rate.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Address {
    /// A TCP socket.
    Tcp(String),
    /// A serial device and its baud rate.
    Serial(String, u32),
}

impl Address {
    /// `tcp:HOST:PORT` as [`Address::Tcp`], anything else as a serial device at `baud`.
    ///
    /// # Errors
    /// An empty address, or a `tcp:` one without a port.
    pub fn parse(port: &str, baud: u32) -> Result<Self, String> {
        if let Some(rest) = port.strip_prefix("tcp:") {
            match rest.rsplit_once(':') {
                Some((host, p)) if !host.is_empty() && p.parse::<u16>().is_ok() => {
                    Ok(Self::Tcp(rest.to_string()))
                }
                _ => Err(format!("`{port}`: expected tcp:HOST:PORT")),
            }
        } else if port.is_empty() {
            Err("an empty port".into())
        } else {
            Ok(Self::Serial(port.to_string(), baud))
        }
    }

    fn open(&self, timeout: Duration) -> Result<Box<dyn Transport>, HostError> {
        match self {
            Self::Tcp(addr) => {
                let what = || format!("connecting to {addr}");
                let target = addr
                    .to_socket_addrs()
                    .map_err(|e| HostError::Io(what(), e))?
                    .next()
                    .ok_or_else(|| {
                        HostError::Io(what(), io::Error::other("the address resolves to nothing"))
                    })?;
                let stream = TcpStream::connect_timeout(&target, timeout)
                    .map_err(|e| HostError::Io(what(), e))?;
                let _ = stream.set_nodelay(true);
                Ok(Box::new(stream))
            }
            Self::Serial(path, baud) => {
                // A pseudo-terminal refuses a non-zero baud rate ("Not a typewriter"): a real
                // UART takes it, a pty (a bridge, a simulator) ignores it when given 0.
                let open = |baud| serialport::new(path, baud).timeout(timeout).open();
                let port = open(*baud)
                    .or_else(|_| open(0))
                    .map_err(|e| HostError::Io(format!("opening {path}"), io::Error::other(e)))?;
                Ok(Box::new(Serial(port)))
            }
        }
    }
}

impl core::fmt::Display for Address {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Tcp(a) => write!(f, "tcp:{a}"),
            Self::Serial(p, b) => write!(f, "{p} ({b} baud)"),
        }
    }
}

/// A board's answer, owned.
#[derive(Debug, Clone, PartialEq)]
#[allow(clippy::large_enum_variant)] // one answer at a time
pub enum Answer {
    /// [`Reply::Info`].
    Info(Info),
    /// [`Reply::Status`].
    Status(Status),
    /// [`Reply::Settings`].
    Settings(Settings),
    /// [`Reply::Done`].
    Done,
    /// [`Reply::Started`].
    Started(u32),
}

/// What a job reports while it runs.
#[derive(Debug, Clone, PartialEq)]
pub enum JobEvent {
    /// Consecutive samples of run `run`.
    Samples {
        /// The run.
        run: u32,
        /// The samples, in order.
        samples: Vec<Sample>,
    },
    /// The job ended.
    Finished(Finished),
}

/// A connection to a board.
pub struct Client {
    address: Option<Address>,
    reader: Box<dyn Transport>,
    writer: Arc<Mutex<Box<dyn Transport>>>,
    heart: Option<Heart>,
    decoder: Decoder,
    seq: u16,
    info: Info,
    events: VecDeque<JobEvent>,
    /// How long one request may wait for its reply.
    pub timeout: Duration,
}

/// The heartbeat thread: a heartbeat frame every [`Client::HEARTBEAT`] for as long as the
/// client lives, so the board's watchdog never trips while the host is merely busy (writing
/// a log, fitting) but does as soon as the host is gone.
struct Heart {
    stop: Arc<AtomicBool>,
    handle: Option<thread::JoinHandle<()>>,
}

impl Drop for Heart {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Relaxed);
        if let Some(h) = self.handle.take() {
            let _ = h.join();
        }
    }
}

/// One request as a frame.
fn framed(seq: u16, command: Command) -> Result<Vec<u8>, HostError> {
    let request = Request { seq, command };
    let mut payload = vec![0u8; MAX_PAYLOAD];
    let n = postcard::to_slice(&request, &mut payload)
        .map_err(|e| HostError::Protocol(format!("a request does not encode: {e}")))?
        .len();
    let mut scratch = vec![0u8; MAX_PAYLOAD + frame::CRC_LEN];
    let mut out = vec![0u8; MAX_FRAME];
    let len = frame::encode(&payload[..n], &mut scratch, &mut out)
        .map_err(|e| HostError::Protocol(format!("a request does not frame: {e}")))?;
    out.truncate(len);
    Ok(out)
}

impl Client {
    /// The default time a request waits for its reply.
    pub const TIMEOUT: Duration = Duration::from_secs(2);

    /// How often the heartbeat thread writes: a fifth of the board's default 100 ms watchdog.
    pub const HEARTBEAT: Duration = Duration::from_millis(20);

    /// Opens `port` (`tcp:HOST:PORT` or a serial device at `baud`) and shakes hands.
    ///
    /// # Errors
    /// The port cannot be opened, the board does not answer, or it speaks another protocol.
    pub fn open(port: &str, baud: u32) -> Result<Self, HostError> {
        let address = Address::parse(port, baud).map_err(HostError::Protocol)?;
        let transport = address.open(Self::TIMEOUT)?;
        let mut client = Self::over(transport)?;
        client.address = Some(address);
        Ok(client)
    }

    /// A client over any transport (tests, bridges); shakes hands.
    ///
    /// # Errors
    /// As [`Client::open`].
    pub fn over(transport: Box<dyn Transport>) -> Result<Self, HostError> {
        let writer = transport
            .try_clone()
            .map_err(|e| HostError::Io("sharing the link with the heartbeat".into(), e))?;
        let mut client = Self {
            address: None,
            reader: transport,
            writer: Arc::new(Mutex::new(writer)),
            heart: None,
            decoder: Decoder::new(),
            seq: 0,
            info: Info {
                protocol: 0,
                interface: 0,
                firmware: [0; 24],
                capabilities: crate::wire::Capabilities {
                    float: crate::wire::Float::F32,
                    period_ns: 1,
                    counts_per_rev: 1,
                    motor_counts_per_rev: 0,
                    torque_limit: 0.0,
                    simulated: false,
                    sample_capacity: 0,
                },
            },
            events: VecDeque::new(),
            timeout: Self::TIMEOUT,
        };
        client.handshake()?;
        client.heart = Some(client.beat()?);
        Ok(client)
    }

    fn beat(&self) -> Result<Heart, HostError> {
        let frame = framed(0, Command::Heartbeat)?;
        let writer = Arc::clone(&self.writer);
        let stop = Arc::new(AtomicBool::new(false));
        let stopped = Arc::clone(&stop);
        let handle = thread::Builder::new()
            .name("twinworm-heartbeat".into())
            .spawn(move || {
                while !stopped.load(Ordering::Relaxed) {
                    thread::sleep(Self::HEARTBEAT);
                    let Ok(mut w) = writer.lock() else { return };
                    if w.write(&frame, Instant::now() + Duration::from_secs(1))
                        .is_err()
                    {
                        return; // the link is gone: the main thread finds out on its own
                    }
                }
            })
            .map_err(|e| HostError::Io("starting the heartbeat".into(), e))?;
        Ok(Heart {
            stop,
            handle: Some(handle),
        })
    }

    fn handshake(&mut self) -> Result<(), HostError> {
        // A half-sent frame of an earlier connection ends at this delimiter.
        let deadline = Instant::now() + self.timeout;
        self.writer
            .lock()
            .map_err(|_| HostError::Protocol("the link's writer is poisoned".into()))?
            .write(&[0], deadline)
            .map_err(|e| HostError::Io("greeting the board".into(), e))?;
        let Answer::Info(info) = self.request(Command::Info, "asking the board what it is")? else {
            return Err(HostError::Protocol(
                "the board did not answer Info with its info".into(),
            ));
        };
        if (info.protocol, info.interface) != (PROTOCOL_VERSION, INTERFACE_HASH) {
            return Err(HostError::Version {
                board: (info.protocol, info.interface),
                host: (PROTOCOL_VERSION, INTERFACE_HASH),
                firmware: info.firmware_name().to_string(),
            });
        }
        self.info = info;
        Ok(())
    }

    /// Opens the same port again and shakes hands (after the board was reset, or the link
    /// was lost). Events not yet handed out are dropped.
    ///
    /// # Errors
    /// As [`Client::open`]; a client made with [`Client::over`] cannot reconnect.
    pub fn reconnect(&mut self) -> Result<(), HostError> {
        let Some(address) = self.address.clone() else {
            return Err(HostError::Protocol(
                "this client has no address to reconnect to".into(),
            ));
        };
        self.heart = None;
        let transport = address.open(self.timeout)?;
        let writer = transport
            .try_clone()
            .map_err(|e| HostError::Io("sharing the link with the heartbeat".into(), e))?;
        self.reader = transport;
        self.writer = Arc::new(Mutex::new(writer));
        self.decoder.reset();
        self.events.clear();
        self.handshake()?;
        self.heart = Some(self.beat()?);
        Ok(())
    }

    /// What the board is.
    pub const fn info(&self) -> &Info {
        &self.info
    }

    /// The frames this host has received and rejected (CRC, malformed, oversized) on this
    /// connection.
    pub const fn counters(&self) -> Counters {
        self.decoder.counters()
    }

    /// Where it is, when opened by address.
    pub const fn address(&self) -> Option<&Address> {
        self.address.as_ref()
    }

    fn send(&mut self, command: Command, what: &str) -> Result<u16, HostError> {
        self.seq = self.seq.wrapping_add(1).max(1);
        let frame = framed(self.seq, command)?;
        let deadline = Instant::now() + self.timeout;
        let result = self
            .writer
            .lock()
            .map_err(|_| HostError::Protocol("the link's writer is poisoned".into()))?
            .write(&frame, deadline);
        result.map_err(|e| self.io_error(what, e))?;
        Ok(self.seq)
    }

    fn io_error(&self, what: &str, e: io::Error) -> HostError {
        match e.kind() {
            io::ErrorKind::UnexpectedEof
            | io::ErrorKind::ConnectionReset
            | io::ErrorKind::ConnectionAborted
            | io::ErrorKind::BrokenPipe
            | io::ErrorKind::WriteZero => HostError::Closed(what.to_string()),
            io::ErrorKind::TimedOut => HostError::Timeout(what.to_string(), self.timeout),
            _ => HostError::Io(what.to_string(), e),
        }
    }

    /// Sends `command` and waits for its reply; `what` names it in errors ("starting a move").
    ///
    /// # Errors
    /// A refusal (with the board's reason), a timeout, a lost link, a malformed answer.
    pub fn request(&mut self, command: Command, what: &str) -> Result<Answer, HostError> {
        let no_reply = matches!(command, Command::Heartbeat);
        let seq = self.send(command, what)?;
        if no_reply {
            return Ok(Answer::Done);
        }
        let deadline = Instant::now() + self.timeout;
        loop {
            if let Some(answer) = self.receive(deadline, what, Some(seq))? {
                return answer;
            }
            if Instant::now() >= deadline {
                return Err(HostError::Timeout(what.to_string(), self.timeout));
            }
        }
    }

    /// Reads until `deadline` or one frame: the reply to `want` if it came, events queued.
    #[allow(clippy::type_complexity)]
    fn receive(
        &mut self,
        deadline: Instant,
        what: &str,
        want: Option<u16>,
    ) -> Result<Option<Result<Answer, HostError>>, HostError> {
        let mut buf = [0u8; 512];
        let n = self
            .reader
            .read(&mut buf, deadline)
            .map_err(|e| self.io_error(what, e))?;
        let mut answer = None;
        for &b in &buf[..n] {
            let Fed::Frame(payload) = self.decoder.feed(b) else {
                continue;
            };
            let message = postcard::from_bytes::<Message<'_>>(payload).map_err(|e| {
                HostError::Protocol(format!(
                    "{what}: a message from the board does not decode: {e}"
                ))
            })?;
            match message {
                Message::Reply { seq, reply } => {
                    if Some(seq) != want {
                        continue; // a late reply to a request that timed out
                    }
                    answer = Some(match reply {
                        Reply::Info(i) => Ok(Answer::Info(i)),
                        Reply::Status(s) => Ok(Answer::Status(s)),
                        Reply::Settings(s) => Ok(Answer::Settings(s)),
                        Reply::Done => Ok(Answer::Done),
                        Reply::Started { run } => Ok(Answer::Started(run)),
                        Reply::Refused(r) => {
                            Err(HostError::Refused(what.to_string(), r.to_string()))
                        }
                    });
                }
                Message::Event(Event::Samples(batch)) => {
                    let samples = BatchReader::new(&batch)
                        .collect::<Result<Vec<_>, _>>()
                        .map_err(|e| HostError::Protocol(format!("{what}: {e}")))?;
                    self.events.push_back(JobEvent::Samples {
                        run: batch.run,
                        samples,
                    });
                }
                Message::Event(Event::Finished(f)) => self.events.push_back(JobEvent::Finished(f)),
            }
        }
        Ok(answer)
    }

    /// The next event of a running job, waiting at most `wait`. `None`: nothing came in time.
    ///
    /// # Errors
    /// The link failed or the board sent something malformed.
    pub fn next_event(&mut self, wait: Duration) -> Result<Option<JobEvent>, HostError> {
        let until = Instant::now() + wait;
        loop {
            if let Some(e) = self.events.pop_front() {
                return Ok(Some(e));
            }
            if Instant::now() >= until {
                return Ok(None);
            }
            self.receive(until, "waiting for the job's samples", None)?;
        }
    }

    /// The board's status.
    ///
    /// # Errors
    /// As [`Client::request`].
    pub fn status(&mut self) -> Result<Status, HostError> {
        match self.request(Command::Status, "asking for the board's status")? {
            Answer::Status(s) => Ok(s),
            _ => Err(HostError::Protocol(
                "Status was not answered with a status".into(),
            )),
        }
    }

    /// The settings in force on the board.
    ///
    /// # Errors
    /// As [`Client::request`].
    pub fn settings(&mut self) -> Result<Settings, HostError> {
        match self.request(Command::GetSettings, "reading the board's settings")? {
            Answer::Settings(s) => Ok(s),
            _ => Err(HostError::Protocol(
                "GetSettings was not answered with settings".into(),
            )),
        }
    }
}
