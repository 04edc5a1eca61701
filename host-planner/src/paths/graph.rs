//! The search graph of the turn-aware all-pairs search: one state per directed edge (the edge the
//! vehicle arrives along), transitions for every turn the road width allows, with the objective's
//! cost, the travel time and the energy of each transition.
//!
//! Costs follow an additive model of the bang-bang profile: an edge costs its cruise time at the
//! maximum ground speed, and every slow-down to `vmin` (a turn that is not straight through, the
//! start and the end of a leg) adds the time lost braking and re-accelerating. This is exact when
//! the vehicle reaches `vmax` between slow-downs (stretches of at least `2·b1`) and an upper bound
//! otherwise (the true profile, [`crate::timing::SpeedProfile`], is never slower).

use crate::roadmap::{EdgeId, NodeId, Roadmap};
use crate::timing::{VehicleProfile, Wind};

use super::Objective;

/// Sentinel slot: "no predecessor" (the state leaves the source).
pub(crate) const NO_SLOT: u8 = u8::MAX;

/// One allowed move from a state: turn at the node, then fly the next edge.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Transition {
    /// The state reached (directed edge id).
    pub to: u32,
    /// Objective cost (time s, distance m or energy J).
    pub cost: f32,
    /// Time, s.
    pub time: f32,
    /// Energy, J.
    pub energy: f32,
}

/// The road width `et2(α)` a turn by `α` needs (SPEC.md "Road width"): braking `b1` plus the
/// turn's excursion `rmin·(csc(α/2) − 1)`, at most the U-turn's `b1 + 2·rmin`; zero for a
/// hover-capable vehicle.
// Private copy until `budget::et2` lands on main.
pub(crate) fn road_width(profile: &VehicleProfile, alpha: f64) -> f64 {
    if profile.hover_capable() {
        return 0.0;
    }
    let b1 = profile.braking_distance();
    let r = profile.rmin();
    let u_turn = b1 + 2.0 * r;
    let half = 0.5 * alpha;
    if half.sin() <= 1e-9 {
        return u_turn;
    }
    (b1 + r * (1.0 / half.sin() - 1.0)).min(u_turn)
}

/// Penalties of one slow-down to `vmin` relative to cruising at `vmax`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Penalties {
    /// Time lost braking from `vmax` to `vmin`, s (equal to the time lost re-accelerating).
    pub half_time: f64,
    /// Extra energy of the braking ramp over cruising the same distance, J.
    pub brake_energy: f64,
    /// Extra energy of the accelerating ramp over cruising the same distance, J.
    pub accel_energy: f64,
}

impl Penalties {
    pub(crate) fn of(profile: &VehicleProfile) -> Self {
        let (vmin, vmax, a) = (profile.vmin, profile.vmax, profile.amax);
        let ramp_t = (vmax - vmin) / a;
        let b1 = profile.braking_distance();
        let cruise_e = profile.power(vmax, 0.0) * b1 / vmax;
        Penalties {
            half_time: (vmax - vmin) * (vmax - vmin) / (2.0 * a * vmax),
            brake_energy: profile.energy.phase_energy(vmax, vmin, ramp_t, vmin) - cruise_e,
            accel_energy: profile.energy.phase_energy(vmin, vmax, ramp_t, vmin) - cruise_e,
        }
    }

    /// Objective cost of a slow-down at a turn (brake and re-accelerate), never negative.
    fn turn(&self, objective: Objective) -> (f32, f32, f32) {
        let t = 2.0 * self.half_time;
        let e = (self.brake_energy + self.accel_energy).max(0.0);
        let c = match objective {
            Objective::Time => t,
            Objective::Distance => 0.0,
            Objective::Energy => e,
        };
        (c as f32, t as f32, e as f32)
    }
}

/// Cruise cost of one directed edge, or `None` when the wind makes it unflyable.
#[derive(Debug, Clone, Copy)]
struct EdgeCost {
    length: f64,
    time: f64,
    energy: f64,
}

