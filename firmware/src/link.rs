//! The MAVLink link to the autopilot, over any `embedded-io` byte stream.
//!
//! Lock-step protocol with the host (`sortie_sim::fil`), one exchange per control period:
//!
//! * autopilot → core: `HEARTBEAT` (once per second) then `LOCAL_POSITION_NED`, whose
//!   `time_boot_ms` is the clock of the control loop: mission time is counted from the first
//!   position received (`t = (time_boot_ms − first) / 1000` s), not from the autopilot's boot.
//!   When no position comes for [`sortie_core::mavlink::POSITION_TIMEOUT_MS`], the core steps
//!   without one, and then every control period on the companion's own clock, until positions
//!   return;
//! * core → autopilot: `HEARTBEAT` (once per second), one `STATUSTEXT` per logged event, and last
//!   the velocity-only `SET_POSITION_TARGET_LOCAL_NED`, which closes the exchange. At the end of
//!   the flight a final `STATUSTEXT` starting with `END ` comes before that last setpoint.

use embedded_io::{Read, ReadReady, Write};
use sortie_core::mavlink::{self, Header, LocalPositionNed, Message, Parser, ParserStats};

/// System id of the vehicle (companion computer and autopilot share it).
pub const SYSTEM_ID: u8 = 1;
/// `MAV_COMP_ID_ONBOARD_COMPUTER`.
pub const COMPONENT_ID: u8 = 191;
/// `MAV_COMP_ID_AUTOPILOT1`: where setpoints go.
pub const AUTOPILOT_COMPONENT: u8 = 1;

/// MAVLink over a byte stream.
#[derive(Debug)]
pub struct Link<U> {
    io: U,
    parser: Parser,
    sequence: u8,
    /// Heartbeats received from the autopilot.
    pub heartbeats: u32,
    /// Stream read or write errors (the stream is retried, never abandoned).
    pub io_errors: u32,
}

impl<U: Read + ReadReady + Write> Link<U> {
    /// A link over `io`.
    pub const fn new(io: U) -> Self {
        Self {
            io,
            parser: Parser::new(),
            sequence: 0,
            heartbeats: 0,
            io_errors: 0,
        }
    }

    /// Parser counters (frames, garbage, dropped candidates).
    pub fn parser_stats(&self) -> ParserStats {
        self.parser.stats()
    }

    /// Waits for the next `LOCAL_POSITION_NED` until `expired` says the wait is over (then
    /// `None`); heartbeats are counted, every other message and every dropped candidate frame
    /// is skipped. Bytes are read only when the stream has some, so the wait never blocks.
    pub fn wait_position(&mut self, mut expired: impl FnMut() -> bool) -> Option<LocalPositionNed> {
        let mut chunk = [0u8; 64];
        loop {
            while let Some(r) = self.parser.poll() {
                match r {
                    Ok(rx) => match rx.message {
                        Message::LocalPositionNed(p) => return Some(p),
                        Message::Heartbeat(_) => {
                            self.heartbeats = self.heartbeats.saturating_add(1);
                        }
                        _ => {}
                    },
                    Err(_e) => {
                        defmt::debug!("dropped a MAVLink candidate frame");
                    }
                }
            }
            match self.io.read_ready() {
                Ok(true) => match self.io.read(&mut chunk) {
                    Ok(n) => {
                        for &b in chunk.get(..n).unwrap_or_default() {
                            self.parser.push(b);
                        }
                    }
                    Err(_) => self.io_errors = self.io_errors.saturating_add(1),
                },
                Ok(false) => {
                    if expired() {
                        return None;
                    }
                    core::hint::spin_loop();
                }
                Err(_) => self.io_errors = self.io_errors.saturating_add(1),
            }
        }
    }

    /// Sends one message as a MAVLink 2 frame.
    pub fn send(&mut self, message: &Message) {
        let header = Header {
            sequence: self.sequence,
            system_id: SYSTEM_ID,
            component_id: COMPONENT_ID,
        };
        self.sequence = self.sequence.wrapping_add(1);
        let mut frame = [0u8; 80];
        match mavlink::encode(&header, message, &mut frame) {
            Ok(n) => {
                if self
                    .io
                    .write_all(frame.get(..n).unwrap_or_default())
                    .is_err()
                {
                    self.io_errors = self.io_errors.saturating_add(1);
                }
            }
            Err(_) => defmt::error!("MAVLink frame did not fit its buffer"),
        }
    }

    /// Waits until every byte sent has left.
    pub fn flush(&mut self) {
        if self.io.flush().is_err() {
            self.io_errors = self.io_errors.saturating_add(1);
        }
    }
}
