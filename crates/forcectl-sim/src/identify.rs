//! Identification of the force loop's plant from a logged run: an ARX model
//! from the command to the measured force, by least squares, with the delay
//! and the orders chosen by a stated criterion.
//!
//! The loop of Nemec & Zlajpah 1994 (§2.1, Fig. 2) is designed on `K_se G(z)`,
//! the map from the commanded joint position offset `u = q_d` (or, on a
//! Cartesian cell, the force law's position correction) to the measured
//! force. On a real cell that map is unknown; what a user has is a run. Here
//! it is fitted from samples `u(k)`, `y(k)` at the force loop's period:
//!
//! ```text
//! y(k) + a1 y(k−1) + … + a_na y(k−na) = b0 u(k−d) + … + b_{nb−1} u(k−d−nb+1) + c + e(k)
//! ```
//!
//! the ARX model `A(z⁻¹) y = z⁻ᵈ B(z⁻¹) u + c + e`, with `d ≥ 1` the delay in
//! samples (the command of tick `k` is first seen in the force of tick
//! `k + d`), `c` an offset (the contact's preload: `F = K_se (q − q_c)`), and
//! `e` white. Its transfer function `H(z) = z⁻ᵈ B / A` converts to the design
//! module's [`DiscreteTf`], so that the root locus, the critical gain, the
//! gain for a damping ratio, the [stability margins](crate::design::Margins)
//! and the adaptive law's `K_0` come from [`ForceLoop`] (with `K_se = 1`:
//! the identified `H` already contains the stiffness).
//!
//! # Estimation and selection
//!
//! The data are split: the first `1 − validation_fraction` of the samples
//! estimate, the rest validates. For every delay `d` in `1..=max_delay`, every
//! `na` in `1..=max_na` and `nb` in `1..=max_nb`, the parameters
//! `θ = [a1 … a_na, b0 … b_{nb−1}, c]` are the least-squares solution of the
//! regression on the estimation rows (SVD of the regressor matrix; every
//! candidate uses the same rows, the first `max(max_na, max_delay + max_nb
//! − 1)` samples are initial conditions). The chosen model minimises
//!
//! ```text
//! AIC_v = N_v ln V_v + 2 p,     V_v = (1/N_v) Σ_validation ε(k)²,
//! ```
//!
//! Akaike's criterion evaluated on the **held-out** part: `ε` is the
//! one-step-ahead prediction error of the candidate on the validation rows,
//! `N_v` their number, `p` the number of parameters. The fit on held-out data
//! already penalises over-fitting; the `2p` term prefers the smaller of two
//! models that predict equally well. Candidates whose regressor matrix is
//! rank-deficient (condition number above [`MAX_CONDITION`]) are skipped.
//!
//! # Uncertainty and validation
//!
//! The parameter covariance is `σ² (ΦᵀΦ)⁻¹` with `σ²` the residual variance
//! of the estimation rows over `N − p` degrees of freedom; the 95 %
//! confidence interval of a parameter is `θ_i ± 1.96 σ_i` (normal
//! approximation). The validation reports the one-step residuals and the
//! **simulation** fit `100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖)` % of the model driven by
//! the measured command alone over the validation part (started from the
//! measured samples before it), the stricter test of the dynamics.
//!
//! # Bad data
//!
//! [`IdentifyError`] names what is wrong and what to record instead: too few
//! samples, a constant or unexplaining command ([`IdentifyError::NoExcitation`]),
//! a clipped force ([`IdentifyError::Saturated`]), no contact.

use nalgebra::{DMatrix, DVector};

use crate::design::{C64, DesignError, DiscreteTf, ForceLoop, roots};

/// Candidates whose regressor matrix has a larger condition number are
/// rank-deficient and skipped (a command computed from the force by a fixed
/// law, without an excitation, makes the regressors linearly dependent).
pub const MAX_CONDITION: f64 = 1e10;

/// The two-sided 95 % quantile of the normal distribution.
pub const Z95: f64 = 1.959_963_984_540_054;

/// Least simulation fit on the validation part, %, below which the command
/// is taken not to explain the force ([`IdentifyError::NoExcitation`]).
pub const MIN_FIT_PERCENT: f64 = 50.0;

/// What can go wrong in an identification. Each message says what to record
/// instead.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IdentifyError {
    /// Fewer samples than the search needs.
    #[error(
        "too short: {samples} usable samples ({seconds:.2} s at {period_ms} ms), the search needs at least {needed}; \
         record at least {needed_seconds:.1} s of excitation in contact (10 s is a good length)"
    )]
    TooShort {
        /// Usable samples.
        samples: usize,
        /// Their duration, s.
        seconds: f64,
        /// Sampling period, ms.
        period_ms: f64,
        /// Samples needed.
        needed: usize,
        /// Their duration, s.
        needed_seconds: f64,
    },
    /// The command does not vary, or does not explain the force.
    #[error(
        "no excitation: {reason}; record a run with an excitation on the command or the force reference \
         (forcectl identify --simulate, or a PRBS of a few percent of the command's range)"
    )]
    NoExcitation {
        /// What was found.
        reason: String,
    },
    /// The force sits at its extreme value for many samples: the sensor (or a
    /// limit) clipped it.
    #[error(
        "saturated: the force is at {value} for {count} of {samples} samples (the sensor's range or a limit clipped \
         it); record again with a smaller excitation amplitude or a lower force reference"
    )]
    Saturated {
        /// The clipped value.
        value: f64,
        /// Samples at it.
        count: usize,
        /// Samples in all.
        samples: usize,
    },
    /// The force is below the contact threshold throughout.
    #[error(
        "no contact: |force| stays below {threshold} N in {out} of {samples} samples; record the excitation while \
         the tool presses on the surface (a force reference that keeps contact, an excitation small enough not to \
         lift off)"
    )]
    NoContact {
        /// Samples out of contact.
        out: usize,
        /// Samples in all.
        samples: usize,
        /// The threshold, N.
        threshold: f64,
    },
    /// The data hold a non-finite value or mismatched lengths.
    #[error("bad data: {0}")]
    BadData(String),
    /// A search setting is out of range.
    #[error("bad identification setting: {0}")]
    Setting(String),
    /// A design computation on the identified model failed.
    #[error(transparent)]
    Design(#[from] DesignError),
}

