//! The derived [`Sample`] and the descriptor built from [`FIELDS`] describe the same message:
//! the struct's bytes decode through the descriptor (with `prost-reflect`, an independent
//! decoder) to the same value in the field of the same name.

use super::*;
use prost::Message as _;
use prost_reflect::{DescriptorPool, DynamicMessage, Value};

/// A sample whose every field differs from its default and from every other field.
fn full() -> Sample {
    Sample {
        move_index: 7,
        tick: 1234,
        counts: -55_555,
        error_counts: 321,
        error: Some(1.5e-3),
        velocity: -0.25,
        torque: 3.75,
        p: Some(1.125),
        d: Some(-0.0625),
        i: 0.5,
        kp: 2_000.0,
        kd: 40.0,
        delta_kp: 12.5,
        kp_ratio: Some(1.25),
        friction_level: Some(0.875),
        saturation: SaturationCode::Lower as i32,
        worm: WormCode::B as i32,
        fault: "torque limit".to_string(),
        target: Some(-1),
    }
}

/// What the field `name` of [`full`] holds, by the struct's own field.
fn expected(s: &Sample, name: &str) -> Value {
    match name {
        "move" => Value::U32(s.move_index),
        "tick" => Value::U32(s.tick),
        "counts" => Value::I64(s.counts),
        "error_counts" => Value::I64(s.error_counts),
        "error" => Value::F64(s.error.unwrap_or(f64::NAN)),
        "velocity" => Value::F64(s.velocity),
        "torque" => Value::F64(s.torque),
        "p" => Value::F64(s.p.unwrap_or(f64::NAN)),
        "d" => Value::F64(s.d.unwrap_or(f64::NAN)),
        "i" => Value::F64(s.i),
        "kp" => Value::F64(s.kp),
        "kd" => Value::F64(s.kd),
        "delta_kp" => Value::F64(s.delta_kp),
        "kp_ratio" => Value::F64(s.kp_ratio.unwrap_or(f64::NAN)),
        "friction_level" => Value::F64(s.friction_level.unwrap_or(f64::NAN)),
        "saturation" => Value::EnumNumber(s.saturation),
        "worm" => Value::EnumNumber(s.worm),
        "fault" => Value::String(s.fault.clone()),
        "target" => Value::I64(s.target.unwrap_or(0)),
        other => panic!("a field {other} that the struct does not have"),
    }
}

fn descriptor() -> prost_reflect::MessageDescriptor {
    let pool = DescriptorPool::decode(file_descriptor_set().as_slice()).unwrap();
    pool.get_message_by_name(&format!("{PACKAGE}.{MESSAGE}"))
        .unwrap()
}

#[test]
fn the_struct_decodes_through_the_descriptor_field_by_field() {
    let desc = descriptor();
    assert_eq!(desc.fields().count(), FIELDS.len());
    let sample = full();
    let bytes = sample.encode_to_vec();
    let dynamic = DynamicMessage::decode(desc.clone(), bytes.as_slice()).unwrap();
    for (name, number, _) in FIELDS {
        let field = desc.get_field_by_name(name).unwrap();
        assert_eq!(field.number(), *number as u32, "{name}");
        assert!(
            dynamic.has_field(&field),
            "{name} is not set from the struct"
        );
        assert_eq!(
            *dynamic.get_field(&field),
            expected(&sample, name),
            "{name}"
        );
    }
    // Nothing in the bytes is unknown to the descriptor: re-encoded, they are the same.
    assert_eq!(dynamic.encode_to_vec(), bytes);
}

#[test]
fn defaults_and_absent_optionals_are_not_on_the_wire() {
    let empty = Sample::default();
    assert!(empty.encode_to_vec().is_empty());
    let desc = descriptor();
    let dynamic = DynamicMessage::decode(desc.clone(), &[][..]).unwrap();
    for name in ["error", "p", "d", "kp_ratio", "friction_level", "target"] {
        let field = desc.get_field_by_name(name).unwrap();
        assert!(field.supports_presence(), "{name} is proto3 optional");
        assert!(!dynamic.has_field(&field), "{name}");
    }
}

#[test]
fn enum_values_name_the_codes() {
    let desc = descriptor();
    let names = |field: &str| -> Vec<(String, i32)> {
        let f = desc.get_field_by_name(field).unwrap();
        let e = f.kind().as_enum().unwrap().clone();
        e.values()
            .map(|v| (v.name().to_string(), v.number()))
            .collect()
    };
    let saturation: Vec<_> = [Saturation::None, Saturation::Upper, Saturation::Lower]
        .map(|s| SaturationCode::from(s) as i32)
        .into();
    assert_eq!(
        names("saturation"),
        [
            ("NONE", saturation[0]),
            ("UPPER", saturation[1]),
            ("LOWER", saturation[2])
        ]
        .map(|(n, c)| (n.to_string(), c))
    );
    assert_eq!(
        names("worm"),
        [
            ("NO_WORM", worm_code(None) as i32),
            ("A", worm_code(Some(Worm::A)) as i32),
            ("B", worm_code(Some(Worm::B)) as i32)
        ]
        .map(|(n, c)| (n.to_string(), c))
    );
}

#[test]
fn the_reader_restores_what_is_left_out() {
    let mut s = full();
    s.target = None;
    let rad_per_count = core::f64::consts::TAU / 200_000.0;
    let m = s
        .clone()
        .into_message(1_234_000_000, rad_per_count)
        .unwrap();
    assert_eq!(m.time, 1_234_000_000_f64 * 1e-9);
    assert_eq!(m.position, s.counts as f64 * rad_per_count);
    assert_eq!(m.target, s.counts + s.error_counts);
    // Written: read as written.
    assert_eq!((m.error, m.p, m.d), (1.5e-3, 1.125, -0.0625));
    // Left out: the PD law's arithmetic on the other fields.
    (s.error, s.p, s.d) = (None, None, None);
    let m = s.clone().into_message(0, rad_per_count).unwrap();
    assert_eq!(m.error, 321.0 * rad_per_count);
    assert_eq!(m.p, 2_000.0 * m.error);
    assert_eq!(m.d, -(40.0 * -0.25));
    assert_eq!(Derived::unless(m.p, Derived::p(s.kp, m.error)), None);
    assert_eq!(Derived::unless(1.0, Derived::p(s.kp, m.error)), Some(1.0));
    // NaN is compared by its bits, so a NaN term is restored as the same NaN.
    assert_eq!(Derived::unless(f64::NAN, f64::NAN), None);
    assert!(Derived::unless(f64::NAN, 0.0).is_some_and(f64::is_nan));
    assert_eq!(m.saturation, Saturation::Lower);
    assert_eq!(m.worm, Some(Worm::B));
    assert_eq!(m.fault.as_deref(), Some("torque limit"));
    // A target that the sum cannot give back is written.
    assert_eq!(target_field(i64::MAX, -1, i64::MAX), Some(i64::MAX));
    assert_eq!(target_field(10, 4, 6), None);
    assert_eq!(target_field(i64::MIN, 1, i64::MIN), Some(i64::MIN));
    let mut bad = full();
    bad.saturation = 9;
    assert!(bad.into_message(0, 1.0).is_err());
}
