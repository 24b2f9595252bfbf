//! The wire format, written down: the layout of every message kind (field names and types,
//! variant names and positions) is traced from sample values covering every variant of every
//! message enum, kept as a snapshot, and hashed. Any change to what goes on the wire changes
//! the snapshot and the hash: `INTERFACE_HASH` must then be updated (and, for a change an old
//! host or board cannot read, `PROTOCOL_VERSION` raised). The handshake's own bytes are pinned
//! separately: they may never change.

use serde::{Serialize, ser};
use twinworm_control::{
    Problem,
    hw::ErrorKind,
    job::{End, Job, MoveJob},
    monitor::{self, Implausibility},
    primitive::{
        Breakaway, Failure, Hold, Line, Multisine, Position, Pulse, Reading, Track, TrackPhase,
    },
    supervisor::FaultCause,
};
use twinworm_link::{
    samples::Batch,
    settings::{ControllerSettings, Settings},
    wire::{
        Capabilities, Command, Ending, Event, Fault, Finished, Float, INTERFACE_HASH, Info,
        JobKind, Latched, LinkCounters, Message, PROTOCOL_VERSION, Refusal, Reply, Request,
        SimCommand, Source, State, Status, Summary,
    },
};

/// A serializer that writes the shape of a value, not its contents.
#[derive(Default)]
struct Layout(String);

type Result = core::result::Result<(), Error>;

#[derive(Debug)]
struct Error(String);

impl core::fmt::Display for Error {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for Error {}

impl ser::Error for Error {
    fn custom<T: core::fmt::Display>(msg: T) -> Self {
        Self(msg.to_string())
    }
}

impl Layout {
    fn push(&mut self, s: &str) {
        self.0.push_str(s);
    }
}

macro_rules! primitive {
    ($($f:ident: $t:ty),*) => {
        $(fn $f(self, _: $t) -> Result { self.push(stringify!($t)); Ok(()) })*
    };
}

impl<'a> ser::Serializer for &'a mut Layout {
    type Ok = ();
    type Error = Error;
    type SerializeSeq = Compound<'a>;
    type SerializeTuple = Compound<'a>;
    type SerializeTupleStruct = Compound<'a>;
    type SerializeTupleVariant = Compound<'a>;
    type SerializeMap = Compound<'a>;
    type SerializeStruct = Compound<'a>;
    type SerializeStructVariant = Compound<'a>;

    primitive!(serialize_bool: bool, serialize_i8: i8, serialize_i16: i16, serialize_i32: i32,
        serialize_i64: i64, serialize_u8: u8, serialize_u16: u16, serialize_u32: u32,
        serialize_u64: u64, serialize_f32: f32, serialize_f64: f64, serialize_char: char);

    fn serialize_str(self, _: &str) -> Result {
        self.push("str");
        Ok(())
    }
    fn serialize_bytes(self, _: &[u8]) -> Result {
        self.push("bytes");
        Ok(())
    }
    fn serialize_none(self) -> Result {
        self.push("none");
        Ok(())
    }
    fn serialize_some<T: ?Sized + Serialize>(self, value: &T) -> Result {
        self.push("some(");
        value.serialize(&mut *self)?;
        self.push(")");
        Ok(())
    }
    fn serialize_unit(self) -> Result {
        self.push("()");
        Ok(())
    }
    fn serialize_unit_struct(self, name: &'static str) -> Result {
        self.push(name);
        Ok(())
    }
    fn serialize_unit_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
    ) -> Result {
        self.push(&format!("{name}::{index}:{variant}"));
        Ok(())
    }
    fn serialize_newtype_struct<T: ?Sized + Serialize>(
        self,
        name: &'static str,
        value: &T,
    ) -> Result {
        self.push(&format!("{name}("));
        value.serialize(&mut *self)?;
        self.push(")");
        Ok(())
    }
    fn serialize_newtype_variant<T: ?Sized + Serialize>(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        value: &T,
    ) -> Result {
        self.push(&format!("{name}::{index}:{variant}("));
        value.serialize(&mut *self)?;
        self.push(")");
        Ok(())
    }
    fn serialize_seq(self, _: Option<usize>) -> core::result::Result<Compound<'a>, Error> {
        self.push("[");
        Ok(Compound(self, "]", 0))
    }
    fn serialize_tuple(self, len: usize) -> core::result::Result<Compound<'a>, Error> {
        self.push(&format!("({len}:"));
        Ok(Compound(self, ")", 0))
    }
    fn serialize_tuple_struct(
        self,
        name: &'static str,
        _: usize,
    ) -> core::result::Result<Compound<'a>, Error> {
        self.push(&format!("{name}("));
        Ok(Compound(self, ")", 0))
    }
    fn serialize_tuple_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        _: usize,
    ) -> core::result::Result<Compound<'a>, Error> {
        self.push(&format!("{name}::{index}:{variant}("));
        Ok(Compound(self, ")", 0))
    }
    fn serialize_map(self, _: Option<usize>) -> core::result::Result<Compound<'a>, Error> {
        self.push("{");
        Ok(Compound(self, "}", 0))
    }
    fn serialize_struct(
        self,
        name: &'static str,
        _: usize,
    ) -> core::result::Result<Compound<'a>, Error> {
        self.push(&format!("{name}{{"));
        Ok(Compound(self, "}", 0))
    }
    fn serialize_struct_variant(
        self,
        name: &'static str,
        index: u32,
        variant: &'static str,
        _: usize,
    ) -> core::result::Result<Compound<'a>, Error> {
        self.push(&format!("{name}::{index}:{variant}{{"));
        Ok(Compound(self, "}", 0))
    }
}

