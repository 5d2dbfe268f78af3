//! The general outer force law of Pérez-Ubeda et al. 2020 Table 1 (eq. 6–10).

use nalgebra::SVector;

use super::limits::{Limiter, OutputLimits, Saturation};
use super::{big, clamp_abs};
use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("OuterLaw");

/// The transfer time constant (s) the named configurations use: how fast
/// the offset left by a bumpless gain change or engage fades, when the law
/// has no integrator to hold it.
pub const DEFAULT_TRANSFER_TIME_CONSTANT: f64 = 0.1;

/// The gains of an [`OuterLaw`], per axis; every entry finite and `>= 0`
/// (see the sign convention of [`OuterLaw`]). Units are given for an output
/// `u` in "units of u" (m/s for a velocity inner loop, m for a position one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OuterGains<T, const N: usize> {
    /// Proportional gain `K_pf` (u per N). Pérez-Ubeda et al. 2020 Table 6: 0.001.
    pub kp: SVector<T, N>,
    /// Derivative gain `K_df` (u per N/s) on the backward difference of the
    /// error. Pérez-Ubeda et al. 2020 Table 6 (PD): 0.03.
    pub kd: SVector<T, N>,
    /// Integral gain `K_if` (u per N s). Pérez-Ubeda et al. 2020 Table 6: 0.0001.
    pub ki: SVector<T, N>,
    /// Velocity feedback gain `K_vf` (u per unit of velocity). Pérez-Ubeda et al. 2020
    /// Table 6: 0.03.
    pub kv: SVector<T, N>,
    /// Feed-forward gain on the force reference (u per N): the constant
    /// `FF` gain of Pérez-Ubeda et al. 2020 §6.2.2, Table 6: 1e-6.
    pub kff: SVector<T, N>,
}

impl<T: Scalar, const N: usize> OuterGains<T, N> {
    /// All gains zero.
    pub fn zeros() -> Self {
        let z = SVector::zeros();
        Self { kp: z, kd: z, ki: z, kv: z, kff: z }
    }

    /// Every gain finite and `>= 0`.
    fn validate(&self) -> Result<(), ConfigError> {
        CHECK.each("kp", &self.kp, Rule::NonNegative)?;
        CHECK.each("kd", &self.kd, Rule::NonNegative)?;
        CHECK.each("ki", &self.ki, Rule::NonNegative)?;
        CHECK.each("kv", &self.kv, Rule::NonNegative)?;
        CHECK.each("kff", &self.kff, Rule::NonNegative)
    }
}

/// Configuration of an [`OuterLaw`]. The named constructors give the laws of
/// Pérez-Ubeda et al. 2020 Table 1 with the integral bound at the output bound and the
/// default transfer time constant; change either with struct update syntax.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OuterLawConfig<T, const N: usize> {
    /// The gains.
    pub gains: OuterGains<T, N>,
    /// Bound on the integral term `|K_i ∫e dt|` per axis, in units of `u`,
    /// `>= 0` (anti-windup).
    pub integral_max: SVector<T, N>,
    /// Time constant `τ` (s, `> 0`) with which the transfer offset of a
    /// bumpless gain change or engage decays: by `exp(−T/τ)` per step.
    pub transfer_time_constant: T,
    /// Magnitude and rate limits of `u`; `limits.period` is also the law's
    /// sampling period `T`.
    pub limits: OutputLimits<T, N>,
}

impl<T: Scalar, const N: usize> OuterLawConfig<T, N> {
    /// A configuration with the given gains, `integral_max = limits.max`
    /// and `transfer_time_constant =` [`DEFAULT_TRANSFER_TIME_CONSTANT`].
    pub fn with_gains(gains: OuterGains<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self { gains, integral_max: limits.max, transfer_time_constant: T::of(DEFAULT_TRANSFER_TIME_CONSTANT), limits }
    }

    /// P: `u = K_p e`.
    pub fn p(kp: SVector<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self::with_gains(OuterGains { kp, ..OuterGains::zeros() }, limits)
    }

