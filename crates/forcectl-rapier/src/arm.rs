//! [`RapierArm`]: an arm of the project's URDF models as a rapier multibody
//! with elastic joints, a tool collider and workpiece colliders.
//!
//! # Bodies and joints
//!
//! Joint `i` of the chain becomes two revolute multibody joints in series
//! about the same axis:
//!
//! ```text
//! link i−1 ──(θ_i: rotor joint, armature B_i, damping F_θ,i, motor torque τ_i)── rotor i
//! rotor i  ──(φ_i = q_i − θ_i: joint spring K_i, damping D_i)──────────────── link i
//! ```
//!
//! The rotor body carries no mass of its own (1 µg, 1 ng m²): the rotor
//! inertia through the gear, `B_i = reduction² · rotor`, is rapier's per-DoF
//! *armature* on `θ_i`. The spring is rapier's implicit joint spring
//! (`−K_i φ_i`, backward Euler in the generalised dynamics), the spring's and
//! the motor's viscous damping are rapier's per-DoF damping on `φ_i` and
//! `θ_i`. So the link side `q_i = θ_i + φ_i` and the motor side `θ_i` are the
//! two encoders of Pérez-Ubeda et al. 2020 eq. 1–2; the link-side friction
//! `F_q,i q̇_i`, which acts on the sum of two DoFs, is applied as a torque
//! pair on link `i` and its parent each step. Unlike
//! [`ElasticArm`](forcectl_sim::plant::ElasticArm) the link inertia is the
//! full configuration-dependent `M(q)` of the URDF bodies with Coriolis and
//! centrifugal terms; like it there is no gravity (the robot controller
//! compensates it).
//!
//! Each joint's drive is a rapier force-based joint motor on `θ_i` pushing
//! with the torque the robot's own servo computes (the inner loop,
//! `forcectl_sim::robot::InnerLoop`, held over its 8 ms period by the work
//! cell): the motor's force bound is `|τ_i|` and its velocity target one it
//! never reaches, so it pushes with exactly `τ_i`.
//!
//! # Contact
//!
//! The tool is a ball collider on the last link centred at the TCP; the
//! workpieces are colliders of the same parry shapes as
//! [`Workpiece::shape`](forcectl_sim::env::geometry::Workpiece::shape), on
//! fixed bodies (or on bodies of their own, [`RapierArm::add_body`]), with
//! a Coulomb friction coefficient (combined by *min*, so the tool's own
//! coefficient is not the limit). Two contact models ([`ContactModel`]):
//!
//! - [`ContactModel::Rapier`]: rapier's own soft contact, a constraint with
//!   natural frequency `f` and damping ratio `ζ`. It is equivalent to a
//!   spring `k = m (2π f)²` and damper `c = 2 ζ m (2π f)` on the
//!   constraint's effective mass `m` (the tool's apparent mass along the
//!   normal), so it is not a material constant: [`rapier_contact_for`] maps
//!   a stiffness in N/m to `f` for a given `m`, and the statics test
//!   measures the stiffness it gives. The F/T reading is the solver's total
//!   normal and tangential impulses over the step divided by the step
//!   (contact recycling off, so a sliding tool's contacts are recomputed
//!   every step).
//! - [`ContactModel::Penalty`]: the tool has no collider; the work cell's
//!   environment (the project's penalty contact,
//!   `forcectl_sim::env::geometry::SurfaceContact`, `K_se` N/m per
//!   material) gives the wrench, which is applied to the last link at the
//!   TCP as an external force each step, so the same materials mean the
//!   same on both plants.

use std::f64::consts::PI;

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use forcectl_model::Chain;
use forcectl_sim::env::geometry::{Workpiece, dpose, dvec, nvec};
use forcectl_sim::plant::{ArmPlant, ElasticArmConfig};
use nalgebra::{Isometry3, Point3, SVector, UnitQuaternion, Vector3, Vector6};
use rapier3d_f64::glamx::DVec3;
use rapier3d_f64::prelude::*;

const CHECK: Check = Check::new("RapierArm");

/// The torque drive's motor: a velocity target far beyond any joint speed
/// (rad/s) and a damping gain (N m s/rad) that saturates the motor at its
/// force bound from the first micro-radian per second of error.
const DRIVE_SPEED: f64 = 1.0e6;
/// See [`DRIVE_SPEED`].
const DRIVE_GAIN: f64 = 1.0e9;

