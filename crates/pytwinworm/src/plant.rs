//! `pytwinworm.Plant`: the simulated mechanism's parameters and friction model.
//!
//! Every parameter of [`Params`] is a keyword (`Plant(inertia=2.0, preload_drag=0.3)`),
//! discovered from its serde form ([`keywords`]); `Plant(compliant=True, mesh_stiffness=1.2e6)`
//! is the compliant three-body drive of `twinworm_plant::compliant`, the same rigid keywords
//! plus one per field of [`Drive`]. `Plant.PATHS` and `Plant.DRIVE_PATHS` map each keyword to
//! the serde path that the plant crate's validation errors and the model file name.
//!
//! - [`options`]: the string options (the friction model, a worm, a position class);
//! - [`keywords`]: the keywords from the serde form, and the serde path of each;
//! - [`descriptions`]: what each keyword is, for `Plant.PARAMETERS`;
//! - [`profile`]: a friction profile between Python and Rust;
//! - [`values`]: the value of a keyword, read from and set into the serde tree;
//! - [`check`]: the validation, shared with the model file and the laboratory's limits;
//! - this file: the class.

pub mod check;
pub mod descriptions;
pub mod keywords;
pub mod options;
pub mod profile;
pub mod values;

pub use keywords::{keyword_of, plant_serde_fields};
pub use options::Model;

use crate::convert::{integer, string, type_name, value_error};
use descriptions::{DESCRIPTIONS, DRIVE_DESCRIPTIONS, described};
use keywords::{drive_field, drive_fields, drive_tree, fields, node, tree};
use pyo3::exceptions::PyAttributeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use serde_json::Value;
use twinworm_lab::experiment::{PlantModel, classes};
use twinworm_plant::Params;
use twinworm_plant::compliant::{self, Drive};
use values::{get_param, internal, set_drive, set_params, to_py};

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
        check::check(&params, model, drive)?;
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
                    model = Model::from_py(&v)?;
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
    ///
    /// >>> import pytwinworm as tw
    /// >>> tw.Plant().replace(inertia=2.0, model="lugre").model
    /// 'lugre'
    #[pyo3(signature = (**params))]
    fn replace(&self, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        self.with_kwargs(params)
    }

    /// Every parameter by keyword, plus ``model``; for the compliant drive also
    /// ``compliant=True`` and every drive parameter.
    ///
    /// >>> import pytwinworm as tw
    /// >>> p = tw.Plant().params()
    /// >>> p["inertia"], p["model"]
    /// (1.62, 'karnopp')
    /// >>> tw.Plant(**p) == tw.Plant()
    /// True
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
    ///
    /// >>> import pytwinworm as tw
    /// >>> tw.Plant().static_friction([0.0, 0.1]).round(3)
    /// array([10.779, 10.535])
    #[pyo3(signature = (theta, worm=None))]
    fn static_friction<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        worm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let w = worm.map_or(Ok(twinworm_plant::Worm::A), options::worm)?;
        let f = self.params.friction;
        crate::convert::map_array(py, "theta", theta, move |t| f.static_friction(w, t))
    }

    /// Nominal dynamic friction ``T_d,w(θ) + T_pre``, N·m.
    ///
    /// >>> import pytwinworm as tw
    /// >>> float(tw.Plant().dynamic_friction(0.0).round(3))
    /// 8.724
    #[pyo3(signature = (theta, worm=None))]
    fn dynamic_friction<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        worm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let w = worm.map_or(Ok(twinworm_plant::Worm::A), options::worm)?;
        let f = self.params.friction;
        crate::convert::map_array(py, "theta", theta, move |t| f.dynamic_friction(w, t))
    }

    /// The slope ``dT_s,w/dθ`` of the static friction, N·m/rad.
    ///
    /// >>> import pytwinworm as tw
    /// >>> tw.Plant().static_slope([0.0], worm="B").shape
    /// (1,)
    #[pyo3(signature = (theta, worm=None))]
    fn static_slope<'py>(
        &self,
        py: Python<'py>,
        theta: &Bound<'py, PyAny>,
        worm: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, numpy::PyArrayDyn<f64>>> {
        let w = worm.map_or(Ok(twinworm_plant::Worm::A), options::worm)?;
        let f = self.params.friction;
        crate::convert::map_array(py, "theta", theta, move |t| f.static_slope(w, t))
    }

    /// The fault monitor the laboratory runs on this plant (``twinworm_control::monitor``), with
    /// what it guarantees: a dict of ``model`` (the bounds, as the Rust ``monitor::Bounds``
    /// fields: what a board's supervisor is built with), ``jump_counts`` (every encoder jump
    /// at least this large is caught in its tick), ``reach_counts`` (the most any torque
    /// changes the per-period motion in one period), ``levels`` (``L0``..``L3``, N·m: a
    /// frozen encoder is caught once the command holds above ``L1`` for 16 ticks, ``L2`` for
    /// 8; with the global breakaway bound, ``inf`` where the drive cannot reach it) and
    /// ``crosscheck`` (the wheel-against-motor check on a drive with a motor encoder:
    /// ``wheel_counts_per_rev``, ``motor_counts_per_rev``, ``span_counts``; else ``None``).
    ///
    /// >>> import pytwinworm as tw
    /// >>> m = tw.Plant().fault_monitor()
    /// >>> round(m["jump_counts"], 3), m["crosscheck"]
    /// (4.86, None)
    /// >>> sorted(m["levels"])
    /// ['L0', 'L1', 'L2', 'L3']
    fn fault_monitor<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let plant = self.plant_model();
        let model = twinworm_control::monitor::Bounds {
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
    ///
    /// >>> import pytwinworm as tw
    /// >>> [round(t, 3) for t in tw.Plant().class_targets("random", k=3, seed=1)]
    /// [3.56, 4.686, 6.101]
    #[pyo3(signature = (position_class, k=None, seed=None))]
    fn class_targets(
        &self,
        position_class: &Bound<'_, PyAny>,
        k: Option<&Bound<'_, PyAny>>,
        seed: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<Vec<f64>> {
        let c = options::position_class(position_class)?;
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
