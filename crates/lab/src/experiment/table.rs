//! The Table 1 result: statistics per position class and controller, beside the paper's.

use super::{ControllerKind, MoveSpec, Protocol, Stats, classes::PositionClass};
use core::fmt::Write as _;
use twinworm_control::run::MoveResult;

/// One cell group of the table.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Row {
    /// Position class.
    pub class: PositionClass,
    /// Controller.
    pub controller: ControllerKind,
    /// Its statistics, counts.
    pub stats: Stats,
}

/// The paper's Table 1 (counts, "1 pulse = 6.48″"): (class, avg deviation, average) for the
/// two-variable fuzzy controller and for PDF.
pub const PAPER: [(PositionClass, [f64; 2], [f64; 2]); 3] = [
    // class, [fuzzy avg dev, fuzzy average], [pdf avg dev, pdf average]
    (PositionClass::FrictionIncrease, [1.88, 2.4], [1.14, 1.1]),
    (PositionClass::FrictionDecrease, [3.72, -9.1], [9.22, -13.3]),
    (PositionClass::Random, [3.72, -6.4], [21.2, -17.0]),
];

/// The paper's `[avg deviation, average]` of `controller` in `class` (fuzzy-2 and PDF only).
pub fn paper_figures(class: PositionClass, controller: ControllerKind) -> Option<[f64; 2]> {
    PAPER
        .iter()
        .find(|(c, _, _)| *c == class)
        .and_then(|(_, fuzzy, pdf)| match controller {
            ControllerKind::Fuzzy2 => Some(*fuzzy),
            ControllerKind::Pdf => Some(*pdf),
            _ => None,
        })
}

/// The simulated Table 1.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Table {
    /// The protocol that produced it.
    pub protocol: Protocol,
    /// PDF pole chosen by tuning, rad/s.
    pub pdf_pole: f64,
    /// One row per class and controller, in table order.
    pub rows: Vec<Row>,
}

/// How fuzzy-2 compares with PDF on one figure.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Comparison {
    /// Fuzzy-2's figure is smaller (better).
    Better,
    /// Equal to within 0.005 counts.
    Tie,
    /// Fuzzy-2's figure is larger (worse).
    Worse,
}

impl Comparison {
    /// Compares two figures where smaller is better.
    pub fn of(fuzzy: f64, pdf: f64) -> Self {
        if (fuzzy - pdf).abs() < 0.005 {
            Self::Tie
        } else if fuzzy < pdf {
            Self::Better
        } else {
            Self::Worse
        }
    }

    /// One word for tables.
    pub fn word(self) -> &'static str {
        match self {
            Self::Better => "better",
            Self::Tie => "tie",
            Self::Worse => "worse",
        }
    }
}

/// Whether the two-variable fuzzy controller beats PDF in one class.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Verdict {
    /// On |average| error (accuracy).
    pub accuracy: Comparison,
    /// On average deviation (repeatability).
    pub repeatability: Comparison,
}

impl Table {
    pub(crate) fn from_results(
        jobs: &[(ControllerKind, MoveSpec)],
        results: &[MoveResult<f64>],
        protocol: &Protocol,
        pdf_pole: f64,
        period: f64,
    ) -> Self {
        let mut rows = Vec::new();
        for class in PositionClass::ALL {
            for controller in ControllerKind::ALL {
                let moves: Vec<MoveResult<f64>> = jobs
                    .iter()
                    .zip(results)
                    .filter(|((k, s), _)| *k == controller && s.class == class)
                    .map(|(_, r)| *r)
                    .collect();
                rows.push(Row {
                    class,
                    controller,
                    stats: Stats::from_moves(&moves, period),
                });
            }
        }
        Self {
            protocol: *protocol,
            pdf_pole,
            rows,
        }
    }

    /// The statistics of one class and controller.
    pub fn get(&self, class: PositionClass, controller: ControllerKind) -> Option<&Stats> {
        self.rows
            .iter()
            .find(|r| r.class == class && r.controller == controller)
            .map(|r| &r.stats)
    }

    /// Whether fuzzy-2 beats PDF in `class` on the simulator.
    pub fn verdict(&self, class: PositionClass) -> Option<Verdict> {
        let f = self.get(class, ControllerKind::Fuzzy2)?;
        let p = self.get(class, ControllerKind::Pdf)?;
        Some(Verdict {
            accuracy: Comparison::of(f.mean.abs(), p.mean.abs()),
            repeatability: Comparison::of(f.average_deviation, p.average_deviation),
        })
    }

    /// The paper's verdict in `class`.
    pub fn paper_verdict(class: PositionClass) -> Verdict {
        let (_, f, p) = PAPER
            .iter()
            .find(|(c, _, _)| *c == class)
            .copied()
            .unwrap_or((class, [0.0; 2], [0.0; 2]));
        Verdict {
            accuracy: Comparison::of(f[1].abs(), p[1].abs()),
            repeatability: Comparison::of(f[0], p[0]),
        }
    }

