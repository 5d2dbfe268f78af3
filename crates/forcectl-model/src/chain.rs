//! The fixed-size serial chain: joints, the bodies they carry, a tool centre
//! point; forward kinematics, the geometric Jacobian and its derivative, and
//! the joint-space inertia matrix.
//!
//! ## Frames
//!
//! Joint `i`'s frame moves with the body `i` it carries. With `q` the joint
//! positions,
//!
//! ```text
//! T_0(q) = O_0 · X_0(q_0),   T_i(q) = T_{i-1}(q) · O_i · X_i(q_i),   T_tcp(q) = T_{N-1}(q) · T_tip · T_tcp
//! ```
//!
//! where `O_i` is the joint's fixed origin (relative to the previous joint's
//! frame, or to the base for `i = 0`), `X_i(q_i)` its motion (a rotation by
//! `q_i` rad about the axis, or a translation by `q_i` m along it, the axis
//! given in joint `i`'s frame), `T_tip` the fixed transform from the last
//! joint's frame to the tip link (the flange) and `T_tcp` the tool offset
//! from the flange to the tool centre point. A URDF's fixed joints are folded
//! into these transforms (see [`crate::urdf`]).
//!
//! ## Jacobian
//!
//! The geometric Jacobian `J(q)` (6×N) maps joint velocities to the TCP's
//! linear velocity (rows 0–2) and angular velocity (rows 3–5), both in the
//! base frame: `[v; ω] = J q̇` (Pérez-Ubeda et al. 2020 eq. 3). Its transpose maps a wrench
//! `[f; m]` at the TCP (moment about the TCP, base frame) to joint torques,
//! `τ = Jᵀ [f; m]` (Pérez-Ubeda et al. 2020 eq. 4). Column `i`, with `z_i` joint `i`'s axis
//! and `p_i` its origin in the base frame and `p` the TCP:
//!
//! ```text
//! revolute:  [ z_i × (p - p_i) ; z_i ]        prismatic:  [ z_i ; 0 ]
//! ```

use core::fmt;

use nalgebra::{
    Isometry3, Matrix3, Point3, Quaternion, RealField, SMatrix, SVector, Scalar, Translation3, Unit, UnitQuaternion,
    Vector3,
};

use crate::c;

/// What a joint's coordinate moves.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// Rotation about the axis; the coordinate is in rad.
    Revolute,
    /// Translation along the axis; the coordinate is in m.
    Prismatic,
}

/// Joint limits: position range, speed and effort (rad or m, rad/s or m/s,
/// N m or N). Infinite values mean "no limit".
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Limits<T> {
    /// Lowest position.
    pub lower: T,
    /// Highest position; `lower <= upper`.
    pub upper: T,
    /// Largest speed magnitude (>= 0).
    pub velocity: T,
    /// Largest torque or force magnitude (>= 0).
    pub effort: T,
}

impl<T: RealField + Copy> Limits<T> {
    /// No limits at all: every bound infinite.
    pub fn unlimited() -> Self {
        let inf = c::<T>(f64::INFINITY);
        Self { lower: -inf, upper: inf, velocity: inf, effort: inf }
    }

    /// Whether `q` lies in `[lower, upper]` (false for NaN).
    pub fn contains(&self, q: T) -> bool {
        q >= self.lower && q <= self.upper
    }
}

/// One movable joint: its kind, fixed origin, axis and limits.
#[derive(Clone, Copy, Debug)]
pub struct Joint<T: Scalar> {
    /// Revolute or prismatic.
    pub kind: JointKind,
    /// Pose of this joint's frame (at zero joint position) in the previous
    /// joint's frame, or in the base frame for the first joint.
    pub origin: Isometry3<T>,
    /// The joint axis in this joint's own frame.
    pub axis: Unit<Vector3<T>>,
    /// Position, speed and effort limits.
    pub limits: Limits<T>,
}

