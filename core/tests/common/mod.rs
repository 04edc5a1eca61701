//! Hand-built missions for the core's tests.
#![allow(dead_code)]

use heapless::Vec;
use sortie_core::mission::{AltitudeLayers, ErrorBudget, Mission, VehicleProfile, Waypoint};

/// The paper's error budget.
pub fn paper_budget() -> ErrorBudget {
    ErrorBudget {
        e_map: 6.0,
        e_pos: 4.0,
        e_wind: 3.75,
        et1: 13.75,
    }
}

/// A square circuit of four 50 m legs at 30 m, flown at `speed` (≥ vmin), starting at t = 1 s.
pub fn square_route(speed: f32, half_width: f32) -> Vec<Waypoint, 1024> {
    let corners = [
        [0.0, 0.0],
        [50.0, 0.0],
        [50.0, 50.0],
        [0.0, 50.0],
        [0.0, 0.0],
    ];
    let mut r = Vec::new();
    for (i, c) in corners.iter().enumerate() {
        let w = Waypoint {
            pos: [c[0], c[1], 30.0].into(),
            t: 1.0 + i as f32 * 50.0 / speed,
            speed,
            half_width,
        };
        r.push(w).unwrap();
    }
    r
}

/// The square of [`square_route`] with the speed schedule of the 1D optimal control
/// (docs/method.md, Step 7: speed profiles):
/// `vmin` at each corner, accelerating at ≤ amax to `vmax` mid-leg and braking back.
pub fn square_route_slow_corners(p: &VehicleProfile, half_width: f32) -> Vec<Waypoint, 1024> {
    let pts = [
        [0.0, 0.0],
        [25.0, 0.0],
        [50.0, 0.0],
        [50.0, 25.0],
        [50.0, 50.0],
        [25.0, 50.0],
        [0.0, 50.0],
        [0.0, 25.0],
        [0.0, 0.0],
    ];
    let mut r = Vec::new();
    let mut t = 1.0;
    for (i, c) in pts.iter().enumerate() {
        let corner = i % 2 == 0;
        let speed = if corner { p.vmin } else { p.vmax };
        if i > 0 {
            t += 25.0 / (0.5 * (p.vmin + p.vmax));
        }
        r.push(Waypoint {
            pos: [c[0], c[1], 30.0].into(),
            t,
            speed,
            half_width,
        })
        .unwrap();
    }
    r
}

/// The square route as a one-vehicle mission with the paper's fixed-wing profile.
pub fn square_mission() -> Mission {
    let mut layers = Vec::new();
    layers.push(30.0).unwrap();
    layers.push(40.0).unwrap();
    Mission {
        vehicle_id: 0,
        fleet_size: 1,
        profile: VehicleProfile::paper_fixed_wing(),
        budget: paper_budget(),
        route: square_route(8.0, 7.75),
        layers: AltitudeLayers {
            layers,
            nominal: 0,
            fallback: 1,
        },
        ..Default::default()
    }
}

/// A richer mission: roadmap, neighbours, three layers, non-default failsafe settings.
pub fn rich_mission() -> Mission {
    use sortie_core::mission::{
        FailsafeAction, GeoOrigin, NeighbourSchedule, RoadEdge, RoadNode, SchedulePoint,
    };
    let mut m = square_mission();
    m.vehicle_id = 1;
    m.fleet_size = 3;
    m.origin = GeoOrigin {
        lat_e7: 403_912_345,
        lon_e7: -869_876_543,
        alt_m: 210.5,
    };
    m.layers.layers.push(45.0).unwrap();
    for (i, p) in [
        [0.0, 0.0],
        [50.0, 0.0],
        [50.0, 50.0],
        [0.0, 50.0],
        [-20.0, 0.0],
    ]
    .iter()
    .enumerate()
    {
        m.roadmap
            .nodes
            .push(RoadNode {
                pos: (*p).into(),
                clearance: 8.0 + i as f32,
            })
            .unwrap();
    }
    for (a, b) in [(0, 1), (1, 2), (2, 3), (3, 0), (0, 4)] {
        m.roadmap
            .edges
            .push(RoadEdge {
                a,
                b,
                clearance: 7.5,
            })
            .unwrap();
    }
    m.roadmap.base = 4;
    for (k, v) in [0u8, 2].iter().enumerate() {
        m.neighbours
            .push(NeighbourSchedule {
                vehicle: *v,
                start: (k * 3) as u16,
                len: 3,
            })
            .unwrap();
        for j in 0..3 {
            m.neighbour_points
                .push(SchedulePoint {
                    pos: [100.0 * k as f32, 10.0 * j as f32, 30.0].into(),
                    t: 1.0 + 5.0 * j as f32,
                })
                .unwrap();
        }
    }
    m.failsafe.on_breach = FailsafeAction::ReturnToBase;
    m.failsafe.separation = 12.0;
    m
}

