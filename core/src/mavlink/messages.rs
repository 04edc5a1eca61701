//! The four `common`-dialect messages the onboard link uses, with their wire layout.
//!
//! MAVLink orders a message's base fields by size (largest first, stable within a size) and
//! appends extension fields in declaration order; the offsets below follow that rule and are
//! checked against the `mavlink` crate in `tests/tests/mavlink_interop.rs`. Decoding reads from
//! a zero-extended payload, which is how MAVLink 2 restores truncated trailing zeros and how a
//! sender that predates an extension field is read.

use super::MAX_PAYLOAD_LEN;

/// A payload buffer: always [`MAX_PAYLOAD_LEN`] bytes, zero beyond the received length.
pub(crate) type Payload = [u8; MAX_PAYLOAD_LEN];

/// Little-endian field access at fixed offsets. Every offset used in this file is a constant
/// below 60, far inside the 255-byte buffer, so the `get` calls never miss; they are `get` and
/// not indexing so that no panic path exists at all.
struct Fields<'a>(&'a mut Payload);

impl Fields<'_> {
    fn put<const N: usize>(&mut self, at: usize, bytes: [u8; N]) {
        if let Some(dst) = self.0.get_mut(at..at + N) {
            dst.copy_from_slice(&bytes);
        }
    }
}

fn get<const N: usize>(payload: &Payload, at: usize) -> [u8; N] {
    let mut out = [0u8; N];
    if let Some(src) = payload.get(at..at + N) {
        out.copy_from_slice(src);
    }
    out
}

fn get_u8(p: &Payload, at: usize) -> u8 {
    p.get(at).copied().unwrap_or(0)
}
fn get_u16(p: &Payload, at: usize) -> u16 {
    u16::from_le_bytes(get(p, at))
}
fn get_u32(p: &Payload, at: usize) -> u32 {
    u32::from_le_bytes(get(p, at))
}
fn get_f32(p: &Payload, at: usize) -> f32 {
    f32::from_le_bytes(get(p, at))
}

/// `MAV_FRAME` values used here.
pub mod mav_frame {
    /// `MAV_FRAME_LOCAL_NED`: local North-East-Down, origin at the autopilot's EKF origin.
    pub const LOCAL_NED: u8 = 1;
}

/// `POSITION_TARGET_TYPEMASK` bits (a set bit means "ignore this field").
pub mod type_mask {
    /// Ignore x, y, z position.
    pub const IGNORE_POSITION: u16 = 0b0000_0000_0111;
    /// Ignore vx, vy, vz velocity.
    pub const IGNORE_VELOCITY: u16 = 0b0000_0011_1000;
    /// Ignore afx, afy, afz acceleration / force.
    pub const IGNORE_ACCELERATION: u16 = 0b0001_1100_0000;
    /// Ignore yaw.
    pub const IGNORE_YAW: u16 = 0b0100_0000_0000;
    /// Ignore yaw rate.
    pub const IGNORE_YAW_RATE: u16 = 0b1000_0000_0000;
    /// Velocity-only setpoint (3527): position, acceleration, yaw and yaw rate ignored.
    pub const VELOCITY_ONLY: u16 =
        IGNORE_POSITION | IGNORE_ACCELERATION | IGNORE_YAW | IGNORE_YAW_RATE;
}

/// `MAV_SEVERITY` values (RFC 5424).
pub mod severity {
    /// System is unusable.
    pub const EMERGENCY: u8 = 0;
    /// Action must be taken immediately.
    pub const ALERT: u8 = 1;
    /// Critical conditions.
    pub const CRITICAL: u8 = 2;
    /// Error conditions.
    pub const ERROR: u8 = 3;
    /// Warning conditions.
    pub const WARNING: u8 = 4;
    /// Normal but significant.
    pub const NOTICE: u8 = 5;
    /// Informational.
    pub const INFO: u8 = 6;
    /// Debug-level messages.
    pub const DEBUG: u8 = 7;
}

