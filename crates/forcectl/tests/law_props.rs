//! Property tests of the force laws: for arbitrary valid configurations and
//! arbitrary inputs (NaN, ±inf, huge finite values included), with gain
//! changes and engages in between, no step panics, every output is finite and
//! within its magnitude and rate limits, and an axis with a non-finite input
//! holds its output; and the adaptive law's one-pass retune and step is the
//! retune then the step.

use forcectl::law::{AdaptableGain, ForceLaw, LawInput};
use forcectl::{
    IncrementalPi, IncrementalPiConfig, OuterGains, OuterInput, OuterLaw, OuterLawConfig, OutputLimits, Scalar,
};
use nalgebra::SVector;
use proptest::prelude::*;

const N: usize = 3;

/// Any input value: ordinary, huge, or not finite.
fn any_value() -> BoxedStrategy<f64> {
    prop_oneof![
        6 => -1e3..1e3_f64,
        1 => prop_oneof![Just(1e300), Just(-1e300), Just(3e38), Just(-3e38), Just(f64::MAX), Just(-f64::MAX)],
        1 => prop_oneof![Just(f64::NAN), Just(f64::INFINITY), Just(f64::NEG_INFINITY)],
        1 => Just(0.0),
    ]
    .boxed()
}

/// A valid gain: often zero, sometimes huge.
fn gain() -> BoxedStrategy<f64> {
    prop_oneof![2 => Just(0.0), 5 => 0.0..10.0_f64, 1 => 1e6..1e12_f64].boxed()
}

fn vector(s: impl Strategy<Value = f64> + Clone + 'static) -> BoxedStrategy<SVector<f64, N>> {
    [s.clone(), s.clone(), s].prop_map(SVector::from).boxed()
}

fn limits() -> impl Strategy<Value = OutputLimits<f64, N>> {
    let max = prop_oneof![1 => Just(0.0), 6 => 1e-3..100.0_f64, 1 => 1e30..1e35_f64];
    let rate = prop_oneof![6 => 1e-3..1e4_f64, 1 => 1e30..1e35_f64];
    (vector(max), vector(rate), 1e-4..0.1_f64).prop_map(|(max, max_rate, period)| OutputLimits {
        max,
        max_rate,
        period,
    })
}

fn gains() -> BoxedStrategy<OuterGains<f64, N>> {
    (vector(gain()), vector(gain()), vector(gain()), vector(gain()), vector(gain()))
        .prop_map(|(kp, kd, ki, kv, kff)| OuterGains { kp, kd, ki, kv, kff })
        .boxed()
}

fn outer_config() -> impl Strategy<Value = OuterLawConfig<f64, N>> {
    (gains(), vector(0.0..1e3_f64), 1e-3..10.0_f64, limits()).prop_map(
        |(gains, integral_max, transfer_time_constant, limits)| OuterLawConfig {
            gains,
            integral_max,
            transfer_time_constant,
            limits,
        },
    )
}

/// What happens at one tick: a step, possibly after a gain change or
/// instead an engage on a command.
#[derive(Clone, Debug)]
enum Op {
    Step,
    SetGains(OuterGains<f64, N>),
    Engage(SVector<f64, N>),
}

fn op() -> impl Strategy<Value = Op> {
    prop_oneof![8 => Just(Op::Step), 1 => gains().prop_map(Op::SetGains), 1 => vector(any_value()).prop_map(Op::Engage)]
}

fn input() -> impl Strategy<Value = OuterInput<f64, N>> {
    (vector(any_value()), vector(any_value()), vector(any_value()))
        .prop_map(|(force_ref, force, velocity)| OuterInput { force_ref, force, velocity })
}

fn cast<T: Scalar>(v: &SVector<f64, N>) -> SVector<T, N> {
    v.map(T::of)
}

