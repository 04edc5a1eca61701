//! Instruction / cycle counts per control step from SysTick.
//!
//! SysTick counts down at the core clock. On the MPS2 board that is 25 MHz; under QEMU with
//! `-icount shift=0` every instruction advances virtual time by 1 ns, so one SysTick count is
//! 40 instructions (`INSNS_PER_TICK`). On hardware the same counter gives core cycles directly.

use cortex_m::peripheral::SYST;
use cortex_m::peripheral::syst::SystClkSource;

const RELOAD: u32 = 0x00FF_FFFF;

/// Core clock of the MPS2 FPGA images, Hz.
pub const CORE_CLOCK_HZ: u32 = 25_000_000;
/// Instructions per SysTick count under QEMU `-icount shift=0` (1 ns per instruction).
pub const INSNS_PER_TICK: u32 = 1_000_000_000 / CORE_CLOCK_HZ;

/// A free-running SysTick and running statistics of measured spans.
pub struct StepTimer {
    syst: SYST,
    started: u32,
    /// Spans measured.
    pub count: u32,
    /// Shortest span, ticks.
    pub min: u32,
    /// Longest span, ticks.
    pub max: u32,
    /// Sum of spans, ticks.
    pub total: u64,
}

impl StepTimer {
    /// Starts SysTick free-running at the core clock.
    pub fn new(mut syst: SYST) -> Self {
        syst.set_clock_source(SystClkSource::Core);
        syst.set_reload(RELOAD);
        syst.clear_current();
        syst.enable_counter();
        Self {
            syst,
            started: 0,
            count: 0,
            min: u32::MAX,
            max: 0,
            total: 0,
        }
    }

    fn now(&self) -> u32 {
        let _ = &self.syst;
        SYST::get_current()
    }

    /// Marks the start of a span.
    pub fn start(&mut self) {
        self.started = self.now();
    }

    /// Ends a span (at most 0.67 s of 25 MHz ticks before the 24-bit counter wraps).
    pub fn stop(&mut self) {
        let span = self.started.wrapping_sub(self.now()) & RELOAD;
        self.count = self.count.saturating_add(1);
        self.min = self.min.min(span);
        self.max = self.max.max(span);
        self.total = self.total.saturating_add(u64::from(span));
    }
}

/// Longest sleep between two reads of [`MonoClock`], ticks (half a SysTick wrap).
pub const MAX_SLEEP_TICKS: u32 = RELOAD / 2;

/// SysTick ticks per millisecond.
pub const TICKS_PER_MS: u64 = CORE_CLOCK_HZ as u64 / 1000;

/// A monotonic count of SysTick ticks, extended beyond the 24-bit counter. SysTick must be
/// running ([`StepTimer::new`]), and [`MonoClock::now`] must be called at least every 0.67 s
/// (one wrap of the counter at 25 MHz); the control loop polls it far more often.
pub struct MonoClock {
    last: u32,
    total: u64,
}

impl MonoClock {
    /// A clock counting from now.
    pub fn new() -> Self {
        Self {
            last: SYST::get_current(),
            total: 0,
        }
    }

    /// Ticks since the clock was made.
    pub fn now(&mut self) -> u64 {
        let c = SYST::get_current();
        self.total = self
            .total
            .saturating_add(u64::from(self.last.wrapping_sub(c) & RELOAD));
        self.last = c;
        self.total
    }
}
