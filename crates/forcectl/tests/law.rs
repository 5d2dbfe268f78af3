//! The force laws: output limiting, the incremental PI of Nemec & Zlajpah 1994 eq. 9 against
//! its transfer function, anti-windup, bumpless gain change and engage, held
//! axes on non-finite input, f32/f64 agreement and configuration errors.
//!
//! The hand-computed sequences of every law are in `law_sequences.rs`, the
//! property tests over arbitrary inputs in `law_props.rs`.

use forcectl::law::{AdaptableGain, DEFAULT_TRANSFER_TIME_CONSTANT};
use forcectl::{
    ConfigError, IncrementalPi, IncrementalPiConfig, Interval, Limiter, OuterGains, OuterInput, OuterLaw,
    OuterLawConfig, OutputLimits, Rule, Saturation,
};
use nalgebra::{SVector, Vector1, Vector2, Vector3};

// ---------------------------------------------------------------------------
// Helpers
// ---------------------------------------------------------------------------

fn limits<const N: usize>(max: f64, max_rate: f64, period: f64) -> OutputLimits<f64, N> {
    OutputLimits { max: SVector::repeat(max), max_rate: SVector::repeat(max_rate), period }
}

/// Limits that the tests' signals never reach.
fn wide<const N: usize>(period: f64) -> OutputLimits<f64, N> {
    limits(1e6, 1e9, period)
}

fn v1(x: f64) -> Vector1<f64> {
    Vector1::new(x)
}

fn x1(force_ref: f64, force: f64, velocity: f64) -> OuterInput<f64, 1> {
    OuterInput { force_ref: v1(force_ref), force: v1(force), velocity: v1(velocity) }
}

fn gains1(kp: f64, kd: f64, ki: f64, kv: f64, kff: f64) -> OuterGains<f64, 1> {
    OuterGains { kp: v1(kp), kd: v1(kd), ki: v1(ki), kv: v1(kv), kff: v1(kff) }
}

/// A varied, deterministic single-axis input sequence (a contact-like ramp
/// with ripple), never saturating laws with gains around 0.01.
fn ramp(k: usize) -> OuterInput<f64, 1> {
    let t = k as f64;
    x1(5.0 + 0.5 * (0.21 * t).sin(), 4.0 * (1.0 - (-0.1 * t).exp()) + 0.3 * (0.77 * t).cos(), 0.02 * (0.5 * t).sin())
}

/// The non-integral terms `K_p e + K_d Δe/T − K_v ẋ + K_ff f_d` of a law,
/// recomputed here from the inputs.
fn terms(g: &OuterGains<f64, 1>, period: f64, x: &OuterInput<f64, 1>, prev: &OuterInput<f64, 1>) -> f64 {
    let e = x.force_ref[0] - x.force[0];
    let e_prev = prev.force_ref[0] - prev.force[0];
    g.kp[0] * e + g.kd[0] * (e - e_prev) / period - g.kv[0] * x.velocity[0] + g.kff[0] * x.force_ref[0]
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

// ---------------------------------------------------------------------------
// Limiter
// ---------------------------------------------------------------------------

#[test]
fn limiter_applies_magnitude_then_rate_and_reports_the_side() {
    // max 1, max_rate 10/s at T = 0.01 s: at most 0.1 per step.
    let mut lim = Limiter::<f64, 1>::new(limits(1.0, 10.0, 0.01)).unwrap();
    fn go(lim: &mut Limiter<f64, 1>, r: f64) -> (f64, Saturation) {
        let u = lim.step(&v1(r))[0];
        (u, lim.saturation()[0])
    }
    assert_eq!(go(&mut lim, 5.0), (0.1, Saturation::High)); // rate
    assert!(close(go(&mut lim, 5.0).0, 0.2, 1e-15));
    assert_eq!(go(&mut lim, 0.25), (0.25, Saturation::None));
    let (u, s) = go(&mut lim, -5.0); // rate, from below
    assert!(close(u, 0.15, 1e-15) && s == Saturation::Low);
    lim.reset(&v1(0.95));
    assert_eq!(go(&mut lim, 3.0), (1.0, Saturation::High)); // magnitude (the rate would allow 1.05)
    assert_eq!(go(&mut lim, 1.0), (1.0, Saturation::None)); // exactly at the limit is not saturation
    assert_eq!(go(&mut lim, f64::NAN), (1.0, Saturation::None)); // held
    assert_eq!(go(&mut lim, f64::NEG_INFINITY), (1.0, Saturation::None)); // held
    let (u, s) = go(&mut lim, -5.0);
    assert!(close(u, 0.9, 1e-15) && s == Saturation::Low, "{u} {s:?}");
}

#[test]
fn limiter_rate_is_per_second_and_reset_clamps() {
    // The same 10/s allows 0.02 per step at T = 2 ms.
    let mut lim = Limiter::<f64, 2>::new(limits(1.0, 10.0, 0.002)).unwrap();
    let u = lim.step(&Vector2::new(1.0, -0.01));
    assert!(close(u[0], 0.02, 1e-16) && u[1] == -0.01);
    assert_eq!(lim.saturation(), &[Saturation::High, Saturation::None]);
    lim.reset(&Vector2::new(7.0, f64::NAN));
    assert_eq!(lim.output(), &Vector2::new(1.0, -0.01));
}

#[test]
fn zero_magnitude_limit_pins_the_output() {
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::p(v1(1.0), limits(0.0, 1.0, 0.01))).unwrap();
    assert_eq!(law.step(&x1(10.0, 0.0, 0.0))[0], 0.0);
    assert_eq!(law.saturation()[0], Saturation::High);
}