/// Within the limits, with room for the rounding of `u(k-1) ± max_rate T`.
fn check_limits<T: Scalar>(
    u: &SVector<T, N>,
    prev: &SVector<T, N>,
    l: &OutputLimits<T, N>,
    rate_applies: bool,
) -> Result<(), TestCaseError> {
    let eps = if core::mem::size_of::<T>() == 4 { 1e-6 } else { 1e-14 };
    for i in 0..N {
        let (ui, pi) = (u[i].to_f64(), prev[i].to_f64());
        let (max, step) = (l.max[i].to_f64(), (l.max_rate[i] * l.period).to_f64());
        prop_assert!(ui.is_finite(), "axis {i}: {ui}");
        prop_assert!(ui.abs() <= max, "axis {i}: |{ui}| > {max}");
        if rate_applies {
            prop_assert!((ui - pi).abs() <= step * (1.0 + eps) + eps * max, "axis {i}: {pi} -> {ui}, step {step}");
        }
    }
    Ok(())
}

/// `cfg` in the precision `T`.
fn cast_config<T: Scalar>(cfg: &OuterLawConfig<f64, N>) -> OuterLawConfig<T, N> {
    OuterLawConfig {
        gains: cast_gains(&cfg.gains),
        integral_max: cast(&cfg.integral_max),
        transfer_time_constant: T::of(cfg.transfer_time_constant),
        limits: OutputLimits {
            max: cast(&cfg.limits.max),
            max_rate: cast(&cfg.limits.max_rate),
            period: T::of(cfg.limits.period),
        },
    }
}

fn cast_gains<T: Scalar>(g: &OuterGains<f64, N>) -> OuterGains<T, N> {
    OuterGains { kp: cast(&g.kp), kd: cast(&g.kd), ki: cast(&g.ki), kv: cast(&g.kv), kff: cast(&g.kff) }
}

fn cast_input<T: Scalar>(x: &OuterInput<f64, N>) -> OuterInput<T, N> {
    OuterInput { force_ref: cast(&x.force_ref), force: cast(&x.force), velocity: cast(&x.velocity) }
}

fn run_outer<T: Scalar>(cfg: OuterLawConfig<f64, N>, ops: &[(Op, OuterInput<f64, N>)]) -> Result<(), TestCaseError> {
    let cfg = cast_config::<T>(&cfg);
    let l = cfg.limits;
    // f32 may round a tiny period or rate to a product that is still valid;
    // every configuration drawn here is valid in both precisions.
    let mut law = OuterLaw::<T, N>::new(cfg).map_err(|e| TestCaseError::fail(e.to_string()))?;
    for (op, x) in ops {
        let x = cast_input(x);
        let prev = *law.output();
        let (u, rate_applies) = match op {
            Op::Step => (law.step(&x), true),
            Op::SetGains(g) => {
                law.set_gains(&cast_gains(g)).map_err(|e| TestCaseError::fail(e.to_string()))?;
                prop_assert_eq!(law.output(), &prev, "set_gains moved the output");
                (law.step(&x), true)
            }
            // Engage takes over a command from elsewhere: no rate limit.
            Op::Engage(cmd) => (law.engage(&cast(cmd), &x), false),
        };
        check_limits(&u, &prev, &l, rate_applies)?;
        for i in 0..N {
            let finite = x.force_ref[i].finite() && x.force[i].finite() && x.velocity[i].finite();
            if !finite {
                prop_assert_eq!(u[i], prev[i], "axis {} must hold on a non-finite input", i);
            }
            prop_assert!(law.integral()[i].finite() && law.transfer_offset()[i].finite());
            prop_assert!(law.integral()[i].abs() <= cfg.integral_max[i]);
        }
    }
    Ok(())
}

