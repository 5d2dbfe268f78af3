//! Contact of the tool with the workpiece in 3-D: geometry through parry's
//! contact queries, materials, a polishing pad in series, Coulomb friction.
//!
//! # Geometry
//!
//! The tool is a sphere of radius `r` (Pérez-Ubeda et al. 2020 §5.1: "an aluminium probe with
//! a spherical tip"; the polishing tool is modelled the same way, its pad in
//! series) whose centre is the TCP. The workpiece is a [`Workpiece`]: a
//! plane (a half-space), a box, or a triangle mesh (an irregular part, e.g.
//! the deburring workpiece of Nemec & Zlajpah 1994 §4). [`SurfaceContact::touch`] asks
//! `parry3d_f64::query::contact` for the signed distance between the ball
//! and the shape and returns, when they overlap, the penetration depth `δ`
//! (m, > 0), the unit normal `n` out of the workpiece (pointing into the
//! tool) and the contact point on the workpiece surface. parry works on
//! glam types (`glamx::DVec3`, `DPose3`); the conversion happens here and
//! nowhere else. The f64 build of parry is used: contact depths are
//! micrometres (5 N on aluminium: 1 µm) at coordinates of tenths of metres,
//! below f32's resolution there.
//!
//! # Force
//!
//! ```text
//! F_n = max(0, k δ + c δ̇)                       unilateral spring-damper along n
//! k   = k_m k_p / (k_m + k_p)                     material and pad in series (k = k_m without a pad)
//! F_t = −μ F_n v_t / max(|v_t|, v_s)              regularised Coulomb friction
//! w   = [F_n n + F_t ;  (p − c) × F_t]           wrench on the tool at its centre c
//! ```
//!
//! `δ̇ = −n · v_p` is the approach speed of the tool's contact point `p`
//! (`v_p = v + ω × (p − c)`), `v_t = v_p − (n · v_p) n` its sliding
//! velocity. Friction is Coulomb's `μ F_n` against the sliding direction
//! once the tool slides faster than `v_s`, and linear in `v_t` below
//! (a viscous regularisation, `|F_t| = μ F_n |v_t| / v_s`): it is never
//! larger than `μ F_n`, it is continuous, and it has no static (sticking)
//! state. The normal force passes through the ball's centre, so it has no
//! moment about the TCP; friction acts at the contact point, a lever `r`
//! from it.
//!
//! # Materials (linear normal stiffness seen by a 5 mm probe)
//!
//! The stiffness of a sphere pressed into a flat is Hertz's, nonlinear:
//! `F = (4/3) E* √R δ^{3/2}`, `k = dF/dδ = (6 E*² R F)^{1/3}`. The linear
//! springs here are that stiffness at the working force of Pérez-Ubeda et al. 2020 (5 N),
//! `R = 5 mm`, rounded down for the compliance of the clamping:
//!
//! - [`Material::ALUMINIUM`]: aluminium probe on aluminium (`E` = 70 GPa,
//!   `ν` = 0.33, `E*` = 39 GPa): `k` = 6.1·10⁶ N/m at 5 N; **5·10⁶ N/m**.
//!   `μ` = 0.6: aluminium on aluminium, dry, seizes easily (Pérez-Ubeda et al. 2020 §6.1.2
//!   sees "seizing between same materials").
//! - [`Material::POLYMER`]: aluminium probe on an engineering plastic plate
//!   (POM/PMMA, `E` ≈ 3 GPa, `ν` = 0.35, `E*` = 3.3 GPa): 1.2·10⁶ N/m at
//!   5 N; **1·10⁶ N/m**. `μ` = 0.3.
//! - [`Pad::POLISHING`]: the rubber base and buffing pad of the 130 mm
//!   polishing tool (Pérez-Ubeda et al. 2020 §5.1): a soft foam layer that compresses about
//!   0.5 mm under 5 N, **1·10⁴ N/m**, in series with the material, so the
//!   polishing contact is 100–500 times softer than the probe's.
//!
//! The dampings are small (`ζ` of a few % against ~1 kg at the tool); they
//! only shorten the ringing of the contact. All values are assumptions a
//! user can replace.

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use forcectl_model::pose_error;
use nalgebra::{Isometry3, Matrix6, Point3, Unit, Vector3, Vector6};
use parry3d_f64::glamx::{DPose3, DQuat, DVec3};
use parry3d_f64::query;
use parry3d_f64::shape::{Ball, Cuboid, HalfSpace, SharedShape, TriMesh};

