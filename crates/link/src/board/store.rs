//! The settings in flash: one versioned record with a CRC, kept by `sequential-storage`'s
//! map, so a power cut at any point of a write leaves the old record or the new one.
//!
//! The record is `magic ‖ version ‖ postcard(Settings) ‖ CRC-32` (little-endian), stored as
//! the value of key 0 of a [`sequential_storage::map::MapStorage`] over at least two erase
//! pages of NOR flash. The map only appends (a new record is written after the old one, the
//! old one stays valid until the new one is complete, its item header and data each carry a
//! CRC), so a cut mid-write leaves the old record readable; a page is erased only once its
//! records are stale. On load a record with the wrong magic, version or CRC, or settings that
//! do not validate, is ignored and the firmware's defaults apply.
//!
//! [`RamFlash`] is NOR flash in RAM (the QEMU board's, and the tests', which cut its power
//! after any number of bytes); [`Blocking`] adapts a blocking `embedded-storage` flash (a
//! HAL's) to the asynchronous traits the map uses, and [`block_on`] runs its futures, which
//! never wait on such flash.

use crate::{frame::checksum, settings::Settings};
use core::{
    future::Future,
    ops::Range,
    pin::pin,
    task::{Context, Poll, Waker},
};
use embedded_storage_async::nor_flash::{
    ErrorType, NorFlash, NorFlashError, NorFlashErrorKind, ReadNorFlash,
};
use sequential_storage::{
    cache::{Cache, Uncached},
    map::{MapConfig, MapStorage},
};

/// The map's cache: none (a board saves rarely; each save reads the two pages).
type NoCache = Cache<Uncached, Uncached, Uncached, u8>;

/// The record's first four bytes.
pub const MAGIC: u32 = u32::from_le_bytes(*b"TWST");

/// The record's layout version: raised when [`Settings`] changes.
pub const RECORD_VERSION: u16 = crate::wire::PROTOCOL_VERSION;

/// Most bytes of a record.
pub const MAX_RECORD: usize = 1024;

/// Why the settings could not be stored or loaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StoreError {
    /// The flash reported an error (or lost power).
    Flash,
    /// The settings do not fit a record.
    TooLarge,
}

impl core::fmt::Display for StoreError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.write_str(match self {
            Self::Flash => "the flash failed",
            Self::TooLarge => "the settings do not fit a record",
        })
    }
}

/// Where a board keeps its settings.
pub trait SettingsStore {
    /// The saved settings, if a valid record is stored.
    ///
    /// # Errors
    /// The flash failed.
    fn load(&mut self) -> Result<Option<Settings>, StoreError>;

    /// Replaces the saved settings.
    ///
    /// # Errors
    /// The flash failed (the old record is still there), or the record is too large.
    fn save(&mut self, settings: &Settings) -> Result<(), StoreError>;
}

/// `settings` as a record into `buf`; returns its length.
///
/// # Errors
/// [`StoreError::TooLarge`] when `buf` is too small.
pub fn encode_record(settings: &Settings, buf: &mut [u8]) -> Result<usize, StoreError> {
    let (head, rest) = buf.split_at_mut_checked(6).ok_or(StoreError::TooLarge)?;
    head.get_mut(..4)
        .ok_or(StoreError::TooLarge)?
        .copy_from_slice(&MAGIC.to_le_bytes());
    head.get_mut(4..6)
        .ok_or(StoreError::TooLarge)?
        .copy_from_slice(&RECORD_VERSION.to_le_bytes());
    let body = postcard::to_slice(settings, rest)
        .map_err(|_| StoreError::TooLarge)?
        .len();
    let n = 6 + body;
    let crc = checksum(buf.get(..n).ok_or(StoreError::TooLarge)?);
    buf.get_mut(n..n + 4)
        .ok_or(StoreError::TooLarge)?
        .copy_from_slice(&crc.to_le_bytes());
    Ok(n + 4)
}

/// The settings of a record, if it is intact, of this version, and valid.
pub fn decode_record(record: &[u8]) -> Option<Settings> {
    let n = record.len().checked_sub(4)?;
    let (body, crc) = record.split_at(n);
    let mut sent = [0u8; 4];
    sent.copy_from_slice(crc);
    if checksum(body) != u32::from_le_bytes(sent) {
        return None;
    }
    let magic = u32::from_le_bytes(body.get(..4)?.try_into().ok()?);
    let version = u16::from_le_bytes(body.get(4..6)?.try_into().ok()?);
    if magic != MAGIC || version != RECORD_VERSION {
        return None;
    }
    let settings: Settings = postcard::from_bytes(body.get(6..)?).ok()?;
    settings.validate().ok()?;
    Some(settings)
}

/// Polls `future` until it is ready. For futures that never wait on anything outside
/// themselves (flash reached through [`Blocking`] or [`RamFlash`]): each poll makes progress.
pub fn block_on<F: Future>(future: F) -> F::Output {
    let mut future = pin!(future);
    let mut cx = Context::from_waker(Waker::noop());
    loop {
        if let Poll::Ready(v) = future.as_mut().poll(&mut cx) {
            return v;
        }
    }
}

