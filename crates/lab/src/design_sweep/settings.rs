//! Design keys: a dotted key resolved to a parameter of the serde form of `Controllers` or
//! `Params`, its value set there, and the parameters the design step would overwrite held at
//! a design's values.

use super::{DesignError, Setting};
use crate::defaults::Setup;
use serde_json::Value;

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
pub(super) fn hold(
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
