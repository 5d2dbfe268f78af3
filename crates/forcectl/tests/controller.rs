//! The composed main tick: conditioning → routing → law → combination → guard.

use forcectl::adapt::Adaptive;
use forcectl::controller::{ControllerInput, Fault, ForceController, ForceControllerConfig};
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, GuardConfig, GuardFault, IncrementalPi, IncrementalPiConfig, OuterLaw,
    OuterLawConfig, OutputLimits, Rule, Scalar, Selection, SensorFault, StiffnessEstimatorConfig,
};
use nalgebra::{SVector, Vector1, Vector2};
use proptest::prelude::*;

const T: f64 = 0.01;

fn conditioner<S: Scalar, const M: usize>() -> ConditionerConfig<S, M> {
    ConditionerConfig {
        range: SVector::repeat(S::of(500.0)),
        saturation: SVector::repeat(S::of(400.0)),
        deadband: SVector::zeros(),
        bias: SVector::zeros(),
        stuck_samples: 0,
    }
}

fn guard<S: Scalar, const N: usize>() -> GuardConfig<S, N> {
    GuardConfig {
        max_speed: SVector::repeat(S::of(2.0)),
        max_deviation: SVector::repeat(S::of(0.05)),
        max_force: SVector::repeat(S::of(300.0)),
        period: S::of(T),
    }
}

fn config<S: Scalar, const N: usize, const M: usize>(fsel: [i8; N]) -> ForceControllerConfig<S, N, M> {
    ForceControllerConfig {
        conditioner: conditioner(),
        selection: Selection::new(fsel).unwrap(),
        guard: guard(),
        contact_threshold: SVector::repeat(S::of(1.0)),
    }
}

fn pi<S: Scalar, const N: usize>(gain: f64, xi: f64) -> IncrementalPi<S, N> {
    let limits =
        OutputLimits { max: SVector::repeat(S::of(1.0)), max_rate: SVector::repeat(S::of(2.0)), period: S::of(T) };
    IncrementalPi::new(IncrementalPiConfig {
        gain: SVector::repeat(S::of(gain)),
        xi: SVector::repeat(S::of(xi)),
        limits,
    })
    .unwrap()
}

fn input1(f: f64, fd: f64, q: f64) -> ControllerInput<f64, 1, 1> {
    let v = Vector1::new;
    ControllerInput { raw: v(f), gravity: v(0.0), force_ref: v(fd), path: v(0.0), position: v(q), velocity: v(0.0) }
}

/// An ideal position loop (the joint is where it was commanded one tick
/// earlier) on a spring of stiffness `k` at q = 0: the closed loop is
/// `F(k+1) = F(k) + k K_f (e(k) − ξ e(k−1))`, evaluated here independently.
#[test]
fn single_joint_with_ideal_inner_loop_follows_the_closed_form_recurrence() {
    let (k, kf, xi, fd): (f64, f64, f64, f64) = (350.0, 0.002, 0.5, 10.0);
    let mut ctl = ForceController::new(config::<f64, 1, 1>([1]), pi::<f64, 1>(kf, xi)).unwrap();
    let (mut q, mut f_ref, mut e_prev): (f64, f64, f64) = (0.0, 0.0, 0.0);
    for n in 0..200 {
        let f = k * q;
        assert!((f - f_ref).abs() < 1e-12, "tick {n}: {f} vs {f_ref}");
        let out = ctl.step(&input1(f, fd, q));
        assert_eq!(out.fault, None);
        q = out.command[0];
        let e = fd - f_ref;
        f_ref += k * kf * (e - xi * e_prev);
        e_prev = e;
    }
    assert!((k * q - fd).abs() < 1e-9);
}

