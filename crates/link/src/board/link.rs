//! The link half: the byte stream, requests and replies, settings, samples out.

use super::{FromControl, LinkEnds, Shared, Table, ToControl, store::SettingsStore};
use crate::{
    frame::{self, Decoder, Fed, MAX_FRAME, MAX_PAYLOAD},
    samples::BatchWriter,
    settings::Settings,
    wire::{
        Capabilities, Command, Event, Finished, INTERFACE_HASH, Info, JobKind, Latched,
        LinkCounters, Message, PROTOCOL_VERSION, Refusal, Reply, Request, Source, State, Status,
    },
};
use heapless::Deque;
use twinworm_control::job::{Job, Sample};

/// A non-blocking byte stream (a UART, USB CDC, a socket): each call moves what it can now.
pub trait Port {
    /// Reads received bytes into `buf`; returns how many (0: none waiting).
    fn read(&mut self, buf: &mut [u8]) -> usize;
    /// Writes from `bytes` what fits now; returns how many (0: no room).
    fn write(&mut self, bytes: &[u8]) -> usize;
}

/// Bytes read per [`Link::poll`].
const READ_CHUNK: usize = 64;
/// Multisine values tabulated per [`Link::poll`].
const TABLE_CHUNK: usize = 4;
/// A batch is sent once it holds this many samples (or the job has ended, or it has waited
/// this many periods).
const BATCH_SAMPLES: u16 = 32;
/// Bytes of one batch's samples.
const BATCH_BYTES: usize = 640;

/// A job waiting for its multisine table.
struct Preparing {
    run: u32,
    job: Job,
    filled: usize,
}

/// The link half of the service.
pub struct Link<'q, 's, 't> {
    info: Info,
    settings: Settings,
    source: Source,
    store: Option<&'s mut dyn SettingsStore>,
    ends: LinkEnds<'q, 't>,
    shared: &'s Shared,
    table: Option<&'t mut Table>,
    preparing: Option<Preparing>,
    decoder: Decoder,
    counters: LinkCounters,
    replies: Deque<(u16, Reply<'static>), 4>,
    /// A simulator command waiting for the loop's answer: its request's sequence number.
    simulating: Option<u16>,
    next_run: u32,
    /// The job in progress: its run, kind and the period it started.
    running: Option<(u32, JobKind, u32)>,
    fault: Option<Latched>,
    samples_dropped: u32,
    batch: BatchWriter<BATCH_BYTES>,
    batch_run: u32,
    batch_since: u32,
    held: Option<Sample>,
    finished: Deque<Finished, 2>,
    payload: [u8; MAX_PAYLOAD],
    scratch: [u8; MAX_PAYLOAD + frame::CRC_LEN],
    out: [u8; MAX_FRAME],
    out_len: usize,
    out_at: usize,
}

impl<'q, 's, 't> Link<'q, 's, 't> {
    /// The link half of a board called `firmware` with `capabilities`, `settings` in force
    /// (from `source`), and the multisine `table` it lends to tracks.
    pub fn new(
        firmware: &str,
        capabilities: Capabilities,
        (settings, source): (Settings, Source),
        ends: LinkEnds<'q, 't>,
        shared: &'s Shared,
        table: &'t mut Table,
    ) -> Self {
        Self {
            info: Info {
                protocol: PROTOCOL_VERSION,
                interface: INTERFACE_HASH,
                firmware: Info::firmware_field(firmware),
                capabilities,
            },
            settings,
            source,
            store: None,
            ends,
            shared,
            table: Some(table),
            preparing: None,
            decoder: Decoder::new(),
            counters: LinkCounters::default(),
            replies: Deque::new(),
            simulating: None,
            next_run: 1,
            running: None,
            fault: None,
            samples_dropped: 0,
            batch: BatchWriter::new(),
            batch_run: 0,
            batch_since: 0,
            held: None,
            finished: Deque::new(),
            payload: [0; MAX_PAYLOAD],
            scratch: [0; MAX_PAYLOAD + frame::CRC_LEN],
            out: [0; MAX_FRAME],
            out_len: 0,
            out_at: 0,
        }
    }

