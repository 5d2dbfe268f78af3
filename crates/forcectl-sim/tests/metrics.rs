//! Step-response metrics on synthetic signals with known answers.

use forcectl_sim::metrics::{
    Criterion, GainKnowledge, ScoringRule, StepSpec, TABLE7_WEIGHTS, contact_losses, force_metrics, impact_metrics,
    step_metrics, weighted_total,
};

fn grid(dt: f64, end: f64) -> Vec<f64> {
    (0..=(end / dt).round() as usize).map(|k| k as f64 * dt).collect()
}

#[test]
fn first_order_step() {
    // y = r (1 − e^{−t/τ}): rise time ln 9 · τ, no overshoot, ±2 % settling
    // at τ ln 50 (to the sample grid), no steady-state error.
    let (tau, r, dt) = (0.2, 70.0, 1e-4);
    let t = grid(dt, 3.0);
    let y: Vec<f64> = t.iter().map(|&t| r * (1.0 - (-t / tau).exp())).collect();
    let m = step_metrics(&t, &y, &StepSpec { t0: 0.0, initial: 0.0, target: r, band: 0.02 }).unwrap();
    let rise = m.rise_time.unwrap();
    assert!((rise - tau * 9f64.ln()).abs() < 1e-6, "{rise}");
    assert_eq!(m.overshoot_pct, 0.0);
    let ts = m.settling_time.unwrap();
    assert!(ts >= tau * 50f64.ln() && ts - tau * 50f64.ln() <= dt, "{ts}");
    assert!(m.steady_state_error.abs() < 1e-3 * r && m.steady_state_error > 0.0);
    assert!((m.peak - y[y.len() - 1]).abs() < 1e-12);
}

#[test]
fn second_order_underdamped_step() {
    // y = 1 − e^{−ζωt}(cos ω_d t + ζ/√(1−ζ²) sin ω_d t): overshoot
    // exp(−ζπ/√(1−ζ²)), reached at t = π/ω_d.
    for zeta in [0.1, 0.3, 0.5, 0.7] {
        let (wn, dt) = (20.0, 1e-5);
        let wd = wn * (1.0f64 - zeta * zeta).sqrt();
        let t = grid(dt, 4.0);
        let y: Vec<f64> = t
            .iter()
            .map(|&t| {
                1.0 - (-zeta * wn * t).exp() * ((wd * t).cos() + zeta / (1.0f64 - zeta * zeta).sqrt() * (wd * t).sin())
            })
            .collect();
        let m = step_metrics(&t, &y, &StepSpec { t0: 0.0, initial: 0.0, target: 1.0, band: 0.02 }).unwrap();
        let want = 100.0 * (-zeta * std::f64::consts::PI / (1.0f64 - zeta * zeta).sqrt()).exp();
        assert!((m.overshoot_pct - want).abs() < 1e-6, "ζ = {zeta}: {} vs {want}", m.overshoot_pct);
        assert!((m.peak - (1.0 + want / 100.0)).abs() < 1e-8);
        // The envelope bound: settled once e^{−ζωt}/√(1−ζ²) ≤ 2 %.
        let envelope = (0.02 * (1.0f64 - zeta * zeta).sqrt()).ln() / (-zeta * wn);
        assert!(m.settling_time.unwrap() <= envelope + dt);
    }
}

#[test]
fn negative_step_with_offset_and_delay() {
    // From 10 down to 4, starting at t0 = 1 s: normalisation makes it a
    // unit step; samples before t0 (here a spike) are ignored.
    let (tau, dt) = (0.05, 1e-4);
    let t = grid(dt, 2.0);
    let y: Vec<f64> = t
        .iter()
        .map(|&t| {
            if t < 1.0 { if t > 0.5 && t < 0.6 { -100.0 } else { 10.0 } } else { 4.0 + 6.0 * (-(t - 1.0) / tau).exp() }
        })
        .collect();
    let m = step_metrics(&t, &y, &StepSpec { t0: 1.0, initial: 10.0, target: 4.0, band: 0.02 }).unwrap();
    assert!((m.rise_time.unwrap() - tau * 9f64.ln()).abs() < 1e-6);
    assert_eq!(m.overshoot_pct, 0.0);
    assert!((m.settling_time.unwrap() - tau * 50f64.ln()).abs() <= dt);
    assert!(m.steady_state_error.abs() < 1e-6);
}

