//! Limits every task has: speed on force axes, deviation on position axes, a force stop.
//!
//! Nemec & Zlajpah's RRL programs set a maximal speed before any compliant motion
//! (`MAXSP`, `SPEED`, Fig. 8); Pérez-Ubeda et al. 2020 (§6.1.1) reports hard impacts that
//! tripped the robot's emergency stop. [`Guard`] is the last block before the
//! command leaves the force controller and enforces three limits, per task
//! axis in the tool frame:
//!
//! - **speed** on force-controlled axes: the commanded displacement may change
//!   by at most `max_speed · T` per step (the force law can never command a
//!   faster approach than the task allows);
//! - **deviation** on position-controlled axes: the measured position may
//!   differ from the planned path by at most `max_deviation`;
//! - **force**: `|F|` above `max_force` on any axis stops the motion.

use core::fmt;

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::hybrid::Selection;
use crate::scalar::clamp_abs;
use crate::validate::Check;

const CHECK: Check = Check::new("Guard");

/// Configuration of a [`Guard`], per task axis. Units per axis: m (or rad)
/// for positions, m/s (or rad/s) for speeds, N (or N m) for forces.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GuardConfig<T, const N: usize> {
    /// Largest commanded speed on a force-controlled axis, `> 0`.
    pub max_speed: SVector<T, N>,
    /// Largest `|measured - path|` on a position-controlled axis, `> 0`.
    pub max_deviation: SVector<T, N>,
    /// Largest `|F|` on any axis before the motion stops, `> 0`.
    pub max_force: SVector<T, N>,
    /// Period `T` of `step`, s, `> 0`.
    pub period: T,
}

/// A limit the [`Guard`] found violated, naming the axis (0-based).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum GuardFault {
    /// `|measured - path|` exceeded `max_deviation` on a position axis.
    /// Reported on every step where it holds; not latched.
    Deviation {
        /// 0-based task axis.
        axis: usize,
    },
    /// `|F|` exceeded `max_force` (or `F` was not finite). Latched: the
    /// command is held until [`Guard::clear`].
    ForceLimit {
        /// 0-based task axis.
        axis: usize,
    },
    /// The command, path or measured position on this axis was not finite;
    /// the axis keeps its previous command. Not latched.
    NotFinite {
        /// 0-based task axis.
        axis: usize,
    },
}

impl GuardFault {
    /// The 0-based task axis.
    pub const fn axis(&self) -> usize {
        match *self {
            GuardFault::Deviation { axis } | GuardFault::ForceLimit { axis } | GuardFault::NotFinite { axis } => axis,
        }
    }
}

impl fmt::Display for GuardFault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            GuardFault::Deviation { axis } => write!(f, "axis {axis} deviates from its path beyond the bound"),
            GuardFault::ForceLimit { axis } => write!(f, "axis {axis} force limit exceeded: motion stopped"),
            GuardFault::NotFinite { axis } => write!(f, "axis {axis} input is not finite"),
        }
    }
}

impl core::error::Error for GuardFault {}

/// The output of [`Guard::step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Guarded<T, const N: usize> {
    /// The command to send, tool frame; always finite.
    pub command: SVector<T, N>,
    /// The limit violated on this step (a latched force stop is reported on
    /// every step until cleared).
    pub fault: Option<GuardFault>,
}

/// The task limits, applied to the hybrid command `y_d` of Nemec & Zlajpah 1994 eq. 1.
///
/// Per step, with `u` the previous guarded command:
///
/// ```text
/// if latched:                      y = u                      (held)
/// if any |F_i| > max_force_i:      y = u, latch ForceLimit{i}  (stop)
/// force axis i:                    y_i = u_i + clamp(y_d,i - u_i, ±max_speed_i T)
/// position axis i:                 y_i = y_d,i
///                                  |x_i - x_p,i| > max_deviation_i -> Deviation{i}
/// ```
///
/// **Latching.** A force stop holds the command at the last value sent
/// before the violation and is reported on every step until [`Guard::clear`];
/// if the force is still above the limit on the next step, it latches again.
/// After `clear` the force axes move off the held command at most at
/// `max_speed`; position axes follow `y_d` at once, so the caller should
/// re-plan the path from the held command before clearing.
///
/// **Deviation** is reported, not acted on (the guard cannot correct a
/// position axis that the robot does not follow): the task decides whether
/// to stop. A non-finite command entry holds that axis; a non-finite force
/// stops like a force above the limit. With several faults, the first one
/// found in the order force, not-finite, deviation, and by axis, is reported.
///
/// ```
/// use forcectl::{Guard, GuardConfig, GuardFault, Selection};
/// use nalgebra::Vector2;
/// let cfg = GuardConfig {
///     max_speed: Vector2::new(0.01, 0.01),      // m/s
///     max_deviation: Vector2::new(0.002, 0.002), // m
///     max_force: Vector2::new(100.0, 100.0),     // N
///     period: 0.01,                              // s
/// };
/// let mut guard = Guard::<f64, 2>::new(cfg).unwrap();
/// let sel = Selection::<2, 1>::new([0, 1]).unwrap(); // axis 1 force controlled
/// let zero = Vector2::zeros();
/// // The force law asks for 5 mm at once; 0.1 mm per step is allowed.
/// let out = guard.step(&sel, &Vector2::new(0.0, 0.005), &zero, &zero, &Vector2::new(0.0, 20.0));
/// assert_eq!(out.fault, None);
/// assert!((out.command[1] - 1e-4).abs() < 1e-15);
/// // 120 N: stop, command held, latched.
/// let out = guard.step(&sel, &Vector2::new(0.0, 0.005), &zero, &zero, &Vector2::new(0.0, 120.0));
/// assert_eq!(out.fault, Some(GuardFault::ForceLimit { axis: 1 }));
/// assert!((out.command[1] - 1e-4).abs() < 1e-15);
/// let out = guard.step(&sel, &Vector2::new(0.0, 0.005), &zero, &zero, &Vector2::new(0.0, 0.0));
/// assert_eq!(out.fault, Some(GuardFault::ForceLimit { axis: 1 }));
/// guard.clear();
/// let out = guard.step(&sel, &Vector2::new(0.0, 0.005), &zero, &zero, &Vector2::new(0.0, 0.0));
/// assert_eq!(out.fault, None);
/// assert!((out.command[1] - 2e-4).abs() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Guard<T, const N: usize> {
    /// `max_speed · T`, per axis.
    max_step: SVector<T, N>,
    max_deviation: SVector<T, N>,
    max_force: SVector<T, N>,
    last: SVector<T, N>,
    latched: Option<GuardFault>,
}

