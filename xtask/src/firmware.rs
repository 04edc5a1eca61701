//! Firmware tasks: build with a blob, check the release ELF (no panic paths; RAM and flash
//! budgets), and fly it in QEMU against the simulator (firmware in the loop).
//!
//! * `cargo xtask firmware-test [--plan MAP [--vehicles N] | --blob FILE [--world PLAN_GEOJSON]]
//!   [--seed N] [--timeout SECS]` — builds the firmware with a mission blob (vehicle 1 of
//!   `sortie plan` over MAP, a given blob, or by default the demo mission of
//!   `sortie_sim::fil::demo`), runs the panic
//!   and size checks on that ELF, starts `qemu-system-arm -machine mps2-an386` with UART0 on a
//!   local TCP socket, flies the mission lock-step with `sortie_sim::fil` playing the autopilot
//!   and the vehicle, then flies the same blob and seed in process and compares the two tracks.
//! * `cargo xtask panic-check [ELF]` and `cargo xtask size-check [ELF]` — the ELF checks alone.

use std::io::Read;
use std::net::{TcpListener, TcpStream};
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};
use sortie_core::config::MAX_BLOB_BYTES;
use sortie_core::mission::{self, Mission};
use sortie_sim::fil::{self, Firmware, Flight, InProcess};
use sortie_sim::{SimConfig, World};

use crate::ci::MCU_TARGET;

mod elf;
mod plan;

pub use elf::{panic_check_task, size_check};

/// The firmware's track must match the pure-host track to within this, metres, at every step.
pub const TRACK_TOLERANCE_M: f64 = 0.01;

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

/// Cargo's target directory: `CARGO_TARGET_DIR` if set (relative to the workspace root), else
/// `target/` in the workspace.
fn target_dir() -> PathBuf {
    match std::env::var_os("CARGO_TARGET_DIR") {
        Some(d) => workspace_root().join(d),
        None => workspace_root().join("target"),
    }
}

fn out_dir() -> Result<PathBuf> {
    let d = target_dir().join("fil");
    std::fs::create_dir_all(&d).with_context(|| format!("creating {}", d.display()))?;
    Ok(d)
}

/// Path of the release firmware ELF.
pub fn elf_path() -> PathBuf {
    target_dir()
        .join(MCU_TARGET)
        .join("firmware")
        .join("sortie-firmware")
}

/// Builds the firmware (profile `firmware`) with `blob` linked into flash; returns the ELF path.
pub fn build(blob: &Path) -> Result<PathBuf> {
    let blob = blob
        .canonicalize()
        .with_context(|| format!("mission blob {}", blob.display()))?;
    crate::run(
        crate::cargo()
            .args(["build", "-p", "sortie-firmware", "--target", MCU_TARGET])
            .args(["--profile", "firmware"])
            // defmt keeps only `error` logs unless told otherwise at compile time.
            .env("DEFMT_LOG", "info")
            .env("SORTIE_BLOB", &blob),
    )?;
    Ok(elf_path())
}

/// Options of `firmware-test`.
#[derive(Debug, Clone)]
pub struct TestOptions {
    /// Blob to fly; `None`: the plan of `plan`, else the demo mission.
    pub blob: Option<PathBuf>,
    /// `plan.geojson` whose `obstacle` features are the true world of `blob`.
    pub world: Option<PathBuf>,
    /// Map to plan over with `sortie plan` (vehicle 1's blob is flown).
    pub plan: Option<PathBuf>,
    /// Vehicles of that plan.
    pub vehicles: usize,
    /// Seed of the simulation (GPS error).
    pub seed: u64,
    /// Wall-time limit of the whole QEMU run.
    pub timeout: Duration,
    /// When the autopilot's link is cut for good (the lost-link path).
    pub cut_link: Option<LinkCut>,
}

