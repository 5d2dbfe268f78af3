//! `ArmPlant<N>`: what the robot's motion loop and the work cell need of an
//! arm, so that another arm model can take [`ElasticArm`]'s place in a
//! [`Workcell`](crate::robot::Workcell).
//!
//! An arm plant has link and motor encoders, a chain for its forward
//! kinematics and Jacobian (the robot controller's model of itself), a fixed
//! fine step, and advances one fine step with the motor torque held over it
//! and the environment's wrench on the tool. A plant that resolves contacts
//! itself (a physics engine with colliders) reports the wrench they put on
//! the tool through [`ArmPlant::own_contact`]; the cell adds it to the
//! environment's wrench for the sensor and does not apply it again.

use forcectl_model::Chain;
use nalgebra::{Isometry3, SVector, Vector6};

use super::ElasticArm;

/// An `N`-joint arm that a [`Workcell`](crate::robot::Workcell) and an
/// [`InnerLoop`](crate::robot::InnerLoop) drive (see the [module docs](self)).
pub trait ArmPlant<const N: usize> {
    /// The chain (kinematics of the robot's own model, TCP set).
    fn chain(&self) -> &Chain<f64, N>;
    /// The fine step, ns.
    fn step_ns(&self) -> u64;
    /// Simulated time, ns.
    fn time_ns(&self) -> u64;
    /// Link-side positions `q`, rad.
    fn link_position(&self) -> SVector<f64, N>;
    /// Link-side velocities `q̇`, rad/s.
    fn link_velocity(&self) -> SVector<f64, N>;
    /// Motor-side positions `θ` (referred to the joint), rad.
    fn motor_position(&self) -> SVector<f64, N>;
    /// Motor-side velocities `θ̇`, rad/s.
    fn motor_velocity(&self) -> SVector<f64, N>;
    /// One fine step with the motor torque `tau` (N m, joint side) held over
    /// it and the environment's wrench `wrench` on the tool (at the TCP, base
    /// frame), whose joint torque `J(q)ᵀ wrench` at the step's start is
    /// `tau_ext`; a plant uses whichever form its model takes.
    fn step_external(&mut self, tau: &SVector<f64, N>, wrench: &Vector6<f64>, tau_ext: &SVector<f64, N>);
    /// The wrench that contacts resolved by the plant itself put on the tool
    /// over its last step (at the TCP, base frame), or `None` for a plant
    /// without contacts of its own.
    fn own_contact(&self) -> Option<Vector6<f64>> {
        None
    }
    /// The TCP pose at the link positions.
    fn tcp_pose(&self) -> Isometry3<f64> {
        self.chain().fk(&self.link_position())
    }
    /// The TCP twist at the link positions and velocities, base frame:
    /// `J(q) q̇` (translation, then rotation).
    fn tcp_twist(&self) -> Vector6<f64> {
        self.chain().jacobian(&self.link_position()) * self.link_velocity()
    }
    /// The joint stiffness `K_q` per joint, N m/rad, from which Pérez-Ubeda
    /// et al. 2020 eq. 12 builds the Cartesian stiffness `J⁻ᵀ K_q J⁻¹`;
    /// `None` for a plant without joint springs (a rigid arm).
    fn joint_stiffness(&self) -> Option<SVector<f64, N>> {
        None
    }
}

impl<const N: usize> ArmPlant<N> for ElasticArm<N> {
    fn chain(&self) -> &Chain<f64, N> {
        ElasticArm::chain(self)
    }
    fn step_ns(&self) -> u64 {
        self.config().step_ns
    }
    fn time_ns(&self) -> u64 {
        ElasticArm::time_ns(self)
    }
    fn link_position(&self) -> SVector<f64, N> {
        ElasticArm::link_position(self)
    }
    fn link_velocity(&self) -> SVector<f64, N> {
        ElasticArm::link_velocity(self)
    }
    fn motor_position(&self) -> SVector<f64, N> {
        ElasticArm::motor_position(self)
    }
    fn motor_velocity(&self) -> SVector<f64, N> {
        ElasticArm::motor_velocity(self)
    }
    fn step_external(&mut self, tau: &SVector<f64, N>, _wrench: &Vector6<f64>, tau_ext: &SVector<f64, N>) {
        self.step(tau, tau_ext);
    }
    fn tcp_pose(&self) -> Isometry3<f64> {
        ElasticArm::tcp_pose(self)
    }
    fn tcp_twist(&self) -> Vector6<f64> {
        ElasticArm::tcp_twist(self)
    }
    fn joint_stiffness(&self) -> Option<SVector<f64, N>> {
        Some(self.config().stiffness)
    }
}