// ---------------------------------------------------------------------------
// Incremental PI (Nemec & Zlajpah 1994 eq. 9)
// ---------------------------------------------------------------------------

fn inc_pi<const N: usize>(gain: SVector<f64, N>, xi: SVector<f64, N>) -> IncrementalPi<f64, N> {
    IncrementalPi::new(IncrementalPiConfig { gain, xi, limits: wide(0.01) }).unwrap()
}

#[test]
fn incremental_pi_impulse_response_is_the_transfer_function() {
    // K_f (1 − ξ z^-1)/(1 − z^-1): h(0) = K_f, h(k ≥ 1) = K_f (1 − ξ).
    // Nemec & Zlajpah's values on axis 0, a faster PI on axis 1.
    let (kf, xi) = (Vector2::new(0.06, 0.5), Vector2::new(0.997, 0.25));
    let mut pi = inc_pi(kf, xi);
    let h0 = pi.step(&Vector2::new(1.0, 1.0));
    assert!(close(h0[0], 0.06, 1e-15) && close(h0[1], 0.5, 1e-15));
    for k in 1..50 {
        let h = pi.step(&Vector2::zeros());
        assert!(close(h[0], 0.06 * 0.003, 1e-15), "k={k}: {}", h[0]);
        assert!(close(h[1], 0.375, 1e-15), "k={k}: {}", h[1]);
    }
}

#[test]
fn incremental_pi_step_response_is_closed_form() {
    // Unit step from rest: q_d(k) = K_f ((k + 1) − k ξ).
    let mut pi = inc_pi(v1(0.06), v1(0.997));
    for k in 0..200 {
        let q = pi.step(&v1(1.0))[0];
        let want = 0.06 * ((k + 1) as f64 - k as f64 * 0.997);
        assert!(close(q, want, 1e-13), "k={k}: {q} vs {want}");
    }
}

#[test]
fn incremental_pi_response_is_the_convolution_with_its_impulse_response() {
    let (kf, xi) = (0.2, 0.6);
    let h = |k: usize| if k == 0 { kf } else { kf * (1.0 - xi) };
    let e: Vec<f64> = (0..100).map(|k| (0.3 * k as f64).sin() * 3.0 + (1.7 * k as f64).cos()).collect();
    let mut pi = inc_pi(v1(kf), v1(xi));
    for k in 0..e.len() {
        let q = pi.step(&v1(e[k]))[0];
        let want: f64 = (0..=k).map(|j| h(k - j) * e[j]).sum();
        assert!(close(q, want, 1e-12), "k={k}: {q} vs {want}");
    }
}

#[test]
fn incremental_pi_leaves_saturation_on_the_first_reversed_error() {
    // The stored q_d is the limited one: 1000 steps of a 5 N error leave no
    // wind-up, and the first negative error moves the output off the limit
    // by exactly K_f (e(k) − ξ e(k-1)). (An unlimited state would hold
    // 0.3 + 999 * 0.06 * 0.015 = 1.2 and stay beyond the limit.)
    let cfg = IncrementalPiConfig { gain: v1(0.06), xi: v1(0.997), limits: limits(0.2, 100.0, 0.01) };
    let mut pi = IncrementalPi::<f64, 1>::new(cfg).unwrap();
    for _ in 0..1000 {
        pi.step(&v1(5.0));
    }
    assert_eq!(pi.output()[0], 0.2);
    assert_eq!(pi.saturation()[0], Saturation::High);
    let q = pi.step(&v1(-1.0))[0];
    assert!(close(q, 0.2 + 0.06 * (-1.0 - 0.997 * 5.0), 1e-15), "{q}");
    assert_eq!(pi.saturation()[0], Saturation::None);
}

#[test]
fn incremental_pi_gain_change_is_bumpless() {
    let (xi, kf1, kf2) = (0.9, 0.05, 0.12);
    let mut pi = inc_pi(v1(kf1), v1(xi));
    let e = [2.0, 1.5, 1.2, 0.8, 0.5, 0.4];
    for &ek in &e {
        pi.step(&v1(ek));
    }
    let (q_before, e_before) = (pi.output()[0], pi.last_error()[0]);
    pi.set_gain(&v1(kf2)).unwrap();
    // The switch itself moves nothing.
    assert_eq!((pi.output()[0], pi.last_error()[0], pi.gain()[0]), (q_before, e_before, kf2));
    // The next output is the old output plus the new gain's increment.
    let q = pi.step(&v1(0.3))[0];
    assert!(close(q, q_before + kf2 * (0.3 - xi * 0.4), 1e-12), "{q}");
    // With zero error and zero last error the output stays exactly put.
    pi.step(&v1(0.0));
    let held = pi.output()[0];
    pi.set_gain(&v1(kf1)).unwrap();
    assert_eq!(pi.step(&v1(0.0))[0], held);
}

#[test]
fn incremental_pi_refused_gain_leaves_the_law_unchanged() {
    let mut pi = inc_pi(Vector2::new(0.05, 0.07), Vector2::new(0.5, 0.5));
    pi.step(&Vector2::new(1.0, 2.0));
    let mut twin = pi;
    let err = pi.set_gain(&Vector2::new(0.1, -0.2)).unwrap_err();
    assert_eq!(err, ConfigError::new("IncrementalPi", "gain", -0.2, Rule::Positive).at_axis(1));
    assert_eq!(pi.gain(), &Vector2::new(0.05, 0.07));
    assert_eq!(pi.step(&Vector2::new(0.5, 0.5)), twin.step(&Vector2::new(0.5, 0.5)));
}

