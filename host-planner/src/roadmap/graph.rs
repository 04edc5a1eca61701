//! The roadmap graph: the filtered Voronoi nodes and edges in local ENU metres.
//!
//! This type is the contract between the roadmap stage (which builds it) and the travel-time
//! stage (which searches it). Edges are undirected; their polyline runs from `a` to `b`.

use serde::{Deserialize, Serialize};

/// Index of a node in [`Roadmap::nodes`].
pub type NodeId = u32;
/// Index of an edge in [`Roadmap::edges`].
pub type EdgeId = u32;

/// A roadmap node: a Voronoi vertex (or a polyline end) kept after filtering.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Node {
    /// Position, local ENU metres (east, north).
    pub pos: [f64; 2],
    /// Distance from the node to the nearest buffered obstacle (or the area boundary), metres.
    pub clearance: f64,
}

/// A roadmap edge: a polyline through free space between two nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Edge {
    /// First end node; `polyline[0]` is its position.
    pub a: NodeId,
    /// Second end node; `polyline.last()` is its position.
    pub b: NodeId,
    /// Vertices from `a` to `b`, both ends included (at least two points). Parabolic Voronoi arcs
    /// are already discretised.
    pub polyline: Vec<[f64; 2]>,
    /// Length of the polyline, metres.
    pub length: f64,
    /// Minimum distance from any point of the edge to the buffered obstacles, metres.
    pub clearance: f64,
}

/// The filtered roadmap.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Roadmap {
    /// Nodes.
    pub nodes: Vec<Node>,
    /// Undirected edges.
    pub edges: Vec<Edge>,
    /// For each node, the incident edges as `(edge, other end)`.
    pub adjacency: Vec<Vec<(EdgeId, NodeId)>>,
}

impl Roadmap {
    /// Builds the adjacency lists from nodes and edges.
    pub fn new(nodes: Vec<Node>, edges: Vec<Edge>) -> Self {
        let mut adjacency = vec![Vec::new(); nodes.len()];
        for (i, e) in edges.iter().enumerate() {
            let id = i as EdgeId;
            adjacency[e.a as usize].push((id, e.b));
            if e.b != e.a {
                adjacency[e.b as usize].push((id, e.a));
            }
        }
        Roadmap {
            nodes,
            edges,
            adjacency,
        }
    }

    /// The node at the other end of `edge` from `node`.
    pub fn other_end(&self, edge: EdgeId, node: NodeId) -> NodeId {
        let e = &self.edges[edge as usize];
        if e.a == node { e.b } else { e.a }
    }

    /// Unit tangent of `edge` as it leaves `node` (`node` must be one of its ends).
    pub fn departure_direction(&self, edge: EdgeId, node: NodeId) -> [f64; 2] {
        let e = &self.edges[edge as usize];
        let p = &e.polyline;
        let (from, to) = if e.a == node {
            (p[0], p[1.min(p.len() - 1)])
        } else {
            (p[p.len() - 1], p[p.len().saturating_sub(2)])
        };
        let (dx, dy) = (to[0] - from[0], to[1] - from[1]);
        let n = dx.hypot(dy);
        if n > 0.0 {
            [dx / n, dy / n]
        } else {
            [0.0, 0.0]
        }
    }

    /// The turn angle `α` at `node` when arriving along `e_in` and leaving along `e_out`, in the
    /// convention of the road width (docs/method.md, Road width et2): the angle between the two
    /// edges at the node, so `α = π` is straight through and `α → 0` is a U-turn.
    pub fn turn_angle(&self, e_in: EdgeId, node: NodeId, e_out: EdgeId) -> f64 {
        let u = self.departure_direction(e_in, node);
        let v = self.departure_direction(e_out, node);
        (u[0] * v[0] + u[1] * v[1]).clamp(-1.0, 1.0).acos()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn straight(a: NodeId, b: NodeId, pa: [f64; 2], pb: [f64; 2]) -> Edge {
        Edge {
            a,
            b,
            polyline: vec![pa, pb],
            length: 1.0,
            clearance: 1.0,
        }
    }

    #[test]
    fn turn_angle_is_pi_straight_through_and_small_for_u_turns() {
        let n = |x, y| Node {
            pos: [x, y],
            clearance: 5.0,
        };
        let nodes = vec![
            n(0.0, 0.0),
            n(1.0, 0.0),
            n(2.0, 0.0),
            n(1.0, 1.0),
            n(0.0, 0.01),
        ];
        let edges = vec![
            straight(0, 1, [0.0, 0.0], [1.0, 0.0]),
            straight(1, 2, [1.0, 0.0], [2.0, 0.0]),
            straight(1, 3, [1.0, 0.0], [1.0, 1.0]),
            straight(1, 4, [1.0, 0.0], [0.0, 0.01]),
        ];
        let r = Roadmap::new(nodes, edges);
        assert!((r.turn_angle(0, 1, 1) - std::f64::consts::PI).abs() < 1e-12);
        assert!((r.turn_angle(0, 1, 2) - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!(r.turn_angle(0, 1, 3) < 0.02);
        assert_eq!(r.adjacency[1].len(), 4);
        assert_eq!(r.other_end(2, 1), 3);
    }
}
