//! The fixed/adaptive stiffness engine: against the bare-law step scenario,
//! the contact at a stiffness change, the estimator on an exact regression,
//! and its refusals.

use forcectl::Rule;
use forcectl_sim::plant::TfPlant;
use std::sync::OnceLock;

use forcectl_sim::scenario::stiffness::XI;
use forcectl_sim::scenario::{
    ADAPTIVE_COLUMNS, AdaptiveScenario, ChangeMode, Experiment, GainMode, ReferenceStep, Riko106Plant, StepPlant,
    StepScenario, StiffnessChange, run_adaptive, run_step,
};

const S: u64 = 1_000_000_000;

/// The experiments' design on each plant, computed once (two gain searches).
fn experiment(plant: Riko106Plant) -> &'static Experiment {
    static EX: OnceLock<[Experiment; 2]> = OnceLock::new();
    let ex = EX.get_or_init(|| Riko106Plant::ALL.map(|p| Experiment::new(p, XI).unwrap()));
    &ex[plant as usize]
}

fn protocol(plant: Riko106Plant, mode: GainMode, factor: f64, test: bool) -> AdaptiveScenario {
    experiment(plant).scenario(mode, factor, test)
}

/// A plain step: 0 → 70 N at t = 0, no change, on `plant`.
fn plain(plant: Riko106Plant, mode: GainMode, seconds: u64) -> AdaptiveScenario {
    let mut sc = protocol(plant, mode, 1.0, false);
    sc.reference = vec![ReferenceStep { at_ns: 0, force: 70.0 }];
    sc.change = None;
    sc.duration_ns = seconds * S;
    sc
}

#[test]
fn fixed_gain_through_the_controller_is_the_bare_law() {
    // The composed controller (conditioning, FSEL routing, law, eq. 1,
    // guard) with everything out of the way is eq. 9 alone: the same force
    // sequence as the bare-law step scenario, which is written separately.
    for plant in Riko106Plant::ALL {
        let sc = plain(plant, GainMode::Fixed, 1);
        let r = run_adaptive(&sc).unwrap();
        let bare = run_step(&StepScenario {
            plant: plant.step_plant(),
            gain: sc.design.gain,
            xi: sc.design.xi,
            force_ref: 70.0,
            duration_ns: S,
            max_command: 1e3,
            max_rate: 1e5,
            ..StepScenario::riko106()
        })
        .unwrap();
        let (a, b) = (r.column("force_n"), bare.trace.column("force_n").unwrap());
        assert_eq!(a.len(), 100);
        assert_eq!(a.len(), b.len());
        for (k, (x, y)) in a.iter().zip(b).enumerate() {
            assert!((x - y).abs() < 1e-9, "{plant:?} k = {k}: {x} vs {y}");
        }
        assert_eq!(r.contact_losses(), bare.contact_losses);
        assert!(r.column("estimate_n_per_rad").iter().all(|v| v.is_nan()));
        assert!(r.column("gain_rad_per_n").iter().all(|&g| g == sc.design.gain));
    }
}

#[test]
fn the_estimator_stays_on_an_exact_regression() {
    // On the printed G(z) the force is K_se y exactly while in contact and
    // the estimator sees y itself: dF_f = 350 dy_f holds to rounding, every
    // prediction error is ~0, and the estimate and the gain do not move.
    let sc = plain(Riko106Plant::Printed, GainMode::Adaptive, 1);
    let r = run_adaptive(&sc).unwrap();
    assert_eq!(r.trace.names().collect::<Vec<_>>(), ADAPTIVE_COLUMNS);
    let updates = r.column("updating").iter().filter(|&&u| u > 0.5).count();
    assert!(updates > 20, "{updates} updates");
    for (&k, &g) in r.column("estimate_n_per_rad").iter().zip(r.column("gain_rad_per_n")) {
        assert!((k - 350.0).abs() < 1e-6 * 350.0, "estimate {k}");
        assert!((g - sc.design.gain).abs() < 1e-6 * sc.design.gain, "gain {g}");
    }
}

/// The printed-G(z) run held at 60 N with a change by `factor` at 2 s in
/// `mode`, and without a change: the force samples.
fn held(factor: f64, mode: ChangeMode) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let mut sc = protocol(Riko106Plant::Printed, GainMode::Fixed, factor, false);
    sc.reference.truncate(1);
    sc.duration_ns = 2 * S + 50_000_000;
    sc.change = Some(StiffnessChange { at_ns: 2 * S, factor, mode });
    let with = run_adaptive(&sc).unwrap();
    sc.change = None;
    let without = run_adaptive(&sc).unwrap();
    let k = with.column("stiffness_n_per_rad").to_vec();
    (with.column("force_n").to_vec(), without.column("force_n").to_vec(), k)
}