/// The settings record in NOR flash `S`, over `range` (at least two erase pages, on page
/// boundaries).
pub struct FlashStore<S: NorFlash> {
    map: MapStorage<u8, S, NoCache>,
    buf: [u8; MAX_RECORD + 32],
}

/// The key of the settings record.
const KEY: u8 = 0;

impl<S: NorFlash> FlashStore<S> {
    /// A store over `flash` in `range`, or `None` if `range` is not at least two whole pages.
    pub fn new(flash: S, range: Range<u32>) -> Option<Self> {
        let config = MapConfig::try_new(range).ok()?;
        Some(Self {
            map: MapStorage::new(flash, config, Cache::new_uncached()),
            buf: [0; MAX_RECORD + 32],
        })
    }

    /// The flash back (to inspect it, or to cut its power in a test).
    pub fn into_flash(self) -> S {
        self.map.destroy().0
    }
}

impl<S: NorFlash> SettingsStore for FlashStore<S> {
    fn load(&mut self) -> Result<Option<Settings>, StoreError> {
        let record = block_on(self.map.fetch_item::<&[u8]>(&mut self.buf, &KEY))
            .map_err(|_| StoreError::Flash)?;
        Ok(record.and_then(decode_record))
    }

    fn save(&mut self, settings: &Settings) -> Result<(), StoreError> {
        let mut record = [0u8; MAX_RECORD];
        let n = encode_record(settings, &mut record)?;
        let value: &[u8] = record.get(..n).ok_or(StoreError::TooLarge)?;
        block_on(self.map.store_item(&mut self.buf, &KEY, &value)).map_err(|_| StoreError::Flash)
    }
}

/// A blocking `embedded-storage` NOR flash (a HAL's driver) behind the asynchronous traits.
pub struct Blocking<T>(pub T);

impl<T: embedded_storage::nor_flash::ErrorType> ErrorType for Blocking<T> {
    type Error = T::Error;
}

impl<T: embedded_storage::nor_flash::ReadNorFlash> ReadNorFlash for Blocking<T> {
    const READ_SIZE: usize = T::READ_SIZE;

    async fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Self::Error> {
        self.0.read(offset, bytes)
    }

    fn capacity(&self) -> usize {
        self.0.capacity()
    }
}

impl<T: embedded_storage::nor_flash::NorFlash> NorFlash for Blocking<T> {
    const WRITE_SIZE: usize = T::WRITE_SIZE;
    const ERASE_SIZE: usize = T::ERASE_SIZE;

    async fn erase(&mut self, from: u32, to: u32) -> Result<(), Self::Error> {
        self.0.erase(from, to)
    }

    async fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Self::Error> {
        self.0.write(offset, bytes)
    }
}

/// What went wrong with [`RamFlash`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RamFlashError {
    /// Outside the flash.
    OutOfBounds,
    /// Not on a word (write) or page (erase) boundary.
    NotAligned,
    /// Its power was cut.
    PowerCut,
}

impl NorFlashError for RamFlashError {
    fn kind(&self) -> NorFlashErrorKind {
        match self {
            Self::OutOfBounds => NorFlashErrorKind::OutOfBounds,
            Self::NotAligned => NorFlashErrorKind::NotAligned,
            Self::PowerCut => NorFlashErrorKind::Other,
        }
    }
}

/// NOR flash in RAM: `PAGES` erase pages of `PAGE` bytes, erased to `0xFF`, written in 4-byte
/// words that can only clear bits. [`RamFlash::cut_after`] cuts its power after a number of
/// bytes programmed or erased: the operation in progress stops there (a word half written, a
/// page half erased) and every later one fails.
#[derive(Debug, Clone)]
pub struct RamFlash<const PAGE: usize, const PAGES: usize> {
    pages: [[u8; PAGE]; PAGES],
    budget: Option<usize>,
}

impl<const PAGE: usize, const PAGES: usize> Default for RamFlash<PAGE, PAGES> {
    fn default() -> Self {
        Self::new()
    }
}

impl<const PAGE: usize, const PAGES: usize> RamFlash<PAGE, PAGES> {
    /// Erased flash.
    pub const fn new() -> Self {
        Self {
            pages: [[0xFF; PAGE]; PAGES],
            budget: None,
        }
    }

    /// Cuts the power after `bytes` more bytes are programmed or erased.
    pub fn cut_after(&mut self, bytes: usize) {
        self.budget = Some(bytes);
    }

    /// The power back on (the contents as the cut left them).
    pub fn restore(&mut self) {
        self.budget = None;
    }

    /// Bytes programmed or erased until the cut, if one is set.
    pub const fn budget(&self) -> Option<usize> {
        self.budget
    }

    /// Spends one byte of the budget; `false` once the power is gone.
    fn spend(&mut self) -> bool {
        match &mut self.budget {
            None => true,
            Some(0) => false,
            Some(n) => {
                *n -= 1;
                true
            }
        }
    }

    fn byte(&mut self, at: usize) -> Option<&mut u8> {
        self.pages.get_mut(at / PAGE)?.get_mut(at % PAGE)
    }
}

