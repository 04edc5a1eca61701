//! Text of the `STATUSTEXT` lines and the end-of-flight report, without `core::fmt`.

use sortie_core::autopilot::{FlightState, MarginLevel};
use sortie_core::events::{Event, EventKind};
use sortie_core::mavlink::{STATUSTEXT_LEN, severity};

use crate::text::Line;

/// A `STATUSTEXT`-sized line.
pub type StatusLine = Line<STATUSTEXT_LEN>;

/// Short name of a state.
pub fn state_name(s: FlightState) -> &'static str {
    match s {
        FlightState::PreFlight => "PreFlight",
        FlightState::Rejected => "Rejected",
        FlightState::Follow => "Follow",
        FlightState::Hold => "Hold",
        FlightState::Fallback => "Fallback",
        FlightState::Return => "Return",
        FlightState::Done => "Done",
        _ => "?",
    }
}

/// Short name of a margin level.
pub fn margin_name(m: MarginLevel) -> &'static str {
    match m {
        MarginLevel::Normal => "normal",
        MarginLevel::Caution => "caution",
        MarginLevel::Warning => "warning",
        MarginLevel::Breach => "breach",
    }
}

/// The `STATUSTEXT` severity and text of one logged event, e.g. `t=12.34 Follow>Hold`.
pub fn event_line(e: &Event) -> (u8, StatusLine) {
    let mut l = StatusLine::new();
    l.str("t=").f32(e.t, 2).str(" ");
    let sev = match e.kind {
        EventKind::State { from, to } => {
            l.str(state_name(from)).str(">").str(state_name(to));
            match to {
                FlightState::Rejected => severity::CRITICAL,
                FlightState::Hold | FlightState::Fallback | FlightState::Return => {
                    severity::WARNING
                }
                _ => severity::INFO,
            }
        }
        EventKind::Margin { level, usage } => {
            l.str("margin ").str(margin_name(level)).str(" use=");
            l.f32(usage, 2);
            match level {
                MarginLevel::Normal => severity::INFO,
                MarginLevel::Caution => severity::NOTICE,
                MarginLevel::Warning => severity::WARNING,
                MarginLevel::Breach => severity::CRITICAL,
            }
        }
        EventKind::ConflictPredicted { vehicle, distance } => {
            l.str("conflict v").u64(u64::from(vehicle)).str(" d=");
            l.f32(distance, 1);
            severity::WARNING
        }
        EventKind::ConflictCleared => {
            l.str("conflict cleared");
            severity::INFO
        }
        EventKind::Layer { altitude } => {
            l.str("layer ").f32(altitude, 1);
            severity::NOTICE
        }
        EventKind::LaunchReversed => {
            l.str("launch reversed");
            severity::NOTICE
        }
        EventKind::Contingency { lost, waypoints } => {
            l.str("contingency lost=").u64(u64::from(lost));
            l.str(" wp=").u64(u64::from(waypoints));
            severity::WARNING
        }
        EventKind::ContingencyMissing { lost } => {
            l.str("no contingency lost=").u64(u64::from(lost));
            severity::ERROR
        }
        EventKind::LinkLost => {
            l.str("link lost");
            severity::WARNING
        }
        EventKind::LinkRestored => {
            l.str("link restored");
            severity::INFO
        }
        EventKind::FixRejected { distance } => {
            l.str("fix rejected d=");
            l.f32(distance, 1);
            severity::WARNING
        }
        EventKind::ClockAdopted { jump } => {
            l.str("clock adopted jump=");
            l.f32(jump, 2);
            severity::WARNING
        }
        EventKind::BreachResume { held } => {
            l.str("breach resume held=");
            l.f32(held, 1);
            severity::NOTICE
        }
        EventKind::BreachFlyOn { radius, allowance } => {
            l.str("breach fly on r=");
            l.f32(radius, 2).str(" allow=");
            l.f32(allowance, 2);
            severity::WARNING
        }
        EventKind::BreachLimit { breaches } => {
            l.str("breach limit n=").u64(u64::from(breaches));
            severity::WARNING
        }
        EventKind::ReturnPlanned { nodes, length } => {
            l.str("return nodes=").u64(u64::from(nodes)).str(" len=");
            l.f32(length, 0);
            severity::WARNING
        }
        EventKind::ReturnFailed => {
            l.str("return failed");
            severity::ERROR
        }
        EventKind::CommandRejected => {
            l.str("command rejected");
            severity::NOTICE
        }
        _ => {
            l.str("event");
            severity::INFO
        }
    };
    (sev, l)
}

/// Alarm counters over the flight (steps with each alarm raised), as the simulator counts them.
#[derive(Debug, Default, Clone, Copy)]
pub struct AlarmCounters {
    /// Steps with the margin above normal.
    pub margin_steps: u32,
    /// Highest margin level seen.
    pub margin_max: MarginLevel,
    /// Steps with a predicted conflict.
    pub conflict_steps: u32,
    /// Steps with the link declared lost.
    pub lost_link_steps: u32,
    /// Steps with a failed command.
    pub command_failed_steps: u32,
}

impl AlarmCounters {
    /// Counts one step's alarms.
    pub fn count(&mut self, a: &sortie_core::autopilot::Alarms) {
        if a.margin != MarginLevel::Normal {
            self.margin_steps = self.margin_steps.saturating_add(1);
            self.margin_max = self.margin_max.max(a.margin);
        }
        if a.conflict {
            self.conflict_steps = self.conflict_steps.saturating_add(1);
        }
        if a.lost_link {
            self.lost_link_steps = self.lost_link_steps.saturating_add(1);
        }
        if a.command_failed {
            self.command_failed_steps = self.command_failed_steps.saturating_add(1);
        }
    }
}
