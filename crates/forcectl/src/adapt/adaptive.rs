//! A force law with the adaptive gain of Nemec & Zlajpah 1994 §2.3 in front of it.

use nalgebra::SVector;

use super::{AdaptiveGain, AdaptiveGainConfig, StiffnessEstimator, StiffnessEstimatorConfig};
use crate::Scalar;
use crate::error::ConfigError;
use crate::law::{AdaptableGain, ForceLaw, LawInput, ScaledLaw};

/// The direct model-reference adaptive force law of Nemec & Zlajpah 1994 §2.3: every main
/// tick the [`StiffnessEstimator`] updates `K̂_se` from the filtered
/// derivatives of the force and the position (eq. 16), the
/// [`AdaptiveGain`] turns it into `K_f = K_0 / K̂_se` (eq. 17–18), and the
/// wrapped law `L` runs with that loop gain ([`AdaptableGain`]: `K_f` of the
/// incremental PI of eq. 9, or `K_p` of a Pérez-Ubeda et al. 2020 Table 1 law).
///
/// The estimator starts disarmed, as Nemec & Zlajpah 1994 §3 has it ("Calibration
/// activates also adaptation procedure"): call [`Adaptive::arm`] once the
/// sensor is calibrated. Until the estimator has data the law runs at the
/// adaptive gain's `initial_gain`.
///
/// ```
/// use forcectl::adapt::Adaptive;
/// use forcectl::law::{ForceLaw, LawInput};
/// use forcectl::{AdaptiveGainConfig, IncrementalPi, IncrementalPiConfig, OutputLimits, StiffnessEstimatorConfig};
/// use nalgebra::Vector1;
/// let v = Vector1::<f64>::new;
/// let limits = OutputLimits { max: v(1.0), max_rate: v(100.0), period: 0.01 };
/// let pi = IncrementalPi::new(IncrementalPiConfig { gain: v(0.06), xi: v(0.997), limits }).unwrap();
/// let est = StiffnessEstimatorConfig::nominal(v(350.0), v(1e-4));
/// // K_0 = 0.06 rad/N x 350 N/rad: the loop gain of the nominal design.
/// let gain = AdaptiveGainConfig { k0: v(21.0), gain_min: v(0.001), gain_max: v(0.2), initial_gain: v(0.06) };
/// let mut law = Adaptive::new(pi, est, gain).unwrap();
/// law.arm();
/// let input = LawInput { force_ref: v(10.0), force: v(0.0), velocity: v(0.0), position: v(0.0), contact: [false] };
/// assert!((law.step(&input)[0] - 0.6).abs() < 1e-12); // K_f e with the initial gain
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Adaptive<T: Scalar, L, const N: usize> {
    law: L,
    estimator: StiffnessEstimator<T, N>,
    gain: AdaptiveGain<T, N>,
    /// The task phases' gain scale in force ([`ScaledLaw`]), 1 at full gain.
    scale: T,
}

impl<T: Scalar, L: AdaptableGain<T, N>, const N: usize> Adaptive<T, L, N> {
    /// Builds the estimator and the adaptive gain (each validates its own
    /// configuration) in front of `law`, whose loop gain is set to the
    /// adaptive gain's `initial_gain` at once.
    pub fn new(
        mut law: L,
        estimator: StiffnessEstimatorConfig<T, N>,
        gain: AdaptiveGainConfig<T, N>,
    ) -> Result<Self, ConfigError> {
        let estimator = StiffnessEstimator::new(estimator)?;
        let gain = AdaptiveGain::new(gain)?;
        law.set_loop_gain(gain.gain());
        Ok(Self { law, estimator, gain, scale: T::one() })
    }

    /// Enables the estimator (after a successful `CALIBRATE FS`).
    pub fn arm(&mut self) {
        self.estimator.arm();
    }

    /// Stops adapting; the gain stays where it is.
    pub fn disarm(&mut self) {
        self.estimator.disarm();
    }

    /// The wrapped law.
    pub fn law(&self) -> &L {
        &self.law
    }

    /// The stiffness estimator (estimate, covariance, λ, updating flags).
    pub fn estimator(&self) -> &StiffnessEstimator<T, N> {
        &self.estimator
    }

    /// The adaptive gain (current `K_f`, saturation flags).
    pub fn gain(&self) -> &AdaptiveGain<T, N> {
        &self.gain
    }

    /// Restarts adaptation from the initial estimate and gain (arming is
    /// kept); the law keeps its state and takes the initial gain bumplessly.
    pub fn reset(&mut self) {
        self.estimator.reset();
        self.gain.reset();
        self.law.set_loop_gain(&(*self.gain.gain() * self.scale));
    }
}

impl<T: Scalar, L: AdaptableGain<T, N>, const N: usize> ForceLaw<T, N> for Adaptive<T, L, N> {
    #[inline]
    fn step(&mut self, input: &LawInput<T, N>) -> SVector<T, N> {
        let estimate = self.estimator.step(&input.force, &input.position, &input.contact);
        let k_f = self.gain.step(&estimate, &self.estimator.has_data());
        if self.scale == T::one() {
            self.law.step_at_loop_gain(&k_f, input)
        } else {
            self.law.step_at_loop_gain(&(k_f * self.scale), input)
        }
    }

    fn engage(&mut self, command: &SVector<T, N>, input: &LawInput<T, N>) {
        self.law.engage(command, input);
    }

    #[inline]
    fn output(&self) -> &SVector<T, N> {
        self.law.output()
    }
}

/// The scale multiplies the adapted gain: `K_f = scale · K_0 / K̂_se`
/// ([`ScaledLaw`]); the estimator and the adaptive gain step as at full
/// gain.
impl<T: Scalar, L: AdaptableGain<T, N>, const N: usize> ScaledLaw<T, N> for Adaptive<T, L, N> {
    fn rescale_gain(&mut self, from: T, to: T) {
        if crate::law::interface::is_scale(from) && crate::law::interface::is_scale(to) {
            self.scale = to;
            self.law.set_loop_gain(&(*self.gain.gain() * to));
        }
    }
}