#[test]
fn incremental_pi_reset_engages_bumplessly() {
    let cfg = IncrementalPiConfig { gain: v1(0.1), xi: v1(0.8), limits: limits(0.5, 100.0, 0.01) };
    let mut pi = IncrementalPi::<f64, 1>::new(cfg).unwrap();
    pi.reset(&v1(0.2), &v1(3.0));
    assert_eq!(pi.output()[0], 0.2);
    let q = pi.step(&v1(5.0))[0];
    assert!(close(q, 0.2 + 0.1 * (5.0 - 0.8 * 3.0), 1e-15), "{q}");
    // An output beyond the limit is taken at the limit.
    pi.reset(&v1(2.0), &v1(0.0));
    assert_eq!(pi.output()[0], 0.5);
}

#[test]
fn incremental_pi_skips_a_non_finite_error_as_if_it_had_not_been_sampled() {
    // Axis 0 sees NaN and +inf among its errors, axis 1 the same errors
    // without them.
    let mut pi = inc_pi(Vector2::new(0.1, 0.1), Vector2::new(0.7, 0.7));
    let seq = [(1.0, 1.0), (2.0, 2.0), (f64::NAN, 0.0), (f64::INFINITY, 0.0), (-1.0, -1.0), (0.25, 0.25)];
    let mut skipped = inc_pi(v1(0.1), v1(0.7));
    let mut reference = inc_pi(v1(0.1), v1(0.7));
    for (a, b) in seq {
        let held = pi.output()[0];
        let q = pi.step(&Vector2::new(a, b));
        assert_eq!(q[1], reference.step(&v1(b))[0]);
        if a.is_finite() {
            assert!(close(q[0], skipped.step(&v1(a))[0], 1e-15));
        } else {
            assert_eq!(q[0], held);
            assert_eq!(pi.saturation()[0], Saturation::None);
        }
    }
}

// ---------------------------------------------------------------------------
// Outer law (Pérez-Ubeda et al. 2020 Table 1): anti-windup and derivative
// ---------------------------------------------------------------------------

#[test]
fn named_configurations_set_the_gains_of_table_1() {
    let l = limits::<1>(0.5, 2.0, 0.002);
    let (a, b, c) = (v1(1.0), v1(2.0), v1(3.0));
    let z = 0.0;
    let cases = [
        (OuterLawConfig::p(a, l), gains1(1.0, z, z, z, z)),
        (OuterLawConfig::pd(a, b, l), gains1(1.0, 2.0, z, z, z)),
        (OuterLawConfig::pv(a, b, l), gains1(1.0, z, z, 2.0, z)),
        (OuterLawConfig::pi(a, b, l), gains1(1.0, z, 2.0, z, z)),
        (OuterLawConfig::pid(a, b, c, l), gains1(1.0, 2.0, 3.0, z, z)),
        (OuterLawConfig::piv(a, b, c, l), gains1(1.0, z, 2.0, 3.0, z)),
        (OuterLawConfig::p_ff(a, b, l), gains1(1.0, z, z, z, 2.0)),
    ];
    for (cfg, gains) in cases {
        assert_eq!(cfg.gains, gains);
        assert_eq!(cfg.integral_max, l.max);
        assert_eq!(cfg.transfer_time_constant, DEFAULT_TRANSFER_TIME_CONSTANT);
        assert_eq!(cfg.limits, l);
        assert_eq!(OuterLaw::new(cfg).unwrap().config(), cfg);
    }
}

#[test]
fn first_step_has_no_derivative_kick() {
    // PD: the first step sees Δe = 0, the second (e(1) − e(0)) K_d / T.
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::pd(v1(0.01), v1(0.001), wide(0.002))).unwrap();
    assert!(close(law.step(&x1(5.0, 0.0, 0.0))[0], 0.05, 1e-15));
    assert!(close(law.step(&x1(5.0, 1.0, 0.0))[0], 0.04 - 0.5, 1e-15));
}

#[test]
fn conditional_integration_keeps_the_integral_out_of_saturation() {
    // K_p e alone saturates the output: the integral must not grow while it
    // does, so the first reversed error leaves the limit at once.
    let cfg = OuterLawConfig::pi(v1(0.1), v1(2.0), limits(0.5, 1000.0, 0.01));
    let mut law = OuterLaw::<f64, 1>::new(cfg).unwrap();
    for _ in 0..500 {
        assert_eq!(law.step(&x1(10.0, 0.0, 0.0))[0], 0.5);
        assert_eq!(law.saturation()[0], Saturation::High);
    }
    assert_eq!(law.integral()[0], 0.0);
    let u = law.step(&x1(0.0, 2.0, 0.0))[0];
    assert!(close(u, 0.1 * -2.0 + 2.0 * 0.01 * -2.0, 1e-15), "{u}");
    // Without anti-windup the integral would hold 500 * 0.2 = 100 and the
    // output would have stayed at the limit.
}

#[test]
fn conditional_integration_also_applies_to_the_rate_limit_and_low_side() {
    // Integral only; the rate limit (0.01 per step) is slower than the
    // integral's growth (0.03 per step): the output ramps at the rate limit
    // and the integral follows the delivered output instead of running ahead.
    let cfg = OuterLawConfig::pi(v1(0.0), v1(3.0), limits(1.0, 1.0, 0.01));
    let mut law = OuterLaw::<f64, 1>::new(cfg).unwrap();
    for k in 1..=20 {
        let u = law.step(&x1(0.0, 1.0, 0.0))[0];
        assert!(close(u, -0.01 * k as f64, 1e-15), "k={k}: {u}");
        assert_eq!(law.saturation()[0], Saturation::Low);
        assert!(close(law.integral()[0], u, 1e-15), "k={k}: {}", law.integral()[0]);
    }
    // The error reverses: the output turns at once.
    let u = law.step(&x1(1.0, 0.0, 0.0))[0];
    assert!(close(u, -0.2 + 0.01, 1e-15), "{u}");
}

