//! Design sweeps: Table 1 once per design, a design being parameters set by name on the
//! default setup ([`crate::defaults::Setup`]), every design in parallel (`twinworm sweep
//! --design`; Python's `pytwinworm.sweep` is the same idea on any executor). The other kind
//! of sweep, the sensitivity of Table 1 to the plant, is [`crate::sensitivity`].
//!
//! A [`Setting`] names a parameter by a dotted key: `controller.path` (`pd`, `fuzzy1`,
//! `fuzzy2`, `pdf`) or `plant.path`, the path being that of the serde form of
//! `Controllers` / `Params` (`fuzzy2.gain_step`, `fuzzy2.pd.omega_n`, `plant.inertia`,
//! `plant.friction.preload_drag`); a last segment that names one leaf of the subtree
//! uniquely may stand for its full path (`fuzzy2.omega_n` is `fuzzy2.pd.omega_n`).
//!
//! The design step ([`Setup::design`]) sets the inertias, the fuzzy error scales and gain
//! bounds, and Table 1 tunes PDF's pole; a design that sets one of those holds it at the
//! design's value ([`Setup::pdf_pole`] for the pole).

use crate::defaults::{Setup, SetupError};
use crate::experiment::{Table, run_plan};
use crate::limits::{self, OutOfRange};
use rayon::prelude::*;
use serde_json::Value;

/// One parameter of a design: a dotted key and its value.
#[derive(Debug, Clone, PartialEq)]
pub struct Setting {
    /// `controller.path` or `plant.path` (see the module documentation).
    pub key: String,
    /// The value (a number; integer parameters take integral values).
    pub value: f64,
}

/// A design: the settings applied to the base setup, in order.
pub type Design = Vec<Setting>;

/// The parameters the design step overwrites, as serde paths of `Controllers`: a design
/// that sets one holds it at its value through the design. PDF's pole is held through
/// [`Setup::pdf_pole`].
pub const HELD: [&str; 8] = [
    "pd.inertia",
    "fuzzy1.pd.inertia",
    "fuzzy2.pd.inertia",
    "pdf.inertia",
    "fuzzy1.error_scale_counts",
    "fuzzy2.error_scale_counts",
    "fuzzy1.kp_max_ratio",
    "fuzzy2.kp_max_ratio",
];

/// Why a design, or a grid of them, cannot run.
#[derive(Debug)]
pub enum DesignError {
    /// A setting's key or value is not usable (the key, why).
    Setting(String, String),
    /// A key given twice in a grid ([`grid`]): its values would replace each other, so all
    /// but the last would silently not run.
    Repeated(String),
    /// More designs than [`limits::DESIGNS`] (the count, and the value counts it multiplies).
    TooMany(OutOfRange, String),
    /// The designed setup is invalid or its design failed.
    Setup(SetupError),
}

impl core::fmt::Display for DesignError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Setting(key, why) => write!(f, "design key `{key}`: {why}"),
            Self::Repeated(key) => write!(
                f,
                "design key `{key}` is given twice: give all its values once (`{key}=V1,V2,...`)"
            ),
            Self::TooMany(e, counts) => write!(f, "{e}: the grid of {counts} values"),
            Self::Setup(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for DesignError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Setup(e) => Some(e),
            Self::TooMany(e, _) => Some(e),
            Self::Setting(..) | Self::Repeated(_) => None,
        }
    }
}

impl From<SetupError> for DesignError {
    fn from(e: SetupError) -> Self {
        Self::Setup(e)
    }
}

/// The designs a grid of `axes` (key, values) makes, `Π nᵢ` for `nᵢ` values of each key,
/// within [`limits::DESIGNS`] (the product saturates, so no count overflows).
///
/// # Errors
/// [`DesignError::TooMany`] naming the count, the range and the value counts.
pub fn grid_size(axes: &[(String, Vec<f64>)]) -> Result<u64, DesignError> {
    let count = axes.iter().fold(1u64, |n, (_, values)| {
        n.saturating_mul(u64::try_from(values.len()).unwrap_or(u64::MAX))
    });
    limits::DESIGNS.check(count).map_err(|e| {
        let counts: Vec<String> = axes
            .iter()
            .map(|(key, values)| format!("{} {key}", values.len()))
            .collect();
        DesignError::TooMany(e, counts.join(" x "))
    })
}

