//! `ElasticArm<N>`: Pérez-Ubeda et al.'s lumped elastic-joint arm (eq. 1–2) under the
//! paper's low-speed assumptions (§4).
//!
//! # Model
//!
//! Link side `q`, motor side `θ` (referred to the joint through the gear, so
//! both in rad at the joint), per joint `i`:
//!
//! ```text
//! M_i q̈_i = −K_i (q_i − θ_i) − F_q,i q̇_i − D_i (q̇_i − θ̇_i) + τ_ext,i      (eq. 1)
//! B_i θ̈_i = −K_i (θ_i − q_i) − F_θ,i θ̇_i − D_i (θ̇_i − q̇_i) + τ_i          (eq. 2)
//! τ_ext   = Jᵀ(q) w
//! ```
//!
//! - `M_i`: the link inertia, **constant and diagonal**: `diag M(q_work)` of
//!   the URDF chain at a working pose (Pérez-Ubeda et al. 2020 §4: force tasks run at low
//!   speed and acceleration; Nemec & Zlajpah 1994 eq. 11 makes the same approximation);
//!   `C(q, q̇)` (Coriolis, centrifugal) is neglected for the same reason.
//! - `G(q)` is absent: the robot controller compensates gravity (Pérez-Ubeda et al. 2020
//!   §4, eq. 37, 39, 55, 57 all add `G(q)` to the torque), so gravity and
//!   its compensation cancel and neither is simulated.
//! - `B_i`: the rotor inertia through the gear, `reduction² · rotor`
//!   ([`forcectl_model::ArmParams::motor_inertia`]); `K_i`: joint stiffness
//!   (Pérez-Ubeda et al. 2020 Table 5 for the UR3: printed N/m, really N m/rad); `D_i`,
//!   `F_q,i`, `F_θ,i`: spring damping and the viscous friction of both sides
//!   from the parameter file.
//! - `w = [f; m]`: the wrench that the environment applies **on the tool**
//!   at the TCP (N, N m; moment about the TCP; base frame). Pérez-Ubeda et al. 2020 eq. 1
//!   writes `−Jᵀ f` with `f` the force the tool exerts on the environment:
//!   `w = −f`.
//!
//! Two encoders per joint (the UR3 has both, Pérez-Ubeda et al. 2020 §5.1): the link side `q`
//! ([`ElasticArm::link_position`]) and the motor side `θ`
//! ([`ElasticArm::motor_position`]). At rest they differ by the spring
//! deflection `θ − q = K⁻¹ τ`.
//!
//! # Integration
//!
//! With `M` constant and diagonal, eq. 1–2 are `N` independent linear
//! 4-state systems `(q_i, θ_i, q̇_i, θ̇_i)` with the two inputs `(τ_i,
//! τ_ext,i)`: they are integrated by **exact zero-order-hold
//! discretisation** at the fine step `h` ([`StateSpace::zoh`], one 6×6
//! matrix exponential per joint at construction). The motor torque is held
//! by the robot controller over its period, so it is exact for it; the
//! external torque `Jᵀ w` is held over each fine step at its value at the
//! step's start (explicit coupling), with `J` **recomputed at the current
//! pose every fine step** (the contact wrench changes every step; so does
//! the pose during a stroke). The explicit coupling of a contact stiffness
//! `k_e` seen through an effective mass `m` is stable for `h √(k_e/m) < 2`
//! and accurate for `h √(k_e/m) ≪ 1`: at 50 µs with aluminium
//! (5·10⁶ N/m) and the UR3's ≈ 0.5 kg at the tool, `h ω ≈ 0.16`. The exact
//! map has no step limit of its own: the joints' stiff modes (up to 530 Hz
//! on the UR3's wrist) are integrated without error.
//!
//! ```
//! use forcectl_sim::plant::{ElasticArm, ElasticArmConfig};
//! use nalgebra::SVector;
//! let arm = forcectl_model::load_arm::<6>(
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.urdf"),
//!     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.toml"),
//!     "base_link",
//!     "tool0",
//! )
//! .unwrap();
//! let q0 = SVector::<f64, 6>::from([0.0, -1.2, 1.5, -1.9, -1.57, 0.0]);
//! let mut sim = ElasticArm::new(ElasticArmConfig::from_arm(&arm, &q0, 50_000)).unwrap();
//! sim.rest_at(&q0);
//! // A torque on the elbow motor turns the motor before the link: the spring winds up.
//! let tau = SVector::<f64, 6>::from([0.0, 0.0, 10.0, 0.0, 0.0, 0.0]);
//! for _ in 0..20 {
//!     sim.step(&tau, &SVector::zeros());
//! }
//! assert!(sim.motor_position()[2] - q0[2] > sim.link_position()[2] - q0[2]);
//! ```

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use forcectl_model::{Arm, Chain};
use nalgebra::{DMatrix, Isometry3, Matrix4, Matrix4x2, SMatrix, SVector, Vector2, Vector4, Vector6};

