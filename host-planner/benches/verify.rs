//! Verification benchmark: the safety claim at scale. For each real map and vehicle profile,
//! `sortie plan` plans 4 vehicles (seed 1, calm air); every issued plan is then verified as
//! `sortie verify` does (every error source at S × its budget, one vehicle and one link lost per
//! flight, seed 7): at S = 1 with `SORTIE_BENCH_VERIFY_VEHICLE_FLIGHTS` vehicle-flights in all
//! (default 100,000, shared equally by the issued plans), again at S = 1 with the error sources
//! only (no vehicle and no link lost), and at S = 1.5 and 2 with
//! `SORTIE_BENCH_VERIFY_BEYOND_FLIGHTS` flights per plan (default 500). The report of the first
//! S = 1 campaign is written to `docs/verify/` (report.md, report.json and its figures).
//! Run with `cargo xtask bench verify` (release profile).

use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, AtomicU64};
use std::time::Instant;

use sortie_planner::export::verify_report::{self, Summary};
use sortie_planner::plan::verify::{Campaign, FlightRecord, VerifyOptions};
use sortie_planner::plan::{self, PlanInputs};

const MAPS: [&str; 5] = [
    "leeds-campus.geojson",
    "leeds-campus.osm.pbf",
    "prague-bubenec.geojson",
    "kirchberg.osm",
    "karhula.osm.pbf",
];
const PROFILES: [&str; 2] = ["fixed-wing", "multirotor"];
const SEED: u64 = 7;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("..")
}

fn env_u64(name: &str, default: u64) -> u64 {
    std::env::var(name)
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(default)
}

fn campaign(p: &plan::Plan, flights: u64, scale: f64) -> (Campaign, Vec<FlightRecord>, f64) {
    campaign_with(p, VerifyOptions::full(flights, scale, SEED, [0.0; 3]))
}

fn campaign_with(p: &plan::Plan, options: VerifyOptions) -> (Campaign, Vec<FlightRecord>, f64) {
    let c = Campaign::new(p.blobs.clone(), &p.obstacles_enu, options).expect("a campaign");
    let t0 = Instant::now();
    let records = c.fly(&AtomicU64::new(0), &AtomicBool::new(false));
    (c, records, t0.elapsed().as_secs_f64())
}

fn q(s: &Summary) -> String {
    match s.clearance {
        Some(c) => format!("{:.2} | {:.2} | {:.2} | {:.2}", c.min, c.p0_1, c.p1, c.p50),
        None => " | | | ".into(),
    }
}

/// The plan folder name the report's replay commands use, and how to make it.
fn plan_name(map: &str, profile: &str) -> (String, String) {
    let name = format!("{}-{profile}", map.replace('.', "-"));
    let how = format!(
        "The plan: `sortie plan --map data/maps/{map} --vehicles 4 --seed 1 --profile {profile} \
         --out {name}`; this campaign: `sortie verify {name} --flights FLIGHTS --seed {SEED}` \
         (written by `cargo xtask bench verify`)."
    );
    (name, how)
}

fn write_report(
    dir: &str,
    how: &str,
    c: &Campaign,
    records: &[FlightRecord],
    s: &Summary,
    wall: f64,
) {
    let out = root().join("docs/verify").join(dir);
    if std::fs::create_dir_all(&out).is_err() {
        eprintln!("cannot create {}", out.display());
        return;
    }
    let steps: u64 = records.iter().map(|r| r.vehicle_steps).sum();
    let md = verify_report::markdown(s, wall, rayon::current_num_threads(), steps);
    let md = match md.split_once("\n\n") {
        Some((title, rest)) => format!(
            "{title}\n\n{}\n\n{rest}",
            how.replace("FLIGHTS", &s.flights.to_string())
        ),
        None => md,
    };
    let files = match verify_report::report_files(s, records, c.separation_m(), md) {
        Ok(f) => f,
        Err(e) => {
            eprintln!("cannot write the report: {e}");
            return;
        }
    };
    // Every flight's line stays out of the repository.
    for (name, text) in files.into_iter().filter(|(n, _)| *n != "flights.csv") {
        if let Err(e) = std::fs::write(out.join(name), text) {
            eprintln!("cannot write {}: {e}", out.join(name).display());
        }
    }
}