#[test]
fn a_faulted_sample_holds_the_command_and_never_reaches_the_law() {
    let k = 350.0;
    let run = |nan_at: Option<usize>| {
        let mut ctl = ForceController::new(config::<f64, 1, 1>([1]), pi::<f64, 1>(0.002, 0.5)).unwrap();
        let mut q = 0.0;
        let mut commands = Vec::new();
        for n in 0..60 {
            let f = if Some(n) == nan_at { f64::NAN } else { k * q };
            let out = ctl.step(&input1(f, 10.0, q));
            if Some(n) == nan_at {
                assert_eq!(out.fault, Some(Fault::Sensor(SensorFault::NotFinite { channel: 0 })));
                assert_eq!(out.command[0], q, "the command is held");
                continue; // the tick did not happen for the loop
            }
            q = out.command[0];
            commands.push(q);
        }
        commands
    };
    let clean = run(None);
    let faulted = run(Some(20));
    // Skipping tick 20 leaves the law exactly where it was: the faulted run
    // is the clean run one tick late.
    assert_eq!(&faulted[..20], &clean[..20]);
    for (a, b) in faulted[20..].iter().zip(&clean[20..]) {
        assert!((a - b).abs() < 1e-15);
    }
}

#[test]
fn position_axes_follow_the_path_and_force_axes_the_law_with_fsel_sign() {
    // Axis 0 position controlled, axis 1 force controlled on channel 1
    // reversed (the sensor reads pressing as negative).
    let mut ctl = ForceController::new(config::<f64, 2, 1>([0, -1]), pi::<f64, 2>(0.001, 0.0)).unwrap();
    let input = ControllerInput {
        raw: Vector1::new(-4.0),
        gravity: Vector1::zeros(),
        force_ref: Vector2::new(99.0, 10.0),
        path: Vector2::new(0.01, 0.5),
        position: Vector2::new(0.01, 0.0),
        velocity: Vector2::zeros(),
    };
    let out = ctl.step(&input);
    assert_eq!(out.force, Vector2::new(0.0, 4.0));
    assert_eq!(out.contact, [false, true]);
    assert_eq!(out.command[0], 0.01);
    // K_f (e − ξ e_prev) with ξ = 0: 0.001 (10 − 4).
    assert!((out.command[1] - 0.006).abs() < 1e-15);
}

#[test]
fn the_force_limit_stops_the_motion_until_cleared() {
    let mut ctl = ForceController::new(config::<f64, 1, 1>([1]), pi::<f64, 1>(0.002, 0.5)).unwrap();
    let a = ctl.step(&input1(5.0, 10.0, 0.0)).command[0];
    let out = ctl.step(&input1(350.0, 10.0, 0.0));
    assert_eq!(out.fault, Some(Fault::Guard(GuardFault::ForceLimit { axis: 0 })));
    assert_eq!(out.command[0], a);
    let out = ctl.step(&input1(5.0, 10.0, 0.0));
    assert_eq!(out.command[0], a, "latched");
    ctl.clear_fault();
    let out = ctl.step(&input1(5.0, 10.0, 0.0));
    assert_eq!(out.fault, None);
    assert!(out.command[0] > a);
}

#[test]
fn engage_takes_over_the_current_command_without_a_step() {
    let limits = OutputLimits { max: Vector1::new(1.0), max_rate: Vector1::new(2.0), period: T };
    let law = OuterLaw::new(OuterLawConfig::pi(Vector1::new(0.001), Vector1::new(0.01), limits)).unwrap();
    let mut ctl = ForceController::new(config::<f64, 1, 1>([1]), law).unwrap();
    let at = input1(2.0, 10.0, 0.3);
    ctl.engage(&Vector1::new(0.3), &at);
    let out = ctl.step(&at);
    // u(k) = u(k−1) + K_i T e(k) for an unchanged error (bumpless PI).
    assert!((out.command[0] - (0.3 + 0.01 * T * 8.0)).abs() < 1e-12);
}