/// The adaptive law's one pass, [`AdaptableGain::step_at_loop_gain`], and
/// the two passes it replaces, `set_loop_gain` then `step`, leave the same
/// state and give the same output, bit for bit, whatever the gains offered.
fn run_one_pass<T: Scalar>(
    cfg: OuterLawConfig<f64, N>,
    ticks: &[(SVector<f64, N>, OuterInput<f64, N>)],
) -> Result<(), TestCaseError> {
    let mut one = OuterLaw::<T, N>::new(cast_config(&cfg)).map_err(|e| TestCaseError::fail(e.to_string()))?;
    let mut two = one;
    let bits = |v: &SVector<T, N>| v.map(|x| x.to_f64().to_bits());
    for (k, (gain, x)) in ticks.iter().enumerate() {
        let (gain, x) = (cast::<T>(gain), cast_input::<T>(x));
        let input = LawInput {
            force_ref: x.force_ref,
            force: x.force,
            velocity: x.velocity,
            position: SVector::zeros(),
            contact: [true; N],
        };
        let u = one.step_at_loop_gain(&gain, &input);
        two.set_loop_gain(&gain);
        let w = ForceLaw::step(&mut two, &input);
        prop_assert_eq!(bits(&u), bits(&w), "tick {}: output", k);
        prop_assert_eq!(one.gains(), two.gains(), "tick {}: gains", k);
        prop_assert_eq!(bits(one.integral()), bits(two.integral()), "tick {}: integral", k);
        prop_assert_eq!(bits(one.transfer_offset()), bits(two.transfer_offset()), "tick {}: offset", k);
        prop_assert_eq!(one.saturation(), two.saturation(), "tick {}: saturation", k);
    }
    Ok(())
}

fn run_incremental<T: Scalar>(
    gain: SVector<f64, N>,
    xi: SVector<f64, N>,
    limits: OutputLimits<f64, N>,
    ops: &[(Option<SVector<f64, N>>, SVector<f64, N>)],
) -> Result<(), TestCaseError> {
    let l = OutputLimits { max: cast(&limits.max), max_rate: cast(&limits.max_rate), period: T::of(limits.period) };
    let cfg = IncrementalPiConfig { gain: cast(&gain), xi: cast(&xi), limits: l };
    let mut pi = IncrementalPi::<T, N>::new(cfg).map_err(|e| TestCaseError::fail(e.to_string()))?;
    for (new_gain, e) in ops {
        let prev = *pi.output();
        if let Some(g) = new_gain {
            pi.set_gain(&cast(g)).map_err(|e| TestCaseError::fail(e.to_string()))?;
            prop_assert_eq!(pi.output(), &prev);
        }
        let e: SVector<T, N> = cast(e);
        let q = pi.step(&e);
        check_limits(&q, &prev, &l, true)?;
        for i in 0..N {
            if !e[i].finite() {
                prop_assert_eq!(q[i], prev[i]);
            }
        }
    }
    Ok(())
}

fn positive_gain() -> BoxedStrategy<f64> {
    prop_oneof![6 => 1e-4..10.0_f64, 1 => 1e6..1e12_f64].boxed()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn outer_law_outputs_stay_finite_and_limited(
        cfg in outer_config(),
        ops in prop::collection::vec((op(), input()), 1..40),
    ) {
        run_outer::<f64>(cfg, &ops)?;
        run_outer::<f32>(cfg, &ops)?;
    }

    #[test]
    fn one_pass_retune_and_step_is_the_two_passes(
        cfg in outer_config(),
        ticks in prop::collection::vec(
            (vector(prop_oneof![4 => positive_gain(), 1 => any_value(), 1 => Just(0.0)]), input()),
            1..40,
        ),
    ) {
        run_one_pass::<f64>(cfg, &ticks)?;
        run_one_pass::<f32>(cfg, &ticks)?;
    }

    #[test]
    fn incremental_pi_outputs_stay_finite_and_limited(
        gain in vector(positive_gain()),
        xi in vector(0.0..=1.0_f64),
        limits in limits(),
        ops in prop::collection::vec(
            (prop::option::weighted(0.2, vector(positive_gain())), vector(any_value())),
            1..40,
        ),
    ) {
        run_incremental::<f64>(gain, xi, limits, &ops)?;
        run_incremental::<f32>(gain, xi, limits, &ops)?;
    }
}
