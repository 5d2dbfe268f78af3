//! Pérez-Ubeda et al. 2020 §6.1 (Fig. 6–8): the ranking of the inner loops along a lateral
//! stroke on the simulated UR3, on the polymer plate and on aluminium.
//!
//! Paper: the absolute position loop is the worst (it depends on the
//! environment; the robot bounced, hard impacts tripped the emergency
//! stop); the incremental position loop holds 5 N but its force drifts at
//! the end of the stroke, where the Cartesian stiffness `K_z` of eq. 12
//! falls (Fig. 6–7: the loop maps by the Jacobian inverse), with larger
//! deviations on aluminium ("seizing between same materials"); the velocity
//! loop holds the force along the whole stroke on both materials (Fig. 8:
//! the Jacobian transpose).
//!
//! Ours (`forcectl_sim::scenario::ur3::inner`, the end of the stroke, y =
//! 0.16 → 0.28 m at 1 mm/s, where `K_z` falls from 158 to 111 kN/m):
//!
//! - velocity loop (eq. 25's integral, Jacobian transpose; P law of Table
//!   6): every quarter of the stroke within 1 % of 5 N on both plates;
//! - incremental position loop (Jacobian inverse; P + the constant FF that
//!   gives 5 N at the start): the force falls by more than 8 % from the
//!   first to the last quarter, following the loop's stiffness `1/C_zz`
//!   (which falls by 17 %, damped by the P term and offset by the drag of
//!   the sliding); on aluminium it bounces at the impact (contact lost more
//!   than twice, or the emergency stop) and, when it covers the stroke,
//!   tracks more than 15 % high;
//! - absolute position loop (Jacobian inverse; P + eq. 45's FF for the
//!   programmed surface): the same drift and bouncing, and besides, its
//!   force follows the plate's height: ±0.5 mm of plate move it by
//!   `±0.5 mm / (C_zz + K_pf + 1/k_e)` (within 25 %), where the incremental
//!   loop's moves by less than a fifth of that.

use forcectl_sim::robot::ur3;
use forcectl_sim::scenario::ur3::inner::{InnerProtocol, plate_sensitivity, run_inner};
use forcectl_sim::scenario::ur3::{Loop, Ur3};

#[test]
fn inner_loop_ranking_along_the_stroke() {
    let ur3 = Ur3::load().unwrap();
    let p = InnerProtocol::quick();
    let runs = run_inner(&ur3, &p).unwrap();
    assert_eq!(runs.len(), 6);
    for r in &runs {
        let seg: Vec<String> = r.segments.iter().map(|s| format!("{:.3}", s.mean)).collect();
        println!(
            "{:30} {:10} {:?}, {} losses, quarters {}, drift {:+.1} %",
            r.l.name(),
            r.plate,
            r.result.outcome,
            r.result.contact_losses(),
            seg.join(" "),
            100.0 * r.drift().unwrap_or(f64::NAN)
        );
    }
    let get = |l: Loop, plate: &str| runs.iter().find(|r| r.l == l && r.plate == plate).unwrap();
    // The velocity loop covers the stroke on both plates, uniformly.
    for plate in ["polymer", "aluminium"] {
        let v = get(Loop::Velocity, plate);
        assert!(v.completed() && v.segments.len() == 4, "velocity on {plate}: {:?}", v.result.outcome);
        assert!(v.worst_segment_error(p.force_ref).unwrap() < 0.01, "velocity on {plate}");
    }
    assert!(get(Loop::Velocity, "aluminium").result.contact_losses() <= 1);
    assert_eq!(get(Loop::Velocity, "polymer").result.contact_losses(), 0);
    // The position loops drift where the stiffness falls. On polymer they
    // cover the stroke; on aluminium they bounce at the impact, and the
    // bouncing is chaotic: it ends in the emergency stop in some builds
    // (floating-point rounding) and not in others. A run that covers the
    // stroke drifts and tracks high.
    for l in [Loop::Incremental, Loop::Absolute] {
        let poly = get(l, "polymer");
        assert!(poly.completed() && poly.result.contact_losses() == 0);
        let al = get(l, "aluminium");
        assert!(
            al.result.contact_losses() > 2 || al.result.emergency_stop().is_some(),
            "{} on aluminium: {} losses",
            l.name(),
            al.result.contact_losses()
        );
        for r in [poly, al].into_iter().filter(|r| r.completed()) {
            assert!(r.drift().unwrap() < -0.08, "{} on {}: drift {:?}", l.name(), r.plate, r.drift());
            // The loop's own stiffness falls along the stroke.
            let (a, b) = (r.segments[0].active_k, r.segments[3].active_k);
            assert!(b < 0.9 * a, "{a} -> {b}");
        }
        if al.completed() {
            assert!(al.metrics.unwrap().mean > 1.15 * p.force_ref);
        }
    }
}

#[test]
fn absolute_loop_follows_the_plate_height() {
    let ur3 = Ur3::load().unwrap();
    let p = InnerProtocol::quick();
    let heights = [-0.5e-3, 0.0, 0.5e-3];
    let abs = plate_sensitivity(&ur3, &p, Loop::Absolute, &heights).unwrap();
    let inc = plate_sensitivity(&ur3, &p, Loop::Incremental, &heights).unwrap();
    let q0 = ur3.joints(p.stroke.from, ur3::STROKE_Z).unwrap();
    let c = ur3.compliance_z(Loop::Absolute, &q0);
    let k_e = forcectl_sim::env::geometry::Material::POLYMER.stiffness;
    let predicted = 0.5e-3 / (c + p.kp_position + 1.0 / k_e);
    println!("absolute {abs:?}\nincremental {inc:?}\npredicted slope {predicted:.3} N per 0.5 mm");
    let (up, down) = (abs[2].1 - abs[1].1, abs[1].1 - abs[0].1);
    for d in [up, down] {
        assert!((d - predicted).abs() < 0.25 * predicted, "{d} vs {predicted}");
    }
    for d in [inc[2].1 - inc[1].1, inc[1].1 - inc[0].1] {
        assert!(d.abs() < 0.2 * predicted, "incremental moved by {d}");
    }
}
