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
use super::response::TurnResponse;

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

/// The clearance a turn by `α` needs at a node. A turn the vehicle slows down for needs the
/// road width `et2(α)` (docs/method.md, Road width et2; [`crate::budget::et2`]: braking room `b1`
/// plus the turn's excursion at `vmin`). A node flown straight through (see
/// [`VehicleProfile::is_straight_through`]) involves no braking, so it needs only the excursion
/// of the small turn at full speed, `(vmax²/amax)·(csc(α/2) − 1)` (zero for α = π). A
/// hover-capable vehicle needs none.
pub fn required_clearance(profile: &VehicleProfile, alpha: f64) -> f64 {
    if profile.hover_capable() {
        return 0.0;
    }
    if profile.is_straight_through(alpha) {
        let r = profile.vmax * profile.vmax / profile.amax;
        return r * (1.0 / (0.5 * alpha).sin() - 1.0);
    }
    crate::budget::et2(alpha, profile.vmin, profile.vmax, profile.amax)
}

/// Turns sharper than this (`α` below it, a heading change above 135°) are flown as a loop by
/// the schedules (`schedule::insert_uturn_loops`), so only the road width `et2` checks them.
pub const LOOP_MAX_ALPHA: f64 = std::f64::consts::FRAC_PI_4;

fn neg(d: [f64; 2]) -> [f64; 2] {
    [-d[0], -d[1]]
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

/// The state graph. A state is a directed edge, numbered by the node it arrives at: the states
/// arriving at node `v` are `adj_start[v]..adj_start[v + 1]`, in the roadmap's adjacency order,
/// so a state's slot at its head is `state − adj_start[head]`.
#[derive(Debug, Clone)]
pub(crate) struct StateGraph {
    /// Number of roadmap nodes.
    pub n_nodes: usize,
    /// Node each state arrives at.
    pub head: Vec<NodeId>,
    /// Node each state leaves.
    pub tail: Vec<NodeId>,
    /// Roadmap edge of each state.
    pub edge_of: Vec<EdgeId>,
    /// Slot of each state in its head's adjacency list.
    pub slot_at_head: Vec<u8>,
    /// First state arriving at each node (CSR, `n_nodes + 1` entries).
    pub adj_start: Vec<u32>,
    /// CSR of the transitions from each state: target state and objective cost (the hot data),
    /// then time and energy.
    pub trans_start: Vec<u32>,
    pub trans_to: Vec<u32>,
    pub trans_cost: Vec<f32>,
    pub trans_acc: Vec<[f32; 2]>,
    /// CSR of the first moves from each node (leaving a source), same layout.
    pub first_start: Vec<u32>,
    pub first: Vec<Transition>,
    /// Added to every leg: braking to `vmin` at the end and accelerating from it at the start.
    pub leg_time: f32,
    pub leg_energy: f32,
    /// Bucket width of the search queue: a quarter of the mean transition cost.
    pub bucket_width: f32,
    /// Largest transition cost.
    pub max_step: f32,
    /// Number of turns refused by the road width or by the flown response
    /// ([`super::response`]).
    pub refused_turns: usize,
    /// Number of directed edges the wind makes unflyable.
    pub unflyable_edges: usize,
}

/// Why a roadmap cannot be turned into a state graph.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum GraphError {
    /// A node has more incident edges than a `u8` slot can number.
    #[error("node {node} has {edges} incident edges (at most 254 supported)")]
    TooManyIncidentEdges {
        /// The node.
        node: usize,
        /// Its incident edges.
        edges: usize,
    },
}

/// The profile whose turns a vehicle flies over the ground in `wind`: one that cannot fly
/// slower than vmin turns at up to vmin + |w| over the ground, so its turn needs the room of
/// that speed.
fn ground_speed_profile(profile: &VehicleProfile, wind: &Wind) -> VehicleProfile {
    if wind.is_calm() || profile.hover_capable() {
        return profile.clone();
    }
    let mut q = profile.clone();
    q.vmin += wind.speed;
    q.vmax += wind.speed;
    q
}

