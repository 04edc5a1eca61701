//! Firmware tasks: build with a blob, check the release ELF (no panic paths; RAM and flash
//! budgets), and fly it in QEMU against the simulator (firmware in the loop).
//!
//! * `cargo xtask firmware-test [--blob FILE] [--seed N] [--timeout SECS]` — builds the firmware
//!   with a mission blob (default: the demo mission of `sortie_sim::fil::demo`), runs the panic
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
use object::{Object, ObjectSection, ObjectSymbol, SectionFlags, SymbolKind};
use sortie_core::config::MAX_BLOB_BYTES;
use sortie_core::mission::{self, Mission};
use sortie_sim::fil::{self, Firmware, Flight, InProcess};
use sortie_sim::{SimConfig, World};

use crate::ci::MCU_TARGET;

/// The RAM budget of an STM32F4-class MCU (also `memory.x`'s RAM length), bytes.
pub const RAM_BUDGET: u64 = 192 * 1024;
/// The flash budget (also `memory.x`'s FLASH length), bytes.
pub const FLASH_BUDGET: u64 = 1024 * 1024;
/// Start of RAM on the board: sections below are in flash.
const RAM_ORIGIN: u64 = 0x2000_0000;
/// The firmware's track must match the pure-host track to within this, metres, at every step.
pub const TRACK_TOLERANCE_M: f64 = 0.01;

fn workspace_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .map_or_else(|| PathBuf::from("."), Path::to_path_buf)
}

fn out_dir() -> Result<PathBuf> {
    let d = workspace_root().join("target").join("fil");
    std::fs::create_dir_all(&d).with_context(|| format!("creating {}", d.display()))?;
    Ok(d)
}

/// Path of the release firmware ELF.
pub fn elf_path() -> PathBuf {
    workspace_root()
        .join("target")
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
            .env("SORTIE_BLOB", &blob),
    )?;
    Ok(elf_path())
}

// ---------------------------------------------------------------------------------------------
// ELF checks

/// Symbol-name fragments of the functions through which Rust code panics. The mangled names
/// contain the identifiers verbatim, so a substring test finds them.
const PANIC_ENTRY_POINTS: &[&str] = &[
    "panicking",
    "panic_bounds_check",
    "unwrap_failed",
    "expect_failed",
    "slice_index_fail",
    "slice_end_index_len_fail",
    "slice_start_index_len_fail",
    "slice_index_order_fail",
    "len_mismatch_fail",
    "str_index_overflow_fail",
    "slice_error_fail",
    "assert_failed",
    "panic_fmt",
    "panic_const",
    "rust_begin_unwind",
];

/// Result of the panic check.
#[derive(Debug)]
pub struct PanicReport {
    /// Panic entry points linked into the ELF (name, address).
    pub entry_points: Vec<(String, u64)>,
    /// Direct calls / branches to them: (caller, call site address, callee).
    pub call_sites: Vec<(String, u64, String)>,
    /// The panic handler's own symbol, if linked.
    pub handler: Option<String>,
}

