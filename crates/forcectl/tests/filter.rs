//! The filters against their analytic responses: the Tustin transfer function
//! (exactly), the continuous prototype (within 1 % below the warping limit),
//! and the closed-form step responses stated in their doc comments.

use std::f64::consts::PI;

use forcectl::filter::{LowPass, LowPassConfig, StateVariableFilter, StateVariableFilterConfig};
use forcectl::{Rule, Scalar};
use nalgebra::{Complex, Vector1, Vector3};
use proptest::prelude::*;

/// Steady-state gain and phase of a SISO step function at `omega` rad/s,
/// measured by driving it with a sine for `settle` seconds and projecting
/// the output on sin/cos over a whole number of periods.
fn measure(mut step: impl FnMut(f64) -> f64, omega: f64, period: f64, settle: f64) -> Complex<f64> {
    // Choose a window of whole cycles that is a whole number of samples: pick
    // frequencies so that omega*period*samples_per_cycle = 2 pi exactly.
    let samples_per_cycle = (2.0 * PI / (omega * period)).round() as usize;
    let omega = 2.0 * PI / (samples_per_cycle as f64 * period);
    let settle_samples = (settle / period) as usize;
    let window = samples_per_cycle * 20;
    let (mut s, mut c) = (0.0, 0.0);
    for k in 0..settle_samples + window {
        let t = k as f64 * period;
        let y = step((omega * t).sin());
        if k >= settle_samples {
            s += y * (omega * t).sin();
            c += y * (omega * t).cos();
        }
    }
    // y = A sin(wt + phi) = A cos(phi) sin(wt) + A sin(phi) cos(wt)
    Complex::new(2.0 * s / window as f64, 2.0 * c / window as f64)
}

fn exact_omega(omega: f64, period: f64) -> f64 {
    let n = (2.0 * PI / (omega * period)).round();
    2.0 * PI / (n * period)
}

fn rel(a: Complex<f64>, b: Complex<f64>) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn lowpass_frequency_response_matches_tustin_and_continuous() {
    let (a, period) = (50.0, 0.001);
    for omega in [10.0, 50.0, 150.0] {
        let mut f = LowPass::<f64, 1>::new(LowPassConfig { pole: a, period }).unwrap();
        let w = exact_omega(omega, period);
        let measured = measure(|u| f.step(&Vector1::new(u))[0], w, period, 1.0);
        let (k, p) = f.coefficients();
        let z = Complex::from_polar(1.0, w * period);
        let tustin = k * (1.0 + 1.0 / z) / (1.0 - p / z);
        let continuous = Complex::new(a, 0.0) / Complex::new(a, w);
        assert!(rel(measured, tustin) < 1e-6, "w={w}: {measured} vs {tustin}");
        assert!(rel(measured, continuous) < 0.01, "w={w}: {measured} vs {continuous}");
    }
}

#[test]
fn svf_frequency_response_matches_tustin_and_continuous() {
    let (b, period) = (0.02, 0.001);
    for omega in [5.0, 50.0, 200.0] {
        let cfg = StateVariableFilterConfig { time_constant: b, period };
        let mut f = StateVariableFilter::<f64, 1>::new(cfg).unwrap();
        let w = exact_omega(omega, period);
        let measured = measure(|u| f.step(&Vector1::new(u))[0], w, period, 1.0);
        let (g, p) = f.coefficients();
        let z = Complex::from_polar(1.0, w * period);
        let tustin = g * (1.0 - 1.0 / z) / (1.0 - p / z);
        let jw = Complex::new(0.0, w);
        let continuous = jw / (jw * b + 1.0);
        assert!(rel(measured, tustin) < 1e-6, "w={w}: {measured} vs {tustin}");
        assert!(rel(measured, continuous) < 0.01, "w={w}: {measured} vs {continuous}");
    }
}

