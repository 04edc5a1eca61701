//! Firmware in the loop, host side: this process plays the autopilot and the vehicle for the
//! real firmware binary running in QEMU, lock-step over MAVLink 2 on the emulated UART.
//!
//! One vehicle is flown by [`fly`] with the same models and the same order of operations as
//! [`crate::fleet::run`] (vehicle model, wind, GPS error, all from the run's seed), but the
//! velocity setpoint of every control period comes from a [`Controller`]:
//!
//! * [`Firmware`]: the firmware over a byte stream (QEMU's `-serial tcp:` socket). One exchange
//!   per control period: the host sends `HEARTBEAT` (once per second) + `LOCAL_POSITION_NED`
//!   (`time_boot_ms` = the autopilot's boot offset + the step's time; the firmware counts
//!   mission time from the first one) in one write, and
//!   reads until the firmware's `SET_POSITION_TARGET_LOCAL_NED` for that time, collecting the
//!   `STATUSTEXT` lines before it (state changes `t=.. A>B`, alarms, and `END <state>` last).
//! * [`InProcess`]: the same core `Autopilot` called directly, the pure-host reference.
//!
//! Both see exactly the same inputs (`f32` positions survive MAVLink unchanged; ENU ↔ NED is a
//! permutation with a sign), so [`compare`] of the two tracks measures whether the binary on the
//! MCU computes what the host build computes.

use std::io::{Read, Write};
use std::time::{Duration, Instant};

use sortie_core::Vec3;
use sortie_core::autopilot::{Autopilot, FlightState, StepInput};
use sortie_core::mavlink::ned::{enu_to_ned, ned_to_enu};
use sortie_core::mavlink::{
    self, Header, Heartbeat, LocalPositionNed, MAX_FRAME_LEN, Message, Parser,
};
use sortie_core::mission::Mission;

use crate::SimConfig;
use crate::gps::GpsError;
use crate::math::{V3, from_f32, norm, scale, sub, to_f32};
use crate::route::RouteGeometry;
use crate::seed::vehicle_rng;
use crate::vehicle::{VehicleLimits, VehicleState};
use crate::wind::WindState;
use crate::world::World;

/// System id the host uses as the autopilot.
pub const AUTOPILOT_SYSTEM: u8 = 1;
/// `MAV_COMP_ID_AUTOPILOT1`.
pub const AUTOPILOT_COMPONENT: u8 = 1;

/// Why a firmware-in-the-loop flight failed.
#[derive(Debug, thiserror::Error)]
pub enum FilError {
    /// The control period is not a whole number of milliseconds (MAVLink time is in ms).
    #[error("control period {0} s is not a whole number of milliseconds")]
    PeriodNotWholeMs(f64),
    /// The byte stream to the firmware failed.
    #[error("link to the firmware at step {step}: {source}")]
    Io {
        /// Control step.
        step: u64,
        /// The I/O error.
        source: std::io::Error,
    },
    /// The firmware closed the link before answering.
    #[error("the firmware closed the link at step {step} without a setpoint")]
    Closed {
        /// Control step.
        step: u64,
    },
    /// The firmware answered a different step (the lock-step broke).
    #[error("step {step}: setpoint for time_boot_ms {got}, expected {expected}")]
    OutOfStep {
        /// Control step.
        step: u64,
        /// The setpoint's time.
        got: u32,
        /// The time that was sent.
        expected: u32,
    },
    /// The firmware's setpoint is not a velocity-only setpoint in `MAV_FRAME_LOCAL_NED`.
    #[error(
        "step {step}: setpoint type_mask {type_mask:#06x} frame {frame} is not velocity-only LOCAL_NED"
    )]
    BadSetpoint {
        /// Control step.
        step: u64,
        /// Its type mask.
        type_mask: u16,
        /// Its coordinate frame.
        frame: u8,
    },
    /// The whole flight took longer than allowed.
    #[error("flight not finished after {0:?} of wall time")]
    Timeout(Duration),
}

