//! The stiffness estimator (Nemec & Zlajpah 1994 §2.3, eq. 16) and the adaptive gain
//! (eq. 17–18) on synthetic spring contacts at the 10 ms main period:
//! against batch least squares, under 1 % force noise, without excitation for
//! 10⁶ steps, across a 4x stiffness jump, and on bad input.

mod common;

use common::SplitMix64;
use forcectl::adapt::{AdaptiveGain, AdaptiveGainConfig, Forgetting, StiffnessEstimator, StiffnessEstimatorConfig};
use forcectl::{ConfigError, Rule, Scalar};
use nalgebra::{SVector, Vector1, Vector3};
use proptest::prelude::*;

/// Main period, s.
const T: f64 = 0.01;
/// Nemec & Zlajpah's nominal sensor + environment stiffness, N/rad.
const K_SE: f64 = 350.0;
/// Desired force, N (Nemec & Zlajpah's deburring force); the noise is 1 % of it.
const F_D: f64 = 70.0;

/// A unilateral spring contact at `xc`: `F = k max(0, x - xc)`.
fn spring(k: f64, xc: f64, x: f64) -> f64 {
    k * (x - xc).max(0.0)
}

/// A contact manoeuvre: approach at 0.25 rad/s, touch at 0.2 s, press to
/// 0.2 rad (70 N at 350 N/rad) with a time constant of 0.1 s, and a 2 Hz,
/// ±0.03 rad motion on top (the excitation). Contact at x = 0.3 rad.
fn position(t: f64) -> f64 {
    let xc = 0.3;
    if t < 0.2 {
        xc - 0.25 * (0.2 - t)
    } else {
        let s = t - 0.2;
        xc + 0.2 * (1.0 - (-s / 0.1).exp()) + 0.03 * (std::f64::consts::TAU * 2.0 * s).sin()
    }
}

fn estimator(cfg: StiffnessEstimatorConfig<f64, 1>) -> StiffnessEstimator<f64, 1> {
    let mut e = StiffnessEstimator::new(cfg).unwrap();
    e.arm();
    e
}

#[test]
fn unit_forgetting_equals_batch_least_squares() {
    let b = 0.05;
    for p0 in [10.0, 1e12] {
        let mut cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(100.0), Vector1::new(0.01));
        cfg.forgetting = Forgetting::Constant { lambda: 1.0 };
        cfg.filter_time_constant = b;
        cfg.estimate_min = Vector1::new(1e-6);
        cfg.estimate_max = Vector1::new(1e9);
        cfg.initial_covariance = Vector1::new(p0);
        cfg.covariance_min = Vector1::new(1e-300);
        cfg.covariance_max = Vector1::new(1e300);
        cfg.excitation_threshold = Vector1::new(0.0);
        let mut est = estimator(cfg);

        // The same data by hand: Tustin s/(b s + 1), restarted at the first
        // contact sample, then every sample with a non-zero regressor.
        let g = 2.0 / (T + 2.0 * b);
        let p = (2.0 * b - T) / (2.0 * b + T);
        let mut rng = SplitMix64::new(3);
        let (mut yf, mut yx, mut f_prev, mut x_prev) = (0.0, 0.0, 0.0, 0.0);
        let (mut sxy, mut sxx, mut n) = (0.0, 0.0, 0);
        for k in 0..300 {
            let x = 0.5 + 0.05 * (2.3 * k as f64 * T).sin() + 0.02 * (17.0 * k as f64 * T).cos();
            let f = spring(K_SE, 0.3, x) + 0.7 * rng.gaussian();
            est.step(&Vector1::new(f), &Vector1::new(x), &[true]);
            if k > 0 {
                yf = p * yf + g * (f - f_prev);
                yx = p * yx + g * (x - x_prev);
                sxy += yx * yf;
                sxx += yx * yx;
                n += 1;
                assert!(est.updating()[0]);
            } else {
                assert!(!est.updating()[0], "the restart sample carries no derivative");
            }
            (f_prev, x_prev) = (f, x);
        }
        // RLS from (θ0, P0) minimises Σ (y - θ φ)² + (θ - θ0)² / P0.
        let batch = (100.0 / p0 + sxy) / (1.0 / p0 + sxx);
        let p_batch = 1.0 / (1.0 / p0 + sxx);
        let (theta, cov) = (est.estimate()[0], est.covariance()[0]);
        assert!(((theta - batch) / batch).abs() < 1e-9, "P0={p0}: RLS {theta} vs batch {batch}");
        assert!(((cov - p_batch) / p_batch).abs() < 1e-9, "P0={p0}: P {cov} vs {p_batch}");
        assert_eq!(est.update_count()[0], n);
        if p0 > 1e6 {
            // With a negligible prior it is plain least squares, Σφy / Σφ².
            assert!(((theta - sxy / sxx) / theta).abs() < 1e-9);
        } else {
            // ... and with a weighty one it is not: the comparison can fail.
            assert!(((theta - sxy / sxx) / theta).abs() > 1e-6);
        }
        // Noise (0.7 N) moved the fit off the true stiffness, but not far.
        assert!((theta - K_SE).abs() / K_SE < 0.05 && theta != K_SE);
    }
}

