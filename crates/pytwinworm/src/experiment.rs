//! The paper's Table 1 on the simulator, from Python (`pytwinworm.run_table`).
//!
//! The experiment is `twinworm_lab::experiment::run_table` itself (rayon in parallel, the
//! GIL released); the table crosses into Python as the Rust `Table` itself ([`PyTableData`]),
//! which `pytwinworm.Table` keeps: printing it uses `Table::render`, its rows are Python
//! dicts built here, and JSON appears only as its document (`to_json`, pickling).

use crate::control::{ControllerConfig, controller_config};
use crate::convert::{integer, json_to_py, number, string, value_error};
use crate::error::Error;
use crate::fuzzy::Engine;
use crate::plant::{Model, PyPlant};
use numpy::IntoPyArray;
use pyo3::exceptions::PyRuntimeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::sync::atomic::{AtomicU64, Ordering};
use twinworm_control::telemetry::Sample;
use twinworm_lab::defaults::{DesignSource, Setup};
use twinworm_lab::design_sweep;
use twinworm_lab::experiment::{
    self, ComplianceFilter, ControllerKind, Controllers, FrictionModel, MoveSpec, PlantModel,
    Protocol, Table, classes::PositionClass,
};
use twinworm_lab::limits::{self, Limit};
use twinworm_lab::log::{self as mcap, RunConfig};
use twinworm_mcap::{McapSink, TelemetryError};
use twinworm_plant::Params;

/// The experiment's four configurations from `{"pd": PD(...), ...}` (missing: defaults).
pub fn controllers_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Controllers> {
    let mut out = Controllers::default();
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(out);
    };
    let d = obj.cast::<PyDict>().map_err(|_| {
        value_error(format!(
            "controllers: expected a dict {{\"pd\": PD(...), \"fuzzy1\": ..., \"fuzzy2\": ..., \
             \"pdf\": ...}} or None, got {}",
            crate::convert::type_name(obj)
        ))
    })?;
    for (k, v) in d.iter() {
        let key = string("controllers key", &k)?;
        let what = format!("controllers[{key:?}]");
        let config = controller_config(&v).map_err(|e| value_error(format!("{what}: {e}")))?;
        let custom = || {
            value_error(format!(
                "{what}: the Table 1 experiment runs the paper's rule bases, and fuzzy-2 \
                 rule bases of their shape (3 error × 5 velocity → 3 δKp terms, minimum \
                 implication, exact centroid); other `rules` work with simulate() only"
            ))
        };
        match (key.as_str(), config) {
            ("pd", ControllerConfig::Pd(c)) => out.pd = c,
            ("pdf", ControllerConfig::Pdf(c)) => out.pdf = c,
            ("fuzzy1", ControllerConfig::Fuzzy1(c)) => match c.rules.engine {
                Engine::PaperOneInput(p) => out.fuzzy1 = c.clone().with_rules(p),
                _ => return Err(custom()),
            },
            ("fuzzy2", ControllerConfig::Fuzzy2(c)) => match c.rules.engine {
                Engine::PaperTwoInput(p) => out.fuzzy2 = c.clone().with_rules(p),
                // Another system of the paper's shape (3 error × 5 velocity → 3 δKp terms on
                // the fixed path): Table 1 runs it as it runs the paper's.
                _ => match crate::fuzzy::file::model_of_spec("rules", &c.rules.spec)
                    .ok()
                    .and_then(|m| twinworm_fuzzy_io::fixed::to_mamdani2::<3, 5, 3>(&m))
                {
                    Some(m) => {
                        out.fuzzy2 = c
                            .clone()
                            .with_rules(twinworm_fuzzy::paper::TwoInput::from_system(m))
                    }
                    None => return Err(custom()),
                },
            },
            ("pd" | "pdf" | "fuzzy1" | "fuzzy2", other) => {
                return Err(value_error(format!(
                    "{what}: expected a {} controller, got {}",
                    key,
                    other.class_name()
                )));
            }
            _ => {
                return Err(value_error(format!(
                    "controllers: unknown key {key:?} (expected pd, fuzzy1, fuzzy2, pdf)"
                )));
            }
        }
    }
    Ok(out)
}

