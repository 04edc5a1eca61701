//! Incremental MAVLink 2 parser with resynchronisation.

use core::fmt;

use super::frame::Header;
use super::messages::{Message, Payload};
use super::{
    CHECKSUM_LEN, HEADER_LEN, INCOMPAT_SIGNED, MAX_FRAME_LEN, MAX_PAYLOAD_LEN, SIGNATURE_LEN,
    STX_V2, crc_extra, x25,
};

/// One frame that passed its checksum, decoded.
#[derive(Debug, Clone, Copy, PartialEq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Received {
    /// Sender fields of the header.
    pub header: Header,
    /// The decoded message.
    pub message: Message,
    /// Whether the frame carried a (not verified) signature.
    pub signed: bool,
}

/// Why a candidate frame was dropped. After each error the parser has discarded only the
/// candidate's start byte and goes on scanning the bytes that followed it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum FrameError {
    /// The checksum did not match (corruption, or a start byte found inside garbage).
    BadChecksum {
        /// Message id read from the candidate header.
        msgid: u32,
    },
    /// The message id is not one this module decodes, so its checksum cannot be checked.
    UnknownMessage {
        /// Message id read from the candidate header.
        msgid: u32,
    },
    /// `incompat_flags` has bits this parser does not understand (the spec says: drop).
    UnsupportedIncompatFlags {
        /// The flags byte.
        flags: u8,
    },
}

impl fmt::Display for FrameError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BadChecksum { msgid } => {
                write!(f, "MAVLink frame (id {msgid}) has a bad checksum")
            }
            Self::UnknownMessage { msgid } => {
                write!(f, "MAVLink message id {msgid} is not supported")
            }
            Self::UnsupportedIncompatFlags { flags } => {
                write!(
                    f,
                    "MAVLink frame has unsupported incompat_flags {flags:#04x}"
                )
            }
        }
    }
}

impl core::error::Error for FrameError {}

/// Counters of what the parser has seen, for link-quality reporting.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct ParserStats {
    /// Frames decoded.
    pub frames: u32,
    /// Bytes skipped while looking for a start byte.
    pub garbage_bytes: u32,
    /// Candidate frames dropped ([`FrameError`]).
    pub dropped_frames: u32,
    /// Bytes lost because [`Parser::push`] was called on a full buffer without polling.
    pub overrun_bytes: u32,
}

/// Incremental MAVLink 2 parser: [`push`](Parser::push) each received byte, then call
/// [`poll`](Parser::poll) until it returns `None`.
///
/// Holds one frame's worth of bytes (280) and no other state, so it can live in a `static`.
#[derive(Debug, Clone)]
pub struct Parser {
    buf: [u8; MAX_FRAME_LEN],
    len: usize,
    stats: ParserStats,
}

impl Default for Parser {
    fn default() -> Self {
        Self::new()
    }
}

impl Parser {
    /// An empty parser.
    #[must_use]
    pub const fn new() -> Self {
        Self {
            buf: [0; MAX_FRAME_LEN],
            len: 0,
            stats: ParserStats {
                frames: 0,
                garbage_bytes: 0,
                dropped_frames: 0,
                overrun_bytes: 0,
            },
        }
    }

    /// What the parser has seen so far.
    #[must_use]
    pub const fn stats(&self) -> ParserStats {
        self.stats
    }

    /// Appends one received byte. If the buffer is full (only possible when `poll` was not
    /// called since the last pushes), the oldest byte is dropped and counted as an overrun.
    pub fn push(&mut self, byte: u8) {
        if self.len >= MAX_FRAME_LEN {
            self.discard(1);
            self.stats.overrun_bytes = self.stats.overrun_bytes.saturating_add(1);
        }
        if let Some(slot) = self.buf.get_mut(self.len) {
            *slot = byte;
            self.len += 1;
        }
    }