#[test]
fn a_force_continuous_change_does_not_move_the_force() {
    // Up to the change the runs are identical; at the first tick at the new
    // stiffness the plant has not yet seen any different command, and the
    // moved contact point gives exactly the old force.
    for factor in [4.0, 0.25] {
        let (with, without, k) = held(factor, ChangeMode::ForceContinuous);
        assert_eq!((k[199], k[200]), (350.0, 350.0 * factor));
        assert_eq!(with[..200], without[..200]);
        assert!((with[200] - without[200]).abs() < 1e-9, "{} vs {}", with[200], without[200]);
        assert!((with[200] - 60.0).abs() < 0.01);
    }
}

#[test]
fn at_a_fixed_contact_point_the_force_jumps_by_the_factor() {
    for factor in [4.0, 0.25] {
        let (with, without, _) = held(factor, ChangeMode::FixedContactPoint);
        assert_eq!(with[..200], without[..200]);
        // Same penetration, `factor` times the stiffness.
        assert!((with[200] - factor * without[200]).abs() < 1e-9, "{} N", with[200]);
    }
}

#[test]
fn loss_accounting_follows_the_contact_flag() {
    // The fixed gain after a fourfold rise bounces on the printed G(z),
    // whose contact is evaluated once per main tick: the losses counted at
    // the plant steps are the falling edges of the trace's contact flag.
    let r = run_adaptive(&protocol(Riko106Plant::Printed, GainMode::Fixed, 4.0, false)).unwrap();
    let flags = r.column("contact").iter().map(|&c| c > 0.5);
    assert_eq!(r.contact_losses(), forcectl_sim::metrics::contact_losses(flags));
    assert!(r.contact_losses() > 50);
    assert_eq!(r.losses_in(0.0, 2.0), 0);
    assert_eq!(r.losses_in(0.0, 100.0), r.contact_losses());
}

#[test]
fn the_design_is_the_root_locus_one() {
    // K_f makes the dominant pair's damping 0.5 on the nominal loop;
    // K_0 = K_f · 350.
    let d = experiment(Riko106Plant::Printed).design;
    let lp = forcectl_sim::design::ForceLoop::new(TfPlant::riko106().tf(), 350.0, XI).unwrap();
    assert!((lp.dominant_damping(d.gain).unwrap() - 0.5).abs() < 1e-6);
    assert!((d.k0() - 350.0 * d.gain).abs() < 1e-12);
    assert!(d.gain < d.critical_gain);
}

#[test]
fn bad_scenarios_are_refused() {
    let base = plain(Riko106Plant::Printed, GainMode::Adaptive, 1);
    let e = run_adaptive(&AdaptiveScenario { duration_ns: 1_000_000, ..base.clone() }).unwrap_err();
    assert_eq!((e.block, e.field, e.rule), ("AdaptiveScenario", "duration_ns", Rule::AtLeast(1e7)));
    let mut sc = base.clone();
    sc.reference = vec![ReferenceStep { at_ns: 0, force: 70.0 }, ReferenceStep { at_ns: 0, force: -1.0 }];
    let e = run_adaptive(&sc).unwrap_err();
    assert_eq!((e.field, e.axis, e.value, e.rule), ("reference.force", Some(1), -1.0, Rule::Positive));
    sc.reference = vec![ReferenceStep { at_ns: S, force: 70.0 }, ReferenceStep { at_ns: 0, force: 60.0 }];
    let e = run_adaptive(&sc).unwrap_err();
    assert_eq!((e.field, e.axis, e.value), ("reference.at_ns", Some(1), 0.0));
    let mut sc = base.clone();
    sc.change = Some(StiffnessChange { at_ns: 0, factor: 0.0, mode: ChangeMode::ForceContinuous });
    let e = run_adaptive(&sc).unwrap_err();
    assert_eq!((e.field, e.rule), ("change.factor", Rule::Positive));
    let mut sc = base.clone();
    sc.plant = StepPlant::Tf(TfPlant::new(&[0.1, 0.2], &[1.0, -0.5], 10_000_000).unwrap());
    let e = run_adaptive(&sc).unwrap_err();
    assert_eq!((e.field, e.value), ("plant.num", 0.1));
    let mut sc = base;
    sc.estimator.estimate_min[0] = -1.0;
    let e = run_adaptive(&sc).unwrap_err();
    assert_eq!((e.block, e.field), ("StiffnessEstimator", "estimate_min"));
}
