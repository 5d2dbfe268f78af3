//! The firmware's scenario on the host: the task tick takes the joint
//! through approach, impact, tracking, contact loss and depart (Pérez-Ubeda
//! et al. 2020 §5.3); in contact Nemec & Zlajpah's adaptive loop (§2.3)
//! keeps `K_f K̂_se = K_0`, re-learns the stiffness after it rises fourfold
//! and settles the force, where the fixed design gain bounces (Nemec &
//! Zlajpah 1994 Fig. 5); out of contact the law is frozen; the `f32` run
//! follows the `f64` run.

mod common;

use forcectl::Phase;
use forcectl_firmware::plant::{DENOMINATOR, NUMERATOR};
use forcectl_firmware::scenario::{
    APPROACH_SPEED, DEPART_DISTANCE, DEPART_TICK, FORCE_REF, IMPACT_GAIN_SCALE, K0, PERIOD, RECEDE_TICK, RISE_TICK,
    Record, STIFFNESS_AFTER, STIFFNESS_BEFORE, SURFACE, Scenario, TICKS,
};

/// The last second before `end` (100 ticks).
fn last_second<T>(run: &[Record<T>], end: u32) -> &[Record<T>] {
    &run[(end - 100) as usize..end as usize]
}

/// Largest `|F − F_d|` over `records`, N.
fn force_error<T: Copy + Into<f64>>(records: &[Record<T>]) -> f64 {
    records.iter().map(|r| (r.force.into() - FORCE_REF).abs()).fold(0.0, f64::max)
}

/// The phase changes of a run: `(tick, new phase)`.
fn phase_changes<T>(run: &[Record<T>]) -> Vec<(u32, Phase)> {
    let mut changes = Vec::new();
    let mut last = Phase::Idle;
    for r in run {
        if r.phase != last {
            changes.push((r.tick, r.phase));
            last = r.phase;
        }
    }
    changes
}

/// Asserts `K̂_se` within 5 % of `stiffness` and `|F − F_d| < 1 %` of the
/// reference over the last second before `end`.
fn assert_settled<T: Copy + Into<f64>>(run: &[Record<T>], end: u32, stiffness: f64) {
    let window = last_second(run, end);
    for r in window {
        let k: f64 = r.stiffness.into();
        assert!((k - stiffness).abs() <= 0.05 * stiffness, "tick {}: K̂_se = {k}", r.tick);
        assert_eq!(r.phase, Phase::Tracking, "tick {}", r.tick);
    }
    let e = force_error(window);
    assert!(e < 0.01 * FORCE_REF, "before tick {end}: |F − F_d| up to {e}");
}