#[test]
fn integral_term_is_bounded() {
    let cfg = OuterLawConfig { integral_max: v1(0.2), ..OuterLawConfig::pi(v1(0.0), v1(5.0), wide(0.01)) };
    let mut law = OuterLaw::<f64, 1>::new(cfg).unwrap();
    for _ in 0..100 {
        law.step(&x1(1.0, 0.0, 0.0));
    }
    assert_eq!(law.integral()[0], 0.2);
    assert_eq!(law.output()[0], 0.2);
    let u = law.step(&x1(0.0, 1.0, 0.0))[0];
    assert!(close(u, 0.2 - 0.05, 1e-15), "{u}");
}

// ---------------------------------------------------------------------------
// Outer law: bumpless gain change
// ---------------------------------------------------------------------------

/// Runs `from` for 10 steps of `ramp`, switches to `to`, and checks that the
/// next output is the one of the bumpless definition,
/// `u(k) = u(k-1) + [v'(k) − v'(k-1)] + K_i' T e(k)`, to 1e-12.
fn check_bumpless_switch(from: OuterGains<f64, 1>, to: OuterGains<f64, 1>) {
    let period = 0.01;
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::with_gains(from, wide(period))).unwrap();
    for k in 0..10 {
        law.step(&ramp(k));
    }
    let u9 = law.output()[0];
    law.set_gains(&to).unwrap();
    assert_eq!(law.output()[0], u9, "the switch itself must not move the output");
    let v10 = terms(&to, period, &ramp(10), &ramp(9));
    let v9 = terms(&to, period, &ramp(9), &ramp(8));
    let e10 = ramp(10).force_ref[0] - ramp(10).force[0];
    let expected = u9 + (v10 - v9) + to.ki[0] * period * e10;
    let u = law.step(&ramp(10))[0];
    assert!(close(u, expected, 1e-12), "{from:?} -> {to:?}: {u} vs {expected}");
}

#[test]
fn gain_change_is_bumpless_between_all_table_1_laws() {
    let p = gains1(0.01, 0.0, 0.0, 0.0, 0.0);
    let pd = gains1(0.02, 0.0004, 0.0, 0.0, 0.0);
    let pv = gains1(0.015, 0.0, 0.0, 0.3, 0.0);
    let pi = gains1(0.01, 0.0, 0.05, 0.0, 0.0);
    let pid = gains1(0.012, 0.0002, 0.08, 0.0, 0.0);
    let piv = gains1(0.008, 0.0, 0.03, 0.5, 0.0);
    let p_ff = gains1(0.01, 0.0, 0.0, 0.0, 0.004);
    let all = [p, pd, pv, pi, pid, piv, p_ff];
    for from in all {
        for to in all {
            check_bumpless_switch(from, to);
        }
    }
}

#[test]
fn with_constant_inputs_a_switch_is_continuous_and_the_offset_decays_with_tau() {
    // PD -> P under constant inputs: u is continuous to 1e-12 at the switch,
    // then moves to the new law's value with exp(−T/τ) per step.
    let (period, tau) = (0.01, 0.05);
    let cfg = OuterLawConfig { transfer_time_constant: tau, ..OuterLawConfig::pd(v1(0.03), v1(0.001), wide(period)) };
    let mut law = OuterLaw::<f64, 1>::new(cfg).unwrap();
    let x = x1(8.0, 5.0, 0.0);
    for _ in 0..5 {
        law.step(&x);
    }
    let before = law.output()[0];
    assert!(close(before, 0.09, 1e-15));
    law.set_gains(&gains1(0.01, 0.0, 0.0, 0.0, 0.0)).unwrap();
    let a: f64 = (-0.01_f64 / 0.05).exp();
    for j in 0..30 {
        let u = law.step(&x)[0];
        let want = 0.03 + (0.09 - 0.03) * a.powi(j);
        assert!(close(u, want, 1e-12), "j={j}: {u} vs {want}");
    }
}

#[test]
fn a_switch_into_integral_action_is_held_by_the_integral() {
    // P -> PI: the whole step goes into the integral term, none into the
    // decaying offset: with the same inputs the command then only grows by
    // the integral's own increments, K_i T e = 0.1 * 0.01 * 4 per step.
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::p(v1(0.05), wide(0.01))).unwrap();
    law.step(&x1(6.0, 2.0, 0.0));
    assert!(close(law.output()[0], 0.2, 1e-15));
    law.set_gains(&gains1(0.02, 0.0, 0.1, 0.0, 0.0)).unwrap();
    assert!(close(law.integral()[0], 0.2 - 0.08, 1e-15));
    assert_eq!(law.transfer_offset()[0], 0.0);
    for j in 1..=50 {
        let u = law.step(&x1(6.0, 2.0, 0.0))[0];
        assert!(close(u, 0.2 + 0.004 * j as f64, 1e-12), "j={j}: {u}");
    }
}

#[test]
fn a_switch_beyond_the_integral_bound_sends_the_rest_to_the_offset() {
    let cfg = OuterLawConfig { integral_max: v1(0.05), ..OuterLawConfig::p(v1(0.05), wide(0.01)) };
    let mut law = OuterLaw::<f64, 1>::new(cfg).unwrap();
    law.step(&x1(6.0, 2.0, 0.0)); // u = 0.2
    law.set_gains(&gains1(0.0, 0.0, 0.1, 0.0, 0.0)).unwrap();
    assert!(close(law.integral()[0], 0.05, 1e-15));
    assert!(close(law.transfer_offset()[0], 0.15, 1e-15));
    assert!(close(law.step(&x1(6.0, 6.0, 0.0))[0], 0.2, 1e-12));
}

