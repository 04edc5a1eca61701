//! The 1D time-optimal speed profile along a path (docs/method.md, Step 7: speed profiles).
//!
//! The path is a polyline with a speed cap at every vertex (the speed a turn allows, or none) and
//! a maximum ground speed on every segment (`vmax`, changed by the wind). The time-optimal profile
//! under `v ≤ cap` and `|dv/dt| ≤ amax` is bang-bang: a forward pass limits each vertex speed to
//! what can be reached accelerating from the previous one, a backward pass to what can still be
//! braked to the next one; between vertices the vehicle accelerates at `amax`, cruises at the
//! segment's maximum, and brakes at `amax`. Speeds stay at or above `vmin` because every cap is at
//! least `vmin`, except on the launch ramp (start speed below `vmin`) and the final ramp.

use serde::{Deserialize, Serialize};

use super::profile::VehicleProfile;
use super::wind::Wind;
use crate::roadmap::{EdgeId, NodeId, Roadmap};

/// One point of a speed profile; between two samples the acceleration is constant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Distance along the path, m.
    pub s: f64,
    /// Ground speed, m/s.
    pub v: f64,
    /// Time since the start, s.
    pub t: f64,
    /// Energy used since the start, J.
    pub e: f64,
}

/// Why a speed profile cannot be flown.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpeedProfileError {
    /// Fewer than two points, or caps/points length mismatch.
    #[error("path has {points} points and {caps} speed caps; need ≥ 2 points and one cap each")]
    BadShape {
        /// Number of points.
        points: usize,
        /// Number of caps.
        caps: usize,
    },
    /// A segment cannot be flown in this direction (wind stronger than the vehicle).
    #[error("segment {segment} cannot be flown: the wind exceeds the vehicle's airspeed")]
    Unflyable {
        /// Segment index (from point `segment` to `segment + 1`).
        segment: usize,
    },
    /// The start speed is above what the first turn or segment allows and cannot be braked in time.
    #[error("start speed {start} m/s cannot be braked to the {allowed:.3} m/s the path allows")]
    StartTooFast {
        /// Given start speed, m/s.
        start: f64,
        /// The fastest feasible start speed, m/s.
        allowed: f64,
    },
}

/// A time-optimal speed profile along a path.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SpeedProfile {
    /// The samples: every path vertex plus the ends of every acceleration and cruise phase.
    pub samples: Vec<Sample>,
    /// For each path vertex, the index of its sample in `samples`.
    pub vertex_samples: Vec<usize>,
}

impl SpeedProfile {
    /// Computes the profile along `points` (local ENU metres) with a speed cap at each point
    /// (`f64::INFINITY` for none), starting at `start_speed` and arriving at no more than
    /// `end_speed`, in the given wind.
    pub fn compute(
        points: &[[f64; 2]],
        caps: &[f64],
        profile: &VehicleProfile,
        wind: &Wind,
        start_speed: f64,
        end_speed: f64,
    ) -> Result<Self, SpeedProfileError> {
        Self::compute_with_ground_cap(
            points,
            caps,
            profile,
            wind,
            f64::INFINITY,
            start_speed,
            end_speed,
        )
    }

