//! Parameter sweeps of the force step ([`scenario::step`](crate::scenario::step)),
//! batched across runs and spread over threads.
//!
//! A sweep runs the same [`StepScenario`] many times with per-run values of
//! its parameters (gain `K_f`, stiffness `K_se`, `ξ`, force reference, output
//! limits) and returns every run's force trace and step metrics. Its results
//! are those of [`run_step`] run by run — bit for bit, which the tests check.
//!
//! # Batching
//!
//! On a [`StepPlant::Tf`] plant one run is a short chain of dependent
//! operations per tick (plant output → contact force → law → plant state), so
//! a single run leaves the processor's floating-point units mostly idle,
//! waiting for the previous result. The sweep therefore advances
//! [`LANES`] runs together in one instruction stream:
//!
//! - the law is the core's own [`IncrementalPi<f64, LANES>`]: the core's
//!   blocks are generic over the axis count, and one "axis" per run steps
//!   `LANES` independent laws at once, with per-lane gains, zeros and limits;
//! - the plant is the transposed direct form II of [`TfPlant::step`] with one
//!   state vector per run, its coefficients shared by the batch, written as
//!   loops over the lanes that the compiler turns into vector instructions;
//! - the contact is the unilateral spring of [`Contact`](crate::env::Contact),
//!   `F = K_se max(0, y − q_c)` with `q_c = 0`, and its loss counter.
//!
//! Every lane performs exactly the operations of a single run in the same
//! order (no fused multiply-adds, no reassociation), which is why the
//! results agree bit for bit. The last batch is padded with copies of the
//! last run, whose results are discarded.
//!
//! On a [`StepPlant::Joint`] plant (the split-timing joint model, which has
//! its own fine-step scheduler) runs are not batched: each is one call of
//! [`run_step`], and only the threads apply.
//!
//! # Precision of the traces
//!
//! Runs are simulated in `f64`. [`sweep_step_into`] stores the traces as
//! they are ([`Traces::F64`]) or rounded to `f32` ([`Traces::F32`]: a batch
//! is simulated into a per-worker buffer that stays in cache, its metrics
//! computed from it, then rounded into the output), which halves the memory
//! written.
//!
//! # Threads, progress, cancellation
//!
//! Batches are distributed over a rayon pool of [`SweepOptions::threads`]
//! threads (0: one per core). After each batch a worker adds its runs to
//! [`SweepControl::done`]; before each batch it checks
//! [`SweepControl::cancel`], so a cancelled sweep stops within one batch
//! per thread (a few microseconds on `Tf`) and returns
//! [`SweepError::Cancelled`]. The control block is shared by reference, so
//! another thread (a user interface, the Python binding with its Ctrl-C
//! check) can watch the progress and cancel.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

use forcectl::law::{IncrementalPi, IncrementalPiConfig, OutputLimits};
use forcectl::validate::Check;
use forcectl::{ConfigError, Interval, Rule};
use nalgebra::SVector;
use rayon::prelude::*;

use crate::metrics::{StepSpec, step_metrics};
use crate::plant::TfPlant;
use crate::scenario::{StepPlant, StepScenario, run_step};

/// Runs advanced together in one batch. 16 `f64` lanes are four 256-bit or
/// two 512-bit vector registers per signal: enough independent work to hide
/// the latency of the per-tick dependency chain (measured against 4 and 8
/// lanes on the Nemec & Zlajpah 1994 plant; 4 is latency-bound, 16 beats 8 by some 15 %).
pub const LANES: usize = 16;

/// Largest plant order (number of states) a batched sweep accepts; the
/// batch's states live on the stack.
pub const MAX_ORDER: usize = 16;

