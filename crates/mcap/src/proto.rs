//! The samples as protobuf: the message as written ([`Sample`]), its descriptor for the MCAP
//! Schema record ([`file_descriptor_set`]), and the way back to a full [`SampleMessage`].
//!
//! Foxglove and Python's `mcap-protobuf-support` decode a protobuf channel from the
//! serialized `google.protobuf.FileDescriptorSet` in its schema (schema encoding `protobuf`,
//! schema name the message's full name `twinworm.Sample`), so no `.proto` file and no
//! twinworm code is needed to read a log. There is no `protoc` at build time: the message is
//! derived by hand with `prost` and its descriptor is built here from [`FIELDS`]; a test
//! decodes the derived message's bytes through the descriptor (`proto_tests`) so that the
//! two never drift apart.
//!
//! A sample carries only what no other record of the log fixes; the reader restores the rest
//! ([`Sample::into_message`]) so that it returns the same [`SampleMessage`] as from a JSON log:
//!
//! * `time` is the message's log time (ns of simulated time, exactly `time · 10⁹`);
//! * `position` is `counts · rad_per_count`, the encoder resolution of `/twinworm/config`;
//! * `target` is `counts + error_counts`; it is written only in the rare sample where that
//!   sum does not give it back (`error_counts` saturated at the `i64` range);
//! * `error`, `p` and `d` are written only when they differ, bit for bit, from what the
//!   other fields give ([`Derived`]: `error_counts · rad_per_count`, `kp · error`,
//!   `−(kd · velocity)`, the PD law's own arithmetic), which for the PD family is never.
//!
//! The Foxglove layout plots none of the fields left out; what it plots (`error_counts`,
//! `torque`, `velocity`, `kp_ratio`, `friction_level`) is always in the message.
//!
//! Defaults cost nothing in proto3: a zero integral term, no saturation, no fault are not on
//! the wire. Counts are `sint64` (zig-zag), so a negative count is as short as a positive one.

use super::schema::{SampleMessage, Saturation, Worm};
use prost_types::{
    DescriptorProto, EnumDescriptorProto, EnumValueDescriptorProto, FieldDescriptorProto,
    FileDescriptorProto, FileDescriptorSet, OneofDescriptorProto,
    field_descriptor_proto::{Label, Type},
};

/// Package of the protobuf messages.
pub const PACKAGE: &str = "twinworm";
/// Name of the sample message within [`PACKAGE`].
pub const MESSAGE: &str = "Sample";

/// One control period as written on `/twinworm/sample` (protobuf, `twinworm.Sample`); see
/// [`SampleMessage`] for the meaning and unit of each field.
#[derive(Clone, PartialEq, ::prost::Message)]
pub struct Sample {
    /// Index of the move within the log (proto field `move`).
    #[prost(uint32, tag = "1")]
    pub move_index: u32,
    /// Period index within the move.
    #[prost(uint32, tag = "2")]
    pub tick: u32,
    /// Encoder reading, counts.
    #[prost(sint64, tag = "3")]
    pub counts: i64,
    /// `target − counts` (saturating), counts.
    #[prost(sint64, tag = "4")]
    pub error_counts: i64,
    /// Position error, rad: only when not [`Derived::error`].
    #[prost(double, optional, tag = "5")]
    pub error: Option<f64>,
    /// Velocity estimate, rad/s.
    #[prost(double, tag = "6")]
    pub velocity: f64,
    /// Torque command after saturation, N·m.
    #[prost(double, tag = "7")]
    pub torque: f64,
    /// Proportional term, N·m: only when not [`Derived::p`].
    #[prost(double, optional, tag = "8")]
    pub p: Option<f64>,
    /// Derivative term, N·m: only when not [`Derived::d`].
    #[prost(double, optional, tag = "9")]
    pub d: Option<f64>,
    /// Integral term, N·m.
    #[prost(double, tag = "10")]
    pub i: f64,
    /// Proportional gain, N·m/rad.
    #[prost(double, tag = "11")]
    pub kp: f64,
    /// Derivative gain, N·m·s/rad.
    #[prost(double, tag = "12")]
    pub kd: f64,
    /// Fuzzy change of `Kp` in this tick, N·m/rad.
    #[prost(double, tag = "13")]
    pub delta_kp: f64,
    /// `Kp/Kp0`; absent when not finite.
    #[prost(double, optional, tag = "14")]
    pub kp_ratio: Option<f64>,
    /// Nominal static friction of the control worm at the position, N·m; absent when unknown.
    #[prost(double, optional, tag = "15")]
    pub friction_level: Option<f64>,
    /// Which limit clipped the command ([`SaturationCode`]).
    #[prost(enumeration = "SaturationCode", tag = "16")]
    pub saturation: i32,
    /// Control worm implied by the commands so far ([`WormCode`]).
    #[prost(enumeration = "WormCode", tag = "17")]
    pub worm: i32,
    /// The latched fault's description; empty when none.
    #[prost(string, tag = "18")]
    pub fault: String,
    /// Target, counts: only when `counts + error_counts` does not give it back.
    #[prost(sint64, optional, tag = "19")]
    pub target: Option<i64>,
}

