//! Timed schedules and their deconfliction, then the loss-of-one-vehicle contingencies.

use super::{Setup, Times};
use crate::deconflict::{self, Separation};
use crate::plan::fleet::{self, ContingencyPlan, FleetError, FleetPlan, FleetSetup};
use crate::plan::inputs::Inputs;
use crate::roadmap::{NodeId, RoadmapBuild};
use crate::schedule::Schedule;
use crate::timing::profile::EnduranceExceeded;
use crate::timing::wind::Wind;
use crate::traffic::{self, TrafficError};

/// The fleet's schedules and the rules they were made under.
#[derive(Debug)]
pub struct Scheduled<'a> {
    /// What the fleet stage was given (also used by the contingencies and the final check).
    pub setup: FleetSetup<'a>,
    /// Schedules and deconfliction.
    pub fleet: FleetPlan,
}

/// Why the schedules could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ScheduleError {
    /// The known traffic cannot be placed in the map's frame.
    #[error("known traffic")]
    Traffic(#[from] TrafficError),
    /// Timing or deconfliction failed.
    #[error("schedules")]
    Fleet(#[source] FleetError),
    /// A tour is longer than the vehicle's endurance.
    #[error("endurance: vehicle {vehicle}")]
    Endurance {
        /// The vehicle, 1-based.
        vehicle: usize,
        /// By how much.
        #[source]
        source: EnduranceExceeded,
    },
    /// The contingencies could not be made.
    #[error("contingencies")]
    Contingencies(#[source] FleetError),
}

/// Times every tour, deconflicts the fleet and checks each schedule against the endurance.
pub fn schedules<'a>(
    inputs: &'a Inputs,
    setup: &Setup,
    build: &'a RoadmapBuild,
    base: NodeId,
    times: &Times,
    tours: &[Vec<NodeId>],
    notes: &mut Vec<String>,
) -> Result<Scheduled<'a>, ScheduleError> {
    let fleet_setup = fleet_setup(inputs, setup, build, base)?;
    let vehicles: Vec<usize> = (0..tours.len()).collect();
    let fleet = fleet::schedule_fleet(&fleet_setup, &times.router(), &vehicles, tours)
        .map_err(ScheduleError::Fleet)?;
    let tight: usize = fleet.schedules.iter().map(|s| s.tight_uturns).sum();
    if tight > 0 {
        notes.push(format!(
            "{tight} U-turn(s) at nodes too tight for a turning loop (clearance below et2(0)); flown with the smallest loop, inside the buffer margin"
        ));
    }
    let profile = &inputs.profile;
    if !setup.wind.is_calm() && !profile.hover_capable() {
        let slow: usize = fleet
            .schedules
            .iter()
            .map(|s| below_vmin_airspeed(s, &setup.wind, profile.vmin))
            .sum();
        if slow > 0 {
            notes.push(format!(
                "wind: {slow} waypoint(s) flown at vmin over the ground with a tailwind need an \
                 airspeed below vmin {} m/s (turn speeds are ground speeds); the vehicle will \
                 fly them faster than planned",
                profile.vmin
            ));
        }
    }
    for s in &fleet.schedules {
        profile
            .endurance
            .check(s.tour_time_s, s.energy_j)
            .map_err(|source| ScheduleError::Endurance {
                vehicle: s.vehicle + 1,
                source,
            })?;
    }
    Ok(Scheduled {
        setup: fleet_setup,
        fleet,
    })
}

