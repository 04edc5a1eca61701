//! Plain-text tables of run metrics and blob summaries (what `sortie simulate` and
//! `sortie inspect` print without `--json`).

use std::fmt::Write as _;

use crate::metrics::FleetMetrics;
use crate::summary::{MissionSummary, RouteSummary};

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or_else(|| "-".to_string(), |x| format!("{x:.digits$}"))
}

/// One row per vehicle, then the fleet line. `names` label the rows (file names), in input order;
/// `has_obstacles` says whether clearances mean anything (without obstacles they are shown as -).
pub fn metrics_table(m: &FleetMetrics, names: &[String], has_obstacles: bool) -> String {
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{:<24} {:>3} {:>9} {:>15} {:>8} {:>8} {:>8} {:>8} {:>9} {:>7} {:<30}",
        "mission",
        "id",
        "state",
        "flight s (plan)",
        "xtrack m",
        "track m",
        "clear m",
        "sep m",
        "max|dt| s",
        "wps",
        "alarms / transitions"
    );
    for (i, v) in m.vehicles.iter().enumerate() {
        let name = names.get(i).map_or("?", String::as_str);
        let chars: Vec<char> = name.chars().collect();
        let name: String = chars[chars.len().saturating_sub(24)..].iter().collect();
        let clear = if has_obstacles {
            let c = format!("{:.2}", v.min_clearance);
            if v.touched_obstacle {
                format!("{c}!")
            } else {
                c
            }
        } else {
            "-".to_string()
        };
        let mut alarms = Vec::new();
        if v.alarms.margin_steps > 0 {
            alarms.push(format!(
                "margin {} ({} steps)",
                v.alarms.margin_max, v.alarms.margin_steps
            ));
        }
        if v.alarms.conflict_steps > 0 {
            alarms.push(format!("conflict ({})", v.alarms.conflict_steps));
        }
        if v.alarms.lost_link_steps > 0 {
            alarms.push(format!("lost link ({})", v.alarms.lost_link_steps));
        }
        if v.alarms.command_failed_steps > 0 {
            alarms.push(format!(
                "command failed ({})",
                v.alarms.command_failed_steps
            ));
        }
        if v.alarms.blob_rejected_steps > 0 {
            alarms.push("blob rejected".to_string());
        }
        if v.alarms.fix_rejected_steps > 0 {
            alarms.push(format!("fixes rejected ({})", v.alarms.fix_rejected_steps));
        }
        if v.alarms.launch_held_steps > 0 {
            alarms.push(format!(
                "launch held ({} steps)",
                v.alarms.launch_held_steps
            ));
        }
        if v.alarms.clock_refused_steps > 0 {
            alarms.push(format!("clock refused ({})", v.alarms.clock_refused_steps));
        }
        if v.alarms.neighbour_rejected_steps > 0 {
            alarms.push(format!(
                "neighbour reports ignored ({} steps)",
                v.alarms.neighbour_rejected_steps
            ));
        }
        let trans: Vec<String> = v
            .transitions
            .iter()
            .map(|t| format!("{}@{:.1}", t.to, t.t))
            .collect();
        let _ = writeln!(
            s,
            "{:<24} {:>3} {:>9} {:>15} {:>8.2} {:>8.2} {:>8} {:>8} {:>9} {:>7} {}",
            name,
            v.vehicle_id,
            v.final_state,
            format!("{:.1} ({:.1})", v.flight_time, v.planned_flight_time),
            v.max_cross_track,
            v.max_tracking_error,
            clear,
            opt(v.min_separation, 2),
            opt(v.max_abs_arrival_error, 2),
            format!("{}/{}", v.waypoints_reached, v.arrival_errors.len()),
            if alarms.is_empty() {
                trans.join(" ")
            } else {
                format!("{}; {}", alarms.join(", "), trans.join(" "))
            }
        );
    }
    let _ = writeln!(
        s,
        "fleet: {} vehicles, {:.1} s simulated, {} vehicle-steps, seed {}; min separation {}{}",
        m.vehicles.len(),
        m.duration,
        m.vehicle_steps,
        m.seed,
        opt(m.min_separation, 2),
        match (m.min_separation_pair, m.min_separation_t) {
            (Some((a, b)), Some(t)) => format!(" m (vehicles {a} and {b} at {t:.1} s)"),
            _ => String::new(),
        }
    );
    s
}