/// The search over delays and orders, and the data checks.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArxSearch {
    /// Largest denominator order `na` tried (1..=8).
    pub max_na: usize,
    /// Largest number `nb` of numerator coefficients tried (1..=8).
    pub max_nb: usize,
    /// Largest delay `d` tried, samples (1..=50).
    pub max_delay: usize,
    /// Fraction of the samples held out for validation, in [0.1, 0.5].
    pub validation_fraction: f64,
    /// Fit an offset `c` (the contact's preload); `false` for data that are
    /// already deviations from an operating point.
    pub offset: bool,
    /// Samples with `|y|` below this are out of contact, N (≥ 0); the longest
    /// run of samples in contact is identified.
    pub contact_force: f64,
    /// The estimator.
    pub method: Method,
}

/// How the parameters of a candidate are estimated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// Plain least squares of the ARX equation (equation error), selected by
    /// the AIC of the one-step predictions on the validation part. Its
    /// poles are biased when the noise is on the measured force rather than
    /// in the equation (`A y = B u + e`); its frequency response near the
    /// loop's crossover usually is not far off.
    Arx,
    /// The ARX fit refined by the Steiglitz–McBride iteration to the output-
    /// error model `y = z⁻ᵈ B/A u + c + e` (noise on the measured force, as a
    /// force sensor has it), selected by the AIC of the simulated output on
    /// the validation part. The default.
    OutputError,
}

impl Default for ArxSearch {
    /// Orders up to 4, delays up to 10 samples, 30 % validation, an offset,
    /// contact above 0.5 N, the output-error refinement.
    fn default() -> Self {
        Self {
            max_na: 4,
            max_nb: 4,
            max_delay: 10,
            validation_fraction: 0.3,
            offset: true,
            contact_force: 0.5,
            method: Method::OutputError,
        }
    }
}

impl ArxSearch {
    fn validate(&self) -> Result<(), IdentifyError> {
        let bad = |m: String| Err(IdentifyError::Setting(m));
        if !(1..=8).contains(&self.max_na) {
            return bad(format!("max_na = {}: must be 1 to 8", self.max_na));
        }
        if !(1..=8).contains(&self.max_nb) {
            return bad(format!("max_nb = {}: must be 1 to 8", self.max_nb));
        }
        if !(1..=50).contains(&self.max_delay) {
            return bad(format!("max_delay = {}: must be 1 to 50 samples", self.max_delay));
        }
        if !(0.1..=0.5).contains(&self.validation_fraction) {
            return bad(format!("validation_fraction = {}: must be in [0.1, 0.5]", self.validation_fraction));
        }
        if !(self.contact_force >= 0.0 && self.contact_force.is_finite()) {
            return bad(format!("contact_force = {}: must be a finite number >= 0 N", self.contact_force));
        }
        Ok(())
    }

    /// Initial samples every candidate leaves as initial conditions.
    pub fn lag(&self) -> usize {
        self.max_na.max(self.max_delay + self.max_nb - 1)
    }

    /// Fewest samples accepted: the lags plus ten rows per parameter of the
    /// largest candidate in the estimation part.
    pub fn min_samples(&self) -> usize {
        let p = self.max_na + self.max_nb + 1;
        let est = self.lag() + 10 * p;
        (est as f64 / (1.0 - self.validation_fraction)).ceil() as usize
    }
}

/// An identified ARX model with its uncertainty and validation.
#[derive(Clone, Debug, PartialEq)]
pub struct ArxModel {
    /// Delay `d`, samples (≥ 1).
    pub delay: usize,
    /// `a1 … a_na` (the leading 1 of `A` is implied).
    pub a: Vec<f64>,
    /// `b0 … b_{nb−1}`, the coefficients of `u(k−d) … u(k−d−nb+1)`.
    pub b: Vec<f64>,
    /// The offset `c` (0 when not fitted).
    pub offset: f64,
    /// Covariance of `θ = [a…, b…, c]` (`c` only when fitted).
    pub covariance: DMatrix<f64>,
    /// Residual variance of the estimation rows, over `N − p` degrees of freedom.
    pub noise_variance: f64,
    /// Sampling period, ns.
    pub period_ns: u64,
    /// Estimation rows.
    pub estimation_rows: usize,
    /// Validation rows.
    pub validation_rows: usize,
    /// `AIC_v` of the model (see the module docs).
    pub aic: f64,
    /// Simulation fit on the validation part, %.
    pub validation_fit: f64,
    /// Root-mean-square one-step residual on the validation part.
    pub validation_rms: f64,
}

