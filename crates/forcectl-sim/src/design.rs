//! Discrete root-locus design of the force loop (Nemec & Zlajpah 1994 §2.1, Fig. 2).
//!
//! The loop is the one of Nemec & Zlajpah 1994 eq. 2 and 9 closed around a single joint:
//!
//! ```text
//!            e        ┌──────────────────┐ q_d  ┌──────┐ q_f  ┌──────┐ F
//! F_d ──(+)────────▶  │ K_f (1-ξz⁻¹)/(1-z⁻¹) │────▶ │ G(z) │────▶│ K_se │──┬──▶
//!        ▲ −          └──────────────────┘      └──────┘      └──────┘  │
//!        └────────────────────────────────────────────────────────────────┘
//! ```
//!
//! With `G(z) = N(z⁻¹)/D(z⁻¹)` the open loop is
//! `L(z) = K_f K_se (1 - ξ z⁻¹) N / ((1 - z⁻¹) D)`, and the closed-loop
//! characteristic polynomial is
//!
//! ```text
//! P(z⁻¹; K_f) = A(z⁻¹) + K_f B(z⁻¹),   A = (1 - z⁻¹) D,   B = K_se (1 - ξ z⁻¹) N.
//! ```
//!
//! Polynomials are `Vec<f64>` of coefficients in ascending powers of `z⁻¹`,
//! `[c0, c1, …, cm]` = `c0 + c1 z⁻¹ + … + cm z⁻ᵐ`. Multiplied by `zᵐ` this is
//! `c0 zᵐ + c1 zᵐ⁻¹ + … + cm`: the same slice, read in descending powers of
//! `z`, so [`roots`] takes it as it is. Trailing zeros are roots at `z = 0`
//! (pure delays) and are kept.
//!
//! Everything here is `std` and `f64`, for the simulator, the command line
//! and the Python module alike.
//!
//! # The printed numbers of Nemec & Zlajpah 1994
//!
//! Nemec & Zlajpah 1994 (§2.1, Fig. 2) designs `K_f` on its printed reduced `G(z)` with
//! `K_se` = 350 N/rad and ξ = 0.997: unstable above 0.132 rad/N, ζ = 0.5 at
//! 0.06 rad/N (ratio 2.2). Computed here (`cargo run -p forcectl-sim
//! --example riko106_design` prints the table; the tests check every number
//! against the Schur–Cohn–Jury test and the constant-ζ contour):
//!
//! | plant | critical `K_f` (rad/N) | ζ = 0.5 `K_f` (rad/N) | ratio |
//! |---|---|---|---|
//! | printed `G(z)` | 0.2244 | 0.0997 | 2.25 |
//! | printed `G(z)`, `K_se` = 595 N/rad | 0.132 | 0.0586 | 2.25 |
//! | joint model, table's `K_ff` = 15900, + a/(s+a) + 20 ms | 6.17e-6 | 6.93e-7 | 8.90 |
//! | joint model, ideal `K_ff = K_t/n`, + a/(s+a) + 20 ms | 5.39e-3 | 1.44e-3 | 3.76 |
//! | joint model, no feed-forward, + a/(s+a) + 20 ms | 5.44e-3 | 1.41e-3 | 3.87 |
//!
//! - The printed `G(z)` reproduces the **ratio** (2.25 against 2.2) but not
//!   the gains: its critical gain is 1.70 × 0.132. The instability is a real
//!   pole leaving through `z = −1`, so the critical gain has the closed form
//!   `K = −2 D(−1) / (K_se (1 + ξ) N(−1))` = 0.2244 rad/N, which the
//!   4-decimal rounding of the coefficients cannot move by 70 %. A loop gain
//!   1.70 times larger — `K_se` ≈ 595 N/rad instead of 350 — maps both
//!   printed gains (0.132 and 0.0586 ≈ 0.06). Adding the "one sample delay"
//!   once more (`z⁻¹ G(z)`) does not: 0.119 and 0.032 rad/N, ratio 3.7.
//! - The printed `G(z)` has a DC gain of 0.046, where `G1(0) = 1` (eq. 6–8)
//!   and the anti-alias filter's is 1: as printed it is not the `q_d → q`
//!   model of eq. 6 with the table's parameters. Its poles are 0.951 (the
//!   −5 rad/s pole of `W`, nearly cancelled by a zero at 0.955: the
//!   velocity PI's zero at −K_vi/K_v), 0.496 (≈ −70 rad/s, where the
//!   anti-alias filter alone would give e^{−0.5} = 0.607), 0.0099 and
//!   −0.0086.
//! - The joint model built from the table is far from the printed `G(z)`:
//!   the table's feed-forward 15900 makes `G1 ≈ 1 + 11.2 s`, and the loop
//!   is unstable above 6e-6 rad/N. With a feed-forward that makes the joint
//!   track (`K_t/n`), or none, the loop with the 20 ms delay tolerates
//!   about 5.4e-3 rad/N, 24 times less than the printed `G(z)`; the
//!   printed `G(z)`'s small gain (DC 0.046) is what allows gains near
//!   0.1 rad/N.
//! - At the design point (0.06 rad/N on the printed `G(z)`), the P part of
//!   the loop has a DC gain of `K_f ξ K_se G(1)` ≈ 0.97, so the force jumps
//!   to about half of `F_d` within a few samples; the rest is integrated
//!   at `K_f (1 − ξ)` per sample, through a closed-loop pole at 0.9985
//!   (τ ≈ 6.8 s): the 70 N step settles to ±2 % after ≈ 22 s (the step
//!   scenario's tests). With the unilateral contact, 0.98 × the critical
//!   gain loses contact once in the first transient and then decays; 1.1 ×
//!   it bounces (≈ 200 contact losses in 4 s).

