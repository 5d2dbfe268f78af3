//! The incremental PI force law of Nemec & Zlajpah 1994 eq. 9.

use nalgebra::SVector;

use super::limits::{Limiter, OutputLimits, Saturation};
use super::{big, clamp_abs};
use crate::Scalar;
use crate::error::{ConfigError, Interval, Rule};
use crate::scalar::all_finite;
use crate::validate::Check;

const CHECK: Check = Check::new("IncrementalPi");

/// Configuration of an [`IncrementalPi`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IncrementalPiConfig<T, const N: usize> {
    /// Force gain `K_f` per axis, `> 0`, in units of the output per newton
    /// (rad/N for a joint, m/N for a Cartesian translation; Nemec & Zlajpah 1994: 0.06 rad/N).
    pub gain: SVector<T, N>,
    /// Zero `ξ` of the PI per axis, in `[0, 1]` (Nemec & Zlajpah 1994: 0.997). `ξ = 0` is a
    /// pure integrator `K_f / (1 − z^-1)`; `ξ = 1` cancels the integrator
    /// and leaves the proportional law `u = K_f e`.
    pub xi: SVector<T, N>,
    /// Magnitude and rate limits of the output `q_d` (rad or m, rad/s or
    /// m/s), and the sampling period (Nemec & Zlajpah 1994: 10 ms).
    pub limits: OutputLimits<T, N>,
}

/// The discrete PI force law of Nemec & Zlajpah 1994 eq. 9 on `N` axes:
///
/// ```text
/// q_d(k) = q_d(k-1) + K_f (e(k) − ξ e(k-1)),     e = f_d − f  (N)
/// Q_d(z) / E(z) = K_f (1 − ξ z^-1) / (1 − z^-1)
/// ```
///
/// `q_d` is the force loop's position command `x_f` of Nemec & Zlajpah 1994 eq. 2 (rad or
/// m), positive in the direction that increases the force. Its impulse
/// response is `h(0) = K_f`, `h(k ≥ 1) = K_f (1 − ξ)`; its step response from
/// rest `q_d(k) = K_f ((k + 1) − k ξ)`. Equivalently, in position form,
/// `q_d(k) = K_f ξ e(k) + K_f (1 − ξ) Σ_{j ≤ k} e(j)`: a PI whose integral
/// gain per sample is `K_f (1 − ξ)`.
///
/// **Limits and anti-windup.** Each new `q_d(k)` is limited in magnitude and
/// rate by [`OutputLimits`] (about `q_d(k-1)`), and the *limited* value is
/// what is stored and used as `q_d(k-1)` next time. The state is the output,
/// so a saturated output accumulates nothing: as soon as the error reverses,
/// the output leaves the limit on the very next step. That is the law's
/// anti-windup.
///
/// **Gain change.** [`IncrementalPi::set_gain`] changes `K_f` between two
/// steps and keeps `q_d(k-1)` and `e(k-1)`: the next output is
/// `q_d(k) = q_d(k-1) + K_f' (e(k) − ξ e(k-1))`, the old output plus the new
/// gain's increment. Nothing else jumps (bumpless by construction); in
/// particular a zero error keeps the output exactly where it was.
///
/// **Non-finite errors.** A non-finite `e_i(k)` holds axis `i`: `q_d` and
/// `e(k-1)` keep their values, so the next finite error continues the law as
/// if the bad sample had not been taken.
///
/// ```
/// use forcectl::{IncrementalPi, IncrementalPiConfig, OutputLimits};
/// use nalgebra::Vector1;
/// let limits = OutputLimits { max: Vector1::new(0.5), max_rate: Vector1::new(10.0), period: 0.01 };
/// let cfg = IncrementalPiConfig { gain: Vector1::new(0.06), xi: Vector1::new(0.997), limits };
/// let mut pi = IncrementalPi::<f64, 1>::new(cfg).unwrap();
/// let e = Vector1::new(1.0); // 1 N too little force
/// assert!((pi.step(&e)[0] - 0.06).abs() < 1e-15); // K_f e(0)
/// assert!((pi.step(&e)[0] - 0.06 * (2.0 - 0.997)).abs() < 1e-15); // K_f (2 − ξ)
/// ```
#[derive(Clone, Copy, Debug)]
pub struct IncrementalPi<T: Scalar, const N: usize> {
    gain: SVector<T, N>,
    xi: SVector<T, N>,
    /// `K_f ξ`, per axis.
    gain_xi: SVector<T, N>,
    e_prev: SVector<T, N>,
    limiter: Limiter<T, N>,
}

