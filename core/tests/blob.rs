//! Blob tests: round trip (property), exhaustive corruption and truncation, out-of-range values.
mod common;

use proptest::prelude::*;
use sortie_core::config::{MAX_VEHICLES, MAX_WAYPOINTS};
use sortie_core::mission::{
    self, Contingency, DecodeError, EncodeError, Mission, Problem, Section, ValidationError,
    Waypoint,
};

fn both() -> (Mission, Vec<Contingency>) {
    (
        common::rich_mission(),
        vec![common::contingency_for(0), common::contingency_for(2)],
    )
}

#[test]
fn mirror_encoder_matches_core_encoder() {
    let (m, c) = both();
    assert_eq!(
        common::encode(&m, &c),
        common::seal(&common::raw_sections(&m, &c))
    );
}

#[test]
fn rich_mission_round_trips_with_contingencies() {
    let (m, c) = both();
    let blob = common::encode(&m, &c);
    let back = mission::decode(&blob).unwrap();
    assert_eq!(back.contingencies.count, 2);
    assert_eq!(back.contingencies.covered, 0b101);
    assert_eq!(
        Mission {
            contingencies: m.contingencies,
            ..back.clone()
        },
        m
    );
    let mut out = heapless::Vec::new();
    assert!(mission::contingency(&blob, &back, 2, &mut out).unwrap());
    assert_eq!(out, c[1].route);
    assert!(mission::contingency(&blob, &back, 0, &mut out).unwrap());
    assert_eq!(out, c[0].route);
    assert!(!mission::contingency(&blob, &back, 1, &mut out).unwrap());
    // Flash padding after the blob is ignored.
    let mut padded = blob.clone();
    padded.extend_from_slice(&[0xFF; 64]);
    assert_eq!(mission::decode(&padded).unwrap(), back);
}

#[test]
fn every_single_byte_change_is_rejected_with_a_specific_error() {
    let (m, c) = both();
    let blob = common::encode(&m, &c);
    let mut bad = blob.clone();
    let mut count = 0usize;
    for pos in 0..blob.len() {
        for delta in 1..=255u8 {
            bad[pos] = blob[pos].wrapping_add(delta);
            let err = mission::decode(&bad).expect_err("corrupt blob accepted");
            let ok = match pos {
                0..4 => err == DecodeError::BadMagic,
                4..6 => matches!(err, DecodeError::UnsupportedVersion(_)),
                6..8 => matches!(err, DecodeError::UnknownFlags(_)),
                8..12 => {
                    let declared = u32::from_le_bytes(bad[8..12].try_into().unwrap()) as usize;
                    if declared + 16 > blob.len() {
                        matches!(
                            err,
                            DecodeError::Truncated { .. } | DecodeError::TooLarge(_)
                        )
                    } else {
                        matches!(err, DecodeError::BadCrc { .. })
                    }
                }
                _ => matches!(err, DecodeError::BadCrc { .. }),
            };
            assert!(ok, "byte {pos} + {delta}: unexpected {err:?}");
            count += 1;
        }
        bad[pos] = blob[pos];
    }
    assert_eq!(count, blob.len() * 255);
    println!(
        "{} bytes, {count} single-byte changes, all rejected",
        blob.len()
    );
}

#[test]
fn every_truncation_is_rejected() {
    let (m, c) = both();
    let blob = common::encode(&m, &c);
    for n in 0..blob.len() {
        let err = mission::decode(&blob[..n]).expect_err("truncated blob accepted");
        assert!(
            matches!(err, DecodeError::Truncated { needed, got } if got as usize == n && needed as usize > n),
            "cut at {n}: {err:?}"
        );
    }
}

fn invalid(section: Section, index: u32, field: &'static str, problem: Problem) -> DecodeError {
    DecodeError::Invalid(ValidationError {
        section,
        index,
        field,
        problem,
    })
}

/// Seals `m` with the mirror encoder, decodes it, and checks the core's encoder refuses it too.
fn decode_raw(m: &Mission) -> Result<Mission, DecodeError> {
    let r = mission::decode(&common::seal(&common::raw_sections(m, &[])));
    if let Err(DecodeError::Invalid(e)) = r {
        let mut buf = vec![0u8; 64 * 1024];
        assert_eq!(mission::encode(m, &mut buf), Err(EncodeError::Invalid(e)));
    }
    r
}

