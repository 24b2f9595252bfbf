//! twinworm on an STM32F405 under RTIC 2: the starting point for a real board.
//!
//! - **Encoder**: TIM2 (32-bit) in quadrature-encoder mode on PA0/PA1 (the HAL's `Qei`), extended
//!   to multi-turn `i64` counts by `twinworm_board_example::encoder::Encoder`.
//! - **Torque**: DAC channel 1 on PA4, through `twinworm_board_example::dac::TorqueDac`
//!   (N·m → volts → saturated 12-bit code; NaN/∞ refused).
//! - **Amplifier**: enable on PB0 (push-pull, high = enabled), fault input on PB1 (active
//!   low, pulled up). `Hardware::stop` writes zero torque and drops the enable; a fault input
//!   makes `write_torque` fail with `ErrorKind::Actuator`, which the supervisor latches.
//! - **Loop**: TIM3's update interrupt at 1 kHz is the RTIC hardware task `control`, which calls
//!   `Runner::tick` once per period; `idle` sleeps.
//! - **Logging**: `--features defmt` logs over RTT (defmt-rtt); without it nothing is linked
//!   for logging.
//!
//! The clock tree, pins, scale and targets here are assumptions about a board to be replaced by
//! yours; see README.md. This application is built in CI for `thumbv7em-none-eabihf` but cannot
//! run there (no STM32F4 emulator); the QEMU images in `../src` measure the same controller.
#![no_std]
#![no_main]

#[cfg(feature = "defmt")]
use defmt_rtt as _;

use stm32f4xx_hal::{
    gpio::{Input, Output, PB0, PB1, PushPull},
    hal_02::Qei as _,
    pac::TIM2,
    qei::Qei,
};
use twinworm_board_example::{
    dac::{DacOutput, Scale, TorqueDac},
    encoder::{Encoder, QuadratureCounter},
};
use twinworm_control::hw::{ErrorKind, ErrorType, Hardware};

/// TIM2 in encoder mode as the board example's counter.
pub struct EncoderTimer(Qei<TIM2>);

impl QuadratureCounter for EncoderTimer {
    const BITS: u32 = 32;
    #[inline]
    fn count(&self) -> u32 {
        self.0.count()
    }
}

/// DAC channel 1 as the board example's output.
pub struct TorqueChannel(stm32f4xx_hal::dac::C1);

impl DacOutput for TorqueChannel {
    #[inline]
    fn write_code(&mut self, code: u16) {
        use stm32f4xx_hal::dac::DacOut as _;
        self.0.set_value(code & 0x0FFF);
    }
}

/// The axis: encoder, torque DAC and the amplifier's enable and fault lines.
pub struct Axis {
    encoder: Encoder<EncoderTimer>,
    dac: TorqueDac<TorqueChannel>,
    enable: PB0<Output<PushPull>>,
    fault: PB1<Input>,
}

impl ErrorType for Axis {
    type Error = ErrorKind;
}

impl Hardware<f32> for Axis {
    fn read_counts(&mut self) -> Result<i64, ErrorKind> {
        Ok(self.encoder.update())
    }

    fn write_torque(&mut self, torque_nm: f32) -> Result<(), ErrorKind> {
        // The amplifier reports a fault (over-current, over-temperature) by pulling PB1 low.
        if self.fault.is_low() {
            return Err(ErrorKind::Actuator);
        }
        self.dac.write(torque_nm)?;
        Ok(())
    }

    /// Zero torque, then the amplifier off: the supervisor calls it on every latched fault.
    fn stop(&mut self) -> Result<(), ErrorKind> {
        let zero = self.dac.write(0.0).map(|_| ());
        self.enable.set_low();
        zero
    }
}

#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
mod app {
    use super::*;
    use stm32f4xx_hal::{
        dac::{DacExt as _, DacPin as _},
        pac::TIM3,
        prelude::*,
        rcc,
        timer::{CounterHz, Event, Flag},
    };
    use twinworm_control::{Controller, fuzzy2, run::Runner};