impl TestOptions {
    fn parse(args: &[String]) -> Result<Self> {
        let mut o = Self {
            blob: None,
            world: None,
            plan: None,
            vehicles: 4,
            seed: 1,
            timeout: Duration::from_secs(300),
            cut_link: None,
        };
        let mut it = args.iter();
        while let Some(a) = it.next() {
            let mut value = |name: &str| {
                it.next()
                    .cloned()
                    .with_context(|| format!("{name} needs a value"))
            };
            match a.as_str() {
                "--blob" => o.blob = Some(PathBuf::from(value("--blob")?)),
                "--world" => o.world = Some(PathBuf::from(value("--world")?)),
                "--plan" => o.plan = Some(PathBuf::from(value("--plan")?)),
                "--vehicles" => {
                    o.vehicles = value("--vehicles")?
                        .parse()
                        .context("--vehicles: not an integer")?;
                }
                "--seed" => {
                    o.seed = value("--seed")?.parse().context("--seed: not an integer")?;
                }
                "--timeout" => {
                    let s: u64 = value("--timeout")?
                        .parse()
                        .context("--timeout: not a number of seconds")?;
                    o.timeout = Duration::from_secs(s);
                }
                "--cut-link" => {
                    o.cut_link = Some(LinkCut::At(positive_seconds(
                        "--cut-link",
                        &value("--cut-link")?,
                    )?));
                }
                "--cut-link-before-end" => {
                    let flag = "--cut-link-before-end";
                    o.cut_link = Some(LinkCut::BeforeEnd(positive_seconds(flag, &value(flag)?)?));
                }
                other => bail!(
                    "firmware-test: unknown argument {other:?} (usage: firmware-test [--plan MAP [--vehicles N] | --blob FILE [--world PLAN_GEOJSON]] [--seed N] [--timeout SECS] [--cut-link SECS | --cut-link-before-end SECS])"
                ),
            }
        }
        Ok(o)
    }
}

/// `text` as a positive, finite number of seconds, or an error naming `flag`.
fn positive_seconds(flag: &str, text: &str) -> Result<f64> {
    let t: f64 = text
        .parse()
        .with_context(|| format!("{flag}: not a number of seconds"))?;
    if !(t.is_finite() && t > 0.0) {
        bail!("{flag} {t}: must be a positive number of seconds");
    }
    Ok(t)
}

/// When the link is cut.
#[derive(Debug, Clone, Copy)]
pub enum LinkCut {
    /// At this mission time, s.
    At(f64),
    /// This long before the route's planned end, s.
    BeforeEnd(f64),
}

impl LinkCut {
    /// The mission time of the cut for a route planned to end at `end` s (at least 1 s in).
    fn time(self, end: f64) -> f64 {
        match self {
            Self::At(t) => t,
            Self::BeforeEnd(s) => (end - s).max(1.0),
        }
    }
}

/// The firmware's end-of-flight report (its `SORTIE key=value` lines on semihosting stderr).
#[derive(Debug, Default)]
struct Report {
    lines: Vec<String>,
}

impl Report {
    fn parse(stderr: &str) -> Self {
        Self {
            lines: stderr
                .lines()
                .filter(|l| l.starts_with("SORTIE "))
                .map(str::to_owned)
                .collect(),
        }
    }

    fn value(&self, topic: &str, key: &str) -> Option<&str> {
        let line = self
            .lines
            .iter()
            .find(|l| l.split_whitespace().nth(1) == Some(topic))?;
        line.split_whitespace()
            .find_map(|kv| kv.strip_prefix(key)?.strip_prefix('='))
    }

    fn number(&self, topic: &str, key: &str) -> Option<u64> {
        self.value(topic, key)?.parse().ok()
    }
}

/// A running QEMU, killed when dropped.
struct Qemu {
    child: Child,
    stdout: Option<JoinHandle<Vec<u8>>>,
    stderr: Option<JoinHandle<Vec<u8>>>,
}