use nalgebra::linalg::Schur;
use nalgebra::linalg::balancing::balance_parlett_reinsch;
use nalgebra::{Complex, DMatrix};

use forcectl::{ConfigError, Rule};

/// A complex number in `f64`.
pub type C64 = Complex<f64>;

/// What can go wrong in a design computation.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum DesignError {
    /// A configuration value was refused.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The eigenvalue iteration of the companion matrix did not converge.
    #[error("polynomial root finding did not converge (degree {degree})")]
    NoConvergence {
        /// Degree of the polynomial.
        degree: usize,
    },
    /// The searched quantity does not cross its target inside the gain range.
    #[error("{what} not reached for gains in [{lo}, {hi}]")]
    NotInRange {
        /// What was searched, e.g. `"instability"`.
        what: &'static str,
        /// Lower end of the searched gain range.
        lo: f64,
        /// Upper end of the searched gain range.
        hi: f64,
    },
}

// ---------------------------------------------------------------------------
// Polynomials.

/// Product of two polynomials (same power convention for both).
///
/// ```
/// use forcectl_sim::design::poly_mul;
/// // (1 - 0.5 z⁻¹)(1 + z⁻¹) = 1 + 0.5 z⁻¹ - 0.5 z⁻²
/// assert_eq!(poly_mul(&[1.0, -0.5], &[1.0, 1.0]), vec![1.0, 0.5, -0.5]);
/// ```
pub fn poly_mul(a: &[f64], b: &[f64]) -> Vec<f64> {
    if a.is_empty() || b.is_empty() {
        return Vec::new();
    }
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, &ai) in a.iter().enumerate() {
        for (j, &bj) in b.iter().enumerate() {
            out[i + j] += ai * bj;
        }
    }
    out
}

/// `a + k b`, padding the shorter with zeros at the end (high powers of `z⁻¹`).
pub fn poly_add_scaled(a: &[f64], k: f64, b: &[f64]) -> Vec<f64> {
    let n = a.len().max(b.len());
    (0..n).map(|i| a.get(i).copied().unwrap_or(0.0) + k * b.get(i).copied().unwrap_or(0.0)).collect()
}

/// Evaluates `c0 + c1 x + c2 x² + …` at complex `x` (Horner). With `x = z⁻¹`
/// this evaluates a polynomial in `z⁻¹`.
pub fn poly_eval_ascending(c: &[f64], x: C64) -> C64 {
    c.iter().rev().fold(C64::new(0.0, 0.0), |acc, &ci| acc * x + ci)
}

/// All complex roots of the polynomial `p[0] xⁿ + p[1] xⁿ⁻¹ + … + p[n]`
/// (descending powers), as the eigenvalues of its companion matrix.
///
/// Leading zero coefficients are dropped (they lower the degree). The
/// companion matrix is balanced (Parlett–Reinsch, nalgebra's
/// `balance_parlett_reinsch`) and its eigenvalues come from nalgebra's real
/// Schur decomposition. Non-finite coefficients give an empty answer through
/// [`DesignError::NoConvergence`]; callers validate their coefficients first.
///
/// ```
/// use forcectl_sim::design::roots;
/// // z² - 3z + 2 = (z - 1)(z - 2)
/// let mut r: Vec<f64> = roots(&[1.0, -3.0, 2.0]).unwrap().iter().map(|z| z.re).collect();
/// r.sort_by(f64::total_cmp);
/// assert!((r[0] - 1.0).abs() < 1e-12 && (r[1] - 2.0).abs() < 1e-12);
/// ```
pub fn roots(p: &[f64]) -> Result<Vec<C64>, DesignError> {
    let first = p.iter().position(|&c| c != 0.0);
    let Some(first) = first else { return Ok(Vec::new()) };
    let p = &p[first..];
    let n = p.len() - 1;
    if p.iter().any(|c| !c.is_finite()) {
        return Err(DesignError::NoConvergence { degree: n });
    }
    match n {
        0 => return Ok(Vec::new()),
        1 => return Ok(vec![C64::new(-p[1] / p[0], 0.0)]),
        _ => {}
    }
    // Companion matrix of the monic polynomial xⁿ + a1 xⁿ⁻¹ + … + an:
    // first row −a, ones on the subdiagonal.
    let mut m = DMatrix::<f64>::zeros(n, n);
    for j in 0..n {
        m[(0, j)] = -p[j + 1] / p[0];
    }
    for i in 1..n {
        m[(i, i - 1)] = 1.0;
    }
    balance_parlett_reinsch(&mut m);
    let schur = Schur::try_new(m, f64::EPSILON, 100 * n.max(10)).ok_or(DesignError::NoConvergence { degree: n })?;
    Ok(schur.complex_eigenvalues().iter().copied().collect())
}

