//! Deconfliction of timed 3D trajectories, continuously in time (docs/method.md, Step 9:
//! deconfliction).
//!
//! A trajectory is a piecewise-linear [`Track`] of `(t, x, y, z)` samples in local ENU metres.
//! Between two samples a vehicle moves on a straight line at constant velocity, so the relative
//! motion of two vehicles over a time piece where both are linear is linear too: the horizontal
//! distance squared is a quadratic in `t` and the vertical offset is linear. A **conflict** is a
//! maximal time interval during which two airborne vehicles are closer than the horizontal
//! separation *and* closer than the vertical separation (vehicles on different altitude layers
//! are separated vertically). [`encounters`] finds those intervals exactly (roots of the
//! quadratic, no time sampling).
//!
//! Resolution ([`resolve`]) follows docs/method.md, Step 9: deconfliction: vehicles are fixed one
//! after another (priority order = vehicle index); each takes the first option of its list that is
//! free of conflicts with the vehicles already fixed and with known traffic. The option list is
//! built by the caller: the plan, then the reversed launch direction, then each other altitude
//! layer of the band (forward, then reversed), then, as an extension of the paper, later launch
//! slots. Every conflict found with the vehicle's default option is reported with the option that
//! resolved it, or as unresolved.

use serde::Serialize;

/// One sample of a timed trajectory.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct TrackPoint {
    /// Time, seconds from mission start.
    pub t: f64,
    /// Position, local ENU metres (east, north, up above the mission origin's ground).
    pub pos: [f64; 3],
}

/// A piecewise-linear timed trajectory. The vehicle is airborne from the first sample's time to
/// the last one's; outside that interval it is not part of any conflict.
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct Track {
    /// Samples in non-decreasing time order.
    pub points: Vec<TrackPoint>,
}

/// A track that is not a trajectory.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum TrackError {
    /// Time decreases (or is NaN) between two samples.
    #[error("track time goes backwards at sample {sample}: {t} s after {previous} s")]
    TimeBackwards {
        /// The later sample's index.
        sample: usize,
        /// Its time, s.
        t: f64,
        /// The previous sample's time, s.
        previous: f64,
    },
    /// A time or coordinate is not finite.
    #[error("track has a non-finite time or coordinate")]
    NonFinite,
}

/// Why deconfliction could not run.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ResolveError {
    /// A vehicle was given no flight option.
    #[error("vehicle {vehicle} has no flight option")]
    NoOption {
        /// The vehicle, 1-based.
        vehicle: usize,
    },
    /// A vehicle's trajectory for an option is not a track.
    #[error("vehicle {vehicle}")]
    Track {
        /// The vehicle, 1-based.
        vehicle: usize,
        /// What is wrong with it.
        #[source]
        source: TrackError,
    },
}

impl Track {
    /// Builds a track, checking that times are finite and non-decreasing.
    pub fn new(points: Vec<TrackPoint>) -> Result<Self, TrackError> {
        for (i, w) in points.windows(2).enumerate() {
            if w[1].t < w[0].t || w[1].t.is_nan() {
                return Err(TrackError::TimeBackwards {
                    sample: i + 1,
                    t: w[1].t,
                    previous: w[0].t,
                });
            }
        }
        if points
            .iter()
            .any(|p| !p.t.is_finite() || p.pos.iter().any(|c| !c.is_finite()))
        {
            return Err(TrackError::NonFinite);
        }
        Ok(Track { points })
    }

    /// First and last time, or `None` for an empty track.
    pub fn span(&self) -> Option<(f64, f64)> {
        Some((self.points.first()?.t, self.points.last()?.t))
    }

    /// Position at time `t` (clamped to the span), or `None` for an empty track.
    pub fn position(&self, t: f64) -> Option<[f64; 3]> {
        let first = self.points.first()?;
        let last = self.points.last()?;
        if t <= first.t {
            return Some(first.pos);
        }
        if t >= last.t {
            return Some(last.pos);
        }
        // First sample with time > t; t is strictly inside the span so 1 <= i < len.
        let i = self.points.partition_point(|p| p.t <= t);
        let (a, b) = (&self.points[i - 1], &self.points[i]);
        Some(lerp(a, b, t))
    }

    /// Index of the piece (samples `i`, `i + 1`) that contains `t`, for `t` inside the span.
    fn piece_at(&self, t: f64) -> usize {
        let i = self.points.partition_point(|p| p.t <= t);
        i.saturating_sub(1).min(self.points.len().saturating_sub(2))
    }
}