/// The swept parameters, one slice per parameter of [`StepScenario`]: each
/// either one value (used by every run) or one value per run. The number of
/// runs is the longest slice.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepRuns<'a> {
    /// `K_f` per run, rad/N.
    pub gain: &'a [f64],
    /// `K_se` per run, N/rad.
    pub stiffness: &'a [f64],
    /// `ξ` per run.
    pub xi: &'a [f64],
    /// Force reference `F_d` per run, N.
    pub force_ref: &'a [f64],
    /// Largest `|q_d|` per run, rad.
    pub max_command: &'a [f64],
    /// Largest `|q̇_d|` per run, rad/s.
    pub max_rate: &'a [f64],
}

impl StepRuns<'_> {
    fn fields(&self) -> [(&'static str, &[f64]); 6] {
        [
            ("gain", self.gain),
            ("stiffness", self.stiffness),
            ("xi", self.xi),
            ("force_ref", self.force_ref),
            ("max_command", self.max_command),
            ("max_rate", self.max_rate),
        ]
    }

    /// The number of runs: the longest slice.
    pub fn len(&self) -> usize {
        self.fields().iter().map(|(_, v)| v.len()).max().unwrap_or(0)
    }

    /// Whether there is no run.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// Value `i` of a parameter slice (one value for every run, or one per run).
#[inline(always)]
fn pick(v: &[f64], i: usize) -> f64 {
    if v.len() == 1 { v[0] } else { v[i] }
}

/// How to run a sweep.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SweepOptions {
    /// Worker threads; 0 uses one per core.
    pub threads: usize,
    /// Keep every run's force trace ([`SweepOutput::force`]).
    pub traces: bool,
    /// Compute every run's step metrics ([`SweepOutput::metrics`]).
    pub metrics: bool,
}

impl Default for SweepOptions {
    /// All cores, traces and metrics.
    fn default() -> Self {
        Self { threads: 0, traces: true, metrics: true }
    }
}

/// Progress and cancellation of a running sweep, shared with its workers.
#[derive(Debug, Default)]
pub struct SweepControl {
    cancel: AtomicBool,
    done: AtomicUsize,
}

impl SweepControl {
    /// A control block for a new sweep: not cancelled, nothing done.
    pub fn new() -> Self {
        Self::default()
    }

    /// Asks the workers to stop after their current batch.
    pub fn cancel(&self) {
        self.cancel.store(true, Ordering::Relaxed);
    }

    /// Whether [`cancel`](Self::cancel) was called.
    pub fn is_cancelled(&self) -> bool {
        self.cancel.load(Ordering::Relaxed)
    }

    /// Runs completed so far.
    pub fn done(&self) -> usize {
        self.done.load(Ordering::Relaxed)
    }
}

/// Step metrics of one run (see [`crate::metrics`] for the definitions);
/// `NaN` where [`StepMetrics`](crate::metrics::StepMetrics) has `None`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunMetrics {
    /// 10–90 % rise time, s (NaN if 90 % is never reached).
    pub rise_time: f64,
    /// Overshoot, % of the step.
    pub overshoot_pct: f64,
    /// Settling time into the band, s (NaN if the last sample is outside).
    pub settling_time: f64,
    /// `F_d` minus the mean force over the last 10 % of the samples, N.
    pub steady_state_error: f64,
    /// Largest force after the step, N.
    pub peak: f64,
    /// Largest `|F|` over the run, N.
    pub max_force: f64,
    /// Contact losses after the first contact.
    pub contact_losses: usize,
}

/// The results of a sweep.
#[derive(Clone, Debug, PartialEq)]
pub struct SweepOutput {
    /// Number of runs.
    pub runs: usize,
    /// Samples (main ticks) per run.
    pub samples: usize,
    /// Sampling period, s.
    pub period: f64,
    /// The force the law sees at every tick (`force_n` of the step trace),
    /// N, `runs × samples` row-major; empty unless [`SweepOptions::traces`].
    pub force: Vec<f64>,
    /// Per run; empty unless [`SweepOptions::metrics`].
    pub metrics: Vec<RunMetrics>,
}