/// Contact is declared when the measured force exceeds 5 noise standard
/// deviations (Pérez-Ubeda et al.'s 1 N threshold would fire on 0.7 N noise alone).
const CONTACT: f64 = 5.0 * 0.01 * F_D;

/// Runs the contact manoeuvre with 1 % force noise, contact declared at
/// [`CONTACT`]. Returns (time, estimate) per step.
fn noisy_contact(seed: u64, cfg: StiffnessEstimatorConfig<f64, 1>, duration: f64) -> Vec<(f64, f64)> {
    let mut est = estimator(cfg);
    let mut rng = SplitMix64::new(seed);
    let steps = (duration / T).round() as usize;
    (0..steps)
        .map(|k| {
            let t = k as f64 * T;
            let x = position(t);
            let f = spring(K_SE, 0.3, x) + 0.01 * F_D * rng.gaussian();
            est.step(&Vector1::new(f), &Vector1::new(x), &[f > CONTACT]);
            (t, est.estimate()[0])
        })
        .collect()
}

#[test]
fn estimate_is_within_5_percent_half_a_second_after_contact_with_1_percent_noise() {
    // Default configuration around a nominal guess that is 57 % low.
    let cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(150.0), Vector1::new(0.01));
    let t_contact = 0.2;
    let mut worst = 0.0_f64;
    for seed in 0..20 {
        let trace = noisy_contact(seed, cfg, 3.0);
        for &(t, k) in &trace {
            let rel = (k - K_SE).abs() / K_SE;
            if t >= t_contact + 0.5 - 1e-9 {
                worst = worst.max(rel);
            }
        }
        // Before contact nothing moved.
        assert!(trace.iter().filter(|(t, _)| *t < t_contact).all(|&(_, k)| k == 150.0));
    }
    assert!(worst < 0.05, "worst error from 0.5 s after contact on: {:.2} %", 100.0 * worst);
}

#[test]
fn without_excitation_a_million_steps_drift_less_than_1_percent() {
    // The variable forgetting form, most prone to windup: converge first,
    // then hold still for 10⁶ steps (2.8 h) with force noise and an encoder
    // dither of one 1e-5 rad count, far below the excitation threshold.
    let mut cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(150.0), Vector1::new(0.01));
    cfg.forgetting = Forgetting::Variable { sigma0: Vector1::new(180.0 * 200.0), lambda_min: 0.9 };
    let mut est = estimator(cfg);
    let mut rng = SplitMix64::new(5);
    for k in 0..300 {
        let x = position(k as f64 * T);
        let f = spring(K_SE, 0.3, x) + 0.7 * rng.gaussian();
        est.step(&Vector1::new(f), &Vector1::new(x), &[f > CONTACT]);
    }
    let (k0, p0) = (est.estimate()[0], est.covariance()[0]);
    assert!(p0 > cfg.covariance_min[0], "the covariance floor is active");
    assert!((k0 - K_SE).abs() / K_SE < 0.05, "did not converge: {k0}");
    let x_hold = position(3.0);
    let (p_min, p_max) = (cfg.covariance_min[0], cfg.covariance_max[0]);
    // The filtered velocity of the stopped motion decays within ~20 samples
    // (pole 0.82); from then on nothing may update.
    let settle = 100;
    let (mut updates, mut p_settled) = (0, f64::NAN);
    for k in 0..1_000_000u32 {
        let x = x_hold + if k % 2 == 0 { 1e-5 } else { 0.0 };
        let f = spring(K_SE, 0.3, x) + 0.7 * rng.gaussian();
        est.step(&Vector1::new(f), &Vector1::new(x), &[true]);
        let p = est.covariance()[0];
        assert!(p >= p_min && p <= p_max, "covariance {p} at step {k}");
        if k == settle {
            p_settled = p;
        } else if k > settle {
            updates += est.updating()[0] as u32;
            assert_eq!(p, p_settled, "covariance moved at step {k}");
        }
    }
    let drift = (est.estimate()[0] - k0).abs() / k0;
    assert!(drift < 0.01, "drift {:.3} %", 100.0 * drift);
    assert_eq!(updates, 0);
    assert!(p_settled <= 10.0 * p0, "{p_settled} vs {p0}");
}