fn lerp(a: &TrackPoint, b: &TrackPoint, t: f64) -> [f64; 3] {
    let dt = b.t - a.t;
    if dt <= 0.0 {
        return b.pos;
    }
    let s = ((t - a.t) / dt).clamp(0.0, 1.0);
    [
        a.pos[0] + s * (b.pos[0] - a.pos[0]),
        a.pos[1] + s * (b.pos[1] - a.pos[1]),
        a.pos[2] + s * (b.pos[2] - a.pos[2]),
    ]
}

/// Separation minima between two vehicles.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Separation {
    /// Horizontal separation, metres: closer than this (and vertically closer than
    /// `vertical_m`) is a conflict.
    pub horizontal_m: f64,
    /// Vertical separation, metres.
    pub vertical_m: f64,
}

/// A conflict between two tracks: a maximal interval of lost separation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Encounter {
    /// Start of the interval, seconds.
    pub t_start: f64,
    /// End of the interval, seconds.
    pub t_end: f64,
    /// Time of the smallest horizontal distance within the interval, seconds.
    pub t_closest: f64,
    /// Smallest horizontal distance within the interval, metres.
    pub min_horizontal_m: f64,
    /// Vertical offset at `t_closest`, metres (absolute value).
    pub vertical_m: f64,
    /// Position of the first track at `t_closest` (where the conflict is), ENU metres.
    pub at: [f64; 3],
}

/// Every interval during which tracks `a` and `b` are closer than `sep` (horizontally and
/// vertically at once), in time order. Exact for piecewise-linear motion.
pub fn encounters(a: &Track, b: &Track, sep: Separation) -> Vec<Encounter> {
    let mut out: Vec<Encounter> = Vec::new();
    let (Some((a0, a1)), Some((b0, b1))) = (a.span(), b.span()) else {
        return out;
    };
    let (lo, hi) = (a0.max(b0), a1.min(b1));
    if lo > hi {
        return out;
    }
    let h2 = sep.horizontal_m * sep.horizontal_m;
    let mut ia = a.piece_at(lo);
    let mut ib = b.piece_at(lo);
    let mut t = lo;
    loop {
        // The current piece runs from t to the next breakpoint of either track.
        let next_a = a.points.get(ia + 1).map_or(hi, |p| p.t);
        let next_b = b.points.get(ib + 1).map_or(hi, |p| p.t);
        let t_end = next_a.min(next_b).min(hi);
        if t_end >= t
            && let Some(seg) = piece_encounter(a, ia, b, ib, t, t_end, h2, sep.vertical_m)
        {
            push_merged(&mut out, seg);
        }
        if t_end >= hi {
            break;
        }
        t = t_end;
        if next_a <= t_end && ia + 2 < a.points.len() {
            ia += 1;
        }
        if next_b <= t_end && ib + 2 < b.points.len() {
            ib += 1;
        }
        // Guard against zero-length pieces that do not advance either index.
        if next_a > t_end && next_b > t_end {
            break;
        }
    }
    out
}

/// Appends `seg`, merging it with the previous encounter when they touch.
fn push_merged(out: &mut Vec<Encounter>, seg: Encounter) {
    if let Some(last) = out.last_mut()
        && seg.t_start <= last.t_end + 1e-9
    {
        last.t_end = last.t_end.max(seg.t_end);
        if seg.min_horizontal_m < last.min_horizontal_m {
            last.min_horizontal_m = seg.min_horizontal_m;
            last.t_closest = seg.t_closest;
            last.vertical_m = seg.vertical_m;
            last.at = seg.at;
        }
        return;
    }
    out.push(seg);
}

