//! Root-locus design: polynomial roots, ZOH, state space to transfer
//! function, critical gain and ζ gain — each checked by a computation that
//! does not share the code path (closed forms, the Schur–Cohn–Jury test,
//! the root-locus condition on a constant-ζ contour).

use forcectl::Rule;
use forcectl_sim::design::{
    C64, DesignError, DiscreteTf, ForceLoop, ForcePath, GainSearch, MAX_LOOP_DELAY_SAMPLES, StateSpace, damping_ratio,
    joint_loop_tf, poly_eval_ascending, poly_mul, roots,
};
use forcectl_sim::plant::{JointParams, TfPlant};
use nalgebra::DMatrix;
use proptest::prelude::*;

const XI: f64 = 0.997;
const K_SE: f64 = 350.0;

// ---------------------------------------------------------------------------
// Independent checks, written here and not in the crate.

/// Schur–Cohn–Jury test: all roots of `p` (descending powers, `p[0] ≠ 0`)
/// strictly inside the unit circle. Recursion: with `p*` the reversed
/// polynomial, `p` is stable iff `|p(0)| < |lead|` and
/// `(lead · p − p(0) · p*)/z` (one degree lower) is stable.
fn jury_stable(p: &[f64]) -> bool {
    let mut p: Vec<f64> = p.to_vec();
    while p.len() > 1 {
        let (lead, last) = (p[0], p[p.len() - 1]);
        if last.abs() >= lead.abs() {
            return false;
        }
        let n = p.len();
        let q: Vec<f64> = (0..n - 1).map(|i| lead * p[i] - last * p[n - 1 - i]).collect();
        p = q;
    }
    true
}

/// Characteristic polynomial written out from the loop's definition:
/// `(1 − z⁻¹) D + K K_se (1 − ξ z⁻¹) N`, without the crate's helpers.
fn char_poly(num: &[f64], den: &[f64], k: f64) -> Vec<f64> {
    let n = num.len().max(den.len()) + 1;
    let at = |c: &[f64], i: usize| if i < c.len() { c[i] } else { 0.0 };
    (0..n)
        .map(|i| {
            let a = at(den, i) - if i > 0 { at(den, i - 1) } else { 0.0 };
            let b = at(num, i) - if i > 0 { XI * at(num, i - 1) } else { 0.0 };
            a + k * K_SE * b
        })
        .collect()
}

/// Critical gain by bisection on the Jury test between a stable and an
/// unstable gain.
fn jury_critical_gain(num: &[f64], den: &[f64], mut lo: f64, mut hi: f64) -> f64 {
    assert!(jury_stable(&char_poly(num, den, lo)) && !jury_stable(&char_poly(num, den, hi)));
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if jury_stable(&char_poly(num, den, mid)) { lo = mid } else { hi = mid }
    }
    hi
}

/// Every gain that puts a closed-loop pole on the constant-ζ contour
/// `z(ω) = exp(T ω (−ζ + i√(1−ζ²)))`, `0 < ωT√(1−ζ²) ≤ π`: where
/// `K(ω) = −A/B` is real and positive (the root-locus angle condition). Sign
/// changes of `Im K` on a fine scan are refined by bisection; those through
/// a pole of `K` (not real there) are dropped. Returns `(K, z)` pairs.
fn zeta_contour_gains(num: &[f64], den: &[f64], zeta: f64) -> Vec<(f64, C64)> {
    let a = char_poly(num, den, 0.0);
    let b: Vec<f64> = char_poly(num, den, 1.0).iter().zip(&a).map(|(x, y)| x - y).collect();
    let dir = C64::new(-zeta, (1.0 - zeta * zeta).sqrt());
    let k_of = |wt: f64| {
        let zi = (dir * wt).exp().inv();
        -poly_eval_ascending(&a, zi) / poly_eval_ascending(&b, zi)
    };
    let steps = 20_000;
    let span = std::f64::consts::PI / (1.0 - zeta * zeta).sqrt();
    let at = |i: usize| span * i as f64 / steps as f64;
    let mut out = Vec::new();
    for i in 1..steps {
        let (mut lo, mut hi) = (at(i), at(i + 1));
        if k_of(lo).im.signum() == k_of(hi).im.signum() {
            continue;
        }
        for _ in 0..100 {
            let mid = 0.5 * (lo + hi);
            if k_of(mid).im.signum() == k_of(lo).im.signum() { lo = mid } else { hi = mid }
        }
        let k = k_of(hi);
        if k.re > 0.0 && k.im.abs() < 1e-9 * k.norm() {
            out.push((k.re, (dir * hi).exp()));
        }
    }
    out
}

