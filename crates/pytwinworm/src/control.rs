//! The controllers' configurations: `pytwinworm.PD`, `Fuzzy1`, `Fuzzy2` and `PDF`.
//!
//! Each Python class holds one validated configuration of `twinworm-control`, read and
//! changed by keyword. The PD family's nested `pd::Config` and `Axis` are flattened (`inertia`,
//! `omega_n`, `zeta`, `period`, `rad_per_count`, `torque_limit`, `velocity_filter_tau`). The
//! fuzzy controllers take an optional `rules=` Mamdani system (1 input for `Fuzzy1`, 2 for
//! `Fuzzy2`); the default is the paper's rule base, run by `twinworm_fuzzy::paper`.

use crate::convert::{integer, number, string, value_error};
use crate::fuzzy::{PyMamdani, System};
use pyo3::exceptions::{PyAttributeError, PyRuntimeError, PyTypeError};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};
use twinworm_control::{Axis, ConfigError, fuzzy1, fuzzy2, pd, pdf};
use twinworm_fuzzy::Config as FuzzyConfig;

/// One controller configuration.
#[derive(Debug, Clone, PartialEq)]
pub enum ControllerConfig {
    /// Fixed-gain PD.
    Pd(pd::Config<f64>),
    /// One-variable fuzzy adjustable PD.
    Fuzzy1(fuzzy1::Config<f64, System>),
    /// Two-variable fuzzy adjustable PD.
    Fuzzy2(fuzzy2::Config<f64, System>),
    /// PDF.
    Pdf(pdf::Config<f64>),
}

/// The paper's one-input rule base as a [`System`] (its default options are valid; a
/// failure would be a bug of the fuzzy crate, reported as `RuntimeError`).
pub fn paper_one() -> PyResult<System> {
    System::paper_one_input(FuzzyConfig::default()).map_err(PyRuntimeError::new_err)
}

/// The paper's two-input rule base as a [`System`].
pub fn paper_two() -> PyResult<System> {
    System::paper_two_input(FuzzyConfig::default()).map_err(PyRuntimeError::new_err)
}

/// The axis keywords shared by every controller.
const AXIS: [&str; 4] = [
    "period",
    "rad_per_count",
    "torque_limit",
    "velocity_filter_tau",
];
/// The PD keywords shared by the PD family.
const PD: [&str; 3] = ["inertia", "omega_n", "zeta"];