impl ArxModel {
    /// Number of parameters.
    pub fn parameters(&self) -> usize {
        self.covariance.nrows()
    }

    /// `[a…, b…, c]` (`c` only when fitted), the order of [`covariance`](Self::covariance).
    pub fn theta(&self) -> Vec<f64> {
        let mut t: Vec<f64> = self.a.iter().chain(&self.b).copied().collect();
        if self.covariance.nrows() > t.len() {
            t.push(self.offset);
        }
        t
    }

    /// Standard deviation of each parameter of [`theta`](Self::theta).
    pub fn std_errors(&self) -> Vec<f64> {
        (0..self.covariance.nrows()).map(|i| self.covariance[(i, i)].max(0.0).sqrt()).collect()
    }

    /// 95 % confidence intervals `θ_i ± 1.96 σ_i` of [`theta`](Self::theta).
    pub fn confidence_intervals(&self) -> Vec<(f64, f64)> {
        self.theta().iter().zip(self.std_errors()).map(|(&t, s)| (t - Z95 * s, t + Z95 * s)).collect()
    }

    /// `H(z) = z⁻ᵈ B(z⁻¹) / A(z⁻¹)`, from command to force.
    pub fn tf(&self) -> DiscreteTf {
        let mut num = vec![0.0; self.delay];
        num.extend_from_slice(&self.b);
        let mut den = vec![1.0];
        den.extend_from_slice(&self.a);
        DiscreteTf { num, den, period_ns: self.period_ns }
    }

    /// The poles: roots of `A`.
    pub fn poles(&self) -> Result<Vec<C64>, DesignError> {
        let mut den = vec![1.0];
        den.extend_from_slice(&self.a);
        roots(&den)
    }

    /// The force loop with the PI zero `xi` around the identified `H`
    /// (`K_se = 1`: `H` is already force per command unit, so the gains are
    /// in command units per newton, rad/N for a joint).
    pub fn force_loop(&self, xi: f64) -> Result<ForceLoop, DesignError> {
        Ok(ForceLoop::new(self.tf(), 1.0, xi)?)
    }

    /// One-step-ahead prediction `ŷ(k)` from measured data for `k` in
    /// `from..y.len()` (`from` ≥ the model's lags).
    pub fn predict(&self, u: &[f64], y: &[f64], from: usize) -> Vec<f64> {
        (from..y.len()).map(|k| self.row_value(u, y, k)).collect()
    }

    /// The model driven by `u` alone from sample `from` on, started from the
    /// measured `y` before it: `ŷ(k)` for `k` in `from..u.len()`.
    pub fn simulate(&self, u: &[f64], y: &[f64], from: usize) -> Vec<f64> {
        let mut yy: Vec<f64> = y[..from].to_vec();
        for k in from..u.len() {
            let v = self.row_value(u, &yy, k);
            yy.push(v);
        }
        yy.split_off(from)
    }

    fn row_value(&self, u: &[f64], y: &[f64], k: usize) -> f64 {
        let mut v = self.offset;
        for (i, a) in self.a.iter().enumerate() {
            v -= a * y[k - 1 - i];
        }
        for (j, b) in self.b.iter().enumerate() {
            v += b * u[k - self.delay - j];
        }
        v
    }
}

/// The result of [`identify`]: the chosen model, the data range it was fitted
/// on and every candidate's criterion.
#[derive(Clone, Debug, PartialEq)]
pub struct Identification {
    /// The chosen model.
    pub model: ArxModel,
    /// First and one-past-last sample of the input used (the longest run in
    /// contact).
    pub range: (usize, usize),
    /// First sample of the validation part (index into the input).
    pub validation_start: usize,
    /// `(d, na, nb, AIC_v)` of every candidate fitted, in search order.
    pub candidates: Vec<(usize, usize, usize, f64)>,
}