/// The largest modulus of a set of poles (0 for none).
pub fn spectral_radius(poles: &[C64]) -> f64 {
    poles.iter().map(|z| z.norm()).fold(0.0, f64::max)
}

/// Damping ratio of a discrete pole `z` at period `period_s`:
/// `s = ln(z)/T` (principal logarithm), `ζ = −Re s / |s|`.
///
/// A pole at `z = 1` (`s = 0`) has no defined damping; this returns NaN for
/// it. Real poles in `(0, 1)` give `ζ = 1`, poles outside the unit circle
/// give `ζ < 0`. The period cancels from the ratio, so it is only needed to
/// state `s`; it is kept in the signature so that `s` and `ζ` come from the
/// same mapping.
pub fn damping_ratio(z: C64, period_s: f64) -> f64 {
    let s = z.ln() / period_s;
    -s.re / s.norm()
}

// ---------------------------------------------------------------------------
// Discrete transfer functions.

/// A discrete SISO transfer function `N(z⁻¹)/D(z⁻¹)` at period `period_ns`
/// (coefficients in ascending powers of `z⁻¹`, see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteTf {
    /// Numerator coefficients `b0, b1, …` of `b0 + b1 z⁻¹ + …`.
    pub num: Vec<f64>,
    /// Denominator coefficients `a0, a1, …` of `a0 + a1 z⁻¹ + …`.
    pub den: Vec<f64>,
    /// Sampling period in nanoseconds.
    pub period_ns: u64,
}

impl DiscreteTf {
    /// Sampling period in seconds.
    pub fn period_s(&self) -> f64 {
        self.period_ns as f64 * 1e-9
    }

    /// `G(z)` at a complex `z`.
    pub fn eval(&self, z: C64) -> C64 {
        let zi = z.inv();
        poly_eval_ascending(&self.num, zi) / poly_eval_ascending(&self.den, zi)
    }

    /// Steady-state gain `G(1) = Σ b / Σ a`.
    pub fn dc_gain(&self) -> f64 {
        self.num.iter().sum::<f64>() / self.den.iter().sum::<f64>()
    }

    /// The poles: roots of `D`, read in descending powers of `z` after
    /// multiplying by `zᵐ`.
    pub fn poles(&self) -> Result<Vec<C64>, DesignError> {
        roots(&self.den)
    }

    /// The same transfer function followed by `z⁻ᵈ` (the numerator gets `d`
    /// leading zeros).
    #[must_use]
    pub fn delayed(mut self, samples: usize) -> Self {
        let mut num = vec![0.0; samples];
        num.append(&mut self.num);
        self.num = num;
        self
    }
}

// ---------------------------------------------------------------------------
// State space.

/// A continuous linear state-space model `ẋ = A x + B u`, `y = C x + D u`.
#[derive(Clone, Debug, PartialEq)]
pub struct StateSpace {
    /// State matrix (n×n).
    pub a: DMatrix<f64>,
    /// Input matrix (n×m).
    pub b: DMatrix<f64>,
    /// Output matrix (p×n).
    pub c: DMatrix<f64>,
    /// Feed-through (p×m).
    pub d: DMatrix<f64>,
}

/// A discrete linear state-space model `x(k+1) = Φ x(k) + Γ u(k)`,
/// `y(k) = C x(k) + D u(k)` at period `period_ns`.
#[derive(Clone, Debug, PartialEq)]
pub struct DiscreteStateSpace {
    /// State transition matrix Φ (n×n).
    pub phi: DMatrix<f64>,
    /// Input matrix Γ (n×m).
    pub gamma: DMatrix<f64>,
    /// Output matrix (p×n).
    pub c: DMatrix<f64>,
    /// Feed-through (p×m).
    pub d: DMatrix<f64>,
    /// Sampling period in nanoseconds.
    pub period_ns: u64,
}

