//! The memory every core block keeps between steps: `size_of` of each state
//! type for one axis and six, in `f32` and `f64`, and the check that
//! BENCHMARKS.md shows the current table.
//!
//! `cargo test --test state_sizes -- --nocapture` prints the table. The
//! sizes are those of a 64-bit target (`usize` counters and indices are 8
//! bytes there, 4 on a Cortex-M), so the check runs on 64-bit targets only.

use std::mem::size_of;

use forcectl::adapt::Adaptive;
use forcectl::filter::{LowPass, StateVariableFilter};
use forcectl::{
    AdaptiveGain, AxisLink, BiasCalibration, Conditioner, CrossCheck, DelayLine, ForceController, Guard, IncrementalPi,
    Interpolator, Limiter, OuterLaw, PhaseMachine, Scalar, Selection, StiffnessEstimator, TaskController, TickMonitor,
    ToolGravity, ToolIdentification,
};

/// Capacity of the main → axis exchange in the table (set-points in flight).
const CAP: usize = 4;

/// `(type, size)` of every state type for scalar `T` and `N` axes (and `N`
/// sensor channels).
fn sizes<T: Scalar, const N: usize>() -> Vec<(&'static str, usize)> {
    vec![
        ("`OuterLaw` (P … PIV, P+FF)", size_of::<OuterLaw<T, N>>()),
        ("`IncrementalPi`", size_of::<IncrementalPi<T, N>>()),
        ("`Limiter`", size_of::<Limiter<T, N>>()),
        ("`LowPass`", size_of::<LowPass<T, N>>()),
        ("`StateVariableFilter`", size_of::<StateVariableFilter<T, N>>()),
        ("`StiffnessEstimator`", size_of::<StiffnessEstimator<T, N>>()),
        ("`AdaptiveGain`", size_of::<AdaptiveGain<T, N>>()),
        ("`Adaptive<OuterLaw>`", size_of::<Adaptive<T, OuterLaw<T, N>, N>>()),
        ("`Adaptive<IncrementalPi>`", size_of::<Adaptive<T, IncrementalPi<T, N>, N>>()),
        ("`Conditioner` (M = N channels)", size_of::<Conditioner<T, N>>()),
        ("`CrossCheck` (M = N channels)", size_of::<CrossCheck<T, N>>()),
        ("`Selection` (M = N)", size_of::<Selection<N, N>>()),
        ("`Guard`", size_of::<Guard<T, N>>()),
        ("`Interpolator`", size_of::<Interpolator<T, N>>()),
        ("`DelayLine` (CAP = 4)", size_of::<DelayLine<T, N, CAP>>()),
        ("`AxisLink` (CAP = 4)", size_of::<AxisLink<T, N, CAP>>()),
        (
            "`ForceController<Adaptive<OuterLaw>>` (M = N)",
            size_of::<ForceController<T, Adaptive<T, OuterLaw<T, N>, N>, N, N>>(),
        ),
        (
            "`ForceController<Adaptive<IncrementalPi>>` (M = N)",
            size_of::<ForceController<T, Adaptive<T, IncrementalPi<T, N>, N>, N, N>>(),
        ),
        (
            "`TaskController<Adaptive<OuterLaw>>` (M = N)",
            size_of::<TaskController<T, Adaptive<T, OuterLaw<T, N>, N>, N, N>>(),
        ),
        (
            "`TaskController<Adaptive<IncrementalPi>>` (M = N)",
            size_of::<TaskController<T, Adaptive<T, IncrementalPi<T, N>, N>, N, N>>(),
        ),
        ("`BiasCalibration` (M = N)", size_of::<BiasCalibration<T, N>>()),
        ("`ToolGravity` (no N)", size_of::<ToolGravity<T>>()),
        ("`ToolIdentification` (no N)", size_of::<ToolIdentification<T>>()),
        ("`PhaseMachine` (no N)", size_of::<PhaseMachine<T>>()),
        ("`TickMonitor` (no T, no N)", size_of::<TickMonitor>()),
    ]
}

/// The Markdown table of BENCHMARKS.md.
fn table() -> String {
    let cols = [sizes::<f32, 1>(), sizes::<f32, 6>(), sizes::<f64, 1>(), sizes::<f64, 6>()];
    let mut out =
        String::from("| state type | f32, N = 1 | f32, N = 6 | f64, N = 1 | f64, N = 6 |\n|---|--:|--:|--:|--:|\n");
    for (i, (name, _)) in cols[0].iter().enumerate() {
        let cells: Vec<String> = cols.iter().map(|c| format!("{} B", c[i].1)).collect();
        out.push_str(&format!("| {name} | {} |\n", cells.join(" | ")));
    }
    out
}

#[cfg(target_pointer_width = "64")]
#[test]
fn benchmarks_md_shows_the_current_state_sizes() {
    let table = table();
    println!("{table}");
    let md = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/BENCHMARKS.md")).unwrap();
    assert!(
        md.contains(&table),
        "BENCHMARKS.md's size table is not the current one; \
         `cargo test --test state_sizes -- --nocapture` prints it:\n{table}"
    );
}
