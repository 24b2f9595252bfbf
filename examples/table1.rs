//! The paper's Table 1 from Rust, the way `twinworm reproduce --plant rigid` runs it.
//!
//! 1. **Identify** the simulated table through the `Hardware` trait (inertia and friction
//!    profiles, as the paper designed "by using system parameters obtained from
//!    identification");
//! 2. **design** the four controllers for the identified model (`Kp0 = Ĵ·ωn²`, `Kd`, the
//!    fuzzy error scale, the gain bound made safe on the sampled loop, PDF's pole tuned at
//!    one friction-increase position);
//! 3. **run** every move of the table (1° index step, then the move to each target, 1.5 s
//!    window) and print the final position errors in counts (1 count = 6.48″).
//!
//! By default 1 target per position class and 1 move per target, so that the debug build
//! finishes in seconds: `cargo run --example table1`. Give `K M` for `K` targets per class
//! and `M` moves per target; the paper's full table (K = M = 10) takes the release build:
//! `cargo run --release --example table1 -- 10 10`.

use twinworm::lab::{
    defaults::{DesignNote, Setup},
    experiment::{self, ControllerKind, Protocol},
};

/// `K` and `M` from the command line (defaults 1 and 1).
fn sizes() -> Result<(usize, usize), String> {
    let mut args = std::env::args().skip(1);
    let mut next = |what: &str| -> Result<usize, String> {
        args.next().map_or(Ok(1), |a| {
            a.parse().map_err(|e| format!("{what} `{a}`: {e}"))
        })
    };
    Ok((next("targets per class")?, next("moves per target")?))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let (targets_per_class, repeats) = sizes()?;
    // The rigid wheel, Karnopp friction, seed 1; controllers designed from an identified
    // model (the setup `reproduce` and `pytwinworm.run_table` share).
    let setup = Setup {
        protocol: Protocol {
            targets_per_class,
            repeats,
            ..Protocol::default()
        },
        ..Setup::default()
    };
    let started = std::time::Instant::now();
    let designed = setup.design()?;
    if let DesignNote::Identified { inertia, .. } = designed.note {
        let truth = setup.plant.inertia;
        println!(
            "identified J = {inertia:.4} kg·m² (truth {truth} kg·m², {:+.2} %)",
            100.0 * (inertia / truth - 1.0)
        );
        // The design rests on the identification: it must find the inertia closely.
        assert!(
            (inertia / truth - 1.0).abs() < 0.05,
            "J identified {inertia}"
        );
    }
    let controllers = &designed.controllers;
    println!(
        "designed: Kp0 = {:.0} N·m/rad, fuzzy Kp_max = {:.1}·Kp0, in {:.1} s",
        controllers.fuzzy2.pd.kp0(),
        controllers.fuzzy2.kp_max_ratio,
        started.elapsed().as_secs_f64()
    );
    let plan = setup.plan(&designed)?;
    let started = std::time::Instant::now();
    let table = experiment::run_plan(&setup.plant, &plan, &setup.protocol, &|| ())?;
    print!("{}", table.render());
    println!(
        "{} moves in {:.1} s",
        experiment::move_count(&setup.protocol),
        started.elapsed().as_secs_f64()
    );

    // What the table shows: every move ran without a fault, and in every position class
    // the two-variable fuzzy adjustable PD ends closer to its targets than the fixed-gain PD,
    // which the friction holds short of them.
    for class in table.rows.chunks(ControllerKind::ALL.len()) {
        let mean_abs = |kind| {
            class
                .iter()
                .find(|row| row.controller == kind)
                .map(|row| row.stats.mean_abs)
        };
        let (pd, fuzzy2) = (
            mean_abs(ControllerKind::Pd),
            mean_abs(ControllerKind::Fuzzy2),
        );
        assert!(
            matches!((pd, fuzzy2), (Some(pd), Some(fuzzy2)) if fuzzy2 < pd),
            "class {:?}: fuzzy2 {fuzzy2:?} vs pd {pd:?} counts",
            class[0].class
        );
    }
    assert!(table.rows.iter().all(|row| row.stats.faults == 0));
    Ok(())
}
