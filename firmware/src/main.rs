//! sortie firmware: the onboard core on a Cortex-M4F companion MCU.
//!
//! Board glue only. The mission blob is linked into flash ([`blob`]); at boot the core's
//! pre-flight check decodes it in place into a statically allocated `Autopilot`. Then the 100 Hz
//! control loop runs lock-step with the autopilot over MAVLink 2 on UART0 ([`link`]): each
//! `LOCAL_POSITION_NED` is one control period (its `time_boot_ms` is the clock), answered by a
//! velocity-only `SET_POSITION_TARGET_LOCAL_NED`, with a `STATUSTEXT` per logged event. When the
//! route is done (or the blob was rejected) the firmware prints its report over semihosting and
//! exits QEMU. Logging goes through defmt ([`logger`]).
#![no_std]
#![no_main]

mod blob;
mod cycles;
mod link;
mod logger;
mod sleep;
mod stack;
mod status;
mod storage;
mod text;
mod uart;

use cortex_m_rt::entry;
use cortex_m_semihosting::{debug, hio};
use sortie_core::Vec3;
use sortie_core::autopilot::{Autopilot, FlightState, StepInput};
use sortie_core::mavlink::ned::{enu_to_ned, ned_to_enu};
use sortie_core::mavlink::{
    Heartbeat, Message, POSITION_TIMEOUT_MS, SetPositionTargetLocalNed, StatusText, severity,
    timeout_periods,
};

use crate::cycles::{MonoClock, StepTimer};
use crate::link::{AUTOPILOT_COMPONENT, Link, SYSTEM_ID};
use crate::status::{AlarmCounters, event_line, margin_name, state_name};
use crate::text::Line;
use crate::uart::{CmsdkUart, UART0_BASE};

/// UART0 baud divider: 25 MHz / 27 ≈ 921 600 baud (QEMU ignores the rate).
const BAUDDIV: u32 = 27;
/// Control periods between two heartbeats (1 s at 100 Hz).
const HEARTBEAT_EVERY: u32 = 100;
/// `MAV_TYPE_ONBOARD_CONTROLLER`.
const MAV_TYPE_ONBOARD_CONTROLLER: u8 = 18;
/// `MAV_AUTOPILOT_INVALID`: this component is not a flight controller.
const MAV_AUTOPILOT_INVALID: u8 = 8;
/// `MAV_STATE_ACTIVE`.
const MAV_STATE_ACTIVE: u8 = 4;

/// What one flight produced, for the report.
struct Flight {
    state: FlightState,
    steps: u32,
    /// Steps run without a position (the autopilot was silent).
    silent_steps: u32,
    last_t: f32,
    events: u32,
    alarms: AlarmCounters,
}

#[entry]
fn main() -> ! {
    stack::paint();
    let mut timer = cortex_m::Peripherals::take().map(|p| StepTimer::new(p.SYST));
    // SAFETY: UART0 of the MPS2 AN386 board is at UART0_BASE, and this is its only driver.
    #[allow(unsafe_code)]
    let uart = unsafe { CmsdkUart::new(UART0_BASE, BAUDDIV) };
    let mut link = Link::new(uart);
    let blob = blob::bytes();
    defmt::info!("sortie firmware: blob of {=usize} bytes", blob.len());

    let Some(autopilot) = storage::autopilot(blob) else {
        // `main` runs once, so the storage is always free; fail loudly if not.
        stderr_line(b"SORTIE error autopilot storage already taken\n");
        exit(false)
    };
    if let Some(e) = autopilot.rejection() {
        defmt::error!("pre-flight: blob rejected: {}", e);
    }
    let flight = fly(autopilot, &mut link, blob, timer.as_mut());
    report(&flight, &link, timer.as_ref());
    exit(flight.state == FlightState::Done)
}