/// The contour gain closest to `k`.
fn nearest_contour_gain(num: &[f64], den: &[f64], zeta: f64, k: f64) -> (f64, C64) {
    zeta_contour_gains(num, den, zeta)
        .into_iter()
        .min_by(|x, y| (x.0 - k).abs().total_cmp(&(y.0 - k).abs()))
        .expect("no gain on the constant-ζ contour")
}

fn nemec1994_loop() -> ForceLoop {
    ForceLoop::new(TfPlant::riko106().tf(), K_SE, XI).unwrap()
}

// ---------------------------------------------------------------------------
// Polynomials and roots.

#[test]
fn roots_of_a_product_of_known_factors() {
    // (z − 0.5)(z + 0.25)(z² + 0.81): roots 0.5, −0.25, ±0.9i.
    let p = poly_mul(&poly_mul(&[1.0, -0.5], &[1.0, 0.25]), &[1.0, 0.0, 0.81]);
    let mut r = roots(&p).unwrap();
    r.sort_by(|a, b| a.re.total_cmp(&b.re).then(a.im.total_cmp(&b.im)));
    let want = [C64::new(-0.25, 0.0), C64::new(0.0, -0.9), C64::new(0.0, 0.9), C64::new(0.5, 0.0)];
    for (got, want) in r.iter().zip(&want) {
        assert!((got - want).norm() < 1e-12, "{got} vs {want}");
    }
}

#[test]
fn leading_zeros_lower_the_degree_and_trailing_zeros_are_roots_at_the_origin() {
    let r = roots(&[0.0, 0.0, 2.0, -1.0, 0.0]).unwrap();
    assert_eq!(r.len(), 2);
    let mut re: Vec<f64> = r.iter().map(|z| z.re).collect();
    re.sort_by(f64::total_cmp);
    assert!(re[0].abs() < 1e-15 && (re[1] - 0.5).abs() < 1e-15);
    assert!(roots(&[0.0, 0.0]).unwrap().is_empty());
    assert!(matches!(roots(&[1.0, f64::NAN]), Err(DesignError::NoConvergence { .. })));
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, failure_persistence: None, ..ProptestConfig::default() })]
    /// Roots found from the expanded product of random factors are the factors'
    /// roots (well separated, inside |z| < 1, as the loops' poles are).
    #[test]
    fn roots_recover_random_factors(re in proptest::collection::vec(-0.95f64..0.95, 1..6), pair in (0.1f64..0.9, 0.1f64..2.5)) {
        let mut p = vec![1.0];
        for &r in &re {
            p = poly_mul(&p, &[1.0, -r]);
        }
        let (m, ang) = pair;
        p = poly_mul(&p, &[1.0, -2.0 * m * ang.cos(), m * m]);
        let found = roots(&p).unwrap();
        prop_assert_eq!(found.len(), re.len() + 2);
        // Every root makes the polynomial vanish to rounding.
        for z in &found {
            let v = p.iter().fold(C64::new(0.0, 0.0), |acc, &c| acc * z + c);
            prop_assert!(v.norm() < 1e-9, "p({}) = {}", z, v);
        }
        let c = C64::from_polar(m, ang);
        prop_assert!(found.iter().any(|z| (z - c).norm() < 1e-6));
    }
}

