//! The robot's own motion loop (Pérez-Ubeda et al. 2020 §4, Fig. 1–2), which the force
//! controller cannot change: it only sends it commands.
//!
//! # The six loops
//!
//! Every robot period `T` (UR3 CB3: 8 ms) the loop reads the encoders,
//! computes the motor torque `τ` and holds it until the next period (the
//! zero-order hold of the drives). With `x = FK(q_m)`, `J = J(q_m)`,
//! `ẋ = J q̇_m` from the encoders it feeds back (`q_m`: link or motor side,
//! [`Encoder`]), and `e` the 6-D pose error from `x` to the target
//! ([`forcectl_model::pose_error`]: translation, then rotation vector):
//!
//! | mode | command | Jacobian transpose (Cartesian gains) | Jacobian inverse (joint gains) |
//! |---|---|---|---|
//! | absolute position | pose `x_d` | `τ = Jᵀ (K_px e − K_dx ẋ)` (eq. 37) | `τ = K_pq J⁻¹ e − K_dq q̇` (eq. 39) |
//! | incremental position | `Δx_d` | same with `e = Δx_d` | same with `e = Δx_d` |
//! | velocity | twist `ẋ_d` | `τ = Jᵀ K_pẋ (ẋ_d − ẋ)` (eq. 55) | `τ = K_pq̇ (J⁻¹ ẋ_d − q̇)` (eq. 57) |
//!
//! Gains are diagonal (per Cartesian axis or per joint). `G(q)` of the
//! printed laws is absent because the [arm](crate::plant::ElasticArm) is
//! simulated without gravity (the two cancel). The position laws carry a
//! damping term — Pérez-Ubeda et al. 2020 §4.2.1 calls the motion control "PV": it vanishes at
//! rest and so leaves every steady state of Tables 2–4 unchanged, and the
//! loop is not stable without it.
//!
//! - **Absolute**: the target is the commanded pose.
//! - **Incremental**: the target is the measured pose plus the commanded
//!   increment, `x_d = x(t_k) ⊕ Δx_d(k)`, taken when the command arrives.
//!   The torque is computed once per period at that instant, so the error it
//!   sees is `Δx_d` itself: the robot pushes with `K_px Δx_d` (or
//!   `J⁻ᵀ K_pq J⁻¹ Δx_d`) whatever the environment, which is eq. 47–48.
//!   An increment accumulated on the previous *target* would integrate the
//!   command instead and give zero steady-state error with any outer law,
//!   which is not what Pérez-Ubeda et al. 2020 derives or observes.
//! - **Velocity**: a P velocity loop without integrator (eq. 55, 57): at rest
//!   against a surface it pushes with `K_pẋ ẋ_d` (eq. 56, 58; eq. 33–36).
//!
//! A command of another kind than the mode asks for no motion: the absolute
//! loop keeps its last target, the others take a zero increment or twist.
//! Where `J` is singular the Jacobian-inverse loops hold their last torque.
//!
//! # Encoder
//!
//! [`Encoder::Link`] feeds back the link positions (the UR3's optical
//! encoders, Pérez-Ubeda et al. 2020 §5.1): at rest the active stiffness alone sets the
//! deflection (eq. 23–24). [`Encoder::Motor`] feeds back the motor positions:
//! the joint springs then act in series with the loop (eq. 17–20).
//!
//! # Gains
//!
//! The UR3's gains are not published. [`InnerLoopConfig::ur3`] chooses them
//! for a closed-loop bandwidth well below the 62.5 Hz Nyquist rate of the
//! 8 ms loop and the 37–44 Hz joint modes (see its doc).

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use forcectl_model::{Chain, pose_error};
use nalgebra::{Isometry3, SMatrix, SVector, Translation3, UnitQuaternion, Vector3, Vector6};

use crate::plant::ArmPlant;

const CHECK: Check = Check::new("InnerLoop");

/// What the robot's motion loop takes as command (Pérez-Ubeda et al. 2020 Fig. 1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Absolute Cartesian position (Fig. 1a, §4.2).
    AbsolutePosition,
    /// Incremental Cartesian position (Fig. 1b, §4.3).
    IncrementalPosition,
    /// Cartesian velocity (Fig. 1c, §4.4).
    Velocity,
}

/// How the Cartesian error reaches the joints (Pérez-Ubeda et al. 2020 Fig. 2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mapping {
    /// The error is mapped to joint errors by `J⁻¹` and controlled with
    /// joint gains (Fig. 2a).
    JacobianInverse,
    /// The error is controlled with Cartesian gains and the result mapped to
    /// torques by `Jᵀ` (Fig. 2b).
    JacobianTranspose,
}