impl<T: RealField + Copy> Joint<T> {
    /// The joint's motion `X(q)`: rotation by `q` rad about the axis, or
    /// translation by `q` m along it.
    #[inline]
    pub fn motion(&self, q: T) -> Isometry3<T> {
        match self.kind {
            JointKind::Revolute => {
                Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&self.axis, q))
            }
            JointKind::Prismatic => {
                Isometry3::from_parts(Translation3::from(self.axis.into_inner() * q), UnitQuaternion::identity())
            }
        }
    }
}

/// Mass properties of a rigid body, expressed in some frame: mass (kg),
/// centre of mass (m) and the inertia tensor about the centre of mass, with
/// the axes of that frame (kg m²).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkInertia<T: Scalar> {
    /// Mass in kg (>= 0).
    pub mass: T,
    /// Centre of mass in the frame, m.
    pub com: Vector3<T>,
    /// Inertia tensor about the centre of mass, axes of the frame, kg m².
    pub inertia: Matrix3<T>,
}

impl<T: RealField + Copy> LinkInertia<T> {
    /// A massless body.
    pub fn zero() -> Self {
        Self { mass: T::zero(), com: Vector3::zeros(), inertia: Matrix3::zeros() }
    }

    /// The same body expressed in the frame in which `pose` is the pose of
    /// the body's current frame: `com' = pose · com`, `I' = R I Rᵀ`.
    pub fn transformed(&self, pose: &Isometry3<T>) -> Self {
        let r = pose.rotation.to_rotation_matrix();
        let r = r.matrix();
        Self { mass: self.mass, com: (pose * Point3::from(self.com)).coords, inertia: r * self.inertia * r.transpose() }
    }

    /// Whether the body is physically possible: a finite, non-negative mass,
    /// a finite centre of mass and a physical inertia tensor (see
    /// [`ChainRule::PhysicalInertia`]). On failure, the field (`mass`, `com`
    /// or `inertia`) and the rule.
    pub fn check(&self) -> Result<(), (&'static str, ChainRule)> {
        if !self.mass.is_finite() || self.mass < T::zero() {
            return Err(("mass", ChainRule::NonNegative));
        }
        if !self.com.iter().all(|v| v.is_finite()) {
            return Err(("com", ChainRule::Finite));
        }
        if !physical_inertia(&self.inertia) {
            return Err(("inertia", ChainRule::PhysicalInertia));
        }
        Ok(())
    }

    /// Two bodies in the same frame, rigidly joined: masses add, the centre
    /// of mass is the mass-weighted mean, and each inertia is moved to the
    /// common centre of mass by the parallel-axis theorem,
    /// `I = Σ I_k + m_k (|d_k|² E − d_k d_kᵀ)`, `d_k = com_k − com`.
    pub fn combined(&self, other: &Self) -> Self {
        let mass = self.mass + other.mass;
        let com = if mass > T::zero() { (self.com * self.mass + other.com * other.mass) / mass } else { self.com };
        let shift = |b: &Self| {
            let d = b.com - com;
            (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * b.mass
        };
        Self { mass, com, inertia: self.inertia + other.inertia + shift(self) + shift(other) }
    }
}

/// What made [`Chain::new`] refuse its input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ChainRule {
    /// Must be neither NaN nor infinite.
    Finite,
    /// Must be a unit vector (finite, norm 1 within 1e-6).
    UnitAxis,
    /// `lower` must not exceed `upper`, neither NaN.
    Ordered,
    /// Must be greater than or equal to zero (and not NaN).
    NonNegative,
    /// Must be a physically possible inertia tensor about the centre of mass:
    /// symmetric, with principal moments that are non-negative and obey the
    /// triangle inequality (`I_a + I_b >= I_c`).
    PhysicalInertia,
}

/// A chain description that [`Chain::new`] refused: which joint (or the tip
/// or TCP transform), which field, which rule.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ChainError {
    /// Index of the joint (and of the body it carries), from the base; `None`
    /// for the chain-level `tip` and `tcp` transforms.
    pub joint: Option<usize>,
    /// The field: `origin`, `axis`, `limits.lower`, `limits.upper`,
    /// `limits.velocity`, `limits.effort`, `mass`, `com`, `inertia`, `tip`
    /// or `tcp`.
    pub field: &'static str,
    /// The rule it broke.
    pub rule: ChainRule,
}

