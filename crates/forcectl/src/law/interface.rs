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
    /// One step; returns the limited command `x_f` (seed 1 eq. 2).
    fn step(&mut self, input: &LawInput<T, N>) -> SVector<T, N>;
    /// Takes over bumplessly: the state is set so that the law continues
    /// from `command` (see the law's own `engage`/`reset`).
    fn engage(&mut self, command: &SVector<T, N>, input: &LawInput<T, N>);
    /// The last command.
    fn output(&self) -> &SVector<T, N>;
}

/// A law whose loop gain `K_f` an adaptive controller may retune every main
/// tick (seed 1 §2.3: `K_f = K_0 / K̂_se`). Retuning is bumpless.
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

/// For the laws of seed 2 Table 1 the loop gain is `K_p`: retuning it scales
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
