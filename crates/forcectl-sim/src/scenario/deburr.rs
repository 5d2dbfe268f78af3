//! Seed 1 §4: deburring an irregular workpiece with the RIKO-like arm —
//! the work cell, its split controller and the numbers Fig. 9 is judged by.
//!
//! # The task (seed 1 §4, Fig. 8)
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
//!   inertia at the working pose, seed 1 eq. 11; stiff gear springs; motor
//!   inertias through gears of 60–120). The chain's TCP is the flange, where
//!   the wrist sensor sits.
//! - **Tool** ([`ToolOnFlange`]): Fig. 8's `TCP 1 = 0 350 0 0 0 0`, a rigid
//!   tool 350 mm along the flange's y axis ending in a ball of radius
//!   [`TOOL_RADIUS`]; the tool presses along its own +y.
//! - **Split controller** ([`SplitArm`], seed 1 §3 and Fig. 7): the main CPU
//!   every 10 ms hands a flange pose to the robot's kinematic transformation
//!   (seed 1 eq. 3: inverse kinematics into joint set-points), which passes
//!   through the core's [`AxisLink`] (one main tick of exchange delay and the
//!   cubic interpolation: 20 ms of loop delay) to the axis CPU every 1.6 ms.
//!   The axis CPU's position loop is the simulator's Jacobian-inverse
//!   absolute-position loop on the motor encoders, fed the pose of the
//!   interpolated joint set-point; for the small errors of a tracking loop it
//!   is the joint PD `τ = K_p (q_d − θ) − K_d θ̇`. The gains give every joint
//!   the same closed-loop dynamics (seed 1 §2.2's assumption before eq. 15):
//!   [`RikoServo`].
//! - **Wrist sensor**: the simulator's [`ForceSensor`] at the flange
//!   (sampling, noise, resolution, cross-coupling, the tool's weight;
//!   [`wrist_sensor`]), read through three A/D channels ([`WRIST_WIRING`]).
//!   Its compliance is modelled as a spring in series with the contact
//!   ([`WRIST_COMPLIANCE`], a [`Pad`]): seed 1's force loop is designed for a
//!   sensor plus environment of a few N/mm (§2.3: "actual environment
//!   stiffness was 4 N/mm"), not for a rigid sensor ("the proposed control
//!   scheme will not work with sensors with high stiffness", §5).
//! - **Workpiece** ([`EdgeProfile`]): the edge as a triangle mesh
//!   ([`Workpiece::Mesh`]), flat with a smooth bump where Fig. 9's shape
//!   changes, in aluminium with a low friction coefficient (a rotating burr
//!   slides more than it rubs).
//!
//! # Timing inside one main period
//!
//! The plant advances in axis periods. The main tick at `t_m` reads the
//! encoders and the sensor as the axis CPU last saw them, at the last axis
//! tick `t_a ≤ t_m` (what the axis CPU writes into the shared memory), so
//! its inputs are up to one axis period (1.6 ms) old; its set-point enters
//! the exchange at `t_m`. When the two coincide (every 40 ms) the main CPU
//! runs first, as in the [scheduler](crate::scheduler).

use forcectl::timing::{AxisLink, AxisLinkConfig, KnotVelocity, SetPoint, TimingConfig};
use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use forcectl_model::{Arm, IkConfig, IkError, ModelError};
use nalgebra::{Isometry3, Matrix6, Point3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3, Vector6};

use crate::env::geometry::{Environment, Material, Pad, SurfaceContact, SurfaceContactConfig, Workpiece};
use crate::plant::{ElasticArm, ElasticArmConfig};
use crate::robot::{Command, Encoder, InnerLoop, InnerLoopConfig, Mapping, Mode, Workcell};
use crate::sensor::{ForceSensor, ForceSensorConfig};

const CHECK: Check = Check::new("DeburrCell");

/// Seed 1 §4: the force held normal to the edge, N.
pub const DEBURR_FORCE: f64 = 70.0;
/// Seed 1 §4: the speed along the edge, m/s.
pub const DEBURR_SPEED: f64 = 0.010;
/// Seed 1 Fig. 8: `FSEL 0 1 0 0 2 3`.
pub const DEBURR_FSEL: [i8; 6] = [0, 1, 0, 0, 2, 3];
/// Seed 1 Fig. 8: `TCP 1 = 0 350 0 0 0 0`, the tool's length along the
/// flange's y axis, m.
pub const TOOL_LENGTH: f64 = 0.350;
/// Radius of the tool's ball end, m (ASSUMED).
pub const TOOL_RADIUS: f64 = 0.020;
/// Channels of seed 1's three-dimensional wrist sensor.
pub const WRIST_CHANNELS: usize = 3;
/// Capacity of the set-point exchange of [`SplitArm`] (main ticks).
pub const LINK_CAPACITY: usize = 4;

