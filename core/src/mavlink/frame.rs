//! Writing one MAVLink 2 frame.

use core::fmt;

use super::messages::{Message, Payload};
use super::{CHECKSUM_LEN, HEADER_LEN, MAX_PAYLOAD_LEN, STX_V2, x25};

/// The sender fields of a frame header.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
pub struct Header {
    /// Per-link sequence number (wraps at 256), lets the receiver count lost frames.
    pub sequence: u8,
    /// Sender's system id.
    pub system_id: u8,
    /// Sender's component id.
    pub component_id: u8,
}

/// Why a frame could not be written.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[cfg_attr(feature = "defmt", derive(defmt::Format))]
#[non_exhaustive]
pub enum EncodeError {
    /// The output buffer is shorter than the frame; `needed` bytes are required.
    BufferTooSmall {
        /// Length of the frame.
        needed: usize,
    },
}

impl fmt::Display for EncodeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::BufferTooSmall { needed } => {
                write!(f, "MAVLink frame needs {needed} bytes of output buffer")
            }
        }
    }
}

impl core::error::Error for EncodeError {}

/// Encodes `message` as an unsigned MAVLink 2 frame into `out` and returns the frame length.
///
/// Trailing zero bytes of the payload are truncated (keeping at least one), as MAVLink 2
/// requires; the receiver zero-extends. A frame is at most 10 + 54 + 2 bytes for the messages of
/// this module, so a 66-byte buffer always suffices.
pub fn encode(header: &Header, message: &Message, out: &mut [u8]) -> Result<usize, EncodeError> {
    let mut payload: Payload = [0; MAX_PAYLOAD_LEN];
    let full = message.write_payload(&mut payload);
    let used = payload
        .get(..full)
        .unwrap_or_default()
        .iter()
        .rposition(|&b| b != 0)
        .map_or(1, |last| last + 1);
    let total = HEADER_LEN + used + CHECKSUM_LEN;
    let Some(frame) = out.get_mut(..total) else {
        return Err(EncodeError::BufferTooSmall { needed: total });
    };
    let id = message.id().to_le_bytes();
    let head = [
        STX_V2,
        used as u8, // used <= 54
        0,          // incompat_flags: unsigned
        0,          // compat_flags
        header.sequence,
        header.system_id,
        header.component_id,
        id[0],
        id[1],
        id[2],
    ];
    let body_end = HEADER_LEN + used;
    if let Some(dst) = frame.get_mut(..HEADER_LEN) {
        dst.copy_from_slice(&head);
    }
    if let (Some(dst), Some(src)) = (frame.get_mut(HEADER_LEN..body_end), payload.get(..used)) {
        dst.copy_from_slice(src);
    }
    let crc = x25(
        frame.get(1..body_end).unwrap_or_default(),
        message.crc_extra(),
    );
    if let Some(dst) = frame.get_mut(body_end..total) {
        dst.copy_from_slice(&crc.to_le_bytes());
    }
    Ok(total)
}
