//! The free motions of a program (APPRO, DEPART, HOME): straight lines of
//! the active TCP with quintic time scaling; and the tool transform of a
//! TCP statement.

use nalgebra::{Isometry3, Translation3, UnitQuaternion};

use super::ast::ToolPose;
use super::check::Speeds;

/// Quintic time scaling `s(τ) = τ³ (10 − 15 τ + 6 τ²)`: zero velocity and
/// acceleration at both ends, peak velocity 1.875 times the mean.
fn quintic(tau: f64) -> f64 {
    let t = tau.clamp(0.0, 1.0);
    t * t * t * (10.0 + t * (-15.0 + 6.0 * t))
}

/// Peak over mean velocity of [`quintic`].
const QUINTIC_PEAK: f64 = 1.875;

/// The transform `Trans(x, y, z) Rz(y) Ry(p) Rx(r)` of a TCP statement.
pub(super) fn tool_transform(p: &ToolPose) -> Isometry3<f64> {
    let [x, y, z] = p.translation;
    let [r, pi, ya] = p.rpy;
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, pi, ya))
}

/// A straight-line move of the TCP from `from` to `to`: the position
/// interpolated linearly, the orientation by slerp, both on the quintic
/// time scaling, over whole main ticks.
#[derive(Clone, Copy, Debug)]
pub(super) struct Motion {
    from: Isometry3<f64>,
    to: Isometry3<f64>,
    ticks: u64,
    k: u64,
}

impl Motion {
    /// The move at peak speeds `speed` (translational m/s, rotational
    /// rad/s) at the main period `period` (s): as many ticks as the slower
    /// of the two needs, at least one.
    pub(super) fn new(from: Isometry3<f64>, to: Isometry3<f64>, speed: Speeds, period: f64) -> Self {
        let d = (to.translation.vector - from.translation.vector).norm();
        let a = from.rotation.angle_to(&to.rotation);
        let mean = (d / speed.translational).max(a / speed.rotational);
        let ticks = ((QUINTIC_PEAK * mean / period).ceil() as u64).max(1);
        Self { from, to, ticks, k: 0 }
    }

    /// The next tick's set-point, and whether it is the last.
    pub(super) fn step(&mut self) -> (Isometry3<f64>, bool) {
        self.k += 1;
        let u = quintic(self.k as f64 / self.ticks as f64);
        let p = self.from.translation.vector.lerp(&self.to.translation.vector, u);
        let r = self.from.rotation.slerp(&self.to.rotation, u);
        (Isometry3::from_parts(Translation3::from(p), r), self.k >= self.ticks)
    }
}