/// What a controller answered for one control period.
#[derive(Debug, Clone, PartialEq)]
pub struct Reply {
    /// Velocity setpoint, ENU m/s.
    pub velocity_setpoint: Vec3,
    /// The controller's state after the step.
    pub state: FlightState,
    /// Status lines sent in this period (firmware) or events logged (in process).
    pub texts: Vec<String>,
}

/// One control period's decision maker: the firmware over MAVLink, or the core in process.
pub trait Controller {
    /// One step at `time_ms` with the estimate (ENU position, m; velocity, m/s).
    fn step(
        &mut self,
        step: u64,
        time_ms: u32,
        position: Vec3,
        velocity: Vec3,
    ) -> Result<Reply, FilError>;

    /// One step at `time_ms` without a position: the autopilot has gone silent. The firmware
    /// runs it by itself on its own clock after [`mavlink::POSITION_TIMEOUT_MS`], then every
    /// control period; nothing is sent, the setpoint for `time_ms` is awaited.
    fn silent(&mut self, step: u64, time_ms: u32) -> Result<Reply, FilError>;
}

/// The core's `Autopilot` called in process: the pure-host reference.
#[derive(Debug)]
pub struct InProcess {
    autopilot: Box<Autopilot>,
    blob: Vec<u8>,
    /// The last position and velocity given (what the firmware keeps for a silent step).
    last_fix: (Vec3, Vec3),
    /// Autopilot time of the first position, ms: the mission clock counts from it, as the
    /// firmware's does.
    epoch: Option<u32>,
}

impl InProcess {
    /// Pre-flight checks `blob` exactly as the firmware does (`Autopilot::from_blob`).
    pub fn new(blob: Vec<u8>) -> Self {
        Self {
            autopilot: Box::new(Autopilot::from_blob(&blob)),
            blob,
            last_fix: (Vec3::zeros(), Vec3::zeros()),
            epoch: None,
        }
    }

    /// Mission time of the autopilot's `time_ms`, s.
    fn mission_time(&self, time_ms: u32) -> f32 {
        time_ms.wrapping_sub(self.epoch.unwrap_or(time_ms)) as f32 / 1000.0
    }

    /// One core step at the autopilot's `time_ms` with the last fix kept, fresh or not.
    fn run(&mut self, time_ms: u32, fresh: bool) -> Reply {
        let (position, velocity) = self.last_fix;
        let mut input = StepInput::new(self.mission_time(time_ms), position, velocity);
        input.fresh = fresh;
        input.blob = &self.blob;
        let out = self.autopilot.step(&input);
        let mut texts = Vec::new();
        while let Some(e) = self.autopilot.pop_event() {
            texts.push(format!("{e:?}"));
        }
        Reply {
            velocity_setpoint: out.velocity_setpoint,
            state: out.state,
            texts,
        }
    }
}

impl Controller for InProcess {
    fn step(
        &mut self,
        _step: u64,
        time_ms: u32,
        position: Vec3,
        velocity: Vec3,
    ) -> Result<Reply, FilError> {
        self.last_fix = (position, velocity);
        self.epoch.get_or_insert(time_ms);
        Ok(self.run(time_ms, true))
    }

    fn silent(&mut self, _step: u64, time_ms: u32) -> Result<Reply, FilError> {
        Ok(self.run(time_ms, false))
    }
}

/// The firmware at the other end of a byte stream (QEMU's serial socket).
#[derive(Debug)]
pub struct Firmware<S> {
    stream: S,
    parser: Parser,
    sequence: u8,
    state: FlightState,
    /// Round-trip time of each exchange (send → setpoint received).
    pub round_trips: Vec<Duration>,
    /// Every status line received, with the step it came in.
    pub log: Vec<(u64, String)>,
    /// Candidate frames the host's parser dropped (should stay 0 on a clean link).
    pub dropped_frames: u32,
}

