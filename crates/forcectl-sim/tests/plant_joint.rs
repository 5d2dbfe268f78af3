//! `JointPlant`: the reconstructed block diagram against eq. 6–8, steady
//! state, the axis-CPU position loop, and the simulator against the design
//! model.

use forcectl::Rule;
use forcectl_sim::design::{C64, ForcePath, joint_loop_tf};
use forcectl_sim::env::AntiAlias;
use forcectl_sim::plant::{JointParams, JointPlant, JointPlantConfig, PositionLoop, TfPlant};

const STEP_NS: u64 = 100_000;

/// Eq. 8 of Nemec & Zlajpah 1994, written out with the table's symbols read as in the
/// crate docs (K_i torque constant, first K_v feed-forward in eq. 6, the
/// others velocity P).
fn w(p: &JointParams, s: C64) -> C64 {
    s * s * s * (p.h_eff * p.r)
        + s * s * (p.b_eff * p.r + p.k_i * p.k_v * p.k_t + p.k_i * p.k_b)
        + s * (p.k_i * (p.k_vi * p.k_t + p.k_p * p.k_v * p.n))
        + p.k_i * p.k_p * p.k_vi * p.n
}

/// Eq. 6.
fn g1(p: &JointParams, s: C64) -> C64 {
    (s * p.k_ff + p.k_p) * (s * p.k_v + p.k_vi) * (p.n * p.k_i) / w(p, s)
}

/// Eq. 7.
fn g2(p: &JointParams, s: C64) -> C64 {
    s * (p.n * p.n * p.r) / w(p, s)
}

fn plant(params: JointParams, position_loop: PositionLoop) -> JointPlant {
    JointPlant::new(JointPlantConfig { params, step_ns: STEP_NS, position_loop }).unwrap()
}

#[test]
fn state_space_transfer_functions_are_eq_6_to_8() {
    for params in [JointParams::riko106(), JointParams { k_ff: 0.0, ..JointParams::riko106() }] {
        let ss = params.position_loop_ss();
        for w_rad in [0.01, 0.3, 1.0, 5.0, 20.0, 100.0, 626.0, 3000.0, 2e4, 1e5] {
            let s = C64::new(0.0, w_rad);
            let h = ss.freq_response(s).unwrap();
            let (want1, want2) = (g1(&params, s), g2(&params, s));
            assert!((h[(0, 0)] - want1).norm() <= 1e-9 * want1.norm(), "G1({s}): {} vs {want1}", h[(0, 0)]);
            assert!((h[(0, 1)] - want2).norm() <= 1e-9 * want2.norm(), "G2({s}): {} vs {want2}", h[(0, 1)]);
        }
        // Off the imaginary axis too.
        let s = C64::new(-3.0, 7.0);
        let h = ss.freq_response(s).unwrap();
        assert!((h[(0, 0)] - g1(&params, s)).norm() <= 1e-9 * g1(&params, s).norm());
    }
}

#[test]
fn nemec1994_feedforward_makes_g1_far_from_one() {
    // The documented inconsistency: with K_ff = 15900, G1 ≈ 1 + 11.2 s, so
    // |G1(j·100)| ≈ 1120, while the ideal feed-forward K_t/n keeps G1 within
    // 1 % of 1 up to 100 rad/s.
    let p = JointParams::riko106();
    let g = g1(&p, C64::new(0.0, 100.0)).norm();
    assert!(g > 1000.0 && g < 1250.0, "{g}");
    let ideal = JointParams { k_ff: p.ideal_feedforward(), ..p };
    for w in [1.0, 10.0, 100.0] {
        assert!((g1(&ideal, C64::new(0.0, w)) - 1.0).norm() < 0.01);
    }
    assert!((g1(&p, C64::new(0.0, 0.0)) - 1.0).norm() < 1e-15);
}

