//! Bad input to the plan: clear errors naming the problem, and nothing written.

mod plan_common;

use plan_common::*;
use sortie_planner::plan::{self, PlanError, PlanInputs, output};

fn leeds(vehicles: usize) -> PlanInputs {
    let mut i = PlanInputs::new(
        sortie_tests::data_path("maps/leeds-campus.geojson"),
        vehicles,
    );
    i.profile = "multirotor".into();
    i
}

/// The refusal of a bad request, with its sources (as the command prints it).
fn input_error(i: &PlanInputs) -> String {
    match plan::plan(i) {
        Err(e @ PlanError::Conflicts { .. }) => panic!("expected an input error, got {e}"),
        Err(e) => e.chain(),
        Ok(_) => panic!("expected an input error, got a plan"),
    }
}

#[test]
fn zero_vehicles_is_refused() {
    let m = input_error(&leeds(0));
    assert!(m.contains("--vehicles 0"), "{m}");
}

#[test]
fn more_vehicles_than_targets_is_refused() {
    let dir = temp_dir("few-targets");
    let map =
        sortie_planner::map::load(&sortie_tests::data_path("maps/leeds-campus.geojson")).unwrap();
    let (lon, lat) = map.frame.to_lonlat([map.area[0] + 5.0, map.area[1] + 5.0]);
    let f = dir.join("t.txt");
    std::fs::write(&f, format!("{lon},{lat}\n")).unwrap();
    let mut i = leeds(4);
    i.targets = Some(f);
    let m = input_error(&i);
    assert!(m.contains("more than the 1 feasible target"), "{m}");
}

#[test]
fn a_base_inside_an_obstacle_is_refused_naming_it() {
    let map =
        sortie_planner::map::load(&sortie_tests::data_path("maps/leeds-campus.geojson")).unwrap();
    // A point inside an obstacle: for each footprint, the vertex average, or the midpoint of
    // a diagonal, checked with an independent even-odd test.
    let mut inside = None;
    'search: for o in &map.obstacles {
        let ring: Vec<[f64; 2]> = o.polygon.exterior().0.iter().map(|c| [c.x, c.y]).collect();
        let n = ring.len() as f64;
        let avg = [
            ring.iter().map(|p| p[0]).sum::<f64>() / n,
            ring.iter().map(|p| p[1]).sum::<f64>() / n,
        ];
        let mut cands = vec![avg];
        for k in 2..ring.len().saturating_sub(1) {
            cands.push([
                0.5 * (ring[0][0] + ring[k][0]),
                0.5 * (ring[0][1] + ring[k][1]),
            ]);
        }
        for c in cands {
            if plan_common::inside(&ring, c) {
                inside = Some(c);
                break 'search;
            }
        }
    }
    let inside = inside.expect("some obstacle has an inner point");
    let (lon, lat) = map.frame.to_lonlat(inside);
    let mut i = leeds(2);
    i.base = Some([lon, lat].into());
    let m = input_error(&i);
    assert!(
        m.contains("--base") && (m.contains("inside obstacle") || m.contains("within et1")),
        "{m}"
    );
}

#[test]
fn targets_outside_the_map_are_refused_with_their_index() {
    let dir = temp_dir("far-targets");
    let f = dir.join("t.txt");
    std::fs::write(&f, "# lon,lat\n-1.555,53.808\n10.0,10.0\n").unwrap();
    let mut i = leeds(1);
    i.targets = Some(f);
    let m = input_error(&i);
    assert!(
        m.contains("target 1") && m.contains("outside the mission area"),
        "{m}"
    );
}

#[test]
fn a_malformed_targets_file_names_the_line() {
    let dir = temp_dir("bad-targets");
    let f = dir.join("t.txt");
    std::fs::write(&f, "-1.555,53.808\nnot a point\n").unwrap();
    let mut i = leeds(1);
    i.targets = Some(f);
    let m = input_error(&i);
    assert!(m.contains("line 2"), "{m}");
}

#[test]
fn an_output_directory_with_other_files_is_refused_and_left_alone() {
    let dir = temp_dir("foreign-out");
    std::fs::write(dir.join("thesis.tex"), b"precious").unwrap();
    let e = output::OutputDir::claim(&dir, output::PLAN, false, &[]).unwrap_err();
    assert!(e.to_string().contains("thesis.tex"), "{e}");
    assert!(e.to_string().contains("refusing"), "{e}");
    assert_eq!(std::fs::read(dir.join("thesis.tex")).unwrap(), b"precious");
    assert!(
        !dir.join(".sortie-plan").exists(),
        "no marker in a refused folder"
    );
    // A folder sortie plan created (its marker) is rewritten, and stale blobs are removed.
    let p = plan::plan(&leeds(2)).unwrap();
    let out = temp_dir("own-out").join("plan");
    output::OutputDir::claim(&out, output::PLAN, false, &[])
        .unwrap()
        .write(&p.files("summary"))
        .unwrap();
    assert!(out.join(".sortie-plan").is_file());
    std::fs::write(out.join("vehicle-9.sortie"), b"old").unwrap();
    output::OutputDir::claim(&out, output::PLAN, false, &[])
        .unwrap()
        .write(&p.files("summary"))
        .unwrap();
    assert!(out.join("vehicle-2.sortie").exists() && !out.join("vehicle-9.sortie").exists());
}

#[test]
fn a_bad_plan_section_names_the_field() {
    let dir = temp_dir("bad-config");
    let f = dir.join("c.toml");
    std::fs::write(&f, "[plan]\nlaunch_interval = 3.0\n").unwrap();
    let mut i = leeds(2);
    i.config = Some(f);
    let m = input_error(&i);
    assert!(m.contains("launch_interval"), "{m}");
}