    /// PD, Pérez-Ubeda et al. 2020 eq. 6: `u = K_p e + K_d de/dt`.
    pub fn pd(kp: SVector<T, N>, kd: SVector<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self::with_gains(OuterGains { kp, kd, ..OuterGains::zeros() }, limits)
    }

    /// PV, Pérez-Ubeda et al. 2020 eq. 7: `u = K_p e − K_v ẋ`.
    pub fn pv(kp: SVector<T, N>, kv: SVector<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self::with_gains(OuterGains { kp, kv, ..OuterGains::zeros() }, limits)
    }

    /// PI: `u = K_p e + K_i ∫e dt`.
    pub fn pi(kp: SVector<T, N>, ki: SVector<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self::with_gains(OuterGains { kp, ki, ..OuterGains::zeros() }, limits)
    }

    /// PID, Pérez-Ubeda et al. 2020 eq. 8: `u = K_p e + K_d de/dt + K_i ∫e dt`.
    pub fn pid(kp: SVector<T, N>, kd: SVector<T, N>, ki: SVector<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self::with_gains(OuterGains { kp, kd, ki, ..OuterGains::zeros() }, limits)
    }

    /// PIV, Pérez-Ubeda et al. 2020 eq. 9: `u = K_p e − K_v ẋ + K_i ∫e dt`.
    pub fn piv(kp: SVector<T, N>, ki: SVector<T, N>, kv: SVector<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self::with_gains(OuterGains { kp, ki, kv, ..OuterGains::zeros() }, limits)
    }

    /// P+FF, Pérez-Ubeda et al. 2020 eq. 10: `u = K_ff f_d + K_p e`, the feed-forward a
    /// constant gain on the force reference (Pérez-Ubeda et al. 2020 §6.2.2).
    pub fn p_ff(kp: SVector<T, N>, kff: SVector<T, N>, limits: OutputLimits<T, N>) -> Self {
        Self::with_gains(OuterGains { kp, kff, ..OuterGains::zeros() }, limits)
    }
}

/// The inputs of one step of an [`OuterLaw`], per axis. Every entry must be
/// finite for its axis to be updated, including the velocity of a law
/// without velocity feedback (pass zero there).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OuterInput<T, const N: usize> {
    /// Force reference `f_d` (N).
    pub force_ref: SVector<T, N>,
    /// Measured force `f` (N).
    pub force: SVector<T, N>,
    /// Measured velocity `ẋ` along the axis, positive in the direction of
    /// positive `u` (m/s or rad/s).
    pub velocity: SVector<T, N>,
}

/// The gains as the step uses them, with the period folded in.
#[derive(Clone, Copy, Debug)]
struct Coefficients<T: Scalar, const N: usize> {
    kp: SVector<T, N>,
    /// `K_d / T`.
    kd_t: SVector<T, N>,
    /// `K_i T`.
    ki_t: SVector<T, N>,
    kv: SVector<T, N>,
    kff: SVector<T, N>,
}

impl<T: Scalar, const N: usize> Coefficients<T, N> {
    fn new(g: &OuterGains<T, N>, period: T, inv_period: T) -> Self {
        let scaled = |k: &SVector<T, N>, f: T| k.map(|k| scaled(k, f));
        Self { kp: g.kp, kd_t: scaled(&g.kd, inv_period), ki_t: scaled(&g.ki, period), kv: g.kv, kff: g.kff }
    }

    /// `K_p e + (K_d/T) Δe − K_v ẋ + K_ff f_d` on axis `i < N`, with `e`,
    /// `ẋ`, `f_d` finite and `Δe` finite or ±inf (the difference of two
    /// finite errors may overflow). If the plain sum is not finite (an
    /// overflow, or `0 · inf` in the derivative), `Δe` and every product are
    /// clamped to `±big` first, which gives a finite sum of the right sign.
    #[inline(always)]
    fn terms(&self, i: usize, e: T, de: T, v: T, fd: T) -> T {
        let (kp, kd_t, kv, kff) = (self.kp[i], self.kd_t[i], self.kv[i], self.kff[i]);
        let s = kp * e + kd_t * de - kv * v + kff * fd;
        if s.finite() { s } else { terms_clamped([kp, kd_t, kv, kff], e, de, v, fd) }
    }
}

