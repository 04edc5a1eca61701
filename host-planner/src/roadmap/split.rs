//! Splitting of long roadmap edges so that no edge is longer than `max_edge_length_m`.
//!
//! Merging degree-2 chains (see [`super::filter`]) can leave a whole street, or the whole loop
//! around a block, as one edge; since every roadmap node is a surveillance target by default,
//! such a roadmap has too few targets. An edge longer than the limit is cut into the fewest
//! pieces that honour it, spaced as evenly as possible:
//!
//! * a cut goes at an original Voronoi vertex of the chain (a merged joint) when one lies within
//!   a quarter of the limit of the ideal, evenly spaced position (so nodes stay Voronoi vertices,
//!   as in the paper);
//! * otherwise at the point of the polyline at the ideal arc length (snapped to a polyline vertex
//!   within one centimetre, so that both pieces leave the node along a segment of usable length).
//!
//! Every cut is a straight-through node for the turn check: a cut is only accepted where
//! `clearance ≥ et2(α)` for the turn profile, `α` being the bend of the polyline there (`π`
//! inside a segment; a merged joint passes by construction, the merge having checked the same
//! bend). Node and piece clearances are exact: the distance to the two Voronoi sites of the
//! polyline segment(s) at the point (the nearest sites by the Voronoi property).

use super::geom::dist;
use super::voronoi::{Site, Sites};
use crate::budget::et2;

/// Snap distance from an interpolated cut to a polyline vertex, metres.
const SNAP_M: f64 = 0.01;

/// A merged chain to split: the polyline, the Voronoi sites of each of its segments, and the
/// merged Voronoi vertices inside it.
#[derive(Debug, Clone)]
pub struct Chain<'a> {
    /// Polyline from the first end to the second (at least two points).
    pub polyline: &'a [[f64; 2]],
    /// The two sites of each segment (`polyline.len() - 1` entries).
    pub seg_sites: &'a [[Site; 2]],
    /// Merged Voronoi vertices inside the chain: `(polyline index, vertex id, clearance)`, in
    /// increasing index order.
    pub joints: &'a [(usize, u32, f64)],
}

/// A new node inside a split edge.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Cut {
    /// At a merged Voronoi vertex.
    Vertex {
        /// Diagram vertex id.
        id: u32,
        /// Position, metres.
        pos: [f64; 2],
        /// Clearance, metres.
        clearance: f64,
    },
    /// At an interpolated point of the polyline (or one of its non-Voronoi vertices).
    Point {
        /// Position, metres.
        pos: [f64; 2],
        /// Exact clearance, metres.
        clearance: f64,
    },
}

impl Cut {
    /// Position of the cut, metres.
    pub fn pos(&self) -> [f64; 2] {
        match *self {
            Cut::Vertex { pos, .. } | Cut::Point { pos, .. } => pos,
        }
    }
    /// Clearance of the cut, metres.
    pub fn clearance(&self) -> f64 {
        match *self {
            Cut::Vertex { clearance, .. } | Cut::Point { clearance, .. } => clearance,
        }
    }
}

/// One piece of a split edge.
#[derive(Debug, Clone, PartialEq)]
pub struct Piece {
    /// Polyline of the piece (at least two points).
    pub polyline: Vec<[f64; 2]>,
    /// Its length, metres.
    pub length: f64,
    /// Its exact clearance (minimum distance of its segments to their sites), metres.
    pub clearance: f64,
}

/// The result of [`split`]: `pieces.len() == cuts.len() + 1`; cut `k` joins pieces `k`, `k + 1`.
#[derive(Debug, Clone, PartialEq)]
pub struct Split {
    /// The pieces, from the first end to the second.
    pub pieces: Vec<Piece>,
    /// The new nodes between them.
    pub cuts: Vec<Cut>,
    /// Whether a piece is still longer than the limit (no admissible cut point was found).
    pub unsplit: bool,
}

/// Where a cut lies on the polyline: at vertex `k`, or inside segment `i` at point `p`.
#[derive(Debug, Clone, Copy)]
enum At {
    Vertex(usize),
    Inside(usize, [f64; 2]),
}

