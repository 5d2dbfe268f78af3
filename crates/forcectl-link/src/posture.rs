//! Keeping the commanded posture inside the arm's joint limits and away from
//! singular poses, before a correction leaves.
//!
//! A robot that is commanded beyond a joint limit or through a singular pose
//! raises a protective stop; the link stops first, with a named fault
//! ([`Fault::JointLimit`], [`Fault::Singular`]), after slowing down on the
//! way there. The guard follows the commanded joint positions `q` (the
//! robot's measured joints when the link starts), from the arm's URDF chain
//! (`forcectl_model`, flange at the chain's tip link):
//!
//! ```text
//! e   = pose_error(B · T_flange(q), target)        the step, base frame (6)
//! Δq  = J_B(q)⁻¹ e                                  J_B: the flange Jacobian in the robot's base frame
//! s   = min(1, d_i / joint_slow  for each joint i moving towards a limit d_i away,
//!             w(q) / manipulability_slow   if the step lowers w)
//! q'  = q + s Δq,   the step sent: s e
//! ```
//!
//! with `B` the robot's base in the model's (the measured flange times the
//! model's flange at the measured joints, inverse, taken once at the start;
//! the identity when the URDF is the robot's) and `w(q) = sqrt(det(J Jᵀ))`
//! the manipulability of Yoshikawa (1985), `|det J|` for six joints, m³. The
//! error `e` is taken from the model's flange at `q` rather than from the
//! pose commanded last, so the linearisation's residual is corrected each
//! cycle instead of accumulating.
//!
//! The scale falls linearly towards zero at the limit itself (or at `w = 0`),
//! so the speed towards a limit decays geometrically and the posture
//! reaches the stop margin in a bounded number of cycles: a step that would
//! put a joint closer than `joint_stop` to a limit it moves towards, or the
//! manipulability below `manipulability_stop` while falling, is not sent;
//! the link stops with the fault. A step through a singular pose (where
//! `det J` changes sign) stops it too, however large `w` is on the other
//! side. Steps away from a limit or towards larger manipulability are never
//! slowed.

use nalgebra::{Isometry3, Matrix3, Point3, SMatrix, SVector};

use forcectl_model::Chain;
use forcectl_model::ik::pose_error;

use crate::link::Fault;
use crate::{ConfigError, pose};

/// The margins of the guard (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PostureConfig {
    /// Within this of a joint limit, steps towards it slow down, rad (m for
    /// a prismatic joint).
    pub joint_slow: f64,
    /// A step that would bring a joint within this of a limit it moves
    /// towards stops the link, rad (m); `0 < joint_stop < joint_slow`.
    pub joint_stop: f64,
    /// Below this manipulability steps that lower it slow down, m³.
    pub manipulability_slow: f64,
    /// A step to a pose of lower manipulability than this (and falling)
    /// stops the link, m³; `0 < manipulability_stop < manipulability_slow`.
    pub manipulability_stop: f64,
}

impl Default for PostureConfig {
    /// Slow within 10° of a limit, stop at 2°; slow below a manipulability
    /// of 2e-3 m³, stop below 5e-4 m³ (for arms of 0.2 to 0.5 m links: the
    /// RIKO 106 at the deburring cell's start has 1.1e-1 m³, the UR3 at the
    /// polishing cell's 1.4e-2 m³; the UR3 stops about 2° before its elbow
    /// is straight).
    fn default() -> Self {
        Self {
            joint_slow: 10f64.to_radians(),
            joint_stop: 2f64.to_radians(),
            manipulability_slow: 2e-3,
            manipulability_stop: 5e-4,
        }
    }
}