/// The coefficient `k f` of a gain `k >= 0` with the period or its inverse
/// `f > 0`. `K_d / T` and `K_i T` overflow for absurd gains, and `1/T` for a
/// subnormal period; an infinite coefficient times a zero error (and
/// `0 · inf` itself) would be NaN. So a zero gain gives a zero coefficient
/// and the others are kept within `big`, like every term of the step.
#[inline(always)]
fn scaled<T: Scalar>(k: T, f: T) -> T {
    if k == T::zero() {
        return T::zero();
    }
    let (x, b) = (k * f, big::<T>()); // k > 0 and f > 0: `x` is >= 0 or +inf, never NaN
    if x > b { b } else { x }
}

/// `K_d / K_p` and `K_i / K_p` per axis, zero where `K_p = 0`.
fn ratios_to_kp<T: Scalar, const N: usize>(g: &OuterGains<T, N>) -> [SVector<T, N>; 2] {
    let per_kp = |k: &SVector<T, N>| k.zip_map(&g.kp, |k, kp| if kp > T::zero() { k / kp } else { T::zero() });
    [per_kp(&g.kd), per_kp(&g.ki)]
}

/// [`Coefficients::terms`] with every product clamped to `±big`, given the
/// axis's coefficients `[K_p, K_d/T, K_v, K_ff]` (by value: out of line,
/// an axis index would need a bounds check, hence a panic path, here).
#[cold]
#[inline(never)]
fn terms_clamped<T: Scalar>(k: [T; 4], e: T, de: T, v: T, fd: T) -> T {
    let b = big();
    let d = k[1] * clamp_abs(de, b);
    clamp_abs(k[0] * e, b) + clamp_abs(d, b) - clamp_abs(k[2] * v, b) + clamp_abs(k[3] * fd, b)
}

/// Conditional integration: the integral term after a step whose output `u`
/// saturated on side `s`, given the old and the candidate integral terms and
/// `fit = u − v` (the integral term that would make the command exactly `u`).
/// An increment that pushes into the saturation is taken only up to `fit`.
/// Kept out of line: the step's common, unsaturated path stays short.
#[cold]
#[inline(never)]
fn conditional_integral<T: Scalar>(s: Saturation, fit: T, i_old: T, i_new: T) -> T {
    match s {
        Saturation::High if i_new > i_old => {
            if fit > i_old {
                fit
            } else {
                i_old
            }
        }
        Saturation::Low if i_new < i_old => {
            if fit < i_old {
                fit
            } else {
                i_old
            }
        }
        _ => i_new,
    }
}