/// [`Saturation`] on the wire (`twinworm.Sample.Saturation`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, ::prost::Enumeration)]
#[repr(i32)]
pub enum SaturationCode {
    /// No limit clipped the command.
    None = 0,
    /// Clipped at `+limit`.
    Upper = 1,
    /// Clipped at `−limit`.
    Lower = 2,
}

/// The control worm on the wire (`twinworm.Sample.Worm`): 0 until a torque with a sign.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord, ::prost::Enumeration)]
#[repr(i32)]
pub enum WormCode {
    /// No control worm yet.
    NoWorm = 0,
    /// Worm A.
    A = 1,
    /// Worm B.
    B = 2,
}

/// How a field is declared in the descriptor.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A scalar of this type, absent when default.
    Plain(Type),
    /// A proto3 `optional` scalar: present or absent.
    Optional(Type),
    /// An enum nested in `Sample`, by its name.
    Enum(&'static str),
}

/// The fields of `twinworm.Sample`: name, number, kind; the descriptor is built from this
/// table and the derived [`Sample`] is checked against it.
pub const FIELDS: &[(&str, i32, Kind)] = &[
    ("move", 1, Kind::Plain(Type::Uint32)),
    ("tick", 2, Kind::Plain(Type::Uint32)),
    ("counts", 3, Kind::Plain(Type::Sint64)),
    ("error_counts", 4, Kind::Plain(Type::Sint64)),
    ("error", 5, Kind::Optional(Type::Double)),
    ("velocity", 6, Kind::Plain(Type::Double)),
    ("torque", 7, Kind::Plain(Type::Double)),
    ("p", 8, Kind::Optional(Type::Double)),
    ("d", 9, Kind::Optional(Type::Double)),
    ("i", 10, Kind::Plain(Type::Double)),
    ("kp", 11, Kind::Plain(Type::Double)),
    ("kd", 12, Kind::Plain(Type::Double)),
    ("delta_kp", 13, Kind::Plain(Type::Double)),
    ("kp_ratio", 14, Kind::Optional(Type::Double)),
    ("friction_level", 15, Kind::Optional(Type::Double)),
    ("saturation", 16, Kind::Enum("Saturation")),
    ("worm", 17, Kind::Enum("Worm")),
    ("fault", 18, Kind::Plain(Type::String)),
    ("target", 19, Kind::Optional(Type::Sint64)),
];

/// The enums nested in `twinworm.Sample`: name and values (name, number), in the order of
/// [`SaturationCode`] and [`WormCode`].
pub const ENUMS: &[(&str, &[(&str, i32)])] = &[
    ("Saturation", &[("NONE", 0), ("UPPER", 1), ("LOWER", 2)]),
    ("Worm", &[("NO_WORM", 0), ("A", 1), ("B", 2)]),
];

/// The descriptor of `twinworm.Sample` (file `twinworm/sample.proto`, proto3).
pub fn file_descriptor() -> FileDescriptorProto {
    let mut oneofs = Vec::new();
    let field = |(name, number, kind): &(&str, i32, Kind)| {
        let mut f = FieldDescriptorProto {
            name: Some((*name).to_string()),
            json_name: Some((*name).to_string()),
            number: Some(*number),
            label: Some(Label::Optional as i32),
            ..FieldDescriptorProto::default()
        };
        match kind {
            Kind::Plain(t) => f.r#type = Some(*t as i32),
            Kind::Optional(t) => {
                // proto3 `optional`: a synthetic one-field oneof named `_<field>`.
                f.r#type = Some(*t as i32);
                f.proto3_optional = Some(true);
                f.oneof_index = Some(oneofs.len() as i32);
                oneofs.push(OneofDescriptorProto {
                    name: Some(format!("_{name}")),
                    options: None,
                });
            }
            Kind::Enum(e) => {
                f.r#type = Some(Type::Enum as i32);
                f.type_name = Some(format!(".{PACKAGE}.{MESSAGE}.{e}"));
            }
        }
        f
    };
    let fields: Vec<_> = FIELDS.iter().map(field).collect();
    let enums = ENUMS
        .iter()
        .map(|(name, values)| EnumDescriptorProto {
            name: Some((*name).to_string()),
            value: values
                .iter()
                .map(|(v, n)| EnumValueDescriptorProto {
                    name: Some((*v).to_string()),
                    number: Some(*n),
                    options: None,
                })
                .collect(),
            ..EnumDescriptorProto::default()
        })
        .collect();
    FileDescriptorProto {
        name: Some(format!("{PACKAGE}/sample.proto")),
        package: Some(PACKAGE.to_string()),
        message_type: vec![DescriptorProto {
            name: Some(MESSAGE.to_string()),
            field: fields,
            enum_type: enums,
            oneof_decl: oneofs,
            ..DescriptorProto::default()
        }],
        syntax: Some("proto3".to_string()),
        ..FileDescriptorProto::default()
    }
}

