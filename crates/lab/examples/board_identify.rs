//! Identifies the table behind a board, and the same simulated table in this process with the
//! board's float, and compares them: `cargo run --release -p twinworm-lab --example
//! board_identify -- tcp:127.0.0.1:4444` against `scripts/board-sim`.
use twinworm_lab::{
    board::Board,
    identify::{self, Config},
    rig::HardwareRig,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let port = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tcp:127.0.0.1:4444".into());
    let mut board = Board::connect(&port, Board::BAUD)?;
    let params = twinworm_plant::Params::default();
    let mut config = Config::for_plant(&params);
    config.pulse.positions = 1;
    config.sweep.revolutions = 0.05;
    config.breakaway.revolutions = 0.02;
    let t = std::time::Instant::now();
    let on_board = identify::run_on(&mut board.rig(false), &config, None)?;
    println!(
        "board: {:.1} s, J = {}",
        t.elapsed().as_secs_f64(),
        on_board.model.inertia
    );
    let mut sim = twinworm_control::sim::Sim::new(twinworm_plant::Plant::new(params, 1)?);
    let mut rig = HardwareRig::<f32, _, _>::new(&mut sim, board.setup(), None);
    let here = identify::run_on(&mut rig, &config, None)?;
    println!("host (f32): J = {}", here.model.inertia);
    println!("bit for bit: {}", here == on_board);
    Ok(())
}
