//! The interface every force law offers to the composed controller.

use nalgebra::SVector;

use super::{IncrementalPi, OuterInput, OuterLaw};
use crate::Scalar;

/// What a force law sees on one main tick, per task axis.
///
/// Sign convention (all laws, see [`crate::law`]): forces are positive when
/// pressing, the position and velocity are measured along the direction in
/// which a positive command increases the force.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LawInput<T, const N: usize> {
    /// Force reference `f_d` (N or N m); zero on position-controlled axes.
    pub force_ref: SVector<T, N>,
    /// Conditioned, routed force `f` (N or N m).
    pub force: SVector<T, N>,
    /// Measured velocity `ẋ` (m/s or rad/s).
    pub velocity: SVector<T, N>,
    /// Measured position `x` (m or rad), for the stiffness estimator.
    pub position: SVector<T, N>,
    /// Whether the axis is in contact (force above its contact threshold).
    pub contact: [bool; N],
}

impl<T: Scalar, const N: usize> LawInput<T, N> {
    /// The force error `e = f_d − f` per axis.
    #[inline]
    pub fn error(&self) -> SVector<T, N> {
        self.force_ref - self.force
    }

    fn outer(&self) -> OuterInput<T, N> {
        OuterInput { force_ref: self.force_ref, force: self.force, velocity: self.velocity }
    }
}

/// A force law as the composed controller drives it: one step per main
/// tick, and a bumpless engage on the robot's current command.
pub trait ForceLaw<T: Scalar, const N: usize> {
    /// One step; returns the limited command `x_f` (Nemec & Zlajpah 1994 eq. 2).
    fn step(&mut self, input: &LawInput<T, N>) -> SVector<T, N>;
    /// Takes over bumplessly: the state is set so that the law continues
    /// from `command` (see the law's own `engage`/`reset`).
    fn engage(&mut self, command: &SVector<T, N>, input: &LawInput<T, N>);
    /// The last command.
    fn output(&self) -> &SVector<T, N>;
}

/// A law whose loop gain `K_f` an adaptive controller may retune every main
/// tick (Nemec & Zlajpah 1994 §2.3: `K_f = K_0 / K̂_se`). Retuning is bumpless.
pub trait AdaptableGain<T: Scalar, const N: usize>: ForceLaw<T, N> {
    /// The current loop gain per axis.
    fn loop_gain(&self) -> SVector<T, N>;
    /// Sets the loop gain per axis (finite and `> 0`; an axis given anything
    /// else keeps its gain).
    fn set_loop_gain(&mut self, gain: &SVector<T, N>);
    /// One step at the loop gain `gain`: [`set_loop_gain`](Self::set_loop_gain)
    /// then [`ForceLaw::step`], with the same state and output; a law may
    /// do both in one pass over the axes.
    #[inline]
    fn step_at_loop_gain(&mut self, gain: &SVector<T, N>, input: &LawInput<T, N>) -> SVector<T, N> {
        self.set_loop_gain(gain);
        self.step(input)
    }
}

/// A law the task phases can run below its full loop gain: the reduced
/// impact gain of Pérez-Ubeda et al. 2020 §5.3 ("a proportional gain of
/// less value until reaching the reference force"; §3: the impact is the
/// most critical part of the task).
///
/// The gain scale has one meaning for every law: the law's proportional
/// action runs at `scale` times its full gain, and a separate integral
/// action is held while the scale is below 1 (an integrator fed the large
/// errors of the impact would carry them into the tracking as an
/// overshoot). Eq. 9 of Nemec & Zlajpah 1994 has no separate integral —
/// `K_f` is its one gain, fixed or set by the adaptive gain `K_0 / K̂_se` —
/// so its `K_f` is scaled; a Pérez-Ubeda et al. 2020 Table 1 law scales
/// `K_p` and `K_d` and holds `K_i` (its integral term handed to the
/// decaying transfer offset), keeping `K_v` and `K_ff`. A change of
/// scale is bumpless, and costs nothing on the ticks between changes.
///
/// ```
/// use forcectl::law::{ForceLaw, LawInput, ScaledLaw};
/// use forcectl::{IncrementalPi, IncrementalPiConfig, OutputLimits};
/// use nalgebra::Vector1;
/// let v = Vector1::<f64>::new;
/// let limits = OutputLimits { max: v(1.0), max_rate: v(100.0), period: 0.01 };
/// let cfg = IncrementalPiConfig { gain: v(0.01), xi: v(0.5), limits };
/// let (mut full, mut half) = (IncrementalPi::new(cfg).unwrap(), IncrementalPi::new(cfg).unwrap());
/// let input = LawInput { force_ref: v(10.0), force: v(2.0), velocity: v(0.0), position: v(0.0), contact: [true] };
/// // Eq. 9 from rest: K_f (e(k) − ξ e(k−1)) = K_f · 8 N; at half the gain, half of it.
/// half.rescale_gain(1.0, 0.5);
/// assert!((ForceLaw::step(&mut full, &input)[0] - 0.08).abs() < 1e-15);
/// assert!((ForceLaw::step(&mut half, &input)[0] - 0.04).abs() < 1e-15);
/// half.rescale_gain(0.5, 1.0);
/// assert_eq!(half.gain()[0], 0.01);
/// ```
pub trait ScaledLaw<T: Scalar, const N: usize>: ForceLaw<T, N> {
    /// Changes the scale of the loop gain from `from` (the scale in force)
    /// to `to`, both in `(0, 1]`; anything else leaves the law unchanged.
    fn rescale_gain(&mut self, from: T, to: T);
}

