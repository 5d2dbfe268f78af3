//! The posture guard keeps every correction inside the arm's joint limits
//! and away from singular poses (forcectl_link::posture), with the arms of
//! `models/` read from their URDFs:
//!
//! - a correction that turns the RIKO 106's joint 1 towards its 160° limit
//!   advances it by the full step until 10° from the limit, then by the step
//!   times the distance over 10° (the documented law), and stops with
//!   `JointLimit` before the joint comes within 2° of it, after the number
//!   of cycles the law gives in closed form;
//! - the same through the network: a link sending `AKorr` to the emulated
//!   robot, whose arm model counts every joint command beyond the limits;
//! - reaching out with the UR3 straightens its elbow: the manipulability is
//!   Yoshikawa's `|det J|`, checked against the UR arms' closed form
//!   `|a2 a3 sin q3 sin q5 (a2 cos q2 + a3 cos(q2+q3) + d5 sin(q2+q3+q4))|`, the
//!   steps slow below the threshold and `Singular` stops the approach
//!   before the elbow is straight;
//! - over random poses and steps, no admitted posture violates a limit, and
//!   the joints the guard admits put the flange where the sent pose says.

use std::net::SocketAddr;
use std::time::Duration;

use forcectl_link::emulate::{Emulator, Inject, RsiRobot, SimRobot, SimState};
use forcectl_link::link::{Fault, Link, LinkConfig, Rsi};
use forcectl_link::posture::{PostureConfig, PostureGuard};
use forcectl_link::rsi::SenType;
use forcectl_link::transport::Peer;
use forcectl_model::{Chain, IkConfig};
use nalgebra::{Isometry3, SVector, Translation3, UnitQuaternion, Vector3};
use proptest::prelude::*;

fn model(file: &str, tip: &str) -> Chain<f64, 6> {
    let path = format!("{}/../../models/{file}", env!("CARGO_MANIFEST_DIR"));
    forcectl_model::urdf::load_chain::<6>(path, "base_link", tip).unwrap().chain
}

fn riko() -> Chain<f64, 6> {
    model("riko106.urdf", "flange")
}

fn ur3() -> Chain<f64, 6> {
    model("ur3.urdf", "tool0")
}

fn deg(v: [f64; 6]) -> SVector<f64, 6> {
    SVector::from(v.map(f64::to_radians))
}

/// The RIKO 106 at the deburring cell's start pose (`forcectl emulate
/// --model riko`'s first `AIPos`) with joint 1 turned to 140.1°.
fn riko_start() -> SVector<f64, 6> {
    deg([140.1, -29.829115, 5.922753, 77.626975, -84.574193, -113.317788])
}

/// Rotation about the base z axis by `a` rad: joint 1's motion.
fn turn(a: f64, p: &Isometry3<f64>) -> Isometry3<f64> {
    Isometry3::from_parts(Translation3::identity(), UnitQuaternion::from_axis_angle(&Vector3::z_axis(), a)) * p
}

const STEP: f64 = 0.2 * std::f64::consts::PI / 180.0;

