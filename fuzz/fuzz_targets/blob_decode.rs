//! Any byte string given to the vehicle's blob decoder is either accepted (and then re-encodes to
//! a blob that decodes to the same mission) or rejected with an error; it never panics.
#![no_main]

use libfuzzer_sys::fuzz_target;
use sortie_core::mission::{decode, encode};

fuzz_target!(|data: &[u8]| {
    if let Ok(mission) = decode(data) {
        let mut buf = vec![0u8; sortie_core::config::MAX_BLOB_BYTES];
        let n = encode(&mission, &mut buf).expect("a decoded mission re-encodes");
        let again = decode(&buf[..n]).expect("a re-encoded mission decodes");
        assert!(again == mission, "decode(encode(m)) != m");
    }
});