impl fmt::Display for ChainRule {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ChainRule::Finite => "must be finite",
            ChainRule::UnitAxis => "must be a finite, non-zero axis",
            ChainRule::Ordered => "must satisfy lower <= upper",
            ChainRule::NonNegative => "must be >= 0",
            ChainRule::PhysicalInertia => {
                "must be symmetric with non-negative principal moments obeying the triangle inequality"
            }
        })
    }
}

impl fmt::Display for ChainError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.joint {
            Some(i) => write!(f, "joint {i}: `{}` {}", self.field, self.rule),
            None => write!(f, "`{}` {}", self.field, self.rule),
        }
    }
}

impl core::error::Error for ChainError {}

/// The pose of every joint frame and of the TCP, in the base frame, at one
/// joint position (see the module docs for the frame convention).
#[derive(Clone, Copy, Debug)]
pub struct Frames<T: Scalar, const N: usize> {
    /// `T_i(q)`: joint `i`'s frame, after its motion, in the base frame.
    pub joints: [Isometry3<T>; N],
    /// The tip link (flange) in the base frame.
    pub tip: Isometry3<T>,
    /// The tool centre point in the base frame.
    pub tcp: Isometry3<T>,
}

/// A serial chain of `N` movable joints with the bodies they carry and a tool
/// centre point.
///
/// Built with [`Chain::new`], which validates everything once; afterwards no
/// method can fail or panic, and none allocates.
///
/// ```
/// use forcectl_model::{Chain, Joint, JointKind, Limits, LinkInertia};
/// use nalgebra::{Isometry3, Vector2, Vector3};
///
/// // A planar two-link arm in the x-y plane, links 0.3 m and 0.2 m.
/// let joint = |x: f64| Joint {
///     kind: JointKind::Revolute,
///     origin: Isometry3::translation(x, 0.0, 0.0),
///     axis: Vector3::z_axis(),
///     limits: Limits::unlimited(),
/// };
/// let chain = Chain::new([joint(0.0), joint(0.3)], [LinkInertia::zero(); 2], Isometry3::translation(0.2, 0.0, 0.0))
///     .unwrap();
/// let q = Vector2::new(core::f64::consts::FRAC_PI_2, -core::f64::consts::FRAC_PI_2);
/// let p = chain.fk(&q).translation.vector;
/// assert!((p - Vector3::new(0.2, 0.3, 0.0)).norm() < 1e-15);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Chain<T: Scalar, const N: usize> {
    joints: [Joint<T>; N],
    links: [LinkInertia<T>; N],
    tip: Isometry3<T>,
    tcp: Isometry3<T>,
}

/// NaN is the one value not comparable to itself.
fn is_nan<T: PartialOrd>(x: &T) -> bool {
    x.partial_cmp(x).is_none()
}

fn iso_finite<T: RealField + Copy>(x: &Isometry3<T>) -> bool {
    x.translation.vector.iter().chain(x.rotation.coords.iter()).all(|v| v.is_finite())
}

/// Whether `inertia` (about the centre of mass) is physically possible.
///
/// A tensor `I` is the inertia of some mass distribution exactly when
/// `Σ = ½ tr(I) E − I` (the distribution's second moment `∫ ρ r rᵀ`) is
/// positive semi-definite; that also makes `I` itself positive semi-definite
/// and its principal moments obey the triangle inequality. Checked by the
/// principal minors of `Σ + ε E`, `ε = 1e-6 tr(I)`: no iteration.
fn physical_inertia<T: RealField + Copy>(inertia: &Matrix3<T>) -> bool {
    if !inertia.iter().all(|v| v.is_finite()) {
        return false;
    }
    let trace = inertia.trace();
    if trace < T::zero() {
        return false;
    }
    let eps = trace * c::<T>(1e-6);
    if (inertia - inertia.transpose()).iter().any(|v| v.abs() > eps) {
        return false;
    }
    let s = Matrix3::identity() * (trace * c::<T>(0.5) + eps) - inertia;
    let minor2 = |a: usize, b: usize| s[(a, a)] * s[(b, b)] - s[(a, b)] * s[(b, a)];
    let tol2 = eps * eps * c::<T>(-1.0);
    (0..3).all(|k| s[(k, k)] >= T::zero())
        && minor2(0, 1) >= tol2
        && minor2(0, 2) >= tol2
        && minor2(1, 2) >= tol2
        && s.determinant() >= tol2 * eps
}

