//! cortex-m-rt's `device` feature (on for the whole firmware workspace) makes `link.x`
//! include `device.x`; the vectors come from `twinworm_firmware::vectors`, so it is empty.
//! `memory.x` is the firmware workspace's (the linker finds it in the workspace root).
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::write(
        out.join("device.x"),
        "/* no named interrupt handlers: see twinworm_firmware::vectors */\n",
    )
    .expect("write device.x to OUT_DIR");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=build.rs");
}
