//! The keywords of `Plant`, discovered from the serde form of the plant's parameters.
//!
//! The nested Rust [`Params`] is flattened into one keyword per field, so that
//! `Plant(inertia=2.0, preload_drag=0.3)` reads naturally. The keywords come from the serde
//! form of `Params` ([`fields`]): adding a field to the plant crate adds its keyword here; the
//! compliant [`Drive`]'s keywords are derived the same way ([`drive_fields`]). A validation
//! error of the plant crate names the serde path (`actuator.torque_limit`); [`keyword_of`]
//! gives the keyword (`torque_limit`).

use indexmap::IndexMap;
use pyo3::prelude::*;
use serde_json::Value;
use std::sync::OnceLock;
use twinworm_plant::compliant::Drive;
use twinworm_plant::{DacResolution, Params, Profile};

/// How a parameter's value crosses into Python, told by its default in the serde tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    /// A float: a Python number, finite.
    Float,
    /// An unsigned integer (its width is checked by deserializing).
    Integer,
    /// A [`Profile`]: a number (flat) or `(mean, ((order, amplitude, phase), ...))`.
    Profile,
    /// A [`DacResolution`]: bits, or `None` for an unquantised converter.
    Dac,
}

/// One parameter: its Python keyword and the path of its key in the plant's serde tree (the
/// model-file key, also the field that [`twinworm_plant::ParamError`] names).
#[derive(Debug)]
pub struct Field {
    /// The Python keyword.
    pub keyword: String,
    /// The dotted serde path, `actuator.torque_limit`.
    pub path: String,
    /// The keys of the path, in the tree of its struct alone (`Params` or `Drive`).
    pub keys: Vec<String>,
    /// How its value crosses into Python.
    pub kind: Kind,
}

/// Sections of [`Params`] whose keywords carry the section's name (`lugre_stiffness`): their
/// fields alone would be vague, or clash (`stribeck_velocity`).
const PREFIXED: &[&str] = &["lugre"];

/// Keywords that are not the rule's of [`fields`]; kept because users and tests know them.
const RENAMED: &[(&str, &str)] = &[
    ("actuator.dac", "dac_bits"),
    ("encoder.noise", "encoder_noise"),
];

/// The serde tree of `p` (exact: a `Value` keeps each f64's bits).
pub fn tree(p: &Params) -> Value {
    serde_json::to_value(p).unwrap_or(Value::Null)
}

/// A serde tree whose objects keep their keys in the order written. A `serde_json::Value`
/// sorts them, and turning on serde_json's `preserve_order` here would turn it on for every
/// crate built with the bindings (cargo unifies features), changing the key order of the
/// JSON the command line writes; an [`IndexMap`] keeps the order for this reading alone.
#[derive(serde::Deserialize)]
#[serde(untagged)]
enum Ordered {
    Object(IndexMap<String, Ordered>),
    Array(Vec<Ordered>),
    Leaf(serde::de::IgnoredAny),
}

/// The key paths of the serde form of `value`, in the order its serializer writes them (the
/// fields' declaration order), each section before the keys inside it.
fn key_paths_in_order(value: &impl serde::Serialize) -> Vec<Vec<String>> {
    fn walk(node: &Ordered, prefix: &[String], out: &mut Vec<Vec<String>>) {
        match node {
            Ordered::Object(map) => {
                for (key, inner) in map {
                    let mut path = prefix.to_vec();
                    path.push(key.clone());
                    out.push(path.clone());
                    walk(inner, &path, out);
                }
            }
            Ordered::Array(items) => items.iter().for_each(|inner| walk(inner, prefix, out)),
            Ordered::Leaf(_) => {}
        }
    }
    let mut out = Vec::new();
    // The text is serde_json's own, so it reads back; a failure would leave no keywords,
    // which every test of the keywords shows.
    let text = serde_json::to_string(value).unwrap_or_default();
    if let Ok(tree) = serde_json::from_str::<Ordered>(&text) {
        walk(&tree, &[], &mut out);
    }
    out
}

/// The keyword of the parameter at `keys` by the rule: the last key; in a worm's friction
/// (`friction.worm_a.static_friction`) the key and the worm (`static_friction_a`); in a
/// [`PREFIXED`] section the section and the key; unless [`RENAMED`].
fn rule_keyword(path: &str, keys: &[String]) -> String {
    if let Some((_, k)) = RENAMED.iter().find(|(p, _)| *p == path) {
        return (*k).into();
    }
    let last = keys.last().map_or("", String::as_str);
    if let [.., worm, _] = keys
        && let Some(w) = worm.strip_prefix("worm_")
    {
        return format!("{last}_{w}");
    }
    match keys {
        [section, _] if PREFIXED.contains(&section.as_str()) => format!("{section}_{last}"),
        _ => last.into(),
    }
}