impl ControllerConfig {
    /// The Python class name.
    pub fn class_name(&self) -> &'static str {
        match self {
            Self::Pd(_) => "PD",
            Self::Fuzzy1(_) => "Fuzzy1",
            Self::Fuzzy2(_) => "Fuzzy2",
            Self::Pdf(_) => "PDF",
        }
    }

    /// The keywords of this controller, in a fixed order.
    pub fn keywords(&self) -> Vec<&'static str> {
        let mut k: Vec<&'static str> = Vec::new();
        match self {
            Self::Pd(_) => k.extend(PD),
            Self::Fuzzy1(_) => {
                k.extend(PD);
                k.extend([
                    "error_scale_counts",
                    "gain_step",
                    "still_ticks",
                    "max_adjustments",
                    "kp_max_ratio",
                    "rules",
                ]);
            }
            Self::Fuzzy2(_) => {
                k.extend(PD);
                k.extend([
                    "error_scale_counts",
                    "velocity_scale",
                    "gain_step",
                    "kp_max_ratio",
                    "rules",
                ]);
            }
            Self::Pdf(_) => k.extend(["inertia", "pole"]),
        }
        k.extend(AXIS);
        k
    }

    fn pd(&self) -> Option<&pd::Config<f64>> {
        match self {
            Self::Pd(c) => Some(c),
            Self::Fuzzy1(c) => Some(&c.pd),
            Self::Fuzzy2(c) => Some(&c.pd),
            Self::Pdf(_) => None,
        }
    }

    fn pd_mut(&mut self) -> Option<&mut pd::Config<f64>> {
        match self {
            Self::Pd(c) => Some(c),
            Self::Fuzzy1(c) => Some(&mut c.pd),
            Self::Fuzzy2(c) => Some(&mut c.pd),
            Self::Pdf(_) => None,
        }
    }

    /// The axis (timing, resolution, torque range).
    pub fn axis(&self) -> &Axis<f64> {
        match self {
            Self::Pdf(c) => &c.axis,
            _ => self.pd().map_or(&DEFAULT_AXIS, |p| &p.axis),
        }
    }

    fn axis_mut(&mut self) -> &mut Axis<f64> {
        match self {
            Self::Pd(c) => &mut c.axis,
            Self::Fuzzy1(c) => &mut c.pd.axis,
            Self::Fuzzy2(c) => &mut c.pd.axis,
            Self::Pdf(c) => &mut c.axis,
        }
    }

    /// Checks every field with the control crate.
    pub fn validate(&self) -> Result<(), ConfigError> {
        match self {
            Self::Pd(c) => c.validate(),
            Self::Fuzzy1(c) => c.validate(),
            Self::Fuzzy2(c) => c.validate(),
            Self::Pdf(c) => c.validate(),
        }
    }

    /// The value of keyword `name`.
    pub fn get<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
        let f = |x: f64| -> PyResult<Bound<'py, PyAny>> {
            Ok(pyo3::types::PyFloat::new(py, x).into_any())
        };
        let axis = self.axis();
        match (self, name) {
            (_, "period") => return f(axis.period),
            (_, "rad_per_count") => return f(axis.rad_per_count),
            (_, "torque_limit") => return f(axis.torque_limit),
            (_, "velocity_filter_tau") => return f(axis.velocity_filter_tau),
            (Self::Pdf(c), "inertia") => return f(c.inertia),
            (Self::Pdf(c), "pole") => return f(c.pole),
            _ => {}
        }
        if let Some(p) = self.pd() {
            match name {
                "inertia" => return f(p.inertia),
                "omega_n" => return f(p.omega_n),
                "zeta" => return f(p.zeta),
                _ => {}
            }
        }
        let rules = |s: &System| -> PyResult<Bound<'py, PyAny>> {
            Ok(Bound::new(py, PyMamdani::new_from(s.clone()))?.into_any())
        };
        match (self, name) {
            (Self::Fuzzy1(c), "error_scale_counts") => f(c.error_scale_counts),
            (Self::Fuzzy1(c), "gain_step") => f(c.gain_step),
            (Self::Fuzzy1(c), "still_ticks") => Ok(c.still_ticks.into_pyobject(py)?.into_any()),
            (Self::Fuzzy1(c), "max_adjustments") => {
                Ok(c.max_adjustments.into_pyobject(py)?.into_any())
            }
            (Self::Fuzzy1(c), "kp_max_ratio") => f(c.kp_max_ratio),
            (Self::Fuzzy1(c), "rules") => rules(&c.rules),
            (Self::Fuzzy2(c), "error_scale_counts") => f(c.error_scale_counts),
            (Self::Fuzzy2(c), "velocity_scale") => f(c.velocity_scale),
            (Self::Fuzzy2(c), "gain_step") => f(c.gain_step),
            (Self::Fuzzy2(c), "kp_max_ratio") => f(c.kp_max_ratio),
            (Self::Fuzzy2(c), "rules") => rules(&c.rules),
            _ => Err(PyAttributeError::new_err(format!(
                "{} has no parameter {name:?}",
                self.class_name()
            ))),
        }
    }

    /// Sets keyword `name` from `v` (checked by [`ControllerConfig::validate`] afterwards).
    pub fn set(&mut self, name: &str, v: &Bound<'_, PyAny>) -> PyResult<()> {
        let x = || number(name, v);
        let class = self.class_name();
        let unknown = |keywords: Vec<&str>| {
            PyTypeError::new_err(format!(
                "{class}() got an unexpected keyword argument {name:?} (parameters: {})",
                keywords.join(", ")
            ))
        };
        match name {
            "period" => self.axis_mut().period = x()?,
            "rad_per_count" => self.axis_mut().rad_per_count = x()?,
            "torque_limit" => self.axis_mut().torque_limit = x()?,
            "velocity_filter_tau" => self.axis_mut().velocity_filter_tau = x()?,
            _ => {
                let keywords = self.keywords();
                if let Self::Pdf(c) = self {
                    match name {
                        "inertia" => c.inertia = x()?,
                        "pole" => c.pole = x()?,
                        _ => return Err(unknown(keywords)),
                    }
                    return Ok(());
                }
                if let Some(p) = self.pd_mut() {
                    match name {
                        "inertia" => {
                            p.inertia = x()?;
                            return Ok(());
                        }
                        "omega_n" => {
                            p.omega_n = x()?;
                            return Ok(());
                        }
                        "zeta" => {
                            p.zeta = x()?;
                            return Ok(());
                        }
                        _ => {}
                    }
                }
                let count = |max: u32| integer(name, v, 0, i128::from(max)).map(|n| n as u32);
                match (&mut *self, name) {
                    (Self::Fuzzy1(c), "error_scale_counts") => c.error_scale_counts = x()?,
                    (Self::Fuzzy1(c), "gain_step") => c.gain_step = x()?,
                    (Self::Fuzzy1(c), "still_ticks") => c.still_ticks = count(u32::MAX)?,
                    (Self::Fuzzy1(c), "max_adjustments") => c.max_adjustments = count(u32::MAX)?,
                    (Self::Fuzzy1(c), "kp_max_ratio") => c.kp_max_ratio = x()?,
                    (Self::Fuzzy1(c), "rules") => c.rules = rules_arg(v, 1)?,
                    (Self::Fuzzy2(c), "error_scale_counts") => c.error_scale_counts = x()?,
                    (Self::Fuzzy2(c), "velocity_scale") => c.velocity_scale = x()?,
                    (Self::Fuzzy2(c), "gain_step") => c.gain_step = x()?,
                    (Self::Fuzzy2(c), "kp_max_ratio") => c.kp_max_ratio = x()?,
                    (Self::Fuzzy2(c), "rules") => c.rules = rules_arg(v, 2)?,
                    _ => return Err(unknown(keywords)),
                }
            }
        }
        Ok(())
    }

    /// The default configuration of the class `name`.
    pub fn default_of(name: &str) -> PyResult<Self> {
        Ok(match name {
            "PD" => Self::Pd(pd::Config::default()),
            "Fuzzy1" => Self::Fuzzy1(fuzzy1::Config::default().with_rules(paper_one()?)),
            "Fuzzy2" => Self::Fuzzy2(fuzzy2::Config::default().with_rules(paper_two()?)),
            "PDF" => Self::Pdf(pdf::Config::default()),
            other => {
                return Err(PyRuntimeError::new_err(format!(
                    "unknown controller {other}"
                )));
            }
        })
    }

    /// `Kp0 = J·ωn²` of the PD family (`None` for PDF).
    pub fn kp0(&self) -> Option<f64> {
        self.pd().map(pd::Config::kp0)
    }
}