/// Why a sweep did not complete.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SweepError {
    /// A run's configuration was refused; `axis` is the index of the run
    /// (for a per-run parameter, so the message reads `gain[17]` for run
    /// 17) or `None` (for a shared one).
    #[error("{0}")]
    Config(ConfigError),
    /// [`SweepControl::cancel`] was called; `done` runs had completed.
    #[error("sweep cancelled after {done} of {runs} runs")]
    Cancelled {
        /// Runs completed before the workers stopped.
        done: usize,
        /// Runs asked for.
        runs: usize,
    },
}

const CHECK: Check = Check::new("StepScenario");

/// Checks one run's parameters as [`run_step`] does, in its order; the
/// error's `axis` is the run.
fn check_run(sc: &StepScenario, main_ns: u64, run: usize) -> Result<(), ConfigError> {
    let at = |e: ConfigError| e.at_axis(run);
    CHECK.positive("stiffness", sc.stiffness).map_err(at)?;
    CHECK.positive("force_ref", sc.force_ref).map_err(at)?;
    CHECK.within("band", sc.band, Interval::open(0.0, 1.0))?;
    if sc.duration_ns < main_ns {
        return Err(CHECK.error("duration_ns", sc.duration_ns as f64, Rule::AtLeast(main_ns as f64)));
    }
    let limits = OutputLimits {
        max: SVector::<f64, 1>::new(sc.max_command),
        max_rate: SVector::<f64, 1>::new(sc.max_rate),
        period: main_ns as f64 * 1e-9,
    };
    let cfg = IncrementalPiConfig { gain: SVector::<f64, 1>::new(sc.gain), xi: SVector::<f64, 1>::new(sc.xi), limits };
    IncrementalPi::new(cfg).map(|_| ()).map_err(|e| if e.axis.is_some() { e.at_axis(run) } else { e })
}

/// The scenario of run `i`: `base` with the run's parameters.
fn scenario_of(base: &StepScenario, runs: &StepRuns<'_>, i: usize) -> StepScenario {
    StepScenario {
        gain: pick(runs.gain, i),
        stiffness: pick(runs.stiffness, i),
        xi: pick(runs.xi, i),
        force_ref: pick(runs.force_ref, i),
        max_command: pick(runs.max_command, i),
        max_rate: pick(runs.max_rate, i),
        ..base.clone()
    }
}

/// The size of a sweep: runs, and samples (main ticks) per run.
///
/// Errors: a parameter slice whose length is neither 1 nor the number of
/// runs (block `"Sweep"`, field named, value = its length, [`Rule::Within`]
/// `[1, runs]`), no run at all (`"Sweep"`, `runs`, [`Rule::Positive`]).
pub fn sweep_shape(base: &StepScenario, runs: &StepRuns<'_>) -> Result<(usize, usize), SweepError> {
    let n = runs.len();
    if n == 0 {
        return Err(SweepError::Config(SWEEP.error("runs", 0.0, Rule::Positive)));
    }
    for (name, v) in runs.fields() {
        if v.len() != 1 && v.len() != n {
            let rule = Rule::Within(Interval::closed(1.0, n as f64));
            return Err(SweepError::Config(SWEEP.error(name, v.len() as f64, rule)));
        }
    }
    let samples = usize::try_from(base.duration_ns.div_ceil(main_period_ns(base))).unwrap_or(usize::MAX);
    Ok((n, samples))
}

fn main_period_ns(base: &StepScenario) -> u64 {
    match &base.plant {
        StepPlant::Tf(p) => p.period_ns(),
        StepPlant::Joint(j) => j.link.timing.main_period_ns,
    }
}

const SWEEP: Check = Check::new("Sweep");