/// The compliance of seed 1's wrist sensor, in series with the contact:
/// 10 N/mm (ASSUMED; seed 1 §2.3 simulates 4 N/mm, and a sensor of this kind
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

/// Seed 1's wrist sensor as the simulator models it (every number ASSUMED;
/// seed 1 §4 only says the signals chatter "mainly by poor resolution,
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
// The tool.

/// A rigid tool on the flange: the environment `E` sees the tool's end
/// (`flange · tool`) and its twist, and the wrench it returns at the tool's
/// end is referred to the flange (moment `m + r × f`, `r` from flange to
/// tool end), where the arm's chain, its Jacobian and the wrist sensor are.
/// Build the [`Workcell`] on a chain whose TCP is the flange.
#[derive(Debug)]
pub struct ToolOnFlange<E> {
    env: E,
    tool: Isometry3<f64>,
    /// The wrench of the last call at the tool's end, base frame.
    at_tool: Vector6<f64>,
    /// The tool's end pose of the last call.
    tool_pose: Isometry3<f64>,
}

impl<E> ToolOnFlange<E> {
    /// `env` touched by a tool `tool` (the tool end in the flange frame).
    pub fn new(env: E, tool: Isometry3<f64>) -> Self {
        Self { env, tool, at_tool: Vector6::zeros(), tool_pose: tool }
    }

    /// The tool transform.
    pub fn tool(&self) -> &Isometry3<f64> {
        &self.tool
    }

    /// The environment.
    pub fn inner(&self) -> &E {
        &self.env
    }

    /// The environment, to change it.
    pub fn inner_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The wrench on the tool at its end (base frame) at the last evaluation.
    pub fn wrench_at_tool(&self) -> &Vector6<f64> {
        &self.at_tool
    }

    /// The tool end's pose at the last evaluation.
    pub fn tool_pose(&self) -> &Isometry3<f64> {
        &self.tool_pose
    }
}

impl<E: Environment> Environment for ToolOnFlange<E> {
    fn wrench(&mut self, flange: &Isometry3<f64>, twist: &Vector6<f64>) -> Vector6<f64> {
        let tcp = flange * self.tool;
        let r = tcp.translation.vector - flange.translation.vector;
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        let v = Vector3::new(twist[0], twist[1], twist[2]) + w.cross(&r);
        let at_tool = self.env.wrench(&tcp, &Vector6::new(v.x, v.y, v.z, w.x, w.y, w.z));
        self.at_tool = at_tool;
        self.tool_pose = tcp;
        let f = Vector3::new(at_tool[0], at_tool[1], at_tool[2]);
        let m = Vector3::new(at_tool[3], at_tool[4], at_tool[5]) + r.cross(&f);
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }
}

// ---------------------------------------------------------------------------
// The workpiece.

/// The edge's height profile: points `(s, h)` (m) along the edge, `s`
/// increasing (equal `s` twice makes a vertical step), the surface linear
/// between them, extruded across the edge. Heights are along the surface
/// normal of the flat edge.
#[derive(Clone, Debug, PartialEq)]
pub struct EdgeProfile {
    /// `(s, h)`, m.
    pub points: Vec<[f64; 2]>,
}

impl EdgeProfile {
    /// Flat from `s = from` to `s = to`.
    pub fn flat(from: f64, to: f64) -> Self {
        Self { points: vec![[from, 0.0], [to, 0.0]] }
    }

    /// Flat from `from` to `to` with a smooth bump of height `height`
    /// between `start` and `start + length`: `h = height/2 (1 − cos 2π u)`,
    /// `u = (s − start)/length`, sampled every millimetre (steepest slope
    /// `π height/length`).
    pub fn bump(from: f64, to: f64, start: f64, length: f64, height: f64) -> Self {
        let mut points = vec![[from, 0.0]];
        let n = (length / 1e-3).round().max(2.0) as usize;
        for k in 0..=n {
            let u = k as f64 / n as f64;
            points.push([start + u * length, 0.5 * height * (1.0 - (2.0 * std::f64::consts::PI * u).cos())]);
        }
        points.push([to, 0.0]);
        Self { points }
    }

    /// Flat from `from` to `to`, dropping by `depth` at `at` (a vertical step
    /// down: the surface falls away from under the tool).
    pub fn drop(from: f64, to: f64, at: f64, depth: f64) -> Self {
        Self { points: vec![[from, 0.0], [at, 0.0], [at, -depth], [to, -depth]] }
    }