/// The plant's parameters, friction model (the experiment has no frictionless model) and
/// simulator (the rigid wheel or the compliant drive).
fn plant_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<(Params, FrictionModel, PlantModel)> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok((Params::DEFAULT, FrictionModel::default(), PlantModel::Rigid));
    };
    let p = obj.cast::<PyPlant>().map_err(|_| {
        value_error(format!(
            "plant: expected a pytwinworm.Plant or None, got {}",
            crate::convert::type_name(obj)
        ))
    })?;
    let p = p.get();
    let friction = match p.model {
        Model::Friction(m) => m,
        Model::Frictionless => {
            return Err(value_error(
                "plant: the Table 1 experiment needs friction (model karnopp, stribeck or \
                 lugre), got model=\"frictionless\"",
            ));
        }
    };
    Ok((p.params, friction, p.plant_model()))
}

/// A simulated Table 1 as the Rust `Table` itself (`pytwinworm.Table` wraps it): its parts as
/// Python objects, its rendering, and its JSON document.
#[pyclass(frozen, name = "TableData", module = "pytwinworm._pytwinworm")]
pub struct PyTableData {
    table: Table,
}

impl PyTableData {
    /// The table's serde value (sorted keys) with the verdicts of fuzzy2 against PDF per
    /// class, simulated and paper: the document of `to_json`, and the source of the getters,
    /// so that they equal `json.loads(to_json())` exactly.
    fn value(&self) -> PyResult<serde_json::Value> {
        let table = &self.table;
        let mut v = serde_json::to_value(table)
            .map_err(|e| PyRuntimeError::new_err(format!("cannot serialise the table: {e}")))?;
        let verdicts: Vec<serde_json::Value> = PositionClass::ALL
            .iter()
            .map(|&c| {
                serde_json::json!({
                    "class": c,
                    "simulated": table.verdict(c),
                    "paper": Table::paper_verdict(c),
                })
            })
            .collect();
        if let Some(o) = v.as_object_mut() {
            o.insert("verdicts".into(), verdicts.into());
        }
        Ok(v)
    }

    /// One member of [`Self::value`] as Python objects.
    fn member<'py>(&self, py: Python<'py>, key: &str) -> PyResult<Bound<'py, PyAny>> {
        json_to_py(py, &self.value()?[key])
    }
}

#[pymethods]
impl PyTableData {
    /// A table from its JSON document (`to_json`, or `twinworm reproduce --json`).
    ///
    /// Raises:
    ///     ValueError: not a Table 1 document.
    #[staticmethod]
    fn from_json(document: &str) -> PyResult<Self> {
        let table: Table = serde_json::from_str(document)
            .map_err(|e| value_error(format!("table: not a Table 1 JSON document ({e})")))?;
        Ok(Self { table })
    }

    /// The JSON document: the Rust `Table` plus `verdicts` (compact, sorted keys).
    fn to_json(&self) -> PyResult<String> {
        Ok(self.value()?.to_string())
    }

    /// The fixed-precision text of the Rust `Table::render`.
    fn render(&self) -> String {
        self.table.render()
    }

    /// The protocol (`step`, `window`, `targets_per_class`, `repeats`, `seed`, `friction`).
    #[getter]
    fn protocol<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.member(py, "protocol")
    }

    /// The PDF pole chosen by tuning, rad/s.
    #[getter]
    fn pdf_pole(&self) -> f64 {
        self.table.pdf_pole
    }

    /// One dict per class and controller: `class`, `controller` and the statistics.
    #[getter]
    fn rows<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let rows = PyList::empty(py);
        for r in self.value()?["rows"].as_array().into_iter().flatten() {
            let d = PyDict::new(py);
            d.set_item("class", json_to_py(py, &r["class"])?)?;
            d.set_item("controller", json_to_py(py, &r["controller"])?)?;
            for (k, x) in r["stats"].as_object().into_iter().flatten() {
                d.set_item(k, json_to_py(py, x)?)?;
            }
            rows.append(d)?;
        }
        Ok(rows)
    }

    /// Fuzzy2 against PDF per class: `class`, `simulated` and `paper` verdicts.
    #[getter]
    fn verdicts<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.member(py, "verdicts")
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> PyResult<bool> {
        match other.cast::<Self>() {
            Ok(o) => Ok(self.value()? == o.get().value()?),
            Err(_) => Ok(false),
        }
    }

    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let from_json = py.get_type::<Self>().getattr("from_json")?;
        Ok((from_json, (self.to_json()?,)))
    }

    fn __repr__(&self) -> String {
        let p = &self.table.protocol;
        format!(
            "TableData({} targets x {} moves per class, seed {}, PDF pole {} rad/s)",
            p.targets_per_class, p.repeats, p.seed, self.table.pdf_pole
        )
    }
}

