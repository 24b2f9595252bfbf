//! The log reader on arbitrary bytes (start from the seed logs: damaged chunks, lengths,
//! records). Property: a recording or an error, never a panic, an abort or a hang.
#![no_main]

use libfuzzer_sys::fuzz_target;
use twinworm_mcap::read::Recording;

fuzz_target!(|bytes: &[u8]| {
    if let Ok(recording) = Recording::parse(bytes, true) {
        let _ = recording.require_run_channels();
        let _ = recording.render(4);
    }
    let _ = Recording::parse(bytes, false);
});