impl Qemu {
    fn start(elf: &Path, port: u16) -> Result<Self> {
        let mut cmd = Command::new("qemu-system-arm");
        cmd.args(["-cpu", "cortex-m4", "-machine", "mps2-an386", "-nographic"])
            .args(["-monitor", "none"])
            .args(["-semihosting-config", "enable=on,target=native"])
            // One virtual nanosecond per instruction: SysTick then counts instructions. While
            // the firmware sleeps (WFI, only when the autopilot is silent) virtual time runs at
            // real speed, so its output is paced like a real link's.
            .args(["-icount", "shift=0,align=off,sleep=on"])
            .arg("-serial")
            .arg(format!("tcp:127.0.0.1:{port},server=on,wait=on,nodelay=on"))
            .arg("-kernel")
            .arg(elf)
            .stdin(Stdio::null())
            .stdout(Stdio::piped())
            .stderr(Stdio::piped());
        eprintln!("$ {cmd:?}");
        let mut child = cmd
            .spawn()
            .context("starting qemu-system-arm (apt-get install qemu-system-arm)")?;
        let drain = |r: Option<Box<dyn Read + Send>>| {
            r.map(|mut r| {
                std::thread::spawn(move || {
                    let mut v = Vec::new();
                    let _ = r.read_to_end(&mut v);
                    v
                })
            })
        };
        let stdout = drain(
            child
                .stdout
                .take()
                .map(|s| Box::new(s) as Box<dyn Read + Send>),
        );
        let stderr = drain(
            child
                .stderr
                .take()
                .map(|s| Box::new(s) as Box<dyn Read + Send>),
        );
        Ok(Self {
            child,
            stdout,
            stderr,
        })
    }

