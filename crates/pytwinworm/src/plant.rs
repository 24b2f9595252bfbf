//! `pytwinworm.Plant`: the simulated mechanism's parameters and friction model.
//!
//! The nested Rust [`Params`] is flattened into one keyword per field, so that
//! `Plant(inertia=2.0, preload_drag=0.3)` reads naturally. The keywords come from the serde
//! form of `Params` ([`fields`]): adding a field to the plant crate adds its keyword here. A
//! validation error of the plant crate, which names the serde path (`actuator.torque_limit`),
//! is reported under the keyword (`torque_limit`); `Plant.PATHS` maps one to the other.
//!
//! `Plant(compliant=True, mesh_stiffness=1.2e6)` is the compliant three-body drive of
//! `twinworm_plant::compliant`: the same rigid keywords plus one per field of
//! [`Drive`], derived the same way from its serde form ([`drive_fields`]), so a new drive field
//! is a new keyword with no edit here; `Plant.DRIVE_PATHS` maps them to the paths its
//! validation errors name (`drive.mesh_stiffness`).

use crate::convert::{integer, number, sequence, string, type_name, value_error};
use crate::error::Error;
use pyo3::exceptions::{PyAttributeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde_json::Value;
use std::sync::OnceLock;
use twinworm_control::sim::PositionClass;
use twinworm_lab::experiment::{FrictionModel, PlantModel, classes};
use twinworm_plant::compliant::{self, Drive};
use twinworm_plant::{DacResolution, Harmonic, MAX_HARMONICS, Params, Profile, Worm};

/// The friction model of a simulation: one of the laboratory's [`FrictionModel`]s, or no
/// friction at all.
///
/// Only [`Frictionless`](Self::Frictionless) is pytwinworm's own: the Table 1 experiment
/// needs friction, so the laboratory's enum has no such variant, while `simulate` can run
/// the ideal mechanism ([`twinworm_plant::Frictionless`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Model {
    /// A friction law of the laboratory (Karnopp, the paper's, by default).
    Friction(FrictionModel),
    /// No friction at all.
    Frictionless,
}

impl Default for Model {
    fn default() -> Self {
        Self::Friction(FrictionModel::default())
    }
}

impl Model {
    /// The Python name of the frictionless model.
    const FRICTIONLESS: &'static str = "frictionless";

    /// The Python name: [`FrictionModel::name`], or `"frictionless"`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Friction(m) => m.name(),
            Self::Frictionless => Self::FRICTIONLESS,
        }
    }

    /// Parses a Python name.
    pub fn parse(s: &str) -> Result<Self, String> {
        if s == Self::FRICTIONLESS {
            return Ok(Self::Frictionless);
        }
        s.parse()
            .map(Self::Friction)
            .map_err(|e: <FrictionModel as core::str::FromStr>::Err| {
                format!("model: {e}; or {:?}", Self::FRICTIONLESS)
            })
    }
}

/// How a parameter's value crosses into Python, told by its default in the serde tree.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Kind {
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
    keys: Vec<String>,
    kind: Kind,
}

/// Sections of [`Params`] whose keywords carry the section's name (`lugre_stiffness`): their
/// fields alone would be vague, or clash (`stribeck_velocity`).
const PREFIXED: &[&str] = &["lugre"];

/// Keywords that are not the rule's of [`fields`]; kept because users and tests know them.
const RENAMED: &[(&str, &str)] = &[
    ("actuator.dac", "dac_bits"),
    ("encoder.noise", "encoder_noise"),
];