const DEFAULT_AXIS: Axis<f64> = Axis {
    period: 1e-3,
    rad_per_count: core::f64::consts::TAU / 200_000.0,
    torque_limit: 180.0,
    velocity_filter_tau: 0.0,
};

/// A `rules=` argument: a Mamdani system with `inputs` inputs, or `None` for the paper's.
fn rules_arg(v: &Bound<'_, PyAny>, inputs: usize) -> PyResult<System> {
    if v.is_none() {
        return if inputs == 1 {
            paper_one()
        } else {
            paper_two()
        };
    }
    // A system read from a file runs as the Mamdani system it describes, when it is one.
    if let Ok(f) = v.cast::<crate::fuzzy::file::PyFuzzySystem>() {
        let s = crate::fuzzy::file::spec_of_model(f.get().model())
            .and_then(System::from_spec)
            .map_err(|e| {
                value_error(format!(
                    "rules: this file's system cannot be a rule base: {e}"
                ))
            })?;
        return check_inputs(s, inputs);
    }
    let m = v.cast::<PyMamdani>().map_err(|_| {
        value_error(format!(
            "rules: expected a pytwinworm.fuzzy.Mamdani or a loaded FuzzySystem with {inputs} \
             input(s), or None, got {}",
            crate::convert::type_name(v)
        ))
    })?;
    check_inputs(m.get().system().clone(), inputs)
}