impl PostureConfig {
    /// Checks every field, and that each joint of `chain` has room between
    /// its stop margins.
    pub fn check(&self, chain: &Chain<f64, 6>) -> Result<(), ConfigError> {
        let positive = |name, v: f64| {
            if v.is_finite() && v > 0.0 {
                Ok(())
            } else {
                Err(ConfigError::new(name, &v.to_string(), "a finite number > 0"))
            }
        };
        positive("posture.joint_stop", self.joint_stop)?;
        positive("posture.manipulability_stop", self.manipulability_stop)?;
        if !(self.joint_slow.is_finite() && self.joint_slow > self.joint_stop) {
            return Err(ConfigError::new(
                "posture.joint_slow",
                &self.joint_slow.to_string(),
                "a finite number > posture.joint_stop",
            ));
        }
        if !(self.manipulability_slow.is_finite() && self.manipulability_slow > self.manipulability_stop) {
            return Err(ConfigError::new(
                "posture.manipulability_slow",
                &self.manipulability_slow.to_string(),
                "a finite number > posture.manipulability_stop",
            ));
        }
        for j in chain.joints() {
            if j.limits.upper - j.limits.lower <= 2.0 * self.joint_stop {
                return Err(ConfigError::new(
                    "posture.joint_stop",
                    &self.joint_stop.to_string(),
                    "less than half of every joint's range (a joint of the arm has no room between its margins)",
                ));
            }
        }
        Ok(())
    }
}

/// What the guard let through of one step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Admitted {
    /// The scale applied to the step, (0, 1].
    pub scale: f64,
    /// The flange pose to command: the step from the commanded pose to the
    /// target, scaled.
    pub target: Isometry3<f64>,
    /// The commanded joints before the step, rad.
    pub from: [f64; 6],
    /// The commanded joints after it, rad.
    pub to: [f64; 6],
    /// The manipulability after it, m³.
    pub manipulability: f64,
}

/// The guard (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct PostureGuard {
    chain: Chain<f64, 6>,
    cfg: PostureConfig,
    /// The robot's base in the model's base frame (`B`).
    base: Isometry3<f64>,
    q: SVector<f64, 6>,
    started: bool,
    closest: (usize, f64),
    lowest: f64,
}

/// `det J` of a six-joint Jacobian: its magnitude is Yoshikawa's
/// `sqrt(det(J Jᵀ))`, its sign changes where a step crosses a singular pose.
fn det(j: &SMatrix<f64, 6, 6>) -> f64 {
    j.determinant()
}

impl PostureGuard {
    /// A guard for the arm `chain` (the flange is its tip link) with the
    /// margins `cfg`, checked.
    pub fn new(chain: Chain<f64, 6>, cfg: PostureConfig) -> Result<Self, ConfigError> {
        cfg.check(&chain)?;
        Ok(Self {
            chain,
            cfg,
            base: Isometry3::identity(),
            q: SVector::zeros(),
            started: false,
            closest: (0, f64::INFINITY),
            lowest: f64::INFINITY,
        })
    }

    /// The margins.
    pub fn config(&self) -> &PostureConfig {
        &self.cfg
    }

    /// The commanded joints, rad.
    pub fn joints(&self) -> [f64; 6] {
        self.q.into()
    }

    /// The joint (0-based) that came closest to a limit over the admitted
    /// postures, and how close, rad.
    pub fn closest(&self) -> (usize, f64) {
        self.closest
    }

    /// The lowest manipulability of the admitted postures, m³.
    pub fn lowest(&self) -> f64 {
        self.lowest
    }

    /// Whether [`begin`](Self::begin) was called.
    pub fn started(&self) -> bool {
        self.started
    }

    /// Starts following from the robot's measured `joints` (rad) and
    /// `flange` (its base frame).
    pub fn begin(&mut self, joints: &[f64; 6], flange: &Isometry3<f64>) {
        self.q = SVector::from(*joints);
        self.base = flange * self.chain.fk_tip(&self.q).inverse();
        self.started = true;
    }