impl<const PAGE: usize, const PAGES: usize> ErrorType for RamFlash<PAGE, PAGES> {
    type Error = RamFlashError;
}

impl<const PAGE: usize, const PAGES: usize> ReadNorFlash for RamFlash<PAGE, PAGES> {
    const READ_SIZE: usize = 1;

    async fn read(&mut self, offset: u32, bytes: &mut [u8]) -> Result<(), Self::Error> {
        if self.budget == Some(0) {
            return Err(RamFlashError::PowerCut);
        }
        for (i, slot) in bytes.iter_mut().enumerate() {
            *slot = *self
                .byte(offset as usize + i)
                .ok_or(RamFlashError::OutOfBounds)?;
        }
        Ok(())
    }

    fn capacity(&self) -> usize {
        PAGE * PAGES
    }
}

impl<const PAGE: usize, const PAGES: usize> NorFlash for RamFlash<PAGE, PAGES> {
    const WRITE_SIZE: usize = 4;
    const ERASE_SIZE: usize = PAGE;

    async fn erase(&mut self, from: u32, to: u32) -> Result<(), Self::Error> {
        let (from, to) = (from as usize, to as usize);
        if !from.is_multiple_of(PAGE) || !to.is_multiple_of(PAGE) || from > to {
            return Err(RamFlashError::NotAligned);
        }
        if to > PAGE * PAGES {
            return Err(RamFlashError::OutOfBounds);
        }
        for at in from..to {
            if !self.spend() {
                return Err(RamFlashError::PowerCut);
            }
            if let Some(b) = self.byte(at) {
                *b = 0xFF;
            }
        }
        Ok(())
    }

    async fn write(&mut self, offset: u32, bytes: &[u8]) -> Result<(), Self::Error> {
        let offset = offset as usize;
        if !offset.is_multiple_of(4) || !bytes.len().is_multiple_of(4) {
            return Err(RamFlashError::NotAligned);
        }
        if offset + bytes.len() > PAGE * PAGES {
            return Err(RamFlashError::OutOfBounds);
        }
        for (i, &b) in bytes.iter().enumerate() {
            if !self.spend() {
                return Err(RamFlashError::PowerCut);
            }
            if let Some(slot) = self.byte(offset + i) {
                *slot &= b;
            }
        }
        Ok(())
    }
}

impl<const PAGE: usize, const PAGES: usize> embedded_storage_async::nor_flash::MultiwriteNorFlash
    for RamFlash<PAGE, PAGES>
{
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::ControllerSettings;
    use twinworm_control::pd;

    type Flash = RamFlash<1024, 4>;

    fn store(flash: Flash) -> FlashStore<Flash> {
        FlashStore::new(flash, 0..4096).unwrap()
    }

    fn other() -> Settings {
        Settings {
            controller: ControllerSettings::Pd(pd::Config::default()),
            watchdog_ms: 250,
            ..Settings::default()
        }
    }

    #[test]
    fn a_saved_record_loads_back() {
        let mut s = store(Flash::new());
        assert_eq!(s.load(), Ok(None));
        s.save(&other()).unwrap();
        assert_eq!(s.load(), Ok(Some(other())));
    }

    #[test]
    fn a_record_with_a_flipped_bit_is_ignored() {
        let mut record = [0u8; MAX_RECORD];
        let n = encode_record(&other(), &mut record).unwrap();
        assert_eq!(decode_record(&record[..n]), Some(other()));
        for i in 0..n * 8 {
            let mut bad = record;
            bad[i / 8] ^= 1 << (i % 8);
            assert_eq!(decode_record(&bad[..n]), None, "bit {i}");
        }
    }

    /// A power cut at every byte of a save (after several saves, so pages fill, wrap and are
    /// erased) leaves the old settings or the new ones, never something else.
    #[test]
    fn a_power_cut_at_any_point_of_a_save_leaves_the_old_or_the_new_record() {
        let versions: Vec<Settings> = (0..12)
            .map(|i| Settings {
                watchdog_ms: 100 + i,
                ..other()
            })
            .collect();
        let mut base = Flash::new();
        let mut old: Option<Settings> = None;
        for new in &versions {
            // How many bytes this save programs and erases, uncut.
            let mut probe = base.clone();
            probe.cut_after(usize::MAX);
            let mut s = store(probe);
            s.save(new).unwrap();
            let cost = usize::MAX - s.into_flash().budget().unwrap();
            for cut in 0..cost {
                let mut flash = base.clone();
                flash.cut_after(cut);
                let mut s = store(flash);
                assert!(s.save(new).is_err(), "cut at {cut} of {cost}");
                let mut flash = s.into_flash();
                flash.restore();
                let loaded = store(flash).load().unwrap();
                assert!(
                    loaded == old || loaded.as_ref() == Some(new),
                    "cut at {cut} of {cost}: {loaded:?}"
                );
            }
            let mut s = store(base);
            s.save(new).unwrap();
            base = s.into_flash();
            old = Some(*new);
        }
    }
}
