//! What explains the paper's numbers: Table 1 swept over the parameters it is most sensitive to.
//!
//! The paper's PDF misses by −13.3 / −17.0 counts (average deviation 9.22 / 21.2) at the
//! positions it was not tuned for, while the simulator's PDF, tuned the same way, lands within a
//! count or two. This module asks which physics could produce misses of the paper's size, and
//! whether the paper's verdicts (PDF best where it was tuned, the two-variable fuzzy PD better
//! elsewhere) hold there.
//!
//! **Axes** ([`Axis`]), each varied alone about the defaults, everything else at its default:
//!
//! - [`Axis::PoleRigid`], [`Axis::PoleCompliant`]: PDF's triple pole, 20–120 rad/s
//!   ([`PDF_POLES`]), *fixed* at the swept value (not re-tuned), on the rigid wheel and on the
//!   compliant drive;
//! - [`Axis::MeshStiffness`]: the worm–wheel mesh stiffness `k₂` of the compliant drive, N·m/rad;
//! - [`Axis::DeadBand`]: the clutch-handover dead band `2b` of the compliant drive, counts;
//! - [`Axis::DynamicRatio`]: `T_d/T_s`, the dynamic friction profiles of both worms set to the
//!   static ones times the ratio, on the compliant drive.
//!
//! On the last three PDF's pole is tuned at one friction-increase position as the paper did
//! ([`TablePlan::new`]). The non-pole axes span `±span` (default ±30 %) about the default in
//! `steps` values, clipped to the axis's sane range ([`Axis::range`]: `T_d/T_s ≤ 1` cuts the
//! top of the default ±30 % at 1.0); a value given outside the range is refused with
//! [`SweepError::OutOfRange`].
//!
//! **One point** ([`Point`]) is `(axis, value, seed)`; it runs a *reduced* Table 1
//! ([`Config`]: 4 targets × 4 repeats per class by default, against the paper's 10 × 10) of the
//! two controllers the paper compares, fuzzy-2 and PDF, and keeps their [`Stats`] per position
//! class ([`Outcome`]). Each point's controllers are designed from the point's *true* parameters
//! ([`Controllers::designed_for`]), so the sweep isolates the physics from identification
//! errors. Points run in parallel (rayon; each table runs its moves in parallel too) and every
//! number depends only on the point and the configuration, never on the thread count.
//!
//! [`summarize`] averages the seeds of each `(axis, value)` with their spread; [`render`],
//! [`to_csv`] and [`to_svg`] publish the result.
//!
//! ```no_run
//! use twinworm_lab::sweep::{self, Axis, Config};
//!
//! let config = Config::default();
//! let points = config.points(&[Axis::MeshStiffness])?;
//! let outcomes = sweep::run(&points, &config, &|| ())?;
//! print!("{}", sweep::render(&sweep::summarize(&outcomes), &config));
//! # Ok::<(), twinworm_lab::sweep::SweepError>(())
//! ```

use crate::experiment::{
    self, ControllerKind, Controllers, ExperimentError, PDF_POLES, PlantModel, Protocol, Stats,
    TablePlan, UnknownName,
    classes::PositionClass,
    table::{Comparison, PAPER},
};
use core::fmt::Write as _;
use rayon::prelude::*;
use twinworm_plant::{Params, compliant::Drive};

/// One swept parameter.
#[derive(
    Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize, serde::Deserialize,
)]
#[serde(rename_all = "kebab-case")]
pub enum Axis {
    /// PDF pole, rad/s, fixed (not tuned), on the rigid wheel.
    PoleRigid,
    /// PDF pole, rad/s, fixed (not tuned), on the compliant drive.
    PoleCompliant,
    /// Mesh stiffness `k₂` of the compliant drive, N·m/rad.
    MeshStiffness,
    /// Dead band `2b` of the compliant drive (full width), counts.
    DeadBand,
    /// `T_d/T_s` of both worms, on the compliant drive.
    DynamicRatio,
}