#[test]
fn damping_ratio_of_a_mapped_continuous_pole() {
    // s = ω_n(−ζ + i√(1−ζ²)) mapped by z = e^{sT} gives back ζ.
    let (zeta, wn, t) = (0.3, 40.0, 0.01);
    let s = C64::new(-zeta * wn, wn * (1.0 - zeta * zeta).sqrt());
    assert!((damping_ratio((s * t).exp(), t) - zeta).abs() < 1e-12);
    assert!((damping_ratio(C64::new(0.5, 0.0), t) - 1.0).abs() < 1e-15);
}

// ---------------------------------------------------------------------------
// ZOH and state space → transfer function.

#[test]
fn zoh_of_a_first_order_lag_is_the_closed_form() {
    // 1/(s + a): Φ = e^{−aT}, Γ = (1 − e^{−aT})/a.
    let a = 50.0;
    let ss = StateSpace {
        a: DMatrix::from_element(1, 1, -a),
        b: DMatrix::from_element(1, 1, 1.0),
        c: DMatrix::from_element(1, 1, 1.0),
        d: DMatrix::zeros(1, 1),
    };
    let d = ss.zoh(10_000_000);
    let p = (-0.5f64).exp();
    assert!((d.phi[(0, 0)] - p).abs() < 1e-15);
    assert!((d.gamma[(0, 0)] - (1.0 - p) / a).abs() < 1e-15);
    let tf = d.to_tf(0, 0);
    assert_eq!(tf.num.len(), 2);
    assert!(tf.num[0].abs() < 1e-18 && (tf.num[1] - (1.0 - p) / a).abs() < 1e-15);
    assert!((tf.den[1] + p).abs() < 1e-15);
}

#[test]
fn zoh_of_a_double_integrator_is_the_closed_form() {
    // 1/s²: Φ = [[1, T], [0, 1]], Γ = [T²/2, T]; G(z) = T²/2 (z⁻¹ + z⁻²)/(1 − z⁻¹)².
    let t = 0.01;
    let ss = StateSpace {
        a: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
        b: DMatrix::from_row_slice(2, 1, &[0.0, 1.0]),
        c: DMatrix::from_row_slice(1, 2, &[1.0, 0.0]),
        d: DMatrix::zeros(1, 1),
    };
    let tf = ss.zoh(10_000_000).to_tf(0, 0);
    let want_num = [0.0, t * t / 2.0, t * t / 2.0];
    let want_den = [1.0, -2.0, 1.0];
    for i in 0..3 {
        assert!((tf.num[i] - want_num[i]).abs() < 1e-17, "num {:?}", tf.num);
        assert!((tf.den[i] - want_den[i]).abs() < 1e-14, "den {:?}", tf.den);
    }
}

#[test]
fn state_space_to_tf_matches_the_resolvent_on_the_unit_circle() {
    // A 4-state, 2-input, 2-output discrete model with a feed-through.
    let ss = StateSpace {
        a: DMatrix::from_row_slice(
            4,
            4,
            &[-3.0, 1.0, 0.0, 0.5, 0.0, -20.0, 4.0, 0.0, 1.0, 0.0, -0.7, 2.0, 0.0, -1.0, 0.0, -9.0],
        ),
        b: DMatrix::from_row_slice(4, 2, &[1.0, 0.0, 0.0, 2.0, -1.0, 0.5, 0.3, 0.0]),
        c: DMatrix::from_row_slice(2, 4, &[1.0, 0.0, 2.0, 0.0, 0.0, 1.0, 0.0, -1.0]),
        d: DMatrix::from_row_slice(2, 2, &[0.0, 0.25, 0.5, 0.0]),
    };
    let d = ss.zoh(10_000_000);
    for (i, o) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
        let tf = d.to_tf(i, o);
        for k in 0..12 {
            let z = C64::from_polar(1.0, 0.05 + 0.26 * k as f64);
            let want = d.freq_response(z).unwrap()[(o, i)];
            let got = tf.eval(z);
            assert!((got - want).norm() <= 1e-10 * want.norm().max(1e-3), "input {i} output {o}: {got} vs {want}");
        }
    }
}

