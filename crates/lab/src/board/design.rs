//! From an identified model to a board's settings: the laboratory's design for the machine,
//! in the board's float.

use crate::{
    defaults::{DesignSource, Designed, Setup, SetupError},
    experiment::{
        ComplianceFilter, ControllerKind, Controllers, PlantModel, Protocol, monitor_model,
    },
    model::IdentifiedModel,
    stability,
};
use twinworm_control::{monitor, supervisor::Limits};
use twinworm_link::settings::{ControllerSettings, Settings};
use twinworm_plant::Params;

/// What `board configure` designs: the controllers for the identified machine, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct BoardDesign {
    /// The design (model parameters, chain, controllers with the gain bound made safe).
    pub designed: Designed,
    /// The plant the moves run on, as the laboratory models it.
    pub plant: PlantModel,
    /// The compliance filter chosen.
    pub filter: ComplianceFilter,
    /// The sampled loop's critical gain on the identified chain with the paper's law,
    /// `Kp/Kp0`.
    pub critical: Option<f64>,
    /// The same with the chosen filter (equal to `critical` without one).
    pub critical_filtered: Option<f64>,
    /// The gain bound the board enforces, `Kp_max/Kp0`.
    pub gain_limit: f64,
    /// Why this design, in a sentence.
    pub reason: String,
}

/// The compliance filter a design uses: `Some` to force one, `None` for the laboratory's
/// choice (the lag where the identified drive limits the gain).
pub type FilterChoice = Option<ComplianceFilter>;

/// The best design the laboratory knows for the machine of `model`, on top of `base`:
/// its inertia and friction set `Kp0`, `Kd` and the fuzzy error scale; its chain (the
/// identified drive, or the rigid wheel) bounds the fuzzy gain with a 6 dB margin. Where the
/// identified drive limits the gain (its safe bound below the configured one), the lag
/// compliance filter is chosen: on the default drive it takes fuzzy-2 from about a fifth to
/// all of its moves within a count (the paper's law alone stops about 2.5 counts short, held
/// by friction). `filter` forces a choice.
///
/// # Errors
/// A model that does not make a valid design.
pub fn design(
    model: &IdentifiedModel,
    base: &Params,
    controllers: &Controllers,
    filter: FilterChoice,
) -> Result<BoardDesign, SetupError> {
    let params = model
        .to_params(base)
        .map_err(|e| SetupError::Identify(crate::identify::IdentifyError::Model(e)))?;
    let plant = match model.drive {
        Some(drive) => PlantModel::Compliant(drive),
        None => PlantModel::Rigid,
    };
    let setup = |f: ComplianceFilter| Setup {
        plant: params,
        protocol: Protocol {
            plant,
            ..Protocol::default()
        },
        design: DesignSource::Given(Box::new(params), model.drive),
        compliance_filter: f,
        controllers: *controllers,
        pdf_pole: None,
    };
    let plain = setup(ComplianceFilter::None).design()?;
    let critical = stability::critical_kp_ratio(&plain.chain, &plain.controllers.fuzzy2.pd);
    let configured = controllers.fuzzy2.kp_max_ratio;
    let limited = plain.controllers.fuzzy2.kp_max_ratio < configured;
    let chosen = filter.unwrap_or(if limited && !plant.is_rigid() {
        ComplianceFilter::Lag
    } else {
        ComplianceFilter::None
    });
    let designed = if chosen == ComplianceFilter::None {
        plain
    } else {
        setup(chosen).design()?
    };
    let critical_filtered =
        stability::critical_kp_ratio(&designed.chain, &designed.controllers.fuzzy2.pd);
    let gain_limit = designed.controllers.fuzzy2.kp_max_ratio;
    let show = |x: Option<f64>| x.map_or_else(|| "?".to_string(), |v| format!("{v:.1}"));
    let reason = match (chosen, limited) {
        (ComplianceFilter::None, false) => format!(
            "the paper's law: the identified {} allows {}·Kp0 (a safe bound of {:.1}·Kp0 with a \
             6 dB margin), above the configured {configured}·Kp0",
            if plant.is_rigid() { "wheel" } else { "drive" },
            show(critical),
            gain_limit
        ),
        (ComplianceFilter::None, true) if plant.is_rigid() => format!(
            "the paper's law: the sampled loop on the identified wheel goes unstable at {}·Kp0, \
             so the fuzzy gain is bounded at {:.1}·Kp0 (a 6 dB margin) instead of the configured \
             {configured}·Kp0",
            show(critical),
            gain_limit
        ),
        (ComplianceFilter::None, true) => format!(
            "the paper's law as asked: the identified drive goes unstable at {}·Kp0, so the fuzzy \
             gain is bounded at {:.1}·Kp0 (friction then holds the table short of the target)",
            show(critical),
            gain_limit
        ),
        (f, _) => format!(
            "the {} compliance filter: the identified drive goes unstable at {}·Kp0 with the \
             paper's law, too low a gain to hold the friction within a count; with the filter \
             the limit is {}·Kp0 and the fuzzy gain is bounded at {:.1}·Kp0",
            match f {
                ComplianceFilter::Notch => "notch",
                _ => "lag",
            },
            show(critical),
            show(critical_filtered),
            gain_limit
        ),
    };
    Ok(BoardDesign {
        designed,
        plant,
        filter: chosen,
        critical,
        critical_filtered,
        gain_limit,
        reason,
    })
}

impl BoardDesign {
    /// The board's settings to run `kind` (with PDF's pole `pdf_pole` when tuned): the
    /// controller in `f32`, the gain bound, the default limits, the fault monitor on the
    /// design's bounds with the drive's compliance allowance, the encoder cross-check on a
    /// drive with a motor encoder, a 100 ms watchdog.
    pub fn settings(&self, kind: ControllerKind, pdf_pole: Option<f64>) -> Settings {
        let c = &self.designed.controllers;
        let params = &self.designed.params;
        let controller = match kind {
            ControllerKind::Pd => ControllerSettings::Pd(c.pd.cast()),
            ControllerKind::Fuzzy1 => ControllerSettings::Fuzzy1(c.fuzzy1.cast()),
            ControllerKind::Fuzzy2 => ControllerSettings::Fuzzy2(c.fuzzy2.cast()),
            ControllerKind::Pdf => {
                let mut pdf = c.pdf;
                if let Some(p) = pdf_pole {
                    pdf.pole = p;
                }
                ControllerSettings::Pdf(pdf.cast())
            }
        };
        let bounds = monitor::Bounds {
            compliance_counts: self.plant.compliance_counts(params),
            ..c.monitor.unwrap_or_else(|| monitor_model(params))
        };
        Settings {
            controller,
            // The f32 bound is the same rounding of the same value as the controllers' own.
            gain_limit: self.gain_limit as f32,
            limits: Limits::<f64>::default().cast(),
            monitor: Some(bounds.cast()),
            crosscheck: self.plant.crosscheck(params).map(|e| e.cast()),
            watchdog_ms: 100,
        }
    }
}
