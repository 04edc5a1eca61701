//! `sortie simulate --trace FILE`: the flown tracks as a GeoJSON FeatureCollection.
//!
//! * One `LineString` feature per (run, vehicle), `properties.layer = "trace"`: coordinates
//!   `[lon, lat, alt]` (WGS84 degrees rounded to 1e-7 ≈ 1 cm; `alt` = metres above the origin's
//!   ground, the convention of `plan.geojson`, rounded to mm), and the per-sample arrays `times`
//!   (s), `speeds` (speed over ground, m/s), `cross_track_m` (to the planned polyline) and
//!   `states` (the core's flight state), plus `vehicle` (1-based input order, = `k` of
//!   `vehicle-k.sortie`), `vehicle_id` (the blob's), `run`, `seed`, `completed`, `final_state`,
//!   `flight_time_s`, `max_cross_track_m`, `min_clearance_m` (`null` without true obstacles) and,
//!   for blobs, `file`. A vehicle that never flew has a `null` geometry.
//! * One `Point` feature per event, `properties.layer = "event"`: `kind`, `t`, `vehicle`,
//!   `vehicle_id`, `run`, `seed`, `detail` and, for conflicts and separation events,
//!   `other_vehicle` (1-based) / `other_vehicle_id`.
//! * A foreign member `sortie` (allowed by RFC 7946 §6.1) with the sampling interval, the
//!   control period, the event thresholds and the frame origin.
//!
//! Features are ordered run, then vehicle (all tracks first, then all events in time order);
//! one feature per line. The bytes depend only on the traces: same seed, same file.

use serde_json::{Map, Value, json};
use sortie_sim::{FleetMetrics, FleetTrace};

use crate::map::Frame;

/// One traced run.
#[derive(Debug, Clone)]
pub struct TracedRun {
    /// Run index in the campaign (0 for blobs).
    pub run: u64,
    /// Its metrics.
    pub metrics: FleetMetrics,
    /// Its trace.
    pub trace: FleetTrace,
}

/// What the file is about besides the runs.
#[derive(Debug, Clone, Copy)]
pub struct TraceContext<'a> {
    /// Per vehicle (input order): the frame its ENU positions are in.
    pub frames: &'a [Frame],
    /// Per vehicle: the file it came from (BLOB mode), or empty.
    pub files: &'a [String],
    /// Whether the run had true obstacles (else clearances are meaningless and left out).
    pub obstacles: bool,
}

/// Size of what [`trace_geojson`] wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TraceCounts {
    /// LineString (or null-geometry) track features.
    pub tracks: usize,
    /// Event points.
    pub events: usize,
    /// Track samples over all tracks.
    pub samples: usize,
}

fn r7(x: f64) -> f64 {
    (x * 1e7).round() / 1e7
}

fn r3(x: f64) -> f64 {
    (x * 1e3).round() / 1e3
}

fn position(frame: &Frame, p: [f64; 3]) -> Value {
    let (lon, lat) = frame.to_lonlat([p[0], p[1]]);
    json!([r7(lon), r7(lat), r3(p[2])])
}

/// The GeoJSON text of `runs`.
pub fn trace_geojson(runs: &[TracedRun], ctx: &TraceContext<'_>) -> (String, TraceCounts) {
    let mut counts = TraceCounts {
        tracks: 0,
        events: 0,
        samples: 0,
    };
    let mut features: Vec<String> = Vec::new();
    let mut events: Vec<String> = Vec::new();
    for r in runs {
        // Vehicle id → 1-based input number, for the other party of an event.
        let number = |id: u8| {
            r.trace
                .vehicles
                .iter()
                .position(|v| v.vehicle_id == id)
                .map(|i| i + 1)
        };
        for (i, v) in r.trace.vehicles.iter().enumerate() {
            let Some(frame) = ctx.frames.get(i).or(ctx.frames.first()) else {
                continue;
            };
            let m = r.metrics.vehicles.get(i);
            let mut props = Map::new();
            props.insert("layer".into(), json!("trace"));
            props.insert("vehicle".into(), json!(i + 1));
            props.insert("vehicle_id".into(), json!(v.vehicle_id));
            props.insert("run".into(), json!(r.run));
            props.insert("seed".into(), json!(r.trace.seed));
            if let Some(f) = ctx.files.get(i).filter(|f| !f.is_empty()) {
                props.insert("file".into(), json!(f));
            }
            let s = &v.samples;
            props.insert(
                "times".into(),
                s.iter().map(|x| json!(r3(x.t))).collect::<Value>(),
            );
            props.insert(
                "speeds".into(),
                s.iter().map(|x| json!(r3(x.ground_speed))).collect(),
            );
            props.insert(
                "cross_track_m".into(),
                s.iter().map(|x| json!(r3(x.cross_track))).collect(),
            );
            props.insert("states".into(), s.iter().map(|x| json!(x.state)).collect());
            if let Some(m) = m {
                props.insert("completed".into(), json!(m.completed));
                props.insert("final_state".into(), json!(m.final_state));
                props.insert("flight_time_s".into(), json!(r3(m.flight_time)));
                props.insert("max_cross_track_m".into(), json!(r3(m.max_cross_track)));
                props.insert(
                    "min_clearance_m".into(),
                    if ctx.obstacles && m.min_clearance_t.is_some() {
                        json!(r3(m.min_clearance))
                    } else {
                        Value::Null
                    },
                );
            }
            let geometry = match s.len() {
                0 => Value::Null,
                n => {
                    let mut coords: Vec<Value> =
                        s.iter().map(|x| position(frame, x.position)).collect();
                    if n == 1 {
                        // A LineString needs two positions: a track of one instant.
                        coords.push(coords[0].clone());
                    }
                    json!({"type": "LineString", "coordinates": coords})
                }
            };
            counts.tracks += 1;
            counts.samples += s.len();
            features.push(
                json!({"type": "Feature", "geometry": geometry, "properties": props}).to_string(),
            );
            for e in &v.events {
                let mut props = Map::new();
                props.insert("layer".into(), json!("event"));
                props.insert("kind".into(), json!(e.kind));
                props.insert("t".into(), json!(r3(e.t)));
                props.insert("vehicle".into(), json!(i + 1));
                props.insert("vehicle_id".into(), json!(v.vehicle_id));
                props.insert("run".into(), json!(r.run));
                props.insert("seed".into(), json!(r.trace.seed));
                props.insert("detail".into(), json!(e.detail));
                if let Some(o) = e.other {
                    props.insert("other_vehicle_id".into(), json!(o));
                    props.insert("other_vehicle".into(), json!(number(o)));
                }
                counts.events += 1;
                events.push(
                    json!({
                        "type": "Feature",
                        "geometry": {"type": "Point", "coordinates": position(frame, e.position)},
                        "properties": props,
                    })
                    .to_string(),
                );
            }
        }
    }
    let first = runs.first().map(|r| &r.trace);
    let origin = ctx
        .frames
        .first()
        .map(|f| json!([r7(f.origin_lon()), r7(f.origin_lat())]));
    let header = json!({
        "interval_s": first.map(|t| r3(t.interval)),
        "period_s": first.map(|t| t.period),
        "collision_clearance_m": first.map(|t| r3(t.config.collision_clearance)),
        "separation_m": first.map(|t| r3(t.config.separation)),
        "origin": origin,
        "runs": runs.iter().map(|r| json!({"run": r.run, "seed": r.trace.seed})).collect::<Vec<_>>(),
        "altitude": "metres above the origin's ground",
    });
    let mut out = String::with_capacity(
        64 + features
            .iter()
            .chain(&events)
            .map(|f| f.len() + 2)
            .sum::<usize>(),
    );
    out.push_str("{\"type\":\"FeatureCollection\",\"sortie\":");
    out.push_str(&header.to_string());
    out.push_str(",\"features\":[\n");
    let all: Vec<&String> = features.iter().chain(&events).collect();
    for (k, f) in all.iter().enumerate() {
        out.push_str(f);
        out.push_str(if k + 1 < all.len() { ",\n" } else { "\n" });
    }
    out.push_str("]}\n");
    (out, counts)
}

