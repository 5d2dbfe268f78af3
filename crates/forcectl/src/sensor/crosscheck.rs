//! Agreement of the force sensor with an independent estimate of the same
//! force: the check that finds a drifting bias.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::sensor::SensorFault;
use crate::validate::Check;

const CHECK: Check = Check::new("CrossCheck");

/// Configuration of a [`CrossCheck`], per channel (N, N m).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CrossCheckConfig<T, const M: usize> {
    /// Largest accepted `|measured − estimate|`, `> 0`: the estimate's own
    /// error in the conditions it is used in, plus a margin. The force the
    /// controller applies can be off by this much before the check trips.
    pub tolerance: SVector<T, M>,
    /// Steps in a row a channel must disagree before it is a fault, `>= 1`
    /// (1: at once). More steps ride out a short transient in which the
    /// estimate is known to be poor, at the price of as many steps of delay.
    pub samples: u32,
}

/// Compares the conditioned sensor value with an independent estimate of
/// the same force, channel by channel, once per step:
///
/// ```text
/// |measured_i − estimate_i| > tolerance_i   for `samples` steps in a row   ->  SensorFault::Inconsistent { channel: i }
/// ```
///
/// A non-finite difference disagrees (an agreement that cannot be shown is
/// not one). With several channels the first in index order is reported.
///
/// **What it is for.** A slow drift of the sensor's bias is invisible in the
/// force signal: the force law regulates the *measured* force, so the robot
/// presses `−bias` more (or less) than asked while every reading looks
/// right, and no range, stuck or limit check can see it. An independent
/// estimate of the contact force can: on a joint with a velocity loop the
/// motor current that holds the load (Nemec & Zlajpah's joint: the velocity PI's
/// integrator, `F = K_i K_vi z / (n R)` at rest), on a Cartesian robot the
/// wrench from the joint torques (`τ = Jᵀ F`, Pérez-Ubeda et al.'s UR3 reports such an
/// estimate). Such estimates are poor during fast motion (inertia, friction):
/// choose the tolerance for the quasi-static contact in which the check is
/// used, and leave the check out of fast transients (the caller steps it
/// only then, or uses `samples`).
///
/// **What to do.** The fault means the force is not known to within the
/// tolerance: hold the command (the force stays where the drift left it,
/// within `tolerance` of the reference) and re-calibrate the bias out of
/// contact ([`BiasCalibration`](crate::sensor::BiasCalibration)) before
/// force control resumes.
///
/// ```
/// use forcectl::sensor::{CrossCheck, CrossCheckConfig, SensorFault};
/// use nalgebra::Vector1;
/// let v = Vector1::<f64>::new;
/// let mut check = CrossCheck::new(CrossCheckConfig { tolerance: v(10.0), samples: 2 }).unwrap();
/// assert_eq!(check.step(&v(60.0), &v(62.0)), None);
/// assert_eq!(check.step(&v(60.0), &v(71.0)), None); // one step beyond: not yet
/// assert_eq!(check.step(&v(60.0), &v(71.5)), Some(SensorFault::Inconsistent { channel: 0 }));
/// assert_eq!(check.step(&v(60.0), &v(f64::NAN)), Some(SensorFault::Inconsistent { channel: 0 }));
/// assert_eq!(check.step(&v(60.0), &v(65.0)), None);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct CrossCheck<T, const M: usize> {
    tolerance: SVector<T, M>,
    samples: u32,
    /// Steps in a row each channel has disagreed.
    run: [u32; M],
}

impl<T: Scalar, const M: usize> CrossCheck<T, M> {
    /// Validates the configuration (`tolerance > 0` and finite, `samples >= 1`).
    pub fn new(cfg: CrossCheckConfig<T, M>) -> Result<Self, ConfigError> {
        CHECK.each("tolerance", &cfg.tolerance, Rule::Positive)?;
        if cfg.samples == 0 {
            return Err(CHECK.error("samples", 0.0, Rule::AtLeast(1.0)));
        }
        Ok(Self { tolerance: cfg.tolerance, samples: cfg.samples, run: [0; M] })
    }

    /// One comparison of the measured value with the estimate.
    #[inline]
    pub fn step(&mut self, measured: &SVector<T, M>, estimate: &SVector<T, M>) -> Option<SensorFault> {
        let mut fault = None;
        for i in 0..M {
            let d = (measured[i] - estimate[i]).abs();
            let agrees = d.finite() && d <= self.tolerance[i];
            self.run[i] = if agrees { 0 } else { self.run[i].saturating_add(1) };
            if fault.is_none() && self.run[i] >= self.samples {
                fault = Some(SensorFault::Inconsistent { channel: i });
            }
        }
        fault
    }

    /// Forgets the disagreements counted so far.
    pub fn reset(&mut self) {
        self.run = [0; M];
    }

    /// Steps in a row each channel has disagreed.
    pub const fn disagreeing(&self) -> &[u32; M] {
        &self.run
    }
}
