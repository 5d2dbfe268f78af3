//! The planned path of a contact task and its trapezoidal speed profile.

use nalgebra::{Isometry3, Translation3};

/// A planned path: poses of the TCP (base frame) along an arc parameter
/// `s ∈ [0, length]` in metres.
pub trait Path {
    /// Length of the path, m (≥ 0, finite).
    fn length(&self) -> f64;
    /// The planned pose at `s` (clamped to `[0, length]`).
    fn pose(&self, s: f64) -> Isometry3<f64>;
}

/// A straight stroke from `start` to `end`: the position along the segment,
/// the orientation interpolated by slerp; `s` is the distance travelled.
///
/// ```
/// use forcectl_sim::scenario::task::{Line, Path};
/// use nalgebra::Isometry3;
/// let l = Line::new(Isometry3::translation(0.0, 0.0, 0.1), Isometry3::translation(0.0, 0.2, 0.1));
/// assert!((l.length() - 0.2).abs() < 1e-15);
/// assert!((l.pose(0.05).translation.y - 0.05).abs() < 1e-15);
/// assert_eq!(l.pose(1.0).translation.y, 0.2);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Line {
    /// The first pose.
    pub start: Isometry3<f64>,
    /// The last pose.
    pub end: Isometry3<f64>,
}

impl Line {
    /// The stroke from `start` to `end`.
    pub fn new(start: Isometry3<f64>, end: Isometry3<f64>) -> Self {
        Self { start, end }
    }
}

impl Path for Line {
    fn length(&self) -> f64 {
        (self.end.translation.vector - self.start.translation.vector).norm()
    }

    fn pose(&self, s: f64) -> Isometry3<f64> {
        let l = self.length();
        let a = if l > 0.0 { (s / l).clamp(0.0, 1.0) } else { 0.0 };
        let p = self.start.translation.vector.lerp(&self.end.translation.vector, a);
        let r = self.start.rotation.slerp(&self.end.rotation, a);
        Isometry3::from_parts(Translation3::from(p), r)
    }
}

/// A trapezoidal speed profile along a path (Pérez-Ubeda et al. 2020 §5.2): accelerate at
/// `acceleration` up to `speed`, decelerate to stop at the path's end.
///
/// ```
/// use forcectl_sim::scenario::task::SpeedProfile;
/// let p = SpeedProfile { speed: 0.01, acceleration: 0.1 };
/// let (mut s, mut v, mut ended) = (0.0, 0.0, false);
/// let mut periods = 0;
/// while !ended {
///     (s, v, ended) = p.step(s, v, 0.02, 0.008);
///     periods += 1;
/// }
/// assert_eq!(s, 0.02);
/// // 2 s at 10 mm/s plus about 0.1 s lost to each ramp.
/// assert!((periods as f64 * 0.008 - 2.1).abs() < 0.05);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SpeedProfile {
    /// Cruise speed, m/s (> 0).
    pub speed: f64,
    /// Acceleration and deceleration, m/s² (> 0).
    pub acceleration: f64,
}

impl SpeedProfile {
    /// One period `dt` from the position `s` and speed `v` on a path of
    /// `length`: the new position and speed, and whether the end is reached
    /// (then `s = length`, `v = 0`). The speed never exceeds what still lets
    /// the profile stop at the end, `√(2 a (length − s))`.
    pub fn step(&self, s: f64, v: f64, length: f64, dt: f64) -> (f64, f64, bool) {
        let a = self.acceleration;
        let stop = (2.0 * a * (length - s).max(0.0)).sqrt();
        let target = self.speed.min(stop);
        let v = if target > v { (v + a * dt).min(target) } else { target };
        let s = (s + v * dt).min(length);
        if s >= length - 1e-12 || (v == 0.0 && stop == 0.0) { (length, 0.0, true) } else { (s, v, false) }
    }
}