    /// The next complete frame or dropped candidate, or `None` when more bytes are needed.
    pub fn poll(&mut self) -> Option<Result<Received, FrameError>> {
        // Skip to the first start byte.
        let start = self
            .bytes()
            .iter()
            .position(|&b| b == STX_V2)
            .unwrap_or(self.len);
        if start > 0 {
            self.stats.garbage_bytes = self.stats.garbage_bytes.saturating_add(start as u32);
            self.discard(start);
        }
        let head: [u8; HEADER_LEN] = self.bytes().get(..HEADER_LEN)?.try_into().ok()?;
        let [
            _,
            payload_len,
            incompat,
            _compat,
            sequence,
            system_id,
            component_id,
            id0,
            id1,
            id2,
        ] = head;
        let msgid = u32::from_le_bytes([id0, id1, id2, 0]);
        if incompat & !INCOMPAT_SIGNED != 0 {
            return Some(Err(self.drop_candidate(
                FrameError::UnsupportedIncompatFlags { flags: incompat },
            )));
        }
        let payload_len = usize::from(payload_len);
        let body_end = HEADER_LEN + payload_len;
        let signed = incompat & INCOMPAT_SIGNED != 0;
        let total = body_end + CHECKSUM_LEN + if signed { SIGNATURE_LEN } else { 0 };
        let frame = self.bytes().get(..total)?;
        let Some(extra) = crc_extra(msgid) else {
            return Some(Err(
                self.drop_candidate(FrameError::UnknownMessage { msgid })
            ));
        };
        let body = frame.get(1..body_end).unwrap_or_default();
        let wire_crc = frame
            .get(body_end..body_end + CHECKSUM_LEN)
            .and_then(|b| b.try_into().ok())
            .map(u16::from_le_bytes);
        if wire_crc != Some(x25(body, extra)) {
            return Some(Err(self.drop_candidate(FrameError::BadChecksum { msgid })));
        }
        let mut payload: Payload = [0; MAX_PAYLOAD_LEN];
        if let (Some(dst), Some(src)) = (
            payload.get_mut(..payload_len),
            frame.get(HEADER_LEN..body_end),
        ) {
            dst.copy_from_slice(src);
        }
        let message = Message::read_payload(msgid, &payload)?;
        self.discard(total);
        self.stats.frames = self.stats.frames.saturating_add(1);
        Some(Ok(Received {
            header: Header {
                sequence,
                system_id,
                component_id,
            },
            message,
            signed,
        }))
    }

    fn bytes(&self) -> &[u8] {
        self.buf.get(..self.len).unwrap_or_default()
    }

    /// Drops the candidate's start byte so the bytes after it are scanned again.
    fn drop_candidate(&mut self, error: FrameError) -> FrameError {
        self.discard(1);
        self.stats.dropped_frames = self.stats.dropped_frames.saturating_add(1);
        error
    }

