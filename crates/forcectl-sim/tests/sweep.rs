//! Sweeps of the force step: every run equals `run_step` of the same
//! scenario bit for bit, whatever the lane padding, the thread count or the
//! plant; errors name the run; cancellation stops the workers.

use forcectl::Rule;
use forcectl_sim::plant::TfPlant;
use forcectl_sim::scenario::{SplitJoint, StepPlant, StepScenario, run_step};
use forcectl_sim::sweep::{
    LANES, RunMetrics, StepRuns, SweepBuffers, SweepControl, SweepError, SweepOptions, Traces, sweep_shape, sweep_step,
    sweep_step_into,
};
use proptest::prelude::*;

/// Parameters of `n` runs spread over stable, oscillating and unstable
/// loops, with limits that act on some of them (deterministic, no RNG).
struct Grid {
    gain: Vec<f64>,
    stiffness: Vec<f64>,
    xi: Vec<f64>,
    force_ref: Vec<f64>,
    max_command: Vec<f64>,
    max_rate: Vec<f64>,
}

impl Grid {
    fn new(n: usize) -> Self {
        let f = |i: usize, a: f64, b: f64, m: usize| a + (b - a) * ((i * 7919) % m) as f64 / (m - 1) as f64;
        Grid {
            gain: (0..n).map(|i| f(i, 0.01, 0.2, 13)).collect(),
            stiffness: (0..n).map(|i| f(i, 100.0, 1000.0, 11)).collect(),
            xi: (0..n).map(|i| f(i, 0.9, 1.0, 5)).collect(),
            force_ref: (0..n).map(|i| f(i, 5.0, 80.0, 7)).collect(),
            max_command: (0..n).map(|i| f(i, 0.5, 100.0, 3)).collect(),
            max_rate: (0..n).map(|i| f(i, 5.0, 1e4, 4)).collect(),
        }
    }

    fn runs(&self) -> StepRuns<'_> {
        StepRuns {
            gain: &self.gain,
            stiffness: &self.stiffness,
            xi: &self.xi,
            force_ref: &self.force_ref,
            max_command: &self.max_command,
            max_rate: &self.max_rate,
        }
    }

    fn scenario(&self, base: &StepScenario, i: usize) -> StepScenario {
        StepScenario {
            gain: self.gain[i],
            stiffness: self.stiffness[i],
            xi: self.xi[i],
            force_ref: self.force_ref[i],
            max_command: self.max_command[i],
            max_rate: self.max_rate[i],
            ..base.clone()
        }
    }
}

fn metrics_of(r: &forcectl_sim::scenario::StepResult) -> RunMetrics {
    RunMetrics {
        rise_time: r.metrics.rise_time.unwrap_or(f64::NAN),
        overshoot_pct: r.metrics.overshoot_pct,
        settling_time: r.metrics.settling_time.unwrap_or(f64::NAN),
        steady_state_error: r.metrics.steady_state_error,
        peak: r.metrics.peak,
        max_force: r.max_force,
        contact_losses: r.contact_losses,
    }
}

/// Bitwise equality, NaN equal to NaN.
fn same(a: f64, b: f64) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

fn same_metrics(a: &RunMetrics, b: &RunMetrics) -> bool {
    same(a.rise_time, b.rise_time)
        && same(a.overshoot_pct, b.overshoot_pct)
        && same(a.settling_time, b.settling_time)
        && same(a.steady_state_error, b.steady_state_error)
        && same(a.peak, b.peak)
        && same(a.max_force, b.max_force)
        && a.contact_losses == b.contact_losses
}

