//! The chip image: flies hsmc-chip's flights on the STM32F405 and prints
//! through semihosting what the host prints (`hsmc-chip`'s `report`),
//! then what one period of each flight loop costs: its peak stack (the
//! stack painted before the period, its high-water mark read after) and
//! its instructions (SysTick at the processor clock under QEMU's
//! `-icount shift=0`, where an instruction is one nanosecond).
//!
//! ```sh
//! scripts/on_chip.sh        # builds it, runs it in QEMU, compares with the host
//! ```

#![no_std]
#![no_main]

use core::fmt::Write;
use cortex_m::peripheral::syst::SystClkSource;
use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use hsmc_chip::{report, Probe, FLIGHTS};

/// A line at a time to the host: one semihosting call per line.
struct Lines {
    out: hio::HostStream,
    buf: [u8; 160],
    len: usize,
}

impl Write for Lines {
    fn write_str(&mut self, s: &str) -> core::fmt::Result {
        for &b in s.as_bytes() {
            if self.len == self.buf.len() {
                self.flush()?;
            }
            self.buf[self.len] = b;
            self.len += 1;
            if b == b'\n' {
                self.flush()?;
            }
        }
        Ok(())
    }
}

impl Lines {
    fn flush(&mut self) -> core::fmt::Result {
        let r = self.out.write_all(&self.buf[..self.len]);
        self.len = 0;
        r.map_err(|_| core::fmt::Error)
    }
}

/// The stack below the probe's frame painted before each period.
const PAINT_WORDS: usize = 6 * 1024;
const PAINT: u32 = 0xA5A5_5A5A;
/// The probe's own frame above the painted region (bytes).
const MARGIN: usize = 64;
/// SysTick counts down from here at the processor clock.
const RELOAD: u32 = 0x00FF_FFFF;
/// The processor clock (Hz) SysTick counts at in QEMU's netduinoplus2.
const CLOCK_HZ: u64 = 168_000_000;

/// Peak stack and instructions of the flight loop's periods.
struct Budget {
    /// Owned, so that nothing else reprograms it.
    _syst: cortex_m::peripheral::SYST,
    sp: usize,
    start: u32,
    peak_stack: usize,
    ticks: u64,
    max_ticks: u32,
    periods: u32,
}

impl Budget {
    fn new(mut syst: cortex_m::peripheral::SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        Self {
            _syst: syst,
            sp: 0,
            start: 0,
            peak_stack: 0,
            ticks: 0,
            max_ticks: 0,
            periods: 0,
        }
    }

    fn clear(&mut self) {
        self.peak_stack = 0;
        self.ticks = 0;
        self.max_ticks = 0;
        self.periods = 0;
    }

    /// Instructions of `ticks` SysTick counts (an instruction is 1 ns).
    fn instructions(ticks: u64) -> u64 {
        (ticks * 1_000_000_000 + CLOCK_HZ / 2) / CLOCK_HZ
    }

    /// What the count gives for a loop of known length: 2 instructions
    /// (subtract, branch) `n` times.
    fn calibrate(n: u32) -> u64 {
        let start = cortex_m::peripheral::SYST::get_current();
        // Safety: registers only.
        unsafe {
            core::arch::asm!(
                "2:",
                "subs {0}, {0}, #1",
                "bne 2b",
                inout(reg) n => _,
                options(nomem, nostack),
            );
        }
        let end = cortex_m::peripheral::SYST::get_current();
        Self::instructions(u64::from(start.wrapping_sub(end) & RELOAD))
    }
}

impl Probe for Budget {
    #[inline(never)]
    fn before(&mut self) {
        let sp = cortex_m::register::msp::read() as usize;
        self.sp = sp;
        let top = (sp - MARGIN) & !3;
        for i in 1..=PAINT_WORDS {
            // Safety: the words below the stack pointer are the stack's
            // free part (memory.x leaves RAM above the statics to it).
            unsafe { core::ptr::write_volatile((top - 4 * i) as *mut u32, PAINT) };
        }
        self.start = cortex_m::peripheral::SYST::get_current();
    }

    #[inline(never)]
    fn after(&mut self) {
        let end = cortex_m::peripheral::SYST::get_current();
        let ticks = self.start.wrapping_sub(end) & RELOAD;
        self.ticks += u64::from(ticks);
        self.max_ticks = self.max_ticks.max(ticks);
        self.periods += 1;
        let top = (self.sp - MARGIN) & !3;
        let mut lowest = top;
        for i in (1..=PAINT_WORDS).rev() {
            let a = top - 4 * i;
            // Safety: the region `before` painted.
            if unsafe { core::ptr::read_volatile(a as *const u32) } != PAINT {
                lowest = a;
                break;
            }
        }
        self.peak_stack = self.peak_stack.max(self.sp - lowest);
    }
}

#[entry]
fn main() -> ! {
    let Ok(out) = hio::hstdout() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };
    let mut w = Lines {
        out,
        buf: [0; 160],
        len: 0,
    };
    let Some(p) = cortex_m::Peripherals::take() else {
        debug::exit(debug::EXIT_FAILURE);
        loop {}
    };
    let mut budget = Budget::new(p.SYST);
    let n = 100_000;
    let mut ok = writeln!(
        w,
        "calibration {} instructions counted as {}",
        2 * n,
        Budget::calibrate(n)
    )
    .is_ok();
    ok &= writeln!(
        w,
        "state FlightController<f32> {} B, ImuFlightController<f32> {} B",
        core::mem::size_of::<hsmc_core::flight::FlightController<f32>>(),
        core::mem::size_of::<hsmc_core::flight_imu::ImuFlightController<f32>>(),
    )
    .is_ok();
    for f in &FLIGHTS {
        budget.clear();
        ok &= report(f, &mut budget, &mut w).is_ok();
        let n = u64::from(budget.periods.max(1));
        ok &= writeln!(
            w,
            "budget {} stack {} B, instructions per period {} mean {} max",
            f.name,
            budget.peak_stack,
            Budget::instructions(budget.ticks) / n,
            Budget::instructions(u64::from(budget.max_ticks)),
        )
        .is_ok();
    }
    debug::exit(if ok {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {}
}

#[panic_handler]
fn panic(_: &core::panic::PanicInfo) -> ! {
    debug::exit(debug::EXIT_FAILURE);
    loop {}
}
