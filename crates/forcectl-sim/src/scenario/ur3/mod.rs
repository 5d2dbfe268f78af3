//! Pérez-Ubeda et al.'s experiments (Pérez-Ubeda et al. 2020, §6) on the simulated UR3:
//! the inner loops (§6.1, Fig. 6–8), the outer loops (§6.2, Fig. 9–10,
//! Tables 6–7) and the polishing task (§6.3, Fig. 11–12, Table 8). Each
//! experiment is a function returning the runs' [`TaskResult`]s and their
//! metrics; [`paper`] holds the paper's own numbers.
//!
//! # The set-up every experiment shares
//!
//! - **Robot**: the UR3 of `models/` (elastic joints of Table 5, link
//!   encoders, the fine step 50 µs), its motion loop every 8 ms with
//!   [`InnerLoopConfig::ur3`]'s gains. The position loops map by the
//!   Jacobian inverse — Pérez-Ubeda et al. 2020 §6.1.2 infers it from the drift of Fig. 6–7;
//!   the velocity loop maps by the transpose (§6.1.3) and integrates
//!   ([`Loop::Velocity`], the [`Speedl`] interface: Pérez-Ubeda et al. 2020 eq. 25).
//! - **Tool**: a 5 mm ball (the aluminium probe with a spherical tip of §5.1)
//!   or the same ball with the polishing pad in series ([`Pad::POLISHING`]),
//!   pointing down at x = −0.30 m, the stroke along +y at the height
//!   `z = 0.10 m` where the ball touches the nominal surface.
//! - **Sensor**: [`ForceSensorConfig::hex_eb165`] (500 Hz, 0.1 N noise),
//!   with a force resolution of 0.1 N ([`FORCE_RESOLUTION`]): in every row
//!   of Tables 6 and 8, Max − Min is a multiple of 0.1 N (3.7000, 3.7000,
//!   4.0000, 3.3000, 3.7000, 3.6000; 1.7000, 2.5998, 3.3000), so the
//!   paper's readings were quantised at 0.1 N, offset by a bias removed per
//!   run.
//! - **Task** ([`ContactTask`]): 2 mm above the surface at the start, the
//!   approach at [`approach_speed`], contact above 1 N, impact at half the
//!   proportional gain until `F_d` is reached, 1 s of tracking at rest, the
//!   stroke with a trapezoidal profile (0.1 m/s²), 0.5 s at its end, then
//!   a 5 mm depart at 10 mm/s. The guard stops the robot above
//!   [`FORCE_STOP`] (the emergency stop of §6.1.1).
//! - **Force** in the metrics: the conditioned normal force the controller
//!   used (`force_n`), one sample per robot period, over the stroke.

pub mod inner;
pub mod outer;
pub mod paper;
pub mod polishing;

use forcectl::{ConditionerConfig, ConfigError, GuardConfig, OuterLawConfig, OutputLimits, PhaseConfig, Selection};
use forcectl_model::{Arm, IkError, ModelError};
use nalgebra::{Point3, SVector, Unit, Vector3, Vector6};

use super::task::{ContactTask, Interface, Line, Speedl, TaskConfig, TaskFrame, TaskResult};
use crate::env::geometry::{Material, Pad, SurfaceContact, SurfaceContactConfig, Workpiece};
use crate::plant::{ElasticArm, ElasticArmConfig};
use crate::robot::{InnerLoop, InnerLoopConfig, Mapping, Mode, Workcell, ur3};
use crate::sensor::{ForceSensor, ForceSensorConfig};

/// The UR3's period, s.
pub const PERIOD: f64 = 0.008;
/// The plant's fine step, ns.
pub const STEP_NS: u64 = 50_000;
/// Radius of the ball probe, m.
pub const RADIUS: f64 = 0.005;
/// Height of the start pose above the nominal surface, m.
pub const START_HEIGHT: f64 = 0.002;
/// The force resolution of the sensor model, N (see the module docs).
pub const FORCE_RESOLUTION: f64 = 0.1;
/// The guard's force stop, N (ASSUMED: eight times the 5 N reference, a
/// fifth of the HEX-EB165's range).
pub const FORCE_STOP: f64 = 40.0;
/// The pick band of Tables 6 and 8, N.
pub const PICK_BAND: f64 = 1.0;