/// Nemec & Zlajpah 1994 §2.3 on an ideal inner loop: the stiffness rises fourfold mid-run
/// and the adaptive gain brings `K_f K̂_se` back to `K_0`.
#[test]
fn adaptive_law_restores_the_loop_gain_after_a_stiffness_rise() {
    let v = Vector1::<f64>::new;
    let k0 = 0.7; // K_f K_se of the nominal design, dimensionless here
    let est = StiffnessEstimatorConfig::nominal(v(350.0), v(1e-5));
    let gain = AdaptiveGainConfig { k0: v(k0), gain_min: v(1e-4), gain_max: v(0.01), initial_gain: v(0.002) };
    let law = Adaptive::new(pi::<f64, 1>(0.002, 0.5), est, gain).unwrap();
    let mut ctl = ForceController::new(config::<f64, 1, 1>([1]), law).unwrap();
    ctl.law_mut().arm();
    let mut q = 0.0;
    let mut min_force_late = f64::INFINITY;
    for n in 0..1500 {
        let k = if n < 500 { 350.0 } else { 1400.0 };
        // A square-wave reference keeps the estimator excited.
        let fd = if (n / 100) % 2 == 0 { 10.0 } else { 20.0 };
        let out = ctl.step(&input1(k * q, fd, q));
        q = out.command[0];
        if n > 1300 {
            min_force_late = min_force_late.min(k * q);
        }
    }
    let law = ctl.law();
    let k_hat = law.estimator().estimate()[0];
    let k_f = law.gain().gain()[0];
    assert!((k_hat / 1400.0 - 1.0).abs() < 0.05, "estimate {k_hat}");
    assert!((k_f * k_hat - k0).abs() < 1e-12);
    assert!(min_force_late > 5.0, "stays in contact, min force {min_force_late}");
}

#[test]
fn f32_and_f64_agree_within_f32_tolerance() {
    let mut a = ForceController::new(config::<f64, 1, 1>([1]), pi::<f64, 1>(0.002, 0.5)).unwrap();
    let mut b = ForceController::new(config::<f32, 1, 1>([1]), pi::<f32, 1>(0.002, 0.5)).unwrap();
    let (mut qa, mut qb) = (0.0_f64, 0.0_f32);
    for n in 0..300 {
        let fd = if n < 150 { 10.0 } else { 25.0 };
        qa = a.step(&input1(350.0 * qa, fd, qa)).command[0];
        let v = Vector1::<f32>::new;
        let ib = ControllerInput {
            raw: v(350.0 * qb),
            gravity: v(0.0),
            force_ref: v(fd as f32),
            path: v(0.0),
            position: v(qb),
            velocity: v(0.0),
        };
        qb = b.step(&ib).command[0];
        assert!((qa - qb.to_f64()).abs() < 1e-5 * (1.0 + qa.abs()), "tick {n}: {qa} vs {qb}");
    }
}

#[test]
fn bad_contact_threshold_names_field_axis_and_value() {
    let mut cfg = config::<f64, 2, 1>([0, 1]);
    cfg.contact_threshold = Vector2::new(1.0, -0.5);
    let e = ForceController::new(cfg, pi::<f64, 2>(0.002, 0.5)).unwrap_err();
    assert_eq!(
        (e.block, e.field, e.axis, e.value, e.rule),
        ("ForceController", "contact_threshold", Some(1), -0.5, Rule::NonNegative)
    );
    // A block's own error passes through unchanged.
    let mut cfg = config::<f64, 1, 1>([1]);
    cfg.guard.period = 0.0;
    let e = ForceController::new(cfg, pi::<f64, 1>(0.002, 0.5)).unwrap_err();
    assert_eq!((e.block, e.field), ("Guard", "period"));
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -500.0..500.0f64,
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -f64::MAX, 1e300, 0.0]),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The whole tick on arbitrary inputs, NaN and infinities included: no
    /// panic, every output finite, force-axis commands within the law's
    /// magnitude limit and the guard's speed limit.
    #[test]
    fn any_input_gives_finite_bounded_commands(samples in prop::collection::vec(prop::array::uniform6(any_value()), 1..60)) {
        let mut ctl = ForceController::new(config::<f64, 2, 3>([2, 0]), pi::<f64, 2>(0.002, 0.5)).unwrap();
        let mut prev = 0.0;
        for s in samples {
            let input = ControllerInput {
                raw: nalgebra::Vector3::new(s[0], s[1], s[2]),
                gravity: nalgebra::Vector3::new(0.0, s[3].clamp(-1.0, 1.0), 0.0),
                force_ref: Vector2::new(s[4], 0.0),
                path: Vector2::new(0.0, s[5]),
                position: Vector2::new(s[3], s[5]),
                velocity: Vector2::new(s[4], s[0]),
            };
            let out = ctl.step(&input);
            prop_assert!(out.command.iter().all(|c| c.is_finite()));
            prop_assert!(out.force.iter().all(|c| c.is_finite()));
            prop_assert!(out.command[0].abs() <= 1.0);
            prop_assert!((out.command[0] - prev).abs() <= 2.0 * T * (1.0 + 1e-12));
            prev = out.command[0];
        }
    }
}

