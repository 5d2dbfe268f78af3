//! `TfPlant`: any discrete transfer function, Nemec & Zlajpah's reduced `G(z)` by default.

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};

use crate::design::{DiscreteTf, roots, spectral_radius};

const CHECK: Check = Check::new("TfPlant");

/// Numerator of Nemec & Zlajpah's printed reduced `G(z)` (§2.1), ascending powers of
/// `z⁻¹`: `0.0221 z⁻¹ − 0.0180 z⁻² − 0.0029 z⁻³ − 0.00007 z⁻⁴`.
pub const RIKO106_G_NUM: [f64; 5] = [0.0, 0.0221, -0.0180, -0.0029, -0.00007];
/// Denominator of Nemec & Zlajpah's printed reduced `G(z)`:
/// `1 − 1.4488 z⁻¹ + 0.4738 z⁻² − 0.0005 z⁻³ − 0.00004 z⁻⁴`.
pub const RIKO106_G_DEN: [f64; 5] = [1.0, -1.4488, 0.4738, -0.0005, -0.00004];
/// Sampling period of Nemec & Zlajpah's `G(z)`: `T_s` = 10 ms.
pub const RIKO106_G_PERIOD_NS: u64 = 10_000_000;

/// A stable discrete SISO plant `y = G(z) u`,
/// `G(z) = (b0 + b1 z⁻¹ + … + bm z⁻ᵐ) / (a0 + a1 z⁻¹ + … + an z⁻ⁿ)`, stepped
/// once per period.
///
/// Realised in **transposed direct form II** after dividing every
/// coefficient by `a0`: with `N = max(m, n)` states `s1 … sN`,
///
/// ```text
/// y(k)      = b0 u(k) + s1
/// s_i      ← s_{i+1} + b_i u(k) − a_i y(k)     (i = 1 … N, s_{N+1} = 0)
/// ```
///
/// It needs the fewest states, has no separate input and output delay
/// lines, and its states stay of the size of the signals for the
/// well-damped, low-order plants used here.
///
/// **Nemec & Zlajpah's `G(z)`** ([`TfPlant::riko106`]): the paper (§2.1) gives it as
/// "the overall discrete transfer function of the reduced open loop system
/// with one sample delay in the control loop and first order anti alias
/// filter for the sampling time T_s = 0.01 s". So it maps the commanded
/// joint position offset `q_d` (rad, held by a zero-order hold over each
/// 10 ms period) to the joint position seen through the anti-alias filter
/// `a/(s+a)` and sampled (rad); times `K_se` it is the measured force. It
/// contains the joint's position and velocity loops (eq. 6, `G1`), the
/// anti-alias filter and one sample of delay — the `b0 = 0` of a
/// zero-order-hold discretisation: `q_d(k)` first shows in `y(k+1)`. The
/// paper reduced a 5th-order model to this 4th-order one by cancelling
/// non-dominant poles and zeros (its footnote 4). Its DC gain is
/// `Σb/Σa = 0.00113/0.02446 ≈ 0.046`, not the 1 of `G1(0)`: see
/// [the design module](crate::design#the-printed-numbers-of-nemec--zlajpah-1994).
///
/// ```
/// use forcectl_sim::plant::TfPlant;
/// let mut g = TfPlant::riko106();
/// assert_eq!(g.step(1.0), 0.0);          // one sample of delay
/// assert!((g.step(1.0) - 0.0221).abs() < 1e-15);
/// ```
#[derive(Clone, Debug, PartialEq)]
pub struct TfPlant {
    b: Vec<f64>,
    a: Vec<f64>,
    s: Vec<f64>,
    y: f64,
    period_ns: u64,
}

