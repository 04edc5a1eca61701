//! Commands and failsafes: hold/resume, contingency switch, return to base, conflict logic.

use super::io::{Alarms, Command, MarginLevel};
use super::{Autopilot, FallbackCause, FlightState, StepInput};
use crate::events::EventKind;
use crate::geometry::{Vec2, Vec3, ZERO2, clampf};
use crate::mission::{self, FailsafeAction, Waypoint};
use crate::reference::Reference;
use crate::{replan, separation};

/// A fixed-wing leaves its hold when its ground track is within 25° of the leg (cos 25°).
pub const RESUME_HEADING_COS: f32 = 0.906;

impl Autopilot {
    pub(super) fn command(
        &mut self,
        c: Command,
        input: &StepInput<'_>,
        pos: &Vec3,
        _vel: &Vec3,
        alarms: &mut Alarms,
    ) {
        let t = input.t;
        let ok = match c {
            Command::ReverseLaunch => {
                if self.state == FlightState::PreFlight {
                    replan::reverse(&mut self.mission.route);
                    self.reference = Reference::new();
                    self.events.push(t, EventKind::LaunchReversed);
                    true
                } else {
                    false
                }
            }
            Command::VehicleLost(k) => self.contingency(k, input, pos),
            Command::Hold => {
                if self.is_flying_route() {
                    self.failsafe(
                        FailsafeAction::HoldOnCentreline,
                        t,
                        pos,
                        FallbackCause::Breach,
                    );
                    true
                } else {
                    false
                }
            }
            Command::Resume => {
                if self.state == FlightState::Hold && self.hold.is_some() {
                    self.resume_pending = true;
                    true
                } else {
                    false
                }
            }
            Command::ReturnToBase => {
                if matches!(
                    self.state,
                    FlightState::Follow | FlightState::Fallback | FlightState::Hold
                ) {
                    self.failsafe(FailsafeAction::ReturnToBase, t, pos, FallbackCause::Breach);
                    true
                } else {
                    false
                }
            }
        };
        if !ok {
            alarms.command_failed = true;
            self.events.push(t, EventKind::CommandRejected);
        }
    }

    pub(super) fn contingency(&mut self, k: u8, input: &StepInput<'_>, pos: &Vec3) -> bool {
        let t = input.t;
        if k >= 16 || k == self.mission.vehicle_id {
            return false;
        }
        self.lost |= 1u16 << k;
        if !matches!(
            self.state,
            FlightState::PreFlight
                | FlightState::Follow
                | FlightState::Fallback
                | FlightState::Hold
        ) {
            return false;
        }
        let index = self.mission.contingencies;
        let covered = index.covered & (1u16 << k) != 0;
        if !covered {
            self.events
                .push(t, EventKind::ContingencyMissing { lost: k });
            return false;
        }
        // Keep what the transit needs before the route buffer is overwritten.
        let dep = self.departure(t, pos);
        // Before launch the new route keeps the planned launch time (a held launch re-times
        // it when it goes); in flight it starts now.
        let preflight = self.state == FlightState::PreFlight;
        let t_start = match self.mission.route.first() {
            Some(w) if preflight => w.t,
            _ => t,
        };
        let profile = self.mission.profile;
        let loaded =
            mission::contingency_at(input.blob, &index, k, &profile, &mut self.mission.route);
        if !matches!(loaded, Ok(true)) {
            // Unreadable, foreign or failing the pre-flight checks: the schedule was validated
            // before it was copied, so the route being flown is intact; keep flying it.
            self.events
                .push(t, EventKind::ContingencyMissing { lost: k });
            return false;
        }
        let ok = replan::rotate_to_nearest(&mut self.mission.route, &dep.ahead.pos).is_ok()
            && replan::prefix_transit(&mut self.mission, &mut self.planner, &dep, t_start).is_ok();
        if !ok {
            // The route buffer may be partly overwritten: the only safe route left is home.
            self.events
                .push(t, EventKind::ContingencyMissing { lost: k });
            self.mission.route.clear();
            self.return_home(t, pos, None);
            return false;
        }
        let n = u16::try_from(self.mission.route.len()).unwrap_or(u16::MAX);
        self.events.push(
            t,
            EventKind::Contingency {
                lost: k,
                waypoints: n,
            },
        );
        self.reference = Reference::new();
        self.time_offset = 0.0;
        self.hold = None;
        if !preflight {
            self.set_state(t, FlightState::Follow);
        }
        true
    }