/// How the tool's contacts are resolved.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum ContactModel {
    /// Rapier's soft contact constraint (see the module docs).
    Rapier {
        /// Natural frequency, Hz (> 0).
        natural_frequency: f64,
        /// Damping ratio (≥ 0).
        damping_ratio: f64,
    },
    /// The project's penalty contact, given to the step as the
    /// environment's wrench; the tool has no collider.
    Penalty,
}

/// A workpiece collider.
#[derive(Clone, Debug, PartialEq)]
pub struct WorkpieceCollider {
    /// The shape and its pose (base frame).
    pub workpiece: Workpiece,
    /// Coulomb friction coefficient (≥ 0).
    pub friction: f64,
}

/// Configuration of a [`RapierArm`].
#[derive(Clone, Debug)]
pub struct RapierArmConfig<const N: usize> {
    /// The chain and the joint parameters of Pérez-Ubeda et al. 2020 eq. 1–2,
    /// the same as the hand-written plant's, and the fine step. Its
    /// `link_inertia` (ElasticArm's constant diagonal) is not used: the
    /// multibody has the chain's bodies.
    pub joints: ElasticArmConfig<N>,
    /// Rapier's solver iterations (substeps) per step (≥ 1).
    pub solver_iterations: usize,
    /// Contact model.
    pub contact: ContactModel,
    /// Tool ball radius, m (> 0; unused with [`ContactModel::Penalty`]).
    pub tool_radius: f64,
    /// The workpieces.
    pub workpieces: Vec<WorkpieceCollider>,
}

impl<const N: usize> RapierArmConfig<N> {
    /// The joints of `joints` with the penalty contact, 1 solver iteration,
    /// no workpieces and a 5 mm tool.
    pub fn new(joints: ElasticArmConfig<N>) -> Self {
        Self {
            joints,
            solver_iterations: 1,
            contact: ContactModel::Penalty,
            tool_radius: 0.005,
            workpieces: Vec::new(),
        }
    }

    /// Checks every value (named per field and joint; the joints' by
    /// [`ElasticArmConfig::validate`]).
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.joints.validate()?;
        CHECK.positive("solver_iterations", self.solver_iterations as f64)?;
        CHECK.positive("tool_radius", self.tool_radius)?;
        if let ContactModel::Rapier { natural_frequency, damping_ratio } = self.contact {
            CHECK.positive("contact.natural_frequency", natural_frequency)?;
            CHECK.non_negative("contact.damping_ratio", damping_ratio)?;
        }
        for w in &self.workpieces {
            CHECK.non_negative("workpieces.friction", w.friction)?;
        }
        Ok(())
    }
}

/// The rapier contact of natural frequency `f` (Hz) that gives the
/// stiffness `k` (N/m) on an effective mass `m` (kg): `f = √(k/m) / 2π`,
/// with damping ratio `ζ = c / (2 √(k m))` for a damping `c` (N s/m).
pub fn rapier_contact_for(stiffness: f64, damping: f64, mass: f64) -> ContactModel {
    let omega = (stiffness / mass).sqrt();
    ContactModel::Rapier {
        natural_frequency: omega / (2.0 * PI),
        damping_ratio: damping / (2.0 * (stiffness * mass).sqrt()),
    }
}

/// The elastic-joint arm as a rapier world (see the [module docs](self)).
pub struct RapierArm<const N: usize> {
    cfg: RapierArmConfig<N>,
    world: PhysicsWorld,
    multibody: MultibodyIndex,
    base: RigidBodyHandle,
    rotors: [RigidBodyHandle; N],
    links: [RigidBodyHandle; N],
    rotor_link: [usize; N],
    arm_link: [usize; N],
    rotor_dof: [usize; N],
    link_dof: [usize; N],
    tool: Option<ColliderHandle>,
    own: Option<Vector6<f64>>,
    time_ns: u64,
}

impl<const N: usize> core::fmt::Debug for RapierArm<N> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("RapierArm").field("cfg", &self.cfg).field("time_ns", &self.time_ns).finish()
    }
}

