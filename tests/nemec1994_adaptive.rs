//! Nemec & Zlajpah 1994 §2.3, Fig. 5 and 6: "the non-adaptive controller starts to bounce
//! when environment stiffness increases and goes to a limit cycle. In
//! contrary, the adaptive controller quickly adjusts to the new environment
//! stiffness" — and "estimates correct gain".
//!
//! The protocol (REPRODUCTION.md): 60 N held on the nominal 350 N/rad, at
//! 2 s the stiffness rises fourfold (force continuous) and the reference
//! steps to 70 N; ξ = 0.8 and K_f for ζ = 0.5 from the root locus. Claims,
//! on the printed G(z) and on the joint under the split timing:
//! - the fixed gain loses contact at least once in every second after the
//!   rise;
//! - the adaptive gain is within ±5 % of F_d within 1 s of the rise and
//!   never loses contact;
//! - its estimate ends within 5 % of 1400 N/rad, and its gain is K_0 over
//!   the estimate.
//!
//! With the paper's ξ = 0.997 the adaptive claim fails, as documented: the
//! PI's integral mode (τ ≈ 7 s) keeps the force low for seconds.

use std::sync::OnceLock;

use forcectl_sim::scenario::stiffness::{BAND, XI};
use forcectl_sim::scenario::{Experiment, Riko106Plant, RiseOutcome};

fn rise(plant: Riko106Plant) -> &'static RiseOutcome {
    static RISE: OnceLock<[RiseOutcome; 2]> = OnceLock::new();
    let r = RISE.get_or_init(|| Riko106Plant::ALL.map(|p| Experiment::new(p, XI).unwrap().rise().unwrap()));
    &r[plant as usize]
}

#[test]
fn the_fixed_gain_bounces_into_a_limit_cycle() {
    for plant in Riko106Plant::ALL {
        let r = rise(plant);
        assert_eq!(r.fixed.losses_in(0.0, 2.0), 0, "{plant:?}: no loss before the rise");
        assert_eq!(r.fixed_losses_per_second.len(), 3);
        assert!(r.fixed_losses_per_second.iter().all(|&n| n >= 1), "{plant:?}: {:?}", r.fixed_losses_per_second);
    }
}

#[test]
fn the_adaptive_gain_settles_within_a_second_without_losing_contact() {
    for plant in Riko106Plant::ALL {
        let r = rise(plant);
        let settle = r.adaptive_settle_s.unwrap_or(f64::INFINITY);
        assert!(settle <= 1.0, "{plant:?}: within ±{} % only after {settle} s", 100.0 * BAND);
        assert_eq!(r.adaptive.contact_losses(), 0, "{plant:?}: {:?}", r.adaptive.loss_times_s);
    }
}

#[test]
fn the_adaptive_gain_is_k0_over_the_estimated_stiffness() {
    for plant in Riko106Plant::ALL {
        let r = rise(plant);
        let (k, g) = (r.adaptive.last("estimate_n_per_rad"), r.adaptive.last("gain_rad_per_n"));
        assert!((k / 1400.0 - 1.0).abs() < 0.05, "{plant:?}: estimate {k} N/rad");
        assert!(
            (g * k / r.design.k0() - 1.0).abs() < 1e-9,
            "{plant:?}: K_f K_se = {} vs K_0 = {}",
            g * k,
            r.design.k0()
        );
        // Before the rise the gain is the design gain.
        let at = r.adaptive.column("gain_rad_per_n")[199];
        assert!((at / r.design.gain - 1.0).abs() < 0.02, "{plant:?}: {at}");
    }
}

#[test]
fn with_the_papers_xi_the_adaptive_gain_does_not_settle_within_a_second() {
    let r = Experiment::new(Riko106Plant::Printed, 0.997).unwrap().rise().unwrap();
    assert!(r.fixed_losses_per_second.iter().all(|&n| n >= 1), "{:?}", r.fixed_losses_per_second);
    assert_eq!(r.adaptive.contact_losses(), 0);
    assert!(r.adaptive_settle_s.is_none_or(|s| s > 1.0), "{:?}", r.adaptive_settle_s);
    // The estimate is right: the slowness is the law's integral mode.
    assert!((r.adaptive.last("estimate_n_per_rad") / 1400.0 - 1.0).abs() < 0.05);
}