    /// The height at `s` (the first segment that contains it; 0 outside).
    pub fn height(&self, s: f64) -> f64 {
        self.points
            .windows(2)
            .find(|w| s >= w[0][0] && s <= w[1][0] && w[1][0] > w[0][0])
            .map_or(0.0, |w| w[0][1] + (s - w[0][0]) / (w[1][0] - w[0][0]) * (w[1][1] - w[0][1]))
    }

    /// The top surface as a triangle strip of width `2 half_width` in the
    /// frame `frame` (x along the edge, z the outward normal of the flat
    /// edge, y across).
    pub fn workpiece(&self, frame: Isometry3<f64>, half_width: f64) -> Workpiece {
        let mut vertices = Vec::with_capacity(2 * self.points.len());
        for &[s, h] in &self.points {
            vertices.push(Point3::new(s, -half_width, h));
            vertices.push(Point3::new(s, half_width, h));
        }
        let mut triangles = Vec::new();
        for i in 0..self.points.len().saturating_sub(1) as u32 {
            let (a, b, c, d) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
            // Counter-clockwise seen from +z (outside).
            triangles.push([a, c, b]);
            triangles.push([b, c, d]);
        }
        Workpiece::Mesh { pose: frame, vertices, triangles }
    }
}

// ---------------------------------------------------------------------------
// The axis CPU's servo.

/// The RIKO axis CPU's position loop: every joint tuned to the same
/// closed-loop natural frequency `omega` and damping ratio `zeta` on its
/// rigid inertia `J_i = M_i + B_i` (link plus motor through the gear):
/// `K_p,i = ω² J_i`, `K_d,i = 2 ζ ω J_i` (ASSUMED; seed 1 gives the drive
/// of joint 3, not the servo gains of the arm, and assumes "all subsystems
/// are tuned using inner position and velocity controller to have equal
/// close loop dynamic properties", §2.2).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RikoServo {
    /// Closed-loop natural frequency, rad/s.
    pub omega: f64,
    /// Damping ratio.
    pub zeta: f64,
}

impl Default for RikoServo {
    /// 80 rad/s (12.7 Hz, well below the gear-spring modes of 100 Hz and
    /// more and the 312 Hz Nyquist rate of the 1.6 ms loop), ζ = 0.9.
    fn default() -> Self {
        Self { omega: 80.0, zeta: 0.9 }
    }
}

impl RikoServo {
    /// The loop at `period_ns` on an arm of rigid joint inertias `inertia`.
    pub fn config(&self, inertia: &SVector<f64, 6>, period_ns: u64) -> InnerLoopConfig<6> {
        InnerLoopConfig {
            mode: Mode::AbsolutePosition,
            mapping: Mapping::JacobianInverse,
            encoder: Encoder::Motor,
            period_ns,
            cartesian_gain: Vector6::zeros(),
            cartesian_damping: Vector6::zeros(),
            joint_gain: inertia * (self.omega * self.omega),
            joint_damping: inertia * (2.0 * self.zeta * self.omega),
        }
    }
}

impl RikoServo {
    /// The servo's stiffness along the unit direction `n` (base frame) at
    /// the tool point of `chain` (TCP set to the tool) at joint position
    /// `q`: `1 / (nᵀ J K_p⁻¹ Jᵀ n)`, N/m, with `K_p = ω² J_i` on the rigid
    /// joint inertias `inertia` (`J` the translational rows of the
    /// Jacobian).
    pub fn stiffness_along(
        &self,
        chain: &forcectl_model::Chain<f64, 6>,
        q: &SVector<f64, 6>,
        inertia: &SVector<f64, 6>,
        n: &Vector3<f64>,
    ) -> f64 {
        let jt = chain.jacobian(q).fixed_rows::<3>(0).into_owned();
        let kp_inv = SMatrix::<f64, 6, 6>::from_diagonal(&inertia.map(|j| 1.0 / (self.omega * self.omega * j)));
        let c = jt * kp_inv * jt.transpose();
        1.0 / (n.transpose() * c * n)[0]
    }

    /// The force loop's plant along one direction as seed 1 §2.2 reduces
    /// it to one joint (eq. 15): the servo from set-point to position,
    /// `G1/(1 + k_c G2) = ω² / (s² + 2ζω s + ω² (1 + ρ))` with `ρ = k_c/K_p`
    /// the contact's stiffness over the servo's (the contact pushes the
    /// servo back), a zero-order hold at the main period and the loop delay
    /// `z⁻ᵈ`, `d = exchange_delay + 1` (seed 1 §3: 20 ms), as
    /// [`joint_loop_tf`](crate::design::joint_loop_tf) builds it for seed 1's
    /// joint.
    pub fn loop_tf(&self, timing: &TimingConfig, rho: f64) -> crate::design::DiscreteTf {
        let (w, z) = (self.omega, self.zeta);
        let ss = crate::design::StateSpace {
            a: nalgebra::DMatrix::from_row_slice(2, 2, &[0.0, 1.0, -w * w * (1.0 + rho), -2.0 * z * w]),
            b: nalgebra::DMatrix::from_row_slice(2, 1, &[0.0, w * w]),
            c: nalgebra::DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
            d: nalgebra::DMatrix::zeros(1, 1),
        };
        let d = (timing.loop_delay_ns() / timing.main_period_ns) as usize;
        ss.zoh(timing.main_period_ns).to_tf(0, 0).delayed(d)
    }
}

