//! Puts `memory.x` where the linker finds it, and rebuilds when it changes.
//!
//! The file lives in the package root and only there: a second copy written by a build script
//! into OUT_DIR would be silently shadowed by the root one (the linker searches the package
//! root first), so this script copies the root file rather than generating another.
use std::{env, fs, path::PathBuf};

fn main() {
    let out = PathBuf::from(env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    fs::copy("memory.x", out.join("memory.x")).expect("copy memory.x to OUT_DIR");
    // cortex-m-rt's `device` feature makes `link.x` include `device.x`; the vectors are in
    // src/vectors.rs and need no named handler, so the file is empty.
    fs::write(
        out.join("device.x"),
        "/* no named interrupt handlers: see src/vectors.rs */\n",
    )
    .expect("write device.x to OUT_DIR");
    println!("cargo:rustc-link-search={}", out.display());
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
}
