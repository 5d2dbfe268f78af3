//! The step path allocates nothing: 100 000 steps of every core block under a
//! counting global allocator.

mod common;

use common::alloc_counter::{Counting, allocations_during};
use forcectl::filter::{LowPass, LowPassConfig, StateVariableFilter, StateVariableFilterConfig};
use nalgebra::SVector;

#[global_allocator]
static ALLOC: Counting = Counting;

const STEPS: usize = 100_000;

/// A deterministic, varied input sequence (no allocation to produce it).
fn input<const N: usize>(k: usize) -> SVector<f64, N> {
    SVector::from_fn(|i, _| ((k * (i + 1)) as f64 * 0.37).sin() * 10.0)
}

#[test]
fn filters_allocate_nothing() {
    let mut lp = LowPass::<f64, 6>::new(LowPassConfig { pole: 50.0, period: 0.002 }).unwrap();
    let mut svf =
        StateVariableFilter::<f64, 6>::new(StateVariableFilterConfig { time_constant: 0.05, period: 0.002 }).unwrap();
    let (n, acc) = allocations_during(|| {
        let mut acc = 0.0;
        for k in 0..STEPS {
            let y = lp.step(&input(k));
            acc += svf.step(&y)[0];
        }
        acc
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "filters allocated {n} times in {STEPS} steps");
}

#[test]
fn sensor_conditioning_and_gravity_allocate_nothing() {
    use forcectl::sensor::{
        Conditioner, ConditionerConfig, STANDARD_GRAVITY, ToolGravity, ToolGravityConfig, ToolModel,
    };
    use nalgebra::{Rotation3, Vector3};

    let range = SVector::<f64, 6>::new(200.0, 200.0, 200.0, 10.0, 10.0, 10.0);
    let mut cond = Conditioner::<f64, 6>::new(ConditionerConfig {
        range,
        saturation: range * 0.9,
        deadband: SVector::repeat(0.05),
        bias: SVector::repeat(0.5),
        stuck_samples: 50,
    })
    .unwrap();
    let tool = ToolModel { mass: 0.9, com: Vector3::new(0.01, 0.0, 0.08) };
    let grav =
        ToolGravity::new(ToolGravityConfig { tool, gravity: Vector3::new(0.0, 0.0, -STANDARD_GRAVITY) }).unwrap();
    let (n, (acc, faults)) = allocations_during(|| {
        let (mut acc, mut faults) = (0.0, 0usize);
        for k in 0..STEPS {
            let t = k as f64 * 0.002;
            let r = Rotation3::from_euler_angles(t.sin(), (0.7 * t).cos(), 0.3 * t);
            // Every 97th sample is out of range, so the fault path runs too.
            let raw = if k % 97 == 0 { input::<6>(k) * 100.0 } else { input::<6>(k) };
            let out = cond.step(&raw, &grav.wrench(&r));
            faults += usize::from(out.fault.is_some());
            acc += out.value[2];
        }
        (acc, faults)
    });
    assert!(acc.is_finite() && faults > 0);
    assert_eq!(n, 0, "conditioning allocated {n} times in {STEPS} steps");
}

#[test]
fn calibration_allocates_nothing() {
    use forcectl::sensor::{
        BiasCalibration, BiasCalibrationConfig, CalibrationStatus, STANDARD_GRAVITY, ToolGravity, ToolGravityConfig,
        ToolIdentification, ToolIdentificationConfig, ToolModel,
    };
    use nalgebra::{Rotation3, Vector3};

    let g = Vector3::new(0.0, 0.0, -STANDARD_GRAVITY);
    let grav = ToolGravity::new(ToolGravityConfig {
        tool: ToolModel { mass: 0.9, com: Vector3::new(0.01, 0.0, 0.08) },
        gravity: g,
    })
    .unwrap();
    let spread = SVector::<f64, 6>::new(1.0, 1.0, 1.0, 0.1, 0.1, 0.1);
    let mut bias = BiasCalibration::new(BiasCalibrationConfig { samples: 500, max_spread: spread }).unwrap();
    let mut ident = ToolIdentification::new(ToolIdentificationConfig {
        poses: 4,
        samples_per_pose: 100,
        max_spread: spread,
        gravity: g,
    })
    .unwrap();
    let poses = [
        Rotation3::identity(),
        Rotation3::from_euler_angles(1.5, 0.0, 0.0),
        Rotation3::from_euler_angles(0.0, 1.5, 0.0),
        Rotation3::from_euler_angles(2.5, -0.6, 1.0),
    ];
    let offset = SVector::<f64, 6>::new(1.0, -2.0, 3.0, 0.1, -0.2, 0.05);
    let (n, done) = allocations_during(|| {
        let mut done = 0usize;
        for k in 0..STEPS {
            let r = &poses[(k / 100) % 4];
            let load = grav.wrench(r);
            // Noise of ±0.01 N (N m), within the spread bounds; a spike every
            // 5003 samples exercises the refusal path.
            let spike = if k % 5003 == 0 { 10.0 } else { 0.0 };
            let raw = offset + load + input::<6>(k) * 0.001 + SVector::repeat(spike);
            match bias.step(&raw, None, &load, false) {
                CalibrationStatus::Done(_) => {
                    done += 1;
                    bias.restart();
                }
                CalibrationStatus::Refused(_) => bias.restart(),
                CalibrationStatus::Collecting { .. } => {}
            }
            match ident.step(&raw, None, r, false) {
                CalibrationStatus::Done(_) => {
                    done += 1;
                    ident.restart();
                }
                CalibrationStatus::Refused(_) => ident.restart(),
                CalibrationStatus::Collecting { .. } => {}
            }
        }
        done
    });
    assert!(done > 100, "only {done} calibrations finished");
    assert_eq!(n, 0, "calibration allocated {n} times in {STEPS} steps");
}

#[test]
fn hybrid_selection_and_guard_allocate_nothing() {
    use forcectl::{Guard, GuardConfig, Selection};

    let sel = Selection::<6, 3>::new([0, 1, 0, 0, 2, 3]).unwrap();
    let mut guard = Guard::<f64, 6>::new(GuardConfig {
        max_speed: SVector::repeat(0.01),
        max_deviation: SVector::repeat(0.5),
        max_force: SVector::repeat(9.0),
        period: 0.01,
    })
    .unwrap();
    let (n, (acc, stops)) = allocations_during(|| {
        let (mut acc, mut stops) = (0.0, 0usize);
        for k in 0..STEPS {
            let f = sel.forces(&input::<3>(k));
            let y = sel.combine(&(f * 1e-3), &input::<6>(k + 1));
            let out = guard.step(&sel, &y, &y, &y, &f);
            if out.fault.is_some() {
                stops += 1;
                guard.clear();
            }
            acc += out.command[1] + sel.matrix::<f64>()[(1, 1)];
        }
        (acc, stops)
    });
    assert!(acc.is_finite() && stops > 0);
    assert_eq!(n, 0, "hybrid and guard allocated {n} times in {STEPS} steps");
}

#[test]
fn timing_allocates_nothing() {
    use forcectl::timing::{
        AxisLink, AxisLinkConfig, DelayLine, DelayLineConfig, Interpolator, InterpolatorConfig, KnotVelocity, SetPoint,
    };
    let mut line = DelayLine::<f64, 6, 8>::new(DelayLineConfig { delay: 3, fill: SVector::zeros() }).unwrap();
    let cfg = InterpolatorConfig { period_ns: 10_000_000, velocity: KnotVelocity::Backward3 };
    let mut interp = Interpolator::<f64, 6>::new(cfg).unwrap();
    let mut link = AxisLink::<f64, 6, 4>::new(AxisLinkConfig::default()).unwrap();
    let (n, acc) = allocations_during(|| {
        let mut acc = 0.0;
        for k in 0..STEPS {
            let t = k as u64 * 10_000_000;
            let q = line.push(&input(k));
            interp.push(t, &SetPoint::at_rest(q));
            link.main_tick(t, &SetPoint::at_rest(input(k)));
            // Six axis ticks of 1.6 ms per main period, at drifting phases.
            for j in 0..6u64 {
                let ta = t + j * 1_600_000 + (k as u64 % 4) * 400_000;
                acc += interp.evaluate(ta).position[0] + link.axis_tick(ta).velocity[5];
            }
        }
        acc
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "timing allocated {n} times in {STEPS} steps");
}

#[test]
fn adaptation_allocates_nothing() {
    use forcectl::adapt::{AdaptiveGain, AdaptiveGainConfig, Forgetting, StiffnessEstimator, StiffnessEstimatorConfig};
    let mut cfg = StiffnessEstimatorConfig::<f64, 6>::nominal(SVector::repeat(350.0), SVector::repeat(0.01));
    cfg.forgetting = Forgetting::Variable { sigma0: SVector::repeat(3.6e4), lambda_min: 0.9 };
    let mut est = StiffnessEstimator::new(cfg).unwrap();
    est.arm();
    let mut gain = AdaptiveGain::new(AdaptiveGainConfig {
        k0: SVector::<f64, 6>::repeat(21.0),
        gain_min: SVector::repeat(0.005),
        gain_max: SVector::repeat(0.1),
        initial_gain: SVector::repeat(0.06),
    })
    .unwrap();
    let (n, acc) = allocations_during(|| {
        let mut acc = 0.0;
        for k in 0..STEPS {
            let x = input::<6>(k) * 0.01;
            let f = x * 350.0 + input::<6>(k + 7) * 0.01;
            let contact = [k % 1000 > 10; 6];
            let kh = est.step(&f, &x, &contact);
            acc += gain.step(&kh, &est.has_data())[0];
        }
        acc
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "adaptation allocated {n} times in {STEPS} steps");
}

/// A deterministic input for the force laws, with a NaN now and then so the
/// hold path runs too.
fn law_input(k: usize) -> forcectl::OuterInput<f64, 6> {
    let mut force = input::<6>(k + 7);
    if k.is_multiple_of(997) {
        force[2] = f64::NAN;
    }
    forcectl::OuterInput { force_ref: SVector::repeat(5.0), force, velocity: input::<6>(k + 3) * 0.01 }
}

#[test]
fn outer_laws_allocate_nothing() {
    use forcectl::{OuterGains, OuterLaw, OuterLawConfig, OutputLimits};
    let limits = OutputLimits { max: SVector::repeat(0.05), max_rate: SVector::repeat(0.5), period: 0.002 };
    let g = SVector::<f64, 6>::repeat;
    let configs = [
        OuterLawConfig::p(g(0.001), limits),
        OuterLawConfig::pd(g(0.001), g(0.00003), limits),
        OuterLawConfig::pv(g(0.001), g(0.03), limits),
        OuterLawConfig::pi(g(0.001), g(0.0001), limits),
        OuterLawConfig::pid(g(0.001), g(0.00003), g(0.0001), limits),
        OuterLawConfig::piv(g(0.001), g(0.0001), g(0.03), limits),
        OuterLawConfig::p_ff(g(0.001), g(1e-6), limits),
    ];
    let other = OuterGains { kp: g(0.002), kd: g(0.0), ki: g(0.0002), kv: g(0.01), kff: g(0.0) };
    for cfg in configs {
        let mut law = OuterLaw::<f64, 6>::new(cfg).unwrap();
        let (n, acc) = allocations_during(|| {
            let mut acc = 0.0;
            for k in 0..STEPS {
                let x = law_input(k);
                match k % 5000 {
                    1000 => law.set_gains(&other).unwrap(),
                    3000 => law.set_gains(&cfg.gains).unwrap(),
                    _ => {}
                }
                let u = if k.is_multiple_of(20_000) { law.engage(&SVector::repeat(0.01), &x) } else { law.step(&x) };
                acc += u[0] + u[2];
            }
            acc
        });
        assert!(acc.is_finite());
        assert_eq!(n, 0, "{:?} allocated {n} times in {STEPS} steps", cfg.gains);
    }
}

#[test]
fn incremental_pi_and_limiter_allocate_nothing() {
    use forcectl::{IncrementalPi, IncrementalPiConfig, Limiter, OutputLimits};
    let limits = OutputLimits { max: SVector::repeat(0.1), max_rate: SVector::repeat(0.5), period: 0.01 };
    let cfg = IncrementalPiConfig { gain: SVector::repeat(0.06), xi: SVector::repeat(0.997), limits };
    let mut pi = IncrementalPi::<f64, 6>::new(cfg).unwrap();
    let mut lim = Limiter::<f64, 6>::new(limits).unwrap();
    let (n, acc) = allocations_during(|| {
        let mut acc = 0.0;
        for k in 0..STEPS {
            // The adaptive gain retunes K_f every tick.
            pi.set_gain(&SVector::repeat(0.04 + 0.02 * ((k as f64) * 1e-3).sin().abs())).unwrap();
            let mut e = input::<6>(k);
            if k.is_multiple_of(997) {
                e[1] = f64::INFINITY;
            }
            let q = pi.step(&e);
            acc += lim.step(&(q * 2.0))[0];
            if k.is_multiple_of(50_000) {
                pi.reset(&SVector::zeros(), &e);
            }
        }
        acc
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "incremental PI allocated {n} times in {STEPS} steps");
}

/// The whole 6-axis adaptive main tick: conditioning, FSEL routing, PIV with
/// the adaptive gain (estimator + gain), hybrid combination, guard, and the
/// main→axis exchange with interpolation at the axis ticks.
#[test]
fn whole_adaptive_main_tick_allocates_nothing() {
    use forcectl::adapt::Adaptive;
    use forcectl::controller::{ControllerInput, ForceController, ForceControllerConfig};
    use forcectl::{
        AdaptiveGainConfig, AxisLink, AxisLinkConfig, ConditionerConfig, GuardConfig, OuterLaw, OuterLawConfig,
        OutputLimits, Selection, SetPoint, StiffnessEstimatorConfig,
    };
    let r = SVector::<f64, 6>::repeat;
    let limits = OutputLimits { max: r(0.05), max_rate: r(0.5), period: 0.01 };
    let piv = OuterLaw::new(OuterLawConfig::piv(r(0.001), r(0.0001), r(0.03), limits)).unwrap();
    let est = StiffnessEstimatorConfig::nominal(r(350.0), r(1e-4));
    let gain = AdaptiveGainConfig { k0: r(0.35), gain_min: r(1e-5), gain_max: r(0.01), initial_gain: r(0.001) };
    let mut law = Adaptive::new(piv, est, gain).unwrap();
    law.arm();
    let cfg = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: r(200.0),
            saturation: r(150.0),
            deadband: r(0.05),
            bias: r(0.1),
            stuck_samples: 50,
        },
        selection: Selection::new([0, 0, 3, 0, 5, 6]).unwrap(),
        guard: GuardConfig { max_speed: r(0.1), max_deviation: r(1.0), max_force: r(180.0), period: 0.01 },
        contact_threshold: r(1.0),
    };
    let mut ctl = ForceController::new(cfg, law).unwrap();
    let mut link = AxisLink::<f64, 6, 4>::new(AxisLinkConfig::default()).unwrap();
    let (n, acc) = allocations_during(|| {
        let mut acc = 0.0;
        for k in 0..STEPS {
            let t = k as u64 * 10_000_000;
            let x = input::<6>(k) * 0.001;
            let input = ControllerInput {
                raw: x * 350.0 + input::<6>(k + 11) * 0.01,
                gravity: SVector::zeros(),
                force_ref: r(5.0),
                path: x,
                position: x,
                velocity: input::<6>(k + 5) * 0.01,
            };
            let out = ctl.step(&input);
            link.main_tick(t, &SetPoint::at_rest(out.command));
            for j in 0..6u64 {
                acc += link.axis_tick(t + j * 1_600_000).position[2];
            }
        }
        acc
    });
    assert!(acc.is_finite());
    assert_eq!(n, 0, "the main tick allocated {n} times in {STEPS} ticks");
}

/// The whole task tick (conditioning, routing, the phases, the adaptive
/// PIV at the phase's gain scale, eq. 1, guard) through every phase: an
/// ideal position loop pressing on a spring surface that drops away now
/// and then (contact lost, re-approach), a depart and a new approach.
#[test]
fn whole_task_tick_allocates_nothing() {
    use forcectl::adapt::Adaptive;
    use forcectl::controller::{
        ControllerInput, ForceControllerConfig, TaskController, TaskControllerConfig, TaskInput,
    };
    use forcectl::{
        AdaptiveGainConfig, ConditionerConfig, GuardConfig, OuterLaw, OuterLawConfig, OutputLimits, Phase,
        PhaseCommand, PhaseConfig, Selection, StiffnessEstimatorConfig,
    };
    let r = SVector::<f64, 6>::repeat;
    let limits = OutputLimits { max: r(0.05), max_rate: r(0.5), period: 0.01 };
    let piv = OuterLaw::new(OuterLawConfig::piv(r(1e-5), r(1e-5), r(1e-3), limits)).unwrap();
    let est = StiffnessEstimatorConfig::nominal(r(2e4), r(1e-4));
    let gain = AdaptiveGainConfig { k0: r(0.2), gain_min: r(1e-7), gain_max: r(1e-3), initial_gain: r(1e-5) };
    let mut law = Adaptive::new(piv, est, gain).unwrap();
    law.arm();
    let controller = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: r(200.0),
            saturation: r(150.0),
            deadband: r(0.0),
            bias: r(0.0),
            stuck_samples: 50,
        },
        selection: Selection::new([0, 0, 3, 0, 5, 6]).unwrap(),
        guard: GuardConfig { max_speed: r(0.1), max_deviation: r(1.0), max_force: r(180.0), period: 0.01 },
        contact_threshold: r(1.0),
    };
    let cfg =
        TaskControllerConfig { controller, phases: PhaseConfig::new(0.01, 0.02, 0.005), normal: 2, normal_sign: 1.0 };
    let mut task = TaskController::new(cfg, law).unwrap();
    let (n, (phases, z)) = allocations_during(|| {
        let (mut phases, mut z) = ([false; 7], 0.0_f64);
        for k in 0..STEPS {
            let j = k % 1000;
            // The surface 2 mm below the start, 3 mm lower between ticks 400 and 600.
            let surface = if (400..600).contains(&j) { 0.005 } else { 0.002 };
            let f = 2e4 * (z - surface).max(0.0);
            let raw = SVector::<f64, 6>::from_fn(|i, _| if i == 2 { f } else { 0.0 }) + input::<6>(k) * 0.01;
            let sample = ControllerInput {
                raw,
                gravity: SVector::zeros(),
                force_ref: r(5.0),
                path: SVector::zeros(),
                position: SVector::from_fn(|i, _| if i == 2 { z } else { 0.0 }),
                velocity: SVector::zeros(),
            };
            let command = match j {
                0 => Some(PhaseCommand::Approach),
                800 => Some(PhaseCommand::Depart),
                _ => None,
            };
            let out = task.step(&TaskInput { sample, sequence: Some(k as u32), command }, &mut ());
            phases[out.phase.phase as usize] = true;
            z = out.command[2];
        }
        (phases, z)
    });
    assert!(z.is_finite());
    for p in [Phase::Approach, Phase::Impact, Phase::Tracking, Phase::Lost, Phase::Depart, Phase::Done] {
        assert!(phases[p as usize], "the run never reached {p}");
    }
    assert_eq!(n, 0, "the task tick allocated {n} times in {STEPS} ticks");
}