/// The root-locus design of a force loop on [`RikoServo::loop_tf`] (seed 1
/// §2.1 applied along one direction, eq. 15).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ServoDesign {
    /// Contact over servo stiffness `ρ`.
    pub rho: f64,
    /// The stiffness designed for, N/m (or N/rad for a joint).
    pub stiffness: f64,
    /// The PI zero ξ.
    pub xi: f64,
    /// The gain `K_f` at damping ζ, m/N.
    pub gain: f64,
    /// The critical gain, m/N.
    pub critical_gain: f64,
}

impl ServoDesign {
    /// Designs the loop for `stiffness` with `ρ`, PI zero `xi`, damping
    /// `zeta`.
    pub fn new(
        servo: &RikoServo,
        timing: &TimingConfig,
        stiffness: f64,
        rho: f64,
        xi: f64,
        zeta: f64,
    ) -> Result<Self, crate::design::DesignError> {
        let lp = crate::design::ForceLoop::new(servo.loop_tf(timing, rho), stiffness, xi)?;
        let search = crate::design::GainSearch::default();
        Ok(Self {
            rho,
            stiffness,
            xi,
            gain: lp.gain_for_damping(zeta, &search)?,
            critical_gain: lp.critical_gain(&search)?,
        })
    }

    /// The loop gain `K_0 = K_f K_se` (dimensionless).
    pub fn loop_gain(&self) -> f64 {
        self.gain * self.stiffness
    }
}

// ---------------------------------------------------------------------------
// The split controller.

/// What the main CPU reads at a main tick.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Snapshot<const M: usize> {
    /// The main tick's time, ns.
    pub time_ns: u64,
    /// When the inputs were sampled (the last axis tick), ns.
    pub sampled_ns: u64,
    /// Encoder positions, rad (the side the servo feeds back).
    pub joints: SVector<f64, 6>,
    /// The flange pose of the encoder positions (forward kinematics).
    pub flange: Isometry3<f64>,
    /// The A/D channels of the force sensor.
    pub channels: SVector<f64, M>,
}

/// The robot side of seed 1's split controller around a [`Workcell`] (see
/// the [module docs](self)): [`SplitArm::snapshot`] advances the plant to
/// the next main tick and returns what the main CPU reads;
/// [`SplitArm::command`] takes the main tick's flange pose, turns it into
/// joint set-points (seed 1 eq. 3) and hands them to the axis CPU. Call the
/// two alternately.
#[derive(Debug)]
pub struct SplitArm<E, const M: usize> {
    cell: Workcell<E, 6>,
    link: AxisLink<f64, 6, LINK_CAPACITY>,
    timing: TimingConfig,
    wiring: SMatrix<f64, M, 6>,
    ik: IkConfig<f64>,
    setpoint: SVector<f64, 6>,
    next_main_ns: u64,
    next_axis_ns: u64,
    /// The axis set-point evaluated at the last axis tick before a main
    /// tick that falls inside its period (run after the main tick).
    pending: Option<SetPoint<f64, 6>>,
    /// Whether the plant is at the current main tick (snapshot taken).
    at_main: bool,
}

/// Iterations of the per-tick inverse kinematics (from the last set-point,
/// a few suffice); tolerances 1 nm and 1 nrad.
const IK_ITERATIONS: usize = 20;

impl<E: Environment, const M: usize> SplitArm<E, M> {
    /// Puts `cell`'s arm at rest at `q0` at time 0, the exchange at rest
    /// there. Errors: the timing (`TimingConfig`), or an axis period that is
    /// not the cell's loop period (field `axis_period_ns`).
    pub fn new(
        mut cell: Workcell<E, 6>,
        timing: TimingConfig,
        wiring: SMatrix<f64, M, 6>,
        q0: &SVector<f64, 6>,
    ) -> Result<Self, ConfigError> {
        if cell.inner().config().period_ns != timing.axis_period_ns {
            return Err(CHECK.error(
                "axis_period_ns",
                timing.axis_period_ns as f64,
                Rule::Within(forcectl::Interval::closed(
                    cell.inner().config().period_ns as f64,
                    cell.inner().config().period_ns as f64,
                )),
            ));
        }
        let mut link = AxisLink::new(AxisLinkConfig { timing, velocity: KnotVelocity::Backward1 })?;
        link.reset(0, q0);
        cell.arm_mut().rest_at(q0);
        cell.sense();
        let ik = IkConfig {
            position_tolerance: 1e-9,
            rotation_tolerance: 1e-9,
            max_iterations: IK_ITERATIONS,
            ..IkConfig::default()
        };
        Ok(Self {
            cell,
            link,
            timing,
            wiring,
            ik,
            setpoint: *q0,
            next_main_ns: 0,
            next_axis_ns: 0,
            pending: None,
            at_main: false,
        })
    }