    /// A hold the breach failsafe chose ends by itself: once the vehicle has been back inside
    /// its corridor (margin below `Warning`) for [`super::BREACH_RESUME_S`] it resumes as on a
    /// `Resume` command; still outside after [`super::BREACH_HOLD_LIMIT_S`] it returns to base.
    pub(super) fn end_breach_hold(&mut self, t: f32, pos: &Vec3, level: MarginLevel) {
        let (FlightState::Hold, Some((_, since))) = (self.state, self.hold) else {
            self.breach_hold = false;
            self.inside_since = None;
            return;
        };
        if self.resume_pending {
            return;
        }
        match self.wait_out_breach(t, since, level) {
            BreachWait::Waiting => {}
            BreachWait::BackInside => self.resume_pending = true,
            BreachWait::OverLimit => {
                self.breach_hold = false;
                self.failsafe(FailsafeAction::ReturnToBase, t, pos, FallbackCause::Breach);
            }
        }
    }

    /// Where a breach being waited out since `since` (a hold, or a flight on) stands at `t`:
    /// back inside the corridor (margin below `Warning`) for [`super::BREACH_RESUME_S`]
    /// (logged as `BreachResume`), or still not after [`super::BREACH_HOLD_LIMIT_S`] (logged as
    /// `BreachLimit`).
    fn wait_out_breach(&mut self, t: f32, since: f32, level: MarginLevel) -> BreachWait {
        if level < MarginLevel::Warning {
            let inside = *self.inside_since.get_or_insert(t);
            if t - inside >= super::BREACH_RESUME_S - 1e-4 {
                self.events
                    .push(t, EventKind::BreachResume { held: t - since });
                self.inside_since = None;
                return BreachWait::BackInside;
            }
        } else {
            self.inside_since = None;
        }
        if t - since >= super::BREACH_HOLD_LIMIT_S {
            self.events.push(
                t,
                EventKind::BreachLimit {
                    breaches: self.breaches,
                },
            );
            return BreachWait::OverLimit;
        }
        BreachWait::Waiting
    }

    /// The breach failsafe chose the hold: a fixed-wing whose hold circle would use more than
    /// half the leg's tracking allowance `w − e_pos` flies on along its route instead (logged as
    /// [`EventKind::BreachFlyOn`]) and returns `true`. A circle centred on the centreline adds
    /// its radius to whatever error caused the breach; where the corridor is too narrow for it,
    /// following the centreline is the safer way back inside.
    pub(super) fn fly_on_if_hold_misfits(&mut self, t: f32) -> bool {
        let Some(radius) = super::hold::hold_radius(&self.mission.profile) else {
            return false;
        };
        let phase = self.reference_point(t).phase;
        let leg = usize::from(self.leg_index(phase));
        let half_width = self
            .mission
            .route
            .get(leg)
            .map_or(self.mission.budget.et1, |w| w.half_width);
        let allowance = half_width - self.mission.budget.e_pos;
        if radius <= 0.5 * allowance {
            return false;
        }
        self.events
            .push(t, EventKind::BreachFlyOn { radius, allowance });
        self.fly_on_since = Some(t);
        true
    }

    /// A breach flown on ends as a breach hold does: back inside the corridor (margin below
    /// `Warning`) for [`super::BREACH_RESUME_S`], the breach is over and a later one is handled
    /// afresh; still outside after [`super::BREACH_HOLD_LIMIT_S`], the vehicle returns to base.
    pub(super) fn end_breach_fly_on(&mut self, t: f32, pos: &Vec3, level: MarginLevel) {
        let Some(since) = self.fly_on_since else {
            return;
        };
        if !self.is_flying_route() {
            self.fly_on_since = None;
            self.inside_since = None;
            return;
        }
        match self.wait_out_breach(t, since, level) {
            BreachWait::Waiting => {}
            BreachWait::BackInside => {
                self.fly_on_since = None;
                self.breach_handled = false;
            }
            BreachWait::OverLimit => {
                self.fly_on_since = None;
                self.failsafe(FailsafeAction::ReturnToBase, t, pos, FallbackCause::Breach);
            }
        }
    }

    /// Leaves a hold after a `Resume` command: at once for a hover-capable vehicle; for a
    /// fixed-wing once its own ground track points along the leg (within
    /// [`RESUME_HEADING_COS`]), which on the hold circle happens once a lap near the entry
    /// point. Resuming mid-circle would point it the wrong way. The route is re-timed by the
    /// length of the hold.
    pub(super) fn try_resume(&mut self, t: f32) {
        let (FlightState::Hold, true, Some((_, since))) =
            (self.state, self.resume_pending, self.hold)
        else {
            return;
        };
        let p = &self.mission.profile;
        let aligned = if p.hover || p.vmin <= 0.0 || p.amax <= 0.0 {
            true
        } else {
            let track = self.est.1.xy();
            let speed = track.norm();
            self.hold_leg == ZERO2
                || (speed > 0.5 * p.vmin && track.dot(&self.hold_leg) >= RESUME_HEADING_COS * speed)
        };
        if aligned {
            self.resume_pending = false;
            self.time_offset += t - since;
            self.hold = None;
            self.breach_handled = false;
            self.breach_hold = false;
            self.set_state(t, FlightState::Follow);
        }
    }