#[test]
fn without_the_excitation_guard_noise_drifts_the_estimate_but_the_bounds_hold() {
    // The same hold with the guard off (threshold 0) and λ = 0.98: the
    // estimate wanders (so the guard is what keeps it still), yet estimate
    // and covariance stay inside their bounds.
    let mut cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(K_SE), Vector1::new(0.01));
    cfg.excitation_threshold = Vector1::new(0.0);
    cfg.forgetting = Forgetting::Constant { lambda: 0.98 };
    let mut est = estimator(cfg);
    let mut rng = SplitMix64::new(9);
    let x_hold = 0.5;
    let mut farthest = 0.0_f64;
    for k in 0..100_000u32 {
        let x = x_hold + if k % 2 == 0 { 1e-5 } else { 0.0 };
        let f = spring(K_SE, 0.3, x) + 0.7 * rng.gaussian();
        est.step(&Vector1::new(f), &Vector1::new(x), &[true]);
        let (kh, p) = (est.estimate()[0], est.covariance()[0]);
        assert!((cfg.estimate_min[0]..=cfg.estimate_max[0]).contains(&kh));
        assert!((cfg.covariance_min[0]..=cfg.covariance_max[0]).contains(&p));
        farthest = farthest.max((kh - K_SE).abs() / K_SE);
    }
    assert!(farthest > 0.5, "the unguarded estimate stayed within {farthest}");
}

/// Time after a 4x stiffness jump at 3 s until the estimate is within 5 % of
/// the new stiffness for good (None if never within 10 s), and the estimate's
/// range after the jump.
fn time_to_track_jump(forgetting: Forgetting<f64, 1>) -> (Option<f64>, f64, f64) {
    let mut cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(K_SE), Vector1::new(0.01));
    cfg.forgetting = forgetting;
    cfg.covariance_min = Vector1::new(1e-12); // inactive: plain RLS for λ = 1
    let mut est = estimator(cfg);
    let mut rng = SplitMix64::new(21);
    let (t_jump, k_new) = (3.0, 4.0 * K_SE);
    let mut last_outside = t_jump;
    let (mut lo, mut hi) = (f64::MAX, f64::MIN);
    for k in 0..1300 {
        let t = k as f64 * T;
        let x = 0.5 + 0.03 * (std::f64::consts::TAU * 2.0 * t).sin();
        let stiffness = if t < t_jump { K_SE } else { k_new };
        let f = spring(stiffness, 0.3, x) + 0.7 * rng.gaussian();
        est.step(&Vector1::new(f), &Vector1::new(x), &[true]);
        let kh = est.estimate()[0];
        if t >= t_jump {
            (lo, hi) = (lo.min(kh), hi.max(kh));
            if (kh - k_new).abs() > 0.05 * k_new {
                last_outside = t;
            }
        }
    }
    let settled = last_outside - t_jump + T;
    (if last_outside < 12.9 { Some(settled) } else { None }, lo, hi)
}

#[test]
fn variable_forgetting_tracks_a_fourfold_stiffness_jump_faster_than_unit_lambda() {
    // Σ0 = σ² N0: the noise of dF_f is about 13 N/s with 0.7 N on F
    // (0.7 g sqrt(2/(1+p)) with b = 0.05 s), and a memory N0 = 200 updates.
    let variable = Forgetting::Variable { sigma0: Vector1::new(180.0 * 200.0), lambda_min: 0.9 };
    let (t_var, lo, hi) = time_to_track_jump(variable);
    let (t_unit, _, _) = time_to_track_jump(Forgetting::Constant { lambda: 1.0 });
    let t_var = t_var.expect("variable forgetting never tracked the jump");
    assert!(t_var < 1.0, "variable forgetting took {t_var} s");
    assert!(t_unit.is_none_or(|t| t > 5.0 * t_var), "λ = 1 took {t_unit:?} s against {t_var} s");
    // Bounded on the way: no overshoot past 1.2x the new stiffness, no dive.
    assert!(lo >= 0.9 * K_SE && hi <= 1.2 * 4.0 * K_SE, "range after the jump [{lo}, {hi}]");
}

