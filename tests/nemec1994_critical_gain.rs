//! Nemec & Zlajpah 1994 Fig. 2 in the time domain: a fixed gain just below the computed
//! critical gain keeps the 70 N force step bounded, 10 % above it the joint
//! bounces (the contact is lost again and again).
//!
//! On the printed G(z) the simulated loop is the design model, so the
//! threshold is exact. The joint under the split timing is not: its cubic
//! interpolation lags less than the design model's hold and z⁻², and it
//! bounces only from about 1.2 times the computed gain (REPRODUCTION.md).

use forcectl_sim::scenario::Riko106Plant;
use forcectl_sim::scenario::critical::critical_check;

const XI: f64 = 0.997;

#[test]
fn printed_g_is_bounded_below_and_bounces_above_the_critical_gain() {
    let below = critical_check(Riko106Plant::Printed, XI, 0.98).unwrap();
    assert!(below.bounded(), "0.98 K_crit: {} -> {} N", below.early_amplitude, below.late_amplitude);
    let above = critical_check(Riko106Plant::Printed, XI, 1.1).unwrap();
    assert!(above.bounces() && above.late_losses >= 10, "1.1 K_crit: {} losses in the last second", above.late_losses);
    assert!(above.late_amplitude >= above.early_amplitude * 0.9, "the limit cycle does not die out");
}

#[test]
fn joint_under_split_timing_is_bounded_below_and_bounces_from_1_3_times() {
    let below = critical_check(Riko106Plant::Joint, XI, 0.98).unwrap();
    assert!(below.bounded(), "0.98 K_crit: {} -> {} N", below.early_amplitude, below.late_amplitude);
    // Documented difference: 1.1 K_crit still decays on the split-timing joint.
    let at_1_1 = critical_check(Riko106Plant::Joint, XI, 1.1).unwrap();
    assert!(at_1_1.bounded(), "1.1 K_crit: {} -> {} N", at_1_1.early_amplitude, at_1_1.late_amplitude);
    let above = critical_check(Riko106Plant::Joint, XI, 1.3).unwrap();
    assert!(above.bounces(), "1.3 K_crit: {} losses in the last second", above.late_losses);
}