impl<S: Read + Write> Firmware<S> {
    /// A link over `stream` (for TCP: set `TCP_NODELAY` first, or each exchange costs ~45 ms).
    pub fn new(stream: S) -> Self {
        Self {
            stream,
            parser: Parser::new(),
            sequence: 0,
            state: FlightState::PreFlight,
            round_trips: Vec::new(),
            log: Vec::new(),
            dropped_frames: 0,
        }
    }

    fn frame(&mut self, m: &Message, out: &mut Vec<u8>) {
        let h = Header {
            sequence: self.sequence,
            system_id: AUTOPILOT_SYSTEM,
            component_id: AUTOPILOT_COMPONENT,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let mut buf = [0u8; MAX_FRAME_LEN];
        // Every message of the codec fits a MAX_FRAME_LEN buffer.
        if let Ok(n) = mavlink::encode(&h, m, &mut buf) {
            out.extend_from_slice(&buf[..n]);
        }
    }
}

/// The state a status line announces: `t=.. A>B` (a state change) or `END B`.
pub fn state_in_text(text: &str) -> Option<FlightState> {
    let name = if let Some(rest) = text.strip_prefix("END ") {
        rest.split_whitespace().next()?
    } else {
        let change = text.split_whitespace().nth(1)?;
        change.split_once('>')?.1
    };
    Some(match name {
        "PreFlight" => FlightState::PreFlight,
        "Rejected" => FlightState::Rejected,
        "Follow" => FlightState::Follow,
        "Hold" => FlightState::Hold,
        "Fallback" => FlightState::Fallback,
        "Return" => FlightState::Return,
        "Done" => FlightState::Done,
        _ => return None,
    })
}

impl<S: Read + Write> Controller for Firmware<S> {
    fn step(
        &mut self,
        step: u64,
        time_ms: u32,
        position: Vec3,
        velocity: Vec3,
    ) -> Result<Reply, FilError> {
        let mut out = Vec::with_capacity(64);
        if step.is_multiple_of(100) {
            let hb = Message::Heartbeat(Heartbeat {
                custom_mode: 0,
                mav_type: 1,   // MAV_TYPE_FIXED_WING
                autopilot: 12, // MAV_AUTOPILOT_PX4
                base_mode: 0x80 | 0x01,
                system_status: 4,
                mavlink_version: 3,
            });
            self.frame(&hb, &mut out);
        }
        let [x, y, z] = enu_to_ned(&position);
        let [vx, vy, vz] = enu_to_ned(&velocity);
        let pos = Message::LocalPositionNed(LocalPositionNed {
            time_boot_ms: time_ms,
            x,
            y,
            z,
            vx,
            vy,
            vz,
        });
        self.frame(&pos, &mut out);
        let sent = Instant::now();
        self.stream
            .write_all(&out)
            .and_then(|()| self.stream.flush())
            .map_err(|source| FilError::Io { step, source })?;
        let reply = self.receive(step, time_ms)?;
        self.round_trips.push(sent.elapsed());
        Ok(reply)
    }