/// What each parameter is, by serde path, for `Plant.PARAMETERS` (help text only: a field
/// missing here is still a keyword, described by its path). The units and meanings are
/// those documented on `twinworm_plant::Params`.
const DESCRIPTIONS: &[(&str, &str)] = &[
    ("inertia", "inertia J at the wheel, kg·m²"),
    ("period", "control period, s"),
    ("teeth", "teeth Z of the worm wheel"),
    (
        "actuator.dac",
        "DAC resolution in bits (1..=24), None: unquantised",
    ),
    ("actuator.dac_min_v", "lowest DAC output, V"),
    ("actuator.dac_max_v", "upper end of the DAC range, V"),
    ("actuator.motor_gain", "motor torque per DAC volt, N·m/V"),
    ("actuator.gear_ratio", "worm gear ratio N"),
    ("actuator.torque_limit", "wheel torque saturation, N·m"),
    ("encoder.counts_per_rev", "encoder counts per revolution"),
    ("encoder.noise", "encoder read noise, counts (1σ)"),
    (
        "friction.worm_a.static_friction",
        "static friction profile of worm A, (mean, ((order, amplitude, phase), ...)), N·m",
    ),
    (
        "friction.worm_a.dynamic_friction",
        "dynamic friction profile of worm A, N·m",
    ),
    (
        "friction.worm_b.static_friction",
        "static friction profile of worm B, N·m",
    ),
    (
        "friction.worm_b.dynamic_friction",
        "dynamic friction profile of worm B, N·m",
    ),
    ("friction.preload_drag", "preload drag T_pre, N·m"),
    ("friction.viscous", "viscous coefficient B, N·m·s/rad"),
    (
        "friction.zero_velocity_band",
        "Karnopp zero-velocity band DV, rad/s",
    ),
    (
        "friction.variation",
        "per-move friction variation, relative 1σ",
    ),
    ("lugre.stiffness", "LuGre bristle stiffness σ0, N·m/rad"),
    ("lugre.damping", "LuGre bristle damping σ1, N·m·s/rad"),
    ("lugre.stribeck_velocity", "LuGre Stribeck velocity, rad/s"),
    ("lugre.substep", "LuGre integration sub-step, s"),
    (
        "stribeck.stribeck_velocity",
        "Stribeck velocity of the Stribeck model, rad/s",
    ),
];

/// The serde tree of `p` (exact: a `Value` keeps each f64's bits).
fn tree(p: &Params) -> Value {
    serde_json::to_value(p).unwrap_or(Value::Null)
}

/// The key paths of a serializer's JSON text, in the order written (the fields' declaration
/// order; a `serde_json::Map` would sort them).
fn key_paths_in_order(json: &str) -> Vec<Vec<String>> {
    // Per open object or array: the key being written (objects only).
    let mut stack: Vec<Option<String>> = Vec::new();
    let mut out = Vec::new();
    let mut last_string = String::new();
    let mut chars = json.chars();
    while let Some(c) = chars.next() {
        match c {
            '"' => {
                last_string.clear();
                while let Some(c) = chars.next() {
                    match c {
                        '"' => break,
                        '\\' => last_string.extend(chars.next()),
                        c => last_string.push(c),
                    }
                }
            }
            '{' | '[' => stack.push(None),
            '}' | ']' => {
                stack.pop();
            }
            ':' => {
                if let Some(top) = stack.last_mut() {
                    *top = Some(core::mem::take(&mut last_string));
                }
                out.push(stack.iter().flatten().cloned().collect());
            }
            _ => {}
        }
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

/// The parameters of the serde form `text`/`default` of one struct, in declaration order;
/// their keywords by [`rule_keyword`], spelt out in full (`prefix` and the keys) when the rule
/// names one like an earlier field or one of `taken`. `path_prefix` goes before each path.
fn collect_fields(text: &str, default: &Value, path_prefix: &str, taken: &[Field]) -> Vec<Field> {
    let mut out: Vec<Field> = Vec::new();
    for keys in key_paths_in_order(text) {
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
    FIELDS.get_or_init(|| {
        let text = serde_json::to_string(&Params::DEFAULT).unwrap_or_default();
        collect_fields(&text, &tree(&Params::DEFAULT), "", &[])
    })
}

/// Every parameter of the compliant [`Drive`], in declaration order, from its serde form, as
/// [`fields`] for the rigid ones: a new field of `Drive` is a new keyword with no edit. The
/// paths are those of `twinworm_plant::compliant::Params` (`drive.mesh_stiffness`), which its
/// validation errors name; the keys index the tree of the `Drive` alone.
pub fn drive_fields() -> &'static [Field] {
    static FIELDS: OnceLock<Vec<Field>> = OnceLock::new();
    FIELDS.get_or_init(|| {
        let text = serde_json::to_string(&Drive::DEFAULT).unwrap_or_default();
        collect_fields(&text, &drive_tree(&Drive::DEFAULT), "drive.", fields())
    })
}

/// The serde tree of a drive (exact, as [`tree`]).
fn drive_tree(d: &Drive) -> Value {
    serde_json::to_value(d).unwrap_or(Value::Null)
}

/// The node at `keys` of `tree`.
fn node<'a>(tree: &'a Value, keys: &[String]) -> Option<&'a Value> {
    keys.iter().try_fold(tree, |v, k| v.get(k))
}