impl<T: RealField + Copy, const N: usize> Chain<T, N> {
    /// Validates and builds a chain: joint `i` carries `links[i]` (expressed
    /// in joint `i`'s frame); `tip` is the flange in the last joint's frame.
    /// The TCP starts at the flange (see [`Chain::with_tcp`]).
    ///
    /// Errors: a non-finite origin, an axis that is not a unit vector,
    /// `lower > upper` or a NaN limit, a negative speed or effort limit, a
    /// negative or non-finite mass, a non-finite centre of mass, an
    /// unphysical inertia tensor, a non-finite tip.
    pub fn new(joints: [Joint<T>; N], links: [LinkInertia<T>; N], tip: Isometry3<T>) -> Result<Self, ChainError> {
        const { assert!(N > 0, "a chain has at least one joint") };
        for (i, (j, b)) in joints.iter().zip(links.iter()).enumerate() {
            let err = |field, rule| Err(ChainError { joint: Some(i), field, rule });
            if !iso_finite(&j.origin) {
                return err("origin", ChainRule::Finite);
            }
            let n = j.axis.norm();
            if !n.is_finite() || (n - T::one()).abs() > c(1e-6) {
                return err("axis", ChainRule::UnitAxis);
            }
            let l = &j.limits;
            if is_nan(&l.lower) {
                return err("limits.lower", ChainRule::Ordered);
            }
            if is_nan(&l.upper) || l.lower > l.upper {
                return err("limits.upper", ChainRule::Ordered);
            }
            if is_nan(&l.velocity) || l.velocity < T::zero() {
                return err("limits.velocity", ChainRule::NonNegative);
            }
            if is_nan(&l.effort) || l.effort < T::zero() {
                return err("limits.effort", ChainRule::NonNegative);
            }
            if let Err((field, rule)) = b.check() {
                return err(field, rule);
            }
        }
        if !iso_finite(&tip) {
            return Err(ChainError { joint: None, field: "tip", rule: ChainRule::Finite });
        }
        Ok(Self { joints, links, tip, tcp: Isometry3::identity() })
    }

    /// The same chain with the tool centre point at `tcp` in the flange
    /// frame (replacing any previous TCP). Errors if `tcp` is not finite.
    pub fn with_tcp(mut self, tcp: Isometry3<T>) -> Result<Self, ChainError> {
        if !iso_finite(&tcp) {
            return Err(ChainError { joint: None, field: "tcp", rule: ChainRule::Finite });
        }
        self.tcp = tcp;
        Ok(self)
    }

    /// The joints, from the base.
    pub fn joints(&self) -> &[Joint<T>; N] {
        &self.joints
    }

    /// The body each joint carries, in that joint's frame.
    pub fn links(&self) -> &[LinkInertia<T>; N] {
        &self.links
    }

    /// The flange in the last joint's frame.
    pub fn tip(&self) -> &Isometry3<T> {
        &self.tip
    }

    /// The tool centre point in the flange frame.
    pub fn tcp(&self) -> &Isometry3<T> {
        &self.tcp
    }

    /// Lower position limits of all joints.
    pub fn lower_limits(&self) -> SVector<T, N> {
        SVector::from_fn(|i, _| self.joints[i].limits.lower)
    }

    /// Upper position limits of all joints.
    pub fn upper_limits(&self) -> SVector<T, N> {
        SVector::from_fn(|i, _| self.joints[i].limits.upper)
    }

    /// Whether every joint position lies within its limits (false for NaN).
    pub fn within_limits(&self, q: &SVector<T, N>) -> bool {
        self.joints.iter().zip(q.iter()).all(|(j, &qi)| j.limits.contains(qi))
    }