/// What can stop an experiment from running.
#[derive(Debug, thiserror::Error)]
pub enum Ur3Error {
    /// The UR3 model built in from `models/` was refused (only possible
    /// after an edit of those files).
    #[error("the UR3 model: {0}")]
    Model(#[from] ModelError),
    /// A pose of the stroke is out of the UR3's reach.
    #[error("inverse kinematics of the stroke pose at y = {y} m: {error}")]
    Reach {
        /// The stroke coordinate.
        y: f64,
        /// The solver's error.
        error: IkError,
    },
    /// A block refused its configuration.
    #[error(transparent)]
    Config(#[from] ConfigError),
}

/// The robot's motion loop an experiment runs on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Loop {
    /// Absolute position, Jacobian inverse ([`Interface::Pose`]).
    Absolute,
    /// Incremental position, Jacobian inverse ([`Interface::Increment`]).
    Incremental,
    /// Velocity with the integral of eq. 25, Jacobian transpose: the twist
    /// integrated into the absolute transpose loop's target ([`Speedl`]).
    Velocity,
    /// The P velocity loop of eq. 55, Jacobian transpose
    /// ([`Interface::Twist`]), for comparison.
    VelocityP,
}

impl Loop {
    /// The three loops of §6.1.
    pub const SECTION_6_1: [Loop; 3] = [Loop::Absolute, Loop::Incremental, Loop::Velocity];

    /// A short name.
    pub const fn name(self) -> &'static str {
        match self {
            Loop::Absolute => "absolute position (J^-1)",
            Loop::Incremental => "incremental position (J^-1)",
            Loop::Velocity => "velocity (J^T, PI)",
            Loop::VelocityP => "velocity (J^T, P)",
        }
    }

    /// A file-name tag.
    pub const fn tag(self) -> &'static str {
        match self {
            Loop::Absolute => "absolute",
            Loop::Incremental => "incremental",
            Loop::Velocity => "velocity",
            Loop::VelocityP => "velocity_p",
        }
    }

    fn mode_mapping(self) -> (Mode, Mapping) {
        match self {
            Loop::Absolute => (Mode::AbsolutePosition, Mapping::JacobianInverse),
            Loop::Incremental => (Mode::IncrementalPosition, Mapping::JacobianInverse),
            Loop::Velocity => (Mode::AbsolutePosition, Mapping::JacobianTranspose),
            Loop::VelocityP => (Mode::Velocity, Mapping::JacobianTranspose),
        }
    }

    /// Whether the law's output is a velocity (m/s) rather than a position
    /// (m).
    pub const fn is_velocity(self) -> bool {
        matches!(self, Loop::Velocity | Loop::VelocityP)
    }
}

/// The workpiece under the tool: its material, the tool's pad, and where its
/// surface really is relative to the nominal one the path is programmed on.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Surface {
    /// The plate's material.
    pub material: Material,
    /// The pad on the tool, if any.
    pub pad: Option<Pad>,
    /// Height of the real surface above the nominal one at y = 0, m
    /// (negative: lower).
    pub height: f64,
    /// Its slope along +y, dz/dy (negative: falling along the stroke).
    pub slope: f64,
}

impl Surface {
    /// The nominal, level surface of `material`, no pad.
    pub const fn nominal(material: Material) -> Self {
        Self { material, pad: None, height: 0.0, slope: 0.0 }
    }

    /// The plane as the contact model takes it (the ball's surface touches it
    /// when the TCP is `RADIUS` above it).
    fn contact(&self) -> Result<SurfaceContact, ConfigError> {
        let normal = Unit::new_normalize(Vector3::new(0.0, -self.slope, 1.0));
        SurfaceContact::new(SurfaceContactConfig {
            workpiece: Workpiece::Plane {
                point: Point3::new(ur3::STROKE_X, 0.0, ur3::STROKE_Z - RADIUS + self.height),
                normal,
            },
            material: self.material,
            tool_radius: RADIUS,
            pad: self.pad,
            slip_speed: 1e-3,
        })
    }
}

/// A lateral stroke along +y at the nominal surface height.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Stroke {
    /// First y, m.
    pub from: f64,
    /// Last y, m.
    pub to: f64,
    /// Speed, m/s.
    pub speed: f64,
}

impl Stroke {
    /// Shortest stroke [`Stroke::new`] accepts, m: 0.1 mm.
    pub const MIN_LENGTH: f64 = 1e-4;