// ---------------------------------------------------------------------------
// The force loop on a loop with a closed form.

#[test]
fn first_order_loop_critical_gain_is_the_closed_form() {
    // G = b z⁻¹/(1 − p z⁻¹), ξ: P = 1 + (K b − 1 − p) z⁻¹ + (p − K b ξ) z⁻².
    // The pole reaches z = −1 when P(−1) = 2 + 2p − K b (1 + ξ) = 0.
    let (b, p, xi) = (0.2, 0.6, 0.5);
    let lp =
        ForceLoop::new(DiscreteTf { num: vec![0.0, b], den: vec![1.0, -p], period_ns: 10_000_000 }, 1.0, xi).unwrap();
    let k = lp.critical_gain(&GainSearch::default()).unwrap();
    let want = (2.0 + 2.0 * p) / (b * (1.0 + xi));
    // z = −1 is reached before the product of the poles (p − K b ξ) reaches 1.
    assert!((p - want * b * xi).abs() < 1.0);
    assert!((k - want).abs() < 1e-9 * want, "{k} vs {want}");
    assert_eq!(lp.characteristic(k).len(), 3);
}

#[test]
fn search_errors_name_the_field() {
    let lp = nemec1994_loop();
    let e = lp.critical_gain(&GainSearch { lo: 0.0, ..GainSearch::default() }).unwrap_err();
    assert!(matches!(e, DesignError::Config(c) if c.field == "lo" && c.rule == Rule::Positive));
    let e = lp.critical_gain(&GainSearch { hi: 1e-12, ..GainSearch::default() }).unwrap_err();
    assert!(matches!(e, DesignError::Config(c) if c.field == "hi"));
    // No instability below 0.1 rad/N.
    let e = lp.critical_gain(&GainSearch { hi: 0.1, ..GainSearch::default() }).unwrap_err();
    assert!(matches!(e, DesignError::NotInRange { what: "instability", .. }));
    let e = lp.gain_for_damping(1.5, &GainSearch::default()).unwrap_err();
    assert!(matches!(e, DesignError::Config(c) if c.field == "zeta" && c.value == 1.5));
    let e = ForceLoop::new(TfPlant::riko106().tf(), -1.0, XI).unwrap_err();
    assert_eq!((e.block, e.field, e.value), ("ForceLoop", "k_se", -1.0));
}

// ---------------------------------------------------------------------------
// Nemec & Zlajpah 1994, printed G(z).

#[test]
fn nemec1994_printed_g_critical_gain_agrees_with_jury_and_the_z_minus_one_closed_form() {
    let lp = nemec1994_loop();
    let k = lp.critical_gain(&GainSearch::default()).unwrap();
    let g = TfPlant::riko106().tf();
    let jury = jury_critical_gain(&g.num, &g.den, 1e-3, 1.0);
    assert!((k - jury).abs() < 1e-8 * jury, "eigenvalues {k} vs Jury {jury}");
    // The crossing is at z = −1: P(−1) = A(−1) + K B(−1) = 0 gives K in
    // closed form from the printed coefficients.
    let alt = |c: &[f64]| c.iter().enumerate().map(|(i, &v)| if i % 2 == 0 { v } else { -v }).sum::<f64>();
    let (num, den) = (&forcectl_sim::plant::RIKO106_G_NUM, &forcectl_sim::plant::RIKO106_G_DEN);
    let k_closed = -(2.0 * alt(den)) / (K_SE * (1.0 + XI) * alt(num));
    assert!((k - k_closed).abs() < 1e-8 * k_closed, "{k} vs {k_closed}");
    let top = lp.poles(k).unwrap()[0];
    assert!((top - C64::new(-1.0, 0.0)).norm() < 1e-6, "crossing pole {top}");
    // Not the printed 0.132 rad/N: 1.70 times it.
    assert!((k / 0.132 - 1.70).abs() < 0.01, "critical gain {k}");
    eprintln!("printed G(z): critical K_f = {k:.6} rad/N (Jury {jury:.6}); DC gain {:.5}", g.dc_gain());
}

