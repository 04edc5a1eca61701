//! End to end: `sortie verify` on a real `sortie plan` folder (the real binary): the report's
//! files, determinism whatever the thread count, a flight replayed by `sortie simulate --scale
//! --run`, refusals that name the option and leave the plan untouched, and Ctrl-C writing a
//! partial report.

mod plan_common;

use plan_common::sortie;

use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

fn run(bin: &Path, args: &[&str]) -> Output {
    Command::new(bin).args(args).output().expect("run sortie")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// A 2-multirotor Leeds plan in a fresh folder.
fn plan(tag: &str) -> (PathBuf, PathBuf) {
    let bin = sortie();
    let dir = plan_common::temp_dir(tag);
    let map = sortie_tests::data_path("maps/leeds-campus.geojson");
    let config = plan_common::config_for("leeds-campus.geojson", &dir);
    let plan = dir.join("plan");
    let out = run(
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
    (dir, plan)
}

/// Every file of a folder with its bytes, sorted by name.
fn snapshot(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .filter(|e| e.path().is_file())
        .map(|e| {
            (
                e.file_name().to_string_lossy().into_owned(),
                std::fs::read(e.path()).unwrap(),
            )
        })
        .collect();
    v.sort();
    v
}

#[test]
fn verify_writes_a_deterministic_report_whose_flights_replay() {
    let bin = sortie();
    let (dir, plan) = plan("verify-report");
    let plan_s = plan.to_str().unwrap();
    let before = snapshot(&plan);
    let mut reports = Vec::new();
    for threads in ["1", "2"] {
        let out_dir = dir.join(format!("v{threads}"));
        let out = run(
            &bin,
            &[
                "verify",
                plan_s,
                "--flights",
                "6",
                "--seed",
                "3",
                "--threads",
                threads,
                "--out",
                out_dir.to_str().unwrap(),
            ],
        );
        let stdout = text(&out.stdout);
        let verdict = stdout.lines().next().unwrap_or_default().to_string();
        // Exit 1 exactly when the verdict is a failure, and the report is written either way.
        assert_eq!(
            out.status.success(),
            verdict.starts_with("PASS"),
            "{stdout}{}",
            text(&out.stderr)
        );
        assert!(
            verdict.starts_with("PASS at S = 1") || verdict.starts_with("FAIL at S = 1"),
            "{verdict}"
        );
        for f in [
            "report.md",
            "report.json",
            "flights.csv",
            "fig_clearance.svg",
            "fig_separation.svg",
            "fig_lead_time.svg",
            ".sortie-verify",
        ] {
            assert!(out_dir.join(f).is_file(), "{f} missing");
        }
        let md = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
        assert!(md.contains(&verdict), "the report carries the verdict");
        assert!(md.contains("The 10 worst flights") && md.contains("--run "));
        let svg = std::fs::read_to_string(out_dir.join("fig_clearance.svg")).unwrap();
        assert!(svg.contains("<svg") && svg.contains("contact"));
        reports.push((
            std::fs::read(out_dir.join("report.json")).unwrap(),
            std::fs::read_to_string(out_dir.join("flights.csv")).unwrap(),
        ));
    }
    // Same seed, same report and flights, on 1 thread or 2.
    assert_eq!(reports[0], reports[1]);
    let json: serde_json::Value = serde_json::from_slice(&reports[0].0).unwrap();
    assert_eq!(json["flights"], 6);
    assert_eq!(json["vehicle_flights"], 12);
    assert_eq!(json["partial"], false);
    assert_eq!(json["worst"].as_array().unwrap().len(), 6);
    // Each flight lost a vehicle and a link; the model moved each obstacle by S · e_map.
    let csv = &reports[0].1;
    let rows: Vec<Vec<&str>> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    assert_eq!(rows.len(), 6);
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    let col = |name: &str| header.iter().position(|h| *h == name).unwrap();
    for r in &rows {
        assert!(!r[col("lost_vehicle")].is_empty() && !r[col("lost_link_vehicle")].is_empty());
        assert_ne!(r[col("lost_vehicle")], r[col("lost_link_vehicle")]);
    }

    // Flight 4 replayed alone by `sortie simulate --scale --run` is the same flight.
    let out = run(
        &bin,
        &[
            "simulate", plan_s, "--scale", "1", "--seed", "3", "--run", "4", "--json",
        ],
    );
    let replay: serde_json::Value = serde_json::from_slice(&out.stdout)
        .unwrap_or_else(|e| panic!("{e}: {}{}", text(&out.stdout), text(&out.stderr)));
    let r = &replay[0];
    assert_eq!(r["index"], 4);
    let want: f64 = rows[4][col("min_clearance_m")].parse().unwrap();
    let got = r["min_clearance"].as_f64().unwrap();
    assert!((got - want).abs() < 1e-3, "replay {got} vs campaign {want}");
    // With a trace of that flight.
    let trace = dir.join("flight-4.geojson");
    let out = run(
        &bin,
        &[
            "simulate",
            plan_s,
            "--scale",
            "1",
            "--seed",
            "3",
            "--run",
            "4",
            "--trace",
            trace.to_str().unwrap(),
        ],
    );
    assert!(trace.is_file(), "{}", text(&out.stderr));
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&trace).unwrap()).unwrap();
    let kinds: Vec<&str> = gj["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|f| f["properties"]["kind"].as_str())
        .collect();
    assert!(
        kinds.contains(&"link_lost"),
        "the lost link is in the trace"
    );
    // Nothing of the plan changed.
    assert_eq!(snapshot(&plan), before);
}

#[test]
fn verify_refuses_bad_options_and_never_writes_into_the_plan() {
    let bin = sortie();
    let (dir, plan) = plan("verify-refuse");
    let plan_s = plan.to_str().unwrap();
    let before = snapshot(&plan);
    let out_dir = dir.join("out");
    let out_s = out_dir.to_str().unwrap();
    for (args, code, words) in [
        (
            vec!["verify", plan_s, "--scale", "-1", "--out", out_s],
            1,
            "--scale -1",
        ),
        (
            vec!["verify", plan_s, "--scale", "NaN", "--out", out_s],
            1,
            "--scale NaN",
        ),
        (
            vec!["verify", plan_s, "--flights", "0", "--out", out_s],
            1,
            "--flights 0",
        ),
        (
            vec!["verify", plan_s, "--flights", "99999999", "--out", out_s],
            1,
            "--flights 99999999",
        ),
        (
            vec!["verify", plan_s, "--out", plan_s],
            1,
            "never overwritten",
        ),
        (
            vec!["verify", plan_s, "--out", plan_s, "--force"],
            1,
            "never overwritten",
        ),
        (
            vec!["verify", plan_s, "--threads", "0", "--out", out_s],
            1,
            "--threads 0",
        ),
        (
            vec!["verify", "no-such-plan", "--out", out_s],
            1,
            "no-such-plan",
        ),
        (
            vec!["simulate", plan_s, "--no-turbulence"],
            1,
            "need --scale",
        ),
        (vec!["simulate", plan_s, "--run", "3"], 2, "--scale"),
    ] {
        let out = run(&bin, &args);
        let e = text(&out.stderr);
        assert_eq!(out.status.code(), Some(code), "{args:?}: {e}");
        assert!(e.contains(words), "{args:?}: {e}");
        assert_eq!(snapshot(&plan), before, "{args:?} changed the plan");
    }
    // A refused campaign leaves no output folder behind.
    assert!(!out_dir.exists());
}

#[cfg(unix)]
#[test]
fn ctrl_c_writes_a_partial_report() {
    let bin = sortie();
    let (dir, plan) = plan("verify-interrupt");
    let out_dir = dir.join("out");
    let child = Command::new(&bin)
        .args([
            "verify",
            plan.to_str().unwrap(),
            "--flights",
            "50000",
            "--threads",
            "2",
            "--out",
            out_dir.to_str().unwrap(),
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let status = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(status.success());
    let t0 = Instant::now();
    let out = child.wait_with_output().unwrap();
    assert!(t0.elapsed() < Duration::from_secs(120));
    let e = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{e}");
    assert!(e.contains("interrupted"), "{e}");
    let json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("report.json")).unwrap()).unwrap();
    assert_eq!(json["partial"], true);
    let flown = json["flights"].as_u64().unwrap();
    assert!(flown < 50_000 && flown.is_multiple_of(256), "{flown}");
    let md = std::fs::read_to_string(out_dir.join("report.md")).unwrap();
    assert!(md.contains("PARTIAL"), "{md}");
}
