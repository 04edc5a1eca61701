//! Onboard route rewrites: launch reversal, contingency re-timing and the return-to-base route.
//! Each works in place on the fixed-capacity route so no second route buffer is needed.

use heapless::Vec;

use crate::config::{MAX_NODES, MAX_WAYPOINTS};
use crate::geometry::{Vec2, Vec3, ZERO2, clampf};
use crate::mission::{Mission, Waypoint};
use crate::route::{RouteError, RoutePlanner};

/// A route in the core's fixed capacity.
pub type Route = Vec<Waypoint, MAX_WAYPOINTS>;

/// Positions closer than this are one point (m).
const SAME_POINT: f32 = 0.5;

/// `p`'s horizontal position at height `z`.
fn at_height(p: &Vec3, z: f32) -> Vec3 {
    Vec3::new(p.x, p.y, z)
}

/// Reverses a timed route in place: the circuit flown backwards over the same time span.
/// Waypoint `j` of the result is waypoint `n−1−j` of the input at time `t₀ + t_end − t`, and the
/// leg starting there keeps the half-width of the same leg of the input.
pub fn reverse(route: &mut Route) {
    let (Some(t0), Some(t_end)) = (route.first().map(|w| w.t), route.last().map(|w| w.t)) else {
        return;
    };
    crate::slice::reverse(route);
    for w in route.iter_mut() {
        w.t = t0 + (t_end - w.t);
    }
    let n = route.len();
    for j in 0..n.saturating_sub(1) {
        if let Some(next) = route.get(j + 1).map(|w| w.half_width)
            && let Some(w) = route.get_mut(j)
        {
            w.half_width = next;
        }
    }
}

/// Rotates the route left by `k` (no-op if `k` is out of range).
/// Three reversals, so no panicking path is linked in (`slice::rotate_left` asserts).
fn rotate_left(route: &mut Route, k: usize) {
    let s = route.as_mut_slice();
    if let Some((a, b)) = s.split_at_mut_checked(k) {
        crate::slice::reverse(a);
        crate::slice::reverse(b);
        crate::slice::reverse(s);
    }
}

/// The cruise speed for onboard-planned legs: 70 % of vmax, at least vmin.
pub fn cruise_speed(m: &Mission) -> f32 {
    clampf(0.7 * m.profile.vmax, m.profile.vmin, m.profile.vmax)
}

/// Re-orders a contingency route (relative times) to start at its waypoint nearest to `pos`,
/// with times from 0 there. A closed circuit (first and last waypoint within 0.5 m) is rotated
/// so that no part of it is skipped; an open one is flown from the nearest waypoint on.
pub fn rotate_to_nearest(route: &mut Route, pos: &Vec3) -> Result<(), RouteError> {
    let n = route.len();
    if n < 2 {
        return Err(RouteError::Unreachable);
    }
    let mut j = 0usize;
    let mut best = f32::INFINITY;
    for (i, w) in route.iter().enumerate() {
        let d = (w.pos - pos).norm();
        if d < best {
            best = d;
            j = i;
        }
    }
    let (Some(first), Some(last)) = (route.first().copied(), route.last().copied()) else {
        return Err(RouteError::Unreachable);
    };
    let closed = (first.pos - last.pos).norm() <= SAME_POINT;
    let tj = route.get(j).map_or(0.0, |w| w.t);
    if closed && j < n - 1 {
        let period = last.t - first.t;
        // Drop the duplicate closing point, rotate so j is first, close the circuit again.
        route.truncate(n - 1);
        for (o, w) in route.iter_mut().enumerate() {
            w.t = if o >= j { w.t - tj } else { period - tj + w.t };
        }
        rotate_left(route, j);
        let mut close = route.first().copied().ok_or(RouteError::Unreachable)?;
        close.t = period;
        route.push(close).map_err(|_| RouteError::PathTooLong)?;
    } else {
        for w in route.iter_mut() {
            w.t -= tj;
        }
        rotate_left(route, j);
        route.truncate(n - j);
        if route.len() < 2 {
            return Err(RouteError::Unreachable);
        }
    }
    Ok(())
}

/// Re-times a contingency route (relative times) from now, with a straight transit: the
/// vehicle at `pos` flies straight to the contingency's waypoint nearest to it
/// ([`rotate_to_nearest`]), arriving at `t + d/v` (cruise speed `speed`), then follows the
/// schedule. `transit_half_width` is the corridor assumed for the transit leg. Used when the
/// blob has no roadmap; [`prefix_transit`] routes the transit along the roadmap.
pub fn retime_contingency(
    route: &mut Route,
    pos: &Vec3,
    t: f32,
    speed: f32,
    transit_half_width: f32,
) -> Result<(), RouteError> {
    rotate_to_nearest(route, pos)?;
    let d = route.first().map_or(0.0, |w| (w.pos - pos).norm());
    let lead = if speed > 0.0 { d / speed } else { 0.0 };
    for w in route.iter_mut() {
        w.t += t + lead;
    }
    if d > SAME_POINT {
        let hw = route.first().map_or(transit_half_width, |w| w.half_width);
        let here = Waypoint {
            pos: *pos,
            t,
            speed,
            half_width: transit_half_width.min(hw),
        };
        route.push(here).map_err(|_| RouteError::PathTooLong)?;
        let len = route.len();
        rotate_left(route, len - 1);
    }
    Ok(())
}