    /// Renders the table as fixed-precision text, the paper's numbers beside the simulated.
    pub fn render(&self) -> String {
        self.render_from("simulated")
    }

    /// [`render`](Self::render) for moves that ran on a board (`Table 1, on the board: …`):
    /// the protocol's plant and friction are then those of the table the moves were checked
    /// against.
    pub fn render_on_board(&self) -> String {
        self.render_from("on the board")
    }

    /// The table with `source` (where the moves ran) in its title.
    fn render_from(&self, source: &str) -> String {
        let mut out = String::new();
        let p = &self.protocol;
        let _ = writeln!(
            out,
            "Table 1, {source}: final position error in counts (1 count = 6.48\"), {} targets x {} moves per class, \
             seed {}, {}{} friction, PDF pole {:.0} rad/s (tuned at one friction-increase position)",
            p.targets_per_class,
            p.repeats,
            p.seed,
            if p.plant.is_rigid() {
                ""
            } else {
                "compliant drive, "
            },
            p.friction.name(),
            self.pdf_pole
        );
        let _ = writeln!(
            out,
            "{:<18} {:<7} {:>8} {:>8} {:>7} {:>7} {:>6} {:>6} {:>8} | {:>8} {:>8}",
            "position",
            "ctrl",
            "avg dev",
            "average",
            "max|e|",
            "<=1 %",
            "cycles",
            "faults",
            "settle s",
            "paper ad",
            "paper av"
        );
        for row in &self.rows {
            let s = &row.stats;
            let paper = paper_figures(row.class, row.controller);
            let (pad, pav) = paper.map_or(("-".to_string(), "-".to_string()), |v| {
                (format!("{:.2}", v[0]), format!("{:.1}", v[1]))
            });
            let settle = s
                .mean_settling
                .map_or("-".to_string(), |t| format!("{t:.3}"));
            let _ = writeln!(
                out,
                "{:<18} {:<7} {:>8.2} {:>8.2} {:>7} {:>7.1} {:>6} {:>6} {:>8} | {:>8} {:>8}",
                row.class.title(),
                row.controller.name(),
                s.average_deviation,
                s.mean,
                s.max_abs,
                100.0 * s.within_one,
                s.limit_cycles,
                s.faults,
                settle,
                pad,
                pav
            );
        }
        let _ = writeln!(out, "\nfuzzy2 vs PDF, class by class (simulated | paper):");
        for class in PositionClass::ALL {
            if let Some(v) = self.verdict(class) {
                let pv = Self::paper_verdict(class);
                let _ = writeln!(
                    out,
                    "  {:<18} accuracy: {:>6} | {:>6};  repeatability: {:>6} | {:>6}",
                    class.title(),
                    v.accuracy.word(),
                    pv.accuracy.word(),
                    v.repeatability.word(),
                    pv.repeatability.word()
                );
            }
        }
        out
    }
}

/// Tables of the same protocol on several plants side by side with the paper's figures:
/// per class and controller, each plant's average deviation, average, share within ±1 count
/// and limit cycles, then the paper's average deviation and average.
pub fn render_side_by_side(tables: &[&Table]) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "Table 1 side by side: final position error in counts, per plant and in the paper"
    );
    let _ = write!(out, "{:<18} {:<7}", "", "");
    for t in tables {
        let _ = write!(out, " | {:^31}", t.protocol.plant.name());
    }
    let _ = writeln!(out, " | {:^17}", "paper");
    let _ = write!(out, "{:<18} {:<7}", "position", "ctrl");
    for _ in tables {
        let _ = write!(
            out,
            " | {:>7} {:>7} {:>7} {:>6}",
            "avg dev", "average", "<=1 %", "cycles"
        );
    }
    let _ = writeln!(out, " | {:>8} {:>8}", "avg dev", "average");
    let Some(first) = tables.first() else {
        return out;
    };
    for row in &first.rows {
        let _ = write!(
            out,
            "{:<18} {:<7}",
            row.class.title(),
            row.controller.name()
        );
        for t in tables {
            match t.get(row.class, row.controller) {
                Some(s) => {
                    let _ = write!(
                        out,
                        " | {:>7.2} {:>7.2} {:>7.1} {:>6}",
                        s.average_deviation,
                        s.mean,
                        100.0 * s.within_one,
                        s.limit_cycles
                    );
                }
                None => {
                    let _ = write!(out, " | {:>31}", "-");
                }
            }
        }
        let paper = paper_figures(row.class, row.controller);
        match paper {
            Some(v) => {
                let _ = writeln!(out, " | {:>8.2} {:>8.1}", v[0], v[1]);
            }
            None => {
                let _ = writeln!(out, " | {:>8} {:>8}", "-", "-");
            }
        }
    }
    out
}