/// Runs `base` once per run of `runs` (the swept fields of `base` itself are
/// ignored; its plant, duration and settling band apply to every run) and
/// returns the traces and metrics [`SweepOptions`] asks for.
///
/// Errors: those of [`sweep_shape`] and [`sweep_step_into`].
///
/// ```
/// use forcectl_sim::scenario::StepScenario;
/// use forcectl_sim::sweep::{StepRuns, SweepControl, SweepOptions, sweep_step};
/// // Below and above the critical gain of the printed G(z) (0.2244 rad/N).
/// let gains = [0.02, 0.06, 0.3];
/// let runs = StepRuns { gain: &gains, stiffness: &[350.0], xi: &[0.997], force_ref: &[70.0],
///                       max_command: &[100.0], max_rate: &[1e4] };
/// let out = sweep_step(&StepScenario::riko106(), &runs, SweepOptions::default(), &SweepControl::new()).unwrap();
/// assert_eq!((out.runs, out.samples), (3, 300));
/// // The first tick sees no force yet; the plant answers one tick later.
/// assert_eq!(out.force[0], 0.0);
/// assert_eq!(out.metrics[1].contact_losses, 0);
/// assert!(out.metrics[2].contact_losses > 0); // unstable: it bounces off the surface
/// ```
pub fn sweep_step(
    base: &StepScenario,
    runs: &StepRuns<'_>,
    options: SweepOptions,
    control: &SweepControl,
) -> Result<SweepOutput, SweepError> {
    let (n, samples) = sweep_shape(base, runs)?;
    let mut force = if options.traces { vec![0.0; n * samples] } else { Vec::new() };
    let mut metrics = if options.metrics { vec![EMPTY; n] } else { Vec::new() };
    let buffers = SweepBuffers {
        force: options.traces.then_some(Traces::F64(force.as_mut_slice())),
        metrics: options.metrics.then_some(metrics.as_mut_slice()),
    };
    sweep_step_into(base, runs, options.threads, control, buffers)?;
    let period = main_period_ns(base) as f64 * 1e-9;
    Ok(SweepOutput { runs: n, samples, period, force, metrics })
}

/// Where [`sweep_step_into`] writes its results (each optional).
#[derive(Debug, Default)]
pub struct SweepBuffers<'a> {
    /// `runs × samples` forces, row-major (see [`SweepOutput::force`]).
    pub force: Option<Traces<'a>>,
    /// One entry per run.
    pub metrics: Option<&'a mut [RunMetrics]>,
}

/// The force traces of a sweep, `runs × samples`, row-major, in double or
/// single precision.
///
/// The simulation runs in `f64` either way, and the metrics are computed
/// from the `f64` traces; [`Traces::F32`] only rounds what is stored, to the
/// nearest `f32` (a relative 6e-8, far below any force sensor's
/// resolution). It halves the memory a sweep writes: 40 MB instead of 80 MB
/// for 10 000 runs of 1000 samples, whose first touch is much of the time a
/// sweep into fresh memory takes (how much varies with the host:
/// BENCHMARKS.md).
#[derive(Debug)]
pub enum Traces<'a> {
    /// As simulated.
    F64(&'a mut [f64]),
    /// Rounded to single precision.
    F32(&'a mut [f32]),
}

impl Traces<'_> {
    /// Number of values (`runs × samples`).
    pub fn len(&self) -> usize {
        match self {
            Self::F64(f) => f.len(),
            Self::F32(f) => f.len(),
        }
    }

    /// Whether there is no value.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The traces in chunks of `chunk` values (the last may be shorter).
    fn chunks(&mut self, chunk: usize) -> Vec<TraceRows<'_>> {
        match self {
            Self::F64(f) => f.chunks_mut(chunk).map(TraceRows::F64).collect(),
            Self::F32(f) => f.chunks_mut(chunk).map(TraceRows::F32).collect(),
        }
    }
}