    /// [`compute`](Self::compute) with the ground speed also held at or below `ground_cap` on
    /// every segment. The segment's maximum is then `min(vg(vmax), ground_cap)`, `vg` the wind
    /// triangle's ground speed at airspeed `vmax`: downwind the vehicle flies slower than its
    /// airspeed allows. The onboard core refuses route speeds above its profile's `vmax` (it
    /// knows no wind), so timed schedules pass that `vmax` here.
    pub fn compute_with_ground_cap(
        points: &[[f64; 2]],
        caps: &[f64],
        profile: &VehicleProfile,
        wind: &Wind,
        ground_cap: f64,
        start_speed: f64,
        end_speed: f64,
    ) -> Result<Self, SpeedProfileError> {
        let n = points.len();
        if n < 2 || caps.len() != n {
            return Err(SpeedProfileError::BadShape {
                points: n,
                caps: caps.len(),
            });
        }
        let a = profile.amax;
        let mut len = Vec::with_capacity(n - 1);
        let mut dir = Vec::with_capacity(n - 1);
        let mut gmax = Vec::with_capacity(n - 1);
        for (i, w) in points.windows(2).enumerate() {
            let (dx, dy) = (w[1][0] - w[0][0], w[1][1] - w[0][1]);
            let l = dx.hypot(dy);
            let d = if l > 0.0 {
                [dx / l, dy / l]
            } else {
                [1.0, 0.0]
            };
            let g = if l > 0.0 {
                wind.ground_speed(profile.vmax, d)
                    .ok_or(SpeedProfileError::Unflyable { segment: i })?
                    .min(ground_cap)
            } else {
                f64::INFINITY
            };
            len.push(l);
            dir.push(d);
            gmax.push(g);
        }
        // Vertex caps: the given cap and the neighbouring segments' maximum speeds.
        let mut v: Vec<f64> = (0..n)
            .map(|i| {
                let mut c = caps[i];
                if i > 0 {
                    c = c.min(gmax[i - 1]);
                }
                if i + 1 < n {
                    c = c.min(gmax[i]);
                }
                c
            })
            .collect();
        let start_cap = v[0];
        v[0] = start_speed.min(start_cap);
        for i in 1..n {
            v[i] = v[i].min((v[i - 1] * v[i - 1] + 2.0 * a * len[i - 1]).sqrt());
        }
        v[n - 1] = v[n - 1].min(end_speed.max(0.0));
        for i in (0..n - 1).rev() {
            v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * a * len[i]).sqrt());
        }
        if v[0] < start_speed - 1e-9 {
            return Err(SpeedProfileError::StartTooFast {
                start: start_speed,
                allowed: v[0],
            });
        }

        let air = |vg: f64, d: [f64; 2]| {
            if wind.is_calm() {
                vg
            } else {
                wind.airspeed_for(vg, d)
            }
        };
        let mut samples = Vec::with_capacity(3 * n);
        let mut vertex_samples = Vec::with_capacity(n);
        let (mut s, mut t, mut e) = (0.0, 0.0, 0.0);
        samples.push(Sample { s, v: v[0], t, e });
        vertex_samples.push(0);
        for i in 0..n - 1 {
            let (va, vb, l, g) = (v[i], v[i + 1], len[i], gmax[i]);
            let vp = g
                .min(((va * va + vb * vb) / 2.0 + a * l).sqrt())
                .max(va.max(vb));
            let d1 = ((vp * vp - va * va) / (2.0 * a)).max(0.0);
            let d2 = ((vp * vp - vb * vb) / (2.0 * a)).max(0.0);
            let dc = (l - d1 - d2).max(0.0);
            let s_end = s + l;
            let mut push =
                |s_to: f64, v_from: f64, v_to: f64, dt: f64, samples: &mut Vec<Sample>| {
                    let ea = air(v_from, dir[i]);
                    let eb = air(v_to, dir[i]);
                    let acc = if dt > 0.0 { (v_to - v_from) / dt } else { 0.0 };
                    e += if acc == 0.0 {
                        profile.power(ea, 0.0) * dt
                    } else {
                        profile.energy.phase_energy(ea, eb, dt, profile.vmin)
                    };
                    t += dt;
                    samples.push(Sample {
                        s: s_to,
                        v: v_to,
                        t,
                        e,
                    });
                };
            const EPS: f64 = 1e-9;
            let before = samples.len();
            if d1 > EPS {
                push(s + d1, va, vp, (vp - va) / a, &mut samples);
            }
            if dc > EPS {
                push(s + d1 + dc, vp, vp, dc / vp, &mut samples);
            }
            if d2 > EPS {
                push(s_end, vp, vb, (vp - vb) / a, &mut samples);
            } else if samples.len() == before {
                push(s_end, va, vb, 0.0, &mut samples);
            }
            if let Some(last) = samples.last_mut() {
                last.s = s_end;
                last.v = vb;
            }
            s = s_end;
            vertex_samples.push(samples.len() - 1);
        }
        Ok(SpeedProfile {
            samples,
            vertex_samples,
        })
    }

    /// The profile along a roadmap path given as its node sequence and the edges between them
    /// (`edges.len() + 1 == nodes.len()`). Interior nodes that are not flown straight through
    /// (see [`VehicleProfile::is_straight_through`]) cap the speed at `vmin`; interior polyline
    /// vertices of an edge (discretised arcs) are not caps.
    pub fn along_path(
        roadmap: &Roadmap,
        nodes: &[NodeId],
        edges: &[EdgeId],
        profile: &VehicleProfile,
        wind: &Wind,
        start_speed: f64,
        end_speed: f64,
    ) -> Result<Self, SpeedProfileError> {
        let (points, caps) = path_geometry(roadmap, nodes, edges, profile);
        Self::compute(&points, &caps, profile, wind, start_speed, end_speed)
    }

    /// Total time, s.
    pub fn time(&self) -> f64 {
        self.samples.last().map_or(0.0, |x| x.t)
    }

    /// Total energy, J.
    pub fn energy(&self) -> f64 {
        self.samples.last().map_or(0.0, |x| x.e)
    }

    /// Path length, m.
    pub fn length(&self) -> f64 {
        self.samples.last().map_or(0.0, |x| x.s)
    }

    /// The sample at each path vertex: arrival time and speed there.
    pub fn at_vertices(&self) -> impl Iterator<Item = &Sample> {
        self.vertex_samples.iter().map(|&i| &self.samples[i])
    }

    /// Position along the path and speed at time `t` (clamped to the profile's span).
    pub fn at_time(&self, t: f64) -> (f64, f64) {
        let k = self.samples.partition_point(|x| x.t <= t);
        if k == 0 {
            let f = &self.samples[0];
            return (f.s, f.v);
        }
        if k >= self.samples.len() {
            let l = &self.samples[self.samples.len() - 1];
            return (l.s, l.v);
        }
        let (p, q) = (&self.samples[k - 1], &self.samples[k]);
        let dt = q.t - p.t;
        let acc = if dt > 0.0 { (q.v - p.v) / dt } else { 0.0 };
        let tau = t - p.t;
        (
            (p.s + p.v * tau + 0.5 * acc * tau * tau).min(q.s),
            p.v + acc * tau,
        )
    }

    /// `(s, v)` every `dt` seconds from the start, ending with the final sample (for the onboard
    /// reference generator).
    pub fn sample_every(&self, dt: f64) -> Vec<(f64, f64, f64)> {
        let total = self.time();
        let steps = if dt > 0.0 {
            (total / dt).floor() as usize
        } else {
            0
        };
        let mut out: Vec<(f64, f64, f64)> = (0..=steps)
            .map(|k| {
                let t = k as f64 * dt;
                let (s, v) = self.at_time(t);
                (s, v, t)
            })
            .collect();
        if out.last().map(|x| x.2) != Some(total) {
            let (s, v) = self.at_time(total);
            out.push((s, v, total));
        }
        out
    }
}

