//! The report of a verification campaign ([`crate::plan::verify`]): a summary a reviewer can
//! read without running anything (`report.md`), the same numbers as JSON (`report.json`), every
//! flight as CSV (`flights.csv`) and SVG histograms of the clearance to the true obstacles, of
//! the separation and of the margin monitor's lead times.
//!
//! Everything here is a function of the flight records and the campaign's settings, so the
//! same campaign gives the same files byte for byte; wall-clock times are passed in separately
//! and appear in `report.md` only.

use std::fmt::Write as _;

use serde::Serialize;

use crate::plan::verify::{Campaign, FlightRecord};

/// Nearest-rank quantiles of a sample.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Quantiles {
    /// Sample size.
    pub n: usize,
    /// Smallest.
    pub min: f64,
    /// 0.1 % quantile.
    pub p0_1: f64,
    /// 1 % quantile.
    pub p1: f64,
    /// Median.
    pub p50: f64,
    /// 99 % quantile.
    pub p99: f64,
    /// Largest.
    pub max: f64,
}

impl Quantiles {
    /// Quantiles of the finite values; `None` when there are none.
    pub fn of(values: impl IntoIterator<Item = f64>) -> Option<Self> {
        let mut v: Vec<f64> = values.into_iter().filter(|x| x.is_finite()).collect();
        if v.is_empty() {
            return None;
        }
        v.sort_by(f64::total_cmp);
        let n = v.len();
        let q = |p: f64| v[((p * n as f64).ceil() as usize).clamp(1, n) - 1];
        Some(Self {
            n,
            min: v[0],
            p0_1: q(0.001),
            p1: q(0.01),
            p50: q(0.5),
            p99: q(0.99),
            max: v[n - 1],
        })
    }
}

/// One of the worst flights, with the command that replays it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WorstFlight {
    /// Flight index.
    pub index: u64,
    /// Its seed.
    pub seed: u64,
    /// Smallest true clearance, m.
    pub min_clearance: f64,
    /// Which vehicle (1-based), and when.
    pub vehicle: u8,
    /// When, s.
    pub t: Option<f64>,
    /// Smallest separation, m.
    pub min_separation: Option<f64>,
    /// Lost vehicle and lost-link vehicle (1-based).
    pub lost_vehicle: Option<u8>,
    /// The vehicle whose link was lost.
    pub lost_link_vehicle: Option<u8>,
    /// `sortie simulate … --run … --trace …`.
    pub replay: String,
}

/// How much of each error source's budget the flights used.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BudgetUse {
    /// Map error: every obstacle is moved by exactly `S · e_map`, so this is `S`.
    pub map: f64,
    /// Largest horizontal GPS error per flight over `e_pos`.
    pub gps: Option<Quantiles>,
    /// Largest corridor usage of the cores' margin monitors per flight: the estimated
    /// cross-track over the leg's tracking allowance `w − e_pos` (wind, gusts, turbulence,
    /// turns; ≥ 1 is a breach).
    pub tracking: Option<Quantiles>,
}

/// The margin monitor's alarms.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Alarms {
    /// Flights in which some vehicle's margin level rose above normal.
    pub flights_alarmed: usize,
    /// Flights whose closest approach happened while an alarm was up.
    pub closest_with_alarm: usize,
    /// Lead time from the onset of that alarm to the closest approach, s.
    pub closest_lead_s: Option<Quantiles>,
    /// Flights with a contact.
    pub contacts: usize,
    /// Of those, the ones whose monitor was alarming at the first contact.
    pub contacts_alarmed: usize,
    /// Lead time from the onset of that alarm to the contact, s.
    pub contact_lead_s: Option<Quantiles>,
}