type Mutation = Box<dyn Fn(&mut Mission)>;

#[test]
fn out_of_range_values_are_rejected() {
    let base = common::rich_mission();
    let cases: Vec<(Mutation, DecodeError)> = vec![
        (
            Box::new(|m| m.route[2].pos[0] = f32::NAN),
            invalid(Section::Route, 2, "pos.x", Problem::NotFinite),
        ),
        (
            Box::new(|m| m.route[0].t = -1.0),
            invalid(Section::Route, 0, "t", Problem::Negative),
        ),
        (
            Box::new(|m| m.route[3].t = m.route[2].t),
            invalid(Section::Route, 3, "t", Problem::NotIncreasing),
        ),
        (
            Box::new(|m| m.route[3].t = m.route[2].t + 1.0),
            invalid(Section::Route, 3, "t", Problem::TooFast),
        ),
        (
            Box::new(|m| m.route[1].half_width = 0.0),
            invalid(Section::Route, 1, "half_width", Problem::NotPositive),
        ),
        (
            Box::new(|m| m.route[1].speed = 11.0),
            invalid(Section::Route, 1, "speed", Problem::OutOfRange),
        ),
        (
            Box::new(|m| m.route[1].pos[2] = 60.0),
            invalid(Section::Route, 1, "pos.z", Problem::OutOfRange),
        ),
        (
            Box::new(|m| m.route.truncate(1)),
            invalid(Section::Route, 1, "len", Problem::TooShort),
        ),
        (
            Box::new(|m| m.profile.vmin = 12.0),
            invalid(Section::Profile, 0, "vmin", Problem::MinAboveMax),
        ),
        (
            Box::new(|m| m.profile.vmax = f32::INFINITY),
            invalid(Section::Profile, 0, "vmax", Problem::NotFinite),
        ),
        (
            Box::new(|m| m.profile.tau_x = -0.25),
            invalid(Section::Profile, 0, "tau_x", Problem::NotPositive),
        ),
        (
            Box::new(|m| m.profile.period = 1.0),
            invalid(Section::Profile, 0, "period", Problem::OutOfRange),
        ),
        (
            Box::new(|m| m.profile.alt_min = 55.0),
            invalid(Section::Profile, 0, "alt_min", Problem::MinAboveMax),
        ),
        (
            Box::new(|m| m.budget.et1 = 20.0),
            invalid(Section::Budget, 0, "et1", Problem::OutOfRange),
        ),
        (
            Box::new(|m| m.origin.lat_e7 = 900_000_001),
            invalid(Section::Origin, 0, "lat_e7", Problem::OutOfRange),
        ),
        (
            Box::new(|m| m.vehicle_id = 3),
            invalid(Section::Identity, 0, "vehicle_id", Problem::BadIndex),
        ),
        (
            Box::new(|m| m.fleet_size = 17),
            invalid(Section::Identity, 0, "fleet_size", Problem::OutOfRange),
        ),
        (
            Box::new(|m| m.layers.layers[1] = 20.0),
            invalid(Section::Layers, 1, "layers", Problem::OutOfRange),
        ),
        (
            Box::new(|m| m.layers.layers[2] = 35.0),
            invalid(Section::Layers, 2, "layers", Problem::NotIncreasing),
        ),
        (
            Box::new(|m| m.layers.fallback = 0),
            invalid(Section::Layers, 0, "fallback", Problem::Duplicate),
        ),
        (
            Box::new(|m| m.roadmap.edges[4].b = 9),
            invalid(Section::Edges, 4, "b", Problem::BadIndex),
        ),
        (
            Box::new(|m| m.roadmap.nodes[2].clearance = -1.0),
            invalid(Section::Nodes, 2, "clearance", Problem::Negative),
        ),
        (
            Box::new(|m| m.roadmap.base = 5),
            invalid(Section::Base, 0, "base", Problem::BadIndex),
        ),
        (
            Box::new(|m| m.neighbours[0].vehicle = 1),
            invalid(Section::Neighbours, 0, "vehicle", Problem::BadIndex),
        ),
        (
            Box::new(|m| m.neighbours[1].len = 4),
            invalid(Section::Neighbours, 1, "len", Problem::BadIndex),
        ),
        (
            Box::new(|m| m.neighbour_points[4].t = 0.5),
            invalid(Section::NeighbourPoints, 4, "t", Problem::NotIncreasing),
        ),
        (
            Box::new(|m| m.failsafe.warning = 0.4),
            invalid(Section::Failsafe, 0, "caution", Problem::MinAboveMax),
        ),
        (
            Box::new(|m| m.failsafe.lost_link_timeout = f32::NAN),
            invalid(
                Section::Failsafe,
                0,
                "lost_link_timeout",
                Problem::NotFinite,
            ),
        ),
    ];
    assert!(decode_raw(&base).is_ok());
    for (i, (mutate, want)) in cases.iter().enumerate() {
        let mut m = base.clone();
        mutate(&mut m);
        assert_eq!(decode_raw(&m), Err(*want), "case {i}");
    }
}