/// The part of `[t0, t1]` where both separations are lost, for one linear piece of each track.
#[allow(clippy::too_many_arguments)]
fn piece_encounter(
    a: &Track,
    ia: usize,
    b: &Track,
    ib: usize,
    t0: f64,
    t1: f64,
    h2: f64,
    vsep: f64,
) -> Option<Encounter> {
    let pa = piece_pos(a, ia, t0);
    let pb = piece_pos(b, ib, t0);
    let va = piece_vel(a, ia);
    let vb = piece_vel(b, ib);
    // Relative motion r(s) = r0 + w s, s = t - t0 in [0, d].
    let r0 = [pa[0] - pb[0], pa[1] - pb[1], pa[2] - pb[2]];
    let w = [va[0] - vb[0], va[1] - vb[1], va[2] - vb[2]];
    let d = t1 - t0;
    // Quick rejection: the horizontal distance can shrink at most by |w_xy| d.
    let r_h = r0[0].hypot(r0[1]);
    let w_h = w[0].hypot(w[1]);
    if r_h - w_h * d >= h2.sqrt() {
        return None;
    }
    // Horizontal: |r_xy + w_xy s|^2 < h2  <=>  A s^2 + B s + C < 0.
    let qa = w[0] * w[0] + w[1] * w[1];
    let qb = 2.0 * (r0[0] * w[0] + r0[1] * w[1]);
    let qc = r0[0] * r0[0] + r0[1] * r0[1] - h2;
    let (mut s_lo, mut s_hi) = quadratic_below_zero(qa, qb, qc)?;
    // Vertical: |r_z + w_z s| < vsep.
    let (v_lo, v_hi) = linear_abs_below(r0[2], w[2], vsep)?;
    s_lo = s_lo.max(v_lo).max(0.0);
    s_hi = s_hi.min(v_hi).min(d);
    if s_lo > s_hi {
        return None;
    }
    // Closest horizontal approach inside [s_lo, s_hi].
    let s_star = if qa > 0.0 {
        (-qb / (2.0 * qa)).clamp(s_lo, s_hi)
    } else {
        s_lo
    };
    let dist2 = (qa * s_star * s_star + qb * s_star + qc + h2).max(0.0);
    let tc = t0 + s_star;
    Some(Encounter {
        t_start: t0 + s_lo,
        t_end: t0 + s_hi,
        t_closest: tc,
        min_horizontal_m: dist2.sqrt(),
        vertical_m: (r0[2] + w[2] * s_star).abs(),
        at: piece_pos(a, ia, tc),
    })
}

/// The open interval where `a s^2 + b s + c < 0` (as a closed approximation), or `None`.
/// Unbounded sides are returned as ±∞.
fn quadratic_below_zero(a: f64, b: f64, c: f64) -> Option<(f64, f64)> {
    if a <= 1e-15 {
        // Linear (or constant): b s + c < 0.
        if b.abs() <= 1e-15 {
            return (c < 0.0).then_some((f64::NEG_INFINITY, f64::INFINITY));
        }
        let root = -c / b;
        return Some(if b > 0.0 {
            (f64::NEG_INFINITY, root)
        } else {
            (root, f64::INFINITY)
        });
    }
    let disc = b * b - 4.0 * a * c;
    if disc <= 0.0 {
        return None;
    }
    let sq = disc.sqrt();
    // Numerically stable roots.
    let q = -0.5 * (b + b.signum() * sq);
    let (r1, r2) = if q != 0.0 {
        (q / a, c / q)
    } else {
        (-sq / (2.0 * a), sq / (2.0 * a))
    };
    Some((r1.min(r2), r1.max(r2)))
}

/// The interval where `|z0 + wz s| < sep`, or `None`.
fn linear_abs_below(z0: f64, wz: f64, sep: f64) -> Option<(f64, f64)> {
    if wz.abs() <= 1e-15 {
        return (z0.abs() < sep).then_some((f64::NEG_INFINITY, f64::INFINITY));
    }
    let s1 = (-sep - z0) / wz;
    let s2 = (sep - z0) / wz;
    Some((s1.min(s2), s1.max(s2)))
}

fn piece_pos(tr: &Track, i: usize, t: f64) -> [f64; 3] {
    match (tr.points.get(i), tr.points.get(i + 1)) {
        (Some(a), Some(b)) => lerp(a, b, t),
        (Some(a), None) => a.pos,
        _ => [0.0; 3],
    }
}

fn piece_vel(tr: &Track, i: usize) -> [f64; 3] {
    match (tr.points.get(i), tr.points.get(i + 1)) {
        (Some(a), Some(b)) if b.t > a.t => {
            let dt = b.t - a.t;
            [
                (b.pos[0] - a.pos[0]) / dt,
                (b.pos[1] - a.pos[1]) / dt,
                (b.pos[2] - a.pos[2]) / dt,
            ]
        }
        _ => [0.0; 3],
    }
}

/// One way of flying a vehicle's tour, as offered to [`resolve`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Serialize)]
pub struct FlightOption {
    /// Tour flown in the reversed launch direction.
    pub reversed: bool,
    /// Index into the altitude layers (0 = the nominal layer).
    pub layer: usize,
    /// Launch slot (0 = the vehicle's planned launch time; each slot adds the launch interval).
    pub launch_slot: usize,
}