    /// Where the vehicle leaves its route now (for a transit or the return).
    pub(super) fn departure(&mut self, t: f32, pos: &Vec3) -> replan::Departure {
        let phase = self.reference_point(t).phase;
        let leg = usize::from(self.leg_index(phase));
        let route = &self.mission.route;
        let (ahead, half_width, heading) = match (route.get(leg), route.get(leg + 1)) {
            (Some(a), Some(b)) => (*b, a.half_width, heading_of(a, b)),
            (Some(a), None) => (*a, a.half_width, ZERO2),
            _ => (
                Waypoint {
                    pos: *pos,
                    t,
                    speed: 0.0,
                    half_width: self.mission.budget.et1,
                },
                self.mission.budget.et1,
                ZERO2,
            ),
        };
        let z = if self.z_cmd.is_finite() {
            self.z_cmd
        } else {
            pos.z
        };
        replan::Departure {
            pos: *pos,
            ahead,
            heading,
            half_width,
            z: clampf(
                z,
                self.mission.profile.alt_min,
                self.mission.profile.alt_max,
            ),
        }
    }

    /// Carries out a failsafe action.
    pub(super) fn failsafe(
        &mut self,
        action: FailsafeAction,
        t: f32,
        pos: &Vec3,
        cause: FallbackCause,
    ) {
        match action {
            FailsafeAction::HoldOnCentreline => {
                if self.state == FlightState::Hold {
                    return;
                }
                let r = self.reference_point(t);
                let leg = usize::from(self.leg_index(r.phase));
                let route = &self.mission.route;
                let point = match (route.get(leg), route.get(leg + 1)) {
                    (Some(a), Some(b)) => crate::geometry::closest_on_segment(pos, &a.pos, &b.pos),
                    _ => r.pos,
                };
                let heading = match (route.get(leg), route.get(leg + 1)) {
                    (Some(a), Some(b)) => heading_of(a, b),
                    _ => Vec2::new(0.0, 1.0),
                };
                self.enter_hold_circle(pos, &point, &heading);
                self.hold = Some((point, t));
                self.resume_pending = false;
                self.set_state(t, FlightState::Hold);
            }
            FailsafeAction::ClimbToFallback => {
                self.fallback = cause;
                self.clear_since = None;
                self.set_state(t, FlightState::Fallback);
            }
            FailsafeAction::ReturnToBase => {
                let r = self.reference_point(t);
                let leg = usize::from(self.leg_index(r.phase));
                self.return_home(t, pos, Some(leg));
            }
        }
    }

    /// Plans and enters the return to base. If no return can be planned, a vehicle following its
    /// route keeps following it (it ends at the base); otherwise it holds where it is.
    pub(super) fn return_home(&mut self, t: f32, pos: &Vec3, leg: Option<usize>) {
        let route = &self.mission.route;
        let (ahead, hw, heading) = match leg.and_then(|i| Some((route.get(i)?, route.get(i + 1)?)))
        {
            Some((a, b)) => (*b, a.half_width, heading_of(a, b)),
            None => (
                Waypoint {
                    pos: *pos,
                    t,
                    speed: 0.0,
                    half_width: self.mission.budget.et1,
                },
                self.mission.budget.et1,
                ZERO2,
            ),
        };
        let z = if self.z_cmd.is_finite() {
            self.z_cmd
        } else {
            pos.z
        };
        let z = clampf(
            z,
            self.mission.profile.alt_min,
            self.mission.profile.alt_max,
        );
        // Work on a copy of the route header so a failure can fall back to holding.
        let saved_first = self.mission.route.first().copied();
        match replan::return_to_base(
            &mut self.mission,
            &mut self.planner,
            pos,
            &ahead,
            hw,
            heading,
            z,
            t,
        ) {
            Ok((nodes, length)) => {
                self.events
                    .push(t, EventKind::ReturnPlanned { nodes, length });
                self.reference = Reference::new();
                self.time_offset = 0.0;
                self.hold = None;
                self.fallback = FallbackCause::Off;
                self.set_state(t, FlightState::Return);
            }
            Err(_) if self.mission.route.len() >= 2 && self.is_flying_route() => {
                // The route being flown is intact and ends at the base: keep flying it. Its
                // corridor is planned, flyable and clear of the buffered obstacles; a circle
                // where the vehicle happens to be is none of that (a fixed-wing's may not fit,
                // and on dead reckoning it circles a drifting estimate).
                self.events.push(t, EventKind::ReturnFailed);
                self.return_refused = self.link_lost;
            }
            Err(_) => {
                self.events.push(t, EventKind::ReturnFailed);
                // return_to_base only rewrites the route after a path was found, so on error the
                // route is intact, unless the path did not fit; then hold where we are.
                if self.mission.route.len() < 2 {
                    self.mission.route.clear();
                    let w = Waypoint {
                        pos: Vec3::new(pos.x, pos.y, z),
                        t,
                        speed: 0.0,
                        half_width: saved_first.map_or(self.mission.budget.et1, |w| w.half_width),
                    };
                    let _ = self.mission.route.push(w);
                    let _ = self.mission.route.push(Waypoint { t: t + 1.0, ..w });
                }
                self.hold = Some((Vec3::new(pos.x, pos.y, z), t));
                self.resume_pending = false;
                self.enter_hold_circle(pos, &Vec3::new(pos.x, pos.y, z), &ZERO2);
                self.set_state(t, FlightState::Hold);
            }
        }
    }

