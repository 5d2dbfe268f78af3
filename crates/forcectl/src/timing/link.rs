//! The main → axis exchange composed: delay line, then interpolator.

use nalgebra::SVector;

use super::{DelayLine, DelayLineConfig, Interpolator, InterpolatorConfig, KnotVelocity, SetPoint, TimingConfig};
use crate::Scalar;
use crate::error::ConfigError;

/// Configuration of an [`AxisLink`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct AxisLinkConfig {
    /// Periods and exchange delay (Nemec & Zlajpah 1994 §3 by default).
    pub timing: TimingConfig,
    /// Knot velocities of the axis interpolator (default
    /// [`KnotVelocity::Backward1`]).
    pub velocity: KnotVelocity,
}

/// The set-point path from the main CPU to the axis CPU of Nemec & Zlajpah 1994 §3: at each
/// main tick the main side hands over a set-point
/// ([`main_tick`](Self::main_tick)); it spends
/// [`exchange_delay`](TimingConfig::exchange_delay) main ticks in a
/// [`DelayLine`] of capacity `CAP`, then becomes the next knot of the
/// [`Interpolator`], which the axis side evaluates at its own ticks
/// ([`axis_tick`](Self::axis_tick)). The axis set-point reaches a main
/// set-point [`loop_delay_ns`](TimingConfig::loop_delay_ns) after it was
/// handed over: 20 ms with the defaults.
///
/// ```
/// use forcectl::timing::{AxisLink, AxisLinkConfig, SetPoint};
/// use nalgebra::Vector1;
/// let mut link = AxisLink::<f64, 1, 4>::new(AxisLinkConfig::default()).unwrap();
/// let ms = 1_000_000u64;
/// // A ramp of 2 units/s from t = 0, handed over every 10 ms.
/// let mut reached = Vec::new();
/// for k in 0..10u64 {
///     link.main_tick(10 * ms * k, &SetPoint::at_rest(Vector1::new(0.02 * k as f64)));
///     reached.push(link.axis_tick(10 * ms * k + 6_400_000).position[0]);
/// }
/// // At 56.4 ms the axis is where the main CPU was 20 ms earlier.
/// assert!((reached[5] - 2.0 * 0.0364).abs() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct AxisLink<T: Scalar, const N: usize, const CAP: usize> {
    timing: TimingConfig,
    positions: DelayLine<T, N, CAP>,
    velocities: DelayLine<T, N, CAP>,
    interpolator: Interpolator<T, N>,
}

impl<T: Scalar, const N: usize, const CAP: usize> AxisLink<T, N, CAP> {
    /// Validates the timing against the capacity `CAP` and starts at rest at
    /// zero at time 0 (see [`reset`](Self::reset)).
    pub fn new(cfg: AxisLinkConfig) -> Result<Self, ConfigError> {
        cfg.timing.validate(CAP)?;
        let line = DelayLineConfig { delay: cfg.timing.exchange_delay, fill: SVector::zeros() };
        let interp = InterpolatorConfig { period_ns: cfg.timing.main_period_ns, velocity: cfg.velocity };
        Ok(Self {
            timing: cfg.timing,
            positions: DelayLine::new(line)?,
            velocities: DelayLine::new(line)?,
            interpolator: Interpolator::new(interp)?,
        })
    }

    /// Puts the whole path at rest at `position` from time `t_ns` on: the
    /// exchange holds `position` with zero velocity, the axis set-point is
    /// `position`.
    pub fn reset(&mut self, t_ns: u64, position: &SVector<T, N>) {
        self.interpolator.reset(t_ns, position);
        let q = self.interpolator.last_knot().position; // non-finite entries replaced
        self.positions.reset(&q);
        self.velocities.reset(&SVector::zeros());
    }

    /// The main side, once per main tick at time `t_ns`: hands over
    /// `setpoint` and starts the axis segment toward the set-point that
    /// leaves the exchange now.
    #[inline]
    pub fn main_tick(&mut self, t_ns: u64, setpoint: &SetPoint<T, N>) {
        let position = self.positions.push(&setpoint.position);
        let velocity = self.velocities.push(&setpoint.velocity);
        self.interpolator.push(t_ns, &SetPoint::new(position, velocity));
    }

    /// The axis side, at an axis tick (or any time) `t_ns`: the interpolated
    /// set-point. Always finite.
    #[inline]
    pub fn axis_tick(&self, t_ns: u64) -> SetPoint<T, N> {
        self.interpolator.evaluate(t_ns)
    }

    /// The axis side's starvation at `t_ns`: how far past the end of the
    /// current segment `t_ns` is, in ns, with no new set-point arrived since
    /// (see [`Interpolator::starved_ns`]); `None` while the axis
    /// interpolates. A set-point that is lost in the exchange, or that the
    /// main side hands over late (a main-loop overrun), shows at the first
    /// axis tick after the segment's end, less than one axis period after
    /// the set-point was due. While starved the axis holds the last
    /// set-point with zero velocity (the robot stops where the main side
    /// last asked it to be); the next hand-over starts a segment from there
    /// and the axis moves on. The main side decides whether a starvation of
    /// a given length is a stop.
    ///
    /// ```
    /// use forcectl::timing::{AxisLink, AxisLinkConfig, SetPoint};
    /// use nalgebra::Vector1;
    /// let mut link = AxisLink::<f64, 1, 4>::new(AxisLinkConfig::default()).unwrap();
    /// let ms = 1_000_000u64;
    /// link.main_tick(0, &SetPoint::at_rest(Vector1::new(0.0)));
    /// link.main_tick(10 * ms, &SetPoint::at_rest(Vector1::new(0.1)));
    /// // The set-point of 20 ms is lost: the axis tick at 20.8 ms is starved.
    /// assert_eq!(link.starved_ns(19_200_000), None);
    /// assert_eq!(link.starved_ns(20_800_000), Some(800_000));
    /// link.main_tick(30 * ms, &SetPoint::at_rest(Vector1::new(0.2)));
    /// assert_eq!(link.starved_ns(30_400_000), None);
    /// ```
    #[inline]
    pub const fn starved_ns(&self, t_ns: u64) -> Option<u64> {
        self.interpolator.starved_ns(t_ns)
    }

    /// The timing this link was built with.
    pub const fn timing(&self) -> &TimingConfig {
        &self.timing
    }

    /// The axis interpolator.
    pub const fn interpolator(&self) -> &Interpolator<T, N> {
        &self.interpolator
    }
}