fn assert_matches_single_runs(base: &StepScenario, grid: &Grid, threads: usize) {
    let out =
        sweep_step(base, &grid.runs(), SweepOptions { threads, ..Default::default() }, &SweepControl::new()).unwrap();
    let n = grid.gain.len();
    assert_eq!(out.runs, n);
    for i in 0..n {
        let single = run_step(&grid.scenario(base, i)).unwrap();
        let force = single.trace.column("force_n").unwrap();
        assert_eq!(out.samples, force.len());
        let row = &out.force[i * out.samples..(i + 1) * out.samples];
        let first_diff = row.iter().zip(force).position(|(a, b)| !same(*a, *b));
        assert_eq!(first_diff, None, "run {i}: trace differs from run_step");
        assert!(same_metrics(&out.metrics[i], &metrics_of(&single)), "run {i}: {:?}", out.metrics[i]);
    }
}

#[test]
fn every_run_equals_run_step_bit_for_bit_with_a_padded_last_batch() {
    // 2 full batches and a partial one; unstable loops (K_f K_se well above
    // the critical 0.2244 × 350) bounce off the surface and hit the limits.
    let n = 2 * LANES + 5;
    let grid = Grid::new(n);
    let base = StepScenario { duration_ns: 2_000_000_000, ..StepScenario::riko106() };
    assert_matches_single_runs(&base, &grid, 2);
    let out = sweep_step(&base, &grid.runs(), SweepOptions::default(), &SweepControl::new()).unwrap();
    assert!(out.metrics.iter().any(|m| m.contact_losses > 0), "the grid should contain bouncing runs");
    assert!(out.metrics.iter().any(|m| m.settling_time.is_finite()), "and settling ones");
}

#[test]
fn one_thread_and_two_threads_give_the_same_results() {
    let grid = Grid::new(3 * LANES);
    let base = StepScenario { duration_ns: 1_000_000_000, ..StepScenario::riko106() };
    let run = |threads| {
        sweep_step(&base, &grid.runs(), SweepOptions { threads, ..Default::default() }, &SweepControl::new()).unwrap()
    };
    let (one, two) = (run(1), run(2));
    assert!(one.force.iter().zip(&two.force).all(|(a, b)| same(*a, *b)));
    assert!(one.metrics.iter().zip(&two.metrics).all(|(a, b)| same_metrics(a, b)));
}

#[test]
fn another_plant_order_and_a_plant_with_a_longer_delay() {
    // A second-order plant and the printed G(z) followed by one more delay
    // (order 5): the batched state update handles any order.
    let second = TfPlant::new(&[0.0, 0.05, 0.02], &[1.0, -1.2, 0.4], 10_000_000).unwrap();
    let delayed = TfPlant::from_tf(&TfPlant::riko106().tf().delayed(1)).unwrap();
    for plant in [second, delayed] {
        let base = StepScenario { plant: StepPlant::Tf(plant), duration_ns: 1_000_000_000, ..StepScenario::riko106() };
        assert_matches_single_runs(&base, &Grid::new(LANES + 3), 2);
    }
}

#[test]
fn joint_plant_sweeps_run_one_by_one_and_match_run_step() {
    let base = StepScenario {
        plant: StepPlant::Joint(SplitJoint::riko106()),
        duration_ns: 200_000_000,
        ..StepScenario::riko106()
    };
    let mut grid = Grid::new(3);
    grid.gain = vec![1e-4, 5e-4, 1e-3];
    assert_matches_single_runs(&base, &grid, 2);
}

#[test]
fn traces_and_metrics_are_optional_and_agree_when_present() {
    let grid = Grid::new(LANES + 1);
    let base = StepScenario { duration_ns: 500_000_000, ..StepScenario::riko106() };
    let all = sweep_step(&base, &grid.runs(), SweepOptions::default(), &SweepControl::new()).unwrap();
    let opts = SweepOptions { threads: 0, traces: false, metrics: true };
    let metrics_only = sweep_step(&base, &grid.runs(), opts, &SweepControl::new()).unwrap();
    assert!(metrics_only.force.is_empty());
    assert!(all.metrics.iter().zip(&metrics_only.metrics).all(|(a, b)| same_metrics(a, b)));
    let opts = SweepOptions { threads: 0, traces: true, metrics: false };
    let traces_only = sweep_step(&base, &grid.runs(), opts, &SweepControl::new()).unwrap();
    assert!(traces_only.metrics.is_empty());
    assert_eq!(traces_only.force, all.force);
}