/// The rotation taking rapier's revolute axis (local x) to `axis`.
fn x_to(axis: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::rotation_between(&Vector3::x(), axis)
        .unwrap_or_else(|| UnitQuaternion::from_axis_angle(&Vector3::z_axis(), PI))
}

fn revolute(frame1: Isometry3<f64>, frame2: Isometry3<f64>) -> GenericJoint {
    GenericJointBuilder::new(JointAxesMask::LOCKED_REVOLUTE_AXES)
        .local_frame1(dpose(&frame1))
        .local_frame2(dpose(&frame2))
        .build()
}

impl<const N: usize> RapierArm<N> {
    /// Validates the configuration and builds the world, the arm at rest at
    /// `q = θ = 0`.
    pub fn new(cfg: RapierArmConfig<N>) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let mut world = PhysicsWorld::new();
        world.gravity = DVec3::ZERO;
        let p = &mut world.integration_parameters;
        p.dt = cfg.joints.step_ns as f64 * 1e-9;
        p.num_solver_iterations = cfg.solver_iterations;
        p.contact_recycling = false;
        p.contact_clustering = false;
        // Micrometre penetrations: no allowed error (slop) before the contact
        // pushes, and contacts predicted 1 mm ahead.
        p.normalized_allowed_linear_error = 0.0;
        p.normalized_prediction_distance = 1e-3;
        if let ContactModel::Rapier { natural_frequency, damping_ratio } = cfg.contact {
            let s = SpringCoefficients::new(natural_frequency, damping_ratio);
            p.contact_softness = s;
            p.static_contact_softness = s;
        }