/// Whether `scale` is a gain scale: in `(0, 1]`.
#[inline]
pub(crate) fn is_scale<T: Scalar>(scale: T) -> bool {
    scale > T::zero() && scale <= T::one()
}

/// [`ScaledLaw::rescale_gain`] of an [`AdaptableGain`] law: its loop gain
/// times `to / from` (bumpless, as every retune).
fn rescale_loop_gain<T: Scalar, L: AdaptableGain<T, N>, const N: usize>(law: &mut L, from: T, to: T) {
    if is_scale(from) && is_scale(to) && from != to {
        let gain = law.loop_gain() * (to / from);
        law.set_loop_gain(&gain);
    }
}

impl<T: Scalar, const N: usize> ScaledLaw<T, N> for IncrementalPi<T, N> {
    fn rescale_gain(&mut self, from: T, to: T) {
        rescale_loop_gain(self, from, to);
    }
}

/// `K_p` and `K_d` scaled, the integral held below full scale (see
/// [`ScaledLaw`]).
impl<T: Scalar, const N: usize> ScaledLaw<T, N> for OuterLaw<T, N> {
    fn rescale_gain(&mut self, from: T, to: T) {
        if is_scale(from) && is_scale(to) && from != to {
            self.rescale_proportional(from, to);
        }
    }
}

impl<T: Scalar, const N: usize> ForceLaw<T, N> for IncrementalPi<T, N> {
    #[inline]
    fn step(&mut self, input: &LawInput<T, N>) -> SVector<T, N> {
        IncrementalPi::step(self, &input.error())
    }

    fn engage(&mut self, command: &SVector<T, N>, input: &LawInput<T, N>) {
        self.reset(command, &input.error());
    }

    #[inline]
    fn output(&self) -> &SVector<T, N> {
        IncrementalPi::output(self)
    }
}

/// For eq. 9 the loop gain is `K_f` itself.
impl<T: Scalar, const N: usize> AdaptableGain<T, N> for IncrementalPi<T, N> {
    #[inline]
    fn loop_gain(&self) -> SVector<T, N> {
        *self.gain()
    }

    #[inline]
    fn set_loop_gain(&mut self, gain: &SVector<T, N>) {
        if *gain == *self.gain() {
            return;
        }
        let mut g = *self.gain();
        for i in 0..N {
            if gain[i].finite() && gain[i] > T::zero() {
                g[i] = gain[i];
            }
        }
        // Every entry of `g` is finite and positive, so this cannot fail.
        let _ = self.set_gain(&g);
    }
}

impl<T: Scalar, const N: usize> ForceLaw<T, N> for OuterLaw<T, N> {
    #[inline]
    fn step(&mut self, input: &LawInput<T, N>) -> SVector<T, N> {
        OuterLaw::step(self, &input.outer())
    }

    fn engage(&mut self, command: &SVector<T, N>, input: &LawInput<T, N>) {
        OuterLaw::engage(self, command, &input.outer());
    }

    #[inline]
    fn output(&self) -> &SVector<T, N> {
        OuterLaw::output(self)
    }
}

/// For the laws of Pérez-Ubeda et al. 2020 Table 1 the loop gain is `K_p`: retuning it scales
/// every force-error gain (`K_p`, `K_d`, `K_i`) by the same factor, as `K_f`
/// scales the whole PI of eq. 9, so the law's zeros stay where they were;
/// the velocity damping `K_v` and the feed-forward `K_ff` do not multiply
/// the force error and are kept. An axis with `K_p = 0` keeps its gains.
/// The change is bumpless, as through [`OuterLaw::set_gains`]; the ratios
/// `K_d / K_p` and `K_i / K_p` are those of the gains last set.
impl<T: Scalar, const N: usize> AdaptableGain<T, N> for OuterLaw<T, N> {
    #[inline]
    fn loop_gain(&self) -> SVector<T, N> {
        self.gains().kp
    }

    #[inline]
    fn set_loop_gain(&mut self, gain: &SVector<T, N>) {
        self.scale_loop_gain(gain);
    }

    #[inline]
    fn step_at_loop_gain(&mut self, gain: &SVector<T, N>, input: &LawInput<T, N>) -> SVector<T, N> {
        self.step_with_loop_gain(gain, &input.outer())
    }
}
