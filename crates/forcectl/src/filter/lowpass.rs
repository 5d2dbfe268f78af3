//! First-order low-pass `a/(s+a)`.

use nalgebra::SVector;

use super::section::{Numerator, Section};
use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("LowPass");

/// Configuration of a [`LowPass`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LowPassConfig<T> {
    /// Pole `a` of `a/(s+a)` in rad/s (Nemec & Zlajpah 1994: 50 rad/s). Must satisfy
    /// `0 < a T < 2`, so that the discrete pole stays on the positive real
    /// axis and the filter never rings.
    pub pole: T,
    /// Sampling period `T` in seconds.
    pub period: T,
}

/// First-order low-pass `H(s) = a/(s+a)` on `N` channels, by Tustin:
///
/// ```text
/// H(z) = K (1 + z^-1) / (1 - p z^-1),   K = aT/(2 + aT),   p = (2 - aT)/(2 + aT)
/// y(k) = p y(k-1) + K (u(k) + u(k-1))
/// ```
///
/// From rest, its unit-step response is `y(k) = 1 - (1 - K) p^k`. With
/// `aT < 2`, `p + 2K = 1` and `p > 0`, so every output is a convex
/// combination of inputs and never leaves their range.
///
/// ```
/// use forcectl::filter::{LowPass, LowPassConfig};
/// use nalgebra::Vector1;
/// let mut f = LowPass::<f64, 1>::new(LowPassConfig { pole: 50.0, period: 0.002 }).unwrap();
/// let k = 0.1 / 2.1; // aT / (2 + aT)
/// assert!((f.step(&Vector1::new(1.0))[0] - k).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct LowPass<T: Scalar, const N: usize> {
    section: Section<T, Sum<T>, N>,
}

/// The low-pass numerator `K (u(k) + u(k-1))`, as `p y(k-1) + K u(k) + K
/// u(k-1)`.
#[derive(Clone, Copy, Debug)]
struct Sum<T> {
    k: T,
}

impl<T: Scalar> Numerator<T> for Sum<T> {
    #[inline]
    fn output(&self, pole_term: T, u: T, u_prev: T) -> T {
        pole_term + self.k * u + self.k * u_prev
    }
}

impl<T: Scalar, const N: usize> LowPass<T, N> {
    /// Validates the configuration and starts at rest (all zero).
    pub fn new(cfg: LowPassConfig<T>) -> Result<Self, ConfigError> {
        let period = CHECK.positive("period", cfg.period)?;
        let pole = CHECK.positive("pole", cfg.pole)?;
        let two = T::of(2.0);
        if pole * period >= two {
            return Err(CHECK.error("pole", pole.to_f64(), Rule::Below((two / period).to_f64())));
        }
        let at = pole * period;
        Ok(Self { section: Section::new(Sum { k: at / (two + at) }, (two - at) / (two + at)) })
    }

    /// Filters one sample per channel and returns the output. A non-finite
    /// entry (or one so large that the output would overflow) leaves its
    /// channel untouched: the previous output is returned.
    #[inline]
    pub fn step(&mut self, u: &SVector<T, N>) -> SVector<T, N> {
        self.section.step(u)
    }

    /// The last output.
    #[inline]
    pub fn output(&self) -> &SVector<T, N> {
        self.section.output()
    }

    /// Puts the filter in steady state at `value` (input and output equal).
    pub fn reset(&mut self, value: &SVector<T, N>) {
        self.section.reset(value, value);
    }

    /// The discrete coefficients `(K, p)` of `K (1 + z^-1) / (1 - p z^-1)`.
    pub fn coefficients(&self) -> (T, T) {
        (self.section.numerator().k, self.section.pole())
    }
}