/// Which encoders the loop feeds back (Pérez-Ubeda et al. 2020 §4.1).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Encoder {
    /// Link side, `q` (after the joint spring).
    Link,
    /// Motor side, `θ` (before the joint spring).
    Motor,
}

/// A command to the motion loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Command {
    /// Absolute target pose of the TCP (base frame).
    Pose(Isometry3<f64>),
    /// Increment `Δx_d` from the measured pose: translation m, then rotation
    /// vector rad (base frame).
    Increment(Vector6<f64>),
    /// Target twist `ẋ_d`: m/s, then rad/s (base frame).
    Twist(Vector6<f64>),
}

/// Configuration of an [`InnerLoop`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct InnerLoopConfig<const N: usize> {
    /// The command the loop takes.
    pub mode: Mode,
    /// Jacobian inverse or transpose.
    pub mapping: Mapping,
    /// The encoders fed back.
    pub encoder: Encoder,
    /// The loop's period, ns (> 0; UR3 CB3: 8 ms).
    pub period_ns: u64,
    /// Jacobian transpose: `K_px` (position modes; N/m, N m/rad) or `K_pẋ`
    /// (velocity mode; N s/m, N m s/rad), per Cartesian axis (≥ 0).
    pub cartesian_gain: Vector6<f64>,
    /// Jacobian transpose, position modes: `K_dx`, N s/m and N m s/rad (≥ 0).
    pub cartesian_damping: Vector6<f64>,
    /// Jacobian inverse: `K_pq` (position modes; N m/rad) or `K_pq̇`
    /// (velocity mode; N m s/rad), per joint (≥ 0).
    pub joint_gain: SVector<f64, N>,
    /// Jacobian inverse, position modes: `K_dq`, N m s/rad (≥ 0).
    pub joint_damping: SVector<f64, N>,
}

impl InnerLoopConfig<6> {
    /// The UR3 loops used throughout the simulator (ASSUMED: UR publishes no
    /// gains), at the UR3 CB3's 8 ms, link encoders:
    ///
    /// - Jacobian inverse, position: `K_pq = α K_q`, `α` = 0.01 —
    ///   proportional to Table 5's joint stiffness, bigger
    ///   joints getting bigger gains: 133, 133, 44, 27, 27, 27 N m/rad. With
    ///   the joint inertias at the working pose (`M + B` = 0.7–0.8 kg m² on the
    ///   shoulder, 0.06–0.07 kg m² on the wrist) that is 13–21 rad/s; `K_dq`
    ///   for `ζ` ≈ 0.9 on each joint: `2 · 0.9 · √(K_pq (M + B))`.
    ///   Then `K̃_px = J⁻ᵀ K_pq J⁻¹ = α K_x` (eq. 12): it follows the joint
    ///   stiffness map along a stroke, as Pérez-Ubeda et al. 2020 Fig. 7 assumes.
    /// - Jacobian transpose, position: `K_px` = 1000 N/m and 10 N m/rad,
    ///   `K_dx` = 40 N s/m and 1 N m s/rad. The Cartesian inertia the gains
    ///   act on is strongly coupled at the tool-down pose (7–19 kg in
    ///   translation, 0.06–0.8 kg m² in rotation, large off-diagonal terms),
    ///   so diagonal gains cannot be tuned axis by axis: the limit is the
    ///   damping the sampled loop tolerates. With `h = T` the largest
    ///   eigenvalue of `T (M + B)⁻¹ Jᵀ K_dx J` is 0.48; the loop rings
    ///   without decaying (a flexible mode destabilised) above about 0.6 —
    ///   at `K_dx` = 60 N s/m, or 100 N s/m with 1.2 N m s/rad.
    /// - velocity loops: `K_pẋ` = `K_dx` = 40 N s/m and 1 N m s/rad (Jacobian
    ///   transpose; the same bound applies), `K_pq̇` = `K_dq` of the
    ///   position loop (Jacobian inverse).
    ///
    /// `link_inertia` is `diag M(q)` at the working pose and `motor_inertia`
    /// `B` (kg m²), both from the arm model.
    pub fn ur3(
        mode: Mode,
        mapping: Mapping,
        stiffness: &SVector<f64, 6>,
        link_inertia: &SVector<f64, 6>,
        motor_inertia: &SVector<f64, 6>,
    ) -> Self {
        let kpq = stiffness * UR3_JOINT_GAIN_PER_STIFFNESS;
        let inertia = link_inertia + motor_inertia;
        let kdq = SVector::<f64, 6>::from_fn(|i, _| 2.0 * 0.9 * (kpq[i] * inertia[i]).sqrt());
        let (cartesian_gain, cartesian_damping, joint_gain, joint_damping) = match mode {
            Mode::Velocity => (UR3_CARTESIAN_DAMPING, Vector6::zeros(), kdq, SVector::zeros()),
            _ => (UR3_CARTESIAN_STIFFNESS, UR3_CARTESIAN_DAMPING, kpq, kdq),
        };
        Self {
            mode,
            mapping,
            encoder: Encoder::Link,
            period_ns: UR3_PERIOD_NS,
            cartesian_gain,
            cartesian_damping,
            joint_gain,
            joint_damping,
        }
    }
}