fn point_clearance(sites: &Sites, ss: [Site; 2], p: [f64; 2]) -> f64 {
    ss[0].dist_point(sites, p).min(ss[1].dist_point(sites, p))
}

fn bend(a: [f64; 2], v: [f64; 2], b: [f64; 2]) -> f64 {
    let (u, w) = ([a[0] - v[0], a[1] - v[1]], [b[0] - v[0], b[1] - v[1]]);
    let n = u[0].hypot(u[1]) * w[0].hypot(w[1]);
    if n <= 0.0 {
        return 0.0;
    }
    ((u[0] * w[0] + u[1] * w[1]) / n).clamp(-1.0, 1.0).acos()
}

/// Splits `chain` into pieces no longer than `max_len` (no split when `max_len <= 0`), with cuts
/// admissible for the turn profile `(vmin, vmax, amax)`.
pub fn split(chain: &Chain, sites: &Sites, max_len: f64, profile: (f64, f64, f64)) -> Split {
    let p = chain.polyline;
    let n = p.len();
    let mut cum = vec![0.0; n];
    for i in 1..n {
        cum[i] = cum[i - 1] + dist(p[i - 1], p[i]);
    }
    let total = cum[n - 1];
    let (vmin, vmax, amax) = profile;
    let straight_ok = |c: f64| c >= et2(std::f64::consts::PI, vmin, vmax, amax);

    // Clearance and admissibility of a candidate position.
    let candidate =
        |at: At| -> Option<Cut> {
            match at {
                At::Vertex(k) => {
                    if let Some(&(_, id, clearance)) = chain.joints.iter().find(|j| j.0 == k) {
                        return Some(Cut::Vertex {
                            id,
                            pos: p[k],
                            clearance,
                        });
                    }
                    let c = point_clearance(sites, chain.seg_sites[k - 1], p[k])
                        .min(point_clearance(sites, chain.seg_sites[k], p[k]));
                    let alpha = bend(p[k - 1], p[k], p[k + 1]);
                    (c >= et2(alpha, vmin, vmax, amax)).then_some(Cut::Point {
                        pos: p[k],
                        clearance: c,
                    })
                }
                At::Inside(i, q) => {
                    let c = point_clearance(sites, chain.seg_sites[i], q);
                    straight_ok(c).then_some(Cut::Point {
                        pos: q,
                        clearance: c,
                    })
                }
            }
        };
    // The polyline position at arc length `s` (strictly inside the polyline).
    let locate = |s: f64| -> At {
        let i = cum.partition_point(|&c| c <= s).clamp(1, n - 1) - 1;
        let len = cum[i + 1] - cum[i];
        if s - cum[i] < SNAP_M && i > 0 {
            return At::Vertex(i);
        }
        if cum[i + 1] - s < SNAP_M && i + 1 < n - 1 {
            return At::Vertex(i + 1);
        }
        let t = if len > 0.0 { (s - cum[i]) / len } else { 0.0 };
        let q = [
            p[i][0] + t * (p[i + 1][0] - p[i][0]),
            p[i][1] + t * (p[i + 1][1] - p[i][1]),
        ];
        At::Inside(i, q)
    };
    let at_len = |at: At| match at {
        At::Vertex(k) => cum[k],
        At::Inside(i, q) => cum[i] + dist(p[i], q),
    };

    let mut cuts: Vec<(At, Cut)> = Vec::new();
    let mut unsplit = false;
    if max_len > 0.0 {
        let mut s0 = 0.0;
        loop {
            let rest = total - s0;
            let m = (rest / max_len).ceil();
            if m <= 1.0 {
                break;
            }
            let ideal = s0 + rest / m;
            // Window keeping this piece and the remaining ones within the limit.
            let lo = (total - (m - 1.0) * max_len).max(s0 + SNAP_M);
            let hi = (s0 + max_len).min(total - SNAP_M);
            let tol = 0.25 * max_len;
            let joint = chain
                .joints
                .iter()
                .filter(|j| {
                    let s = cum[j.0];
                    s >= lo && s <= hi && (s - ideal).abs() <= tol
                })
                .min_by(|a, b| {
                    (cum[a.0] - ideal)
                        .abs()
                        .total_cmp(&(cum[b.0] - ideal).abs())
                        .then(a.0.cmp(&b.0))
                })
                .map(|j| At::Vertex(j.0));
            let found = joint
                .and_then(|at| candidate(at).map(|c| (at, c)))
                .or_else(|| {
                    // Interpolated points, nearest to the ideal first, 1 m apart over the window.
                    let steps = ((hi - lo).max(0.0)).ceil() as usize + 1;
                    (0..=2 * steps).find_map(|k| {
                        let off = (k.div_ceil(2)) as f64 * if k % 2 == 1 { 1.0 } else { -1.0 };
                        let s = ideal + off;
                        if s < lo || s > hi {
                            return None;
                        }
                        let at = locate(s);
                        let s_at = at_len(at);
                        if s_at <= s0 || s_at > s0 + max_len || total - s_at > (m - 1.0) * max_len {
                            return None;
                        }
                        candidate(at).map(|c| (at, c))
                    })
                });
            match found {
                Some((at, c)) => {
                    s0 = at_len(at);
                    cuts.push((at, c));
                }
                None => {
                    unsplit = true;
                    break;
                }
            }
        }
    }

    // Cut the polyline at the chosen positions.
    let piece = |poly: Vec<[f64; 2]>, first_seg: usize| -> Piece {
        let mut length = 0.0;
        let mut clearance = f64::INFINITY;
        for (j, w) in poly.windows(2).enumerate() {
            length += dist(w[0], w[1]);
            for s in chain.seg_sites[first_seg + j] {
                clearance = clearance.min(s.dist_segment(sites, w[0], w[1]));
            }
        }
        Piece {
            polyline: poly,
            length,
            clearance,
        }
    };
    let mut pieces = Vec::with_capacity(cuts.len() + 1);
    let mut cur: Vec<[f64; 2]> = vec![p[0]];
    let mut cur_first_seg = 0;
    let mut next_vertex = 1;
    for (at, _) in &cuts {
        let (upto, q, next_first) = match *at {
            At::Vertex(k) => (k, p[k], k),
            At::Inside(i, q) => (i, q, i),
        };
        cur.extend_from_slice(&p[next_vertex..=upto]);
        if matches!(at, At::Inside(..)) {
            cur.push(q);
        }
        pieces.push(piece(std::mem::take(&mut cur), cur_first_seg));
        cur.push(q);
        cur_first_seg = next_first;
        next_vertex = upto + 1;
    }
    cur.extend_from_slice(&p[next_vertex..]);
    pieces.push(piece(cur, cur_first_seg));
    Split {
        pieces,
        cuts: cuts.into_iter().map(|(_, c)| c).collect(),
        unsplit,
    }
}