/// A campaign's results.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// The plan folder as given.
    pub plan: String,
    /// `S`.
    pub scale: f64,
    /// Base seed.
    pub seed: u64,
    /// Flights asked for.
    pub flights_requested: u64,
    /// Flights flown (fewer when interrupted).
    pub flights: u64,
    /// Whether the campaign was interrupted.
    pub partial: bool,
    /// Vehicles per flight.
    pub vehicles: usize,
    /// Vehicle-flights (flights × vehicles).
    pub vehicle_flights: u64,
    /// Obstacles of the map.
    pub obstacles: usize,
    /// The model (scale, budget values, switches).
    pub model: sortie_sim::ErrorModel,
    /// The run settings flights start from (GPS, wind, gust, turbulence).
    pub config: sortie_sim::SimConfig,
    /// Flights in which a vehicle touched a true obstacle.
    pub contact_flights: usize,
    /// Vehicle-flights that touched a true obstacle.
    pub contact_vehicle_flights: usize,
    /// Contact flights whose first contact came of a lost link (link lost, or back but the
    /// vehicle not yet at a normal margin).
    pub contact_flights_dead_reckoning: usize,
    /// Smallest true clearance per vehicle-flight, m.
    pub clearance: Option<Quantiles>,
    /// Smallest separation per flight, m.
    pub separation: Option<Quantiles>,
    /// The onboard separation minimum, m.
    pub separation_minimum_m: f64,
    /// Flights below it.
    pub separation_loss_flights: usize,
    /// Of those, the ones whose closest approach came after the others were told of the lost
    /// vehicle (flying contingencies).
    pub separation_loss_after_contingency: usize,
    /// Flights in which a vehicle that was not lost did not finish.
    pub incomplete_flights: usize,
    /// Budget used per source.
    pub budget_used: BudgetUse,
    /// The margin monitor.
    pub alarms: Alarms,
    /// The ten flights with the smallest true clearance.
    pub worst: Vec<WorstFlight>,
    /// One line.
    pub verdict: String,
}

/// Summarises `records` of `campaign` over the plan folder `plan` (as the user named it);
/// `extra_flags` (e.g. ` --wind 4,270`) are what the replay commands need beyond the model's.
pub fn summarize(
    campaign: &Campaign,
    plan: &str,
    records: &[FlightRecord],
    extra_flags: &str,
) -> Summary {
    let o = campaign.options();
    let vehicles = campaign.fleet().len();
    let flights = records.len() as u64;
    let contact_flights = records.iter().filter(|r| r.contact_t.is_some()).count();
    let contact_vehicle_flights = records
        .iter()
        .flat_map(|r| &r.vehicle_clearances)
        .filter(|c| **c < 0.0)
        .count();
    let sep_min = campaign.separation_m();
    let contact_flights_dead_reckoning = records
        .iter()
        .filter(|r| r.contact_t.is_some() && r.contact_blind)
        .count();
    let separation_loss_after_contingency = records
        .iter()
        .filter(|r| {
            r.separation_loss
                && matches!((r.min_separation_t, r.loss_told_t), (Some(a), Some(b)) if a >= b)
        })
        .count();
    let separation_loss_flights = records.iter().filter(|r| r.separation_loss).count();
    let mut order: Vec<&FlightRecord> = records.iter().collect();
    order.sort_by(|a, b| {
        a.min_clearance
            .total_cmp(&b.min_clearance)
            .then(a.index.cmp(&b.index))
    });
    let flags = o.model_flags();
    let worst = order
        .iter()
        .take(10)
        .map(|r| WorstFlight {
            index: r.index,
            seed: r.seed,
            min_clearance: r.min_clearance,
            vehicle: r.min_clearance_vehicle,
            t: r.min_clearance_t,
            min_separation: r.min_separation,
            lost_vehicle: r.lost_vehicle,
            lost_link_vehicle: r.lost_link_vehicle,
            replay: format!(
                "sortie simulate {plan} --scale {} --seed {}{flags}{extra_flags} --run {} --trace flight-{}.geojson",
                o.scale, o.seed, r.index, r.index
            ),
        })
        .collect();
    let contacts: Vec<&FlightRecord> = records.iter().filter(|r| r.contact_t.is_some()).collect();
    let alarms = Alarms {
        flights_alarmed: records.iter().filter(|r| r.alarmed_vehicles > 0).count(),
        closest_with_alarm: records
            .iter()
            .filter(|r| r.closest_alarm_lead.is_some())
            .count(),
        closest_lead_s: Quantiles::of(records.iter().filter_map(|r| r.closest_alarm_lead)),
        contacts: contacts.len(),
        contacts_alarmed: contacts
            .iter()
            .filter(|r| r.contact_alarm_lead.is_some())
            .count(),
        contact_lead_s: Quantiles::of(contacts.iter().filter_map(|r| r.contact_alarm_lead)),
    };
    let clearance = Quantiles::of(
        records
            .iter()
            .flat_map(|r| r.vehicle_clearances.iter().copied()),
    );
    let mut summary = Summary {
        plan: plan.to_string(),
        scale: o.scale,
        seed: o.seed,
        flights_requested: o.flights,
        flights,
        partial: flights < o.flights,
        vehicles,
        vehicle_flights: flights * vehicles as u64,
        obstacles: campaign.obstacle_count(),
        model: *campaign.model(),
        config: *campaign.config(),
        contact_flights,
        contact_vehicle_flights,
        contact_flights_dead_reckoning,
        clearance,
        separation: Quantiles::of(records.iter().filter_map(|r| r.min_separation)),
        separation_minimum_m: sep_min,
        separation_loss_flights,
        separation_loss_after_contingency,
        incomplete_flights: records.iter().filter(|r| r.incomplete).count(),
        budget_used: BudgetUse {
            map: o.scale,
            gps: Quantiles::of(records.iter().map(|r| r.gps_used)),
            tracking: Quantiles::of(records.iter().map(|r| r.tracking_used)),
        },
        alarms,
        worst,
        verdict: String::new(),
    };
    summary.verdict = verdict(&summary);
    summary
}