impl TfPlant {
    /// Validates and builds `num(z⁻¹)/den(z⁻¹)` at period `period_ns`, at rest.
    ///
    /// Errors (block `"TfPlant"`): `period_ns` zero ([`Rule::Positive`]); an
    /// empty `num` or `den` (field `num_len`/`den_len`, [`Rule::Positive`]); a
    /// non-finite coefficient (`num[i]`/`den[i]`, [`Rule::Finite`]); a zero
    /// leading denominator coefficient (`den[0]` = 0; its magnitude must be
    /// positive, reported as [`Rule::Positive`]); a coefficient that overflows
    /// when divided by `den[0]` ([`Rule::Finite`], with the divided value);
    /// poles on or outside the unit circle (`den`, value = the largest pole
    /// modulus, [`Rule::Stable`]).
    pub fn new(num: &[f64], den: &[f64], period_ns: u64) -> Result<Self, ConfigError> {
        CHECK.positive("period_ns", period_ns as f64)?;
        CHECK.positive("num_len", num.len() as f64)?;
        CHECK.positive("den_len", den.len() as f64)?;
        for (i, &v) in num.iter().enumerate() {
            CHECK.finite("num", v).map_err(|e| e.at_axis(i))?;
        }
        for (i, &v) in den.iter().enumerate() {
            CHECK.finite("den", v).map_err(|e| e.at_axis(i))?;
        }
        let a0 = den[0];
        if a0 == 0.0 {
            return Err(CHECK.error("den", a0, Rule::Positive).at_axis(0));
        }
        let n = num.len().max(den.len());
        let norm = |c: &[f64], field: &'static str| -> Result<Vec<f64>, ConfigError> {
            (0..n)
                .map(|i| {
                    let v = c.get(i).copied().unwrap_or(0.0) / a0;
                    CHECK.finite(field, v).map_err(|e| e.at_axis(i))
                })
                .collect()
        };
        let b = norm(num, "num")?;
        let a = norm(den, "den")?;
        let poles = roots(&a).map_err(|_| CHECK.error("den", f64::NAN, Rule::Stable))?;
        let radius = spectral_radius(&poles);
        if radius >= 1.0 {
            return Err(CHECK.error("den", radius, Rule::Stable));
        }
        Ok(Self { b, a, s: vec![0.0; n - 1], y: 0.0, period_ns })
    }

    /// The plant of a [`DiscreteTf`].
    pub fn from_tf(tf: &DiscreteTf) -> Result<Self, ConfigError> {
        Self::new(&tf.num, &tf.den, tf.period_ns)
    }

    /// Nemec & Zlajpah's printed reduced `G(z)` at `T_s` = 10 ms (see the type docs).
    pub fn riko106() -> Self {
        match Self::new(&RIKO106_G_NUM, &RIKO106_G_DEN, RIKO106_G_PERIOD_NS) {
            Ok(p) => p,
            // The constants are stable (largest pole modulus ≈ 0.95); tested.
            Err(e) => unreachable!("Nemec & Zlajpah 1994 G(z) refused: {e}"),
        }
    }

    /// The transfer function, normalised (`a0 = 1`, equal lengths).
    pub fn tf(&self) -> DiscreteTf {
        DiscreteTf { num: self.b.clone(), den: self.a.clone(), period_ns: self.period_ns }
    }

    /// Sampling period in nanoseconds.
    pub fn period_ns(&self) -> u64 {
        self.period_ns
    }

    /// Whether `b0 = 0`, i.e. the output of a step does not depend on that
    /// step's input (then [`output`](Self::output) before a step already is
    /// that step's output).
    pub fn is_strictly_proper(&self) -> bool {
        self.b[0] == 0.0
    }

    /// One period: takes `u(k)`, returns `y(k)`.
    pub fn step(&mut self, u: f64) -> f64 {
        let y = self.b[0] * u + self.s.first().copied().unwrap_or(0.0);
        let n = self.s.len();
        for i in 0..n {
            let next = if i + 1 < n { self.s[i + 1] } else { 0.0 };
            self.s[i] = next + self.b[i + 1] * u - self.a[i + 1] * y;
        }
        self.y = y;
        y
    }

    /// The output of the next step for a strictly proper plant (it does not
    /// depend on the next input); for a plant with `b0 ≠ 0`, its part that
    /// does not depend on the input.
    pub fn output(&self) -> f64 {
        self.s.first().copied().unwrap_or(0.0)
    }

    /// The last output returned by [`step`](Self::step).
    pub fn last_output(&self) -> f64 {
        self.y
    }

    /// Puts the plant in steady state for the constant input `u`
    /// (output `G(1) u`).
    pub fn reset_steady(&mut self, u: f64) {
        let y = self.b.iter().sum::<f64>() / self.a.iter().sum::<f64>() * u;
        // Steady state of the transposed form: s_i = Σ_{j≥i} (b_j u − a_j y).
        let n = self.s.len();
        let mut acc = 0.0;
        for i in (0..n).rev() {
            acc += self.b[i + 1] * u - self.a[i + 1] * y;
            self.s[i] = acc;
        }
        self.y = y;
    }
}
