//! The lab's sensitivity study of Table 1 (`twinworm_lab::sensitivity`) from Python:
//! `paper_sweep`, which `pytwinworm.sweep_paper` wraps (Python calls the varied parameters
//! axes).
//!
//! The points are the lab's own (`Config::points`, or the given values checked by
//! `Parameter::check`), run by `sensitivity::run` (rayon, the GIL released) and averaged over
//! the seeds by `sensitivity::summarize`; each `Summary` crosses into Python as one flat dict
//! built here, its keys those of `sensitivity::to_csv` (`pdf_dec_mean`, `fuzzy2_rnd_avg_dev`,
//! ...) plus the seed ranges, the distances from the paper and the verdicts. No JSON on the
//! way.

use crate::convert::{finite, integer, sequence, string, type_name, value_error};
use crate::error::Error;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use twinworm_lab::limits::{self, Limit};
use twinworm_lab::sensitivity::{self, Cell, Config, Parameter, Point, SensitivityError, Summary};

/// The class names of the row keys, in `PositionClass::ALL` order (those of `sensitivity::to_csv`).
pub const CLASS_KEYS: [&str; 3] = ["inc", "dec", "rnd"];

/// The Python name of a `Config` field named by `Config::validate`, and what it must be.
fn config_field(field: &str) -> (&'static str, &'static str) {
    match field {
        "targets_per_class" => ("targets_per_class", "must be at least 1"),
        "repeats" => ("repeats", "must be at least 1"),
        "seeds" => ("seeds", "must be at least 1"),
        "span" => ("span", "must be in (0, 0.9]"),
        "steps" => ("steps", "must be in 1..=41"),
        _ => ("sweep", "invalid sweep parameter"),
    }
}

/// A `SensitivityError` as the Python exception: every one is the caller's (`ValueError`), named by
/// its argument.
fn sweep_error(e: SensitivityError, config: &Config) -> PyErr {
    match e {
        SensitivityError::Config(field) => {
            let (name, what) = config_field(field);
            let got = match field {
                "targets_per_class" => config.targets_per_class.to_string(),
                "repeats" => config.repeats.to_string(),
                "seeds" => config.seeds.to_string(),
                "span" => config.span.to_string(),
                "steps" => config.steps.to_string(),
                _ => String::new(),
            };
            value_error(format!("{name}: {what}, got {got}"))
        }
        e @ SensitivityError::OutOfRange {
            parameter: axis, ..
        } => value_error(format!("values[{:?}]: {e}", axis.name())),
        SensitivityError::Experiment(e) => Error::from(e).into(),
    }
}

/// An argument given and not None.
fn given<'a, 'py>(v: Option<&'a Bound<'py, PyAny>>) -> Option<&'a Bound<'py, PyAny>> {
    v.filter(|v| !v.is_none())
}

/// `axes`: None (all, in table order), one name, or a list or tuple of distinct names.
fn axes_arg(obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<Parameter>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Parameter::ALL.to_vec());
    };
    let items = if obj.is_instance_of::<pyo3::types::PyString>() {
        vec![obj.clone()]
    } else {
        sequence("axes", obj)?
    };
    if items.is_empty() {
        return Err(value_error("axes: expected at least one axis (None: all)"));
    }
    let mut out = Vec::with_capacity(items.len());
    for (i, item) in items.iter().enumerate() {
        let name = string(&format!("axes[{i}]"), item)?;
        let axis: Parameter = name
            .parse()
            .map_err(|e| value_error(format!("axes[{i}]: {e}")))?;
        if out.contains(&axis) {
            return Err(value_error(format!("axes[{i}]: {name:?} given twice")));
        }
        out.push(axis);
    }
    Ok(out)
}

/// `values`: None, or `{axis name: [value, ...]}` for swept axes, each value checked by the
/// lab's `Parameter::check`.
fn values_arg(
    obj: Option<&Bound<'_, PyAny>>,
    axes: &[Parameter],
) -> PyResult<Vec<(Parameter, Vec<f64>)>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Vec::new());
    };
    let d = obj.cast::<PyDict>().map_err(|_| {
        value_error(format!(
            "values: expected a dict {{axis name: [value, ...]}} or None, got {}",
            type_name(obj)
        ))
    })?;
    let mut out: Vec<(Parameter, Vec<f64>)> = Vec::new();
    for (key, v) in d.iter() {
        let name = string("values key", &key)?;
        let what = format!("values[{name:?}]");
        let axis: Parameter = name
            .parse()
            .map_err(|e| value_error(format!("{what}: {e}")))?;
        if !axes.contains(&axis) {
            return Err(value_error(format!(
                "{what}: the axis is not swept (axes: {})",
                axes.iter().map(|a| a.name()).collect::<Vec<_>>().join(", ")
            )));
        }
        if out.iter().any(|(a, _)| *a == axis) {
            return Err(value_error(format!("{what}: given twice")));
        }
        let items = sequence(&what, &v)?;
        if items.is_empty() {
            return Err(value_error(format!("{what}: expected at least one value")));
        }
        let mut values: Vec<f64> = Vec::with_capacity(items.len());
        for (i, item) in items.iter().enumerate() {
            let x = finite(&format!("{what}[{i}]"), item)?;
            axis.check(x)
                .map_err(|e| value_error(format!("{what}[{i}]: {e}")))?;
            if values.contains(&x) {
                return Err(value_error(format!("{what}[{i}]: {x} given twice")));
            }
            values.push(x);
        }
        out.push((axis, values));
    }
    Ok(out)
}

