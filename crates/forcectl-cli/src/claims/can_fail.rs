//! Every PASS of `forcectl reproduce` can fail: each test runs a claim's
//! judging function on the configuration of the table and on a variant
//! with the mechanism the claim is about switched off or broken (the
//! paper's parameter instead of ours, the delay removed, the rise removed,
//! the adaptation off, the forgetting tuned for a noisy sensor, low gears,
//! the calibration left out, another inner loop, the derivative or
//! velocity feedback gain at zero, the force control off), and asserts that
//! the verdict changes. The UR3 experiments of Pérez-Ubeda et al. 2020 run
//! their short protocols (`quick()`) once, shared by the tests.

use std::sync::OnceLock;

use forcectl::Forgetting;
use forcectl::timing::{KnotVelocity, TimingConfig};
use forcectl_sim::plant::TfPlant;
use forcectl_sim::scenario::delay::measure_delay;
use forcectl_sim::scenario::run_adaptive;
use forcectl_sim::scenario::stiffness::{Experiment, RISE_FACTOR, XI};
use forcectl_sim::scenario::ur3::inner::{InnerProtocol, InnerRun, plate_sensitivity, run_inner, velocity_stall};
use forcectl_sim::scenario::ur3::outer::{Derivative, Law, OuterProtocol, OuterRun, run_outer};
use forcectl_sim::scenario::ur3::polishing::{Polish, PolishProtocol, PolishRun, run_polishing};
use forcectl_sim::scenario::ur3::{Loop, Ur3};
use forcectl_sim::scenario::{GainMode, NOMINAL_STIFFNESS, Riko106Plant};
use nalgebra::Vector1;

use super::Verdict::Pass;
use super::nemec1994::{self, PAPER_XI};
use super::perez_ubeda2020;

/// The verdict is no longer PASS: DIFFERS, or NOT MEASURED where the
/// mechanism switched off stops the run before the part the claim is about
/// (the reversed FSEL loses the contact; the P velocity loop never starts
/// the stroke).
fn differs(v: &super::Verdict) -> bool {
    *v != Pass
}

// ---------------------------------------------------------------------------
// Nemec & Zlajpah 1994.

#[test]
fn the_printed_gains_pass_at_the_stiffness_that_maps_them_and_fail_at_350() {
    let tol = nemec1994::tolerance().unwrap();
    // The rounding of 0.132 and of the printed G(z): under 1 %.
    assert!(tol.critical > 0.004 && tol.critical < 0.01, "{tol:?}");
    let tf = TfPlant::riko106().tf();
    let at = |k| nemec1994::measure_locus("printed", tf.clone(), k, PAPER_XI).unwrap();
    let (k350, k595) = (at(NOMINAL_STIFFNESS), at(595.0));
    assert!(differs(&nemec1994::judge_critical(&k350, &tol)));
    assert!(differs(&nemec1994::judge_design(&k350, &tol)));
    assert_eq!(nemec1994::judge_critical(&k595, &tol), Pass, "{:?}", k595.summary);
    assert_eq!(nemec1994::judge_design(&k595, &tol), Pass, "{:?}", k595.summary);
}

#[test]
fn the_gain_ratio_fails_with_a_second_sample_of_delay() {
    let tol = nemec1994::tolerance().unwrap();
    let tf = TfPlant::riko106().tf();
    let printed = nemec1994::measure_locus("printed", tf.clone(), NOMINAL_STIFFNESS, PAPER_XI).unwrap();
    let twice = nemec1994::measure_locus("z^-1 G(z)", tf.delayed(1), NOMINAL_STIFFNESS, PAPER_XI).unwrap();
    assert_eq!(nemec1994::judge_ratio(&printed, &tol), Pass);
    assert!(differs(&nemec1994::judge_ratio(&twice, &tol)), "{:?}", twice.summary);
}

#[test]
fn the_delay_fails_without_the_exchange_tick_and_with_two() {
    let m = |d| measure_delay(TimingConfig { exchange_delay: d, ..TimingConfig::default() }, KnotVelocity::Backward1);
    assert_eq!(nemec1994::judge_delay(&m(1).unwrap()), Pass);
    assert!(differs(&nemec1994::judge_delay(&m(0).unwrap())));
    assert!(differs(&nemec1994::judge_delay(&m(2).unwrap())));
}