/// Runs the paper's Table 1 (see `pytwinworm.run_table`, which wraps the result in a
/// `pytwinworm.Table`).
#[pyfunction(name = "run_table")]
#[pyo3(signature = (plant=None, controllers=None, *, targets_per_class=None, repeats=None, seed=None, step=None, window=None, progress=None, design=None, mcap=None, compliance_filter=None, keep=None))]
#[allow(clippy::too_many_arguments)]
pub fn run_table_py<'py>(
    py: Python<'py>,
    plant: Option<&Bound<'py, PyAny>>,
    controllers: Option<&Bound<'py, PyAny>>,
    targets_per_class: Option<&Bound<'py, PyAny>>,
    repeats: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    step: Option<&Bound<'py, PyAny>>,
    window: Option<&Bound<'py, PyAny>>,
    progress: Option<&Bound<'py, PyAny>>,
    design: Option<&Bound<'py, PyAny>>,
    mcap: Option<std::path::PathBuf>,
    compliance_filter: Option<&Bound<'py, PyAny>>,
    keep: Option<&Bound<'py, PyAny>>,
) -> PyResult<PyTableData> {
    let on_board = plant.and_then(|p| p.cast::<crate::board::PyBoard>().ok());
    let (params, friction, plant_model) = match on_board {
        Some(_) => (Params::DEFAULT, FrictionModel::default(), PlantModel::Rigid),
        None => plant_arg(plant)?,
    };
    let controllers = controllers_arg(controllers)?;
    let protocol = protocol_arg(
        ProtocolArgs {
            targets_per_class,
            repeats,
            seed,
            step,
            window,
        },
        friction,
        plant_model,
    )?;
    if let Some(board) = on_board {
        controllers.validate().map_err(Error::from)?;
        if keep.is_some_and(|k| k.len().is_ok_and(|n| n > 0)) {
            return Err(value_error(
                "keep: a board's Table 1 runs the laboratory's board design, which holds no \
                 parameter",
            ));
        }
        let table = crate::board::run::run_table(
            py,
            board.get(),
            crate::board::run::TableArgs {
                controllers,
                protocol,
                design,
                filter: crate::board::filter_arg(compliance_filter)?,
                progress: progress_arg(progress)?,
                mcap,
            },
        )?;
        return Ok(PyTableData { table });
    }
    let design = design_arg(design)?;
    let compliance_filter = compliance_filter_arg(compliance_filter)?;
    controllers.validate().map_err(Error::from)?;
    let progress = progress_arg(progress)?;
    // The log's path is checked before any move runs, so one that cannot be written fails
    // now; an existing file there is replaced only by the complete log.
    if let Some(path) = &mcap {
        twinworm_mcap::output::check(path).map_err(|e| Error::Write(path.clone(), e.into()))?;
    }
    let done = AtomicU64::new(0);
    let total = experiment::move_count(&protocol);
    // Designed by the lab's one default setup (`defaults::Setup::design`, that of `twinworm
    // reproduce`): identified, true or given model, filter, gain bound; without a design the
    // controllers run as given (`experiment::run_table`).
    let source = design.unwrap_or(DesignSource::AsGiven);
    let as_given = source == DesignSource::AsGiven;
    if as_given && compliance_filter != ComplianceFilter::None {
        return Err(value_error(
            "compliance_filter: needs a design (design=\"identified\", \"true\" or a model)",
        ));
    }
    let keep = keep_arg(keep, &controllers)?;
    let keep: Vec<&str> = keep.iter().map(String::as_str).collect();
    let setup = Setup {
        plant: params,
        protocol,
        design: source,
        compliance_filter,
        controllers,
        pdf_pole: keep.contains(&"pdf.pole").then_some(controllers.pdf.pole),
    };
    let run = || -> Result<Table, Error> {
        let tick = || {
            done.fetch_add(1, Ordering::Relaxed);
        };
        let mut designed = setup.design()?;
        designed.controllers = design_sweep::hold_keys(&designed.controllers, &controllers, &keep)
            .map_err(|e| Error::Internal(e.to_string()))?;
        let plan = setup.plan(&designed)?;
        let design = (!as_given).then_some(designed.params);
        match &mcap {
            None => Ok(experiment::run_plan(&params, &plan, &protocol, &tick)?),
            // Every move is simulated once, logged and tabulated.
            Some(path) => log_moves(path, &params, design.as_ref(), &plan, &protocol, &tick),
        }
    };
    let table = match progress {
        None => py.detach(run),
        Some(callback) => std::thread::scope(|s| {
            let worker = s.spawn(run);
            let mut callback_error = None;
            loop {
                let finished = py.detach(|| {
                    for _ in 0..20 {
                        if worker.is_finished() {
                            break;
                        }
                        std::thread::sleep(std::time::Duration::from_millis(5));
                    }
                    worker.is_finished()
                });
                if callback_error.is_none() {
                    let r = callback
                        .call1((done.load(Ordering::Relaxed), total))
                        .and_then(|_| py.check_signals());
                    callback_error = r.err();
                }
                if finished {
                    break;
                }
            }
            let result = worker
                .join()
                .map_err(|_| PyRuntimeError::new_err("the experiment thread panicked"))?;
            match callback_error {
                Some(e) => Err(e),
                None => Ok(result),
            }
        })?,
    }?;
    Ok(PyTableData { table })
}

