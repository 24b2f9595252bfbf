//! The settings' flash: sectors 2 and 3 of the STM32F405 (16 KiB each, 0x0800_8000 up to
//! 0x0801_0000; `memory.x` keeps the image out of them) as one NOR flash of two 16 KiB pages,
//! for `twinworm_link::board::store::FlashStore` through its `Blocking` adapter.
//!
//! The HAL's own `NorFlash` (on `UnlockedFlash`) erases in 128 KiB units, the largest sector,
//! so it cannot address two 16 KiB sectors; this one erases sector by sector. Erasing or
//! programming stalls every fetch from flash, interrupts included, until it is done (a 16 KiB
//! sector takes about 0.25–0.5 s): the link half saves only while no job runs, so the stalled
//! periods are ones in which the amplifier holds zero torque.
use embedded_storage::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};
use stm32f4xx_hal::{
    flash::{self, FlashExt as _, LockedFlash},
    pac::FLASH,
};

/// The settings' first sector: its number and its offset from the start of flash.
const FIRST_SECTOR: u8 = 2;
const OFFSET: u32 = 0x8000;
/// One sector, bytes.
const SECTOR: u32 = 16 * 1024;
/// The settings' bytes: two sectors, so that a record is always whole in one of them.
pub const LEN: u32 = 2 * SECTOR;

/// What went wrong.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Error {
    /// Outside the two sectors.
    OutOfBounds,
    /// Not on a word (write) or sector (erase) boundary.
    NotAligned,
    /// The flash controller reported an error.
    Flash,
}

impl NorFlashError for Error {
    fn kind(&self) -> NorFlashErrorKind {
        match self {
            Self::OutOfBounds => NorFlashErrorKind::OutOfBounds,
            Self::NotAligned => NorFlashErrorKind::NotAligned,
            Self::Flash => NorFlashErrorKind::Other,
        }
    }
}

impl From<flash::Error> for Error {
    fn from(_: flash::Error) -> Self {
        Self::Flash
    }
}

/// Sectors 2 and 3, addressed from 0.
pub struct SettingsSectors(LockedFlash);

impl SettingsSectors {
    /// The settings' sectors of `flash` (locked between operations).
    pub fn new(flash: FLASH) -> Self {
        Self(LockedFlash::new(flash))
    }

    /// `offset..offset + len` inside the sectors, as an offset from the start of flash.
    fn at(offset: u32, len: usize) -> Result<u32, Error> {
        let end = u32::try_from(len)
            .ok()
            .and_then(|len| offset.checked_add(len))
            .ok_or(Error::OutOfBounds)?;
        if end > LEN {
            return Err(Error::OutOfBounds);
        }
        Ok(OFFSET + offset)
    }
}

impl ErrorType for SettingsSectors {
    type Error = Error;
}

impl ReadNorFlash for SettingsSectors {
    const READ_SIZE: usize = 1;

    fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Error> {
        let at = Self::at(offset, bytes.len())?;
        ReadNorFlash::read(&mut self.0, at, bytes)?;
        Ok(())
    }

    fn capacity(&self) -> usize {
        LEN as usize
    }
}

impl NorFlash for SettingsSectors {
    // Words, as the RAM-backed flash on which the store's power-cut tests run: the records
    // are laid out as they were tested.
    const WRITE_SIZE: usize = 4;
    const ERASE_SIZE: usize = SECTOR as usize;

    fn erase(&mut self, from: u32, to: u32) -> Result<(), Error> {
        if !from.is_multiple_of(SECTOR) || !to.is_multiple_of(SECTOR) || from > to {
            return Err(Error::NotAligned);
        }
        if to > LEN {
            return Err(Error::OutOfBounds);
        }
        for page in from / SECTOR..to / SECTOR {
            // At most 2 pages, so the sector number fits.
            self.0.unlocked().erase(FIRST_SECTOR + page as u8)?;
        }
        Ok(())
    }

    fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Error> {
        if !offset.is_multiple_of(4) || !bytes.len().is_multiple_of(4) {
            return Err(Error::NotAligned);
        }
        let at = Self::at(offset, bytes.len())?;
        self.0.unlocked().program(at as usize, bytes.iter())?;
        Ok(())
    }
}