/// The cartesian product of `axes` (key, values), the first axis varying slowest: the one
/// grid rule of the command line (`sweep --design`) and Python (`pytwinworm.grid`, whose
/// keys are a dict's and so distinct): each key once, at most [`limits::DESIGNS`] designs.
/// Checked before any design is built.
///
/// # Errors
/// [`DesignError::Repeated`] for a key given twice; [`DesignError::TooMany`] past the cap.
pub fn grid(axes: &[(String, Vec<f64>)]) -> Result<Vec<Design>, DesignError> {
    for (i, (key, _)) in axes.iter().enumerate() {
        if axes[..i].iter().any(|(k, _)| k == key) {
            return Err(DesignError::Repeated(key.clone()));
        }
    }
    grid_size(axes)?;
    Ok(axes
        .iter()
        .fold(vec![Vec::new()], |designs, (key, values)| {
            designs
                .iter()
                .flat_map(|d| {
                    values.iter().map(move |&value| {
                        let mut d = d.clone();
                        d.push(Setting {
                            key: key.clone(),
                            value,
                        });
                        d
                    })
                })
                .collect()
        }))
}

/// The full path of `segments` in `tree`: as given if it leads to a number, else (one
/// segment) the unique leaf of that name below `tree`.
fn resolve(tree: &Value, segments: &[&str]) -> Result<Vec<String>, String> {
    let direct = segments
        .iter()
        .try_fold(tree, |v, s| v.get(*s))
        .is_some_and(Value::is_number);
    if direct {
        return Ok(segments.iter().map(|s| s.to_string()).collect());
    }
    let [name] = segments else {
        return Err("no such numeric parameter".into());
    };
    let mut found = Vec::new();
    let mut stack = vec![(tree, Vec::new())];
    while let Some((v, path)) = stack.pop() {
        if let Value::Object(map) = v {
            for (k, child) in map {
                let mut p: Vec<String> = path.clone();
                p.push(k.clone());
                if k == name && child.is_number() {
                    found.push(p.clone());
                }
                stack.push((child, p));
            }
        }
    }
    match found.len() {
        1 => Ok(found.remove(0)),
        0 => Err("no such numeric parameter".into()),
        _ => Err(format!(
            "ambiguous, give the full path: {}",
            found
                .iter()
                .map(|p| p.join("."))
                .collect::<Vec<_>>()
                .join(", ")
        )),
    }
}

/// Sets the number at `path` in `tree` (an integer where the tree holds one).
fn set(tree: &mut Value, path: &[String], value: f64) -> Result<(), String> {
    let slot = path
        .iter()
        .try_fold(tree, |v, s| v.get_mut(s.as_str()))
        .ok_or("no such parameter")?;
    *slot = if slot.is_u64() || slot.is_i64() {
        if value.fract() != 0.0 || !value.is_finite() {
            return Err(format!("expected an integer, got {value}"));
        }
        Value::from(value as i64)
    } else {
        serde_json::Number::from_f64(value)
            .map(Value::Number)
            .ok_or(format!("expected a finite number, got {value}"))?
    };
    Ok(())
}

/// `designed` with the parameters at `paths` (serde paths of `Controllers`) copied from
/// `given`: what a design set stays set through the design step.
fn hold(
    designed: &crate::experiment::Controllers,
    given: &Value,
    paths: &[Vec<String>],
) -> Result<crate::experiment::Controllers, String> {
    let mut tree = serde_json::to_value(designed).map_err(|e| e.to_string())?;
    for path in paths {
        let value = path
            .iter()
            .try_fold(given, |v, s| v.get(s.as_str()))
            .and_then(Value::as_f64)
            .ok_or("no such parameter")?;
        set(&mut tree, path, value)?;
    }
    let held: crate::experiment::Controllers =
        serde_json::from_value(tree).map_err(|e| e.to_string())?;
    Ok(with_unserialized(held, designed))
}

/// `to` with the parts of `Controllers` that its serde form leaves out (the fuzzy rule bases
/// and the fault monitor's bounds) taken from `from`: a round trip through the JSON tree keeps
/// an imported rule base instead of resetting it to the paper's.
fn with_unserialized(
    mut to: crate::experiment::Controllers,
    from: &crate::experiment::Controllers,
) -> crate::experiment::Controllers {
    to.fuzzy1.rules = from.fuzzy1.rules;
    to.fuzzy2.rules = from.fuzzy2.rules;
    to.monitor = from.monitor;
    to
}