impl Axis {
    /// All axes, in table order.
    pub const ALL: [Self; 5] = [
        Self::PoleRigid,
        Self::PoleCompliant,
        Self::MeshStiffness,
        Self::DeadBand,
        Self::DynamicRatio,
    ];

    /// Name on the command line and in files.
    pub fn name(self) -> &'static str {
        match self {
            Self::PoleRigid => "pole-rigid",
            Self::PoleCompliant => "pole-compliant",
            Self::MeshStiffness => "mesh-stiffness",
            Self::DeadBand => "dead-band",
            Self::DynamicRatio => "dynamic-ratio",
        }
    }

    /// What the axis is, with its unit and plant, for titles.
    pub fn title(self) -> &'static str {
        match self {
            Self::PoleRigid => "PDF pole, rad/s, fixed (rigid wheel)",
            Self::PoleCompliant => "PDF pole, rad/s, fixed (compliant drive)",
            Self::MeshStiffness => "mesh stiffness k2, N*m/rad (compliant drive, PDF pole tuned)",
            Self::DeadBand => "dead band 2b, counts (compliant drive, PDF pole tuned)",
            Self::DynamicRatio => "T_d/T_s (compliant drive, PDF pole tuned)",
        }
    }

    /// A short label for plot panels.
    pub fn label(self) -> &'static str {
        match self {
            Self::PoleRigid => "PDF pole, rad/s, fixed (rigid)",
            Self::PoleCompliant => "PDF pole, rad/s, fixed (compliant)",
            Self::MeshStiffness => "k2, N*m/rad (compliant, pole tuned)",
            Self::DeadBand => "dead band 2b, counts (compliant, tuned)",
            Self::DynamicRatio => "T_d/T_s (compliant, pole tuned)",
        }
    }

    /// The default value of the swept parameter (for the pole axes: the default
    /// `pdf::Config` pole, though the default Table 1 tunes it).
    pub fn default_value(self) -> f64 {
        match self {
            Self::PoleRigid | Self::PoleCompliant => 60.0,
            Self::MeshStiffness => Drive::DEFAULT.mesh_stiffness,
            Self::DeadBand => Drive::DEFAULT.dead_band / twinworm_plant::RAD_PER_COUNT,
            Self::DynamicRatio => 0.8,
        }
    }

    /// The sane range, inclusive: the pole search range of the tuning; the documented ranges of
    /// `k₂` (0.5e6–3e6 N·m/rad) and of the dead band (0–12 counts, 0 a plain spring);
    /// `T_d/T_s` in 0.3–1 (above 1 the wheel could neither stick nor slide).
    pub fn range(self) -> (f64, f64) {
        match self {
            Self::PoleRigid | Self::PoleCompliant => (PDF_POLES[0], PDF_POLES[PDF_POLES.len() - 1]),
            Self::MeshStiffness => (0.5e6, 3e6),
            Self::DeadBand => (0.0, 12.0),
            Self::DynamicRatio => (0.3, 1.0),
        }
    }

    /// Whether PDF's pole is the swept value (else it is tuned as in the paper).
    pub fn is_pole(self) -> bool {
        matches!(self, Self::PoleRigid | Self::PoleCompliant)
    }

    /// The values swept: [`PDF_POLES`] for the pole axes; otherwise `steps` values evenly over
    /// `default·(1 ± span)`, clipped to [`Axis::range`] (duplicates after clipping dropped).
    pub fn values(self, span: f64, steps: usize) -> Vec<f64> {
        if self.is_pole() {
            return PDF_POLES.to_vec();
        }
        let (lo, hi) = self.range();
        let d = self.default_value();
        let mut out: Vec<f64> = Vec::with_capacity(steps);
        for i in 0..steps {
            let x = if steps == 1 {
                0.0
            } else {
                2.0 * i as f64 / (steps - 1) as f64 - 1.0
            };
            let v = (d * (1.0 + span * x)).clamp(lo, hi);
            if out
                .last()
                .is_none_or(|&last| (v - last).abs() > 1e-12 * v.abs().max(1.0))
            {
                out.push(v);
            }
        }
        out
    }

    /// Refuses a value outside [`Axis::range`] (or not finite).
    pub fn check(self, value: f64) -> Result<(), SweepError> {
        let (lo, hi) = self.range();
        if value.is_finite() && (lo..=hi).contains(&value) {
            Ok(())
        } else {
            Err(SweepError::OutOfRange { axis: self, value })
        }
    }
}