    /// Puts the arm at rest at `q0` again with the clock at 0 (the
    /// exchange at rest there).
    pub fn restart(&mut self, q0: &SVector<f64, 6>) {
        self.cell.arm_mut().rest_at(q0);
        self.cell.sense();
        self.link.reset(0, q0);
        self.setpoint = *q0;
        (self.next_main_ns, self.next_axis_ns, self.pending, self.at_main) = (0, 0, None, false);
    }

    /// The work cell (the simulated truth: arm state, true wrench).
    pub fn cell(&self) -> &Workcell<E, 6> {
        &self.cell
    }

    /// The work cell, to change the environment.
    pub fn cell_mut(&mut self) -> &mut Workcell<E, 6> {
        &mut self.cell
    }

    /// The timing.
    pub fn timing(&self) -> &TimingConfig {
        &self.timing
    }

    /// The last joint set-point handed to the axis CPU, rad.
    pub fn setpoint(&self) -> &SVector<f64, 6> {
        &self.setpoint
    }

    /// The time of the next main tick (the current one after a snapshot), ns.
    pub fn main_time_ns(&self) -> u64 {
        self.next_main_ns
    }

    /// Advances the plant to the next main tick and returns the main CPU's
    /// inputs. Calling it again before [`SplitArm::command`] returns the same.
    pub fn snapshot(&mut self) -> Snapshot<M> {
        if !self.at_main {
            let (t_m, t_ax) = (self.next_main_ns, self.timing.axis_period_ns);
            loop {
                let t_a = self.next_axis_ns;
                if t_a >= t_m {
                    break; // a common instant: the main CPU first
                }
                let sp = self.link.axis_tick(t_a);
                if t_a + t_ax > t_m {
                    self.pending = Some(sp); // the main tick falls inside this axis period
                    break;
                }
                self.axis_period(&sp);
            }
            self.at_main = true;
        }
        let enc = crate::robot::Encoders::of(self.cell.arm(), self.cell.inner().config().encoder);
        let flange = self.cell.arm().chain().fk(&enc.position);
        Snapshot {
            time_ns: self.next_main_ns,
            sampled_ns: self.next_axis_ns,
            joints: enc.position,
            flange,
            channels: self.wiring * self.cell.reading(),
        }
    }

    /// The main tick's command: the flange pose, turned into joint
    /// set-points by the inverse kinematics from the last set-point and
    /// handed to the exchange; then the plant runs on. If the pose has no
    /// solution the last set-point is handed over again and the error
    /// returned.
    pub fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), IkError> {
        let solved = self.cell.arm().chain().inverse_kinematics(flange, &self.setpoint, &self.ik);
        if let Ok(q) = solved {
            self.setpoint = q;
        }
        self.hand_over();
        solved.map(|_| ())
    }

    /// The main tick hands over the last set-point again (no new command).
    pub fn hold(&mut self) {
        self.hand_over();
    }

    fn hand_over(&mut self) {
        if !self.at_main {
            self.snapshot();
        }
        self.link.main_tick(self.next_main_ns, &SetPoint::at_rest(self.setpoint));
        self.next_main_ns += self.timing.main_period_ns;
        self.at_main = false;
        if let Some(sp) = self.pending.take() {
            self.axis_period(&sp);
        }
    }

    fn axis_period(&mut self, sp: &SetPoint<f64, 6>) {
        let target = self.cell.arm().chain().fk(&sp.position);
        self.cell.period(&Command::Pose(target));
        self.next_axis_ns += self.timing.axis_period_ns;
    }
}

// ---------------------------------------------------------------------------
// The deburring cell.

/// Configuration of the deburring cell (defaults: seed 1 §4 as described in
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
    /// The split timing (seed 1 §3 by default).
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

// ---------------------------------------------------------------------------
// Fig. 9's numbers.