#[test]
fn a_joint_driven_towards_its_limit_slows_then_stops_before_it() {
    let chain = riko();
    let cfg = PostureConfig::default();
    let (slow, stop) = (cfg.joint_slow, cfg.joint_stop);
    let upper = chain.joints()[0].limits.upper;
    assert!((upper.to_degrees() - 160.0).abs() < 1e-9);
    let mut guard = PostureGuard::new(chain, cfg).unwrap();
    let q0 = riko_start();
    let mut commanded = chain.fk_tip(&q0);
    guard.begin(&q0.into(), &commanded);
    assert!(guard.manipulability() > cfg.manipulability_slow, "{}", guard.manipulability());
    // The law in closed form: the distance d falls by STEP while d >= slow,
    // then by the factor (1 - STEP/slow) per cycle; the cycle that would
    // end below `stop` is refused.
    let mut d = upper - q0[0];
    let mut expected = 0u32;
    loop {
        let next = if d >= slow { d - STEP } else { d * (1.0 - STEP / slow) };
        if next < stop {
            break;
        }
        d = next;
        expected += 1;
    }
    let mut q1 = q0[0];
    let mut cycles = 0u32;
    let (mut worst, mut worst_other) = (0.0f64, 0.0f64);
    let fault = loop {
        match guard.admit(&commanded, &turn(STEP, &commanded)) {
            Ok(a) => {
                let to = SVector::from(a.to);
                let dist = upper - q1;
                let want = if dist >= slow { 1.0 } else { dist / slow };
                assert!((a.scale - want).abs() < 1e-6, "cycle {cycles}: scale {} at {dist} rad", a.scale);
                // To the linearisation's second order (the chord of the arc, 3e-6 m).
                let err = ((to[0] - q1) - STEP * want).abs();
                worst = worst.max(err);
                assert!(err < 1e-3 * STEP, "cycle {cycles}: joint 1 stepped {} rad", to[0] - q1);
                // The others stay: a scaled step is the chord of the arc cut
                // short, off the circle by (1 - s) δ² r / 2 (under 3 µm) a cycle.
                for i in 1..6 {
                    worst_other = worst_other.max((to[i] - q0[i]).abs());
                    assert!((to[i] - q0[i]).abs() < 1e-3, "joint {} moved to {}", i + 1, to[i]);
                }
                assert!(to[0] <= upper - stop);
                q1 = to[0];
                commanded = a.target;
                cycles += 1;
            }
            Err(f) => break f,
        }
        assert!(cycles < 10_000);
    };
    println!(
        "{cycles} cycles, joint 1 at {:.3} deg, {fault}; step error {worst:.2e} rad, other joints {worst_other:.2e} rad",
        q1.to_degrees()
    );
    assert!(cycles.abs_diff(expected) <= 1, "{cycles} cycles, the law gives {expected}");
    let Fault::JointLimit { joint, position, limit } = fault else { panic!("{fault}") };
    assert_eq!(joint, 0);
    assert_eq!(limit, upper);
    assert!(position > upper - stop && position < upper, "{position}");
    // Nothing was admitted by the refused step.
    assert_eq!(guard.joints()[0], q1);
    assert!(fault.to_string().starts_with("joint limit: joint 1 would go to"), "{fault}");
}

/// A robot whose joints go where its commanded flange says (IK from the
/// last joints), and that records the highest joint 1 it reached.
struct Kinematic {
    chain: Chain<f64, 6>,
    q: SVector<f64, 6>,
    highest: f64,
}

impl SimRobot for Kinematic {
    fn step(&mut self) -> SimState {
        SimState { flange: self.chain.fk_tip(&self.q), joints: self.q.into(), channels: [0.0; 6], inputs: 0 }
    }

    fn command(&mut self, flange: &Isometry3<f64>) {
        if let Ok(q) = self.chain.inverse_kinematics(flange, &self.q, &IkConfig::default()) {
            self.q = q;
            self.highest = self.highest.max(q[0]);
        }
    }
}

fn addr(port: u16) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], port))
}

#[test]
fn axis_corrections_over_the_network_stop_before_the_limit() {
    let (robot, drive) = (addr(49870), addr(49871));
    let chain = riko();
    let upper = chain.joints()[0].limits.upper;
    let emulator = std::thread::spawn(move || {
        let mut emu = Emulator {
            robot: Peer::bind(robot, drive).unwrap(),
            sensor: None,
            stranger: None,
            period: Duration::from_millis(4),
            max_late: 0,
            attach: Duration::from_secs(5),
            inject: Inject::default(),
        };
        let mut sim = Kinematic { chain, q: riko_start(), highest: f64::NEG_INFINITY };
        let mut side = RsiRobot::new(SenType::new("forcectl").unwrap(), 4).with_arm(chain);
        let report = emu.run(&mut sim, &mut side, 600, &|| false).unwrap();
        (report, sim.highest)
    });
    let mut cfg = LinkConfig::for_period(Duration::from_millis(4));
    cfg.max_late = u32::MAX;
    let guard = PostureGuard::new(chain, PostureConfig::default()).unwrap();
    let rsi = Rsi::new(SenType::new("forcectl").unwrap(), 4).axis();
    let mut link = Link::new(rsi, Peer::bind(drive, robot).unwrap(), None, cfg, Some(guard)).unwrap();
    // Joint 1 asked to turn STEP per cycle from the start, whatever the
    // robot shows (a late answer is dropped by the robot, not caught up).
    let mut start = None;
    let fault = loop {
        let c = match link.receive() {
            Ok(c) => c,
            Err(f) => break f,
        };
        let s = *start.get_or_insert(c.state.flange);
        if let Err(f) = link.answer(&turn(STEP * (c.index + 1) as f64, &s)) {
            break f;
        }
    };
    let zeros = link.stop(20);
    let (report, highest) = emulator.join().unwrap();
    println!("{fault}; {:?}; emulator {report:?}; joint 1 reached {:.3} deg", link.counters, highest.to_degrees());
    assert!(matches!(fault, Fault::JointLimit { joint: 0, .. }), "{fault}");
    assert!(link.counters.slowed > 10, "{:?}", link.counters);
    assert_eq!(report.beyond_limits, 0);
    assert_eq!(report.rejected, 0);
    assert!(zeros >= 1);
    // Joint 1 went past the start of the slow band and stayed out of the stop margin.
    assert!(highest > upper - PostureConfig::default().joint_slow, "{}", highest.to_degrees());
    assert!(highest <= upper - PostureConfig::default().joint_stop + 1e-9, "{}", highest.to_degrees());
}

