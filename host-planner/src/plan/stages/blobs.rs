//! The mission blobs: one `vehicle-<k>.sortie` per vehicle with its route, the fleet's
//! schedules, its contingency routes, the roadmap and the failsafe settings; and each one's
//! figures for the report.

use super::Setup;
use crate::mission::{self, BlobError, FleetContext};
use crate::plan::fleet::{ContingencyPlan, FleetPlan};
use crate::plan::inputs::Inputs;
use crate::plan::report::{VehicleReport, r3};
use crate::roadmap::{NodeId, RoadmapBuild};
use crate::schedule::Schedule;

/// Every vehicle's blob and figures.
#[derive(Debug, Clone)]
pub struct BlobSet {
    /// `vehicle-<k>.sortie` bytes, k = index + 1.
    pub blobs: Vec<Vec<u8>>,
    /// Their figures, in the same order.
    pub per_vehicle: Vec<VehicleReport>,
    /// The onboard separation minimum written in the blobs, m.
    pub onboard_separation_m: f64,
}

/// Encodes every vehicle's blob (each checked by decoding it back in [`mission::build_blob`]).
pub fn blobs(
    inputs: &Inputs,
    setup: &Setup,
    build: &RoadmapBuild,
    base: NodeId,
    fleet: &FleetPlan,
    layers: &[f64],
    conts: &[ContingencyPlan],
) -> Result<BlobSet, BlobError> {
    let (params, budget, frame) = (&inputs.params, &setup.budget, inputs.map.frame);
    let onboard_separation_m = params.onboard_separation_m.unwrap_or(2.0 * budget.e_pos_m);
    let blob_layers = blob_layers(layers);
    let ctx = FleetContext {
        origin: sortie_core::mission::GeoOrigin {
            lat_e7: (frame.origin_lat() * 1e7).round() as i32,
            lon_e7: (frame.origin_lon() * 1e7).round() as i32,
            alt_m: 0.0,
        },
        profile: mission::core_profile(&inputs.profile),
        budget: sortie_core::mission::ErrorBudget {
            e_map: budget.e_map_m as f32,
            e_pos: budget.e_pos_m as f32,
            e_wind: budget.e_wind_m as f32,
            et1: budget.et1() as f32,
        },
        layers: &blob_layers,
        roadmap: &build.roadmap,
        base,
        // The plan separates the vehicles in time, space and layer; the onboard predictor is
        // the last line against unplanned deviations, so it looks only 1 s ahead (a longer
        // horizon sends vehicles to their fallback layer on planned, separated crossings).
        failsafe: sortie_core::mission::FailsafeConfig {
            separation: onboard_separation_m as f32,
            horizon: params.onboard_horizon_s as f32,
            ..Default::default()
        },
    };
    let m = fleet.schedules.len();
    let mut out = BlobSet {
        blobs: Vec::with_capacity(m),
        per_vehicle: Vec::with_capacity(m),
        onboard_separation_m,
    };
    for k in 0..m {
        let mine: Vec<(usize, &Schedule)> = conts
            .iter()
            .filter(|c| c.lost != k)
            .filter_map(|c| {
                let i = c.fleet.vehicles.iter().position(|&v| v == k)?;
                Some((c.lost, &c.fleet.schedules[i]))
            })
            .collect();
        let b = mission::build_blob(&ctx, &fleet.schedules, k, &mine)?;
        let s = &fleet.schedules[k];
        out.per_vehicle.push(VehicleReport {
            vehicle: k + 1,
            blob: format!("vehicle-{}.sortie", k + 1),
            blob_bytes: b.bytes.len(),
            blob_crc32: crate::plan::fly::blob_crc32(&b.bytes).unwrap_or_default(),
            targets: s.visits.len(),
            tour_time_s: r3(s.tour_time_s),
            launch_t_s: r3(s.launch_t),
            length_m: r3(s.length_m),
            energy_j: r3(s.energy_j),
            altitude_m: s.altitude_m,
            reversed: s.reversed,
            waypoints: s.waypoints.len(),
            onboard_nodes: b.roadmap_nodes,
            onboard_edges: b.roadmap_edges,
            onboard_roadmap_partial: b.roadmap_partial,
            contingencies: b.contingencies,
            min_half_width_m: r3(s
                .waypoints
                .iter()
                .map(|w| w.half_width)
                .fold(f64::INFINITY, f64::min)),
        });
        out.blobs.push(b.bytes);
    }
    Ok(out)
}

/// The planned layers, then (as far as the blob holds them) the midpoints between consecutive
/// planned layers. Onboard, a vehicle that predicts a conflict climbs or descends to its
/// fallback layer; the midpoints, used by no plan, keep it from evading into a layer other
/// vehicles fly.
fn blob_layers(layers: &[f64]) -> Vec<f64> {
    let mut out = layers.to_vec();
    let mut sorted = layers.to_vec();
    sorted.sort_by(f64::total_cmp);
    for w in sorted.windows(2) {
        if out.len() < sortie_core::config::MAX_LAYERS {
            out.push(0.5 * (w[0] + w[1]));
        }
    }
    out
}
