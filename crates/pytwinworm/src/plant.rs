//! `pytwinworm.Plant`: the simulated mechanism's parameters and friction model.
//!
//! The nested Rust [`Params`] is flattened into one keyword per field (table [`FIELDS`]), so
//! that `Plant(inertia=2.0, preload_drag=0.3)` reads naturally; a validation error of the
//! plant crate, which names the Rust field (`actuator.torque_limit`), is reported under the
//! keyword (`torque_limit`).

use crate::convert::{integer, number, sequence, string, type_name, value_error};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use twinworm_lab::experiment::classes::{self, PositionClass};
use twinworm_plant::{DacResolution, Harmonic, MAX_HARMONICS, ParamError, Params, Profile, Worm};

/// The friction model of the simulation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Model {
    /// Karnopp stick-slip (the paper's simulation model, the default).
    #[default]
    Karnopp,
    /// LuGre (Canudas de Wit et al. 1995).
    LuGre,
    /// Karnopp with a Stribeck sliding curve.
    Stribeck,
    /// No friction at all.
    Frictionless,
}

impl Model {
    /// All models with their Python names.
    pub const ALL: [(Self, &'static str); 4] = [
        (Self::Karnopp, "karnopp"),
        (Self::LuGre, "lugre"),
        (Self::Stribeck, "stribeck"),
        (Self::Frictionless, "frictionless"),
    ];

    /// The Python name.
    pub fn name(self) -> &'static str {
        Self::ALL
            .iter()
            .find(|(m, _)| *m == self)
            .map_or("karnopp", |(_, n)| n)
    }

    /// Parses a Python name.
    pub fn parse(s: &str) -> Result<Self, String> {
        Self::ALL
            .iter()
            .find(|(_, n)| *n == s)
            .map(|(m, _)| *m)
            .ok_or_else(|| {
                format!(
                    "model: expected \"karnopp\", \"lugre\", \"stribeck\" or \"frictionless\", \
                     got {s:?}"
                )
            })
    }
}

/// Python keyword, Rust field path of [`ParamError`], and what it is.
pub const FIELDS: &[(&str, &str, &str)] = &[
    ("inertia", "inertia", "inertia J at the wheel, kg·m²"),
    ("period", "period", "control period, s"),
    ("teeth", "teeth", "teeth Z of the worm wheel"),
    (
        "dac_bits",
        "actuator.dac",
        "DAC resolution in bits (1..=24), None: unquantised",
    ),
    ("dac_min_v", "actuator.dac_min_v", "lowest DAC output, V"),
    (
        "dac_max_v",
        "actuator.dac_max_v",
        "upper end of the DAC range, V",
    ),
    (
        "motor_gain",
        "actuator.motor_gain",
        "motor torque per DAC volt, N·m/V",
    ),
    ("gear_ratio", "actuator.gear_ratio", "worm gear ratio N"),
    (
        "torque_limit",
        "actuator.torque_limit",
        "wheel torque saturation, N·m",
    ),
    (
        "counts_per_rev",
        "encoder.counts_per_rev",
        "encoder counts per revolution",
    ),
    (
        "encoder_noise",
        "encoder.noise",
        "encoder read noise, counts (1σ)",
    ),
    (
        "static_friction_a",
        "friction.worm_a.static_friction",
        "static friction profile of worm A, (mean, ((order, amplitude, phase), ...)), N·m",
    ),
    (
        "dynamic_friction_a",
        "friction.worm_a.dynamic_friction",
        "dynamic friction profile of worm A, N·m",
    ),
    (
        "static_friction_b",
        "friction.worm_b.static_friction",
        "static friction profile of worm B, N·m",
    ),
    (
        "dynamic_friction_b",
        "friction.worm_b.dynamic_friction",
        "dynamic friction profile of worm B, N·m",
    ),
    (
        "preload_drag",
        "friction.preload_drag",
        "preload drag T_pre, N·m",
    ),
    (
        "viscous",
        "friction.viscous",
        "viscous coefficient B, N·m·s/rad",
    ),
    (
        "zero_velocity_band",
        "friction.zero_velocity_band",
        "Karnopp zero-velocity band DV, rad/s",
    ),
    (
        "variation",
        "friction.variation",
        "per-move friction variation, relative 1σ",
    ),
    (
        "lugre_stiffness",
        "lugre.stiffness",
        "LuGre bristle stiffness σ0, N·m/rad",
    ),
    (
        "lugre_damping",
        "lugre.damping",
        "LuGre bristle damping σ1, N·m·s/rad",
    ),
    (
        "lugre_stribeck_velocity",
        "lugre.stribeck_velocity",
        "LuGre Stribeck velocity, rad/s",
    ),
    (
        "lugre_substep",
        "lugre.substep",
        "LuGre integration sub-step, s",
    ),
    (
        "stribeck_velocity",
        "stribeck.stribeck_velocity",
        "Stribeck velocity of the Stribeck model, rad/s",
    ),
];