#[test]
fn task_phases_allocate_nothing() {
    use forcectl::{Phase, PhaseCommand, PhaseConfig, PhaseInput, PhaseMachine};
    let mut m = PhaseMachine::<f64>::new(PhaseConfig::new(0.01, 0.02, 0.01)).unwrap();
    let (n, (events, faults, phases)) = allocations_during(|| {
        let (mut events, mut faults, mut phases) = (0usize, 0usize, [false; 7]);
        for k in 0..STEPS {
            // A contact task every 500 ticks: approach, press (a force
            // rising to the 5 N reference), dips that lose contact, depart.
            let j = k % 500;
            let force = match j {
                0..=49 => 0.0,
                50..=199 => (0.1 * (j - 49) as f64).min(6.0),
                200..=209 => 0.0,
                _ => 5.0 + input::<1>(k)[0] * 0.05,
            };
            let force = if k % 1009 == 0 { f64::NAN } else { force };
            let command = match j {
                0 => Some(PhaseCommand::Approach),
                400 => Some(PhaseCommand::Depart),
                499 => Some(PhaseCommand::Abort),
                _ => None,
            };
            let out = m.step(&PhaseInput { force, force_ref: 5.0, command });
            events += usize::from(out.event.is_some());
            faults += usize::from(out.fault.is_some());
            phases[out.phase as usize] = true;
        }
        (events, faults, phases)
    });
    assert!(events > 0 && faults > 0);
    let all = [Phase::Idle, Phase::Approach, Phase::Impact, Phase::Tracking, Phase::Lost, Phase::Depart, Phase::Done];
    assert!(all.iter().all(|&p| phases[p as usize]), "{phases:?}");
    assert_eq!(n, 0, "the phase machine allocated {n} times in {STEPS} steps");
}