fn edge_cost(
    roadmap: &Roadmap,
    e: EdgeId,
    forward: bool,
    profile: &VehicleProfile,
    wind: &Wind,
) -> Option<EdgeCost> {
    let poly = &roadmap.edges[e as usize].polyline;
    let (mut length, mut time, mut energy) = (0.0, 0.0, 0.0);
    let cruise_p = profile.power(profile.vmax, 0.0);
    for w in poly.windows(2) {
        let (p, q) = if forward { (w[0], w[1]) } else { (w[1], w[0]) };
        let (dx, dy) = (q[0] - p[0], q[1] - p[1]);
        let l = dx.hypot(dy);
        if l == 0.0 {
            continue;
        }
        let g = wind.ground_speed(profile.vmax, [dx / l, dy / l])?;
        length += l;
        time += l / g;
        energy += cruise_p * l / g;
    }
    Some(EdgeCost {
        length,
        time,
        energy,
    })
}

/// The state graph. Directed edge `2e` flies edge `e` from `a` to `b`, `2e + 1` from `b` to `a`.
#[derive(Debug, Clone)]
pub(crate) struct StateGraph {
    /// Number of roadmap nodes.
    pub n_nodes: usize,
    /// Node each directed edge arrives at.
    pub head: Vec<NodeId>,
    /// Node each directed edge leaves.
    pub tail: Vec<NodeId>,
    /// Slot of each directed edge's undirected edge in `adjacency[head]`.
    pub slot_at_head: Vec<u8>,
    /// CSR of the roadmap adjacency: for node v, `adj[adj_start[v]..adj_start[v+1]]` is the list
    /// of directed edges *arriving* at v (one per incident edge, in the roadmap's slot order).
    pub adj_start: Vec<u32>,
    pub arriving: Vec<u32>,
    /// CSR of transitions from each state.
    pub trans_start: Vec<u32>,
    pub trans: Vec<Transition>,
    /// CSR of first moves from each node (leaving a source).
    pub first_start: Vec<u32>,
    pub first: Vec<Transition>,
    /// Added to every leg: braking to `vmin` at the end and accelerating from it at the start.
    pub leg_time: f32,
    pub leg_energy: f32,
    /// Number of turns refused by the road width.
    pub refused_turns: usize,
    /// Number of directed edges the wind makes unflyable.
    pub unflyable_edges: usize,
}