/// The general outer force law of Pérez-Ubeda et al. 2020 Table 1 on `N` axes:
///
/// ```text
/// u = K_p e + K_d de/dt + K_i ∫e dt − K_v ẋ + K_ff f_d,      e = f_d − f  (N)
/// ```
///
/// P, PD (eq. 6), PV (eq. 7), PI, PID (eq. 8), PIV (eq. 9) and P+FF (eq. 10)
/// are this law with some gains zero; [`OuterLawConfig`] has a named
/// constructor for each. `u` is the command to the robot's inner motion loop,
/// positive in the direction that increases the measured force; `ẋ` is the
/// measured velocity along the same direction, so `−K_v ẋ` damps the motion
/// into the environment. All gains are `>= 0`.
///
/// # Discretisation (period `T = limits.period`)
///
/// ```text
/// D(k) = K_d (e(k) − e(k-1)) / T          backward difference
/// I(k) = I(k-1) + K_i T e(k)              backward Euler, bounded by ±integral_max
/// u(k) = limit( K_p e(k) + D(k) + I(k) − K_v ẋ(k) + K_ff f_d(k) + o(k-1) )
/// o(k) = exp(−T/τ) o(k-1)                 the transfer offset, zero unless set
/// ```
///
/// The derivative is the plain numerical derivative of the error the paper
/// uses (it includes the reference's derivative `ḟ_d`, as eq. 6 does): it
/// amplifies sensor noise by up to `2 K_d / T` per newton, which is why PD
/// scores worst in Pérez-Ubeda et al. 2020 §6.2.1 and Table 6. The first step after [`new`],
/// [`reset`] or a held sample uses `Δe = 0` (no kick), and so does
/// [`engage`], which counts as a step. The
/// integral term `I` is stored in units of `u`, so changing `K_i` alone only
/// changes future increments. `limit` is the [`Limiter`]: magnitude, then
/// rate about `u(k-1)`.
///
/// # Anti-windup
///
/// The integral term is clamped to `±integral_max`, and integration is
/// conditional: if the output `u(k)` computed with the new `I(k)` is
/// saturated ([`Saturation::High`] or [`Saturation::Low`], by the magnitude
/// or the rate limit) and the increment `K_i T e(k)` points into that
/// saturation, the integral moves only as far as the delivered output:
///
/// ```text
/// High:  I(k) = max( I(k-1), u(k) − v(k) )      v(k): every term but I, o(k-1) included
/// Low:   I(k) = min( I(k-1), u(k) − v(k) )
/// ```
///
/// so the unlimited command never runs past the delivered one because of the
/// integral, and an integral already beyond it stays where it was. The
/// output itself is `u(k)` either way. (Dropping the increment altogether
/// would stall a law whose integral is faster than its rate limit.)
///
/// # Bumpless gain change and engage
///
/// [`OuterLaw::set_gains`] and [`OuterLaw::engage`] are *bumpless* in this
/// sense: right after them, the law's state is such that its new gains, fed
/// the inputs of the last step, command exactly the output `u(k-1)` that was
/// delivered. Hence the next output is
///
/// ```text
/// u(k) = u(k-1) + [v'(k) − v'(k-1)] + K_i' T e(k)      (while not saturated)
/// ```
///
/// with `v' = K_p' e + (K_d'/T) Δe − K_v' ẋ + K_ff' f_d` the non-integral
/// terms under the new gains: the command moves only by what the new law
/// adds, never by the change of gains itself. The needed offset
/// `r = u(k-1) − v'(k-1)` goes into the integral term as far as
/// `±integral_max` allows when the axis has integral action (`K_i' > 0`);
/// the remainder (all of it without integral action, including an integral
/// term left by a previous law) becomes the transfer offset `o`, which
/// decays with the time constant `τ`, handing the command over smoothly to
/// the new law's own value.
///
/// # Non-finite inputs
///
/// An axis with a non-finite `f_d`, `f` or `ẋ`, or whose error `f_d − f`
/// overflows, holds its output and its state for that step (the next step's
/// derivative restarts with `Δe = 0`); see also the robustness notes of
/// [`crate::law`].
///
/// ```
/// use forcectl::{OuterInput, OuterLaw, OuterLawConfig, OutputLimits};
/// use nalgebra::Vector1;
/// let limits = OutputLimits { max: Vector1::new(0.05), max_rate: Vector1::new(10.0), period: 0.002 };
/// // PI of Pérez-Ubeda et al. 2020 Table 6: K_pf = 0.001, K_if = 0.0001.
/// let cfg = OuterLawConfig::pi(Vector1::new(0.001), Vector1::new(0.0001), limits);
/// let mut law = OuterLaw::<f64, 1>::new(cfg).unwrap();
/// let x = OuterInput { force_ref: Vector1::new(5.0), force: Vector1::new(3.0), velocity: Vector1::new(0.0) };
/// let u = law.step(&x)[0];
/// assert!((u - (0.001 * 2.0 + 0.0001 * 0.002 * 2.0)).abs() < 1e-15);
/// ```
///
/// [`new`]: OuterLaw::new
/// [`reset`]: OuterLaw::reset
/// [`engage`]: OuterLaw::engage
#[derive(Clone, Copy, Debug)]
pub struct OuterLaw<T: Scalar, const N: usize> {
    gains: OuterGains<T, N>,
    /// `[K_d / K_p, K_i / K_p]` of the gains last set by `new` or
    /// `set_gains`: the adaptive retuning keeps them.
    per_kp: [SVector<T, N>; 2],
    c: Coefficients<T, N>,
    period: T,
    inv_period: T,
    transfer_time_constant: T,
    /// `exp(−T/τ)`.
    decay: T,
    /// `min(integral_max, big)`.
    integral_max: SVector<T, N>,
    integral: SVector<T, N>,
    offset: SVector<T, N>,
    /// Signals of the last step: error, its difference, velocity, reference.
    e_prev: SVector<T, N>,
    de_prev: SVector<T, N>,
    v_prev: SVector<T, N>,
    fd_prev: SVector<T, N>,
    /// Whether `e_prev` is the previous sample's error (else `Δe = 0`).
    primed: [bool; N],
    limiter: Limiter<T, N>,
}