    /// Conflict → fallback layer and back. Two vehicles running this same core see the same
    /// conflict; if both changed layer they could meet again there. So the vehicle with the
    /// higher id yields first; the other yields too only if the conflict is still predicted
    /// within half the horizon and the other is not changing altitude (it did not move, e.g.
    /// it has no working core). Were both to climb at once, they would meet at the fallback
    /// layer.
    pub(super) fn separation_logic(
        &mut self,
        t: f32,
        conflict: bool,
        clear: bool,
        approach: Option<separation::Approach>,
    ) {
        let yields = approach.is_some_and(|a| {
            a.vehicle < self.mission.vehicle_id
                || (a.after <= 0.5 * self.mission.failsafe.horizon && !a.changing_layer)
        });
        match (self.state, self.fallback) {
            (FlightState::Follow, _) if conflict && yields => {
                if let Some(a) = approach {
                    self.events.push(
                        t,
                        EventKind::ConflictPredicted {
                            vehicle: a.vehicle,
                            distance: a.distance,
                        },
                    );
                }
                self.fallback = FallbackCause::Conflict;
                self.clear_since = None;
                self.set_state(t, FlightState::Fallback);
            }
            (FlightState::Fallback, FallbackCause::Conflict) => {
                if !clear {
                    self.clear_since = None;
                } else {
                    let since = *self.clear_since.get_or_insert(t);
                    if t - since >= self.mission.failsafe.clear_time {
                        self.events.push(t, EventKind::ConflictCleared);
                        self.fallback = FallbackCause::Off;
                        self.clear_since = None;
                        self.set_state(t, FlightState::Follow);
                    }
                }
            }
            _ => {}
        }
    }
}

/// The horizontal direction of the leg `a → b` (not normalised).
impl Autopilot {
    /// Sets up the fixed-wing hold circle about `centre` for a vehicle at `pos` on a leg of
    /// direction `heading` (zero where there is none): the circle turns the way the vehicle
    /// is already turning about the centre (anticlockwise when it is on the centre), and its
    /// clocked entry angle `a0` is where that direction equals the heading.
    fn enter_hold_circle(&mut self, pos: &Vec3, centre: &Vec3, heading: &Vec2) {
        let rel = pos.xy() - centre.xy();
        let v = self.est.1.xy();
        let turn = rel.x * v.y - rel.y * v.x;
        self.hold_dir = if turn < 0.0 { -1.0 } else { 1.0 };
        let n = heading.norm();
        self.hold_leg = if n > 0.0 && n.is_finite() {
            heading / n
        } else {
            ZERO2
        };
        // Direction dir·(−sin a, cos a) equals the heading at a0.
        self.hold_angle = if self.hold_leg == ZERO2 {
            0.0
        } else {
            libm::atan2f(-self.hold_dir * heading.x, self.hold_dir * heading.y)
        };
    }
}

/// Where a breach being waited out stands.
enum BreachWait {
    /// Neither back inside long enough nor over the limit.
    Waiting,
    /// Back inside the corridor for `BREACH_RESUME_S`.
    BackInside,
    /// Still not back after `BREACH_HOLD_LIMIT_S`.
    OverLimit,
}

fn heading_of(a: &Waypoint, b: &Waypoint) -> Vec2 {
    b.pos.xy() - a.pos.xy()
}
