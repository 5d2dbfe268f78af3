//! One FTRACK in progress: the core's task tick in the FTRACK's task frame,
//! the path along the free axes, and what the run reports of it.
//!
//! Per tick, in the task frame (the tool frame at the FTRACK's start):
//!
//! ```text
//! raw channels ─► TaskController ─► command (task coordinates) ─► tool pose ─► flange pose ─► robot
//!                  conditioning, FSEL routing, the phases of the normal (approach, impact,
//!                  tracking, lost, depart), Adaptive<IncrementalPi> at the phase's gain
//!                  scale, eq. 1 combination with the path, guard
//! tracking: the path on the position axes += c_i T
//! ```
//!
//! The law is Nemec & Zlajpah 1994's incremental PI (eq. 9) behind the
//! adaptive gain of §2.3 (`K_f = K_0/K̂_se` per axis, armed by CALIBRATE
//! FS); the impact runs it at the reduced gain of Pérez-Ubeda et al. 2020
//! §5.3 ([`forcectl::ScaledLaw`]: `K_f` times the impact scale). The
//! command is an absolute position in task coordinates, so the core's
//! default [`TaskHooks`](forcectl::TaskHooks), `()`, apply.

use std::f64::consts::PI;

use forcectl::adapt::Adaptive;
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, ConfigError, ControllerInput, ForceControllerConfig, GuardConfig,
    IncrementalPi, IncrementalPiConfig, OutputLimits, Phase, PhaseCommand, PhaseConfig, Selection,
    StiffnessEstimatorConfig, TaskController, TaskControllerConfig, TaskInput, TaskOutput,
};
use forcectl_log::{Axes, ControllerSample};
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};

use super::ast::{Axis, Until};
use super::check::{Goal, Track};
use super::report::{APPROACH_SETTLE, TrackReport, phase_index};
use super::robot::CellSpec;
use super::tuning::RunConfig;

/// The FTRACK law: eq. 9 behind the adaptive gain.
pub type TrackLaw = Adaptive<f64, IncrementalPi<f64, 6>, 6>;

/// The state of an FTRACK in progress.
#[derive(Clone, Copy, Debug)]
pub(super) struct Tracking<const M: usize> {
    pub(super) track: Track,
    /// Index of its [`TrackReport`].
    pub(super) report: usize,
    /// The task frame: the commanded tool pose at the FTRACK's start.
    pub(super) frame: Isometry3<f64>,
    task: TaskController<f64, TrackLaw, 6, M>,
    /// The path on the position axes, task coordinates.
    pub(super) path: SVector<f64, 6>,
    last_x: Option<SVector<f64, 6>>,
    pub(super) started_ns: u64,
    /// Travel along the normal while approaching, m.
    pub(super) travelled: f64,
    /// Between a re-contact (lost → impact) and tracking.
    recontact: bool,
    /// The UNTIL condition has been met.
    pub(super) ended: bool,
    /// Ticks since the last phase change.
    in_phase: u64,
}

/// What one FTRACK tick gives the interpreter.
#[derive(Clone, Copy, Debug)]
pub(super) struct TrackTick {
    /// The core's output.
    pub(super) out: TaskOutput<f64, 6>,
    /// The force references per axis (zero on speed axes).
    pub(super) force_ref: SVector<f64, 6>,
    /// The measured velocity in task coordinates, per axis.
    pub(super) velocity: SVector<f64, 6>,
}

/// `pose` in task coordinates of `frame`: translation, then rotation vector.
pub(super) fn task_coordinates(frame: &Isometry3<f64>, pose: &Isometry3<f64>) -> SVector<f64, 6> {
    let d = frame.inverse() * pose;
    let r = d.rotation.scaled_axis();
    SVector::<f64, 6>::new(d.translation.x, d.translation.y, d.translation.z, r.x, r.y, r.z)
}

/// The pose of task coordinates `x` in `frame`.
pub(super) fn task_pose(frame: &Isometry3<f64>, x: &SVector<f64, 6>) -> Isometry3<f64> {
    frame
        * Isometry3::from_parts(
            Translation3::new(x[0], x[1], x[2]),
            UnitQuaternion::from_scaled_axis(Vector3::new(x[3], x[4], x[5])),
        )
}

