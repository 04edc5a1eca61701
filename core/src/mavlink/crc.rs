//! MAVLink's checksum: CRC-16/MCRF4XX ("X.25" in the MAVLink docs) over the frame after the start
//! byte, followed by the message's `CRC_EXTRA` byte (a hash of the message definition, so two ends
//! that disagree about a message's layout reject each other's frames).

use crc::{CRC_16_MCRF4XX, Crc};

use super::messages::{Heartbeat, LocalPositionNed, SetPositionTargetLocalNed, StatusText};

const X25: Crc<u16> = Crc::<u16>::new(&CRC_16_MCRF4XX);

/// The MAVLink checksum of `bytes` (everything after the start byte, up to the end of the
/// payload) with `crc_extra` appended.
#[must_use]
pub fn x25(bytes: &[u8], crc_extra: u8) -> u16 {
    let mut digest = X25.digest();
    digest.update(bytes);
    digest.update(&[crc_extra]);
    digest.finalize()
}

/// `CRC_EXTRA` of a message id this module knows, `None` for any other id.
#[must_use]
pub const fn crc_extra(msgid: u32) -> Option<u8> {
    match msgid {
        Heartbeat::ID => Some(Heartbeat::CRC_EXTRA),
        LocalPositionNed::ID => Some(LocalPositionNed::CRC_EXTRA),
        SetPositionTargetLocalNed::ID => Some(SetPositionTargetLocalNed::CRC_EXTRA),
        StatusText::ID => Some(StatusText::CRC_EXTRA),
        _ => None,
    }
}

#[cfg(test)]
#[allow(clippy::unwrap_used, clippy::indexing_slicing, clippy::panic)]
mod tests {
    use super::*;

    #[test]
    fn x25_matches_the_catalogue_check_value() {
        // CRC-16/MCRF4XX check value over "123456789" is 0x6F91; appending CRC_EXTRA is one more
        // byte, so check the plain digest through the same engine.
        assert_eq!(X25.checksum(b"123456789"), 0x6F91);
    }

    #[test]
    fn unknown_ids_have_no_crc_extra() {
        assert_eq!(crc_extra(1), None);
        assert_eq!(crc_extra(0), Some(50));
        assert_eq!(crc_extra(32), Some(185));
        assert_eq!(crc_extra(84), Some(143));
        assert_eq!(crc_extra(253), Some(83));
    }
}
