//! What the QEMU images of twinworm share: console lines without `core::fmt`
//! ([`console`]), `u64` division without compiler-builtins' routine ([`div`]), stack painting
//! ([`stack`]), instruction counting from SysTick under `-icount shift=0` ([`ticks`]), the
//! interrupt vectors ([`vectors`]), and the controller images' board: encoder-timer and DAC
//! registers ([`mmio`]), the moves they run ([`moves`]) and what drives the encoder ([`stimulus`]).
//!
//! The images are the binaries of this package: `twinworm-firmware` (`src/main.rs`, the
//! hardware-in-the-loop scenario with the simulated plant) and `twinworm-controller`
//! (`src/bin/controller.rs`, the controller alone on a 1 kHz interrupt, linked with no panic
//! path; built a second time with the feature `monitor`, the fault monitor in its
//! supervisor) and `twinworm-codegen` (`src/bin/codegen.rs`, the generated `f32` rule bases
//! timed beside `paper::Fixed2`, no panic path either). Nothing here can panic reachably: those
//! images would not link.
#![no_std]

pub mod console;
pub mod div;
pub mod mmio;
pub mod moves;
pub mod stack;
pub mod stimulus;
pub mod ticks;
pub mod vectors;

/// Defines the panic handler of an image that must link no panic path: it calls a symbol
/// defined nowhere, so an image in which a panic stays reachable fails to link, and one that
/// links contains no call to it.
#[macro_export]
macro_rules! no_panic_path {
    () => {
        // Declaring the symbol is `unsafe` only because calling it is; it is never called at
        // run time.
        #[allow(unsafe_code)]
        unsafe extern "C" {
            /// Defined nowhere, on purpose.
            fn twinworm_panic_is_reachable() -> !;
        }

        /// Makes a reachable panic a link error.
        #[panic_handler]
        fn panic(_: &core::panic::PanicInfo<'_>) -> ! {
            // SAFETY: never executed. The symbol has no definition, so an image in which this
            // handler survives dead-code elimination does not link; an image that links
            // contains no call to it.
            #[allow(unsafe_code)]
            unsafe {
                twinworm_panic_is_reachable()
            }
        }
    };
}