/// One chunk of [`Traces`]: a batch's rows, or one run's.
#[derive(Debug, Default)]
enum TraceRows<'a> {
    /// No traces kept.
    #[default]
    None,
    F64(&'a mut [f64]),
    F32(&'a mut [f32]),
}

impl TraceRows<'_> {
    /// The `f64` rows to simulate into: these rows themselves, or `scratch`
    /// (resized to `len`) when they are absent or in single precision.
    fn simulate_into<'s>(&'s mut self, scratch: &'s mut Vec<f64>, len: usize) -> &'s mut [f64] {
        match self {
            Self::F64(rows) => rows,
            Self::None | Self::F32(_) => {
                scratch.resize(len, 0.0);
                &mut scratch[..len]
            }
        }
    }

    /// Writes `values` into these rows (as far as both go), rounded to the
    /// nearest `f32` in single precision.
    fn fill(&mut self, values: &[f64]) {
        match self {
            Self::F64(rows) => rows.iter_mut().zip(values).for_each(|(r, &x)| *r = x),
            Self::F32(rows) => rows.iter_mut().zip(values).for_each(|(r, &x)| *r = x as f32),
            Self::None => {}
        }
    }
}

/// [`sweep_step`] into buffers the caller owns (e.g. arrays of another
/// language's runtime), on `threads` threads (0: one per core).
///
/// Errors: those of [`sweep_shape`]; a buffer of the wrong length (`"Sweep"`,
/// `force.len` or `metrics.len`, [`Rule::Within`] of the expected length);
/// a plant of order above [`MAX_ORDER`] (`"Sweep"`, `plant.order`,
/// [`Rule::AtMost`]); every error [`run_step`] would give for a run, with
/// the run's index as the error's `axis` for per-run parameters;
/// [`SweepError::Cancelled`]. Every run is checked before any starts, so
/// nothing is written when a run is refused.
pub fn sweep_step_into(
    base: &StepScenario,
    runs: &StepRuns<'_>,
    threads: usize,
    control: &SweepControl,
    mut out: SweepBuffers<'_>,
) -> Result<(), SweepError> {
    let (n, samples) = sweep_shape(base, runs)?;
    let exact = |len: usize| Rule::Within(Interval::closed(len as f64, len as f64));
    if let Some(f) = &out.force
        && f.len() != n * samples
    {
        return Err(SweepError::Config(SWEEP.error("force.len", f.len() as f64, exact(n * samples))));
    }
    if let Some(m) = &out.metrics
        && m.len() != n
    {
        return Err(SweepError::Config(SWEEP.error("metrics.len", m.len() as f64, exact(n))));
    }
    let main_ns = main_period_ns(base);
    for i in 0..n {
        check_run(&scenario_of(base, runs, i), main_ns, i).map_err(SweepError::Config)?;
    }
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .map_err(|_| SweepError::Config(SWEEP.error("threads", threads as f64, Rule::Positive)))?;
    let period = main_ns as f64 * 1e-9;
    let time: Vec<f64> = (0..samples as u64).map(|k| (k * main_ns) as f64 * 1e-9).collect();
    let options = SweepOptions { threads, traces: out.force.is_some(), metrics: out.metrics.is_some() };
    let job = Job { runs, options, control, time: &time, samples, period, band: base.band, base };
    match &base.plant {
        StepPlant::Tf(plant) => {
            if !plant.is_strictly_proper() {
                let b0 = plant.tf().num[0];
                let e = CHECK.error("plant.num", b0, Rule::Within(Interval::closed(0.0, 0.0))).at_axis(0);
                return Err(SweepError::Config(e));
            }
            let order = plant.tf().den.len() - 1;
            if order > MAX_ORDER {
                return Err(SweepError::Config(SWEEP.error(
                    "plant.order",
                    order as f64,
                    Rule::AtMost(MAX_ORDER as f64),
                )));
            }
            pool.install(|| job.batched::<LANES>(plant, n, &mut out))
        }
        StepPlant::Joint(_) => pool.install(|| job.one_by_one(n, &mut out)),
    }
}

const EMPTY: RunMetrics = RunMetrics {
    rise_time: f64::NAN,
    overshoot_pct: f64::NAN,
    settling_time: f64::NAN,
    steady_state_error: f64::NAN,
    peak: f64::NAN,
    max_force: f64::NAN,
    contact_losses: 0,
};