#[test]
fn nothing_updates_until_armed_nor_out_of_contact() {
    let cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(150.0), Vector1::new(0.01));
    let mut est = StiffnessEstimator::new(cfg).unwrap();
    assert!(!est.is_armed());
    let run = |est: &mut StiffnessEstimator<f64, 1>, from: usize, contact: bool| {
        for k in from..from + 100 {
            let x = position(0.3 + k as f64 * T);
            est.step(&Vector1::new(spring(K_SE, 0.3, x)), &Vector1::new(x), &[contact]);
        }
    };
    run(&mut est, 0, true);
    assert_eq!((est.estimate()[0], est.update_count()[0]), (150.0, 0), "updated while disarmed");
    est.arm();
    run(&mut est, 100, false);
    assert_eq!((est.estimate()[0], est.update_count()[0]), (150.0, 0), "updated out of contact");
    run(&mut est, 200, true);
    assert!((est.estimate()[0] - K_SE).abs() < 1e-6 * K_SE);
    assert_eq!(est.has_data(), [true]);
    est.disarm();
    let count = est.update_count()[0];
    run(&mut est, 300, true);
    assert_eq!(est.update_count()[0], count);
    est.reset();
    assert_eq!((est.estimate()[0], est.covariance()[0], est.update_count()[0]), (150.0, cfg.initial_covariance[0], 0));
    assert_eq!((est.has_data(), est.is_armed()), ([false], false));
}

#[test]
fn restarting_the_filters_at_contact_makes_the_first_update_exact() {
    // Noise-free spring. The filters restart on the first contact sample, so
    // dF_f = K dx_f holds from the next sample and one update with a large
    // P0 lands on K. Without the restart the pre-contact samples (F = 0 while
    // x moves) would bias the first updates by tens of percent.
    let mut cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(150.0), Vector1::new(0.01));
    cfg.min_updates = 3;
    let mut est = estimator(cfg);
    let mut seen = Vec::new();
    for k in 0..40 {
        let x = position(0.1 + k as f64 * T);
        let f = spring(K_SE, 0.3, x);
        est.step(&Vector1::new(f), &Vector1::new(x), &[f > 0.0]);
        if est.updating()[0] {
            seen.push((est.estimate()[0], est.has_data()[0]));
        }
    }
    assert!(seen.len() > 20);
    assert!((seen[0].0 - K_SE).abs() < 1e-5 * K_SE, "first update {}", seen[0].0);
    assert_eq!(seen.iter().map(|s| s.1).take(4).collect::<Vec<_>>(), [false, false, true, true]);
    // Contact lost, then regained elsewhere (contact point 0.35 instead of
    // 0.3): the restart keeps the fit exact; differencing across the gap
    // would mix the two contact points.
    let mut updates = 0;
    for x in [0.29, 0.28, 0.36, 0.38, 0.41, 0.45, 0.5, 0.52, 0.51] {
        let xc = if x > 0.35 { 0.35 } else { 0.3 };
        let f = spring(K_SE, xc, x);
        est.step(&Vector1::new(f), &Vector1::new(x), &[f > 0.0]);
        updates += est.updating()[0] as u32;
        assert!((est.estimate()[0] - K_SE).abs() < 1e-6 * K_SE, "x={x}: {}", est.estimate()[0]);
    }
    assert_eq!(updates, 6);
}

#[test]
fn non_finite_samples_are_skipped_and_never_reach_the_state() {
    let cfg = StiffnessEstimatorConfig::<f64, 3>::nominal(Vector3::repeat(150.0), Vector3::repeat(0.01));
    let mut est = StiffnessEstimator::new(cfg).unwrap();
    est.arm();
    let stiffness = Vector3::new(K_SE, 1000.0, 50.0);
    for k in 0..300 {
        let x = Vector3::repeat(position(0.3 + k as f64 * T));
        let mut f = x.zip_map(&stiffness, |x, s| spring(s, 0.3, x));
        let mut xm = x;
        match k % 7 {
            0 => f[0] = f64::NAN,
            3 => xm[0] = f64::INFINITY,
            5 => f[1] = f64::NEG_INFINITY,
            _ => {}
        }
        // Axis 2 is never in contact.
        est.step(&f, &xm, &[true, true, false]);
        assert!(est.estimate().iter().chain(est.covariance().iter()).all(|v| v.is_finite()));
        if k % 7 == 0 {
            assert!(!est.updating()[0]);
        }
    }
    // The skipped samples leave force and position channels in step: the
    // noise-free fit stays exact.
    assert!((est.estimate()[0] - K_SE).abs() < 1e-6 * K_SE, "{}", est.estimate()[0]);
    assert!((est.estimate()[1] - 1000.0).abs() < 1e-6 * 1000.0, "{}", est.estimate()[1]);
    assert_eq!(est.estimate()[2], 150.0);
}