impl core::fmt::Display for Axis {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(self.name())
    }
}

impl core::str::FromStr for Axis {
    type Err = UnknownName;
    fn from_str(s: &str) -> Result<Self, UnknownName> {
        Self::ALL
            .into_iter()
            .find(|a| a.name() == s)
            .ok_or_else(|| UnknownName {
                what: "sweep axis",
                name: s.to_string(),
                expected: "pole-rigid, pole-compliant, mesh-stiffness, dead-band or dynamic-ratio",
            })
    }
}

/// A sweep that cannot run.
#[derive(Debug, Clone, PartialEq)]
pub enum SweepError {
    /// A value outside its axis's sane range ([`Axis::range`]).
    OutOfRange {
        /// The axis.
        axis: Axis,
        /// The value refused.
        value: f64,
    },
    /// A [`Config`] field out of range (named).
    Config(&'static str),
    /// The experiment refused its setup.
    Experiment(ExperimentError),
}

impl core::fmt::Display for SweepError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::OutOfRange { axis, value } => {
                let (lo, hi) = axis.range();
                write!(
                    f,
                    "{axis} = {value} is outside its sane range {lo}..={hi} ({})",
                    axis.title()
                )
            }
            Self::Config(field) => write!(f, "invalid sweep parameter `{field}`"),
            Self::Experiment(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SweepError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Experiment(e) => Some(e),
            _ => None,
        }
    }
}

impl From<ExperimentError> for SweepError {
    fn from(e: ExperimentError) -> Self {
        Self::Experiment(e)
    }
}

/// The sweep's size.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Config {
    /// Targets per class of each point's reduced Table 1. Default 4 (the paper: 10).
    pub targets_per_class: usize,
    /// Moves per target. Default 4 (the paper: 10).
    pub repeats: usize,
    /// First seed; a point's seed is one of `first_seed..first_seed + seeds`. Default 1.
    pub first_seed: u64,
    /// Seeds per axis value. Default 3.
    pub seeds: usize,
    /// Relative half-span of the non-pole axes. Default 0.3 (±30 %), in `(0, 0.9]`.
    pub span: f64,
    /// Values per non-pole axis. Default 5 (odd includes the default), in `1..=41`.
    pub steps: usize,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            targets_per_class: 4,
            repeats: 4,
            first_seed: 1,
            seeds: 3,
            span: 0.3,
            steps: 5,
        }
    }
}

impl Config {
    /// Checks every field; the error names the first bad one.
    pub fn validate(&self) -> Result<(), SweepError> {
        use crate::limits;
        if limits::TARGETS_PER_CLASS
            .check_usize(self.targets_per_class)
            .is_err()
        {
            return Err(SweepError::Config("targets_per_class"));
        }
        if limits::REPEATS.check_usize(self.repeats).is_err() {
            return Err(SweepError::Config("repeats"));
        }
        if limits::SWEEP_SEEDS.check_usize(self.seeds).is_err() {
            return Err(SweepError::Config("seeds"));
        }
        if !(self.span.is_finite() && self.span > 0.0 && self.span <= 0.9) {
            return Err(SweepError::Config("span"));
        }
        if limits::SWEEP_STEPS.check_usize(self.steps).is_err() {
            return Err(SweepError::Config("steps"));
        }
        Ok(())
    }

