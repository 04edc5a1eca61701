//! Checks of the release firmware ELF: no panic paths, and the RAM and flash budgets.
//!
//! Both read the ELF with the `object` crate (no binutils needed); the panic check also reads
//! its DWARF line tables (`addr2line`) to say which source line each call site comes from.

use std::path::Path;

use anyhow::{Context, Result, bail};
use object::{Object, ObjectSection, ObjectSymbol, SectionFlags, SymbolKind};
use sortie_core::config::MAX_BLOB_BYTES;

/// The RAM budget of an STM32F4-class MCU (also `memory.x`'s RAM length), bytes.
pub const RAM_BUDGET: u64 = 192 * 1024;
/// The flash budget (also `memory.x`'s FLASH length), bytes.
pub const FLASH_BUDGET: u64 = 1024 * 1024;
/// Start of RAM on the board: sections below are in flash.
const RAM_ORIGIN: u64 = 0x2000_0000;

/// Symbol-name fragments of the functions through which Rust code panics. The mangled names
/// contain the identifiers verbatim, so a substring test finds them.
const PANIC_ENTRY_POINTS: &[&str] = &[
    // core::panicking::*, panic_bounds_check, panic_fmt, panic_const_*, panic_nounwind,
    // cell::panic_already_borrowed, ... and any crate's own `panic` helpers.
    "panic",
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
