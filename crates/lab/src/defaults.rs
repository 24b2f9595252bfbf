//! The one default Table 1 run: the plant, protocol, controllers and design that
//! `twinworm reproduce` and `pytwinworm.run_table` both start from, and the one design rule
//! both apply, so that the same arguments give the same table from either door.
//!
//! A [`Setup`] says what to run; [`Setup::design`] turns it into the controllers every move
//! runs with ([`Designed`]), the way the paper designed "by using system parameters obtained
//! from identification":
//!
//! 1. the design model `P̂` ([`DesignSource`]): by default identified on the simulated plant
//!    through the `Hardware` trait (`identify::run_on_sim`, or `run_on_compliant_sim` on the
//!    compliant drive), else the simulator's true parameters or a given model;
//! 2. the controllers designed for it ([`Controllers::designed_for`]: `Kp0 = Ĵ·ωn²`, `Kd`,
//!    the fuzzy error scale from `P̂`'s friction);
//! 3. the sampled-loop chain of the protocol's plant with `P̂`'s inertia: on the compliant
//!    drive with an identified design, the drive is identified too
//!    (`compliance::identify_drive_on_sim`), otherwise the chain of [`PlantModel::chain`];
//! 4. the optional torque filter against the chain's first mode
//!    ([`Controllers::with_compliance_filter`]), then the fuzzy gain bound `Kp_max` made safe
//!    on the chain ([`Controllers::bounded_for`]).
//!
//! [`Setup::plan`] then tunes PDF's pole at the first friction-increase target of `P̂` and
//! lays out every move ([`TablePlan`]).

use crate::experiment::{
    self, ComplianceFilter, ControllerKind, Controllers, ExperimentError, PlantModel, Protocol,
    Table, TablePlan, run_plan,
};
use crate::identify::{self, IdentifyError, compliance};
use crate::stability::ChainModel;
use twinworm_plant::{Params, compliant};

/// The plants `twinworm reproduce` runs when not told otherwise (`--plant both`): the rigid
/// wheel, then the compliant drive with its documented defaults.
pub const DEFAULT_PLANTS: [PlantModel; 2] = [PlantModel::Rigid, PlantModel::COMPLIANT];

/// What the controllers are designed from.
#[derive(Debug, Clone, PartialEq, Default)]
pub enum DesignSource {
    /// A model identified on the simulated plant first, with the protocol's seed: the
    /// paper's procedure and the default.
    #[default]
    Identified,
    /// The simulator's true parameters (`reproduce --true-model`).
    TrueModel,
    /// These design parameters (a model file's, `IdentifiedModel::to_params`) and, for the
    /// compliant drive, this design drive (a model file's `[drive]`, the identified fields on
    /// the drive's defaults); without one the chain uses the protocol's drive.
    Given(Box<Params>, Option<compliant::Drive>),
    /// No design: the controllers run exactly as configured, positions and tuning from the
    /// true plant (`experiment::run_table`).
    AsGiven,
}

impl DesignSource {
    /// Name in tables and on the command line: `identified`, `true` or `given`.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Identified => "identified",
            Self::TrueModel => "true",
            Self::Given(..) => "given",
            Self::AsGiven => "as-given",
        }
    }
}

/// One Table 1 run to set up: the true plant, the protocol (its `plant` field picks the rigid
/// wheel or the compliant drive), the design source, the compliance filter and the
/// controllers before design. [`Setup::default`] is `reproduce`'s run on the rigid wheel.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// The simulator's true parameters. Default [`Params::DEFAULT`].
    pub plant: Params,
    /// The protocol. Default [`Protocol::default`] (K = M = 10, seed 1, Karnopp, rigid).
    pub protocol: Protocol,
    /// Where the design comes from. Default [`DesignSource::Identified`].
    pub design: DesignSource,
    /// Torque filter of the PD family against the drive's compliance. Default none.
    pub compliance_filter: ComplianceFilter,
    /// The configurations before design. Default [`Controllers::default`].
    pub controllers: Controllers,
    /// PDF's pole, rad/s: `None` (default) tuned at the first friction-increase target as
    /// the paper did ([`experiment::tune_pdf_with_design`]); `Some(p)` fixed at `p`.
    ///
    /// [`experiment::tune_pdf_with_design`]: crate::experiment::tune_pdf_with_design
    pub pdf_pole: Option<f64>,
}