    /// The flange Jacobian in the robot's base frame and the flange pose there, at `q`.
    fn kinematics(&self, q: &SVector<f64, 6>) -> (SMatrix<f64, 6, 6>, Isometry3<f64>) {
        let f = self.chain.frames(q);
        let mut j = self.chain.point_jacobian(&f, &Point3::from(f.tip.translation.vector), 6);
        let r: Matrix3<f64> = self.base.rotation.to_rotation_matrix().into_inner();
        for c in 0..6 {
            let lin = r * j.fixed_view::<3, 1>(0, c);
            let ang = r * j.fixed_view::<3, 1>(3, c);
            j.fixed_view_mut::<3, 1>(0, c).copy_from(&lin);
            j.fixed_view_mut::<3, 1>(3, c).copy_from(&ang);
        }
        (j, self.base * f.tip)
    }

    /// The manipulability at the commanded joints, m³.
    pub fn manipulability(&self) -> f64 {
        det(&self.kinematics(&self.q).0).abs()
    }

    /// Admits the step of the flange from `commanded` to `target` (robot
    /// base frame), scaled down near a limit or a singular pose; the fault,
    /// and nothing admitted, if the scaled step still ends inside a stop
    /// margin. Allocation-free.
    pub fn admit(&mut self, commanded: &Isometry3<f64>, target: &Isometry3<f64>) -> Result<Admitted, Fault> {
        let (j, flange) = self.kinematics(&self.q);
        let d0 = det(&j);
        let w0 = d0.abs();
        let e = pose_error(&flange, target);
        let singular = |w: f64| Fault::Singular { manipulability: w, stop: self.cfg.manipulability_stop };
        let dq = j.lu().solve(&e).filter(|d| d.iter().all(|v| v.is_finite())).ok_or(singular(w0))?;
        let mut scale = 1.0f64;
        for (i, joint) in self.chain.joints().iter().enumerate() {
            let d = if dq[i] > 0.0 {
                joint.limits.upper - self.q[i]
            } else if dq[i] < 0.0 {
                self.q[i] - joint.limits.lower
            } else {
                continue;
            };
            if d < self.cfg.joint_slow {
                scale = scale.min(d.max(0.0) / self.cfg.joint_slow);
            }
        }
        let d_full = det(&self.kinematics(&(self.q + dq)).0);
        // Falling, or through a singular pose in one step (det J changes sign).
        let falling = d_full.abs() < w0 || d_full * d0 < 0.0;
        if falling && w0 < self.cfg.manipulability_slow {
            scale = scale.min(w0 / self.cfg.manipulability_slow);
        }
        let next = self.q + dq * scale;
        for (i, joint) in self.chain.joints().iter().enumerate() {
            let l = joint.limits;
            let (beyond, limit) = if dq[i] > 0.0 {
                (next[i] > l.upper - self.cfg.joint_stop, l.upper)
            } else {
                (next[i] < l.lower + self.cfg.joint_stop, l.lower)
            };
            if dq[i] != 0.0 && beyond {
                return Err(Fault::JointLimit { joint: i, position: next[i], limit });
            }
        }
        let d = if scale < 1.0 { det(&self.kinematics(&next).0) } else { d_full };
        let w = d.abs();
        if (falling && w < self.cfg.manipulability_stop) || d * d0 < 0.0 {
            return Err(singular(w));
        }
        let from = self.q.into();
        self.q = next;
        for (i, joint) in self.chain.joints().iter().enumerate() {
            let d = (joint.limits.upper - next[i]).min(next[i] - joint.limits.lower);
            if d < self.closest.1 {
                self.closest = (i, d);
            }
        }
        self.lowest = self.lowest.min(w);
        let target = if scale < 1.0 {
            let (dt, dr) = pose::base_step(commanded, target);
            pose::apply_base_step(commanded, &dt.map(|v| v * scale), &dr.map(|v| v * scale))
        } else {
            *target
        };
        Ok(Admitted { scale, target, from, to: next.into(), manipulability: w })
    }
}