#[test]
fn estimate_and_lambda_stay_clamped() {
    let mut cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(K_SE), Vector1::new(0.01));
    cfg.estimate_max = Vector1::new(500.0);
    cfg.forgetting = Forgetting::Variable { sigma0: Vector1::new(100.0), lambda_min: 0.95 };
    let mut est = estimator(cfg);
    let mut lambdas = Vec::new();
    for k in 0..200 {
        let x = position(0.3 + k as f64 * T);
        est.step(&Vector1::new(spring(2000.0, 0.3, x)), &Vector1::new(x), &[true]);
        lambdas.push(est.lambda()[0]);
    }
    assert_eq!(est.estimate()[0], 500.0);
    assert!(lambdas.iter().all(|l| (0.95..=1.0).contains(l)));
    assert!(lambdas.contains(&0.95), "a 4x model error must hit λ_min");
}

#[test]
fn covariance_bounds_at_the_ends_of_the_float_range_keep_the_state_finite() {
    // The recursion runs on 1/P: with covariance_min subnormal (1/P_min is
    // +inf) and covariance_max near or at f64::MAX (1/P_max below the
    // smallest normal number; 1/f64::MAX is a subnormal whose inverse
    // overflows), strong forgetting and barely excited samples drive P to
    // its upper bound and large excitation drives it to its lower one; every
    // value stays finite and within the bounds, and updating goes on at both
    // ends.
    for covariance_max in [1e308, f64::MAX] {
        let mut cfg = StiffnessEstimatorConfig::<f64, 1>::nominal(Vector1::new(K_SE), Vector1::new(0.0));
        cfg.covariance_min = Vector1::new(5e-324);
        cfg.covariance_max = Vector1::new(covariance_max);
        cfg.initial_covariance = Vector1::new(1.0);
        cfg.forgetting = Forgetting::Constant { lambda: 0.5 };
        let mut est = estimator(cfg);
        let mut x = 0.0;
        for k in 0..4000 {
            // 2000 samples of almost no motion, then 2000 of a 1e100 rad/s sweep.
            let amplitude = if k < 2000 { 1e-200 } else { 1e100 };
            x += amplitude * (0.1 * k as f64).sin();
            est.step(&Vector1::new(K_SE * x), &Vector1::new(x), &[true]);
            let (kh, p) = (est.estimate()[0], est.covariance()[0]);
            assert!(kh.is_finite() && p.is_finite(), "{covariance_max:e}, step {k}: estimate {kh}, covariance {p}");
            assert!(
                (cfg.covariance_min[0]..=covariance_max).contains(&p),
                "{covariance_max:e}, step {k}: covariance {p}"
            );
            if k == 1999 {
                assert!(p > 1e300, "forgetting without excitation grows P to its bound: {p}");
                // Every sample but the first (it starts the filter) is an update.
                assert_eq!(est.update_count()[0], 1999, "{covariance_max:e}: updates while P is at its upper bound");
            }
        }
        let p = est.covariance()[0];
        assert!(p < 1e-100, "{covariance_max:e}: strong excitation shrinks P: {p}");
        assert!(est.update_count()[0] > 3500, "{covariance_max:e}: {} updates", est.update_count()[0]);
        assert!((est.estimate()[0] - K_SE).abs() < 1e-6 * K_SE, "{covariance_max:e}: {}", est.estimate()[0]);
    }
}

