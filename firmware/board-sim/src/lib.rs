//! The QEMU board of twinworm's link: its UART ([`uart`]). The image is `src/main.rs`.
#![no_std]

pub mod uart;
