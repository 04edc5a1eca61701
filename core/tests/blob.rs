//! Blob encode/decode tests.
mod common;

use sortie_core::mission::{self, DecodeError};

#[test]
fn square_mission_round_trips() {
    let m = common::square_mission();
    let mut buf = vec![0u8; 4096];
    let n = mission::encode(&m, &mut buf).unwrap();
    let back = mission::decode(&buf[..n]).unwrap();
    assert_eq!(back.route, m.route);
    assert_eq!(back.profile, m.profile);
    assert_eq!(back.layers, m.layers);
}

#[test]
fn wrong_magic_is_rejected() {
    let m = common::square_mission();
    let mut buf = vec![0u8; 4096];
    let n = mission::encode(&m, &mut buf).unwrap();
    buf[0] ^= 1;
    assert_eq!(mission::decode(&buf[..n]), Err(DecodeError::BadMagic));
}
