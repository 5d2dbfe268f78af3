//! Recursive least-squares estimate of the sensor + environment stiffness
//! from filtered derivatives (Nemec & Zlajpah 1994 §2.3, eq. 16).

use nalgebra::{SVector, Vector2};

use super::clamp;
use crate::Scalar;
use crate::error::{ConfigError, Interval, Rule};
use crate::filter::{StateVariableFilter, StateVariableFilterConfig};
use crate::validate::Check;

const CHECK: Check = Check::new("StiffnessEstimator");

/// The forgetting factor `λ` of the [`StiffnessEstimator`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Forgetting<T: Scalar, const N: usize> {
    /// A constant `λ` in `(0, 1]`; the estimator's memory is about
    /// `1 / (1 - λ)` updates (`λ = 1`: plain least squares, infinite memory).
    Constant {
        /// The forgetting factor, `(0, 1]`.
        lambda: T,
    },
    /// The variable forgetting factor of Fortescue, Kershenbaum & Ydstie,
    /// "Implementation of self-tuning regulators with variable forgetting
    /// factors" (*Automatica* 17(6), 1981; Nemec & Zlajpah 1994 ref. \[3\]): forget as much
    /// as the prediction error says the model is wrong, so that the weighted
    /// sum of squared a-posteriori errors stays at `Σ0`:
    ///
    /// ```text
    /// λ(k) = 1 - ε(k)² / (Σ0 (1 + φ(k) P(k-1) φ(k))),   clamped to [λ_min, 1]
    /// ```
    ///
    /// with `ε` the a-priori prediction error. Choose `Σ0 = σ² N_0`: `σ²` the
    /// variance of `ε` from noise alone (`(N/s)²`, the filtered force
    /// derivative's noise) and `N_0` the memory, in updates, wanted while the
    /// model fits. A large error (a stiffness change) drops `λ` towards
    /// `λ_min` and the estimator re-learns within a few updates.
    Variable {
        /// `Σ0` per axis, `> 0`, in `(N/s)²` (or `(N m/s)²` for torque axes).
        sigma0: SVector<T, N>,
        /// The lower clamp `λ_min`, `(0, 1]`.
        lambda_min: T,
    },
}

/// Configuration of a [`StiffnessEstimator`]. Units for an axis in rad and
/// N (a joint, as Nemec & Zlajpah's 350 N/rad); for m, read m for rad.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StiffnessEstimatorConfig<T: Scalar, const N: usize> {
    /// Sampling period `T` in s (the main period, Nemec & Zlajpah 1994: 0.01 s).
    pub period: T,
    /// Time constant `b` of the state-variable filter `s/(b s + 1)` (Nemec & Zlajpah 1994
    /// eq. 16), in s; `> T/2`.
    pub filter_time_constant: T,
    /// Constant or variable forgetting.
    pub forgetting: Forgetting<T, N>,
    /// Estimate before any data, N/rad; within the estimate bounds.
    pub initial_estimate: SVector<T, N>,
    /// Lower bound of the estimate, N/rad; `> 0` (the gain divides by it).
    pub estimate_min: SVector<T, N>,
    /// Upper bound of the estimate, N/rad; `>= estimate_min`.
    pub estimate_max: SVector<T, N>,
    /// Initial covariance `P(0)`, `(s/rad)²`; within the covariance bounds.
    /// Large against `1 / Σ dx_f²` means little trust in the initial estimate.
    pub initial_covariance: SVector<T, N>,
    /// Lower bound of `P`, `> 0`: keeps the estimator able to follow a change
    /// after long excitation with `λ = 1`.
    pub covariance_min: SVector<T, N>,
    /// Upper bound of `P`, `>= covariance_min`: limits the jump one update can
    /// make after a long forgetting.
    pub covariance_max: SVector<T, N>,
    /// Update only while `|dx_f|` exceeds this, rad/s; `>= 0`. Without motion
    /// `dF_f = K_se dx_f` says nothing about `K_se` and noise would drift it.
    pub excitation_threshold: SVector<T, N>,
    /// Updates an axis needs before its estimate counts as data
    /// ([`StiffnessEstimator::has_data`]).
    pub min_updates: u32,
}