    /// Targets the demo cycles through, counts (replace by your application's moves).
    const TARGETS: [i64; 4] = [50_000, 0, 100_000, 25_000];

    #[shared]
    struct Shared {}

    #[local]
    struct Local {
        axis: Axis,
        timer: CounterHz<TIM3>,
        controller: fuzzy2::FuzzyPd2<f32, fuzzy2::Fixed2>,
        runner: Runner<f32>,
    }

    #[init]
    fn init(cx: init::Context) -> (Shared, Local) {
        let dp = cx.device;
        // 8 MHz crystal, 168 MHz core (adjust to the board).
        let mut rcc = dp.RCC.freeze(rcc::Config::hse(8.MHz()).sysclk(168.MHz()));
        let gpioa = dp.GPIOA.split(&mut rcc);
        let gpiob = dp.GPIOB.split(&mut rcc);

        // Amplifier disabled until the DAC sits at mid-scale.
        let mut enable = gpiob.pb0.into_push_pull_output();
        enable.set_low();
        let fault = gpiob.pb1.into_pull_up_input();

        let qei = Qei::new(dp.TIM2, (gpioa.pa0, gpioa.pa1), &mut rcc);
        let mut channel = dp.DAC.constrain(gpioa.pa4.into_analog(), &mut rcc);
        channel.enable();
        let Ok(conversion) = Scale::default().build() else {
            // The default scale is valid; a board with its own scale checks it here.
            halt();
        };
        let mut dac = TorqueDac::new(TorqueChannel(channel), conversion);
        let _ = dac.write(0.0);
        enable.set_high();

        let Ok(mut controller) = fuzzy2::Config::<f32, fuzzy2::Fixed2>::fixed().build() else {
            halt();
        };
        controller.set_target(TARGETS[0]);

        let mut timer = dp.TIM3.counter_hz(&mut rcc);
        if timer.start(1.kHz()).is_err() {
            halt();
        }
        timer.listen(Event::Update);
        #[cfg(feature = "defmt")]
        defmt::info!("twinworm: fuzzy-2 PD at 1 kHz");

        let axis = Axis {
            encoder: Encoder::new(EncoderTimer(qei)),
            dac,
            enable,
            fault,
        };
        (
            Shared {},
            Local {
                axis,
                timer,
                controller,
                runner: Runner::default(),
            },
        )
    }

    #[idle]
    fn idle(_: idle::Context) -> ! {
        loop {
            rtic::export::wfi();
        }
    }

    /// The control period: one `Runner::tick` per TIM3 update (1 kHz), highest priority.
    #[task(binds = TIM3, priority = 2, local = [axis, timer, controller, runner, ticks: u32 = 0])]
    fn control(cx: control::Context) {
        cx.local.timer.clear_flags(Flag::Update);
        let tick = cx.local.runner.tick(cx.local.axis, cx.local.controller);
        *cx.local.ticks = cx.local.ticks.wrapping_add(1);
        // A new target every 2 s (replace by the application's commands).
        if cx.local.ticks.is_multiple_of(2_000) && tick.fault.is_none() {
            let i = (*cx.local.ticks / 2_000) as usize % TARGETS.len();
            cx.local
                .controller
                .set_target(TARGETS.get(i).copied().unwrap_or(0));
        }
        #[cfg(feature = "defmt")]
        if let Some(cause) = tick.fault
            && cx.local.ticks.is_multiple_of(1_000)
        {
            defmt::warn!("fault latched: {}", defmt::Debug2Format(&cause));
        }
        #[cfg(not(feature = "defmt"))]
        let _ = tick;
    }
}

/// Parks the core with the amplifier never enabled (a configuration that cannot run).
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

/// A panic stops the core; the amplifier enable is a GPIO that a watchdog or the amplifier's
/// own enable timeout must drop (configure one on a real board). Prints over RTT with defmt.
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo<'_>) -> ! {
    #[cfg(feature = "defmt")]
    defmt::error!("panic");
    cortex_m::interrupt::disable();
    halt()
}