/// How a deburring run held its force and torques (see [`fig9_metrics`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig9Metrics {
    /// Largest `|F − F_d|` on the normal outside the shape change, N.
    pub band_outside: f64,
    /// Largest `|F − F_d|` during the shape change, N.
    pub peak_inside: f64,
    /// Time after the end of the shape change until `|F − F_d|` stays within
    /// the band for good, s (`None`: never).
    pub recovery: Option<f64>,
    /// Largest `|T|` of the two wrist torques outside the shape change, N m.
    pub torque_outside: f64,
    /// Largest `|T|` of the two wrist torques during the shape change, N m.
    pub torque_inside: f64,
    /// Standard deviation of the normal force on the flat stretch before the
    /// shape change, N (the chattering).
    pub chatter_std: f64,
    /// Mean normal force on that stretch, N.
    pub flat_mean: f64,
}

/// How [`fig9_metrics`] judges a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig9Spec {
    /// The force reference, N.
    pub f_d: f64,
    /// The shape change, s from the start of tracking.
    pub change: (f64, f64),
    /// Samples within this of the shape change count as inside it, s: the
    /// ball meets the change before its centre does, and the loops answer it
    /// after.
    pub margin: f64,
    /// The band the force recovers into, N.
    pub band: f64,
    /// Samples before this time (s from the start of tracking) are the
    /// tracking phase's own start and are not judged.
    pub settle: f64,
}

/// Fig. 9's numbers from a trace of the tracking phase: times `t` (s from
/// the start of tracking), the normal force `f` and the two wrist torques
/// `t1`, `t2` (as the controller measured them), judged by `spec`. Outside
/// the shape change means from `settle` on, before `change.0 − margin` or
/// from `change.1 + margin`; the flat stretch is from `settle` to
/// `change.0 − margin`.
pub fn fig9_metrics(t: &[f64], f: &[f64], t1: &[f64], t2: &[f64], spec: &Fig9Spec) -> Fig9Metrics {
    let Fig9Spec { f_d, change, margin, band, settle } = *spec;
    let (from, to) = (change.0 - margin, change.1 + margin);
    let mut out = Fig9Metrics {
        band_outside: 0.0,
        peak_inside: 0.0,
        recovery: None,
        torque_outside: 0.0,
        torque_inside: 0.0,
        chatter_std: 0.0,
        flat_mean: 0.0,
    };
    // Recovery: from the end of the change, the first time from which on
    // every sample is within the band.
    let after: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= change.1).collect();
    let last_out = after.iter().rev().find(|&&k| (f[k] - f_d).abs() > band);
    out.recovery = match (last_out, after.first()) {
        (None, Some(_)) => Some(0.0),
        (Some(&k), _) if k + 1 < t.len() => Some(t[k + 1] - change.1),
        _ => None,
    };
    let (mut sum, mut sum2, mut n) = (0.0, 0.0, 0.0);
    for k in 0..t.len() {
        let (x, e) = (t[k], (f[k] - f_d).abs());
        let torque = t1[k].abs().max(t2[k].abs());
        if x < settle {
            continue;
        }
        if x >= from && x < to {
            out.peak_inside = out.peak_inside.max(e);
            out.torque_inside = out.torque_inside.max(torque);
        } else {
            out.band_outside = out.band_outside.max(e);
            out.torque_outside = out.torque_outside.max(torque);
        }
        if x < from {
            sum += f[k];
            sum2 += f[k] * f[k];
            n += 1.0;
        }
    }
    if n > 0.0 {
        out.flat_mean = sum / n;
        out.chatter_std = (sum2 / n - out.flat_mean * out.flat_mean).max(0.0).sqrt();
    }
    out
}

// ---------------------------------------------------------------------------
// Seed 1 §2.2: the multi-joint loop against the single-joint design.

/// A force step along the tool's normal on the multi-joint arm against the
/// single-joint design of seed 1 §2.1–2.2 ([`multijoint_step`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiJointConfig {
    /// The force step, N (from 0: the tool rests on the edge, touching).
    pub force: f64,
    /// Time of the step, s.
    pub at_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// The PI zero ξ.
    pub xi: f64,
    /// The damping ratio the single joint is designed for.
    pub zeta: f64,
    /// The joint of the single-joint design (0-based; seed 1's is the third).
    pub joint: usize,
}

impl Default for MultiJointConfig {
    /// A 20 N step at 0.1 s (2 mm of the wrist's compliance: small motion,
    /// low speed), 1.5 s, ξ = 0.8, ζ = 0.5, joint 3.
    fn default() -> Self {
        Self { force: 20.0, at_s: 0.1, duration_s: 1.5, xi: 0.8, zeta: 0.5, joint: 2 }
    }
}

