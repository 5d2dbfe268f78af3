//! [`LoopSeries`]: the command and the force of one axis of the force loop,
//! read from any forcectl log, for identifying the loop's plant.
//!
//! A force loop writes, at each tick, a `/force` message (the measured,
//! reference and conditioned force per axis) and a `/controller` message
//! (the law's output `u` per axis), both stamped with the tick's time. The
//! series joins the two channels on equal `log_time`:
//!
//! - the **command** is `/controller` `u[axis]` (a position correction for a
//!   position inner loop: rad for a joint, m for a Cartesian axis);
//! - the **force** is `/force` `conditioned[axis]`, what the law sees (offset
//!   and gravity compensated, routed to the task's axes), or `measured[axis]`
//!   when the log has no conditioned force for that axis;
//! - the **window**: from the first `excitation` phase event to the next
//!   `excitation end` phase event (or the end of the log) when the log has
//!   one, else every joined tick;
//! - the **axis**, unless given, is the one whose command varies most.
//!
//! A log without what is needed gets a [`SeriesError`] that names the
//! channel or field to record.

use crate::LogReader;
use crate::schema::{Axes, EventKind, Stamped};

/// Phase event that opens the excitation window.
pub const EXCITATION_PHASE: &str = "excitation";
/// Phase event that closes it.
pub const EXCITATION_END_PHASE: &str = "excitation end";

/// Which force of `/force` the series holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ForceField {
    /// `conditioned`: the force as the law sees it.
    Conditioned,
    /// `measured`: the sensor's reading.
    Measured,
}

impl ForceField {
    /// The field's name in the `/force` schema.
    pub const fn name(self) -> &'static str {
        match self {
            ForceField::Conditioned => "conditioned",
            ForceField::Measured => "measured",
        }
    }
}

/// The joined command and force of one axis (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct LoopSeries {
    /// Tick times, ns.
    pub time_ns: Vec<u64>,
    /// `/controller` `u[axis]`.
    pub command: Vec<f64>,
    /// `/force` `conditioned[axis]` or `measured[axis]`.
    pub force: Vec<f64>,
    /// `/force` `reference[axis]` (NaN where not logged).
    pub reference: Vec<f64>,
    /// `/controller` `k_se[axis]`, the stiffness estimator's value (NaN where
    /// not logged).
    pub k_se: Vec<f64>,
    /// `/joints` `q[0]` at the same ticks when the log has exactly one joint
    /// (a single-joint loop), for the contact stiffness; else empty.
    pub position: Vec<f64>,
    /// The sampling period: the median of the time steps, ns.
    pub period_ns: u64,
    /// The axis.
    pub axis: usize,
    /// Which force field.
    pub force_field: ForceField,
    /// Whether the window came from `excitation` events.
    pub from_events: bool,
}

/// What a log lacks for a [`LoopSeries`].
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SeriesError {
    /// A channel has no messages.
    #[error(
        "the log has no {topic} messages: record the force loop's {what} ({topic}) at every tick of the excitation"
    )]
    MissingChannel {
        /// The channel's topic.
        topic: &'static str,
        /// What it carries.
        what: &'static str,
    },
    /// `/force` and `/controller` share no tick times.
    #[error(
        "no tick has both a /force and a /controller message ({force} and {controller} messages): log both at each \
         tick with the same time stamp"
    )]
    NotJoined {
        /// `/force` messages.
        force: usize,
        /// `/controller` messages.
        controller: usize,
    },
    /// The axis is not in the messages.
    #[error(
        "axis {axis} is not logged: /controller u has {u_axes} axes and /force {field} has {f_axes}; choose an axis \
         below both, or log that axis"
    )]
    MissingAxis {
        /// The axis asked for.
        axis: usize,
        /// Axes of `u`.
        u_axes: usize,
        /// Axes of the force field.
        f_axes: usize,
        /// The force field.
        field: &'static str,
    },
    /// Fewer than two ticks in the window.
    #[error("the excitation window holds {0} ticks: record the excitation for several seconds (10 s is a good length)")]
    Empty(usize),
}

fn at(a: &Axes, i: usize) -> f64 {
    a.get(i).copied().unwrap_or(f64::NAN)
}