/// The control loop: one exchange per control period until the route is done or rejected.
///
/// Mission time is counted in whole milliseconds from the first position received. A position
/// that does not come within [`POSITION_TIMEOUT_MS`] (then within one control period, while
/// the autopilot stays silent) is a step without a fix, at the companion's own count of
/// periods; the core dead-reckons and its lost-link failsafe acts after its timeout.
fn fly(
    autopilot: &mut Autopilot,
    link: &mut Link<CmsdkUart>,
    blob: &'static [u8],
    mut timer: Option<&mut StepTimer>,
) -> Flight {
    let mut flight = Flight {
        state: autopilot.state(),
        steps: 0,
        silent_steps: 0,
        last_t: 0.0,
        events: 0,
        alarms: AlarmCounters::default(),
    };
    let period_ms = period_ms(autopilot);
    let mut clock = timer.as_ref().map(|_| MonoClock::new());
    // Autopilot time of the first position, mission time of the last step (ms), the tick by
    // which the next step runs without a position, and the last position and velocity (ENU).
    let mut epoch: Option<u32> = None;
    let mut mission_ms: u32 = 0;
    let mut deadline: u64 = 0;
    let mut silent = false;
    let mut last_fix = (Vec3::zeros(), Vec3::zeros());
    let period_ticks = u64::from(period_ms) * cycles::TICKS_PER_MS;
    let first_silent_periods = timeout_periods(period_ms);
    loop {
        let due = deadline;
        let received = link.wait_position(|| match (&mut clock, epoch) {
            // No clock, or no mission clock yet (before the first position): wait on.
            (Some(c), Some(_)) => {
                let now = c.now();
                if now >= due {
                    return true;
                }
                // While the autopilot is silent, sleep to the deadline (in slices the 24-bit
                // SysTick cannot wrap twice in); otherwise poll, a position may come any time.
                if silent {
                    let left = (due - now).min(u64::from(cycles::MAX_SLEEP_TICKS));
                    sleep::sleep_ticks(u32::try_from(left).unwrap_or(cycles::MAX_SLEEP_TICKS));
                }
                false
            }
            _ => false,
        });
        // Silent steps keep to the grid of control periods on the companion's clock: mission
        // time advances one period per step, and a late wake-up only runs the next step sooner.
        let (fresh, t_ms) = match received {
            Some(p) => {
                let first = *epoch.get_or_insert(p.time_boot_ms);
                last_fix = (ned_to_enu([p.x, p.y, p.z]), ned_to_enu([p.vx, p.vy, p.vz]));
                let now = clock.as_mut().map_or(0, MonoClock::now);
                deadline =
                    now.saturating_add(u64::from(POSITION_TIMEOUT_MS) * cycles::TICKS_PER_MS);
                (true, p.time_boot_ms.wrapping_sub(first))
            }
            None => {
                let periods = if silent { 1 } else { first_silent_periods };
                deadline = due.saturating_add(period_ticks);
                flight.silent_steps = flight.silent_steps.saturating_add(1);
                (
                    false,
                    mission_ms.saturating_add(periods.saturating_mul(period_ms)),
                )
            }
        };
        silent = !fresh;
        mission_ms = t_ms;
        let t = t_ms as f32 / 1000.0;
        let mut input = StepInput::new(t, last_fix.0, last_fix.1);
        input.fresh = fresh;
        input.blob = blob;
        // The setpoint carries the autopilot's time of the step.
        let time_boot_ms = epoch.unwrap_or(0).wrapping_add(t_ms);

        if let Some(tm) = timer.as_deref_mut() {
            tm.start();
        }
        let out = autopilot.step(&input);
        if let Some(tm) = timer.as_deref_mut() {
            tm.stop();
        }
        flight.alarms.count(&out.alarms);
        flight.state = out.state;
        flight.last_t = t;

        if flight.steps.is_multiple_of(HEARTBEAT_EVERY) {
            link.send(&Message::Heartbeat(Heartbeat {
                custom_mode: out.state as u32,
                mav_type: MAV_TYPE_ONBOARD_CONTROLLER,
                autopilot: MAV_AUTOPILOT_INVALID,
                base_mode: 0,
                system_status: MAV_STATE_ACTIVE,
                mavlink_version: 3,
            }));
        }
        flight.steps = flight.steps.saturating_add(1);
        while let Some(event) = autopilot.pop_event() {
            defmt::info!("{}", event);
            let (sev, text) = event_line(&event);
            link.send(&Message::StatusText(StatusText::new(sev, text.as_str())));
            flight.events = flight.events.saturating_add(1);
        }
        let terminal = matches!(out.state, FlightState::Done | FlightState::Rejected);
        if terminal {
            let mut l = Line::<50>::new();
            l.str("END ").str(state_name(out.state)).str(" steps=");
            l.u64(u64::from(flight.steps));
            let sev = if out.state == FlightState::Done {
                severity::NOTICE
            } else {
                severity::CRITICAL
            };
            link.send(&Message::StatusText(StatusText::new(sev, l.as_str())));
        }
        link.send(&Message::SetPositionTargetLocalNed(
            SetPositionTargetLocalNed::velocity(
                time_boot_ms,
                SYSTEM_ID,
                AUTOPILOT_COMPONENT,
                enu_to_ned(&out.velocity_setpoint),
            ),
        ));
        link.flush();
        if terminal {
            return flight;
        }
    }
}