/// Splits a closed chain (an edge from a node to itself) into at least three pieces: as
/// [`split`], and when that gives fewer than two cuts (no admissible cut point), cut at the merged
/// Voronoi vertex nearest the middle (admissible: the merge checked its bend) and split each half.
pub fn split_loop(chain: &Chain, sites: &Sites, max_len: f64, profile: (f64, f64, f64)) -> Split {
    let out = split(chain, sites, max_len, profile);
    if out.cuts.len() >= 2 || chain.joints.is_empty() {
        return out;
    }
    let p = chain.polyline;
    let mut cum = vec![0.0; p.len()];
    for i in 1..p.len() {
        cum[i] = cum[i - 1] + dist(p[i - 1], p[i]);
    }
    let half = 0.5 * cum[p.len() - 1];
    let &(k, id, clearance) = chain
        .joints
        .iter()
        .min_by(|a, b| (cum[a.0] - half).abs().total_cmp(&(cum[b.0] - half).abs()))
        .expect("non-empty");
    let second: Vec<(usize, u32, f64)> = chain
        .joints
        .iter()
        .filter(|j| j.0 > k)
        .map(|&(i, v, c)| (i - k, v, c))
        .collect();
    let first_joints: Vec<(usize, u32, f64)> =
        chain.joints.iter().copied().filter(|j| j.0 < k).collect();
    let a = split(
        &Chain {
            polyline: &p[..=k],
            seg_sites: &chain.seg_sites[..k],
            joints: &first_joints,
        },
        sites,
        max_len,
        profile,
    );
    let b = split(
        &Chain {
            polyline: &p[k..],
            seg_sites: &chain.seg_sites[k..],
            joints: &second,
        },
        sites,
        max_len,
        profile,
    );
    let mut cuts = a.cuts;
    cuts.push(Cut::Vertex {
        id,
        pos: p[k],
        clearance,
    });
    cuts.extend(b.cuts);
    let mut pieces = a.pieces;
    pieces.extend(b.pieces);
    Split {
        pieces,
        cuts,
        unsplit: a.unsplit || b.unsplit,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A corridor between the lines y = -10 and y = +10 (segment sites 0 and 1).
    fn corridor() -> Sites {
        Sites {
            seg: vec![
                [[-1000.0, -10.0], [1000.0, -10.0]],
                [[1000.0, 10.0], [-1000.0, 10.0]],
            ],
            ..Sites::default()
        }
    }

    fn check(chain: &Chain, sites: &Sites, max_len: f64, out: &Split) {
        let p = chain.polyline;
        assert_eq!(out.pieces.len(), out.cuts.len() + 1);
        assert!(!out.unsplit);
        let total: f64 = p.windows(2).map(|w| dist(w[0], w[1])).sum();
        let sum: f64 = out.pieces.iter().map(|q| q.length).sum();
        assert!((sum - total).abs() < 1e-9, "{sum} vs {total}");
        assert_eq!(out.pieces[0].polyline[0], p[0]);
        assert_eq!(
            *out.pieces.last().unwrap().polyline.last().unwrap(),
            p[p.len() - 1]
        );
        for (k, c) in out.cuts.iter().enumerate() {
            assert_eq!(*out.pieces[k].polyline.last().unwrap(), c.pos());
            assert_eq!(out.pieces[k + 1].polyline[0], c.pos());
            // Exact clearance: distance to the two walls.
            let want = (c.pos()[1] + 10.0).abs().min((10.0 - c.pos()[1]).abs());
            assert!((c.clearance() - want).abs() < 1e-12, "{c:?}");
        }
        for q in &out.pieces {
            assert!(q.length <= max_len + 1e-9, "{} > {max_len}", q.length);
            assert!(q.polyline.len() >= 2);
            let want = q
                .polyline
                .iter()
                .map(|v| (v[1] + 10.0).abs().min((10.0 - v[1]).abs()))
                .fold(f64::INFINITY, f64::min);
            assert!((q.clearance - want).abs() < 1e-12);
        }
        let _ = sites;
    }

    #[test]
    fn a_straight_edge_is_cut_evenly_at_interpolated_points() {
        let sites = corridor();
        let poly = [[0.0, 0.0], [500.0, 0.0]];
        let ss = [[Site::Segment(0), Site::Segment(1)]];
        let chain = Chain {
            polyline: &poly,
            seg_sites: &ss,
            joints: &[],
        };
        let out = split(&chain, &sites, 60.0, (5.0, 10.0, 10.0));
        check(&chain, &sites, 60.0, &out);
        assert_eq!(out.pieces.len(), 9); // ceil(500 / 60)
        for q in &out.pieces {
            assert!((q.length - 500.0 / 9.0).abs() < 1e-9);
        }
        assert!(out.cuts.iter().all(|c| matches!(c, Cut::Point { .. })));
        // No limit, or an edge already short enough: unchanged.
        for max in [0.0, 500.0] {
            let out = split(&chain, &sites, max, (5.0, 10.0, 10.0));
            assert_eq!(out.pieces.len(), 1);
            assert_eq!(out.pieces[0].polyline, poly.to_vec());
        }
    }

    #[test]
    fn merged_voronoi_vertices_are_preferred_near_the_ideal_cut() {
        let sites = corridor();
        // A zigzag inside the corridor, vertices every 10 m; indices 4 and 13 are joints.
        let poly: Vec<[f64; 2]> = (0..=20)
            .map(|i| [i as f64 * 10.0, if i % 2 == 0 { 0.0 } else { 1.0 }])
            .collect();
        let ss = vec![[Site::Segment(0), Site::Segment(1)]; poly.len() - 1];
        let joints = [(4usize, 7u32, 10.0), (13, 8, 9.0)];
        let chain = Chain {
            polyline: &poly,
            seg_sites: &ss,
            joints: &joints,
        };
        let max = 80.0;
        let out = split(&chain, &sites, max, (0.0, 10.0, 10.0));
        let total: f64 = poly.windows(2).map(|w| dist(w[0], w[1])).sum();
        assert_eq!(out.pieces.len(), (total / max).ceil() as usize);
        // Ideal cuts at 67 m and 134 m: joint 13 (130.7 m) is near the second; joint 4 (40.2 m)
        // would leave more than two pieces' worth after it.
        assert!(
            out.cuts
                .iter()
                .any(|c| matches!(c, Cut::Vertex { id: 8, .. })),
            "{:?}",
            out.cuts
        );
        assert!(
            !out.cuts
                .iter()
                .any(|c| matches!(c, Cut::Vertex { id: 7, .. }))
        );
        // Joint clearances are the given ones; other cuts exact (checked with the walls).
        for c in &out.cuts {
            if let Cut::Vertex {
                id: 8, clearance, ..
            } = c
            {
                assert_eq!(*clearance, 9.0);
            }
        }
        let point_cuts: Vec<_> = out
            .cuts
            .iter()
            .filter(|c| matches!(c, Cut::Point { .. }))
            .collect();
        for c in point_cuts {
            let want = (c.pos()[1] + 10.0).abs().min((10.0 - c.pos()[1]).abs());
            assert!((c.clearance() - want).abs() < 1e-12);
        }
        for q in &out.pieces {
            assert!(q.length <= max + 1e-9);
        }
        let sum: f64 = out.pieces.iter().map(|q| q.length).sum();
        assert!((sum - total).abs() < 1e-9);
    }

    #[test]
    fn a_loop_without_admissible_cut_points_is_cut_at_its_middle_joint() {
        let sites = corridor();
        // There and back along y = 7 (clearance 3 < et2(π) = 3.75): no interpolated cut.
        let poly = [
            [0.0, 7.0],
            [100.0, 7.0],
            [200.0, 7.0],
            [100.0, 7.0],
            [0.0, 7.0],
        ];
        let ss = [[Site::Segment(0), Site::Segment(1)]; 4];
        let joints = [(1usize, 4u32, 3.0), (2, 5, 3.0)];
        let chain = Chain {
            polyline: &poly,
            seg_sites: &ss,
            joints: &joints,
        };
        let out = split_loop(&chain, &sites, 60.0, (5.0, 10.0, 10.0));
        assert!(out.unsplit);
        assert_eq!(out.cuts.len(), 1, "{:?}", out.cuts);
        assert!(matches!(out.cuts[0], Cut::Vertex { id: 5, .. }));
        assert_eq!(out.pieces.len(), 2);
        assert_eq!(out.pieces[0].polyline, poly[..=2].to_vec());
        assert_eq!(out.pieces[1].polyline, poly[2..].to_vec());
        // A hover profile cuts it evenly into 7 pieces.
        let out = split_loop(&chain, &sites, 60.0, (0.0, 10.0, 10.0));
        assert_eq!(out.pieces.len(), 7);
        assert!(!out.unsplit);
    }

    #[test]
    fn cuts_are_refused_where_straight_through_is_not_flyable() {
        let sites = corridor();
        // Along y = 7: clearance 3 < et2(π) = 3.75 for the 5/10/10 profile.
        let poly = [[0.0, 7.0], [200.0, 7.0]];
        let ss = [[Site::Segment(0), Site::Segment(1)]];
        let chain = Chain {
            polyline: &poly,
            seg_sites: &ss,
            joints: &[],
        };
        let out = split(&chain, &sites, 60.0, (5.0, 10.0, 10.0));
        assert!(out.unsplit);
        assert_eq!(out.pieces.len(), 1);
        // A hover profile accepts them.
        let out = split(&chain, &sites, 60.0, (0.0, 10.0, 10.0));
        check(&chain, &sites, 60.0, &out);
    }
}