impl InnerLoopConfig<6> {
    /// The active stiffness (position modes) or active damping (velocity
    /// mode) the loop presents at the tool at joint position `q`, as a 6×6
    /// matrix: `diag(cartesian_gain)` for the Jacobian transpose,
    /// `J⁻ᵀ diag(joint_gain) J⁻¹` (Pérez-Ubeda et al.'s `K̃_px`, eq. 40, 48, 58) for the
    /// Jacobian inverse. `None` where `J` (6×6 only) is singular.
    pub fn active_matrix(&self, chain: &Chain<f64, 6>, q: &SVector<f64, 6>) -> Option<SMatrix<f64, 6, 6>> {
        match self.mapping {
            Mapping::JacobianTranspose => Some(SMatrix::from_diagonal(&self.cartesian_gain)),
            Mapping::JacobianInverse => {
                let k = SMatrix::<f64, 6, 6>::from_diagonal(&self.joint_gain);
                forcectl_model::stiffness::link_position_stiffness(&chain.jacobian(q), &k)
            }
        }
    }
}

/// The UR3 CB3's controller period: 8 ms (Pérez-Ubeda et al. 2020 §5.1), ns.
pub const UR3_PERIOD_NS: u64 = 8_000_000;

/// `K_px` of [`InnerLoopConfig::ur3`]'s Jacobian-transpose position loops:
/// 1000 N/m, 10 N m/rad.
pub const UR3_CARTESIAN_STIFFNESS: Vector6<f64> = Vector6::new(1000.0, 1000.0, 1000.0, 10.0, 10.0, 10.0);

/// `K_dx` of [`InnerLoopConfig::ur3`]'s Jacobian-transpose position loops,
/// and `K_pẋ` of its Jacobian-transpose velocity loop: 40 N s/m, 1 N m s/rad.
pub const UR3_CARTESIAN_DAMPING: Vector6<f64> = Vector6::new(40.0, 40.0, 40.0, 1.0, 1.0, 1.0);

/// `α` of [`InnerLoopConfig::ur3`]: joint position gain per joint stiffness.
pub const UR3_JOINT_GAIN_PER_STIFFNESS: f64 = 0.01;

impl<const N: usize> InnerLoopConfig<N> {
    /// Checks the period and every gain (finite, ≥ 0); in velocity mode the
    /// damping gains must be zero (the loop has none).
    pub fn validate(&self) -> Result<(), ConfigError> {
        CHECK.positive("period_ns", self.period_ns as f64)?;
        CHECK.each("cartesian_gain", &self.cartesian_gain, Rule::NonNegative)?;
        CHECK.each("cartesian_damping", &self.cartesian_damping, Rule::NonNegative)?;
        CHECK.each("joint_gain", &self.joint_gain, Rule::NonNegative)?;
        CHECK.each("joint_damping", &self.joint_damping, Rule::NonNegative)?;
        if self.mode == Mode::Velocity {
            let zero = forcectl::Interval::closed(0.0, 0.0);
            CHECK.each("cartesian_damping", &self.cartesian_damping, Rule::Within(zero))?;
            CHECK.each("joint_damping", &self.joint_damping, Rule::Within(zero))?;
        }
        Ok(())
    }

    /// The period in seconds.
    pub fn period_s(&self) -> f64 {
        self.period_ns as f64 * 1e-9
    }
}

/// The encoder readings a loop period starts from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Encoders<const N: usize> {
    /// Positions, rad.
    pub position: SVector<f64, N>,
    /// Velocities, rad/s.
    pub velocity: SVector<f64, N>,
}

impl<const N: usize> Encoders<N> {
    /// The readings of `arm`'s link or motor encoders.
    pub fn of<A: ArmPlant<N>>(arm: &A, encoder: Encoder) -> Self {
        match encoder {
            Encoder::Link => Self { position: arm.link_position(), velocity: arm.link_velocity() },
            Encoder::Motor => Self { position: arm.motor_position(), velocity: arm.motor_velocity() },
        }
    }
}

/// The robot's motion loop (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct InnerLoop<const N: usize> {
    cfg: InnerLoopConfig<N>,
    chain: Chain<f64, N>,
    target: Option<Isometry3<f64>>,
    torque: SVector<f64, N>,
}