/// The concatenated polyline of a roadmap path and the speed cap at each of its vertices.
pub fn path_geometry(
    roadmap: &Roadmap,
    nodes: &[NodeId],
    edges: &[EdgeId],
    profile: &VehicleProfile,
) -> (Vec<[f64; 2]>, Vec<f64>) {
    let mut points = Vec::new();
    let mut caps = Vec::new();
    if let Some(&first) = nodes.first() {
        points.push(roadmap.nodes[first as usize].pos);
        caps.push(f64::INFINITY);
    }
    for (k, &eid) in edges.iter().enumerate() {
        let e = &roadmap.edges[eid as usize];
        let forward = e.a == nodes[k];
        let poly: Vec<[f64; 2]> = if forward {
            e.polyline.clone()
        } else {
            e.polyline.iter().rev().copied().collect()
        };
        for &p in &poly[1..] {
            points.push(p);
            caps.push(f64::INFINITY);
        }
        if k + 1 < edges.len() {
            let alpha = roadmap.turn_angle(eid, nodes[k + 1], edges[k + 1]);
            if !profile.is_straight_through(alpha)
                && let Some(c) = caps.last_mut()
            {
                *c = profile.vmin;
            }
        }
    }
    (points, caps)
}

/// Closed-form time to fly a straight segment of length `l` from `va` to `vb` with cruise speed
/// `vmax` and acceleration `amax` (trapezoid, or triangle when `vmax` is not reached). Assumes
/// `|vb² − va²| ≤ 2·amax·l`.
pub fn segment_time(l: f64, va: f64, vb: f64, vmax: f64, amax: f64) -> f64 {
    let vp = ((va * va + vb * vb) / 2.0 + amax * l).sqrt();
    if vp <= vmax {
        (vp - va) / amax + (vp - vb) / amax
    } else {
        let d1 = (vmax * vmax - va * va) / (2.0 * amax);
        let d2 = (vmax * vmax - vb * vb) / (2.0 * amax);
        (vmax - va) / amax + (l - d1 - d2) / vmax + (vmax - vb) / amax
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fw() -> VehicleProfile {
        VehicleProfile::fixed_wing()
    }

    fn straight(l: f64) -> Vec<[f64; 2]> {
        vec![[0.0, 0.0], [l, 0.0]]
    }

    #[test]
    fn trapezoid_matches_closed_form() {
        // 5 → 10 takes 0.5 s over 3.75 m; 100 m: 3.75 + 92.5 + 3.75, times 0.5 + 9.25 + 0.5.
        let p = SpeedProfile::compute(&straight(100.0), &[5.0, 5.0], &fw(), &Wind::CALM, 5.0, 5.0)
            .unwrap();
        assert!((p.time() - 10.25).abs() < 1e-9, "{}", p.time());
        assert!((p.time() - segment_time(100.0, 5.0, 5.0, 10.0, 10.0)).abs() < 1e-9);
        assert_eq!(p.samples.len(), 4);
        assert!((p.length() - 100.0).abs() < 1e-12);
    }

    #[test]
    fn triangle_matches_closed_form() {
        // 4 m from 5 to 5: peak sqrt(25 + 40) < 10.
        let p = SpeedProfile::compute(&straight(4.0), &[5.0, 5.0], &fw(), &Wind::CALM, 5.0, 5.0)
            .unwrap();
        let vp = 65f64.sqrt();
        assert!((p.time() - 2.0 * (vp - 5.0) / 10.0).abs() < 1e-9);
        assert!((p.time() - segment_time(4.0, 5.0, 5.0, 10.0, 10.0)).abs() < 1e-9);
        let peak = p.samples.iter().map(|x| x.v).fold(0.0, f64::max);
        assert!((peak - vp).abs() < 1e-9);
    }

    #[test]
    fn launch_from_rest_and_start_too_fast() {
        let p = SpeedProfile::compute(&straight(50.0), &[0.0, 5.0], &fw(), &Wind::CALM, 0.0, 5.0)
            .unwrap();
        assert!((p.time() - segment_time(50.0, 0.0, 5.0, 10.0, 10.0)).abs() < 1e-9);
        let pts = vec![[0.0, 0.0], [1.0, 0.0], [50.0, 0.0]];
        let err = SpeedProfile::compute(
            &pts,
            &[f64::INFINITY, 5.0, f64::INFINITY],
            &fw(),
            &Wind::CALM,
            10.0,
            10.0,
        )
        .unwrap_err();
        assert!(matches!(err, SpeedProfileError::StartTooFast { .. }));
    }

    #[test]
    fn at_time_interpolates_and_ends_at_the_end() {
        let p = SpeedProfile::compute(&straight(100.0), &[5.0, 5.0], &fw(), &Wind::CALM, 5.0, 5.0)
            .unwrap();
        let (s, v) = p.at_time(0.25);
        assert!((v - 7.5).abs() < 1e-9 && (s - (5.0 * 0.25 + 0.5 * 10.0 * 0.0625)).abs() < 1e-9);
        let dense = p.sample_every(0.01);
        let last = dense.last().unwrap();
        assert!((last.0 - 100.0).abs() < 1e-9 && (last.2 - p.time()).abs() < 1e-12);
    }

    #[test]
    fn energy_is_cruise_power_times_time_plus_ramps() {
        let prof = fw();
        let p = SpeedProfile::compute(
            &straight(100.0),
            &[10.0, 10.0],
            &prof,
            &Wind::CALM,
            10.0,
            10.0,
        )
        .unwrap();
        assert!((p.energy() - prof.power(10.0, 0.0) * 10.0).abs() < 1e-6);
    }
}