    /// Every point of `axes`: axis, then value, then seed.
    pub fn points(&self, axes: &[Axis]) -> Result<Vec<Point>, SweepError> {
        self.validate()?;
        let mut out = Vec::new();
        for &axis in axes {
            for value in axis.values(self.span, self.steps) {
                for s in 0..self.seeds as u64 {
                    out.push(Point {
                        axis,
                        value,
                        seed: self.first_seed.wrapping_add(s),
                    });
                }
            }
        }
        Ok(out)
    }

    /// The protocol of a point: the default Table 1 protocol, reduced, with the point's seed.
    pub fn protocol(&self, seed: u64, plant: PlantModel) -> Protocol {
        Protocol {
            targets_per_class: self.targets_per_class,
            repeats: self.repeats,
            seed,
            plant,
            ..Protocol::default()
        }
    }
}

/// One point of the sweep.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Point {
    /// The swept parameter.
    pub axis: Axis,
    /// Its value, in the axis's unit ([`Axis::title`]).
    pub value: f64,
    /// Seed of the reduced Table 1 (target selection, friction variation).
    pub seed: u64,
}

impl Point {
    /// The true plant of the point: rigid parameters and the simulator to run them on.
    pub fn plant(&self) -> Result<(Params, PlantModel), SweepError> {
        self.axis.check(self.value)?;
        let mut rigid = Params::default();
        let mut drive = Drive::DEFAULT;
        let model = match self.axis {
            Axis::PoleRigid => return Ok((rigid, PlantModel::Rigid)),
            Axis::PoleCompliant => PlantModel::Compliant(drive),
            Axis::MeshStiffness => {
                drive.mesh_stiffness = self.value;
                PlantModel::Compliant(drive)
            }
            Axis::DeadBand => {
                drive.dead_band = self.value * rigid.encoder.rad_per_count();
                PlantModel::Compliant(drive)
            }
            Axis::DynamicRatio => {
                let f = &mut rigid.friction;
                f.worm_a.dynamic_friction = f.worm_a.static_friction.scaled(self.value);
                f.worm_b.dynamic_friction = f.worm_b.static_friction.scaled(self.value);
                PlantModel::Compliant(drive)
            }
        };
        Ok((rigid, model))
    }
}

/// The result of one point: fuzzy-2's and PDF's statistics per class, in
/// [`PositionClass::ALL`] order (friction increase, decrease, random).
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Outcome {
    /// The point.
    pub point: Point,
    /// PDF's pole, rad/s: the swept value on the pole axes, else the tuned one.
    pub pdf_pole: f64,
    /// Fuzzy-2, per class.
    pub fuzzy2: [Stats; 3],
    /// PDF, per class.
    pub pdf: [Stats; 3],
}

impl Outcome {
    /// The statistics of `kind` (fuzzy-2 or PDF) in `class`.
    pub fn stats(&self, kind: ControllerKind, class: PositionClass) -> Option<&Stats> {
        let i = class_index(class);
        match kind {
            ControllerKind::Fuzzy2 => Some(&self.fuzzy2[i]),
            ControllerKind::Pdf => Some(&self.pdf[i]),
            _ => None,
        }
    }
}

fn class_index(class: PositionClass) -> usize {
    PositionClass::ALL
        .iter()
        .position(|&c| c == class)
        .unwrap_or(0)
}