/// The fault detection of a main loop: the sequenced main tick (stale
/// samples every 7th tick), the cross-check against a second force
/// estimate, the main-tick watchdog on a jittering clock and the axis
/// side's starvation with every 5th hand-over lost.
#[test]
fn fault_detection_allocates_nothing() {
    use forcectl::controller::{ControllerInput, ForceController, ForceControllerConfig};
    use forcectl::sensor::{CrossCheck, CrossCheckConfig};
    use forcectl::timing::{TickMonitor, TickMonitorConfig};
    use forcectl::{
        AxisLink, AxisLinkConfig, ConditionerConfig, GuardConfig, IncrementalPi, IncrementalPiConfig, OutputLimits,
        Selection, SetPoint,
    };
    let r = SVector::<f64, 3>::repeat;
    let limits = OutputLimits { max: r(0.05), max_rate: r(0.5), period: 0.01 };
    let pi = IncrementalPi::new(IncrementalPiConfig { gain: r(0.001), xi: r(0.8), limits }).unwrap();
    let cfg = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: r(200.0),
            saturation: r(150.0),
            deadband: r(0.0),
            bias: r(0.0),
            stuck_samples: 50,
        },
        selection: Selection::new([1, 2, 3]).unwrap(),
        guard: GuardConfig { max_speed: r(0.1), max_deviation: r(1.0), max_force: r(180.0), period: 0.01 },
        contact_threshold: r(1.0),
    };
    let mut ctl = ForceController::new(cfg, pi).unwrap();
    let mut check = CrossCheck::new(CrossCheckConfig { tolerance: r(0.5), samples: 3 }).unwrap();
    let mut watchdog = TickMonitor::new(TickMonitorConfig::main_10ms(1_000_000)).unwrap();
    let mut link = AxisLink::<f64, 3, 4>::new(AxisLinkConfig::default()).unwrap();
    let (n, (acc, faults)) = allocations_during(|| {
        let (mut acc, mut faults) = (0.0, 0usize);
        for k in 0..STEPS {
            let t = k as u64 * 10_000_000 + (k as u64 % 3) * 700_000;
            let x = input::<3>(k) * 0.001;
            let estimate = x * 350.0 + input::<3>(k + 3) * 0.01;
            let tick = ControllerInput {
                raw: x * 350.0,
                gravity: SVector::zeros(),
                force_ref: r(5.0),
                path: x,
                position: x,
                velocity: SVector::zeros(),
            };
            let seq = (k - usize::from(k % 7 == 6)) as u32;
            let out = ctl.step_sequenced(&tick, seq);
            faults += usize::from(out.fault.is_some());
            faults += usize::from(check.step(&out.force, &estimate).is_some());
            faults += usize::from(watchdog.tick(t).is_some());
            if k % 5 != 4 {
                link.main_tick(t, &SetPoint::at_rest(out.command));
            }
            for j in 0..6u64 {
                let ta = t + j * 1_600_000;
                acc += link.axis_tick(ta).position[1];
                faults += usize::from(link.starved_ns(ta).is_some());
            }
        }
        (acc, faults)
    });
    assert!(acc.is_finite() && faults > 0);
    assert_eq!(n, 0, "fault detection allocated {n} times in {STEPS} ticks");
}