/// `progress`: `None` or a callable `(done, total)`.
fn progress_arg<'a, 'py>(
    progress: Option<&'a Bound<'py, PyAny>>,
) -> PyResult<Option<&'a Bound<'py, PyAny>>> {
    let progress = progress.filter(|p| !p.is_none());
    if let Some(p) = progress
        && !p.is_callable()
    {
        return Err(value_error(
            "progress: expected a callable(done, total) or None",
        ));
    }
    Ok(progress)
}

/// The protocol arguments of `run_table`, as given.
struct ProtocolArgs<'a, 'py> {
    targets_per_class: Option<&'a Bound<'py, PyAny>>,
    repeats: Option<&'a Bound<'py, PyAny>>,
    seed: Option<&'a Bound<'py, PyAny>>,
    step: Option<&'a Bound<'py, PyAny>>,
    window: Option<&'a Bound<'py, PyAny>>,
}

/// The protocol of `run_table` (defaults where not given), validated, with at most
/// 1,000,000 moves per class and controller.
fn protocol_arg<'py>(
    a: ProtocolArgs<'_, 'py>,
    friction: FrictionModel,
    plant: PlantModel,
) -> PyResult<Protocol> {
    let given = |v: Option<&Bound<'py, PyAny>>| v.filter(|v| !v.is_none()).cloned();
    let d = Protocol::default();
    let count = |limit: &Limit<u64>, v: Option<&Bound<'py, PyAny>>, default: usize| {
        given(v).map_or(Ok(default), |v| {
            integer(limit.name, &v, limit.min.into(), limit.max.into()).map(|n| n as usize)
        })
    };
    let protocol = Protocol {
        step: given(a.step).map_or(Ok(d.step), |s| number("step", &s))?,
        window: given(a.window).map_or(Ok(d.window), |w| number("window", &w))?,
        targets_per_class: count(
            &limits::TARGETS_PER_CLASS,
            a.targets_per_class,
            d.targets_per_class,
        )?,
        repeats: count(&limits::REPEATS, a.repeats, d.repeats)?,
        seed: given(a.seed).map_or(Ok(d.seed), |s| {
            integer("seed", &s, 0, i128::from(u64::MAX)).map(|n| n as u64)
        })?,
        friction,
        plant,
    };
    protocol.validate().map_err(Error::from)?;
    if limits::MOVES_PER_CLASS
        .check_usize(protocol.targets_per_class.saturating_mul(protocol.repeats))
        .is_err()
    {
        return Err(value_error(format!(
            "targets_per_class x repeats: at most 1,000,000 moves per class and controller, \
             got {} x {}",
            protocol.targets_per_class, protocol.repeats
        )));
    }
    Ok(protocol)
}

