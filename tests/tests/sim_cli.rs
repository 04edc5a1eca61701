//! End to end: blobs written by the core's encoder, flown by `sortie simulate` and read back by
//! `sortie inspect` (the real binary); `sortie simulate --trace` on a real `sortie plan` directory.

mod plan_common;

use plan_common::sortie;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sortie_core::mission::VehicleProfile;
use sortie_sim::fleet::encode_blob;
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, timed_route};

/// A fresh directory with two square blobs (vehicle 1 at 40 m, 5 s later) and a corrupted copy.
fn blobs(tag: &str) -> (PathBuf, [PathBuf; 3]) {
    let dir = std::env::temp_dir().join(format!("sortie-sim-cli-{tag}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    let p = VehicleProfile::paper_fixed_wing();
    let mut paths = Vec::new();
    for (id, z, t0) in [(0u8, 30.0f32, 0.0f32), (1, 40.0, 5.0)] {
        let c = [
            [0.0, 0.0, z],
            [50.0, 0.0, z],
            [50.0, 50.0, z],
            [0.0, 50.0, z],
            [0.0, 0.0, z],
        ];
        let m = mission(id, 2, p, &timed_route(&c, &p, OPEN_FIELD_HALF_WIDTH, t0))
            .expect("valid mission");
        let path = dir.join(format!("v{id}.blob"));
        std::fs::write(&path, encode_blob(&m).expect("encode")).expect("write blob");
        paths.push(path);
    }
    let mut bad = std::fs::read(&paths[0]).expect("read blob");
    bad[20] ^= 0x40;
    let bad_path = dir.join("bad.blob");
    std::fs::write(&bad_path, bad).expect("write");
    paths.push(bad_path);
    let [a, b, c] = <[PathBuf; 3]>::try_from(paths).expect("three paths");
    (dir, [a, b, c])
}

fn sortie_run(bin: &Path, args: &[&str]) -> Output {
    Command::new(bin).args(args).output().expect("run sortie")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn simulate_flies_blobs_and_reports_metrics() {
    let bin = sortie();
    let (dir, [a, b, bad]) = blobs("simulate");
    let (a, b, bad) = (
        a.to_str().unwrap(),
        b.to_str().unwrap(),
        bad.to_str().unwrap(),
    );

    let out = sortie_run(
        &bin,
        &[
            "simulate", a, b, "--json", "--seed", "5", "--gust", "--cep", "1.5",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON output");
    let vehicles = json["metrics"]["vehicles"].as_array().expect("vehicles");
    assert_eq!(vehicles.len(), 2);
    for v in vehicles {
        assert_eq!(v["completed"], true, "{v}");
        assert!(v["max_cross_track"].as_f64().expect("number") < 10.0);
        assert_eq!(v["arrival_errors"].as_array().expect("array").len(), 13);
    }
    assert_eq!(json["config"]["gps"]["cep"], 1.5);
    assert!(json["config"]["wind"]["gust"].is_object());
    let sep = json["metrics"]["min_separation"]
        .as_f64()
        .expect("two vehicles flew together");
    assert!(sep >= 10.0 - 1e-9, "10 m apart in altitude, got {sep}");

    // Same seed, same bytes; another seed, another flight.
    let again = sortie_run(
        &bin,
        &[
            "simulate", a, b, "--json", "--seed", "5", "--gust", "--cep", "1.5",
        ],
    );
    assert_eq!(out.stdout, again.stdout);
    let other = sortie_run(
        &bin,
        &[
            "simulate", a, b, "--json", "--seed", "6", "--gust", "--cep", "1.5",
        ],
    );
    assert_ne!(out.stdout, other.stdout);

    // The table names each file.
    let table = sortie_run(&bin, &["simulate", a, b, "--wind", "2,270"]);
    assert!(table.status.success(), "{}", text(&table.stderr));
    let t = text(&table.stdout);
    assert!(
        t.contains("v0.blob") && t.contains("v1.blob") && t.contains("min separation"),
        "{t}"
    );

    // A bad blob is refused, naming the file; bad usage is a clap error (exit code 2).
    let refused = sortie_run(&bin, &["simulate", a, bad]);
    assert_eq!(refused.status.code(), Some(1));
    let e = text(&refused.stderr);
    assert!(
        e.contains("bad.blob") && e.contains("not a valid mission blob"),
        "{e}"
    );
    let usage = sortie_run(&bin, &["simulate", a, "--wind", "3"]);
    assert_eq!(usage.status.code(), Some(2), "{}", text(&usage.stderr));
    let missing = sortie_run(&bin, &["simulate", "no-such.blob"]);
    assert!(text(&missing.stderr).contains("no-such.blob"));
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn inspect_shows_what_a_blob_holds() {
    let bin = sortie();
    let (dir, [_, b, bad]) = blobs("inspect");
    let (b, bad) = (b.to_str().unwrap(), bad.to_str().unwrap());
    let out = sortie_run(&bin, &["inspect", b, "--json"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let json: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON output");
    assert_eq!(json["vehicle_id"], 1);
    assert_eq!(json["fleet_size"], 2);
    assert_eq!(json["format_version"], 1);
    assert_eq!(json["route"]["waypoints"], 13);
    assert_eq!(json["route"]["closed"], true);
    assert_eq!(json["route"]["first"]["t"], 5.0);
    assert!((json["route"]["length_m"].as_f64().expect("length") - 200.0).abs() < 1e-3);
    assert!((json["budget"][3].as_f64().expect("et1") - 13.75).abs() < 1e-6);

    let txt = sortie_run(&bin, &["inspect", b]);
    let t = text(&txt.stdout);
    assert!(
        t.contains("vehicle 1 of a fleet of 2") && t.contains("13 waypoints, 200.0 m"),
        "{t}"
    );
    let refused = sortie_run(&bin, &["inspect", bad]);
    assert_eq!(refused.status.code(), Some(1));
    assert!(text(&refused.stderr).contains("bad.blob"));
    let _ = std::fs::remove_dir_all(dir);
}

/// Every `[lon, lat]` of a GeoJSON file's geometries.
fn lonlats(v: &serde_json::Value, out: &mut Vec<[f64; 2]>) {
    match v {
        serde_json::Value::Array(a) if a.len() >= 2 && a[0].is_number() => {
            out.push([a[0].as_f64().unwrap(), a[1].as_f64().unwrap()]);
        }
        serde_json::Value::Array(a) => a.iter().for_each(|x| lonlats(x, out)),
        _ => {}
    }
}

fn read_json(p: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(p).expect("read")).expect("valid JSON")
}

fn features<'a>(v: &'a serde_json::Value, layer: &str) -> Vec<&'a serde_json::Value> {
    v["features"]
        .as_array()
        .expect("features")
        .iter()
        .filter(|f| f["properties"]["layer"] == layer)
        .collect()
}

#[test]
fn simulate_trace_writes_geojson_tracks_of_a_plan() {
    let bin = sortie();
    let dir = plan_common::temp_dir("sim-trace");
    let map = sortie_tests::data_path("maps/leeds-campus.geojson");
    let config = plan_common::config_for("leeds-campus.geojson", &dir);
    let plan = dir.join("plan");
    let out = sortie_run(
        &bin,
        &[
            "plan",
            "--map",
            map.to_str().unwrap(),
            "--vehicles",
            "2",
            "--profile",
            "multirotor",
            "--config",
            config.to_str().unwrap(),
            "--out",
            plan.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "sortie plan: {}", text(&out.stderr));
    let plan_s = plan.to_str().unwrap();
    let trace = dir.join("trace.geojson");
    let trace_s = trace.to_str().unwrap();

    let out = sortie_run(
        &bin,
        &["simulate", plan_s, "--runs", "2", "--trace", trace_s],
    );
    assert!(
        out.status.success(),
        "{}{}",
        text(&out.stdout),
        text(&out.stderr)
    );
    assert!(
        text(&out.stdout).contains("trace: "),
        "{}",
        text(&out.stdout)
    );
    let v = read_json(&trace);
    assert_eq!(v["type"], "FeatureCollection");
    assert_eq!(v["sortie"]["interval_s"], 1.0);

    // The map's mission area: the buildings' bounding box grown by the default 40 m margin,
    // plus 10 m for the turn overshoot of the tracks (computed here from the map file alone).
    let mut pts = Vec::new();
    for f in read_json(&map)["features"]
        .as_array()
        .expect("map features")
    {
        lonlats(&f["geometry"]["coordinates"], &mut pts);
    }
    let (mut lo, mut hi) = ([f64::MAX; 2], [f64::MIN; 2]);
    for p in &pts {
        for k in 0..2 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let lat0 = 0.5 * (lo[1] + hi[1]);
    let m_per_deg = [111_320.0 * lat0.to_radians().cos(), 110_574.0];
    let grow = 50.0;

    // The base, from plan.geojson.
    let pg = read_json(&plan.join("plan.geojson"));
    let base = features(&pg, "base")[0]["geometry"]["coordinates"].clone();
    let base = [base[0].as_f64().unwrap(), base[1].as_f64().unwrap()];
    let metres = |a: [f64; 2], b: [f64; 2]| {
        ((a[0] - b[0]) * m_per_deg[0]).hypot((a[1] - b[1]) * m_per_deg[1])
    };

    // One track per vehicle (run 0 only by default).
    let tracks = features(&v, "trace");
    assert_eq!(tracks.len(), 2, "one LineString per vehicle");
    for (k, t) in tracks.iter().enumerate() {
        let p = &t["properties"];
        assert_eq!(p["vehicle"], k + 1);
        assert_eq!(p["run"], 0);
        assert!(p["seed"].is_u64());
        assert_eq!(p["completed"], true, "{p}");
        assert!(p["min_clearance_m"].as_f64().expect("obstacles present") > 0.0);
        assert_eq!(t["geometry"]["type"], "LineString");
        let c = t["geometry"]["coordinates"]
            .as_array()
            .expect("coordinates");
        let times = p["times"].as_array().expect("times");
        let speeds = p["speeds"].as_array().expect("speeds");
        assert!(c.len() > 60, "{} samples", c.len());
        assert_eq!(times.len(), c.len());
        assert_eq!(speeds.len(), c.len());
        assert_eq!(p["states"].as_array().expect("states").len(), c.len());
        for q in c {
            let (lon, lat, alt) = (
                q[0].as_f64().unwrap(),
                q[1].as_f64().unwrap(),
                q[2].as_f64().unwrap(),
            );
            assert!(
                lon >= lo[0] - grow / m_per_deg[0]
                    && lon <= hi[0] + grow / m_per_deg[0]
                    && lat >= lo[1] - grow / m_per_deg[1]
                    && lat <= hi[1] + grow / m_per_deg[1],
                "vehicle {}: {lon}, {lat} outside the map",
                k + 1
            );
            assert!((-1.0..=60.0).contains(&alt), "altitude {alt}");
        }
        let first = [c[0][0].as_f64().unwrap(), c[0][1].as_f64().unwrap()];
        let d = metres(first, base);
        assert!(d < 3.0, "vehicle {} starts {d} m from the base", k + 1);
        let ts: Vec<f64> = times.iter().map(|x| x.as_f64().unwrap()).collect();
        assert!(ts.windows(2).all(|w| w[1] > w[0]), "times not increasing");
        assert!(ts.windows(2).all(|w| w[1] - w[0] <= 1.0 + 1e-9));
        assert!(
            speeds.iter().all(|s| s.as_f64().unwrap() <= 12.0),
            "multirotor vmax 10 m/s + gust"
        );
    }
    // Events: at least launch and landing per vehicle, each with kind, t, vehicle, run.
    let events = features(&v, "event");
    for k in 1..=2 {
        let mine: Vec<_> = events
            .iter()
            .filter(|e| e["properties"]["vehicle"] == k)
            .collect();
        assert!(
            mine.iter()
                .any(|e| e["properties"]["detail"] == "PreFlight -> Follow")
        );
        // Landing from Follow, or from Fallback when the core evades at the base.
        assert!(
            mine.iter().any(|e| e["properties"]["kind"] == "state"
                && e["properties"]["detail"]
                    .as_str()
                    .is_some_and(|d| d.ends_with("-> Done"))),
            "vehicle {k} never landed: {mine:?}"
        );
        for e in mine {
            assert_eq!(e["geometry"]["type"], "Point");
            assert!(e["properties"]["kind"].is_string() && e["properties"]["t"].is_number());
            assert_eq!(e["properties"]["run"], 0);
        }
    }

    // An existing file is refused, untouched; --force replaces it with the same bytes (same
    // seed); another file from the same seed is byte-identical.
    let before = std::fs::read(&trace).unwrap();
    let refused = sortie_run(
        &bin,
        &["simulate", plan_s, "--runs", "2", "--trace", trace_s],
    );
    assert_eq!(refused.status.code(), Some(1));
    let e = text(&refused.stderr);
    assert!(
        e.contains("trace.geojson") && e.contains("already exists") && e.contains("--force"),
        "{e}"
    );
    assert_eq!(std::fs::read(&trace).unwrap(), before);
    let forced = sortie_run(
        &bin,
        &[
            "simulate", plan_s, "--runs", "2", "--trace", trace_s, "--force",
        ],
    );
    assert!(forced.status.success(), "{}", text(&forced.stderr));
    assert_eq!(std::fs::read(&trace).unwrap(), before);
    let again = dir.join("again.geojson");
    let out = sortie_run(
        &bin,
        &[
            "simulate",
            plan_s,
            "--runs",
            "2",
            "--json",
            "--trace",
            again.to_str().unwrap(),
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    serde_json::from_slice::<serde_json::Value>(&out.stdout).expect("stdout stays JSON");
    assert_eq!(std::fs::read(&again).unwrap(), before);
    let leftovers: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(leftovers.is_empty(), "temporary files left: {leftovers:?}");

    // More runs, another interval; bad values are refused naming the flag.
    let two = dir.join("two.geojson");
    let out = sortie_run(
        &bin,
        &[
            "simulate",
            plan_s,
            "--runs",
            "2",
            "--trace",
            two.to_str().unwrap(),
            "--trace-runs",
            "2",
            "--trace-every",
            "2.5",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v2 = read_json(&two);
    let runs: Vec<(u64, u64)> = features(&v2, "trace")
        .iter()
        .map(|t| {
            (
                t["properties"]["run"].as_u64().unwrap(),
                t["properties"]["vehicle"].as_u64().unwrap(),
            )
        })
        .collect();
    assert_eq!(runs, [(0, 1), (0, 2), (1, 1), (1, 2)]);
    assert_eq!(v2["sortie"]["interval_s"], 2.5);
    for (args, flag) in [
        (vec!["--trace-runs", "3"], "--trace-runs"),
        (vec!["--trace-runs", "0"], "--trace-runs"),
        (vec!["--trace-every", "0"], "--trace-every"),
        (vec!["--trace-every", "-1"], "--trace-every"),
    ] {
        let bad = dir.join("bad.geojson");
        let mut a = vec![
            "simulate",
            plan_s,
            "--runs",
            "2",
            "--trace",
            bad.to_str().unwrap(),
        ];
        a.extend(args.iter().copied());
        let out = sortie_run(&bin, &a);
        assert_ne!(out.status.code(), Some(0), "{args:?}");
        assert!(
            text(&out.stderr).contains(flag),
            "{args:?}: {}",
            text(&out.stderr)
        );
        assert!(!bad.exists(), "{args:?}: nothing is written");
    }
    let usage = sortie_run(&bin, &["simulate", plan_s, "--trace-every", "2"]);
    assert_eq!(usage.status.code(), Some(2), "--trace-every needs --trace");
    let nodir = dir.join("no-such-dir").join("t.geojson");
    let out = sortie_run(
        &bin,
        &[
            "simulate",
            plan_s,
            "--runs",
            "1",
            "--trace",
            nodir.to_str().unwrap(),
        ],
    );
    assert_eq!(out.status.code(), Some(1));
    assert!(
        text(&out.stderr).contains("does not exist"),
        "{}",
        text(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(dir);
}

#[test]
fn simulate_trace_of_blobs_uses_their_origin() {
    let bin = sortie();
    let (dir, [a, b, _]) = blobs("trace");
    let t = dir.join("blobs.geojson");
    let _ = std::fs::remove_file(&t);
    let out = sortie_run(
        &bin,
        &[
            "simulate",
            a.to_str().unwrap(),
            b.to_str().unwrap(),
            "--seed",
            "4",
            "--trace",
            t.to_str().unwrap(),
            "--trace-every",
            "0.5",
        ],
    );
    assert!(out.status.success(), "{}", text(&out.stderr));
    let v = read_json(&t);
    let tracks = features(&v, "trace");
    assert_eq!(tracks.len(), 2);
    for (k, tr) in tracks.iter().enumerate() {
        let p = &tr["properties"];
        assert!(p["file"].as_str().unwrap().ends_with(&format!("v{k}.blob")));
        assert_eq!(p["vehicle_id"], k);
        assert!(
            p["min_clearance_m"].is_null(),
            "no true obstacles for blobs"
        );
        // The hand-built blobs' origin is 0°, 0°: a 50 m square there is within 0.001°.
        for q in tr["geometry"]["coordinates"].as_array().unwrap() {
            assert!(q[0].as_f64().unwrap().abs() < 1e-3 && q[1].as_f64().unwrap().abs() < 1e-3);
        }
        let ts: Vec<f64> = p["times"]
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert!(
            ts.windows(2)
                .all(|w| w[1] > w[0] && w[1] - w[0] <= 0.5 + 1e-9)
        );
    }
    assert_eq!(v["sortie"]["origin"], serde_json::json!([0.0, 0.0]));
    let more = sortie_run(
        &bin,
        &[
            "simulate",
            a.to_str().unwrap(),
            "--trace",
            dir.join("x.geojson").to_str().unwrap(),
            "--trace-runs",
            "2",
        ],
    );
    assert_eq!(more.status.code(), Some(1));
    assert!(
        text(&more.stderr).contains("--trace-runs"),
        "{}",
        text(&more.stderr)
    );
    let _ = std::fs::remove_dir_all(dir);
}