/// The separation, altitude layers, launch interval and traffic the fleet is scheduled with.
fn fleet_setup<'a>(
    inputs: &'a Inputs,
    setup: &Setup,
    build: &'a RoadmapBuild,
    base: NodeId,
) -> Result<FleetSetup<'a>, ScheduleError> {
    let (params, profile, budget) = (&inputs.params, &inputs.profile, &setup.budget);
    let separation = Separation {
        horizontal_m: params
            .separation_m
            .unwrap_or(2.0 * (budget.e_pos_m + budget.e_wind_m + profile.vmax * profile.tau_x)),
        vertical_m: params.vertical_separation_m,
    };
    let layers = deconflict::altitude_layers(
        profile.altitude_min,
        profile.altitude_max,
        profile.altitude_normal,
        params.vertical_separation_m,
    );
    let launch_interval_s = params.launch_interval_s.unwrap_or_else(|| {
        let v = profile.vmin.max(0.5 * profile.vmax);
        (2.0 * separation.horizontal_m / v).ceil() / 2.0
    });
    let frame = inputs.map.frame;
    let traffic = traffic::to_fixed_tracks(
        &inputs.traffic,
        |lon, lat| frame.to_enu(lon, lat),
        params.traffic_buffer_m,
        0.5 * separation.horizontal_m,
        separation.vertical_m,
    )?;
    Ok(FleetSetup {
        roadmap: &build.roadmap,
        base,
        profile,
        timing_profile: setup.timing_profile.clone(),
        wind: setup.wind,
        layers,
        separation,
        launch_interval_s,
        launch_slots: params.launch_slots,
        simplify_tolerance_m: params.simplify_tolerance_m,
        half_width_extra_m: budget.e_pos_m + budget.e_wind_m,
        traffic,
        uturn: fleet::uturn_loops(profile),
    })
}

/// The loss-of-one-vehicle contingencies that every survivor's route can hold onboard (the
/// others are dropped for the whole fleet, said in `notes`): on such a loss every survivor flies
/// on with its own deconflicted schedule, and the lost vehicle's targets stay unvisited. Storing
/// a contingency for only some survivors would mix plans never deconflicted against each other.
pub fn contingencies(
    inputs: &Inputs,
    scheduled: &Scheduled<'_>,
    times: &Times,
    tours: &[Vec<NodeId>],
    notes: &mut Vec<String>,
) -> Result<Vec<ContingencyPlan>, ScheduleError> {
    let params = &inputs.params;
    if !params.contingencies || tours.len() < 2 {
        return Ok(vec![]);
    }
    let conts = fleet::contingencies(
        &scheduled.setup,
        &times.router(),
        tours,
        params.improve_rounds,
    )
    .map_err(ScheduleError::Contingencies)?;
    Ok(fleet::drop_oversized_contingencies(
        conts,
        sortie_core::config::MAX_WAYPOINTS,
        notes,
    ))
}

/// Waypoints of `s` (outside the launch and landing ramps, where the ground speed is below
/// `vmin` by design) whose planned ground speed needs an airspeed below `vmin` in `wind`.
pub(crate) fn below_vmin_airspeed(s: &Schedule, wind: &Wind, vmin: f64) -> usize {
    s.waypoints
        .windows(2)
        .filter(|w| {
            let (dx, dy) = (w[1].pos[0] - w[0].pos[0], w[1].pos[1] - w[0].pos[1]);
            let l = dx.hypot(dy);
            l > 1e-6
                && w[0].speed >= vmin - 1e-9
                && wind.airspeed_for(w[0].speed, [dx / l, dy / l]) < vmin - 1e-6
        })
        .count()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tailwind_legs_at_vmin_over_the_ground_are_counted() {
        let wp = |x: f64, t: f64, speed: f64| crate::schedule::TimedWaypoint {
            pos: [x, 0.0, 30.0],
            t,
            speed,
            half_width: 10.0,
            node: None,
        };
        // Launch ramp (0 m/s), east at 5 m/s, back west at 5 m/s, landing.
        let s = Schedule {
            vehicle: 0,
            reversed: false,
            layer: 0,
            altitude_m: 30.0,
            launch_t: 0.0,
            visits: vec![],
            waypoints: vec![
                wp(0.0, 0.0, 0.0),
                wp(10.0, 4.0, 5.0),
                wp(60.0, 14.0, 5.0),
                wp(10.0, 24.0, 5.0),
                wp(0.0, 28.0, 0.0),
            ],
            tour_time_s: 28.0,
            length_m: 120.0,
            energy_j: 0.0,
            tight_uturns: 0,
        };
        let west_3 = Wind {
            speed: 3.0,
            from_deg: 270.0,
        };
        // Only the eastbound leg (tailwind: airspeed 2 m/s) is below vmin 5 m/s.
        assert_eq!(below_vmin_airspeed(&s, &west_3, 5.0), 1);
        assert_eq!(below_vmin_airspeed(&s, &Wind::CALM, 5.0), 0);
    }
}