/// Single-precision traces are the double-precision ones rounded to the
/// nearest `f32`, and the metrics are the same bit for bit (they come from
/// the `f64` traces), on the batched plant and on the joint run one by one.
#[test]
fn single_precision_traces_are_the_double_ones_rounded_and_keep_the_metrics() {
    let tf = StepScenario { duration_ns: 1_000_000_000, ..StepScenario::riko106() };
    let joint = StepScenario { plant: StepPlant::Joint(SplitJoint::riko106()), duration_ns: 100_000_000, ..tf.clone() };
    let mut small = Grid::new(2);
    small.gain = vec![2e-4, 8e-4];
    for (base, grid) in [(tf, Grid::new(2 * LANES + 3)), (joint, small)] {
        let double = sweep_step(&base, &grid.runs(), SweepOptions::default(), &SweepControl::new()).unwrap();
        let mut force = vec![f32::NAN; double.runs * double.samples];
        let mut metrics = vec![metrics_of(&run_step(&base).unwrap()); double.runs];
        let buffers = SweepBuffers { force: Some(Traces::F32(&mut force)), metrics: Some(&mut metrics) };
        sweep_step_into(&base, &grid.runs(), 2, &SweepControl::new(), buffers).unwrap();
        let first_diff = force.iter().zip(&double.force).position(|(&s, &d)| s.to_bits() != (d as f32).to_bits());
        assert_eq!(first_diff, None, "a trace value is not the f64 one rounded");
        assert!(double.force.iter().any(|&d| d as f32 as f64 != d), "the traces should need rounding");
        assert!(metrics.iter().zip(&double.metrics).all(|(a, b)| same_metrics(a, b)));
    }
}

#[test]
fn a_refused_run_is_named_by_its_index_and_its_error_is_run_steps() {
    let mut grid = Grid::new(20);
    grid.gain[17] = -0.5;
    let base = StepScenario::riko106();
    let err = sweep_step(&base, &grid.runs(), SweepOptions::default(), &SweepControl::new()).unwrap_err();
    let single = run_step(&grid.scenario(&base, 17)).unwrap_err();
    let SweepError::Config(e) = err else { panic!("{err:?}") };
    assert_eq!((e.block, e.field, e.value, e.rule), (single.block, single.field, single.value, single.rule));
    assert_eq!((e.block, e.field, e.axis), ("IncrementalPi", "gain", Some(17)));
    assert_eq!(e.to_string(), "IncrementalPi: `gain[17]` = -0.5 must be > 0");

    let mut grid = Grid::new(20);
    grid.stiffness[3] = 0.0;
    let SweepError::Config(e) =
        sweep_step(&base, &grid.runs(), SweepOptions::default(), &SweepControl::new()).unwrap_err()
    else {
        panic!()
    };
    let single = run_step(&grid.scenario(&base, 3)).unwrap_err();
    assert_eq!((e.block, e.field, e.rule), (single.block, single.field, single.rule));
    assert_eq!((e.field, e.axis, e.rule), ("stiffness", Some(3), Rule::Positive));
}