    fn silent(&mut self, step: u64, time_ms: u32) -> Result<Reply, FilError> {
        self.receive(step, time_ms)
    }
}

impl<S: Read + Write> Firmware<S> {
    /// Reads until the setpoint for `time_ms`, collecting the status lines before it.
    fn receive(&mut self, step: u64, time_ms: u32) -> Result<Reply, FilError> {
        let mut texts = Vec::new();
        let mut chunk = [0u8; 256];
        loop {
            while let Some(r) = self.parser.poll() {
                let Ok(rx) = r else {
                    self.dropped_frames += 1;
                    continue;
                };
                match rx.message {
                    Message::StatusText(st) => {
                        let text = st.as_str().to_owned();
                        if let Some(s) = state_in_text(&text) {
                            self.state = s;
                        }
                        self.log.push((step, text.clone()));
                        texts.push(text);
                    }
                    Message::SetPositionTargetLocalNed(sp) => {
                        if sp.time_boot_ms != time_ms {
                            return Err(FilError::OutOfStep {
                                step,
                                got: sp.time_boot_ms,
                                expected: time_ms,
                            });
                        }
                        if sp.type_mask != mavlink::type_mask::VELOCITY_ONLY
                            || sp.coordinate_frame != mavlink::mav_frame::LOCAL_NED
                        {
                            return Err(FilError::BadSetpoint {
                                step,
                                type_mask: sp.type_mask,
                                frame: sp.coordinate_frame,
                            });
                        }
                        return Ok(Reply {
                            velocity_setpoint: ned_to_enu([sp.vx, sp.vy, sp.vz]),
                            state: self.state,
                            texts,
                        });
                    }
                    _ => {}
                }
            }
            let n = self
                .stream
                .read(&mut chunk)
                .map_err(|source| FilError::Io { step, source })?;
            if n == 0 {
                return Err(FilError::Closed { step });
            }
            for &b in &chunk[..n] {
                self.parser.push(b);
            }
        }
    }
}

/// The autopilot's side of the link in a flight in the loop.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct AutopilotLink {
    /// The autopilot's `time_boot_ms` at the first control step: it booted this long before
    /// the mission starts (the companion's mission clock must not count from the boot).
    pub boot_ms: u32,
    /// Mission time (s) from which the link is cut for good, at the first step at or after it:
    /// the autopilot sends no more positions and holds the last setpoint, while the companion
    /// steps by itself, first [`mavlink::POSITION_TIMEOUT_MS`] after the last position
    /// (rounded down to whole control periods), then every period ([`Controller::silent`]).
    pub cut_at: Option<f64>,
}

/// One flown track and what happened on it.
#[derive(Debug, Clone, PartialEq)]
pub struct Flight {
    /// True position at the start of every control step, ENU m.
    pub track: Vec<V3>,
    /// Velocity setpoint of every step, ENU m/s.
    pub setpoints: Vec<Vec3>,
    /// Final state of the controller.
    pub final_state: FlightState,
    /// Steps flown (exchanges).
    pub steps: u64,
    /// Minimum clearance to the true obstacles while airborne, m (the world's cap if none near).
    pub min_clearance: f64,
    /// Status lines / events, with the step they came in.
    pub texts: Vec<(u64, String)>,
    /// Wall time of the whole flight.
    pub wall: Duration,
    /// Steps the controller ran without a position (after a cut link).
    pub silent_steps: u64,
}

impl Flight {
    /// Whether the route was completed.
    pub fn completed(&self) -> bool {
        self.final_state == FlightState::Done
    }

    /// Whether the vehicle ever touched a true obstacle.
    pub fn touched(&self) -> bool {
        self.min_clearance <= 0.0
    }
}

