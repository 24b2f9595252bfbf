//! Comparing with the paper: the seeds of each value averaged with their spread, the
//! distance of every cell from the paper's Table 1, and whether the paper's verdicts hold.

use super::{Outcome, Parameter, run::class_index};
use crate::experiment::{
    ControllerKind, Stats,
    classes::PositionClass,
    table::{Comparison, PAPER},
};

/// A figure over the seeds of one parameter value.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Spread {
    /// Mean over seeds.
    pub mean: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
}

impl Spread {
    /// Of `xs` (zeros if empty).
    pub fn of(xs: impl IntoIterator<Item = f64>) -> Self {
        let xs: Vec<f64> = xs.into_iter().collect();
        if xs.is_empty() {
            return Self::default();
        }
        Self {
            mean: xs.iter().sum::<f64>() / xs.len() as f64,
            min: xs.iter().copied().fold(f64::INFINITY, f64::min),
            max: xs.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        }
    }

    /// Half the range, `(max − min)/2`.
    pub fn half_range(&self) -> f64 {
        0.5 * (self.max - self.min)
    }
}

/// One controller in one class over the seeds of an parameter value.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Cell {
    /// "Average", counts.
    pub mean: Spread,
    /// "Avg deviation", counts.
    pub average_deviation: Spread,
    /// Share within ±1 count.
    pub within_one: Spread,
    /// Moves in which the limit-cycle rule fired.
    pub limit_cycles: Spread,
}

impl Cell {
    fn of(stats: &[&Stats]) -> Self {
        Self {
            mean: Spread::of(stats.iter().map(|s| s.mean)),
            average_deviation: Spread::of(stats.iter().map(|s| s.average_deviation)),
            within_one: Spread::of(stats.iter().map(|s| s.within_one)),
            limit_cycles: Spread::of(stats.iter().map(|s| s.limit_cycles as f64)),
        }
    }
}

/// The untuned-class range the paper's PDF lands in: average −17…−9 counts.
pub const PAPER_MEAN_RANGE: (f64, f64) = (-17.0, -9.0);
/// The untuned-class range the paper's PDF lands in: average deviation 9…21.2 counts.
pub const PAPER_DEVIATION_RANGE: (f64, f64) = (9.0, 21.2);

/// The paper's `(average, avg deviation)` of `kind` (fuzzy-2 or PDF) in `class`.
pub fn paper(kind: ControllerKind, class: PositionClass) -> Option<(f64, f64)> {
    let (_, f, p) = PAPER.iter().find(|(c, _, _)| *c == class)?;
    match kind {
        ControllerKind::Fuzzy2 => Some((f[1], f[0])),
        ControllerKind::Pdf => Some((p[1], p[0])),
        _ => None,
    }
}

/// The paper's verdicts on one table: how many of the comparisons they rest on hold.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Verdicts {
    /// Tables compared (seeds).
    pub tables: usize,
    /// Friction increase (where PDF was tuned): comparisons PDF wins, on |average| and on
    /// average deviation, out of `2·tables`.
    pub pdf_best_where_tuned: usize,
    /// Friction decrease and random: comparisons fuzzy-2 wins, |average| and average
    /// deviation in each class, out of `4·tables`.
    pub fuzzy_better_elsewhere: usize,
}

impl Verdicts {
    /// Of one table.
    pub fn of(outcome: &Outcome) -> Self {
        let mut v = Self {
            tables: 1,
            ..Self::default()
        };
        for (i, class) in PositionClass::ALL.into_iter().enumerate() {
            let (f, p) = (&outcome.fuzzy2[i], &outcome.pdf[i]);
            let acc = Comparison::of(f.mean.abs(), p.mean.abs());
            let rep = Comparison::of(f.average_deviation, p.average_deviation);
            if class == PositionClass::FrictionIncrease {
                v.pdf_best_where_tuned += usize::from(acc == Comparison::Worse);
                v.pdf_best_where_tuned += usize::from(rep == Comparison::Worse);
            } else {
                v.fuzzy_better_elsewhere += usize::from(acc == Comparison::Better);
                v.fuzzy_better_elsewhere += usize::from(rep == Comparison::Better);
            }
        }
        v
    }