/// The spring loop of the closed-form test, stepped with sequence numbers;
/// at the ticks in `stale` the sensor re-delivers the previous sample.
fn sequenced_loop<S: Scalar>(stale: &[usize], ticks: usize) -> Vec<(f64, Option<Fault>)> {
    let mut ctl = ForceController::new(config::<S, 1, 1>([1]), pi::<S, 1>(0.002, 0.5)).unwrap();
    let (mut q, mut last_raw, mut seq) = (0.0f64, 0.0f64, 0u32);
    let mut out = Vec::new();
    for n in 0..ticks {
        let raw = if stale.contains(&n) {
            last_raw
        } else {
            seq += 1;
            350.0 * q
        };
        last_raw = raw;
        let v = |x: f64| Vector1::new(S::of(x));
        let input = ControllerInput {
            raw: v(raw),
            gravity: v(0.0),
            force_ref: v(10.0),
            path: v(0.0),
            position: v(q),
            velocity: v(0.0),
        };
        let o = ctl.step_sequenced(&input, seq);
        if o.fault.is_none() {
            q = o.command[0].to_f64();
        }
        out.push((o.command[0].to_f64(), o.fault));
    }
    out
}

#[test]
fn a_stale_sample_holds_the_command_and_the_law_continues_after_it() {
    // Ticks 20–24 re-deliver tick 19's sample. Each is flagged on itself
    // with the command held; afterwards the law continues as if those ticks
    // had not happened: the run is the clean run five ticks late.
    let clean = sequenced_loop::<f64>(&[], 60);
    let faulted = sequenced_loop::<f64>(&[20, 21, 22, 23, 24], 65);
    assert_eq!(&faulted[..20], &clean[..20]);
    for (n, (c, f)) in faulted[20..25].iter().enumerate() {
        assert_eq!(*f, Some(Fault::Sensor(SensorFault::Stale { channel: 0 })), "tick {}", n + 20);
        assert_eq!(*c, clean[19].0, "tick {}: held", n + 20);
    }
    for (a, b) in faulted[25..].iter().zip(&clean[20..]) {
        assert_eq!(a, b);
    }
}

#[test]
fn without_sequence_numbers_a_dropout_is_integrated() {
    // The same dropout through `step`: the repeated reading is taken for a
    // new one (no fault with stuck_samples = 0) and the law moves on it.
    let mut ctl = ForceController::new(config::<f64, 1, 1>([1]), pi::<f64, 1>(0.002, 0.5)).unwrap();
    let first = ctl.step(&input1(2.0, 10.0, 0.0));
    let again = ctl.step(&input1(2.0, 10.0, 0.0));
    assert_eq!(again.fault, None);
    // K_f (e − ξ e_prev) = 0.002 (8 − 0.5 · 8) more.
    assert!((again.command[0] - first.command[0] - 0.008).abs() < 1e-15);
}

#[test]
fn sequenced_ticks_f32_agree_with_f64() {
    let stale = [7, 8, 30, 31, 32, 33, 90];
    let (a, b) = (sequenced_loop::<f32>(&stale, 150), sequenced_loop::<f64>(&stale, 150));
    for (n, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x.1, y.1, "tick {n}");
        assert!((x.0 - y.0).abs() <= 1e-6 * (1.0 + y.0.abs()), "tick {n}: {} vs {}", x.0, y.0);
    }
}