fn per_axis(translational: f64, rotational: f64) -> SVector<f64, 6> {
    SVector::from_fn(|i, _| if Axis::at(i).is_translational() { translational } else { rotational })
}

/// Eq. 9 behind the adaptive gain, per axis at the loop gain `K_0` over
/// the nominal stiffness: the normal's contact, the torque axes' lever
/// times force (position axes are never in contact).
fn track_law(track: &Track, force: [bool; 6], cfg: &RunConfig, period: f64) -> Result<TrackLaw, ConfigError> {
    let nominal = SVector::<f64, 6>::from_fn(|i, _| match (force[i], Axis::at(i).is_translational()) {
        (true, true) => cfg.normal_stiffness,
        (true, false) => cfg.torque_stiffness,
        (false, _) => 1.0,
    });
    let k0 = SVector::<f64, 6>::repeat(cfg.loop_gain);
    let gain = k0.component_div(&nominal);
    let limits = OutputLimits {
        max: per_axis(1.0, PI),
        max_rate: per_axis(track.limits.translational, track.limits.rotational),
        period,
    };
    let pi = IncrementalPi::new(IncrementalPiConfig { gain, xi: SVector::repeat(cfg.xi), limits })?;
    let mut estimator = StiffnessEstimatorConfig::nominal(nominal, per_axis(1e-3, 1e-2));
    estimator.period = period;
    let adaptive = AdaptiveGainConfig {
        k0,
        gain_min: k0.component_div(&estimator.estimate_max),
        gain_max: k0.component_div(&estimator.estimate_min),
        initial_gain: gain,
    };
    Adaptive::new(pi, estimator, adaptive)
}

