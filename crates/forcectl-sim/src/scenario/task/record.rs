//! What a contact task records: the trace columns, the events, the outcome
//! and the metrics of its windows.

use forcectl::{GuardFault, Phase, PhaseEvent, SensorFault};
use nalgebra::Matrix6;

use super::frame::TaskFrame;
use crate::env::geometry::Environment;
use crate::metrics::{ForceMetrics, ImpactMetrics, force_metrics, impact_metrics};
use crate::plant::ArmPlant;
use crate::robot::{Command, Workcell};
use crate::trace::Trace;

/// The trace columns of a [`ContactTask`](super::ContactTask), one row per robot period at the
/// period's start:
///
/// - `time_s`; `phase` (0 idle, 1 approach, 2 impact, 3 tracking, 4 lost,
///   5 depart, 6 done; [`phase_code`]);
/// - `force_ref_n`, `force_n` (conditioned, on the normal, pressing
///   positive), `true_force_n` (the same from the true contact wrench);
/// - `fx_n`, `fy_n`, `fz_n`: the measured force on the tool, base frame;
/// - `x_m`, `y_m`, `z_m`: the TCP (link encoders), base frame;
///   `rot_x_rad`, `rot_y_rad`, `rot_z_rad`: its orientation relative to the
///   plan's, as a rotation vector in the base frame;
/// - `path_s_m`: the path parameter;
/// - `command_n`: the normal's command sent (interface units: m offset, m
///   increment or m/s);
/// - `u_n`: the law's output on the normal; `gain_scale`;
/// - `kz_n_per_m`: Pérez-Ubeda et al. 2020 eq. 12's Cartesian stiffness `J⁻ᵀ K_q J⁻¹` along
///   the normal at the link positions; `active_k_n`: `1 / (n C n)` with `C`
///   the inverse of the loop's active matrix
///   ([`InnerLoopConfig::active_matrix`](crate::robot::InnerLoopConfig::active_matrix): N/m for position loops, N s/m for
///   the velocity loop); both NaN unless [`TaskConfig::record_stiffness`](super::TaskConfig::record_stiffness);
/// - `contact`: 1 while the true normal force is positive.
pub const TASK_COLUMNS: [&str; 21] = [
    "time_s",
    "phase",
    "force_ref_n",
    "force_n",
    "true_force_n",
    "fx_n",
    "fy_n",
    "fz_n",
    "x_m",
    "y_m",
    "z_m",
    "rot_x_rad",
    "rot_y_rad",
    "rot_z_rad",
    "path_s_m",
    "command_n",
    "u_n",
    "gain_scale",
    "kz_n_per_m",
    "active_k_n",
    "contact",
];

/// The trace code of a phase (see [`TASK_COLUMNS`]).
pub const fn phase_code(p: Phase) -> f64 {
    match p {
        Phase::Idle => 0.0,
        Phase::Approach => 1.0,
        Phase::Impact => 2.0,
        Phase::Tracking => 3.0,
        Phase::Lost => 4.0,
        Phase::Depart => 5.0,
        Phase::Done => 6.0,
    }
}

/// The stiffness columns of [`TASK_COLUMNS`] along task axis `n` of
/// `frame`: Pérez-Ubeda et al. 2020 eq. 12's Cartesian stiffness
/// `J⁻ᵀ K_q J⁻¹` at the link positions (`kz_n_per_m`) and the motion loop's
/// active stiffness (`active_k_n`); NaN where a matrix is singular, and
/// `kz_n_per_m` NaN for an arm without joint springs
/// ([`ArmPlant::joint_stiffness`]).
pub(super) fn normal_stiffness<E: Environment, A: ArmPlant<6>>(
    cell: &Workcell<E, 6, A>,
    frame: &TaskFrame,
    n: usize,
) -> (f64, f64) {
    let d = frame.axis(n);
    let q = cell.arm().link_position();
    let chain = cell.arm().chain();
    let block = if n < 3 { 0 } else { 3 };
    let along = |m: &Matrix6<f64>| d.dot(&(m.fixed_view::<3, 3>(block, block) * d));
    let kz = cell.arm().joint_stiffness().map_or(f64::NAN, |k| {
        let kq = Matrix6::from_diagonal(&k);
        forcectl_model::stiffness::cartesian_stiffness_at(chain, &q, &kq).map_or(f64::NAN, |k| along(&k))
    });
    let active = cell
        .inner()
        .config()
        .active_matrix(chain, &q)
        .and_then(|k| k.try_inverse())
        .map_or(f64::NAN, |c| 1.0 / along(&c));
    (kz, active)
}