fn pct(k: usize, n: u64) -> f64 {
    if n == 0 {
        0.0
    } else {
        100.0 * k as f64 / n as f64
    }
}

/// The one-line verdict.
fn verdict(s: &Summary) -> String {
    let mut v = String::new();
    if s.partial {
        let _ = write!(
            v,
            "PARTIAL ({} of {} flights, interrupted): ",
            s.flights, s.flights_requested
        );
    }
    let min = s
        .clearance
        .map_or("n/a".into(), |q| format!("{:.2} m", q.min));
    if s.scale <= 1.0 {
        if s.contact_flights == 0 && s.separation_loss_flights == 0 {
            let _ = write!(
                v,
                "PASS at S = {}: 0 contacts with the true obstacles and 0 losses of separation in \
                 {} vehicle-flights; smallest true clearance {min}",
                s.scale, s.vehicle_flights
            );
        } else {
            let _ = write!(
                v,
                "FAIL at S = {}: {} of {} flights touched a true obstacle ({} of a lost link), \
                 {} lost separation (< {:.2} m; {} after a contingency switch); smallest true \
                 clearance {min}",
                s.scale,
                s.contact_flights,
                s.flights,
                s.contact_flights_dead_reckoning,
                s.separation_loss_flights,
                s.separation_minimum_m,
                s.separation_loss_after_contingency
            );
        }
    } else {
        let a = &s.alarms;
        let _ = write!(
            v,
            "BEYOND THE BUDGET at S = {}: {} of {} flights ({:.2} %) touched a true obstacle; the \
             margin monitor was alarming before {} of them; {} lost separation; smallest true \
             clearance {min}",
            s.scale,
            s.contact_flights,
            s.flights,
            pct(s.contact_flights, s.flights),
            a.contacts_alarmed,
            s.separation_loss_flights
        );
    }
    v
}