/// Runs the adaptive scenario and checks the claims of the papers; `eps`
/// is the scalar's relative rounding (`2^-24` or `2^-53`).
fn check_task<T: forcectl::Scalar + Into<f64>>(eps: f64) {
    let mut scenario = Scenario::<T>::new().expect("scenario configuration");
    let mut run: Vec<Record<T>> = Vec::new();
    let mut depart_from = f64::NAN;
    let mut with_data = Vec::new();
    while let Some(r) = scenario.step() {
        if r.tick + 1 == DEPART_TICK {
            depart_from = scenario.position().into();
        }
        if scenario.controller().controller().law().estimator().has_data()[0] {
            with_data.push(r);
        }
        run.push(r);
    }
    assert_eq!(run.len(), TICKS as usize);
    assert_eq!(scenario.faults(), 0, "the controller reported a fault");

    // Pérez-Ubeda et al. 2020 §5.3's phases, and a contact lost and found
    // again when the surface recedes.
    let changes: Vec<Phase> = phase_changes(&run).into_iter().map(|(_, p)| p).collect();
    use Phase::{Approach, Depart, Done, Impact, Lost, Tracking};
    assert_eq!(changes, [Approach, Impact, Tracking, Lost, Impact, Tracking, Depart, Done]);

    // Contact on the first tick the force passes 1 N. The approach target
    // ramps by v T per tick from q = 0 (one step ahead on tick 0), and in a
    // ramp the joint lags the target by the mean delay of G(z)/G(1),
    // Σ i b_i / Σ b_i − Σ i a_i / Σ a_i (a_0 = 1) = 0.31 ticks: the force
    // passes 1 N once (k + 1 − 0.31) v T > q_c + 1 N / K_se.
    let moment = |c: &[f64], lead: f64| {
        let weighted: f64 = c.iter().zip(1..).map(|(x, i)| f64::from(i) * x).sum();
        weighted / (lead + c.iter().sum::<f64>())
    };
    let lag = moment(&NUMERATOR, 0.0) - moment(&DENOMINATOR, 1.0);
    assert!((lag - 0.3107).abs() < 1e-4, "mean delay {lag}");
    let touch = (SURFACE + 1.0 / STIFFNESS_BEFORE) / (APPROACH_SPEED * PERIOD) - 1.0 + lag;
    let contact = run.iter().find(|r| r.phase == Impact).expect("contact").tick;
    assert_eq!(contact, touch.ceil() as u32, "contact at tick {contact}, expected just after {touch}");

    // The model-reference law at the phase's gain scale, once the estimator
    // has data (before, K_f is the initial gain): K_f = s K_0 / K̂_se (s =
    // 0.5 in impact), one rounded division from K_0 rounded to T and an
    // exact halving, so K_f K̂_se is s K_0 within two roundings.
    let in_contact: Vec<&Record<T>> = with_data.iter().filter(|r| r.phase.law_active()).collect();
    assert!(in_contact.len() > 10_000, "the estimator had data on only {} ticks in contact", in_contact.len());
    for r in in_contact {
        let scale = if r.phase == Impact { IMPACT_GAIN_SCALE } else { 1.0 };
        let product = r.gain.into() * r.stiffness.into();
        assert!((product - scale * K0).abs() <= 2.0 * eps * K0, "tick {} ({}): K_f K̂_se = {product}", r.tick, r.phase);
    }

    // Out of contact the law is frozen: the estimate and the gain are those
    // of the last tick in contact, to the bit.
    for pair in run.windows(2) {
        let (before, now) = (&pair[0], &pair[1]);
        if !now.phase.law_active() {
            assert_eq!(now.stiffness.into().to_bits(), before.stiffness.into().to_bits(), "tick {}", now.tick);
            assert_eq!(now.gain.into().to_bits(), before.gain.into().to_bits(), "tick {}", now.tick);
        }
    }

    // Settled on the design stiffness; after the fourfold rise, the estimate
    // re-learnt and the gain down by four; after the contact was found
    // again, the force back at the reference.
    assert_settled(&run, RISE_TICK, STIFFNESS_BEFORE);
    assert_settled(&run, RECEDE_TICK, STIFFNESS_AFTER);
    assert_settled(&run, DEPART_TICK, STIFFNESS_AFTER);

    // The depart takes over bumplessly from the settled law: the command
    // moves back by one tick of the depart ramp, v T / G(1) = 2.16 mrad,
    // within 10 µrad.
    let ramp = APPROACH_SPEED * PERIOD * (1.0 + DENOMINATOR.iter().sum::<f64>()) / NUMERATOR.iter().sum::<f64>();
    let d = DEPART_TICK as usize;
    let jump = run[d].command.into() - run[d - 1].command.into();
    assert!((jump + ramp).abs() < 1e-5, "the command jumps by {jump} rad at the depart");
    // The joint comes to rest the depart distance behind where it pressed,
    // within 10 µrad, off the surface.
    let end: f64 = scenario.position().into();
    assert!((end - (depart_from - DEPART_DISTANCE)).abs() < 1e-5, "the depart ends at {end}, from {depart_from}");
    assert!(last_second(&run, TICKS).iter().all(|r| r.phase == Done && r.force.into() == 0.0));
}

#[test]
fn task_runs_its_phases_and_the_adaptive_loop_settles_f32() {
    check_task::<f32>(f64::from(f32::EPSILON) / 2.0);
}

#[test]
fn task_runs_its_phases_and_the_adaptive_loop_settles_f64() {
    check_task::<f64>(f64::EPSILON / 2.0);
}

#[test]
fn fixed_design_gain_bounces_on_the_stiffer_contact() {
    // At 1400 N/rad the design gain 0.06 rad/N acts like 0.24 rad/N at 350,
    // beyond the critical 0.224: the joint bounces off the surface in a
    // limit cycle (Nemec & Zlajpah 1994 Fig. 5), while the adaptive loop is still.
    let fixed: Vec<Record<f64>> = Scenario::fixed_gain().expect("scenario configuration").collect();
    let adaptive: Vec<Record<f64>> = Scenario::new().expect("scenario configuration").collect();
    let span = |run: &[Record<f64>]| {
        let forces = last_second(run, RECEDE_TICK).iter().map(|r| r.force);
        forces.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), f| (lo.min(f), hi.max(f)))
    };
    let (lo, hi) = span(&fixed);
    assert_eq!(lo, 0.0, "the fixed-gain joint keeps contact");
    assert!(hi > 1.5 * FORCE_REF, "the fixed-gain force peaks at only {hi} N");
    assert!(fixed.iter().all(|r| r.stiffness == STIFFNESS_BEFORE), "the fixed gain adapted");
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
        assert_eq!((back.tick, back.phase), (r.tick, r.phase));
    }
}

#[test]
fn parse_refuses_what_is_not_a_record() {
    assert_eq!(Record::<f32>::parse("# cpacr 0x00f00000 fpu on"), None);
    assert_eq!(Record::<f32>::parse("1 tracking 2 3 4"), None);
    assert_eq!(Record::<f32>::parse("1 tracking 2 3 4 5 6"), None);
    assert_eq!(Record::<f32>::parse("1 tracking 2 x 4 5"), None);
    assert_eq!(Record::<f32>::parse("1 pressing 2 3 4 5"), None);
    assert_eq!(Record::<f32>::parse("1 2 3 4 5 6"), None);
    assert_eq!(
        Record::<f32>::parse("1 lost 2 3 4 5"),
        Some(Record { tick: 1, phase: Phase::Lost, force: 2.0, command: 3.0, stiffness: 4.0, gain: 5.0 })
    );
}
