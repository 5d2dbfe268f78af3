//! Nemec & Zlajpah 1994 §2.1, Fig. 2: the root-locus design of the force loop on the
//! printed reduced G(z) (K_se = 350 N/rad, ξ = 0.997): "unstable above
//! K_f = 0.132 rad/N, ζ = 0.5 at 0.06 rad/N" — and the same design on the
//! joint model built from the parameter table.
//!
//! What reproduces and what does not (REPRODUCTION.md, Fig. 2): the ratio of
//! the two gains does (2.25 against 2.2, within the rounding of the printed
//! 0.06); the gains themselves are 1.70 times the printed ones.

use forcectl_sim::design::{C64, ForceLoop, ForcePath, GainSearch, joint_loop_tf};
use forcectl_sim::plant::{JointParams, RIKO106_G_DEN, RIKO106_G_NUM, TfPlant};
use forcectl_sim::scenario::{NOMINAL_STIFFNESS, Riko106Plant, design_tf};

const XI: f64 = 0.997;
/// The printed gains and the band their rounding allows for the ratio: the
/// printed 0.06 has one significant digit, [0.055, 0.065].
const PAPER_CRITICAL: f64 = 0.132;
const PAPER_DESIGN: f64 = 0.06;
const RATIO_BAND: (f64, f64) = (PAPER_CRITICAL / 0.065, PAPER_CRITICAL / 0.055);

fn printed(k_se: f64) -> ForceLoop {
    ForceLoop::new(TfPlant::riko106().tf(), k_se, XI).unwrap()
}

/// Whether a pole lies on the constant-damping contour of `zeta`:
/// `|z| = exp(−ζ/√(1−ζ²) · arg z)`, from `z = e^{sT}`, `s = ω(−ζ ± j√(1−ζ²))`.
fn on_zeta_contour(z: C64, zeta: f64) -> bool {
    let want = (-zeta / (1.0 - zeta * zeta).sqrt() * z.arg().abs()).exp();
    (z.norm() - want).abs() < 1e-6
}

#[test]
fn printed_g_critical_gain_has_its_closed_form_and_is_not_the_papers() {
    // The pole leaves through z = −1, where the characteristic polynomial
    // (1 − z⁻¹) D + K K_se (1 − ξ z⁻¹) N vanishes for
    // K = −2 D(−1) / (K_se (1 + ξ) N(−1)).
    let at_minus_one = |c: &[f64]| c.iter().enumerate().map(|(i, v)| v * (-1f64).powi(i as i32)).sum::<f64>();
    let closed = -2.0 * at_minus_one(&RIKO106_G_DEN) / (NOMINAL_STIFFNESS * (1.0 + XI) * at_minus_one(&RIKO106_G_NUM));
    let k = printed(NOMINAL_STIFFNESS).critical_gain(&GainSearch::default()).unwrap();
    assert!((k / closed - 1.0).abs() < 1e-8, "{k} vs {closed}");
    // Documented difference: 1.70 times the printed 0.132.
    assert!((k / PAPER_CRITICAL - 1.70).abs() < 0.01, "{k}");
}

#[test]
fn printed_g_reproduces_the_ratio_of_the_gains() {
    let lp = printed(NOMINAL_STIFFNESS);
    let search = GainSearch::default();
    let (kc, kz) = (lp.critical_gain(&search).unwrap(), lp.gain_for_damping(0.5, &search).unwrap());
    let z = lp.dominant_pair(kz).unwrap().unwrap();
    assert!(on_zeta_contour(z, 0.5), "dominant pair {z} at {kz}");
    let ratio = kc / kz;
    assert!(ratio > RATIO_BAND.0 && ratio < RATIO_BAND.1, "ratio {ratio} outside {RATIO_BAND:?}");
    assert!((ratio - 2.2).abs() < 0.05 * 2.2, "ratio {ratio}");
    // The ζ-gain is off by the same factor as the critical gain: the loop
    // gain differs, not the shape of the locus.
    assert!(((kz / PAPER_DESIGN) / (kc / PAPER_CRITICAL) - 1.0).abs() < 0.05);
}

#[test]
fn a_stiffness_of_595_maps_both_printed_gains() {
    // K_se enters only as the product K_f K_se: scaling it by 0.2244/0.132
    // maps the critical gain onto 0.132 exactly and the ζ-gain into the
    // rounding band of the printed 0.06.
    let k350 = printed(NOMINAL_STIFFNESS).critical_gain(&GainSearch::default()).unwrap();
    let k_se = NOMINAL_STIFFNESS * k350 / PAPER_CRITICAL;
    assert!((k_se - 595.0).abs() < 1.0, "{k_se}");
    let lp = printed(k_se);
    let search = GainSearch::default();
    assert!((lp.critical_gain(&search).unwrap() / PAPER_CRITICAL - 1.0).abs() < 1e-8);
    let kz = lp.gain_for_damping(0.5, &search).unwrap();
    assert!((kz - PAPER_DESIGN).abs() <= 0.005, "{kz}");
}

#[test]
fn the_joint_model_does_not_reproduce_fig_2() {
    // Documented differences: the joint built from the table (tracking
    // feed-forward, anti-alias filter, 20 ms delay) tolerates about 24 times
    // less gain than the paper prints, and its ratio is outside the band;
    // with the table's feed-forward 15900 it is unstable above ~6e-6 rad/N.
    let lp =
        ForceLoop::new(design_tf(&Riko106Plant::Joint.step_plant(), NOMINAL_STIFFNESS).unwrap(), NOMINAL_STIFFNESS, XI)
            .unwrap();
    let search = GainSearch::default();
    let (kc, kz) = (lp.critical_gain(&search).unwrap(), lp.gain_for_damping(0.5, &search).unwrap());
    assert!(PAPER_CRITICAL / kc > 20.0, "{kc}");
    assert!(kc / kz > RATIO_BAND.1, "ratio {}", kc / kz);
    let table = joint_loop_tf(&JointParams::riko106(), &ForcePath::riko106()).unwrap();
    let k15900 = ForceLoop::new(table, NOMINAL_STIFFNESS, XI).unwrap().critical_gain(&search).unwrap();
    assert!(k15900 < 1e-5, "{k15900}");
}
