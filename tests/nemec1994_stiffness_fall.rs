//! Nemec & Zlajpah 1994 §2.3: with a softer contact than designed for, the fixed gain is
//! slow; the adaptive gain restores the design speed.
//!
//! The protocol (REPRODUCTION.md): at 2 s the stiffness falls from 350 to
//! 87.5 N/rad (force continuous) and the reference steps to 70 N; at 3 s a
//! 70 → 80 N test step. Its 10–90 % rise time: adaptive within 20 % of the
//! nominal (no change, fixed gain); fixed at least 3 times slower (the loop
//! gain is a quarter of the design's: 4.0 times slower on the printed G(z),
//! 4.3 on the joint).

use forcectl_sim::scenario::stiffness::XI;
use forcectl_sim::scenario::{Experiment, Riko106Plant};

#[test]
fn adaptation_restores_the_design_rise_time() {
    for plant in Riko106Plant::ALL {
        let c = Experiment::new(plant, XI).unwrap().fall().unwrap();
        let n = c.nominal_step.metrics.rise_time.unwrap();
        let a = c.adaptive_step.metrics.rise_time.unwrap();
        let f = c.fixed_step.metrics.rise_time.unwrap_or(f64::INFINITY);
        assert!((a / n - 1.0).abs() <= 0.2, "{plant:?}: adaptive {a} s vs nominal {n} s");
        assert!(f >= 3.0 * n, "{plant:?}: fixed {f} s vs nominal {n} s");
        for s in [&c.nominal_step, &c.fixed_step, &c.adaptive_step] {
            assert_eq!(s.losses, 0, "{plant:?}");
        }
        assert!((c.adaptive_step.final_estimate / 87.5 - 1.0).abs() < 0.05, "{plant:?}");
    }
}