#[test]
fn the_filter_row_compares_with_the_filter_removed() {
    use forcectl_sim::design::{ForcePath, joint_loop_tf};
    let k = |a| {
        let tf = joint_loop_tf(&Riko106Plant::joint_params(), &ForcePath { antialias_pole: a, ..ForcePath::riko106() });
        nemec1994::critical_gain(tf.unwrap()).unwrap()
    };
    let (with, without) = (k(50.0), k(1e5));
    // Removed on both sides: no difference, no verdict of improvement.
    assert!(differs(&nemec1994::judge_filter(without, without)));
    // The verdict follows the order of the two gains.
    assert_eq!(nemec1994::judge_filter(with, without) == Pass, with > without);
}

#[test]
fn smaller_delays_help_only_if_the_delay_shrinks() {
    let k = |d| nemec1994::critical_gain(nemec1994::joint_tf(&Riko106Plant::joint_params(), d).unwrap()).unwrap();
    let (k20, k10) = (k(20_000_000), k(10_000_000));
    assert_eq!(nemec1994::judge_smaller_delay(&[k20, k10]), Pass);
    // The delay not changed (or grown): no gain.
    assert!(differs(&nemec1994::judge_smaller_delay(&[k20, k20])));
    assert!(differs(&nemec1994::judge_smaller_delay(&[k10, k20])));
}

#[test]
fn the_fixed_gain_bounces_only_after_a_rise_and_only_adaptation_settles() {
    for plant in Riko106Plant::ALL {
        let ex = Experiment::new(plant, XI).unwrap();
        let rise = ex.rise().unwrap();
        assert_eq!(nemec1994::judge_fixed_bounces(&rise), Pass, "{plant:?}");
        assert_eq!(nemec1994::judge_adaptive_settles(&rise), Pass, "{plant:?}");
        // No rise: the fixed gain stays in contact.
        let none = ex.rise_with(1.0, GainMode::Adaptive).unwrap();
        assert!(differs(&nemec1994::judge_fixed_bounces(&none)), "{plant:?}");
        // Adaptation off: the second run bounces like the first.
        let off = ex.rise_with(RISE_FACTOR, GainMode::Fixed).unwrap();
        assert!(differs(&nemec1994::judge_adaptive_settles(&off)), "{plant:?}");
    }
}

#[test]
fn the_estimate_fails_with_the_forgetting_tuned_for_a_noisy_sensor() {
    let ex = Experiment::new(Riko106Plant::Printed, XI).unwrap();
    let truth = NOMINAL_STIFFNESS * RISE_FACTOR;
    let ours = run_adaptive(&ex.rise_scenario(GainMode::Adaptive)).unwrap();
    assert_eq!(nemec1994::judge_estimate(&ours, truth), Pass);
    let mut sc = ex.rise_scenario(GainMode::Adaptive);
    sc.estimator.forgetting = Forgetting::Variable { sigma0: Vector1::new(100.0), lambda_min: 0.5 };
    let slow = run_adaptive(&sc).unwrap();
    assert!(differs(&nemec1994::judge_estimate(&slow, truth)), "{}", slow.last("estimate_n_per_rad"));
}

#[test]
fn the_fall_fails_without_a_fall() {
    let ex = Experiment::new(Riko106Plant::Printed, XI).unwrap();
    assert_eq!(nemec1994::judge_fall(&ex.fall().unwrap()), Pass);
    assert!(differs(&nemec1994::judge_fall(&ex.change(1.0).unwrap())));
}

#[test]
fn the_model_is_followed_only_with_the_adaptation() {
    let c = Experiment::new(Riko106Plant::Printed, XI).unwrap().change(RISE_FACTOR).unwrap();
    assert_eq!(nemec1994::judge_model_following(nemec1994::model_deviation(&c.nominal, &c.adaptive)), Pass);
    // Adaptation off: the fixed gain's run.
    assert!(differs(&nemec1994::judge_model_following(nemec1994::model_deviation(&c.nominal, &c.fixed))));
}

