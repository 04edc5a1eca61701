//! Static storage of the `Autopilot` (about 160 KiB at full capacity: most of the RAM).
//!
//! The core's constructors (`Autopilot::new`, `Autopilot::from_blob`) return the autopilot by
//! value, and the compiler does not build it in place: `main`'s frame would hold two copies
//! (330 KiB, measured from the prologue's `sub sp`), far beyond a 192 KiB RAM. So the firmware
//! starts from an all-zero autopilot in `.bss` and runs the core's in-place pre-flight check
//! (`Autopilot::reload`: decode into the existing mission, then reset every piece of flight state),
//! which puts no mission on the stack.
//!
//! Soundness of the all-zero start: the value is built by `const` evaluation below, and the
//! compiler validates every `const` it evaluates (an invalid enum tag, `bool`, niche or reference
//! in the bytes is a compile error), so the zero bytes are a valid `Autopilot`. The fields
//! `reload` does not reset (`last_t`, the dead-reckoning estimate) only matter for a step without
//! a fresh position, and the lock-step loop always has one. The clean fix is a `const fn`
//! constructor in the core; see notes/issue-7-firmware.md.
#![allow(unsafe_code)]

use core::cell::UnsafeCell;
use core::mem::MaybeUninit;
use core::sync::atomic::{AtomicBool, Ordering};

use sortie_core::autopilot::Autopilot;

struct Slot(UnsafeCell<Autopilot>);

// SAFETY: the slot is handed out at most once (`TAKEN`), as a unique `&'static mut`.
unsafe impl Sync for Slot {}

/// An all-zero autopilot, validated by const evaluation (see the module docs).
// SAFETY: const evaluation rejects the program if these bytes are not a valid `Autopilot`.
const ZEROED: Autopilot = unsafe { MaybeUninit::zeroed().assume_init() };

static SLOT: Slot = Slot(UnsafeCell::new(ZEROED));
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