/// A fixed-schedule participant: known traffic whose track cannot change.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FixedTrack {
    /// Name for reports (e.g. `traffic "heli-1"`).
    pub name: String,
    /// The trajectory.
    pub track: Track,
    /// Separation our vehicles must keep from it.
    pub separation: Separation,
}

/// Who a conflict is with.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Other {
    /// Another planned vehicle (index from 0).
    Vehicle {
        /// Vehicle index (0-based; reports print it 1-based).
        index: usize,
    },
    /// Known traffic.
    Traffic {
        /// Traffic name.
        name: String,
    },
}

/// A conflict found for a vehicle's default option.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Conflict {
    /// The vehicle (0-based).
    pub vehicle: usize,
    /// Whom it conflicts with.
    pub with: Other,
    /// The lost-separation interval.
    pub encounter: Encounter,
}

/// How a vehicle's conflicts were resolved.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Resolution {
    /// The vehicle (0-based).
    pub vehicle: usize,
    /// Conflicts of its default option with the vehicles fixed before it and with traffic.
    pub conflicts: Vec<Conflict>,
    /// The option chosen.
    pub chosen: FlightOption,
    /// Whether the chosen option is conflict-free.
    pub resolved: bool,
    /// Number of options tried.
    pub options_tried: usize,
}

/// The outcome of [`resolve`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Deconfliction {
    /// One entry per vehicle, in order.
    pub resolutions: Vec<Resolution>,
    /// Conflicts that remain with the chosen options (empty when everything was resolved).
    pub unresolved: Vec<Conflict>,
}

/// Conflicts between `track` (vehicle `vehicle`) and the given fixed tracks.
pub fn conflicts_with(
    vehicle: usize,
    track: &Track,
    vehicles: &[(usize, &Track)],
    traffic: &[FixedTrack],
    sep: Separation,
) -> Vec<Conflict> {
    let mut out = Vec::new();
    for (k, other) in vehicles {
        for e in encounters(track, other, sep) {
            out.push(Conflict {
                vehicle,
                with: Other::Vehicle { index: *k },
                encounter: e,
            });
        }
    }
    for fx in traffic {
        for e in encounters(track, &fx.track, fx.separation) {
            out.push(Conflict {
                vehicle,
                with: Other::Traffic {
                    name: fx.name.clone(),
                },
                encounter: e,
            });
        }
    }
    out
}

/// Fixes vehicles `0..n` in order. `options[k]` lists vehicle k's options, default first;
/// `track(k, option)` builds its trajectory. Returns the chosen tracks and the report.
pub fn resolve<F>(
    options: &[Vec<FlightOption>],
    traffic: &[FixedTrack],
    sep: Separation,
    mut track: F,
) -> Result<(Vec<Track>, Deconfliction), ResolveError>
where
    F: FnMut(usize, FlightOption) -> Result<Track, TrackError>,
{
    let mut fixed: Vec<Track> = Vec::with_capacity(options.len());
    let mut resolutions = Vec::with_capacity(options.len());
    let mut unresolved = Vec::new();
    for (k, opts) in options.iter().enumerate() {
        let Some(&default) = opts.first() else {
            return Err(ResolveError::NoOption { vehicle: k + 1 });
        };
        let others: Vec<(usize, &Track)> = fixed.iter().enumerate().collect();
        let in_k = |source| ResolveError::Track {
            vehicle: k + 1,
            source,
        };
        let default_track = track(k, default).map_err(in_k)?;
        let conflicts = conflicts_with(k, &default_track, &others, traffic, sep);
        let mut chosen = (default, default_track);
        let mut resolved = conflicts.is_empty();
        let mut tried = 1;
        if !resolved {
            for &opt in &opts[1..] {
                tried += 1;
                let tr = track(k, opt).map_err(in_k)?;
                if conflicts_with(k, &tr, &others, traffic, sep).is_empty() {
                    chosen = (opt, tr);
                    resolved = true;
                    break;
                }
            }
        }
        if !resolved {
            unresolved.extend(conflicts.iter().cloned());
        }
        resolutions.push(Resolution {
            vehicle: k,
            conflicts,
            chosen: chosen.0,
            resolved,
            options_tried: tried,
        });
        fixed.push(chosen.1);
    }
    Ok((
        fixed,
        Deconfliction {
            resolutions,
            unresolved,
        },
    ))
}