    /// A stroke from `from` to `to` (m, finite) at `speed` (m/s, finite and
    /// `> 0`), at least [`Stroke::MIN_LENGTH`] long. Errors name the field
    /// (`length` for `|to − from|`) and the value.
    pub fn new(from: f64, to: f64, speed: f64) -> Result<Self, ConfigError> {
        const CHECK: forcectl::validate::Check = forcectl::validate::Check::new("Stroke");
        let from = CHECK.finite("from", from)?;
        let to = CHECK.finite("to", to)?;
        let speed = CHECK.positive("speed", speed)?;
        CHECK.rule("length", (to - from).abs(), forcectl::Rule::AtLeast(Self::MIN_LENGTH))?;
        Ok(Self { from, to, speed })
    }

    /// The path.
    pub fn line(&self) -> Line {
        Line::new(ur3::stroke_pose(self.from, ur3::STROKE_Z), ur3::stroke_pose(self.to, ur3::STROKE_Z))
    }
}

/// The UR3 model, loaded once.
#[derive(Clone, Debug)]
pub struct Ur3 {
    /// Chain and parameters.
    pub arm: Arm<6>,
}

impl Ur3 {
    /// Loads `models/ur3.*`.
    pub fn load() -> Result<Self, Ur3Error> {
        Ok(Self { arm: ur3::load()? })
    }

    /// The joint position of the tool-down pose at `(STROKE_X, y, z)`.
    pub fn joints(&self, y: f64, z: f64) -> Result<SVector<f64, 6>, Ur3Error> {
        ur3::joints(&self.arm, &ur3::stroke_pose(y, z), &SVector::from(ur3::STROKE_SEED))
            .map_err(|error| Ur3Error::Reach { y, error })
    }

    /// The motion loop `l` with the arm's inertias at `q`.
    pub fn loop_config(&self, l: Loop, q: &SVector<f64, 6>) -> InnerLoopConfig<6> {
        let cfg = ElasticArmConfig::from_arm(&self.arm, q, STEP_NS);
        let (mode, mapping) = l.mode_mapping();
        InnerLoopConfig::ur3(mode, mapping, &self.arm.params.stiffness, &cfg.link_inertia, &cfg.motor_inertia)
    }

    /// The loop's compliance along z at `q`, `(K⁻¹)_zz` with `K` its active
    /// matrix (m/N for the position loops, (m/s)/N for the P velocity loop).
    pub fn compliance_z(&self, l: Loop, q: &SVector<f64, 6>) -> f64 {
        self.loop_config(l, q)
            .active_matrix(&self.arm.chain, q)
            .and_then(|k| k.try_inverse())
            .map_or(f64::NAN, |c| c[(2, 2)])
    }

    /// The cell for `l` on `surface`, the arm at rest [`START_HEIGHT`] above
    /// the nominal surface at `y`, the HEX-EB165 with noise seed `seed`.
    pub fn cell(
        &self,
        l: Loop,
        surface: &Surface,
        y: f64,
        seed: u64,
    ) -> Result<(Workcell<SurfaceContact, 6>, Interface), Ur3Error> {
        let q0 = self.joints(y, ur3::STROKE_Z + START_HEIGHT)?;
        let cfg = ElasticArmConfig::from_arm(&self.arm, &q0, STEP_NS);
        let icfg = self.loop_config(l, &q0);
        let mut arm = ElasticArm::new(cfg)?;
        arm.rest_at(&q0);
        let sensor = ForceSensor::new(sensor_config(seed))?;
        let cell = Workcell::new(arm, InnerLoop::new(icfg, self.arm.chain)?, surface.contact()?, Some(sensor))?;
        let interface = match l {
            Loop::Absolute => Interface::Pose,
            Loop::Incremental => Interface::Increment,
            Loop::Velocity => Interface::Speedl(Speedl::new(&icfg)?),
            Loop::VelocityP => Interface::Twist,
        };
        Ok((cell, interface))
    }
}

/// The HEX-EB165 model with [`FORCE_RESOLUTION`] on the force channels.
pub fn sensor_config(seed: u64) -> ForceSensorConfig {
    let c = ForceSensorConfig::hex_eb165(seed);
    ForceSensorConfig {
        resolution: Vector6::new(FORCE_RESOLUTION, FORCE_RESOLUTION, FORCE_RESOLUTION, 0.002, 0.002, 0.002),
        ..c
    }
}