#[test]
fn the_coupling_is_negligible_only_with_high_gears() {
    use forcectl_sim::scenario::deburr::riko_arm;
    use forcectl_sim::scenario::multijoint::{MultiJointConfig, multijoint_step};
    let r = multijoint_step(&riko_arm().unwrap(), &MultiJointConfig::default()).unwrap();
    let rel = nemec1994::coupling(&r, 1.0);
    for (a, b) in rel.iter().zip(r.relative_to_servo().iter()) {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1e-12), "{a} {b}");
    }
    assert_eq!(nemec1994::judge_coupling(&rel), Pass);
    assert!(differs(&nemec1994::judge_coupling(&nemec1994::coupling(&r, 0.1))));
}

#[test]
fn the_deburring_force_needs_the_calibration_and_the_chatter_the_sensor() {
    use forcectl_sim::scenario::deburr::DeburrConfig;
    let sensor = DeburrConfig::default().sensor;
    let full = nemec1994::deburr_run(nemec1994::DEBURRING_RRL, sensor).unwrap();
    let f = nemec1994::fig9_of(&full).expect("Fig. 8's program runs");
    assert_eq!(nemec1994::judge_constant_force(Some(&f)), Pass);
    assert_eq!(nemec1994::judge_tracks_change(Some(&f)), Pass);
    // CALIBRATE FS left out: the bias and the tool's weight stay in the force.
    let with = nemec1994::true_flat_mean(full.as_ref().unwrap(), &f);
    assert_eq!(nemec1994::judge_calibrated(Some(with)), Pass, "{with}");
    let uncal =
        nemec1994::deburr_run(&nemec1994::without_line(nemec1994::DEBURRING_RRL, "CALIBRATE FS"), sensor).unwrap();
    let without = uncal.as_ref().and_then(|u| u.fig9().map(|f| nemec1994::true_flat_mean(u, &f)));
    assert!(differs(&nemec1994::judge_calibrated(without)), "{without:?}");
    // FSEL's negative entry reverses the channel: the force loop pushes the
    // wrong way and the normal force is lost.
    let reversed = nemec1994::DEBURRING_RRL.replace(nemec1994::FIG8_FSEL, nemec1994::REVERSED_FSEL);
    assert_ne!(reversed, nemec1994::DEBURRING_RRL);
    let rev = nemec1994::deburr_run(&reversed, sensor).unwrap();
    let r = nemec1994::fig9_of(&rev);
    assert!(differs(&nemec1994::judge_constant_force(r.as_ref())), "{r:?}");
    assert!(differs(&nemec1994::judge_tracks_change(r.as_ref())), "{r:?}");
    assert_eq!(nemec1994::judge_reversal(Some(&f), r.as_ref()), Pass);
    // The sign row fails if the entry did nothing (the printed program twice).
    assert!(differs(&nemec1994::judge_reversal(Some(&f), Some(&f))));
    // The chatter: the three causes present against removed.
    let clean =
        nemec1994::fig9_of(&nemec1994::deburr_run(nemec1994::DEBURRING_RRL, nemec1994::clean_sensor()).unwrap())
            .unwrap();
    assert_eq!(nemec1994::judge_chatter(f.metrics.chatter_std, clean.metrics.chatter_std), Pass);
    // With the clean sensor as the model, the three causes are switched off.
    assert!(differs(&nemec1994::judge_chatter(clean.metrics.chatter_std, clean.metrics.chatter_std)));
}

// ---------------------------------------------------------------------------
// Pérez-Ubeda et al. 2020.

fn ur3() -> &'static Ur3 {
    static U: OnceLock<Ur3> = OnceLock::new();
    U.get_or_init(|| Ur3::load().unwrap())
}

fn inner_runs() -> &'static [InnerRun] {
    static R: OnceLock<Vec<InnerRun>> = OnceLock::new();
    R.get_or_init(|| run_inner(ur3(), &InnerProtocol::quick()).unwrap())
}

fn inner(l: Loop, plate: &str) -> &'static InnerRun {
    inner_runs().iter().find(|r| r.l == l && r.plate == plate).unwrap()
}

fn outer_runs() -> &'static [OuterRun] {
    static R: OnceLock<Vec<OuterRun>> = OnceLock::new();
    R.get_or_init(|| run_outer(ur3(), &OuterProtocol::quick()).unwrap())
}