/// Finds every panic entry point linked into `elf` and every `BL`/`B.W` that targets one.
///
/// A panic path costs a call to one of these functions, and the linker (with `--gc-sections` and
/// LTO) keeps only what is referenced: an ELF without them has no reachable panic. The call-site
/// scan decodes every Thumb-2 `BL` / `B.W` in `.text` to say who would call them.
pub fn panic_check(elf: &Path) -> Result<PanicReport> {
    let data = std::fs::read(elf).with_context(|| format!("reading {}", elf.display()))?;
    let file = object::File::parse(&*data).with_context(|| format!("parsing {}", elf.display()))?;
    let mut functions: Vec<(u64, u64, String)> = Vec::new();
    let mut entry_points = Vec::new();
    let mut handler = None;
    for sym in file.symbols() {
        if sym.kind() != SymbolKind::Text {
            continue;
        }
        let Ok(name) = sym.name() else { continue };
        let addr = sym.address() & !1; // Thumb bit
        functions.push((addr, sym.size(), name.to_owned()));
        // The `#[panic_handler]` function of firmware/src/main.rs is `panic`.
        if name.contains("rust_begin_unwind") {
            handler = Some(name.to_owned());
            continue;
        }
        if PANIC_ENTRY_POINTS.iter().any(|p| name.contains(p)) {
            entry_points.push((name.to_owned(), addr));
        }
    }
    functions.sort();
    let mut call_sites = Vec::new();
    if let Some(text) = file.section_by_name(".text") {
        let base = text.address();
        let bytes = text.data()?;
        let targets: Vec<(u64, &str)> =
            entry_points.iter().map(|(n, a)| (*a, n.as_str())).collect();
        let mut i = 0;
        while i + 4 <= bytes.len() {
            let hw1 = u32::from(u16::from_le_bytes([bytes[i], bytes[i + 1]]));
            let hw2 = u32::from(u16::from_le_bytes([bytes[i + 2], bytes[i + 3]]));
            // BL (T1): 11110 S imm10 | 11 J1 1 J2 imm11; B.W (T4): 11110 S imm10 | 10 J1 1 J2 imm11.
            if hw1 >> 11 == 0b11110 && (hw2 >> 14) & 0b10 == 0b10 && (hw2 >> 12) & 1 == 1 {
                let s = (hw1 >> 10) & 1;
                let j1 = (hw2 >> 13) & 1;
                let j2 = (hw2 >> 11) & 1;
                let i1 = !(j1 ^ s) & 1;
                let i2 = !(j2 ^ s) & 1;
                let imm = (s << 24)
                    | (i1 << 23)
                    | (i2 << 22)
                    | ((hw1 & 0x3FF) << 12)
                    | ((hw2 & 0x7FF) << 1);
                let offset = ((imm << 7) as i32) >> 7; // sign-extend 25 bits
                let site = base + i as u64;
                let target = (site as i64 + 4 + i64::from(offset)) as u64;
                if let Some((_, callee)) = targets.iter().find(|(a, _)| *a == target) {
                    let caller = functions
                        .iter()
                        .rfind(|(a, size, _)| *a <= site && site < a + (*size).max(1))
                        .map_or("?", |(_, _, n)| n.as_str());
                    // The panic machinery calling itself is not a panic path into it.
                    if !PANIC_ENTRY_POINTS.iter().any(|p| caller.contains(p))
                        && Some(caller) != handler.as_deref()
                    {
                        call_sites.push((caller.to_owned(), site, (*callee).to_owned()));
                    }
                }
            }
            i += 2;
        }
    }
    Ok(PanicReport {
        entry_points,
        call_sites,
        handler,
    })
}

/// Prints the panic check and fails if any panic entry point is linked.
pub fn panic_check_task(elf: &Path) -> Result<()> {
    let r = panic_check(elf)?;
    eprintln!("panic check of {}:", elf.display());
    eprintln!(
        "  panic handler linked: {}",
        r.handler.as_deref().unwrap_or("no (nothing references it)")
    );
    let lines = addr2line::Loader::new(elf).ok();
    for (caller, site, callee) in &r.call_sites {
        eprintln!("  call site {site:#010x} in {caller}\n    -> {callee}");
        // The inlined frames at the call site say which source line panics. A call shared by
        // several panics (line 0) is explained by the nearest located instruction before it.
        let located = |a: u64| {
            lines
                .as_ref()
                .and_then(|l| l.find_location(a).ok().flatten())
                .is_some_and(|l| l.line.unwrap_or(0) > 0)
        };
        let probe = (0..64u64)
            .map(|k| site.saturating_sub(2 * k))
            .find(|a| located(*a))
            .unwrap_or(*site);
        if probe != *site {
            eprintln!("    (call shared by several paths; nearest located code at {probe:#010x})");
        }
        if let Some(frames) = lines.as_ref().and_then(|l| l.find_frames(probe).ok()) {
            let mut frames = frames;
            while let Ok(Some(f)) = frames.next() {
                let func = f
                    .function
                    .as_ref()
                    .and_then(|n| n.demangle().ok().map(|d| d.into_owned()))
                    .unwrap_or_default();
                let at = f
                    .location
                    .map(|l| format!("{}:{}", l.file.unwrap_or("?"), l.line.unwrap_or(0)))
                    .unwrap_or_default();
                eprintln!("       at {func} ({at})");
            }
        }
    }
    if !r.entry_points.is_empty() {
        for (n, a) in &r.entry_points {
            eprintln!("  panic entry point linked: {n} at {a:#010x}");
        }
        bail!(
            "{} panic entry point(s) and {} call site(s) in the firmware",
            r.entry_points.len(),
            r.call_sites.len()
        );
    }
    eprintln!(
        "  no panic entry point ({} names checked) and no call site",
        PANIC_ENTRY_POINTS.len()
    );
    Ok(())
}