    /// Saves settings to `store` on [`Command::SaveSettings`].
    #[must_use]
    pub fn with_store(mut self, store: &'s mut dyn SettingsStore) -> Self {
        self.store = Some(store);
        self
    }

    /// The settings in force.
    pub const fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The link's counters.
    pub fn counters(&self) -> LinkCounters {
        let d = self.decoder.counters();
        LinkCounters {
            frames: d.frames,
            crc_errors: d.crc_errors,
            malformed: d.malformed,
            oversized: d.oversized,
            ..self.counters
        }
    }

    /// One slice of background work: the loop's events, up to 64 received bytes, a few
    /// multisine values, and what the port takes of the next frame out. Returns whether work
    /// is left (a board may sleep until its next interrupt when there is none).
    pub fn poll(&mut self, port: &mut impl Port) -> bool {
        self.events();
        let read = self.receive(port);
        self.prepare();
        self.transmit(port);
        read > 0
            || self.out_at < self.out_len
            || self.preparing.is_some()
            || !self.replies.is_empty()
            || !self.ends.samples.is_empty()
            || self.held.is_some()
            || !self.finished.is_empty()
    }

    fn events(&mut self) {
        while let Some(event) = self.ends.events.dequeue() {
            match event {
                FromControl::Finished { finished, table } => {
                    if let Some(t) = table {
                        self.table = Some(t);
                    }
                    if self.running.is_some_and(|(run, ..)| run == finished.run) {
                        self.running = None;
                    }
                    self.samples_dropped = self.samples_dropped.saturating_add(finished.dropped);
                    if self.finished.push_back(finished).is_err() {
                        self.counters.unsent = self.counters.unsent.saturating_add(1);
                    }
                }
                FromControl::Fault(latched) => self.fault = Some(latched),
                FromControl::Simulated(result) => {
                    if let Some(seq) = self.simulating.take() {
                        self.reply(
                            seq,
                            match result {
                                Ok(()) => Reply::Done,
                                Err(r) => Reply::Refused(r),
                            },
                        );
                    }
                }
            }
        }
    }

    fn receive(&mut self, port: &mut impl Port) -> usize {
        let mut buf = [0u8; READ_CHUNK];
        let n = port.read(&mut buf);
        for &byte in buf.iter().take(n) {
            let Fed::Frame(payload) = self.decoder.feed(byte) else {
                continue;
            };
            self.shared.hear();
            match postcard::from_bytes::<Request>(payload) {
                Ok(request) => self.handle(request),
                Err(_) => {
                    self.counters.undecodable = self.counters.undecodable.saturating_add(1);
                    // Answer when at least the sequence number reads.
                    if let Ok((seq, _)) = postcard::take_from_bytes::<u16>(payload) {
                        self.reply(seq, Reply::Refused(Refusal::Undecodable));
                    }
                }
            }
        }
        n
    }

    fn handle(&mut self, request: Request) {
        let seq = request.seq;
        let reply = match request.command {
            Command::Info => Reply::Info(self.info),
            Command::Status => Reply::Status(self.status()),
            Command::Heartbeat => return,
            Command::GetSettings => Reply::Settings(self.settings),
            Command::SetSettings(settings) => self.set_settings(settings),
            Command::SaveSettings => self.save(),
            Command::Start(job) => self.start(job),
            Command::Stop => {
                self.preparing = None;
                self.send(ToControl::Stop)
            }
            Command::ClearFault => {
                let reply = self.send(ToControl::Clear);
                if reply == Reply::Done {
                    self.fault = None;
                }
                reply
            }
            Command::Simulator(command) => {
                if !self.info.capabilities.simulated {
                    Reply::Refused(Refusal::NotSimulated)
                } else if self.busy()
                    || self
                        .ends
                        .commands
                        .enqueue(ToControl::Simulator(command))
                        .is_err()
                {
                    Reply::Refused(Refusal::Busy)
                } else {
                    self.simulating = Some(seq);
                    return;
                }
            }
        };
        self.reply(seq, reply);
    }