impl StateSpace {
    /// Number of states.
    pub fn order(&self) -> usize {
        self.a.nrows()
    }

    /// Frequency response `C (sI − A)⁻¹ B + D` at complex `s` (all inputs and
    /// outputs), by an LU solve. `None` if `s` is an eigenvalue of `A`.
    pub fn freq_response(&self, s: C64) -> Option<DMatrix<C64>> {
        let n = self.order();
        let m = DMatrix::<C64>::from_fn(n, n, |i, j| {
            let diag = if i == j { s } else { C64::new(0.0, 0.0) };
            diag - C64::new(self.a[(i, j)], 0.0)
        });
        let b = self.b.map(|v| C64::new(v, 0.0));
        let x = m.lu().solve(&b)?;
        Some(self.c.map(|v| C64::new(v, 0.0)) * x + self.d.map(|v| C64::new(v, 0.0)))
    }

    /// Zero-order-hold discretisation at period `period_ns`: inputs held
    /// constant over each period, which is exact for such inputs.
    ///
    /// `Φ = e^{AT}` and `Γ = ∫₀ᵀ e^{Aτ} dτ B` are read off one matrix
    /// exponential (nalgebra's Padé scaling-and-squaring `exp`) of the
    /// augmented matrix `[[A, B], [0, 0]] T`, whose exponential is
    /// `[[Φ, Γ], [0, I]]` (Van Loan 1978).
    pub fn zoh(&self, period_ns: u64) -> DiscreteStateSpace {
        let (n, m) = (self.order(), self.b.ncols());
        let t = period_ns as f64 * 1e-9;
        let mut aug = DMatrix::<f64>::zeros(n + m, n + m);
        aug.view_mut((0, 0), (n, n)).copy_from(&(&self.a * t));
        aug.view_mut((0, n), (n, m)).copy_from(&(&self.b * t));
        let e = aug.exp();
        DiscreteStateSpace {
            phi: e.view((0, 0), (n, n)).into_owned(),
            gamma: e.view((0, n), (n, m)).into_owned(),
            c: self.c.clone(),
            d: self.d.clone(),
            period_ns,
        }
    }
}

impl DiscreteStateSpace {
    /// Frequency response `C (zI − Φ)⁻¹ Γ + D` at complex `z`.
    pub fn freq_response(&self, z: C64) -> Option<DMatrix<C64>> {
        StateSpace { a: self.phi.clone(), b: self.gamma.clone(), c: self.c.clone(), d: self.d.clone() }.freq_response(z)
    }

    /// The transfer function from input `input` to output `output`.
    ///
    /// By the Faddeev–LeVerrier recursion, which gives both the
    /// characteristic polynomial and the adjugate of `zI − Φ`:
    ///
    /// ```text
    /// det(zI − Φ) = zⁿ + c1 zⁿ⁻¹ + … + cn,   adj(zI − Φ) = M1 zⁿ⁻¹ + … + Mn,
    /// M1 = I,   c_k = −tr(Φ M_k)/k,   M_{k+1} = Φ M_k + c_k I,
    /// ```
    ///
    /// so `G(z) = (C adj(zI−Φ) Γ + D det(zI−Φ)) / det(zI−Φ)` has, in powers
    /// of `z⁻¹`, `den = [1, c1, …, cn]` and
    /// `num = [D, C M1 Γ + D c1, …, C Mn Γ + D cn]`. The recursion is exact
    /// algebra; its rounding grows with `‖Φ‖ⁿ`, harmless for the
    /// low-order, stable (`‖Φ‖ ≈ 1`) models it is used for here. Nothing is
    /// cancelled: the result has the full order `n` (near pole–zero
    /// cancellations of the model stay in it).
    pub fn to_tf(&self, input: usize, output: usize) -> DiscreteTf {
        let n = self.phi.nrows();
        let g = self.gamma.column(input).into_owned();
        let c = self.c.row(output).into_owned();
        let d = self.d[(output, input)];
        let mut den = vec![1.0];
        let mut num = vec![d];
        let mut mk = DMatrix::<f64>::identity(n, n);
        for k in 1..=n {
            let am = &self.phi * &mk;
            let ck = -am.trace() / k as f64;
            num.push((&c * &mk * &g)[(0, 0)] + d * ck);
            den.push(ck);
            mk = am + DMatrix::<f64>::identity(n, n) * ck;
        }
        DiscreteTf { num, den, period_ns: self.period_ns }
    }
}

// ---------------------------------------------------------------------------
// The force loop.