/// The sweep's configuration and points from the Python arguments (every check the lab's:
/// `Config::validate`, `Parameter::check`).
#[allow(clippy::too_many_arguments)]
fn plan(
    axes: Option<&Bound<'_, PyAny>>,
    values: Option<&Bound<'_, PyAny>>,
    targets_per_class: Option<&Bound<'_, PyAny>>,
    repeats: Option<&Bound<'_, PyAny>>,
    seeds: Option<&Bound<'_, PyAny>>,
    seed: Option<&Bound<'_, PyAny>>,
    span: Option<&Bound<'_, PyAny>>,
    steps: Option<&Bound<'_, PyAny>>,
) -> PyResult<(Config, Vec<Point>)> {
    let d = Config::default();
    // The shared limits of `twinworm_lab::limits`, as the CLI's `sweep` checks them.
    let count = |limit: &Limit<u64>, v: Option<&Bound<'_, PyAny>>, default: usize| {
        given(v).map_or(Ok(default), |v| {
            integer(limit.name, v, limit.min.into(), limit.max.into()).map(|n| n as usize)
        })
    };
    let config = Config {
        targets_per_class: count(
            &limits::TARGETS_PER_CLASS,
            targets_per_class,
            d.targets_per_class,
        )?,
        repeats: count(&limits::REPEATS, repeats, d.repeats)?,
        seeds: count(&limits::SENSITIVITY_SEEDS, seeds, d.seeds)?,
        first_seed: given(seed).map_or(Ok(d.first_seed), |v| {
            integer("seed", v, 0, i128::from(u64::MAX)).map(|n| n as u64)
        })?,
        span: given(span).map_or(Ok(d.span), |v| finite("span", v))?,
        steps: count(&limits::SENSITIVITY_STEPS, steps, d.steps)?,
    };
    config.validate().map_err(|e| sweep_error(e, &config))?;
    // As run_table: at most a million moves per class and controller of each point.
    if let Err(e) =
        limits::MOVES_PER_CLASS.check_usize(config.targets_per_class.saturating_mul(config.repeats))
    {
        return Err(value_error(format!(
            "{e} (targets_per_class x repeats = {} x {})",
            config.targets_per_class, config.repeats
        )));
    }
    let axes = axes_arg(axes)?;
    let given = values_arg(values, &axes)?;
    let mut points = Vec::new();
    for &axis in &axes {
        match given.iter().find(|(a, _)| *a == axis) {
            None => points.extend(
                config
                    .points(&[axis])
                    .map_err(|e| sweep_error(e, &config))?,
            ),
            Some((_, values)) => {
                for &value in values {
                    for s in 0..config.seeds as u64 {
                        points.push(Point {
                            parameter: axis,
                            value,
                            seed: config.first_seed.wrapping_add(s),
                        });
                    }
                }
            }
        }
    }
    Ok((config, points))
}

/// Runs the points with the GIL released.
fn run(py: Python<'_>, config: &Config, points: &[Point]) -> PyResult<Vec<sensitivity::Outcome>> {
    py.detach(|| sensitivity::run(points, config, &|| ()))
        .map_err(|e| sweep_error(e, config))
}

/// One summary as a flat dict (see `pytwinworm.sweep_paper` for the keys).
pub fn summary_dict<'py>(py: Python<'py>, s: &Summary) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("axis", s.parameter.name())?;
    d.set_item("value", s.value)?;
    d.set_item("seeds", s.seeds)?;
    d.set_item("pdf_pole", s.pdf_pole.mean)?;
    d.set_item("pdf_pole_min", s.pdf_pole.min)?;
    d.set_item("pdf_pole_max", s.pdf_pole.max)?;
    let distances = s.distances();
    for (k, (kind, cells)) in [("fuzzy2", &s.fuzzy2), ("pdf", &s.pdf)]
        .into_iter()
        .enumerate()
    {
        for (i, class) in CLASS_KEYS.into_iter().enumerate() {
            let c: &Cell = &cells[i];
            let key = |fig: &str| format!("{kind}_{class}_{fig}");
            d.set_item(key("mean"), c.mean.mean)?;
            d.set_item(key("mean_min"), c.mean.min)?;
            d.set_item(key("mean_max"), c.mean.max)?;
            d.set_item(key("avg_dev"), c.average_deviation.mean)?;
            d.set_item(key("avg_dev_min"), c.average_deviation.min)?;
            d.set_item(key("avg_dev_max"), c.average_deviation.max)?;
            d.set_item(key("within_one"), c.within_one.mean)?;
            d.set_item(key("limit_cycles"), c.limit_cycles.mean)?;
            let (dm, dd) = distances[k][i];
            d.set_item(key("mean_distance"), dm)?;
            d.set_item(key("avg_dev_distance"), dd)?;
        }
    }
    let (in_mean, in_dev) = s.pdf_in_paper_range();
    d.set_item("pdf_in_range_mean", in_mean)?;
    d.set_item("pdf_in_range_avg_dev", in_dev)?;
    d.set_item("tables", s.verdicts.tables)?;
    d.set_item("pdf_best_where_tuned", s.verdicts.pdf_best_where_tuned)?;
    d.set_item("fuzzy_better_elsewhere", s.verdicts.fuzzy_better_elsewhere)?;
    d.set_item("rms_distance", s.rms_distance())?;
    Ok(d)
}