/// Runs one point: designs the controllers from the point's true parameters, fixes or tunes
/// PDF's pole, and runs the reduced Table 1 of fuzzy-2 and PDF.
pub fn run_point(point: &Point, config: &Config) -> Result<Outcome, SweepError> {
    config.validate()?;
    let (params, model) = point.plant()?;
    let protocol = config.protocol(point.seed, model);
    // Designed as reproduce designs: from the point's parameters, the fuzzy gain bounded by
    // the sampled loop on the point's machine.
    let controllers = Controllers::default()
        .designed_for(&params)
        .bounded_for(&model.chain(&params));
    let compared = [ControllerKind::Fuzzy2, ControllerKind::Pdf];
    let plan = if point.axis.is_pole() {
        let mut controllers = controllers;
        controllers.pdf.pole = point.value;
        controllers.validate().map_err(ExperimentError::from)?;
        let specs = experiment::plan(&params, &protocol)?;
        TablePlan {
            controllers,
            jobs: compared
                .into_iter()
                .flat_map(|k| specs.iter().map(move |s| (k, *s)))
                .collect(),
        }
    } else {
        let mut plan = TablePlan::new(&params, &params, &controllers, &protocol)?;
        plan.jobs.retain(|(k, _)| compared.contains(k));
        plan
    };
    let table = experiment::run_plan(&params, &plan, &protocol, &|| ())?;
    let per_class =
        |kind| PositionClass::ALL.map(|class| table.get(class, kind).copied().unwrap_or_default());
    Ok(Outcome {
        point: *point,
        pdf_pole: table.pdf_pole,
        fuzzy2: per_class(ControllerKind::Fuzzy2),
        pdf: per_class(ControllerKind::Pdf),
    })
}

/// Runs every point in parallel, results in the order of `points`; `progress` is called once
/// per finished point (from worker threads).
pub fn run(
    points: &[Point],
    config: &Config,
    progress: &(dyn Fn() + Sync),
) -> Result<Vec<Outcome>, SweepError> {
    config.validate()?;
    for p in points {
        p.axis.check(p.value)?;
    }
    points
        .par_iter()
        .map(|p| {
            let r = run_point(p, config);
            progress();
            r
        })
        .collect()
}

/// A figure over the seeds of one axis value.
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

/// One controller in one class over the seeds of an axis value.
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

/// One axis value over its seeds.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Summary {
    /// The axis.
    pub axis: Axis,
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