/// How a gain is searched: a logarithmic sweep of `points` gains over
/// `[lo, hi]` brackets the first crossing, then bisection narrows the bracket
/// until its width is at most `rel_tol` times its upper end.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GainSearch {
    /// Lowest gain swept (> 0).
    pub lo: f64,
    /// Highest gain swept (> `lo`).
    pub hi: f64,
    /// Number of swept gains (≥ 2).
    pub points: usize,
    /// Relative width of the final bracket (in (0, 0.1]).
    pub rel_tol: f64,
}

impl Default for GainSearch {
    /// `[1e-10, 1e3]` with 3000 points (≈ 1.0 % apart), to a relative width
    /// of `1e-10`. The low end is far below any useful gain: with Nemec & Zlajpah's
    /// velocity feed-forward the joint model's loop is already unstable at
    /// `K_f ≈ 6e-6` rad/N.
    fn default() -> Self {
        Self { lo: 1e-10, hi: 1e3, points: 3000, rel_tol: 1e-10 }
    }
}

impl GainSearch {
    fn validate(&self) -> Result<(), ConfigError> {
        const C: forcectl::validate::Check = forcectl::validate::Check::new("GainSearch");
        C.positive("lo", self.lo)?;
        C.positive("hi", self.hi)?;
        if self.hi <= self.lo {
            return Err(C.error("hi", self.hi, Rule::Above(self.lo)));
        }
        if self.points < 2 {
            return Err(C.error("points", self.points as f64, Rule::AtLeast(2.0)));
        }
        C.within("rel_tol", self.rel_tol, forcectl::Interval::open_closed(0.0, 0.1))?;
        Ok(())
    }

    fn gains(&self) -> impl Iterator<Item = f64> + '_ {
        let r = (self.hi / self.lo).ln();
        (0..self.points).map(move |i| self.lo * (r * i as f64 / (self.points - 1) as f64).exp())
    }
}

/// Stability margins of a [`ForceLoop`] at one gain
/// ([`ForceLoop::margins`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margins {
    /// Factor by which the gain can grow before a closed-loop pole reaches
    /// the unit circle, `K_crit / K_f` (< 1: unstable already).
    pub gain_margin: f64,
    /// The critical gain `K_crit`, rad/N.
    pub critical_gain: f64,
    /// Frequency of the closed-loop pole on the unit circle at `K_crit`,
    /// rad/s (`π/T` when it leaves through `z = −1`).
    pub phase_crossover_rad_s: f64,
    /// Phase margin, degrees; `None` if `|L|` does not fall through 1 below `π/T`.
    pub phase_margin_deg: Option<f64>,
    /// Frequency where `|L|` falls through 1, rad/s.
    pub gain_crossover_rad_s: Option<f64>,
}

/// One point of a root locus.
#[derive(Clone, Debug, PartialEq)]
pub struct LocusPoint {
    /// The force gain `K_f` (rad/N).
    pub gain: f64,
    /// Closed-loop poles, sorted by decreasing modulus.
    pub poles: Vec<C64>,
}

/// The force loop `K_f · PI(z) · G(z) · K_se` with unity negative feedback
/// (Nemec & Zlajpah 1994 eq. 9 around the plant `G`), for root-locus design.
///
/// ```
/// use forcectl_sim::design::{DiscreteTf, ForceLoop, GainSearch};
/// // G(z) = 0.5 z⁻¹ / (1 − 0.5 z⁻¹), K_se = 1, ξ = 0 (pure integrator law):
/// // P = 1 + (0.5 K − 1.5) z⁻¹ + 0.5 z⁻², whose roots stay inside the unit
/// // circle while |0.5 K − 1.5| < 1.5: a pole reaches z = −1 at K = 6.
/// let g = DiscreteTf { num: vec![0.0, 0.5], den: vec![1.0, -0.5], period_ns: 10_000_000 };
/// let lp = ForceLoop::new(g, 1.0, 0.0).unwrap();
/// let k = lp.critical_gain(&GainSearch { lo: 1e-3, hi: 100.0, points: 100, rel_tol: 1e-12 }).unwrap();
/// assert!((k - 6.0).abs() < 1e-9);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct ForceLoop {
    plant: DiscreteTf,
    k_se: f64,
    xi: f64,
    a: Vec<f64>,
    b: Vec<f64>,
}

impl ForceLoop {
    /// The loop around `plant` (from commanded joint position offset to the
    /// filtered joint position, rad/rad) with stiffness `k_se` (N/rad, > 0)
    /// and PI zero `xi` (finite; Nemec & Zlajpah 1994: 0.997).
    pub fn new(plant: DiscreteTf, k_se: f64, xi: f64) -> Result<Self, ConfigError> {
        const C: forcectl::validate::Check = forcectl::validate::Check::new("ForceLoop");
        C.positive("k_se", k_se)?;
        C.finite("xi", xi)?;
        let a = poly_mul(&[1.0, -1.0], &plant.den);
        let b: Vec<f64> = poly_mul(&[1.0, -xi], &plant.num).into_iter().map(|c| c * k_se).collect();
        Ok(Self { plant, k_se, xi, a, b })
    }

