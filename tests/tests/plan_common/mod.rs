//! Shared helpers of the `plan_*` end-to-end tests.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

use sortie_planner::deconflict;
use sortie_planner::plan::{self, Plan, PlanInputs};
use sortie_planner::schedule::Schedule;

/// The `sortie` binary next to this test's target directory, built if needed (a no-op when fresh).
pub fn sortie() -> PathBuf {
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

/// Every feasible target visited exactly once, no unresolved conflict (re-checked on the timed
/// tracks), every blob decodes and carries its route.
pub fn check_plan_valid(p: &Plan, what: &str) {
    let mut visits: Vec<u32> = p.schedules.iter().flat_map(|s| s.visits.clone()).collect();
    assert_eq!(visits.len(), p.report.targets_feasible, "{what}: visits");
    visits.sort_unstable();
    visits.dedup();
    assert_eq!(
        visits.len(),
        p.report.targets_feasible,
        "{what}: a target visited twice"
    );
    assert!(
        p.report.unresolved_conflicts.is_empty(),
        "{what}: unresolved conflicts"
    );
    let tracks: Vec<_> = p.schedules.iter().map(Schedule::track).collect();
    assert!(
        deconflict::all_conflicts(&tracks, &[], p.report.separation).is_empty(),
        "{what}: the final tracks conflict"
    );
    for (k, b) in p.blobs.iter().enumerate() {
        let m = sortie_core::mission::decode(b)
            .unwrap_or_else(|e| panic!("{what}: blob {k} does not decode: {e:?}"));
        assert_eq!(m.route.len(), p.schedules[k].waypoints.len(), "{what}");
    }
}

/// A temporary directory unique to this process and `tag`.
pub fn temp_dir(tag: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("sortie-e2e-{}-{tag}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// The error budget a test plans with, written out in full into its configuration so that the
/// test knows every term without asking the planner (the paper's values, Section 2.1, except
/// `n_ph` on the narrow-street maps).
#[derive(Debug, Clone, Copy)]
pub struct TestBudget {
    /// GPS error of the map's geo-referencing, m.
    pub e_gps_ref_m: f64,
    /// Multiplier on it, `Nph`.
    pub n_ph: f64,
    /// Vehicle GPS CEP, m.
    pub e_gps_m: f64,
    /// Multiplier on it, `Npo`.
    pub n_po: f64,
    /// Gust acceleration `a_w`, m/s².
    pub wind_accel_mps2: f64,
    /// Distance the gust acts over uncorrected `d`, m.
    pub wind_distance_m: f64,
    /// Speed of the gust exposure time `d / vmax`, m/s.
    pub vmax_mps: f64,
    /// Safety factor on the gust drift `S_w`.
    pub wind_safety: f64,
}

impl TestBudget {
    /// `e_map = e_gps_ref · Nph`, m.
    pub fn e_map(&self) -> f64 {
        self.e_gps_ref_m * self.n_ph
    }

    /// The obstacle buffer `et1 = e_map + e_pos + e_wind` with `e_pos = e_gps · Npo` and
    /// `e_wind = S_w · ½ a_w (d / vmax)²` (docs/method.md, "Error budget"), computed here and
    /// not read from the plan.
    pub fn et1(&self) -> f64 {
        let t = self.wind_distance_m / self.vmax_mps;
        let e_pos = self.e_gps_m * self.n_po;
        let e_wind = self.wind_safety * 0.5 * self.wind_accel_mps2 * t * t;
        self.e_map() + e_pos + e_wind
    }

    /// The `[budget]` section of the configuration.
    fn toml(&self) -> String {
        format!(
            "[budget]\ne_gps_ref_m = {:?}\nn_ph = {:?}\ne_gps_m = {:?}\nn_po = {:?}\n\
             wind_accel_mps2 = {:?}\nwind_distance_m = {:?}\nvmax_mps = {:?}\nwind_safety = {:?}\n",
            self.e_gps_ref_m,
            self.n_ph,
            self.e_gps_m,
            self.n_po,
            self.wind_accel_mps2,
            self.wind_distance_m,
            self.vmax_mps,
            self.wind_safety
        )
    }
}

/// The budget a map is planned with. Prague Bubeneč and Kirchberg have streets narrower than
/// twice the paper's 13.75 m buffer, which closes them; they are planned with a better
/// geo-referenced map (`Nph` = 1 instead of 3: e_map = 2 m, et1 = 9.75 m). The position error
/// stays the paper's (CEP 2 m × 2), which is what the simulation flies with.
pub fn budget_for(map: &str) -> TestBudget {
    let narrow = map.starts_with("prague") || map.starts_with("kirchberg");
    TestBudget {
        e_gps_ref_m: 2.0,
        n_ph: if narrow { 1.0 } else { 3.0 },
        e_gps_m: 2.0,
        n_po: 2.0,
        wind_accel_mps2: 0.1,
        wind_distance_m: 50.0,
        vmax_mps: 10.0,
        wind_safety: 3.0,
    }
}

/// The configuration used for a map: its [`budget_for`], and a small solver budget so the
/// tests stay fast.
pub fn config_for(map: &str, dir: &std::path::Path) -> PathBuf {
    let mut text = String::from(
        "[plan]\nsolver_iterations = 6\nimprove_rounds = 100\nregion_tsp_generations = 20\nnea_max_exchanges = 10\n",
    );
    text.push_str(&budget_for(map).toml());
    let p = dir.join(format!("{map}.toml"));
    std::fs::write(&p, text).unwrap();
    p
}

/// A grid of about `n` target points over the map's roadmap area, as a `lon,lat` file (used
/// on Karhula, whose 1,700-node roadmap would overflow the onboard waypoint capacity with four
/// vehicles visiting every node).
pub fn grid_targets(map: &str, dir: &std::path::Path, n: usize) -> PathBuf {
    let mut inputs = PlanInputs::new(sortie_tests::data_path(&format!("maps/{map}")), 1);
    inputs.profile = "multirotor".into();
    let probe = sortie_planner::map::load(&inputs.map).unwrap();
    let a = probe.area;
    let k = (n as f64).sqrt().ceil() as usize;
    let mut lines = String::new();
    for i in 0..k {
        for j in 0..k {
            let x = a[0] + (a[2] - a[0]) * (i as f64 + 0.5) / k as f64;
            let y = a[1] + (a[3] - a[1]) * (j as f64 + 0.5) / k as f64;
            let (lon, lat) = probe.frame.to_lonlat([x, y]);
            lines.push_str(&format!("{lon:.8},{lat:.8}\n"));
        }
    }
    let p = dir.join(format!("{map}-targets.txt"));
    std::fs::write(&p, lines).unwrap();
    p
}

/// Plans `vehicles` multirotors over `map` with the test configuration.
pub fn plan_map(map: &str, vehicles: usize, profile: &str, seed: u64) -> Plan {
    let dir = temp_dir(&format!("cfg-{map}-{vehicles}-{profile}"));
    let mut inputs = PlanInputs::new(sortie_tests::data_path(&format!("maps/{map}")), vehicles);
    inputs.profile = profile.into();
    inputs.config = Some(config_for(map, &dir));
    inputs.seed = seed;
    if map.starts_with("karhula") {
        inputs.targets = Some(grid_targets(map, &dir, 49));
    }
    plan::plan(&inputs).unwrap_or_else(|e| panic!("planning {map}: {e}"))
}

/// Distance from point `p` to segment `a`–`b`.
pub fn point_segment(p: [f64; 2], a: [f64; 2], b: [f64; 2]) -> f64 {
    let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
    let l2 = dx * dx + dy * dy;
    let s = if l2 > 0.0 {
        (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / l2).clamp(0.0, 1.0)
    } else {
        0.0
    };
    (p[0] - a[0] - s * dx).hypot(p[1] - a[1] - s * dy)
}

fn orient(a: [f64; 2], b: [f64; 2], c: [f64; 2]) -> f64 {
    (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
}

/// Distance between segments (0 when they cross).
pub fn segment_segment(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    let (d1, d2) = (orient(a, b, c), orient(a, b, d));
    let (d3, d4) = (orient(c, d, a), orient(c, d, b));
    if d1 * d2 < 0.0 && d3 * d4 < 0.0 {
        return 0.0;
    }
    point_segment(a, c, d)
        .min(point_segment(b, c, d))
        .min(point_segment(c, a, b))
        .min(point_segment(d, a, b))
}

/// Whether `p` is inside the ring (even-odd).
pub fn inside(ring: &[[f64; 2]], p: [f64; 2]) -> bool {
    let mut c = false;
    let n = ring.len();
    for i in 0..n {
        let (a, b) = (ring[i], ring[(i + 1) % n]);
        if (a[1] > p[1]) != (b[1] > p[1]) {
            let x = a[0] + (p[1] - a[1]) / (b[1] - a[1]) * (b[0] - a[0]);
            if p[0] < x {
                c = !c;
            }
        }
    }
    c
}

/// Smallest distance from a polyline to any obstacle ring (0 if inside one), independent of
/// the planner's own geometry code.
pub fn min_distance_to_obstacles(line: &[[f64; 2]], obstacles: &[Vec<[f64; 2]>]) -> f64 {
    let mut best = f64::INFINITY;
    for ring in obstacles {
        if ring.len() < 3 {
            continue;
        }
        // Bounding-box pruning.
        let (mut x0, mut y0, mut x1, mut y1) = (f64::MAX, f64::MAX, f64::MIN, f64::MIN);
        for p in ring {
            x0 = x0.min(p[0]);
            y0 = y0.min(p[1]);
            x1 = x1.max(p[0]);
            y1 = y1.max(p[1]);
        }
        for w in line.windows(2) {
            let (a, b) = (w[0], w[1]);
            let gap_x = (x0 - a[0].max(b[0])).max(a[0].min(b[0]) - x1).max(0.0);
            let gap_y = (y0 - a[1].max(b[1])).max(a[1].min(b[1]) - y1).max(0.0);
            if gap_x.hypot(gap_y) >= best {
                continue;
            }
            if inside(ring, a) {
                return 0.0;
            }
            for k in 0..ring.len() {
                let (c, d) = (ring[k], ring[(k + 1) % ring.len()]);
                best = best.min(segment_segment(a, b, c, d));
            }
        }
    }
    best
}

/// Number of simulated runs per map: `SORTIE_E2E_RUNS`, else 100.
pub fn runs() -> u64 {
    std::env::var("SORTIE_E2E_RUNS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(100)
}