fn field(keyword: &str) -> Option<&'static Field> {
    fields().iter().find(|f| f.keyword == keyword)
}

fn drive_field(keyword: &str) -> Option<&'static Field> {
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
#[pyfunction(name = "_plant_serde_fields")]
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

fn profile_to_py<'py>(py: Python<'py>, p: &Profile) -> PyResult<Bound<'py, PyTuple>> {
    let h: Vec<(u16, f64, f64)> = p
        .harmonics()
        .iter()
        .map(|h| (h.order, h.amplitude, h.phase))
        .collect();
    PyTuple::new(
        py,
        [
            p.mean().into_pyobject(py)?.into_any(),
            PyTuple::new(py, h)?.into_any(),
        ],
    )
}

fn profile_from_py(what: &str, obj: &Bound<'_, PyAny>) -> PyResult<Profile> {
    if let Ok(x) = number(what, obj) {
        return Ok(Profile::constant(x));
    }
    let parts = sequence(what, obj).map_err(|_| {
        value_error(format!(
            "{what}: expected a number or (mean, ((order, amplitude, phase), ...)), got {}",
            type_name(obj)
        ))
    })?;
    let [mean, harmonics] = parts.as_slice() else {
        return Err(value_error(format!(
            "{what}: expected (mean, ((order, amplitude, phase), ...)), got {} items",
            parts.len()
        )));
    };
    let mean = number(&format!("{what} mean"), mean)?;
    let items = sequence(&format!("{what} harmonics"), harmonics)?;
    if items.len() > MAX_HARMONICS {
        return Err(value_error(format!(
            "{what}: at most {MAX_HARMONICS} harmonics, got {}",
            items.len()
        )));
    }
    let mut hs = Vec::with_capacity(items.len());
    for (i, h) in items.iter().enumerate() {
        let hw = format!("{what} harmonic {i}");
        let t = sequence(&hw, h)?;
        let [order, amplitude, phase] = t.as_slice() else {
            return Err(value_error(format!(
                "{hw}: expected (order, amplitude, phase), got {} items",
                t.len()
            )));
        };
        let order = integer(&format!("{hw} order"), order, 1, i128::from(u16::MAX))?;
        hs.push(Harmonic::new(
            u16::try_from(order).unwrap_or(1),
            number(&format!("{hw} amplitude"), amplitude)?,
            number(&format!("{hw} phase"), phase)?,
        ));
    }
    Profile::from_slice(mean, &hs).map_err(|_| value_error(format!("{what}: too many harmonics")))
}

fn internal(e: impl core::fmt::Display) -> PyErr {
    Error::Internal(format!("plant parameters: {e}")).into()
}

/// The Python value of parameter `f`, from its node in the serde tree.
fn to_py<'py>(py: Python<'py>, f: &Field, v: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match f.kind {
        Kind::Float => v.as_f64().into_pyobject(py)?.into_any(),
        Kind::Integer => v.as_u64().into_pyobject(py)?.into_any(),
        Kind::Profile => {
            let p: Profile = serde_json::from_value(v.clone()).map_err(internal)?;
            profile_to_py(py, &p)?.into_any()
        }
        Kind::Dac => match serde_json::from_value(v.clone()).map_err(internal)? {
            DacResolution::Bits(n) => n.into_pyobject(py)?.into_any(),
            DacResolution::Continuous => py.None().into_bound(py),
        },
    })
}

