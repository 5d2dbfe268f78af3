//! Nemec & Zlajpah 1994 §2.2 (eq. 10–15): the force loop designed for one joint carries
//! over to the multi-joint arm when the gears are high.
//!
//! On the RIKO-like arm (`forcectl_sim::scenario::multijoint::multijoint_step`):
//! every joint's servo tuned to the same closed-loop dynamics (ω = 80 rad/s,
//! ζ = 0.9: the assumption before eq. 15), the split timing of §3, the
//! tool resting on the edge; a 20 N step of the force along the tool's
//! normal (2 mm of the wrist's compliance: small motion, low speed).
//!
//! - eq. 13: the joint stiffness matrix `K_sq = Jᵀ K_sc J` of a contact along
//!   one normal is rank one: every pair of joints the normal moves is fully
//!   coupled (`|K_ij| = √(K_ii K_jj)`); against each joint's own servo
//!   stiffness `K_p,i` its terms are small (at most 8 %), because the high
//!   gears put `n² J_m` into every joint's inertia and so into its gain; the
//!   arm's compliance along the normal is their sum (17.5 %), against 4.9 % for
//!   joint 3 alone. With gears ten times lower the sum would exceed 100 %.
//! - eq. 15: with the loop gain `K_0 = K_f K_sq,33` of the root-locus design
//!   of joint 3 (ζ = 0.5), the Cartesian loop `K_f = K_0 / K_se` rises within
//!   25 % of the single-joint design's step (+22 %: the contact loads all the
//!   joints at once, eq. 13's coupling), and within 10 % of the same
//!   single-joint model with the arm's whole compliance along the normal
//!   (ρ = Σ K_sq,ii / K_p,i): what is left is the cubic interpolation, the
//!   1.6 ms axis loop and the elastic gears the design model does not have.

use forcectl_sim::scenario::deburr::riko_arm;
use forcectl_sim::scenario::multijoint::{MultiJointConfig, multijoint_step};

#[test]
fn multi_joint_step_matches_the_single_joint_design() {
    let arm = riko_arm().unwrap();
    let r = multijoint_step(&arm, &MultiJointConfig::default()).unwrap();
    let diag: Vec<f64> = (0..6).map(|i| r.k_sq[(i, i)]).collect();
    let rel = r.relative_to_servo();
    println!("K_sq diagonal (N m/rad): {diag:.1?}; largest |K_ij|/sqrt(K_ii K_jj) = {:.6}", r.largest_coupling());
    println!("K_sq,ii / K_p,i: {:.4?}; sum {:.4}, Cartesian rho {:.4}", rel.as_slice(), rel.sum(), r.cartesian_rho);
    println!("single joint 3: {:?}, K_0 = {:.4}", r.single, r.loop_gain);
    println!("steps: single {:?}\n       coupled {:?}\n       multi {:?}", r.single_step, r.coupled_step, r.multi_step);

    // Eq. 13: rank one (a point contact along one normal), fully coupled.
    let sv = r.k_sq.singular_values();
    assert!(sv[1] < 1e-9 * sv[0], "{sv:?}");
    assert!((r.largest_coupling() - 1.0).abs() < 1e-9);
    // Against the servo: each term small, and their sum is the compliance
    // along the normal (the identity K_se nᵀ J K_p⁻¹ Jᵀ n = Σ K_sq,ii / K_p,i).
    assert!(rel.iter().all(|&x| x < 0.1), "{rel:?}");
    assert!((rel.sum() - r.cartesian_rho).abs() < 1e-9 * r.cartesian_rho);
    // The high gears make it so: with gears ten times lower (B_i / 100) the
    // servo gains of the same dynamics fall and the coupling dominates.
    let low: f64 = (0..6)
        .map(|i| {
            r.k_sq[(i, i)]
                / (r.servo_kp[i] / (r.link_inertia[i] + r.motor_inertia[i])
                    * (r.link_inertia[i] + r.motor_inertia[i] / 100.0))
        })
        .sum();
    println!("with gears 10x lower: sum K_sq,ii / K_p,i = {low:.2}");
    assert!(low > 1.0, "{low}");

    // Eq. 15: the Cartesian loop at the single-joint loop gain.
    let (s, c, m) = (r.single_step, r.coupled_step, r.multi_step);
    let ratio = |a: Option<f64>, b: Option<f64>| a.unwrap() / b.unwrap();
    let rise_single = ratio(m.rise_time, s.rise_time);
    let rise_coupled = ratio(m.rise_time, c.rise_time);
    let settle_coupled = ratio(m.settling_time, c.settling_time);
    println!(
        "multi/single rise {rise_single:.3}, multi/coupled rise {rise_coupled:.3}, settling {settle_coupled:.3}; \
         overshoot {:.2} / {:.2} / {:.2} %",
        s.overshoot_pct, c.overshoot_pct, m.overshoot_pct
    );
    assert!((rise_single - 1.0).abs() <= 0.25, "{rise_single}");
    assert!((rise_coupled - 1.0).abs() <= 0.10, "{rise_coupled}");
    assert!((settle_coupled - 1.0).abs() <= 0.10, "{settle_coupled}");
    // No overshoot in any of the three, within 2 % of the step.
    for o in [s.overshoot_pct, c.overshoot_pct, m.overshoot_pct] {
        assert!(o < 2.0, "{o}");
    }
    assert!(m.steady_state_error.abs() < 0.05);
}