/// The Python keyword(s) of a Rust field path.
fn keyword_of(path: &str) -> String {
    if let Some((k, _, _)) = FIELDS.iter().find(|(_, p, _)| *p == path) {
        return (*k).into();
    }
    match path {
        "friction.worm_a" => "static_friction_a/dynamic_friction_a".into(),
        "friction.worm_b" => "static_friction_b/dynamic_friction_b".into(),
        other => other.into(),
    }
}

/// A plant validation error, under the Python keyword.
pub fn param_error(e: ParamError) -> PyErr {
    let text = e.to_string();
    let what = text.strip_prefix(e.field()).unwrap_or(&text).trim_start();
    let keyword = match e {
        // A pair in the wrong order: either keyword may be the one to fix.
        ParamError::InvertedLimits("actuator.dac_min_v") => "dac_min_v/dac_max_v".into(),
        _ => keyword_of(e.field()),
    };
    value_error(format!("{keyword} {what}"))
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

/// The value of keyword `name` of `p`.
pub fn get_param<'py>(py: Python<'py>, p: &Params, name: &str) -> PyResult<Bound<'py, PyAny>> {
    let f =
        |x: f64| -> PyResult<Bound<'py, PyAny>> { Ok(pyo3::types::PyFloat::new(py, x).into_any()) };
    match name {
        "inertia" => f(p.inertia),
        "period" => f(p.period),
        "teeth" => Ok(p.teeth.into_pyobject(py)?.into_any()),
        "dac_bits" => match p.actuator.dac {
            DacResolution::Bits(n) => Ok(n.into_pyobject(py)?.into_any()),
            DacResolution::Continuous => Ok(py.None().into_bound(py)),
        },
        "dac_min_v" => f(p.actuator.dac_min_v),
        "dac_max_v" => f(p.actuator.dac_max_v),
        "motor_gain" => f(p.actuator.motor_gain),
        "gear_ratio" => f(p.actuator.gear_ratio),
        "torque_limit" => f(p.actuator.torque_limit),
        "counts_per_rev" => Ok(p.encoder.counts_per_rev.into_pyobject(py)?.into_any()),
        "encoder_noise" => f(p.encoder.noise),
        "static_friction_a" => {
            Ok(profile_to_py(py, &p.friction.worm_a.static_friction)?.into_any())
        }
        "dynamic_friction_a" => {
            Ok(profile_to_py(py, &p.friction.worm_a.dynamic_friction)?.into_any())
        }
        "static_friction_b" => {
            Ok(profile_to_py(py, &p.friction.worm_b.static_friction)?.into_any())
        }
        "dynamic_friction_b" => {
            Ok(profile_to_py(py, &p.friction.worm_b.dynamic_friction)?.into_any())
        }
        "preload_drag" => f(p.friction.preload_drag),
        "viscous" => f(p.friction.viscous),
        "zero_velocity_band" => f(p.friction.zero_velocity_band),
        "variation" => f(p.friction.variation),
        "lugre_stiffness" => f(p.lugre.stiffness),
        "lugre_damping" => f(p.lugre.damping),
        "lugre_stribeck_velocity" => f(p.lugre.stribeck_velocity),
        "lugre_substep" => f(p.lugre.substep),
        "stribeck_velocity" => f(p.stribeck.stribeck_velocity),
        other => Err(pyo3::exceptions::PyAttributeError::new_err(format!(
            "Plant has no parameter {other:?}"
        ))),
    }
}

