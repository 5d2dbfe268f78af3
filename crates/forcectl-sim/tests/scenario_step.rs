//! The force step scenario: against the closed-loop difference equation,
//! around the computed critical gain, and on the joint under the split
//! timing.

use forcectl::Rule;
use forcectl_sim::design::{ForceLoop, ForcePath, GainSearch, joint_loop_tf};
use forcectl_sim::plant::{JointParams, RIKO106_G_DEN, RIKO106_G_NUM, TfPlant};
use forcectl_sim::scenario::{STEP_COLUMNS, SplitJoint, StepPlant, StepScenario, run_step};

const K_SE: f64 = 350.0;
const XI: f64 = 0.997;

fn critical_gain_printed() -> f64 {
    ForceLoop::new(TfPlant::riko106().tf(), K_SE, XI).unwrap().critical_gain(&GainSearch::default()).unwrap()
}

/// The loop written out independently: `q_d(k) = q_d(k−1) + K_f (e(k) − ξ e(k−1))`,
/// `y(k) = Σ b_i q_d(k−i) − Σ a_i y(k−i)`, `F = K_se y` (in contact).
fn linear_loop(k_f: f64, f_d: f64, n: usize) -> Vec<f64> {
    let (mut y, mut u, mut e) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    for k in 0..n {
        let mut acc = 0.0;
        for i in 1..RIKO106_G_NUM.len() {
            if k >= i {
                acc += RIKO106_G_NUM[i] * u[k - i] - RIKO106_G_DEN[i] * y[k - i];
            }
        }
        y[k] = acc;
        e[k] = f_d - K_SE * y[k];
        u[k] = if k > 0 { u[k - 1] } else { 0.0 } + k_f * (e[k] - XI * if k > 0 { e[k - 1] } else { 0.0 });
    }
    y.iter().map(|v| K_SE * v).collect()
}

#[test]
fn riko106_design_point_matches_the_closed_loop_difference_equation() {
    let sc = StepScenario { duration_ns: 40_000_000_000, ..StepScenario::riko106() };
    let r = run_step(&sc).unwrap();
    assert_eq!(r.trace.names().collect::<Vec<_>>(), STEP_COLUMNS);
    assert_eq!(r.trace.len(), 4000);
    let t = r.trace.column("time_s").unwrap();
    assert!((t[3999] - 39.99).abs() < 1e-9);
    let f = r.trace.column("force_n").unwrap();
    let want = linear_loop(0.06, 70.0, 4000);
    // In contact from the second sample on, the unilateral loop is the linear one.
    for (k, (a, b)) in f.iter().zip(&want).enumerate() {
        assert!((a - b).abs() < 1e-9 * 70.0, "k = {k}: {a} vs {b}");
    }
    assert_eq!(r.contact_losses, 0);
    // K_f = 0.06 is 0.27 of the critical gain. The PI's integral gain per
    // sample is only K_f (1 − ξ): the loop's slowest pole sits next to the
    // PI zero, p ≈ 0.9985, and after the fast transient the force error
    // decays as p^k (τ ≈ 6.8 s). Check that rate against the design's pole.
    let lp = ForceLoop::new(TfPlant::riko106().tf(), K_SE, XI).unwrap();
    let p = lp.poles(0.06).unwrap().into_iter().map(|z| z.re).fold(0.0, f64::max);
    assert!(p > 0.998 && p < 0.999, "slowest pole {p}");
    let (e1, e2) = (70.0 - f[1000], 70.0 - f[2000]);
    assert!((e2 / e1 - p.powi(1000)).abs() < 0.01 * p.powi(1000), "{} vs {}", e2 / e1, p.powi(1000));
    assert!(r.metrics.steady_state_error.abs() < 0.02 * 70.0, "{:?}", r.metrics);
    let ts = r.metrics.settling_time.unwrap();
    // ±2 %: e(k) ≈ e(0⁺) p^k with e(0⁺) ≈ F_d/(1 + K_f K_se G(1)) ≈ 35 N.
    assert!(ts > 15.0 && ts < 30.0, "settling {ts} s");
    eprintln!(
        "Nemec & Zlajpah 1994 design point: slowest pole {p:.5} (tau {:.2} s), settling {ts:.2} s, {:?}",
        -0.01 / p.ln(),
        r.metrics
    );
}

#[test]
fn just_below_the_critical_gain_stays_bounded_and_above_it_bounces() {
    let kc = critical_gain_printed();
    let run =
        |k: f64| run_step(&StepScenario { gain: k, duration_ns: 4_000_000_000, ..StepScenario::riko106() }).unwrap();
    // The oscillation is at z = −1 (20 ms period): compare its amplitude
    // (half the peak-to-peak force) over the first and the last second.
    let amplitude = |f: &[f64], from: usize, to: usize| {
        let s = &f[from..to];
        let (lo, hi) = s.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| (l.min(v), h.max(v)));
        (hi - lo) / 2.0
    };
    let below = run(0.98 * kc);
    let f = below.trace.column("force_n").unwrap();
    let (early, late) = (amplitude(f, 100, 200), amplitude(f, 300, 400));
    assert!(late < early, "0.98 K_crit: amplitude {early} → {late}");
    assert!(below.max_force < 10.0 * 70.0, "0.98 K_crit: max force {}", below.max_force);
    assert!(f[300..].iter().all(|v| v.is_finite()));

    let above = run(1.1 * kc);
    let f = above.trace.column("force_n").unwrap();
    let (early, late) = (amplitude(f, 0, 100), amplitude(f, 300, 400));
    assert!(above.contact_losses > 0, "1.1 K_crit: {} contact losses", above.contact_losses);
    assert!(late > early || above.contact_losses > 10, "1.1 K_crit: amplitude {early} → {late}");
    eprintln!(
        "K_crit = {kc:.4}: 0.98 K_crit {} contact losses; 1.1 K_crit {} contact losses, max force {:.0} N",
        below.contact_losses, above.contact_losses, above.max_force
    );
}