/// Flies `mission` with `controller` over `world`, lock-step at the mission's control period,
/// until the controller reports `Done` or `Rejected`, or `extra_time` after the planned end.
/// `wall_limit` bounds the wall time (a firmware that stops answering cannot hang the host
/// longer than the stream's own read timeout plus this).
///
/// `link` says when the autopilot booted and whether its link is cut (see [`AutopilotLink`]).
pub fn fly(
    mission: &Mission,
    world: &World,
    config: &SimConfig,
    controller: &mut dyn Controller,
    wall_limit: Duration,
    link: &AutopilotLink,
) -> Result<Flight, FilError> {
    let p = &mission.profile;
    let dt = f64::from(p.period);
    let period_ms = (dt * 1000.0).round();
    if !(period_ms >= 1.0 && (dt * 1000.0 - period_ms).abs() < 1e-6) {
        return Err(FilError::PeriodNotWholeMs(dt));
    }
    let period_ms = period_ms as u32;
    let limits = VehicleLimits {
        vmin: f64::from(p.vmin),
        vmax: f64::from(p.vmax),
        amax: f64::from(p.amax),
        tau_v: f64::from(p.tau_v),
        hover: p.hover,
    };
    let route =
        RouteGeometry::from_waypoints(&mission.route, crate::fleet::DEFAULT_CROSS_TRACK_CAP);
    let mut rng = vehicle_rng(config.seed, 0);
    let mut gps = GpsError::new(&config.gps, dt, &mut rng);
    let mut wind = WindState::new(&config.wind, dt, &mut rng);
    let pts = route.points();
    let start = pts.first().copied().unwrap_or([0.0; 3]);
    let heading = pts
        .iter()
        .find(|q| norm(sub(**q, start)) > 1e-6)
        .map_or([1.0, 0.0, 0.0], |q| {
            let d = sub(*q, start);
            scale(d, 1.0 / norm(d))
        });
    let speed0 = mission.route.first().map_or(0.0, |w| f64::from(w.speed));
    let mut truth = VehicleState::new(start, scale(heading, speed0), heading, &limits);
    let planned_end = route.times().last().copied().unwrap_or(0.0);
    let steps_max = ((planned_end + config.extra_time.max(0.0)) / dt)
        .ceil()
        .max(0.0) as u64
        + 1;

    let began = Instant::now();
    let mut flight = Flight {
        track: Vec::new(),
        setpoints: Vec::new(),
        final_state: FlightState::PreFlight,
        steps: 0,
        min_clearance: world.cap(),
        texts: Vec::new(),
        wall: Duration::ZERO,
        silent_steps: 0,
    };
    let mut airborne = false;
    let mut ground_velocity = [0.0; 3];
    // First step without a position, and the first the companion then runs by itself.
    let cut = link.cut_at.map(|t| ((t / dt).ceil().max(1.0)) as u64);
    let first_silent = cut.map(|c| c - 1 + u64::from(mavlink::timeout_periods(period_ms)));
    for k in 0..steps_max {
        if began.elapsed() > wall_limit {
            return Err(FilError::Timeout(wall_limit));
        }
        let t = k as f64 * dt;
        let e = gps.error();
        let pos = truth.position;
        let estimate = [pos[0] + e[0], pos[1] + e[1], pos[2] + e[2]];
        let velocity = if airborne { ground_velocity } else { [0.0; 3] };
        let time_ms = u32::try_from(k * u64::from(period_ms))
            .unwrap_or(u32::MAX)
            .wrapping_add(link.boot_ms);
        let reply = match (cut, first_silent) {
            (Some(_), Some(f)) if k >= f => {
                flight.silent_steps += 1;
                controller.silent(k, time_ms)?
            }
            // Nothing is exchanged: the autopilot holds the last setpoint.
            (Some(c), _) if k >= c => Reply {
                velocity_setpoint: flight.setpoints.last().copied().unwrap_or_else(Vec3::zeros),
                state: flight.final_state,
                texts: Vec::new(),
            },
            _ => controller.step(k, time_ms, to_f32(estimate), to_f32(velocity))?,
        };
        flight.steps = k + 1;
        flight.track.push(pos);
        flight.setpoints.push(reply.velocity_setpoint);
        flight.final_state = reply.state;
        flight.texts.extend(reply.texts.into_iter().map(|s| (k, s)));
        match reply.state {
            FlightState::PreFlight => continue,
            FlightState::Done | FlightState::Rejected => break,
            _ => {}
        }
        if !airborne {
            airborne = true;
            ground_velocity = truth.ground_velocity(wind.wind(&config.wind));
        }
        flight.min_clearance = flight.min_clearance.min(world.clearance([pos[0], pos[1]]));
        let w = wind.wind(&config.wind);
        truth.step(from_f32(reply.velocity_setpoint), w, dt, &limits);
        wind.step(&config.wind, t + dt, dt, ground_velocity, &mut rng);
        ground_velocity = truth.ground_velocity(wind.wind(&config.wind));
        gps.step(&mut rng);
    }
    flight.wall = began.elapsed();
    Ok(flight)
}