    /// A job runs or is being prepared, or the last one's samples and end are not all out
    /// yet (so the samples in the loop's queue always belong to the last run started).
    fn busy(&self) -> bool {
        self.running.is_some()
            || self.preparing.is_some()
            || !self.finished.is_empty()
            || self.held.is_some()
            || !self.batch.is_empty()
            || !self.ends.samples.is_empty()
    }

    fn send(&mut self, command: ToControl<'t>) -> Reply<'static> {
        match self.ends.commands.enqueue(command) {
            Ok(()) => Reply::Done,
            Err(_) => Reply::Refused(Refusal::Busy),
        }
    }

    fn set_settings(&mut self, settings: Settings) -> Reply<'static> {
        if self.busy() {
            return Reply::Refused(Refusal::Busy);
        }
        if let Err(e) = settings.validate() {
            return Reply::Refused(Refusal::Invalid {
                section: e.section,
                field: e.field,
                problem: e.problem,
            });
        }
        let reply = self.send(ToControl::Configure(settings));
        if reply == Reply::Done {
            self.settings = settings;
            self.source = Source::Host;
        }
        reply
    }

    fn save(&mut self) -> Reply<'static> {
        if self.busy() {
            return Reply::Refused(Refusal::Armed);
        }
        let Some(store) = self.store.as_deref_mut() else {
            return Reply::Refused(Refusal::Storage);
        };
        match store.save(&self.settings) {
            Ok(()) => {
                self.source = Source::Flash;
                Reply::Done
            }
            Err(_) => Reply::Refused(Refusal::Storage),
        }
    }

    fn start(&mut self, job: Job) -> Reply<'static> {
        if self.busy() {
            return Reply::Refused(Refusal::Busy);
        }
        if self.fault.is_some() {
            return Reply::Refused(Refusal::Faulted);
        }
        if let Err(e) = job.validate() {
            return Reply::Refused(Refusal::Invalid {
                section: "job",
                field: e.field,
                problem: twinworm_control::Problem::OutOfRange,
            });
        }
        let run = self.next_run;
        self.next_run = self.next_run.wrapping_add(1).max(1);
        let kind = JobKind::of(&job);
        let needs_table = matches!(&job, Job::Track(t) if t.multisine.is_some());
        if needs_table {
            if self.table.is_none() {
                return Reply::Refused(Refusal::Busy);
            }
            self.preparing = Some(Preparing {
                run,
                job,
                filled: 0,
            });
        } else if self
            .ends
            .commands
            .enqueue(ToControl::Start {
                run,
                job,
                table: None,
            })
            .is_err()
        {
            return Reply::Refused(Refusal::Busy);
        }
        self.running = Some((run, kind, self.shared.ticks()));
        self.batch_run = run;
        Reply::Started { run }
    }

    /// Tabulates a few multisine values; hands the job to the loop once the table is full.
    fn prepare(&mut self) {
        let Some(p) = self.preparing.as_mut() else {
            return;
        };
        let Job::Track(track) = &p.job else {
            self.preparing = None;
            return;
        };
        let (Some(m), Some(table)) = (&track.multisine, self.table.as_deref_mut()) else {
            self.preparing = None;
            return;
        };
        let len = (m.len as usize).min(table.values.len());
        let to = (p.filled + TABLE_CHUNK).min(len);
        if let Some(chunk) = table.values.get_mut(p.filled..to) {
            m.fill(p.filled, chunk);
        }
        p.filled = to;
        if to < len {
            return;
        }
        table.len = len;
        let Some(p) = self.preparing.take() else {
            return;
        };
        let table = self.table.take();
        if let Err(ToControl::Start { table, .. }) = self.ends.commands.enqueue(ToControl::Start {
            run: p.run,
            job: p.job,
            table,
        }) {
            // The loop's queue is full (it is never, with one job at a time): keep the table
            // and report the job as not started.
            self.table = table;
            self.running = None;
            let _ = self.finished.push_back(Finished {
                run: p.run,
                ticks: 0,
                last: Default::default(),
                end: crate::wire::Ending::Stopped,
                summary: None,
                hash: 0,
                samples: 0,
                dropped: 0,
            });
        }
    }

    /// The board's state, as [`Command::Status`] answers it (for a board's own checks).
    pub fn status(&self) -> Status {
        let ticks = self.shared.ticks();
        Status {
            state: match self.running {
                Some((run, job, since)) => State::Running {
                    run,
                    job,
                    tick: ticks.wrapping_sub(since),
                },
                None => State::Idle,
            },
            fault: self.fault,
            link: self.counters(),
            samples_dropped: self.samples_dropped,
            settings: self.source,
            torque: self.shared.torque(),
            ticks,
        }
    }

    fn reply(&mut self, seq: u16, reply: Reply<'static>) {
        if self.replies.push_back((seq, reply)).is_err() {
            self.counters.unsent = self.counters.unsent.saturating_add(1);
        }
    }

    fn transmit(&mut self, port: &mut impl Port) {
        if self.out_at >= self.out_len {
            self.out_len = 0;
            self.out_at = 0;
            self.next_frame();
        }
        if let Some(pending) = self.out.get(self.out_at..self.out_len) {
            self.out_at += port.write(pending);
        }
    }

    /// Encodes the next message into the out buffer: a reply first, then samples, then the
    /// end of a job once its samples are all out.
    fn next_frame(&mut self) {
        if let Some((seq, reply)) = self.replies.pop_front() {
            self.encode(&Message::Reply { seq, reply });
            return;
        }
        self.collect();
        let idle = self.held.is_none() && self.ends.samples.is_empty();
        let ready = self.batch.count() >= BATCH_SAMPLES
            || self.held.is_some()
            || (idle
                && !self.batch.is_empty()
                && (!self.finished.is_empty()
                    || self.shared.ticks().wrapping_sub(self.batch_since)
                        >= u32::from(BATCH_SAMPLES)));
        if ready && !self.batch.is_empty() {
            let message = Message::Event(Event::Samples(self.batch.batch(self.batch_run)));
            let bytes = postcard::to_slice(&message, &mut self.payload).map(|b| b.len());
            self.batch.clear();
            match bytes {
                Ok(n) => self.frame_out(n),
                Err(_) => self.counters.unsent = self.counters.unsent.saturating_add(1),
            }
            return;
        }
        if idle
            && self.batch.is_empty()
            && let Some(finished) = self.finished.pop_front()
        {
            self.encode(&Message::Event(Event::Finished(finished)));
        }
    }

    /// Moves samples from the loop's queue into the batch, up to the first that does not fit.
    fn collect(&mut self) {
        loop {
            let Some(sample) = self.held.take().or_else(|| self.ends.samples.dequeue()) else {
                return;
            };
            if self.batch.is_empty() {
                self.batch_since = self.shared.ticks();
            }
            if let Err(s) = self.batch.push(&sample) {
                self.held = Some(s);
                return;
            }
        }
    }

    fn encode(&mut self, message: &Message<'_>) {
        match postcard::to_slice(message, &mut self.payload) {
            Ok(bytes) => {
                let n = bytes.len();
                self.frame_out(n);
            }
            Err(_) => self.counters.unsent = self.counters.unsent.saturating_add(1),
        }
    }

    /// Frames the first `n` bytes of the payload buffer into the out buffer.
    fn frame_out(&mut self, n: usize) {
        let payload = self.payload.get(..n).unwrap_or(&[]);
        match frame::encode(payload, &mut self.scratch, &mut self.out) {
            Ok(n) => {
                self.out_len = n;
                self.out_at = 0;
            }
            Err(_) => self.counters.unsent = self.counters.unsent.saturating_add(1),
        }
    }
}