/// Sets keyword `name` of `p` from `v` (type and shape checked here, values by
/// [`Params::validate`] afterwards).
pub fn set_param(p: &mut Params, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
    let x = || number(name, v);
    match name {
        "inertia" => p.inertia = x()?,
        "period" => p.period = x()?,
        "teeth" => p.teeth = integer(name, v, 0, i128::from(u16::MAX))? as u16,
        "dac_bits" => {
            p.actuator.dac = if v.is_none() {
                DacResolution::Continuous
            } else {
                DacResolution::Bits(integer(name, v, 0, 255)? as u8)
            }
        }
        "dac_min_v" => p.actuator.dac_min_v = x()?,
        "dac_max_v" => p.actuator.dac_max_v = x()?,
        "motor_gain" => p.actuator.motor_gain = x()?,
        "gear_ratio" => p.actuator.gear_ratio = x()?,
        "torque_limit" => p.actuator.torque_limit = x()?,
        "counts_per_rev" => {
            p.encoder.counts_per_rev = integer(name, v, 0, i128::from(u32::MAX))? as u32
        }
        "encoder_noise" => p.encoder.noise = x()?,
        "static_friction_a" => p.friction.worm_a.static_friction = profile_from_py(name, v)?,
        "dynamic_friction_a" => p.friction.worm_a.dynamic_friction = profile_from_py(name, v)?,
        "static_friction_b" => p.friction.worm_b.static_friction = profile_from_py(name, v)?,
        "dynamic_friction_b" => p.friction.worm_b.dynamic_friction = profile_from_py(name, v)?,
        "preload_drag" => p.friction.preload_drag = x()?,
        "viscous" => p.friction.viscous = x()?,
        "zero_velocity_band" => p.friction.zero_velocity_band = x()?,
        "variation" => p.friction.variation = x()?,
        "lugre_stiffness" => p.lugre.stiffness = x()?,
        "lugre_damping" => p.lugre.damping = x()?,
        "lugre_stribeck_velocity" => p.lugre.stribeck_velocity = x()?,
        "lugre_substep" => p.lugre.substep = x()?,
        "stribeck_velocity" => p.stribeck.stribeck_velocity = x()?,
        other => {
            return Err(PyTypeError::new_err(format!(
                "Plant() got an unexpected keyword argument {other:?} (parameters: {})",
                FIELDS
                    .iter()
                    .map(|(k, _, _)| *k)
                    .collect::<Vec<_>>()
                    .join(", ")
            )));
        }
    }
    Ok(())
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

/// Parses a position class name.
pub fn position_class(s: &str) -> Result<PositionClass, String> {
    match s {
        "friction-increase" | "friction_increase" => Ok(PositionClass::FrictionIncrease),
        "friction-decrease" | "friction_decrease" => Ok(PositionClass::FrictionDecrease),
        "random" => Ok(PositionClass::Random),
        other => Err(format!(
            "position_class: expected \"friction-increase\", \"friction-decrease\" or \
             \"random\", got {other:?}"
        )),
    }
}

/// The Python name of a position class.
pub fn class_name(c: PositionClass) -> &'static str {
    match c {
        PositionClass::FrictionIncrease => "friction-increase",
        PositionClass::FrictionDecrease => "friction-decrease",
        PositionClass::Random => "random",
    }
}

/// The simulated twin-worm index table: every parameter of the plant crate by keyword, and
/// the friction model.
///
/// Args:
///     model: ``"karnopp"`` (default, the paper's), ``"lugre"``, ``"stribeck"`` or
///         ``"frictionless"``.
///     **params: any of ``Plant.PARAMETERS`` (defaults: DESIGN §3); friction profiles are a
///         number (flat) or ``(mean, ((order, amplitude, phase), ...))`` with at most 4
///         harmonics, ``T(θ) = mean + Σ a·cos(k·θ − φ)``.
///
/// Raises:
///     ValueError: naming the parameter, if a value is invalid (NaN, out of range...).
///     TypeError: for an unknown keyword.
///
/// >>> import pytwinworm as tw
/// >>> tw.Plant(inertia=2.0).inertia
/// 2.0
#[pyclass(frozen, name = "Plant", module = "pytwinworm")]
#[derive(Debug, Clone, PartialEq)]
pub struct PyPlant {
    /// The parameters (validated).
    pub params: Params,
    /// The friction model.
    pub model: Model,
}

impl PyPlant {
    /// A validated plant.
    pub fn new_checked(params: Params, model: Model) -> PyResult<Self> {
        params.validate().map_err(param_error)?;
        Ok(Self { params, model })
    }

    fn with_kwargs(&self, kwargs: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut params = self.params;
        let mut model = self.model;
        if let Some(kw) = kwargs {
            for (k, v) in kw.iter() {
                let key = string("keyword", &k)?;
                if key == "model" {
                    model = Model::parse(&string("model", &v)?).map_err(value_error)?;
                } else {
                    set_param(&mut params, &key, &v)?;
                }
            }
        }
        Self::new_checked(params, model)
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
        }
        .with_kwargs(params)
    }

    /// The parameter keywords, with what each one is.
    #[classattr]
    #[allow(non_snake_case)]
    fn PARAMETERS() -> Vec<(&'static str, &'static str)> {
        FIELDS.iter().map(|(k, _, d)| (*k, *d)).collect()
    }

    /// A copy with some parameters (or the model) changed, validated.
    #[pyo3(signature = (**params))]
    fn replace(&self, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        self.with_kwargs(params)
    }

    /// Every parameter by keyword, plus ``model``.
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("model", self.model.name())?;
        for (k, _, _) in FIELDS {
            d.set_item(*k, get_param(py, &self.params, k)?)?;
        }
        Ok(d)
    }

    fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        get_param(py, &self.params, name)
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
        let default = Params::DEFAULT;
        let mut changed = Vec::new();
        if self.model != Model::default() {
            changed.push(format!("model={:?}", self.model.name()));
        }
        for (k, _, _) in FIELDS {
            let v = get_param(py, &self.params, k)?;
            if !v.eq(get_param(py, &default, k)?)? {
                changed.push(format!("{k}={}", v.repr()?));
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