        let chain = cfg.joints.chain;
        let base = world.bodies.insert(RigidBodyBuilder::fixed().build());
        let mut parent = base;
        let mut rotors = [base; N];
        let mut links = [base; N];
        for i in 0..N {
            let j = &chain.joints()[i];
            let f = Isometry3::from_parts(Default::default(), x_to(&j.axis));
            let rotor = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .additional_mass_properties(MassProperties::new(DVec3::ZERO, 1e-9, DVec3::splat(1e-12)))
                    .build(),
            );
            let body = &chain.links()[i];
            let inertia = rapier3d_f64::glamx::DMat3::from_cols_array(&[
                body.inertia[(0, 0)],
                body.inertia[(1, 0)],
                body.inertia[(2, 0)],
                body.inertia[(0, 1)],
                body.inertia[(1, 1)],
                body.inertia[(2, 1)],
                body.inertia[(0, 2)],
                body.inertia[(1, 2)],
                body.inertia[(2, 2)],
            ]);
            let mass = body.mass.max(1e-9);
            let link = world.bodies.insert(
                RigidBodyBuilder::dynamic()
                    .can_sleep(false)
                    .additional_mass_properties(MassProperties::with_inertia_matrix(dvec(&body.com), mass, inertia))
                    .build(),
            );
            world
                .multibody_joints
                .insert(parent, rotor, revolute(j.origin * f, f), true)
                .ok_or_else(|| CHECK.error("chain", i as f64, Rule::Finite).at_axis(i))?;
            world
                .multibody_joints
                .insert(rotor, link, revolute(f, f), true)
                .ok_or_else(|| CHECK.error("chain", i as f64, Rule::Finite).at_axis(i))?;
            rotors[i] = rotor;
            links[i] = link;
            parent = link;
        }
        let id0 = *world.multibody_joints.rigid_body_link(links[N - 1]).expect("link in multibody");
        let multibody = id0.multibody;
        let mut rotor_link = [0; N];
        let mut arm_link = [0; N];
        for i in 0..N {
            rotor_link[i] = world.multibody_joints.rigid_body_link(rotors[i]).expect("rotor").id;
            arm_link[i] = world.multibody_joints.rigid_body_link(links[i]).expect("link").id;
        }
        let mb = world.multibody_joints.get_multibody_mut(multibody).expect("multibody");
        // Resolves the fixed root (a new multibody's root is free until its
        // type is read), so that the DoF offsets below are final.
        mb.forward_kinematics(&world.bodies, true);
        let mut rotor_dof = [0; N];
        let mut link_dof = [0; N];
        for i in 0..N {
            rotor_dof[i] = mb.link(rotor_link[i]).expect("rotor link").assembly_id();
            link_dof[i] = mb.link(arm_link[i]).expect("arm link").assembly_id();
        }
        for i in 0..N {
            mb.armature_mut()[rotor_dof[i]] = cfg.joints.motor_inertia[i];
            mb.damping_mut()[rotor_dof[i]] = cfg.joints.motor_friction[i];
            mb.damping_mut()[link_dof[i]] = cfg.joints.damping[i];
            let l = mb.link_mut(arm_link[i]).expect("arm link");
            l.joint.set_spring(3, cfg.joints.stiffness[i], 0.0);
            let r = mb.link_mut(rotor_link[i]).expect("rotor link");
            r.joint.data.set_motor_model(JointAxis::AngX, MotorModel::ForceBased);
            r.joint.data.set_motor(JointAxis::AngX, 0.0, 0.0, 0.0, DRIVE_GAIN);
            r.joint.data.set_motor_max_force(JointAxis::AngX, 0.0);
        }

        let tool = match cfg.contact {
            ContactModel::Penalty => None,
            ContactModel::Rapier { .. } => {
                let tcp = chain.tip() * chain.tcp();
                let c = ColliderBuilder::ball(cfg.tool_radius)
                    .position(dpose(&tcp))
                    .density(0.0)
                    .friction(1.0)
                    .friction_combine_rule(CoefficientCombineRule::Min)
                    .restitution(0.0)
                    .build();
                Some(world.colliders.insert_with_parent(c, links[N - 1], &mut world.bodies))
            }
        };
        let mut arm = Self {
            cfg,
            world,
            multibody,
            base,
            rotors,
            links,
            rotor_link,
            arm_link,
            rotor_dof,
            link_dof,
            tool,
            own: None,
            time_ns: 0,
        };
        let pieces = arm.cfg.workpieces.clone();
        for w in &pieces {
            let (shape, pose) = w.workpiece.shape()?;
            let c = ColliderBuilder::new(shape)
                .position(pose)
                .friction(w.friction)
                .friction_combine_rule(CoefficientCombineRule::Min)
                .restitution(0.0)
                .build();
            arm.world.colliders.insert_with_parent(c, arm.base, &mut arm.world.bodies);
        }
        arm.rest_at(&SVector::zeros());
        Ok(arm)
    }

    /// The configuration.
    pub fn config(&self) -> &RapierArmConfig<N> {
        &self.cfg
    }

    /// The rapier world, to add bodies, colliders and joints of a scenario
    /// (a fixture, a free part) or to read it.
    pub fn world(&self) -> &PhysicsWorld {
        &self.world
    }

    /// The rapier world, mutable.
    pub fn world_mut(&mut self) -> &mut PhysicsWorld {
        &mut self.world
    }

    /// The fixed base body (workpieces of the configuration hang on it).
    pub fn base(&self) -> RigidBodyHandle {
        self.base
    }

    /// Adds a body with one collider of `workpiece`'s shape (pose relative
    /// to the body) and friction `friction` (combined by min).
    pub fn add_body(
        &mut self,
        body: RigidBody,
        workpiece: &Workpiece,
        friction: f64,
        density: f64,
    ) -> Result<(RigidBodyHandle, ColliderHandle), ConfigError> {
        let (shape, pose) = workpiece.shape()?;
        let h = self.world.bodies.insert(body);
        let c = ColliderBuilder::new(shape)
            .position(pose)
            .friction(friction)
            .friction_combine_rule(CoefficientCombineRule::Min)
            .restitution(0.0)
            .density(density)
            .build();
        let ch = self.world.colliders.insert_with_parent(c, h, &mut self.world.bodies);
        Ok((h, ch))
    }

    fn mb(&self) -> &Multibody {
        &self.world.multibody_joints[self.multibody]
    }

    fn dof(&self, link: usize) -> (f64, f64) {
        let mb = self.mb();
        let l = mb.link(link).expect("link");
        (l.joint().coords()[3], mb.joint_velocity(l)[0])
    }

    /// Sets the full state: link and motor positions and velocities; the
    /// clock is kept.
    pub fn set_state(
        &mut self,
        q: &SVector<f64, N>,
        theta: &SVector<f64, N>,
        qdot: &SVector<f64, N>,
        thetadot: &SVector<f64, N>,
    ) {
        let (rd, ld) = (self.rotor_dof, self.link_dof);
        let (rl, al) = (self.rotor_link, self.arm_link);
        let mut now = [(0.0, 0.0); N];
        let mut now_l = [(0.0, 0.0); N];
        for i in 0..N {
            now[i] = self.dof(rl[i]);
            now_l[i] = self.dof(al[i]);
        }
        let bodies = &mut self.world.bodies;
        let mb = self.world.multibody_joints.get_multibody_mut(self.multibody).expect("multibody");
        let mut disp = vec![0.0; mb.ndofs()];
        for i in 0..N {
            disp[rd[i]] = theta[i] - now[i].0;
            disp[ld[i]] = (q[i] - theta[i]) - now_l[i].0;
        }
        mb.apply_displacements(&disp);
        {
            let mut v = mb.generalized_velocity_mut();
            for i in 0..N {
                v[rd[i]] = thetadot[i];
                v[ld[i]] = qdot[i] - thetadot[i];
            }
        }
        mb.forward_kinematics(bodies, false);
        mb.update_rigid_bodies(bodies, true);
    }

    /// Puts the arm at rest at `q` with unloaded springs and the clock at 0.
    pub fn rest_at(&mut self, q: &SVector<f64, N>) {
        let z = SVector::zeros();
        self.set_state(q, q, &z, &z);
        self.time_ns = 0;
        self.own = None;
    }

    /// The world axis of joint `i` (on the rotor body, which turns about it).
    fn axis(&self, i: usize) -> DVec3 {
        let rb = &self.world.bodies[self.rotors[i]];
        rb.position().rotation * DVec3::X
    }

    /// One fine step: motor torque `tau` (N m, joint side) and an external
    /// wrench `wrench` on the tool at the TCP (base frame) held over it.
    pub fn step(&mut self, tau: &SVector<f64, N>, wrench: &Vector6<f64>) {
        let qdot = self.link_velocity();
        let axes: [DVec3; N] = core::array::from_fn(|i| self.axis(i));
        let tcp = ArmPlant::tcp_pose(self);
        for (_, rb) in self.world.bodies.iter_mut() {
            rb.reset_forces(false);
            rb.reset_torques(false);
        }
        for i in 0..N {
            let f = self.cfg.joints.link_friction[i];
            if f != 0.0 {
                let t = axes[i] * (-f * qdot[i]);
                self.world.bodies[self.links[i]].add_torque(t, false);
                if i > 0 {
                    self.world.bodies[self.links[i - 1]].add_torque(-t, false);
                }
            }
        }
        {
            let rl = self.rotor_link;
            let mb = self.world.multibody_joints.get_multibody_mut(self.multibody).expect("multibody");
            for i in 0..N {
                // The motor torque as a force-based joint motor saturated at
                // |τ|: a velocity target it never reaches, its force bound |τ|.
                let d = &mut mb.link_mut(rl[i]).expect("rotor link").joint.data;
                d.set_motor(JointAxis::AngX, 0.0, DRIVE_SPEED.copysign(tau[i]), 0.0, DRIVE_GAIN);
                d.set_motor_max_force(JointAxis::AngX, tau[i].abs());
            }
        }
        if wrench.iter().any(|v| *v != 0.0) {
            let last = &mut self.world.bodies[self.links[N - 1]];
            let p = dvec(&tcp.translation.vector);
            last.add_force_at_point(DVec3::new(wrench[0], wrench[1], wrench[2]), p, false);
            last.add_torque(DVec3::new(wrench[3], wrench[4], wrench[5]), false);
        }
        self.world.step();
        self.time_ns += self.cfg.joints.step_ns;
        self.own = self.tool.map(|_| self.read_contacts());
    }

    /// The contacts' wrench on the tool over the last step, at the TCP (base
    /// frame): the solver's total normal and tangential impulses divided by
    /// the step.
    fn read_contacts(&self) -> Vector6<f64> {
        let Some(tool) = self.tool else { return Vector6::zeros() };
        let tcp = Point3::from(ArmPlant::tcp_pose(self).translation.vector);
        let dt = self.world.integration_parameters.dt;
        let mut w = Vector6::zeros();
        for pair in self.world.narrow_phase.contact_pairs_with(tool) {
            let tool_first = pair.collider1 == tool;
            let tool_pose = *self.world.colliders[tool].position();
            for m in pair.solver_manifolds() {
                // Rapier 0.36's force direction and friction basis
                // (solver::contact_constraint): the impulses act on
                // collider 1 along −n and along the deterministic tangent
                // pair of −n.
                let d1 = -m.data.normal;
                let t1 = orthonormal_vector(d1);
                let t2 = d1.cross(t1);
                for sc in &m.data.solver_contacts {
                    let Some(pt) = m.points.get(sc.contact_id[0] as usize) else { continue };
                    let imp = &pt.data;
                    let f1 = d1 * imp.impulse + t1 * imp.tangent_impulse[0] + t2 * imp.tangent_impulse[1];
                    let f = nvec(if tool_first { f1 } else { -f1 }) / dt;
                    let local = if tool_first { pt.local_p1 } else { pt.local_p2 };
                    let p = Point3::from(nvec(tool_pose.transform_point(local)));
                    let m = (p - tcp).cross(&f);
                    w += Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z);
                }
            }
        }
        w
    }

    /// Link-side positions `q = θ + φ`, rad.
    pub fn link_position(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.dof(self.rotor_link[i]).0 + self.dof(self.arm_link[i]).0)
    }

    /// Link-side velocities, rad/s.
    pub fn link_velocity(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.dof(self.rotor_link[i]).1 + self.dof(self.arm_link[i]).1)
    }

    /// Motor-side positions `θ`, rad.
    pub fn motor_position(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.dof(self.rotor_link[i]).0)
    }

    /// Motor-side velocities, rad/s.
    pub fn motor_velocity(&self) -> SVector<f64, N> {
        SVector::from_fn(|i, _| self.dof(self.rotor_link[i]).1)
    }

    /// The pose of link `i`'s body in rapier (base frame): at `q` it is the
    /// chain's joint frame `T_i(q)`.
    pub fn link_pose(&self, i: usize) -> Isometry3<f64> {
        let p = self.world.bodies[self.links[i]].position();
        let t = nvec(p.translation);
        let r = p.rotation;
        Isometry3::from_parts(t.into(), UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(r.w, r.x, r.y, r.z)))
    }

    /// Kinetic energy of the links (`½ q̇ᵀ M(q) q̇` of the chain's bodies) and
    /// of the rotors plus the joint springs' energy, J.
    pub fn energy(&self) -> f64 {
        let q = self.link_position();
        let qd = self.link_velocity();
        let td = self.motor_velocity();
        let phi = q - self.motor_position();
        let mut e = 0.5 * (qd.transpose() * self.cfg.joints.chain.mass_matrix(&q) * qd)[0];
        for i in 0..N {
            e += 0.5
                * (self.cfg.joints.motor_inertia[i] * td[i] * td[i] + self.cfg.joints.stiffness[i] * phi[i] * phi[i]);
        }
        e
    }
}