/// Section sizes of the ELF that the budgets count.
#[derive(Debug, Clone, Copy, Default)]
pub struct Sizes {
    /// `.vector_table` + `.text`.
    pub text: u64,
    /// `.rodata`.
    pub rodata: u64,
    /// `.mission_blob`.
    pub blob: u64,
    /// `.data` (in RAM, and its initial values in flash).
    pub data: u64,
    /// `.bss` + `.uninit`.
    pub bss: u64,
}

impl Sizes {
    /// Flash: code, constants, the blob and `.data`'s load image.
    pub fn flash(&self) -> u64 {
        self.text + self.rodata + self.blob + self.data
    }

    /// Flash with the largest blob the core accepts instead of the linked one.
    pub fn flash_at_capacity(&self) -> u64 {
        self.text + self.rodata + MAX_BLOB_BYTES as u64 + self.data
    }

    /// Static RAM.
    pub fn ram_static(&self) -> u64 {
        self.data + self.bss
    }
}

/// Reads the section sizes of `elf`.
pub fn sizes(elf: &Path) -> Result<Sizes> {
    let data = std::fs::read(elf).with_context(|| format!("reading {}", elf.display()))?;
    let file = object::File::parse(&*data).with_context(|| format!("parsing {}", elf.display()))?;
    let mut s = Sizes::default();
    for sec in file.sections() {
        let alloc = matches!(sec.flags(), SectionFlags::Elf { sh_flags } if sh_flags & u64::from(object::elf::SHF_ALLOC) != 0);
        if !alloc {
            continue;
        }
        let size = sec.size();
        match sec.name().unwrap_or("") {
            ".vector_table" | ".text" => s.text += size,
            ".rodata" => s.rodata += size,
            ".mission_blob" => s.blob += size,
            ".data" => s.data += size,
            ".bss" | ".uninit" => s.bss += size,
            other if sec.address() < RAM_ORIGIN && size > 0 => {
                eprintln!("  note: flash section {other} of {size} B counted as text");
                s.text += size;
            }
            other if size > 0 => {
                eprintln!("  note: RAM section {other} of {size} B counted as bss");
                s.bss += size;
            }
            _ => {}
        }
    }
    Ok(s)
}