/// Identifies the ARX model from command `u` to force `y` sampled every
/// `period_ns` (see the module docs for the model, the selection and the
/// checks).
pub fn identify(u: &[f64], y: &[f64], period_ns: u64, search: &ArxSearch) -> Result<Identification, IdentifyError> {
    search.validate()?;
    if period_ns == 0 {
        return Err(IdentifyError::BadData("period_ns = 0: the sampling period must be positive".into()));
    }
    if u.len() != y.len() {
        return Err(IdentifyError::BadData(format!(
            "{} command samples but {} force samples: give one command per force sample",
            u.len(),
            y.len()
        )));
    }
    if let Some(k) = u.iter().chain(y).position(|v| !v.is_finite()) {
        return Err(IdentifyError::BadData(format!(
            "sample {} is not finite: remove sensor faults and gaps before identifying",
            k % u.len().max(1)
        )));
    }
    let (lo, hi) = contact_run(y, search.contact_force);
    if hi - lo < search.min_samples() {
        let out = y.iter().filter(|v| v.abs() <= search.contact_force).count();
        if out * 2 >= y.len() {
            return Err(IdentifyError::NoContact { out, samples: y.len(), threshold: search.contact_force });
        }
    }
    let (u, y) = (&u[lo..hi], &y[lo..hi]);
    let t = period_ns as f64 * 1e-9;
    let too_short = |samples: usize| IdentifyError::TooShort {
        samples,
        seconds: samples as f64 * t,
        period_ms: period_ns as f64 * 1e-6,
        needed: search.min_samples(),
        needed_seconds: search.min_samples() as f64 * t,
    };
    if y.len() < search.min_samples() {
        return Err(too_short(y.len()));
    }
    check_saturation(y)?;
    let (umin, umax) = u.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if umax - umin <= 1e-12 * umax.abs().max(umin.abs()).max(1e-300) {
        return Err(IdentifyError::NoExcitation { reason: format!("the command is constant ({umin})") });
    }

    let n = y.len();
    let lag = search.lag();
    let n_val = ((n as f64) * search.validation_fraction).round() as usize;
    let split = n - n_val;
    let est_rows = split - lag;
    let mut best: Option<ArxModel> = None;
    let mut candidates = Vec::new();
    for d in 1..=search.max_delay {
        for na in 1..=search.max_na {
            for nb in 1..=search.max_nb {
                let Some(m) = fit(u, y, period_ns, (d, na, nb), search.offset, search.method, lag..split, split..n)
                else {
                    continue;
                };
                candidates.push((d, na, nb, m.aic));
                if best.as_ref().is_none_or(|b| m.aic < b.aic) {
                    best = Some(m);
                }
            }
        }
    }
    let Some(mut model) = best else {
        return Err(IdentifyError::NoExcitation {
            reason: format!(
                "every candidate's regression is rank-deficient ({est_rows} rows): the command is a fixed function \
                 of the force"
            ),
        });
    };
    // Simulation fit on the validation part.
    let sim = model.simulate(u, y, split);
    model.validation_fit = fit_percent(&y[split..], &sim);
    if model.validation_fit.is_nan() || model.validation_fit < MIN_FIT_PERCENT {
        return Err(IdentifyError::NoExcitation {
            reason: format!(
                "the best model (d = {}, na = {}, nb = {}) driven by the command reproduces only {:.1} % of the \
                 held-out force (at least {MIN_FIT_PERCENT} % needed)",
                model.delay,
                model.a.len(),
                model.b.len(),
                model.validation_fit
            ),
        });
    }
    Ok(Identification { model, range: (lo, hi), validation_start: lo + split, candidates })
}

/// One candidate `(d, na, nb)` fitted without the search and without the
/// data checks: the rows `max(na, d + nb − 1)..split` estimate, `split..n`
/// validate, with `split = n − round(n · validation_fraction)`; for
/// comparing one fit with another program's on the same rows.
pub fn fit_orders(
    u: &[f64],
    y: &[f64],
    period_ns: u64,
    (d, na, nb): (usize, usize, usize),
    search: &ArxSearch,
) -> Result<ArxModel, IdentifyError> {
    search.validate()?;
    if u.len() != y.len() || d == 0 || na == 0 || nb == 0 {
        return Err(IdentifyError::BadData(format!(
            "{} command and {} force samples, orders ({d}, {na}, {nb}): need equal lengths and d, na, nb >= 1",
            u.len(),
            y.len()
        )));
    }
    let n = y.len();
    let lag = na.max(d + nb - 1);
    let split = n - ((n as f64) * search.validation_fraction).round() as usize;
    if split <= lag + na + nb + 1 || split >= n {
        return Err(IdentifyError::TooShort {
            samples: n,
            seconds: n as f64 * period_ns as f64 * 1e-9,
            period_ms: period_ns as f64 * 1e-6,
            needed: (lag + 10 * (na + nb + 1)) * 2,
            needed_seconds: ((lag + 10 * (na + nb + 1)) * 2) as f64 * period_ns as f64 * 1e-9,
        });
    }
    let mut m =
        fit(u, y, period_ns, (d, na, nb), search.offset, search.method, lag..split, split..n).ok_or_else(|| {
            IdentifyError::NoExcitation { reason: "the regression is rank-deficient or the refinement diverged".into() }
        })?;
    m.validation_fit = fit_percent(&y[split..], &m.simulate(u, y, split));
    Ok(m)
}

/// `100 (1 − ‖y − ŷ‖ / ‖y − ȳ‖)`, %.
pub fn fit_percent(y: &[f64], yhat: &[f64]) -> f64 {
    let mean = y.iter().sum::<f64>() / y.len().max(1) as f64;
    let err: f64 = y.iter().zip(yhat).map(|(a, b)| (a - b) * (a - b)).sum();
    let var: f64 = y.iter().map(|a| (a - mean) * (a - mean)).sum();
    100.0 * (1.0 - (err / var).sqrt())
}

/// The longest run of samples with `|y| > threshold`, as `(start, end)`.
fn contact_run(y: &[f64], threshold: f64) -> (usize, usize) {
    let (mut best, mut start) = ((0, 0), None);
    for (k, v) in y.iter().enumerate() {
        match (v.abs() > threshold, start) {
            (true, None) => start = Some(k),
            (false, Some(s)) => {
                if k - s > best.1 - best.0 {
                    best = (s, k);
                }
                start = None;
            }
            _ => {}
        }
    }
    if let Some(s) = start
        && y.len() - s > best.1 - best.0
    {
        best = (s, y.len());
    }
    best
}

/// A force that sits at its largest or smallest value for more than 1 % of
/// the samples (and at least 5) was clipped.
fn check_saturation(y: &[f64]) -> Result<(), IdentifyError> {
    let (lo, hi) = y.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| (a.min(v), b.max(v)));
    if hi == lo {
        return Err(IdentifyError::Saturated { value: hi, count: y.len(), samples: y.len() });
    }
    for value in [hi, lo] {
        let count = y.iter().filter(|&&v| v == value).count();
        if count >= 5 && count * 100 > y.len() {
            return Err(IdentifyError::Saturated { value, count, samples: y.len() });
        }
    }
    Ok(())
}