impl<T: Scalar, const N: usize> OuterLaw<T, N> {
    /// Validates the configuration (gains finite and `>= 0`,
    /// `integral_max >= 0`, `transfer_time_constant > 0`, the limits) and
    /// starts at rest: output, integral, offset and stored signals zero.
    pub fn new(cfg: OuterLawConfig<T, N>) -> Result<Self, ConfigError> {
        cfg.gains.validate()?;
        CHECK.each("integral_max", &cfg.integral_max, Rule::NonNegative)?;
        let tau = CHECK.positive("transfer_time_constant", cfg.transfer_time_constant)?;
        let limiter = Limiter::checked(cfg.limits, &CHECK)?;
        let period = cfg.limits.period;
        let inv_period = T::one() / period;
        let b = big::<T>();
        let z = SVector::zeros();
        Ok(Self {
            gains: cfg.gains,
            per_kp: ratios_to_kp(&cfg.gains),
            c: Coefficients::new(&cfg.gains, period, inv_period),
            period,
            inv_period,
            transfer_time_constant: tau,
            decay: (-(period / tau)).exp(),
            integral_max: cfg.integral_max.map(|m| if m > b { b } else { m }),
            integral: z,
            offset: z,
            e_prev: z,
            de_prev: z,
            v_prev: z,
            fd_prev: z,
            primed: [false; N],
            limiter,
        })
    }

    /// One step of the law; returns the limited command `u(k)`.
    #[inline]
    pub fn step(&mut self, x: &OuterInput<T, N>) -> SVector<T, N> {
        for i in 0..N {
            self.step_axis(i, x);
        }
        *self.limiter.output()
    }

    /// [`step`](Self::step) on axis `i < N`.
    #[inline(always)]
    fn step_axis(&mut self, i: usize, x: &OuterInput<T, N>) {
        let (fd, v) = (x.force_ref[i], x.velocity[i]);
        // A finite error implies finite `f_d` and `f` (and no overflow).
        let e = fd - x.force[i];
        if !(e.finite() && v.finite()) {
            self.primed[i] = false;
            self.limiter.hold(i);
            return;
        }
        let de = if self.primed[i] { e - self.e_prev[i] } else { T::zero() };
        let base = self.c.terms(i, e, de, v, fd) + self.offset[i];

        let i_old = self.integral[i];
        let i_new = clamp_abs(i_old + self.c.ki_t[i] * e, self.integral_max[i]);
        let (u, s) = self.limiter.limit(i, base + i_new);
        self.integral[i] = i_new;
        if s != Saturation::None {
            self.integral[i] = conditional_integral(s, u - base, i_old, i_new);
        }
        self.limiter.commit(i, u, s);

        self.offset[i] *= self.decay;
        self.e_prev[i] = e;
        self.de_prev[i] = de;
        self.v_prev[i] = v;
        self.fd_prev[i] = fd;
        self.primed[i] = true;
    }