#[test]
fn parameter_lengths_and_buffers_are_checked() {
    let base = StepScenario::riko106();
    let gains = [0.01, 0.02, 0.03];
    let bad = StepRuns {
        gain: &gains,
        stiffness: &[350.0, 400.0],
        xi: &[0.997],
        force_ref: &[70.0],
        max_command: &[1.0],
        max_rate: &[10.0],
    };
    let Err(SweepError::Config(e)) = sweep_shape(&base, &bad) else { panic!() };
    assert_eq!((e.block, e.field, e.value), ("Sweep", "stiffness", 2.0));

    let runs = StepRuns { stiffness: &[350.0], ..bad };
    assert_eq!(sweep_shape(&base, &runs).unwrap(), (3, 300));
    let mut short = vec![0.0; 10];
    let buffers = SweepBuffers { force: Some(Traces::F64(&mut short)), metrics: None };
    let Err(SweepError::Config(e)) = sweep_step_into(&base, &runs, 0, &SweepControl::new(), buffers) else { panic!() };
    assert_eq!((e.field, e.value), ("force.len", 10.0));
    let mut short = vec![0.0f32; 901];
    let buffers = SweepBuffers { force: Some(Traces::F32(&mut short)), metrics: None };
    let Err(SweepError::Config(e)) = sweep_step_into(&base, &runs, 0, &SweepControl::new(), buffers) else { panic!() };
    assert_eq!((e.field, e.value), ("force.len", 901.0));
    assert!(short.iter().all(|&x| x == 0.0), "nothing is written when a buffer is refused");
}

#[test]
fn a_cancelled_sweep_stops_and_says_how_far_it_got() {
    let grid = Grid::new(4 * LANES);
    let control = SweepControl::new();
    control.cancel();
    let err = sweep_step(&StepScenario::riko106(), &grid.runs(), SweepOptions::default(), &control).unwrap_err();
    assert_eq!(err, SweepError::Cancelled { done: 0, runs: 4 * LANES });
}

#[test]
fn cancelling_from_another_thread_ends_a_long_sweep_early() {
    // 4000 runs of 100 s; the watcher cancels once a few batches are done.
    let n = 4000;
    let gains: Vec<f64> = (0..n).map(|i| 0.01 + 1e-5 * i as f64).collect();
    let runs = StepRuns {
        gain: &gains,
        stiffness: &[350.0],
        xi: &[0.997],
        force_ref: &[70.0],
        max_command: &[100.0],
        max_rate: &[1e4],
    };
    let base = StepScenario { duration_ns: 100_000_000_000, ..StepScenario::riko106() };
    let control = SweepControl::new();
    let result = std::thread::scope(|s| {
        s.spawn(|| {
            while control.done() < 2 * LANES {
                std::thread::yield_now();
            }
            control.cancel();
        });
        sweep_step(&base, &runs, SweepOptions { traces: false, ..Default::default() }, &control)
    });
    match result {
        Err(SweepError::Cancelled { done, runs }) => assert!(done >= 2 * LANES && done < runs, "{done} of {runs}"),
        other => panic!("expected a cancelled sweep, got {:?}", other.map(|o| o.runs)),
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// Arbitrary valid parameters: each run still equals its single run.
    #[test]
    fn arbitrary_parameters_match_single_runs(
        gain in prop::collection::vec(1e-3..0.5f64, 1..=20),
        stiffness in 10.0..2000.0f64,
        xi in 0.0..=1.0f64,
        force_ref in 0.1..200.0f64,
        max_command in 0.0..50.0f64,
        max_rate in 0.1..1e4f64,
    ) {
        let runs = StepRuns { gain: &gain, stiffness: &[stiffness], xi: &[xi], force_ref: &[force_ref], max_command: &[max_command], max_rate: &[max_rate] };
        let base = StepScenario { duration_ns: 300_000_000, ..StepScenario::riko106() };
        let out = sweep_step(&base, &runs, SweepOptions::default(), &SweepControl::new()).unwrap();
        for (i, &g) in gain.iter().enumerate() {
            let single = run_step(&StepScenario { gain: g, stiffness, xi, force_ref, max_command, max_rate, ..base.clone() }).unwrap();
            let force = single.trace.column("force_n").unwrap();
            let row = &out.force[i * out.samples..(i + 1) * out.samples];
            prop_assert!(row.iter().zip(force).all(|(a, b)| same(*a, *b)), "run {}", i);
            prop_assert!(same_metrics(&out.metrics[i], &metrics_of(&single)));
        }
    }
}
