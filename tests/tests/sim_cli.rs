//! End to end: blobs written by the core's encoder, flown by `sortie simulate` and read back by
//! `sortie inspect` (the real binary).

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sortie_core::mission::VehicleProfile;
use sortie_sim::fleet::encode_blob;
use sortie_sim::scenario::{OPEN_FIELD_HALF_WIDTH, mission, timed_route};

/// The `sortie` binary next to this test's target directory, built if needed (a no-op when fresh).
fn sortie() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let dir = exe
        .parent()
        .and_then(Path::parent)
        .expect("target/<profile>/deps/<test>");
    let mut build = Command::new(env!("CARGO"));
    build.args([
        "build",
        "--quiet",
        "-p",
        "sortie-planner",
        "--bin",
        "sortie",
    ]);
    if dir.file_name().is_some_and(|n| n == "release") {
        build.arg("--release");
    }
    let status = build.status().expect("run cargo build");
    assert!(status.success(), "building the sortie binary failed");
    dir.join(format!("sortie{}", std::env::consts::EXE_SUFFIX))
}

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