/// The shared, read-only part of a sweep.
struct Job<'a> {
    base: &'a StepScenario,
    period: f64,
    runs: &'a StepRuns<'a>,
    options: SweepOptions,
    control: &'a SweepControl,
    time: &'a [f64],
    samples: usize,
    band: f64,
}

impl Job<'_> {
    /// Metrics of run `i` from its force row, as [`run_step`] computes them.
    fn metrics(&self, i: usize, force: &[f64], contact_losses: usize) -> RunMetrics {
        let spec = StepSpec { t0: 0.0, initial: 0.0, target: pick(self.runs.force_ref, i), band: self.band };
        let max_force = force.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        match step_metrics(self.time, force, &spec) {
            Some(m) => RunMetrics {
                rise_time: m.rise_time.unwrap_or(f64::NAN),
                overshoot_pct: m.overshoot_pct,
                settling_time: m.settling_time.unwrap_or(f64::NAN),
                steady_state_error: m.steady_state_error,
                peak: m.peak,
                max_force,
                contact_losses,
            },
            None => RunMetrics { max_force, contact_losses, ..EMPTY },
        }
    }

    fn cancelled(&self) -> SweepError {
        SweepError::Cancelled { done: self.control.done(), runs: self.runs.len() }
    }

    /// `L` runs at a time on the discrete plant.
    fn batched<const L: usize>(&self, plant: &TfPlant, n: usize, out: &mut SweepBuffers<'_>) -> Result<(), SweepError> {
        let samples = self.samples;
        let tf = plant.tf();
        let batches = n.div_ceil(L);
        // One chunk of `L` trace rows and `L` metrics per batch; without
        // traces each worker fills a scratch buffer of its own.
        let row_chunk = if self.options.traces { L * samples } else { 0 };
        let metric_chunk = if self.options.metrics { L } else { 0 };
        let mut force_chunks: Vec<TraceRows<'_>> = match (&mut out.force, row_chunk) {
            (Some(f), 1..) => f.chunks(row_chunk),
            _ => Vec::new(),
        };
        let mut metric_chunks: Vec<&mut [RunMetrics]> = match (&mut out.metrics, metric_chunk) {
            (Some(m), 1..) => m.chunks_mut(metric_chunk).collect(),
            _ => Vec::new(),
        };
        force_chunks.resize_with(batches, Default::default);
        metric_chunks.resize_with(batches, Default::default);
        let work: Vec<_> = force_chunks.into_iter().zip(metric_chunks).enumerate().collect();
        let need_rows = self.options.traces || self.options.metrics;
        work.into_par_iter().try_for_each_init(Vec::new, |scratch, (b, (mut force_rows, metric_rows))| {
            if self.control.is_cancelled() {
                return Err(self.cancelled());
            }
            let first = b * L;
            let lanes = L.min(n - first);
            // Without traces, or with single-precision ones, each worker
            // simulates into a scratch buffer of its own (one batch of
            // rows, which stays in cache until it is stored).
            let rows = force_rows.simulate_into(scratch, L * samples);
            let losses = self.batch_dispatch::<L>(&tf.num, &tf.den, first, lanes, rows, need_rows);
            for (l, m) in metric_rows.iter_mut().enumerate().take(lanes) {
                *m = self.metrics(first + l, &rows[l * samples..(l + 1) * samples], losses[l]);
            }
            if let TraceRows::F32(_) = force_rows {
                force_rows.fill(scratch);
            }
            self.control.done.fetch_add(lanes, Ordering::Relaxed);
            Ok(())
        })
    }

    /// One batch: runs `first .. first + lanes` (padded to `L` with copies of
    /// the last), force rows written to `rows` (`L × samples`, lane-major)
    /// when `record`. Returns the contact losses per lane. Dispatches on the
    /// plant order so that the states of the common low orders are
    /// registers, not memory.
    #[allow(clippy::too_many_arguments)]
    #[inline(always)]
    fn batch<const L: usize>(
        &self,
        b: &[f64],
        a: &[f64],
        first: usize,
        lanes: usize,
        rows: &mut [f64],
        record: bool,
    ) -> [usize; L] {
        match a.len() - 1 {
            1 => self.batch_of::<L, 1>(b, a, first, lanes, rows, record),
            2 => self.batch_of::<L, 2>(b, a, first, lanes, rows, record),
            3 => self.batch_of::<L, 3>(b, a, first, lanes, rows, record),
            4 => self.batch_of::<L, 4>(b, a, first, lanes, rows, record),
            5 => self.batch_of::<L, 5>(b, a, first, lanes, rows, record),
            6 => self.batch_of::<L, 6>(b, a, first, lanes, rows, record),
            7 => self.batch_of::<L, 7>(b, a, first, lanes, rows, record),
            8 => self.batch_of::<L, 8>(b, a, first, lanes, rows, record),
            _ => self.batch_of::<L, MAX_ORDER>(b, a, first, lanes, rows, record),
        }
    }

    /// [`batch`](Self::batch), compiled for the widest vector instructions
    /// the processor has (AVX-512 or AVX2 on x86-64, checked at run time),
    /// else for the baseline. The instructions differ, the arithmetic does
    /// not: additions and multiplications round alike in every width, and
    /// none is fused, so the results are the same bit for bit.
    #[allow(clippy::too_many_arguments)]
    fn batch_dispatch<const L: usize>(
        &self,
        b: &[f64],
        a: &[f64],
        first: usize,
        lanes: usize,
        rows: &mut [f64],
        record: bool,
    ) -> [usize; L] {
        #[cfg(target_arch = "x86_64")]
        {
            if std::arch::is_x86_feature_detected!("avx512f") {
                // SAFETY: the processor supports AVX-512F (checked above),
                // the only requirement of calling a function compiled for it.
                #[allow(unsafe_code)]
                return unsafe { self.batch_avx512::<L>(b, a, first, lanes, rows, record) };
            }
            if std::arch::is_x86_feature_detected!("avx2") {
                // SAFETY: the processor supports AVX2 (checked above).
                #[allow(unsafe_code)]
                return unsafe { self.batch_avx2::<L>(b, a, first, lanes, rows, record) };
            }
        }
        self.batch::<L>(b, a, first, lanes, rows, record)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    #[allow(clippy::too_many_arguments)]
    fn batch_avx512<const L: usize>(
        &self,
        b: &[f64],
        a: &[f64],
        first: usize,
        lanes: usize,
        rows: &mut [f64],
        record: bool,
    ) -> [usize; L] {
        self.batch::<L>(b, a, first, lanes, rows, record)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    #[allow(clippy::too_many_arguments)]
    fn batch_avx2<const L: usize>(
        &self,
        b: &[f64],
        a: &[f64],
        first: usize,
        lanes: usize,
        rows: &mut [f64],
        record: bool,
    ) -> [usize; L] {
        self.batch::<L>(b, a, first, lanes, rows, record)
    }

    /// [`batch`](Self::batch) for a plant of `O` states (at most `O`: the
    /// coefficients past the plant's order are zero, which leaves the
    /// extra states at zero).
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    fn batch_of<const L: usize, const O: usize>(
        &self,
        b: &[f64],
        a: &[f64],
        first: usize,
        lanes: usize,
        rows: &mut [f64],
        record: bool,
    ) -> [usize; L] {
        let r = self.runs;
        let run = |l: usize| first + l.min(lanes - 1);
        let lane = |v: &[f64]| SVector::<f64, L>::from_fn(|l, _| pick(v, run(l)));
        let limits = OutputLimits { max: lane(r.max_command), max_rate: lane(r.max_rate), period: self.period };
        let cfg = IncrementalPiConfig { gain: lane(r.gain), xi: lane(r.xi), limits };
        let Ok(mut pi) = IncrementalPi::<f64, L>::new(cfg) else {
            // Every run was checked before any batch started.
            return [0; L];
        };
        let k_se: [f64; L] = core::array::from_fn(|l| pick(r.stiffness, run(l)));
        let f_ref: [f64; L] = core::array::from_fn(|l| pick(r.force_ref, run(l)));
        // Coefficients b1..bO, a1..aO (zero past the plant's order) and b0.
        let bi: [f64; O] = core::array::from_fn(|i| b.get(i + 1).copied().unwrap_or(0.0));
        let ai: [f64; O] = core::array::from_fn(|i| a.get(i + 1).copied().unwrap_or(0.0));
        let b0 = b[0];
        // Transposed direct form II, as TfPlant::step: y = b0 u + s1,
        // s_i ← s_{i+1} + b_i u − a_i y.
        let mut s = [[0.0f64; L]; O];
        let mut in_contact = [false; L];
        let mut losses = [0usize; L];
        let samples = self.samples;
        let mut lane_rows: Vec<&mut [f64]> =
            if record { rows.chunks_exact_mut(samples).take(L).collect() } else { Vec::new() };
        for k in 0..samples {
            let mut e = SVector::<f64, L>::zeros();
            let mut f = [0.0; L];
            let y = s[0];
            for l in 0..L {
                // Contact::update at q_c = 0 on the plant's output.
                let now = y[l] > 0.0;
                losses[l] += usize::from(in_contact[l] & !now);
                in_contact[l] = now;
                f[l] = k_se[l] * (y[l] - 0.0).max(0.0);
                e[l] = f_ref[l] - f[l];
            }
            for (row, &fl) in lane_rows.iter_mut().zip(&f) {
                if let Some(x) = row.get_mut(k) {
                    *x = fl;
                }
            }
            let u = pi.step(&e);
            // y(k) = b0 u(k) + s1, exactly as TfPlant::step computes it.
            let mut yk = [0.0; L];
            for l in 0..L {
                yk[l] = b0 * u[l] + y[l];
            }
            for i in 0..O {
                for l in 0..L {
                    let next = if i + 1 < O { s[i + 1][l] } else { 0.0 };
                    s[i][l] = next + bi[i] * u[l] - ai[i] * yk[l];
                }
            }
        }
        losses
    }

    /// One [`run_step`] per run (plants that are not batched).
    fn one_by_one(&self, n: usize, out: &mut SweepBuffers<'_>) -> Result<(), SweepError> {
        let samples = self.samples;
        let mut rows: Vec<TraceRows<'_>> = match &mut out.force {
            Some(f) if samples > 0 => f.chunks(samples),
            _ => Vec::new(),
        };
        rows.resize_with(n, Default::default);
        let mut metrics: Vec<Option<&mut RunMetrics>> = match &mut out.metrics {
            Some(m) => m.iter_mut().map(Some).collect(),
            None => Vec::new(),
        };
        metrics.resize_with(n, || None);
        rows.into_par_iter().zip(metrics).enumerate().try_for_each(|(i, (mut row, metric))| {
            if self.control.is_cancelled() {
                return Err(self.cancelled());
            }
            let res = run_step(&scenario_of(self.base, self.runs, i)).map_err(|e| SweepError::Config(e.at_axis(i)))?;
            let force = res.trace.column("force_n").unwrap_or_default();
            row.fill(force);
            if let Some(m) = metric {
                *m = RunMetrics {
                    rise_time: res.metrics.rise_time.unwrap_or(f64::NAN),
                    overshoot_pct: res.metrics.overshoot_pct,
                    settling_time: res.metrics.settling_time.unwrap_or(f64::NAN),
                    steady_state_error: res.metrics.steady_state_error,
                    peak: res.metrics.peak,
                    max_force: res.max_force,
                    contact_losses: res.contact_losses,
                };
            }
            self.control.done.fetch_add(1, Ordering::Relaxed);
            Ok(())
        })
    }
}