fn q_row(name: &str, q: Option<Quantiles>, unit: &str) -> String {
    match q {
        Some(q) => format!(
            "| {name} | {} | {:.3}{unit} | {:.3}{unit} | {:.3}{unit} | {:.3}{unit} | {:.3}{unit} | {:.3}{unit} |\n",
            q.n, q.min, q.p0_1, q.p1, q.p50, q.p99, q.max
        ),
        None => format!("| {name} | 0 | | | | | | |\n"),
    }
}

/// `report.md`. `wall_s` and `threads` describe the run (not part of `report.json`).
pub fn markdown(s: &Summary, wall_s: f64, threads: usize, vehicle_steps: u64) -> String {
    let mut m = String::new();
    let _ = writeln!(m, "# Verification of `{}`\n", s.plan);
    let _ = writeln!(m, "**{}**\n", s.verdict);
    let c = &s.config;
    let md = &s.model;
    let _ = writeln!(
        m,
        "{} flights of {} vehicles ({} vehicle-flights) over {} obstacles, seed {}, every error \
         source at S = {} times its budget value{}.\n",
        s.flights,
        s.vehicles,
        s.vehicle_flights,
        s.obstacles,
        s.seed,
        s.scale,
        if s.partial {
            format!(
                " (interrupted after {} of {})",
                s.flights, s.flights_requested
            )
        } else {
            String::new()
        }
    );
    let _ = writeln!(m, "## What each flight drew\n");
    let _ = writeln!(
        m,
        "* **Map error:** every true obstacle displaced and grown by {:.2} m in all (S × e_map = \
         {} × {:.2} m), split at random between displacement and growth, in a random direction.",
        md.map_shift(),
        s.scale,
        md.e_map
    );
    let _ = writeln!(
        m,
        "* **GPS:** bias and correlated noise at CEP {:.2} m (S × e_pos / 2){}.",
        c.gps.cep,
        if md.gps_events {
            format!(
                "; per vehicle on average S every {} min each: jumps (bias re-drawn at once), \
                 dropouts (0.1–1 s without a fix), glitches (a fix 50–500 m off for 0.2–1 s)",
                sortie_sim::faults::EVENT_MINUTES
            )
        } else {
            String::new()
        }
    );
    let w = c.wind.steady;
    let _ = writeln!(
        m,
        "* **Wind:** steady ({:.1}, {:.1}) m/s east/north; the paper's gust at {:.3} m/s² to \
         random sides; {}.",
        w[0],
        w[1],
        c.wind.gust.map_or(0.0, |g| g.accel),
        match c.wind.turbulence {
            Some(t) => format!(
                "Dryden turbulence (MIL-F-8785C low-altitude scales; S × the intensity whose \
                 1-σ change over the gust's 5 s displaces the vehicle as far as the budget's \
                 gust): σ {:.2} m/s horizontal, {:.2} m/s vertical, L {:.0} m / {:.0} m",
                t.sigma_horizontal, t.sigma_vertical, t.length_horizontal, t.length_vertical
            ),
            None => "no turbulence".into(),
        }
    );
    let _ = writeln!(
        m,
        "* **Vehicle:** velocity time constant jittered by ±{:.0} %.",
        100.0 * md.tau_jitter * s.scale
    );
    let _ = writeln!(
        m,
        "* **Faults:** {}; {}.\n",
        if md.lose_vehicle && s.vehicles > 1 {
            "one vehicle lost at a random time, the others told 2 s later and flying their \
             contingency"
        } else {
            "no vehicle lost"
        },
        if md.lost_link {
            "one vehicle's position input silent at a random time for 1.5–10 lost-link timeouts"
        } else {
            "no link lost"
        }
    );
    let _ = writeln!(m, "## Distributions\n");
    let _ = writeln!(
        m,
        "| quantity | n | min | 0.1 % | 1 % | median | 99 % | max |\n|---|---|---|---|---|---|---|---|"
    );
    m.push_str(&q_row(
        "true clearance per vehicle-flight",
        s.clearance,
        " m",
    ));
    m.push_str(&q_row("separation per flight", s.separation, " m"));
    m.push_str(&q_row("GPS error / e_pos", s.budget_used.gps, ""));
    m.push_str(&q_row(
        "margin monitor usage (≥ 1: breach)",
        s.budget_used.tracking,
        "",
    ));
    m.push_str(&q_row(
        "alarm lead before the closest approach",
        s.alarms.closest_lead_s,
        " s",
    ));
    m.push_str(&q_row(
        "alarm lead before contact",
        s.alarms.contact_lead_s,
        " s",
    ));
    let _ = writeln!(
        m,
        "\nMap error used: {:.2} of e_map on every obstacle (by construction).\n",
        s.budget_used.map
    );
    let _ = writeln!(m, "## Counts\n");
    let _ = writeln!(
        m,
        "* contacts with a true obstacle: {} flights ({:.3} %), {} vehicle-flights",
        s.contact_flights,
        pct(s.contact_flights, s.flights),
        s.contact_vehicle_flights
    );
    let a = &s.alarms;
    let _ = writeln!(
        m,
        "* of those, the margin monitor was alarming at contact: {} ({:.1} %)",
        a.contacts_alarmed,
        if a.contacts == 0 {
            0.0
        } else {
            100.0 * a.contacts_alarmed as f64 / a.contacts as f64
        }
    );
    let _ = writeln!(
        m,
        "* of the contacts, of a lost link (on dead reckoning, or back but not yet at a normal \
         margin): {}",
        s.contact_flights_dead_reckoning
    );
    let _ = writeln!(
        m,
        "* losses of separation (< {:.2} m): {} flights, {} of them after the fleet was told of \
         the lost vehicle",
        s.separation_minimum_m, s.separation_loss_flights, s.separation_loss_after_contingency
    );
    let _ = writeln!(
        m,
        "* flights with a margin alarm: {}; closest approach under an alarm: {}",
        a.flights_alarmed, a.closest_with_alarm
    );
    let _ = writeln!(
        m,
        "* flights in which a vehicle that was not lost did not finish: {}\n",
        s.incomplete_flights
    );
    let _ = writeln!(m, "## The 10 worst flights\n");
    let _ = writeln!(
        m,
        "| flight | seed | true clearance | vehicle | at | separation | lost | link lost | replay |\n|---|---|---|---|---|---|---|---|---|"
    );
    for w in &s.worst {
        let o = |v: Option<u8>| v.map_or("–".into(), |k| k.to_string());
        let _ = writeln!(
            m,
            "| {} | {} | {:.3} m | {} | {} | {} | {} | {} | `{}` |",
            w.index,
            w.seed,
            w.min_clearance,
            w.vehicle,
            w.t.map_or("–".into(), |t| format!("{t:.1} s")),
            w.min_separation.map_or("–".into(), |d| format!("{d:.2} m")),
            o(w.lost_vehicle),
            o(w.lost_link_vehicle),
            w.replay
        );
    }
    let _ = writeln!(m, "\n## Figures\n");
    let _ = writeln!(m, "![clearance](fig_clearance.svg)\n");
    let _ = writeln!(m, "![separation](fig_separation.svg)\n");
    let _ = writeln!(m, "![lead time](fig_lead_time.svg)\n");
    let _ = writeln!(m, "## Run\n");
    let _ = writeln!(
        m,
        "{vehicle_steps} vehicle-steps in {wall_s:.1} s on {threads} thread(s): {:.2e} \
         vehicle-steps/s. Every flight's numbers are in `flights.csv`; `report.json` holds this \
         report's numbers.",
        vehicle_steps as f64 / wall_s.max(1e-9)
    );
    m
}