/// The serde node of parameter `f` from the Python value `v` (type and shape checked here,
/// widths by deserializing, values by [`Params::validate`] afterwards).
fn from_py(f: &Field, v: &Bound<'_, PyAny>) -> PyResult<Value> {
    let name = f.keyword.as_str();
    let not_finite = || value_error(format!("{name} must be finite"));
    Ok(match f.kind {
        Kind::Float => {
            // JSON has no NaN: refuse it here, as validation would.
            let x = number(name, v)?;
            serde_json::Number::from_f64(x)
                .ok_or_else(not_finite)?
                .into()
        }
        Kind::Integer => integer(name, v, 0, i128::from(u64::MAX))?
            .try_into()
            .map(|n: u64| n.into())
            .map_err(|_| value_error(format!("{name}: out of range")))?,
        Kind::Profile => {
            let p = profile_from_py(name, v)?;
            let finite = p.mean().is_finite()
                && p.harmonics()
                    .iter()
                    .all(|h| h.amplitude.is_finite() && h.phase.is_finite());
            if !finite {
                return Err(not_finite());
            }
            serde_json::to_value(p).map_err(internal)?
        }
        Kind::Dac => {
            let dac = if v.is_none() {
                DacResolution::Continuous
            } else {
                DacResolution::Bits(integer(name, v, 0, 255)? as u8)
            };
            serde_json::to_value(dac).map_err(internal)?
        }
    })
}

/// The value of keyword `name` of `p`.
pub fn get_param<'py>(py: Python<'py>, p: &Params, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let f = field(name)
        .ok_or_else(|| PyAttributeError::new_err(format!("Plant has no parameter {name:?}")))?;
    let t = tree(p);
    to_py(py, f, node(&t, &f.keys).unwrap_or(&Value::Null))
}

/// The TypeError of an unknown keyword, listing the known ones.
fn unknown_keyword(name: &str) -> PyErr {
    PyTypeError::new_err(format!(
        "Plant() got an unexpected keyword argument {name:?} (parameters: model, compliant, {}; \
         with compliant=True also {})",
        fields()
            .iter()
            .map(|f| f.keyword.as_str())
            .collect::<Vec<_>>()
            .join(", "),
        drive_fields()
            .iter()
            .map(|f| f.keyword.as_str())
            .collect::<Vec<_>>()
            .join(", ")
    ))
}

/// `value` (serde tree `t`) with the parameters `kw` set, each checked as it is set (its
/// Python type and shape, then its width by deserializing with `from`).
fn set_in<'py, T>(
    mut t: Value,
    value: T,
    kw: impl IntoIterator<Item = (&'static Field, Bound<'py, PyAny>)>,
    from: impl Fn(Value) -> Result<T, serde_json::Error>,
) -> PyResult<T> {
    let mut out = value;
    for (f, v) in kw {
        let value = from_py(f, &v)?;
        let mut slot = &mut t;
        for k in &f.keys {
            slot = slot
                .get_mut(k)
                .ok_or_else(|| internal(format!("no key {:?}", f.path)))?;
        }
        *slot = value;
        // Deserializing checks what the Python value cannot show (an integer's width).
        out = from(t.clone()).map_err(|e| value_error(format!("{}: {e}", f.keyword)))?;
    }
    Ok(out)
}

/// `p` with the keyword parameters `kw` set (each checked as it is set; values by
/// [`Params::validate`] afterwards).
pub fn set_params<'py>(
    p: &Params,
    kw: impl IntoIterator<Item = (String, Bound<'py, PyAny>)>,
) -> PyResult<Params> {
    let kw = kw
        .into_iter()
        .map(|(name, v)| {
            field(&name)
                .map(|f| (f, v))
                .ok_or_else(|| unknown_keyword(&name))
        })
        .collect::<PyResult<Vec<_>>>()?;
    set_in(tree(p), *p, kw, serde_json::from_value)
}

/// `d` with the drive keyword parameters `kw` set (values by
/// `twinworm_plant::compliant::Params::validate` afterwards).
pub fn set_drive<'py>(
    d: &Drive,
    kw: impl IntoIterator<Item = (&'static Field, Bound<'py, PyAny>)>,
) -> PyResult<Drive> {
    set_in(drive_tree(d), *d, kw, serde_json::from_value)
}