impl<const M: usize> Tracking<M> {
    /// Builds the FTRACK's task tick in the task frame `frame`, with the
    /// calibrated `bias` and adaptation `armed` after a CALIBRATE FS.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn start(
        track: &Track,
        report: usize,
        time_ns: u64,
        frame: Isometry3<f64>,
        cell: &CellSpec<M>,
        cfg: &RunConfig,
        period: f64,
        (bias, armed): (SVector<f64, M>, bool),
    ) -> Result<Self, ConfigError> {
        let selection = Selection::<6, M>::new(track.selection)?;
        let mut law = track_law(track, core::array::from_fn(|i| selection.is_force(i)), cfg, period)?;
        if armed {
            law.arm();
        }
        let controller = ForceControllerConfig {
            conditioner: ConditionerConfig {
                range: cell.sensor_range,
                saturation: cell.sensor_range,
                deadband: SVector::zeros(),
                bias,
                stuck_samples: 0,
            },
            selection,
            guard: GuardConfig {
                max_speed: per_axis(track.limits.translational, track.limits.rotational),
                max_deviation: per_axis(0.005, 0.05),
                max_force: per_axis(cell.max_force, cell.max_torque),
                period,
            },
            contact_threshold: per_axis(cfg.contact_threshold, 0.05),
        };
        let mut phases = PhaseConfig::new(period, cfg.approach_speed, 0.01);
        phases.impact_gain_scale = cfg.impact_gain_scale;
        phases.contact_threshold = cfg.contact_threshold;
        phases.loss_threshold = cfg.loss_threshold;
        phases.reach_band = cfg.reach_band;
        let normal = track.normal.index();
        let sign = track.normal_force().signum();
        let task_cfg = TaskControllerConfig { controller, phases, normal, normal_sign: sign };
        Ok(Self {
            track: *track,
            report,
            frame,
            task: TaskController::new(task_cfg, law)?,
            path: SVector::zeros(),
            last_x: None,
            started_ns: time_ns,
            travelled: 0.0,
            recontact: false,
            ended: false,
            in_phase: 0,
        })
    }

    /// The phase of the normal.
    pub(super) fn phase(&self) -> Phase {
        self.task.phase()
    }

    /// One tick at the measured task coordinates `x` on the raw sensor
    /// `channels`: the core's task tick, then the path along the free axes.
    pub(super) fn step(&mut self, channels: &SVector<f64, M>, x: SVector<f64, 6>, period: f64) -> TrackTick {
        let velocity = self.last_x.map_or(SVector::zeros(), |prev| (x - prev) / period);
        self.last_x = Some(x);
        let force_ref = SVector::<f64, 6>::from_fn(|i, _| match self.track.goals[i] {
            Goal::Force(f) => f,
            Goal::Speed(_) => 0.0,
        });
        let sample = ControllerInput {
            raw: *channels,
            gravity: SVector::zeros(),
            force_ref,
            path: self.path,
            position: x,
            velocity,
        };
        let command = (self.task.phase() == Phase::Idle).then_some(PhaseCommand::Approach);
        let out = self.task.step(&TaskInput { sample, sequence: None, command }, &mut ());
        let ph = out.phase;
        self.in_phase = if ph.event.is_some() { 0 } else { self.in_phase + 1 };
        if let Some(e) = ph.event {
            match e.to {
                Phase::Impact => self.recontact = e.from == Phase::Lost,
                Phase::Tracking => self.recontact = false,
                _ => {}
            }
        }
        if ph.gain_scale == 0.0 {
            self.travelled += (ph.velocity * period).abs();
        }
        if ph.path_may_advance && !self.ended {
            for i in 0..6 {
                if let Goal::Speed(v) = self.track.goals[i] {
                    self.path[i] += v * period;
                }
            }
        }
        TrackTick { out, force_ref, velocity }
    }

    /// Whether the UNTIL condition holds after `elapsed` s, with the
    /// robot's digital input `input`.
    pub(super) fn until(&self, elapsed: f64, period: f64, input: impl Fn(u8) -> bool) -> bool {
        match self.track.until {
            Until::Signal(k) => input(k),
            Until::Time(d) => elapsed >= d - 0.5 * period,
        }
    }

    /// Adds the tick to the FTRACK's report `r` at time `t`.
    pub(super) fn record(&self, r: &mut TrackReport, tick: &TrackTick, t: f64, period: f64) {
        let (out, n) = (&tick.out, self.task.normal());
        let phase = out.phase.phase;
        let normal = self.track.normal_force().signum() * out.force[n];
        let k = phase_index(phase);
        r.phase_seconds[k] += period;
        if r.phase_first[k].is_nan() {
            r.phase_first[k] = t;
        }
        if out.phase.event.is_some_and(|e| e.to == Phase::Lost) {
            r.contact_losses += 1;
        }
        for i in 0..6 {
            r.peak[i] = r.peak[i].max(out.force[i].abs());
        }
        if matches!(phase, Phase::Approach | Phase::Lost) && self.in_phase as f64 * period >= APPROACH_SETTLE {
            let sign = self.track.normal_force().signum();
            r.approach_speed_max = r.approach_speed_max.max(sign * tick.velocity[n]);
        }
        if self.recontact {
            r.recontact_peak = r.recontact_peak.max(normal);
        }
        if phase == Phase::Tracking {
            r.normal.push(normal);
            let selection = self.task.controller().selection();
            for i in 0..6 {
                if selection.is_force(i) {
                    r.tracking[i].push(out.force[i]);
                }
            }
        }
    }

    /// The controller's state for the log.
    pub(super) fn controller_sample(&self, tick: &TrackTick) -> ControllerSample {
        let law = self.task.controller().law();
        let est = law.estimator();
        let lambda = est.lambda().iter().copied().fold(f64::NAN, |a, b| if a.is_nan() { b } else { a.min(b) });
        ControllerSample {
            u: axes6(&tick.out.command),
            force_error: axes6(&(tick.force_ref - tick.out.force)),
            k_se: axes6(est.estimate()),
            k_se_cov: axes6(est.covariance()),
            k_f: axes6(law.law().gain()),
            lambda,
            estimator_updating: est.updating().iter().any(|&u| u),
            guard_fault: matches!(tick.out.fault, Some(forcectl::Fault::Guard(_))),
            sensor_fault: matches!(tick.out.fault, Some(forcectl::Fault::Sensor(_))),
        }
    }
}

/// A 6-vector as log axes.
pub(super) fn axes6(v: &SVector<f64, 6>) -> Axes {
    v.iter().copied().collect()
}