/// `pose ⊕ delta`: translated by `delta[0..3]`, turned by the rotation
/// vector `delta[3..6]` (base frame), the inverse of [`pose_error`].
pub fn compose(pose: &Isometry3<f64>, delta: &Vector6<f64>) -> Isometry3<f64> {
    let rot = UnitQuaternion::from_scaled_axis(Vector3::new(delta[3], delta[4], delta[5]));
    Isometry3::from_parts(
        Translation3::from(pose.translation.vector + Vector3::new(delta[0], delta[1], delta[2])),
        rot * pose.rotation,
    )
}

impl<const N: usize> InnerLoop<N> {
    /// Validates the configuration; the loop starts with zero torque and no
    /// target (an absolute loop without a target yet holds zero torque).
    pub fn new(cfg: InnerLoopConfig<N>, chain: Chain<f64, N>) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self { cfg, chain, target: None, torque: SVector::zeros() })
    }

    /// The configuration.
    pub fn config(&self) -> &InnerLoopConfig<N> {
        &self.cfg
    }

    /// The torque of the last period, N m.
    pub fn torque(&self) -> &SVector<f64, N> {
        &self.torque
    }

    /// The current target pose (absolute and incremental modes), if any.
    pub fn target(&self) -> Option<&Isometry3<f64>> {
        self.target.as_ref()
    }

    /// One loop period: the torque to hold until the next, from `command`
    /// and the encoder readings `enc` (of [`InnerLoopConfig::encoder`]'s side).
    pub fn step(&mut self, command: &Command, enc: &Encoders<N>) -> SVector<f64, N> {
        let c = &self.cfg;
        let x = self.chain.fk(&enc.position);
        let jac = self.chain.jacobian(&enc.position);
        let xdot = jac * enc.velocity;
        let tau = match c.mode {
            Mode::AbsolutePosition | Mode::IncrementalPosition => {
                let e = match (c.mode, command) {
                    (Mode::AbsolutePosition, Command::Pose(p)) => {
                        self.target = Some(*p);
                        pose_error(&x, p)
                    }
                    (Mode::AbsolutePosition, _) => match &self.target {
                        Some(p) => pose_error(&x, p),
                        None => return self.hold(SVector::zeros()),
                    },
                    (_, Command::Increment(d)) => {
                        self.target = Some(compose(&x, d));
                        *d
                    }
                    _ => {
                        self.target = Some(x);
                        Vector6::zeros()
                    }
                };
                match c.mapping {
                    Mapping::JacobianTranspose => {
                        jac.transpose()
                            * (c.cartesian_gain.component_mul(&e) - c.cartesian_damping.component_mul(&xdot))
                    }
                    Mapping::JacobianInverse => match solve(&jac, &e) {
                        Some(dq) => c.joint_gain.component_mul(&dq) - c.joint_damping.component_mul(&enc.velocity),
                        None => return self.torque,
                    },
                }
            }
            Mode::Velocity => {
                let v = match command {
                    Command::Twist(v) => *v,
                    _ => Vector6::zeros(),
                };
                match c.mapping {
                    Mapping::JacobianTranspose => jac.transpose() * c.cartesian_gain.component_mul(&(v - xdot)),
                    Mapping::JacobianInverse => match solve(&jac, &v) {
                        Some(qd) => c.joint_gain.component_mul(&(qd - enc.velocity)),
                        None => return self.torque,
                    },
                }
            }
        };
        self.hold(tau)
    }

    fn hold(&mut self, tau: SVector<f64, N>) -> SVector<f64, N> {
        if tau.iter().all(|v| v.is_finite()) {
            self.torque = tau;
        }
        self.torque
    }
}

/// `J⁻¹ v` for a square (6-joint) Jacobian, `None` if singular; for `N ≠ 6`
/// the least-squares `J⁺ v = Jᵀ (J Jᵀ)⁻¹ v` (`N > 6`) or `(JᵀJ)⁻¹ Jᵀ v`.
fn solve<const N: usize>(jac: &SMatrix<f64, 6, N>, v: &Vector6<f64>) -> Option<SVector<f64, N>> {
    if N == 6 {
        let j = SMatrix::<f64, 6, 6>::from_fn(|r, c| jac[(r, c)]);
        let x = j.lu().solve(v)?;
        Some(SVector::from_fn(|i, _| x[i]))
    } else {
        let jt = jac.transpose();
        if N > 6 {
            (jac * jt).try_inverse().map(|m| jt * (m * v))
        } else {
            (jt * jac).try_inverse().map(|m| m * (jt * v))
        }
    }
}