    /// The plant `G(z)`.
    pub fn plant(&self) -> &DiscreteTf {
        &self.plant
    }

    /// `K_se` in N/rad.
    pub fn k_se(&self) -> f64 {
        self.k_se
    }

    /// The PI zero `ξ`.
    pub fn xi(&self) -> f64 {
        self.xi
    }

    /// `(A, B)` with the characteristic polynomial `A + K_f B` (see the
    /// module docs): `A = (1 − z⁻¹) D`, `B = K_se (1 − ξ z⁻¹) N`.
    pub fn loop_polynomials(&self) -> (&[f64], &[f64]) {
        (&self.a, &self.b)
    }

    /// The closed-loop characteristic polynomial `(1 − z⁻¹) D + K_f K_se
    /// (1 − ξ z⁻¹) N` for gain `gain` (rad/N), in powers of `z⁻¹`.
    pub fn characteristic(&self, gain: f64) -> Vec<f64> {
        poly_add_scaled(&self.a, gain, &self.b)
    }

    /// Closed-loop poles for gain `gain`, sorted by decreasing modulus.
    pub fn poles(&self, gain: f64) -> Result<Vec<C64>, DesignError> {
        let mut p = roots(&self.characteristic(gain))?;
        p.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
        Ok(p)
    }

    /// Root-locus data: the poles at each gain.
    pub fn root_locus(&self, gains: &[f64]) -> Result<Vec<LocusPoint>, DesignError> {
        gains.iter().map(|&gain| Ok(LocusPoint { gain, poles: self.poles(gain)? })).collect()
    }

    /// The dominant pair at `gain`: the complex-conjugate closed-loop pole
    /// pair of largest modulus (the slowest-decaying oscillation), given as
    /// its member with positive imaginary part; a pole counts as complex if
    /// `|Im z| > 1e-9`. `None` if every pole is real. Real poles are not
    /// candidates: with ξ near 1 a real pole sits next to the PI zero and is
    /// nearly cancelled by it, so it does not shape the response.
    pub fn dominant_pair(&self, gain: f64) -> Result<Option<C64>, DesignError> {
        Ok(self.poles(gain)?.into_iter().filter(|z| z.im > 1e-9).max_by(|x, y| x.norm().total_cmp(&y.norm())))
    }

    /// Damping ratio `ζ = −Re s/|s|`, `s = ln(z)/T`, of the
    /// [dominant pair](Self::dominant_pair); 1 when all poles are real.
    pub fn dominant_damping(&self, gain: f64) -> Result<f64, DesignError> {
        Ok(self.dominant_pair(gain)?.map_or(1.0, |z| damping_ratio(z, self.plant.period_s())))
    }

    /// The critical gain: the smallest `K_f > 0` at which the largest
    /// closed-loop pole modulus reaches 1. At `K_f = 0` the PI's integrator
    /// pole sits on the unit circle; it moves inside for a small positive
    /// gain, so the search starts at `search.lo > 0`. The sweep brackets the
    /// first gain at which the radius is ≥ 1, bisection narrows it to
    /// `search.rel_tol`; the returned gain is the bracket's upper end (at
    /// which the loop is unstable or marginal).
    pub fn critical_gain(&self, search: &GainSearch) -> Result<f64, DesignError> {
        search.validate()?;
        let unstable = |g: f64| -> Result<bool, DesignError> { Ok(spectral_radius(&self.poles(g)?) >= 1.0) };
        self.first_crossing(search, "instability", unstable)
    }

    /// The smallest gain at which the [dominant damping](Self::dominant_damping)
    /// falls to `zeta` (in (0, 1)); same search as
    /// [`critical_gain`](Self::critical_gain). Checked at the end: if the
    /// dominant damping at the returned gain is not within 1e-6 of `zeta`
    /// (the bracket straddled a switch of the dominant pair rather than a
    /// continuous crossing), the answer is [`DesignError::NotInRange`].
    pub fn gain_for_damping(&self, zeta: f64, search: &GainSearch) -> Result<f64, DesignError> {
        const C: forcectl::validate::Check = forcectl::validate::Check::new("ForceLoop");
        C.within("zeta", zeta, forcectl::Interval::open(0.0, 1.0))?;
        search.validate()?;
        let g = self.first_crossing(search, "damping", |g| Ok(self.dominant_damping(g)? <= zeta))?;
        if (self.dominant_damping(g)? - zeta).abs() > 1e-6 {
            return Err(DesignError::NotInRange { what: "damping", lo: search.lo, hi: search.hi });
        }
        Ok(g)
    }