/// Runs the lab's sweep of Table 1 and returns one dict per `(axis, value)`, averaged over
/// the seeds (see `pytwinworm.sweep_paper`).
#[pyfunction]
#[pyo3(signature = (axes=None, *, values=None, targets_per_class=None, repeats=None, seeds=None, seed=None, span=None, steps=None))]
#[allow(clippy::too_many_arguments)]
pub fn paper_sweep<'py>(
    py: Python<'py>,
    axes: Option<&Bound<'py, PyAny>>,
    values: Option<&Bound<'py, PyAny>>,
    targets_per_class: Option<&Bound<'py, PyAny>>,
    repeats: Option<&Bound<'py, PyAny>>,
    seeds: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    span: Option<&Bound<'py, PyAny>>,
    steps: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let (config, points) = plan(
        axes,
        values,
        targets_per_class,
        repeats,
        seeds,
        seed,
        span,
        steps,
    )?;
    let outcomes = run(py, &config, &points)?;
    let rows = PyList::empty(py);
    for s in sensitivity::summarize(&outcomes) {
        rows.append(summary_dict(py, &s)?)?;
    }
    Ok(rows)
}

/// Test support: the same sweep published by the lab itself, `(sensitivity::to_csv of the
/// outcomes, sensitivity::render of the summaries)`.
#[pyfunction]
#[pyo3(signature = (axes=None, *, values=None, targets_per_class=None, repeats=None, seeds=None, seed=None, span=None, steps=None))]
#[allow(clippy::too_many_arguments)]
pub fn reference_sweep<'py>(
    py: Python<'py>,
    axes: Option<&Bound<'py, PyAny>>,
    values: Option<&Bound<'py, PyAny>>,
    targets_per_class: Option<&Bound<'py, PyAny>>,
    repeats: Option<&Bound<'py, PyAny>>,
    seeds: Option<&Bound<'py, PyAny>>,
    seed: Option<&Bound<'py, PyAny>>,
    span: Option<&Bound<'py, PyAny>>,
    steps: Option<&Bound<'py, PyAny>>,
) -> PyResult<(String, String)> {
    let (config, points) = plan(
        axes,
        values,
        targets_per_class,
        repeats,
        seeds,
        seed,
        span,
        steps,
    )?;
    let outcomes = run(py, &config, &points)?;
    let text = sensitivity::render(&sensitivity::summarize(&outcomes), &config);
    Ok((sensitivity::to_csv(&outcomes), text))
}

/// The swept axes, in table order: `name`, `title`, `label`, `default`, `range` (inclusive),
/// `is_pole` and the `values` a sweep of `span` and `steps` runs (`Parameter::values`).
#[pyfunction]
#[pyo3(signature = (span=None, steps=None))]
pub fn sweep_axes<'py>(
    py: Python<'py>,
    span: Option<&Bound<'py, PyAny>>,
    steps: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyList>> {
    let d = Config::default();
    let config = Config {
        span: given(span).map_or(Ok(d.span), |v| finite("span", v))?,
        steps: given(steps).map_or(Ok(d.steps), |v| {
            integer("steps", v, 0, 1 << 32).map(|n| n as usize)
        })?,
        ..d
    };
    config.validate().map_err(|e| sweep_error(e, &config))?;
    let out = PyList::empty(py);
    for axis in Parameter::ALL {
        let d = PyDict::new(py);
        d.set_item("name", axis.name())?;
        d.set_item("title", axis.title())?;
        d.set_item("label", axis.label())?;
        d.set_item("default", axis.default_value())?;
        d.set_item("range", axis.range())?;
        d.set_item("is_pole", axis.is_pole())?;
        d.set_item("values", axis.values(config.span, config.steps))?;
        out.append(d)?;
    }
    Ok(out)
}

/// The ranges the paper's PDF lands in at the untuned classes: `(average range, avg deviation
/// range)`, counts (`sensitivity::PAPER_MEAN_RANGE`, `sensitivity::PAPER_DEVIATION_RANGE`).
#[pyfunction]
pub fn sweep_paper_ranges() -> ((f64, f64), (f64, f64)) {
    (
        sensitivity::PAPER_MEAN_RANGE,
        sensitivity::PAPER_DEVIATION_RANGE,
    )
}
