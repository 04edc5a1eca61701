//! A real plan for the firmware in the loop: `sortie plan` over a map, the blob of vehicle 1,
//! and the true world to fly it in (the map's obstacles, read back from the plan's
//! `plan.geojson` and projected into the blob's local frame).

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use serde_json::Value;
use sortie_core::mission::GeoOrigin;
use sortie_planner::map::Frame;
use sortie_sim::{Obstacle, World, WorldOptions};

/// Runs `sortie plan --map MAP --vehicles N --seed S --out OUT` and returns vehicle 1's blob.
pub fn run_plan(map: &Path, vehicles: usize, seed: u64, out: &Path) -> Result<PathBuf> {
    crate::run(
        crate::cargo()
            .args([
                "run",
                "--quiet",
                "-p",
                "sortie-planner",
                "--bin",
                "sortie",
                "--",
            ])
            .arg("plan")
            .arg("--map")
            .arg(map)
            .arg("--vehicles")
            .arg(vehicles.to_string())
            .arg("--seed")
            .arg(seed.to_string())
            .arg("--out")
            .arg(out)
            // The folder is xtask's scratch space (an earlier sortie wrote it without a marker).
            .arg("--force"),
    )
    .with_context(|| format!("`sortie plan` over {}", map.display()))?;
    let blob = out.join("vehicle-1.sortie");
    if !blob.exists() {
        bail!("`sortie plan` wrote no {}", blob.display());
    }
    Ok(blob)
}

fn ring(v: &Value, frame: &Frame) -> Option<Vec<[f64; 2]>> {
    v.as_array()?
        .iter()
        .map(|p| {
            let lon = p.get(0)?.as_f64()?;
            let lat = p.get(1)?.as_f64()?;
            Some(frame.to_enu(lon, lat))
        })
        .collect()
}

/// The `obstacle` features of a `plan.geojson` (outer rings of their polygons) as the true
/// world, in the local frame of `origin`. The blob stores the origin to 1e-7° (≈ 1 cm), the only
/// difference from the planner's own frame.
pub fn world(plan_geojson: &Path, origin: &GeoOrigin) -> Result<World> {
    let text = std::fs::read_to_string(plan_geojson)
        .with_context(|| format!("reading {}", plan_geojson.display()))?;
    let doc: Value = serde_json::from_str(&text)
        .with_context(|| format!("{}: not JSON", plan_geojson.display()))?;
    // The planner's own ellipsoid → ENU conversion, at the blob's origin.
    let frame = Frame::new(
        f64::from(origin.lon_e7) * 1e-7,
        f64::from(origin.lat_e7) * 1e-7,
    );
    let mut obstacles = Vec::new();
    let features = doc
        .get("features")
        .and_then(Value::as_array)
        .with_context(|| format!("{}: no `features` array", plan_geojson.display()))?;
    for (i, f) in features.iter().enumerate() {
        if f.pointer("/properties/layer").and_then(Value::as_str) != Some("obstacle") {
            continue;
        }
        let g = f
            .get("geometry")
            .and_then(|g| Some((g.get("type")?.as_str()?, g.get("coordinates")?)));
        let polygons: Vec<&Value> = match g {
            Some(("Polygon", c)) => vec![c],
            Some(("MultiPolygon", c)) => {
                c.as_array().map(|a| a.iter().collect()).unwrap_or_default()
            }
            _ => bail!(
                "{}: obstacle feature {i} is not a polygon",
                plan_geojson.display()
            ),
        };
        for p in polygons {
            let outer = p.get(0).and_then(|r| ring(r, &frame)).with_context(|| {
                format!("{}: obstacle feature {i}: bad ring", plan_geojson.display())
            })?;
            if outer.len() >= 3 {
                obstacles.push(Obstacle::polygon(outer));
            }
        }
    }
    if obstacles.is_empty() {
        bail!("{}: no obstacle features", plan_geojson.display());
    }
    World::new(obstacles, WorldOptions::default())
        .map_err(|e| anyhow::anyhow!("{}: {e}", plan_geojson.display()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn enu_of_the_origin_is_zero_and_scales_are_right() {
        let (lon0, lat0) = (-1.55, 53.81);
        let frame = Frame::new(lon0, lat0);
        assert_eq!(frame.to_enu(lon0, lat0), [0.0, 0.0]);
        // 0.001° of latitude ≈ 111.3 m at 53.8° N; 0.001° of longitude ≈ 65.9 m.
        let [e, n] = frame.to_enu(lon0 + 0.001, lat0 + 0.001);
        assert!((n - 111.3).abs() < 0.5, "{n}");
        assert!((e - 65.9).abs() < 0.5, "{e}");
    }
}