    /// The pose of every joint frame, the flange and the TCP at `q`.
    pub fn frames(&self, q: &SVector<T, N>) -> Frames<T, N> {
        let mut t = Isometry3::identity();
        let mut joints = [Isometry3::identity(); N];
        for i in 0..N {
            let j = &self.joints[i];
            t = t * j.origin * j.motion(q[i]);
            joints[i] = t;
        }
        let tip = t * self.tip;
        Frames { joints, tip, tcp: tip * self.tcp }
    }

    /// Forward kinematics: the TCP's pose in the base frame at `q`.
    pub fn fk(&self, q: &SVector<T, N>) -> Isometry3<T> {
        self.frames(q).tcp
    }

    /// Forward kinematics of the flange (the tip link, without the TCP
    /// offset) in the base frame at `q`.
    pub fn fk_tip(&self, q: &SVector<T, N>) -> Isometry3<T> {
        self.frames(q).tip
    }

    /// Joint `j`'s axis in the base frame.
    fn axis_in_base(&self, f: &Frames<T, N>, j: usize) -> Vector3<T> {
        f.joints[j].rotation * self.joints[j].axis.into_inner()
    }

    /// The geometric Jacobian of the point `point` (base frame) rigidly
    /// attached to body `body`: columns `j <= body` as in the module docs,
    /// columns `j > body` zero (those joints do not move the point). A
    /// `body >= N` is taken as the last body.
    pub fn point_jacobian(&self, f: &Frames<T, N>, point: &Point3<T>, body: usize) -> SMatrix<T, 6, N> {
        let mut jac = SMatrix::<T, 6, N>::zeros();
        for j in 0..N.min(body.saturating_add(1)) {
            let z = self.axis_in_base(f, j);
            let (lin, ang) = match self.joints[j].kind {
                JointKind::Revolute => (z.cross(&(point.coords - f.joints[j].translation.vector)), z),
                JointKind::Prismatic => (z, Vector3::zeros()),
            };
            jac.fixed_view_mut::<3, 1>(0, j).copy_from(&lin);
            jac.fixed_view_mut::<3, 1>(3, j).copy_from(&ang);
        }
        jac
    }

    /// The geometric Jacobian at the TCP from precomputed frames.
    pub fn jacobian_of(&self, f: &Frames<T, N>) -> SMatrix<T, 6, N> {
        self.point_jacobian(f, &Point3::from(f.tcp.translation.vector), N)
    }

    /// The geometric Jacobian `J(q)` at the TCP (6×N, linear rows then
    /// angular rows, base frame; Pérez-Ubeda et al. 2020 eq. 3–4).
    pub fn jacobian(&self, q: &SVector<T, N>) -> SMatrix<T, 6, N> {
        self.jacobian_of(&self.frames(q))
    }

    /// The partial derivatives `∂J/∂q_n`, `n = 0..N`, of the TCP Jacobian,
    /// analytically. With `J_i = [v_i; w_i]` the columns of `J` (and
    /// `w_n = 0` for a prismatic joint):
    ///
    /// ```text
    /// ∂J_i/∂q_n = [ w_n × v_i ; w_n × w_i ]   for n < i   (joint n turns column i rigidly)
    /// ∂J_i/∂q_n = [ w_i × v_n ; 0 ]           for n >= i  (joint n only moves the TCP)
    /// ```
    ///
    /// Used for the geometric stiffness `K_g` of Pérez-Ubeda et al. 2020 eq. 14
    /// ([`crate::stiffness::geometric_stiffness`]).
    pub fn jacobian_derivative(&self, q: &SVector<T, N>) -> [SMatrix<T, 6, N>; N] {
        let jac = self.jacobian(q);
        let col = |i: usize| -> (Vector3<T>, Vector3<T>) {
            (jac.fixed_view::<3, 1>(0, i).into_owned(), jac.fixed_view::<3, 1>(3, i).into_owned())
        };
        let mut out = [SMatrix::<T, 6, N>::zeros(); N];
        for (n, d) in out.iter_mut().enumerate() {
            let (vn, wn) = col(n);
            for i in 0..N {
                let (vi, wi) = col(i);
                let (lin, ang) = if n < i { (wn.cross(&vi), wn.cross(&wi)) } else { (wi.cross(&vn), Vector3::zeros()) };
                d.fixed_view_mut::<3, 1>(0, i).copy_from(&lin);
                d.fixed_view_mut::<3, 1>(3, i).copy_from(&ang);
            }
        }
        out
    }