#[test]
fn counts_over_capacity_are_rejected_before_reading_entries() {
    let m = common::square_mission();
    let mut sections = common::raw_sections(&m, &[]);
    let w = m.route[0];
    let mut route = postcard::to_allocvec(&((MAX_WAYPOINTS + 1) as u32)).unwrap();
    for _ in 0..=MAX_WAYPOINTS {
        route.extend(postcard::to_allocvec(&w).unwrap());
    }
    sections[4] = route;
    assert_eq!(
        mission::decode(&common::seal(&sections)),
        Err(DecodeError::OverCapacity {
            section: Section::Route,
            count: 1025,
            capacity: 1024
        })
    );
    // A huge declared count with no entries behind it.
    let mut sections = common::raw_sections(&m, &[]);
    sections[11] = postcard::to_allocvec(&u32::MAX).unwrap();
    assert!(matches!(
        mission::decode(&common::seal(&sections)),
        Err(DecodeError::OverCapacity {
            section: Section::Neighbours,
            ..
        })
    ));
    let mut sections = common::raw_sections(&m, &[]);
    sections[14] = postcard::to_allocvec(&((MAX_VEHICLES + 1) as u32)).unwrap();
    assert!(matches!(
        mission::decode(&common::seal(&sections)),
        Err(DecodeError::OverCapacity {
            section: Section::Contingencies,
            ..
        })
    ));
}

#[test]
fn structural_errors_are_distinct() {
    let (m, c) = both();
    // Trailing bytes inside the sealed payload.
    let mut sections = common::raw_sections(&m, &c);
    sections.push(vec![0]);
    assert_eq!(
        mission::decode(&common::seal(&sections)),
        Err(DecodeError::TrailingBytes(1))
    );
    // A section cut short inside the sealed payload.
    let mut sections = common::raw_sections(&m, &c);
    sections[13].pop();
    sections.truncate(14);
    assert_eq!(
        mission::decode(&common::seal(&sections)),
        Err(DecodeError::Malformed(Section::Failsafe))
    );
    // An enum tag out of range.
    let mut sections = common::raw_sections(&m, &c);
    sections[5] = vec![7];
    assert_eq!(
        mission::decode(&common::seal(&sections)),
        Err(DecodeError::Malformed(Section::Launch))
    );
    // A contingency for the vehicle itself, and a duplicate.
    let mut bad = c.clone();
    bad[0].lost = 1;
    assert_eq!(
        mission::decode(&common::seal(&common::raw_sections(&m, &bad))),
        Err(invalid(
            Section::Contingencies,
            0,
            "lost",
            Problem::BadIndex
        ))
    );
    let mut bad = c.clone();
    bad[1].lost = 0;
    assert_eq!(
        mission::decode(&common::seal(&common::raw_sections(&m, &bad))),
        Err(invalid(
            Section::Contingencies,
            1,
            "lost",
            Problem::Duplicate
        ))
    );
    let mut bad = c.clone();
    bad[1].route[3].t = -2.0;
    assert_eq!(
        mission::decode(&common::seal(&common::raw_sections(&m, &bad))),
        Err(invalid(
            Section::Contingencies,
            65536 + 3,
            "t",
            Problem::Negative
        ))
    );
    // Unknown version and flags.
    let mut blob = common::encode(&m, &c);
    blob[4] = 2;
    assert_eq!(
        mission::decode(&blob),
        Err(DecodeError::UnsupportedVersion(2))
    );
    let mut blob = common::encode(&m, &c);
    blob[6] = 1;
    assert_eq!(mission::decode(&blob), Err(DecodeError::UnknownFlags(1)));
    // Encoder: a buffer that is too small.
    let mut small = [0u8; 40];
    assert!(matches!(
        mission::encode(&m, &mut small),
        Err(EncodeError::BufferFull(_))
    ));
}

