//! defmt global logger over semihosting (the host's stdout), without panics.
//!
//! defmt frames are binary: `cargo xtask firmware-test` saves QEMU's stdout to
//! `target/fil/defmt.bin`, which `defmt-print -e <ELF>` turns back into text. The verdict and the
//! measurement lines go to the host's stderr instead ([`crate::report`]), so the two never mix.
//!
//! Unlike `defmt-semihosting`, a re-entrant log call (impossible here: the firmware has no
//! interrupt handlers that log) drops its frame instead of panicking, so no panic path is linked.
#![allow(unsafe_code)]

use core::cell::UnsafeCell;

use cortex_m::register::primask;
use cortex_m_semihosting::hio::{self, HostStream};

struct State {
    taken: bool,
    /// Re-entrant frames opened inside the current one: their bytes are dropped.
    nested: u8,
    /// Interrupts were enabled when the frame started (restore them at release).
    restore_interrupts: bool,
    encoder: defmt::Encoder,
    stream: Option<HostStream>,
}

struct Shared(UnsafeCell<State>);

// SAFETY: the state is only touched between `acquire` and `release`, with interrupts disabled on
// this single-core MCU, so no two contexts ever hold a reference to it at once.
unsafe impl Sync for Shared {}

static STATE: Shared = Shared(UnsafeCell::new(State {
    taken: false,
    nested: 0,
    restore_interrupts: false,
    encoder: defmt::Encoder::new(),
    stream: None,
}));

#[defmt::global_logger]
struct SemihostingLogger;

fn write_out(stream: &mut Option<HostStream>, bytes: &[u8]) {
    if stream.is_none() {
        *stream = hio::hstdout().ok();
    }
    if let Some(s) = stream {
        // A host that cannot take log bytes loses them; logging never stops the control loop.
        let _ = s.write_all(bytes);
    }
}

// SAFETY: defmt's contract: `acquire`/`release` bracket every frame and `write`/`flush` are only
// called in between. The critical section (interrupts off) makes the frame exclusive.
unsafe impl defmt::Logger for SemihostingLogger {
    fn acquire() {
        let was_enabled = primask::read().is_active();
        cortex_m::interrupt::disable();
        // SAFETY: interrupts are off on a single core: this is the only reference.
        let state = unsafe { &mut *STATE.0.get() };
        if state.taken {
            state.nested = state.nested.saturating_add(1);
            return;
        }
        state.taken = true;
        state.restore_interrupts = was_enabled;
        let State {
            encoder, stream, ..
        } = state;
        encoder.start_frame(|b| write_out(stream, b));
    }

    unsafe fn flush() {}

    unsafe fn release() {
        // SAFETY: called after `acquire`, interrupts still off.
        let state = unsafe { &mut *STATE.0.get() };
        if state.nested > 0 {
            state.nested -= 1;
            return;
        }
        if !state.taken {
            return;
        }
        let State {
            encoder, stream, ..
        } = state;
        encoder.end_frame(|b| write_out(stream, b));
        state.taken = false;
        if state.restore_interrupts {
            // SAFETY: re-enables what `acquire` found enabled; no critical section is open.
            unsafe { cortex_m::interrupt::enable() };
        }
    }

    unsafe fn write(bytes: &[u8]) {
        // SAFETY: called between `acquire` and `release`, interrupts off.
        let state = unsafe { &mut *STATE.0.get() };
        if !state.taken || state.nested > 0 {
            return;
        }
        let State {
            encoder, stream, ..
        } = state;
        encoder.write(bytes, |b| write_out(stream, b));
    }
}