#[test]
fn nemec1994_printed_g_zeta_half_gain_agrees_with_the_constant_zeta_contour() {
    let lp = nemec1994_loop();
    let s = GainSearch::default();
    let kz = lp.gain_for_damping(0.5, &s).unwrap();
    let g = TfPlant::riko106().tf();
    let (k_contour, z) = nearest_contour_gain(&g.num, &g.den, 0.5, kz);
    assert!((kz - k_contour).abs() < 1e-7 * kz, "search {kz} vs contour {k_contour}");
    // The contour's pole is the dominant pair found by the search.
    let dom = lp.dominant_pair(kz).unwrap().unwrap();
    assert!((dom - z).norm() < 1e-5, "{dom} vs {z}");
    let kc = lp.critical_gain(&s).unwrap();
    let ratio = kc / kz;
    // The paper: 0.132 / 0.06 = 2.2. The ratio does not depend on the loop's
    // gain scale; the printed G(z) gives 2.25.
    assert!((ratio - 2.2).abs() < 0.06, "ratio {ratio}");
    // The loop-gain factor that maps both gains on the paper's: K_se' = 1.70 K_se.
    let k_se_paper = K_SE * kc / 0.132;
    assert!((kz * K_SE / k_se_paper - 0.06).abs() < 0.0025);
    eprintln!(
        "printed G(z): ζ=0.5 K_f = {kz:.6} rad/N (contour {k_contour:.6}), ratio {ratio:.4}; \
         K_se reproducing 0.132: {k_se_paper:.1} N/rad, then ζ gain {:.4}",
        kz * K_SE / k_se_paper
    );
}

#[test]
fn root_locus_radius_grows_through_one_at_the_critical_gain() {
    let lp = nemec1994_loop();
    let kc = lp.critical_gain(&GainSearch::default()).unwrap();
    let locus = lp.root_locus(&[0.5 * kc, 0.999 * kc, 1.001 * kc, 2.0 * kc]).unwrap();
    let r: Vec<f64> = locus.iter().map(|p| p.poles[0].norm()).collect();
    assert!(r[0] < 1.0 && r[1] < 1.0 && r[2] > 1.0 && r[3] > 1.0, "{r:?}");
    // Sorted by decreasing modulus, five poles (order 4 plus the PI's).
    assert!(locus.iter().all(|p| p.poles.len() == 5 && p.poles.windows(2).all(|w| w[0].norm() >= w[1].norm())));
}

// ---------------------------------------------------------------------------
// The joint model's G(z).

#[test]
fn joint_loop_tf_step_response_matches_direct_simulation_of_the_state_space() {
    // Free joint (no contact), no delay: the ZOH transfer function driven by
    // a unit step equals the discrete state space driven by the same step.
    let p = JointParams { k_ff: 0.0, ..JointParams::riko106() };
    let path = ForcePath { delay_ns: 0, contact_stiffness: 0.0, ..ForcePath::riko106() };
    let tf = joint_loop_tf(&p, &path).unwrap();
    assert_eq!(tf.den.len(), 5);
    assert!((tf.dc_gain() - 1.0).abs() < 1e-9, "G1(0) = 1 and the filter's DC gain is 1");
    let mut plant = TfPlant::from_tf(&tf).unwrap();
    // Continuous step response of q_f at t = kT for a step at 0, from the
    // state-space exponential of the augmented joint + filter model.
    let j = p.position_loop_ss();
    let mut a = DMatrix::<f64>::zeros(4, 4);
    a.view_mut((0, 0), (3, 3)).copy_from(&j.a);
    a[(3, 0)] = 50.0;
    a[(3, 3)] = -50.0;
    let mut b = DMatrix::<f64>::zeros(4, 1);
    b.view_mut((0, 0), (3, 1)).copy_from(&j.b.column(0));
    // Step response x(t) = A⁻¹ (e^{At} − I) B.
    let ainv = a.clone().try_inverse().unwrap();
    for k in 0..60 {
        let y = plant.step(1.0);
        let t = k as f64 * 0.01;
        let x = &ainv * ((&a * t).exp() - DMatrix::identity(4, 4)) * &b;
        assert!((y - x[(3, 0)]).abs() < 1e-9, "k = {k}: {y} vs {}", x[(3, 0)]);
    }
}