#[test]
fn a_switch_while_saturated_continues_from_the_delivered_output() {
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::p(v1(1.0), limits(0.5, 1e6, 0.01))).unwrap();
    for _ in 0..3 {
        law.step(&x1(10.0, 0.0, 0.0)); // requests 10, delivers 0.5
    }
    law.set_gains(&gains1(0.01, 0.0, 0.0, 0.0, 0.0)).unwrap();
    // The new law requests 0.1 for these inputs: it starts from 0.5, not
    // from the old 10, and decays to 0.1.
    assert!(close(law.step(&x1(10.0, 0.0, 0.0))[0], 0.5, 1e-12));
    assert_eq!(law.saturation()[0], Saturation::None);
    for _ in 0..1000 {
        law.step(&x1(10.0, 0.0, 0.0));
    }
    assert!(close(law.output()[0], 0.1, 1e-12));
}

#[test]
fn refused_gains_leave_the_law_unchanged() {
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::pid(v1(0.01), v1(0.001), v1(0.1), wide(0.01))).unwrap();
    for k in 0..5 {
        law.step(&ramp(k));
    }
    let mut twin = law;
    let bad = OuterGains { ki: v1(f64::NAN), ..*law.gains() };
    let err = law.set_gains(&bad).unwrap_err();
    assert_eq!((err.block, err.field, err.axis, err.rule), ("OuterLaw", "ki", Some(0), Rule::Finite));
    assert_eq!(law.gains(), twin.gains());
    for k in 5..10 {
        assert_eq!(law.step(&ramp(k)), twin.step(&ramp(k)));
    }
}

#[test]
fn loop_gain_retuning_scales_the_force_error_gains_bumplessly() {
    // The adaptive gain retunes K_p every tick; K_d and K_i follow in the
    // ratios of the configured gains, K_v and K_ff stay. Axis 0 retunes;
    // axis 1 is offered a NaN, axis 2 has K_p = 0: both keep their gains.
    let period = 0.01;
    let g = OuterGains {
        kp: Vector3::new(0.004, 0.004, 0.0),
        kd: Vector3::new(0.0002, 0.0002, 0.0002),
        ki: Vector3::new(0.03, 0.03, 0.03),
        kv: Vector3::new(0.5, 0.5, 0.5),
        kff: Vector3::new(0.001, 0.001, 0.001),
    };
    let x = |k: usize| {
        let r = ramp(k);
        OuterInput {
            force_ref: Vector3::repeat(r.force_ref[0]),
            force: Vector3::repeat(r.force[0]),
            velocity: Vector3::repeat(r.velocity[0]),
        }
    };
    let mut law = OuterLaw::<f64, 3>::new(OuterLawConfig::with_gains(g, wide(period))).unwrap();
    for k in 0..10 {
        law.step(&x(k));
    }
    let u9 = *law.output();
    let mut twin = law;
    // Retuned twice, as on consecutive adapted ticks: the ratios are those
    // of the configured gains, not of the previous retune.
    AdaptableGain::set_loop_gain(&mut law, &Vector3::new(0.0061, 0.0061, 0.0061));
    AdaptableGain::set_loop_gain(&mut law, &Vector3::new(0.01, f64::NAN, 0.01));
    assert_eq!(*law.output(), u9, "the retuning itself must not move the output");
    let new = *law.gains();
    assert_eq!(new.kp, Vector3::new(0.01, 0.0061, 0.0));
    assert!(close(new.kd[0], 0.0005, 1e-18) && close(new.ki[0], 0.075, 1e-15), "{new:?}");
    assert!(close(new.kd[1], 0.0002 * 0.0061 / 0.004, 1e-18) && close(new.ki[1], 0.03 * 0.0061 / 0.004, 1e-15));
    assert_eq!((new.kd[2], new.ki[2]), (0.0002, 0.03));
    assert_eq!((new.kv, new.kff), (g.kv, g.kff));
    // The next output is the bumpless one of the retuned gains on axis 0, and
    // the same as a `set_gains` to them would give, step after step.
    let to = gains1(new.kp[0], new.kd[0], new.ki[0], 0.5, 0.001);
    let r = |k| ramp(k);
    let e10 = r(10).force_ref[0] - r(10).force[0];
    let expected =
        u9[0] + terms(&to, period, &r(10), &r(9)) - terms(&to, period, &r(9), &r(8)) + to.ki[0] * period * e10;
    twin.set_gains(&new).unwrap();
    for k in 10..30 {
        let (u, w) = (law.step(&x(k)), twin.step(&x(k)));
        if k == 10 {
            assert!(close(u[0], expected, 1e-12), "{} vs {expected}", u[0]);
        }
        assert!((u - w).amax() < 1e-12, "step {k}: {u} vs {w}");
    }
}

// ---------------------------------------------------------------------------
// Outer law: bumpless engage, reset, held axes
// ---------------------------------------------------------------------------