/// The regressor row of sample `k`: `[−y(k−1) … −y(k−na), u(k−d) …, 1]`.
fn regressor(u: &[f64], y: &[f64], (d, na, nb): (usize, usize, usize), offset: bool, k: usize, row: &mut [f64]) {
    for i in 0..na {
        row[i] = -y[k - 1 - i];
    }
    for j in 0..nb {
        row[na + j] = u[k - d - j];
    }
    if offset {
        row[na + nb] = 1.0;
    }
}

/// Least squares of `y` on the regressors of `orders` over the rows `est`:
/// `(θ, cov θ, σ²)`, or `None` if the regression is rank-deficient.
fn least_squares(
    u: &[f64],
    y: &[f64],
    orders: (usize, usize, usize),
    offset: bool,
    est: std::ops::Range<usize>,
) -> Option<(Vec<f64>, DMatrix<f64>, f64)> {
    let (_, na, nb) = orders;
    let p = na + nb + usize::from(offset);
    let rows = est.len();
    if rows <= p {
        return None;
    }
    let mut phi = DMatrix::<f64>::zeros(rows, p);
    let mut row = vec![0.0; p];
    for (r, k) in est.clone().enumerate() {
        regressor(u, y, orders, offset, k, &mut row);
        for (c, v) in row.iter().enumerate() {
            phi[(r, c)] = *v;
        }
    }
    let target = DVector::from_iterator(rows, est.map(|k| y[k]));
    // Column scaling keeps the condition number about the data, not the units.
    let scale: Vec<f64> = (0..p).map(|c| phi.column(c).norm().max(1e-300)).collect();
    for (c, s) in scale.iter().enumerate() {
        phi.column_mut(c).scale_mut(1.0 / s);
    }
    let svd = phi.clone().svd(true, true);
    let (smax, smin) = svd.singular_values.iter().fold((0.0f64, f64::INFINITY), |(a, b), &s| (a.max(s), b.min(s)));
    if smin.is_nan() || smin <= 0.0 || smax / smin > MAX_CONDITION {
        return None;
    }
    let theta_s = svd.solve(&target, 0.0).ok()?;
    let resid = &target - &phi * &theta_s;
    let sigma2 = resid.norm_squared() / (rows - p) as f64;
    // (ΦᵀΦ)⁻¹ of the scaled problem is V Σ⁻² Vᵀ; unscale both sides.
    let v_t = svd.v_t.as_ref()?;
    let inv_s2 = DMatrix::from_diagonal(&svd.singular_values.map(|s| 1.0 / (s * s)));
    let cov_s = v_t.transpose() * inv_s2 * v_t * sigma2;
    let theta: Vec<f64> = theta_s.iter().zip(&scale).map(|(t, s)| t / s).collect();
    let covariance = DMatrix::from_fn(p, p, |i, j| cov_s[(i, j)] / (scale[i] * scale[j]));
    Some((theta, covariance, sigma2))
}

/// The model of `θ` (`[a…, b…, c]`).
fn model_of(
    theta: &[f64],
    covariance: DMatrix<f64>,
    noise_variance: f64,
    (d, na, nb): (usize, usize, usize),
    offset: bool,
    period_ns: u64,
    rows: (usize, usize),
) -> ArxModel {
    ArxModel {
        delay: d,
        a: theta[..na].to_vec(),
        b: theta[na..na + nb].to_vec(),
        offset: if offset { theta[na + nb] } else { 0.0 },
        covariance,
        noise_variance,
        period_ns,
        estimation_rows: rows.0,
        validation_rows: rows.1,
        aic: f64::NAN,
        validation_fit: f64::NAN,
        validation_rms: f64::NAN,
    }
}

/// Least squares of one candidate on `est` rows, its AIC on `val` rows
/// (one-step errors for [`Method::Arx`], simulation errors for
/// [`Method::OutputError`]); `None` if a regression is rank-deficient or
/// the refinement meets an unstable denominator.
#[allow(clippy::too_many_arguments)]
fn fit(
    u: &[f64],
    y: &[f64],
    period_ns: u64,
    orders: (usize, usize, usize),
    offset: bool,
    method: Method,
    est: std::ops::Range<usize>,
    val: std::ops::Range<usize>,
) -> Option<ArxModel> {
    let (theta, cov, sigma2) = least_squares(u, y, orders, offset, est.clone())?;
    let rows = (est.len(), val.len());
    let mut model = model_of(&theta, cov, sigma2, orders, offset, period_ns, rows);
    let p = theta.len();
    if method == Method::OutputError {
        model = steiglitz_mcbride(u, y, model, orders, offset, est.clone())?;
    }
    let errors: Vec<f64> = match method {
        Method::Arx => model.predict(u, y, val.start),
        Method::OutputError => model.simulate(u, y, val.start),
    };
    let v: f64 = y[val.clone()].iter().zip(&errors).map(|(a, b)| (a - b) * (a - b)).sum::<f64>() / val.len() as f64;
    let aic = val.len() as f64 * v.ln() + 2.0 * p as f64;
    Some(ArxModel { aic, validation_rms: v.sqrt(), ..model })
}

/// Iterations of the Steiglitz–McBride refinement, at most.
const SM_ITERATIONS: usize = 50;