/// Parses a worm name.
pub fn worm(obj: &Bound<'_, PyAny>) -> PyResult<Worm> {
    match string("worm", obj)?.as_str() {
        "A" | "a" => Ok(Worm::A),
        "B" | "b" => Ok(Worm::B),
        other => Err(value_error(format!(
            "worm: expected \"A\" (positive torque) or \"B\" (negative torque), got {other:?}"
        ))),
    }
}

/// Parses a position class name: [`PositionClass::name`] (`friction-increase`), or with
/// underscores (`friction_increase`).
pub fn position_class(s: &str) -> Result<PositionClass, String> {
    PositionClass::ALL
        .into_iter()
        .find(|c| c.name() == s || c.name().replace('-', "_") == s)
        .ok_or_else(|| {
            let names: Vec<String> = PositionClass::ALL
                .iter()
                .map(|c| format!("{:?}", c.name()))
                .collect();
            format!(
                "position_class: expected one of {}, got {s:?}",
                names.join(", ")
            )
        })
}

/// What each drive parameter is, by serde path, for `Plant.DRIVE_PARAMETERS` (help text only,
/// as [`DESCRIPTIONS`]; the units and ranges are those documented on
/// `twinworm_plant::compliant::Drive`).
const DRIVE_DESCRIPTIONS: &[(&str, &str)] = &[
    (
        "drive.rotor_inertia",
        "rotor inertia J_r at the wheel, kg·m²",
    ),
    (
        "drive.worm_inertia",
        "inertia J_k of both worms and their clutches at the wheel, kg·m²",
    ),
    (
        "drive.shaft_stiffness",
        "shaft and clutch stiffness k1 (rotor to worms), N·m/rad at the wheel",
    ),
    (
        "drive.mesh_stiffness",
        "worm-wheel mesh and thrust bearing stiffness k2, N·m/rad",
    ),
    ("drive.damping_ratio", "damping ratio ζ of each coupling"),
    (
        "drive.dead_band",
        "full width 2b of the clutch-handover dead band in θ_r − θ_k, rad",
    ),
    (
        "drive.rotor_friction",
        "share of the mean friction carried by the rotor (Coulomb)",
    ),
    (
        "drive.wheel_friction",
        "share of the mean friction carried by the table bearing (Coulomb)",
    ),
    (
        "drive.amplifier_offset",
        "amplifier torque offset, N·m at the wheel",
    ),
    (
        "drive.cogging_amplitude",
        "motor cogging amplitude T_c, N·m at the wheel",
    ),
    (
        "drive.cogging_periods",
        "cogging periods P per motor revolution",
    ),
    (
        "drive.motor_counts_per_rev",
        "counts per motor revolution of the motor's own encoder (0: none)",
    ),
];

/// `(keyword, description)` of each field, the description from `descriptions` or the path.
fn described(fields: &[Field], descriptions: &[(&str, &str)]) -> Vec<(String, String)> {
    fields
        .iter()
        .map(|f| {
            let what = descriptions
                .iter()
                .find(|(p, _)| *p == f.path)
                .map_or_else(|| f.path.clone(), |(_, d)| (*d).to_string());
            (f.keyword.clone(), what)
        })
        .collect()
}

/// The simulated twin-worm index table: every parameter of the plant crate by keyword, and
/// the friction model; with ``compliant=True`` the three-body compliant drive
/// (``twinworm_plant::compliant``) instead of the rigid wheel.
///
/// Args:
///     model: ``"karnopp"`` (default, the paper's), ``"lugre"``, ``"stribeck"`` or
///         ``"frictionless"``; the compliant drive has Karnopp contacts only.
///     compliant: ``True`` for the compliant drive: rotor, worm group and wheel on two
///         springs, with the clutch-handover dead band (default ``False``, the rigid wheel).
///     **params: any of ``Plant.PARAMETERS`` (defaults: those of ``twinworm_plant::Params``,
///         documented there with their units); friction profiles are a number (flat) or ``(mean, ((order, amplitude, phase), ...))`` with at most 4
///         harmonics, ``T(θ) = mean + Σ a·cos(k·θ − φ)``. With ``compliant=True`` also any
///         of ``Plant.DRIVE_PARAMETERS`` (defaults: ``twinworm_plant::compliant::Drive``);
///         ``inertia`` is then the total of rotor, worms and wheel.
///
/// Raises:
///     ValueError: naming the parameter, if a value is invalid (NaN, out of range...), or
///         a drive parameter given for the rigid plant.
///     TypeError: for an unknown keyword.
///
/// >>> import pytwinworm as tw
/// >>> tw.Plant(inertia=2.0).inertia
/// 2.0
/// >>> tw.Plant(compliant=True, mesh_stiffness=1.2e6).mesh_stiffness
/// 1200000.0
#[pyclass(frozen, name = "Plant", module = "pytwinworm")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyPlant {
    /// The parameters (validated); with a drive, the compliant plant's rigid part.
    pub params: Params,
    /// The friction model (Karnopp with a drive).
    pub model: Model,
    /// The compliant drive; `None`: the rigid wheel.
    pub drive: Option<Drive>,
}