/// What a [`ConfigError`] says: field, axis, value, rule.
type Said = (&'static str, Option<usize>, f64, Rule);

fn err(e: ConfigError) -> Said {
    (e.field, e.axis, e.value, e.rule)
}

#[test]
fn bad_estimator_configuration_is_refused_naming_field_and_value() {
    let ok = StiffnessEstimatorConfig::<f64, 2>::nominal(SVector::from([350.0, 100.0]), SVector::from([0.01, 0.02]));
    assert!(StiffnessEstimator::new(ok).is_ok());
    let unit = Rule::Within(forcectl::Interval::open_closed(0.0, 1.0));
    let v = |a: f64, b: f64| SVector::<f64, 2>::from([a, b]);
    let cases: Vec<(StiffnessEstimatorConfig<f64, 2>, Said)> = vec![
        (
            StiffnessEstimatorConfig { forgetting: Forgetting::Constant { lambda: 0.0 }, ..ok },
            ("lambda", None, 0.0, unit),
        ),
        (
            StiffnessEstimatorConfig { forgetting: Forgetting::Constant { lambda: 1.01 }, ..ok },
            ("lambda", None, 1.01, unit),
        ),
        (
            StiffnessEstimatorConfig { forgetting: Forgetting::Constant { lambda: -0.5 }, ..ok },
            ("lambda", None, -0.5, unit),
        ),
        (
            StiffnessEstimatorConfig {
                forgetting: Forgetting::Variable { sigma0: v(1.0, 1.0), lambda_min: 0.0 },
                ..ok
            },
            ("lambda_min", None, 0.0, unit),
        ),
        (
            StiffnessEstimatorConfig {
                forgetting: Forgetting::Variable { sigma0: v(1.0, -2.0), lambda_min: 0.9 },
                ..ok
            },
            ("sigma0", Some(1), -2.0, Rule::Positive),
        ),
        (
            StiffnessEstimatorConfig { filter_time_constant: 0.0, ..ok },
            ("filter_time_constant", None, 0.0, Rule::Positive),
        ),
        (
            StiffnessEstimatorConfig { filter_time_constant: -0.1, ..ok },
            ("filter_time_constant", None, -0.1, Rule::Positive),
        ),
        (
            StiffnessEstimatorConfig { filter_time_constant: 0.004, ..ok },
            ("filter_time_constant", None, 0.004, Rule::Above(0.005)),
        ),
        (StiffnessEstimatorConfig { period: 0.0, ..ok }, ("period", None, 0.0, Rule::Positive)),
        (
            StiffnessEstimatorConfig { estimate_min: v(17.5, 200.0), estimate_max: v(7000.0, 150.0), ..ok },
            ("estimate_max", Some(1), 150.0, Rule::NotBelow("estimate_min")),
        ),
        (StiffnessEstimatorConfig { estimate_min: v(0.0, 5.0), ..ok }, ("estimate_min", Some(0), 0.0, Rule::Positive)),
        (
            StiffnessEstimatorConfig { initial_estimate: v(350.0, 2001.0), ..ok },
            ("initial_estimate", Some(1), 2001.0, Rule::Within(forcectl::Interval::closed(5.0, 2000.0))),
        ),
        (
            StiffnessEstimatorConfig { covariance_min: v(1.0, 1e3), covariance_max: v(1e10, 1.0), ..ok },
            ("covariance_max", Some(1), 1.0, Rule::NotBelow("covariance_min")),
        ),
        (
            StiffnessEstimatorConfig { covariance_min: v(-1.0, 1.0), ..ok },
            ("covariance_min", Some(0), -1.0, Rule::Positive),
        ),
        (
            StiffnessEstimatorConfig { initial_covariance: v(f64::NAN, 1.0), ..ok },
            ("initial_covariance", Some(0), f64::NAN, Rule::Finite),
        ),
        (
            StiffnessEstimatorConfig { excitation_threshold: v(0.0, -0.01), ..ok },
            ("excitation_threshold", Some(1), -0.01, Rule::NonNegative),
        ),
    ];
    for (cfg, expected) in cases {
        let e = StiffnessEstimator::new(cfg).unwrap_err();
        assert_eq!(e.block, "StiffnessEstimator");
        let got = err(e);
        assert_eq!((got.0, got.1, got.3), (expected.0, expected.1, expected.3));
        assert!(got.2 == expected.2 || (got.2.is_nan() && expected.2.is_nan()), "{got:?}");
    }
    let e =
        StiffnessEstimator::new(StiffnessEstimatorConfig { forgetting: Forgetting::Constant { lambda: 1.5 }, ..ok });
    assert_eq!(e.unwrap_err().to_string(), "StiffnessEstimator: `lambda` = 1.5 must lie in (0, 1]");
}

fn gain_config() -> AdaptiveGainConfig<f64, 2> {
    AdaptiveGainConfig {
        // Nemec & Zlajpah 1994: 0.06 rad/N at ζ = 0.5 for 350 N/rad; a second axis in m.
        k0: SVector::from([0.06 * 350.0, 0.002 * 5000.0]),
        gain_min: SVector::from([0.005, 1e-4]),
        gain_max: SVector::from([0.1, 0.01]),
        initial_gain: SVector::from([0.06, 0.002]),
    }
}

#[test]
fn adaptive_gain_keeps_the_loop_gain_at_k0() {
    let cfg = gain_config();
    let mut g = AdaptiveGain::new(cfg).unwrap();
    assert_eq!(*g.gain(), cfg.initial_gain);
    let mut rng = SplitMix64::new(1);
    for _ in 0..10_000 {
        // Stiffness estimates inside the unclamped range K0/gain_max .. K0/gain_min.
        let k = SVector::from([rng.range(211.0, 4199.0), rng.range(1001.0, 99_999.0)]);
        let kf = g.step(&k, &[true, true]);
        for i in 0..2 {
            assert!(((kf[i] * k[i] - cfg.k0[i]) / cfg.k0[i]).abs() < 1e-12, "{} x {}", kf[i], k[i]);
        }
        assert_eq!(g.saturated(), &[false, false]);
    }
    // Nemec & Zlajpah's figures: 350 N/rad → 0.06 rad/N; a 4x stiffer contact → a quarter of it.
    assert!((g.step(&SVector::from([350.0, 5000.0]), &[true; 2])[0] - 0.06).abs() < 1e-15);
    assert!((g.step(&SVector::from([1400.0, 5000.0]), &[true; 2])[0] - 0.015).abs() < 1e-15);
}

#[test]
fn adaptive_gain_clamps_and_falls_back_to_the_initial_gain() {
    let cfg = gain_config();
    let mut g = AdaptiveGain::new(cfg).unwrap();
    // Too soft → gain_max; too stiff → gain_min.
    let kf = g.step(&SVector::from([100.0, 1e7]), &[true, true]);
    assert_eq!(kf, SVector::from([0.1, 1e-4]));
    assert_eq!(g.saturated(), &[true, true]);
    // No data, NaN, zero, negative: the initial gain.
    assert_eq!(g.step(&SVector::from([100.0, 1e7]), &[false, false]), cfg.initial_gain);
    assert_eq!(g.step(&SVector::from([f64::NAN, 0.0]), &[true, true]), cfg.initial_gain);
    assert_eq!(g.step(&SVector::from([-350.0, f64::INFINITY]), &[true, true]), cfg.initial_gain);
    // A positive estimate whose quotient overflows asks for the most gain.
    assert_eq!(g.step(&SVector::from([1e-310, 5e-324]), &[true, true]), cfg.gain_max);
    assert_eq!(g.saturated(), &[true, true]);
    g.reset();
    assert_eq!(*g.gain(), cfg.initial_gain);
}

#[test]
fn bad_gain_configuration_is_refused_naming_field_and_value() {
    let ok = gain_config();
    let v = |a: f64, b: f64| SVector::<f64, 2>::from([a, b]);
    let cases = [
        (AdaptiveGainConfig { k0: v(21.0, 0.0), ..ok }, ("k0", Some(1), 0.0, Rule::Positive)),
        (AdaptiveGainConfig { gain_min: v(-0.01, 1e-4), ..ok }, ("gain_min", Some(0), -0.01, Rule::Positive)),
        (AdaptiveGainConfig { gain_min: v(0.2, 1e-4), ..ok }, ("gain_max", Some(0), 0.1, Rule::NotBelow("gain_min"))),
        (
            AdaptiveGainConfig { initial_gain: v(0.06, 0.02), ..ok },
            ("initial_gain", Some(1), 0.02, Rule::Within(forcectl::Interval::closed(1e-4, 0.01))),
        ),
    ];
    for (cfg, expected) in cases {
        let e = AdaptiveGain::new(cfg).unwrap_err();
        assert_eq!(e.block, "AdaptiveGain");
        assert_eq!(err(e), expected);
    }
}

/// Estimator and gain in scalar `S` on the noisy contact; returns (K̂, K_f) per step.
fn chain<S: Scalar>(seed: u64) -> Vec<(f64, f64)> {
    let v = |x: f64| Vector1::new(S::of(x));
    let mut cfg = StiffnessEstimatorConfig::<S, 1>::nominal(v(150.0), v(0.01));
    cfg.forgetting = Forgetting::Variable { sigma0: v(180.0 * 200.0), lambda_min: S::of(0.9) };
    let mut est = StiffnessEstimator::new(cfg).unwrap();
    est.arm();
    let mut gain = AdaptiveGain::new(AdaptiveGainConfig {
        k0: v(21.0),
        gain_min: v(0.005),
        gain_max: v(0.1),
        initial_gain: v(0.03),
    })
    .unwrap();
    let mut rng = SplitMix64::new(seed);
    (0..400)
        .map(|k| {
            let x = position(k as f64 * T);
            let f = spring(K_SE, 0.3, x) + 0.7 * rng.gaussian();
            let kh = est.step(&v(f), &v(x), &[f > CONTACT]);
            let kf = gain.step(&kh, &est.has_data());
            (kh[0].to_f64(), kf[0].to_f64())
        })
        .collect()
}

#[test]
fn f32_and_f64_agree_within_f32_tolerance() {
    let (a, b) = (chain::<f64>(4), chain::<f32>(4));
    for (k, ((ka, ga), (kb, gb))) in a.iter().zip(&b).enumerate() {
        assert!((ka - kb).abs() <= 1e-3 * ka, "step {k}: K {ka} vs {kb}");
        assert!((ga - gb).abs() <= 1e-3 * ga, "step {k}: K_f {ga} vs {gb}");
    }
    // And the chain did adapt: from the initial 0.03 rad/N to K0 / 350 = 0.06.
    let (_, g_end) = a[a.len() - 1];
    assert!((g_end - 0.06).abs() < 0.003 && a[20].1 == 0.03, "{g_end}");
}

fn any_value() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -5.0..5.0f64,
        2 => -1e3..1e3f64,
        1 => proptest::num::f64::ANY,
        1 => Just(f64::NAN),
        1 => Just(f64::INFINITY),
        1 => Just(f64::NEG_INFINITY),
        1 => Just(f64::MAX),
    ]
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn estimator_state_stays_finite_and_within_bounds(
        variable in any::<bool>(),
        samples in proptest::collection::vec((any_value(), any_value(), any::<bool>(), any::<bool>()), 1..200),
    ) {
        let mut cfg = StiffnessEstimatorConfig::<f64, 2>::nominal(SVector::from([350.0, 20.0]), SVector::from([0.01, 0.01]));
        cfg.excitation_threshold = SVector::from([0.01, 0.0]);
        if variable {
            cfg.forgetting = Forgetting::Variable { sigma0: SVector::from([100.0, 1.0]), lambda_min: 0.5 };
        }
        let mut est = StiffnessEstimator::new(cfg).unwrap();
        est.arm();
        for (f, x, c0, c1) in samples {
            let k = est.step(&SVector::from([f, -f * 0.3]), &SVector::from([x, x + 1.0]), &[c0, c1]);
            for i in 0..2 {
                prop_assert!(k[i] >= cfg.estimate_min[i] && k[i] <= cfg.estimate_max[i], "estimate {}", k[i]);
                let p = est.covariance()[i];
                prop_assert!(p >= cfg.covariance_min[i] && p <= cfg.covariance_max[i], "covariance {p}");
                let l = est.lambda()[i];
                prop_assert!(l > 0.0 && l <= 1.0);
            }
        }
    }

    #[test]
    fn f32_estimator_and_gain_stay_within_bounds(
        samples in proptest::collection::vec((any_value(), any_value()), 1..200),
    ) {
        let cfg = StiffnessEstimatorConfig::<f32, 1>::nominal(Vector1::new(350.0), Vector1::new(0.01));
        let mut est = StiffnessEstimator::new(cfg).unwrap();
        est.arm();
        let gcfg = AdaptiveGainConfig { k0: Vector1::new(21.0f32), gain_min: Vector1::new(0.005), gain_max: Vector1::new(0.1), initial_gain: Vector1::new(0.06) };
        let mut gain = AdaptiveGain::new(gcfg).unwrap();
        for (f, x) in samples {
            let k = est.step(&Vector1::new(f as f32), &Vector1::new(x as f32), &[true]);
            prop_assert!(k[0] >= cfg.estimate_min[0] && k[0] <= cfg.estimate_max[0]);
            let p = est.covariance()[0];
            prop_assert!(p >= cfg.covariance_min[0] && p <= cfg.covariance_max[0]);
            let kf = gain.step(&k, &[true])[0];
            prop_assert!((0.005..=0.1).contains(&kf));
        }
    }

    #[test]
    fn adaptive_gain_stays_within_its_clamps(estimate in any_value(), data in any::<bool>()) {
        let cfg = gain_config();
        let mut g = AdaptiveGain::new(cfg).unwrap();
        let kf = g.step(&SVector::from([estimate, -estimate]), &[data, data]);
        for i in 0..2 {
            prop_assert!(kf[i] >= cfg.gain_min[i] && kf[i] <= cfg.gain_max[i]);
        }
    }
}
