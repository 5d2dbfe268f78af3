//! Joint stiffness seen at the tool, as a function of the pose (Pérez-Ubeda et al. 2020 §4.1;
//! Nemec & Zlajpah 1994 §2.2).
//!
//! ## Convention
//!
//! A wrench `f = [force; moment]` (N, N m; moment about the TCP; base frame)
//! loads the TCP. The joints yield by `Δq` until their torques balance it,
//! `K_q Δq = τ = Jᵀ f` (Pérez-Ubeda et al. 2020 eq. 11 with eq. 4), and the TCP moves by
//! `Δx = J Δq` (translation, then a small rotation vector). The Cartesian
//! stiffness `K_x` is the map `f = K_x Δx` (Pérez-Ubeda et al. 2020 eq. 13). Pérez-Ubeda et al. 2020 writes the
//! same relations with the opposite sign of `f` (the force the robot exerts
//! on the environment, eq. 1); the stiffness matrices are the same.
//!
//! `K_x` is 6×6 with mixed units: N/m in the translational block, N m/rad in
//! the rotational block, N/rad and N m/m in the coupling blocks. It depends
//! on the pose through `J(q)` (the point of Pérez-Ubeda et al. 2020 Fig. 7). The matrix-level
//! functions here take any square Jacobian `D×D`; those ending in `_at` take
//! a 6-joint [`Chain`] and a pose.
//!
//! Every function that inverts `J` returns `None` when `J` is singular,
//! numerically singular (Frobenius condition number `|J| |J⁻¹| > 0.1/ε`,
//! 4.5e14 in `f64`, 8.4e5 in `f32`) or the result is not finite; near a
//! singularity the stiffness in the lost
//! direction grows without bound, which is the physics, not an error.

use nalgebra::{Matrix6, RealField, SMatrix, SVector};

use crate::c;
use crate::chain::Chain;

fn finite<T: RealField + Copy, const R: usize, const C: usize>(m: SMatrix<T, R, C>) -> Option<SMatrix<T, R, C>> {
    m.iter().all(|v| v.is_finite()).then_some(m)
}

/// The congruence `J⁻ᵀ K J⁻¹` that carries a joint-space stiffness `K` to
/// the tool; `None` if `J` is singular. The common core of eq. 12, 14, 20,
/// 24 and 32 of Pérez-Ubeda et al. 2020.
pub fn congruence<T: RealField + Copy, const D: usize>(
    jacobian: &SMatrix<T, D, D>,
    k: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    let inv = jacobian.try_inverse()?;
    // Numerically singular: with cond_F(J) ε > 0.1 the rounded inverse has
    // no correct digit left (an exactly singular J rarely yields an exactly
    // zero pivot).
    if jacobian.norm() * inv.norm() * T::default_epsilon() > c(0.1) {
        return None;
    }
    finite(inv.transpose() * k * inv)
}

/// Pérez-Ubeda et al. 2020 eq. 12 (Salisbury): the Cartesian stiffness of joint stiffness
/// `K_q` (diagonal in Pérez-Ubeda et al. 2020, Table 5; any matrix accepted),
/// `K_x = J⁻ᵀ K_q J⁻¹`. Exact for an unloaded arm; under load see
/// [`cartesian_stiffness_loaded`].
///
/// ```
/// use forcectl_model::stiffness::cartesian_stiffness;
/// use nalgebra::Matrix2;
/// // Planar two-link arm, links 0.3 m and 0.2 m, q = (0, pi/2): the tip is at
/// // (0.3, 0.2) and J = [[-0.2, -0.2], [0.3, 0.0]].
/// let j = Matrix2::new(-0.2, -0.2, 0.3, 0.0);
/// let k = cartesian_stiffness(&j, &Matrix2::from_diagonal_element(1000.0)).unwrap();
/// // By hand: J⁻¹ = [[0, 10/3], [-5, -10/3]], K_x = 1000 J⁻ᵀ J⁻¹.
/// let expected = Matrix2::new(25000.0, 16666.666666666668, 16666.666666666668, 22222.222222222223);
/// assert!((k - expected).norm() < 1e-9);
/// ```
pub fn cartesian_stiffness<T: RealField + Copy, const D: usize>(
    jacobian: &SMatrix<T, D, D>,
    k_q: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    congruence(jacobian, k_q)
}

/// Pérez-Ubeda et al. 2020 eq. 14 (Chen & Kao's conservative congruence transformation):
/// `K_x = J⁻ᵀ (K_q − K_g) J⁻¹`, with `K_g` the geometric stiffness of the
/// load ([`geometric_stiffness`]). Under a constant load the joint torques
/// `τ = J(q)ᵀ f` also change because `J` turns with the pose; differentiating
/// `K_q Δq = J(q)ᵀ f` gives `Jᵀ df = (K_q − K_g) dq`. Reduces to eq. 12 for
/// `f = 0` (`K_g = 0`).
pub fn cartesian_stiffness_loaded<T: RealField + Copy, const D: usize>(
    jacobian: &SMatrix<T, D, D>,
    k_q: &SMatrix<T, D, D>,
    k_g: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    congruence(jacobian, &(k_q - k_g))
}

