//! The task tick: conditioning → routing → phases → law at the phase's gain
//! scale → combination → guard (`TaskController`).

use forcectl::adapt::Adaptive;
use forcectl::controller::{
    ControllerInput, Fault, ForceControllerConfig, TaskController, TaskControllerConfig, TaskHooks, TaskInput,
};
use forcectl::law::{ForceLaw, LawInput};
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, GuardConfig, IncrementalPi, IncrementalPiConfig, OuterLaw, OuterLawConfig,
    OutputLimits, Phase, PhaseCommand, PhaseConfig, Rule, Scalar, Selection, SensorFault, StiffnessEstimatorConfig,
};
use nalgebra::{SVector, Vector1, Vector2};
use proptest::prelude::*;

const T: f64 = 0.01;
/// The surface, m from the start, and its stiffness, N/m.
const SURFACE: f64 = 0.002;
const K: f64 = 20_000.0;
const MAX_SPEED: f64 = 0.05;

fn config<S: Scalar, const N: usize, const M: usize>(
    fsel: [i8; N],
    normal: usize,
    sign: f64,
) -> TaskControllerConfig<S, N, M> {
    TaskControllerConfig {
        controller: ForceControllerConfig {
            conditioner: ConditionerConfig {
                range: rep(500.0),
                saturation: rep(400.0),
                deadband: rep(0.0),
                bias: rep(0.0),
                stuck_samples: 0,
            },
            selection: Selection::new(fsel).unwrap(),
            guard: GuardConfig {
                max_speed: rep(MAX_SPEED),
                max_deviation: rep(0.05),
                max_force: rep(300.0),
                period: S::of(T),
            },
            contact_threshold: rep(1.0),
        },
        phases: PhaseConfig { reach_band: S::of(0.2), ..PhaseConfig::new(S::of(T), S::of(0.01), S::of(0.005)) },
        normal,
        normal_sign: S::of(sign),
    }
}

fn rep<S: Scalar, const D: usize>(x: f64) -> SVector<S, D> {
    SVector::repeat(S::of(x))
}

fn pi<S: Scalar, const N: usize>(gain: f64, xi: f64) -> IncrementalPi<S, N> {
    let limits = OutputLimits {
        max: SVector::repeat(S::of(1.0)),
        max_rate: SVector::repeat(S::of(MAX_SPEED)),
        period: S::of(T),
    };
    IncrementalPi::new(IncrementalPiConfig {
        gain: SVector::repeat(S::of(gain)),
        xi: SVector::repeat(S::of(xi)),
        limits,
    })
    .unwrap()
}

fn sample1<S: Scalar>(x: f64, fd: f64) -> ControllerInput<S, 1, 1> {
    let v = |a: f64| Vector1::new(S::of(a));
    let f = K * (x - SURFACE).max(0.0);
    ControllerInput { raw: v(f), gravity: v(0.0), force_ref: v(fd), path: v(0.0), position: v(x), velocity: v(0.0) }
}

/// Ticks of a joint with an ideal position loop (it is where it was
/// commanded one tick before) approaching a spring surface `SURFACE` away:
/// the command per tick and the phase of each.
fn run<S: Scalar>(ticks: usize, fd: impl Fn(usize) -> f64) -> Vec<(f64, Phase, f64)> {
    let mut task = TaskController::new(config::<S, 1, 1>([1], 0, 1.0), pi::<S, 1>(2e-5, 0.5)).unwrap();
    let mut x = 0.0;
    (0..ticks)
        .map(|k| {
            let command = (k == 0).then_some(PhaseCommand::Approach);
            let out = task.step(&TaskInput { sample: sample1::<S>(x, fd(k)), sequence: None, command }, &mut ());
            x = out.command[0].to_f64();
            (x, out.phase.phase, out.phase.gain_scale.to_f64())
        })
        .collect()
}

