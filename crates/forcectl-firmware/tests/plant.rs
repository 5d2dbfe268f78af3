//! The firmware's plant fixture against hand-computed values of Nemec & Zlajpah's
//! printed `G(z)`.

use forcectl_firmware::plant::{Contact, DC_GAIN, DENOMINATOR, NUMERATOR, ReducedJoint};

/// Impulse response of `G(z)` by the recurrence `q(k) = Σ b_i u(k−i) −
/// Σ a_i q(k−i)` in exact rational arithmetic (e.g. `q(2) = b_2 − a_1 b_1
/// = −0.0180 + 1.4488 · 0.0221`), rounded to f64 for the comparison.
const IMPULSE: [f64; 6] = [0.0, 0.0221, 0.01401848, 0.006938993824, 0.0033523084282112, 0.0015770224169811865];

#[test]
fn impulse_response_follows_the_printed_coefficients() {
    let mut joint = ReducedJoint::<f64>::new();
    for (k, expected) in IMPULSE.iter().enumerate() {
        assert!((joint.position() - expected).abs() < 1e-15, "q({k}) = {} instead of {expected}", joint.position());
        joint.step(if k == 0 { 1.0 } else { 0.0 });
    }
}

#[test]
fn step_response_settles_at_the_static_gain() {
    // G(1) = Σ b / (1 + Σ a) = 0.00113 / 0.02446 = 113 / 2446.
    let dc = NUMERATOR.iter().sum::<f64>() / (1.0 + DENOMINATOR.iter().sum::<f64>());
    assert!((dc - 113.0 / 2446.0).abs() < 1e-12);
    assert!((dc - DC_GAIN).abs() < 1e-12);
    let mut joint = ReducedJoint::<f64>::new();
    for _ in 0..2000 {
        joint.step(1.0);
    }
    // The slowest pole of G(z) is near 0.953: 2000 ticks leave nothing of the transient.
    assert!((joint.position() - 113.0 / 2446.0).abs() < 1e-12, "q = {}", joint.position());
}

#[test]
fn f32_plant_follows_the_f64_plant() {
    let (mut a, mut b) = (ReducedJoint::<f32>::new(), ReducedJoint::<f64>::new());
    for k in 0..500 {
        let u = (k as f64 * 0.05).sin();
        a.step(u as f32);
        b.step(u);
        // |q| stays below 0.1: a few f32 ulps of the inputs' scale.
        assert!((f64::from(a.position()) - b.position()).abs() < 1e-6, "tick {k}");
    }
}

#[test]
fn contact_pushes_only() {
    let contact = Contact { surface: 0.01, stiffness: 1400.0 };
    assert_eq!(contact.force(-1.0), 0.0);
    assert_eq!(contact.force(0.01), 0.0);
    assert!((contact.force(0.015) - 7.0_f64).abs() < 1e-12);
}