/// `s` if it has `inputs` inputs.
fn check_inputs(s: System, inputs: usize) -> PyResult<System> {
    if s.input_count() != inputs {
        return Err(value_error(format!(
            "rules: expected a Mamdani system with {inputs} input(s), got {}",
            s.input_count()
        )));
    }
    Ok(s)
}

/// The Python classes share their implementation through this macro.
macro_rules! controller_class {
    ($rust:ident, $py:literal, $doc:literal) => {
        #[doc = $doc]
        #[pyclass(frozen, name = $py, module = "pytwinworm")]
        #[derive(Debug, Clone, PartialEq)]
        pub struct $rust {
            /// The validated configuration.
            pub config: ControllerConfig,
        }

        impl $rust {
            fn with_kwargs(
                mut config: ControllerConfig,
                kwargs: Option<&Bound<'_, PyDict>>,
            ) -> PyResult<Self> {
                if let Some(kw) = kwargs {
                    for (k, v) in kw.iter() {
                        config.set(&string("keyword", &k)?, &v)?;
                    }
                }
                config.validate().map_err(crate::error::Error::from)?;
                Ok(Self { config })
            }
        }

        #[pymethods]
        impl $rust {
            #[new]
            #[pyo3(signature = (**params))]
            fn py_new(params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Self::with_kwargs(ControllerConfig::default_of($py)?, params)
            }

            /// The parameter keywords.
            #[classattr]
            #[allow(non_snake_case)]
            fn PARAMETERS() -> Vec<&'static str> {
                ControllerConfig::default_of($py)
                    .map(|c| c.keywords())
                    .unwrap_or_default()
            }

            /// A copy with some parameters changed, validated.
            #[pyo3(signature = (**params))]
            fn replace(&self, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
                Self::with_kwargs(self.config.clone(), params)
            }

            /// Every parameter by keyword.
            fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
                let d = PyDict::new(py);
                for k in self.config.keywords() {
                    d.set_item(k, self.config.get(py, k)?)?;
                }
                Ok(d)
            }

            /// The controller kind: ``"pd"``, ``"fuzzy1"``, ``"fuzzy2"`` or ``"pdf"``.
            #[getter]
            fn kind(&self) -> String {
                self.config.class_name().to_lowercase()
            }

            /// ``Kp0 = J·ωn²`` (N·m/rad) of the PD family; ``None`` for PDF.
            #[getter]
            fn kp0(&self) -> Option<f64> {
                self.config.kp0()
            }

            fn __getattr__<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Bound<'py, PyAny>> {
                self.config.get(py, name)
            }

            fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
                other
                    .cast::<$rust>()
                    .map(|o| o.get() == self)
                    .unwrap_or(false)
            }

            fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
                let default = ControllerConfig::default_of($py)?;
                let mut changed = Vec::new();
                for k in self.config.keywords() {
                    let v = self.config.get(py, k)?;
                    let same = v.eq(default.get(py, k)?)?;
                    if !same {
                        changed.push(format!("{k}={}", v.repr()?));
                    }
                }
                Ok(format!("{}({})", $py, changed.join(", ")))
            }

            fn __getnewargs_ex__<'py>(
                &self,
                py: Python<'py>,
            ) -> PyResult<(Bound<'py, PyTuple>, Bound<'py, PyDict>)> {
                Ok((PyTuple::empty(py), self.params(py)?))
            }
        }
    };
}