#[cfg(test)]
mod tests {
    use super::*;
    use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, square};
    use sortie_sim::{Fleet, SimConfig, TraceConfig, World, run_traced};

    fn square_run() -> TracedRun {
        let p = sortie_core::mission::VehicleProfile::paper_fixed_wing();
        let m = mission(0, 1, p, &square(50.0, &p, OPEN_FIELD_HALF_WIDTH)).unwrap();
        let fleet = Fleet::from_missions(vec![m], 50.0).unwrap();
        let cfg = SimConfig {
            seed: 9,
            ..SimConfig::default()
        };
        let (metrics, trace) =
            run_traced(&fleet, &World::empty(), &cfg, &TraceConfig::default()).unwrap();
        TracedRun {
            run: 0,
            metrics,
            trace,
        }
    }

    #[test]
    fn tracks_and_events_round_trip_through_the_frame() {
        let r = square_run();
        let frame = Frame::new(-1.55, 53.81);
        let ctx = TraceContext {
            frames: &[frame],
            files: &["a.blob".into()],
            obstacles: false,
        };
        let (text, counts) = trace_geojson(std::slice::from_ref(&r), &ctx);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(v["type"], "FeatureCollection");
        let f = v["features"].as_array().unwrap();
        assert_eq!(f.len(), counts.tracks + counts.events);
        assert_eq!(counts.tracks, 1);
        let line = &f[0];
        assert_eq!(line["geometry"]["type"], "LineString");
        assert_eq!(line["properties"]["file"], "a.blob");
        assert_eq!(line["properties"]["vehicle"], 1);
        assert!(line["properties"]["min_clearance_m"].is_null());
        let coords = line["geometry"]["coordinates"].as_array().unwrap();
        let times = line["properties"]["times"].as_array().unwrap();
        assert_eq!(coords.len(), r.trace.vehicles[0].samples.len());
        assert_eq!(times.len(), coords.len());
        // Each coordinate maps back to its ENU sample within the 1e-7° rounding (≈ 1 cm).
        for (c, s) in coords.iter().zip(&r.trace.vehicles[0].samples) {
            let enu = frame.to_enu(c[0].as_f64().unwrap(), c[1].as_f64().unwrap());
            assert!((enu[0] - s.position[0]).abs() < 0.02 && (enu[1] - s.position[1]).abs() < 0.02);
            assert!((c[2].as_f64().unwrap() - s.position[2]).abs() <= 5e-4);
        }
        let kinds: Vec<&str> = f[1..]
            .iter()
            .map(|e| e["properties"]["kind"].as_str().unwrap())
            .collect();
        assert_eq!(kinds, ["state", "state"]);
        assert_eq!(f[1]["geometry"]["type"], "Point");
        // Same input, same bytes.
        assert_eq!(trace_geojson(&[r], &ctx).0, text);
    }

    #[test]
    fn a_vehicle_that_never_flew_has_no_geometry() {
        let mut r = square_run();
        r.trace.vehicles[0].samples.clear();
        r.trace.vehicles[0].events.clear();
        let ctx = TraceContext {
            frames: &[Frame::new(0.0, 0.0)],
            files: &[],
            obstacles: true,
        };
        let (text, counts) = trace_geojson(&[r], &ctx);
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(counts.events, 0);
        assert!(v["features"][0]["geometry"].is_null());
    }
}