fn route_lines(s: &mut String, indent: &str, r: &RouteSummary) {
    let _ = writeln!(
        s,
        "{indent}{} waypoints, {:.1} m, {:.1} s{}",
        r.waypoints,
        r.length_m,
        r.duration_s,
        if r.closed { ", closed" } else { "" }
    );
    if let Some((lo, hi)) = r.speed_range {
        let _ = writeln!(s, "{indent}speed {lo:.2}–{hi:.2} m/s");
    }
    if let Some((lo, hi)) = r.altitude_range {
        let _ = writeln!(s, "{indent}altitude {lo:.1}–{hi:.1} m");
    }
    if let Some(h) = r.min_half_width {
        let _ = writeln!(s, "{indent}narrowest corridor half-width {h:.2} m");
    }
    for (label, w) in [("first", r.first), ("last", r.last)] {
        if let Some(w) = w {
            let _ = writeln!(
                s,
                "{indent}{label}: ({:.2}, {:.2}, {:.2}) at t = {:.2} s, {:.2} m/s, half-width {:.2} m",
                w.pos[0], w.pos[1], w.pos[2], w.t, w.speed, w.half_width
            );
        }
    }
}

/// What a blob holds, as indented text.
pub fn summary_text(m: &MissionSummary) -> String {
    let mut s = String::new();
    let p = &m.profile;
    let _ = writeln!(
        s,
        "blob: {} bytes, format version {}",
        m.blob_bytes, m.format_version
    );
    let _ = writeln!(s, "vehicle {} of a fleet of {}", m.vehicle_id, m.fleet_size);
    let _ = writeln!(
        s,
        "origin: {:.7}° N, {:.7}° E, {:.1} m",
        m.origin_lat_deg, m.origin_lon_deg, m.origin_alt_m
    );
    let _ = writeln!(
        s,
        "profile: {} v {:.1}–{:.1} m/s, amax {:.1} m/s², τx {:.3} s, τv {:.3} s, T {:.3} s, damping {:.3}, altitude {:.0}–{:.0} m (nominal {:.0})",
        if p.hover { "hover," } else { "fixed-wing," },
        p.vmin,
        p.vmax,
        p.amax,
        p.tau_x,
        p.tau_v,
        p.period,
        p.damping,
        p.alt_min,
        p.alt_max,
        p.alt_nominal
    );
    let [e_map, e_pos, e_wind, et1] = m.budget;
    let _ = writeln!(
        s,
        "budget: e_map {e_map:.2} + e_pos {e_pos:.2} + e_wind {e_wind:.2} = et1 {et1:.2} m"
    );
    let _ = writeln!(s, "route ({}):", m.launch);
    route_lines(&mut s, "  ", &m.route);
    let layers: Vec<String> = m.layers.iter().map(|l| format!("{l:.1}")).collect();
    let _ = writeln!(
        s,
        "layers: [{}] m, nominal #{}, fallback #{}",
        layers.join(", "),
        m.nominal_layer,
        m.fallback_layer
    );
    let _ = writeln!(
        s,
        "roadmap: {} nodes, {} edges, base node {}{}",
        m.roadmap_nodes,
        m.roadmap_edges,
        m.base_node,
        m.min_edge_clearance.map_or(String::new(), |c| format!(
            ", narrowest edge clearance {c:.2} m"
        ))
    );
    if m.neighbours.is_empty() {
        let _ = writeln!(s, "neighbours: none");
    }
    for n in &m.neighbours {
        let _ = writeln!(
            s,
            "neighbour {}: {} points{}",
            n.vehicle,
            n.points,
            n.span_s
                .map_or(String::new(), |(a, b)| format!(", {a:.1}–{b:.1} s"))
        );
    }
    let f = &m.failsafe;
    let _ = writeln!(
        s,
        "failsafe: caution {:.2}, warning {:.2} of the corridor; breach → {:?}; lost link {:.1} s → {:?}; separation {:.1} m, horizon {:.1} s",
        f.caution,
        f.warning,
        f.on_breach,
        f.lost_link_timeout,
        f.on_lost_link,
        f.separation,
        f.horizon
    );
    if m.contingencies.is_empty() {
        let _ = writeln!(s, "contingencies: none");
    }
    for c in &m.contingencies {
        let _ = writeln!(s, "contingency for the loss of vehicle {}:", c.lost);
        match &c.route {
            Ok(r) => route_lines(&mut s, "  ", r),
            Err(e) => {
                let _ = writeln!(s, "  unreadable: {e}");
            }
        }
    }
    s
}