    /// Waits for QEMU to exit by itself (the firmware exits through semihosting), at most
    /// `limit`; then kills it. Returns (exit success, stdout, stderr).
    fn finish(mut self, limit: Duration) -> (Option<bool>, Vec<u8>, Vec<u8>) {
        let began = Instant::now();
        let mut status = None;
        while began.elapsed() < limit {
            if let Ok(Some(s)) = self.child.try_wait() {
                status = Some(s.success());
                break;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        if status.is_none() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
        let out = self
            .stdout
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        let err = self
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        (status, out, err)
    }
}

impl Drop for Qemu {
    fn drop(&mut self) {
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
            let _ = self.child.wait();
        }
    }
}

fn free_port() -> Result<u16> {
    let l = TcpListener::bind("127.0.0.1:0").context("finding a free local port")?;
    Ok(l.local_addr()?.port())
}

fn connect(port: u16, limit: Duration) -> Result<TcpStream> {
    let began = Instant::now();
    loop {
        match TcpStream::connect(("127.0.0.1", port)) {
            Ok(s) => return Ok(s),
            Err(e) if began.elapsed() > limit => {
                return Err(e).with_context(|| format!("connecting to QEMU's UART on port {port}"));
            }
            Err(_) => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// The blob, its decoded mission and the true world to fly in.
fn mission_and_world(o: &TestOptions) -> Result<(PathBuf, Vec<u8>, Mission, World, String)> {
    let (path, world_file, what) = match (&o.blob, &o.plan) {
        (Some(_), Some(_)) => bail!("firmware-test: give --blob or --plan, not both"),
        (Some(b), None) => (b.clone(), o.world.clone(), format!("blob {}", b.display())),
        (None, Some(map)) => {
            let stem = map
                .file_name()
                .map_or_else(|| "map".into(), |s| s.to_string_lossy().replace('.', "-"));
            let out = out_dir()?.join(format!("plan-{stem}"));
            let blob = plan::run_plan(map, o.vehicles, o.seed, &out)?;
            let what = format!(
                "vehicle 1 of `sortie plan --map {} --vehicles {} --seed {}`",
                map.display(),
                o.vehicles,
                o.seed
            );
            (blob, Some(out.join("plan.geojson")), what)
        }
        (None, None) => {
            let (m, world) = fil::demo();
            let mut buf = vec![0u8; MAX_BLOB_BYTES];
            let n = mission::encode(&m, &mut buf).map_err(|e| anyhow::anyhow!("demo blob: {e}"))?;
            buf.truncate(n);
            let path = out_dir()?.join("demo.blob");
            std::fs::write(&path, &buf).with_context(|| format!("writing {}", path.display()))?;
            let what = "demo mission (sortie_sim::fil::demo)".to_owned();
            return Ok((path, buf, m, world, what));
        }
    };
    let bytes = std::fs::read(&path).with_context(|| format!("reading blob {}", path.display()))?;
    let m = mission::decode(&bytes)
        .map_err(|e| anyhow::anyhow!("blob {}: rejected by the core: {e}", path.display()))?;
    // Without a world the clearance figure is the world's cap (reported as such).
    let world = match world_file {
        Some(w) => plan::world(&w, &m.origin)?,
        None => World::empty(),
    };
    Ok((path, bytes, m, world, what))
}

fn percentile(sorted: &[Duration], q: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

/// The flight controller's uptime when the mission starts, ms: it has been on for a while, so
/// the firmware must count mission time from the first position, not from the boot.
const FC_BOOTED_MS: u32 = 7 * 60 * 1000 + 321;

/// Map whose plan the CI flies in the loop (81 buildings; vehicle 1 of 4 flies ≈ 210 s).
pub const CI_MAP: &str = "data/maps/leeds-campus.geojson";

/// The CI's firmware-in-the-loop run: vehicle 1 of `sortie plan` over [`CI_MAP`], 4 vehicles,
/// with the autopilot's link cut for good [`CI_CUT_BEFORE_END_S`] before the route's end: the
/// firmware must time out, step alone, declare the link lost and return to base, exactly as the
/// pure-host simulation does. (Late, because every silent step costs a real control period.)
pub fn ci_flight() -> Result<()> {
    let map = workspace_root().join(CI_MAP);
    test(&[
        "--plan".into(),
        map.to_string_lossy().into_owned(),
        "--vehicles".into(),
        "4".into(),
        "--seed".into(),
        "1".into(),
        "--cut-link-before-end".into(),
        CI_CUT_BEFORE_END_S.to_string(),
    ])
}

/// How long before the route's end the CI flight's link is cut, s.
pub const CI_CUT_BEFORE_END_S: f64 = 6.0;

/// `cargo xtask firmware-test`.
pub fn test(args: &[String]) -> Result<()> {
    let o = TestOptions::parse(args)?;
    let (blob_path, blob, m, world, what) = mission_and_world(&o)?;
    eprintln!("firmware-test: {what}, {} B, seed {}", blob.len(), o.seed);
    let elf = build(&blob_path)?;
    // Both checks are reported again in the verdict; the flight runs even if one fails.
    let panic_result = panic_check_task(&elf);

    let config = SimConfig {
        seed: o.seed,
        ..SimConfig::default()
    };
    let port = free_port()?;
    let qemu = Qemu::start(&elf, port)?;
    let stream = connect(port, Duration::from_secs(10))?;
    stream.set_nodelay(true)?;
    stream.set_read_timeout(Some(Duration::from_secs(20)))?;
    let mut fw = Firmware::new(stream);
    let planned_end = m.route.last().map_or(0.0, |w| f64::from(w.t));
    let cut_at = o.cut_link.map(|c| c.time(planned_end));
    let link = fil::AutopilotLink {
        boot_ms: FC_BOOTED_MS,
        cut_at,
    };
    let flown = fil::fly(&m, &world, &config, &mut fw, o.timeout, &link);
    let round_trips = std::mem::take(&mut fw.round_trips);
    drop(fw);
    let (status, defmt_bytes, stderr) = qemu.finish(Duration::from_secs(10));
    let dir = out_dir()?;
    std::fs::write(dir.join("defmt.bin"), &defmt_bytes)?;
    std::fs::write(dir.join("qemu-stderr.txt"), &stderr)?;
    let stderr = String::from_utf8_lossy(&stderr);
    let flown =
        flown.with_context(|| format!("flight in the loop failed; QEMU said:\n{stderr}"))?;
    let report = Report::parse(&stderr);

    let local = fil::fly(
        &m,
        &world,
        &config,
        &mut InProcess::new(blob.clone()),
        Duration::from_secs(120),
        &link,
    )?;
    let diff = fil::compare(&flown, &local);
    let stack = report.number("stack", "hwm");
    let stack_region = report.number("stack", "region");

    eprintln!("\n=== firmware-in-the-loop verdict ===");
    for l in &report.lines {
        eprintln!("  firmware: {l}");
    }
    print_verdict(
        &flown,
        &local,
        &diff,
        &round_trips,
        &report,
        f64::from(m.profile.period),
    );
    let mut failures = Vec::new();
    if let Err(e) = size_check(&elf, stack) {
        failures.push(format!("size check: {e}"));
    }
    if let Err(e) = panic_result {
        failures.push(format!("panic check: {e}"));
    }
    if status != Some(flown.completed()) {
        failures.push(format!(
            "QEMU exit status {status:?} does not match the flight's end"
        ));
    }
    if !flown.completed() {
        let tail: Vec<String> = flown
            .texts
            .iter()
            .rev()
            .take(8)
            .rev()
            .map(|(k, t)| format!("step {k}: {t}"))
            .collect();
        failures.push(format!(
            "route not completed: {:?}; last status lines:\n    {}",
            flown.final_state,
            tail.join("\n    ")
        ));
    }
    if flown.touched() {
        failures.push(format!(
            "touched a true obstacle (clearance {:.2} m)",
            flown.min_clearance
        ));
    }
    if !diff.within(TRACK_TOLERANCE_M) {
        failures.push(format!(
            "track differs from the pure-host simulation: {diff:?} (tolerance {TRACK_TOLERANCE_M} m)"
        ));
    }
    match (stack, stack_region) {
        (Some(h), Some(r)) if h >= r => failures.push("stack overflowed into .bss".into()),
        (None, _) => failures.push("the firmware reported no stack high-water mark".into()),
        _ => {}
    }
    if report.number("alarms", "margin_steps").is_none() {
        failures.push("the firmware reported no alarm counters".into());
    }
    // One status line per logged event, plus the firmware's `END` line.
    let events_fw = flown
        .texts
        .iter()
        .filter(|(_, t)| !t.starts_with("END "))
        .count();
    if events_fw != local.texts.len() {
        failures.push(format!(
            "{events_fw} events in the loop, {} in the pure-host simulation",
            local.texts.len()
        ));
    }
    if let Some(cut) = cut_at {
        check_cut_link(cut, &flown, &report, &mut failures);
    }
    if !failures.is_empty() {
        bail!("firmware-test failed:\n  {}", failures.join("\n  "));
    }
    eprintln!("firmware-test: PASS");
    Ok(())
}

/// What a link cut at `cut` s must show: the firmware stepped alone exactly as often as the
/// host expected, the core declared the link lost, and then acted on it (return or hold).
fn check_cut_link(cut: f64, flown: &Flight, report: &Report, failures: &mut Vec<String>) {
    let fw_silent = report.number("end", "silent_steps");
    eprintln!(
        "  link cut at {cut:.2} s: {} steps without a position (firmware counted {})",
        flown.silent_steps,
        fw_silent.map_or_else(|| "?".into(), |n| n.to_string())
    );
    if flown.silent_steps == 0 {
        failures.push(format!(
            "link cut at {cut} s but the flight ended before the firmware's position timeout"
        ));
    }
    if fw_silent != Some(flown.silent_steps) {
        failures.push(format!(
            "the firmware ran {fw_silent:?} steps without a position, the host expected {}",
            flown.silent_steps
        ));
    }
    let lost = flown
        .texts
        .iter()
        .position(|(_, t)| t.contains("link lost"));
    match lost {
        None => failures.push("the link was cut but the core never declared it lost".into()),
        Some(i) => {
            let acted = flown.texts[i..]
                .iter()
                .any(|(_, t)| t.contains(">Return") || t.contains(">Hold"));
            if !acted {
                failures
                    .push("the core declared the link lost but neither returned nor held".into());
            }
        }
    }
}

fn print_verdict(
    flown: &Flight,
    local: &Flight,
    diff: &fil::TrackDifference,
    round_trips: &[Duration],
    report: &Report,
    period: f64,
) {
    eprintln!(
        "  route completed: {} ({:?} after {} steps = {:.2} s of mission time)",
        if flown.completed() { "yes" } else { "NO" },
        flown.final_state,
        flown.steps,
        flown.steps as f64 * period
    );
    eprintln!(
        "  minimum clearance to the true obstacles: {:.2} m (pure host: {:.2} m)",
        flown.min_clearance, local.min_clearance
    );
    eprintln!(
        "  alarms: margin steps {} (max {}), conflict steps {}, lost-link steps {}; {} status lines",
        report.value("alarms", "margin_steps").unwrap_or("?"),
        report.value("alarms", "margin_max").unwrap_or("?"),
        report.value("alarms", "conflict_steps").unwrap_or("?"),
        report.value("alarms", "lost_link_steps").unwrap_or("?"),
        flown.texts.len()
    );
    eprintln!(
        "  track vs pure-host simulation of the same blob and seed: max |dp| = {:.6} m, max |du| = {:.6} m/s over {} / {} steps (tolerance {TRACK_TOLERANCE_M} m)",
        diff.max_position, diff.max_setpoint, diff.steps.0, diff.steps.1
    );
    if let (Some(mean), Some(min), Some(max), Some(ipt)) = (
        report.number("step_ticks", "mean"),
        report.number("step_ticks", "min"),
        report.number("step_ticks", "max"),
        report.number("step_ticks", "insns_per_tick"),
    ) {
        eprintln!(
            "  control step cost (QEMU -icount shift=0, SysTick at 25 MHz): mean {} / min {} / max {} instructions",
            mean * ipt,
            min * ipt,
            max * ipt
        );
    }
    let mut rt = round_trips.to_vec();
    rt.sort();
    let mean = if rt.is_empty() {
        Duration::ZERO
    } else {
        rt.iter().sum::<Duration>() / rt.len() as u32
    };
    eprintln!(
        "  FIL round trip per step: mean {:.3} ms, p50 {:.3} ms, p99 {:.3} ms, max {:.3} ms; wall time {:.2} s for {:.2} s flown",
        mean.as_secs_f64() * 1e3,
        percentile(&rt, 0.5).as_secs_f64() * 1e3,
        percentile(&rt, 0.99).as_secs_f64() * 1e3,
        rt.last().copied().unwrap_or_default().as_secs_f64() * 1e3,
        flown.wall.as_secs_f64(),
        flown.steps as f64 * period
    );
}

/// `cargo xtask panic-check [ELF]` / `size-check [ELF]`: the ELF of the last build by default
/// (built with an empty blob first if there is none).
pub fn elf_task(args: &[String]) -> Result<PathBuf> {
    match args.first() {
        Some(p) => Ok(PathBuf::from(p)),
        None => {
            let path = elf_path();
            if !path.exists() {
                crate::run(
                    crate::cargo()
                        .args(["build", "-p", "sortie-firmware", "--target", MCU_TARGET])
                        .args(["--profile", "firmware"]),
                )?;
            }
            Ok(path)
        }
    }
}