/// Every file of a campaign's report as `sortie verify` names them: `report.md` (the given
/// text: [`markdown`], possibly with lines added), `report.json`, `flights.csv` and the three
/// figures. `separation_m` is the onboard separation minimum marked on the separation figure.
pub fn report_files(
    summary: &Summary,
    records: &[FlightRecord],
    separation_m: f64,
    report_md: String,
) -> Result<Vec<(&'static str, String)>, serde_json::Error> {
    let clearances: Vec<f64> = records
        .iter()
        .flat_map(|r| r.vehicle_clearances.iter().copied())
        .collect();
    let separations: Vec<f64> = records.iter().filter_map(|r| r.min_separation).collect();
    let leads: Vec<f64> = records
        .iter()
        .filter_map(|r| r.contact_alarm_lead.or(r.closest_alarm_lead))
        .collect();
    let s = summary.scale;
    Ok(vec![
        ("report.md", report_md),
        ("report.json", serde_json::to_string_pretty(summary)? + "\n"),
        ("flights.csv", flights_csv(records)),
        (
            "fig_clearance.svg",
            histogram_svg(
                &format!("Smallest clearance to the true obstacles per vehicle-flight (S = {s})"),
                "clearance, m",
                &clearances,
                &[(0.0, "contact")],
            ),
        ),
        (
            "fig_separation.svg",
            histogram_svg(
                &format!("Smallest separation per flight (S = {s})"),
                "separation, m",
                &separations,
                &[(separation_m, "minimum")],
            ),
        ),
        (
            "fig_lead_time.svg",
            histogram_svg(
                &format!("Margin alarm lead before contact or the closest approach (S = {s})"),
                "lead time, s",
                &leads,
                &[],
            ),
        ),
    ])
}

