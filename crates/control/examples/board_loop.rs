//! A board's control loop: every 1 ms period read the encoder, run the controller, command the
//! torque, the way firmware calls the crate from its timer interrupt.
//!
//! The "board" is a small model of the index table behind the `Hardware` trait
//! (`table_model`: a rigid wheel, J = 1.62 kg·m², with stiction). The loop moves it by 1°
//! (555 counts of the 200 000-count encoder) twice: with the plain PD, whose fixed gain
//! cannot overcome the breakaway friction near the target and stops a few counts short, and
//! with the paper's two-variable fuzzy adjustable PD, which raises `Kp` while the error
//! persists and settles within ±1 count. Everything runs in `f32`, as on the Cortex-M4F.
//!
//! Run: `cargo run -p twinworm-control --example board_loop`

mod table_model;

use table_model::TableModel;
use twinworm_control::{
    Controller, fuzzy2, pd,
    run::{MoveResult, MoveRun, Runner},
};

/// 1° of wheel angle, counts (200 000 counts per turn).
const ONE_DEGREE: i64 = 200_000 / 360;
/// The move's window: 1.5 s of 1 ms periods.
const TICKS: u32 = 1_500;

/// Runs one move from rest at 0 to [`ONE_DEGREE`] as a firmware loop would: one
/// [`MoveRun::tick`] per timer period, printing the state every 250 ms.
fn board_move(name: &str, controller: &mut dyn Controller<f32>) -> MoveResult<f32> {
    let mut board = TableModel::at_counts(0);
    let mut runner = Runner::default();
    let mut run = MoveRun::start(ONE_DEGREE, TICKS);
    println!("{name}: move 0 → {ONE_DEGREE} counts (1°), 1 ms period");
    // On a board this body is the timer interrupt; here the loop stands in for the timer.
    while let Some((tick, t)) = run.tick(&mut runner, &mut board, controller) {
        if tick % 250 == 0 {
            println!(
                "  t = {:4} ms  counts = {:4}  error = {:4} counts  torque = {:7.2} N·m  Kp = {:8.0} N·m/rad",
                tick,
                t.counts,
                ONE_DEGREE - t.counts,
                t.output.torque,
                t.output.kp
            );
        }
    }
    let result = run.finish();
    println!(
        "  final error {} counts, settled at {:?} ms, overshoot {} counts, fault {:?}",
        result.final_error, result.settling_tick, result.overshoot, result.fault
    );
    result
}

fn main() -> Result<(), twinworm_control::ConfigError> {
    // The crate's defaults: J = 1.62 kg·m², ωn = 100 rad/s, ζ = 1, 1 ms, ±180 N·m.
    let mut plain = pd::Config::<f32>::default().build()?;
    let pd = board_move("PD", &mut plain);
    let mut fuzzy = fuzzy2::Config::<f32>::default().build()?;
    let fuzzy = board_move("fuzzy adjustable PD", &mut fuzzy);

    // What the example shows: stiction leaves the fixed-gain PD short of the target, the
    // fuzzy adjustable PD reaches it within one count, and neither loop faulted.
    assert_eq!((pd.fault, fuzzy.fault), (None, None));
    assert!(
        pd.final_error.abs() >= 2,
        "the PD was expected to stop short: {pd:?}"
    );
    assert!(
        fuzzy.final_error.abs() <= 1 && fuzzy.settling_tick.is_some(),
        "the fuzzy PD did not settle: {fuzzy:?}"
    );
    println!(
        "PD stopped {} counts short; the fuzzy adjustable PD settled within ±1 count",
        pd.final_error
    );
    Ok(())
}