/// The state graph's transitions in compressed rows, with the states renumbered by head node
/// (the order of `order`) for locality; `first` is renumbered in place. Returns the row
/// starts, and per transition its target, cost and `[time, energy]`.
#[allow(clippy::type_complexity)]
fn renumber(
    n_states: usize,
    order: &[u32],
    trans_start: &[u32],
    trans: &[Transition],
    first: &mut [Transition],
) -> (Vec<u32>, Vec<u32>, Vec<f32>, Vec<[f32; 2]>) {
    let mut perm = vec![u32::MAX; n_states];
    for (new, &d) in order.iter().enumerate() {
        perm[d as usize] = new as u32;
    }
    let mut new_trans_start = Vec::with_capacity(order.len() + 1);
    let (mut trans_to, mut trans_cost, mut trans_acc) = (Vec::new(), Vec::new(), Vec::new());
    new_trans_start.push(0);
    for &d in order {
        let d = d as usize;
        for t in &trans[trans_start[d] as usize..trans_start[d + 1] as usize] {
            trans_to.push(perm[t.to as usize]);
            trans_cost.push(t.cost);
            trans_acc.push([t.time, t.energy]);
        }
        new_trans_start.push(trans_to.len() as u32);
    }
    for t in first.iter_mut() {
        t.to = perm[t.to as usize];
    }
    (new_trans_start, trans_to, trans_cost, trans_acc)
}

