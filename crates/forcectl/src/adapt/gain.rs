//! The direct model-reference adaptive gain `K_f = K_0 / K̂_se` (Nemec & Zlajpah 1994
//! eq. 17–18).

use nalgebra::SVector;

use super::clamp;
use crate::Scalar;
use crate::error::{ConfigError, Interval, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("AdaptiveGain");

/// Configuration of an [`AdaptiveGain`]. Units for an axis in rad and N: the
/// force gain `K_f` in rad/N, the stiffness in N/rad, `K_0` dimensionless.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdaptiveGainConfig<T: Scalar, const N: usize> {
    /// The reference loop gain `K_0 = K_f,design · K_se,nominal` per axis,
    /// `> 0`, from the root-locus design of the nominal plant (Nemec & Zlajpah 1994 §2.1:
    /// 0.06 rad/N at ζ = 0.5 with 350 N/rad gives `K_0 = 21`).
    pub k0: SVector<T, N>,
    /// Lower clamp of `K_f`, `> 0`.
    pub gain_min: SVector<T, N>,
    /// Upper clamp of `K_f`, `>= gain_min`; keep it below the critical gain
    /// of the stiffest contact expected.
    pub gain_max: SVector<T, N>,
    /// `K_f` while the estimator has no data (e.g. the design gain), within
    /// the clamps.
    pub initial_gain: SVector<T, N>,
}

/// The direct model-reference adaptive law of Nemec & Zlajpah 1994 eq. 17–18: the
/// reference model `F_m = Ĝ K_0 x` and the plant `F = Ĝ K_f K_se x` agree
/// when `K_f K_se = K_0`, so per axis (certainty equivalence on the
/// [`StiffnessEstimator`](super::StiffnessEstimator)'s `K̂_se`)
///
/// ```text
/// K_f = clamp(K_0 / K̂_se, gain_min, gain_max)
/// ```
///
/// and `initial_gain` while the axis has no data, or if the estimate is not
/// a finite positive number. The output is the gain vector to hand every
/// main tick to the force law (the incremental PI of Nemec & Zlajpah 1994 eq. 9).
///
/// ```
/// use forcectl::adapt::{AdaptiveGain, AdaptiveGainConfig};
/// use nalgebra::Vector1;
/// let cfg = AdaptiveGainConfig {
///     k0: Vector1::new(21.0),
///     gain_min: Vector1::new(0.001),
///     gain_max: Vector1::new(0.1),
///     initial_gain: Vector1::new(0.06),
/// };
/// let mut g = AdaptiveGain::<f64, 1>::new(cfg).unwrap();
/// assert_eq!(g.step(&Vector1::new(350.0), &[false])[0], 0.06); // no data yet
/// assert!((g.step(&Vector1::new(1400.0), &[true])[0] - 0.015).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct AdaptiveGain<T: Scalar, const N: usize> {
    cfg: AdaptiveGainConfig<T, N>,
    gain: SVector<T, N>,
    saturated: [bool; N],
}

impl<T: Scalar, const N: usize> AdaptiveGain<T, N> {
    /// Validates the configuration; starts at the initial gain.
    pub fn new(cfg: AdaptiveGainConfig<T, N>) -> Result<Self, ConfigError> {
        CHECK.each("k0", &cfg.k0, Rule::Positive)?;
        CHECK.each("gain_min", &cfg.gain_min, Rule::Positive)?;
        CHECK.each_not_below("gain_max", &cfg.gain_max, "gain_min", &cfg.gain_min)?;
        for i in 0..N {
            let interval = Interval::closed(cfg.gain_min[i].to_f64(), cfg.gain_max[i].to_f64());
            CHECK.within("initial_gain", cfg.initial_gain[i], interval).map_err(|e| e.at_axis(i))?;
        }
        Ok(Self { cfg, gain: cfg.initial_gain, saturated: [false; N] })
    }

    /// The gain `K_f` (rad/N) for the stiffness estimate `estimate` (N/rad);
    /// `has_data[i]` says whether axis `i`'s estimate is data yet
    /// ([`StiffnessEstimator::has_data`](super::StiffnessEstimator::has_data)).
    #[inline]
    pub fn step(&mut self, estimate: &SVector<T, N>, has_data: &[bool; N]) -> SVector<T, N> {
        for i in 0..N {
            let k = estimate[i];
            let (lo, hi) = (self.cfg.gain_min[i], self.cfg.gain_max[i]);
            // `&`, not `&&`: the three tests combined, then one choice.
            let usable = has_data[i] & k.finite() & (k > T::zero());
            // Positive over positive: at worst +inf (a positive estimate so
            // small that the quotient overflows), which clamps to hi.
            let raw = if usable { self.cfg.k0[i] / k } else { self.cfg.initial_gain[i] };
            let g = clamp(raw, lo, hi);
            self.saturated[i] = g != raw;
            self.gain[i] = g;
        }
        self.gain
    }

    /// The last gain `K_f` per axis, rad/N.
    pub const fn gain(&self) -> &SVector<T, N> {
        &self.gain
    }

    /// Which axes the last [`step`](Self::step) clamped.
    pub const fn saturated(&self) -> &[bool; N] {
        &self.saturated
    }

    /// Back to the initial gain.
    pub fn reset(&mut self) {
        self.gain = self.cfg.initial_gain;
        self.saturated = [false; N];
    }

    /// The configuration.
    pub const fn config(&self) -> &AdaptiveGainConfig<T, N> {
        &self.cfg
    }
}
