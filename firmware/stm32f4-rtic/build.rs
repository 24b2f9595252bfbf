//! defmt's linker script when the `defmt` feature is on; memory.x is found in this package's
//! root (its own workspace, so the QEMU images' memory.x in the parent folder is not seen).
fn main() {
    if std::env::var_os("CARGO_FEATURE_DEFMT").is_some() {
        println!("cargo:rustc-link-arg=-Tdefmt.x");
    }
    println!("cargo:rerun-if-changed=memory.x");
    println!("cargo:rerun-if-changed=build.rs");
}