fn arb_mission() -> impl Strategy<Value = (Mission, Vec<Contingency>)> {
    (
        2usize..40,
        any::<u64>(),
        (1u8..=16),
        prop::collection::vec((-500.0f32..500.0, -500.0f32..500.0, 0.5f32..12.0), 2..60),
        prop::collection::vec((-500.0f32..500.0, -500.0f32..500.0, 0.0f32..30.0), 0..40),
        (any::<i32>(), any::<i32>(), -100.0f32..3000.0),
        any::<bool>(),
    )
        .prop_map(|(n, seed, fleet, legs, nodes, origin, hover)| {
            let mut m = common::rich_mission();
            if hover {
                m.profile = sortie_core::mission::VehicleProfile::paper_multirotor();
            }
            m.fleet_size = fleet.max(3);
            m.vehicle_id = (seed % u64::from(m.fleet_size)) as u8;
            m.neighbours.clear();
            m.neighbour_points.clear();
            m.origin.lat_e7 = origin.0 % 900_000_000;
            m.origin.lon_e7 = origin.1 % 1_800_000_000;
            m.origin.alt_m = origin.2;
            m.route.clear();
            let mut t = (seed % 100) as f32;
            let mut p = [0.0f32, 0.0, 30.0];
            for (i, (x, y, dt)) in legs.iter().take(n).enumerate() {
                let q = [*x, *y, if i % 2 == 0 { 30.0 } else { 45.0 }];
                if i > 0 {
                    let d = ((q[0] - p[0]).powi(2) + (q[1] - p[1]).powi(2) + (q[2] - p[2]).powi(2))
                        .sqrt();
                    t += d / 10.0 * 1.01 + dt;
                }
                m.route
                    .push(Waypoint {
                        pos: q.into(),
                        t,
                        speed: dt.min(10.0),
                        half_width: 1.0 + dt,
                    })
                    .unwrap();
                p = q;
            }
            m.roadmap.nodes.clear();
            m.roadmap.edges.clear();
            for (x, y, c) in &nodes {
                m.roadmap
                    .nodes
                    .push(sortie_core::mission::RoadNode {
                        pos: [*x, *y].into(),
                        clearance: *c,
                    })
                    .unwrap();
            }
            for i in 1..m.roadmap.nodes.len() {
                let a = (seed as usize + i * 7) % i;
                m.roadmap
                    .edges
                    .push(sortie_core::mission::RoadEdge {
                        a: a as u16,
                        b: i as u16,
                        clearance: 3.0,
                    })
                    .unwrap();
            }
            m.roadmap.base = if nodes.is_empty() {
                0
            } else {
                (seed as usize % nodes.len()) as u16
            };
            let others: Vec<u8> = (0..m.fleet_size).filter(|&k| k != m.vehicle_id).collect();
            let c = others
                .iter()
                .take((seed % 4) as usize)
                .map(|&k| {
                    let mut c = common::contingency_for(k);
                    c.route[1].t += k as f32;
                    for w in c.route.iter_mut().skip(2) {
                        w.t += k as f32;
                    }
                    c
                })
                .collect();
            (m, c)
        })
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]
    #[test]
    fn encode_decode_is_identity((m, c) in arb_mission()) {
        let blob = common::encode(&m, &c);
        let back = mission::decode(&blob).unwrap();
        prop_assert_eq!(Mission { contingencies: m.contingencies, ..back.clone() }, m);
        prop_assert_eq!(usize::from(back.contingencies.count), c.len());
        for ci in &c {
            let mut out = heapless::Vec::new();
            prop_assert!(mission::contingency(&blob, &back, ci.lost, &mut out).unwrap());
            prop_assert_eq!(&out, &ci.route);
        }
        // Re-encoding the decoded mission gives the same bytes.
        prop_assert_eq!(common::encode(&back, &c), blob);
    }
}