impl<T: Scalar, const N: usize> IncrementalPi<T, N> {
    /// Validates the configuration (`gain > 0`, `ξ` in `[0, 1]`, the
    /// limits) and starts at rest: `q_d(-1) = 0`, `e(-1) = 0`.
    pub fn new(cfg: IncrementalPiConfig<T, N>) -> Result<Self, ConfigError> {
        CHECK.each("gain", &cfg.gain, Rule::Positive)?;
        CHECK.each("xi", &cfg.xi, Rule::Within(Interval::closed(0.0, 1.0)))?;
        let limiter = Limiter::checked(cfg.limits, &CHECK)?;
        Ok(Self {
            gain: cfg.gain,
            xi: cfg.xi,
            gain_xi: cfg.gain.component_mul(&cfg.xi),
            e_prev: SVector::zeros(),
            limiter,
        })
    }

    /// One step of eq. 9 with the force error `e = f_d − f` (N) per axis;
    /// returns the limited `q_d(k)`.
    ///
    /// Always inlined: the common path is a few vector operations, and the
    /// batched sweep (`forcectl_sim::sweep`) needs it compiled into its
    /// AVX2/AVX-512 functions rather than called at the baseline width.
    #[inline(always)]
    pub fn step(&mut self, error: &SVector<T, N>) -> SVector<T, N> {
        // All axes at once, with the operations of the per-axis loop of
        // `step_guarded` (so that the compiler can use vector instructions),
        // when every increment is finite: exactly when every error is finite
        // and no product overflows. Otherwise the guarded loop redoes the
        // step axis by axis.
        let inc = self.gain.component_mul(error) - self.gain_xi.component_mul(&self.e_prev);
        if !all_finite(inc.iter()) {
            return self.step_guarded(error);
        }
        for i in 0..N {
            let (q, s) = self.limiter.limit(i, self.limiter.output()[i] + inc[i]);
            self.limiter.commit(i, q, s);
        }
        self.e_prev = *error;
        *self.limiter.output()
    }

    /// [`step`](Self::step) axis by axis, holding an axis whose error is not
    /// finite and bounding overflowing products; out of line, as it is rare.
    #[cold]
    #[inline(never)]
    fn step_guarded(&mut self, error: &SVector<T, N>) -> SVector<T, N> {
        for i in 0..N {
            let e = error[i];
            if !e.finite() {
                self.limiter.hold(i);
                continue;
            }
            let (a, b) = (self.gain[i] * e, self.gain_xi[i] * self.e_prev[i]);
            let mut inc = a - b;
            if !inc.finite() {
                // Huge errors: both products may be ±inf; bound them so the
                // difference has the right sign and no NaN appears.
                inc = clamp_abs(a, big()) - clamp_abs(b, big());
            }
            let (q, s) = self.limiter.limit(i, self.limiter.output()[i] + inc);
            self.limiter.commit(i, q, s);
            self.e_prev[i] = e;
        }
        *self.limiter.output()
    }

    /// Replaces the gain `K_f` (checked like the configuration: finite and
    /// `> 0` per axis). On error the law is unchanged. Costs `N` checks and
    /// `N` products: cheap enough to call every tick. The output and the
    /// stored error are kept, so the change is bumpless (see the type's
    /// documentation).
    #[inline]
    pub fn set_gain(&mut self, gain: &SVector<T, N>) -> Result<(), ConfigError> {
        CHECK.each("gain", gain, Rule::Positive)?;
        self.gain = *gain;
        self.gain_xi = gain.component_mul(&self.xi);
        Ok(())
    }

    /// Engages the law bumplessly: sets the state as if the last step had
    /// seen the error `error` and delivered `output` (clamped to `±max`), so
    /// the next step returns `output + K_f (e(k) − ξ error)`. A non-finite
    /// entry leaves its axis's state as it was.
    pub fn reset(&mut self, output: &SVector<T, N>, error: &SVector<T, N>) {
        self.limiter.reset(output);
        for i in 0..N {
            if error[i].finite() {
                self.e_prev[i] = error[i];
            }
        }
    }

    /// The last output `q_d(k)`.
    #[inline]
    pub fn output(&self) -> &SVector<T, N> {
        self.limiter.output()
    }

    /// The gain `K_f` in force.
    #[inline]
    pub fn gain(&self) -> &SVector<T, N> {
        &self.gain
    }

    /// The zero `ξ`.
    pub fn xi(&self) -> &SVector<T, N> {
        &self.xi
    }

    /// The error `e(k-1)` the next step will use.
    pub fn last_error(&self) -> &SVector<T, N> {
        &self.e_prev
    }

    /// The output limits.
    pub fn limits(&self) -> &OutputLimits<T, N> {
        self.limiter.limits()
    }

    /// Per axis, on which side the last step's output was limited.
    #[inline]
    pub fn saturation(&self) -> &[Saturation; N] {
        self.limiter.saturation()
    }
}
