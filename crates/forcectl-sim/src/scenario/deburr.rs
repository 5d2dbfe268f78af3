//! Nemec & Zlajpah 1994 §4: deburring an irregular workpiece with the RIKO-like arm —
//! the work cell, its split controller and the numbers Fig. 9 is judged by.
//!
//! # The task (Nemec & Zlajpah 1994 §4, Fig. 8)
//!
//! "The task of the robot was to apply constant force 70 N in the orthogonal
//! direction of the free movement of the robot and to maintain zero torque at
//! the tool during movement at constant speed 10 mm/s along the X axis of the
//! workpiece", with a three-dimensional wrist-mounted force sensor:
//! `FSEL 0 1 0 0 2 3`, `FTRACK 10.0 70.0 0 0 0 0 UNTIL SIG 0`. Between
//! t = 5 s and 9 s of Fig. 9 the shape of the workpiece changes.
//!
//! # The cell
//!
//! - **Arm**: `models/riko106.*` as an [`ElasticArm`] (diagonal constant
//!   inertia at the working pose, Nemec & Zlajpah 1994 eq. 11; stiff gear springs; motor
//!   inertias through gears of 60–120). The chain's TCP is the flange, where
//!   the wrist sensor sits.
//! - **Tool** ([`ToolOnFlange`]): Fig. 8's `TCP 1 = 0 350 0 0 0 0`, a rigid
//!   tool 350 mm along the flange's y axis ending in a ball of radius
//!   [`TOOL_RADIUS`]; the tool presses along its own +y.
//! - **Split controller** ([`SplitArm`], Nemec & Zlajpah 1994 §3 and Fig. 7): the main CPU
//!   every 10 ms hands a flange pose to the robot's kinematic transformation
//!   (Nemec & Zlajpah 1994 eq. 3: inverse kinematics into joint set-points), which passes
//!   through the core's [`AxisLink`](forcectl::timing::AxisLink) (one main tick of exchange delay and the
//!   cubic interpolation: 20 ms of loop delay) to the axis CPU every 1.6 ms.
//!   The axis CPU's position loop is the simulator's Jacobian-inverse
//!   absolute-position loop on the motor encoders, fed the pose of the
//!   interpolated joint set-point; for the small errors of a tracking loop it
//!   is the joint PD `τ = K_p (q_d − θ) − K_d θ̇`. The gains give every joint
//!   the same closed-loop dynamics (Nemec & Zlajpah 1994 §2.2's assumption before eq. 15):
//!   [`RikoServo`].
//! - **Wrist sensor**: the simulator's [`ForceSensor`] at the flange
//!   (sampling, noise, resolution, cross-coupling, the tool's weight;
//!   [`wrist_sensor`]), read through three A/D channels ([`WRIST_WIRING`]).
//!   Its compliance is modelled as a spring in series with the contact
//!   ([`WRIST_COMPLIANCE`], a [`Pad`]): Nemec & Zlajpah's force loop is designed for a
//!   sensor plus environment of a few N/mm (§2.3: "actual environment
//!   stiffness was 4 N/mm"), not for a rigid sensor ("the proposed control
//!   scheme will not work with sensors with high stiffness", §5).
//! - **Workpiece** ([`EdgeProfile`]): the edge as a triangle mesh
//!   ([`Workpiece::Mesh`]), flat with a smooth bump where Fig. 9's shape
//!   changes, in aluminium with a low friction coefficient (a rotating burr
//!   slides more than it rubs).
//!
//!
//! The parts live where their concept does: the split controller in
//! [`robot::split`](crate::robot::split), the servo in
//! [`robot::riko`](crate::robot::riko), the tool and the edge in
//! [`env`](mod@crate::env), Fig. 9's numbers in
//! [`metrics::fig9`](crate::metrics::fig9), §2.2's multi-joint step in
//! [`multijoint`](super::multijoint).