#[test]
fn lowpass_step_response_is_closed_form() {
    let (a, period) = (50.0_f64, 0.01);
    let mut f = LowPass::<f64, 1>::new(LowPassConfig { pole: a, period }).unwrap();
    let k = a * period / (2.0 + a * period);
    let p = (2.0 - a * period) / (2.0 + a * period);
    for n in 0..200 {
        let y = f.step(&Vector1::new(1.0))[0];
        let expected = 1.0 - (1.0 - k) * p.powi(n);
        assert!((y - expected).abs() < 1e-14, "k={n}: {y} vs {expected}");
    }
    // Sampled continuous response 1 - exp(-a t), within the Tustin error.
    let mut f = LowPass::<f64, 1>::new(LowPassConfig { pole: a, period: 1e-4 }).unwrap();
    let mut y = 0.0;
    for _ in 0..200 {
        y = f.step(&Vector1::new(1.0))[0];
    }
    let t = 199.0 * 1e-4;
    assert!((y - (1.0 - (-a * t).exp())).abs() < 1e-3);
}

#[test]
fn svf_step_response_is_closed_form() {
    let (b, period) = (0.05_f64, 0.01);
    let cfg = StateVariableFilterConfig { time_constant: b, period };
    let mut f = StateVariableFilter::<f64, 1>::new(cfg).unwrap();
    let g = 2.0 / (period + 2.0 * b);
    let p = (2.0 * b - period) / (2.0 * b + period);
    for n in 0..100 {
        let y = f.step(&Vector1::new(1.0))[0];
        assert!((y - g * p.powi(n)).abs() < 1e-13);
    }
    // And it is the sampled e^(-t/b)/b to within the bilinear warping.
    let cfg = StateVariableFilterConfig { time_constant: b, period: 1e-4 };
    let mut f = StateVariableFilter::<f64, 1>::new(cfg).unwrap();
    for n in 0..2000 {
        let y = f.step(&Vector1::new(1.0))[0];
        let t = n as f64 * 1e-4;
        if n > 0 {
            assert!((y - (-t / b).exp() / b).abs() < 2e-3 / b, "n={n}");
        }
    }
}

fn run_both<const N: usize>(inputs: &[f64]) -> (Vec<f64>, Vec<f32>) {
    let mut f64s = LowPass::<f64, 1>::new(LowPassConfig { pole: 50.0, period: 0.002 }).unwrap();
    let mut f32s = LowPass::<f32, 1>::new(LowPassConfig { pole: 50.0, period: 0.002 }).unwrap();
    let mut d64 =
        StateVariableFilter::<f64, 1>::new(StateVariableFilterConfig { time_constant: 0.05, period: 0.002 }).unwrap();
    let mut d32 =
        StateVariableFilter::<f32, 1>::new(StateVariableFilterConfig { time_constant: 0.05, period: 0.002 }).unwrap();
    let mut a = Vec::new();
    let mut b = Vec::new();
    for &u in inputs {
        let y = f64s.step(&Vector1::new(u))[0];
        a.push(y);
        a.push(d64.step(&Vector1::new(y))[0]);
        let y32 = f32s.step(&Vector1::new(u as f32))[0];
        b.push(y32);
        b.push(d32.step(&Vector1::new(y32))[0]);
    }
    (a, b)
}

#[test]
fn f32_and_f64_agree_within_f32_tolerance() {
    let inputs: Vec<f64> =
        (0..2000).map(|k| 10.0 * (0.013 * k as f64).sin() + if k > 700 { 5.0 } else { 0.0 }).collect();
    let (a, b) = run_both::<1>(&inputs);
    for (x, y) in a.iter().zip(&b) {
        let y = y.to_f64();
        assert!((x - y).abs() <= 1e-4 * (1.0 + x.abs()) * 10.0, "{x} vs {y}");
    }
}