/// Steiglitz & McBride (1965): refit the ARX regression on `u` and `y`
/// filtered by `1/Â` of the previous fit until `θ` settles; at the fixed
/// point the equation error of the filtered data is the output error, so
/// white measurement noise on the force no longer biases the poles. The
/// signals are filtered as deviations from their means (short transients);
/// the offset is then the mean equation error of the unfiltered data.
fn steiglitz_mcbride(
    u: &[f64],
    y: &[f64],
    start: ArxModel,
    orders: (usize, usize, usize),
    offset: bool,
    est: std::ops::Range<usize>,
) -> Option<ArxModel> {
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    let (um, ym) = (mean(u), mean(y));
    let mut model = start;
    let mut theta = model.theta();
    for _ in 0..SM_ITERATIONS {
        if crate::design::spectral_radius(&model.poles().ok()?) >= 1.0 {
            return None;
        }
        let filt = |x: &[f64], m: f64| -> Vec<f64> {
            let mut out: Vec<f64> = Vec::with_capacity(x.len());
            for k in 0..x.len() {
                let mut v = x[k] - m;
                for (i, a) in model.a.iter().enumerate() {
                    if k > i {
                        v -= a * out[k - 1 - i];
                    }
                }
                out.push(v);
            }
            out
        };
        let (uf, yf) = (filt(u, um), filt(y, ym));
        let (t, cov, sigma2) = least_squares(&uf, &yf, orders, offset, est.clone())?;
        let rows = (model.estimation_rows, model.validation_rows);
        let next = model_of(&t, cov, sigma2, orders, offset, model.period_ns, rows);
        let change: f64 = t.iter().zip(&theta).map(|(a, b)| (a - b) * (a - b)).sum::<f64>().sqrt();
        let size: f64 = t.iter().map(|a| a * a).sum::<f64>().sqrt();
        theta = t;
        model = next;
        if change <= 1e-10 * (1.0 + size) {
            break;
        }
    }
    if crate::design::spectral_radius(&model.poles().ok()?) >= 1.0 {
        return None;
    }
    if offset {
        let n = est.len() as f64;
        let c = est.map(|k| y[k] - model.row_value(u, y, k) + model.offset).sum::<f64>() / n;
        model.offset = c;
    }
    Some(model)
}

// ---------------------------------------------------------------------------
// The model file.

/// First line of a model file's `format` field.
pub const MODEL_FORMAT: &str = "forcectl identified force-loop model, version 1";

/// Where an identified model came from (the `[source]` table of a model file).
#[derive(Clone, Debug, Default, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSource {
    /// The log file.
    pub log: String,
    /// The axis of the force task.
    pub axis: usize,
    /// The command's channel and field, e.g. `/controller u[0]`.
    pub command: String,
    /// The force's channel and field, e.g. `/force measured[0]`.
    pub force: String,
    /// First sample's time, ns.
    pub start_ns: u64,
    /// Samples used (estimation, validation and the initial lags).
    pub samples: usize,
}

/// An identified model as a TOML file: what `forcectl identify` writes and
/// `forcectl design --model` and the Python module read.
///
/// ```toml
/// format = "forcectl identified force-loop model, version 1"
/// k_se = 350.2              # N per command unit, when the log had the position
///
/// [model]                   # A(z⁻¹) y = z⁻ᵈ B(z⁻¹) u + c
/// method = "output-error"
/// period_ns = 10000000
/// delay = 1                 # d, samples
/// a = [-1.45, 0.47]         # a1 … a_na
/// b = [7.7, -6.5]           # b0 … b_{nb-1}
/// offset = 0.76             # c
/// noise_std = 0.099         # of the force, N
///
/// [uncertainty]             # of theta = [a…, b…, c]
/// std = […]
/// ci95_low = […]
/// ci95_high = […]
/// covariance = [[…], …]
///
/// [validation]
/// fit_percent = 97.9        # simulation fit on the held-out part
/// rms = 0.098               # one-step residual there, N
/// aic = -1380.6
/// estimation_rows = 687
/// validation_rows = 300
///
/// [source]
/// log = "run.mcap"
/// …
/// ```
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelFile {
    /// [`MODEL_FORMAT`].
    pub format: String,
    /// The contact stiffness, force per command unit (N/rad for a joint),
    /// when the log has the position; the adaptive law's `K_0 = K_f K_se`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_se: Option<f64>,
    /// The model.
    pub model: ModelTable,
    /// Its uncertainty.
    pub uncertainty: UncertaintyTable,
    /// Its validation.
    pub validation: ValidationTable,
    /// Its source.
    pub source: ModelSource,
}

/// The `[model]` table of a [`ModelFile`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelTable {
    /// `"arx"` or `"output-error"`.
    pub method: String,
    /// Sampling period, ns.
    pub period_ns: u64,
    /// Delay `d`, samples.
    pub delay: usize,
    /// `a1 … a_na`.
    pub a: Vec<f64>,
    /// `b0 … b_{nb−1}`.
    pub b: Vec<f64>,
    /// Offset `c`.
    pub offset: f64,
    /// Standard deviation of the residual.
    pub noise_std: f64,
}

/// The `[uncertainty]` table of a [`ModelFile`], over `θ = [a…, b…, c]`.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertaintyTable {
    /// Standard deviations.
    pub std: Vec<f64>,
    /// Lower ends of the 95 % intervals.
    pub ci95_low: Vec<f64>,
    /// Upper ends.
    pub ci95_high: Vec<f64>,
    /// The covariance, row by row.
    pub covariance: Vec<Vec<f64>>,
}