/// The geometric stiffness `K_g = [∂Jᵀ/∂q_n f]` of Pérez-Ubeda et al. 2020 eq. 14 (N×N,
/// N m/rad): column `n` is `(∂J/∂q_n)ᵀ f`, from the analytic derivative
/// [`Chain::jacobian_derivative`]. `f` is the wrench at the TCP (base frame)
/// in the convention of the module docs. For a pure force (zero moment) it
/// is the Hessian of `f · p(q)` and hence symmetric.
pub fn geometric_stiffness<T: RealField + Copy, const N: usize>(
    chain: &Chain<T, N>,
    q: &SVector<T, N>,
    wrench: &SVector<T, 6>,
) -> SMatrix<T, N, N> {
    let d = chain.jacobian_derivative(q);
    SMatrix::from_fn(|i, n| d[n].column(i).dot(wrench))
}

/// Springs in series: `(A⁻¹ + B⁻¹)⁻¹`, computed as `A (A + B)⁻¹ B` so that a
/// zero stiffness on either side gives zero (and no inverse of it is
/// needed). `None` if `A + B` is singular. For diagonal matrices, entry by
/// entry `a b / (a + b)`.
pub fn series<T: RealField + Copy, const D: usize>(
    a: &SMatrix<T, D, D>,
    b: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    let sum = (a + b).try_inverse()?;
    finite(a * sum * b)
}

/// Pérez-Ubeda et al. 2020 eq. 20, motor-side position control of an elastic joint: the
/// active stiffness of the motor position loop `K_pθ` and the passive joint
/// stiffness `K` act in series (eq. 18: `q = θ_d − (K_pθ⁻¹ + K⁻¹) Jᵀ f`),
/// `K_x = J⁻ᵀ (K_pθ⁻¹ + K⁻¹)⁻¹ J⁻¹` (reduction factor 1, `θ_d = q_d`).
pub fn motor_position_stiffness<T: RealField + Copy, const D: usize>(
    jacobian: &SMatrix<T, D, D>,
    k_p_theta: &SMatrix<T, D, D>,
    k_joint: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    congruence(jacobian, &series(k_p_theta, k_joint)?)
}

/// Pérez-Ubeda et al. 2020 eq. 24, link-side position control: only the active stiffness of
/// the link position loop counts (eq. 23: `q = q_d − K_pq⁻¹ Jᵀ f`; the
/// joint spring's deflection is corrected by the loop), `K_x = J⁻ᵀ K_pq J⁻¹`.
pub fn link_position_stiffness<T: RealField + Copy, const D: usize>(
    jacobian: &SMatrix<T, D, D>,
    k_pq: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    congruence(jacobian, k_pq)
}

/// Pérez-Ubeda et al. 2020 eq. 32, link velocity control with a PI loop: at steady state the
/// integral gain acts as a position stiffness (eq. 29–31,
/// `τ = K_pq q̇_d + K_iq (q_d − q)`), `K_x = J⁻ᵀ K_iq J⁻¹`; the proportional
/// term only biases the force (`J⁻ᵀ K_pq q̇_d`). A velocity loop without
/// integrator has no stiffness at all (eq. 33–36).
pub fn velocity_integral_stiffness<T: RealField + Copy, const D: usize>(
    jacobian: &SMatrix<T, D, D>,
    k_iq: &SMatrix<T, D, D>,
) -> Option<SMatrix<T, D, D>> {
    congruence(jacobian, k_iq)
}

/// Nemec & Zlajpah 1994 eq. 13: the joint stiffness matrix of a Cartesian
/// sensor/environment stiffness `K_sc` (6×6), `K_sq = Jᵀ K_sc J` (N×N), the
/// term that couples the joints of the multi-joint force loop. Needs no
/// inverse, so it exists for any `N` and at singular poses.
pub fn joint_stiffness<T: RealField + Copy, const N: usize>(
    jacobian: &SMatrix<T, 6, N>,
    k_sc: &Matrix6<T>,
) -> SMatrix<T, N, N> {
    jacobian.transpose() * k_sc * jacobian
}

/// Eq. 12 at pose `q` of a 6-joint chain: `J(q)⁻ᵀ K_q J(q)⁻¹`.
///
/// ```
/// # #[cfg(feature = "std")] {
/// use forcectl_model::stiffness::cartesian_stiffness_at;
/// let arm = forcectl_model::load_arm::<6>(
///     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.urdf"),
///     concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/ur3.toml"),
///     "base_link",
///     "tool0",
/// )
/// .unwrap();
/// let q = nalgebra::SVector::<f64, 6>::from([0.0, -1.2, 1.5, -1.9, -1.57, 0.0]);
/// let k_x = cartesian_stiffness_at(&arm.chain, &q, &arm.params.stiffness_matrix()).unwrap();
/// assert!(k_x[(2, 2)] > 0.0); // the z stiffness, N/m
/// # }
/// ```
pub fn cartesian_stiffness_at<T: RealField + Copy>(
    chain: &Chain<T, 6>,
    q: &SVector<T, 6>,
    k_q: &Matrix6<T>,
) -> Option<Matrix6<T>> {
    cartesian_stiffness(&chain.jacobian(q), k_q)
}

/// Eq. 14 at pose `q` of a 6-joint chain under the TCP wrench `wrench`.
pub fn cartesian_stiffness_loaded_at<T: RealField + Copy>(
    chain: &Chain<T, 6>,
    q: &SVector<T, 6>,
    k_q: &Matrix6<T>,
    wrench: &SVector<T, 6>,
) -> Option<Matrix6<T>> {
    cartesian_stiffness_loaded(&chain.jacobian(q), k_q, &geometric_stiffness(chain, q, wrench))
}