/// `designed` with every parameter of `keys` (controller keys as in a [`Setting`]:
/// `fuzzy2.error_scale_counts`, `fuzzy2.inertia`, ...) that the design step overwrites
/// ([`HELD`]) set back to its value in `given`; the design changes no other parameter, so
/// other keys change nothing. PDF's pole is fixed with [`Setup::pdf_pole`] instead.
///
/// # Errors
/// A key that names no numeric controller parameter.
pub fn hold_keys(
    designed: &crate::experiment::Controllers,
    given: &crate::experiment::Controllers,
    keys: &[&str],
) -> Result<crate::experiment::Controllers, DesignError> {
    let bad = |key: &str, why: String| DesignError::Setting(key.to_string(), why);
    let tree = serde_json::to_value(given).map_err(|e| bad("controllers", e.to_string()))?;
    let mut paths = Vec::new();
    for key in keys {
        let segments: Vec<&str> = key.split('.').collect();
        let Some(&c @ ("pd" | "fuzzy1" | "fuzzy2" | "pdf")) = segments.first() else {
            return Err(bad(
                key,
                "expected controller.parameter (pd, fuzzy1, fuzzy2, pdf)".into(),
            ));
        };
        let mut path = resolve(&tree[c], &segments[1..]).map_err(|why| bad(key, why))?;
        path.insert(0, c.to_string());
        if HELD.contains(&path.join(".").as_str()) {
            paths.push(path);
        }
    }
    hold(designed, &tree, &paths).map_err(|why| bad("controllers", why))
}

/// `base` with `design` applied, and the controller paths the design step must hold.
///
/// # Errors
/// A key that names no numeric parameter, a value it cannot take, or two keys that name the
/// same parameter (`fuzzy2.omega_n` and `fuzzy2.pd.omega_n`): one would silently replace the
/// other.
pub fn apply(base: &Setup, design: &[Setting]) -> Result<(Setup, Vec<Vec<String>>), DesignError> {
    let bad = |key: &str, why: String| DesignError::Setting(key.to_string(), why);
    let mut controllers =
        serde_json::to_value(base.controllers).map_err(|e| bad("controllers", e.to_string()))?;
    let mut plant = serde_json::to_value(base.plant).map_err(|e| bad("plant", e.to_string()))?;
    let mut setup = base.clone();
    let mut held = Vec::new();
    // The parameters set so far: (plant or not, full path) and the key that set it.
    let mut set_by: Vec<((bool, Vec<String>), &str)> = Vec::new();
    for Setting { key, value } in design {
        let segments: Vec<&str> = key.split('.').collect();
        let (tree, root) = match segments.first() {
            Some(&"plant") => (&mut plant, None),
            Some(&c @ ("pd" | "fuzzy1" | "fuzzy2" | "pdf")) => (&mut controllers, Some(c)),
            _ => {
                return Err(bad(
                    key,
                    "expected controller.parameter (pd, fuzzy1, fuzzy2, pdf) or plant.parameter"
                        .into(),
                ));
            }
        };
        let sub = match root {
            Some(c) => &tree[c],
            None => &*tree,
        };
        let mut path = resolve(sub, &segments[1..]).map_err(|why| bad(key, why))?;
        if let Some(c) = root {
            path.insert(0, c.to_string());
        }
        let parameter = (root.is_none(), path.clone());
        if let Some((_, first)) = set_by.iter().find(|(p, _)| *p == parameter) {
            return Err(bad(
                key,
                format!("sets the same parameter as `{first}`: give it once"),
            ));
        }
        set_by.push((parameter, key));
        set(tree, &path, *value).map_err(|why| bad(key, why))?;
        if path == ["pdf", "pole"] {
            setup.pdf_pole = Some(*value);
        } else if root.is_some() && HELD.contains(&path.join(".").as_str()) {
            held.push(path);
        }
    }
    setup.controllers = with_unserialized(
        serde_json::from_value(controllers).map_err(|e| bad("controllers", e.to_string()))?,
        &base.controllers,
    );
    setup.plant = serde_json::from_value(plant).map_err(|e| bad("plant", e.to_string()))?;
    Ok((setup, held))
}

/// Designs, holds, plans and runs one design's Table 1 (its moves in parallel).
pub fn run_design(base: &Setup, design: &[Setting]) -> Result<Table, DesignError> {
    run_design_with(base, design, &|| ())
}