/// A sequence, tuple, map or struct being traced: its closing text and its item count.
struct Compound<'a>(&'a mut Layout, &'static str, usize);

impl Compound<'_> {
    fn item<T: ?Sized + Serialize>(&mut self, key: Option<&str>, value: &T) -> Result {
        if self.2 > 0 {
            self.0.push(",");
        }
        self.2 += 1;
        if let Some(k) = key {
            self.0.push(&format!("{k}:"));
        }
        value.serialize(&mut *self.0)
    }
    fn close(self) -> Result {
        self.0.push(self.1);
        Ok(())
    }
}

macro_rules! compound {
    ($($tr:ident: $m:ident),*) => {$(
        impl ser::$tr for Compound<'_> {
            type Ok = ();
            type Error = Error;
            fn $m<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
                self.item(None, value)
            }
            fn end(self) -> Result {
                self.close()
            }
        }
    )*};
}
compound!(SerializeSeq: serialize_element, SerializeTuple: serialize_element,
    SerializeTupleStruct: serialize_field, SerializeTupleVariant: serialize_field);

impl ser::SerializeMap for Compound<'_> {
    type Ok = ();
    type Error = Error;
    fn serialize_key<T: ?Sized + Serialize>(&mut self, key: &T) -> Result {
        self.item(None, key)
    }
    fn serialize_value<T: ?Sized + Serialize>(&mut self, value: &T) -> Result {
        self.0.push("=");
        value.serialize(&mut *self.0)
    }
    fn end(self) -> Result {
        self.close()
    }
}

impl ser::SerializeStruct for Compound<'_> {
    type Ok = ();
    type Error = Error;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, key: &'static str, value: &T) -> Result {
        self.item(Some(key), value)
    }
    fn end(self) -> Result {
        self.close()
    }
}

impl ser::SerializeStructVariant for Compound<'_> {
    type Ok = ();
    type Error = Error;
    fn serialize_field<T: ?Sized + Serialize>(&mut self, key: &'static str, value: &T) -> Result {
        self.item(Some(key), value)
    }
    fn end(self) -> Result {
        self.close()
    }
}

fn layout<T: Serialize>(value: &T) -> String {
    let mut l = Layout::default();
    value.serialize(&mut l).expect("every message serializes");
    l.0
}

fn caps() -> Capabilities {
    Capabilities {
        float: Float::F32,
        period_ns: 1_000_000,
        counts_per_rev: 200_000,
        motor_counts_per_rev: 0,
        torque_limit: 180.0,
        simulated: true,
        sample_capacity: 255,
    }
}

/// A settings record with every optional part present.
fn full_settings() -> Settings {
    Settings {
        monitor: Some(monitor::Bounds {
            breakaway_profile: Some(monitor::BreakawayProfile {
                worm_a: twinworm_control::profile::Profile::constant(9.0),
                worm_b: twinworm_control::profile::Profile::constant(9.0),
                preload: 0.5,
                variation: 0.1,
                profile_error: 0.45,
            }),
            ..monitor::Bounds::default()
        }),
        crosscheck: Some(twinworm_control::crosscheck::Encoders {
            wheel_counts_per_rev: 200_000,
            motor_counts_per_rev: 11_796_480,
            span_counts: 34.5,
        }),
        ..Settings::default()
    }
}