impl PyPlant {
    /// A validated rigid plant.
    pub fn new_checked(params: Params, model: Model) -> PyResult<Self> {
        Self::with_drive_checked(params, model, None)
    }

    /// A validated plant, compliant if `drive` is given (then Karnopp only, and buildable:
    /// its sub-step count within the plant's limit).
    pub fn with_drive_checked(
        params: Params,
        model: Model,
        drive: Option<Drive>,
    ) -> PyResult<Self> {
        match drive {
            None => params.validate().map_err(Error::from)?,
            Some(drive) => {
                if model != Model::Friction(FrictionModel::Karnopp) {
                    return Err(value_error(format!(
                        "model: the compliant drive has Karnopp contacts only, got model={:?}",
                        model.name()
                    )));
                }
                let p = compliant::Params {
                    rigid: params,
                    drive,
                };
                compliant::Plant::new(p, 0).map_err(Error::from)?;
            }
        }
        Ok(Self {
            params,
            model,
            drive,
        })
    }

    /// The compliant plant's parameters, `None` for the rigid wheel.
    pub fn compliant_params(&self) -> Option<compliant::Params> {
        self.drive.map(|drive| compliant::Params {
            rigid: self.params,
            drive,
        })
    }

    /// The laboratory's simulator choice for this plant.
    pub fn plant_model(&self) -> PlantModel {
        self.drive.map_or(PlantModel::Rigid, PlantModel::Compliant)
    }

    fn with_kwargs(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut model = self.model;
        let mut drive = self.drive;
        let mut changed = Vec::new();
        let mut drive_changed = Vec::new();
        if let Some(kw) = kwargs {
            // `compliant` first: it decides whether the drive keywords apply.
            if let Some(v) = kw.get_item("compliant")? {
                let on: bool = v.extract().map_err(|_| {
                    value_error(format!(
                        "compliant: expected True or False, got {}",
                        type_name(&v)
                    ))
                })?;
                drive = match (on, drive) {
                    (true, Some(d)) => Some(d),
                    (true, None) => Some(Drive::DEFAULT),
                    (false, _) => None,
                };
            }
            for (k, v) in kw.iter() {
                let key = string("keyword", &k)?;
                if key == "model" {
                    model = Model::parse(&string("model", &v)?).map_err(value_error)?;
                } else if key == "compliant" {
                } else if let Some(f) = drive_field(&key) {
                    if drive.is_none() {
                        return Err(value_error(format!(
                            "{key}: a parameter of the compliant drive; pass compliant=True"
                        )));
                    }
                    drive_changed.push((f, v));
                } else {
                    changed.push((key, v));
                }
            }
        }
        let params = if changed.is_empty() {
            self.params
        } else {
            set_params(&self.params, changed)?
        };
        let drive = match drive {
            Some(d) if !drive_changed.is_empty() => Some(set_drive(&d, drive_changed)?),
            other => other,
        };
        Self::with_drive_checked(params, model, drive)
    }
}