#[test]
fn steady_state_under_a_constant_force_is_g1_0_qd_plus_g2_0_f() {
    // G1(0) = 1, G2(0) = 0: q → q_d; the velocity integrator takes the load,
    // z → −n R f / (K_i K_vi).
    let p = JointParams::riko106();
    let (qd, f) = (2e-3, -7.0);
    for mode in [PositionLoop::Analog, PositionLoop::Sampled] {
        let mut j = plant(p, mode);
        j.command(qd, 0.0);
        // 4 s = 20 time constants of the slowest pole (≈ −5 rad/s).
        for k in 0..40_000 {
            if mode == PositionLoop::Sampled && k % 16 == 0 {
                j.command(qd, 0.0);
            }
            j.step(f);
        }
        let want_q = g1(&p, C64::new(0.0, 0.0)).re * qd + g2(&p, C64::new(0.0, 0.0)).re * f;
        let [q, omega, z] = j.state();
        assert!((q - want_q).abs() < 1e-9 * qd.abs(), "{mode:?}: q = {q} vs {want_q}");
        assert!(omega.abs() < 1e-6, "{mode:?}: ω = {omega}");
        let want_z = -p.n * p.r * f / (p.k_i * p.k_vi);
        assert!((z - want_z).abs() < 1e-6 * want_z.abs(), "{mode:?}: z = {z} vs {want_z}");
    }
}

#[test]
fn reset_puts_the_joint_at_rest() {
    let mut j = plant(JointParams::riko106(), PositionLoop::Analog);
    j.reset(0.3, -20.0);
    for _ in 0..1000 {
        j.step(-20.0);
    }
    assert!((j.position() - 0.3).abs() < 1e-12 && j.velocity().abs() < 1e-9);
}

/// A smooth 50 ms move of 1 mrad: `A (1 − cos(π t/T))/2`, and its derivative.
fn smooth_move(t: f64) -> (f64, f64) {
    let (a, tm) = (1e-3, 0.05);
    if t >= tm {
        return (a, 0.0);
    }
    let w = std::f64::consts::PI / tm;
    (a * (1.0 - (w * t).cos()) / 2.0, a * w * (w * t).sin() / 2.0)
}

/// Max |q_sampled − q_analog| over 0.3 s, relative to the analog response's
/// peak; the analog loop's command is updated every fine step.
fn sampled_vs_analog(params: JointParams) -> f64 {
    let mut a = plant(params, PositionLoop::Analog);
    let mut s = plant(params, PositionLoop::Sampled);
    let (mut err, mut peak) = (0.0f64, 0.0f64);
    for k in 0..3000u64 {
        let t = (k * STEP_NS) as f64 * 1e-9;
        let (q, qd) = smooth_move(t);
        a.command(q, qd);
        if k % 16 == 0 {
            s.command(q, qd);
        }
        a.step(0.0);
        s.step(0.0);
        assert!(s.position().is_finite());
        err = err.max((s.position() - a.position()).abs());
        peak = peak.max(a.position().abs());
    }
    assert!((a.position() - 1e-3).abs() < 1e-4 * peak && (s.position() - 1e-3).abs() < 1e-4 * peak);
    err / peak
}

#[test]
fn axis_cpu_position_loop_stays_stable_and_close_to_the_analog_one() {
    // Tolerances: the axis loop holds v for 1.6 ms against a position loop of
    // ≈ 628 rad/s bandwidth (ωT ≈ 1): during the move the two differ by the
    // hold's half-period lag times the joint speed, a few % of the peak, and
    // both end at the target (checked inside).
    let p = JointParams::riko106();
    let e = sampled_vs_analog(p);
    assert!(e < 0.05, "Nemec & Zlajpah 1994 parameters: relative difference {e}");
    let e = sampled_vs_analog(JointParams { k_ff: p.ideal_feedforward(), ..p });
    assert!(e < 0.05, "ideal feed-forward: relative difference {e}");
}