/// `HEARTBEAT` (id 0): "I am alive", sent once per second by each end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Heartbeat {
    /// Autopilot-specific mode.
    pub custom_mode: u32,
    /// `MAV_TYPE` (e.g. 1 fixed wing, 2 quadrotor, 18 onboard controller).
    pub mav_type: u8,
    /// `MAV_AUTOPILOT` (e.g. 8 invalid for a companion computer, 12 PX4).
    pub autopilot: u8,
    /// `MAV_MODE_FLAG` bits.
    pub base_mode: u8,
    /// `MAV_STATE` (e.g. 4 active).
    pub system_status: u8,
    /// MAVLink version (3).
    pub mavlink_version: u8,
}

impl Heartbeat {
    /// Message id.
    pub const ID: u32 = 0;
    /// Hash of the message definition.
    pub const CRC_EXTRA: u8 = 50;
    /// Untruncated payload length.
    pub const LEN: usize = 9;

    fn write(&self, p: &mut Payload) {
        let mut f = Fields(p);
        f.put(0, self.custom_mode.to_le_bytes());
        f.put(4, [self.mav_type, self.autopilot, self.base_mode]);
        f.put(7, [self.system_status, self.mavlink_version]);
    }

    fn read(p: &Payload) -> Self {
        Self {
            custom_mode: get_u32(p, 0),
            mav_type: get_u8(p, 4),
            autopilot: get_u8(p, 5),
            base_mode: get_u8(p, 6),
            system_status: get_u8(p, 7),
            mavlink_version: get_u8(p, 8),
        }
    }
}

/// `LOCAL_POSITION_NED` (id 32): the autopilot's position and velocity estimate in its local
/// North-East-Down frame (metres, m/s). In the lock-step loop, `time_boot_ms` is the clock.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct LocalPositionNed {
    /// Time since the autopilot booted, ms.
    pub time_boot_ms: u32,
    /// North, m.
    pub x: f32,
    /// East, m.
    pub y: f32,
    /// Down, m.
    pub z: f32,
    /// North velocity, m/s.
    pub vx: f32,
    /// East velocity, m/s.
    pub vy: f32,
    /// Down velocity, m/s.
    pub vz: f32,
}

impl LocalPositionNed {
    /// Message id.
    pub const ID: u32 = 32;
    /// Hash of the message definition.
    pub const CRC_EXTRA: u8 = 185;
    /// Untruncated payload length.
    pub const LEN: usize = 28;

    fn write(&self, p: &mut Payload) {
        let mut f = Fields(p);
        f.put(0, self.time_boot_ms.to_le_bytes());
        let floats = [self.x, self.y, self.z, self.vx, self.vy, self.vz];
        for (i, v) in floats.iter().enumerate() {
            f.put(4 + 4 * i, v.to_le_bytes());
        }
    }

    fn read(p: &Payload) -> Self {
        Self {
            time_boot_ms: get_u32(p, 0),
            x: get_f32(p, 4),
            y: get_f32(p, 8),
            z: get_f32(p, 12),
            vx: get_f32(p, 16),
            vy: get_f32(p, 20),
            vz: get_f32(p, 24),
        }
    }
}

/// `SET_POSITION_TARGET_LOCAL_NED` (id 84): the setpoint sent to the autopilot in offboard /
/// guided mode. The core sends velocity-only setpoints ([`SetPositionTargetLocalNed::velocity`]).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct SetPositionTargetLocalNed {
    /// Sender's time since boot, ms.
    pub time_boot_ms: u32,
    /// North position, m.
    pub x: f32,
    /// East position, m.
    pub y: f32,
    /// Down position, m.
    pub z: f32,
    /// North velocity, m/s.
    pub vx: f32,
    /// East velocity, m/s.
    pub vy: f32,
    /// Down velocity, m/s.
    pub vz: f32,
    /// North acceleration, m/s².
    pub afx: f32,
    /// East acceleration, m/s².
    pub afy: f32,
    /// Down acceleration, m/s².
    pub afz: f32,
    /// Yaw, rad.
    pub yaw: f32,
    /// Yaw rate, rad/s.
    pub yaw_rate: f32,
    /// [`type_mask`] bits: which fields to ignore.
    pub type_mask: u16,
    /// System id of the autopilot.
    pub target_system: u8,
    /// Component id of the autopilot.
    pub target_component: u8,
    /// [`mav_frame`] of the fields.
    pub coordinate_frame: u8,
}

impl SetPositionTargetLocalNed {
    /// Message id.
    pub const ID: u32 = 84;
    /// Hash of the message definition.
    pub const CRC_EXTRA: u8 = 143;
    /// Untruncated payload length.
    pub const LEN: usize = 53;