/// The approach runs at the approach speed from where the robot is, the
/// contact tick engages the law on the last command and steps it at the
/// impact scale, the tracking holds the reference: the closed form of eq. 9
/// (`x(k) = x(k−1) + s K_f (e(k) − ξ e(k−1))`) with the scale `s` of each
/// phase, evaluated here independently.
#[test]
fn approach_impact_tracking_follow_the_closed_form() {
    let trace = run::<f64>(400, |_| 10.0);
    let (kf, xi, v) = (2e-5, 0.5, 0.01);
    let mut x = 0.0;
    let mut e_prev = None;
    for (k, &(cmd, phase, scale)) in trace.iter().enumerate() {
        let f = K * (x - SURFACE).max(0.0);
        let expected = match phase {
            Phase::Approach => x + v * T,
            Phase::Impact | Phase::Tracking => {
                let e = 10.0 - f;
                // Engaged on the last command: eq. 9 from the contact tick's error.
                let prev = e_prev.unwrap_or(e);
                e_prev = Some(e);
                x + scale * kf * (e - xi * prev)
            }
            other => panic!("tick {k}: unexpected phase {other}"),
        };
        assert!((cmd - expected).abs() < 1e-12, "tick {k} ({phase}): {cmd} vs {expected}");
        assert_eq!(
            scale,
            if phase == Phase::Impact {
                0.5
            } else if phase == Phase::Tracking {
                1.0
            } else {
                0.0
            }
        );
        x = cmd;
    }
    assert_eq!(trace.last().unwrap().1, Phase::Tracking);
    assert!((K * (x - SURFACE) - 10.0).abs() < 1e-6);
}

#[test]
fn f32_and_f64_agree_within_f32_tolerance() {
    let fd = |k: usize| if k < 200 { 10.0 } else { 25.0 };
    let a = run::<f64>(400, fd);
    let b = run::<f32>(400, fd);
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert_eq!(x.1, y.1, "tick {k}: phases differ");
        assert!((x.0 - y.0).abs() < 2e-7, "tick {k}: {} vs {}", x.0, y.0);
    }
}

/// Contact lost: the law is frozen (its output holds), the tool
/// re-approaches from where it is measured (not from the law's command
/// inside the surface) at the re-approach speed, and the law takes over
/// again without a jump.
#[test]
fn contact_loss_freezes_the_law_and_reapproaches_from_the_measured_position() {
    let mut task = TaskController::new(config::<f64, 1, 1>([1], 0, 1.0), pi::<f64, 1>(2e-5, 0.5)).unwrap();
    let mut x = 0.0;
    let mut surface = SURFACE;
    let mut lost = Vec::new();
    for k in 0..800 {
        if k == 300 {
            surface += 0.003; // the surface drops away
        }
        let f = K * (x - surface).max(0.0);
        let sample = ControllerInput { force_ref: Vector1::new(10.0), raw: Vector1::new(f), ..sample1::<f64>(x, 10.0) };
        // The robot lags: it is measured 0.1 mm short of its command.
        let measured = x - 1e-4;
        let sample = ControllerInput { position: Vector1::new(measured), ..sample };
        let command = (k == 0).then_some(PhaseCommand::Approach);
        let law_before = *task.controller().law().output();
        let out = task.step(&TaskInput { sample, sequence: None, command }, &mut ());
        if out.phase.phase == Phase::Lost {
            assert_eq!(out.law, law_before, "tick {k}: the law moved while contact was lost");
            let step = if lost.is_empty() { out.command[0] - measured } else { out.command[0] - x };
            assert!((step - 0.005 * T).abs() < 1e-15, "tick {k}: step {step}");
            lost.push(k);
        }
        x = out.command[0];
    }
    assert!(!lost.is_empty());
    assert_eq!(task.phase(), Phase::Tracking);
    assert!((K * (x - surface) - 10.0).abs() < 1e-3);
}

/// A negative normal sign: pressing along −x reads a negative force; the
/// approach moves along −x and the task settles at −10 N.
#[test]
fn a_negative_normal_approaches_along_the_negative_axis() {
    let mut task = TaskController::new(config::<f64, 1, 1>([1], 0, -1.0), pi::<f64, 1>(2e-5, 0.5)).unwrap();
    let mut x = 0.0;
    for k in 0..400 {
        let f = -K * (-x - SURFACE).max(0.0);
        let sample = ControllerInput { raw: Vector1::new(f), position: Vector1::new(x), ..sample1::<f64>(0.0, -10.0) };
        let command = (k == 0).then_some(PhaseCommand::Approach);
        let out = task.step(&TaskInput { sample, sequence: None, command }, &mut ());
        if k == 0 {
            assert!((out.command[0] + 0.01 * T).abs() < 1e-15);
        }
        x = out.command[0];
    }
    assert_eq!(task.phase(), Phase::Tracking);
    assert!((-K * (-x - SURFACE) + 10.0).abs() < 1e-3);
}