/// `flights.csv`: one line per flight.
pub fn flights_csv(records: &[FlightRecord]) -> String {
    let mut s = String::from(
        "flight,seed,min_clearance_m,vehicle,t_s,contact_t_s,contact_dead_reckoning,\
         contact_alarm_lead_s,closest_alarm_lead_s,min_separation_m,separation_loss,incomplete,gps_used,\
         tracking_used,lost_vehicle,lost_link_vehicle\n",
    );
    let f = |v: Option<f64>| v.map_or(String::new(), |x| format!("{x:.3}"));
    let u = |v: Option<u8>| v.map_or(String::new(), |x| x.to_string());
    for r in records {
        let _ = writeln!(
            s,
            "{},{},{:.4},{},{},{},{},{},{},{},{},{},{:.4},{:.4},{},{}",
            r.index,
            r.seed,
            r.min_clearance,
            r.min_clearance_vehicle,
            f(r.min_clearance_t),
            f(r.contact_t),
            u8::from(r.contact_blind),
            f(r.contact_alarm_lead),
            f(r.closest_alarm_lead),
            f(r.min_separation),
            u8::from(r.separation_loss),
            u8::from(r.incomplete),
            r.gps_used,
            r.tracking_used,
            u(r.lost_vehicle),
            u(r.lost_link_vehicle)
        );
    }
    s
}