use crate::design::StateSpace;

const CHECK: Check = Check::new("ElasticArm");

/// Configuration of an [`ElasticArm`]: the chain (for `J(q)` and the TCP
/// pose) and the per-joint parameters of eq. 1–2, joint side, SI units.
#[derive(Clone, Debug)]
pub struct ElasticArmConfig<const N: usize> {
    /// The kinematic chain, TCP set.
    pub chain: Chain<f64, N>,
    /// `M_i`: constant link inertia per joint, kg m² (> 0).
    pub link_inertia: SVector<f64, N>,
    /// `B_i`: motor inertia through the gear, kg m² (> 0).
    pub motor_inertia: SVector<f64, N>,
    /// `K_i`: joint (spring) stiffness, N m/rad (> 0).
    pub stiffness: SVector<f64, N>,
    /// `D_i`: spring damping, N m s/rad (≥ 0).
    pub damping: SVector<f64, N>,
    /// `F_q,i`: link-side viscous friction, N m s/rad (≥ 0).
    pub link_friction: SVector<f64, N>,
    /// `F_θ,i`: motor-side viscous friction, N m s/rad (≥ 0).
    pub motor_friction: SVector<f64, N>,
    /// Fine integration step, ns (> 0).
    pub step_ns: u64,
}

impl<const N: usize> ElasticArmConfig<N> {
    /// From a loaded arm: the chain, `M = diag M(q_work)` of the URDF at the
    /// working pose `q_work`, `B = reduction² · rotor`, and the stiffness,
    /// damping and friction of the parameter file.
    pub fn from_arm(arm: &Arm<N>, q_work: &SVector<f64, N>, step_ns: u64) -> Self {
        Self {
            chain: arm.chain,
            link_inertia: arm.link_inertia_at(q_work),
            motor_inertia: arm.params.motor_inertia(),
            stiffness: arm.params.stiffness,
            damping: arm.params.damping,
            link_friction: arm.params.link_friction,
            motor_friction: arm.params.motor_friction,
            step_ns,
        }
    }

    /// Checks every value (named per field and joint).
    pub fn validate(&self) -> Result<(), ConfigError> {
        CHECK.each("link_inertia", &self.link_inertia, Rule::Positive)?;
        CHECK.each("motor_inertia", &self.motor_inertia, Rule::Positive)?;
        CHECK.each("stiffness", &self.stiffness, Rule::Positive)?;
        CHECK.each("damping", &self.damping, Rule::NonNegative)?;
        CHECK.each("link_friction", &self.link_friction, Rule::NonNegative)?;
        CHECK.each("motor_friction", &self.motor_friction, Rule::NonNegative)?;
        CHECK.positive("step_ns", self.step_ns as f64)?;
        Ok(())
    }

    /// Joint `i`'s continuous model: states `(q, θ, q̇, θ̇)`, inputs
    /// `(τ, τ_ext)`, output `q`.
    pub fn joint_state_space(&self, i: usize) -> StateSpace {
        let (m, b, k, d) = (self.link_inertia[i], self.motor_inertia[i], self.stiffness[i], self.damping[i]);
        let (fq, ft) = (self.link_friction[i], self.motor_friction[i]);
        #[rustfmt::skip]
        let a = [
            0.0, 0.0, 1.0, 0.0,
            0.0, 0.0, 0.0, 1.0,
            -k / m, k / m, -(fq + d) / m, d / m,
            k / b, -k / b, d / b, -(ft + d) / b,
        ];
        #[rustfmt::skip]
        let bm = [
            0.0, 0.0,
            0.0, 0.0,
            0.0, 1.0 / m,
            1.0 / b, 0.0,
        ];
        StateSpace {
            a: DMatrix::from_row_slice(4, 4, &a),
            b: DMatrix::from_row_slice(4, 2, &bm),
            c: DMatrix::from_row_slice(1, 4, &[1.0, 0.0, 0.0, 0.0]),
            d: DMatrix::zeros(1, 2),
        }
    }
}

/// Pérez-Ubeda et al.'s elastic-joint arm (see the [module docs](self) for the model and
/// the integrator).
#[derive(Clone, Debug)]
pub struct ElasticArm<const N: usize> {
    cfg: ElasticArmConfig<N>,
    phi: [Matrix4<f64>; N],
    gamma: [Matrix4x2<f64>; N],
    /// Per joint `(q, θ, q̇, θ̇)`.
    x: [Vector4<f64>; N],
    time_ns: u64,
}