/// FSEL of every Pérez-Ubeda et al. 2020 task: force along task z (base −z) read on channel
/// 3 with the sign reversed (the surface pushes the tool up), position on
/// the other five axes.
pub const FSEL: Selection<6, 6> = match Selection::new([0, 0, -3, 0, 0, 0]) {
    Ok(s) => s,
    Err(_) => panic!("FSEL 0 0 -3 0 0 0 is valid"),
};

/// `v` on the normal (task z), zero elsewhere.
pub fn on_normal(v: f64) -> Vector6<f64> {
    Vector6::new(0.0, 0.0, v, 0.0, 0.0, 0.0)
}

/// Output limits of the law: ±0.05 (m or m/s), rate 0.05 per s for the
/// position loops, 0.5 per s for the velocity loops.
pub fn limits(l: Loop) -> OutputLimits<f64, 6> {
    let rate = if l.is_velocity() { 0.5 } else { 0.05 };
    OutputLimits { max: Vector6::repeat(0.05), max_rate: Vector6::repeat(rate), period: PERIOD }
}

/// The approach speed for a law with proportional gain `kp` on a velocity
/// loop: the impact law's own command at the contact threshold, `½ K_p
/// (F_d − 1 N)`, so that engaging it hands over no offset (2 mm/s for the
/// paper's `K_pf` = 0.001 at 5 N); 2 mm/s for the position loops.
pub fn approach_speed(l: Loop, kp: f64, force_ref: f64) -> f64 {
    if l.is_velocity() { 0.5 * kp * (force_ref - forcectl::DEFAULT_CONTACT_THRESHOLD) } else { 2e-3 }
}

/// The task configuration of every Pérez-Ubeda et al. 2020 experiment for loop `l`, law
/// `law` and reference `force_ref` along `stroke` (see the module docs).
pub fn task_config(l: Loop, law: OuterLawConfig<f64, 6>, force_ref: f64, stroke: &Stroke) -> TaskConfig {
    let approach = approach_speed(l, law.gains.kp[2], force_ref);
    let mut phases = PhaseConfig::new(PERIOD, approach, 0.005);
    phases.depart_speed = 0.01;
    let range = Vector6::new(200.0, 200.0, 200.0, 10.0, 10.0, 10.0);
    // The normal command may change per period by max_speed T: 0.4 mm of a
    // position or increment, 4 mm/s of a twist.
    let max_speed = if l.is_velocity() { 0.5 } else { 0.05 };
    let duration = (stroke.to - stroke.from).abs() / stroke.speed;
    TaskConfig {
        frame: TaskFrame::pressing_down(),
        selection: FSEL,
        normal: 2,
        force_ref: on_normal(force_ref),
        law,
        conditioner: ConditionerConfig {
            range,
            saturation: range,
            deadband: Vector6::zeros(),
            bias: Vector6::zeros(),
            stuck_samples: 0,
        },
        guard: GuardConfig {
            max_speed: Vector6::repeat(max_speed),
            max_deviation: Vector6::new(0.005, 0.005, 0.005, 0.05, 0.05, 0.05),
            max_force: Vector6::repeat(FORCE_STOP),
            period: PERIOD,
        },
        phases,
        speed: stroke.speed,
        acceleration: 0.1,
        // Twists servo their plan; the speedl target integrates the plan's
        // twist exactly and needs no servo (a second integrator on top of
        // the transpose loop's slow, lightly damped mode rings).
        servo_gain: if l == Loop::VelocityP { 5.0 } else { 0.0 },
        dwell_before: 1.0,
        dwell_after: 0.5,
        timeout: 30.0 + 2.0 * duration,
        record_stiffness: true,
    }
}

/// One run: loop `l`, law `law`, reference `force_ref`, along `stroke` on
/// `surface`, sensor seed `seed`.
pub fn run(
    ur3: &Ur3,
    l: Loop,
    law: OuterLawConfig<f64, 6>,
    force_ref: f64,
    surface: &Surface,
    stroke: &Stroke,
    seed: u64,
) -> Result<TaskResult, Ur3Error> {
    let (mut cell, interface) = ur3.cell(l, surface, stroke.from, seed)?;
    let cfg = task_config(l, law, force_ref, stroke);
    let task = ContactTask::new(cfg, stroke.line(), interface, &cell)?;
    Ok(task.run(&mut cell))
}