    /// A velocity-only setpoint in `MAV_FRAME_LOCAL_NED` (`velocity_ned` in m/s).
    #[must_use]
    pub fn velocity(
        time_boot_ms: u32,
        target_system: u8,
        target_component: u8,
        velocity_ned: [f32; 3],
    ) -> Self {
        let [vx, vy, vz] = velocity_ned;
        Self {
            time_boot_ms,
            vx,
            vy,
            vz,
            type_mask: type_mask::VELOCITY_ONLY,
            target_system,
            target_component,
            coordinate_frame: mav_frame::LOCAL_NED,
            ..Self::default()
        }
    }

    fn write(&self, p: &mut Payload) {
        let mut f = Fields(p);
        f.put(0, self.time_boot_ms.to_le_bytes());
        let floats = [
            self.x,
            self.y,
            self.z,
            self.vx,
            self.vy,
            self.vz,
            self.afx,
            self.afy,
            self.afz,
            self.yaw,
            self.yaw_rate,
        ];
        for (i, v) in floats.iter().enumerate() {
            f.put(4 + 4 * i, v.to_le_bytes());
        }
        f.put(48, self.type_mask.to_le_bytes());
        f.put(
            50,
            [
                self.target_system,
                self.target_component,
                self.coordinate_frame,
            ],
        );
    }

    fn read(p: &Payload) -> Self {
        Self {
            time_boot_ms: get_u32(p, 0),
            x: get_f32(p, 4),
            y: get_f32(p, 8),
            z: get_f32(p, 12),
            vx: get_f32(p, 16),
            vy: get_f32(p, 20),
            vz: get_f32(p, 24),
            afx: get_f32(p, 28),
            afy: get_f32(p, 32),
            afz: get_f32(p, 36),
            yaw: get_f32(p, 40),
            yaw_rate: get_f32(p, 44),
            type_mask: get_u16(p, 48),
            target_system: get_u8(p, 50),
            target_component: get_u8(p, 51),
            coordinate_frame: get_u8(p, 52),
        }
    }
}

/// Characters in a `STATUSTEXT` text field (NUL-padded, not NUL-terminated when full).
pub const STATUSTEXT_LEN: usize = 50;

/// `STATUSTEXT` (id 253): a short human-readable line with a severity; how the core reports state
/// transitions, alarms and the end-of-flight verdict.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct StatusText {
    /// [`severity`] value.
    pub severity: u8,
    /// Text bytes, NUL-padded.
    pub text: [u8; STATUSTEXT_LEN],
    /// Extension: id of a multi-chunk text (0: single chunk).
    pub id: u16,
    /// Extension: chunk index of a multi-chunk text.
    pub chunk_seq: u8,
}

impl StatusText {
    /// Message id.
    pub const ID: u32 = 253;
    /// Hash of the message definition (extensions are not part of it).
    pub const CRC_EXTRA: u8 = 83;
    /// Untruncated payload length, with the extension fields.
    pub const LEN: usize = 54;

    /// A single-chunk text; `text` longer than 50 bytes is cut at the last UTF-8 character
    /// boundary that fits.
    #[must_use]
    pub fn new(severity: u8, text: &str) -> Self {
        let mut cut = text.len().min(STATUSTEXT_LEN);
        while !text.is_char_boundary(cut) {
            cut -= 1;
        }
        let mut bytes = [0u8; STATUSTEXT_LEN];
        for (dst, &src) in bytes.iter_mut().zip(text.as_bytes().iter().take(cut)) {
            *dst = src;
        }
        Self {
            severity,
            text: bytes,
            id: 0,
            chunk_seq: 0,
        }
    }

    /// The text up to the first NUL; if the bytes are not UTF-8, the longest valid prefix.
    #[must_use]
    pub fn as_str(&self) -> &str {
        let end = self
            .text
            .iter()
            .position(|&b| b == 0)
            .unwrap_or(STATUSTEXT_LEN);
        let bytes = self.text.get(..end).unwrap_or_default();
        match core::str::from_utf8(bytes) {
            Ok(s) => s,
            Err(e) => bytes
                .get(..e.valid_up_to())
                .and_then(|b| core::str::from_utf8(b).ok())
                .unwrap_or_default(),
        }
    }