/// The gain scale means the same for every law: an outer P law at the
/// impact scale commands `s K_p e` relative to where it was engaged, the
/// adaptive PI runs at `s K_0 / K̂`.
#[test]
fn the_impact_scale_multiplies_the_loop_gain_of_every_law() {
    let limits = OutputLimits { max: Vector1::new(1.0), max_rate: Vector1::new(MAX_SPEED), period: T };
    let kp = 2e-5;
    let law = OuterLaw::new(OuterLawConfig::p(Vector1::new(kp), limits)).unwrap();
    let mut task = TaskController::new(config::<f64, 1, 1>([1], 0, 1.0), law).unwrap();
    // The same P law at half the gain, engaged by hand where the task's law
    // engages: the impact must follow it to the bit.
    let mut twin = OuterLaw::new(OuterLawConfig::p(Vector1::new(0.5 * kp), limits)).unwrap();
    let (mut x, mut impact) = (0.0, 0);
    for k in 0..300 {
        let command = (k == 0).then_some(PhaseCommand::Approach);
        let sample = sample1::<f64>(x, 10.0);
        let input = forcectl::OuterInput { force_ref: sample.force_ref, force: sample.raw, velocity: sample.velocity };
        let out = task.step(&TaskInput { sample, sequence: None, command }, &mut ());
        if out.phase.phase == Phase::Impact {
            if out.phase.event.is_some() {
                twin.engage(&Vector1::new(x), &input);
            }
            let expected = twin.step(&input)[0];
            assert!((out.command[0] - expected).abs() <= 1e-15, "tick {k}: {} vs {expected}", out.command[0]);
            impact += 1;
        }
        x = out.command[0];
    }
    assert!(impact > 10, "{impact} impact ticks");

    // The adaptive law: the scale multiplies K_f = K_0 / K̂ (K̂ at its
    // initial estimate here, the estimator disarmed).
    let est = StiffnessEstimatorConfig::nominal(Vector1::new(K), Vector1::new(1e-4));
    let gain = AdaptiveGainConfig {
        k0: Vector1::new(0.4),
        gain_min: Vector1::new(1e-6),
        gain_max: Vector1::new(1e-3),
        initial_gain: Vector1::new(2e-5),
    };
    let mut adaptive = Adaptive::new(pi::<f64, 1>(2e-5, 0.5), est, gain).unwrap();
    use forcectl::ScaledLaw;
    adaptive.rescale_gain(1.0, 0.5);
    let input = LawInput {
        force_ref: Vector1::new(10.0),
        force: Vector1::new(2.0),
        velocity: Vector1::new(0.0),
        position: Vector1::new(0.0),
        contact: [true],
    };
    let u = adaptive.step(&input)[0];
    assert!((u - 0.5 * 2e-5 * (8.0 - 0.5 * 0.0)).abs() < 1e-18, "{u}");
    assert_eq!(adaptive.law().gain()[0], 1e-5);
    adaptive.rescale_gain(0.5, 1.0);
    assert_eq!(adaptive.law().gain()[0], 2e-5);
}

/// Below full scale a Table 1 law's integral is held: a PI stepped at half
/// scale on a constant error changes its output by half its full-scale
/// proportional step and nothing more, while the same law at full scale
/// integrates `K_i T e` per tick; back at full scale it integrates again.
#[test]
fn the_impact_scale_holds_the_integral_of_a_table_1_law() {
    use forcectl::ScaledLaw;
    let limits = OutputLimits { max: Vector1::new(1.0), max_rate: Vector1::new(10.0), period: T };
    let (kp, ki) = (2e-3, 1e-2);
    let cfg = OuterLawConfig {
        transfer_time_constant: 1e9,
        ..OuterLawConfig::pi(Vector1::new(kp), Vector1::new(ki), limits)
    };
    let mut law = OuterLaw::new(cfg).unwrap();
    let x =
        forcectl::OuterInput { force_ref: Vector1::new(5.0), force: Vector1::new(3.0), velocity: Vector1::new(0.0) };
    let engaged = law.engage(&Vector1::new(0.01), &x)[0];
    law.rescale_gain(1.0, 0.5);
    for k in 0..20 {
        let u = law.step(&x)[0];
        // The transfer offset (0.01 here) decays by T/τ = 1e-11 per tick.
        assert!((u - engaged).abs() < 1e-11, "tick {k}: {u} moved from {engaged} on a constant error");
    }
    law.rescale_gain(0.5, 1.0);
    let u0 = *law.output();
    let u1 = law.step(&x)[0];
    assert!((u1 - u0[0] - ki * T * 2.0).abs() < 1e-12, "full scale integrates K_i T e: {}", u1 - u0[0]);
}

