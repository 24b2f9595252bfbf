//! The paper's fuzzy rule surfaces as fixed-precision text tables (`twinworm surface`).
//!
//! Both systems come from [`crate::fuzzy::paper`] on normalised universes: the one-input curve
//! `δKp(E)` for `E ∈ [0, 1]` and the two-input surface `δKp(error, velocity)` for
//! `error ∈ [0, 1]`, `velocity ∈ [−1, 1]`, each value the exact centroid. A `-` marks inputs at
//! which no rule fires ("no adjustment for other conditions").

use std::fmt::Write;

use crate::fuzzy::paper;

/// Steps of the one-input curve over `E ∈ [0, 1]` (0.05 apart).
const CURVE_STEPS: u32 = 20;
/// Rows of the surface over `error ∈ [0, 1]` (0.1 apart).
const ERROR_STEPS: u32 = 10;
/// Columns of the surface over `velocity ∈ [−1, 1]` (0.2 apart).
const VELOCITY_STEPS: u32 = 10;

/// `Some(y)` as `y` with `decimals` decimals, `None` as `-`, right-aligned in `width`.
fn cell(y: Option<f64>, width: usize, decimals: usize) -> String {
    match y {
        Some(y) => format!("{y:>width$.decimals$}"),
        None => format!("{:>width$}", "-"),
    }
}

/// Renders the one-input curve and the two-input surface of the paper as text tables.
///
/// ```
/// let text = twinworm::surface::render_paper_surfaces();
/// assert!(text.contains("dKp(E)"));
/// assert!(text.contains("dKp(error, velocity)"));
/// ```
pub fn render_paper_surfaces() -> String {
    let mut out = String::new();
    render_one_input(&mut out);
    out.push('\n');
    render_two_input(&mut out);
    out
}

fn render_one_input(out: &mut String) {
    let sys = paper::one_input::<f64>();
    // Writing into a String cannot fail.
    let _ = writeln!(
        out,
        "One input (rules: E small/medium/large -> dKp large/medium/small): dKp(E)"
    );
    let _ = writeln!(out, "{:>6}  {:>7}", "E", "dKp");
    for i in 0..=CURVE_STEPS {
        let e = f64::from(i) / f64::from(CURVE_STEPS);
        let _ = writeln!(out, "{e:>6.2}  {}", cell(sys.evaluate(e), 7, 4));
    }
}

fn render_two_input(out: &mut String) {
    let sys = paper::two_input::<f64>();
    let _ = writeln!(
        out,
        "Two inputs (the paper's 8 rules; - = no rule fired, no adjustment): dKp(error, velocity)"
    );
    let velocity = |j: u32| -1.0 + 2.0 * f64::from(j) / f64::from(VELOCITY_STEPS);
    let _ = write!(out, "{:>6} |", "e \\ v");
    for j in 0..=VELOCITY_STEPS {
        let _ = write!(out, " {:>6.2}", velocity(j));
    }
    out.push('\n');
    let _ = writeln!(out, "{}", "-".repeat(8 + 7 * (VELOCITY_STEPS as usize + 1)));
    for i in 0..=ERROR_STEPS {
        let e = f64::from(i) / f64::from(ERROR_STEPS);
        let _ = write!(out, "{e:>6.2} |");
        for j in 0..=VELOCITY_STEPS {
            let _ = write!(out, " {}", cell(sys.evaluate(e, velocity(j)), 6, 3));
        }
        out.push('\n');
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_have_every_row() {
        let text = render_paper_surfaces();
        // Title, header, 21 curve rows; blank line; title, header, rule, 11 surface rows.
        assert_eq!(text.lines().count(), 2 + 21 + 1 + 3 + 11);
    }

    #[test]
    fn surface_shows_hand_values_and_no_rule_cells() {
        let text = render_paper_surfaces();
        let row = |e: &str| {
            text.lines()
                .find(|l| l.trim_start().starts_with(e) && l.contains('|'))
                .unwrap_or_default()
                .to_owned()
        };
        // error 0.5: velocity 0 fires "medium" only -> 0.500 in the middle column.
        let line = row("0.50 ");
        let cells: Vec<&str> = line.split_whitespace().skip(2).collect();
        assert_eq!(cells.len(), 11);
        assert_eq!(cells[5], "0.500");
        // error 0, velocity 0: no rule.
        let line = row("0.00 ");
        let cells: Vec<&str> = line.split_whitespace().skip(2).collect();
        assert_eq!(cells[5], "-");
        // error 1, velocity 1: large AND PL -> small at 1 -> 1/6.
        let line = row("1.00 ");
        let cells: Vec<&str> = line.split_whitespace().skip(2).collect();
        assert_eq!(cells[10], "0.167");
    }

    #[test]
    fn curve_starts_at_five_sixths() {
        let text = render_paper_surfaces();
        let first = text.lines().nth(2).unwrap_or_default();
        assert_eq!(
            first.split_whitespace().collect::<Vec<_>>(),
            ["0.00", "0.8333"]
        );
    }
}
