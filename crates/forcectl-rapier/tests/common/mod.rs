//! Shared set-up of the rapier plant's tests: the UR3 at the polishing
//! stroke's middle, both plants from the same model files.

#![allow(dead_code, unreachable_pub)]

use forcectl_model::Arm;
use forcectl_rapier::{ContactModel, RapierArm, RapierArmConfig, WorkpieceCollider};
use forcectl_sim::env::geometry::{Environment, Material, SurfaceContact, SurfaceContactConfig, Workpiece};
use forcectl_sim::plant::{ElasticArm, ElasticArmConfig};
use forcectl_sim::robot::{InnerLoop, InnerLoopConfig, Mapping, Mode, Workcell, ur3};
use nalgebra::{Isometry3, Point3, SVector, Vector3, Vector6};

/// The fine step of both plants, ns.
pub const STEP_NS: u64 = 50_000;

/// Tool ball radius, m.
pub const RADIUS: f64 = 0.005;

pub struct Setup {
    pub arm: Arm<6>,
    pub q0: SVector<f64, 6>,
    pub elastic: ElasticArmConfig<6>,
}

pub fn setup() -> Setup {
    let arm = ur3::load().unwrap();
    let q0 = ur3::joints(&arm, &ur3::stroke_pose(0.0, ur3::STROKE_Z), &SVector::from(ur3::STROKE_SEED)).unwrap();
    let elastic = ElasticArmConfig::from_arm(&arm, &q0, STEP_NS);
    Setup { arm, q0, elastic }
}

impl Setup {
    pub fn loop_cfg(&self, mode: Mode, mapping: Mapping) -> InnerLoopConfig<6> {
        InnerLoopConfig::ur3(
            mode,
            mapping,
            &self.arm.params.stiffness,
            &self.elastic.link_inertia,
            &self.elastic.motor_inertia,
        )
    }

    pub fn inner(&self, mode: Mode, mapping: Mapping) -> InnerLoop<6> {
        InnerLoop::new(self.loop_cfg(mode, mapping), self.arm.chain).unwrap()
    }

    pub fn elastic_arm(&self) -> ElasticArm<6> {
        let mut a = ElasticArm::new(self.elastic.clone()).unwrap();
        a.rest_at(&self.q0);
        a
    }

    pub fn rapier_cfg(&self) -> RapierArmConfig<6> {
        RapierArmConfig::new(self.elastic.clone())
    }

    pub fn rapier_arm(&self, cfg: RapierArmConfig<6>) -> RapierArm<6> {
        let mut a = RapierArm::new(cfg).unwrap();
        a.rest_at(&self.q0);
        a
    }

    /// The tool's apparent mass along the base z at `q0`: `1/(e_zᵀ J M⁻¹ Jᵀ e_z)`
    /// with the chain's link inertia `M(q)` (the contact's effective mass
    /// in rapier's solver, where the joint springs leave the rotors behind).
    pub fn tool_mass_z(&self) -> f64 {
        let m = self.arm.chain.mass_matrix(&self.q0);
        let j = self.arm.chain.jacobian(&self.q0);
        let jz = j.row(2);
        let minv = m.try_inverse().unwrap();
        1.0 / (jz * minv * jz.transpose())[0]
    }
}

/// The plate under the tool at the stroke: its top at `top` (m), a box
/// 0.4 × 0.4 × 0.02 m.
pub fn plate(top: f64) -> Workpiece {
    Workpiece::Box {
        pose: Isometry3::translation(ur3::STROKE_X, 0.0, top - 0.01),
        half_extents: Vector3::new(0.2, 0.2, 0.01),
    }
}

/// A rapier plant with its own contact on `plate(top)` of friction `mu`.
pub fn rapier_contact_cfg(
    s: &Setup,
    top: f64,
    mu: f64,
    contact: ContactModel,
    iterations: usize,
) -> RapierArmConfig<6> {
    let mut c = s.rapier_cfg();
    c.contact = contact;
    c.tool_radius = RADIUS;
    c.solver_iterations = iterations;
    c.workpieces = vec![WorkpieceCollider { workpiece: plate(top), friction: mu }];
    c
}

/// The project's penalty contact on `plate(top)`.
pub fn penalty(top: f64, material: Material, pad: Option<forcectl_sim::env::geometry::Pad>) -> SurfaceContact {
    SurfaceContact::new(SurfaceContactConfig {
        workpiece: plate(top),
        material,
        tool_radius: RADIUS,
        pad,
        slip_speed: 1e-3,
    })
    .unwrap()
}

/// Nothing to touch.
#[derive(Clone, Copy, Debug)]
pub struct Free;

impl Environment for Free {
    fn wrench(&mut self, _tcp: &Isometry3<f64>, _twist: &Vector6<f64>) -> Vector6<f64> {
        Vector6::zeros()
    }
}

/// A work cell on either plant without a sensor (the reading is the true
/// wrench in the TCP frame).
pub fn cell<E: Environment, A: forcectl_sim::plant::ArmPlant<6>>(
    arm: A,
    inner: InnerLoop<6>,
    env: E,
) -> Workcell<E, 6, A> {
    Workcell::new(arm, inner, env, None).unwrap()
}

/// The stroke pose with the TCP `dz` m above the stroke height.
pub fn pose_dz(dz: f64) -> Isometry3<f64> {
    ur3::stroke_pose(0.0, ur3::STROKE_Z + dz)
}

pub fn point(x: f64, y: f64, z: f64) -> Point3<f64> {
    Point3::new(x, y, z)
}