#[test]
fn axis_cpu_position_step_converges() {
    // A 1 mrad step without feed-forward under the 1.6 ms loop: bounded and
    // settled to 1e-5 of the step after 2 s.
    let mut j = plant(JointParams::riko106(), PositionLoop::Sampled);
    let mut peak = 0.0f64;
    for k in 0..20_000 {
        if k % 16 == 0 {
            j.command(1e-3, 0.0);
        }
        j.step(0.0);
        peak = peak.max(j.position().abs());
    }
    assert!(peak < 2e-3, "peak {peak}");
    // 2 s is 10 time constants of the slowest pole (−5 rad/s), whose mode
    // the velocity PI's zero nearly cancels.
    assert!((j.position() - 1e-3).abs() < 1e-3 * 1e-5, "{}", j.position());
}

/// Max difference between the analog-loop joint seen through the
/// anti-alias filter (first-order hold on the fine grid `step_ns`), driven by
/// a command held for 10 ms at a time and sampled every 10 ms, and the ZOH
/// transfer function of the design module (no contact, no delay); relative
/// to the response's peak.
fn sim_vs_design(params: JointParams, step_ns: u64) -> f64 {
    let path = ForcePath { delay_ns: 0, contact_stiffness: 0.0, ..ForcePath::riko106() };
    let mut g = TfPlant::from_tf(&joint_loop_tf(&params, &path).unwrap()).unwrap();
    let mut j = JointPlant::new(JointPlantConfig { params, step_ns, position_loop: PositionLoop::Analog }).unwrap();
    let mut aa = AntiAlias::new(50.0, step_ns).unwrap();
    let (mut err, mut peak) = (0.0f64, 0.0f64);
    for k in 0..60 {
        let qd = 1e-3 * ((k as f64 * 0.37).sin() + if k >= 20 { 1.0 } else { 0.0 });
        let want = g.step(qd);
        err = err.max((aa.output() - want).abs());
        peak = peak.max(want.abs());
        j.command(qd, 0.0);
        for _ in 0..10_000_000 / step_ns {
            let q0 = j.position();
            j.step(0.0);
            aa.step(q0, j.position());
        }
    }
    err / peak
}

#[test]
fn simulation_sampled_at_ts_matches_the_design_model() {
    // The joint itself is integrated exactly; the only error is the filter's
    // first-order hold, ~h² q̈ for a smooth q: 1e-5 of the peak.
    let e = sim_vs_design(JointParams { k_ff: 0.0, ..JointParams::riko106() }, STEP_NS);
    assert!(e < 1e-5, "without feed-forward: {e}");
    // With the table's feed-forward every command jump kicks the motor speed
    // by β Δq_d, which decays in 57 µs (the −17 545 rad/s pole), inside one
    // fine step: q has a corner there, the hold is first order in h (≈ 1 %
    // at 100 µs) and shrinks with the step.
    let coarse = sim_vs_design(JointParams::riko106(), STEP_NS);
    let fine = sim_vs_design(JointParams::riko106(), 20_000);
    assert!(coarse < 0.02, "Nemec & Zlajpah 1994, 100 µs: {coarse}");
    assert!(fine < coarse / 3.0, "Nemec & Zlajpah 1994, 20 µs: {fine} (100 µs: {coarse})");
}

#[test]
fn bad_joint_configurations_are_refused() {
    let cfg =
        JointPlantConfig { params: JointParams::riko106(), step_ns: STEP_NS, position_loop: PositionLoop::Analog };
    let e = JointPlant::new(JointPlantConfig { step_ns: 0, ..cfg }).unwrap_err();
    assert_eq!((e.block, e.field, e.value, e.rule), ("JointPlant", "step_ns", 0.0, Rule::Positive));
    let e = JointPlant::new(JointPlantConfig { params: JointParams { r: -0.91, ..JointParams::riko106() }, ..cfg })
        .unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("r", -0.91, Rule::Positive));
    let e = JointPlant::new(JointPlantConfig { params: JointParams { n: f64::NAN, ..JointParams::riko106() }, ..cfg })
        .unwrap_err();
    assert_eq!((e.field, e.rule), ("n", Rule::Finite));
    let e = JointPlant::new(JointPlantConfig { params: JointParams { k_ff: -1.0, ..JointParams::riko106() }, ..cfg })
        .unwrap_err();
    assert_eq!((e.field, e.rule), ("k_ff", Rule::NonNegative));
}
