//! Shared set-up of the benchmarks: seeded input tables and the criterion
//! configuration.
//!
//! Every timed routine reads its inputs from a table built before the
//! timing starts (seeded ChaCha8, so every run times the same numbers) and
//! cycles through it; the table is small enough to stay in the L1 cache, so
//! the measured time is the block's, not the memory's.

#![allow(dead_code, unreachable_pub)]

use std::time::Duration;

use criterion::Criterion;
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

/// The criterion configuration of the micro-benchmarks: criterion's
/// defaults (100 samples, 3 s warm-up) with 5 s of measurement per
/// benchmark, so that a short burst of load from another process moves the
/// median little.
pub fn micro() -> Criterion {
    Criterion::default().measurement_time(Duration::from_secs(5)).configure_from_args()
}

/// The configuration of the long benchmarks (a whole simulation per
/// iteration): fewer samples, longer measurement.
pub fn long(samples: usize, secs: u64) -> Criterion {
    Criterion::default().sample_size(samples).measurement_time(Duration::from_secs(secs)).configure_from_args()
}

/// Name of the scalar type, for benchmark ids.
pub fn scalar_name<T: Scalar>() -> &'static str {
    if core::mem::size_of::<T>() == 4 { "f32" } else { "f64" }
}