/// How far two flights of the same blob and seed are apart.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackDifference {
    /// Largest distance between the two true positions at the same step, m.
    pub max_position: f64,
    /// Largest difference of the velocity setpoints at the same step, m/s.
    pub max_setpoint: f64,
    /// Steps of the first and of the second flight.
    pub steps: (u64, u64),
    /// Whether both ended in the same state.
    pub same_end: bool,
}

impl TrackDifference {
    /// Whether the flights agree within `tolerance` metres, step for step, to the same end.
    pub fn within(&self, tolerance: f64) -> bool {
        self.same_end && self.steps.0 == self.steps.1 && self.max_position <= tolerance
    }
}

/// Compares two flights step by step (over the steps both have).
pub fn compare(a: &Flight, b: &Flight) -> TrackDifference {
    let max_position = a
        .track
        .iter()
        .zip(&b.track)
        .map(|(p, q)| norm(sub(*p, *q)))
        .fold(0.0, f64::max);
    let max_setpoint = a
        .setpoints
        .iter()
        .zip(&b.setpoints)
        .map(|(u, v)| norm(sub(from_f32(*u), from_f32(*v))))
        .fold(0.0, f64::max);
    TrackDifference {
        max_position,
        max_setpoint,
        steps: (a.steps, b.steps),
        same_end: a.final_state == b.final_state,
    }
}

/// A demonstration mission and its true world, for firmware-in-the-loop runs before a planned
/// blob is at hand: the paper's fixed-wing flying a 240 m × 160 m loop at its nominal altitude
/// (about 1 min), corridor half-width 20 m, past four buildings whose walls stand 35 m from the
/// legs.
pub fn demo() -> (Mission, World) {
    use crate::scenario;
    use crate::world::{Obstacle, WorldOptions};
    let profile = sortie_core::mission::VehicleProfile::paper_fixed_wing();
    let z = profile.alt_nominal;
    let corners = [
        [0.0, 0.0, z],
        [240.0, 0.0, z],
        [240.0, 160.0, z],
        [0.0, 160.0, z],
        [0.0, 0.0, z],
    ];
    let route = scenario::timed_route(&corners, &profile, 20.0, 2.0);
    // The loop has 17 waypoints and the paper's profile: it always fits and validates.
    let mission = scenario::mission(0, 1, profile, &route).unwrap_or_default();
    let obstacles = vec![
        Obstacle::rectangle(60.0, 35.0, 120.0, 75.0),
        Obstacle::rectangle(150.0, 90.0, 210.0, 125.0),
        Obstacle::rectangle(30.0, -75.0, 90.0, -35.0),
        Obstacle::rectangle(275.0, 40.0, 300.0, 120.0),
    ];
    let world = World::new(obstacles, WorldOptions::default()).unwrap_or_else(|_| World::empty());
    (mission, world)
}

#[cfg(test)]
mod tests {
    use std::net::{TcpListener, TcpStream};

    use super::*;
    use crate::fleet::encode_blob;

    #[test]
    fn state_changes_and_end_lines_name_states() {
        assert_eq!(
            state_in_text("t=2.00 PreFlight>Follow"),
            Some(FlightState::Follow)
        );
        assert_eq!(
            state_in_text("END Done steps=6000"),
            Some(FlightState::Done)
        );
        assert_eq!(state_in_text("t=3.00 margin caution use=0.52"), None);
        assert_eq!(state_in_text(""), None);
    }