const CHECK: Check = Check::new("SurfaceContact");

/// A workpiece material: the normal stiffness and damping a spherical probe
/// sees, and the friction coefficient (see the module docs for the values).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Material {
    /// Normal contact stiffness `k_m`, N/m (> 0).
    pub stiffness: f64,
    /// Normal contact damping, N s/m (≥ 0).
    pub damping: f64,
    /// Coulomb friction coefficient `μ` (≥ 0).
    pub friction: f64,
}

impl Material {
    /// Aluminium: 5·10⁶ N/m, 200 N s/m, `μ` = 0.6.
    pub const ALUMINIUM: Material = Material { stiffness: 5.0e6, damping: 200.0, friction: 0.6 };
    /// A polymer plate: 1·10⁶ N/m, 100 N s/m, `μ` = 0.3.
    pub const POLYMER: Material = Material { stiffness: 1.0e6, damping: 100.0, friction: 0.3 };
}

/// A flexible polishing pad on the tool, a spring (and damper) in series
/// with the material.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pad {
    /// Pad stiffness `k_p`, N/m (> 0).
    pub stiffness: f64,
    /// Pad damping, N s/m (≥ 0); replaces the material's damping when a pad
    /// is fitted (the softer element dominates the series).
    pub damping: f64,
}

impl Pad {
    /// The polishing tool's rubber base and buffing pad: 1·10⁴ N/m, 20 N s/m.
    pub const POLISHING: Pad = Pad { stiffness: 1.0e4, damping: 20.0 };
}

/// The workpiece's shape, in the base frame.
#[derive(Clone, Debug, PartialEq)]
pub enum Workpiece {
    /// The half-space below the plane through `point` with outward unit
    /// normal `normal`.
    Plane {
        /// A point on the surface, m.
        point: Point3<f64>,
        /// Outward normal (unit).
        normal: Unit<Vector3<f64>>,
    },
    /// A box: its centre pose and half-extents (m, > 0).
    Box {
        /// Pose of the box's centre.
        pose: Isometry3<f64>,
        /// Half-extents along the box's axes, m.
        half_extents: Vector3<f64>,
    },
    /// A triangle mesh (the surface of an irregular part), vertices in the
    /// frame `pose`, triangles counter-clockwise seen from outside.
    Mesh {
        /// Pose of the mesh frame.
        pose: Isometry3<f64>,
        /// Vertices, m.
        vertices: Vec<Point3<f64>>,
        /// Vertex indices of each triangle.
        triangles: Vec<[u32; 3]>,
    },
}

impl Workpiece {
    /// The workpiece as a parry shape and its pose in the base frame (the
    /// shape [`SurfaceContact`] queries; a physics engine's collider can
    /// share it). Errors: `point` (finite), `half_extents` (per axis, > 0),
    /// `vertices`/`triangles` (finite, in range, not empty; [`Rule::Finite`]
    /// names a mesh parry refuses).
    pub fn shape(&self) -> Result<(SharedShape, DPose3), ConfigError> {
        Ok(match self {
            Workpiece::Plane { point, normal } => {
                for v in point.iter().chain(normal.iter()) {
                    CHECK.finite("point", *v)?;
                }
                (SharedShape::new(HalfSpace::new(dvec(normal))), DPose3::from_translation(dvec(&point.coords)))
            }
            Workpiece::Box { pose, half_extents } => {
                CHECK.each("half_extents", half_extents, Rule::Positive)?;
                (SharedShape::new(Cuboid::new(dvec(half_extents))), dpose(pose))
            }
            Workpiece::Mesh { pose, vertices, triangles } => {
                for p in vertices {
                    for v in p.iter() {
                        CHECK.finite("vertices", *v)?;
                    }
                }
                let n = vertices.len() as u32;
                for t in triangles {
                    for &k in t {
                        if k >= n {
                            return Err(CHECK.error("triangles", k as f64, Rule::Below(n as f64)));
                        }
                    }
                }
                let v = vertices.iter().map(|p| dvec(&p.coords)).collect();
                let mesh = TriMesh::new(v, triangles.clone())
                    .map_err(|_| CHECK.error("triangles", triangles.len() as f64, Rule::Positive))?;
                (SharedShape::new(mesh), dpose(pose))
            }
        })
    }
}