#[test]
fn unsettled_and_unrisen_responses() {
    let t = grid(0.01, 1.0);
    let y: Vec<f64> = t.iter().map(|&t| 0.5 * t).collect();
    let m = step_metrics(&t, &y, &StepSpec { t0: 0.0, initial: 0.0, target: 1.0, band: 0.02 }).unwrap();
    assert_eq!((m.rise_time, m.settling_time), (None, None));
    // Steady-state error: target minus the mean of the last 10 % of samples
    // (t = 0.91 … 1.0, mean 0.4775 on y = t/2).
    assert!((m.steady_state_error - (1.0 - 0.5 * 0.955)).abs() < 1e-12, "{}", m.steady_state_error);
    assert!(step_metrics(&t, &y[1..], &StepSpec { t0: 0.0, initial: 0.0, target: 1.0, band: 0.02 }).is_none());
    assert!(step_metrics(&t, &y, &StepSpec { t0: 0.0, initial: 1.0, target: 1.0, band: 0.02 }).is_none());
    assert!(step_metrics(&t, &y, &StepSpec { t0: 5.0, initial: 0.0, target: 1.0, band: 0.02 }).is_none());
}

#[test]
fn contact_losses_count_in_to_out_transitions() {
    assert_eq!(contact_losses([false, false, true, true, false, false, true, false, true]), 2);
    assert_eq!(contact_losses([false, false, false]), 0);
    assert_eq!(contact_losses([true, true, true]), 0);
    assert_eq!(contact_losses(std::iter::empty()), 0);
}

/// Force-tracking metrics on a sequence worked by hand: 10 samples at
/// 125 Hz, reference 5 N, band ±1 N.
#[test]
fn force_metrics_by_hand() {
    let f = [5.0, 5.2, 3.9, 3.8, 5.0, 6.1, 4.0, 6.0, 3.5, 5.5];
    let t: Vec<f64> = (0..f.len()).map(|k| k as f64 * 0.008).collect();
    let m = force_metrics(&t, &f, 5.0, 1.0).unwrap();
    // Σ = 48.0: mean 4.8, error 4 %.
    assert!((m.mean - 4.8).abs() < 1e-12);
    assert!((m.error_pct - 4.0).abs() < 1e-9);
    // Σ (f − 4.8)² = 0.04 + 0.16 + 0.81 + 1.0 + 0.04 + 1.69 + 0.64 + 1.44 + 1.69 + 0.49 = 8.0; / 9.
    assert!((m.std - (8.0f64 / 9.0).sqrt()).abs() < 1e-12);
    assert_eq!((m.max, m.min), (6.1, 3.5));
    // Strictly outside: 3.9, 3.8, 3.5 below (4.0 is on the edge); 6.1 above (6.0 is on the edge).
    assert_eq!((m.below, m.above), (3, 1));
    assert_eq!((m.below_excursions, m.above_excursions), (2, 1));
    // 10 samples of 8 ms: 0.08 s; 3 picks in 0.08 s = 2250 per minute.
    assert!((m.duration_s - 0.08).abs() < 1e-12);
    assert!((m.below_per_minute() - 2250.0).abs() < 1e-6);
    assert!((m.above_per_minute() - 750.0).abs() < 1e-6);
    // One sample: std 0, duration 0, no rate.
    let one = force_metrics(&[0.0], &[4.0], 5.0, 1.0).unwrap();
    assert_eq!((one.std, one.duration_s, one.below), (0.0, 0.0, 0));
    assert!(one.below_per_minute().is_nan());
    assert!(force_metrics(&[], &[], 5.0, 1.0).is_none());
    assert!(force_metrics(&t, &f, 0.0, 1.0).is_none());
    assert!(force_metrics(&t[1..], &f, 5.0, 1.0).is_none());
}