impl<T: Scalar, const N: usize> StiffnessEstimatorConfig<T, N> {
    /// A configuration around a nominal stiffness (N/rad) for the 10 ms main
    /// period, scaled by the smallest useful filtered velocity `v` (rad/s,
    /// `> 0`, used as the excitation threshold):
    ///
    /// | field | value |
    /// |---|---|
    /// | `period` | 0.01 s |
    /// | `filter_time_constant` | 0.05 s (5 periods, derivative band 20 rad/s) |
    /// | `forgetting` | constant, `λ = 0.995` (memory ≈ 200 updates, 2 s of excited contact) |
    /// | `initial_estimate` | `nominal` |
    /// | estimate bounds | `[nominal / 20, 20 nominal]` |
    /// | `initial_covariance` | `10³ / v²` (the initial estimate weighs as 10⁻³ of one sample at `v`) |
    /// | covariance bounds | `[10⁻⁸ / v², 10⁶ / v²]` (the floor is a memory of 10⁶ updates at `10 v`) |
    /// | `min_updates` | 10 (0.1 s of excitation) |
    ///
    /// ```
    /// use forcectl::adapt::{StiffnessEstimator, StiffnessEstimatorConfig};
    /// use nalgebra::Vector1;
    /// let cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(350.0), Vector1::new(0.01));
    /// assert!(StiffnessEstimator::new(cfg).is_ok());
    /// ```
    pub fn nominal(nominal: SVector<T, N>, velocity_threshold: SVector<T, N>) -> Self {
        let scale = velocity_threshold.map(|v| T::one() / (v * v));
        Self {
            period: T::of(0.01),
            filter_time_constant: T::of(0.05),
            forgetting: Forgetting::Constant { lambda: T::of(0.995) },
            initial_estimate: nominal,
            estimate_min: nominal / T::of(20.0),
            estimate_max: nominal * T::of(20.0),
            initial_covariance: scale * T::of(1e3),
            covariance_min: scale * T::of(1e-8),
            covariance_max: scale * T::of(1e6),
            excitation_threshold: velocity_threshold,
            min_updates: 10,
        }
    }
}