/// Configuration of a [`SurfaceContact`].
#[derive(Clone, Debug, PartialEq)]
pub struct SurfaceContactConfig {
    /// The workpiece.
    pub workpiece: Workpiece,
    /// Its material.
    pub material: Material,
    /// Radius of the spherical tool, m (> 0; the pad's surface if fitted).
    pub tool_radius: f64,
    /// An optional pad in series.
    pub pad: Option<Pad>,
    /// Friction regularisation speed `v_s`, m/s (> 0; e.g. 1 mm/s).
    pub slip_speed: f64,
}

/// Where the ball touches the workpiece.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Touch {
    /// Penetration depth `δ`, m (≥ 0).
    pub depth: f64,
    /// Unit normal out of the workpiece, into the tool.
    pub normal: Vector3<f64>,
    /// The contact point on the workpiece surface, m.
    pub point: Point3<f64>,
}

/// The contact's action on the tool at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactForce {
    /// The wrench on the tool at its centre (the TCP), base frame: force N,
    /// moment N m.
    pub wrench: Vector6<f64>,
    /// `F_n`, N (≥ 0).
    pub normal_force: f64,
    /// The friction force `F_t`, N (tangential).
    pub friction: Vector3<f64>,
    /// The geometry, if in contact.
    pub touch: Option<Touch>,
}

/// What the tool touches: anything that turns the TCP's pose and twist into
/// a wrench on the tool (at the TCP, base frame).
pub trait Environment {
    /// The wrench on the tool at the TCP pose `tcp` moving with `twist`
    /// (`[v; ω]`, base frame).
    fn wrench(&mut self, tcp: &Isometry3<f64>, twist: &Vector6<f64>) -> Vector6<f64>;
}

/// The ball-on-workpiece contact (see the [module docs](self)).
///
/// ```
/// use forcectl_sim::env::geometry::{Material, SurfaceContact, SurfaceContactConfig, Workpiece};
/// use nalgebra::{Point3, Vector3};
/// let floor = Workpiece::Plane { point: Point3::origin(), normal: Vector3::z_axis() };
/// let cfg = SurfaceContactConfig {
///     workpiece: floor,
///     material: Material::ALUMINIUM,
///     tool_radius: 0.005,
///     pad: None,
///     slip_speed: 1e-3,
/// };
/// let mut c = SurfaceContact::new(cfg).unwrap();
/// // The ball's centre 1 µm below touching: 5e6 N/m × 1e-6 m = 5 N up.
/// let f = c.force(&Point3::new(0.1, 0.2, 0.005 - 1e-6), &Vector3::zeros(), &Vector3::zeros());
/// assert!((f.normal_force - 5.0).abs() < 1e-6);
/// assert!((f.wrench[2] - 5.0).abs() < 1e-6);
/// ```
pub struct SurfaceContact {
    cfg: SurfaceContactConfig,
    shape: SharedShape,
    pose: DPose3,
    ball: Ball,
    stiffness: f64,
    damping: f64,
}

impl core::fmt::Debug for SurfaceContact {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("SurfaceContact").field("cfg", &self.cfg).field("stiffness", &self.stiffness).finish()
    }
}

/// A nalgebra vector as parry's glam vector.
pub fn dvec(v: &Vector3<f64>) -> DVec3 {
    DVec3::new(v.x, v.y, v.z)
}

/// A parry glam vector as a nalgebra vector.
pub fn nvec(v: DVec3) -> Vector3<f64> {
    Vector3::new(v.x, v.y, v.z)
}

/// A nalgebra isometry as parry's glam pose.
pub fn dpose(p: &Isometry3<f64>) -> DPose3 {
    let q = p.rotation.quaternion();
    DPose3::from_parts(dvec(&p.translation.vector), DQuat::from_xyzw(q.i, q.j, q.k, q.w))
}

impl SurfaceContact {
    /// Validates the configuration and builds the parry shape. Errors:
    /// `tool_radius`, `slip_speed`, `material.*`, `pad.*`, `half_extents`
    /// (per axis, > 0), `vertices`/`triangles` (finite, in range, not empty;
    /// [`Rule::Finite`] names a mesh parry refuses).
    pub fn new(cfg: SurfaceContactConfig) -> Result<Self, ConfigError> {
        CHECK.positive("tool_radius", cfg.tool_radius)?;
        CHECK.positive("slip_speed", cfg.slip_speed)?;
        CHECK.positive("material.stiffness", cfg.material.stiffness)?;
        CHECK.non_negative("material.damping", cfg.material.damping)?;
        CHECK.non_negative("material.friction", cfg.material.friction)?;
        let (stiffness, damping) = match cfg.pad {
            None => (cfg.material.stiffness, cfg.material.damping),
            Some(p) => {
                CHECK.positive("pad.stiffness", p.stiffness)?;
                CHECK.non_negative("pad.damping", p.damping)?;
                (series(cfg.material.stiffness, p.stiffness), p.damping)
            }
        };
        let (shape, pose) = cfg.workpiece.shape()?;
        let ball = Ball::new(cfg.tool_radius);
        Ok(Self { cfg, shape, pose, ball, stiffness, damping })
    }