/// What [`multijoint_step`] found.
#[derive(Clone, Debug)]
pub struct MultiJointResult {
    /// Seed 1 eq. 13: the joint stiffness matrix `K_sq = Jᵀ K_sc J` at
    /// location 1, `K_sc` the contact's stiffness along the tool's normal,
    /// N m/rad.
    pub k_sq: nalgebra::Matrix6<f64>,
    /// The servo's position gains `K_p,i`, N m/rad.
    pub servo_kp: SVector<f64, 6>,
    /// The link inertias `M_i` at the working pose, kg m².
    pub link_inertia: SVector<f64, 6>,
    /// The motor inertias through the gears `B_i = n_i² J_m,i`, kg m².
    pub motor_inertia: SVector<f64, 6>,
    /// The contact stiffness along the normal `K_se`, N/m.
    pub k_se: f64,
    /// The single-joint design: joint `joint` with `K_sq,jj` as its
    /// contact stiffness (seed 1 eq. 4 and 13 mapped to the joint).
    pub single: ServoDesign,
    /// The loop gain of that design, `K_0 = K_f K_sq,jj`, used by the
    /// Cartesian loop as `K_f = K_0 / K_se` (seed 1 eq. 14–15).
    pub loop_gain: f64,
    /// The contact over the servo stiffness along the normal at the tool
    /// (the Cartesian counterpart of the joint's `ρ`).
    pub cartesian_rho: f64,
    /// The single-joint design's closed-loop step (the discrete model the
    /// root locus is drawn on), N: `time_s`, `force_n`.
    pub single_trace: crate::trace::Trace,
    /// The multi-joint arm's step, N: `time_s`, `force_n` (measured),
    /// `true_force_n`.
    pub multi_trace: crate::trace::Trace,
    /// Step metrics of the two.
    pub single_step: crate::metrics::StepMetrics,
    /// Step metrics of the multi-joint arm.
    pub multi_step: crate::metrics::StepMetrics,
    /// The single-joint design model with the arm's whole compliance along
    /// the normal, `ρ = Σ_i K_sq,ii / K_p,i` (the contact couples the joints:
    /// every joint yields under it), same gain: `time_s`, `force_n`.
    pub coupled_trace: crate::trace::Trace,
    /// Its step metrics.
    pub coupled_step: crate::metrics::StepMetrics,
}

impl MultiJointResult {
    /// `|K_ij| / √(K_ii K_jj)` for `i ≠ j` (1 for joints the contact couples
    /// fully), the largest.
    pub fn largest_coupling(&self) -> f64 {
        let k = &self.k_sq;
        let mut worst = 0.0f64;
        for i in 0..6 {
            for j in 0..6 {
                let d = (k[(i, i)] * k[(j, j)]).sqrt();
                if i != j && d > 1e-9 * k.norm() {
                    worst = worst.max(k[(i, j)].abs() / d);
                }
            }
        }
        worst
    }

    /// Per joint, the contact's joint stiffness against the servo's,
    /// `K_sq,ii / K_p,i` (the weight of eq. 13's last term).
    pub fn relative_to_servo(&self) -> SVector<f64, 6> {
        SVector::from_fn(|i, _| self.k_sq[(i, i)] / self.servo_kp[i])
    }
}