    fn write(&self, p: &mut Payload) {
        let mut f = Fields(p);
        f.put(0, [self.severity]);
        f.put(1, self.text);
        f.put(51, self.id.to_le_bytes());
        f.put(53, [self.chunk_seq]);
    }

    fn read(p: &Payload) -> Self {
        Self {
            severity: get_u8(p, 0),
            text: get(p, 1),
            id: get_u16(p, 51),
            chunk_seq: get_u8(p, 53),
        }
    }
}

/// One decoded message of the subset this module knows.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum Message {
    /// `HEARTBEAT` (0).
    Heartbeat(Heartbeat),
    /// `LOCAL_POSITION_NED` (32).
    LocalPositionNed(LocalPositionNed),
    /// `SET_POSITION_TARGET_LOCAL_NED` (84).
    SetPositionTargetLocalNed(SetPositionTargetLocalNed),
    /// `STATUSTEXT` (253).
    StatusText(StatusText),
}

impl Message {
    /// The message id.
    #[must_use]
    pub const fn id(&self) -> u32 {
        match self {
            Self::Heartbeat(_) => Heartbeat::ID,
            Self::LocalPositionNed(_) => LocalPositionNed::ID,
            Self::SetPositionTargetLocalNed(_) => SetPositionTargetLocalNed::ID,
            Self::StatusText(_) => StatusText::ID,
        }
    }

    /// `CRC_EXTRA` of this message.
    #[must_use]
    pub const fn crc_extra(&self) -> u8 {
        match self {
            Self::Heartbeat(_) => Heartbeat::CRC_EXTRA,
            Self::LocalPositionNed(_) => LocalPositionNed::CRC_EXTRA,
            Self::SetPositionTargetLocalNed(_) => SetPositionTargetLocalNed::CRC_EXTRA,
            Self::StatusText(_) => StatusText::CRC_EXTRA,
        }
    }

    /// Writes the untruncated payload into `p` (which must be zeroed) and returns its length.
    pub(crate) fn write_payload(&self, p: &mut Payload) -> usize {
        match self {
            Self::Heartbeat(m) => {
                m.write(p);
                Heartbeat::LEN
            }
            Self::LocalPositionNed(m) => {
                m.write(p);
                LocalPositionNed::LEN
            }
            Self::SetPositionTargetLocalNed(m) => {
                m.write(p);
                SetPositionTargetLocalNed::LEN
            }
            Self::StatusText(m) => {
                m.write(p);
                StatusText::LEN
            }
        }
    }

    /// Reads a message of id `msgid` from a zero-extended payload; `None` for an unknown id.
    pub(crate) fn read_payload(msgid: u32, p: &Payload) -> Option<Self> {
        Some(match msgid {
            Heartbeat::ID => Self::Heartbeat(Heartbeat::read(p)),
            LocalPositionNed::ID => Self::LocalPositionNed(LocalPositionNed::read(p)),
            SetPositionTargetLocalNed::ID => {
                Self::SetPositionTargetLocalNed(SetPositionTargetLocalNed::read(p))
            }
            StatusText::ID => Self::StatusText(StatusText::read(p)),
            _ => return None,
        })
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    use super::*;

    #[test]
    fn statustext_cuts_long_text_at_a_char_boundary() {
        let long = "é".repeat(40); // 80 bytes
        let t = StatusText::new(severity::INFO, &long);
        assert_eq!(t.as_str().len(), 50);
        assert_eq!(t.as_str(), "é".repeat(25));
        assert_eq!(StatusText::new(0, "hi").as_str(), "hi");
    }

    #[test]
    fn statustext_with_invalid_utf8_yields_the_valid_prefix() {
        let mut t = StatusText::new(0, "ok");
        t.text[2] = 0xFF;
        assert_eq!(t.as_str(), "ok");
    }

    #[test]
    fn velocity_only_mask_is_3527() {
        assert_eq!(type_mask::VELOCITY_ONLY, 3527);
        let sp = SetPositionTargetLocalNed::velocity(10, 1, 1, [1.0, 2.0, -0.5]);
        assert_eq!(sp.coordinate_frame, mav_frame::LOCAL_NED);
        assert_eq!((sp.vx, sp.vy, sp.vz), (1.0, 2.0, -0.5));
    }
}