/// The `[validation]` table of a [`ModelFile`].
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ValidationTable {
    /// Simulation fit on the held-out part, %.
    pub fit_percent: f64,
    /// RMS one-step residual there.
    pub rms: f64,
    /// `AIC_v`.
    pub aic: f64,
    /// Estimation rows.
    pub estimation_rows: usize,
    /// Validation rows.
    pub validation_rows: usize,
}

impl ModelFile {
    /// The file of `model` fitted by `method` from `source`.
    pub fn new(model: &ArxModel, method: Method, k_se: Option<f64>, source: ModelSource) -> Self {
        let ci = model.confidence_intervals();
        let p = model.parameters();
        Self {
            format: MODEL_FORMAT.into(),
            k_se,
            model: ModelTable {
                method: match method {
                    Method::Arx => "arx".into(),
                    Method::OutputError => "output-error".into(),
                },
                period_ns: model.period_ns,
                delay: model.delay,
                a: model.a.clone(),
                b: model.b.clone(),
                offset: model.offset,
                noise_std: model.noise_variance.sqrt(),
            },
            uncertainty: UncertaintyTable {
                std: model.std_errors(),
                ci95_low: ci.iter().map(|c| c.0).collect(),
                ci95_high: ci.iter().map(|c| c.1).collect(),
                covariance: (0..p).map(|i| (0..p).map(|j| model.covariance[(i, j)]).collect()).collect(),
            },
            validation: ValidationTable {
                fit_percent: model.validation_fit,
                rms: model.validation_rms,
                aic: model.aic,
                estimation_rows: model.estimation_rows,
                validation_rows: model.validation_rows,
            },
            source,
        }
    }

    /// The TOML text.
    pub fn to_toml(&self) -> String {
        // Every field is a number, a string or an array of them: always
        // serialisable.
        toml::to_string(self).unwrap_or_default()
    }

    /// Reads and checks a model file's text.
    pub fn from_toml(text: &str) -> Result<Self, IdentifyError> {
        let f: Self = toml::from_str(text).map_err(|e| IdentifyError::BadData(format!("model file: {e}")))?;
        if f.format != MODEL_FORMAT {
            return Err(IdentifyError::BadData(format!(
                "model file: format '{}', expected '{MODEL_FORMAT}' (write it with forcectl identify)",
                f.format
            )));
        }
        f.model()?;
        Ok(f)
    }

    /// The model, checked: a delay ≥ 1, a period > 0, at least one
    /// numerator coefficient, finite numbers, a covariance of the size of `θ`.
    pub fn model(&self) -> Result<ArxModel, IdentifyError> {
        let m = &self.model;
        let bad = |what: String| Err(IdentifyError::BadData(format!("model file: {what}")));
        if m.delay == 0 || m.period_ns == 0 || m.b.is_empty() {
            return bad(format!(
                "delay {}, period_ns {}, {} numerator coefficients: need delay >= 1, period_ns > 0 and at least one b",
                m.delay,
                m.period_ns,
                m.b.len()
            ));
        }
        if m.a.iter().chain(&m.b).chain([&m.offset]).any(|v| !v.is_finite()) {
            return bad("a, b and offset must be finite numbers".into());
        }
        let p = self.uncertainty.covariance.len();
        let want = m.a.len() + m.b.len();
        if !(p == want || p == want + 1) || self.uncertainty.covariance.iter().any(|r| r.len() != p) {
            return bad(format!("the covariance is not square of size {want} or {} (a, b and the offset)", want + 1));
        }
        Ok(ArxModel {
            delay: m.delay,
            a: m.a.clone(),
            b: m.b.clone(),
            offset: m.offset,
            covariance: DMatrix::from_fn(p, p, |i, j| self.uncertainty.covariance[i][j]),
            noise_variance: m.noise_std * m.noise_std,
            period_ns: m.period_ns,
            estimation_rows: self.validation.estimation_rows,
            validation_rows: self.validation.validation_rows,
            aic: self.validation.aic,
            validation_fit: self.validation.fit_percent,
            validation_rms: self.validation.rms,
        })
    }
}