/// `design`: `None` (the controllers as given), `"identified"` (a model identified on the
/// plant first, the default of `pytwinworm.run_table` and `twinworm reproduce`), `"true"`
/// (the simulator's true parameters) or a `pytwinworm.Plant` (a given model's parameters).
fn design_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Option<DesignSource>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    if let Ok(p) = obj.cast::<PyPlant>() {
        let p = p.get();
        return Ok(Some(DesignSource::Given(Box::new(p.params), p.drive)));
    }
    let bad = || {
        value_error(format!(
            "design: expected \"identified\", \"true\", a pytwinworm.Plant or Model, or None, \
             got {}",
            crate::convert::type_name(obj)
        ))
    };
    match string("design", obj).map_err(|_| bad())?.as_str() {
        "identified" => Ok(Some(DesignSource::Identified)),
        "true" => Ok(Some(DesignSource::TrueModel)),
        other => Err(value_error(format!(
            "design: expected \"identified\" or \"true\", got {other:?}"
        ))),
    }
}

/// `keep`: None or a sequence of "controller.parameter" names (checked against
/// `controllers`): held through the design by `twinworm_lab::design_sweep::hold_keys`, and
/// `"pdf.pole"` fixes the pole.
fn keep_arg(obj: Option<&Bound<'_, PyAny>>, controllers: &Controllers) -> PyResult<Vec<String>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for (i, item) in crate::convert::sequence("keep", obj)?.iter().enumerate() {
        let name = string(&format!("keep[{i}]"), item)?;
        design_sweep::hold_keys(controllers, controllers, &[name.as_str()])
            .map_err(|e| value_error(format!("keep[{i}]: {e}")))?;
        out.push(name);
    }
    Ok(out)
}

/// `compliance_filter`: `None`/`"none"`, `"notch"` or `"lag"` (`reproduce --compliance-filter`).
fn compliance_filter_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<ComplianceFilter> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(ComplianceFilter::None);
    };
    match string("compliance_filter", obj)?.as_str() {
        "none" => Ok(ComplianceFilter::None),
        "notch" => Ok(ComplianceFilter::Notch),
        "lag" => Ok(ComplianceFilter::Lag),
        other => Err(value_error(format!(
            "compliance_filter: expected \"none\", \"notch\" or \"lag\", got {other:?}"
        ))),
    }
}

/// Runs every move of `plan` once, writes it to the MCAP log at `path`
/// (`log::log_table`) and tabulates the results.
fn log_moves(
    path: &std::path::Path,
    plant: &Params,
    design: Option<&Params>,
    plan: &experiment::TablePlan,
    protocol: &Protocol,
    progress: &(dyn Fn() + Sync),
) -> Result<Table, Error> {
    let mut config = RunConfig::new("run_table")
        .with_seed(protocol.seed)
        .with_plant(plant)
        .with_controllers(&plan.controllers)
        .with_protocol(protocol);
    if let Some(d) = design {
        config = config.with_design(d);
    }
    let at = |e: TelemetryError| Error::Write(path.to_path_buf(), e);
    let mut sink = McapSink::create(path, &config).map_err(at)?;
    let results =
        mcap::log_table(&mut sink, plant, plan, protocol, progress).map_err(|e| match e {
            mcap::TableLogError::Experiment(e) => e.into(),
            mcap::TableLogError::Telemetry(e) => at(e),
        })?;
    sink.finish()
        .and_then(|out| out.persist().map_err(Into::into))
        .map_err(at)?;
    Ok(plan.table(&results, protocol, plant.period))
}

/// The tables of several plants side by side with the paper's figures (the Rust
/// `table::render_side_by_side`, the last block `twinworm reproduce --plant both` prints).
#[pyfunction]
pub fn render_side_by_side(tables: Vec<PyRef<'_, PyTableData>>) -> PyResult<String> {
    if tables.is_empty() {
        return Err(value_error("tables: expected at least one table"));
    }
    let refs: Vec<&Table> = tables.iter().map(|t| &t.table).collect();
    Ok(experiment::table::render_side_by_side(&refs))
}

