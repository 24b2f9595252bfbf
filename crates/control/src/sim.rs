//! The twin-worm simulator as [`Hardware`]: the same controller code drives it and a board.
//!
//! A write holds the torque for one control period and advances the plant by that period; the
//! next read returns the encoder at the end of it. The simulator cannot fail
//! (`Error = Infallible`); a non-finite command is applied as zero torque (the DAC's mid-scale
//! code) — the loop's supervisor never writes one.

use crate::{
    Real,
    hw::{Disturb, Disturbance, ErrorType, Hardware},
};
use core::convert::Infallible;
use twinworm_plant::{Friction, Karnopp, Plant};

/// The simulated index table, with friction model `M` (Karnopp by default).
#[derive(Debug, Clone)]
pub struct Sim<M: Friction = Karnopp> {
    plant: Plant<M>,
}

impl<M: Friction> Sim<M> {
    /// Wraps a plant.
    pub fn new(plant: Plant<M>) -> Self {
        Self { plant }
    }
    /// The plant.
    pub fn plant(&self) -> &Plant<M> {
        &self.plant
    }
    /// The plant, to move it or change its state between moves.
    pub fn plant_mut(&mut self) -> &mut Plant<M> {
        &mut self.plant
    }
    /// Gives the plant back.
    pub fn into_inner(self) -> Plant<M> {
        self.plant
    }
}

impl<M: Friction> ErrorType for Sim<M> {
    type Error = Infallible;
}

impl<F: Real, M: Friction> Hardware<F> for Sim<M> {
    #[inline]
    fn read_counts(&mut self) -> Result<i64, Infallible> {
        Ok(self.plant.counts())
    }

    #[inline]
    fn write_torque(&mut self, torque_nm: F) -> Result<(), Infallible> {
        let torque = torque_nm.to_f64();
        self.plant
            .step(if torque.is_finite() { torque } else { 0.0 });
        Ok(())
    }
}

impl<M: Friction> Disturb for Sim<M> {
    fn disturb(&mut self, disturbance: Disturbance) {
        match disturbance {
            Disturbance::FrictionScale(scale) => self.plant.scale_friction(scale),
        }
    }
}
