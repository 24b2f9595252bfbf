//! Deterministic simulator of the antibacklash twin-worm index mechanism.
#![cfg_attr(not(test), no_std)]