/// [`run_design`], `progress` called once per finished move of the table.
fn run_design_with(
    base: &Setup,
    design: &[Setting],
    progress: &(dyn Fn() + Sync),
) -> Result<Table, DesignError> {
    let (setup, held) = apply(base, design)?;
    let mut designed = setup.design()?;
    let given = serde_json::to_value(setup.controllers)
        .map_err(|e| DesignError::Setting("controllers".into(), e.to_string()))?;
    designed.controllers = hold(&designed.controllers, &given, &held)
        .map_err(|why| DesignError::Setting("controllers".into(), why))?;
    let plan = setup.plan(&designed)?;
    Ok(run_plan(&setup.plant, &plan, &setup.protocol, progress).map_err(SetupError::from)?)
}

/// The moves [`run`] reports through its `progress` for `designs` designs on `base`: each
/// design's Table 1 ([`crate::experiment::move_count`]; its design step and PDF tuning come
/// before them).
pub fn move_count(base: &Setup, designs: usize) -> u64 {
    crate::experiment::move_count(&base.protocol)
        .saturating_mul(u64::try_from(designs).unwrap_or(u64::MAX))
}

/// Every design's Table 1, in parallel, in the order of `designs`; `progress` once per
/// finished move ([`move_count`] in all, from worker threads), so a sweep shows its progress
/// within its first designs. The tables depend on the designs only, never on the thread
/// count.
///
/// # Errors
/// More designs than [`limits::DESIGNS`], or the first design that cannot run.
pub fn run(
    base: &Setup,
    designs: &[Design],
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Table>, DesignError> {
    // An empty sweep runs nothing; the cap is on the other side.
    limits::DESIGNS
        .check_usize(designs.len().max(1))
        .map_err(|e| DesignError::TooMany(e, format!("{} designs", designs.len())))?;
    designs
        .par_iter()
        .map(|d| run_design_with(base, d, progress))
        .collect()
}

/// The statistics columns of [`to_csv`] (and of Python's tables and sweeps), in the order of
/// `Stats`' fields.
pub const STATS_ORDER: [&str; 9] = [
    "moves",
    "mean",
    "average_deviation",
    "mean_abs",
    "max_abs",
    "within_one",
    "limit_cycles",
    "mean_settling",
    "faults",
];

/// One CSV line per design × class × controller: the design's keys (empty where a design
/// leaves one at its default), `design` (index), `class`, `controller`, `pdf_pole` (rad/s)
/// and the statistics of `Stats` under their serde names (an empty `mean_settling`: no move
/// settled). Floats in the shortest form that reads back to the same bits.
pub fn to_csv(designs: &[Design], tables: &[Table]) -> String {
    use core::fmt::Write as _;
    let mut keys: Vec<&str> = Vec::new();
    for s in designs.iter().flatten() {
        if !keys.contains(&s.key.as_str()) {
            keys.push(&s.key);
        }
    }
    let stats_of = |row: &crate::experiment::table::Row| -> Vec<(String, String)> {
        let text = |v: Value| {
            if v.is_null() {
                String::new()
            } else {
                v.to_string()
            }
        };
        let mut stats: Vec<(String, String)> = match serde_json::to_value(row.stats) {
            Ok(Value::Object(map)) => map.into_iter().map(|(k, v)| (k, text(v))).collect(),
            _ => Vec::new(),
        };
        // The order of `Stats`' fields (any other field after them).
        let rank = |k: &str| {
            STATS_ORDER
                .iter()
                .position(|s| *s == k)
                .unwrap_or(usize::MAX)
        };
        stats.sort_by_key(|(k, _)| rank(k));
        stats
    };
    let mut out = String::new();
    let header_stats: Vec<String> = tables
        .first()
        .and_then(|t| t.rows.first())
        .map(|r| stats_of(r).into_iter().map(|(k, _)| k).collect())
        .unwrap_or_default();
    let mut header: Vec<String> = keys.iter().map(|k| k.to_string()).collect();
    header.extend(["design", "class", "controller", "pdf_pole"].map(String::from));
    header.extend(header_stats);
    let _ = writeln!(out, "{}", header.join(","));
    for (i, (design, table)) in designs.iter().zip(tables).enumerate() {
        let values: Vec<String> = keys
            .iter()
            .map(|k| {
                design
                    .iter()
                    .rev()
                    .find(|s| s.key == *k)
                    .map_or(String::new(), |s| format!("{:?}", s.value))
            })
            .collect();
        for row in &table.rows {
            let mut line = values.clone();
            line.push(i.to_string());
            line.push(row.class.name().to_string());
            line.push(row.controller.name().to_string());
            line.push(format!("{:?}", table.pdf_pole));
            line.extend(stats_of(row).into_iter().map(|(_, v)| v));
            let _ = writeln!(out, "{}", line.join(","));
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::defaults::DesignSource;
    use crate::experiment::{Controllers, Protocol};

    /// The rule bases are not in the serde form; holding parameters through it must keep a
    /// rule base that is not the paper's (it used to come back as the paper's).
    #[test]
    fn holding_keeps_a_rule_base_that_is_not_the_papers() {
        use twinworm_fuzzy::{Config, paper};
        let other = paper::TwoInput::with_config(Config {
            fallback: Some(0.25),
            ..Config::default()
        })
        .unwrap();
        let mut given = Controllers::default();
        given.fuzzy2 = given.fuzzy2.with_rules(other);
        let held = hold_keys(&given, &given, &["fuzzy2.error_scale_counts"]).unwrap();
        assert_eq!(held.fuzzy2.rules, other);
        let (setup, _) = apply(
            &Setup {
                controllers: given,
                ..small()
            },
            &[Setting {
                key: "fuzzy2.gain_step".into(),
                value: 0.03,
            }],
        )
        .unwrap();
        assert_eq!(setup.controllers.fuzzy2.rules, other);
        assert_eq!(setup.controllers.fuzzy2.gain_step, 0.03);
    }

    fn small() -> Setup {
        Setup {
            protocol: Protocol {
                targets_per_class: 1,
                repeats: 1,
                ..Protocol::default()
            },
            design: DesignSource::TrueModel,
            ..Setup::default()
        }
    }

    fn s(key: &str, value: f64) -> Setting {
        Setting {
            key: key.into(),
            value,
        }
    }

    #[test]
    fn grid_is_the_cartesian_product_first_axis_slowest() {
        let g = grid(&[
            ("a.x".into(), vec![1.0, 2.0]),
            ("b.y".into(), vec![3.0, 4.0, 5.0]),
        ])
        .unwrap();
        assert_eq!(g.len(), 6);
        assert_eq!(g[1], vec![s("a.x", 1.0), s("b.y", 4.0)]);
        assert_eq!(g[5], vec![s("a.x", 2.0), s("b.y", 5.0)]);
    }

    /// `--design pdf.pole=40 --design pdf.pole=60` ran only the second: a key given twice is
    /// refused, as are two keys that reach the same parameter.
    #[test]
    fn a_key_given_twice_is_refused_not_dropped() {
        let e = grid(&[
            ("pdf.pole".into(), vec![40.0]),
            ("pdf.pole".into(), vec![60.0]),
        ])
        .unwrap_err();
        assert!(
            matches!(&e, DesignError::Repeated(k) if k == "pdf.pole"),
            "{e}"
        );
        assert!(e.to_string().contains("`pdf.pole` is given twice"), "{e}");
        let e = apply(
            &small(),
            &[s("fuzzy2.omega_n", 90.0), s("fuzzy2.pd.omega_n", 110.0)],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("`fuzzy2.pd.omega_n`") && e.contains("same parameter as `fuzzy2.omega_n`"),
            "{e}"
        );
    }

    /// 1000 × 1000 values made 10⁶ designs and ran for minutes: the count is checked against
    /// `limits::DESIGNS` before a design is built, the product saturating.
    #[test]
    fn a_grid_past_the_design_cap_is_refused_before_it_is_built() {
        let values = vec![1.0; 1000];
        let axes = [
            ("pdf.pole".to_string(), values.clone()),
            ("pd.zeta".to_string(), values),
        ];
        let e = grid(&axes).unwrap_err().to_string();
        assert!(
            e.contains("`designs` = 1000000 is out of range (valid: 1 to 10000)"),
            "{e}"
        );
        assert!(e.contains("1000 pdf.pole x 1000 pd.zeta"), "{e}");
        let huge: Vec<(String, Vec<f64>)> = (0..40)
            .map(|i| (format!("k{i}.x"), vec![0.0; 1 << 10]))
            .collect();
        assert!(matches!(grid_size(&huge), Err(DesignError::TooMany(..))));
        let at_cap = [("pdf.pole".to_string(), vec![50.0; 10_000])];
        assert_eq!(grid_size(&at_cap).unwrap(), 10_000);
    }

    #[test]
    fn settings_reach_the_setup_by_full_path_or_unique_leaf() {
        let (setup, held) = apply(
            &small(),
            &[
                s("fuzzy2.gain_step", 0.03),
                s("fuzzy2.omega_n", 120.0),
                s("pdf.pole", 45.0),
                s("fuzzy1.error_scale_counts", 12.0),
                s("plant.friction.preload_drag", 0.7),
            ],
        )
        .unwrap();
        let c: Controllers = setup.controllers;
        assert_eq!(c.fuzzy2.gain_step, 0.03);
        assert_eq!(c.fuzzy2.pd.omega_n, 120.0);
        assert_eq!(c.fuzzy1.error_scale_counts, 12.0);
        assert_eq!(setup.pdf_pole, Some(45.0));
        assert_eq!(setup.plant.friction.preload_drag, 0.7);
        assert_eq!(
            held,
            vec![vec!["fuzzy1".to_string(), "error_scale_counts".to_string()]]
        );
        for (key, why) in [
            ("fuzzy3.gain_step", "expected controller"),
            ("fuzzy2.gain_stride", "no such"),
            ("pd.inertia.x", "no such"),
        ] {
            let e = apply(&small(), &[s(key, 1.0)]).unwrap_err().to_string();
            assert!(e.contains(key) && e.contains(why), "{e}");
        }
        // `inertia` is a leaf of every controller: under `fuzzy2` it is unique.
        assert!(apply(&small(), &[s("fuzzy2.inertia", 2.0)]).is_ok());
    }

    #[test]
    fn a_held_parameter_survives_the_design_and_the_pole_is_fixed() {
        let base = small();
        let table = run_design(&base, &[s("pdf.pole", 45.0)]).unwrap();
        assert_eq!(table.pdf_pole, 45.0);
        // Holding the error scale at the value the design gives changes nothing.
        let designed = base.design().unwrap().controllers.fuzzy2.error_scale_counts;
        let same = run_design(&base, &[s("fuzzy2.error_scale_counts", designed)]).unwrap();
        let plain = run_design(&base, &[]).unwrap();
        assert_eq!(same, plain);
        let held = run_design(&base, &[s("fuzzy2.error_scale_counts", 5.0)]).unwrap();
        assert_ne!(held, plain);
    }

    #[test]
    fn hold_keys_restores_only_what_the_design_overwrites() {
        let given = Controllers::default();
        let mut designed = given.designed_for(&twinworm_plant::Params {
            inertia: 2.0,
            ..twinworm_plant::Params::DEFAULT
        });
        designed.fuzzy2.gain_step = 0.5;
        let held = hold_keys(
            &designed,
            &given,
            &[
                "fuzzy2.inertia",
                "fuzzy1.error_scale_counts",
                "fuzzy2.gain_step",
            ],
        )
        .unwrap();
        assert_eq!(held.fuzzy2.pd.inertia, given.fuzzy2.pd.inertia);
        assert_eq!(
            held.fuzzy1.error_scale_counts,
            given.fuzzy1.error_scale_counts
        );
        // Not overwritten by a design, so not held: the designed value stays.
        assert_eq!(held.fuzzy2.gain_step, 0.5);
        assert_eq!(held.pd.inertia, 2.0);
        assert!(hold_keys(&designed, &given, &["fuzzy2.nothing"]).is_err());
        assert!(hold_keys(&designed, &given, &["plant.inertia"]).is_err());
    }

    #[test]
    fn parallel_tables_are_the_serial_ones_and_the_csv_has_a_line_per_row() {
        let base = small();
        let designs = grid(&[("fuzzy2.gain_step".into(), vec![0.02, 0.06])]).unwrap();
        // Progress comes per move, not per design: a sweep shows it within its first table.
        let moves = std::sync::atomic::AtomicU64::new(0);
        let tables = run(&base, &designs, &|| {
            moves.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!(moves.into_inner(), move_count(&base, designs.len()));
        assert_eq!(move_count(&base, designs.len()), 2 * 12);
        for (d, t) in designs.iter().zip(&tables) {
            assert_eq!(&run_design(&base, d).unwrap(), t);
        }
        let csv = to_csv(&designs, &tables);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 1 + 2 * 12);
        assert!(lines[0].starts_with("fuzzy2.gain_step,design,class,controller,pdf_pole,moves,"));
        assert!(
            lines[1].starts_with("0.02,0,friction-increase,pd,"),
            "{}",
            lines[1]
        );
    }
}
