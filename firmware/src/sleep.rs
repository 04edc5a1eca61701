//! Sleeping until a deadline on the MPS2's CMSDK APB timer 0 (interrupt 8), woken by `WFI`.
//!
//! Used only while the autopilot is silent, when the companion has nothing to wait for but its
//! next control period. The timer's interrupt is the only one the firmware enables; its handler
//! (the default handler, since the firmware has no device crate) clears the timer and notes
//! that it fired. On the board this is the low-power wait; under QEMU `-icount sleep=off` the
//! virtual clock jumps straight to the timer's expiry, so a silent period costs no host time.

// Memory-mapped timer registers and the interrupt handler.
#![allow(unsafe_code)]

use core::ptr::write_volatile;
use core::sync::atomic::{AtomicBool, Ordering};

use cortex_m::interrupt::InterruptNumber;
use cortex_m::peripheral::NVIC;
use cortex_m_rt::exception;

/// CMSDK APB timer 0 (`CTRL`, `VALUE`, `RELOAD`, `INTSTATUS`/`INTCLEAR`).
const TIMER0: usize = 0x4000_0000;
const CTRL: *mut u32 = TIMER0 as *mut u32;
const VALUE: *mut u32 = (TIMER0 + 0x4) as *mut u32;
const RELOAD: *mut u32 = (TIMER0 + 0x8) as *mut u32;
const INT: *mut u32 = (TIMER0 + 0xC) as *mut u32;
const CTRL_ENABLE: u32 = 1;
const CTRL_IRQ_ENABLE: u32 = 1 << 3;
/// Timer 0's interrupt number on the MPS2 AN386.
const TIMER0_IRQ: u16 = 8;

/// Set by the handler when timer 0 expires.
static FIRED: AtomicBool = AtomicBool::new(false);

/// Timer 0's line on the NVIC.
#[derive(Clone, Copy)]
struct Timer0;

// SAFETY: TIMER0_IRQ is timer 0's interrupt number on the MPS2 AN386 (the board's manual).
unsafe impl InterruptNumber for Timer0 {
    fn number(self) -> u16 {
        TIMER0_IRQ
    }
}

/// Sleeps `ticks` counts of the 25 MHz peripheral clock (returns at once for 0).
pub fn sleep_ticks(ticks: u32) {
    if ticks == 0 {
        return;
    }
    FIRED.store(false, Ordering::SeqCst);
    // SAFETY: timer 0 is used by nothing else; its registers are at the MPS2's fixed
    // addresses. Unmasking its line runs only `DefaultHandler` below, which touches the timer
    // and `FIRED` alone.
    unsafe {
        write_volatile(CTRL, 0);
        write_volatile(INT, 1);
        write_volatile(RELOAD, ticks);
        write_volatile(VALUE, ticks);
        NVIC::unpend(Timer0);
        NVIC::unmask(Timer0);
        write_volatile(CTRL, CTRL_ENABLE | CTRL_IRQ_ENABLE);
    }
    // The timer reloads: should it fire between the check and `WFI`, the next expiry wakes.
    while !FIRED.load(Ordering::SeqCst) {
        cortex_m::asm::wfi();
    }
    // SAFETY: as above.
    unsafe { write_volatile(CTRL, 0) };
    NVIC::mask(Timer0);
    NVIC::unpend(Timer0);
}

/// Every interrupt without a handler of its own. Only timer 0's is ever enabled; anything else
/// is a fault, and stops here as the runtime's default handler would.
#[exception]
unsafe fn DefaultHandler(irqn: i16) {
    if irqn == TIMER0_IRQ as i16 {
        // SAFETY: clearing timer 0's interrupt; see `sleep_ticks`.
        unsafe { write_volatile(INT, 1) };
        FIRED.store(true, Ordering::SeqCst);
        return;
    }
    loop {
        cortex_m::asm::wfi();
    }
}
