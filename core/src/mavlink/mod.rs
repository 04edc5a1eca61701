//! MAVLink 2 codec: pure bytes, fixed memory, no panics.
//!
//! The onboard link to the autopilot (PX4 / ArduPilot in offboard / guided mode) speaks MAVLink 2.
//! This module holds only what the companion computer needs from the `common` dialect:
//!
//! | id  | message                         | direction        |
//! |-----|---------------------------------|------------------|
//! | 0   | `HEARTBEAT`                     | both             |
//! | 32  | `LOCAL_POSITION_NED`            | autopilot → core |
//! | 84  | `SET_POSITION_TARGET_LOCAL_NED` | core → autopilot |
//! | 253 | `STATUSTEXT`                    | core → autopilot |
//!
//! * [`encode`] writes one frame (header, payload with MAVLink 2 trailing-zero truncation,
//!   CRC-16/MCRF4XX "X.25" seeded with the message's `CRC_EXTRA`).
//! * [`Parser`] is an incremental parser fed one byte at a time. It is robust to garbage: a
//!   candidate frame whose checksum fails, or whose id is unknown (so its checksum cannot be
//!   checked), costs only its start byte and the bytes after it are scanned again.
//! * [`ned`] is the one place where the core's East-North-Up frame meets MAVLink's North-East-Down.
//!
//! Not supported (by choice): MAVLink 1 frames (`0xFE`, treated as garbage) and checking message
//! signatures (signed frames are accepted, the 13 signature bytes are skipped).
#![deny(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::indexing_slicing,
    clippy::panic
)]

mod crc;
mod frame;
mod messages;
pub mod ned;
mod parser;

pub use crc::{crc_extra, x25};
pub use frame::{EncodeError, Header, encode};
pub use messages::{
    Heartbeat, LocalPositionNed, Message, STATUSTEXT_LEN, SetPositionTargetLocalNed, StatusText,
    mav_frame, severity, type_mask,
};
pub use parser::{FrameError, Parser, ParserStats, Received};

/// Longest wait of the companion for the autopilot's next `LOCAL_POSITION_NED` before it runs a
/// control step without one, ms. While the autopilot stays silent the steps then run every
/// control period on the companion's own clock, so the core's lost-link failsafe can fire.
pub const POSITION_TIMEOUT_MS: u32 = 500;

/// Control periods of `period_ms` from the last position to the first step without one
/// ([`POSITION_TIMEOUT_MS`] rounded down to whole periods, at least 1). The companion steps at
/// this count, and a host flying it in the loop expects it there.
pub fn timeout_periods(period_ms: u32) -> u32 {
    POSITION_TIMEOUT_MS
        .checked_div(period_ms)
        .unwrap_or(1)
        .max(1)
}

/// Start-of-frame marker of a MAVLink 2 frame.
pub const STX_V2: u8 = 0xFD;
/// Bytes before the payload: STX, len, incompat, compat, seq, sysid, compid, msgid (3).
pub const HEADER_LEN: usize = 10;
/// Checksum bytes after the payload.
pub const CHECKSUM_LEN: usize = 2;
/// Signature bytes after the checksum when `incompat_flags` has [`INCOMPAT_SIGNED`].
pub const SIGNATURE_LEN: usize = 13;
/// Largest payload a MAVLink 2 frame can carry.
pub const MAX_PAYLOAD_LEN: usize = 255;
/// Largest frame on the wire (signed, full payload): 280 bytes. This is the parser's buffer size.
pub const MAX_FRAME_LEN: usize = HEADER_LEN + MAX_PAYLOAD_LEN + CHECKSUM_LEN + SIGNATURE_LEN;
/// `incompat_flags` bit: the frame carries a signature.
pub const INCOMPAT_SIGNED: u8 = 0x01;