    /// Replaces the gains bumplessly (see the type's documentation). The
    /// gains are checked like the configuration's; on error the law is
    /// unchanged. The output is not changed by the call itself.
    ///
    /// ```
    /// use forcectl::{OuterGains, OuterInput, OuterLaw, OuterLawConfig, OutputLimits};
    /// use nalgebra::Vector1;
    /// let v = Vector1::new;
    /// let limits = OutputLimits { max: v(1.0), max_rate: v(100.0), period: 0.01 };
    /// let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::p(v(0.05), limits)).unwrap();
    /// let x = OuterInput { force_ref: v(6.0), force: v(2.0), velocity: v(0.0) };
    /// assert!((law.step(&x)[0] - 0.2).abs() < 1e-15);
    /// // Switch to a PI with a smaller K_p: the integral term takes up the
    /// // difference, and the same inputs give the same command plus K_i T e.
    /// let pi = OuterGains { kp: v(0.02), ki: v(0.1), ..OuterGains::zeros() };
    /// law.set_gains(&pi).unwrap();
    /// assert!((law.step(&x)[0] - (0.2 + 0.1 * 0.01 * 4.0)).abs() < 1e-12);
    /// ```
    pub fn set_gains(&mut self, gains: &OuterGains<T, N>) -> Result<(), ConfigError> {
        gains.validate()?;
        self.apply_gains(gains);
        Ok(())
    }

    fn apply_gains(&mut self, gains: &OuterGains<T, N>) {
        self.gains = *gains;
        self.per_kp = ratios_to_kp(gains);
        self.c = Coefficients::new(gains, self.period, self.inv_period);
        for i in 0..N {
            self.absorb_last(i);
        }
    }

    /// The retuning of the adaptive gain ([`AdaptableGain`](super::AdaptableGain)),
    /// on every adapted tick: sets `K_p` of each axis to `gain[i]` and scales
    /// `K_d` and `K_i` with it, keeping their ratios to `K_p` from the last
    /// [`new`](Self::new) or [`set_gains`](Self::set_gains), bumplessly as
    /// `set_gains` would. An axis keeps its gains and state when `gain[i]`
    /// is its `K_p` already or not finite and positive, when its `K_p` is
    /// zero, or when a scaled gain would overflow, so every gain stays
    /// finite and `>= 0` without the check of `set_gains`.
    pub(super) fn scale_loop_gain(&mut self, gain: &SVector<T, N>) {
        for i in 0..N {
            let _ = self.scale_axis_gain(i, gain[i]);
        }
    }

    /// [`scale_loop_gain`](Self::scale_loop_gain) then [`step`](Self::step),
    /// axis by axis: the same state and output, in one pass.
    #[inline]
    pub(super) fn step_with_loop_gain(&mut self, gain: &SVector<T, N>, x: &OuterInput<T, N>) -> SVector<T, N> {
        for i in 0..N {
            let _ = self.scale_axis_gain(i, gain[i]);
            self.step_axis(i, x);
        }
        *self.limiter.output()
    }

    /// The reduced gain of the task phases ([`ScaledLaw`](crate::law::ScaledLaw)):
    /// `K_p` and `K_d` from `from` to `to` times the full gains, the
    /// integral held (its coefficient zero, its term handed bumplessly to
    /// the decaying transfer offset) while `to < 1`, restored at `to = 1`.
    /// [`gains`](Self::gains) reports the scaled `K_i` the law returns to.
    pub(super) fn rescale_proportional(&mut self, from: T, to: T) {
        let hold = to < T::one();
        for i in 0..N {
            let k = self.gains.kp[i] / from * to;
            if self.scale_axis_gain(i, k) && hold {
                self.c.ki_t[i] = T::zero();
                self.absorb_last(i);
            }
        }
    }

    /// [`scale_loop_gain`](Self::scale_loop_gain) on axis `i < N`, to `K_p = k`;
    /// whether the gains changed.
    #[inline(always)]
    fn scale_axis_gain(&mut self, i: usize, k: T) -> bool {
        let [kd_per_kp, ki_per_kp] = &self.per_kp;
        let (kd, ki) = (k * kd_per_kp[i], k * ki_per_kp[i]);
        let kp = self.gains.kp[i];
        // For a finite `k > 0` both scaled gains are `>= 0` (the ratios are
        // finite and `>= 0`), so the larger is finite exactly when both are.
        let larger = if kd > ki { kd } else { ki };
        if k == kp || !(k > T::zero() && kp > T::zero() && k.finite() && larger.finite()) {
            return false;
        }
        (self.gains.kp[i], self.gains.kd[i], self.gains.ki[i]) = (k, kd, ki);
        (self.c.kp[i], self.c.kd_t[i], self.c.ki_t[i]) = (k, scaled(kd, self.inv_period), scaled(ki, self.period));
        self.absorb_last(i);
        true
    }

