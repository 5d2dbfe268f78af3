//! The RIKO-like arm's axis CPU servo (Nemec & Zlajpah 1994 §2.2, §3) and
//! the root-locus design of a force loop on it (§2.1 along one direction,
//! eq. 15).

use forcectl::timing::TimingConfig;
use nalgebra::{SMatrix, SVector, Vector3, Vector6};

use crate::robot::{Encoder, InnerLoopConfig, Mapping, Mode};

/// The RIKO axis CPU's position loop: every joint tuned to the same
/// closed-loop natural frequency `omega` and damping ratio `zeta` on its
/// rigid inertia `J_i = M_i + B_i` (link plus motor through the gear):
/// `K_p,i = ω² J_i`, `K_d,i = 2 ζ ω J_i` (ASSUMED; Nemec & Zlajpah 1994 gives the drive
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

    /// The force loop's plant along one direction as Nemec & Zlajpah 1994 §2.2 reduces
    /// it to one joint (eq. 15): the servo from set-point to position,
    /// `G1/(1 + k_c G2) = ω² / (s² + 2ζω s + ω² (1 + ρ))` with `ρ = k_c/K_p`
    /// the contact's stiffness over the servo's (the contact pushes the
    /// servo back), a zero-order hold at the main period and the loop delay
    /// `z⁻ᵈ`, `d = exchange_delay + 1` (Nemec & Zlajpah 1994 §3: 20 ms), as
    /// [`joint_loop_tf`](crate::design::joint_loop_tf) builds it for Nemec & Zlajpah's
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

/// The root-locus design of a force loop on [`RikoServo::loop_tf`] (Nemec & Zlajpah 1994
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
