//! # twinworm-link
//!
//! The link between a host and a board: one framed byte stream for a UART, USB CDC or QEMU's
//! TCP serial port, the board's service that runs beside its control loop, and (feature
//! `std`) the host's client.
//!
//! - [`frame`]: `COBS(payload ‖ CRC-32) 0x00`; a corrupted, truncated or garbage frame is
//!   counted and dropped, never decoded;
//! - [`wire`]: the messages (postcard), the fixed handshake ([`wire::Info`]), the protocol
//!   version and interface hash;
//! - [`samples`]: every period of a job, packed in batches of a few bytes a sample;
//! - [`settings`]: what a board is configured with, and the one `validate` both ends use;
//! - [`board`]: the service in two halves that share only lock-free queues, the link
//!   watchdog, the settings record in flash;
//! - `host` (feature `std`): the host's client, one request at a time, every wait bounded.
//!
//! The jobs themselves (identification primitives and supervised moves) are
//! `twinworm_control::job`: the board runs them in its control interrupt, the host's
//! laboratory runs the same code in-process on the simulator. `docs/design.md` §15 has the
//! protocol, its budgets and the reasons behind it.
#![cfg_attr(not(any(test, feature = "std")), no_std)]
#![cfg_attr(docsrs, feature(doc_cfg))]

pub mod board;
pub mod frame;
#[cfg(feature = "std")]
#[cfg_attr(docsrs, doc(cfg(feature = "std")))]
pub mod host;
pub mod samples;
pub mod settings;
pub mod wire;