impl StateGraph {
    /// Builds the state graph. Self-loop edges are ignored. Fails when a node has more than 254
    /// incident edges (slots are stored as `u8`).
    pub(crate) fn build(
        roadmap: &Roadmap,
        profile: &VehicleProfile,
        wind: &Wind,
        objective: Objective,
    ) -> Result<Self, GraphError> {
        let n_nodes = roadmap.nodes.len();
        let n_states = 2 * roadmap.edges.len();
        if let Some((v, adj)) = roadmap
            .adjacency
            .iter()
            .enumerate()
            .find(|(_, a)| a.len() >= NO_SLOT as usize)
        {
            return Err(GraphError::TooManyIncidentEdges {
                node: v,
                edges: adj.len(),
            });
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
        let mut first: Vec<Transition> = Vec::new();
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
        let turn_profile = ground_speed_profile(profile, wind);
        // Every turn is also flown (the tracker and the vehicle model in the wind), except the
        // U-turns that the schedules fly as loops.
        let mut response = TurnResponse::new(profile, wind);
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
                    let alpha = if e_in == e_out {
                        0.0
                    } else {
                        roadmap.turn_angle(e_in, v, e_out)
                    };
                    if clearance < required_clearance(&turn_profile, alpha)
                        || (alpha >= LOOP_MAX_ALPHA
                            && clearance
                                < response.need(
                                    neg(roadmap.departure_direction(e_in, v)),
                                    roadmap.departure_direction(e_out, v),
                                ))
                    {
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
        let all = trans.iter().chain(first.iter()).map(|t| t.cost);
        let (sum, count, max_step) = all.fold((0.0f64, 0usize, 0.0f32), |(s, c, m), x| {
            (s + x as f64, c + 1, m.max(x))
        });
        let bucket_width = if count > 0 {
            (sum / count as f64 / 4.0) as f32
        } else {
            1.0
        };
        let order = &arriving;
        let (new_trans_start, trans_to, trans_cost, trans_acc) =
            renumber(n_states, order, &trans_start, &trans, &mut first);
        Ok(StateGraph {
            bucket_width,
            max_step,
            n_nodes,
            head: order.iter().map(|&d| head[d as usize]).collect(),
            tail: order.iter().map(|&d| tail[d as usize]).collect(),
            edge_of: order.iter().map(|&d| d / 2).collect(),
            slot_at_head: order.iter().map(|&d| slot_at_head[d as usize]).collect(),
            adj_start,
            trans_start: new_trans_start,
            trans_to,
            trans_cost,
            trans_acc,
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

    /// The states of the largest strongly connected component of the transition graph (ties:
    /// the one found first): from any of them every other can be reached, so a vehicle that
    /// arrives at a target in one of them can always go on to any target it can arrive at in
    /// one of them. Iterative Tarjan, linear in states + transitions.
    pub(crate) fn largest_scc(&self) -> Vec<bool> {
        let n = self.n_states();
        const UNSEEN: u32 = u32::MAX;
        let mut index = vec![UNSEEN; n];
        let mut low = vec![0u32; n];
        let mut on_stack = vec![false; n];
        let mut stack: Vec<u32> = Vec::new();
        // Call stack: (state, next transition to look at).
        let mut calls: Vec<(u32, u32)> = Vec::new();
        let mut next_index = 0u32;
        let mut best: Vec<u32> = Vec::new();
        for root in 0..n as u32 {
            if index[root as usize] != UNSEEN {
                continue;
            }
            calls.push((root, self.trans_start[root as usize]));
            index[root as usize] = next_index;
            low[root as usize] = next_index;
            next_index += 1;
            stack.push(root);
            on_stack[root as usize] = true;
            while let Some(&mut (v, ref mut k)) = calls.last_mut() {
                let end = self.trans_start[v as usize + 1];
                if *k < end {
                    let w = self.trans_to[*k as usize];
                    *k += 1;
                    if index[w as usize] == UNSEEN {
                        index[w as usize] = next_index;
                        low[w as usize] = next_index;
                        next_index += 1;
                        stack.push(w);
                        on_stack[w as usize] = true;
                        calls.push((w, self.trans_start[w as usize]));
                    } else if on_stack[w as usize] {
                        low[v as usize] = low[v as usize].min(index[w as usize]);
                    }
                    continue;
                }
                calls.pop();
                if let Some(&(parent, _)) = calls.last() {
                    low[parent as usize] = low[parent as usize].min(low[v as usize]);
                }
                if low[v as usize] == index[v as usize] {
                    let mut comp = Vec::new();
                    while let Some(w) = stack.pop() {
                        on_stack[w as usize] = false;
                        comp.push(w);
                        if w == v {
                            break;
                        }
                    }
                    if comp.len() > best.len() {
                        best = comp;
                    }
                }
            }
        }
        let mut live = vec![false; n];
        for d in best {
            live[d as usize] = true;
        }
        live
    }

    /// The states arriving at node `v`, in the roadmap's slot order.
    pub(crate) fn arriving_at(&self, v: NodeId) -> std::ops::Range<u32> {
        self.adj_start[v as usize]..self.adj_start[v as usize + 1]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn required_clearance_is_et2_for_turns_and_small_straight_through() {
        let fw = VehicleProfile::fixed_wing();
        // α = 120°: b1 = 3.75, b2 = 2.5·(csc 60° − 1) = 0.387.
        let w = required_clearance(&fw, 120f64.to_radians());
        assert!((w - (3.75 + 2.5 * (2.0 / 3f64.sqrt() - 1.0))).abs() < 1e-12);
        assert!((required_clearance(&fw, 0.0) - (3.75 + 5.0)).abs() < 1e-12);
        // Straight through: no braking room; a 5° kink at 10 m/s bulges 10·(csc 87.5° − 1).
        assert_eq!(required_clearance(&fw, PI), 0.0);
        let kink = required_clearance(&fw, 175f64.to_radians());
        assert!((kink - 10.0 * (1.0 / 87.5f64.to_radians().sin() - 1.0)).abs() < 1e-12);
        assert_eq!(required_clearance(&VehicleProfile::multirotor(), 0.0), 0.0);
    }

    #[test]
    fn penalty_matches_the_closed_form_loss() {
        let p = Penalties::of(&VehicleProfile::fixed_wing());
        // Braking 10 → 5 takes 0.5 s over 3.75 m, cruising that would take 0.375 s.
        assert!((p.half_time - 0.125).abs() < 1e-12);
        assert!(p.accel_energy > 0.0);
    }
}
