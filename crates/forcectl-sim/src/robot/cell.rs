//! A work cell: the elastic arm, its own motion loop, the force sensor and
//! what the tool touches, advanced one robot period at a time.
//!
//! # Order inside one robot period `[t_k, t_k + T)`
//!
//! 1. The caller has read the state at `t_k` ([`Workcell::arm`],
//!    [`Workcell::reading`]) and computed a [`Command`] (the outer force loop,
//!    Pérez-Ubeda et al. 2020 Fig. 1).
//! 2. [`Workcell::period`] runs the motion loop once on the encoders at
//!    `t_k` and holds its torque over the period.
//! 3. The plant runs `T/h` fine steps. At every fine step `t`: forward
//!    kinematics and `J` at the link positions, the environment's wrench on
//!    the tool from the TCP pose and twist, the sensor (which samples when
//!    one of its instants is due, else holds), then the arm's exact step
//!    with the torque and `Jᵀ w` held over `[t, t + h)`.
//!
//! There is no extra delay between the command and the motion loop: the
//! command computed at `t_k` acts from `t_k` on. The sensor is mounted at the
//! TCP, its axes those of the TCP frame.
//!
//! The arm is any [`ArmPlant`], [`ElasticArm`] by default. A plant that
//! resolves contacts itself (a physics engine) adds their wrench
//! ([`ArmPlant::own_contact`]) to the environment's for the sensor; only the
//! environment's wrench is applied to the arm by the cell.

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use nalgebra::{SVector, Vector3, Vector6};

use super::inner::{Command, Encoders, InnerLoop};
use crate::env::geometry::Environment;
use crate::plant::{ArmPlant, ElasticArm};
use crate::sensor::ForceSensor;

const CHECK: Check = Check::new("Workcell");

/// Arm, motion loop, sensor and environment (see the [module docs](self)).
#[derive(Debug)]
pub struct Workcell<E, const N: usize, A = ElasticArm<N>> {
    arm: A,
    inner: InnerLoop<N>,
    env: E,
    sensor: Option<ForceSensor>,
    tau: SVector<f64, N>,
    /// The environment's wrench and the plant's own contacts'.
    wrench: Vector6<f64>,
    /// The environment's wrench alone (what the cell applies to the arm).
    applied: Vector6<f64>,
    /// `Jᵀ w` of `applied` at the state `wrench` was evaluated at.
    tau_ext: SVector<f64, N>,
    reading: Vector6<f64>,
    steps_per_period: u64,
}

impl<E: Environment, const N: usize, A: ArmPlant<N>> Workcell<E, N, A> {
    /// Assembles a cell. The arm's fine step must divide the loop's period
    /// (field `period_ns`, [`Rule::MultipleOf`]`("step_ns")`) and, with a
    /// sensor, the sensor's period.
    pub fn new(arm: A, inner: InnerLoop<N>, env: E, sensor: Option<ForceSensor>) -> Result<Self, ConfigError> {
        let h = arm.step_ns();
        let period = inner.config().period_ns;
        if !period.is_multiple_of(h) {
            return Err(CHECK.error("period_ns", period as f64, Rule::MultipleOf("step_ns")));
        }
        if let Some(s) = &sensor
            && !s.config().period_ns.is_multiple_of(h)
        {
            return Err(CHECK.error("sensor.period_ns", s.config().period_ns as f64, Rule::MultipleOf("step_ns")));
        }
        let mut cell = Self {
            arm,
            inner,
            env,
            sensor,
            tau: SVector::zeros(),
            wrench: Vector6::zeros(),
            applied: Vector6::zeros(),
            tau_ext: SVector::zeros(),
            reading: Vector6::zeros(),
            steps_per_period: period / h,
        };
        cell.sense();
        Ok(cell)
    }

    /// The arm.
    pub fn arm(&self) -> &A {
        &self.arm
    }

    /// The arm, to set its state (then call [`Workcell::sense`]).
    pub fn arm_mut(&mut self) -> &mut A {
        &mut self.arm
    }

    /// The motion loop.
    pub fn inner(&self) -> &InnerLoop<N> {
        &self.inner
    }

    /// The environment.
    pub fn env(&self) -> &E {
        &self.env
    }

    /// The environment, to change it (a stiffer workpiece, a moved part).
    pub fn env_mut(&mut self) -> &mut E {
        &mut self.env
    }

    /// The motor torque held in the current period, N m.
    pub fn torque(&self) -> &SVector<f64, N> {
        &self.tau
    }

    /// The true wrench of the environment (and of the plant's own contacts)
    /// on the tool at the last fine step (at the TCP, base frame).
    pub fn wrench(&self) -> &Vector6<f64> {
        &self.wrench
    }

    /// The sensor's held reading (sensor = TCP frame), or the true wrench in
    /// the TCP frame without a sensor.
    pub fn reading(&self) -> &Vector6<f64> {
        &self.reading
    }

    /// The reading turned into the base frame with the TCP orientation the
    /// robot reports (link encoders): the measured wrench on the tool.
    pub fn measured_wrench(&self) -> Vector6<f64> {
        let r = self.arm.tcp_pose().rotation;
        let f = r * Vector3::new(self.reading[0], self.reading[1], self.reading[2]);
        let m = r * Vector3::new(self.reading[3], self.reading[4], self.reading[5]);
        Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
    }

    /// Re-evaluates the environment and the sensor at the present state
    /// (after [`Workcell::arm_mut`]).
    pub fn sense(&mut self) {
        let q = self.arm.link_position();
        let chain = self.arm.chain();
        let frames = chain.frames(&q);
        let jac = chain.jacobian_of(&frames);
        let twist = jac * self.arm.link_velocity();
        self.applied = self.env.wrench(&frames.tcp, &twist);
        self.tau_ext = jac.transpose() * self.applied;
        self.wrench = match self.arm.own_contact() {
            Some(own) => self.applied + own,
            None => self.applied,
        };
        let rot = frames.tcp.rotation;
        self.reading = match &mut self.sensor {
            Some(s) => s.read(self.arm.time_ns(), &self.wrench, &rot),
            None => {
                let f = rot.inverse() * Vector3::new(self.wrench[0], self.wrench[1], self.wrench[2]);
                let m = rot.inverse() * Vector3::new(self.wrench[3], self.wrench[4], self.wrench[5]);
                Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z)
            }
        };
    }

    /// One robot period with `command` (see the module docs).
    pub fn period(&mut self, command: &Command) {
        let enc = Encoders::of(&self.arm, self.inner.config().encoder);
        self.tau = self.inner.step(command, &enc);
        for _ in 0..self.steps_per_period {
            self.arm.step_external(&self.tau, &self.applied, &self.tau_ext);
            self.sense();
        }
    }
}