/// What a velocity interface tells the tick: the normal is commanded the
/// phase's velocity, the other force axes the path.
struct Velocity;

impl TaskHooks<f64> for Velocity {
    fn normal_command(&mut self, _target: f64, _position: f64, velocity: f64) -> f64 {
        velocity
    }

    fn held_command(&mut self, _last: f64, path: f64) -> f64 {
        path
    }
}

#[test]
fn hooks_form_the_commands_of_the_frozen_force_axes() {
    let cfg = TaskControllerConfig { normal: 1, ..config::<f64, 2, 2>([1, 2], 1, 1.0) };
    let mut task = TaskController::new(cfg, pi::<f64, 2>(2e-5, 0.5)).unwrap();
    let sample = ControllerInput {
        raw: Vector2::new(0.0, 0.0),
        gravity: Vector2::zeros(),
        force_ref: Vector2::new(0.0, 10.0),
        path: Vector2::new(0.003, 0.0),
        position: Vector2::new(0.0, 0.0),
        velocity: Vector2::zeros(),
    };
    let out = task.step(&TaskInput { sample, sequence: None, command: Some(PhaseCommand::Approach) }, &mut Velocity);
    // The approach velocity (10 mm/s) on the normal, the path (3 mm) on the
    // other force axis, each rate-limited by the guard to 0.5 of its unit
    // per tick from rest.
    assert!((out.command[1] - MAX_SPEED * T).abs() < 1e-15);
    assert!((out.command[0] - MAX_SPEED * T).abs() < 1e-15);
    // The position interface (`()`) holds the other force axis instead.
    let mut task = TaskController::new(cfg, pi::<f64, 2>(2e-5, 0.5)).unwrap();
    let out = task.step(&TaskInput { sample, sequence: None, command: Some(PhaseCommand::Approach) }, &mut ());
    assert_eq!(out.command[0], 0.0);
    assert!((out.command[1] - 0.01 * T).abs() < 1e-15);
}

/// A faulted sample holds the command and the phases, and is reported
/// once; the approach goes on with the next good sample.
#[test]
fn a_faulted_sample_holds_command_and_phases() {
    let mut task = TaskController::new(config::<f64, 1, 1>([1], 0, 1.0), pi::<f64, 1>(2e-5, 0.5)).unwrap();
    let mut x = 0.0;
    let mut faults = 0;
    // 0.1 mm per tick: 18 ticks stay clear of the surface 2 mm away.
    for k in 0..18 {
        let mut sample = sample1::<f64>(x, 10.0);
        if k % 10 == 5 {
            sample.raw[0] = f64::NAN;
        }
        let command = (k == 0).then_some(PhaseCommand::Approach);
        let out = task.step(&TaskInput { sample, sequence: None, command }, &mut ());
        if k % 10 == 5 {
            assert_eq!(out.fault, Some(Fault::Sensor(SensorFault::NotFinite { channel: 0 })));
            assert_eq!(out.command[0], x, "tick {k}: the command moved on a faulted sample");
            faults += 1;
        } else {
            assert_eq!(out.fault, None);
            assert!((out.command[0] - x - 0.01 * T).abs() < 1e-15);
        }
        assert_eq!(task.phase(), Phase::Approach);
        x = out.command[0];
    }
    assert_eq!(faults, 2);
}

