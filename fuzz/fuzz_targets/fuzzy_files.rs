//! The FIS, FCL and FLL readers on arbitrary text (the first byte picks the format).
//! Properties:
//! - a model or a positioned error, never a panic;
//! - a model the reader accepts keeps the bounds ([`twinworm_fuzzy_io::check`]: names, at
//!   most 256 variables, 4096 terms, 65,536 points, 65,536 rules) and every format writes it
//!   (or refuses, naming what it lacks) so that it reads back as the same model
//!   ([`twinworm_fuzzy_io::reads_back_everywhere`]);
//! - a model that makes a system costs at most `fis::cost::MAX_STEPS` per output, and
//!   evaluates to `None` or a finite value for every output at the ends and the middle of
//!   every input range, each evaluation within [`EVALUATION`].
//!
//! Why a fixed time is sound: `validate` refuses every system whose evaluation may take more
//! than 2^24 steps, and a step took at most about 50 ns in the systems measured for the bound
//! (optimised build, a 2-core machine at load average 9), so an evaluation at the bound takes
//! at most about 0.85 s even there. The inputs of `scripts/fuzz` (at most 8 KiB) reach the
//! bound only with a few hundred rules under a sum, whose steps are the cheap ones: the
//! worst of them took 0.1 to 0.5 s there. An evaluation over 1 s is a system the cost bound
//! misjudges, not a slow machine.
#![no_main]

use std::time::{Duration, Instant};

use libfuzzer_sys::fuzz_target;
use twinworm_fuzzy::fis::cost::MAX_STEPS;
use twinworm_fuzzy_io::{Format, System, check, reads_back_everywhere};

/// The longest one evaluation may take.
const EVALUATION: Duration = Duration::from_secs(1);

fuzz_target!(|bytes: &[u8]| {
    let Some((&format, rest)) = bytes.split_first() else {
        return;
    };
    let Ok(text) = core::str::from_utf8(rest) else {
        return;
    };
    let format = Format::ALL[usize::from(format) % 3];
    let Ok(model) = format.parse("fuzz", text) else {
        return;
    };
    if let Err(e) = check(&model) {
        panic!("{format:?} accepted a model out of bounds: {e}");
    }
    if let Err(e) = reads_back_everywhere(&model) {
        panic!("{format:?} accepted a model that does not read back: {e}");
    }
    let Ok(system) = System::new(model) else {
        return;
    };
    let fis = system.fis();
    for o in 0..fis.outputs.len() {
        assert!(fis.output_steps(o) <= MAX_STEPS);
    }
    let ranges: Vec<(f64, f64)> = system.model().inputs.iter().map(|v| v.range).collect();
    for pick in 0..3 {
        let x: Vec<f64> = ranges
            .iter()
            .map(|&(lo, hi)| match pick {
                0 => lo,
                1 => lo + 0.5 * (hi - lo),
                _ => hi,
            })
            .collect();
        let t = Instant::now();
        let y = system.evaluate(&x);
        let took = t.elapsed();
        assert!(took < EVALUATION, "{x:?}: {took:?}");
        for y in y {
            assert!(y.is_none_or(f64::is_finite), "{x:?}: {y:?}");
        }
    }
});
