//! Adaptation to the sensor and environment stiffness (Nemec & Zlajpah 1994 §2.3).
//!
//! The force loop's gain is multiplied by the unknown stiffness `K_se` of the
//! sensor and the environment (Nemec & Zlajpah 1994 eq. 4, `F = K_se (x - x_c)`): a stiffer
//! contact than expected makes the loop bounce into a limit cycle (Nemec & Zlajpah 1994
//! Fig. 5), a softer one makes it sluggish. Nemec & Zlajpah 1994 proposes a direct
//! model-reference adaptive gain: the reference model `F_m = Ĝ K_0 x`
//! (eq. 17) has the loop gain `K_0` chosen by root locus on the nominal plant
//! (stiffness included); the plant with the adaptive gain is
//! `F = Ĝ K_f K_se x` (eq. 18); perfect model following holds when
//!
//! ```text
//! K_f K_se = K_0.
//! ```
//!
//! The printed text stops at "The gain K_f for each subsystem is calculated
//! using RLS". The design here completes it by certainty equivalence, in two
//! blocks that the data pass through in turn:
//!
//! 1. [`StiffnessEstimator`]: differentiating eq. 4 with the contact point
//!    fixed gives `dF/dt = K_se dx/dt`, free of the unknown `x_c`. Force and
//!    position both pass through the state-variable filter `s/(b s + 1)`
//!    (eq. 16), which turns the noisy differentiation into a band-limited
//!    one; the same linear filter on both sides keeps the relation,
//!    `dF_f = K_se dx_f`. A scalar recursive least-squares estimator per axis
//!    with forgetting (constant, or variable after Fortescue, Kershenbaum &
//!    Ydstie 1981, Nemec & Zlajpah 1994 ref. \[3\]) fits `K_se`.
//! 2. [`AdaptiveGain`]: `K_f = K_0 / K̂_se` per axis, clamped, handed every
//!    main tick to the force law's gain (the incremental PI of Nemec & Zlajpah 1994 eq. 9).
//!
//! Adaptation starts when the sensor has been calibrated: Nemec & Zlajpah 1994 §3,
//! "Calibration activates also adaptation procedure" (RRL `CALIBRATE FS`).
//! The estimator starts disarmed; [`StiffnessEstimator::arm`] is the hook the
//! calibration calls once it has succeeded.

mod adaptive;
mod gain;
mod stiffness;

pub use adaptive::Adaptive;
pub use gain::{AdaptiveGain, AdaptiveGainConfig};
pub use stiffness::{Forgetting, StiffnessEstimator, StiffnessEstimatorConfig};

/// `x` limited to `[lo, hi]` (`lo <= hi`, both finite); a NaN `x` gives `lo`
/// (unlike [`crate::scalar::clamp`], which keeps it: here every clamped
/// value must be usable on the next update).
/// Written as `max(x, lo)`, then `min(·, hi)`, in the operand order of SSE's
/// `maxsd`/`minsd`: two instructions and no branch. `x == lo` gives `lo`,
/// the same value (every bound of this module is positive, so not even the
/// sign of a zero can differ).
#[inline(always)]
fn clamp<T: crate::Scalar>(x: T, lo: T, hi: T) -> T {
    let y = if x > lo { x } else { lo };
    if y > hi { hi } else { y }
}

#[cfg(test)]
mod tests {
    #[test]
    fn clamp_limits_to_the_interval_and_sends_nan_to_the_lower_bound() {
        let (lo, hi) = (0.5, 2.0);
        for (x, want) in [(1.0, 1.0), (0.5, 0.5), (2.0, 2.0), (0.1, 0.5), (-3.0, 0.5), (7.0, 2.0)] {
            assert_eq!(super::clamp(x, lo, hi), want, "{x}");
        }
        for x in [f64::NAN, f64::INFINITY, f64::NEG_INFINITY] {
            assert_eq!(super::clamp(x, lo, hi), if x == f64::INFINITY { hi } else { lo }, "{x}");
        }
        assert_eq!(super::clamp(f32::NAN, 1e-3_f32, 1.0), 1e-3);
    }
}