impl Default for Setup {
    fn default() -> Self {
        Self {
            plant: Params::DEFAULT,
            protocol: Protocol::default(),
            design: DesignSource::Identified,
            compliance_filter: ComplianceFilter::None,
            controllers: Controllers::default(),
            pdf_pole: None,
        }
    }
}

/// How the design model was obtained (for a report line; no effect on the run).
#[derive(Debug, Clone, PartialEq)]
pub enum DesignNote {
    /// The simulator's true parameters.
    TrueModel,
    /// Given parameters.
    Given,
    /// No design (the controllers as configured).
    AsGiven,
    /// Identified on the simulator: the identified inertia `Ĵ` (kg·m²) and, on the
    /// compliant drive, the identified first two drive modes beside the true ones (rad/s).
    Identified {
        /// `Ĵ`, kg·m².
        inertia: f64,
        /// `(identified (ω₁, ω₂), true modes)`, rad/s, on the compliant drive only.
        modes: Option<((f64, f64), Vec<f64>)>,
    },
}

/// The result of the design: what every move runs with.
#[derive(Debug, Clone, PartialEq)]
pub struct Designed {
    /// The design model `P̂` (positions, tuning target and controller design come from it).
    pub params: Params,
    /// The sampled-loop chain the gain bound was made safe on.
    pub chain: ChainModel,
    /// The controllers designed, filtered and bounded (PDF's pole not yet tuned).
    pub controllers: Controllers,
    /// How `P̂` was obtained.
    pub note: DesignNote,
}

/// Why a setup could not be designed or run.
#[derive(Debug)]
pub enum SetupError {
    /// The protocol, plant or controllers are invalid.
    Experiment(ExperimentError),
    /// Identifying the design model failed, or the given model is unusable.
    Identify(IdentifyError),
}

impl core::fmt::Display for SetupError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Self::Experiment(e) => write!(f, "{e}"),
            Self::Identify(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for SetupError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            Self::Experiment(e) => Some(e),
            Self::Identify(e) => Some(e),
        }
    }
}

impl From<ExperimentError> for SetupError {
    fn from(e: ExperimentError) -> Self {
        Self::Experiment(e)
    }
}

impl From<IdentifyError> for SetupError {
    fn from(e: IdentifyError) -> Self {
        Self::Identify(e)
    }
}

impl Setup {
    /// This setup on another simulator (rigid or compliant), everything else kept.
    pub fn on(mut self, plant: PlantModel) -> Self {
        self.protocol.plant = plant;
        self
    }

    /// Designs the controllers (steps 1–4 of the module documentation).
    pub fn design(&self) -> Result<Designed, SetupError> {
        self.protocol.validate()?;
        self.plant.validate().map_err(ExperimentError::from)?;
        let plant = &self.plant;
        let model = self.protocol.plant;
        let (params, chain, note) = match &self.design {
            DesignSource::TrueModel => (*plant, model.chain(plant), DesignNote::TrueModel),
            DesignSource::Given(p, drive) => {
                let chain = match (model, drive) {
                    (PlantModel::Compliant(_), Some(drive)) => {
                        ChainModel::compliant(&compliant::Params {
                            rigid: **p,
                            drive: *drive,
                        })
                    }
                    _ => model.chain(p),
                };
                (**p, chain, DesignNote::Given)
            }
            DesignSource::AsGiven => (*plant, model.chain(plant), DesignNote::AsGiven),
            DesignSource::Identified => identified(plant, model, self.protocol.seed)?,
        };
        if note == DesignNote::AsGiven {
            return Ok(Designed {
                params,
                chain,
                controllers: self.controllers,
                note,
            });
        }
        let controllers = self
            .controllers
            .designed_for(&params)
            .with_compliance_filter(&chain, self.compliance_filter)
            .bounded_for(&chain);
        Ok(Designed {
            params,
            chain,
            controllers,
            note,
        })
    }