    /// The open loop `L(z) = K_f K_se (1 − ξ z⁻¹) N / ((1 − z⁻¹) D)` at `z`
    /// for gain `gain`.
    pub fn open_loop(&self, gain: f64, z: C64) -> C64 {
        let zi = z.inv();
        poly_eval_ascending(&self.b, zi) * gain / poly_eval_ascending(&self.a, zi)
    }

    /// The stability margins of the loop at gain `gain` (rad/N).
    ///
    /// The **gain margin** is read off the root locus, not off a phase
    /// crossover: it is `K_crit / K_f` with `K_crit` the
    /// [critical gain](Self::critical_gain), and its frequency is that of the
    /// closed-loop pole on the unit circle at `K_crit`, `ω = |arg z| / T`.
    /// Frequency-response tools look for the frequencies in `[0, π/T]` where
    /// the phase of `L` crosses −180°; on the loop of Nemec & Zlajpah 1994
    /// (the printed `G(z)`, 350 N/rad, ξ = 0.997, `K_f` = 0.06 rad/N) the
    /// pole leaves through `z = −1`, where `L` is real and negative at the
    /// very end of the frequency axis (`ω = π/T`): python-control 0.10.2's
    /// `stability_margins` misses it and reports a gain margin of 2.7e-7 at
    /// `ω = 0` (the PI's integrator) instead of 3.74 at 314 rad/s. At
    /// `z = −1` the gain margin is `1/|L(−1)|`, which the tests check against
    /// the root-locus value (and `python/tests/test_identify.py` against
    /// python-control's own evaluation of `L(−1)`).
    ///
    /// The **phase margin** is `180° + arg L(e^{jωT})` at the first frequency
    /// where `|L|` falls through 1 (a logarithmic sweep of 2000 points over
    /// `(10⁻⁶ π/T, π/T]`, then bisection); `None` if `|L|` stays above 1.
    pub fn margins(&self, gain: f64, search: &GainSearch) -> Result<Margins, DesignError> {
        let critical = self.critical_gain(search)?;
        let pole = self.poles(critical)?.first().copied().unwrap_or_default();
        let t = self.plant.period_s();
        let at = |w: f64| self.open_loop(gain, C64::from_polar(1.0, w * t));
        let nyquist = std::f64::consts::PI / t;
        let points = 2000;
        let w_of = |i: usize| nyquist * 1e-6f64.powf(1.0 - i as f64 / (points - 1) as f64);
        let mut phase = None;
        let mut prev = w_of(0);
        for i in 1..points {
            let w = w_of(i);
            if at(w).norm() <= 1.0 && at(prev).norm() > 1.0 {
                let (mut lo, mut hi) = (prev, w);
                // At most ~60 halvings of a bracket of relative width 1 %.
                while hi - lo > 1e-12 * hi {
                    let mid = 0.5 * (lo + hi);
                    if at(mid).norm() > 1.0 { lo = mid } else { hi = mid }
                }
                let l = at(hi);
                phase = Some((180.0 + l.arg().to_degrees(), hi));
                break;
            }
            prev = w;
        }
        Ok(Margins {
            gain_margin: critical / gain,
            critical_gain: critical,
            phase_crossover_rad_s: pole.arg().abs() / t,
            phase_margin_deg: phase.map(|p| p.0),
            gain_crossover_rad_s: phase.map(|p| p.1),
        })
    }

    fn first_crossing(
        &self,
        search: &GainSearch,
        what: &'static str,
        reached: impl Fn(f64) -> Result<bool, DesignError>,
    ) -> Result<f64, DesignError> {
        let mut below = None;
        let mut above = None;
        for g in search.gains() {
            if reached(g)? {
                above = Some(g);
                break;
            }
            below = Some(g);
        }
        let (Some(mut lo), Some(mut hi)) = (below, above) else {
            return Err(DesignError::NotInRange { what, lo: search.lo, hi: search.hi });
        };
        // Bisection: at most ~log2(ratio / rel_tol) < 100 rounds.
        while hi - lo > search.rel_tol * hi {
            let mid = 0.5 * (lo + hi);
            if reached(mid)? { hi = mid } else { lo = mid }
        }
        Ok(hi)
    }
}

// ---------------------------------------------------------------------------
// The force-loop plant of the joint model.

/// Longest loop delay [`joint_loop_tf`] accepts, in samples of `T_s`.
pub const MAX_LOOP_DELAY_SAMPLES: u64 = 50;

