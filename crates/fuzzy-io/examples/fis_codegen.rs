//! A MATLAB `.fis` file turned into board code.
//!
//! `data/paper_two_input.fis` is the paper's two-input system (normalised error and approach
//! velocity → normalised gain change `dkp`) as MATLAB's Fuzzy Logic Toolbox stores it. The
//! example loads it (`twinworm_fuzzy_io::load` checks and compiles it for the general engine
//! `twinworm_fuzzy::fis`), evaluates it at a point, and generates the `no_std` Rust module a
//! board would compile (`codegen::rust`: `static` tables, their plan and an `evaluate`
//! function, no parsing and no allocation on the target), printing its head.
//!
//! Run: `cargo run -p twinworm-fuzzy-io --example fis_codegen`

use std::path::Path;
use twinworm_fuzzy::paper::Fixed2;
use twinworm_fuzzy_io::codegen;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples/data/paper_two_input.fis");
    let system = twinworm_fuzzy_io::load(&path)?;
    let model = system.model();
    println!(
        "loaded {}: system '{}', {} inputs, {} output, {} rules",
        path.file_name().map_or("?".into(), |n| n.to_string_lossy()),
        model.name,
        model.inputs.len(),
        model.outputs.len(),
        model.blocks.iter().map(|b| b.rules.len()).sum::<usize>()
    );

    // Medium error, approaching at 0.6 of the scale velocity.
    let (e, v) = (0.3, 0.6);
    let dkp = system.evaluate(&[e, v]);
    println!(
        "dkp({e}, {v}) = {dkp:?} (the paper's closed form: 631/1290 = {:.15})",
        631.0 / 1290.0
    );
    // The file's system is the paper's: it agrees with the crate's built-in rule base.
    let built_in = Fixed2
        .evaluate(e, v)
        .ok_or("the paper's rules did not fire")?;
    let loaded = dkp.first().copied().flatten().ok_or("no rule fired")?;
    assert!((loaded - built_in).abs() < 1e-12, "{loaded} vs {built_in}");

    let module = codegen::rust(
        &system,
        "The paper's two-input system, from paper_two_input.fis.",
    );
    println!(
        "generated module: {} lines; its head:",
        module.lines().count()
    );
    for line in module.lines().take(12) {
        println!("  | {line}");
    }
    // The module is complete: the tables, the system and the function a board calls.
    for item in [
        "pub static SYSTEM: Fis<'static, f64>",
        "pub const INPUT_COUNT: usize = 2;",
        "pub fn evaluate(",
    ] {
        assert!(module.contains(item), "the generated module lacks `{item}`");
    }
    Ok(())
}