use forcectl::timing::TimingConfig;
use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use forcectl_model::{Arm, IkConfig, IkError, ModelError};
use nalgebra::{Isometry3, Matrix6, SMatrix, SVector, Translation3, UnitQuaternion, Vector3, Vector6};

use crate::env::edge::EdgeProfile;
use crate::env::geometry::{Material, Pad, SurfaceContact, SurfaceContactConfig, Workpiece};
use crate::env::tool::ToolOnFlange;
use crate::plant::{ElasticArm, ElasticArmConfig};
use crate::robot::riko::RikoServo;
use crate::robot::split::SplitArm;
use crate::robot::{InnerLoop, Workcell};
use crate::sensor::{ForceSensor, ForceSensorConfig};

const CHECK: Check = Check::new("DeburrCell");

/// Nemec & Zlajpah 1994 §4: the force held normal to the edge, N.
pub const DEBURR_FORCE: f64 = 70.0;
/// Nemec & Zlajpah 1994 §4: the speed along the edge, m/s.
pub const DEBURR_SPEED: f64 = 0.010;
/// Nemec & Zlajpah 1994 Fig. 8: `FSEL 0 1 0 0 2 3`.
pub const DEBURR_FSEL: [i8; 6] = [0, 1, 0, 0, 2, 3];
/// Nemec & Zlajpah 1994 Fig. 8: `TCP 1 = 0 350 0 0 0 0`, the tool's length along the
/// flange's y axis, m.
pub const TOOL_LENGTH: f64 = 0.350;
/// Radius of the tool's ball end, m (ASSUMED).
pub const TOOL_RADIUS: f64 = 0.020;
/// Channels of Nemec & Zlajpah's three-dimensional wrist sensor.
pub const WRIST_CHANNELS: usize = 3;

/// The compliance of Nemec & Zlajpah's wrist sensor, in series with the contact:
/// 10 N/mm (ASSUMED; Nemec & Zlajpah 1994 §2.3 simulates 4 N/mm, and a sensor of this kind
/// deflects millimetres under its rated load: 7 mm at 70 N here). Damping
/// 20 N s/m, a few % of critical against the tool.
pub const WRIST_COMPLIANCE: Pad = Pad { stiffness: 1.0e4, damping: 20.0 };

/// The workpiece: aluminium's normal stiffness and damping, friction 0.1
/// (ASSUMED: a rotating burr on aluminium, cutting fluid).
pub const DEBURR_MATERIAL: Material =
    Material { stiffness: Material::ALUMINIUM.stiffness, damping: 200.0, friction: 0.1 };

/// The A/D wiring of the wrist sensor: channel 1 is the normal force the tool
/// applies to the workpiece (the sensor's `−F_y`), channels 2 and 3 the
/// sensor's torques `T_y` and `T_z` (about the tool's axis and about the
/// axis normal to the motion and the force). With this wiring Fig. 8's
/// `FSEL 0 1 0 0 2 3` needs no sign reversal: the force grows as the tool
/// presses along +y, each torque grows as the tool turns positively about
/// its axis (the moment of the contact force about the sensor turns with
/// the tool), which is the sign convention of the core's force laws.
pub const WRIST_WIRING: [[f64; 6]; WRIST_CHANNELS] =
    [[0.0, -1.0, 0.0, 0.0, 0.0, 0.0], [0.0, 0.0, 0.0, 0.0, 1.0, 0.0], [0.0, 0.0, 0.0, 0.0, 0.0, 1.0]];

/// The wiring as a matrix (channels × sensor components).
pub fn wrist_wiring() -> SMatrix<f64, WRIST_CHANNELS, 6> {
    SMatrix::from_fn(|r, c| WRIST_WIRING[r][c])
}

