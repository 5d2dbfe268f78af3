//! Pérez-Ubeda et al. 2020 §6.2 (Fig. 9–10, Table 6): the outer laws on the velocity loop.
//!
//! Paper (UR3, aluminium probe, 5 N): "the error is very small for all the
//! outer loops" (0.02–0.29 %, standard deviations 0.43–0.61 N); the
//! derivative of the noisy force makes PD the worst, "peaks up to 34 %
//! higher" than P; PV damps a little; FF has the smallest error.
//!
//! Ours (`forcectl_sim::scenario::ur3::outer`, velocity loop with eq. 25's
//! integral, polymer plate, 60 s of stroke at 2 mm/s, Table 6's gains as
//! printed, PD's derivative gain on the per-sample difference):
//!
//! - P, PV, PI, PIV, P+FF: mean within 1 % of 5 N, standard deviation
//!   within ±50 % of the paper's row (the friction-driven vibration of the
//!   sliding probe, not the sensor's 0.1 N, sets it), no contact loss;
//! - PD: the largest standard deviation (more than twice P's) and the most
//!   picks, its highest force above P's by at most about a third;
//! - PD with the derivative gain as printed (0.03 on de/dt): contact lost.
//!
//! And the reading of Table 6's units: with eq. 59 and eq. 63, P's printed
//! error and the printed FF both give the UR3's velocity loop a
//! proportional velocity gain near 10⁶ N s/m — an integrating loop.

use forcectl_sim::scenario::ur3::Ur3;
use forcectl_sim::scenario::ur3::outer::{Derivative, Law, OuterProtocol, run_outer};
use forcectl_sim::scenario::ur3::paper::TABLE6;

#[test]
fn outer_laws_on_the_velocity_loop() {
    let ur3 = Ur3::load().unwrap();
    let runs = run_outer(&ur3, &OuterProtocol::full()).unwrap();
    assert_eq!(runs.len(), 7);
    println!("law   d        mean     std   err %    max    min  <4 N  >6 N  losses");
    for r in &runs {
        let m = r.metrics.unwrap();
        println!(
            "{:5} {:9?} {:.4} {:.4} {:6.3} {:6.3} {:6.3} {:5} {:5} {}",
            r.law.name(),
            r.derivative,
            m.mean,
            m.std,
            m.error_pct,
            m.max,
            m.min,
            m.below,
            m.above,
            r.result.contact_losses()
        );
    }
    let get = |l: Law, d: Derivative| runs.iter().find(|r| r.law == l && r.derivative == d).unwrap();
    let p = get(Law::P, Derivative::PerSample).metrics.unwrap();
    for l in [Law::P, Law::Pv, Law::Pi, Law::Piv, Law::PFf] {
        let r = get(l, Derivative::PerSample);
        let m = r.metrics.unwrap();
        assert!(m.error_pct < 1.0, "{}: {m:?}", l.name());
        let paper = l.row().std;
        assert!((m.std - paper).abs() < 0.5 * paper, "{}: std {} vs {paper}", l.name(), m.std);
        assert_eq!(r.result.contact_losses(), 0);
    }
    let pd = get(Law::Pd, Derivative::PerSample).metrics.unwrap();
    for l in [Law::P, Law::Pv, Law::Pi, Law::Piv, Law::PFf] {
        let m = get(l, Derivative::PerSample).metrics.unwrap();
        assert!(pd.std > 2.0 * m.std && pd.below + pd.above > m.below + m.above);
    }
    // "peaks up to 34 % higher": above P's, by at most about a third (the
    // paper's 34 % and a tenth of it for the scatter of one run).
    assert!(pd.max > p.max && pd.max <= 1.34 * 1.1 * p.max, "PD peak {} vs P {}", pd.max, p.max);
    assert!(get(Law::Pd, Derivative::AsPrinted).result.contact_losses() > 0);
}

/// Eq. 59 (P on a P velocity loop): `e/f_d = 1/(1 + K_pẋ K_pf)`, so P's
/// printed mean 4.9932 N gives `K_pẋ = (f_d/e − 1)/K_pf`; eq. 63: the
/// zero-error feed-forward is `1/K_pẋ`, so the printed FF = 1e-6 gives
/// `K_pẋ` = 10⁶ N s/m. The two agree within a factor 1.5, and both are
/// four orders of magnitude above the simulated P loop's 40 N s/m.
#[test]
fn table6_implies_an_integrating_velocity_loop() {
    let p = &TABLE6[0];
    let ff = &TABLE6[5];
    let e = (5.0 - p.mean) / 5.0;
    let from_p = (1.0 / e - 1.0) / p.kpf;
    let from_ff = 1.0 / ff.ff;
    println!("K_pẋ from P's error: {from_p:.3e} N s/m; from FF: {from_ff:.3e} N s/m");
    assert!((7.0e5..8.0e5).contains(&from_p));
    assert!(from_ff / from_p < 1.5 && from_ff / from_p > 1.0);
    assert!(from_p > 1e4 * forcectl_sim::robot::UR3_CARTESIAN_DAMPING[2]);
}