    /// The configuration.
    pub fn config(&self) -> &SurfaceContactConfig {
        &self.cfg
    }

    /// The normal stiffness in force, `k_m k_p/(k_m + k_p)` with a pad, `k_m`
    /// without, N/m.
    pub fn stiffness(&self) -> f64 {
        self.stiffness
    }

    /// The geometry of the contact of the ball centred at `center`, if the
    /// ball overlaps the workpiece (`None` when apart or just touching).
    pub fn touch(&self, center: &Point3<f64>) -> Option<Touch> {
        let ball_pose = DPose3::from_translation(dvec(&center.coords));
        let c = query::contact(&self.pose, &*self.shape, &ball_pose, &self.ball, 0.0).ok().flatten()?;
        (c.dist < 0.0).then(|| Touch { depth: -c.dist, normal: nvec(c.normal1), point: Point3::from(nvec(c.point1)) })
    }

    /// The contact force on the ball centred at `center`, moving with linear
    /// velocity `velocity` and angular velocity `omega` (see the module docs).
    pub fn force(&self, center: &Point3<f64>, velocity: &Vector3<f64>, omega: &Vector3<f64>) -> ContactForce {
        let none =
            ContactForce { wrench: Vector6::zeros(), normal_force: 0.0, friction: Vector3::zeros(), touch: None };
        let Some(t) = self.touch(center) else { return none };
        let n = t.normal;
        let lever = t.point - center;
        let vp = velocity + omega.cross(&lever);
        let approach = -n.dot(&vp);
        let fn_ = (self.stiffness * t.depth + self.damping * approach).max(0.0);
        let vt = vp - n * n.dot(&vp);
        let speed = vt.norm();
        let friction = if speed > 0.0 {
            -vt * (self.cfg.material.friction * fn_ / speed.max(self.cfg.slip_speed))
        } else {
            Vector3::zeros()
        };
        let force = n * fn_ + friction;
        let moment = lever.cross(&friction);
        ContactForce {
            wrench: Vector6::new(force.x, force.y, force.z, moment.x, moment.y, moment.z),
            normal_force: fn_,
            friction,
            touch: Some(t),
        }
    }
}

impl Environment for SurfaceContact {
    fn wrench(&mut self, tcp: &Isometry3<f64>, twist: &Vector6<f64>) -> Vector6<f64> {
        let v = Vector3::new(twist[0], twist[1], twist[2]);
        let w = Vector3::new(twist[3], twist[4], twist[5]);
        self.force(&Point3::from(tcp.translation.vector), &v, &w).wrench
    }
}

/// Two springs in series, `a b/(a + b)`.
pub fn series(a: f64, b: f64) -> f64 {
    a * b / (a + b)
}

/// The environment of Pérez-Ubeda et al.'s analysis, eq. 5 as printed: a linear,
/// bilateral 6-D spring `f = K_e (x − x_e)`, with `f` the wrench the tool
/// exerts on it and `x − x_e` the pose error of the TCP from the rest pose
/// `x_e` ([`pose_error`]: translation, then rotation vector). The wrench on
/// the tool is `−f`. It is the model of a compliant fixture the tool is
/// held in (all six directions resist), the only environment in which
/// Tables 2–4 hold as printed for every selection `S_f`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearSpring {
    /// `K_e`, 6×6 symmetric (N/m, N/rad, N m/m, N m/rad blocks).
    pub stiffness: Matrix6<f64>,
    /// `x_e`: the rest pose.
    pub rest: Isometry3<f64>,
}

impl Environment for LinearSpring {
    fn wrench(&mut self, tcp: &Isometry3<f64>, _twist: &Vector6<f64>) -> Vector6<f64> {
        -(self.stiffness * pose_error(&self.rest, tcp))
    }
}