/// Estimates the stiffness `K_se` of sensor and environment per axis (Nemec & Zlajpah 1994
/// §2.3): force `F` and position `x` of each axis pass through the
/// state-variable filter `s/(b s + 1)` (eq. 16, Tustin, see
/// [`StateVariableFilter`]), and an independent scalar recursive
/// least-squares estimator per axis fits
///
/// ```text
/// dF_f = K_se dx_f          (regressor φ = dx_f, output y = dF_f)
/// ε = y - K̂ φ,   P ← P / (λ + φ² P),   K̂ ← K̂ + P φ ε   (the new P)
/// ```
///
/// (run as `1/P ← λ/P + φ²`, the same recursion without a division between
/// one update and the next).
///
/// so the contact position never has to be known. `F` is the contact force,
/// positive when pressing, and `x` grows into the surface, so that `K_se > 0`.
///
/// Guards:
/// - nothing updates until [`arm`](Self::arm) (the `CALIBRATE FS` hook);
/// - an axis updates only while the caller reports contact and
///   `|dx_f| > excitation_threshold`. At each new contact the axis's filter
///   restarts from the current sample, so that `dF_f = K_se dx_f` holds from
///   the first sample of contact instead of after a transient (before contact
///   `F = 0`, not `K_se (x - x_c)`);
/// - the estimate is clamped to `[estimate_min, estimate_max]`, `P` to
///   `[covariance_min, covariance_max]`, `λ` to `[λ_min, 1]`;
/// - a sample whose `F` or `x` is non-finite is skipped for its axis (the
///   filter is not stepped, so both channels stay in step); an update whose
///   arithmetic overflows is dropped. The state only ever holds finite values
///   inside their bounds.
///
/// ```
/// use forcectl::adapt::{StiffnessEstimator, StiffnessEstimatorConfig};
/// use nalgebra::Vector1;
/// let cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(100.0), Vector1::new(0.01));
/// let mut est = StiffnessEstimator::new(cfg).unwrap();
/// est.arm();
/// for k in 0..100 {
///     let x = 0.1 + 0.05 * (0.1 * k as f64).sin(); // rad, pressing into a 350 N/rad spring at 0
///     est.step(&Vector1::new(350.0 * x), &Vector1::new(x), &[true]);
/// }
/// assert!((est.estimate()[0] - 350.0).abs() < 1e-3);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct StiffnessEstimator<T: Scalar, const N: usize> {
    cfg: StiffnessEstimatorConfig<T, N>,
    /// Per axis, channel 0 filters the force and channel 1 the position.
    filters: [StateVariableFilter<T, 2>; N],
    estimate: SVector<T, N>,
    covariance: SVector<T, N>,
    /// `1 / P`, the information the recursion runs on (see `update`).
    information: SVector<T, N>,
    /// `[1 / covariance_max, 1 / covariance_min]`: the bounds of `1 / P`,
    /// kept within `[2 / MAX, MAX]` so that `R` and `P = 1 / R` are finite
    /// and positive.
    information_bounds: [SVector<T, N>; 2],
    /// `1 / information_bounds[1]`: `P` where `R` is at its upper bound.
    covariance_at_information_max: SVector<T, N>,
    lambda: SVector<T, N>,
    /// Whether the axis's filter has been restarted in the current contact.
    contact: [bool; N],
    updating: [bool; N],
    updates: [u32; N],
    armed: bool,
}

impl<T: Scalar, const N: usize> StiffnessEstimator<T, N> {
    /// Validates the configuration; starts disarmed, at the initial estimate
    /// and covariance.
    pub fn new(cfg: StiffnessEstimatorConfig<T, N>) -> Result<Self, ConfigError> {
        let period = CHECK.positive("period", cfg.period)?;
        let b = CHECK.positive("filter_time_constant", cfg.filter_time_constant)?;
        let two = T::of(2.0);
        if two * b <= period {
            return Err(CHECK.error("filter_time_constant", b.to_f64(), Rule::Above((period / two).to_f64())));
        }
        let unit = Interval::open_closed(0.0, 1.0);
        let lambda0 = match cfg.forgetting {
            Forgetting::Constant { lambda } => CHECK.within("lambda", lambda, unit)?,
            Forgetting::Variable { sigma0, lambda_min } => {
                CHECK.within("lambda_min", lambda_min, unit)?;
                CHECK.each("sigma0", &sigma0, Rule::Positive)?;
                T::one()
            }
        };
        CHECK.each("estimate_min", &cfg.estimate_min, Rule::Positive)?;
        CHECK.each_not_below("estimate_max", &cfg.estimate_max, "estimate_min", &cfg.estimate_min)?;
        within_each("initial_estimate", &cfg.initial_estimate, &cfg.estimate_min, &cfg.estimate_max)?;
        CHECK.each("covariance_min", &cfg.covariance_min, Rule::Positive)?;
        CHECK.each_not_below("covariance_max", &cfg.covariance_max, "covariance_min", &cfg.covariance_min)?;
        within_each("initial_covariance", &cfg.initial_covariance, &cfg.covariance_min, &cfg.covariance_max)?;
        CHECK.each("excitation_threshold", &cfg.excitation_threshold, Rule::NonNegative)?;
        let filter = StateVariableFilter::new(StateVariableFilterConfig { time_constant: b, period })?;
        // `R` within `[2 / MAX, MAX]` whatever the covariance bounds: `1 / MAX`
        // itself is subnormal and rounds so that its inverse overflows, while
        // `1 / (2 / MAX)` is finite; and at `R = MAX`, `P = 1 / MAX` is not
        // zero.
        let max = T::max_value().unwrap_or_else(T::one);
        let information = |p: &SVector<T, N>| p.map(|p| clamp(T::one() / p, T::of(2.0) / max, max));
        let bounds = [information(&cfg.covariance_max), information(&cfg.covariance_min)];
        Ok(Self {
            cfg,
            filters: [filter; N],
            estimate: cfg.initial_estimate,
            covariance: cfg.initial_covariance,
            information: information(&cfg.initial_covariance),
            covariance_at_information_max: bounds[1].map(|r| T::one() / r),
            information_bounds: bounds,
            lambda: SVector::repeat(lambda0),
            contact: [false; N],
            updating: [false; N],
            updates: [0; N],
            armed: false,
        })
    }

