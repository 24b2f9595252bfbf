//! Controllers for the twin-worm index table.
#![cfg_attr(not(test), no_std)]
