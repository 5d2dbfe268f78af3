//! Shared set-up of the benchmarks: seeded input tables, the criterion
//! configuration and its clock.
//!
//! Every timed routine reads its inputs from a table built before the
//! timing starts (seeded ChaCha8, so every run times the same numbers) and
//! cycles through it; the table is small enough to stay in the L1 cache, so
//! the measured time is the block's, not the memory's.
//!
//! # Clock
//!
//! The single-threaded benchmarks measure the **CPU time of the benchmark
//! thread** ([`ThreadCpuTime`], Linux `CLOCK_THREAD_CPUTIME_ID`) instead of
//! wall time: on a machine shared with other builds, time during which the
//! thread is not running is not counted, so the figures stay those of the
//! code (the caches still suffer from the neighbours). The multi-threaded
//! sweep is timed by the wall clock, criterion's default, and also by the
//! process's CPU clock (all threads added up).

#![allow(dead_code, unreachable_pub)]

pub mod tick;

use std::time::Duration;

use criterion::Criterion;
use criterion::Throughput;
use criterion::measurement::{Measurement, ValueFormatter};
use forcectl::Scalar;
use nalgebra::SVector;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The seed of every input table.
pub const SEED: u64 = 0x5eed_f0ce;

/// Entries of an input table (a power of two: the index wraps with a mask).
pub const TABLE: usize = 64;

/// The random stream of a table; `stream` tells tables of one benchmark apart.
pub fn rng(stream: u64) -> ChaCha8Rng {
    ChaCha8Rng::seed_from_u64(SEED ^ stream.wrapping_mul(0x9e37_79b9_7f4a_7c15))
}

/// `TABLE` vectors, entries uniform in `[lo, hi)`.
pub fn uniform<T: Scalar, const N: usize>(stream: u64, lo: f64, hi: f64) -> Vec<SVector<T, N>> {
    let mut r = rng(stream);
    (0..TABLE).map(|_| SVector::from_fn(|_, _| T::of(r.random_range(lo..hi)))).collect()
}

/// `TABLE` scalars, uniform in `[lo, hi)`.
pub fn uniform_f64(stream: u64, lo: f64, hi: f64) -> Vec<f64> {
    let mut r = rng(stream);
    (0..TABLE).map(|_| r.random_range(lo..hi)).collect()
}

/// `TABLE` samples of a smooth motion `x(k) = c + a sin(ω k + φ_i)` per
/// axis plus uniform noise of half-width `noise`: positions that excite a
/// stiffness estimator the way a contact task does.
pub fn motion<T: Scalar, const N: usize>(stream: u64, c: f64, a: f64, noise: f64) -> Vec<SVector<T, N>> {
    let mut r = rng(stream);
    // One period over the table, so that the table wraps without a jump.
    let w = std::f64::consts::TAU / TABLE as f64;
    (0..TABLE)
        .map(|k| {
            SVector::from_fn(|i, _| {
                let phase = 0.7 * i as f64;
                T::of(c + a * (w * k as f64 + phase).sin() + r.random_range(-noise..=noise))
            })
        })
        .collect()
}

/// Which CPU clock a [`CpuTime`] reads.
#[derive(Clone, Copy, Debug)]
pub enum Clock {
    /// The benchmark thread's (`CLOCK_THREAD_CPUTIME_ID`).
    Thread,
    /// The whole process's, every thread added up
    /// (`CLOCK_PROCESS_CPUTIME_ID`): for the multi-threaded sweep.
    Process,
}

/// The CPU time `clock` has counted, from the kernel (nanoseconds).
#[cfg(target_os = "linux")]
fn cpu_time(clock: Clock) -> Duration {
    let id = match clock {
        Clock::Thread => libc::CLOCK_THREAD_CPUTIME_ID,
        Clock::Process => libc::CLOCK_PROCESS_CPUTIME_ID,
    };
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: `ts` is a valid, writable timespec, and both clock ids are
    // ones Linux always provides; clock_gettime writes only `ts`.
    #[allow(unsafe_code)]
    let rc = unsafe { libc::clock_gettime(id, &mut ts) };
    assert_eq!(rc, 0, "clock_gettime({clock:?}) failed");
    Duration::new(ts.tv_sec as u64, ts.tv_nsec as u32)
}

/// Elsewhere, the wall clock since the first call.
#[cfg(not(target_os = "linux"))]
fn cpu_time(_: Clock) -> Duration {
    static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();
    START.get_or_init(std::time::Instant::now).elapsed()
}

/// Criterion measurement: CPU time (see the module docs), reported in
/// seconds like the wall clock.
pub struct CpuTime(pub Clock);

/// The clock of the single-threaded benchmarks.
pub type ThreadCpuTime = CpuTime;

impl Measurement for CpuTime {
    type Intermediate = Duration;
    type Value = Duration;

    fn start(&self) -> Duration {
        cpu_time(self.0)
    }

    fn end(&self, start: Duration) -> Duration {
        cpu_time(self.0).saturating_sub(start)
    }

    fn add(&self, a: &Duration, b: &Duration) -> Duration {
        *a + *b
    }

    fn zero(&self) -> Duration {
        Duration::ZERO
    }

    fn to_f64(&self, value: &Duration) -> f64 {
        value.as_nanos() as f64
    }

    fn formatter(&self) -> &dyn ValueFormatter {
        &Nanoseconds
    }
}

/// Formats nanoseconds with the unit that suits them (as criterion's own).
pub struct Nanoseconds;

impl ValueFormatter for Nanoseconds {
    fn scale_values(&self, typical: f64, values: &mut [f64]) -> &'static str {
        let (factor, unit) = match typical {
            t if t < 1e3 => (1.0, "ns"),
            t if t < 1e6 => (1e-3, "µs"),
            t if t < 1e9 => (1e-6, "ms"),
            _ => (1e-9, "s"),
        };
        values.iter_mut().for_each(|v| *v *= factor);
        unit
    }

    fn scale_throughputs(&self, _typical: f64, _throughput: &Throughput, _values: &mut [f64]) -> &'static str {
        "ns"
    }

    fn scale_for_machines(&self, _values: &mut [f64]) -> &'static str {
        "ns"
    }
}

/// The criterion configuration of the micro-benchmarks: criterion's
/// defaults (100 samples, 3 s of warm-up, 5 s of measurement) on the
/// thread's CPU clock.
pub fn micro() -> Criterion<CpuTime> {
    Criterion::default().with_measurement(CpuTime(Clock::Thread)).configure_from_args()
}

/// The configuration of the long single-threaded benchmarks (a whole
/// simulation per iteration): fewer samples, longer measurement, the
/// thread's CPU clock.
pub fn long(samples: usize, secs: u64) -> Criterion<CpuTime> {
    long_cpu(samples, secs, Clock::Thread)
}

/// [`long`] on the clock `clock`.
pub fn long_cpu(samples: usize, secs: u64, clock: Clock) -> Criterion<CpuTime> {
    Criterion::default()
        .with_measurement(CpuTime(clock))
        .sample_size(samples)
        .measurement_time(Duration::from_secs(secs))
        .configure_from_args()
}

/// The configuration of the multi-threaded benchmarks: the wall clock.
pub fn long_wall(samples: usize, secs: u64) -> Criterion {
    Criterion::default().sample_size(samples).measurement_time(Duration::from_secs(secs)).configure_from_args()
}

/// Name of the scalar type, for benchmark ids.
pub fn scalar_name<T: Scalar>() -> &'static str {
    if core::mem::size_of::<T>() == 4 { "f32" } else { "f64" }
}