/// A contingency route for the loss of `lost`: the square flown as a figure with an extra leg.
pub fn contingency_for(lost: u8) -> sortie_core::mission::Contingency {
    let mut route = square_route(8.0, 7.0);
    let t0 = route[0].t;
    for w in route.iter_mut() {
        w.t -= t0;
    }
    sortie_core::mission::Contingency { lost, route }
}

/// The sections of the blob payload of `m` encoded independently of the core's encoder (the
/// wire format mirrored with postcard + std), so tests can write values the encoder refuses.
pub fn raw_sections(
    m: &Mission,
    contingencies: &[sortie_core::mission::Contingency],
) -> std::vec::Vec<std::vec::Vec<u8>> {
    use postcard::to_allocvec as enc;
    fn seq<T: serde::Serialize>(items: &[T]) -> std::vec::Vec<u8> {
        let mut out = enc(&(items.len() as u32)).unwrap();
        for it in items {
            out.extend(enc(it).unwrap());
        }
        out
    }
    let mut cont = enc(&(contingencies.len() as u32)).unwrap();
    for c in contingencies {
        cont.extend(enc(&c.lost).unwrap());
        cont.extend(seq(&c.route));
    }
    vec![
        enc(&(m.vehicle_id, m.fleet_size)).unwrap(),
        enc(&m.origin).unwrap(),
        enc(&m.profile).unwrap(),
        enc(&m.budget).unwrap(),
        seq(&m.route),
        enc(&m.launch).unwrap(),
        seq(&m.layers.layers),
        enc(&(m.layers.nominal, m.layers.fallback)).unwrap(),
        seq(&m.roadmap.nodes),
        seq(&m.roadmap.edges),
        enc(&m.roadmap.base).unwrap(),
        seq(&m.neighbours),
        seq(&m.neighbour_points),
        enc(&m.failsafe).unwrap(),
        cont,
    ]
}

/// Header + payload with a correct CRC, from raw sections.
pub fn seal(sections: &[std::vec::Vec<u8>]) -> std::vec::Vec<u8> {
    let payload: std::vec::Vec<u8> = sections.concat();
    let mut blob = std::vec::Vec::new();
    blob.extend_from_slice(b"SRTM");
    blob.extend_from_slice(&1u16.to_le_bytes());
    blob.extend_from_slice(&0u16.to_le_bytes());
    blob.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    let crc = crc::Crc::<u32>::new(&crc::CRC_32_ISO_HDLC);
    let mut d = crc.digest();
    d.update(&blob[..12]);
    d.update(&payload);
    blob.extend_from_slice(&d.finalize().to_le_bytes());
    blob.extend_from_slice(&payload);
    blob
}

/// Encodes with the core's encoder into a fresh vector.
pub fn encode(m: &Mission, c: &[sortie_core::mission::Contingency]) -> std::vec::Vec<u8> {
    let mut buf = vec![0u8; 64 * 1024];
    let n = sortie_core::mission::encode_with_contingencies(m, c, &mut buf).unwrap();
    buf.truncate(n);
    buf
}