    /// One main-loop sample: contact force `force` (N), position `position`
    /// (rad), and which axes are in contact. Returns the estimate (N/rad).
    pub fn step(&mut self, force: &SVector<T, N>, position: &SVector<T, N>, in_contact: &[bool; N]) -> SVector<T, N> {
        for i in 0..N {
            self.updating[i] = false;
            if !in_contact[i] {
                self.contact[i] = false;
                continue;
            }
            let (f, x) = (force[i], position[i]);
            if !(f.finite() && x.finite()) {
                continue;
            }
            let sample = Vector2::new(f, x);
            if !self.contact[i] {
                self.filters[i].reset(&sample);
                self.contact[i] = true;
                continue;
            }
            let d = self.filters[i].step(&sample);
            if self.armed {
                self.updating[i] = self.update(i, d[0], d[1]);
            }
        }
        self.estimate
    }

    /// One RLS update of axis `i` with output `y = dF_f` and regressor
    /// `phi = dx_f`; returns whether it was applied.
    fn update(&mut self, i: usize, y: T, phi: T) -> bool {
        // The filter outputs are finite, so this is "not above the threshold".
        if phi.abs() <= self.cfg.excitation_threshold[i] {
            return false;
        }
        let (theta, p) = (self.estimate[i], self.covariance[i]);
        let eps = y - theta * phi;
        let lambda = match self.cfg.forgetting {
            Forgetting::Constant { lambda } => lambda,
            Forgetting::Variable { sigma0, lambda_min } => {
                let l = T::one() - eps * eps / (sigma0[i] * (T::one() + phi * phi * p));
                // An overflowing error (inf / inf, or a quotient of +inf)
                // forgets as much as allowed: the clamp sends NaN and −inf
                // to `λ_min`.
                clamp(l, lambda_min, T::one())
            }
        };
        // The covariance recursion `P ← P / (λ + φ² P)` is, for the
        // information `R = 1/P`, `R ← λ R + φ²`: no division on the chain
        // from one update to the next. The division `P = 1/R` feeds the
        // estimate only: `K̂ ← K̂ + P φ ε` with the new `P`, which is
        // `P φ ε / (λ + φ² P)` with the old one.
        //
        // Under persistent excitation `R` sits at its upper bound, where `R`
        // and `P` are constants: taken by a predicted branch, they are off
        // the chain (which with variable λ holds two divisions) and `P`
        // needs no division. With `maxsd`/`minsd` for the clamp, the 1-axis
        // variable-λ update took 24.5 ns instead of 9.5 ns. A NaN goes to
        // the lower bound.
        let [r_min, r_max] = &self.information_bounds;
        let r = lambda * self.information[i] + phi * phi;
        let (r_new, p_new) = if r > r_max[i] {
            (r_max[i], self.covariance_at_information_max[i])
        } else {
            let r = if r >= r_min[i] { r } else { r_min[i] };
            (r, T::one() / r)
        };
        let theta_new = theta + p_new * phi * eps;
        // `R` is clamped to its finite bounds (a NaN goes to the lower one),
        // so `R` and `P` are finite and positive. `ε = y − θ φ` is finite or
        // infinite, never NaN (`y`, `θ`, `φ` are finite; only `θ φ` can
        // overflow), and an infinite `ε` makes `θ̂` infinite or NaN since
        // `P φ ≠ 0`. So a finite `θ̂` is a finite update.
        if !theta_new.finite() {
            return false;
        }
        self.estimate[i] = clamp(theta_new, self.cfg.estimate_min[i], self.cfg.estimate_max[i]);
        self.information[i] = r_new;
        self.covariance[i] = clamp(p_new, self.cfg.covariance_min[i], self.cfg.covariance_max[i]);
        self.lambda[i] = lambda;
        self.updates[i] = self.updates[i].saturating_add(1);
        true
    }