/// Where the vehicle is when it leaves its route: position, the end waypoint of its current leg
/// (it finishes the leg: that corridor is known to be clear), the leg's direction and
/// half-width, and the altitude to fly the transit at.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Departure {
    /// Current position estimate.
    pub pos: Vec3,
    /// End waypoint of the current leg.
    pub ahead: Waypoint,
    /// Current leg direction (EN).
    pub heading: Vec2,
    /// Current leg half-width.
    pub half_width: f32,
    /// Transit altitude.
    pub z: f32,
}

/// Prefixes `m.route` (a contingency with times from 0, see [`rotate_to_nearest`]) with the
/// transit from the departure point: along the current leg to its end, then (if the blob has a
/// roadmap and it gives a path) to that point's nearest node and along the turn-aware shortest
/// roadmap path to the node nearest to the route's first waypoint, then onto the route; all
/// re-timed from `t` at cruise speed. Returns the number of roadmap nodes of the transit (0 =
/// straight from the leg's end).
pub fn prefix_transit(
    m: &mut Mission,
    planner: &mut RoutePlanner,
    dep: &Departure,
    t: f32,
) -> Result<u16, RouteError> {
    let speed = cruise_speed(m).max(0.1);
    let first = m.route.first().copied().ok_or(RouteError::Unreachable)?;
    let n0 = m.route.len();
    let extra = m.budget.e_pos + m.budget.e_wind;
    let mut path: Vec<u16, MAX_NODES> = Vec::new();
    let via_roadmap = !m.roadmap.nodes.is_empty()
        && (dep.ahead.pos - first.pos).norm() > SAME_POINT
        && match (
            nearest_node_ahead(m, &dep.ahead.pos, dep.heading),
            nearest_node(m, &first.pos),
        ) {
            (Some(start), Some(goal)) if start != goal => {
                let sp = m
                    .roadmap
                    .nodes
                    .get(usize::from(start))
                    .map_or(ZERO2, |n| n.pos);
                let hop = sp - dep.ahead.pos.xy();
                let heading = if libm::hypotf(hop.x, hop.y) > SAME_POINT {
                    hop
                } else {
                    dep.heading
                };
                planner
                    .shortest_path(&m.roadmap, &m.profile, start, heading, goal, &mut path)
                    .is_ok()
            }
            _ => false,
        };
    let road = &m.roadmap;
    let route = &mut m.route;
    // Transit points are appended after the contingency, then rotated to the front.
    let mut last: Option<(f32, Vec3)> = None;
    let mut push = |route: &mut Route, p: Vec3, hw: f32| -> Result<(), RouteError> {
        let tp = match last {
            Some((tl, pl)) => {
                let d = (pl - p).norm();
                if d <= SAME_POINT {
                    return Ok(());
                }
                tl + d / speed
            }
            None => t,
        };
        route
            .push(Waypoint {
                pos: p,
                t: tp,
                speed,
                half_width: hw,
            })
            .map_err(|_| RouteError::PathTooLong)?;
        last = Some((tp, p));
        Ok(())
    };
    push(route, at_height(&dep.pos, dep.z), dep.half_width)?;
    push(route, at_height(&dep.ahead.pos, dep.z), dep.half_width)?;
    let mut nodes = 0u16;
    if via_roadmap {
        for (k, &n) in path.iter().enumerate() {
            let node = road
                .nodes
                .get(usize::from(n))
                .ok_or(RouteError::BadNode(n))?;
            let hw = path
                .get(k + 1)
                .and_then(|&b| {
                    road.edges
                        .iter()
                        .find(|e| (e.a == n && e.b == b) || (e.b == n && e.a == b))
                })
                .map_or(node.clearance + extra, |e| e.clearance + extra);
            push(route, node.pos.push(dep.z), hw)?;
            nodes = nodes.saturating_add(1);
        }
    }
    // A fixed-wing cannot change altitude standing still: a transit that ends right above or
    // below the route's first waypoint flies the altitude change along its last leg instead.
    if route.len() > n0 + 1
        && let [.., prev, end] = route.as_mut_slice()
        && (end.pos.xy() - first.pos.xy()).norm() <= SAME_POINT
    {
        end.pos.z = first.pos.z;
        end.t = prev.t + (end.pos - prev.pos).norm() / speed;
        last = Some((end.t, end.pos));
    }
    let (tl, pl) = last.ok_or(RouteError::Unreachable)?;
    let arrive = tl + (pl - first.pos).norm() / speed;
    if let Some(head) = route.get_mut(..n0) {
        for w in head.iter_mut() {
            w.t += arrive;
        }
    }
    // Drop a transit end that coincides with the route's first waypoint.
    if route.len() > n0 + 1 && (pl - first.pos).norm() <= SAME_POINT {
        route.truncate(route.len() - 1);
    }
    rotate_left(route, n0);
    Ok(nodes)
}