#[test]
fn impact_metrics_by_hand() {
    let t: Vec<f64> = (0..8).map(|k| k as f64 * 0.1).collect();
    let f = [0.0, 1.5, 4.0, 7.0, 5.8, 4.6, 5.2, 5.1];
    // Contact at 0.1 s, window to 0.7 s, band ±0.5 N.
    let m = impact_metrics(&t, &f, 5.0, 0.1, 0.7, 0.5).unwrap();
    assert_eq!(m.peak, 7.0);
    assert!((m.overshoot_pct - 40.0).abs() < 1e-12);
    // 7.0 at 0.3 s is the first sample at or above 5 N: 0.2 s after contact.
    assert!((m.time_to_reference.unwrap() - 0.2).abs() < 1e-12);
    // Last outside the band: 5.8 at 0.4 s; settled from 0.5 s, 0.4 s after contact.
    assert!((m.settling_time.unwrap() - 0.4).abs() < 1e-12);
    // A window ending outside the band has not settled.
    assert_eq!(impact_metrics(&t, &f, 5.0, 0.1, 0.4, 0.5).unwrap().settling_time, None);
    // A window without samples.
    assert!(impact_metrics(&t, &f, 5.0, 0.95, 1.0, 0.5).is_none());
}

/// Table 7 of Pérez-Ubeda et al. 2020 from its own points: with our weights every printed
/// total is reproduced within 0.005, and by rounding to two decimals.
#[test]
fn table7_totals_from_the_papers_points() {
    let rows: [([u8; 7], f64); 5] = [
        ([3, 4, 3, 5, 4, 4, 5], 3.60),
        ([3, 4, 3, 4, 4, 3, 5], 3.46),
        ([4, 5, 5, 3, 5, 5, 5], 4.33),
        ([4, 5, 4, 5, 4, 5, 5], 4.40),
        ([5, 5, 4, 2, 5, 3, 3], 4.37),
    ];
    assert!((TABLE7_WEIGHTS.iter().sum::<f64>() - 1.0).abs() < 1e-12);
    for (pts, printed) in rows {
        let t = weighted_total(&pts, &TABLE7_WEIGHTS);
        assert!((t - printed).abs() < 0.005, "{pts:?}: {t} vs {printed}");
        assert_eq!((t * 100.0).round() / 100.0, printed);
    }
    assert_eq!(Criterion::ALL.len(), 7);
}

#[test]
fn scoring_rule_bands() {
    let bands = [1.0, 2.0, 3.0, 4.0];
    assert_eq!(ScoringRule::band_score(0.5, &bands), 5);
    assert_eq!(ScoringRule::band_score(1.0, &bands), 5);
    assert_eq!(ScoringRule::band_score(1.5, &bands), 4);
    assert_eq!(ScoringRule::band_score(4.0, &bands), 2);
    assert_eq!(ScoringRule::band_score(4.1, &bands), 1);
    assert_eq!(ScoringRule::band_score(f64::NAN, &bands), 1);
    // A run at 5 N: mean 4.99 (0.2 %: 3), std 0.3 (6 %: 4), 12 picks above in
    // one minute (3), none below (5), max 6.2 (24 %: 3), min 4.6 (8 %: 5).
    let t: Vec<f64> = (0..7500).map(|k| k as f64 * 0.008).collect();
    let mut m = force_metrics(&t, &vec![5.0; 7500], 5.0, 1.0).unwrap();
    (m.mean, m.error_pct, m.std, m.above, m.below, m.max, m.min) = (4.99, 0.2, 0.3, 12, 0, 6.2, 4.6);
    let pts = ScoringRule::DOCUMENTED.score(&m, GainKnowledge::None);
    assert_eq!(pts, [3, 4, 3, 5, 3, 5, 5]);
    assert_eq!(ScoringRule::DOCUMENTED.score(&m, GainKnowledge::InnerLoop)[6], 3);
    assert_eq!(ScoringRule::DOCUMENTED.score(&m, GainKnowledge::Environment)[6], 1);
}
