//! The batched sweep engine (`forcectl_sim::sweep`): 10 000 force step
//! responses of 1000 samples on Nemec & Zlajpah's printed `G(z)` — the incremental
//! PI of eq. 9 (ξ = 0.997) on a 100 × 100 grid of `K_f` in [0.01, 0.2]
//! rad/N × `K_se` in [100, 1000] N/rad, a 70 N step — on all cores. The same
//! work as `benches/sweep_peers.py`, which compares it with python-control,
//! `scipy.signal.dlsim` and batched NumPy.
//!
//! ```text
//! cargo bench --bench sweep
//! ```

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use forcectl_sim::scenario::StepScenario;
use forcectl_sim::sweep::{
    RunMetrics, StepRuns, SweepBuffers, SweepControl, SweepOptions, Traces, sweep_step, sweep_step_into,
};

mod common;
use common::{Clock, CpuTime};

const SIDE: usize = 100;
const SAMPLES: usize = 1000;

fn linspace(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| lo + (hi - lo) * i as f64 / (n - 1) as f64).collect()
}

/// The 100 × 100 grid, gain-major as NumPy's `meshgrid(indexing="ij").ravel()`.
fn grid() -> (Vec<f64>, Vec<f64>) {
    let (g, k) = (linspace(0.01, 0.2, SIDE), linspace(100.0, 1000.0, SIDE));
    let gain: Vec<f64> = g.iter().flat_map(|&x| std::iter::repeat_n(x, SIDE)).collect();
    let stiffness: Vec<f64> = (0..SIDE).flat_map(|_| k.iter().copied()).collect();
    (gain, stiffness)
}

fn runs<'a>(gain: &'a [f64], stiffness: &'a [f64]) -> StepRuns<'a> {
    StepRuns { gain, stiffness, xi: &[0.997], force_ref: &[70.0], max_command: &[100.0], max_rate: &[1e4] }
}

fn base() -> StepScenario {
    StepScenario { duration_ns: SAMPLES as u64 * 10_000_000, ..StepScenario::riko106() }
}

const NO_METRICS: RunMetrics = RunMetrics {
    rise_time: 0.0,
    overshoot_pct: 0.0,
    settling_time: 0.0,
    steady_state_error: 0.0,
    peak: 0.0,
    max_force: 0.0,
    contact_losses: 0,
};

/// All cores, wall clock.
fn sweep(c: &mut Criterion) {
    let (gain, stiffness) = grid();
    let runs = runs(&gain, &stiffness);
    let base = base();
    let n = runs.len();
    let control = SweepControl::new();

    // What the Python module does (a fresh output array per call): traces.
    let opts = SweepOptions { threads: 0, traces: true, metrics: false };
    let out = sweep_step(&base, &runs, opts, &control).unwrap();
    assert_eq!((out.runs, out.samples), (n, SAMPLES));
    c.bench_function("sweep/10000x1000/traces", |b| {
        b.iter(|| black_box(sweep_step(&base, black_box(&runs), opts, &control).unwrap()))
    });
    let opts = SweepOptions { threads: 0, traces: true, metrics: true };
    c.bench_function("sweep/10000x1000/traces+metrics", |b| {
        b.iter(|| black_box(sweep_step(&base, black_box(&runs), opts, &control).unwrap()))
    });
    let opts = SweepOptions { threads: 0, traces: false, metrics: true };
    c.bench_function("sweep/10000x1000/metrics-only", |b| {
        b.iter(|| black_box(sweep_step(&base, black_box(&runs), opts, &control).unwrap()))
    });
    // Traces into a buffer reused across calls (no page faults on output).
    let mut force = vec![0.0; n * SAMPLES];
    let mut metrics = vec![NO_METRICS; n];
    c.bench_function("sweep/10000x1000/traces-into-buffer", |b| {
        b.iter(|| {
            let buffers = SweepBuffers { force: Some(Traces::F64(&mut force)), metrics: None };
            sweep_step_into(&base, black_box(&runs), 0, &control, buffers).unwrap();
        })
    });
    // Single-precision traces: into a fresh allocation (half the pages of
    // the f64 one) and into a reused buffer.
    c.bench_function("sweep/10000x1000/traces-f32", |b| {
        b.iter(|| {
            let mut force32 = vec![0.0f32; n * SAMPLES];
            let buffers = SweepBuffers { force: Some(Traces::F32(&mut force32)), metrics: None };
            sweep_step_into(&base, black_box(&runs), 0, &control, buffers).unwrap();
            black_box(force32)
        })
    });
    let mut force32 = vec![0.0f32; n * SAMPLES];
    c.bench_function("sweep/10000x1000/traces-f32-into-buffer", |b| {
        b.iter(|| {
            let buffers = SweepBuffers { force: Some(Traces::F32(&mut force32)), metrics: None };
            sweep_step_into(&base, black_box(&runs), 0, &control, buffers).unwrap();
        })
    });
    c.bench_function("sweep/10000x1000/traces+metrics-into-buffer", |b| {
        b.iter(|| {
            let buffers = SweepBuffers { force: Some(Traces::F64(&mut force)), metrics: Some(&mut metrics) };
            sweep_step_into(&base, black_box(&runs), 0, &control, buffers).unwrap();
        })
    });
}

/// The CPU time of the whole process (every worker added up), on one
/// worker thread and on all: the engine's cost, whatever else the machine
/// runs. On an idle machine the wall time of `threads` workers is about
/// this divided by `threads`.
fn sweep_cpu(c: &mut Criterion<CpuTime>) {
    let (gain, stiffness) = grid();
    let runs = runs(&gain, &stiffness);
    let base = base();
    let control = SweepControl::new();
    let mut force = vec![0.0; runs.len() * SAMPLES];
    for threads in [1, 0] {
        let name = if threads == 1 { "1thread" } else { "all-threads" };
        c.bench_function(&format!("sweep-cpu/10000x1000/traces-into-buffer-{name}"), |b| {
            b.iter(|| {
                let buffers = SweepBuffers { force: Some(Traces::F64(&mut force)), metrics: None };
                sweep_step_into(&base, black_box(&runs), threads, &control, buffers).unwrap();
            })
        });
    }
}

criterion_group! {
    name = benches;
    config = common::long_wall(30, 10);
    targets = sweep
}
criterion_group! {
    name = cpu;
    config = common::long_cpu(30, 10, Clock::Process);
    targets = sweep_cpu
}
criterion_main!(benches, cpu);
