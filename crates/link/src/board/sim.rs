//! The simulated table as a board's hardware (feature `sim`): what the QEMU board and the
//! in-memory tests stand on instead of an encoder and an amplifier.
//!
//! [`SimTable`] is the rigid wheel or the compliant drive of `twinworm-plant` behind the
//! `Hardware` trait (`twinworm_control::sim::Sim`), and serves the simulator commands:
//! another table ([`SimCommand::Rigid`], [`SimCommand::Compliant`]) and the start of one
//! protocol move ([`SimCommand::Place`]: a fresh table with the move's seed, at rest at its
//! start, its friction variation drawn, as `twinworm_control::sim::Move` places one).

use super::Simulate;
use crate::wire::{Refusal, SimCommand};
use twinworm_control::{
    hw::{ErrorKind, ErrorType, Hardware},
    sim::{Move, Sim},
};
use twinworm_plant::{Karnopp, Params, Plant, Simulator, compliant};

/// The simulated table: its kind, its parameters and the plant.
#[allow(clippy::large_enum_variant)] // one table lives in the board's static
pub enum SimTable {
    /// The rigid wheel (Karnopp friction).
    Rigid {
        /// Its parameters.
        params: Params,
        /// The plant.
        sim: Sim<Plant<Karnopp>>,
    },
    /// The compliant drive.
    Compliant {
        /// Its parameters.
        params: compliant::Params,
        /// The plant.
        sim: Sim<compliant::Plant>,
    },
}

impl SimTable {
    /// The rigid wheel with `params`, seeded, at rest at 0.
    ///
    /// # Errors
    /// The plant refuses the parameters.
    pub fn rigid(params: Params, seed: u64) -> Result<Self, twinworm_plant::ParamError> {
        Ok(Self::Rigid {
            sim: Sim::new(Plant::new(params, seed)?),
            params,
        })
    }

    /// The compliant drive with `params`, seeded, at rest at 0.
    ///
    /// # Errors
    /// The plant refuses the parameters.
    pub fn compliant(
        params: compliant::Params,
        seed: u64,
    ) -> Result<Self, twinworm_plant::ParamError> {
        Ok(Self::Compliant {
            sim: Sim::new(compliant::Plant::new(params, seed)?),
            params,
        })
    }

    fn place(&mut self, seed: u64, angle: f64) -> Result<(), Refusal<'static>> {
        let refused = |_| Refusal::Invalid {
            section: "simulator",
            field: "params",
            problem: twinworm_control::Problem::OutOfRange,
        };
        match self {
            Self::Rigid { params, sim } => {
                let mut plant = Plant::with_model_ref(params, seed).map_err(refused)?;
                Move::place_at(&mut plant, angle);
                *sim = Sim::new(plant);
            }
            Self::Compliant { params, sim } => {
                let mut plant = compliant::Plant::new(*params, seed).map_err(refused)?;
                Move::place_at(&mut plant, angle);
                *sim = Sim::new(plant);
            }
        }
        Ok(())
    }
}

impl ErrorType for SimTable {
    type Error = ErrorKind;
}

impl Hardware<f32> for SimTable {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        match self {
            Self::Rigid { sim, .. } => Hardware::<f32>::read_counts(sim),
            Self::Compliant { sim, .. } => Hardware::<f32>::read_counts(sim),
        }
    }

    fn write_torque(&mut self, torque_nm: f32) -> Result<(), ErrorKind> {
        match self {
            Self::Rigid { sim, .. } => sim.write_torque(torque_nm),
            Self::Compliant { sim, .. } => sim.write_torque(torque_nm),
        }
    }

    fn read_motor_counts(&mut self) -> Option<Result<i64, ErrorKind>> {
        match self {
            Self::Rigid { sim, .. } => Hardware::<f32>::read_motor_counts(sim),
            Self::Compliant { sim, .. } => Hardware::<f32>::read_motor_counts(sim),
        }
    }
}

impl Simulate for SimTable {
    fn simulate(&mut self, command: &SimCommand) -> Result<(), Refusal<'static>> {
        let refused = |_| Refusal::Invalid {
            section: "simulator",
            field: "params",
            problem: twinworm_control::Problem::OutOfRange,
        };
        match command {
            SimCommand::Rigid { params, seed } => {
                *self = Self::rigid(*params, *seed).map_err(refused)?;
                Ok(())
            }
            SimCommand::Compliant { params, seed } => {
                *self = Self::compliant(*params, *seed).map_err(refused)?;
                Ok(())
            }
            SimCommand::Place { seed, angle } => {
                if !angle.is_finite() {
                    return Err(Refusal::Invalid {
                        section: "simulator",
                        field: "angle",
                        problem: twinworm_control::Problem::NotFinite,
                    });
                }
                self.place(*seed, *angle)
            }
        }
    }
}

/// The wheel's angle of the table (for a board's own report; not through the link).
impl SimTable {
    /// The true wheel angle, rad.
    pub fn wheel_angle(&self) -> f64 {
        match self {
            Self::Rigid { sim, .. } => sim.plant().wheel_angle(),
            Self::Compliant { sim, .. } => sim.plant().wheel_angle(),
        }
    }
}