    /// Tunes (or fixes, [`Setup::pdf_pole`]) PDF's pole and lays out every move of
    /// `designed` on this setup's plant.
    pub fn plan(&self, designed: &Designed) -> Result<TablePlan, SetupError> {
        let Some(pole) = self.pdf_pole else {
            return Ok(TablePlan::new(
                &self.plant,
                &designed.params,
                &designed.controllers,
                &self.protocol,
            )?);
        };
        let mut controllers = designed.controllers;
        controllers.pdf.pole = pole;
        controllers.validate().map_err(ExperimentError::from)?;
        let specs = experiment::plan(&designed.params, &self.protocol)?;
        let jobs = ControllerKind::ALL
            .into_iter()
            .flat_map(|k| specs.iter().map(move |s| (k, *s)))
            .collect();
        Ok(TablePlan { controllers, jobs })
    }

    /// Designs, plans and runs the whole table in parallel (`progress` once per move, from
    /// worker threads).
    pub fn run(&self, progress: &(dyn Fn() + Sync)) -> Result<(Designed, Table), SetupError> {
        let designed = self.design()?;
        let plan = self.plan(&designed)?;
        let table = run_plan(&self.plant, &plan, &self.protocol, progress)?;
        Ok((designed, table))
    }
}

/// An identified design: the model's parameters, the sampled-loop chain, the note.
type Identified = (Params, ChainModel, DesignNote);

/// Identified designs already computed, by `(plant, simulator, seed)` in JSON: identification
/// is a pure function of them, and a design sweep asks for the same one once per design.
static IDENTIFIED: std::sync::Mutex<Vec<(String, Identified)>> = std::sync::Mutex::new(Vec::new());

/// At most this many identified designs are remembered (the oldest is dropped).
const REMEMBERED: usize = 32;

/// [`identify_design`], remembered ([`IDENTIFIED`]); the result is the same either way.
fn identified(plant: &Params, model: PlantModel, seed: u64) -> Result<Identified, SetupError> {
    let key = serde_json::to_string(&(plant, model, seed)).ok();
    let known = |key: &str| -> Option<Identified> {
        let cache = IDENTIFIED.lock().ok()?;
        cache.iter().find(|(k, _)| k == key).map(|(_, v)| v.clone())
    };
    if let Some(hit) = key.as_deref().and_then(known) {
        return Ok(hit);
    }
    let found = identify_design(plant, model, seed)?;
    if let (Some(key), Ok(mut cache)) = (key, IDENTIFIED.lock()) {
        if cache.len() >= REMEMBERED {
            cache.remove(0);
        }
        cache.push((key, found.clone()));
    }
    Ok(found)
}