/// An SVG histogram of `values` (40 bins over their range), counts on a log scale so the tails
/// show, with labelled vertical lines at `marks` (value, label).
pub fn histogram_svg(title: &str, x_label: &str, values: &[f64], marks: &[(f64, &str)]) -> String {
    let (w, h) = (720.0, 360.0);
    let (left, right, top, bottom) = (60.0, 20.0, 40.0, 50.0);
    let (pw, ph) = (w - left - right, h - top - bottom);
    let finite: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
    let mut svg = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" \
         width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\" font-family=\"sans-serif\" \
         font-size=\"12\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n<text x=\"{}\" \
         y=\"22\" text-anchor=\"middle\" font-size=\"15\">{}</text>\n",
        w / 2.0,
        xml(title)
    );
    if finite.is_empty() {
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">no values</text>\n</svg>",
            w / 2.0,
            h / 2.0
        );
        return svg;
    }
    let mut lo = finite.iter().copied().fold(f64::INFINITY, f64::min);
    let mut hi = finite.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    for (m, _) in marks {
        if m.is_finite() {
            lo = lo.min(*m);
            hi = hi.max(*m);
        }
    }
    if hi - lo < 1e-9 {
        lo -= 0.5;
        hi += 0.5;
    }
    let bins = 40usize;
    let bw = (hi - lo) / bins as f64;
    let mut counts = vec![0u64; bins];
    for v in &finite {
        let b = (((v - lo) / bw) as usize).min(bins - 1);
        counts[b] += 1;
    }
    let top_count = counts.iter().copied().max().unwrap_or(1).max(1);
    let ymax = ((top_count as f64) + 1.0).log10().ceil().max(1.0);
    let x = |v: f64| left + (v - lo) / (hi - lo) * pw;
    let y = |c: f64| top + ph - (c + 1.0).log10() / ymax * ph;
    for (b, &c) in counts.iter().enumerate() {
        if c == 0 {
            continue;
        }
        let x0 = x(lo + b as f64 * bw);
        let _ = writeln!(
            svg,
            "<rect x=\"{x0:.1}\" y=\"{:.1}\" width=\"{:.1}\" height=\"{:.1}\" fill=\"#4a7ab5\"><title>{c}</title></rect>",
            y(c as f64),
            (pw / bins as f64 - 1.0).max(0.5),
            top + ph - y(c as f64)
        );
    }
    // Axes and ticks.
    let _ = writeln!(
        svg,
        "<path d=\"M{left},{top} V{} H{}\" stroke=\"black\" fill=\"none\"/>",
        top + ph,
        left + pw
    );
    for k in 0..=5 {
        let v = lo + (hi - lo) * f64::from(k) / 5.0;
        let _ = writeln!(
            svg,
            "<text x=\"{:.1}\" y=\"{}\" text-anchor=\"middle\">{v:.2}</text>",
            x(v),
            top + ph + 16.0
        );
    }
    for e in 0..=(ymax as i32) {
        let c = 10f64.powi(e) - 1.0;
        let _ = writeln!(
            svg,
            "<text x=\"{}\" y=\"{:.1}\" text-anchor=\"end\">{}</text>",
            left - 6.0,
            y(c) + 4.0,
            10u64.pow(e as u32)
        );
    }
    let _ = writeln!(
        svg,
        "<text x=\"{}\" y=\"{}\" text-anchor=\"middle\">{}</text>",
        left + pw / 2.0,
        h - 12.0,
        xml(x_label)
    );
    let _ = writeln!(
        svg,
        "<text x=\"14\" y=\"{}\" text-anchor=\"middle\" transform=\"rotate(-90 14 {})\">count + 1 (log)</text>",
        top + ph / 2.0,
        top + ph / 2.0
    );
    for (v, label) in marks {
        if !v.is_finite() {
            continue;
        }
        let _ = writeln!(
            svg,
            "<line x1=\"{0:.1}\" y1=\"{top}\" x2=\"{0:.1}\" y2=\"{1}\" stroke=\"#c0392b\" stroke-dasharray=\"4 3\"/>\n<text x=\"{2:.1}\" y=\"{3}\" fill=\"#c0392b\">{4}</text>",
            x(*v),
            top + ph,
            x(*v) + 4.0,
            top + 12.0,
            xml(label)
        );
    }
    svg.push_str("</svg>\n");
    svg
}

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quantiles_are_nearest_rank() {
        let q = Quantiles::of((1..=1000).map(f64::from)).unwrap();
        assert_eq!(
            (q.min, q.p0_1, q.p1, q.p50, q.p99, q.max),
            (1.0, 1.0, 10.0, 500.0, 990.0, 1000.0)
        );
        assert!(Quantiles::of([f64::NAN]).is_none());
    }

    #[test]
    fn histogram_draws_every_nonempty_bin_and_the_marks() {
        let v: Vec<f64> = (0..100).map(|i| f64::from(i) * 0.1).collect();
        let s = histogram_svg("t <1>", "x", &v, &[(0.0, "contact")]);
        assert_eq!(s.matches("<rect x=").count(), 40);
        assert!(s.contains("contact") && s.contains("t &lt;1&gt;"));
        assert!(histogram_svg("e", "x", &[], &[]).contains("no values"));
    }
}