/// Recomputes the header's length and CRC so that a mutated payload reaches the decoder's
/// section parsing and validation (the CRC would otherwise stop it first).
fn reseal(blob: &mut [u8]) {
    let n = (blob.len() - 16) as u32;
    blob[8..12].copy_from_slice(&n.to_le_bytes());
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);
    let mut d = crc.digest();
    d.update(&blob[..12]);
    d.update(&blob[16..]);
    let c = d.finalize();
    blob[12..16].copy_from_slice(&c.to_le_bytes());
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]
    /// Resealed random corruption (byte changes, cuts, insertions) never panics the decoder,
    /// and whatever it accepts is a mission that validates and re-encodes.
    #[test]
    fn resealed_corruption_is_rejected_or_valid(
        edits in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>(), 0u8..3), 1..8),
    ) {
        let (m, c) = both();
        let mut blob = common::encode(&m, &c);
        for (at, byte, kind) in edits {
            let i = 16 + at.index(blob.len() - 16);
            match kind {
                0 => blob[i] = byte,
                1 => blob.truncate(i.max(17)),
                _ => blob.insert(i, byte),
            }
        }
        reseal(&mut blob);
        if let Ok(back) = mission::decode(&blob) {
            prop_assert!(mission::validate::mission(&back).is_ok());
            let mut buf = vec![0u8; 64 * 1024];
            prop_assert!(mission::encode(&back, &mut buf).is_ok());
        }
    }

    /// Arbitrary bytes behind a valid header never panic the decoder.
    #[test]
    fn random_payloads_never_panic(payload in prop::collection::vec(any::<u8>(), 0..600)) {
        let mut blob = b"SRTM\x01\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00\x00".to_vec();
        blob.extend(payload);
        reseal(&mut blob);
        let _ = mission::decode(&blob);
    }
}

/// Found by the `blob_payload` fuzz target: a payload the decoder accepts although it is not
/// byte for byte what the encoder writes. Re-encoded, the mission decodes the same; only the
/// contingency index's offset and CRC, which locate that section in its own blob, differ.
#[test]
fn an_accepted_payload_round_trips_apart_from_the_contingency_locator() {
    let hex = "00010000000000003244020000003100ffff0000ff0000400000002b3f00001a00000000000000000000000000000000002d2bfa010000470200000000000032040200000037ffffff0000ff200000830000000000000000002b3f00000000000a1a0000000000007e02000000000000d52b00010000000000000080000000002f0301000300250400000000000200000460003b600001d2496b03e4000000";
    let payload: Vec<u8> = (0..hex.len() / 2)
        .map(|i| u8::from_str_radix(&hex[2 * i..2 * i + 2], 16).unwrap())
        .collect();
    let mut blob = Vec::new();
    blob.extend_from_slice(&mission::MAGIC);
    blob.extend_from_slice(&mission::VERSION.to_le_bytes());
    blob.extend_from_slice(&[0; 10]);
    blob.extend_from_slice(&payload);
    reseal(&mut blob);
    let m = mission::decode(&blob).expect("the fuzzer's payload is accepted");
    let mut buf = vec![0u8; sortie_core::config::MAX_BLOB_BYTES];
    let n = mission::encode(&m, &mut buf).expect("re-encodes");
    let mut again = mission::decode(&buf[..n]).expect("decodes");
    assert_ne!(n, blob.len(), "the input is not the encoder's own bytes");
    again.contingencies.offset = m.contingencies.offset;
    again.contingencies.crc = m.contingencies.crc;
    assert!(again == m);
}