#[pymethods]
impl PyPlant {
    #[new]
    #[pyo3(signature = (**params))]
    fn py_new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        Self {
            params: Params::DEFAULT,
            model: Model::default(),
            drive: None,
        }
        .with_kwargs(params)
    }

    /// The parameter keywords, with what each one is.
    #[classattr]
    #[allow(non_snake_case)]
    fn PARAMETERS() -> Vec<(String, String)> {
        described(fields(), DESCRIPTIONS)
    }

    /// The keywords of the compliant drive (``compliant=True``), with what each one is.
    #[classattr]
    #[allow(non_snake_case)]
    fn DRIVE_PARAMETERS() -> Vec<(String, String)> {
        described(drive_fields(), DRIVE_DESCRIPTIONS)
    }

    /// The path of each drive keyword's key in ``twinworm_plant::compliant::Params``
    /// serialized (``drive.mesh_stiffness``), which its validation errors name.
    #[classattr]
    #[allow(non_snake_case)]
    fn DRIVE_PATHS(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        for f in drive_fields() {
            d.set_item(&f.keyword, &f.path)?;
        }
        Ok(d)
    }

    /// The path of each keyword's key in a model file (``twinworm_plant::Params`` serialized),
    /// which is also the field a validation error of the plant crate names.
    #[classattr]
    #[allow(non_snake_case)]
    fn PATHS(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        for f in fields() {
            d.set_item(&f.keyword, &f.path)?;
        }
        Ok(d)
    }

    /// A copy with some parameters (or the model) changed, validated.
    #[pyo3(signature = (**params))]
    fn replace(&self, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        self.with_kwargs(params)
    }

    /// Every parameter by keyword, plus ``model``; for the compliant drive also
    /// ``compliant=True`` and every drive parameter.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("model", self.model.name())?;
        if self.drive.is_some() {
            d.set_item("compliant", true)?;
        }
        let t = tree(&self.params);
        for f in fields() {
            d.set_item(
                &f.keyword,
                to_py(py, f, node(&t, &f.keys).unwrap_or(&Value::Null))?,
            )?;
        }
        if let Some(drive) = &self.drive {
            let t = drive_tree(drive);
            for f in drive_fields() {
                d.set_item(
                    &f.keyword,
                    to_py(py, f, node(&t, &f.keys).unwrap_or(&Value::Null))?,
                )?;
            }
        }
        Ok(d)
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        if let Some(f) = drive_field(name) {
            let Some(drive) = &self.drive else {
                return Err(PyAttributeError::new_err(format!(
                    "{name}: a parameter of the compliant drive; this Plant is rigid \
                     (Plant(compliant=True, ...))"
                )));
            };
            let t = drive_tree(drive);
            return to_py(py, f, node(&t, &f.keys).unwrap_or(&Value::Null));
        }
        get_param(py, &self.params, name)
    }

    /// Whether this is the compliant drive (``compliant=True``) rather than the rigid wheel.
    #[getter]
    fn compliant(&self) -> bool {
        self.drive.is_some()
    }

    /// The friction model's name.
    #[getter]
    fn model(&self) -> &'static str {
        self.model.name()
    }

    /// Wheel angle of one encoder count, rad.
    #[getter]
    fn rad_per_count(&self) -> f64 {
        core::f64::consts::TAU / f64::from(self.params.encoder.counts_per_rev)
    }

    /// Nominal static friction ``T_s,w(θ) + T_pre`` of ``worm`` at ``theta`` (rad,
    /// array-like), N·m, without per-move variation.
    #[pyo3(signature = (theta, worm="A"))]
    fn static_friction<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        worm: &str,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let w = self::worm(&worm.into_pyobject(py)?.into_any())?;
        let f = self.params.friction;
        crate::convert::map_array(py, "theta", theta, move |t| f.static_friction(w, t))
    }

    /// Nominal dynamic friction ``T_d,w(θ) + T_pre``, N·m.
    #[pyo3(signature = (theta, worm="A"))]
    fn dynamic_friction<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        worm: &str,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let w = self::worm(&worm.into_pyobject(py)?.into_any())?;
        let f = self.params.friction;
        crate::convert::map_array(py, "theta", theta, move |t| f.dynamic_friction(w, t))
    }

    /// The slope ``dT_s,w/dθ`` of the static friction, N·m/rad.
    #[pyo3(signature = (theta, worm="A"))]
    fn static_slope<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        worm: &str,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let w = self::worm(&worm.into_pyobject(py)?.into_any())?;
        let f = self.params.friction;
        crate::convert::map_array(py, "theta", theta, move |t| f.static_slope(w, t))
    }

    /// The fault monitor the laboratory runs on this plant (``twinworm_control::monitor``), with
    /// what it guarantees: a dict of ``model`` (the bounds, as the Rust ``monitor::Model``
    /// fields: what a board's supervisor is built with), ``jump_counts`` (every encoder jump
    /// at least this large is caught in its tick), ``reach_counts`` (the most any torque
    /// changes the per-period motion in one period), ``levels`` (``L0``..``L3``, N·m: a
    /// frozen encoder is caught once the command holds above ``L1`` for 16 ticks, ``L2`` for
    /// 8; with the global breakaway bound, ``inf`` where the drive cannot reach it) and
    /// ``crosscheck`` (the wheel-against-motor check on a drive with a motor encoder:
    /// ``wheel_counts_per_rev``, ``motor_counts_per_rev``, ``span_counts``; else ``None``).
    fn fault_monitor<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let plant = self.plant_model();
        let model = twinworm_control::monitor::Model {
            compliance_counts: plant.compliance_counts(&self.params),
            ..twinworm_lab::experiment::monitor_model(&self.params)
        };
        model
            .validate()
            .map_err(|e| value_error(format!("fault monitor: {e}")))?;
        let d = PyDict::new(py);
        let value = serde_json::to_value(model).map_err(internal)?;
        d.set_item("model", crate::convert::json_to_py(py, &value)?)?;
        d.set_item("jump_counts", model.least_caught_jump())?;
        d.set_item("reach_counts", model.reach_counts())?;
        let levels = PyDict::new(py);
        for (name, level) in ["L0", "L1", "L2", "L3"].into_iter().zip(model.levels()) {
            levels.set_item(name, level)?;
        }
        d.set_item("levels", levels)?;
        match plant.crosscheck(&self.params) {
            Some(c) => {
                let value = serde_json::to_value(c).map_err(internal)?;
                d.set_item("crosscheck", crate::convert::json_to_py(py, &value)?)?;
            }
            None => d.set_item("crosscheck", py.None())?,
        }
        Ok(d)
    }

    /// ``k`` (default 10) target angles (rad) of a Table 1 position class (``"friction-increase"``,
    /// ``"friction-decrease"`` or ``"random"``), drawn with ``seed`` (default 1) as the experiment does.
    #[pyo3(signature = (position_class, k=None, seed=None))]
    fn class_targets(
        &self,
        position_class: &Bound<'_, PyAny>,
        k: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<f64>> {
        let c = self::position_class(&string("position_class", position_class)?)
            .map_err(value_error)?;
        let k = k.map_or(Ok(10), |k| integer("k", k, 1, 1_000_000))? as usize;
        let seed = seed.map_or(Ok(1), |s| integer("seed", s, 0, i128::from(u64::MAX)))? as u64;
        Ok(classes::select(&self.params, c, k, seed))
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other
            .cast::<PyPlant>()
            .map(|o| o.get() == self)
            .unwrap_or(false)
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let (t, default) = (tree(&self.params), tree(&Params::DEFAULT));
        let mut changed = Vec::new();
        if self.model != Model::default() {
            changed.push(format!("model={:?}", self.model.name()));
        }
        if self.drive.is_some() {
            changed.push("compliant=True".into());
        }
        for f in fields() {
            let v = node(&t, &f.keys).unwrap_or(&Value::Null);
            if Some(v) != node(&default, &f.keys) {
                changed.push(format!("{}={}", f.keyword, to_py(py, f, v)?.repr()?));
            }
        }
        if let Some(drive) = &self.drive {
            let (t, default) = (drive_tree(drive), drive_tree(&Drive::DEFAULT));
            for f in drive_fields() {
                let v = node(&t, &f.keys).unwrap_or(&Value::Null);
                if Some(v) != node(&default, &f.keys) {
                    changed.push(format!("{}={}", f.keyword, to_py(py, f, v)?.repr()?));
                }
            }
        }
        Ok(format!("Plant({})", changed.join(", ")))
    }

    fn __getnewargs_ex__<'py>(
        &self,
        py: Python<'py>,
    ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
        Ok((PyTuple::empty(py), self.params(py)?))
    }
}