#[test]
fn joint_loop_delay_is_validated_and_adds_poles_at_the_origin() {
    let p = JointParams::riko106();
    let g0 = joint_loop_tf(&p, &ForcePath { delay_ns: 0, ..ForcePath::riko106() }).unwrap();
    let g2 = joint_loop_tf(&p, &ForcePath::riko106()).unwrap();
    assert_eq!(g2.num.len(), g0.num.len() + 2);
    let z = C64::from_polar(1.0, 0.7);
    assert!((g2.eval(z) - g0.eval(z) / (z * z)).norm() < 1e-12 * g0.eval(z).norm());

    let e = joint_loop_tf(&p, &ForcePath { delay_ns: 15_000_000, ..ForcePath::riko106() }).unwrap_err();
    assert_eq!((e.block, e.field, e.value, e.rule), ("ForcePath", "delay_ns", 15e6, Rule::MultipleOf("period_ns")));
    let too_long = (MAX_LOOP_DELAY_SAMPLES + 1) * 10_000_000;
    let e = joint_loop_tf(&p, &ForcePath { delay_ns: too_long, ..ForcePath::riko106() }).unwrap_err();
    assert_eq!((e.field, e.value, e.rule), ("delay_ns", too_long as f64, Rule::AtMost(5e8)));
    let e = joint_loop_tf(&p, &ForcePath { antialias_pole: f64::NAN, ..ForcePath::riko106() }).unwrap_err();
    assert_eq!((e.field, e.rule), ("antialias_pole", Rule::Finite));
    let e = joint_loop_tf(&JointParams { h_eff: 0.0, ..p }, &ForcePath::riko106()).unwrap_err();
    assert_eq!((e.block, e.field), ("JointPlant", "h_eff"));
}

#[test]
fn contact_spring_changes_the_joint_g_by_little() {
    // n² R s / W is ~1e-4 of G1: closing K_se around it moves G(z) by ~1e-5.
    let p = JointParams::riko106();
    let free = joint_loop_tf(&p, &ForcePath { contact_stiffness: 0.0, ..ForcePath::riko106() }).unwrap();
    let contact = joint_loop_tf(&p, &ForcePath::riko106()).unwrap();
    let z = C64::from_polar(1.0, 0.3);
    let rel = (free.eval(z) - contact.eval(z)).norm() / free.eval(z).norm();
    assert!(rel > 1e-7 && rel < 1e-3, "relative change {rel}");
}