/// Nemec & Zlajpah's wrist sensor as the simulator models it (every number ASSUMED;
/// Nemec & Zlajpah 1994 §4 only says the signals chatter "mainly by poor resolution,
/// cross-coupling and noise of the sensor"): 1 kHz, noise 0.4 N and
/// 0.02 N m (1 σ), resolution 0.5 N and 0.05 N m, 3 % coupling of the lateral
/// forces into the normal force and 2 mm of lever of the normal force into
/// the yaw torque, range 300 N and 30 N m, a 1.5 kg tool with its centre of
/// mass half-way along it (CALIBRATE FS removes its weight at the
/// calibration pose).
pub fn wrist_sensor(seed: u64) -> ForceSensorConfig {
    let mut coupling = Matrix6::identity();
    coupling[(1, 0)] = 0.03;
    coupling[(1, 2)] = 0.03;
    coupling[(5, 1)] = 0.002;
    ForceSensorConfig {
        period_ns: 1_000_000,
        noise_std: Vector6::new(0.4, 0.4, 0.4, 0.02, 0.02, 0.02),
        resolution: Vector6::new(0.5, 0.5, 0.5, 0.05, 0.05, 0.05),
        bias: Vector6::new(1.5, -2.0, 0.8, 0.05, -0.08, 0.03),
        range: Vector6::new(300.0, 300.0, 300.0, 30.0, 30.0, 30.0),
        coupling,
        tool_mass: 1.5,
        tool_com: Vector3::new(0.0, TOOL_LENGTH / 2.0, 0.0),
        seed,
    }
}

/// `models/riko106.urdf` and `models/riko106.toml` (built into the
/// program), base to flange.
pub fn riko_arm() -> Result<Arm<6>, ModelError> {
    crate::robot::models::riko106()
}

// ---------------------------------------------------------------------------
// The deburring cell.

/// Configuration of the deburring cell (defaults: Nemec & Zlajpah 1994 §4 as described in
/// the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct DeburrConfig {
    /// The edge's profile along the edge, `s` from the start point
    /// (taught location 1) in the direction of motion (m).
    pub profile: EdgeProfile,
    /// The workpiece material.
    pub material: Material,
    /// The wrist sensor's compliance in series with the contact.
    pub compliance: Pad,
    /// The wrist sensor.
    pub sensor: ForceSensorConfig,
    /// The axis CPU's servo.
    pub servo: RikoServo,
    /// The split timing (Nemec & Zlajpah 1994 §3 by default).
    pub timing: TimingConfig,
    /// Fine plant step, ns (divides the axis period).
    pub plant_step_ns: u64,
    /// Where digital input 0 goes high: the distance along the edge from
    /// location 1 (m; an end-of-edge switch).
    pub signal_at: f64,
}

/// Fig. 9's shape change: with tracking starting at location 1, 10 mm/s
/// along the edge, a 4 mm bump from 50 mm to 90 mm (steepest slope 17°):
/// between t = 5 s and 9 s of tracking. The edge runs from 30 mm before
/// location 1 to 220 mm after it.
pub fn fig9_profile() -> EdgeProfile {
    EdgeProfile::bump(-0.03, 0.22, FIG9_SHAPE_CHANGE.0 * DEBURR_SPEED, FIG9_BUMP_LENGTH, FIG9_BUMP_HEIGHT)
}

/// Length of Fig. 9's bump along the edge, m.
pub const FIG9_BUMP_LENGTH: f64 = 0.04;
/// Height of Fig. 9's bump, m.
pub const FIG9_BUMP_HEIGHT: f64 = 0.004;

/// Seconds of tracking between which the shape changes (Fig. 9).
pub const FIG9_SHAPE_CHANGE: (f64, f64) = (5.0, 9.0);

impl Default for DeburrConfig {
    fn default() -> Self {
        Self {
            profile: fig9_profile(),
            material: DEBURR_MATERIAL,
            compliance: WRIST_COMPLIANCE,
            sensor: wrist_sensor(1),
            servo: RikoServo::default(),
            timing: TimingConfig::default(),
            plant_step_ns: 100_000,
            signal_at: 0.14,
        }
    }
}

