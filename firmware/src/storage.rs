//! Static storage of the `Autopilot` (about 160 KiB at full capacity: most of the RAM).
//!
//! Built by value, the autopilot would sit on the stack first (the compiler does not construct
//! it in place: `main`'s frame held two copies, 330 KiB, when `Autopilot::from_blob` was written
//! into a `static`). So the static starts as the core's `const` [`Autopilot::empty`] in `.bss`,
//! and the pre-flight check runs in place ([`Autopilot::reload`]: decode the flash blob into the
//! existing mission, reset the flight state). No mission is ever on the stack; the stack
//! high-water mark measured by `stack.rs` shows it.
#![allow(unsafe_code)]

use core::cell::UnsafeCell;
use core::sync::atomic::{AtomicBool, Ordering};

use sortie_core::autopilot::Autopilot;

struct Slot(UnsafeCell<Autopilot>);

// SAFETY: the slot is handed out at most once (`TAKEN`), as a unique `&'static mut`.
unsafe impl Sync for Slot {}

static SLOT: Slot = Slot(UnsafeCell::new(Autopilot::empty()));
static TAKEN: AtomicBool = AtomicBool::new(false);

/// Runs the core's pre-flight check of `blob` in place in the static autopilot and returns it;
/// `None` if it was already taken.
pub fn autopilot(blob: &[u8]) -> Option<&'static mut Autopilot> {
    if TAKEN.swap(true, Ordering::AcqRel) {
        return None;
    }
    // SAFETY: `TAKEN` guarantees this is the only reference ever made to the slot.
    let ap = unsafe { &mut *SLOT.0.get() };
    ap.reload(blob);
    Some(ap)
}