/// Steps 1 and 3 with an identified design: the model identified on the simulated plant
/// through the `Hardware` trait, and the chain (on the compliant drive, with its drive
/// identified too).
fn identify_design(plant: &Params, model: PlantModel, seed: u64) -> Result<Identified, SetupError> {
    let id = match model {
        PlantModel::Rigid => {
            identify::run_on_sim(plant, seed, &identify::Config::for_plant(plant), None)?
        }
        PlantModel::Compliant(drive) => {
            let truth = compliant::Params {
                rigid: *plant,
                drive,
            };
            // With the drive's motor encoder (if it has one) the identification also fits
            // the drive; without it, the wheel encoder determines only `J` and the modes.
            let config = identify::Config::for_compliant(&truth);
            let mut id = identify::run_on_compliant_sim(&truth, seed, &config, None)?;
            if id.drive.is_none() {
                id.drive = Some(compliance::identify_drive_on_sim(&truth, seed, &config)?);
            }
            id
        }
    };
    let params = id.model.to_params(plant).map_err(IdentifyError::Model)?;
    let inertia = id.model.inertia;
    Ok(match (model, id.drive) {
        (PlantModel::Compliant(drive), Some(estimate)) => {
            let truth = compliant::Params {
                rigid: *plant,
                drive,
            };
            (
                params,
                ChainModel::compliant(&estimate.design_model(&params, &drive)),
                DesignNote::Identified {
                    inertia,
                    modes: Some((estimate.modes, ChainModel::compliant(&truth).modes())),
                },
            )
        }
        _ => (
            params,
            model.chain(&params),
            DesignNote::Identified {
                inertia,
                modes: None,
            },
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Setup {
        Setup {
            protocol: Protocol {
                targets_per_class: 1,
                repeats: 1,
                ..Protocol::default()
            },
            ..Setup::default()
        }
    }

    #[test]
    fn the_true_model_design_is_the_lab_design_rule_on_the_true_parameters() {
        let setup = Setup {
            design: DesignSource::TrueModel,
            ..small()
        };
        let designed = setup.design().unwrap();
        let by_hand = Controllers::default()
            .designed_for(&Params::DEFAULT)
            .bounded_for(&PlantModel::Rigid.chain(&Params::DEFAULT));
        assert_eq!(designed.controllers, by_hand);
        assert_eq!(designed.params, Params::DEFAULT);
    }

    #[test]
    fn the_default_design_is_identified_and_close_to_the_truth() {
        let designed = small().design().unwrap();
        let DesignNote::Identified { inertia, modes } = designed.note else {
            panic!("expected an identified design, got {:?}", designed.note)
        };
        assert!(modes.is_none());
        let truth = Params::DEFAULT.inertia;
        assert!(
            (inertia / truth - 1.0).abs() < 0.05,
            "Ĵ = {inertia}, J = {truth}"
        );
        assert_eq!(designed.controllers.pd.inertia, inertia);
    }

    #[test]
    fn a_fixed_pdf_pole_plans_the_same_moves_without_tuning() {
        let setup = Setup {
            design: DesignSource::AsGiven,
            ..small()
        };
        let designed = setup.design().unwrap();
        let tuned = setup.plan(&designed).unwrap();
        let fixed = Setup {
            pdf_pole: Some(37.5),
            ..setup.clone()
        }
        .plan(&designed)
        .unwrap();
        assert_eq!(fixed.jobs, tuned.jobs);
        assert_eq!(fixed.controllers.pdf.pole, 37.5);
        assert_eq!(
            Controllers {
                pdf: tuned.controllers.pdf,
                ..fixed.controllers
            },
            tuned.controllers
        );
        // Pinning the tuned pole reproduces the tuned plan exactly.
        let pinned = Setup {
            pdf_pole: Some(tuned.controllers.pdf.pole),
            ..setup
        }
        .plan(&designed)
        .unwrap();
        assert_eq!(pinned, tuned);
    }

    #[test]
    fn a_remembered_identification_is_the_identification() {
        for model in DEFAULT_PLANTS {
            let setup = small().on(model);
            let first = setup.design().unwrap();
            let again = setup.design().unwrap();
            let fresh = identify_design(&setup.plant, model, setup.protocol.seed).unwrap();
            assert_eq!((first.params, first.chain, first.note.clone()), fresh);
            assert_eq!(again, first);
        }
        // Another plant is another identification.
        let mut other = small();
        other.plant.inertia = 1.8;
        let heavier = other.design().unwrap();
        let fresh = identify_design(&other.plant, PlantModel::Rigid, 1).unwrap();
        assert_eq!(heavier.params, fresh.0);
        assert!((heavier.params.inertia / 1.8 - 1.0).abs() < 0.05);
    }

    #[test]
    fn an_invalid_protocol_is_an_error_not_a_panic() {
        let mut setup = small();
        setup.protocol.repeats = 0;
        assert!(matches!(
            setup.design(),
            Err(SetupError::Experiment(ExperimentError::Limit(ref e))) if e.name == "repeats"
        ));
    }
}
