//! no_std fuzzy inference.
#![cfg_attr(not(test), no_std)]