/// A force above the guard's limit stops the motion and aborts the phases:
/// the law freezes behind the held command.
#[test]
fn a_force_stop_aborts_the_phases() {
    let mut task = TaskController::new(config::<f64, 1, 1>([1], 0, 1.0), pi::<f64, 1>(2e-5, 0.5)).unwrap();
    let go = TaskInput { sample: sample1::<f64>(0.0, 10.0), sequence: None, command: Some(PhaseCommand::Approach) };
    let first = task.step(&go, &mut ());
    let hit = ControllerInput { raw: Vector1::new(350.0), ..sample1::<f64>(first.command[0], 10.0) };
    let out = task.step(&TaskInput { sample: hit, sequence: None, command: None }, &mut ());
    assert!(matches!(out.fault, Some(Fault::Guard(forcectl::GuardFault::ForceLimit { axis: 0 }))));
    assert_eq!(out.command, first.command);
    assert_eq!(task.phase(), Phase::Idle);
}

#[test]
fn configuration_errors_name_the_field() {
    let e = TaskController::new(config::<f64, 2, 2>([1, 0], 1, 1.0), pi::<f64, 2>(2e-5, 0.5)).unwrap_err();
    assert_eq!((e.block, e.field, e.axis, e.value), ("TaskController", "controller.selection.fsel", Some(1), 0.0));
    let e = TaskController::new(config::<f64, 1, 1>([1], 1, 1.0), pi::<f64, 1>(2e-5, 0.5)).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("normal", 1.0, Rule::Below(1.0)));
    let e = TaskController::new(config::<f64, 1, 1>([1], 0, 0.5), pi::<f64, 1>(2e-5, 0.5)).unwrap_err();
    assert_eq!((e.field, e.value), ("normal_sign", 0.5));
    let mut cfg = config::<f64, 1, 1>([1], 0, 1.0);
    cfg.phases.approach_speed = -1.0;
    let e = TaskController::new(cfg, pi::<f64, 1>(2e-5, 0.5)).unwrap_err();
    assert_eq!((e.block, e.field), ("PhaseMachine", "approach_speed"));
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -500.0..500.0f64,
        1 => prop::sample::select(vec![f64::NAN, f64::INFINITY, f64::NEG_INFINITY, f64::MAX, -f64::MAX, 1e300, 0.0]),
    ]
}

fn any_command() -> impl Strategy<Value = Option<PhaseCommand>> {
    prop_oneof![
        8 => Just(None),
        1 => Just(Some(PhaseCommand::Approach)),
        1 => Just(Some(PhaseCommand::Depart)),
        1 => Just(Some(PhaseCommand::Abort)),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The task tick on arbitrary inputs and program commands, NaN and
    /// infinities included: no panic, every output finite, force-axis
    /// commands within the guard's speed limit, the law frozen whenever the
    /// phase does not put it in charge, a faulted sample holding the command.
    #[test]
    fn any_input_gives_finite_bounded_commands(
        ticks in prop::collection::vec((prop::array::uniform6(any_value()), any_command()), 1..80)
    ) {
        let mut task = TaskController::new(config::<f64, 2, 3>([2, 0], 0, 1.0), pi::<f64, 2>(2e-5, 0.5)).unwrap();
        let mut prev = 0.0;
        for (s, command) in ticks {
            let sample = ControllerInput {
                raw: nalgebra::Vector3::new(s[0], s[1], s[2]),
                gravity: nalgebra::Vector3::new(0.0, s[3].clamp(-1.0, 1.0), 0.0),
                force_ref: Vector2::new(s[4], 0.0),
                path: Vector2::new(0.0, s[5]),
                position: Vector2::new(s[3], s[5]),
                velocity: Vector2::new(s[4], s[0]),
            };
            let law_before = *task.controller().law().output();
            let out = task.step(&TaskInput { sample, sequence: None, command }, &mut ());
            prop_assert!(out.command.iter().all(|c| c.is_finite()));
            prop_assert!(out.force.iter().all(|c| c.is_finite()));
            prop_assert!(out.law.iter().all(|c| c.is_finite()));
            prop_assert!((out.command[0] - prev).abs() <= MAX_SPEED * T * (1.0 + 1e-12));
            if out.phase.gain_scale == 0.0 {
                prop_assert_eq!(out.law, law_before);
            }
            if matches!(out.fault, Some(Fault::Sensor(_))) {
                prop_assert_eq!(out.command[0], prev);
            }
            prev = out.command[0];
        }
    }
}