/// The tables of a two-plant JSON document (`twinworm reproduce --json` with both plants:
/// `{"rigid": table, "compliant": table}`), in the document's plant order.
///
/// Raises:
///     ValueError: not such a document.
#[pyfunction]
pub fn tables_from_json(document: &str) -> PyResult<Vec<(String, PyTableData)>> {
    let doc: std::collections::BTreeMap<String, Table> =
        serde_json::from_str(document).map_err(|e| {
            value_error(format!(
                "table: not a Table 1 document of plants {{\"rigid\": …, \"compliant\": …}} ({e})"
            ))
        })?;
    let mut out: Vec<(String, PyTableData)> = Vec::with_capacity(doc.len());
    for name in ["rigid", "compliant"] {
        if let Some(table) = doc.get(name) {
            out.push((
                name.to_string(),
                PyTableData {
                    table: table.clone(),
                },
            ));
        }
    }
    if out.len() != doc.len() || out.is_empty() {
        return Err(value_error(format!(
            "table: expected the plants \"rigid\" and/or \"compliant\", got {:?}",
            doc.keys().collect::<Vec<_>>()
        )));
    }
    Ok(out)
}

/// One class of the paper's Table 1: class, fuzzy `(avg dev, average)`, PDF `(avg dev, average)`.
pub type PaperRow = (&'static str, (f64, f64), (f64, f64));

/// The paper's Table 1, counts.
#[pyfunction]
pub fn paper_table() -> Vec<PaperRow> {
    experiment::table::PAPER
        .iter()
        .map(|(c, f, p)| (c.name(), (f[0], f[1]), (p[0], p[1])))
        .collect()
}

/// Test support: one move run by `experiment::run_move` itself (default controllers except
/// the PDF pole; the default plant, or `plant`'s parameters and simulator, rigid or
/// compliant), recorded by its `Vec` sink.
#[pyfunction]
#[pyo3(signature = (controller, target, step, window, seed, pdf_pole=60.0, friction="karnopp", plant=None))]
#[allow(clippy::too_many_arguments)]
pub fn reference_run_move<'py>(
    py: Python<'py>,
    controller: &str,
    target: f64,
    step: f64,
    window: f64,
    seed: u64,
    pdf_pole: f64,
    friction: &str,
    plant: Option<PyRef<'py, PyPlant>>,
) -> PyResult<Bound<'py, PyDict>> {
    let kind: ControllerKind = controller.parse().map_err(Error::from)?;
    let (params, plant_model) = plant
        .as_ref()
        .map_or((Params::DEFAULT, PlantModel::Rigid), |p| {
            (p.params, p.plant_model())
        });
    let protocol = Protocol {
        step,
        window,
        seed,
        friction: friction.parse().map_err(Error::from)?,
        plant: plant_model,
        ..Protocol::default()
    };
    protocol.validate().map_err(Error::from)?;
    let mut controllers = Controllers::default();
    controllers.pdf.pole = pdf_pole;
    let spec = MoveSpec::single(target, seed);
    let mut samples: Vec<Sample<f64>> = Vec::new();
    let r = experiment::run_move(&params, &controllers, kind, &protocol, &spec, &mut samples)
        .map_err(Error::from)?;
    let d = PyDict::new(py);
    let col = |f: &dyn Fn(&Sample<f64>) -> f64| -> Vec<f64> { samples.iter().map(f).collect() };
    d.set_item(
        "counts",
        samples
            .iter()
            .map(|s| s.counts)
            .collect::<Vec<i64>>()
            .into_pyarray(py),
    )?;
    d.set_item("torque", col(&|s| s.output.torque).into_pyarray(py))?;
    d.set_item("error", col(&|s| s.output.error).into_pyarray(py))?;
    d.set_item("velocity", col(&|s| s.output.velocity).into_pyarray(py))?;
    d.set_item("kp", col(&|s| s.output.kp).into_pyarray(py))?;
    d.set_item("kd", col(&|s| s.output.kd).into_pyarray(py))?;
    d.set_item("delta_kp", col(&|s| s.output.delta_kp).into_pyarray(py))?;
    d.set_item("p", col(&|s| s.output.p).into_pyarray(py))?;
    d.set_item("d", col(&|s| s.output.d).into_pyarray(py))?;
    d.set_item("i", col(&|s| s.output.i).into_pyarray(py))?;
    d.set_item("final_error", r.final_error)?;
    d.set_item("final_kp", r.final_kp)?;
    d.set_item("target_counts", r.target)?;
    d.set_item("overshoot", r.overshoot)?;
    d.set_item("limit_cycle", r.limit_cycle)?;
    d.set_item("settling_tick", r.settling_tick)?;
    Ok(d)
}
