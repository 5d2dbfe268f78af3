//! Comparing two traces of the scenario, signal by signal.
#![allow(dead_code, unreachable_pub)]

use forcectl_firmware::scenario::Record;

/// The four compared signals of a [`Record`], with their units.
pub const SIGNALS: [&str; 4] = ["force F (N)", "command q_d (rad)", "estimate K̂_se (N/rad)", "gain K_f (rad/N)"];

/// The signals of a record, widened to `f64` (exact for `f32`).
pub fn signals<T: Copy + Into<f64>>(r: &Record<T>) -> [f64; 4] {
    [r.force.into(), r.command.into(), r.stiffness.into(), r.gain.into()]
}

/// Per signal: the largest `|a − b|` over the run and the largest `|b|` (the
/// signal's full scale in `b`). Panics unless both runs have the same ticks.
pub fn max_differences<A, B>(a: &[Record<A>], b: &[Record<B>]) -> [(f64, f64); 4]
where
    A: Copy + Into<f64>,
    B: Copy + Into<f64>,
{
    assert_eq!(a.len(), b.len(), "the runs have different lengths");
    let mut out = [(0.0, 0.0); 4];
    for (ra, rb) in a.iter().zip(b) {
        assert_eq!(ra.tick, rb.tick, "the runs are not aligned");
        for ((d, scale), (x, y)) in out.iter_mut().zip(signals(ra).into_iter().zip(signals(rb))) {
            *d = f64::max(*d, (x - y).abs());
            *scale = f64::max(*scale, y.abs());
        }
    }
    out
}

/// The relative tolerance of an `f32` run against the `f64` run: `1e-4` of
/// each signal's full scale. Single precision resolves `6e-8` of a value;
/// the loop amplifies the rounding most at the estimator's first update
/// after the stiffness step (`4e-5` of full scale on the gain, measured),
/// and this leaves a margin of 2.5 above that.
pub const F32_VS_F64: f64 = 1e-4;

/// Asserts that `a` follows `reference` within `rel` of each signal's full
/// scale; returns the differences for reporting.
pub fn assert_close<A, B>(what: &str, a: &[Record<A>], reference: &[Record<B>], rel: f64) -> [(f64, f64); 4]
where
    A: Copy + Into<f64>,
    B: Copy + Into<f64>,
{
    let diffs = max_differences(a, reference);
    for (name, (d, scale)) in SIGNALS.iter().zip(diffs) {
        assert!(d <= rel * scale, "{what}: {name} differs by {d:e}, more than {rel:e} of its full scale {scale}");
    }
    diffs
}
