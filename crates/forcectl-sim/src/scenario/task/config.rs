//! The configuration of a contact task and its check against the work
//! cell's motion loop.

use forcectl::validate::Check;
use forcectl::{
    ConditionerConfig, ConfigError, ForceControllerConfig, GuardConfig, Interval, OuterLawConfig, PhaseConfig, Rule,
    Selection, TaskControllerConfig,
};
use nalgebra::Vector6;

use super::frame::TaskFrame;

pub(super) const CHECK: Check = Check::new("ContactTask");

/// Configuration of a [`ContactTask`](super::ContactTask). Periods (of the
/// law's limits, the guard and the phase machine) must be the motion loop's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskConfig {
    /// The task frame.
    pub frame: TaskFrame,
    /// FSEL on the task axes; channels are the measured wrench in the task
    /// frame `(F_x, F_y, F_z, T_x, T_y, T_z)`.
    pub selection: Selection<6, 6>,
    /// The task axis of the contact normal (0–5), a force axis.
    pub normal: usize,
    /// Force reference per task axis (N, N m; pressing positive), used on
    /// force axes.
    pub force_ref: Vector6<f64>,
    /// The outer law (Pérez-Ubeda et al. 2020 Table 1), at full gain; its limits bound `u`
    /// in the interface's units.
    pub law: OuterLawConfig<f64, 6>,
    /// Sensor conditioning of the six channels.
    pub conditioner: ConditionerConfig<f64, 6>,
    /// Task limits.
    pub guard: GuardConfig<f64, 6>,
    /// Phases of the normal: thresholds, impact gain scale, speeds, depart.
    pub phases: PhaseConfig<f64>,
    /// Path speed, m/s (> 0).
    pub speed: f64,
    /// Path acceleration and deceleration, m/s² (> 0).
    pub acceleration: f64,
    /// `k_s`, the gain with which twists and increments servo the plan on
    /// position axes, 1/s (≥ 0).
    pub servo_gain: f64,
    /// Time in tracking, after the reference is first reached, before the
    /// path starts moving, s (≥ 0).
    pub dwell_before: f64,
    /// Time at the end of the path before the depart, s (≥ 0).
    pub dwell_after: f64,
    /// The task stops after this time, s (> 0).
    pub timeout: f64,
    /// Record eq. 12's stiffness and the loop's active stiffness along the
    /// normal every period (two Jacobians and a 6×6 inverse each).
    pub record_stiffness: bool,
}

impl TaskConfig {
    /// Checks the task's own fields for a motion loop of period `period`
    /// (s): `normal` (below 6, and a force axis of the selection: `|fsel| ∈
    /// [1, 6]`), `law.limits.period`, `guard.period` and `phases.period`
    /// (the loop's), `force_ref` (finite), `speed`, `acceleration`,
    /// `servo_gain`, `dwell_before`, `dwell_after`, `timeout`. The core's
    /// blocks check their own when they are built.
    pub(super) fn check(&self, period: f64) -> Result<(), ConfigError> {
        CHECK.rule("normal", self.normal as f64, Rule::Below(6.0))?;
        let k = self.selection.fsel()[self.normal].unsigned_abs() as f64;
        CHECK.within("selection.fsel", k, Interval::closed(1.0, 6.0)).map_err(|e| e.at_axis(self.normal))?;
        let same = |field: &'static str, v: f64| {
            if (v - period).abs() > 1e-12 * period {
                Err(CHECK.error(field, v, Rule::Within(Interval::closed(period, period))))
            } else {
                Ok(())
            }
        };
        same("law.limits.period", self.law.limits.period)?;
        same("guard.period", self.guard.period)?;
        same("phases.period", self.phases.period)?;
        CHECK.each("force_ref", &self.force_ref, Rule::Finite)?;
        CHECK.positive("speed", self.speed)?;
        CHECK.positive("acceleration", self.acceleration)?;
        CHECK.non_negative("servo_gain", self.servo_gain)?;
        CHECK.non_negative("dwell_before", self.dwell_before)?;
        CHECK.non_negative("dwell_after", self.dwell_after)?;
        CHECK.positive("timeout", self.timeout)?;
        Ok(())
    }

    /// The configuration of the core's task tick: conditioning, selection,
    /// guard, the contact threshold of the phases on every axis, the normal
    /// pressing along its task axis.
    pub(super) fn tick(&self) -> TaskControllerConfig<f64, 6, 6> {
        let controller = ForceControllerConfig {
            conditioner: self.conditioner,
            selection: self.selection,
            guard: self.guard,
            contact_threshold: Vector6::repeat(self.phases.contact_threshold),
        };
        TaskControllerConfig { controller, phases: self.phases, normal: self.normal, normal_sign: 1.0 }
    }
}
