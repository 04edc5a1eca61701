//! Hostile input, end to end: a catalogue of invocations of the real `sortie` binary that must
//! be refused. Each row holds the exact arguments, the exit code (1: the job failed, 2: bad
//! usage), and the key words one line of stderr must hold (the problem and the file, feature or
//! option). Every row must not panic (no "panicked", never exit code 101), and every file and
//! folder the row names as the user's must be unchanged afterwards, checked by hash; a new
//! output folder of a refused run must not be left behind.

mod plan_common;

use std::collections::BTreeMap;
use std::hash::{DefaultHasher, Hasher};
use std::path::{Path, PathBuf};
use std::process::Command;

use plan_common::{config_for, sortie};

/// One hostile invocation.
struct Row {
    /// What the row tries.
    what: &'static str,
    /// Arguments, relative to the fixture folder (the working directory of the run).
    args: Vec<String>,
    /// The exit code expected.
    code: i32,
    /// Words that one line of stderr must all hold.
    words: Vec<String>,
    /// The user's files and folders: unchanged by hash.
    protect: Vec<&'static str>,
    /// Paths that must not exist afterwards (a new output folder of a refused run).
    absent: Vec<&'static str>,
}

fn row(what: &'static str, args: &str, code: i32, words: &[&str]) -> Row {
    Row {
        what,
        args: args.split_whitespace().map(str::to_string).collect(),
        code,
        words: words.iter().map(|w| (*w).to_string()).collect(),
        protect: Vec::new(),
        absent: Vec::new(),
    }
}

