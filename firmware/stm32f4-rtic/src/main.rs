//! twinworm on an STM32F405 under RTIC 2: the starting point for a real board, serving the
//! board link of `twinworm_link` (the host's `twinworm board --port ...`).
//!
//! - **Encoder**: TIM2 (32-bit) in quadrature-encoder mode on PA0/PA1 (the HAL's `Qei`), extended
//!   to multi-turn `i64` counts by `twinworm_board_example::encoder::Encoder`.
//! - **Torque**: DAC channel 1 on PA4, through `twinworm_board_example::dac::TorqueDac`
//!   (N·m → volts → saturated 12-bit code; NaN/∞ refused).
//! - **Amplifier**: enable on PB0 (push-pull, high = enabled), fault input on PB1 (active
//!   low, pulled up). `Hardware::stop` writes zero torque and drops the enable; a fault input
//!   makes `write_torque` fail with `ErrorKind::Actuator`, which the supervisor latches.
//! - **Control half**: TIM3's update interrupt at 1 kHz is the RTIC hardware task `control`,
//!   which runs the link service's `Control::tick` once per period (the job the host started,
//!   the link watchdog, the period's sample).
//! - **Link half**: `idle` runs `Link::poll` over USART1 (PA9 TX, PA10 RX, 921 600 baud, 8N1):
//!   the RX interrupt (task `receive`) moves each byte into a queue, `idle` decodes, answers and
//!   writes what the transmit register takes, and sleeps when there is nothing left to do.
//! - **Settings**: accepted settings are saved in flash sectors 2 and 3 (`flash`), only while
//!   no job runs, and loaded at start.
//! - **Panic**: the handler drops the amplifier enable before it parks the core.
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

mod flash;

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
use twinworm_link::board::{Port, Simulate};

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

    /// The amplifier on again, at zero torque, before a job (never while a fault is latched).
    fn arm(&mut self) -> Result<(), ErrorKind> {
        if self.fault.is_low() {
            return Err(ErrorKind::Actuator);
        }
        self.dac.write(0.0)?;
        self.enable.set_high();
        Ok(())
    }
}

/// A real board's hardware: no simulator commands.
impl Simulate for Axis {}

/// Bytes received and not yet polled: 45 ms of the line at 921 600 baud.
const RX_BUFFER: usize = 4096;

/// USART1 as the link's port: received bytes from the RX interrupt's queue, sent bytes into
/// the transmit register while it takes them.
pub struct SerialPort {
    rx: heapless::spsc::Consumer<'static, u8>,
    tx: stm32f4xx_hal::serial::Tx<stm32f4xx_hal::pac::USART1>,
}

impl Port for SerialPort {
    fn read(&mut self, buf: &mut [u8]) -> usize {
        let mut n = 0;
        for slot in buf.iter_mut() {
            let Some(byte) = self.rx.dequeue() else {
                break;
            };
            *slot = byte;
            n += 1;
        }
        n
    }

    fn write(&mut self, bytes: &[u8]) -> usize {
        use stm32f4xx_hal::prelude::_embedded_hal_serial_nb_Write as _;
        let mut n = 0;
        for &byte in bytes {
            if self.tx.write(byte).is_err() {
                break;
            }
            n += 1;
        }
        n
    }
}

#[rtic::app(device = stm32f4xx_hal::pac, peripherals = true)]
mod app {
    use super::*;
    use stm32f4xx_hal::{
        dac::{DacExt as _, DacPin as _},
        pac::{TIM3, USART1},
        prelude::*,
        rcc,
        serial::Rx,
        timer::{CounterHz, Event, Flag},
    };
    use twinworm_link::{
        board::{
            Control, Link, Queues, Shared as Heard, Table,
            store::{Blocking, FlashStore, SettingsStore},
        },
        settings::Settings,
        wire::{Capabilities, Float, Source},
    };

    /// Samples the control half can queue for the link: a quarter of a second at 1 kHz.
    const SAMPLES: usize = 256;

    /// The link's baud rate.
    const BAUD: u32 = 921_600;

    /// The encoder's counts per wheel revolution (the table's; adjust to yours).
    const COUNTS_PER_REV: u32 = 200_000;

    /// The amplifier's torque limit, N·m (adjust to yours).
    const TORQUE_LIMIT: f64 = 180.0;

    /// The settings store: sectors 2 and 3.
    type Store = FlashStore<Blocking<flash::SettingsSectors>>;

    /// What both halves see: the ticks and the last frame heard.
    static HEARD: Heard = Heard::new();

    #[shared]
    struct Shared {}

    #[local]
    struct Local {
        timer: CounterHz<TIM3>,
        control: Control<'static, 'static, 'static, Axis>,
        link: Link<'static, 'static, 'static>,
        port: SerialPort,
        rx: Rx<USART1>,
        received: heapless::spsc::Producer<'static, u8>,
    }