/// The serialized `FileDescriptorSet` of `twinworm.Sample`: the MCAP schema data.
pub fn file_descriptor_set() -> Vec<u8> {
    use prost::Message as _;
    FileDescriptorSet {
        file: vec![file_descriptor()],
    }
    .encode_to_vec()
}

impl From<Saturation> for SaturationCode {
    fn from(s: Saturation) -> Self {
        match s {
            Saturation::None => Self::None,
            Saturation::Upper => Self::Upper,
            Saturation::Lower => Self::Lower,
        }
    }
}

/// The worm of a code; `None` for [`WormCode::NoWorm`] or an unknown number.
fn worm_of(code: i32) -> Option<Worm> {
    match WormCode::try_from(code) {
        Ok(WormCode::A) => Some(Worm::A),
        Ok(WormCode::B) => Some(Worm::B),
        _ => None,
    }
}

/// The code of a worm.
pub fn worm_code(worm: Option<Worm>) -> WormCode {
    match worm {
        Some(Worm::A) => WormCode::A,
        Some(Worm::B) => WormCode::B,
        None => WormCode::NoWorm,
    }
}

impl Sample {
    /// The full sample: `time` from the log time `log_time_ns`, `position` from
    /// `rad_per_count` (NaN when the log has no configuration), `target` from
    /// `counts + error_counts` unless written.
    ///
    /// # Errors
    /// An unknown saturation code.
    pub fn into_message(
        self,
        log_time_ns: u64,
        rad_per_count: f64,
    ) -> Result<SampleMessage, String> {
        let saturation = match SaturationCode::try_from(self.saturation) {
            Ok(SaturationCode::None) => Saturation::None,
            Ok(SaturationCode::Upper) => Saturation::Upper,
            Ok(SaturationCode::Lower) => Saturation::Lower,
            Err(_) => return Err(format!("unknown saturation code {}", self.saturation)),
        };
        if self.worm != 0 && worm_of(self.worm).is_none() {
            return Err(format!("unknown worm code {}", self.worm));
        }
        let target = self
            .target
            .unwrap_or_else(|| self.counts.saturating_add(self.error_counts));
        let error = self
            .error
            .unwrap_or_else(|| Derived::error(self.error_counts, rad_per_count));
        let p = self.p.unwrap_or_else(|| Derived::p(self.kp, error));
        let d = self.d.unwrap_or_else(|| Derived::d(self.kd, self.velocity));
        Ok(SampleMessage {
            move_index: self.move_index,
            tick: self.tick,
            time: log_time_ns as f64 * 1e-9,
            target,
            counts: self.counts,
            position: self.counts as f64 * rad_per_count,
            error_counts: self.error_counts,
            error,
            velocity: self.velocity,
            torque: self.torque,
            p,
            d,
            i: self.i,
            kp: self.kp,
            kd: self.kd,
            delta_kp: self.delta_kp,
            kp_ratio: self.kp_ratio,
            friction_level: self.friction_level,
            saturation,
            worm: worm_of(self.worm),
            fault: (!self.fault.is_empty()).then_some(self.fault),
        })
    }
}

/// The values a sample's left-out fields are restored to: the PD law's arithmetic.
#[derive(Debug, Clone, Copy)]
pub struct Derived;

impl Derived {
    /// Position error from the count error, rad: `error_counts · rad_per_count`.
    pub fn error(error_counts: i64, rad_per_count: f64) -> f64 {
        error_counts as f64 * rad_per_count
    }
    /// Proportional term, N·m: `kp · error`.
    pub fn p(kp: f64, error: f64) -> f64 {
        kp * error
    }
    /// Derivative term (on the measurement), N·m: `−(kd · velocity)`.
    pub fn d(kd: f64, velocity: f64) -> f64 {
        -(kd * velocity)
    }
    /// `value` as written: `None` when it is `derived` bit for bit.
    pub fn unless(value: f64, derived: f64) -> Option<f64> {
        (value.to_bits() != derived.to_bits()).then_some(value)
    }
}

/// The `target` field of a sample: `None` when `counts + error_counts` gives it back.
pub fn target_field(target: i64, counts: i64, error_counts: i64) -> Option<i64> {
    (counts.checked_add(error_counts) != Some(target)).then_some(target)
}

#[cfg(test)]
#[path = "proto_tests.rs"]
mod proto_tests;
