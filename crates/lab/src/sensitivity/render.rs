//! Publishing the study: fixed-precision text beside the paper's figures, and CSV (one line
//! per point). Python's `pytwinworm.plot.sweep_figure` draws the figure from the same rows.

use super::{
    Config, Outcome, PAPER_DEVIATION_RANGE, PAPER_MEAN_RANGE, Parameter, Summary, paper, summarize,
};
use crate::experiment::{ControllerKind, classes::PositionClass};
use core::fmt::Write as _;

/// An parameter value in its natural precision.
fn format_value(parameter: Parameter, v: f64) -> String {
    match parameter {
        Parameter::PoleRigid | Parameter::PoleCompliant => format!("{v:.0}"),
        Parameter::MeshStiffness => format!("{:.3}e6", v / 1e6),
        Parameter::DeadBand | Parameter::DynamicRatio => format!("{v:.2}"),
    }
}

/// The summaries as fixed-precision text, one block per parameter, one line per value; the paper's
/// figures on top of each block; then the distances from the paper, cell by cell.
pub fn render(summaries: &[Summary], config: &Config) -> String {
    let mut out = String::new();
    let last_seed = config
        .first_seed
        .wrapping_add(config.seeds.saturating_sub(1) as u64);
    let _ = writeln!(
        out,
        "Sweep of Table 1 (reduced: {} targets x {} moves per class, seeds {}..={}; the paper: 10 x 10), \
         final error in counts; controllers designed from each point's true parameters",
        config.targets_per_class, config.repeats, config.first_seed, last_seed
    );
    let _ = writeln!(
        out,
        "cells: average / avg deviation, mean over seeds; `+-`: half the seed range of PDF's untuned averages; \
         `in`: untuned classes where PDF's average is in {:.0}..{:.0} / its avg dev in {:.0}..{:.1}; \
         `tuned`: comparisons PDF wins at friction increase; `else`: comparisons fuzzy2 wins at decrease and random; \
         `rms`: root mean square of the 12 distances from the paper",
        PAPER_MEAN_RANGE.0, PAPER_MEAN_RANGE.1, PAPER_DEVIATION_RANGE.0, PAPER_DEVIATION_RANGE.1
    );
    let header = format!(
        "{:>9} {:>5} | {:^12} {:^12} {:^12} | {:^12} {:^12} {:^12} | {:>5} {:>5} | {:>3} {:>3} | {:>5} {:>5} | {:>5}",
        "value",
        "pole",
        "fz2 inc",
        "fz2 dec",
        "fz2 rnd",
        "pdf inc",
        "pdf dec",
        "pdf rnd",
        "+-dec",
        "+-rnd",
        "in",
        "ad",
        "tuned",
        "else",
        "rms"
    );
    let paper_line = {
        let mut s = format!("{:>9} {:>5} |", "paper", "-");
        for kind in [ControllerKind::Fuzzy2, ControllerKind::Pdf] {
            for class in PositionClass::ALL {
                let (m, d) = paper(kind, class).unwrap_or((f64::NAN, f64::NAN));
                let _ = write!(s, " {m:>6.1} {d:>5.2}");
            }
            s.push_str(" |");
        }
        let _ = write!(
            s,
            " {:>5} {:>5} | {:>3} {:>3} | {:>5} {:>5} | {:>5}",
            "-", "-", "2", "2", "2/2", "4/4", "0.00"
        );
        s
    };
    for parameter in Parameter::ALL {
        let rows: Vec<&Summary> = summaries
            .iter()
            .filter(|s| s.parameter == parameter)
            .collect();
        if rows.is_empty() {
            continue;
        }
        let _ = writeln!(out, "\n{}", parameter.title());
        let _ = writeln!(out, "{header}");
        let _ = writeln!(out, "{paper_line}");
        for s in &rows {
            let _ = write!(
                out,
                "{:>9} {:>5.0} |",
                format_value(parameter, s.value),
                s.pdf_pole.mean
            );
            for cells in [&s.fuzzy2, &s.pdf] {
                for c in cells {
                    let _ = write!(
                        out,
                        " {:>6.1} {:>5.2}",
                        c.mean.mean, c.average_deviation.mean
                    );
                }
                out.push_str(" |");
            }
            let (im, id) = s.pdf_in_paper_range();
            let v = &s.verdicts;
            let _ = writeln!(
                out,
                " {:>5.1} {:>5.1} | {:>3} {:>3} | {:>5} {:>5} | {:>5.2}",
                s.pdf[1].mean.half_range(),
                s.pdf[2].mean.half_range(),
                im,
                id,
                format!("{}/{}", v.pdf_best_where_tuned, 2 * v.tables),
                format!("{}/{}", v.fuzzy_better_elsewhere, 4 * v.tables),
                s.rms_distance()
            );
        }
    }
    let _ = writeln!(
        out,
        "\nDistance from the paper, cell by cell (simulated - paper: average / avg deviation)"
    );
    let _ = writeln!(
        out,
        "{:<15} {:>9} | {:^12} {:^12} {:^12} | {:^12} {:^12} {:^12} | {:>5}",
        "axis", "value", "fz2 inc", "fz2 dec", "fz2 rnd", "pdf inc", "pdf dec", "pdf rnd", "rms"
    );
    for s in summaries {
        let _ = write!(
            out,
            "{:<15} {:>9} |",
            s.parameter.name(),
            format_value(s.parameter, s.value)
        );
        for row in s.distances() {
            for (dm, dd) in row {
                let _ = write!(out, " {dm:>+6.1} {dd:>+5.1}");
            }
            out.push_str(" |");
        }
        let _ = writeln!(out, " {:>5.2}", s.rms_distance());
    }
    out
}

/// The raw outcomes as CSV, one line per point: parameter, value, seed, PDF's pole, then for
/// fuzzy2 and PDF in each class the average, average deviation, share within ±1 and limit
/// cycles, then the rms distance of the point's table from the paper.
pub fn to_csv(outcomes: &[Outcome]) -> String {
    let mut out = String::from("axis,value,seed,pdf_pole");
    let classes = ["inc", "dec", "rnd"];
    for kind in ["fuzzy2", "pdf"] {
        for class in classes {
            for fig in ["mean", "avg_dev", "within_one", "limit_cycles"] {
                let _ = write!(out, ",{kind}_{class}_{fig}");
            }
        }
    }
    out.push_str(",rms_distance\n");
    for o in outcomes {
        let _ = write!(
            out,
            "{},{},{},{}",
            o.point.parameter.name(),
            o.point.value,
            o.point.seed,
            o.pdf_pole
        );
        for stats in [&o.fuzzy2, &o.pdf] {
            for s in stats {
                let _ = write!(
                    out,
                    ",{:.4},{:.4},{:.4},{}",
                    s.mean, s.average_deviation, s.within_one, s.limit_cycles
                );
            }
        }
        let one = summarize(core::slice::from_ref(o));
        let rms = one.first().map_or(f64::NAN, Summary::rms_distance);
        let _ = writeln!(out, ",{rms:.4}");
    }
    out
}