controller_class!(
    PyPd,
    "PD",
    "Fixed-gain PD with real-axis poles: ``τ = Kp·e − Kd·ω̂``, ``Kp0 = J·ωn²``, \
     ``Kd = 2ζ·sqrt(J·Kp)``.\n\nKeywords: ``inertia`` (kg·m², 1.62), ``omega_n`` (rad/s, 100), \
     ``zeta`` (≥ 1, 1) and the axis ``period`` (s, 1e-3), ``rad_per_count``, ``torque_limit`` \
     (N·m, 180), ``velocity_filter_tau`` (s, 0).\n\nRaises ValueError naming the keyword.\n\n\
     >>> import pytwinworm as tw\n>>> pd = tw.PD(omega_n=80.0)\n>>> round(pd.kp0, 6)\n10368.0\n\
     >>> pd.replace(zeta=1.5).params()[\"zeta\"]\n1.5\n>>> tw.PD(zeta=0.5)  # doctest: +ELLIPSIS\n\
     Traceback (most recent call last):\n...\nValueError: ...zeta...\n"
);
controller_class!(
    PyFuzzy1,
    "Fuzzy1",
    "The paper's one-variable fuzzy adjustable PD: at each steady state with an error, \
     ``Kp += gain_step·Kp0·f(|E|/E_max)``.\n\nKeywords: the PD ones, ``error_scale_counts`` \
     (E_max, 20), ``gain_step`` (0.5), ``still_ticks`` (30), ``max_adjustments`` (200), \
     ``kp_max_ratio`` (40), ``rules`` (a 1-input Mamdani, or a loaded FuzzySystem of that \
     form; default the paper's).\n\n\
     >>> import pytwinworm as tw\n>>> f1 = tw.Fuzzy1(gain_step=0.25)\n>>> f1\n\
     Fuzzy1(gain_step=0.25)\n>>> f1.replace(still_ticks=20).params()[\"still_ticks\"]\n20\n\
     >>> f1.rules.input_names\n['error']\n"
);
controller_class!(
    PyFuzzy2,
    "Fuzzy2",
    "The paper's two-variable fuzzy adjustable PD: every tick \
     ``Kp += gain_step·Kp0·f(|e|/E_max, ω̂·sgn(e)/V_max)``, reset at each target.\n\n\
     Keywords: the PD ones, ``error_scale_counts`` (E_max, 20), ``velocity_scale`` (V_max, \
     0.02 rad/s), ``gain_step`` (0.05), ``kp_max_ratio`` (40), ``rules`` (a 2-input Mamdani, \
     or a loaded FuzzySystem of that form; default the paper's).\n\n\
     >>> import pytwinworm as tw\n>>> f2 = tw.Fuzzy2().replace(gain_step=0.1)\n>>> f2\n\
     Fuzzy2(gain_step=0.1)\n>>> f2.params()[\"velocity_scale\"], f2.kind\n(0.02, 'fuzzy2')\n"
);
controller_class!(
    PyPdf,
    "PDF",
    "Phelan's PDF: ``u = Ki∫(r−y)dt − Kp·y − Kd·ω̂`` with a triple pole at ``−pole``: \
     ``Kd = 3Jp``, ``Kp = 3Jp²``, ``Ki = Jp³``, clamping anti-windup.\n\nKeywords: ``inertia`` \
     (1.62), ``pole`` (rad/s, 60) and the axis ones.\n\n\
     >>> import pytwinworm as tw\n>>> pdf = tw.PDF(pole=50.0)\n>>> pdf.replace(pole=40.0).params()[\"pole\"]\n\
     40.0\n>>> pdf.kp0 is None\nTrue\n"
);

/// The configuration of any of the four controller classes.
pub fn controller_config(obj: &Bound<'_, PyAny>) -> PyResult<ControllerConfig> {
    if let Ok(c) = obj.cast::<PyPd>() {
        return Ok(c.get().config.clone());
    }
    if let Ok(c) = obj.cast::<PyFuzzy1>() {
        return Ok(c.get().config.clone());
    }
    if let Ok(c) = obj.cast::<PyFuzzy2>() {
        return Ok(c.get().config.clone());
    }
    if let Ok(c) = obj.cast::<PyPdf>() {
        return Ok(c.get().config.clone());
    }
    Err(value_error(format!(
        "controller: expected pytwinworm.PD, Fuzzy1, Fuzzy2 or PDF, got {}",
        crate::convert::type_name(obj)
    )))
}