    fn discard(&mut self, n: usize) {
        let len = self.len.min(MAX_FRAME_LEN);
        let n = n.min(len);
        // Shift the kept bytes to the front (an element-wise loop with `get`: unlike
        // `copy_within` it has no bounds-check panic path).
        for i in 0..len - n {
            if let Some(&b) = self.buf.get(i + n)
                && let Some(slot) = self.buf.get_mut(i)
            {
                *slot = b;
            }
        }
        self.len = len - n;
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    use super::super::{
        Heartbeat, LocalPositionNed, Message, SetPositionTargetLocalNed, StatusText, encode,
        severity,
    };
    use super::*;

    fn frame(seq: u8, m: &Message) -> ([u8; 80], usize) {
        let mut out = [0u8; 80];
        let h = Header {
            sequence: seq,
            system_id: 1,
            component_id: 191,
        };
        let n = encode(&h, m, &mut out).unwrap();
        (out, n)
    }

    fn feed_all(p: &mut Parser, bytes: &[u8]) -> (std::vec::Vec<Received>, usize) {
        let mut got = std::vec::Vec::new();
        let mut errors = 0;
        for &b in bytes {
            p.push(b);
            while let Some(r) = p.poll() {
                match r {
                    Ok(m) => got.push(m),
                    Err(_) => errors += 1,
                }
            }
        }
        (got, errors)
    }

    fn sample_messages() -> [Message; 4] {
        [
            Message::Heartbeat(Heartbeat {
                custom_mode: 7,
                mav_type: 18,
                autopilot: 8,
                base_mode: 0,
                system_status: 4,
                mavlink_version: 3,
            }),
            Message::LocalPositionNed(LocalPositionNed {
                time_boot_ms: 12_340,
                x: 1.5,
                y: -2.25,
                z: -30.0,
                vx: 9.5,
                vy: 0.0,
                vz: 0.0,
            }),
            Message::SetPositionTargetLocalNed(SetPositionTargetLocalNed::velocity(
                10,
                1,
                1,
                [3.0, -4.0, 0.0],
            )),
            Message::StatusText(StatusText::new(severity::WARNING, "margin caution")),
        ]
    }

    #[test]
    fn encode_then_parse_is_the_identity() {
        let mut p = Parser::new();
        for (i, m) in sample_messages().iter().enumerate() {
            let (buf, n) = frame(i as u8, m);
            let (got, errors) = feed_all(&mut p, &buf[..n]);
            assert_eq!(errors, 0);
            assert_eq!(got.len(), 1);
            assert_eq!(&got[0].message, m);
            assert_eq!(got[0].header.sequence, i as u8);
        }
        assert_eq!(p.stats().frames, 4);
    }

    #[test]
    fn trailing_zeros_are_truncated_and_restored() {
        let m = Message::LocalPositionNed(LocalPositionNed {
            time_boot_ms: 5,
            ..Default::default()
        });
        let (buf, n) = frame(0, &m);
        assert_eq!(n, HEADER_LEN + 1 + CHECKSUM_LEN);
        let (got, _) = feed_all(&mut Parser::new(), &buf[..n]);
        assert_eq!(got[0].message, m);
    }

    #[test]
    fn a_flipped_bit_is_rejected_and_the_next_frame_still_parses() {
        let msgs = sample_messages();
        let (a, na) = frame(0, &msgs[1]);
        let (b, nb) = frame(1, &msgs[2]);
        let mut stream = std::vec::Vec::new();
        stream.extend_from_slice(&a[..na]);
        stream[HEADER_LEN + 3] ^= 0x10;
        stream.extend_from_slice(&b[..nb]);
        let mut p = Parser::new();
        let (got, errors) = feed_all(&mut p, &stream);
        assert_eq!(errors, 1);
        assert_eq!(got.len(), 1);
        assert_eq!(got[0].message, msgs[2]);
    }

    #[test]
    fn a_false_start_with_a_long_length_does_not_swallow_real_frames() {
        // A stray STX claiming a 255-byte payload, followed by two real frames.
        let msgs = sample_messages();
        let mut stream = std::vec![STX_V2, 255, 0, 0, 0, 1, 1, 32, 0, 0];
        for (i, m) in msgs.iter().enumerate() {
            let (buf, n) = frame(i as u8, m);
            stream.extend_from_slice(&buf[..n]);
        }
        // Pad so the false candidate can be decided (it needs 267 bytes).
        stream.resize(stream.len() + 300, 0);
        let (got, errors) = feed_all(&mut Parser::new(), &stream);
        assert_eq!(errors, 1);
        let ids: std::vec::Vec<u32> = got.iter().map(|r| r.message.id()).collect();
        assert_eq!(ids, [0, 32, 84, 253]);
    }

    #[test]
    fn unknown_ids_and_bad_flags_are_dropped() {
        let mut stream = std::vec![0x55, 0xAA];
        // Unknown id 1 (SYS_STATUS), plausible frame.
        stream.extend_from_slice(&[STX_V2, 1, 0, 0, 0, 1, 1, 1, 0, 0, 9, 0x12, 0x34]);
        // Unsupported incompat flags.
        stream.extend_from_slice(&[STX_V2, 1, 0x80, 0, 0, 1, 1, 0, 0, 0, 9, 0x12, 0x34]);
        let (hb, n) = frame(3, &sample_messages()[0]);
        stream.extend_from_slice(&hb[..n]);
        let mut p = Parser::new();
        let (got, errors) = feed_all(&mut p, &stream);
        assert_eq!(errors, 2);
        assert_eq!(got.len(), 1);
        assert_eq!(p.stats().garbage_bytes, 2 + 12 + 12);
    }

    #[test]
    fn pushing_without_polling_overruns_without_panicking() {
        let mut p = Parser::new();
        for i in 0..1000u32 {
            p.push(i as u8);
        }
        assert_eq!(p.stats().overrun_bytes, 1000 - MAX_FRAME_LEN as u32);
        while p.poll().is_some() {}
    }

    proptest::proptest! {
        #[test]
        fn random_bytes_never_panic_and_frames_after_them_parse(
            garbage in proptest::collection::vec(proptest::prelude::any::<u8>(), 0..600)
        ) {
            let mut p = Parser::new();
            let _ = feed_all(&mut p, &garbage);
            // Flush any open candidate with a frame-length of padding, then a real frame.
            let mut tail = std::vec![0u8; MAX_FRAME_LEN];
            let m = sample_messages()[1];
            let (buf, n) = frame(9, &m);
            tail.extend_from_slice(&buf[..n]);
            let (got, _) = feed_all(&mut p, &tail);
            proptest::prop_assert_eq!(got.last().map(|r| r.message), Some(m));
        }
    }
}