    /// A stand-in for the firmware speaking the same protocol over a real socket: the core's
    /// autopilot behind the core's MAVLink codec (the firmware's `link.rs` loop, on the host).
    fn mock_firmware(mut s: TcpStream, blob: Vec<u8>) {
        let mut ap = Autopilot::from_blob(&blob);
        let mut parser = Parser::new();
        let mut seq = 0u8;
        let mut buf = [0u8; 256];
        let mut epoch = None;
        loop {
            let p = loop {
                if let Some(Ok(rx)) = parser.poll() {
                    if let Message::LocalPositionNed(p) = rx.message {
                        break p;
                    }
                    continue;
                }
                let n = s.read(&mut buf).unwrap_or(0);
                if n == 0 {
                    return;
                }
                buf[..n].iter().for_each(|&b| parser.push(b));
            };
            let first = *epoch.get_or_insert(p.time_boot_ms);
            let mut input = StepInput::new(
                p.time_boot_ms.wrapping_sub(first) as f32 / 1000.0,
                ned_to_enu([p.x, p.y, p.z]),
                ned_to_enu([p.vx, p.vy, p.vz]),
            );
            input.blob = &blob;
            let out = ap.step(&input);
            let mut msgs = Vec::new();
            while let Some(e) = ap.pop_event() {
                if let sortie_core::events::EventKind::State { to, .. } = e.kind {
                    let text = format!("t={:.2} X>{to:?}", e.t);
                    msgs.push(Message::StatusText(mavlink::StatusText::new(6, &text)));
                }
            }
            msgs.push(Message::SetPositionTargetLocalNed(
                mavlink::SetPositionTargetLocalNed::velocity(
                    p.time_boot_ms,
                    1,
                    1,
                    enu_to_ned(&out.velocity_setpoint),
                ),
            ));
            let mut bytes = Vec::new();
            for m in &msgs {
                let mut f = [0u8; MAX_FRAME_LEN];
                let h = Header {
                    sequence: seq,
                    system_id: 1,
                    component_id: 191,
                };
                seq = seq.wrapping_add(1);
                let n = mavlink::encode(&h, m, &mut f).unwrap();
                bytes.extend_from_slice(&f[..n]);
            }
            if s.write_all(&bytes).is_err() {
                return;
            }
        }
    }

    #[test]
    fn a_flight_over_mavlink_matches_the_in_process_flight_exactly() {
        let (mission, world) = demo();
        let blob = encode_blob(&mission).unwrap();
        let config = SimConfig {
            seed: 7,
            ..SimConfig::default()
        };
        let limit = Duration::from_secs(60);
        // The autopilot booted ten minutes before the mission.
        let link = AutopilotLink {
            boot_ms: 600_000,
            cut_at: None,
        };

        let local = fly(
            &mission,
            &world,
            &config,
            &mut InProcess::new(blob.clone()),
            limit,
            &link,
        )
        .unwrap();
        assert!(
            local.completed(),
            "{:?} {:?}",
            local.final_state,
            local.texts
        );
        assert!(!local.touched());

        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let addr = listener.local_addr().unwrap();
        let server_blob = blob.clone();
        let server = std::thread::spawn(move || {
            let (s, _) = listener.accept().unwrap();
            s.set_nodelay(true).unwrap();
            mock_firmware(s, server_blob);
        });
        let stream = TcpStream::connect(addr).unwrap();
        stream.set_nodelay(true).unwrap();
        stream
            .set_read_timeout(Some(Duration::from_secs(5)))
            .unwrap();
        let mut fw = Firmware::new(stream);
        let remote = fly(&mission, &world, &config, &mut fw, limit, &link).unwrap();
        drop(fw);
        server.join().unwrap();

        let d = compare(&local, &remote);
        assert!(d.within(0.0), "{d:?}");
        assert_eq!(d.max_setpoint, 0.0);
        assert_eq!(local.min_clearance, remote.min_clearance);
    }

    #[test]
    fn the_loop_agrees_with_the_fleet_runner() {
        // Same models and order as `fleet::run`; only the clock differs in the last bit
        // (`time_ms / 1000` as f32 here, `k·T` as f32 there), so agreement is to a millimetre.
        let (mission, world) = demo();
        let blob = encode_blob(&mission).unwrap();
        let config = SimConfig {
            seed: 11,
            ..SimConfig::default()
        };
        let local = fly(
            &mission,
            &world,
            &config,
            &mut InProcess::new(blob.clone()),
            Duration::from_secs(60),
            &AutopilotLink::default(),
        )
        .unwrap();
        let fleet =
            crate::Fleet::from_blobs(vec![blob], crate::fleet::DEFAULT_CROSS_TRACK_CAP).unwrap();
        let m = crate::run(&fleet, &world, &config);
        let v = &m.vehicles[0];
        assert!(v.completed && local.completed());
        assert!(
            (v.min_clearance - local.min_clearance).abs() < 1e-3,
            "{} vs {}",
            v.min_clearance,
            local.min_clearance
        );
    }

