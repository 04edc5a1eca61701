//! A mission at full capacity, shared by the core's benchmarks.
#![allow(dead_code)]

use sortie_core::config::{
    MAX_EDGES, MAX_NEIGHBOUR_POINTS, MAX_NODES, MAX_VEHICLES, MAX_WAYPOINTS,
};
use sortie_core::mission::{
    AltitudeLayers, Contingency, ErrorBudget, Mission, NeighbourSchedule, RoadEdge, RoadNode,
    SchedulePoint, VehicleProfile, Waypoint,
};

/// Brick-wall lattice: 32 × 64 nodes, 10 m apart, degree ≤ 3 like a Voronoi roadmap, topped up
/// with diagonals to exactly `MAX_EDGES` edges. The last node is isolated (a worst-case
/// unreachable goal) when `isolate_last`.
pub fn lattice(m: &mut Mission, isolate_last: bool) {
    let (w, h) = (32usize, MAX_NODES / 32);
    m.roadmap.nodes.clear();
    m.roadmap.edges.clear();
    for j in 0..h {
        for i in 0..w {
            m.roadmap
                .nodes
                .push(RoadNode {
                    pos: [i as f32 * 10.0, j as f32 * 10.0].into(),
                    clearance: 20.0,
                })
                .unwrap();
        }
    }
    let id = |i: usize, j: usize| (j * w + i) as u16;
    let last = id(w - 1, h - 1);
    let add = |a: u16, b: u16, m: &mut Mission| {
        if m.roadmap.edges.len() < MAX_EDGES && !(isolate_last && (a == last || b == last)) {
            m.roadmap
                .edges
                .push(RoadEdge {
                    a,
                    b,
                    clearance: 15.0,
                })
                .unwrap();
        }
    };
    for j in 0..h {
        for i in 0..w - 1 {
            add(id(i, j), id(i + 1, j), m);
        }
    }
    for j in 0..h - 1 {
        for i in ((j % 2)..w).step_by(2) {
            add(id(i, j), id(i, j + 1), m);
        }
    }
    let mut k = 0;
    while m.roadmap.edges.len() < MAX_EDGES && k < w * h {
        let (i, j) = (k % (w - 1), (k / (w - 1)) % (h - 1));
        add(id(i, j), id(i + 1, j + 1), m);
        k += 37;
    }
    m.roadmap.base = 0;
}

/// A lawnmower route of `MAX_WAYPOINTS` waypoints over the lattice at 8 m/s.
pub fn long_route() -> heapless::Vec<Waypoint, MAX_WAYPOINTS> {
    let mut r = heapless::Vec::new();
    let mut t = 1.0;
    let mut prev: Option<[f32; 3]> = None;
    for k in 0..MAX_WAYPOINTS {
        let row = k / 16;
        let col = if row % 2 == 0 { k % 16 } else { 15 - k % 16 };
        let p = [col as f32 * 20.0, row as f32 * 10.0, 30.0];
        if let Some(q) = prev {
            t += ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2)).sqrt() / 8.0;
        }
        r.push(Waypoint {
            pos: p.into(),
            t,
            speed: 8.0,
            half_width: 10.0,
        })
        .unwrap();
        prev = Some(p);
    }
    r
}

/// The full-capacity mission (every container full) and one contingency per other vehicle,
/// each of `MAX_WAYPOINTS` waypoints.
pub fn full() -> (Mission, Vec<Contingency>) {
    let mut layers = heapless::Vec::new();
    for a in [25.0, 30.0, 35.0, 40.0, 45.0, 50.0] {
        layers.push(a).unwrap();
    }
    let mut m = Mission {
        vehicle_id: 0,
        fleet_size: MAX_VEHICLES as u8,
        profile: VehicleProfile::paper_fixed_wing(),
        budget: ErrorBudget {
            e_map: 6.0,
            e_pos: 4.0,
            e_wind: 3.75,
            et1: 13.75,
        },
        route: long_route(),
        layers: AltitudeLayers {
            layers,
            nominal: 1,
            fallback: 3,
        },
        ..Default::default()
    };
    lattice(&mut m, false);
    let per = MAX_NEIGHBOUR_POINTS / (MAX_VEHICLES - 1);
    for v in 1..MAX_VEHICLES {
        let start = m.neighbour_points.len();
        for k in 0..per {
            m.neighbour_points
                .push(SchedulePoint {
                    pos: [v as f32 * 20.0, k as f32 * 5.0, 30.0].into(),
                    t: 1.0 + k as f32,
                })
                .unwrap();
        }
        m.neighbours
            .push(NeighbourSchedule {
                vehicle: v as u8,
                start: start as u16,
                len: per as u16,
            })
            .unwrap();
    }
    let mut cs = Vec::new();
    for v in 1..MAX_VEHICLES {
        let mut route = long_route();
        let t0 = route[0].t;
        for w in route.iter_mut() {
            w.t -= t0;
        }
        cs.push(Contingency {
            lost: v as u8,
            route,
        });
    }
    (m, cs)
}