impl<const N: usize> ElasticArm<N> {
    /// Validates the configuration, discretises every joint and starts at
    /// rest at `q = θ = 0`.
    pub fn new(cfg: ElasticArmConfig<N>) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let mut phi = [Matrix4::zeros(); N];
        let mut gamma = [Matrix4x2::zeros(); N];
        for i in 0..N {
            let d = cfg.joint_state_space(i).zoh(cfg.step_ns);
            phi[i] = Matrix4::from_column_slice(d.phi.as_slice());
            gamma[i] = Matrix4x2::from_column_slice(d.gamma.as_slice());
            if !phi[i].iter().chain(gamma[i].iter()).all(|v| v.is_finite()) {
                return Err(CHECK.error("step_ns", cfg.step_ns as f64, Rule::Finite).at_axis(i));
            }
        }
        Ok(Self { cfg, phi, gamma, x: [Vector4::zeros(); N], time_ns: 0 })
    }

    /// The configuration.
    pub fn config(&self) -> &ElasticArmConfig<N> {
        &self.cfg
    }

    /// The chain.
    pub fn chain(&self) -> &Chain<f64, N> {
        &self.cfg.chain
    }

    /// Puts the arm at rest at `q` with unloaded springs (`θ = q`, all
    /// velocities zero) and the clock at 0.
    pub fn rest_at(&mut self, q: &SVector<f64, N>) {
        for i in 0..N {
            self.x[i] = Vector4::new(q[i], q[i], 0.0, 0.0);
        }
        self.time_ns = 0;
    }

    /// Sets the full state: link and motor positions and velocities.
    pub fn set_state(
        &mut self,
        q: &SVector<f64, N>,
        theta: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
        thetadot: &SVector<f64, N>,
    ) {
        for i in 0..N {
            self.x[i] = Vector4::new(q[i], theta[i], qdot[i], thetadot[i]);
        }
    }

    /// One fine step with the motor torque `tau` (N m, joint side) and the
    /// external joint torque `tau_ext` (N m; `Jᵀ w`) held over it.
    pub fn step(&mut self, tau: &SVector<f64, N>, tau_ext: &SVector<f64, N>) {
        for i in 0..N {
            self.x[i] = self.phi[i] * self.x[i] + self.gamma[i] * Vector2::new(tau[i], tau_ext[i]);
        }
        self.time_ns += self.cfg.step_ns;
    }

    /// One fine step with the external wrench `wrench` on the tool (at the
    /// TCP, base frame; see the module docs), mapped by `J(q)ᵀ` at the
    /// present pose. Returns the external joint torque applied.
    pub fn step_wrench(&mut self, tau: &SVector<f64, N>, wrench: &Vector6<f64>) -> SVector<f64, N> {
        let tau_ext = self.jacobian().transpose() * wrench;
        self.step(tau, &tau_ext);
        tau_ext
    }

    /// Simulated time since the last [`rest_at`](Self::rest_at), ns.
    pub fn time_ns(&self) -> u64 {
        self.time_ns
    }

    /// Link-side positions `q` (link encoders), rad.
    pub fn link_position(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.x[i][0])
    }

    /// Motor-side positions `θ` (motor encoders, referred to the joint), rad.
    pub fn motor_position(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.x[i][1])
    }

    /// Link-side velocities `q̇`, rad/s.
    pub fn link_velocity(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.x[i][2])
    }

    /// Motor-side velocities `θ̇`, rad/s.
    pub fn motor_velocity(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.x[i][3])
    }

    /// Spring torques `K (θ − q)`, N m: what the joints transmit to the links.
    pub fn spring_torque(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.cfg.stiffness[i] * (self.x[i][1] - self.x[i][0]))
    }

    /// The TCP pose at the link positions (where the tool really is).
    pub fn tcp_pose(&self) -> Isometry3<f64> {
        self.cfg.chain.fk(&self.link_position())
    }

    /// The geometric Jacobian at the link positions (6×N).
    pub fn jacobian(&self) -> SMatrix<f64, 6, N> {
        self.cfg.chain.jacobian(&self.link_position())
    }

    /// The TCP twist `J(q) q̇` (m/s, rad/s; base frame).
    pub fn tcp_twist(&self) -> Vector6<f64> {
        self.jacobian() * self.link_velocity()
    }

    /// Kinetic plus spring energy, J: `½ q̇ᵀ M q̇ + ½ θ̇ᵀ B θ̇ + ½ (θ − q)ᵀ K (θ − q)`.
    pub fn energy(&self) -> f64 {
        (0..N)
            .map(|i| {
                let x = &self.x[i];
                let c = &self.cfg;
                0.5 * (c.link_inertia[i] * x[2] * x[2]
                    + c.motor_inertia[i] * x[3] * x[3]
                    + c.stiffness[i] * (x[1] - x[0]).powi(2))
            })
            .sum()
    }
}