impl StateGraph {
    /// Builds the state graph. Self-loop edges are ignored. Fails when a node has more than 254
    /// incident edges (slots are stored as `u8`).
    pub(crate) fn build(
        roadmap: &Roadmap,
        profile: &VehicleProfile,
        wind: &Wind,
        objective: Objective,
    ) -> Result<Self, String> {
        let n_nodes = roadmap.nodes.len();
        let n_states = 2 * roadmap.edges.len();
        if let Some((v, adj)) = roadmap
            .adjacency
            .iter()
            .enumerate()
            .find(|(_, a)| a.len() >= NO_SLOT as usize)
        {
            return Err(format!(
                "node {v} has {} incident edges (at most 254 supported)",
                adj.len()
            ));
        }
        let head: Vec<NodeId> = (0..n_states)
            .map(|d| {
                let e = &roadmap.edges[d / 2];
                if d % 2 == 0 { e.b } else { e.a }
            })
            .collect();
        let tail: Vec<NodeId> = (0..n_states)
            .map(|d| {
                let e = &roadmap.edges[d / 2];
                if d % 2 == 0 { e.a } else { e.b }
            })
            .collect();
        let arrive = |e: EdgeId, at: NodeId| -> u32 {
            let edge = &roadmap.edges[e as usize];
            if edge.b == at { 2 * e } else { 2 * e + 1 }
        };
        let leave = |e: EdgeId, from: NodeId| -> u32 {
            let edge = &roadmap.edges[e as usize];
            if edge.a == from { 2 * e } else { 2 * e + 1 }
        };
        let mut slot_at_head = vec![NO_SLOT; n_states];
        let mut adj_start = Vec::with_capacity(n_nodes + 1);
        let mut arriving = Vec::new();
        adj_start.push(0);
        for (v, adj) in roadmap.adjacency.iter().enumerate() {
            for (k, &(e, _)) in adj.iter().enumerate() {
                let d = arrive(e, v as NodeId);
                slot_at_head[d as usize] = k as u8;
                arriving.push(d);
            }
            adj_start.push(arriving.len() as u32);
        }

        let costs: Vec<Option<EdgeCost>> = (0..n_states)
            .map(|d| {
                let e = (d / 2) as EdgeId;
                let edge = &roadmap.edges[d / 2];
                if edge.a == edge.b {
                    None
                } else {
                    edge_cost(roadmap, e, d % 2 == 0, profile, wind)
                }
            })
            .collect();
        let unflyable_edges = roadmap
            .edges
            .iter()
            .enumerate()
            .filter(|(_, e)| e.a != e.b)
            .map(|(i, _)| costs[2 * i].is_none() as usize + costs[2 * i + 1].is_none() as usize)
            .sum();
        let pen = Penalties::of(profile);
        let cost_of = |c: &EdgeCost| match objective {
            Objective::Time => c.time,
            Objective::Distance => c.length,
            Objective::Energy => c.energy,
        };
        let edge_transition = |d: u32, turn: (f32, f32, f32)| {
            costs[d as usize].map(|c| Transition {
                to: d,
                cost: turn.0 + cost_of(&c) as f32,
                time: turn.1 + c.time as f32,
                energy: turn.2 + c.energy as f32,
            })
        };

        let mut first_start = Vec::with_capacity(n_nodes + 1);
        let mut first = Vec::new();
        first_start.push(0);
        for (v, adj) in roadmap.adjacency.iter().enumerate() {
            for &(e, _) in adj {
                if let Some(t) = edge_transition(leave(e, v as NodeId), (0.0, 0.0, 0.0)) {
                    first.push(t);
                }
            }
            first_start.push(first.len() as u32);
        }

        let turn_cost = pen.turn(objective);
        let mut trans_start = Vec::with_capacity(n_states + 1);
        let mut trans = Vec::new();
        let mut refused_turns = 0;
        trans_start.push(0);
        for d in 0..n_states {
            let e_in = (d / 2) as EdgeId;
            let v = head[d];
            if costs[d].is_some() {
                let clearance = roadmap.nodes[v as usize].clearance;
                for &(e_out, _) in &roadmap.adjacency[v as usize] {
                    let d_out = leave(e_out, v);
                    if costs[d_out as usize].is_none() {
                        continue;
                    }
                    let alpha = roadmap.turn_angle(e_in, v, e_out);
                    if clearance < road_width(profile, alpha) {
                        refused_turns += 1;
                        continue;
                    }
                    let turn = if profile.is_straight_through(alpha) {
                        (0.0, 0.0, 0.0)
                    } else {
                        turn_cost
                    };
                    if let Some(t) = edge_transition(d_out, turn) {
                        trans.push(t);
                    }
                }
            }
            trans_start.push(trans.len() as u32);
        }

        let leg_time = 2.0 * pen.half_time;
        let leg_energy = pen.accel_energy + pen.brake_energy;
        Ok(StateGraph {
            n_nodes,
            head,
            tail,
            slot_at_head,
            adj_start,
            arriving,
            trans_start,
            trans,
            first_start,
            first,
            leg_time: leg_time as f32,
            leg_energy: leg_energy as f32,
            refused_turns,
            unflyable_edges,
        })
    }

    /// Number of states (directed edges).
    pub(crate) fn n_states(&self) -> usize {
        self.head.len()
    }

    /// The directed edges arriving at node `v`, in the roadmap's slot order.
    pub(crate) fn arriving_at(&self, v: NodeId) -> &[u32] {
        &self.arriving[self.adj_start[v as usize] as usize..self.adj_start[v as usize + 1] as usize]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn road_width_follows_spec() {
        let fw = VehicleProfile::fixed_wing();
        // α = 120°: b1 = 3.75, b2 = 2.5·(csc 60° − 1) = 0.387.
        let w = road_width(&fw, 120f64.to_radians());
        assert!((w - (3.75 + 2.5 * (2.0 / 3f64.sqrt() - 1.0))).abs() < 1e-12);
        assert!((road_width(&fw, PI) - 3.75).abs() < 1e-12);
        assert!((road_width(&fw, 0.0) - (3.75 + 5.0)).abs() < 1e-12);
        assert!(road_width(&fw, 0.01) <= 3.75 + 5.0);
        assert_eq!(road_width(&VehicleProfile::multirotor(), 0.0), 0.0);
    }

    #[test]
    fn penalty_matches_the_closed_form_loss() {
        let p = Penalties::of(&VehicleProfile::fixed_wing());
        // Braking 10 → 5 takes 0.5 s over 3.75 m, cruising that would take 0.375 s.
        assert!((p.half_time - 0.125).abs() < 1e-12);
        assert!(p.accel_energy > 0.0);
    }
}
