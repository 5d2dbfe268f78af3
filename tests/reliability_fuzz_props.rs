//! The fuzz targets' claims as bounded property tests, so that plain
//! `cargo test` checks them on every change.
//!
//! The decoding of inputs and the claims are one piece of code, the
//! `forcectl-fuzz` crate's library (`fuzz/src/`), included here as a module:
//! the fuzz targets feed it with libFuzzer's coverage-guided inputs, these
//! tests with proptest's random bytes (shrunk to a minimal failing input on
//! failure). A failure of either is a failure of the same claim; the claims
//! are listed in `fuzz/src/main_tick.rs`, `fuzz/src/task_tick.rs`,
//! `fuzz/src/phase.rs` and `fuzz/src/rrl.rs`, and
//! RELIABILITY.md says what was run and found.
//!
//! Inputs that once failed are kept in `fuzz/regressions/<target>/` and
//! replayed here.

#[path = "../fuzz/src/lib.rs"]
#[allow(dead_code, unreachable_pub)]
mod harness;

use std::path::Path;

use proptest::collection::vec;
use proptest::prelude::*;

/// Inputs up to this length: `N = 6` runs reach a few dozen main ticks,
/// `N = 1` runs a few hundred.
const MAX_INPUT: usize = 4096;

proptest! {
    #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

    /// Conditioning → law → adaptation → guard → timing: no panic, finite
    /// outputs within every limit, estimates within their bounds, axis
    /// set-points within the proven hull of the set-points.
    #[test]
    fn main_tick_claims_hold_for_arbitrary_inputs(data in vec(any::<u8>(), 0..MAX_INPUT)) {
        harness::main_tick::run(&data);
    }

    /// The task tick: no panic, finite outputs, the guard's speed on force
    /// axes in every phase, the law frozen out of charge, a faulted sample
    /// holding the command, a force stop aborting the phases, eq. 1.
    #[test]
    fn task_tick_claims_hold_for_arbitrary_inputs(data in vec(any::<u8>(), 0..MAX_INPUT)) {
        harness::task_tick::run(&data);
    }

    /// The phase machine follows its documented transition and output
    /// tables for any configuration and input.
    #[test]
    fn phase_claims_hold_for_arbitrary_inputs(data in vec(any::<u8>(), 0..MAX_INPUT)) {
        harness::phase::run(&data);
    }

    /// The RRL parser and checker: no panic, errors that point into the
    /// text, parsed values in their documented ranges, case-blind
    /// keywords, checked tasks that obey the cell's rules.
    #[test]
    fn rrl_claims_hold_for_arbitrary_text(data in vec(any::<u8>(), 0..512)) {
        harness::rrl::run(&data);
    }

    /// The robot-link decoders (KUKA RSI, ABB EGM, ATI Net F/T): no panic,
    /// recovery after a refused packet, accepted values finite, the EGM walk
    /// agreeing with prost, RDT records exactly 36 bytes.
    #[test]
    fn link_decoder_claims_hold_for_arbitrary_packets(data in vec(any::<u8>(), 0..600)) {
        harness::link::rsi(&data);
        harness::link::egm(&data);
        harness::link::netft(&data);
    }
}

/// Every input of `fuzz/regressions/<target>/` through its target.
fn replay(target: &str, run: fn(&[u8])) -> usize {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("fuzz/regressions").join(target);
    let Ok(entries) = std::fs::read_dir(&dir) else { return 0 };
    let mut n = 0;
    for entry in entries {
        let path = entry.expect("regression directory entry").path();
        let data = std::fs::read(&path).expect("regression input");
        run(&data);
        n += 1;
    }
    n
}

#[test]
fn fuzz_regression_inputs_still_pass() {
    let n = replay("main_tick", harness::main_tick::run)
        + replay("phase", harness::phase::run)
        + replay("rrl", harness::rrl::run);
    assert!(n > 0, "no regression inputs found under fuzz/regressions");
}

/// Zero bytes decode as plausible values (a valid configuration, which the
/// harness asserts is accepted, and closed-loop main ticks): every law, `N`
/// and scalar (the first byte) runs this way.
#[test]
fn zero_bytes_run_every_law_scalar_and_axis_count() {
    for selector in 0..16u8 {
        let mut data = vec![0u8; 2048];
        data[0] = selector;
        harness::main_tick::run(&data);
        harness::task_tick::run(&data);
        harness::phase::run(&data[..1 + usize::from(selector) * 64]);
    }
}