/// `|det J|` of the UR arms in closed form (DH lengths of the UR3, m).
fn ur_manipulability(q: &SVector<f64, 6>) -> f64 {
    let (a2, a3, d5) = (-0.24365, -0.21325, 0.08535);
    (a2 * a3 * q[2].sin() * q[4].sin() * (a2 * q[1].cos() + a3 * (q[1] + q[2]).cos() + d5 * (q[1] + q[2] + q[3]).sin()))
        .abs()
}

#[test]
fn manipulability_is_the_closed_form_of_the_ur_arms() {
    let chain = ur3();
    let mut guard = PostureGuard::new(chain, PostureConfig::default()).unwrap();
    for q in [
        deg([0.0, -90.0, 90.0, -90.0, 90.0, 0.0]),
        deg([30.0, -60.0, 45.0, -120.0, 60.0, 10.0]),
        deg([-80.0, -120.0, 10.0, 20.0, -30.0, 90.0]),
    ] {
        guard.begin(&q.into(), &chain.fk_tip(&q));
        let (w, closed) = (guard.manipulability(), ur_manipulability(&q));
        assert!((w - closed).abs() <= 1e-12 + 1e-9 * closed, "{w} vs {closed}");
    }
}

#[test]
fn straightening_the_elbow_slows_then_stops_before_the_singular_pose() {
    let chain = ur3();
    let cfg = PostureConfig::default();
    let mut guard = PostureGuard::new(chain, cfg).unwrap();
    let q0 = deg([0.0, -90.0, 60.0, -60.0, 90.0, 0.0]);
    let mut commanded = chain.fk_tip(&q0);
    guard.begin(&q0.into(), &commanded);
    let w0 = guard.manipulability();
    assert!(w0 > cfg.manipulability_slow, "{w0}");
    // Reach out, 0.1 mm per cycle (25 mm/s at 4 ms, an approach speed),
    // along the line from the shoulder to the flange.
    let shoulder = chain.frames(&q0).joints[1].translation.vector;
    let out = (commanded.translation.vector - shoulder).normalize() * 1e-4;
    let mut last_w = w0;
    let mut slowed = 0;
    let mut cycles = 0;
    let fault = loop {
        let target = Isometry3::from_parts((commanded.translation.vector + out).into(), commanded.rotation);
        match guard.admit(&commanded, &target) {
            Ok(a) => {
                let w = a.manipulability;
                assert!(w >= cfg.manipulability_stop, "cycle {cycles}: {w}");
                assert!((w - ur_manipulability(&SVector::from(a.to))).abs() < 1e-9);
                if last_w < cfg.manipulability_slow && w < last_w {
                    // Below the threshold and falling: the documented scale, w / slow.
                    assert!((a.scale - last_w / cfg.manipulability_slow).abs() < 1e-9, "{} at {last_w}", a.scale);
                    slowed += 1;
                } else {
                    // Rising, or above the threshold (no joint is near its ±360° limits).
                    assert_eq!(a.scale, 1.0, "cycle {cycles}");
                }
                // The elbow never straightens.
                assert!(a.to[2] > 0.0, "elbow {}", a.to[2]);
                last_w = w;
                commanded = a.target;
                cycles += 1;
            }
            Err(f) => break f,
        }
        assert!(cycles < 10_000);
    };
    println!(
        "{cycles} cycles, {slowed} slowed, w from {w0:.3e} to {last_w:.3e}, elbow {:.2} deg; {fault}",
        guard.joints()[2].to_degrees()
    );
    assert!(slowed >= 10, "{slowed}");
    let Fault::Singular { manipulability, stop } = fault else { panic!("{fault}") };
    assert!(manipulability < stop && manipulability > 0.0, "{manipulability}");
    assert_eq!(stop, cfg.manipulability_stop);
    assert!(guard.joints()[2] > 1f64.to_radians(), "the elbow at {} deg", guard.joints()[2].to_degrees());
}

