//! Asks a board what it is and prints its status: `cargo run -p twinworm-link --features std
//! --example board_info -- tcp:127.0.0.1:4444` (a board started by `scripts/board-sim`).
use twinworm_link::host::Client;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let port = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tcp:127.0.0.1:4444".into());
    let mut board = Client::open(&port, 921_600)?;
    let info = *board.info();
    println!("{} speaks protocol {}", info.firmware_name(), info.protocol);
    println!("{:?}", info.capabilities);
    println!("{:?}", board.status()?);
    Ok(())
}