/// The roadmap node nearest (horizontally) to `p` that is not behind a vehicle moving along
/// `heading` (so leaving the route never starts with a U-turn); the nearest of all if every
/// node is behind or `heading` is zero.
pub fn nearest_node_ahead(m: &Mission, p: &Vec3, heading: Vec2) -> Option<u16> {
    let hn = libm::hypotf(heading.x, heading.y);
    if hn <= 1e-6 {
        return nearest_node(m, p);
    }
    let mut best: Option<(f32, u16)> = None;
    for (i, n) in m.roadmap.nodes.iter().enumerate() {
        let dp = n.pos - p.xy();
        if dp.dot(&heading) / hn < -SAME_POINT {
            continue;
        }
        let d = libm::hypotf(dp.x, dp.y);
        if best.is_none_or(|(b, _)| d < b) {
            best = Some((d, u16::try_from(i).unwrap_or(u16::MAX)));
        }
    }
    best.map(|(_, i)| i).or_else(|| nearest_node(m, p))
}

/// The roadmap node nearest (horizontally) to `p`.
pub fn nearest_node(m: &Mission, p: &Vec3) -> Option<u16> {
    let mut best: Option<(f32, u16)> = None;
    for (i, n) in m.roadmap.nodes.iter().enumerate() {
        let dp = n.pos - p.xy();
        let d = libm::hypotf(dp.x, dp.y);
        if best.is_none_or(|(b, _)| d < b) {
            best = Some((d, u16::try_from(i).unwrap_or(u16::MAX)));
        }
    }
    best.map(|(_, i)| i)
}

/// Replaces `m.route` by the return to base: from `pos` straight along the current leg to its
/// end waypoint `ahead` (the planned corridor), to the roadmap node nearest to it, then along the
/// turn-aware shortest roadmap path to the base node, at altitude `z` and cruise speed, timed from
/// `t`. `heading` is the current leg's direction. Leg half-widths on the roadmap are the edge
/// clearance to the buffered obstacles plus `et1 − e_map` (the buffer that lies between them and
/// the map-grown obstacles). Returns (path nodes, path length).
#[allow(clippy::too_many_arguments)]
pub fn return_to_base(
    m: &mut Mission,
    planner: &mut RoutePlanner,
    pos: &Vec3,
    ahead: &Waypoint,
    current_half_width: f32,
    heading: Vec2,
    z: f32,
    t: f32,
) -> Result<(u16, f32), RouteError> {
    let start = nearest_node_ahead(m, &ahead.pos, heading).ok_or(RouteError::EmptyRoadmap)?;
    let sp = m
        .roadmap
        .nodes
        .get(usize::from(start))
        .map_or(ZERO2, |n| n.pos);
    let hop = sp - ahead.pos.xy();
    let heading = if libm::hypotf(hop.x, hop.y) > SAME_POINT {
        hop
    } else {
        heading
    };
    let mut path: Vec<u16, MAX_NODES> = Vec::new();
    let length = planner.shortest_path(
        &m.roadmap,
        &m.profile,
        start,
        heading,
        m.roadmap.base,
        &mut path,
    )?;
    if path.len() + 2 > MAX_WAYPOINTS {
        return Err(RouteError::PathTooLong);
    }
    let speed = cruise_speed(m);
    let extra = m.budget.e_pos + m.budget.e_wind;
    let road = &m.roadmap;
    let route = &mut m.route;
    route.clear();
    let push = |route: &mut Route, p: Vec3, hw: f32| -> Result<(), RouteError> {
        let (t_next, close) = match route.last() {
            Some(last) => {
                let d = (last.pos - p).norm();
                (last.t + d / speed.max(0.1), d <= SAME_POINT)
            }
            None => (t, false),
        };
        if close {
            if let Some(last) = route.last_mut() {
                last.half_width = last.half_width.min(hw);
            }
            return Ok(());
        }
        route
            .push(Waypoint {
                pos: p,
                t: t_next,
                speed,
                half_width: hw,
            })
            .map_err(|_| RouteError::PathTooLong)
    };
    push(route, at_height(pos, z), current_half_width)?;
    push(route, at_height(&ahead.pos, z), current_half_width)?;
    for (k, &n) in path.iter().enumerate() {
        let node = road
            .nodes
            .get(usize::from(n))
            .ok_or(RouteError::BadNode(n))?;
        // Half-width of the leg that starts at this node: the edge to the next path node.
        let next = path.get(k + 1).copied();
        let hw = next
            .and_then(|b| {
                road.edges
                    .iter()
                    .find(|e| (e.a == n && e.b == b) || (e.b == n && e.a == b))
            })
            .map_or(node.clearance + extra, |e| e.clearance + extra);
        push(route, node.pos.push(z), hw)?;
    }
    if route.len() < 2 {
        // Already at the base: a one-leg route onto it.
        let p = route.first().map_or(*pos, |w| w.pos);
        route
            .push(Waypoint {
                pos: p,
                t: t + 1.0,
                speed: 0.0,
                half_width: current_half_width,
            })
            .map_err(|_| RouteError::PathTooLong)?;
    }
    Ok((u16::try_from(path.len()).unwrap_or(u16::MAX), length))
}
