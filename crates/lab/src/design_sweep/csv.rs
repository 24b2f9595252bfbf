//! The design sweep as CSV: one line per design × class × controller.

use super::Design;
use crate::experiment::Table;
use serde_json::Value;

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