/// Groups `outcomes` by `(axis, value)` in order of first appearance and averages the seeds.
pub fn summarize(outcomes: &[Outcome]) -> Vec<Summary> {
    let mut keys: Vec<(Axis, f64)> = Vec::new();
    for o in outcomes {
        let k = (o.point.axis, o.point.value);
        if !keys.contains(&k) {
            keys.push(k);
        }
    }
    keys.into_iter()
        .map(|(axis, value)| {
            let group: Vec<&Outcome> = outcomes
                .iter()
                .filter(|o| o.point.axis == axis && o.point.value == value)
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
                axis,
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

/// An axis value in its natural precision.
fn format_value(axis: Axis, v: f64) -> String {
    match axis {
        Axis::PoleRigid | Axis::PoleCompliant => format!("{v:.0}"),
        Axis::MeshStiffness => format!("{:.3}e6", v / 1e6),
        Axis::DeadBand | Axis::DynamicRatio => format!("{v:.2}"),
    }
}

/// The summaries as fixed-precision text, one block per axis, one line per value; the paper's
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
    for axis in Axis::ALL {
        let rows: Vec<&Summary> = summaries.iter().filter(|s| s.axis == axis).collect();
        if rows.is_empty() {
            continue;
        }
        let _ = writeln!(out, "\n{}", axis.title());
        let _ = writeln!(out, "{header}");
        let _ = writeln!(out, "{paper_line}");
        for s in &rows {
            let _ = write!(
                out,
                "{:>9} {:>5.0} |",
                format_value(axis, s.value),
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
            s.axis.name(),
            format_value(s.axis, s.value)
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

/// The raw outcomes as CSV, one line per point: axis, value, seed, PDF's pole, then for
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
            o.point.axis.name(),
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

/// A small SVG line plot: one panel per axis, PDF's seed-mean average in the two untuned
/// classes against the axis value (the seed range as bars), the paper's −13.3 (decrease) and
/// −17.0 (random) as dashed horizontal lines.
pub fn to_svg(summaries: &[Summary]) -> String {
    const PW: f64 = 330.0;
    const PH: f64 = 230.0;
    const COLS: usize = 3;
    const ML: f64 = 48.0;
    const MR: f64 = 12.0;
    const MT: f64 = 34.0;
    const MB: f64 = 34.0;
    let axes: Vec<Axis> = Axis::ALL
        .into_iter()
        .filter(|a| summaries.iter().any(|s| s.axis == *a))
        .collect();
    let rows = axes.len().div_ceil(COLS).max(1);
    let (w, h) = (PW * COLS as f64, PH * rows as f64 + 30.0);
    let (dec, rnd) = (1, 2);
    let paper_dec = PAPER[dec].2[1];
    let paper_rnd = PAPER[rnd].2[1];
    // One y scale for all panels, so the panels compare.
    let mut ylo = paper_rnd.min(paper_dec) - 3.0;
    let mut yhi = 3.0_f64;
    for s in summaries {
        for i in [dec, rnd] {
            ylo = ylo.min(s.pdf[i].mean.min - 1.0);
            yhi = yhi.max(s.pdf[i].mean.max + 1.0);
        }
    }
    let (ylo, yhi) = ((ylo / 5.0).floor() * 5.0, (yhi / 5.0).ceil() * 5.0);
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="10">"#
    );
    let _ = writeln!(out, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let _ = writeln!(
        out,
        r##"<text x="8" y="{:.1}" font-size="11">PDF's untuned-class average error (counts, mean over seeds, bars: seed range) — <tspan fill="#1f5fbf">friction decrease</tspan>, <tspan fill="#c0392b">random</tspan>; dashed: the paper (−13.3, −17.0)</text>"##,
        h - 10.0
    );
    let colors = ["#1f5fbf", "#c0392b"];
    for (n, &axis) in axes.iter().enumerate() {
        let (ox, oy) = ((n % COLS) as f64 * PW, (n / COLS) as f64 * PH);
        let rows: Vec<&Summary> = summaries.iter().filter(|s| s.axis == axis).collect();
        let (xlo, xhi) = rows
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), s| {
                (a.min(s.value), b.max(s.value))
            });
        let span = if xhi > xlo { xhi - xlo } else { 1.0 };
        let (x0, x1, y0, y1) = (ox + ML, ox + PW - MR, oy + MT, oy + PH - MB);
        let px = |v: f64| {
            if xhi > xlo {
                x0 + (v - xlo) / span * (x1 - x0)
            } else {
                0.5 * (x0 + x1)
            }
        };
        let py = |v: f64| y1 - (v - ylo) / (yhi - ylo) * (y1 - y0);
        let _ = writeln!(
            out,
            r#"<text x="{:.1}" y="{:.1}" font-size="11">{}</text>"#,
            ox + 8.0,
            oy + 18.0,
            axis.label()
        );
        let _ = writeln!(
            out,
            r##"<rect x="{x0:.1}" y="{y0:.1}" width="{:.1}" height="{:.1}" fill="none" stroke="#888"/>"##,
            x1 - x0,
            y1 - y0
        );
        // y ticks every 5 counts, zero line solid.
        let mut t = ylo;
        while t <= yhi + 1e-9 {
            let y = py(t);
            let stroke = if t == 0.0 { "#aaa" } else { "#eee" };
            let _ = writeln!(
                out,
                r##"<line x1="{x0:.1}" y1="{y:.1}" x2="{x1:.1}" y2="{y:.1}" stroke="{stroke}"/><text x="{:.1}" y="{:.1}" text-anchor="end">{t:.0}</text>"##,
                x0 - 4.0,
                y + 3.0
            );
            t += 5.0;
        }
        // x ticks at each value (labels at the ends and the middle only).
        for (i, s) in rows.iter().enumerate() {
            let x = px(s.value);
            let _ = writeln!(
                out,
                r##"<line x1="{x:.1}" y1="{y1:.1}" x2="{x:.1}" y2="{:.1}" stroke="#888"/>"##,
                y1 + 4.0
            );
            if i == 0 || i + 1 == rows.len() || 2 * i + 1 == rows.len() {
                let _ = writeln!(
                    out,
                    r#"<text x="{x:.1}" y="{:.1}" text-anchor="middle">{}</text>"#,
                    y1 + 15.0,
                    format_value(axis, s.value)
                );
            }
        }
        for (k, (class, target)) in [(dec, paper_dec), (rnd, paper_rnd)].into_iter().enumerate() {
            let color = colors[k];
            let y = py(target);
            let _ = writeln!(
                out,
                r#"<line x1="{x0:.1}" y1="{y:.1}" x2="{x1:.1}" y2="{y:.1}" stroke="{color}" stroke-dasharray="5,3"/>"#
            );
            let pts: Vec<String> = rows
                .iter()
                .map(|s| format!("{:.1},{:.1}", px(s.value), py(s.pdf[class].mean.mean)))
                .collect();
            let _ = writeln!(
                out,
                r#"<polyline points="{}" fill="none" stroke="{color}" stroke-width="1.5"/>"#,
                pts.join(" ")
            );
            for s in &rows {
                let (x, m) = (px(s.value), &s.pdf[class].mean);
                let _ = writeln!(
                    out,
                    r#"<line x1="{x:.1}" y1="{:.1}" x2="{x:.1}" y2="{:.1}" stroke="{color}"/><circle cx="{x:.1}" cy="{:.1}" r="2" fill="{color}"/>"#,
                    py(m.min),
                    py(m.max),
                    py(m.mean)
                );
            }
        }
    }
    out.push_str("</svg>\n");
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A tiny configuration for debug-build tests.
    fn small() -> Config {
        Config {
            targets_per_class: 2,
            repeats: 2,
            seeds: 1,
            ..Config::default()
        }
    }

    #[test]
    fn same_point_same_numbers() {
        let config = small();
        let p = Point {
            axis: Axis::DeadBand,
            value: 3.9,
            seed: 7,
        };
        let a = run_point(&p, &config).unwrap();
        let b = run_point(&p, &config).unwrap();
        assert_eq!(a, b);
        // Through the parallel driver, in order, and the same again.
        let points = [p, Point { seed: 8, ..p }, p];
        let all = run(&points, &config, &|| ()).unwrap();
        assert_eq!(all[0], a);
        assert_eq!(all[2], a);
        assert_eq!(all[1].point.seed, 8);
    }

    /// The pole axis at the pole Table 1 tunes reproduces Table 1's fuzzy2 and PDF rows of the
    /// same (reduced) plan, on both plants; and a non-pole axis at its default reproduces the
    /// default compliant Table 1 with its tuned pole.
    #[test]
    fn pole_axis_at_the_tuned_pole_is_table_1() {
        let config = small();
        for (axis, model) in [
            (Axis::PoleRigid, PlantModel::Rigid),
            (Axis::PoleCompliant, PlantModel::COMPLIANT),
        ] {
            let params = Params::default();
            let protocol = config.protocol(3, model);
            let table = experiment::run_table_with_design(
                &params,
                &params,
                &Controllers::default(),
                &protocol,
                &|| (),
            )
            .unwrap();
            let point = Point {
                axis,
                value: table.pdf_pole,
                seed: 3,
            };
            let o = run_point(&point, &config).unwrap();
            for class in PositionClass::ALL {
                for kind in [ControllerKind::Fuzzy2, ControllerKind::Pdf] {
                    assert_eq!(
                        o.stats(kind, class),
                        table.get(class, kind),
                        "{axis} {kind}"
                    );
                }
            }
            if axis == Axis::PoleCompliant {
                let k2 = Point {
                    axis: Axis::MeshStiffness,
                    value: Drive::DEFAULT.mesh_stiffness,
                    seed: 3,
                };
                let tuned = run_point(&k2, &config).unwrap();
                assert_eq!(tuned.pdf_pole, table.pdf_pole);
                assert_eq!((tuned.fuzzy2, tuned.pdf), (o.fuzzy2, o.pdf));
            }
        }
    }

    #[test]
    fn values_outside_the_sane_range_are_refused_by_name() {
        let config = small();
        for (axis, bad) in [
            (Axis::PoleRigid, 10.0),
            (Axis::PoleCompliant, 500.0),
            (Axis::MeshStiffness, 1e9),
            (Axis::DeadBand, -1.0),
            (Axis::DynamicRatio, 1.04),
            (Axis::DynamicRatio, f64::NAN),
        ] {
            let p = Point {
                axis,
                value: bad,
                seed: 1,
            };
            let err = run_point(&p, &config).unwrap_err();
            assert!(
                matches!(err, SweepError::OutOfRange { axis: a, .. } if a == axis),
                "{err}"
            );
            assert!(err.to_string().contains(axis.name()), "{err}");
            assert!(run(&[p], &config, &|| ()).is_err());
        }
        let bad = Config { seeds: 0, ..config };
        assert_eq!(bad.points(&Axis::ALL), Err(SweepError::Config("seeds")));
        let bad = Config {
            span: 2.0,
            ..config
        };
        assert_eq!(bad.validate(), Err(SweepError::Config("span")));
    }

    #[test]
    fn default_values_span_thirty_percent_and_clip_at_the_range() {
        let k2 = Axis::MeshStiffness.values(0.3, 5);
        assert_eq!(k2.len(), 5);
        assert!((k2[0] - 0.7e6).abs() < 1e-6 && (k2[4] - 1.3e6).abs() < 1e-6);
        assert_eq!(k2[2], 1e6);
        let ratio = Axis::DynamicRatio.values(0.3, 5);
        assert!((ratio[0] - 0.56).abs() < 1e-12);
        assert_eq!(*ratio.last().unwrap(), 1.0); // 1.04 clipped
        assert_eq!(Axis::PoleRigid.values(0.3, 5), PDF_POLES.to_vec());
        let config = Config::default();
        let points = config.points(&Axis::ALL).unwrap();
        assert_eq!(points.len(), (11 + 11 + 5 + 5 + 5) * 3);
        assert!(points.iter().all(|p| p.axis.check(p.value).is_ok()));
    }

    #[test]
    fn summary_averages_seeds_and_measures_the_distance_from_the_paper() {
        let mut o = Outcome {
            point: Point {
                axis: Axis::DeadBand,
                value: 3.0,
                seed: 1,
            },
            pdf_pole: 30.0,
            fuzzy2: [Stats::default(); 3],
            pdf: [Stats::default(); 3],
        };
        // The paper's table exactly, then a second seed 2 counts lower on PDF's random average.
        for (i, class) in PositionClass::ALL.into_iter().enumerate() {
            let (fm, fd) = paper(ControllerKind::Fuzzy2, class).unwrap();
            let (pm, pd) = paper(ControllerKind::Pdf, class).unwrap();
            (o.fuzzy2[i].mean, o.fuzzy2[i].average_deviation) = (fm, fd);
            (o.pdf[i].mean, o.pdf[i].average_deviation) = (pm, pd);
        }
        assert!(Verdicts::of(&o).all_hold());
        let mut o2 = o;
        o2.point.seed = 2;
        o2.pdf[2].mean -= 2.0;
        let s = &summarize(&[o, o2])[0];
        assert_eq!(s.seeds, 2);
        assert_eq!(s.pdf[2].mean.mean, -18.0);
        assert_eq!(s.pdf[2].mean.half_range(), 1.0);
        assert_eq!(s.distances()[1][2].0, -1.0);
        assert!((s.rms_distance() - (1.0f64 / 12.0).sqrt()).abs() < 1e-12);
        assert_eq!(s.pdf_in_paper_range(), (1, 2)); // −18 is outside −17..−9
        assert_eq!(s.verdicts.tables, 2);
        assert!(s.verdicts.all_hold());
        let csv = to_csv(&[o, o2]);
        assert_eq!(csv.lines().count(), 3);
        assert!(to_svg(core::slice::from_ref(s)).contains("<polyline"));
        assert!(render(core::slice::from_ref(s), &Config::default()).contains("dead band"));
    }
}