    /// Enables updating: the hook for a successful sensor calibration
    /// (`CALIBRATE FS`, Nemec & Zlajpah 1994 §3: "Calibration activates also adaptation").
    pub fn arm(&mut self) {
        self.armed = true;
    }

    /// Stops updating; the estimate is kept.
    pub fn disarm(&mut self) {
        self.armed = false;
    }

    /// Whether updating is enabled.
    pub const fn is_armed(&self) -> bool {
        self.armed
    }

    /// Back to the initial estimate and covariance, no data, filters
    /// restarted at the next contact. Arming is left as it is: it follows
    /// the calibration, not the estimate.
    pub fn reset(&mut self) {
        self.estimate = self.cfg.initial_estimate;
        self.covariance = self.cfg.initial_covariance;
        self.information = self.cfg.initial_covariance.map(|p| T::one() / p);
        let lambda0 = match self.cfg.forgetting {
            Forgetting::Constant { lambda } => lambda,
            Forgetting::Variable { .. } => T::one(),
        };
        self.lambda = SVector::repeat(lambda0);
        self.contact = [false; N];
        self.updating = [false; N];
        self.updates = [0; N];
    }

    /// The stiffness estimate `K̂_se` per axis, N/rad, within its bounds.
    pub const fn estimate(&self) -> &SVector<T, N> {
        &self.estimate
    }

    /// The RLS covariance `P` per axis, `(s/rad)²`, within its bounds.
    pub const fn covariance(&self) -> &SVector<T, N> {
        &self.covariance
    }

    /// The forgetting factor used by each axis's last update (before any
    /// update: the constant `λ`, or 1 for the variable form).
    pub const fn lambda(&self) -> &SVector<T, N> {
        &self.lambda
    }

    /// Which axes updated at the last [`step`](Self::step).
    pub const fn updating(&self) -> &[bool; N] {
        &self.updating
    }

    /// Updates per axis since construction or [`reset`](Self::reset)
    /// (saturating).
    pub const fn update_count(&self) -> &[u32; N] {
        &self.updates
    }

    /// Which axes have made at least `min_updates` updates: their estimate is
    /// data, the input [`AdaptiveGain`](super::AdaptiveGain) waits for.
    pub fn has_data(&self) -> [bool; N] {
        core::array::from_fn(|i| self.updates[i] >= self.cfg.min_updates)
    }

    /// The configuration.
    pub const fn config(&self) -> &StiffnessEstimatorConfig<T, N> {
        &self.cfg
    }
}

/// Every `value[i]` lies in `[lo[i], hi[i]]` (bounds already checked).
fn within_each<T: Scalar, const N: usize>(
    field: &'static str,
    value: &SVector<T, N>,
    lo: &SVector<T, N>,
    hi: &SVector<T, N>,
) -> Result<(), ConfigError> {
    for i in 0..N {
        let interval = Interval::closed(lo[i].to_f64(), hi[i].to_f64());
        CHECK.within(field, value[i], interval).map_err(|e| e.at_axis(i))?;
    }
    Ok(())
}