    #[test]
    fn a_rejected_blob_never_flies() {
        let (mission, world) = demo();
        let mut blob = encode_blob(&mission).unwrap();
        let last = blob.len() - 1;
        blob[last] ^= 0xFF;
        let f = fly(
            &mission,
            &world,
            &SimConfig::default(),
            &mut InProcess::new(blob),
            Duration::from_secs(5),
            &AutopilotLink::default(),
        )
        .unwrap();
        assert_eq!(f.final_state, FlightState::Rejected);
        assert_eq!(f.steps, 1);
    }

    #[test]
    fn a_cut_link_makes_the_companion_step_alone_until_the_lost_link_failsafe() {
        let (mission, world) = demo();
        let blob = encode_blob(&mission).unwrap();
        let config = SimConfig {
            seed: 3,
            ..SimConfig::default()
        };
        let cut_s = 20.0;
        let f = fly(
            &mission,
            &world,
            &config,
            &mut InProcess::new(blob),
            Duration::from_secs(60),
            &AutopilotLink {
                boot_ms: 0,
                cut_at: Some(cut_s),
            },
        )
        .unwrap();
        let dt = f64::from(mission.profile.period);
        let cut = (cut_s / dt).ceil() as u64;
        let silent = u64::from(mavlink::POSITION_TIMEOUT_MS) / (dt * 1000.0).round() as u64;
        // Between the cut and the first silent step the setpoint is held.
        for k in cut..cut - 1 + silent {
            assert_eq!(
                f.setpoints[k as usize],
                f.setpoints[(cut - 1) as usize],
                "step {k}"
            );
        }
        let lost = f
            .texts
            .iter()
            .find(|(_, t)| t.contains("LinkLost"))
            .map(|(k, _)| *k)
            .expect("the core declares the link lost");
        let timeout = f64::from(mission.failsafe.lost_link_timeout);
        let lost_after = (lost - (cut - 1)) as f64 * dt;
        assert!(
            lost_after > timeout && lost_after <= timeout + 2.0 * dt,
            "link lost {lost_after} s after the last position"
        );
        // The demo mission carries no roadmap, so the core's return fails and it keeps flying
        // its route (which ends at the base) on dead reckoning rather than circling.
        assert!(
            f.texts
                .iter()
                .any(|(k, t)| *k == lost && t.contains("ReturnFailed")),
            "{:?}",
            &f.texts
        );
        assert!(
            !f.texts.iter().any(|(_, t)| t.contains("to: Hold")),
            "{:?}",
            &f.texts
        );
        assert!(!f.touched());
    }

    #[test]
    fn the_mission_clock_starts_at_the_first_position_not_at_the_autopilots_boot() {
        let (mission, world) = demo();
        let blob = encode_blob(&mission).unwrap();
        let config = SimConfig {
            seed: 5,
            ..SimConfig::default()
        };
        let fly_booted = |boot_ms| {
            fly(
                &mission,
                &world,
                &config,
                &mut InProcess::new(blob.clone()),
                Duration::from_secs(60),
                &AutopilotLink {
                    boot_ms,
                    cut_at: None,
                },
            )
            .unwrap()
        };
        let at_boot = fly_booted(0);
        let hour_later = fly_booted(3_600_000);
        assert!(at_boot.completed());
        let d = compare(&at_boot, &hour_later);
        assert!(d.within(0.0), "{d:?}");
        assert_eq!(d.max_setpoint, 0.0);
    }
}