    fn capabilities() -> Capabilities {
        Capabilities {
            float: Float::F32,
            period_ns: 1_000_000,
            counts_per_rev: COUNTS_PER_REV,
            motor_counts_per_rev: 0,
            torque_limit: TORQUE_LIMIT,
            simulated: false,
            sample_capacity: (SAMPLES - 1) as u32,
        }
    }

    #[init(local = [
        queues: Queues<'static, SAMPLES> = Queues::new(),
        table: Table = Table::new(),
        bytes: heapless::spsc::Queue<u8, RX_BUFFER> = heapless::spsc::Queue::new(),
        store: Option<Store> = None,
    ])]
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
        // The amplifier stays off until a job arms it (`Hardware::arm`).
        let _ = dac.write(0.0);

        // The settings saved last, if they are still valid (a firmware update may have
        // changed what is valid), else the defaults.
        *cx.local.store = FlashStore::new(
            Blocking(flash::SettingsSectors::new(dp.FLASH)),
            0..flash::LEN,
        );
        let Some(store) = cx.local.store.as_mut() else {
            halt();
        };
        let settings = match store.load() {
            Ok(Some(saved)) if saved.validate().is_ok() => (saved, Source::Flash),
            _ => (Settings::default(), Source::Defaults),
        };

        let Ok(serial) = dp
            .USART1
            .serial((gpioa.pa9, gpioa.pa10), BAUD.bps(), &mut rcc)
        else {
            halt();
        };
        let (tx, mut rx) = serial.split();
        rx.listen();
        let (received, queued) = cx.local.bytes.split();

        let mut timer = dp.TIM3.counter_hz(&mut rcc);
        if timer.start(1.kHz()).is_err() {
            halt();
        }
        timer.listen(Event::Update);
        #[cfg(feature = "defmt")]
        defmt::info!("twinworm: board link on USART1 at 921600 baud, control at 1 kHz");

        let axis = Axis {
            encoder: Encoder::new(EncoderTimer(qei)),
            dac,
            enable,
            fault,
        };
        let caps = capabilities();
        let (control_ends, link_ends) = cx.local.queues.split();
        let control = Control::new(axis, &caps, settings.0, control_ends, &HEARD);
        let link = Link::new(
            concat!("twinworm-stm32f4-rtic ", env!("CARGO_PKG_VERSION")),
            caps,
            settings,
            link_ends,
            &HEARD,
            cx.local.table,
        )
        .with_store(store);
        (
            Shared {},
            Local {
                timer,
                control,
                link,
                port: SerialPort { rx: queued, tx },
                rx,
                received,
            },
        )
    }

    /// The link half: decode, answer, stream; sleep until the next interrupt when idle.
    #[idle(local = [link, port])]
    fn idle(cx: idle::Context) -> ! {
        loop {
            if !cx.local.link.poll(cx.local.port) {
                rtic::export::wfi();
            }
        }
    }

    /// A received byte into the link's queue. Above the control period: at 921 600 baud a
    /// byte arrives every 11 µs, and the one-byte receive register must not overrun while a
    /// period runs; this handler takes well under a microsecond. A byte that finds the queue
    /// full is dropped: the frame it belonged to fails its CRC and is counted.
    #[task(binds = USART1, priority = 3, local = [rx, received])]
    fn receive(cx: receive::Context) {
        use stm32f4xx_hal::prelude::_embedded_hal_serial_nb_Read as _;
        while let Ok(byte) = cx.local.rx.read() {
            let _ = cx.local.received.enqueue(byte);
        }
    }

    /// The control period: the control half's tick per TIM3 update (1 kHz).
    #[task(binds = TIM3, priority = 2, local = [timer, control])]
    fn control(cx: control::Context) {
        cx.local.timer.clear_flags(Flag::Update);
        cx.local.control.tick();
    }
}

/// Parks the core with the amplifier never enabled (a configuration that cannot run).
fn halt() -> ! {
    loop {
        cortex_m::asm::wfi();
    }
}

/// A panic drops the amplifier enable (PB0), then parks the core. Prints over RTT with defmt.
#[panic_handler]
fn panic(_info: &core::panic::PanicInfo<'_>) -> ! {
    cortex_m::interrupt::disable();
    // SAFETY: stealing GPIOB is sound here although `init` moved it into the HAL's pins: the
    // core is single (no other code runs: interrupts are off and this handler never returns),
    // and the one access is a single 32-bit store to BSRR, a write-only set/reset register
    // whose write changes only the bits it sets (BR0: PB0 low) and cannot race a
    // read-modify-write of another pin's state, which BSRR does not have.
    #[allow(unsafe_code)]
    let gpiob = unsafe { stm32f4xx_hal::pac::GPIOB::steal() };
    gpiob.bsrr().write(|w| w.br0().set_bit());
    #[cfg(feature = "defmt")]
    defmt::error!("panic: amplifier enable dropped");
    halt()
}