/// The contact stiffness from a force and the position it follows: the
/// slope of the least-squares line `y = K_se q + f0` over the finite pairs;
/// `None` with fewer than 10 pairs or a constant position.
pub fn contact_stiffness(position: &[f64], force: &[f64]) -> Option<f64> {
    let pairs: Vec<(f64, f64)> =
        position.iter().zip(force).filter(|(q, f)| q.is_finite() && f.is_finite()).map(|(&q, &f)| (q, f)).collect();
    if pairs.len() < 10 {
        return None;
    }
    let n = pairs.len() as f64;
    let (mq, mf) = (pairs.iter().map(|p| p.0).sum::<f64>() / n, pairs.iter().map(|p| p.1).sum::<f64>() / n);
    let sqq: f64 = pairs.iter().map(|p| (p.0 - mq) * (p.0 - mq)).sum();
    let sqf: f64 = pairs.iter().map(|p| (p.0 - mq) * (p.1 - mf)).sum();
    (sqq > 0.0).then(|| sqf / sqq)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::design::GainSearch;
    use crate::plant::TfPlant;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;
    use rand_distr::{Distribution, Normal};

    /// A random binary ±amp sequence through `plant`, plus an offset and
    /// white noise of std `noise` on the output.
    fn data(plant: &mut TfPlant, n: usize, amp: f64, offset: f64, noise: f64, seed: u64) -> (Vec<f64>, Vec<f64>) {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let nd = Normal::new(0.0, noise.max(1e-300)).unwrap();
        let u: Vec<f64> = (0..n).map(|_| if rand::RngExt::random::<bool>(&mut rng) { amp } else { -amp }).collect();
        let y =
            u.iter().map(|&v| offset + plant.step(v) + if noise > 0.0 { nd.sample(&mut rng) } else { 0.0 }).collect();
        (u, y)
    }

    #[test]
    fn arx_data_give_the_true_orders_and_coefficients_within_their_intervals() {
        // A y = B u + c + e with e white (the ARX model itself): y = 0.3 z⁻²
        // (1 + 0.5 z⁻¹) / (1 − 1.2 z⁻¹ + 0.5 z⁻²) u + c, c = 10 A(1) = 3.
        let (a, b, c) = ([-1.2, 0.5], [0.3, 0.15], 3.0);
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let nd = Normal::new(0.0, 0.01).unwrap();
        let u: Vec<f64> = (0..1000).map(|_| if rand::RngExt::random::<bool>(&mut rng) { 1.0 } else { -1.0 }).collect();
        let mut y = vec![10.0; 3];
        for k in 3..1000 {
            let v = c - a[0] * y[k - 1] - a[1] * y[k - 2] + b[0] * u[k - 2] + b[1] * u[k - 3] + nd.sample(&mut rng);
            y.push(v);
        }
        let search = ArxSearch { method: Method::Arx, ..ArxSearch::default() };
        let id = identify(&u, &y, 10_000_000, &search).unwrap();
        let m = &id.model;
        assert_eq!((m.delay, m.a.len(), m.b.len()), (2, 2, 2));
        let sd = m.std_errors();
        for ((got, want), s) in m.theta().iter().zip([a[0], a[1], b[0], b[1], c]).zip(sd) {
            assert!((got - want).abs() < 4.0 * s && s < 0.01, "{got} vs {want} (σ {s})");
        }
        assert!((m.noise_variance.sqrt() - 0.01).abs() < 0.001, "{}", m.noise_variance.sqrt());
        assert!(m.validation_fit > 95.0, "{}", m.validation_fit);
    }

    #[test]
    fn the_printed_g_with_noise_keeps_delay_and_critical_gain() {
        // K_se G(z) of Nemec & Zlajpah 1994 at 350 N/rad, 0.1 N of noise, 10 s.
        let g = TfPlant::riko106().tf();
        let h = DiscreteTf { num: g.num.iter().map(|b| 350.0 * b).collect(), ..g.clone() };
        let mut p = TfPlant::from_tf(&h).unwrap();
        let (u, y) = data(&mut p, 1000, 0.5, 30.0, 0.1, 7);
        let id = identify(&u, &y, 10_000_000, &ArxSearch::default()).unwrap();
        assert_eq!(id.model.delay, 1);
        let s = GainSearch::default();
        let truth = ForceLoop::new(g, 350.0, 0.997).unwrap().critical_gain(&s).unwrap();
        let got = id.model.force_loop(0.997).unwrap().critical_gain(&s).unwrap();
        assert!((got / truth - 1.0).abs() < 0.05, "{got} vs {truth}");
        // Poles: the true ones of modulus > 0.1 (0.951 and 0.496; the other
        // two, 0.0099 and −0.0086, are below the resolution of 10 s of data)
        // each have an identified pole within 0.01, and the identified ones
        // of modulus > 0.1 are all near a true one.
        let truth_poles = h.poles().unwrap();
        let poles = id.model.poles().unwrap();
        let near = |z: &C64, set: &[C64]| set.iter().map(|p| (p - z).norm()).fold(f64::INFINITY, f64::min);
        for z in truth_poles.iter().filter(|z| z.norm() > 0.1) {
            assert!(near(z, &poles) < 0.01, "true pole {z} vs {poles:?}");
        }
        for z in poles.iter().filter(|z| z.norm() > 0.1) {
            assert!(near(z, &truth_poles) < 0.01, "identified pole {z} vs {truth_poles:?}");
        }
    }

    #[test]
    fn bad_data_get_named_errors() {
        let mut p = TfPlant::riko106();
        let s = ArxSearch::default();
        let (u, y) = data(&mut p, 1000, 0.5, 30.0, 0.1, 1);
        assert!(matches!(identify(&u[..100], &y[..100], 10_000_000, &s), Err(IdentifyError::TooShort { .. })));
        let flat = vec![1.0; 1000];
        assert!(matches!(identify(&flat, &y, 10_000_000, &s), Err(IdentifyError::NoExcitation { .. })));
        let zero: Vec<f64> = y.iter().map(|v| (v - 30.0) * 0.01).collect();
        assert!(matches!(identify(&u, &zero, 10_000_000, &s), Err(IdentifyError::NoContact { .. })));
        let clipped: Vec<f64> = y.iter().map(|v| v.min(30.0)).collect();
        assert!(matches!(identify(&u, &clipped, 10_000_000, &s), Err(IdentifyError::Saturated { .. })));
        // A force that the command does not drive: noise only.
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let nd = Normal::new(30.0, 1.0).unwrap();
        let noise: Vec<f64> = (0..1000).map(|_| nd.sample(&mut rng)).collect();
        assert!(matches!(identify(&u, &noise, 10_000_000, &s), Err(IdentifyError::NoExcitation { .. })));
    }
}
