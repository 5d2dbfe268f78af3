//! Pérez-Ubeda et al. 2020 §6.3 (Fig. 11–12, Table 8): polishing with the flexible pad.
//!
//! Paper: with PIV on the velocity loop the mean is within 1 % of 5 N and
//! 10 N (standard deviations 0.26 and 0.30 N); without force control the
//! force is 31 % low (3.44 N) and varies more (0.59 N); friction makes F_y
//! grow with F_z.
//!
//! Ours (`forcectl_sim::scenario::ur3::polishing`: the pad on an aluminium
//! plate 1 mm lower than programmed and tilted down 1 mm over the 0.2 m
//! stroke, 2 mm/s): with force control the mean within 2 % of the
//! reference and the standard deviation below the position-only run's;
//! position only, the error above 20 %; the mean |F_y| at 10 N above the
//! one at 5 N. The position-only program's depth is right: on the nominal
//! plate it presses with 5 N within 2 %.

use forcectl_sim::scenario::ur3::polishing::{Polish, PolishProtocol, position_only, pressing_depth, run_polishing};
use forcectl_sim::scenario::ur3::{Stroke, Surface, Ur3};

#[test]
fn polishing_with_and_without_force_control() {
    let ur3 = Ur3::load().unwrap();
    let p = PolishProtocol::full();
    let runs = run_polishing(&ur3, &p).unwrap();
    assert_eq!(runs.len(), 3);
    let mut fy = Vec::new();
    for r in &runs {
        let m = r.metrics.unwrap();
        let (from, to) = r.result.stroke().unwrap();
        let (_, y) = r.result.window("fy_n", from, to);
        let mean_fy = y.iter().map(|v| v.abs()).sum::<f64>() / y.len() as f64;
        fy.push(mean_fy);
        println!(
            "{:4} mean {:.4} std {:.4} err {:.2} % max {:.3} min {:.3} picks {}/{} |F_y| {:.2} N",
            r.kind.label(),
            m.mean,
            m.std,
            m.error_pct,
            m.max,
            m.min,
            m.below,
            m.above,
            mean_fy
        );
    }
    let uncontrolled = runs.iter().find(|r| matches!(r.kind, Polish::Uncontrolled(_))).unwrap().metrics.unwrap();
    assert!(uncontrolled.error_pct > 20.0);
    for r in runs.iter().filter(|r| matches!(r.kind, Polish::Controlled(_))) {
        let m = r.metrics.unwrap();
        assert!(m.error_pct < 2.0, "{}: {m:?}", r.kind.label());
        assert!(m.std < uncontrolled.std, "{}: {} vs {}", r.kind.label(), m.std, uncontrolled.std);
        assert_eq!(r.result.contact_losses(), 0);
    }
    assert!(fy[1] > 1.5 * fy[0], "F_y {} at 10 N vs {} at 5 N", fy[1], fy[0]);
}

#[test]
fn position_only_depth_gives_the_force_on_the_nominal_plate() {
    let ur3 = Ur3::load().unwrap();
    let p = PolishProtocol::full();
    let nominal = Surface { height: 0.0, slope: 0.0, ..p.surface };
    let depth = pressing_depth(&nominal, 5.0);
    let stroke = Stroke { to: 0.01, ..p.stroke };
    let r = position_only(&ur3, &nominal, &stroke, depth, 5.0, 1).unwrap();
    let m = r.tracking_metrics(1.0).unwrap();
    println!("depth {:.3} mm: mean {:.4} N", depth * 1e3, m.mean);
    assert!(m.error_pct < 2.0, "{m:?}");
}