/// How the joint is seen by the force loop: the sampling, the anti-alias
/// filter, the loop delay and the contact spring that closes the joint's
/// force input.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForcePath {
    /// Pole `a` of the analog anti-alias filter `a/(s+a)`, rad/s (> 0; Nemec & Zlajpah 1994: 50).
    pub antialias_pole: f64,
    /// Force-loop sampling period `T_s`, ns (> 0; Nemec & Zlajpah 1994: 10 ms).
    pub period_ns: u64,
    /// Loop delay, ns: a multiple of `period_ns`, at most
    /// [`MAX_LOOP_DELAY_SAMPLES`] periods (Nemec & Zlajpah 1994 §3: 20 ms, `z⁻²`).
    pub delay_ns: u64,
    /// Stiffness of the contact that pushes back on the joint, N/rad (≥ 0):
    /// in contact the joint force is `f = −K_se (q − q_c)`, which closes
    /// `G2` around `G1`: `q/q_d = G1/(1 + K_se G2)`. 0 leaves the joint
    /// free (the paper's `G(z)` is built from `G1` alone).
    pub contact_stiffness: f64,
}

impl ForcePath {
    /// Nemec & Zlajpah 1994: a = 50 rad/s, `T_s` = 10 ms, 20 ms delay, `K_se` = 350 N/rad.
    pub const fn riko106() -> Self {
        Self { antialias_pole: 50.0, period_ns: 10_000_000, delay_ns: 20_000_000, contact_stiffness: 350.0 }
    }
}

/// The force-loop plant `G(z)` of the joint model: from the commanded joint
/// position offset `q_d` (zero-order hold at `T_s`) to the joint position
/// seen through the anti-alias filter and sampled, followed by the loop
/// delay `z⁻ᵈ`, `d = delay/T_s`:
///
/// ```text
/// G(z) = z⁻ᵈ · ZOH{ a/(s+a) · G1(s)/(1 + K_se G2(s)) }
/// ```
///
/// The continuous model is the analog-position-loop state space of
/// [`JointParams::position_loop_ss`](crate::plant::JointParams::position_loop_ss)
/// (3 states) with the contact spring fed back and the filter state
/// appended (4 states); [`StateSpace::zoh`] discretises it and
/// [`DiscreteStateSpace::to_tf`] turns it into a transfer function of order
/// 4; the delay adds `d` poles at `z = 0`. The ZOH's own sample (`b0 = 0`)
/// is not counted in `d`.
///
/// Errors (block `"ForcePath"`): a bad joint parameter (block
/// `"JointPlant"`); `antialias_pole` or `period_ns` not > 0;
/// `contact_stiffness` negative or not finite; `delay_ns` not a multiple of
/// `period_ns` ([`Rule::MultipleOf`]) or longer than
/// [`MAX_LOOP_DELAY_SAMPLES`] periods ([`Rule::AtMost`], in ns).
pub fn joint_loop_tf(params: &crate::plant::JointParams, path: &ForcePath) -> Result<DiscreteTf, ConfigError> {
    const C: forcectl::validate::Check = forcectl::validate::Check::new("ForcePath");
    params.validate()?;
    let a_f = C.positive("antialias_pole", path.antialias_pole)?;
    C.positive("period_ns", path.period_ns as f64)?;
    let k_c = C.non_negative("contact_stiffness", path.contact_stiffness)?;
    if !path.delay_ns.is_multiple_of(path.period_ns) {
        return Err(C.error("delay_ns", path.delay_ns as f64, Rule::MultipleOf("period_ns")));
    }
    let d = path.delay_ns / path.period_ns;
    if d > MAX_LOOP_DELAY_SAMPLES {
        return Err(C.error(
            "delay_ns",
            path.delay_ns as f64,
            Rule::AtMost((MAX_LOOP_DELAY_SAMPLES * path.period_ns) as f64),
        ));
    }
    let j = params.position_loop_ss();
    let mut a = DMatrix::<f64>::zeros(4, 4);
    let mut b = DMatrix::<f64>::zeros(4, 1);
    // Joint with the spring: f = −K_se q (the offset K_se q_c is a constant
    // input and does not enter the transfer function); q = C_j x.
    let ff = j.b.column(1) * j.c.row(0);
    a.view_mut((0, 0), (3, 3)).copy_from(&(&j.a - ff * k_c));
    b.view_mut((0, 0), (3, 1)).copy_from(&j.b.column(0));
    // Filter: ẋ_f = a (q − x_f).
    for k in 0..3 {
        a[(3, k)] = a_f * j.c[(0, k)];
    }
    a[(3, 3)] = -a_f;
    let c = DMatrix::from_row_slice(1, 4, &[0.0, 0.0, 0.0, 1.0]);
    let ss = StateSpace { a, b, c, d: DMatrix::zeros(1, 1) };
    Ok(ss.zoh(path.period_ns).to_tf(0, 0).delayed(d as usize))
}