/// Prints the size check and fails if a budget is exceeded. `stack` is the measured stack
/// high-water mark, when a run measured it.
pub fn size_check(elf: &Path, stack: Option<u64>) -> Result<Sizes> {
    let s = sizes(elf)?;
    eprintln!("size check of {}:", elf.display());
    eprintln!(
        "  flash: .text {} + .rodata {} + blob {} + .data {} = {} B of {} B ({:.1} %)",
        s.text,
        s.rodata,
        s.blob,
        s.data,
        s.flash(),
        FLASH_BUDGET,
        100.0 * s.flash() as f64 / FLASH_BUDGET as f64
    );
    eprintln!(
        "  flash with a blob at capacity ({MAX_BLOB_BYTES} B): {} B",
        s.flash_at_capacity()
    );
    let ram = s.ram_static() + stack.unwrap_or(0);
    match stack {
        Some(st) => eprintln!(
            "  RAM: .data {} + .bss {} + stack high-water {} = {} B of {} B ({:.1} %)",
            s.data,
            s.bss,
            st,
            ram,
            RAM_BUDGET,
            100.0 * ram as f64 / RAM_BUDGET as f64
        ),
        None => eprintln!(
            "  RAM: .data {} + .bss {} = {} B static of {} B (stack measured by firmware-test)",
            s.data, s.bss, ram, RAM_BUDGET
        ),
    }
    if s.flash() > FLASH_BUDGET || s.flash_at_capacity() > FLASH_BUDGET {
        bail!("flash budget of {FLASH_BUDGET} B exceeded");
    }
    if ram > RAM_BUDGET {
        bail!("RAM budget of {RAM_BUDGET} B exceeded ({ram} B)");
    }
    Ok(s)
}

// ---------------------------------------------------------------------------------------------
// Firmware in the loop

/// Options of `firmware-test`.
#[derive(Debug, Clone)]
pub struct TestOptions {
    /// Blob to fly; `None`: the demo mission.
    pub blob: Option<PathBuf>,
    /// Seed of the simulation (GPS error).
    pub seed: u64,
    /// Wall-time limit of the whole QEMU run.
    pub timeout: Duration,
}

impl TestOptions {
    fn parse(args: &[String]) -> Result<Self> {
        let mut o = Self {
            blob: None,
            seed: 1,
            timeout: Duration::from_secs(300),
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
                "--seed" => {
                    o.seed = value("--seed")?.parse().context("--seed: not an integer")?;
                }
                "--timeout" => {
                    let s: u64 = value("--timeout")?
                        .parse()
                        .context("--timeout: not a number of seconds")?;
                    o.timeout = Duration::from_secs(s);
                }
                other => bail!(
                    "firmware-test: unknown argument {other:?} (usage: firmware-test [--blob FILE] [--seed N] [--timeout SECS])"
                ),
            }
        }
        Ok(o)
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
            // One virtual nanosecond per instruction: SysTick then counts instructions.
            .args(["-icount", "shift=0,align=off,sleep=off"])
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
    match &o.blob {
        Some(path) => {
            let bytes =
                std::fs::read(path).with_context(|| format!("reading blob {}", path.display()))?;
            let m = mission::decode(&bytes).map_err(|e| {
                anyhow::anyhow!("blob {}: rejected by the core: {e}", path.display())
            })?;
            // A planned blob carries the roadmap but not the buildings: without a world the
            // clearance figure is the world's cap (reported as such).
            Ok((
                path.clone(),
                bytes,
                m,
                World::empty(),
                format!("blob {}", path.display()),
            ))
        }
        None => {
            let (m, world) = fil::demo();
            let mut buf = vec![0u8; MAX_BLOB_BYTES];
            let n = mission::encode(&m, &mut buf).map_err(|e| anyhow::anyhow!("demo blob: {e}"))?;
            buf.truncate(n);
            let path = out_dir()?.join("demo.blob");
            std::fs::write(&path, &buf).with_context(|| format!("writing {}", path.display()))?;
            Ok((
                path,
                buf,
                m,
                world,
                "demo mission (sortie_sim::fil::demo)".into(),
            ))
        }
    }
}

fn percentile(sorted: &[Duration], q: f64) -> Duration {
    if sorted.is_empty() {
        return Duration::ZERO;
    }
    let i = ((sorted.len() - 1) as f64 * q).round() as usize;
    sorted[i.min(sorted.len() - 1)]
}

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
    let flown = fil::fly(&m, &world, &config, &mut fw, o.timeout);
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
        failures.push(format!("route not completed: {:?}", flown.final_state));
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
    if !failures.is_empty() {
        bail!("firmware-test failed:\n  {}", failures.join("\n  "));
    }
    eprintln!("firmware-test: PASS");
    Ok(())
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