#[test]
fn engage_takes_over_the_current_command() {
    // A PI takes over an axis whose command another law holds at 0.137.
    let period = 0.01;
    let g = gains1(0.02, 0.0005, 0.2, 0.1, 0.001);
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::with_gains(g, wide(period))).unwrap();
    law.step(&ramp(0)); // some history that engage must override
    let u = law.engage(&v1(0.137), &ramp(3))[0];
    assert!(close(u, 0.137, 1e-12), "{u}");
    // Next step: u + [v(4) − v(3)] + K_i T e(4), with Δe(3) = 0 at the engage.
    let e4 = ramp(4).force_ref[0] - ramp(4).force[0];
    let e3 = ramp(3).force_ref[0] - ramp(3).force[0];
    let v4 = terms(&g, period, &ramp(4), &ramp(3));
    let v3 = g.kp[0] * e3 - g.kv[0] * ramp(3).velocity[0] + g.kff[0] * ramp(3).force_ref[0];
    let want = 0.137 + (v4 - v3) + 0.2 * period * e4;
    let next = law.step(&ramp(4))[0];
    assert!(close(next, want, 1e-12), "{next} vs {want}");
}

#[test]
fn engage_clamps_the_command_and_skips_non_finite_axes() {
    let mut law = OuterLaw::<f64, 3>::new(OuterLawConfig::p(Vector3::repeat(0.1), limits(0.5, 1.0, 0.01))).unwrap();
    law.step(&OuterInput { force_ref: Vector3::repeat(1.0), force: Vector3::zeros(), velocity: Vector3::zeros() });
    let before = *law.output();
    let x =
        OuterInput { force_ref: Vector3::new(1.0, 1.0, f64::NAN), force: Vector3::zeros(), velocity: Vector3::zeros() };
    let u = law.engage(&Vector3::new(-2.0, f64::INFINITY, 0.3), &x);
    assert_eq!(u, Vector3::new(-0.5, before[1], before[2]));
    // Axis 0 continues from -0.5: the first step requests exactly -0.5
    // (0.1 from K_p e, -0.6 of offset), then the offset decays and the
    // output rises at the rate limit (0.01 per step).
    assert!(close(law.step(&x)[0], -0.5, 1e-15));
    assert!(close(law.step(&x)[0], -0.49, 1e-15));
}

#[test]
fn reset_returns_to_rest() {
    let cfg = OuterLawConfig::piv(v1(0.01), v1(0.2), v1(0.3), wide(0.01));
    let mut law = OuterLaw::<f64, 1>::new(cfg).unwrap();
    let mut fresh = law;
    for k in 0..20 {
        law.step(&ramp(k));
    }
    law.set_gains(&gains1(0.02, 0.0, 0.1, 0.3, 0.0)).unwrap();
    law.set_gains(&cfg.gains).unwrap();
    law.reset();
    assert_eq!((law.output()[0], law.integral()[0], law.transfer_offset()[0]), (0.0, 0.0, 0.0));
    for k in 0..20 {
        assert_eq!(law.step(&ramp(k)), fresh.step(&ramp(k)));
    }
}

#[test]
fn non_finite_inputs_hold_their_axis_only() {
    let g = OuterGains {
        kp: Vector2::repeat(0.01),
        kd: Vector2::repeat(0.0002),
        ki: Vector2::repeat(0.1),
        kv: Vector2::repeat(0.2),
        kff: Vector2::zeros(),
    };
    let mut law = OuterLaw::<f64, 2>::new(OuterLawConfig::with_gains(g, wide(0.01))).unwrap();
    let mut clean =
        OuterLaw::<f64, 1>::new(OuterLawConfig::with_gains(gains1(0.01, 0.0002, 0.1, 0.2, 0.0), wide(0.01))).unwrap();
    let two = |x: &OuterInput<f64, 1>, bad: f64| OuterInput {
        force_ref: Vector2::new(x.force_ref[0], x.force_ref[0]),
        force: Vector2::new(x.force[0], x.force[0]),
        velocity: Vector2::new(bad, x.velocity[0]),
    };
    for k in 0..30 {
        let x = ramp(k);
        if (10..13).contains(&k) {
            let (held, integral) = (law.output()[0], law.integral()[0]);
            let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY][k - 10];
            let u = law.step(&two(&x, bad));
            assert_eq!((u[0], law.integral()[0]), (held, integral), "k={k}");
            assert_eq!(u[1], clean.step(&x)[0], "k={k}");
        } else {
            let u = law.step(&two(&x, x.velocity[0]));
            assert_eq!(u[1], clean.step(&x)[0], "k={k}");
            assert!(u[0].is_finite());
        }
    }
}

// Regressions found by the `main_tick` fuzz target (see RELIABILITY.md): an
// infinite coefficient `K_d/T` or `K_i T` times a zero error made the output
// NaN.

/// A subnormal `f32` period (1e-40 s) passes `period > 0`, but `1/T`
/// overflows: `K_d/T` was `0 · inf = NaN` for a law without derivative
/// action, and the first step returned NaN.
#[test]
fn outer_law_stays_finite_when_the_reciprocal_of_the_period_overflows() {
    let limits = OutputLimits { max: Vector1::new(10.0_f32), max_rate: Vector1::new(100.0), period: 1e-40 };
    let cfg = OuterLawConfig::pi(Vector1::new(0.0556_f32), Vector1::new(0.01), limits);
    let mut law = OuterLaw::<f32, 1>::new(cfg).unwrap();
    for force in [0.0, 0.0, 3.0, -1.0, 0.0] {
        let x = OuterInput { force_ref: Vector1::new(0.0), force: Vector1::new(force), velocity: Vector1::new(0.0) };
        let u = law.step(&x)[0];
        assert!(u.is_finite() && u.abs() <= 10.0, "u = {u}");
        assert!(law.integral()[0].is_finite());
    }
}