/// Errors of [`multijoint_step`].
#[derive(Debug, thiserror::Error)]
pub enum MultiJointError {
    /// The cell.
    #[error("{0}")]
    Cell(#[from] CellError),
    /// The design.
    #[error("{0}")]
    Design(#[from] crate::design::DesignError),
    /// A block refused its configuration.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// A commanded pose out of reach.
    #[error("{0}")]
    Reach(#[from] IkError),
}

/// Seed 1 §2.2 on the RIKO-like arm: the force loop designed for one joint
/// (the root locus of §2.1 on [`RikoServo::loop_tf`], the contact stiffness
/// mapped to the joint by eq. 13, `K_sq,jj`), then used for the whole arm
/// along the tool's normal with the same loop gain (eq. 14–15: `K_f K_se =
/// K_0`), a force step from touching, an ideal sensor. Returns eq. 13's
/// matrix at the working pose, both step responses and their metrics.
pub fn multijoint_step(arm: &Arm<6>, cfg: &MultiJointConfig) -> Result<MultiJointResult, MultiJointError> {
    use forcectl::{ConditionerConfig, ControllerInput, ForceController, ForceControllerConfig, GuardConfig};
    use forcectl::{IncrementalPi, IncrementalPiConfig, OutputLimits, Selection};
    use nalgebra::{Matrix6, Vector1};
    let deburr = DeburrConfig {
        profile: EdgeProfile::flat(-0.03, 0.22),
        sensor: ForceSensorConfig::ideal(1_000_000),
        ..DeburrConfig::default()
    };
    let mut cell = DeburrCell::new(arm, &deburr)?;
    cell.rest_at_location();
    let servo = deburr.servo;
    let timing = deburr.timing;
    let k_se = cell.robot.cell().env().inner().stiffness();
    let q = cell.location_joints;
    let chain = cell.tool_chain();
    let normal = cell.location.rotation * Vector3::y();
    let mut k_sc = Matrix6::zeros();
    k_sc.fixed_view_mut::<3, 3>(0, 0).copy_from(&(normal * normal.transpose() * k_se));
    let k_sq = forcectl_model::stiffness::joint_stiffness(&chain.jacobian(&q), &k_sc);
    let inertia = cell.rigid_inertia();
    let servo_kp = inertia * (servo.omega * servo.omega);
    let j = cfg.joint.min(5);
    let k_q = k_sq[(j, j)];
    let single = ServoDesign::new(&servo, &timing, k_q, k_q / servo_kp[j], cfg.xi, cfg.zeta)?;
    let loop_gain = single.loop_gain();
    let cartesian_rho = k_se / servo.stiffness_along(&chain, &q, &inertia, &normal);
    let period = timing.main_period_ns as f64 * 1e-9;
    let ticks = (cfg.duration_s / period).round() as usize;
    let f_d = |k: usize| if k as f64 * period >= cfg.at_s - 1e-9 { cfg.force } else { 0.0 };

    // The single-joint design model: plant, PI, contact spring, at 10 ms.
    let v = Vector1::new;
    let limits = OutputLimits { max: v(1.0), max_rate: v(10.0), period };
    let design_step = |rho: f64| -> Result<crate::trace::Trace, ConfigError> {
        let mut plant = crate::plant::TfPlant::from_tf(&servo.loop_tf(&timing, rho))?;
        let mut pi = IncrementalPi::new(IncrementalPiConfig { gain: v(single.gain), xi: v(cfg.xi), limits })?;
        let mut trace = crate::trace::Trace::new(&["time_s", "force_n"]);
        for k in 0..ticks {
            let f = k_q * plant.output();
            trace.push(&[k as f64 * period, f]);
            let u = pi.step(&v(f_d(k) - f))[0];
            plant.step(u);
        }
        Ok(trace)
    };
    let single_trace = design_step(single.rho)?;
    let coupled_trace = design_step(cartesian_rho)?;

    // The multi-joint arm: the normal force-controlled, everything else held.
    let ctl_cfg = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: v(1e4),
            saturation: v(1e4),
            deadband: v(0.0),
            bias: v(0.0),
            stuck_samples: 0,
        },
        selection: Selection::<1, 1>::new([1])?,
        guard: GuardConfig { max_speed: v(1.0), max_deviation: v(1.0), max_force: v(1e4), period },
        contact_threshold: v(0.0),
    };
    let gain = loop_gain / k_se;
    let law = IncrementalPi::new(IncrementalPiConfig { gain: v(gain), xi: v(cfg.xi), limits })?;
    let mut ctl = ForceController::new(ctl_cfg, law)?;
    let frame = cell.location;
    let mut multi_trace = crate::trace::Trace::new(&["time_s", "force_n", "true_force_n"]);
    for k in 0..ticks {
        let s = cell.robot.snapshot();
        let x = (frame.inverse() * (s.flange * cell.tool)).translation.y;
        let f = s.channels[0];
        multi_trace.push(&[s.time_ns as f64 * 1e-9, f, cell.true_force().0]);
        let input = ControllerInput {
            raw: v(f),
            gravity: v(0.0),
            force_ref: v(f_d(k)),
            path: v(0.0),
            position: v(x),
            velocity: v(0.0),
        };
        let u = ctl.step(&input).command[0];
        cell.robot.command(&(frame * Translation3::new(0.0, u, 0.0) * cell.tool.inverse()))?;
    }
    let spec = crate::metrics::StepSpec { t0: cfg.at_s, initial: 0.0, target: cfg.force, band: 0.02 };
    let metrics = |tr: &crate::trace::Trace| {
        let (t, f) = (tr.column("time_s").unwrap_or_default(), tr.column("force_n").unwrap_or_default());
        crate::metrics::step_metrics(t, f, &spec).ok_or(CHECK.error("force", cfg.force, Rule::Positive))
    };
    let arm_cfg = cell.robot.cell().arm().config();
    Ok(MultiJointResult {
        k_sq,
        servo_kp,
        link_inertia: arm_cfg.link_inertia,
        motor_inertia: arm_cfg.motor_inertia,
        k_se,
        single,
        loop_gain,
        cartesian_rho,
        single_step: metrics(&single_trace)?,
        multi_step: metrics(&multi_trace)?,
        coupled_step: metrics(&coupled_trace)?,
        coupled_trace,
        single_trace,
        multi_trace,
    })
}
