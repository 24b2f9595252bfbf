//! MCAP records of the laboratory's runs: the configuration message of a log and a whole
//! Table 1 written move by move.
//!
//! The channels, the writer and the reader are `twinworm-mcap`'s; this module knows what an
//! experiment is and what its configuration holds.

mod config;
mod table;

pub use config::{RunConfig, controllers_json, params_json};
pub use table::{TableLogError, log_table, log_table_until};

use crate::experiment::{ControllerKind, MoveSpec, PlantModel};
use twinworm_mcap::MoveLabel;

/// The label of a Table 1 move in a log: controller, class, target index, repeat, seed, and
/// the simulator when it is not the rigid wheel.
pub fn move_label(kind: ControllerKind, spec: &MoveSpec, plant: &PlantModel) -> MoveLabel {
    MoveLabel {
        controller: kind.name().to_string(),
        class: Some(spec.class.name().to_string()),
        target_index: u32::try_from(spec.target_index).ok(),
        repeat: u32::try_from(spec.repeat).ok(),
        seed: Some(spec.seed),
        plant: (!plant.is_rigid()).then(|| plant.name().to_string()),
    }
}