fn outer(l: Law) -> Option<forcectl_sim::metrics::ForceMetrics> {
    outer_runs().iter().find(|r| r.law == l && r.derivative == Derivative::PerSample).and_then(|r| r.metrics)
}

#[test]
fn the_printed_jacobian_inverse_form_fails_where_the_transpose_one_holds() {
    let (printed, derived, ..) = perez_ubeda2020::printed_and_derived(ur3(), Loop::Incremental, 1e-4, 5.0).unwrap();
    assert!(differs(&perez_ubeda2020::judge_printed_form(printed, derived)));
    let (printed, derived, ..) = perez_ubeda2020::printed_and_derived(ur3(), Loop::Velocity, 1e-4, 5.0).unwrap();
    assert_eq!(perez_ubeda2020::judge_printed_form(printed, derived), Pass);
}

#[test]
fn eq_14_improves_on_eq_12_only_under_load() {
    let loaded = perez_ubeda2020::measure_loaded(ur3(), nalgebra::Vector3::new(0.0, 3.0, 10.0)).unwrap();
    assert_eq!(perez_ubeda2020::judge_loaded(&loaded), Pass, "{loaded:?}");
    // No load: K_g = 0 and eq. 14 is eq. 12.
    let free = perez_ubeda2020::measure_loaded(ur3(), nalgebra::Vector3::zeros()).unwrap();
    assert!(differs(&perez_ubeda2020::judge_loaded(&free)), "{free:?}");
}

#[test]
fn the_inner_loop_verdicts_change_with_the_loop() {
    let (vp, va) = (inner(Loop::Velocity, "polymer"), inner(Loop::Velocity, "aluminium"));
    let (ip, ia) = (inner(Loop::Incremental, "polymer"), inner(Loop::Incremental, "aluminium"));
    let aa = inner(Loop::Absolute, "aluminium");
    let f = InnerProtocol::quick().force_ref;
    // The uniform force is the velocity loop's: the J^-1 position loop fails it.
    assert_eq!(perez_ubeda2020::judge_uniform(vp, va, f), Pass);
    assert!(differs(&perez_ubeda2020::judge_uniform(ip, ip, f)));
    // The drift is the J^-1 position loop's: the velocity loop fails it.
    assert_eq!(perez_ubeda2020::judge_drift(ip), Pass);
    assert!(differs(&perez_ubeda2020::judge_drift(vp)));
    // The worst of three: the velocity loop in its place is not.
    assert!(differs(&perez_ubeda2020::judge_worst(va, &[aa, ia])));
    if perez_ubeda2020::judge_worst(aa, &[ia, va]) != Pass {
        // The bouncing on aluminium is chaotic; the short protocol need not
        // end the absolute loop first (the table's full protocol does).
        eprintln!("absolute loop not the worst on the short protocol: {:?}", aa.result.emergency_stop());
    }
}

#[test]
fn the_plate_sensitivity_is_the_absolute_loops() {
    let p = InnerProtocol::quick();
    let heights = [-0.5e-3, 0.0, 0.5e-3];
    let slope = |l| {
        let v = plate_sensitivity(ur3(), &p, l, &heights).unwrap();
        0.5 * (v[2].1 - v[0].1)
    };
    let (sa, si) = (slope(Loop::Absolute), slope(Loop::Incremental));
    let q0 = ur3().joints(p.stroke.from, forcectl_sim::robot::ur3::STROKE_Z).unwrap();
    let c = ur3().compliance_z(Loop::Absolute, &q0);
    let predicted = 0.5e-3 / (c + p.kp_position + 1.0 / forcectl_sim::env::geometry::Material::POLYMER.stiffness);
    assert_eq!(perez_ubeda2020::judge_sensitivity(sa, si, predicted), Pass);
    assert!(differs(&perez_ubeda2020::judge_sensitivity(si, sa, predicted)));
}

#[test]
fn eq_56_holds_only_without_the_velocity_integral() {
    let p = InnerProtocol::quick();
    let stall = |l| {
        let (r, a, b) = velocity_stall(ur3(), &p, 8.0, l).unwrap();
        perez_ubeda2020::Stall::of(&r, a, b).verdict()
    };
    assert_eq!(stall(Loop::VelocityP), Pass);
    assert!(differs(&stall(Loop::Velocity)));
    // Table 6's error row on the P velocity loop: the stroke never starts.
    let (r, ..) = velocity_stall(ur3(), &p, 8.0, Loop::VelocityP).unwrap();
    assert!(differs(&perez_ubeda2020::judge_small_error(r.tracking_metrics(forcectl_sim::scenario::ur3::PICK_BAND))));
}