/// Something that happened during a task.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum TaskEventKind {
    /// A phase change.
    Phase(PhaseEvent),
    /// The guard reported a fault (a deviation or a non-finite input; a
    /// force limit is a [`TaskEventKind::Stop`]), at its onset.
    Guard(GuardFault),
    /// The path started moving.
    PathStart,
    /// The path reached its end.
    PathEnd,
    /// The task stopped the robot.
    Stop(StopReason),
}

/// Why a task stopped the robot.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum StopReason {
    /// The guard's force stop (an emergency stop).
    ForceLimit(GuardFault),
    /// A faulted sensor sample.
    Sensor(SensorFault),
}

/// A [`TaskEventKind`] at a time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskEvent {
    /// Time, s (the period's start).
    pub time_s: f64,
    /// What.
    pub kind: TaskEventKind,
}

/// How a task ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Outcome {
    /// Still running.
    Running,
    /// The depart was completed ([`Phase::Done`]).
    Completed,
    /// The task stopped the robot.
    Stopped(StopReason),
    /// [`TaskConfig::timeout`](super::TaskConfig::timeout) passed.
    Timeout,
}

/// The state of a task after one period.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TaskStep {
    /// The phase after the period's decision.
    pub phase: Phase,
    /// The normal force the controller used, N.
    pub force: f64,
    /// The command sent.
    pub command: Command,
    /// How the task stands.
    pub outcome: Outcome,
}

/// The record of a task: trace, events, outcome, and the metrics of its
/// windows.
#[derive(Clone, Debug)]
pub struct TaskResult {
    /// One row of [`TASK_COLUMNS`] per period.
    pub trace: Trace,
    /// Phase changes, guard faults, path start and end, stops.
    pub events: Vec<TaskEvent>,
    /// How it ended.
    pub outcome: Outcome,
    /// The robot period, s.
    pub period: f64,
}

impl TaskResult {
    /// A column of the trace (empty for an unknown name).
    pub fn column(&self, name: &str) -> &[f64] {
        self.trace.column(name).unwrap_or(&[])
    }

    /// The time of the first event matching `pred`.
    pub fn first(&self, pred: impl Fn(&TaskEventKind) -> bool) -> Option<f64> {
        self.events.iter().find(|e| pred(&e.kind)).map(|e| e.time_s)
    }

    /// First contact: the first change into [`Phase::Impact`].
    pub fn contact_time(&self) -> Option<f64> {
        self.first(|k| matches!(k, TaskEventKind::Phase(e) if e.to == Phase::Impact))
    }

    /// When the path started and stopped moving (the stroke): `(start,
    /// end)`, the end the last period's time if the path never ended.
    pub fn stroke(&self) -> Option<(f64, f64)> {
        let start = self.first(|k| matches!(k, TaskEventKind::PathStart))?;
        let last = self.column("time_s").last().copied()?;
        let end = self.first(|k| matches!(k, TaskEventKind::PathEnd)).unwrap_or(last);
        Some((start, end))
    }

    /// Contact losses: changes into [`Phase::Lost`].
    pub fn contact_losses(&self) -> usize {
        self.events.iter().filter(|e| matches!(e.kind, TaskEventKind::Phase(p) if p.to == Phase::Lost)).count()
    }

    /// Whether the task ended in an emergency stop (the guard's force stop).
    pub fn emergency_stop(&self) -> Option<f64> {
        self.first(|k| matches!(k, TaskEventKind::Stop(StopReason::ForceLimit(_))))
    }

    /// The samples of `column` at times in `[from, to]`, with their times.
    pub fn window(&self, column: &str, from: f64, to: f64) -> (Vec<f64>, Vec<f64>) {
        let t = self.column("time_s");
        let y = self.column(column);
        t.iter().zip(y).filter(|(t, _)| **t >= from && **t <= to).map(|(t, y)| (*t, *y)).unzip()
    }

    /// The force-tracking metrics of the normal force (`force_n`, what the
    /// controller measured) over the stroke, pick band `±band` N.
    pub fn tracking_metrics(&self, band: f64) -> Option<ForceMetrics> {
        let (from, to) = self.stroke()?;
        let (t, f) = self.window("force_n", from, to);
        let fd = self.column("force_ref_n").last().copied()?;
        force_metrics(&t, &f, fd, band)
    }

    /// The impact metrics of the normal force from the first contact to the
    /// start of the stroke (or the end of the run), settling band `±band` N.
    pub fn impact_metrics(&self, band: f64) -> Option<ImpactMetrics> {
        let c = self.contact_time()?;
        let end = match self.stroke() {
            Some((s, _)) => s,
            None => self.column("time_s").last().copied()?,
        };
        let fd = self.column("force_ref_n").last().copied()?;
        impact_metrics(self.column("time_s"), self.column("force_n"), fd, c, end, band)
    }
}
