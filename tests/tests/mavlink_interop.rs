//! The core's own MAVLink 2 codec (`sortie_core::mavlink`) against the reference `mavlink` crate:
//! frames written by one are read by the other, field for field, and both write the same bytes.

use mavlink::dialects::common::{
    HEARTBEAT_DATA, LOCAL_POSITION_NED_DATA, MavAutopilot, MavFrame, MavMessage, MavModeFlag,
    MavSeverity, MavState, MavType, PositionTargetTypemask, SET_POSITION_TARGET_LOCAL_NED_DATA,
    STATUSTEXT_DATA,
};
use mavlink::{MavHeader, MavlinkReader, MavlinkVersion};
use proptest::prelude::*;
use sortie_core::mavlink as ours;

const SYS: u8 = 1;
const COMP: u8 = 191;

fn ours_encode(seq: u8, m: &ours::Message) -> Vec<u8> {
    let mut out = [0u8; ours::MAX_FRAME_LEN];
    let h = ours::Header {
        sequence: seq,
        system_id: SYS,
        component_id: COMP,
    };
    let n = ours::encode(&h, m, &mut out).expect("frame fits");
    out[..n].to_vec()
}

fn theirs_encode(seq: u8, m: &MavMessage) -> Vec<u8> {
    let mut out = Vec::new();
    let h = MavHeader {
        system_id: u32::from(SYS),
        component_id: COMP,
        sequence: seq,
    };
    mavlink::write_v2_msg(&mut out, h, m).expect("write to a Vec");
    out
}

fn theirs_decode(bytes: &[u8]) -> (MavHeader, MavMessage) {
    MavlinkReader::new(bytes)
        .read_message::<MavMessage>(MavlinkVersion::V2)
        .expect("mavlink crate accepts our frame")
}

fn ours_decode(bytes: &[u8]) -> ours::Received {
    let mut p = ours::Parser::new();
    let mut got = None;
    for &b in bytes {
        p.push(b);
        while let Some(r) = p.poll() {
            got = Some(r.expect("our parser accepts their frame"));
        }
    }
    got.expect("a frame was decoded")
}

/// Both directions plus byte equality for one pair of equivalent messages.
fn check(seq: u8, ours_msg: ours::Message, theirs_msg: MavMessage) {
    let a = ours_encode(seq, &ours_msg);
    let b = theirs_encode(seq, &theirs_msg);
    assert_eq!(a, b, "frames differ for {ours_msg:?}");
    let (h, m) = theirs_decode(&a);
    assert_eq!((h.sequence, h.system_id, h.component_id), (seq, 1, COMP));
    assert_eq!(m, theirs_msg);
    let r = ours_decode(&b);
    assert_eq!(r.message, ours_msg);
    assert_eq!(r.header.sequence, seq);
}

#[test]
fn heartbeat_matches() {
    let ours_msg = ours::Message::Heartbeat(ours::Heartbeat {
        custom_mode: 0x0102_0304,
        mav_type: 18,
        autopilot: 8,
        base_mode: 0x80 | 0x01,
        system_status: 4,
        mavlink_version: 3,
    });
    let theirs_msg = MavMessage::HEARTBEAT(HEARTBEAT_DATA {
        custom_mode: 0x0102_0304,
        mavtype: MavType::MAV_TYPE_ONBOARD_CONTROLLER,
        autopilot: MavAutopilot::MAV_AUTOPILOT_INVALID,
        base_mode: MavModeFlag::MAV_MODE_FLAG_SAFETY_ARMED
            | MavModeFlag::MAV_MODE_FLAG_CUSTOM_MODE_ENABLED,
        system_status: MavState::MAV_STATE_ACTIVE,
        mavlink_version: 3,
    });
    check(7, ours_msg, theirs_msg);
}

#[test]
fn statustext_matches_including_extensions() {
    let text = "VERDICT route=done clearance=12.3m alarms=0";
    let mut ours_st = ours::StatusText::new(ours::severity::NOTICE, text);
    ours_st.id = 513;
    ours_st.chunk_seq = 2;
    let theirs_msg = MavMessage::STATUSTEXT(STATUSTEXT_DATA {
        severity: MavSeverity::MAV_SEVERITY_NOTICE,
        text: text.into(),
        id: 513,
        chunk_seq: 2,
    });
    check(200, ours::Message::StatusText(ours_st), theirs_msg);
}

#[test]
fn zero_payload_keeps_one_byte() {
    let ours_msg = ours::Message::LocalPositionNed(ours::LocalPositionNed::default());
    let theirs_msg = MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA::default());
    check(0, ours_msg, theirs_msg);
}

fn finite() -> impl Strategy<Value = f32> {
    -1.0e4f32..1.0e4
}

proptest! {
    #[test]
    fn local_position_ned_matches(
        seq in any::<u8>(), t in any::<u32>(),
        p in prop::array::uniform6(finite()),
    ) {
        let ours_msg = ours::Message::LocalPositionNed(ours::LocalPositionNed {
            time_boot_ms: t, x: p[0], y: p[1], z: p[2], vx: p[3], vy: p[4], vz: p[5],
        });
        let theirs_msg = MavMessage::LOCAL_POSITION_NED(LOCAL_POSITION_NED_DATA {
            time_boot_ms: t, x: p[0], y: p[1], z: p[2], vx: p[3], vy: p[4], vz: p[5],
        });
        check(seq, ours_msg, theirs_msg);
    }

    #[test]
    fn velocity_setpoint_matches(
        seq in any::<u8>(), t in any::<u32>(), v in prop::array::uniform3(finite()),
    ) {
        let ours_msg = ours::Message::SetPositionTargetLocalNed(
            ours::SetPositionTargetLocalNed::velocity(t, 1, 1, v),
        );
        let theirs_msg = MavMessage::SET_POSITION_TARGET_LOCAL_NED(SET_POSITION_TARGET_LOCAL_NED_DATA {
            time_boot_ms: t,
            vx: v[0], vy: v[1], vz: v[2],
            type_mask: PositionTargetTypemask::from_bits_retain(ours::type_mask::VELOCITY_ONLY),
            target_system: 1,
            target_component: 1,
            coordinate_frame: MavFrame::MAV_FRAME_LOCAL_NED,
            ..Default::default()
        });
        check(seq, ours_msg, theirs_msg);
    }

    #[test]
    fn statustext_text_round_trips(text in "[ -~]{0,50}", sev in 0u8..8) {
        let ours_msg = ours::Message::StatusText(ours::StatusText::new(sev, &text));
        let a = ours_encode(1, &ours_msg);
        let (_, m) = theirs_decode(&a);
        let MavMessage::STATUSTEXT(st) = m else { panic!("wrong message {m:?}") };
        prop_assert_eq!(st.text.to_str().expect("ASCII"), text.as_str());
        prop_assert_eq!(st.severity as u8, sev);
    }
}

#[test]
fn full_velocity_only_mask_names_the_right_bits() {
    let m = PositionTargetTypemask::POSITION_TARGET_TYPEMASK_X_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_Y_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_Z_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AX_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AY_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_AZ_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_IGNORE
        | PositionTargetTypemask::POSITION_TARGET_TYPEMASK_YAW_RATE_IGNORE;
    assert_eq!(m.bits(), ours::type_mask::VELOCITY_ONLY);
}