/// The mission's control period in whole milliseconds (at least 1).
fn period_ms(autopilot: &Autopilot) -> u32 {
    let ms = autopilot.mission().profile.period * 1000.0 + 0.5;
    if (1.0..=1000.0).contains(&ms) {
        ms as u32
    } else {
        10
    }
}

/// The end-of-flight report on the host's stderr, one `SORTIE key=value ...` line per topic.
fn report(flight: &Flight, link: &Link<CmsdkUart>, timer: Option<&StepTimer>) {
    let mut l = Line::<160>::new();
    l.str("SORTIE end state=").str(state_name(flight.state));
    l.str(" steps=").u64(u64::from(flight.steps));
    l.str(" silent_steps=").u64(u64::from(flight.silent_steps));
    l.str(" t=").f32(flight.last_t, 2);
    l.str(" events=").u64(u64::from(flight.events)).str("\n");
    stderr_line(l.as_bytes());

    let a = &flight.alarms;
    let mut l = Line::<160>::new();
    l.str("SORTIE alarms margin_steps=")
        .u64(u64::from(a.margin_steps));
    l.str(" margin_max=").str(margin_name(a.margin_max));
    l.str(" conflict_steps=").u64(u64::from(a.conflict_steps));
    l.str(" lost_link_steps=").u64(u64::from(a.lost_link_steps));
    l.str(" command_failed_steps=")
        .u64(u64::from(a.command_failed_steps))
        .str("\n");
    stderr_line(l.as_bytes());

    if let Some(tm) = timer {
        let mean = if tm.count > 0 {
            tm.total / u64::from(tm.count)
        } else {
            0
        };
        let mut l = Line::<160>::new();
        l.str("SORTIE step_ticks count=").u64(u64::from(tm.count));
        l.str(" min=")
            .u64(u64::from(if tm.count > 0 { tm.min } else { 0 }));
        l.str(" mean=").u64(mean);
        l.str(" max=").u64(u64::from(tm.max));
        l.str(" clock_hz=").u64(u64::from(cycles::CORE_CLOCK_HZ));
        l.str(" insns_per_tick=")
            .u64(u64::from(cycles::INSNS_PER_TICK))
            .str("\n");
        stderr_line(l.as_bytes());
    }

    let (hwm, region) = stack::high_water_mark();
    let mut l = Line::<160>::new();
    l.str("SORTIE stack hwm=").u64(hwm as u64);
    l.str(" region=").u64(region as u64).str("\n");
    stderr_line(l.as_bytes());

    let s = link.parser_stats();
    let mut l = Line::<160>::new();
    l.str("SORTIE link frames=").u64(u64::from(s.frames));
    l.str(" garbage=").u64(u64::from(s.garbage_bytes));
    l.str(" dropped=").u64(u64::from(s.dropped_frames));
    l.str(" heartbeats=").u64(u64::from(link.heartbeats));
    l.str(" io_errors=")
        .u64(u64::from(link.io_errors))
        .str("\n");
    stderr_line(l.as_bytes());
}

/// Writes bytes to the host's stderr over semihosting (lost if there is no host).
fn stderr_line(bytes: &[u8]) {
    if let Ok(mut e) = hio::hstderr() {
        let _ = e.write_all(bytes);
    }
}

/// Ends the program: exits QEMU (semihosting) with success or failure, or parks the core on
/// hardware without a debugger.
fn exit(success: bool) -> ! {
    debug::exit(if success {
        debug::EXIT_SUCCESS
    } else {
        debug::EXIT_FAILURE
    });
    loop {
        cortex_m::asm::wfi();
    }
}

/// Reports the panic's location over semihosting and exits QEMU with failure. The CI's panic
/// check asserts that nothing in the release ELF calls this.
#[panic_handler]
fn panic(info: &core::panic::PanicInfo<'_>) -> ! {
    cortex_m::interrupt::disable();
    let mut l = Line::<160>::new();
    l.str("SORTIE panic");
    if let Some(loc) = info.location() {
        l.str(" at ")
            .str(loc.file())
            .str(":")
            .u64(u64::from(loc.line()));
    }
    l.str("\n");
    stderr_line(l.as_bytes());
    exit(false)
}
