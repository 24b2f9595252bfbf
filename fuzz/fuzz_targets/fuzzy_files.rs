//! The FIS, FCL and FLL readers on arbitrary text (the first byte picks the format). Property:
//! a model or a positioned error, never a panic; a model that makes a system evaluates to
//! `None` or a finite value for every output at the ends and the middle of every input range;
//! a model that is written back reads again.
#![no_main]

use libfuzzer_sys::fuzz_target;
use twinworm_fuzzy_io::{System, fcl, fll, matlab};

fuzz_target!(|bytes: &[u8]| {
    let Some((&format, rest)) = bytes.split_first() else {
        return;
    };
    let Ok(text) = core::str::from_utf8(rest) else {
        return;
    };
    let (parse, write): (fn(&str, &str) -> _, fn(&_) -> _) = match format % 3 {
        0 => (matlab::parse, matlab::write),
        1 => (fcl::parse, fcl::write),
        _ => (fll::parse, fll::write),
    };
    let Ok(model) = parse("fuzz", text) else {
        return;
    };
    if let Ok(written) = write(&model) {
        assert!(parse("fuzz", &written).is_ok(), "{written}");
    }
    let Ok(system) = System::new(model) else {
        return;
    };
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
        for y in system.evaluate(&x) {
            assert!(y.is_none_or(f64::is_finite), "{x:?}: {y:?}");
        }
    }
});