/// Finite but huge `K_d` and `K_i` whose `K_d/T` and `K_i T` overflow:
/// with a zero error (`Δe = 0` on the first step, `e = 0` throughout) the
/// products were `inf · 0 = NaN`. The coefficients now saturate at `MAX/8`,
/// and a zero error still commands nothing.
#[test]
fn outer_law_stays_finite_when_kd_over_t_and_ki_times_t_overflow() {
    let limits = OutputLimits { max: Vector1::new(1.0_f32), max_rate: Vector1::new(1e3), period: 10.0 };
    let gains = OuterGains {
        kp: Vector1::new(0.0_f32),
        kd: Vector1::new(3e38),
        ki: Vector1::new(3e38),
        kv: Vector1::new(0.0),
        kff: Vector1::new(0.0),
    };
    let mut law = OuterLaw::<f32, 1>::new(OuterLawConfig::with_gains(gains, limits)).unwrap();
    let x = |e: f32| OuterInput { force_ref: Vector1::new(e), force: Vector1::new(0.0), velocity: Vector1::new(0.0) };
    assert_eq!(law.step(&x(0.0))[0], 0.0);
    assert_eq!(law.step(&x(0.0))[0], 0.0);
    // A real error drives the output to its limit, as an enormous gain should.
    assert_eq!(law.step(&x(1.0))[0], 1.0);
    assert_eq!(law.step(&x(-1.0))[0], -1.0);
    // The same through a bumpless gain change.
    law.set_gains(&OuterGains { kp: Vector1::new(1.0), ..gains }).unwrap();
    let u = law.step(&x(0.0))[0];
    assert!(u.is_finite() && u.abs() <= 1.0, "u = {u}");
}

// ---------------------------------------------------------------------------
// f32 and f64
// ---------------------------------------------------------------------------

#[test]
fn outer_law_agrees_in_f32_and_f64() {
    fn run<T: forcectl::Scalar>() -> Vec<f64> {
        let c = T::of;
        let gains = OuterGains {
            kp: Vector1::new(c(0.01)),
            kd: Vector1::new(c(0.0002)),
            ki: Vector1::new(c(0.05)),
            kv: Vector1::new(c(0.3)),
            kff: Vector1::new(c(0.002)),
        };
        let limits = OutputLimits { max: Vector1::new(c(10.0)), max_rate: Vector1::new(c(100.0)), period: c(0.002) };
        let mut law = OuterLaw::<T, 1>::new(OuterLawConfig::with_gains(gains, limits)).unwrap();
        (0..400)
            .map(|k| {
                let x = ramp(k);
                let x = OuterInput {
                    force_ref: Vector1::new(c(x.force_ref[0])),
                    force: Vector1::new(c(x.force[0])),
                    velocity: Vector1::new(c(x.velocity[0])),
                };
                if k == 200 {
                    let g2 = OuterGains { kp: Vector1::new(c(0.02)), ..*law.gains() };
                    law.set_gains(&g2).unwrap();
                }
                law.step(&x)[0].to_f64()
            })
            .collect()
    }
    let (a, b) = (run::<f32>(), run::<f64>());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(close(*x, *y, 2e-6 * (1.0 + y.abs())), "k={k}: f32 {x} vs f64 {y}");
    }
    assert!(b.iter().any(|y| y.abs() > 0.05), "the comparison must see real outputs");
}

#[test]
fn incremental_pi_agrees_in_f32_and_f64() {
    fn run<T: forcectl::Scalar>() -> Vec<f64> {
        let c = T::of;
        let limits = OutputLimits { max: Vector1::new(c(0.3)), max_rate: Vector1::new(c(5.0)), period: c(0.01) };
        let cfg = IncrementalPiConfig { gain: Vector1::new(c(0.06)), xi: Vector1::new(c(0.997)), limits };
        let mut pi = IncrementalPi::<T, 1>::new(cfg).unwrap();
        (0..500)
            .map(|k| {
                let e = 20.0 * (0.013 * k as f64).sin() + (0.9 * k as f64).cos();
                pi.step(&Vector1::new(c(e)))[0].to_f64()
            })
            .collect()
    }
    // The state is a running sum: f32 rounding (6e-8 relative) accumulates
    // over the 500 steps to about 500 * 0.3 * 6e-8 = 1e-5.
    let (a, b) = (run::<f32>(), run::<f64>());
    for (k, (x, y)) in a.iter().zip(&b).enumerate() {
        assert!(close(*x, *y, 3e-5), "k={k}: f32 {x} vs f64 {y}");
    }
    assert!(b.contains(&0.3) && b.iter().any(|y| *y < 0.0), "saturated and negative episodes");
}

// ---------------------------------------------------------------------------
// Configuration errors: one test per rule, naming block, field, axis, value
// ---------------------------------------------------------------------------

fn fields(e: &ConfigError) -> (&'static str, &'static str, Option<usize>, f64, Rule) {
    (e.block, e.field, e.axis, e.value, e.rule)
}

fn good_outer() -> OuterLawConfig<f64, 2> {
    let l = OutputLimits { max: Vector2::repeat(1.0), max_rate: Vector2::repeat(10.0), period: 0.01 };
    OuterLawConfig::with_gains(
        OuterGains {
            kp: Vector2::repeat(0.01),
            kd: Vector2::repeat(0.001),
            ki: Vector2::repeat(0.1),
            kv: Vector2::repeat(0.2),
            kff: Vector2::repeat(0.001),
        },
        l,
    )
}

fn good_inc() -> IncrementalPiConfig<f64, 2> {
    IncrementalPiConfig {
        gain: Vector2::repeat(0.06),
        xi: Vector2::repeat(0.997),
        limits: OutputLimits { max: Vector2::repeat(0.1), max_rate: Vector2::repeat(1.0), period: 0.01 },
    }
}