/// Every conflict among a set of tracks (all pairs) and with traffic: the independent final
/// check of a plan.
pub fn all_conflicts(tracks: &[Track], traffic: &[FixedTrack], sep: Separation) -> Vec<Conflict> {
    let mut out = Vec::new();
    for (i, a) in tracks.iter().enumerate() {
        let later: Vec<(usize, &Track)> = tracks.iter().enumerate().skip(i + 1).collect();
        out.extend(conflicts_with(i, a, &later, traffic, sep));
    }
    out
}

/// Altitude layers of a band: the nominal layer first, then alternately above and below it at
/// multiples of `spacing`, keeping only those inside `[min, max]`.
pub fn altitude_layers(min: f64, max: f64, nominal: f64, spacing: f64) -> Vec<f64> {
    let mut out = vec![nominal];
    if spacing <= 0.0 {
        return out;
    }
    let mut k = 1.0;
    loop {
        let up = nominal + k * spacing;
        let down = nominal - k * spacing;
        let mut any = false;
        if up <= max + 1e-9 {
            out.push(up);
            any = true;
        }
        if down >= min - 1e-9 {
            out.push(down);
            any = true;
        }
        if !any {
            break;
        }
        k += 1.0;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tp(t: f64, x: f64, y: f64, z: f64) -> TrackPoint {
        TrackPoint { t, pos: [x, y, z] }
    }

    const SEP: Separation = Separation {
        horizontal_m: 10.0,
        vertical_m: 5.0,
    };

    /// Dense-sampling reference: is there a sampled time with lost separation?
    fn sampled_min(a: &Track, b: &Track) -> f64 {
        let (a0, a1) = a.span().unwrap();
        let (b0, b1) = b.span().unwrap();
        let (lo, hi) = (a0.max(b0), a1.min(b1));
        let mut best = f64::INFINITY;
        let n = 20000;
        for i in 0..=n {
            let t = lo + (hi - lo) * i as f64 / n as f64;
            let p = a.position(t).unwrap();
            let q = b.position(t).unwrap();
            if (p[2] - q[2]).abs() < SEP.vertical_m {
                best = best.min((p[0] - q[0]).hypot(p[1] - q[1]));
            }
        }
        best
    }

    #[test]
    fn head_on_crossing_is_found_with_its_exact_interval() {
        // Two vehicles on the x axis flying towards each other at 5 m/s each.
        let a = Track::new(vec![tp(0.0, -50.0, 0.0, 30.0), tp(20.0, 50.0, 0.0, 30.0)]).unwrap();
        let b = Track::new(vec![tp(0.0, 50.0, 0.0, 30.0), tp(20.0, -50.0, 0.0, 30.0)]).unwrap();
        let e = encounters(&a, &b, SEP);
        assert_eq!(e.len(), 1);
        // Distance 100 - 10 t < 10 for t in (9, 11).
        assert!((e[0].t_start - 9.0).abs() < 1e-9, "{e:?}");
        assert!((e[0].t_end - 11.0).abs() < 1e-9);
        assert!((e[0].t_closest - 10.0).abs() < 1e-9);
        assert!(e[0].min_horizontal_m < 1e-9);
    }

    #[test]
    fn different_layers_do_not_conflict_and_a_climb_does() {
        let a = Track::new(vec![tp(0.0, -50.0, 0.0, 30.0), tp(20.0, 50.0, 0.0, 30.0)]).unwrap();
        let b = Track::new(vec![tp(0.0, 50.0, 0.0, 40.0), tp(20.0, -50.0, 0.0, 40.0)]).unwrap();
        assert!(encounters(&a, &b, SEP).is_empty());
        // b descends from 40 to 20 over the 20 s: |dz| < 5 for z in (25, 35), t in (5, 15).
        let c = Track::new(vec![tp(0.0, 50.0, 0.0, 40.0), tp(20.0, -50.0, 0.0, 20.0)]).unwrap();
        let e = encounters(&a, &c, SEP);
        assert_eq!(e.len(), 1);
        assert!((e[0].t_start - 9.0).abs() < 1e-9 && (e[0].t_end - 11.0).abs() < 1e-9);
    }

    #[test]
    fn time_matters_not_only_the_paths() {
        // Same crossing point, but b passes 30 s later.
        let a = Track::new(vec![tp(0.0, -50.0, 0.0, 30.0), tp(10.0, 50.0, 0.0, 30.0)]).unwrap();
        let b = Track::new(vec![tp(30.0, 0.0, -50.0, 30.0), tp(40.0, 0.0, 50.0, 30.0)]).unwrap();
        assert!(encounters(&a, &b, SEP).is_empty());
        let b2 = Track::new(vec![tp(0.0, 0.0, -50.0, 30.0), tp(10.0, 0.0, 50.0, 30.0)]).unwrap();
        assert_eq!(encounters(&a, &b2, SEP).len(), 1);
    }

    #[test]
    fn exact_minimum_matches_dense_sampling_on_multi_piece_tracks() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for case in 0..200 {
            let mk = |rng: &mut rand_chacha::ChaCha8Rng| {
                let mut t = rng.random_range(0.0..5.0);
                let mut pts = Vec::new();
                for _ in 0..rng.random_range(2..7) {
                    pts.push(tp(
                        t,
                        rng.random_range(-40.0..40.0),
                        rng.random_range(-40.0..40.0),
                        30.0 + rng.random_range(-6.0..6.0),
                    ));
                    t += rng.random_range(0.0..8.0);
                }
                Track::new(pts).unwrap()
            };
            let a = mk(&mut rng);
            let b = mk(&mut rng);
            let (a0, a1) = a.span().unwrap();
            let (b0, b1) = b.span().unwrap();
            if a0.max(b0) >= a1.min(b1) {
                continue;
            }
            let exact = encounters(&a, &b, SEP);
            let sampled = sampled_min(&a, &b);
            let exact_min = exact
                .iter()
                .map(|e| e.min_horizontal_m)
                .fold(f64::INFINITY, f64::min);
            if sampled < SEP.horizontal_m - 0.05 {
                assert!(!exact.is_empty(), "case {case}: sampled {sampled} missed");
                assert!(
                    exact_min <= sampled + 1e-6,
                    "case {case}: {exact_min} > {sampled}"
                );
            }
            if exact_min < SEP.horizontal_m - 0.5 {
                assert!(sampled < SEP.horizontal_m, "case {case}: phantom {exact:?}");
            }
            for w in exact.windows(2) {
                assert!(w[0].t_end < w[1].t_start, "case {case}: not merged");
            }
        }
    }

    #[test]
    fn resolve_reverses_then_changes_layer() {
        // Vehicle 0 flies east along y = 0; vehicle 1 flies west on the same line at the same
        // time unless reversed (then it flies a parallel line far away) or moved up a layer.
        let layers = [30.0, 40.0];
        let build = |k: usize, o: FlightOption| -> Result<Track, TrackError> {
            let z = layers[o.layer];
            Ok(match (k, o.reversed) {
                (0, _) => Track::new(vec![tp(0.0, -50.0, 0.0, z), tp(20.0, 50.0, 0.0, z)])?,
                (_, false) => Track::new(vec![tp(0.0, 50.0, 0.0, z), tp(20.0, -50.0, 0.0, z)])?,
                (_, true) => Track::new(vec![tp(0.0, 50.0, 5.0, z), tp(20.0, -50.0, 5.0, z)])?,
            })
        };
        let opts = vec![
            FlightOption {
                reversed: false,
                layer: 0,
                launch_slot: 0,
            },
            FlightOption {
                reversed: true,
                layer: 0,
                launch_slot: 0,
            },
            FlightOption {
                reversed: false,
                layer: 1,
                launch_slot: 0,
            },
        ];
        let all = vec![opts.clone(), opts.clone(), opts];
        let (tracks, report) = resolve(&all, &[], SEP, build).unwrap();
        assert_eq!(report.resolutions[0].conflicts.len(), 0);
        assert_eq!(report.resolutions[1].conflicts.len(), 1);
        // Reversal of vehicle 1 keeps it 5 m from vehicle 0: still a conflict; layer 1 works.
        assert_eq!(report.resolutions[1].chosen.layer, 1);
        assert!(report.resolutions[1].resolved);
        // Vehicle 2 (same as 1's forward flight at layer 0 conflicts with 0; at layer 1 with 1).
        assert!(!report.resolutions[2].resolved);
        assert!(!report.unresolved.is_empty());
        assert!(!all_conflicts(&tracks, &[], SEP).is_empty());
    }

    #[test]
    fn layers_stay_in_the_band_nominal_first() {
        assert_eq!(
            altitude_layers(25.0, 50.0, 30.0, 10.0),
            vec![30.0, 40.0, 50.0]
        );
        assert_eq!(
            altitude_layers(25.0, 50.0, 30.0, 5.0),
            vec![30.0, 35.0, 25.0, 40.0, 45.0, 50.0]
        );
    }

    #[test]
    fn backwards_time_is_refused() {
        assert!(Track::new(vec![tp(1.0, 0.0, 0.0, 0.0), tp(0.5, 1.0, 0.0, 0.0)]).is_err());
    }
}
