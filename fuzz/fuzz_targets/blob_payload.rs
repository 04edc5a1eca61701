//! Fuzzes the blob's payload behind a valid header and CRC, so the section decoders and the
//! validation run on every input instead of stopping at the CRC check. Accepted payloads must
//! re-encode to a mission that decodes identically, apart from the contingency index's offset
//! and CRC, which locate the contingency section in *its* blob (an accepted payload need not
//! be byte for byte what the encoder writes, so the section can move); nothing may panic.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sortie_core::mission::{HEADER_LEN, MAGIC, VERSION, decode, encode};

const CRC: crc::Crc<u32> = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);

fuzz_target!(|payload: &[u8]| {
    let mut blob = Vec::with_capacity(HEADER_LEN + payload.len());
    blob.extend_from_slice(&MAGIC);
    blob.extend_from_slice(&VERSION.to_le_bytes());
    blob.extend_from_slice(&0u16.to_le_bytes());
    blob.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    let mut digest = CRC.digest();
    digest.update(&blob);
    digest.update(payload);
    blob.extend_from_slice(&digest.finalize().to_le_bytes());
    blob.extend_from_slice(payload);
    if let Ok(mission) = decode(&blob) {
        let mut buf = vec![0u8; sortie_core::config::MAX_BLOB_BYTES];
        let n = encode(&mission, &mut buf).expect("a decoded mission re-encodes");
        let mut again = decode(&buf[..n]).expect("re-encoded mission decodes");
        again.contingencies.offset = mission.contingencies.offset;
        again.contingencies.crc = mission.contingencies.crc;
        assert!(again == mission);
    }
});