    /// The joint-space inertia matrix of the links (Pérez-Ubeda et al. 2020 eq. 1's `M(q)`,
    /// Nemec & Zlajpah 1994 eq. 10's link part of `H(q)`), from the Jacobians of the
    /// bodies' centres of mass:
    ///
    /// ```text
    /// M(q) = Σ_i  m_i J_v,iᵀ J_v,i  +  J_w,iᵀ (R_i I_i R_iᵀ) J_w,i
    /// ```
    ///
    /// `J_v,i`, `J_w,i` are the linear and angular rows of
    /// [`Chain::point_jacobian`] at body `i`'s centre of mass, `R_i` joint
    /// `i`'s orientation. Rotor inertias are not included (Pérez-Ubeda et al. 2020 keeps them
    /// apart, as `B` in eq. 2). The kinetic energy of the links is
    /// `½ q̇ᵀ M(q) q̇`. Symmetric positive semi-definite; positive definite
    /// when every joint moves some mass. For the decoupled low-speed models
    /// (Nemec & Zlajpah 1994 eq. 11, Pérez-Ubeda et al. 2020 §4) take its diagonal at the working pose,
    /// [`Chain::diagonal_inertia`].
    pub fn mass_matrix(&self, q: &SVector<T, N>) -> SMatrix<T, N, N> {
        let f = self.frames(q);
        let mut m = SMatrix::<T, N, N>::zeros();
        for (i, body) in self.links.iter().enumerate() {
            let pose = &f.joints[i];
            let com = pose * Point3::from(body.com);
            let jac = self.point_jacobian(&f, &com, i);
            let jv = jac.fixed_rows::<3>(0);
            let jw = jac.fixed_rows::<3>(3);
            let r = pose.rotation.to_rotation_matrix();
            let r = r.matrix();
            let inertia = r * body.inertia * r.transpose();
            m += jv.transpose() * jv * body.mass + jw.transpose() * (inertia * jw);
        }
        m
    }

    /// The diagonal of [`Chain::mass_matrix`] at `q`: each joint's link-side
    /// inertia with the others held still (kg m² or kg), the "constant,
    /// diagonal inertia at the working pose" of Nemec & Zlajpah 1994 eq. 11 and Pérez-Ubeda et al. 2020 §4.
    pub fn diagonal_inertia(&self, q: &SVector<T, N>) -> SVector<T, N> {
        self.mass_matrix(q).diagonal()
    }

    /// The chain in another scalar type (e.g. `f64` → `f32` for firmware),
    /// every number converted by `nalgebra::convert` (rounded to nearest).
    pub fn cast<U>(&self) -> Chain<U, N>
    where
        U: RealField + Copy + simba::scalar::SupersetOf<T>,
    {
        let iso = |x: &Isometry3<T>| -> Isometry3<U> {
            Isometry3::from_parts(
                Translation3::from(x.translation.vector.map(nalgebra::convert::<T, U>)),
                UnitQuaternion::new_normalize(Quaternion::from(x.rotation.coords.map(nalgebra::convert::<T, U>))),
            )
        };
        let cv = nalgebra::convert::<T, U>;
        Chain {
            joints: core::array::from_fn(|i| {
                let j = &self.joints[i];
                Joint {
                    kind: j.kind,
                    origin: iso(&j.origin),
                    axis: Unit::new_normalize(j.axis.into_inner().map(cv)),
                    limits: Limits {
                        lower: cv(j.limits.lower),
                        upper: cv(j.limits.upper),
                        velocity: cv(j.limits.velocity),
                        effort: cv(j.limits.effort),
                    },
                }
            }),
            links: core::array::from_fn(|i| {
                let b = &self.links[i];
                LinkInertia { mass: cv(b.mass), com: b.com.map(cv), inertia: b.inertia.map(cv) }
            }),
            tip: iso(&self.tip),
            tcp: iso(&self.tcp),
        }
    }
}
