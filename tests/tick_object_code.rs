//! The whole main tick and axis tick as the Cortex-M4F runs them: the
//! machine code of `benches/tick-size` built for `thumbv7em-none-eabihf` in
//! release, read from its object file.
//!
//! Claim: no instruction reachable from a tick calls into a panic. Every
//! function the ticks call inside the crate is followed through its
//! relocations (the calls and the addresses it loads); every symbol that is
//! reached and not defined there (the compiler's runtime, `core`) is an
//! external callee, and none of them may be a panic entry point
//! (`core::panicking::*`, `panic_bounds_check`, …). A bounds check the
//! optimiser could not remove, an `unwrap`, an overflow check or an
//! `assert!` on the tick would show up as one.
//!
//! The code size of each tick (its function and everything it reaches in
//! the crate) is printed for BENCHMARKS.md:
//! `cargo test --test tick_object_code -- --ignored --nocapture`.
//!
//! The object is built by `./scripts/test` (`cargo build -p
//! forcectl-tick-size --release --target thumbv7em-none-eabihf`) before it
//! runs this test; a plain `cargo test` does not build it, so the test is
//! ignored there and fails, saying what to build, when the object is missing.

use std::collections::{BTreeMap, BTreeSet};
use std::path::PathBuf;

use object::read::archive::ArchiveFile;
use object::{Object, ObjectSection, ObjectSymbol, RelocationTarget, SymbolIndex};

/// The ticks of `benches/tick-size`.
const TICKS: [&str; 5] = ["main_tick", "axis_tick", "main_tick_1", "axis_tick_1", "task_tick"];

fn rlib() -> PathBuf {
    let target = std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target"));
    target.join("thumbv7em-none-eabihf/release/libforcectl_tick_size.rlib")
}

/// `forcectl_tick_size::<name>` in the legacy mangling rustc uses.
fn is_tick(mangled: &str, name: &str) -> bool {
    mangled.starts_with("_ZN18forcectl_tick_size") && mangled.contains(&format!("{}{name}17h", name.len()))
}

/// What one tick reaches: its functions in the crate with their sizes, and
/// the symbols outside it.
struct Reach {
    local: BTreeMap<String, u64>,
    external: BTreeSet<String>,
}

fn reach(obj: &object::File<'_>, root: SymbolIndex) -> Reach {
    // The symbols each section refers to through its relocations.
    let mut refs: BTreeMap<usize, Vec<SymbolIndex>> = BTreeMap::new();
    for section in obj.sections() {
        for (_, r) in section.relocations() {
            if let RelocationTarget::Symbol(s) = r.target() {
                refs.entry(section.index().0).or_default().push(s);
            }
        }
    }
    let mut out = Reach { local: BTreeMap::new(), external: BTreeSet::new() };
    let mut todo = vec![root];
    let mut seen = BTreeSet::new();
    while let Some(idx) = todo.pop() {
        if !seen.insert(idx.0) {
            continue;
        }
        let sym = obj.symbol_by_index(idx).expect("a relocation names a symbol of the object");
        let name = sym.name().unwrap_or("?").to_string();
        match sym.section_index() {
            Some(section) if !sym.is_undefined() => {
                if sym.kind() == object::SymbolKind::Text {
                    out.local.insert(name, sym.size());
                }
                // A section symbol or a function: follow what its section refers to.
                todo.extend(refs.get(&section.0).into_iter().flatten().copied());
            }
            _ => {
                out.external.insert(name);
            }
        }
    }
    out
}

#[test]
#[ignore = "needs benches/tick-size built for thumbv7em-none-eabihf (./scripts/test builds it and runs this)"]
fn the_cortex_m4f_ticks_have_no_path_to_a_panic() {
    let path = rlib();
    let data = std::fs::read(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; build it first with `cargo build -p forcectl-tick-size --release --target \
             thumbv7em-none-eabihf`",
            path.display()
        )
    });
    let archive = ArchiveFile::parse(&*data).expect("an rlib is an ar archive");
    let mut found = BTreeMap::new();
    for member in archive.members() {
        let member = member.expect("archive member");
        if !member.name().ends_with(b".o") {
            continue;
        }
        // Copied out of the archive: the ELF reader needs its headers aligned.
        let bytes = member.data(&*data).expect("member data").to_vec();
        let obj = object::File::parse(&*bytes).expect("an ELF object");
        assert_eq!(obj.architecture(), object::Architecture::Arm, "built for the Cortex-M4F");
        for sym in obj.symbols() {
            let Ok(name) = sym.name() else { continue };
            let Some(tick) = TICKS.iter().find(|t| is_tick(name, t)) else { continue };
            if sym.is_undefined() {
                continue;
            }
            let r = reach(&obj, sym.index());
            let panics: Vec<&String> = r.external.iter().filter(|n| n.contains("panic")).collect();
            assert!(panics.is_empty(), "{tick} can reach a panic through {panics:?}");
            let bytes: u64 = r.local.values().sum();
            println!(
                "{tick}: {bytes} bytes of Thumb-2 code in {} functions {:?}; calls outside the crate: {:?}",
                r.local.len(),
                r.local,
                r.external
            );
            found.insert(*tick, bytes);
        }
    }
    assert_eq!(found.len(), TICKS.len(), "ticks found in {}: {:?}", path.display(), found.keys());
    // The one-axis ticks are smaller than the six-axis ones: the object is
    // the ticks' and the sizes mean what the table says.
    assert!(found["main_tick_1"] < found["main_tick"] && found["axis_tick_1"] <= found["axis_tick"], "{found:?}");
}