/// Every job, one of each kind (a track with a multisine and a phase).
fn jobs() -> Vec<Job> {
    let all = vec![
        Job::Hold(Hold { ticks: 1 }),
        Job::Position(Position::to(0, 1.62, 1e-3)),
        Job::Pulse(Pulse {
            torque: 60.0,
            travel: 100,
            max_ticks: 500,
            brake: 120.0,
            hold_ticks: 50,
        }),
        Job::Track(Track::new(
            [1.0, 1.0, 1.0],
            1.62,
            0.4,
            90.0,
            &[TrackPhase {
                ticks: 1,
                accel: 0.0,
                excite: true,
            }],
            Some(Multisine::new(
                1000,
                &[Line {
                    harmonic: 40,
                    amplitude: 0.5,
                    phase: 0.0,
                }],
            )),
        )),
        Job::Breakaway(Breakaway {
            direction: 1,
            rest_ticks: 30,
            dynamic: twinworm_control::profile::Profile::constant(7.0),
            start_fraction: 0.9,
            quick_ticks: 20,
            ramp_step: 0.01,
            motion_counts: 6,
            torque_limit: 171.0,
            spacing: 160,
            boost: 2.1,
            stop_ticks: 100,
        }),
        Job::Move(MoveJob {
            target: 1,
            ticks: 1500,
        }),
    ];
    for j in &all {
        // Exhaustive: a new kind of job fails to compile here until it is sampled above.
        match j {
            Job::Hold(_)
            | Job::Position(_)
            | Job::Pulse(_)
            | Job::Track(_)
            | Job::Breakaway(_)
            | Job::Move(_) => {}
        }
    }
    all
}

fn controllers() -> Vec<ControllerSettings> {
    use twinworm_control::{filter, fuzzy1, fuzzy2, pd, pdf};
    let filtered = pd::Config {
        torque_filter: Some(filter::TorqueFilter::Notch(filter::NotchConfig {
            frequency: 1884.0,
            damping: 0.5,
            depth: 0.0,
        })),
        ..pd::Config::default()
    };
    let lag = pd::Config {
        torque_filter: Some(filter::TorqueFilter::LeadLag(filter::LeadLagConfig {
            zero: 471.0,
            pole: 157.0,
        })),
        ..pd::Config::default()
    };
    let all = vec![
        ControllerSettings::Pd(filtered),
        ControllerSettings::Pd(lag),
        ControllerSettings::Fuzzy1(fuzzy1::Config::default()),
        ControllerSettings::Fuzzy2(fuzzy2::Config::fixed()),
        ControllerSettings::Pdf(pdf::Config::default()),
    ];
    for c in &all {
        match c {
            ControllerSettings::Pd(_)
            | ControllerSettings::Fuzzy1(_)
            | ControllerSettings::Fuzzy2(_)
            | ControllerSettings::Pdf(_) => {}
        }
    }
    all
}

fn requests() -> Vec<Request> {
    let mut commands = vec![
        Command::Info,
        Command::Status,
        Command::Heartbeat,
        Command::GetSettings,
        Command::SetSettings(full_settings()),
        Command::SaveSettings,
        Command::Stop,
        Command::ClearFault,
        Command::Simulator(SimCommand::Rigid {
            params: twinworm_plant::Params::default(),
            seed: 1,
        }),
        Command::Simulator(SimCommand::Compliant {
            params: twinworm_plant::compliant::Params::DEFAULT,
            seed: 1,
        }),
        Command::Simulator(SimCommand::Place {
            seed: 1,
            angle: 0.0,
        }),
    ];
    commands.extend(controllers().into_iter().map(|controller| {
        Command::SetSettings(Settings {
            controller,
            ..Settings::default()
        })
    }));
    commands.extend(jobs().into_iter().map(Command::Start));
    for c in &commands {
        match c {
            Command::Info
            | Command::Status
            | Command::Heartbeat
            | Command::GetSettings
            | Command::SetSettings(_)
            | Command::SaveSettings
            | Command::Start(_)
            | Command::Stop
            | Command::ClearFault
            | Command::Simulator(
                SimCommand::Rigid { .. } | SimCommand::Compliant { .. } | SimCommand::Place { .. },
            ) => {}
        }
    }
    commands
        .into_iter()
        .map(|command| Request { seq: 1, command })
        .collect()
}

fn causes() -> Vec<FaultCause> {
    let mut all = vec![
        FaultCause::NonFinite,
        FaultCause::Runaway,
        FaultCause::Stall,
    ];
    all.extend(
        [
            ErrorKind::Encoder,
            ErrorKind::Actuator,
            ErrorKind::InvalidCommand,
            ErrorKind::Other,
        ]
        .map(FaultCause::Hardware),
    );
    all.extend(
        [
            Implausibility::Jump,
            Implausibility::NoMotion,
            Implausibility::AgainstTorque,
            Implausibility::EncodersDisagree,
        ]
        .map(FaultCause::Implausible),
    );
    all
}