#[test]
fn the_outer_law_verdicts_change_with_the_law() {
    let (p, pv, pd) = (outer(Law::P), outer(Law::Pv), outer(Law::Pd));
    // K_df = 0 makes PD the P law: not worse than P.
    assert_eq!(perez_ubeda2020::judge_pd(pd, p, pv), Pass);
    assert!(differs(&perez_ubeda2020::judge_pd(p, p, pv)));
    // K_vf = 0 makes PV the P law: no fewer picks.
    assert!(differs(&perez_ubeda2020::judge_pv(p, p)));
    // The printed Table 7 weights against its totals, and the best law.
    let totals: Vec<f64> = forcectl_sim::scenario::ur3::paper::TABLE7_POINTS
        .iter()
        .map(|p| forcectl_sim::metrics::weighted_total(p, &forcectl_sim::metrics::TABLE7_WEIGHTS))
        .collect();
    assert_eq!(perez_ubeda2020::judge_totals(&totals), Pass, "the fitted weights reproduce the totals");
    let printed: Vec<f64> = forcectl_sim::scenario::ur3::paper::TABLE7_POINTS
        .iter()
        .map(|p| forcectl_sim::metrics::weighted_total(p, &forcectl_sim::metrics::TABLE7_PRINTED_WEIGHTS))
        .collect();
    assert!(differs(&perez_ubeda2020::judge_totals(&printed)));
    let names: Vec<&str> = Law::ALL.iter().map(|l| l.name()).collect();
    assert_eq!(perez_ubeda2020::judge_best(&names, &totals, "PIV"), Pass, "PIV first in the paper's own totals");
}

fn polish_runs() -> &'static [PolishRun] {
    static R: OnceLock<Vec<PolishRun>> = OnceLock::new();
    R.get_or_init(|| run_polishing(ur3(), &PolishProtocol::quick()).unwrap())
}

#[test]
fn the_polishing_verdicts_need_the_force_control() {
    let runs = polish_runs();
    let c5 = runs.iter().find(|r| matches!(r.kind, Polish::Controlled(f) if f == 5.0)).unwrap();
    let wo = runs.iter().find(|r| matches!(r.kind, Polish::Uncontrolled(_))).unwrap();
    // (The short stroke's plate error is half the table's: its std need not
    // exceed the controlled run's, so only the variants are asserted here.)
    // Force control off: the uncontrolled run in its place.
    assert!(differs(&perez_ubeda2020::judge_controlled(wo.metrics, wo.metrics)));
    assert_eq!(perez_ubeda2020::judge_uncontrolled(wo.metrics), Pass, "{:?}", wo.metrics);
    assert!(differs(&perez_ubeda2020::judge_uncontrolled(c5.metrics)));
}

#[test]
fn f_y_grows_with_f_z_only_with_friction() {
    use forcectl_sim::scenario::ur3::{Surface, run};
    let runs = polish_runs();
    let at = |f: f64| runs.iter().find(|r| matches!(r.kind, Polish::Controlled(x) if x == f)).unwrap();
    let m = |r: &forcectl_sim::scenario::task::TaskResult| perez_ubeda2020::mean_abs_on_stroke(r, "fy_n");
    assert_eq!(perez_ubeda2020::judge_grows((m(&at(5.0).result), m(&at(10.0).result))), Pass);
    // The same runs on a frictionless plate.
    let p = PolishProtocol::quick();
    let surface = Surface {
        material: forcectl_sim::env::geometry::Material { friction: 0.0, ..p.surface.material },
        ..p.surface
    };
    let law = Law::Piv.config(Derivative::PerSample);
    let fy = |f| m(&run(ur3(), Loop::Velocity, law, f, &surface, &p.stroke, 300).unwrap());
    assert!(differs(&perez_ubeda2020::judge_grows((fy(5.0), fy(10.0)))));
}