impl LogReader {
    /// The command and force of `axis` (or of the axis whose command varies
    /// most), joined on tick time, inside the excitation window (see the
    /// [series module](crate::series)).
    ///
    /// # Errors
    /// [`SeriesError`] when a channel, an axis or the ticks are missing.
    pub fn loop_series(&self, axis: Option<usize>) -> Result<LoopSeries, SeriesError> {
        let (force, ctrl) = (self.force(), self.controller());
        if force.is_empty() {
            return Err(SeriesError::MissingChannel { topic: "/force", what: "measured force" });
        }
        if ctrl.is_empty() {
            return Err(SeriesError::MissingChannel { topic: "/controller", what: "law output u" });
        }
        // Join on log time (both are in file order, times non-decreasing).
        let mut pairs: Vec<(usize, usize)> = Vec::new();
        let mut j = 0;
        for (i, f) in force.iter().enumerate() {
            while j < ctrl.len() && ctrl[j].log_time_ns < f.log_time_ns {
                j += 1;
            }
            if j < ctrl.len() && ctrl[j].log_time_ns == f.log_time_ns {
                pairs.push((i, j));
            }
        }
        if pairs.is_empty() {
            return Err(SeriesError::NotJoined { force: force.len(), controller: ctrl.len() });
        }
        let window = self.excitation_window();
        if let Some((a, b)) = window {
            pairs.retain(|&(i, _)| force[i].log_time_ns >= a && force[i].log_time_ns < b);
        }
        let axis = match axis {
            Some(a) => a,
            None => busiest_axis(ctrl, &pairs),
        };
        let u_axes = pairs.iter().map(|&(_, j)| ctrl[j].msg.u.len()).min().unwrap_or(0);
        let has = |field: fn(&crate::ForceSample) -> &Axes| {
            pairs.iter().all(|&(i, _)| field(&force[i].msg).get(axis).is_some_and(|v| v.is_finite()))
        };
        let force_field = if has(|m| &m.conditioned) { ForceField::Conditioned } else { ForceField::Measured };
        let get = |m: &crate::ForceSample| match force_field {
            ForceField::Conditioned => at(&m.conditioned, axis),
            ForceField::Measured => at(&m.measured, axis),
        };
        let f_axes = pairs
            .iter()
            .map(|&(i, _)| match force_field {
                ForceField::Conditioned => force[i].msg.conditioned.len(),
                ForceField::Measured => force[i].msg.measured.len(),
            })
            .min()
            .unwrap_or(0);
        if axis >= u_axes || axis >= f_axes {
            return Err(SeriesError::MissingAxis { axis, u_axes, f_axes, field: force_field.name() });
        }
        if pairs.len() < 2 {
            return Err(SeriesError::Empty(pairs.len()));
        }
        let time_ns: Vec<u64> = pairs.iter().map(|&(i, _)| force[i].log_time_ns).collect();
        let mut steps: Vec<u64> = time_ns.windows(2).map(|w| w[1] - w[0]).collect();
        steps.sort_unstable();
        let period_ns = steps[steps.len() / 2];
        let joints = self.joints();
        let single_joint = !joints.is_empty() && joints.iter().all(|s| s.msg.q.len() == 1);
        let position = if single_joint { joined_positions(joints, &time_ns) } else { Vec::new() };
        Ok(LoopSeries {
            command: pairs.iter().map(|&(_, j)| at(&ctrl[j].msg.u, axis)).collect(),
            force: pairs.iter().map(|&(i, _)| get(&force[i].msg)).collect(),
            reference: pairs.iter().map(|&(i, _)| at(&force[i].msg.reference, axis)).collect(),
            k_se: pairs.iter().map(|&(_, j)| at(&ctrl[j].msg.k_se, axis)).collect(),
            position,
            time_ns,
            period_ns,
            axis,
            force_field,
            from_events: window.is_some(),
        })
    }

    /// `[start, end)` of the first excitation window marked by phase events.
    pub fn excitation_window(&self) -> Option<(u64, u64)> {
        let phases = || self.events().iter().filter(|e| e.msg.kind == EventKind::Phase);
        let start = phases().find(|e| e.msg.text == EXCITATION_PHASE)?.log_time_ns;
        let end = phases()
            .find(|e| e.log_time_ns >= start && e.msg.text == EXCITATION_END_PHASE)
            .map_or(u64::MAX, |e| e.log_time_ns);
        Some((start, end))
    }
}

/// `q[0]` of `/joints` at each of `times` (NaN where no message has that time).
fn joined_positions(joints: &[Stamped<crate::JointSample>], times: &[u64]) -> Vec<f64> {
    let mut j = 0;
    times
        .iter()
        .map(|&t| {
            while j < joints.len() && joints[j].log_time_ns < t {
                j += 1;
            }
            if j < joints.len() && joints[j].log_time_ns == t { at(&joints[j].msg.q, 0) } else { f64::NAN }
        })
        .collect()
}

/// The axis of `u` with the largest variance over the joined ticks.
fn busiest_axis(ctrl: &[Stamped<crate::ControllerSample>], pairs: &[(usize, usize)]) -> usize {
    let axes = pairs.iter().map(|&(_, j)| ctrl[j].msg.u.len()).min().unwrap_or(0);
    let var = |a: usize| {
        let v: Vec<f64> = pairs.iter().map(|&(_, j)| at(&ctrl[j].msg.u, a)).filter(|v| v.is_finite()).collect();
        let n = v.len().max(1) as f64;
        let m = v.iter().sum::<f64>() / n;
        v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / n
    };
    (0..axes).max_by(|&a, &b| var(a).total_cmp(&var(b))).unwrap_or(0)
}
