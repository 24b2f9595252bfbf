//! The board: an encoder and a torque DAC behind twinworm's [`Hardware`] trait.
//!
//! This is the whole of what the controllers see of a board. [`Hardware::read_counts`]
//! samples the encoder timer (it never fails on memory-mapped registers);
//! [`Hardware::write_torque`] converts and writes the DAC, refusing non-finite commands with
//! [`ErrorKind::InvalidCommand`]. Add your board's fault inputs here: an amplifier fault pin
//! would make `write_torque` return [`ErrorKind::Actuator`], an encoder line-break detector
//! would make `read_counts` return [`ErrorKind::Encoder`]; the loop's supervisor then latches
//! the fault and commands zero torque in the same tick.

use crate::{
    dac::{DacOutput, TorqueDac},
    encoder::{Encoder, QuadratureCounter},
};
use twinworm_control::hw::{ErrorKind, ErrorType, Hardware};

/// An index table wired to a quadrature timer and a DAC.
#[derive(Debug, Clone)]
pub struct Board<C, D> {
    encoder: Encoder<C>,
    dac: TorqueDac<D>,
    last_code: Option<u16>,
}

impl<C: QuadratureCounter, D: DacOutput> Board<C, D> {
    /// Joins an encoder and a torque DAC.
    pub fn new(encoder: Encoder<C>, dac: TorqueDac<D>) -> Self {
        Self {
            encoder,
            dac,
            last_code: None,
        }
    }

    /// The DAC code of the last accepted command (`None` before the first).
    pub fn last_code(&self) -> Option<u16> {
        self.last_code
    }

    /// The encoder.
    pub fn encoder(&self) -> &Encoder<C> {
        &self.encoder
    }
}

impl<C, D> ErrorType for Board<C, D> {
    type Error = ErrorKind;
}

impl<C: QuadratureCounter, D: DacOutput> Hardware<f32> for Board<C, D> {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        Ok(self.encoder.update())
    }

    fn write_torque(&mut self, torque_nm: f32) -> Result<(), ErrorKind> {
        self.last_code = Some(self.dac.write(torque_nm)?);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::{
        dac::Scale,
        regs::{Dac, DacChannel1, Tim, TimCounter},
    };
    use twinworm_control::{Controller, fuzzy2, run::Runner, supervisor::FaultCause};

    fn board<'a>(tim: &'a Tim, dac: &'a Dac) -> Board<TimCounter<'a, 16>, DacChannel1<'a>> {
        let encoder = Encoder::new(TimCounter::<16>::init(tim));
        Board::new(
            encoder,
            TorqueDac::new(DacChannel1::init(dac), Scale::default().build().unwrap()),
        )
    }

    #[test]
    fn reads_multi_turn_counts_through_the_trait() {
        let (tim, dac) = (Tim::default(), Dac::default());
        let mut b = board(&tim, &dac);
        tim.cnt.write(0xFFFF); // one count backwards through the wrap
        assert_eq!(Hardware::<f32>::read_counts(&mut b), Ok(-1));
    }

    #[test]
    fn stop_writes_mid_scale() {
        let (tim, dac) = (Tim::default(), Dac::default());
        let mut b = board(&tim, &dac);
        Hardware::<f32>::write_torque(&mut b, 100.0).unwrap();
        assert_ne!(dac.dhr12r1.read(), 2048);
        Hardware::<f32>::stop(&mut b).unwrap();
        assert_eq!((dac.dhr12r1.read(), b.last_code()), (2048, Some(2048)));
    }

    #[test]
    fn a_nan_command_is_refused_with_its_kind() {
        let (tim, dac) = (Tim::default(), Dac::default());
        let mut b = board(&tim, &dac);
        assert_eq!(
            Hardware::<f32>::write_torque(&mut b, f32::NAN),
            Err(ErrorKind::InvalidCommand)
        );
        assert_eq!(dac.dhr12r1.read(), 2048); // still the safe code of init
    }

    #[test]
    fn the_controller_drives_the_board_and_a_runaway_stops_it() {
        let (tim, dac) = (Tim::default(), Dac::default());
        let mut b = board(&tim, &dac);
        let mut controller = fuzzy2::Config::<f32>::default().build().unwrap();
        let mut runner = Runner::default();
        controller.set_target(100);
        let tick = runner.tick(&mut b, &mut controller);
        assert_eq!((tick.counts, tick.fault), (0, None));
        assert!(dac.dhr12r1.read() > 2048);
        // The encoder jumps far away (a broken cable): the supervisor stops the table.
        tim.cnt.write(30_000);
        let _ = runner.tick(&mut b, &mut controller);
        tim.cnt.write(60_000);
        let tick = runner.tick(&mut b, &mut controller);
        assert_eq!(tick.fault, Some(FaultCause::Runaway));
        assert_eq!(dac.dhr12r1.read(), 2048);
    }
}
