//! `TfPlant`: realisation against an independent difference equation, the
//! Nemec & Zlajpah 1994 default, validation.

use forcectl::Rule;
use forcectl_sim::plant::{RIKO106_G_DEN, RIKO106_G_NUM, TfPlant};

/// `a0 y(k) = Σ b_i u(k−i) − Σ_{i≥1} a_i y(k−i)`, evaluated from the full
/// input and output histories.
fn difference_equation(num: &[f64], den: &[f64], u: &[f64]) -> Vec<f64> {
    let mut y: Vec<f64> = Vec::with_capacity(u.len());
    for k in 0..u.len() {
        let mut acc = 0.0;
        for (i, b) in num.iter().enumerate() {
            if k >= i {
                acc += b * u[k - i];
            }
        }
        for (i, a) in den.iter().enumerate().skip(1) {
            if k >= i {
                acc -= a * y[k - i];
            }
        }
        y.push(acc / den[0]);
    }
    y
}

/// A varied input: steps, a ramp, a chirp and a deterministic pseudo-noise.
fn varied_input(n: usize) -> Vec<f64> {
    let mut state = 0x2545_f491_4f6c_dd1du64;
    (0..n)
        .map(|k| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let noise = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            let t = k as f64 * 0.01;
            let step = if (k / 700) % 2 == 0 { 1.0 } else { -0.4 };
            step + 0.3 * (t * (1.0 + 0.05 * t)).sin() + 0.1 * noise + 1e-4 * k as f64
        })
        .collect()
}

#[test]
fn nemec1994_g_matches_the_difference_equation_over_10000_steps() {
    let u = varied_input(10_000);
    let want = difference_equation(&RIKO106_G_NUM, &RIKO106_G_DEN, &u);
    let mut g = TfPlant::riko106();
    for (k, (&uk, &wk)) in u.iter().zip(&want).enumerate() {
        let y = g.step(uk);
        assert!((y - wk).abs() <= 1e-12 * wk.abs().max(1.0), "k = {k}: {y} vs {wk}");
    }
}

#[test]
fn unnormalised_biproper_tf_matches_the_difference_equation() {
    // b0 ≠ 0, a0 = 2, numerator longer than the denominator.
    let num = [0.4, -0.1, 0.3, 0.05, -0.02];
    let den = [2.0, -1.2, 0.5];
    let u = varied_input(10_000);
    let want = difference_equation(&num, &den, &u);
    let mut g = TfPlant::new(&num, &den, 1_000_000).unwrap();
    assert!(!g.is_strictly_proper());
    for (k, (&uk, &wk)) in u.iter().zip(&want).enumerate() {
        let y = g.step(uk);
        assert!((y - wk).abs() <= 1e-12 * wk.abs().max(1.0), "k = {k}: {y} vs {wk}");
    }
}

#[test]
fn nemec1994_g_has_one_sample_of_delay_and_the_printed_dc_gain() {
    let mut g = TfPlant::riko106();
    assert!(g.is_strictly_proper());
    assert_eq!(g.period_ns(), 10_000_000);
    assert_eq!(g.output(), 0.0);
    assert_eq!(g.step(1.0), 0.0);
    assert!((g.output() - 0.0221).abs() < 1e-15);
    // Σb / Σa = 0.00113 / 0.02446.
    let dc = 0.00113 / 0.02446;
    for _ in 0..2000 {
        g.step(1.0);
    }
    assert!((g.last_output() - dc).abs() < 1e-9, "{} vs {dc}", g.last_output());
    assert!((g.tf().dc_gain() - dc).abs() < 1e-12);
}

#[test]
fn reset_steady_is_a_fixed_point() {
    let mut g = TfPlant::riko106();
    g.reset_steady(2.0);
    let y0 = g.last_output();
    for _ in 0..50 {
        assert!((g.step(2.0) - y0).abs() < 1e-14);
    }
}

#[test]
fn bad_transfer_functions_are_refused_with_field_and_value() {
    let e = TfPlant::new(&[0.0, 1.0], &[1.0, -1.0], 10_000_000).unwrap_err();
    assert_eq!((e.block, e.field, e.rule), ("TfPlant", "den", Rule::Stable));
    assert!((e.value - 1.0).abs() < 1e-12, "largest pole modulus {}", e.value);
    let e = TfPlant::new(&[0.0, 1.0], &[1.0, -2.5, 1.0], 10_000_000).unwrap_err();
    assert_eq!((e.field, e.rule), ("den", Rule::Stable));
    assert!((e.value - 2.0).abs() < 1e-12);
    let e = TfPlant::new(&[0.0, f64::NAN], &[1.0, -0.5], 10_000_000).unwrap_err();
    assert_eq!((e.field, e.axis, e.rule), ("num", Some(1), Rule::Finite));
    let e = TfPlant::new(&[1.0], &[1.0, f64::INFINITY], 10_000_000).unwrap_err();
    assert_eq!((e.field, e.axis, e.value, e.rule), ("den", Some(1), f64::INFINITY, Rule::Finite));
    let e = TfPlant::new(&[1.0], &[0.0, 1.0], 10_000_000).unwrap_err();
    assert_eq!((e.field, e.axis, e.value), ("den", Some(0), 0.0));
    let e = TfPlant::new(&[1e300], &[1e-300], 10_000_000).unwrap_err();
    assert_eq!((e.field, e.axis, e.rule), ("num", Some(0), Rule::Finite));
    let e = TfPlant::new(&[], &[1.0], 10_000_000).unwrap_err();
    assert_eq!((e.field, e.value), ("num_len", 0.0));
    let e = TfPlant::new(&[1.0], &[1.0], 0).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("period_ns", 0.0, Rule::Positive));
    // A negative leading coefficient is fine: it is normalised away.
    let mut g = TfPlant::new(&[0.0, -1.0], &[-1.0, 0.5], 1).unwrap();
    g.step(1.0);
    assert_eq!(g.step(0.0), 1.0);
}