fn messages() -> Vec<Message<'static>> {
    let info = Info {
        protocol: PROTOCOL_VERSION,
        interface: INTERFACE_HASH,
        firmware: Info::firmware_field("sample"),
        capabilities: caps(),
    };
    let mut replies = vec![
        Reply::Info(info),
        Reply::Settings(full_settings()),
        Reply::Done,
        Reply::Started { run: 1 },
    ];
    let faults = causes()
        .into_iter()
        .map(Fault::Loop)
        .chain([Fault::LinkLost {
            last_heard: 1,
            timeout_ms: 100,
        }]);
    for (i, fault) in faults.enumerate() {
        replies.push(Reply::Status(Status {
            state: if i == 0 {
                State::Idle
            } else {
                State::Running {
                    run: 1,
                    job: [
                        JobKind::Hold,
                        JobKind::Position,
                        JobKind::Pulse,
                        JobKind::Track,
                        JobKind::Breakaway,
                        JobKind::Move,
                    ][i % 6],
                    tick: 1,
                }
            },
            fault: Some(Latched { fault, at: 2 }),
            link: LinkCounters::default(),
            samples_dropped: 0,
            settings: [Source::Defaults, Source::Flash, Source::Host][i % 3],
            ticks: 3,
            torque: 0.0,
        }));
    }
    let problems = [
        Problem::NotFinite,
        Problem::NotPositive,
        Problem::Negative,
        Problem::BelowOne,
        Problem::Unstable,
        Problem::OutOfRange,
    ];
    replies.extend(
        [
            Refusal::Busy,
            Refusal::Faulted,
            Refusal::Armed,
            Refusal::Storage,
            Refusal::NotSimulated,
            Refusal::Undecodable,
        ]
        .map(Reply::Refused),
    );
    replies.extend(problems.map(|problem| {
        Reply::Refused(Refusal::Invalid {
            section: "controller",
            field: "zeta",
            problem,
        })
    }));
    let mut messages: Vec<Message<'static>> = replies
        .into_iter()
        .map(|reply| Message::Reply { seq: 1, reply })
        .collect();
    messages.push(Message::Event(Event::Samples(Batch {
        run: 1,
        first_tick: 0,
        count: 1,
        data: &[0, 0, 0, 0, 0, 0],
    })));
    let endings = [
        Ending::Job(End::Completed),
        Ending::Job(End::Failed(Failure::NoTravel { from: 0 })),
        Ending::Job(End::Failed(Failure::NoBreakaway { at: 0.0 })),
        Ending::Job(End::Failed(Failure::NoSlide { at: 0 })),
        Ending::Job(End::Fault(FaultCause::Stall)),
        Ending::Job(End::Beyond { counts: 0 }),
        Ending::Stopped,
        Ending::LinkLost,
    ];
    messages.extend(endings.into_iter().map(|end| {
        Message::Event(Event::Finished(Finished {
            run: 1,
            ticks: 1,
            last: Reading {
                counts: 0,
                motor: Some(0),
            },
            end,
            summary: Some(Summary {
                target: 0,
                final_counts: 0,
                settling_tick: Some(0),
                overshoot: 0,
                limit_cycle: false,
                final_kp: 0.0,
                fault: Some((0, FaultCause::Stall)),
                ticks: 1,
            }),
            hash: 0,
            samples: 1,
            dropped: 0,
        }))
    }));
    messages
}

/// The layout of every message kind, one per line, without repeats.
fn interface() -> String {
    let mut lines: Vec<String> = requests().iter().map(layout).collect();
    lines.extend(messages().iter().map(layout));
    let mut seen = std::collections::BTreeSet::new();
    lines.retain(|l| seen.insert(l.clone()));
    lines.join("\n") + "\n"
}

fn fnv1a(text: &str) -> u64 {
    let mut h = twinworm_control::hash::Fnv1a::new();
    h.write(text.as_bytes());
    h.finish()
}

#[test]
fn the_interface_is_as_recorded_and_hashed() {
    let text = interface();
    insta::assert_snapshot!("interface", text);
    assert_eq!(
        INTERFACE_HASH,
        fnv1a(&text),
        "the wire format changed: set INTERFACE_HASH to {:#018x} (and raise PROTOCOL_VERSION \
         if old hosts or boards cannot read it)",
        fnv1a(&text)
    );
}

/// The handshake's bytes never change: a host of any version can ask any board what it is.
#[test]
fn the_handshake_bytes_are_fixed() {
    let request = postcard::to_allocvec(&Request {
        seq: 7,
        command: Command::Info,
    })
    .unwrap();
    assert_eq!(request, [7, 0]);
    let info = Info {
        protocol: 1,
        interface: 2,
        firmware: [b'x'; 24],
        capabilities: caps(),
    };
    let reply = postcard::to_allocvec(&Message::Reply {
        seq: 7,
        reply: Reply::Info(info),
    })
    .unwrap();
    // Message::Reply (0), seq 7, Reply::Info (0), protocol 1, interface 2, the name...
    assert_eq!(&reply[..5], &[0, 7, 0, 1, 2]);
    assert_eq!(&reply[5..29], &[b'x'; 24]);
    let back: Message<'_> = postcard::from_bytes(&reply).unwrap();
    assert_eq!(
        back,
        Message::Reply {
            seq: 7,
            reply: Reply::Info(info)
        }
    );
}