    /// The bumpless hand-over of axis `i` to new coefficients: the integral
    /// term and offset that make them command the last output `u(k-1)` from
    /// the last step's signals.
    #[inline(always)]
    fn absorb_last(&mut self, i: usize) {
        let v = self.c.terms(i, self.e_prev[i], self.de_prev[i], self.v_prev[i], self.fd_prev[i]);
        self.absorb(i, self.limiter.output()[i], v);
    }

    /// Engages the law on the robot's current command `command` (units of
    /// `u`): processes the inputs of this step as [`OuterLaw::step`] would,
    /// but sets the integral term and transfer offset so that the output of
    /// this step is exactly `command` (clamped to `±max`; the rate limit does
    /// not apply to the command taken over). From the next step on, the law
    /// continues bumplessly (see the type's documentation). An axis whose
    /// command or input is not finite is left as it was.
    pub fn engage(&mut self, command: &SVector<T, N>, x: &OuterInput<T, N>) -> SVector<T, N> {
        for i in 0..N {
            let (fd, v) = (x.force_ref[i], x.velocity[i]);
            let e = fd - x.force[i];
            if !(command[i].finite() && e.finite() && v.finite()) {
                self.limiter.hold(i);
                continue;
            }
            let u = clamp_abs(command[i], self.limiter.limits().max[i]);
            self.absorb(i, u, self.c.terms(i, e, T::zero(), v, fd));
            self.limiter.set(i, u);
            self.e_prev[i] = e;
            self.de_prev[i] = T::zero();
            self.v_prev[i] = v;
            self.fd_prev[i] = fd;
            self.primed[i] = true;
        }
        *self.limiter.output()
    }

    /// Returns to rest, as after [`OuterLaw::new`]: output, integral term,
    /// transfer offset and stored signals zero.
    pub fn reset(&mut self) {
        let z = SVector::zeros();
        (self.integral, self.offset) = (z, z);
        (self.e_prev, self.de_prev, self.v_prev, self.fd_prev) = (z, z, z, z);
        self.primed = [false; N];
        self.limiter.reset(&z);
    }

    /// Splits `r = target − v` (the integral term plus offset needed for the
    /// non-integral terms `v` to give `target`) between the integral term,
    /// within its bound when the axis integrates, and the transfer offset.
    fn absorb(&mut self, i: usize, target: T, v: T) {
        let r = target - v;
        let integral = if self.c.ki_t[i] != T::zero() { clamp_abs(r, self.integral_max[i]) } else { T::zero() };
        self.integral[i] = integral;
        self.offset[i] = clamp_abs(r - integral, big());
    }

    /// The last output `u(k)`.
    #[inline]
    pub fn output(&self) -> &SVector<T, N> {
        self.limiter.output()
    }

    /// Per axis, on which side the last step's output was limited.
    #[inline]
    pub fn saturation(&self) -> &[Saturation; N] {
        self.limiter.saturation()
    }

    /// The gains in force.
    pub fn gains(&self) -> &OuterGains<T, N> {
        &self.gains
    }

    /// The integral term `I = K_i ∫e dt` (units of `u`).
    pub fn integral(&self) -> &SVector<T, N> {
        &self.integral
    }

    /// The transfer offset `o` the next step adds (units of `u`).
    pub fn transfer_offset(&self) -> &SVector<T, N> {
        &self.offset
    }

    /// The output limits; `limits().period` is the sampling period.
    pub fn limits(&self) -> &OutputLimits<T, N> {
        self.limiter.limits()
    }

    /// The configuration in force, with the current gains (and
    /// `integral_max` as used: at most `MAX/8` of the scalar type).
    pub fn config(&self) -> OuterLawConfig<T, N> {
        OuterLawConfig {
            gains: self.gains,
            integral_max: self.integral_max,
            transfer_time_constant: self.transfer_time_constant,
            limits: *self.limiter.limits(),
        }
    }
}
