//! A fixed-capacity delay line: the main → axis set-point exchange.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("DelayLine");

/// Configuration of a [`DelayLine`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DelayLineConfig<T: Scalar, const N: usize> {
    /// Delay `d` in pushes, `0 ..= CAP` (0 passes the input straight through).
    pub delay: usize,
    /// What the line returns for its first `d` pushes (e.g. the robot's
    /// position when the line is started).
    pub fill: SVector<T, N>,
}

/// A delay of `d` samples, `d <= CAP`, for `N` channels: a ring buffer whose
/// capacity is part of the type, so it lives on the stack or in a `static`
/// and never allocates. [`push`](Self::push) stores a sample and returns the
/// one pushed `d` pushes earlier, `y(k) = u(k - d)`, or the fill value for the
/// first `d` pushes.
///
/// ```
/// use forcectl::timing::{DelayLine, DelayLineConfig};
/// use nalgebra::Vector1;
/// let mut line = DelayLine::<f64, 1, 4>::new(DelayLineConfig { delay: 2, fill: Vector1::new(-1.0) }).unwrap();
/// let out: Vec<f64> = (0..5).map(|k| line.push(&Vector1::new(k as f64))[0]).collect();
/// assert_eq!(out, [-1.0, -1.0, 0.0, 1.0, 2.0]);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct DelayLine<T: Scalar, const N: usize, const CAP: usize> {
    buf: [SVector<T, N>; CAP],
    /// The slot the next push writes; always `< CAP`.
    head: usize,
    delay: usize,
}

impl<T: Scalar, const N: usize, const CAP: usize> DelayLine<T, N, CAP> {
    /// Validates the delay (`<= CAP`) and fills the line with `cfg.fill`.
    /// A zero capacity does not compile.
    pub fn new(cfg: DelayLineConfig<T, N>) -> Result<Self, ConfigError> {
        const { assert!(CAP > 0, "a DelayLine needs a capacity CAP > 0") };
        if cfg.delay > CAP {
            return Err(CHECK.error("delay", cfg.delay as f64, Rule::AtMost(CAP as f64)));
        }
        Ok(Self { buf: [cfg.fill; CAP], head: 0, delay: cfg.delay })
    }

    /// Stores `u` and returns the sample pushed `d` pushes ago (the fill value
    /// during the first `d` pushes). Values are carried unchanged, NaN
    /// included: the consumer decides what a non-finite set-point means.
    #[inline]
    pub fn push(&mut self, u: &SVector<T, N>) -> SVector<T, N> {
        if self.delay == 0 {
            return *u;
        }
        // 1 <= delay <= CAP and head < CAP, so the index is in 0..CAP. With
        // delay == CAP it is the slot about to be overwritten: read first.
        // Both indices are reduced modulo CAP so that the compiler sees them
        // in range (no bounds check, hence no panic path, on the tick).
        let out = self.buf[(self.head + CAP - self.delay) % CAP];
        self.buf[self.head % CAP] = *u;
        self.head = (self.head + 1) % CAP;
        out
    }

    /// Fills every slot with `value`, as at construction.
    pub fn reset(&mut self, value: &SVector<T, N>) {
        self.buf = [*value; CAP];
        self.head = 0;
    }

    /// The delay `d` in pushes.
    pub const fn delay(&self) -> usize {
        self.delay
    }

    /// The capacity `CAP`, the longest delay the line can hold.
    pub const fn capacity(&self) -> usize {
        CAP
    }
}