/// The taught start point of the edge (location 1): the tool's ball resting
/// on the flat edge (touching, no force) at (0.60, 0.10, 0.30) m in the base
/// frame, the tool's y (pressing axis) pointing down, its x along the edge
/// (base +x), its z along base +y.
pub fn location_1() -> Isometry3<f64> {
    let r = nalgebra::Rotation3::from_basis_unchecked(&[Vector3::x(), -Vector3::z(), Vector3::y()]);
    Isometry3::from_parts(Translation3::new(0.60, 0.10, 0.30), UnitQuaternion::from_rotation_matrix(&r))
}

/// A joint position near location 1 for the inverse kinematics (elbow up,
/// wrist flipped so that the tool hangs down).
pub const LOCATION_1_SEED: [f64; 6] = [0.2, -0.3, 0.3, 0.0, -1.0, 0.0];

/// The home pose: 100 mm above location 1, the same orientation.
pub fn home() -> Isometry3<f64> {
    Isometry3::translation(0.0, 0.0, 0.10) * location_1()
}

/// Errors building a cell.
#[derive(Debug, thiserror::Error)]
pub enum CellError {
    /// A block refused its configuration.
    #[error("configuration refused: {0}")]
    Config(#[from] ConfigError),
    /// The robot model could not be loaded.
    #[error("{0}")]
    Model(#[from] ModelError),
    /// A pose of the cell is out of the arm's reach.
    #[error("the {what} pose is out of reach of the arm: {source}")]
    Reach {
        /// Which pose.
        what: &'static str,
        /// The inverse kinematics' error.
        source: IkError,
    },
}

/// The deburring cell (see the [module docs](self)).
#[derive(Debug)]
pub struct DeburrCell {
    /// The split-controlled arm with the wrist sensor's three channels.
    pub robot: SplitArm<ToolOnFlange<SurfaceContact>, WRIST_CHANNELS>,
    /// The tool in the flange frame (Fig. 8's TCP 1).
    pub tool: Isometry3<f64>,
    /// Location 1, a tool pose in the base frame.
    pub location: Isometry3<f64>,
    /// The home tool pose; the arm starts there at rest.
    pub home: Isometry3<f64>,
    /// The joint position at home.
    pub home_joints: SVector<f64, 6>,
    /// The joint position at location 1.
    pub location_joints: SVector<f64, 6>,
    /// Where input 0 goes high, m along the edge from location 1.
    pub signal_at: f64,
    /// The workpiece as built: its contact configuration.
    contact: SurfaceContactConfig,
}

impl DeburrCell {
    /// Builds the cell on `arm` (its chain's TCP is replaced by the flange).
    pub fn new(arm: &Arm<6>, cfg: &DeburrConfig) -> Result<Self, CellError> {
        CHECK.positive("signal_at", cfg.signal_at)?;
        let chain = arm.chain.with_tcp(Isometry3::identity()).map_err(|_| {
            CHECK.error("tool", f64::NAN, Rule::Finite) // an identity TCP is always valid
        })?;
        let tool = Isometry3::translation(0.0, TOOL_LENGTH, 0.0);
        let location = location_1();
        let home = home();
        let ik = IkConfig::default();
        let seed = SVector::from(LOCATION_1_SEED);
        let q_loc = chain
            .inverse_kinematics(&(location * tool.inverse()), &seed, &ik)
            .map_err(|source| CellError::Reach { what: "location 1", source })?;
        let home_joints = chain
            .inverse_kinematics(&(home * tool.inverse()), &q_loc, &ik)
            .map_err(|source| CellError::Reach { what: "home", source })?;
        // The edge frame: x along the motion (the tool's x at location 1),
        // z the outward normal (against the tool's y), origin under the
        // ball's centre at location 1.
        let normal = -(location.rotation * Vector3::y());
        let along = location.rotation * Vector3::x();
        let origin = location.translation.vector - normal * TOOL_RADIUS;
        let frame_rot = nalgebra::Rotation3::from_basis_unchecked(&[along, normal.cross(&along), normal]);
        let frame = Isometry3::from_parts(Translation3::from(origin), UnitQuaternion::from_rotation_matrix(&frame_rot));
        let contact_cfg = SurfaceContactConfig {
            workpiece: cfg.profile.workpiece(frame, 0.05),
            material: cfg.material,
            tool_radius: TOOL_RADIUS,
            pad: Some(cfg.compliance),
            slip_speed: 1e-3,
        };
        let contact = SurfaceContact::new(contact_cfg.clone())?;
        let mut arm_cfg = ElasticArmConfig::from_arm(arm, &q_loc, cfg.plant_step_ns);
        arm_cfg.chain = chain;
        let sim = ElasticArm::new(arm_cfg)?;
        let rigid = sim.config().link_inertia + sim.config().motor_inertia;
        let inner = InnerLoop::new(cfg.servo.config(&rigid, cfg.timing.axis_period_ns), chain)?;
        let sensor = ForceSensor::new(cfg.sensor)?;
        let cell = Workcell::new(sim, inner, ToolOnFlange::new(contact, tool), Some(sensor))?;
        let robot = SplitArm::new(cell, cfg.timing, wrist_wiring(), &home_joints)?;
        Ok(Self {
            robot,
            tool,
            location,
            home,
            home_joints,
            location_joints: q_loc,
            signal_at: cfg.signal_at,
            contact: contact_cfg,
        })
    }

    /// Moves the workpiece by `offset` (base frame, m) at once: a fixture
    /// that gives way or a part that is pushed up; the contact is evaluated
    /// anew at the arm's present state.
    pub fn move_workpiece(&mut self, offset: &Vector3<f64>) -> Result<(), ConfigError> {
        if let Workpiece::Mesh { pose, .. } = &mut self.contact.workpiece {
            pose.translation.vector += offset;
        }
        let moved = SurfaceContact::new(self.contact.clone())?;
        *self.robot.cell_mut().env_mut().inner_mut() = moved;
        self.robot.cell_mut().sense();
        Ok(())
    }

    /// Puts the arm at rest at location 1 (the tool touching the edge, no
    /// force) with the clock at 0.
    pub fn rest_at_location(&mut self) {
        let q = self.location_joints;
        self.robot.restart(&q);
    }

    /// The chain with its TCP at the tool's end.
    pub fn tool_chain(&self) -> forcectl_model::Chain<f64, 6> {
        let chain = *self.robot.cell().arm().chain();
        // The flange chain with the tool: a rigid transform is always a valid TCP.
        chain.with_tcp(self.tool).unwrap_or(chain)
    }

    /// The rigid joint inertias `M_i + B_i` of the servo design, kg m².
    pub fn rigid_inertia(&self) -> SVector<f64, 6> {
        let c = self.robot.cell().arm().config();
        c.link_inertia + c.motor_inertia
    }

    /// Distance travelled along the edge from location 1 by the tool's end
    /// (the true one), m.
    pub fn travelled(&self) -> f64 {
        let p = self.robot.cell().env().tool_pose().translation.vector - self.location.translation.vector;
        p.dot(&(self.location.rotation * Vector3::x()))
    }

    /// Digital input `n`: input 0 is the end-of-edge switch, high once the
    /// tool has travelled [`DeburrCell::signal_at`] along the edge.
    pub fn input(&self, n: u8) -> bool {
        n == 0 && self.travelled() >= self.signal_at
    }

    /// The true contact force on the tool at its end: its component along
    /// the tool's pressing axis (+y of the tool) and its magnitude, N.
    pub fn true_force(&self) -> (f64, f64) {
        let env = self.robot.cell().env();
        let w = env.wrench_at_tool();
        let f = Vector3::new(w[0], w[1], w[2]);
        (-f.dot(&(env.tool_pose().rotation * Vector3::y())), f.norm())
    }
}
