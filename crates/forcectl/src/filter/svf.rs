//! State-variable filter `s/(b s + 1)`: a filtered derivative.

use nalgebra::SVector;

use super::section::{Numerator, Section};
use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("StateVariableFilter");

/// Configuration of a [`StateVariableFilter`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StateVariableFilterConfig<T> {
    /// Time constant `b` of `s/(b s + 1)` in seconds. Must exceed `T/2`, so
    /// that the discrete pole stays on the positive real axis, and be at
    /// most a quarter of the scalar's largest value, so that `2b + T` is
    /// finite.
    pub time_constant: T,
    /// Sampling period `T` in seconds.
    pub period: T,
}

/// The state-variable filter of Nemec & Zlajpah 1994 eq. 16, `G_f(s) = s/(b s + 1)`, on
/// `N` channels: a derivative band-limited at `1/b` rad/s (Nemec & Zlajpah 1994 Fig. 3).
/// By Tustin:
///
/// ```text
/// H(z) = g (1 - z^-1) / (1 - p z^-1),   g = 2/(T + 2b),   p = (2b - T)/(2b + T)
/// y(k) = p y(k-1) + g (u(k) - u(k-1))
/// ```
///
/// From rest, its unit-step response is `y(k) = g p^k`, the sampled analogue
/// of the continuous `e^(-t/b) / b`; the response to a ramp of slope `r`
/// settles at exactly `r`. Units: output = input units per second.
///
/// ```
/// use forcectl::filter::{StateVariableFilter, StateVariableFilterConfig};
/// use nalgebra::Vector1;
/// let cfg = StateVariableFilterConfig { time_constant: 0.05, period: 0.01 };
/// let mut f = StateVariableFilter::<f64, 1>::new(cfg).unwrap();
/// let mut y = 0.0;
/// for k in 0..400 {
///     y = f.step(&Vector1::new(2.0 * 0.01 * k as f64))[0]; // ramp of 2 units/s
/// }
/// assert!((y - 2.0).abs() < 1e-9);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct StateVariableFilter<T: Scalar, const N: usize> {
    section: Section<T, Difference<T>, N>,
}

/// The derivative numerator `g (u(k) - u(k-1))`.
#[derive(Clone, Copy, Debug)]
struct Difference<T> {
    g: T,
}

impl<T: Scalar> Numerator<T> for Difference<T> {
    #[inline]
    fn output(&self, pole_term: T, u: T, u_prev: T) -> T {
        pole_term + self.g * (u - u_prev)
    }
}

impl<T: Scalar, const N: usize> StateVariableFilter<T, N> {
    /// Validates the configuration and starts at rest (all zero).
    pub fn new(cfg: StateVariableFilterConfig<T>) -> Result<Self, ConfigError> {
        let period = CHECK.positive("period", cfg.period)?;
        let b = CHECK.positive("time_constant", cfg.time_constant)?;
        let two = T::of(2.0);
        if two * b <= period {
            return Err(CHECK.error("time_constant", b.to_f64(), Rule::Above((period / two).to_f64())));
        }
        // Above `MAX/4`, `2b + T` overflows and the pole `(2b − T)/(2b + T)`
        // is `inf/inf = NaN`: a filter that never outputs anything.
        let top = T::max_value().map_or(f64::MAX, |m| m.to_f64()) / 4.0;
        if b.to_f64() > top {
            return Err(CHECK.error("time_constant", b.to_f64(), Rule::AtMost(top)));
        }
        let g = two / (period + two * b);
        Ok(Self { section: Section::new(Difference { g }, (two * b - period) / (two * b + period)) })
    }

    /// Filters one sample per channel and returns the filtered derivative. A
    /// non-finite entry (or one whose derivative would overflow) leaves its
    /// channel untouched.
    #[inline]
    pub fn step(&mut self, u: &SVector<T, N>) -> SVector<T, N> {
        self.section.step(u)
    }

    /// The last filtered derivative.
    #[inline]
    pub fn output(&self) -> &SVector<T, N> {
        self.section.output()
    }

    /// Puts the filter at rest on a constant input `value` (derivative zero),
    /// so that the next sample's derivative is taken from `value`.
    pub fn reset(&mut self, value: &SVector<T, N>) {
        self.section.reset(value, &SVector::zeros());
    }

    /// The discrete coefficients `(g, p)` of `g (1 - z^-1) / (1 - p z^-1)`.
    pub fn coefficients(&self) -> (T, T) {
        (self.section.numerator().g, self.section.pole())
    }
}