#[test]
fn non_finite_samples_are_ignored() {
    let mut f = LowPass::<f64, 2>::new(LowPassConfig { pole: 50.0, period: 0.01 }).unwrap();
    let a = f.step(&nalgebra::Vector2::new(1.0, 1.0));
    let b = f.step(&nalgebra::Vector2::new(f64::NAN, 1.0));
    assert_eq!(a[0], b[0]);
    assert!(b[1] > a[1]);
    let c = f.step(&nalgebra::Vector2::new(f64::INFINITY, f64::MAX));
    assert_eq!(c[0], b[0]);
    assert!(c.iter().all(|x| x.is_finite()));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    /// The channels of a state-variable filter are independent: three
    /// channels fed samples with NaN, ±inf and overflowing values give, bit
    /// for bit, what three one-channel filters give, whether a step takes
    /// the whole-vector path (every output finite) or the per-channel one.
    #[test]
    fn svf_channels_are_independent_under_non_finite_samples(
        samples in proptest::collection::vec(proptest::array::uniform3(prop_oneof![
            6 => -10.0..10.0f64,
            1 => Just(f64::NAN),
            1 => Just(f64::INFINITY),
            1 => Just(f64::MAX),
            1 => Just(-f64::MAX),
        ]), 1..60),
    ) {
        let cfg = StateVariableFilterConfig { time_constant: 0.05, period: 0.01 };
        let mut three = StateVariableFilter::<f64, 3>::new(cfg).unwrap();
        let mut ones = [StateVariableFilter::<f64, 1>::new(cfg).unwrap(); 3];
        for s in samples {
            let y = three.step(&Vector3::from(s));
            for i in 0..3 {
                let yi = ones[i].step(&Vector1::new(s[i]))[0];
                prop_assert_eq!(y[i].to_bits(), yi.to_bits(), "channel {}", i);
                prop_assert!(yi.is_finite());
            }
        }
    }
}

/// Regression (found while writing the `main_tick` fuzz target): an `f32`
/// time constant above `MAX/2` was accepted although `2b` overflows, which
/// made the pole `inf/inf = NaN` and the filter (and the stiffness
/// estimator built on it) silently output zero for ever.
#[test]
fn svf_refuses_a_time_constant_whose_pole_would_be_nan() {
    let cfg = StateVariableFilterConfig { time_constant: 3e38_f32, period: 0.01 };
    let e = StateVariableFilter::<f32, 1>::new(cfg).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("time_constant", 3e38_f32 as f64, Rule::AtMost(f32::MAX as f64 / 4.0)));
    // The largest accepted one still filters: a unit ramp gives a positive,
    // finite derivative.
    let b = f32::MAX / 4.0;
    let mut svf =
        StateVariableFilter::<f32, 1>::new(StateVariableFilterConfig { time_constant: b, period: 0.01 }).unwrap();
    let (g, p) = svf.coefficients();
    assert!(g.is_finite() && p.is_finite() && p > 0.0 && p <= 1.0, "g = {g}, p = {p}");
    svf.step(&nalgebra::Vector1::new(0.0));
    let d = svf.step(&nalgebra::Vector1::new(1e30))[0];
    assert!(d.is_finite() && d > 0.0, "d = {d}");
}

#[test]
fn bad_configurations_name_field_and_value() {
    let e = LowPass::<f64, 1>::new(LowPassConfig { pole: -1.0, period: 0.01 }).unwrap_err();
    assert_eq!((e.block, e.field, e.value, e.rule), ("LowPass", "pole", -1.0, Rule::Positive));
    let e = LowPass::<f64, 1>::new(LowPassConfig { pole: 50.0, period: 0.0 }).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("period", 0.0, Rule::Positive));
    let e = LowPass::<f64, 1>::new(LowPassConfig { pole: 500.0, period: 0.01 }).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("pole", 500.0, Rule::Below(200.0)));
    let e = LowPass::<f32, 1>::new(LowPassConfig { pole: f32::NAN, period: 0.01 }).unwrap_err();
    assert_eq!((e.field, e.rule), ("pole", Rule::Finite));
    let cfg = StateVariableFilterConfig { time_constant: 0.004, period: 0.01 };
    let e = StateVariableFilter::<f64, 1>::new(cfg).unwrap_err();
    assert_eq!(
        (e.block, e.field, e.value, e.rule),
        ("StateVariableFilter", "time_constant", 0.004, Rule::Above(0.005))
    );
    let cfg = StateVariableFilterConfig { time_constant: 0.05, period: -0.01 };
    let e = StateVariableFilter::<f64, 1>::new(cfg).unwrap_err();
    assert_eq!((e.field, e.rule), ("period", Rule::Positive));
    assert!(e.to_string().contains("`period` = -0.01"));
}