#[test]
fn valid_configurations_are_accepted() {
    assert!(OuterLaw::new(good_outer()).is_ok());
    assert!(IncrementalPi::new(good_inc()).is_ok());
}

#[test]
fn negative_gain_is_refused() {
    type Setter = fn(&mut OuterGains<f64, 2>) -> &mut Vector2<f64>;
    let gains: [(&str, Setter); 5] = [
        ("kp", |g| &mut g.kp),
        ("kd", |g| &mut g.kd),
        ("ki", |g| &mut g.ki),
        ("kv", |g| &mut g.kv),
        ("kff", |g| &mut g.kff),
    ];
    for (name, field) in gains {
        let mut cfg = good_outer();
        field(&mut cfg.gains)[1] = -0.5;
        let e = OuterLaw::new(cfg).unwrap_err();
        assert_eq!(fields(&e), ("OuterLaw", name, Some(1), -0.5, Rule::NonNegative));
        // set_gains applies the same rule.
        let mut law = OuterLaw::new(good_outer()).unwrap();
        assert_eq!(law.set_gains(&cfg.gains).unwrap_err(), e);
    }
}

#[test]
fn non_finite_gain_is_refused() {
    let mut cfg = good_outer();
    cfg.gains.kv[0] = f64::INFINITY;
    let e = OuterLaw::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("OuterLaw", "kv", Some(0), f64::INFINITY, Rule::Finite));
}

#[test]
fn negative_integral_bound_is_refused() {
    let cfg = OuterLawConfig { integral_max: Vector2::new(0.5, -0.1), ..good_outer() };
    let e = OuterLaw::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("OuterLaw", "integral_max", Some(1), -0.1, Rule::NonNegative));
}

#[test]
fn non_positive_transfer_time_constant_is_refused() {
    let cfg = OuterLawConfig { transfer_time_constant: 0.0, ..good_outer() };
    let e = OuterLaw::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("OuterLaw", "transfer_time_constant", None, 0.0, Rule::Positive));
}

#[test]
fn negative_output_bound_is_refused() {
    let mut cfg = good_outer();
    cfg.limits.max[1] = -1.0;
    let e = OuterLaw::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("OuterLaw", "limits.max", Some(1), -1.0, Rule::NonNegative));
}

#[test]
fn non_positive_rate_bound_is_refused() {
    let mut cfg = good_inc();
    cfg.limits.max_rate[0] = 0.0;
    let e = IncrementalPi::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("IncrementalPi", "limits.max_rate", Some(0), 0.0, Rule::Positive));
}

#[test]
fn non_positive_period_is_refused() {
    let mut cfg = good_outer();
    cfg.limits.period = -0.01;
    let e = OuterLaw::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("OuterLaw", "limits.period", None, -0.01, Rule::Positive));
}

#[test]
fn non_finite_limit_is_refused() {
    let mut cfg = good_inc();
    cfg.limits.max[1] = f64::INFINITY;
    let e = IncrementalPi::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("IncrementalPi", "limits.max", Some(1), f64::INFINITY, Rule::Finite));
}

#[test]
fn limiter_errors_name_the_limiter() {
    let l = OutputLimits { max: Vector1::new(1.0), max_rate: Vector1::new(-3.0), period: 0.01 };
    let e = Limiter::<f64, 1>::new(l).unwrap_err();
    assert_eq!(fields(&e), ("Limiter", "limits.max_rate", Some(0), -3.0, Rule::Positive));
}

#[test]
fn non_positive_force_gain_is_refused() {
    let mut cfg = good_inc();
    cfg.gain[1] = 0.0;
    let e = IncrementalPi::new(cfg).unwrap_err();
    assert_eq!(fields(&e), ("IncrementalPi", "gain", Some(1), 0.0, Rule::Positive));
    assert_eq!(e.to_string(), "IncrementalPi: `gain[1]` = 0 must be > 0");
}

#[test]
fn non_finite_force_gain_is_refused() {
    let mut pi = IncrementalPi::new(good_inc()).unwrap();
    let e = pi.set_gain(&Vector2::new(f64::NAN, 0.1)).unwrap_err();
    assert_eq!((e.block, e.field, e.axis, e.rule), ("IncrementalPi", "gain", Some(0), Rule::Finite));
    assert!(e.value.is_nan());
    assert_eq!(pi.gain(), &Vector2::repeat(0.06));
}

#[test]
fn xi_outside_the_unit_interval_is_refused() {
    let unit = Rule::Within(Interval::closed(0.0, 1.0));
    for bad in [1.5, -0.1] {
        let cfg = IncrementalPiConfig { xi: Vector2::new(0.5, bad), ..good_inc() };
        let e = IncrementalPi::new(cfg).unwrap_err();
        assert_eq!(fields(&e), ("IncrementalPi", "xi", Some(1), bad, unit));
    }
    // Both ends belong to the interval.
    for ok in [0.0, 1.0] {
        assert!(IncrementalPi::new(IncrementalPiConfig { xi: Vector2::repeat(ok), ..good_inc() }).is_ok());
    }
}

#[test]
fn an_overflowing_error_holds_the_axis() {
    // f_d − f = 2 MAX overflows: treated like a non-finite input.
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::p(v1(0.01), limits(0.5, 1.0, 0.01))).unwrap();
    law.step(&x1(1.0, 0.0, 0.0));
    let held = law.output()[0];
    assert_eq!(law.step(&x1(f64::MAX, -f64::MAX, 0.0))[0], held);
    // A huge but representable error drives the output to its limits.
    assert!(close(law.step(&x1(f64::MAX, 0.0, 0.0))[0], held + 0.01, 1e-15));
    assert_eq!(law.saturation()[0], Saturation::High);
}