/// Rapier 0.36's `OrthonormalBasis::orthonormal_vector` (Pixar's branchless
/// basis): the first friction direction of a contact of force direction `n`.
fn orthonormal_vector(n: DVec3) -> DVec3 {
    let sign = 1.0_f64.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    DVec3::new(b, sign + n.y * n.y * a, -n.y)
}

impl<const N: usize> ArmPlant<N> for RapierArm<N> {
    fn chain(&self) -> &Chain<f64, N> {
        &self.cfg.joints.chain
    }
    fn step_ns(&self) -> u64 {
        self.cfg.joints.step_ns
    }
    fn time_ns(&self) -> u64 {
        self.time_ns
    }
    fn link_position(&self) -> SVector<f64, N> {
        RapierArm::link_position(self)
    }
    fn link_velocity(&self) -> SVector<f64, N> {
        RapierArm::link_velocity(self)
    }
    fn motor_position(&self) -> SVector<f64, N> {
        RapierArm::motor_position(self)
    }
    fn motor_velocity(&self) -> SVector<f64, N> {
        RapierArm::motor_velocity(self)
    }
    fn step_external(&mut self, tau: &SVector<f64, N>, wrench: &Vector6<f64>, _tau_ext: &SVector<f64, N>) {
        self.step(tau, wrench);
    }
    fn own_contact(&self) -> Option<Vector6<f64>> {
        self.own
    }
}