fn main() {
    let total_vf = env_u64("SORTIE_BENCH_VERIFY_VEHICLE_FLIGHTS", 100_000);
    let beyond = env_u64("SORTIE_BENCH_VERIFY_BEYOND_FLIGHTS", 500);
    let mut plans = Vec::new();
    let mut refused = Vec::new();
    for profile in PROFILES {
        for map in MAPS {
            let mut inputs = PlanInputs::new(root().join("data/maps").join(map), 4);
            inputs.profile = profile.parse().unwrap_or(plan::ProfileSpec::FixedWing);
            inputs.seed = 1;
            match plan::plan(&inputs) {
                Ok(p) => plans.push((profile, map, p)),
                Err(e) => refused.push((profile, map, e.refusal().to_string())),
            }
        }
    }
    let per_plan = total_vf.div_ceil(4 * plans.len().max(1) as u64).max(1);
    println!(
        "4 vehicles, plan seed 1, calm; `sortie verify` model (every error source at S × its \
         budget, one vehicle and one link lost per flight), seed {SEED}, {} thread(s)",
        rayon::current_num_threads()
    );
    println!();
    println!(
        "S = 1: {per_plan} flights per issued plan. Contacts: flights touching a true obstacle \
         (of them of a lost link: on dead reckoning, or not yet back at a normal margin). Clearance: smallest true clearance per \
         vehicle-flight, m."
    );
    println!();
    println!(
        "| profile | map | vehicle-flights | contacts (of a lost link) | separation losses (after a contingency) | min | 0.1 % | 1 % | median | wall s | vehicle-steps/s |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    let mut all_vf = 0u64;
    let mut all_contacts = 0usize;
    let mut all_wall = 0.0;
    let mut written = false;
    for (profile, map, p) in &plans {
        let (c, records, wall) = campaign(p, per_plan, 1.0);
        let (name, how) = plan_name(map, profile);
        let s = verify_report::summarize(&c, &name, &records, "");
        let steps: u64 = records.iter().map(|r| r.vehicle_steps).sum();
        all_vf += s.vehicle_flights;
        all_contacts += s.contact_flights;
        all_wall += wall;
        println!(
            "| {profile} | {map} | {} | {} ({}) | {} ({}) | {} | {wall:.1} | {:.2e} |",
            s.vehicle_flights,
            s.contact_flights,
            s.contact_flights_dead_reckoning,
            s.separation_loss_flights,
            s.separation_loss_after_contingency,
            q(&s),
            steps as f64 / wall.max(1e-9)
        );
        if !written {
            write_report(&format!("{name}-s1"), &how, &c, &records, &s, wall);
            written = true;
        }
    }
    for (profile, map, why) in &refused {
        println!("| {profile} | {map} | refused: {why} | | | | | | | | |");
    }
    println!();
    println!(
        "S = 1 in all: {all_vf} vehicle-flights, {all_contacts} flights with a contact, {all_wall:.0} s"
    );
    println!();
    println!(
        "S = 1, the error sources only (no vehicle and no link lost): {per_plan} flights per \
         issued plan."
    );
    println!();
    println!(
        "| profile | map | vehicle-flights | contacts | separation losses | min | 0.1 % | 1 % | median | wall s |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|");
    for (profile, map, p) in &plans {
        let options = VerifyOptions {
            lose_vehicle: false,
            lost_link: false,
            ..VerifyOptions::full(per_plan, 1.0, SEED, [0.0; 3])
        };
        let (c, records, wall) = campaign_with(p, options);
        let s = verify_report::summarize(&c, map, &records, " --no-vehicle-loss --no-lost-link");
        println!(
            "| {profile} | {map} | {} | {} | {} | {} | {wall:.1} |",
            s.vehicle_flights,
            s.contact_flights,
            s.separation_loss_flights,
            q(&s)
        );
    }
    println!();
    println!(
        "Beyond the budget: {beyond} flights per plan. Excursion: a flight touching a true \
         obstacle; alarmed: the margin monitor was alarming at the contact; lead: from the \
         alarm's onset to the contact, s."
    );
    println!();
    println!(
        "| profile | map | S | excursions | of them alarmed | lead p10 | lead median | lead max | min clearance m |"
    );
    println!("|---|---|---:|---:|---:|---:|---:|---:|---:|");
    for (profile, map, p) in &plans {
        for scale in [1.5, 2.0] {
            let (c, records, _) = campaign(p, beyond, scale);
            let s = verify_report::summarize(&c, map, &records, "");
            let a = &s.alarms;
            let leads: Vec<f64> = records
                .iter()
                .filter_map(|r| r.contact_alarm_lead)
                .collect();
            let p10 = {
                let mut v = leads.clone();
                v.sort_by(f64::total_cmp);
                v.get(v.len() / 10).copied()
            };
            let f = |x: Option<f64>| x.map_or("–".into(), |v| format!("{v:.1}"));
            println!(
                "| {profile} | {map} | {scale} | {} ({:.1} %) | {} ({:.0} %) | {} | {} | {} | {:.2} |",
                a.contacts,
                100.0 * a.contacts as f64 / s.flights.max(1) as f64,
                a.contacts_alarmed,
                if a.contacts == 0 {
                    0.0
                } else {
                    100.0 * a.contacts_alarmed as f64 / a.contacts as f64
                },
                f(p10),
                f(a.contact_lead_s.map(|q| q.p50)),
                f(a.contact_lead_s.map(|q| q.max)),
                s.clearance.map_or(f64::NAN, |c| c.min)
            );
        }
    }
}