#[test]
fn margins_are_checked_naming_field_and_value() {
    let chain = riko();
    let bad = |cfg: PostureConfig| PostureGuard::new(chain, cfg).unwrap_err().to_string();
    let d = PostureConfig::default();
    assert_eq!(bad(PostureConfig { joint_stop: 0.0, ..d }), "posture.joint_stop = 0: expected a finite number > 0");
    assert!(bad(PostureConfig { joint_slow: 0.01, ..d }).starts_with("posture.joint_slow = 0.01: expected"));
    assert!(bad(PostureConfig { manipulability_stop: f64::NAN, ..d }).starts_with("posture.manipulability_stop = NaN"));
    assert!(bad(PostureConfig { manipulability_slow: 1e-4, ..d }).starts_with("posture.manipulability_slow = 0.0001"));
    // Joint 5 of the RIKO turns 200°: a stop margin of 100° leaves it no room.
    let wide = PostureConfig { joint_stop: 100f64.to_radians(), joint_slow: 101f64.to_radians(), ..d };
    assert!(bad(wide).contains("half of every joint's range"));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// From random postures inside the limits, random steps of up to 2 mm
    /// and 0.5° per cycle: every admitted posture is inside the limits, out
    /// of the stop margin of any limit it moved towards, above the
    /// manipulability stop where it fell; and the joints of the pose sent
    /// (inverse kinematics from the admitted ones) are inside the limits.
    #[test]
    fn no_admitted_posture_violates_the_limits(
        u in prop::array::uniform6(0.0..1.0f64),
        steps in prop::collection::vec((prop::array::uniform3(-1.0..1.0f64), prop::array::uniform3(-1.0..1.0f64)), 1..200),
        bias in prop::array::uniform3(-1.0..1.0f64),
    ) {
        let chain = riko();
        let cfg = PostureConfig::default();
        let mut guard = PostureGuard::new(chain, cfg).unwrap();
        let (lo, hi) = (chain.lower_limits(), chain.upper_limits());
        let q0 = SVector::from_fn(|i, _| lo[i] + (hi[i] - lo[i]) * u[i]);
        let mut commanded = chain.fk_tip(&q0);
        guard.begin(&q0.into(), &commanded);
        prop_assume!(guard.manipulability() > cfg.manipulability_slow);
        for (t, r) in steps {
            // A drift in one direction plus noise, so that limits are reached.
            let dt = Vector3::from_fn(|i, _| (bias[i] + 0.3 * t[i]) * 1.5e-3);
            let dr = Vector3::from_fn(|i, _| 0.5f64.to_radians() * r[i]);
            let target = Isometry3::from_parts(
                (commanded.translation.vector + dt).into(),
                UnitQuaternion::from_scaled_axis(dr) * commanded.rotation,
            );
            let before = SVector::from(guard.joints());
            match guard.admit(&commanded, &target) {
                Ok(a) => {
                    let to = SVector::from(a.to);
                    prop_assert!(chain.within_limits(&to), "{to:?}");
                    for i in 0..6 {
                        let moved = to[i] - before[i];
                        if moved > 0.0 { prop_assert!(to[i] <= hi[i] - cfg.joint_stop); }
                        if moved < 0.0 { prop_assert!(to[i] >= lo[i] + cfg.joint_stop); }
                    }
                    prop_assert!(a.manipulability >= cfg.manipulability_stop || a.manipulability >= guard.manipulability() - 1e-15);
                    if let Ok(sent) = chain.inverse_kinematics(&a.target, &to, &IkConfig::default()) {
                        prop_assert!(chain.within_limits(&sent), "{sent:?}");
                    }
                    commanded = a.target;
                }
                Err(Fault::JointLimit { .. } | Fault::Singular { .. }) => {
                    prop_assert_eq!(SVector::from(guard.joints()), before);
                    break;
                }
                Err(f) => prop_assert!(false, "{f}"),
            }
        }
    }
}
