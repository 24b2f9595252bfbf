//! cortex-m-rt's `device` feature (on for the whole firmware workspace) makes `link.x`
//! include `device.x`; the vectors come from `twinworm_firmware::vectors`, so it is empty.
//! `memory.x` is the firmware workspace's (the linker finds it in the workspace root).
//!
//! For the budget image (`src/bin/linked.rs`) it also encodes what its scripted host sends,
//! with the link crate itself, into `OUT_DIR/requests.rs`: one `Start` request of a move job
//! per move of the controller images (`firmware/src/moves.rs`), and a heartbeat. The image
//! then carries those frames, not a serializer a board has no use for.
use std::{env, fmt::Write as _, fs, path::PathBuf};
use twinworm_control::job::{Job, MoveJob};
use twinworm_link::{
    frame::{self, MAX_FRAME, MAX_PAYLOAD},
    wire::{Command, Request},
};

#[path = "../src/moves.rs"]
#[allow(dead_code)] // the image uses the rest
mod moves;

/// `request` as one frame on the wire.
fn frame(request: &Request) -> Vec<u8> {
    let mut payload = [0u8; MAX_PAYLOAD];
    let n = postcard::to_slice(request, &mut payload)
        .expect("a request fits a payload")
        .len();
    let mut scratch = [0u8; MAX_PAYLOAD + frame::CRC_LEN];
    let mut out = [0u8; MAX_FRAME];
    let len = frame::encode(&payload[..n], &mut scratch, &mut out).expect("a payload fits a frame");
    out[..len].to_vec()
}

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::write(
        out.join("device.x"),
        "/* no named interrupt handlers: see twinworm_firmware::vectors */\n",
    )
    .expect("write device.x to OUT_DIR");

    let mut code = String::from(
        "/// A `Start` request of each move's job, in order, framed (written by build.rs).\n\
         pub const STARTS: [&[u8]; ",
    );
    write!(code, "{}] = [", moves::TARGETS.len()).expect("write to a string");
    for (i, &target) in moves::TARGETS.iter().enumerate() {
        let request = Request {
            seq: i as u16 + 1,
            command: Command::Start(Job::Move(MoveJob {
                target,
                ticks: moves::MOVE_TICKS,
            })),
        };
        write!(code, "&{:?}, ", frame(&request)).expect("write to a string");
    }
    code.push_str("];\n\n/// A heartbeat request, framed (written by build.rs).\npub const HEARTBEAT: &[u8] = &");
    let heartbeat = Request {
        seq: 0,
        command: Command::Heartbeat,
    };
    writeln!(code, "{:?};", frame(&heartbeat)).expect("write to a string");
    fs::write(out.join("requests.rs"), code).expect("write requests.rs to OUT_DIR");

    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=build.rs");
    println!("cargo:rerun-if-changed=../src/moves.rs");
}