impl<T: Scalar, const N: usize> Guard<T, N> {
    /// Validates the limits; the held command starts at zero.
    pub fn new(cfg: GuardConfig<T, N>) -> Result<Self, ConfigError> {
        let period = CHECK.positive("period", cfg.period)?;
        CHECK.each("max_speed", &cfg.max_speed, Rule::Positive)?;
        CHECK.each("max_deviation", &cfg.max_deviation, Rule::Positive)?;
        CHECK.each("max_force", &cfg.max_force, Rule::Positive)?;
        let max_step = cfg.max_speed * period;
        // `max_speed · T` must neither overflow nor underflow to zero.
        for i in 0..N {
            if !(max_step[i].finite() && max_step[i] > T::zero()) {
                let top = T::max_value().map_or(f64::MAX, |m| m.to_f64()) / period.to_f64();
                let rule = if max_step[i] > T::zero() { Rule::AtMost(top) } else { Rule::Positive };
                return Err(CHECK.error("max_speed", cfg.max_speed[i].to_f64(), rule).at_axis(i));
            }
        }
        Ok(Self {
            max_step,
            max_deviation: cfg.max_deviation,
            max_force: cfg.max_force,
            last: SVector::zeros(),
            latched: None,
        })
    }

    /// Guards one command. `command` is `y_d` (Nemec & Zlajpah 1994 eq. 1), `path` the
    /// planned displacement `x_p`, `measured` the measured displacement (all
    /// tool frame, same origin), `force` the per-axis force to limit (e.g.
    /// [`Selection::forces`] of the conditioned sensor, or the full wrench
    /// in task axes).
    pub fn step<const M: usize>(
        &mut self,
        selection: &Selection<N, M>,
        command: &SVector<T, N>,
        path: &SVector<T, N>,
        measured: &SVector<T, N>,
        force: &SVector<T, N>,
    ) -> Guarded<T, N> {
        if self.latched.is_none() {
            // A non-finite force stops too: it cannot be shown to be within
            // the (finite) limit, and NaN compares false.
            let within = |i: usize| force[i].abs() <= self.max_force[i];
            self.latched = (0..N).find(|&i| !within(i)).map(|axis| GuardFault::ForceLimit { axis });
        }
        if self.latched.is_some() {
            return Guarded { command: self.last, fault: self.latched };
        }

        let mut fault = None;
        let mut deviation = None;
        for i in 0..N {
            let c = command[i];
            if !c.finite() {
                fault = fault.or(Some(GuardFault::NotFinite { axis: i }));
                continue;
            }
            if selection.is_force(i) {
                let d = c - self.last[i];
                let s = self.max_step[i];
                // `d` may overflow to ±inf (never NaN); the clamp still gives
                // a finite step.
                let y = self.last[i] + clamp_abs(d, s);
                if y.finite() {
                    self.last[i] = y;
                }
            } else {
                self.last[i] = c;
                let e = measured[i] - path[i];
                if !e.finite() {
                    fault = fault.or(Some(GuardFault::NotFinite { axis: i }));
                } else if e.abs() > self.max_deviation[i] {
                    deviation = deviation.or(Some(GuardFault::Deviation { axis: i }));
                }
            }
        }
        Guarded { command: self.last, fault: fault.or(deviation) }
    }

    /// Releases a latched force stop. The next step checks the force again.
    pub fn clear(&mut self) {
        self.latched = None;
    }

    /// The latched force stop, if any.
    pub fn latched(&self) -> Option<GuardFault> {
        self.latched
    }

    /// The last guarded command.
    pub fn command(&self) -> &SVector<T, N> {
        &self.last
    }

    /// Sets the held command (e.g. the robot's current displacement when a
    /// task starts); non-finite entries are ignored.
    pub fn reset(&mut self, command: &SVector<T, N>) {
        for i in 0..N {
            if command[i].finite() {
                self.last[i] = command[i];
            }
        }
    }
}