/// The parameters of the serde form `value` (its tree `default`) of one struct, in declaration order;
/// their keywords by [`rule_keyword`], spelt out in full (`prefix` and the keys) when the rule
/// names one like an earlier field or one of `taken`. `path_prefix` goes before each path.
fn collect_fields(
    value: &impl serde::Serialize,
    default: &Value,
    path_prefix: &str,
    taken: &[Field],
) -> Vec<Field> {
    let mut out: Vec<Field> = Vec::new();
    for keys in key_paths_in_order(value) {
        let path = keys.join(".");
        // Inside a value already taken (a profile's mean, a DAC's bits).
        if out
            .iter()
            .any(|f| path.starts_with(&format!("{}.", f.keys.join("."))))
        {
            continue;
        }
        let Some(node) = node(default, &keys) else {
            continue;
        };
        let kind = match node {
            Value::Number(n) if n.is_f64() => Kind::Float,
            Value::Number(_) => Kind::Integer,
            Value::Object(_) | Value::String(_)
                if serde_json::from_value::<Profile>(node.clone()).is_ok() =>
            {
                Kind::Profile
            }
            Value::Object(_) | Value::String(_)
                if serde_json::from_value::<DacResolution>(node.clone()).is_ok() =>
            {
                Kind::Dac
            }
            // A section: its fields follow.
            _ => continue,
        };
        let full_path = format!("{path_prefix}{path}");
        let mut keyword = rule_keyword(&full_path, &keys);
        if out.iter().chain(taken).any(|f| f.keyword == keyword) {
            // Two fields the rule names alike: the later one is spelt out in full.
            keyword = full_path.replace('.', "_");
        }
        out.push(Field {
            keyword,
            path: full_path,
            keys,
            kind,
        });
    }
    out
}

/// Every parameter of [`Params`], in declaration order, from its serde form: a new field of
/// the plant crate is a new keyword here with no edit.
pub fn fields() -> &'static [Field] {
    static FIELDS: OnceLock<Vec<Field>> = OnceLock::new();
    FIELDS.get_or_init(|| collect_fields(&Params::DEFAULT, &tree(&Params::DEFAULT), "", &[]))
}

/// Every parameter of the compliant [`Drive`], in declaration order, from its serde form, as
/// [`fields`] for the rigid ones: a new field of `Drive` is a new keyword with no edit. The
/// paths are those of `twinworm_plant::compliant::Params` (`drive.mesh_stiffness`), which its
/// validation errors name; the keys index the tree of the `Drive` alone.
pub fn drive_fields() -> &'static [Field] {
    static FIELDS: OnceLock<Vec<Field>> = OnceLock::new();
    FIELDS.get_or_init(|| {
        collect_fields(
            &Drive::DEFAULT,
            &drive_tree(&Drive::DEFAULT),
            "drive.",
            fields(),
        )
    })
}

/// The serde tree of a drive (exact, as [`tree`]).
pub fn drive_tree(d: &Drive) -> Value {
    serde_json::to_value(d).unwrap_or(Value::Null)
}

/// The node at `keys` of `tree`.
pub fn node<'a>(tree: &'a Value, keys: &[String]) -> Option<&'a Value> {
    keys.iter().try_fold(tree, |v, k| v.get(k))
}

/// The rigid parameter of `keyword`.
pub fn field(keyword: &str) -> Option<&'static Field> {
    fields().iter().find(|f| f.keyword == keyword)
}

/// The drive parameter of `keyword`.
pub fn drive_field(keyword: &str) -> Option<&'static Field> {
    drive_fields().iter().find(|f| f.keyword == keyword)
}

/// The rigid parameters and the drive's, for looking up a path.
fn all_fields() -> impl Iterator<Item = &'static Field> {
    fields().iter().chain(drive_fields())
}

/// The Python keyword(s) of a serde path: a parameter's keyword, or those of every parameter
/// under a section (`friction.worm_a`: `static_friction_a/dynamic_friction_a`).
pub fn keyword_of(path: &str) -> String {
    if let Some(f) = all_fields().find(|f| f.path == path) {
        return f.keyword.clone();
    }
    let under: Vec<&str> = all_fields()
        .filter(|f| f.path.starts_with(&format!("{path}.")))
        .map(|f| f.keyword.as_str())
        .collect();
    if under.is_empty() {
        path.into()
    } else {
        under.join("/")
    }
}

/// Every key path of the serde form of `Params::default()`, sections and the keys inside
/// values included, sorted (for the test that `Plant.PARAMETERS` covers the serde fields).
#[pyfunction]
pub fn plant_serde_fields() -> Vec<String> {
    fn walk(v: &Value, prefix: &str, out: &mut std::collections::BTreeSet<String>) {
        match v {
            Value::Object(m) => {
                for (k, v) in m {
                    let path = if prefix.is_empty() {
                        k.clone()
                    } else {
                        format!("{prefix}.{k}")
                    };
                    walk(v, &path, out);
                    out.insert(path);
                }
            }
            Value::Array(items) => items.iter().for_each(|v| walk(v, prefix, out)),
            _ => {}
        }
    }
    let mut out = std::collections::BTreeSet::new();
    walk(&tree(&Params::default()), "", &mut out);
    out.into_iter().collect()
}