impl Row {
    fn protect(mut self, paths: &[&'static str]) -> Row {
        self.protect.extend_from_slice(paths);
        self
    }

    fn absent(mut self, paths: &[&'static str]) -> Row {
        self.absent.extend_from_slice(paths);
        self
    }
}

/// Every file under `path` (itself, for a file) with the hash of its bytes, and every folder
/// (hash 0): a new, removed or changed file changes the snapshot.
fn snapshot(path: &Path) -> BTreeMap<PathBuf, u64> {
    fn walk(p: &Path, out: &mut BTreeMap<PathBuf, u64>) {
        if p.is_dir() {
            out.insert(p.to_path_buf(), 0);
            let mut entries: Vec<PathBuf> = std::fs::read_dir(p)
                .unwrap_or_else(|e| panic!("list {}: {e}", p.display()))
                .map(|e| e.expect("dir entry").path())
                .collect();
            entries.sort();
            for e in entries {
                walk(&e, out);
            }
        } else {
            let bytes = std::fs::read(p).unwrap_or_else(|e| panic!("read {}: {e}", p.display()));
            let mut h = DefaultHasher::new();
            h.write(&bytes);
            out.insert(p.to_path_buf(), h.finish());
        }
    }
    let mut out = BTreeMap::new();
    walk(path, &mut out);
    assert!(!out.is_empty(), "{}: nothing to protect", path.display());
    out
}

/// A GeoJSON FeatureCollection of polygons (outer rings only), feature ids `b0`, `b1`, ….
fn geojson(rings: &[&str]) -> String {
    let features: Vec<String> = rings
        .iter()
        .enumerate()
        .map(|(i, r)| {
            format!(
                r#"{{"type":"Feature","properties":{{"id":"b{i}"}},"geometry":{{"type":"Polygon","coordinates":[{r}]}}}}"#
            )
        })
        .collect();
    format!(
        r#"{{"type":"FeatureCollection","features":[{}]}}"#,
        features.join(",")
    )
}

/// A closed square ring of side `s` degrees at (`lon`, `lat`).
fn square(lon: f64, lat: f64, s: f64) -> String {
    format!(
        "[[{lon},{lat}],[{},{lat}],[{},{}],[{lon},{}],[{lon},{lat}]]",
        lon + s,
        lon + s,
        lat + s,
        lat + s
    )
}

fn run_sortie(bin: &Path, cwd: &Path, args: &[&str]) -> std::process::Output {
    Command::new(bin)
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run sortie")
}

/// The fixture folder: hostile maps and TSPLIB files, the user's folders, and two real plans.
fn fixture(bin: &Path) -> PathBuf {
    let dir = plan_common::temp_dir("hostile");
    let w = |name: &str, text: &str| std::fs::write(dir.join(name), text).expect("write fixture");
    let leeds = sortie_tests::data_path("maps/leeds-campus.geojson");
    std::fs::copy(&leeds, dir.join("leeds.geojson")).expect("copy map");
    let prague = sortie_tests::data_path("maps/prague-bubenec.geojson");
    std::fs::copy(&prague, dir.join("prague.geojson")).expect("copy map");

    // Maps.
    let a = square(14.40, 50.10, 0.0002);
    w(
        "lon200.geojson",
        &geojson(&[
            &a,
            "[[14.401,50.1],[14.4012,50.1],[200,50.1002],[14.401,50.1002],[14.401,50.1]]",
        ]),
    );
    w(
        "west160.geojson",
        &geojson(&[
            &a,
            "[[14.401,50.1],[14.4012,50.1],[-160,50.1002],[14.401,50.1002],[14.401,50.1]]",
        ]),
    );
    w(
        "lat100.geojson",
        &geojson(&[&a, "[[14.41,50.1],[14.411,50.1],[14.411,100],[14.41,50.1]]"]),
    );
    w(
        "huge-lon.geojson",
        &geojson(&[
            &a,
            "[[1e308,50.1],[14.411,50.1],[14.411,50.11],[1e308,50.1]]",
        ]),
    );
    w(
        "far.geojson",
        &geojson(&[&square(0.0, 0.0, 0.0001), &square(10.0, 10.0, 0.0001)]),
    );
    w(
        "degenerate.geojson",
        &geojson(&[
            "[[14.4,50.1],[14.4001,50.1],[14.4,50.1]]",
            "[[14.41,50.1],[14.41,50.1],[14.41,50.1],[14.41,50.1]]",
        ]),
    );
    w(
        "truncated.geojson",
        "{\"type\":\"FeatureCollection\",\"features\":[",
    );
    std::fs::create_dir_all(dir.join("folder.geojson")).expect("mkdir");

    // TSPLIB files, from eil51.
    let eil51 = std::fs::read_to_string(sortie_tests::data_path("tsplib/eil51.tsp"))
        .expect("read eil51.tsp");
    assert!(eil51.contains("DIMENSION : 51"), "eil51.tsp changed");
    w("eil51.tsp", &eil51);
    let coords = |v: &str| -> String {
        eil51
            .lines()
            .map(|l| {
                let f: Vec<&str> = l.split_whitespace().collect();
                if f.len() == 3 && f.iter().all(|t| t.parse::<f64>().is_ok()) {
                    format!("{} {v} {}", f[0], f[2])
                } else {
                    l.to_string()
                }
            })
            .collect::<Vec<_>>()
            .join("\n")
    };
    w("plus1e308.tsp", &coords("1e308"));
    w("minus1e308.tsp", &coords("-1e308"));
    w(
        "dim-huge.tsp",
        &eil51.replace("DIMENSION : 51", "DIMENSION : 1000000000000"),
    );
    w(
        "dim-5.tsp",
        &eil51.replace("DIMENSION : 51", "DIMENSION : 5"),
    );
    w(
        "dim-1e8.tsp",
        "NAME : x\nTYPE : TSP\nDIMENSION : 100000000\nEDGE_WEIGHT_TYPE : EUC_2D\n\
         NODE_COORD_SECTION\n1 0 0\nEOF\n",
    );

    // The user's folders and files.
    for (folder, file) in [
        ("user-report", "report.json"),
        ("user-summary", "summary.txt"),
        ("user-roadmap", "report.json"),
    ] {
        std::fs::create_dir_all(dir.join(folder)).expect("mkdir");
        w(
            &format!("{folder}/{file}"),
            "the user's own, not sortie's\n",
        );
    }
    w("a-file", "the user's file, not a folder\n");

    // Two real plans: 3 vehicles over Leeds, 3 over Prague (another map, another origin).
    for (map, out) in [
        ("leeds-campus.geojson", "plan"),
        ("prague-bubenec.geojson", "other"),
    ] {
        let config = config_for(map, &dir);
        let local = if map.starts_with("leeds") {
            "leeds.geojson"
        } else {
            "prague.geojson"
        };
        let o = run_sortie(
            bin,
            &dir,
            &[
                "plan",
                "--map",
                local,
                "--vehicles",
                "3",
                "--profile",
                "multirotor",
                "--config",
                config.to_str().expect("UTF-8 path"),
                "--out",
                out,
            ],
        );
        assert!(
            o.status.success(),
            "sortie plan over {map}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        assert!(dir.join(out).join(".sortie-plan").is_file(), "marker");
    }
    let copy_plan = |to: &str| {
        std::fs::create_dir_all(dir.join(to)).expect("mkdir");
        for e in std::fs::read_dir(dir.join("plan")).expect("list plan") {
            let e = e.expect("entry");
            std::fs::copy(e.path(), dir.join(to).join(e.file_name())).expect("copy");
        }
    };
    copy_plan("plan-missing");
    std::fs::remove_file(dir.join("plan-missing/vehicle-2.sortie")).expect("rm");
    copy_plan("plan-duplicate");
    std::fs::copy(
        dir.join("plan/vehicle-1.sortie"),
        dir.join("plan-duplicate/vehicle-2.sortie"),
    )
    .expect("copy");
    copy_plan("plan-foreign");
    std::fs::copy(
        dir.join("other/vehicle-2.sortie"),
        dir.join("plan-foreign/vehicle-2.sortie"),
    )
    .expect("copy");
    copy_plan("plan-thesis");
    w("plan-thesis/thesis.tex", "\\documentclass{article}\n");
    std::fs::copy(dir.join("plan/vehicle-1.sortie"), dir.join("b.sortie")).expect("copy");
    dir
}

fn rows() -> Vec<Row> {
    let plan = "plan --vehicles 1 --profile multirotor";
    vec![
        // Maps: coordinates and extent.
        row(
            "a vertex at longitude 200",
            &format!("{plan} --map lon200.geojson --out out-lon200"),
            1,
            &["lon200.geojson", "feature b1", "invalid coordinates", "200"],
        )
        .absent(&["out-lon200"]),
        row(
            "a valid longitude −160 far from the rest",
            &format!("{plan} --map west160.geojson --out out-west160"),
            1,
            &["west160.geojson", "km", "limit of 20 km", "--max-extent-km"],
        )
        .absent(&["out-west160"]),
        row(
            "a latitude of 100",
            &format!("{plan} --map lat100.geojson --out out-lat100"),
            1,
            &["lat100.geojson", "feature b1", "in range"],
        )
        .absent(&["out-lat100"]),
        row(
            "a longitude of 1e308",
            &format!("{plan} --map huge-lon.geojson --out out-huge-lon"),
            1,
            &["huge-lon.geojson", "feature b1", "invalid coordinates", "1e308"],
        )
        .absent(&["out-huge-lon"]),
        row(
            "two tiny buildings 1,500 km apart (plan)",
            &format!("{plan} --map far.geojson --out out-far"),
            1,
            &["far.geojson", "feature b0", "b1", "limit of 20 km"],
        )
        .absent(&["out-far"]),
        row(
            "two tiny buildings 1,500 km apart (roadmap)",
            "roadmap --map far.geojson --out out-far-roadmap",
            1,
            &["far.geojson", "feature b0", "limit of 20 km"],
        )
        .absent(&["out-far-roadmap"]),
        row(
            "the whole world as --area",
            "roadmap --map leeds.geojson --area=-180,-90,180,90 --out out-world",
            1,
            &["leeds.geojson", "--area -180,-90,180,90", "limit of 20 km"],
        )
        .absent(&["out-world"]),
        row(
            "--max-extent-km 0",
            &format!("{plan} --map leeds.geojson --max-extent-km 0 --out out-extent"),
            2,
            &["--max-extent-km", "positive number of km"],
        )
        .absent(&["out-extent"]),
        row(
            "--max-extent-km NaN",
            "roadmap --map leeds.geojson --max-extent-km NaN --out out-extent",
            2,
            &["--max-extent-km", "positive number of km"],
        )
        .absent(&["out-extent"]),
        row(
            "a map whose every polygon is refused shows the warnings",
            &format!("{plan} --map degenerate.geojson --out out-degenerate"),
            1,
            &[
                "degenerate.geojson",
                "no polygon obstacles",
                "feature b0",
                "degenerate outer ring",
            ],
        )
        .absent(&["out-degenerate"]),
        row(
            "a truncated GeoJSON",
            &format!("{plan} --map truncated.geojson --out out-truncated"),
            1,
            &["truncated.geojson", "not JSON"],
        )
        .absent(&["out-truncated"]),
        row(
            "a map that is not there gives the OS reason",
            &format!("{plan} --map missing.geojson --out out-missing"),
            1,
            &["cannot read map missing.geojson", "os error"],
        )
        .absent(&["out-missing"]),
        row(
            "a directory named x.geojson gives the OS reason (plan)",
            &format!("{plan} --map folder.geojson --out out-folder"),
            1,
            &["cannot read map folder.geojson", "os error"],
        )
        .absent(&["out-folder"]),
        row(
            "a directory named x.geojson gives the OS reason (roadmap)",
            "roadmap --map folder.geojson --out out-folder",
            1,
            &["cannot read map folder.geojson", "os error"],
        )
        .absent(&["out-folder"]),
        // Output folders.
        row(
            "plan --out a folder holding only the user's report.json",
            &format!("{plan} --map leeds.geojson --out user-report"),
            1,
            &[
                "user-report",
                "not created by `sortie plan`",
                "report.json",
                "--force",
            ],
        )
        .protect(&["user-report"]),
        row(
            "plan --out a folder holding only the user's summary.txt",
            &format!("{plan} --map leeds.geojson --out user-summary"),
            1,
            &["user-summary", "not created by `sortie plan`", "summary.txt"],
        )
        .protect(&["user-summary"]),
        row(
            "roadmap --out a folder holding only the user's report.json",
            "roadmap --map leeds.geojson --out user-roadmap",
            1,
            &["user-roadmap", "not created by `sortie roadmap`", "--force"],
        )
        .protect(&["user-roadmap"]),
        row(
            "roadmap --out an earlier plan's folder",
            "roadmap --map leeds.geojson --out plan",
            1,
            &["output folder plan", "not created by `sortie roadmap`"],
        )
        .protect(&["plan"]),
        row(
            "plan --out its own folder holding a file of the user's",
            &format!("{plan} --map leeds.geojson --out plan-thesis"),
            1,
            &["plan-thesis", "did not write", "thesis.tex"],
        )
        .protect(&["plan-thesis"]),
        row(
            "plan --out below a file (unwritable), refused before planning",
            &format!("{plan} --map leeds.geojson --out a-file/sub"),
            1,
            &["cannot create the output folder a-file/sub", "os error"],
        )
        .protect(&["a-file"]),
        row(
            "plan --map is the plan's own plan.geojson",
            &format!("{plan} --map plan/plan.geojson --out plan"),
            1,
            &["--map plan/plan.geojson", "is also the output", "never overwritten"],
        )
        .protect(&["plan"]),
        row(
            "plan --targets is the plan's own summary.txt, even with --force",
            &format!("{plan} --map leeds.geojson --targets plan/summary.txt --out plan --force"),
            1,
            &["--targets plan/summary.txt", "is also the output"],
        )
        .protect(&["plan"]),
        // Simulate: whole plans, campaign sizes, inputs never outputs.
        row(
            "simulate a plan with vehicle-2.sortie deleted",
            "simulate plan-missing --runs 2",
            1,
            &["plan-missing", "vehicle-2.sortie is missing", "--partial"],
        )
        .protect(&["plan-missing"]),
        row(
            "simulate a plan whose vehicle-2.sortie is a copy of vehicle 1",
            "simulate plan-duplicate --runs 2",
            1,
            &[
                "plan-duplicate/vehicle-2.sortie",
                "not from the same plan",
                "vehicle 1",
            ],
        )
        .protect(&["plan-duplicate"]),
        row(
            "simulate a plan whose vehicle-2.sortie comes from a plan of another map",
            "simulate plan-foreign --runs 2",
            1,
            &["plan-foreign/vehicle-2.sortie", "not from the same plan", "origin"],
        )
        .protect(&["plan-foreign"]),
        row(
            "simulate a folder without blobs",
            "simulate user-report",
            1,
            &["user-report", "no vehicle-1.sortie"],
        )
        .protect(&["user-report"]),
        row(
            "simulate --runs 0",
            "simulate plan --runs 0",
            2,
            &["--runs", "0 runs"],
        ),
        row(
            "simulate --runs 1000000000",
            "simulate plan --runs 1000000000",
            1,
            &["--runs 1000000000", "limit of 1000000 runs"],
        ),
        row(
            "simulate --runs 900000 (within the run limit, beyond the step limit)",
            "simulate plan --runs 900000",
            1,
            &["--runs 900000", "vehicle-steps", "limit"],
        ),
        row(
            "simulate --trace-runs 1000 every step",
            "simulate plan --runs 1000 --trace out-trace.geojson --trace-runs 1000 --trace-every 0.02",
            1,
            &["--trace-runs 1000", "trace samples", "limit"],
        )
        .absent(&["out-trace.geojson"]),
        row(
            "simulate B.sortie --trace B.sortie --force",
            "simulate b.sortie --trace b.sortie --force",
            1,
            &["--trace", "b.sortie", "is also the output", "never overwritten"],
        )
        .protect(&["b.sortie"]),
        row(
            "simulate B.sortie --trace ./B.sortie --force (another spelling)",
            "simulate b.sortie --trace ./b.sortie --force",
            1,
            &["--trace", "is also the output"],
        )
        .protect(&["b.sortie"]),
        row(
            "simulate DIR --trace DIR/vehicle-1.sortie --force",
            "simulate plan --runs 1 --trace plan/vehicle-1.sortie --force",
            1,
            &["--trace", "plan/vehicle-1.sortie", "is also the output"],
        )
        .protect(&["plan"]),
        row(
            "simulate a map as a blob",
            "simulate leeds.geojson",
            1,
            &["leeds.geojson", "not a valid mission blob"],
        )
        .protect(&["leeds.geojson"]),
        row(
            "simulate --wind 5,1e30",
            "simulate plan --runs 1 --wind 5,1e30",
            2,
            &["--wind", "wind direction", "[0, 360)"],
        ),
        row(
            "simulate --wind 1e9,90",
            "simulate plan --runs 1 --wind 1e9,90",
            2,
            &["--wind", "wind speed", "m/s in [0, 100]"],
        ),
        row(
            "plan --wind 5,1e30",
            &format!("{plan} --map leeds.geojson --wind 5,1e30 --out out-wind"),
            2,
            &["--wind", "wind direction", "[0, 360)"],
        )
        .absent(&["out-wind"]),
        // TSPLIB.
        row(
            "tsp --time-limit 1e20",
            "tsp eil51.tsp --time-limit 1e20",
            2,
            &["--time-limit", "1e20", "86400"],
        ),
        row(
            "tsp with coordinates 1e308",
            "tsp plus1e308.tsp --time-limit 1",
            1,
            &["plus1e308.tsp", "line 7", "1e308"],
        ),
        row(
            "tsp with coordinates -1e308",
            "tsp minus1e308.tsp --time-limit 1",
            1,
            &["minus1e308.tsp", "line 7", "-1e308"],
        ),
        row(
            "tsp with DIMENSION 10^12",
            "tsp dim-huge.tsp",
            1,
            &["dim-huge.tsp", "line 4", "DIMENSION 1000000000000", "5000"],
        ),
        row(
            "tsp with DIMENSION 10^8 and one coordinate",
            "tsp dim-1e8.tsp",
            1,
            &["dim-1e8.tsp", "line 3", "DIMENSION 100000000", "5000"],
        ),
        row(
            "tsp with DIMENSION 5 and 51 coordinates",
            "tsp dim-5.tsp",
            1,
            &["dim-5.tsp", "line 12", "more entries than the 5", "DIMENSION"],
        ),
        row(
            "tsp of a file that is not there",
            "tsp missing.tsp",
            1,
            &["missing.tsp", "os error"],
        ),
        // Inspect.
        row(
            "inspect /dev/zero",
            "inspect /dev/zero",
            1,
            &["/dev/zero", "524288 bytes", "not a mission blob"],
        ),
        row(
            "inspect a folder",
            "inspect plan",
            1,
            &["plan", "cannot read", "os error"],
        ),
    ]
}

#[test]
fn hostile_invocations_are_refused_by_name_and_touch_nothing() {
    let bin = sortie();
    let dir = fixture(&bin);
    let mut failures: Vec<String> = Vec::new();
    let rows = rows();
    for r in &rows {
        if r.args.iter().any(|a| a == "/dev/zero") && !Path::new("/dev/zero").exists() {
            continue;
        }
        let before: Vec<_> = r.protect.iter().map(|p| snapshot(&dir.join(p))).collect();
        for p in &r.absent {
            assert!(!dir.join(p).exists(), "{}: {p} exists beforehand", r.what);
        }
        let args: Vec<&str> = r.args.iter().map(String::as_str).collect();
        let o = run_sortie(&bin, &dir, &args);
        let stderr = String::from_utf8_lossy(&o.stderr);
        let mut wrong: Vec<String> = Vec::new();
        if o.status.code() != Some(r.code) {
            wrong.push(format!(
                "exit code {:?}, expected {}",
                o.status.code(),
                r.code
            ));
        }
        if stderr.contains("panicked") {
            wrong.push("it panicked".into());
        }
        let named = stderr
            .lines()
            .any(|l| r.words.iter().all(|w| l.contains(w.as_str())));
        if !named {
            wrong.push(format!("no line of stderr holds all of {:?}", r.words));
        }
        for (p, b) in r.protect.iter().zip(&before) {
            if snapshot(&dir.join(p)) != *b {
                wrong.push(format!("the user's {p} changed"));
            }
        }
        for p in &r.absent {
            if dir.join(p).exists() {
                wrong.push(format!("{p} was left behind"));
            }
        }
        if !wrong.is_empty() {
            failures.push(format!(
                "{}: `sortie {}`: {}\n  stderr: {}",
                r.what,
                r.args.join(" "),
                wrong.join("; "),
                stderr.trim().replace('\n', "\n          ")
            ));
        }
    }
    assert!(
        failures.is_empty(),
        "{} of {} hostile rows failed:\n{}",
        failures.len(),
        rows.len(),
        failures.join("\n")
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The rule the table relies on, seen from the other side: a plan folder sortie made is
/// rewritten, and `--force` writes the plan's files into a folder of the user's while leaving
/// the user's other files as they were.
#[test]
fn own_folders_are_rewritten_and_force_writes_only_the_plan_files() {
    let bin = sortie();
    let dir = plan_common::temp_dir("hostile-force");
    std::fs::copy(
        sortie_tests::data_path("maps/leeds-campus.geojson"),
        dir.join("leeds.geojson"),
    )
    .expect("copy map");
    let config = config_for("leeds-campus.geojson", &dir);
    let config = config.to_str().expect("UTF-8 path");
    std::fs::create_dir_all(dir.join("mine")).expect("mkdir");
    std::fs::write(dir.join("mine/notes.txt"), "the user's notes\n").expect("write");
    let notes = snapshot(&dir.join("mine/notes.txt"));
    let plan = |out: &str, force: bool| {
        let mut args = vec![
            "plan",
            "--map",
            "leeds.geojson",
            "--vehicles",
            "2",
            "--profile",
            "multirotor",
            "--config",
            config,
            "--out",
            out,
        ];
        if force {
            args.push("--force");
        }
        run_sortie(&bin, &dir, &args)
    };
    for _ in 0..2 {
        let o = plan("fresh", false);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    }
    assert!(dir.join("fresh/.sortie-plan").is_file());
    assert!(dir.join("fresh/vehicle-2.sortie").is_file());
    let o = plan("mine", true);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(dir.join("mine/vehicle-2.sortie").is_file());
    assert_eq!(snapshot(&dir.join("mine/notes.txt")), notes);
    assert!(
        !dir.join("mine/.sortie-plan").exists(),
        "a forced folder stays the user's (no marker)"
    );
    let _ = std::fs::remove_dir_all(&dir);
}