/// The design numbers of the joint model (+ anti-alias + 20 ms delay) for
/// three feed-forwards: the table's 15900, the ideal `K_t/n`, none; each
/// checked against Jury and the ζ contour.
#[test]
fn joint_model_design_numbers_agree_with_independent_checks() {
    let seed = JointParams::riko106();
    let cases = [
        ("K_ff = 15900 (table)", seed.k_ff),
        ("K_ff = K_t/n (ideal)", seed.ideal_feedforward()),
        ("no feed-forward", 0.0),
    ];
    // A coarser sweep than the default keeps the debug test fast: 600 gains
    // over [1e-9, 1] are 3.5 % apart, well below the distance between the
    // crossings searched.
    let s = GainSearch { lo: 1e-9, hi: 1.0, points: 600, rel_tol: 1e-10 };
    for (name, k_ff) in cases {
        let g = joint_loop_tf(&JointParams { k_ff, ..seed }, &ForcePath::riko106()).unwrap();
        let lp = ForceLoop::new(g.clone(), K_SE, XI).unwrap();
        let kc = lp.critical_gain(&s).unwrap();
        let jury = jury_critical_gain(&g.num, &g.den, kc * 0.5, kc * 2.0);
        assert!((kc - jury).abs() < 1e-8 * kc, "{name}: {kc} vs Jury {jury}");
        let kz = lp.gain_for_damping(0.5, &s).unwrap();
        let (k_contour, z) = nearest_contour_gain(&g.num, &g.den, 0.5, kz);
        let dom = lp.dominant_pair(kz).unwrap().unwrap();
        assert!((dom - z).norm() < 1e-5, "{name}: {dom} vs {z}");
        assert!((kz - k_contour).abs() < 1e-6 * kz, "{name}: {kz} vs contour {k_contour}");
        assert!(kz < kc);
        eprintln!("joint model, {name}: critical K_f = {kc:.4e}, ζ=0.5 K_f = {kz:.4e}, ratio {:.3}", kc / kz);
    }
}

/// The gain margin of the loop of Nemec & Zlajpah 1994 (printed G(z),
/// 350 N/rad, ξ = 0.997) at 0.06 rad/N: the root locus leaves the unit
/// circle through z = −1, so the margin is 1/|L(−1)| and the critical gain
/// has the closed form −2 D(−1) / (K_se (1 + ξ) N(−1)): gain margin 3.74 at
/// 314 rad/s, where python-control 0.10.2's `stability_margins` reports
/// 2.7e-7 at ω = 0.
#[test]
fn gain_margin_of_the_1994_loop_is_finite_and_at_z_minus_1() {
    use forcectl_sim::design::{C64, GainSearch, poly_eval_ascending};
    let g = forcectl_sim::plant::TfPlant::riko106().tf();
    let lp = forcectl_sim::design::ForceLoop::new(g.clone(), 350.0, 0.997).unwrap();
    let m = lp.margins(0.06, &GainSearch::default()).unwrap();
    let minus1 = C64::new(-1.0, 0.0);
    let n = poly_eval_ascending(&g.num, minus1).re;
    let d = poly_eval_ascending(&g.den, minus1).re;
    let closed = -2.0 * d / (350.0 * 1.997 * n);
    assert!((m.critical_gain / closed - 1.0).abs() < 1e-8, "{} vs {closed}", m.critical_gain);
    let l = lp.open_loop(0.06, minus1);
    assert!(l.re < 0.0 && l.im.abs() < 1e-12, "{l}");
    assert!((m.gain_margin - 1.0 / l.norm()).abs() < 1e-6 * m.gain_margin, "{} vs {}", m.gain_margin, 1.0 / l.norm());
    assert!((m.gain_margin - closed / 0.06).abs() < 1e-6, "{}", m.gain_margin);
    assert!((m.phase_crossover_rad_s - std::f64::consts::PI / 0.01).abs() < 1e-6, "{}", m.phase_crossover_rad_s);
    // Phase margin: |L| = 1 once; the phase there is 180° + arg L.
    let (pm, wc) = (m.phase_margin_deg.unwrap(), m.gain_crossover_rad_s.unwrap());
    let lc = lp.open_loop(0.06, C64::from_polar(1.0, wc * 0.01));
    assert!((lc.norm() - 1.0).abs() < 1e-9 && (pm - (180.0 + lc.arg().to_degrees())).abs() < 1e-9);
    assert!(pm > 0.0 && pm <= 180.0, "{pm}");
}
