//! The firmware's scenario on the host: Nemec & Zlajpah's adaptive loop (§2.3) keeps
//! `K_f K̂_se = K_0`, re-learns the stiffness after it rises fourfold and
//! settles the force, where the fixed design gain bounces (Nemec & Zlajpah 1994 Fig. 5);
//! the `f32` run follows the `f64` run.

mod common;

use forcectl_firmware::scenario::{
    FORCE_REF, K0, RISE_TICK, Record, STIFFNESS_AFTER, STIFFNESS_BEFORE, Scenario, TICKS,
};

/// The last second before `end` (100 ticks).
fn last_second<T>(run: &[Record<T>], end: u32) -> &[Record<T>] {
    &run[(end - 100) as usize..end as usize]
}

/// Largest `|F − F_d|` over `records`, N.
fn force_error<T: Copy + Into<f64>>(records: &[Record<T>]) -> f64 {
    records.iter().map(|r| (r.force.into() - FORCE_REF).abs()).fold(0.0, f64::max)
}

/// Runs the adaptive scenario and checks Nemec & Zlajpah 1994 §2.3's claims; `eps` is the
/// scalar's relative rounding (`2^-24` or `2^-53`).
fn check_adaptive<T: forcectl::Scalar + Into<f64>>(eps: f64) {
    let mut scenario = Scenario::<T>::new().expect("scenario configuration");
    let mut run: Vec<Record<T>> = Vec::new();
    let mut with_data = 0;
    while let Some(r) = scenario.step() {
        // The model-reference law, once the estimator has data (before, K_f
        // is the initial gain): K_f = K_0 / K̂_se is one rounded division
        // from K_0 rounded to T, so K_f K̂_se is K_0 within two roundings.
        if scenario.controller().law().estimator().has_data()[0] {
            let product = r.gain.into() * r.stiffness.into();
            assert!((product - K0).abs() <= 2.0 * eps * K0, "tick {}: K_f K̂_se = {product}", r.tick);
            with_data += 1;
        }
        run.push(r);
    }
    assert_eq!(run.len(), TICKS as usize);
    assert!(with_data > TICKS - 100, "the estimator had data on only {with_data} ticks");
    assert_eq!(scenario.faults(), 0, "the controller reported a fault");

    // Settled on the design stiffness: estimate right, force at the reference (1 %).
    let before = last_second(&run, RISE_TICK);
    for r in before {
        let k: f64 = r.stiffness.into();
        assert!((k - STIFFNESS_BEFORE).abs() <= 0.05 * STIFFNESS_BEFORE, "tick {}: K̂_se = {k}", r.tick);
    }
    assert!(force_error(before) < 0.01 * FORCE_REF, "before the rise: |F − F_d| up to {}", force_error(before));

    // After the fourfold rise: the estimate within 5 % of the new stiffness,
    // the gain down by four, the force back at the reference (1 %).
    let after = last_second(&run, TICKS);
    for r in after {
        let k: f64 = r.stiffness.into();
        assert!((k - STIFFNESS_AFTER).abs() <= 0.05 * STIFFNESS_AFTER, "tick {}: K̂_se = {k}", r.tick);
    }
    assert!(force_error(after) < 0.01 * FORCE_REF, "after the rise: |F − F_d| up to {}", force_error(after));
}

#[test]
fn adaptive_loop_relearns_the_stiffness_and_settles_f32() {
    check_adaptive::<f32>(f64::from(f32::EPSILON) / 2.0);
}

#[test]
fn adaptive_loop_relearns_the_stiffness_and_settles_f64() {
    check_adaptive::<f64>(f64::EPSILON / 2.0);
}

#[test]
fn fixed_design_gain_bounces_on_the_stiffer_contact() {
    // At 1400 N/rad the design gain 0.06 rad/N acts like 0.24 rad/N at 350,
    // beyond the critical 0.224: the joint bounces off the surface in a
    // limit cycle (Nemec & Zlajpah 1994 Fig. 5), while the adaptive loop is still.
    let fixed: Vec<Record<f64>> = Scenario::fixed_gain().expect("scenario configuration").collect();
    let adaptive: Vec<Record<f64>> = Scenario::new().expect("scenario configuration").collect();
    let span = |run: &[Record<f64>]| {
        let forces = last_second(run, TICKS).iter().map(|r| r.force);
        let (lo, hi) = forces.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), f| (lo.min(f), hi.max(f)));
        (lo, hi)
    };
    let (lo, hi) = span(&fixed);
    assert_eq!(lo, 0.0, "the fixed-gain joint keeps contact");
    assert!(hi > 1.5 * FORCE_REF, "the fixed-gain force peaks at only {hi} N");
    assert!(fixed.iter().all(|r| r.gain == 0.06 && r.stiffness == STIFFNESS_BEFORE), "the fixed gain adapted");
    let (lo, hi) = span(&adaptive);
    assert!(hi - lo < 0.01, "the adaptive force still moves by {} N", hi - lo);
}

#[test]
fn f32_run_follows_the_f64_run() {
    let single: Vec<Record<f32>> = Scenario::new().expect("scenario configuration").collect();
    let double: Vec<Record<f64>> = Scenario::new().expect("scenario configuration").collect();
    common::assert_close("f32 vs f64", &single, &double, common::F32_VS_F64);
}

#[test]
fn every_record_reads_back_bit_for_bit() {
    // The firmware's trace is compared through its text: the shortest
    // round-trip formatting must lose nothing.
    for r in Scenario::<f32>::new().expect("scenario configuration") {
        let line = r.to_string();
        let back = Record::<f32>::parse(&line).unwrap_or_else(|| panic!("unreadable line {line:?}"));
        assert_eq!(common::signals(&back).map(f64::to_bits), common::signals(&r).map(f64::to_bits), "{line}");
        assert_eq!(back.tick, r.tick);
    }
}

#[test]
fn parse_refuses_what_is_not_a_record() {
    assert_eq!(Record::<f32>::parse("# cpacr 0x00f00000 fpu on"), None);
    assert_eq!(Record::<f32>::parse("1 2 3 4"), None);
    assert_eq!(Record::<f32>::parse("1 2 3 4 5 6"), None);
    assert_eq!(Record::<f32>::parse("1 2 x 4 5"), None);
    assert_eq!(
        Record::<f32>::parse("1 2 3 4 5"),
        Some(Record { tick: 1, force: 2.0, command: 3.0, stiffness: 4.0, gain: 5.0 })
    );
}