fn joint_scenario(params: JointParams, gain: f64, duration_ns: u64) -> StepScenario {
    StepScenario {
        plant: StepPlant::Joint(SplitJoint { params, ..SplitJoint::riko106() }),
        gain,
        duration_ns,
        force_ref: 10.0,
        ..StepScenario::riko106()
    }
}

#[test]
fn joint_under_split_timing_follows_the_design_model() {
    // The joint with a tracking feed-forward (K_t/n), the axis-CPU loop at
    // 1.6 ms, cubic interpolation and 20 ms of loop delay, against the same
    // scenario on the design model (analog position loop, ZOH at 10 ms,
    // z⁻² delay). The interpolator is not a hold plus a delay: the fast
    // transient differs (within 20 % of F_d), the slow tail agrees within
    // 0.1 % after 0.5 s, at half the design's critical gain, where neither
    // loses contact; at twice the critical gain the split-timing joint
    // bounces.
    let p = JointParams { k_ff: JointParams::riko106().ideal_feedforward(), ..JointParams::riko106() };
    let g = joint_loop_tf(&p, &ForcePath::riko106()).unwrap();
    let kc = ForceLoop::new(g.clone(), K_SE, XI).unwrap().critical_gain(&GainSearch::default()).unwrap();
    let split = run_step(&joint_scenario(p, 0.5 * kc, 3_000_000_000)).unwrap();
    let model = run_step(&StepScenario {
        plant: StepPlant::Tf(TfPlant::from_tf(&g).unwrap()),
        ..joint_scenario(p, 0.5 * kc, 3_000_000_000)
    })
    .unwrap();
    assert_eq!((split.contact_losses, model.contact_losses), (0, 0));
    let (fs, fm) = (split.trace.column("force_n").unwrap(), model.trace.column("force_n").unwrap());
    let diff = |from: usize| fs[from..].iter().zip(&fm[from..]).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    let (all, tail) = (diff(0), diff(50));
    eprintln!(
        "split timing vs design model at 0.5 K_crit = {:.3e}: max difference {all:.3} N, after 0.5 s {tail:.4} N (of 10 N); peaks {:.3} / {:.3} N",
        0.5 * kc,
        split.metrics.peak,
        model.metrics.peak
    );
    assert!(all < 0.2 * 10.0, "max difference {all} N");
    assert!(tail < 0.001 * 10.0, "max difference after 0.5 s {tail} N");
    let unstable = run_step(&joint_scenario(p, 2.0 * kc, 2_000_000_000)).unwrap();
    assert!(unstable.contact_losses > 0, "{} losses", unstable.contact_losses);
}

#[test]
fn joint_with_the_tables_feedforward_bounces_at_the_papers_gain() {
    // With K_ff = 15900 the joint model's loop is unstable above ~6e-6 rad/N:
    // at the paper's 0.06 rad/N it bounces at once.
    let r = run_step(&joint_scenario(JointParams::riko106(), 0.06, 500_000_000)).unwrap();
    assert!(r.contact_losses > 0);
}

#[test]
fn bad_scenarios_are_refused() {
    let e = run_step(&StepScenario { stiffness: 0.0, ..StepScenario::riko106() }).unwrap_err();
    assert_eq!((e.block, e.field, e.value, e.rule), ("StepScenario", "stiffness", 0.0, Rule::Positive));
    let e = run_step(&StepScenario { band: 1.0, ..StepScenario::riko106() }).unwrap_err();
    assert_eq!((e.field, e.value), ("band", 1.0));
    let e = run_step(&StepScenario { duration_ns: 5_000_000, ..StepScenario::riko106() }).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("duration_ns", 5e6, Rule::AtLeast(1e7)));
    let e = run_step(&StepScenario { gain: -0.06, ..StepScenario::riko106() }).unwrap_err();
    assert_eq!((e.block, e.field, e.value), ("IncrementalPi", "gain", -0.06));
    let biproper = TfPlant::new(&[0.1, 0.2], &[1.0, -0.5], 10_000_000).unwrap();
    let e = run_step(&StepScenario { plant: StepPlant::Tf(biproper), ..StepScenario::riko106() }).unwrap_err();
    assert_eq!((e.field, e.axis, e.value), ("plant.num", Some(0), 0.1));
    let e = run_step(&StepScenario {
        plant: StepPlant::Joint(SplitJoint { plant_step_ns: 300_000, ..SplitJoint::riko106() }),
        ..StepScenario::riko106()
    })
    .unwrap_err();
    assert_eq!((e.block, e.field, e.rule), ("Scheduler", "axis_period_ns", Rule::MultipleOf("plant_step_ns")));
}
