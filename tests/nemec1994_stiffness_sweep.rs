//! Nemec & Zlajpah 1994 §2.3 over a range of stiffness: from 0.1 to 10 times the nominal
//! 350 N/rad the adaptive gain keeps the loop at its design point. At the
//! adapted gain (the last of each run) and the true stiffness, the design
//! tools give every closed-loop pole inside the unit circle and the dominant
//! damping within 0.1 of the design's ζ = 0.5; the fixed gain's loop is
//! unstable at 3.16 times nominal and above (the critical-to-design ratio
//! is 2.2 on the printed G(z), 2.9 on the joint).

use forcectl_sim::scenario::stiffness::{SWEEP_FACTORS, XI};
use forcectl_sim::scenario::{Experiment, Riko106Plant};

#[test]
fn the_adaptive_loop_keeps_its_design_point_from_0_1_to_10_times() {
    for plant in Riko106Plant::ALL {
        let ex = Experiment::new(plant, XI).unwrap();
        let rows = ex.sweep(&SWEEP_FACTORS).unwrap();
        assert_eq!(rows.len(), 9);
        assert_eq!((rows[0].factor, rows[8].factor), (0.1, 10.0));
        for r in &rows {
            let p = &r.adaptive_loop;
            assert!(p.radius < 1.0, "{plant:?} x{}: |z| = {}", r.factor, p.radius);
            assert!((p.zeta - ex.design.zeta).abs() <= 0.1, "{plant:?} x{}: zeta {}", r.factor, p.zeta);
            assert!((r.adaptive.final_estimate / r.stiffness - 1.0).abs() < 0.05, "{plant:?} x{}", r.factor);
            if r.factor > 3.0 {
                assert!(r.fixed_loop.radius > 1.0, "{plant:?} x{}: fixed |z| = {}", r.factor, r.fixed_loop.radius);
            }
        }
    }
}