    /// Whether every comparison holds, as in the paper.
    pub fn all_hold(&self) -> bool {
        self.pdf_best_where_tuned == 2 * self.tables
            && self.fuzzy_better_elsewhere == 4 * self.tables
    }
}

/// One parameter value over its seeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// The parameter.
    pub parameter: Parameter,
    /// The value.
    pub value: f64,
    /// Seeds averaged.
    pub seeds: usize,
    /// PDF's pole over the seeds, rad/s.
    pub pdf_pole: Spread,
    /// Fuzzy-2 per class ([`PositionClass::ALL`] order).
    pub fuzzy2: [Cell; 3],
    /// PDF per class.
    pub pdf: [Cell; 3],
    /// The paper's verdicts, summed over the seeds' tables.
    pub verdicts: Verdicts,
}

impl Summary {
    /// The cell of `kind` (fuzzy-2 or PDF) in `class`.
    pub fn cell(&self, kind: ControllerKind, class: PositionClass) -> Option<&Cell> {
        let i = class_index(class);
        match kind {
            ControllerKind::Fuzzy2 => Some(&self.fuzzy2[i]),
            ControllerKind::Pdf => Some(&self.pdf[i]),
            _ => None,
        }
    }

    /// Seed-mean minus the paper, cell by cell: `[fuzzy2 | pdf][class] = (Δaverage, Δavg dev)`.
    pub fn distances(&self) -> [[(f64, f64); 3]; 2] {
        [ControllerKind::Fuzzy2, ControllerKind::Pdf].map(|kind| {
            PositionClass::ALL.map(|class| match (self.cell(kind, class), paper(kind, class)) {
                (Some(c), Some((pm, pd))) => (c.mean.mean - pm, c.average_deviation.mean - pd),
                _ => (f64::NAN, f64::NAN),
            })
        })
    }

    /// Root mean square of the twelve [`Summary::distances`], counts.
    pub fn rms_distance(&self) -> f64 {
        let d = self.distances();
        let sq: f64 = d.iter().flatten().map(|&(a, b)| a * a + b * b).sum::<f64>();
        (sq / 12.0).sqrt()
    }

    /// In how many untuned classes (0–2) PDF's seed-mean average and average deviation fall in
    /// the paper's ranges ([`PAPER_MEAN_RANGE`], [`PAPER_DEVIATION_RANGE`]).
    pub fn pdf_in_paper_range(&self) -> (usize, usize) {
        let untuned = [PositionClass::FrictionDecrease, PositionClass::Random];
        let inside = |x: f64, (lo, hi): (f64, f64)| (lo..=hi).contains(&x);
        let mut n = (0, 0);
        for class in untuned {
            let c = &self.pdf[class_index(class)];
            n.0 += usize::from(inside(c.mean.mean, PAPER_MEAN_RANGE));
            n.1 += usize::from(inside(c.average_deviation.mean, PAPER_DEVIATION_RANGE));
        }
        n
    }
}

/// Groups `outcomes` by `(parameter, value)` in order of first appearance and averages the seeds.
pub fn summarize(outcomes: &[Outcome]) -> Vec<Summary> {
    let mut keys: Vec<(Parameter, f64)> = Vec::new();
    for o in outcomes {
        let k = (o.point.parameter, o.point.value);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(parameter, value)| {
            let group: Vec<&Outcome> = outcomes
                .iter()
                .filter(|o| o.point.parameter == parameter && o.point.value == value)
                .collect();
            let cells = |pick: fn(&Outcome) -> &[Stats; 3]| {
                [0, 1, 2].map(|i| Cell::of(&group.iter().map(|o| &pick(o)[i]).collect::<Vec<_>>()))
            };
            let mut verdicts = Verdicts::default();
            for o in &group {
                let v = Verdicts::of(o);
                verdicts.tables += v.tables;
                verdicts.pdf_best_where_tuned += v.pdf_best_where_tuned;
                verdicts.fuzzy_better_elsewhere += v.fuzzy_better_elsewhere;
            }
            Summary {
                parameter,
                value,
                seeds: group.len(),
                pdf_pole: Spread::of(group.iter().map(|o| o.pdf_pole)),
                fuzzy2: cells(|o| &o.fuzzy2),
                pdf: cells(|o| &o.pdf),
                verdicts,
            }
        })
        .collect()
}
