//! Long runs: 10⁷ main ticks of the adaptive controller holding a contact
//! force, with sensor noise and no excitation, in `f64` and in `f32`.
//!
//! The plant: Nemec & Zlajpah's split controller (§3) on one joint, with an ideal
//! position loop on the axis CPU — the joint is where the axis set-point of
//! the last axis tick put it — pressing on a spring `F = K_se (q − q_c)`
//! (sensor and environment in series), sampled by the main CPU with
//! Gaussian sensor noise. The main CPU runs the whole main tick
//! ([`ForceController`]: conditioning, the incremental PI of Nemec & Zlajpah 1994 eq. 9
//! behind the adaptive gain of eq. 17–18) every 10 ms, and hands its
//! command to the axis CPU through the core's [`AxisLink`] (one main tick of
//! exchange delay, cubic interpolation evaluated at every 1.6 ms axis tick).
//! The three clocks come from the simulator's integer-time
//! [`Scheduler`]. Nothing is random but the noise, from a seeded generator.
//!
//! First the force reference steps a few times (10 s): the motion excites
//! the estimator, which converges from an initial estimate half the true
//! stiffness. Then the reference is held for 10⁷ main ticks (10⁵ s, 28 h):
//! only noise moves the joint. Claims, checked on every tick of the hold:
//!
//! - the estimate stays within 1 % of where the hold began (no drift from
//!   noise-driven updates: the excitation guard holds them off), and within
//!   its bounds; the covariance stays within its bounds; the gain within its
//!   clamps; every output is finite and no fault is reported;
//! - integer time does not drift: the hold ends exactly 10⁵ s after it
//!   began, the axis CPU has run exactly `t / 1.6 ms` times, and the link
//!   interpolates at 10⁵ s bit for bit as it does at 0 s.
//!
//! The measured numbers (drift, updates during the hold, the margin of the
//! noise below the excitation threshold) are printed and quoted in
//! RELIABILITY.md.

use forcectl::adapt::Adaptive;
use forcectl::controller::{ControllerInput, ForceController, ForceControllerConfig};
use forcectl::filter::{StateVariableFilter, StateVariableFilterConfig};
use forcectl::timing::{AxisLink, AxisLinkConfig, SetPoint};
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, GuardConfig, IncrementalPi, IncrementalPiConfig, OutputLimits, Scalar,
    Selection, StiffnessEstimatorConfig,
};
use forcectl_sim::scheduler::{Scheduler, SchedulerConfig};
use nalgebra::Vector1;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

/// Main ticks of the hold.
const HOLD_TICKS: u64 = 10_000_000;
/// Main ticks of the excitation before the hold.
const EXCITE_TICKS: u64 = 1_000;
const MAIN_NS: u64 = 10_000_000;
const AXIS_NS: u64 = 1_600_000;

/// Sensor and environment stiffness, N/rad (Nemec & Zlajpah's nominal `K_se`).
const K_SE: f64 = 350.0;
/// Contact position of the joint, rad.
const Q_CONTACT: f64 = 0.1;
/// Sensor noise, N (standard deviation).
const NOISE: f64 = 0.1;
/// The loop gain `K_0 = K_f K_se` of the design: a well-damped loop with the
/// split timing's two main periods of delay.
const K0: f64 = 0.2;
/// Excitation threshold of the estimator, rad/s: about 3.6 times the
/// largest filtered joint velocity that the noise alone causes in 10⁷ ticks
/// (5.6·10⁻³ rad/s, measured by the test), far below what a force step of a
/// few newtons causes (≈ 0.3 rad/s).
const EXCITATION: f64 = 0.02;
/// The held force, N.
const HOLD_FORCE: f64 = 30.0;

fn v<T: Scalar>(x: f64) -> Vector1<T> {
    Vector1::new(T::of(x))
}

/// The force reference of main tick `k`: steps while exciting, then held.
fn force_ref(k: u64) -> f64 {
    match k {
        0..200 => 20.0,
        200..400 => 40.0,
        400..600 => 10.0,
        600..800 => 35.0,
        _ => HOLD_FORCE,
    }
}

type Controller<T> = ForceController<T, Adaptive<T, IncrementalPi<T, 1>, 1>, 1, 1>;

fn controller<T: Scalar>(excitation: f64) -> Controller<T> {
    let period = T::of(MAIN_NS as f64 * 1e-9);
    let limits = OutputLimits { max: v(1.0), max_rate: v(2.0), period };
    let pi = IncrementalPi::new(IncrementalPiConfig { gain: v(K0 / K_SE), xi: v(0.5), limits }).unwrap();
    // Start from half the true stiffness: the gain starts at twice the design.
    let mut est = StiffnessEstimatorConfig::nominal(v(K_SE / 2.0), v(EXCITATION));
    est.excitation_threshold = v(excitation);
    est.estimate_max = v(K_SE * 10.0);
    let gain = AdaptiveGainConfig {
        k0: v(K0),
        gain_min: v(K0 / (K_SE * 10.0)),
        gain_max: v(K0 / (K_SE / 10.0)),
        initial_gain: v(K0 / (K_SE / 2.0)),
    };
    let mut law = Adaptive::new(pi, est, gain).unwrap();
    law.arm();
    let cfg = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: v(200.0),
            saturation: v(150.0),
            deadband: v(0.0),
            bias: v(0.0),
            // Gaussian noise on a continuous value never repeats exactly.
            stuck_samples: 50,
        },
        selection: Selection::new([1]).unwrap(),
        guard: GuardConfig { max_speed: v(1.0), max_deviation: v(1.0), max_force: v(180.0), period },
        contact_threshold: v(1.0),
    };
    ForceController::new(cfg, law).unwrap()
}

/// What a run measured.
#[derive(Debug)]
struct Report {
    /// Estimate when the hold began, and its largest relative excursion
    /// from there during the hold.
    estimate_at_hold: f64,
    drift: f64,
    /// Estimator updates during the excitation and during the hold.
    updates_excite: u32,
    updates_hold: u32,
    /// Largest |filtered joint velocity| during the hold (the estimator's
    /// own filter, run alongside), rad/s.
    max_velocity_hold: f64,
    /// Force error statistics of the hold, N.
    mean_error: f64,
    max_error: f64,
    main_ticks: u64,
    axis_ticks: u64,
    hold_start_ns: u64,
    end_ns: u64,
}

/// The run in the scalar `T` (the plant, the noise and the bookkeeping are
/// `f64`).
fn run<T: Scalar>(hold_ticks: u64, excitation: f64, check_drift: bool) -> (Report, AxisLink<T, 1, 4>) {
    let mut ctl = controller::<T>(excitation);
    let mut link = AxisLink::<T, 1, 4>::new(AxisLinkConfig::default()).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed_f0ce);
    let noise = Normal::new(0.0, NOISE).unwrap();
    let period = MAIN_NS as f64 * 1e-9;
    let est_cfg = *ctl.law().estimator().config();
    let mut velocity_filter = StateVariableFilter::<f64, 1>::new(StateVariableFilterConfig {
        time_constant: est_cfg.filter_time_constant.to_f64(),
        period,
    })
    .unwrap();
    // The joint starts on the surface, the whole path at rest there.
    let mut q = Q_CONTACT;
    link.reset(0, &v(q));
    ctl.engage(
        &v(q),
        &ControllerInput {
            raw: v(0.0),
            gravity: v(0.0),
            force_ref: v(0.0),
            path: v(0.0),
            position: v(q),
            velocity: v(0.0),
        },
    );
    velocity_filter.reset(&Vector1::new(q));

    let total = EXCITE_TICKS + hold_ticks;
    let scheduler = Scheduler::new(SchedulerConfig {
        plant_step_ns: 400_000, // divides 1.6 ms and 10 ms; unused here
        axis_period_ns: AXIS_NS,
        main_period_ns: MAIN_NS,
    })
    .unwrap();
    let (mut k, mut axis_ticks, mut q_prev) = (0u64, 0u64, q);
    let mut r = Report {
        estimate_at_hold: 0.0,
        drift: 0.0,
        updates_excite: 0,
        updates_hold: 0,
        max_velocity_hold: 0.0,
        mean_error: 0.0,
        max_error: 0.0,
        main_ticks: 0,
        axis_ticks: 0,
        hold_start_ns: 0,
        end_ns: 0,
    };
    let mut error_sum = 0.0;
    for tick in scheduler {
        if tick.main {
            if k == total {
                r.end_ns = tick.time_ns;
                break;
            }
            assert_eq!(tick.time_ns, k * MAIN_NS, "main tick {k} off its time");
            if k == EXCITE_TICKS {
                r.hold_start_ns = tick.time_ns;
                r.estimate_at_hold = ctl.law().estimator().estimate()[0].to_f64();
                r.updates_excite = ctl.law().estimator().update_count()[0];
            }
            // The main CPU samples the joint (position loop ideal) and the sensor.
            let f_d = force_ref(k);
            let f = K_SE * (q - Q_CONTACT).max(0.0) + noise.sample(&mut rng);
            let input = ControllerInput {
                raw: v(f),
                gravity: v(0.0),
                force_ref: v(f_d),
                path: v(0.0),
                position: v(q),
                velocity: v((q - q_prev) / period),
            };
            q_prev = q;
            let out = ctl.step(&input);
            assert!(out.fault.is_none() && out.command[0].is_finite(), "tick {k}: {out:?}");
            link.main_tick(tick.time_ns, &SetPoint::at_rest(out.command));

            let est = ctl.law().estimator();
            let (theta, p) = (est.estimate()[0], est.covariance()[0]);
            assert!(theta >= est_cfg.estimate_min[0] && theta <= est_cfg.estimate_max[0], "tick {k}: {theta:?}");
            assert!(p >= est_cfg.covariance_min[0] && p <= est_cfg.covariance_max[0], "tick {k}: P = {p:?}");
            let theta = theta.to_f64();
            if k >= EXCITE_TICKS {
                let drift = (theta / r.estimate_at_hold - 1.0).abs();
                r.drift = r.drift.max(drift);
                assert!(!check_drift || drift < 0.01, "tick {k}: estimate {theta} drifted from {}", r.estimate_at_hold);
                let dx = velocity_filter.step(&Vector1::new(q))[0];
                r.max_velocity_hold = r.max_velocity_hold.max(dx.abs());
                let e = f - f_d;
                error_sum += e;
                r.max_error = r.max_error.max(e.abs());
            } else {
                velocity_filter.step(&Vector1::new(q));
            }
            k += 1;
        }
        if tick.axis {
            // The ideal position loop: the joint follows the axis set-point.
            q = link.axis_tick(tick.time_ns).position[0].to_f64();
            axis_ticks += 1;
        }
    }
    let est = ctl.law().estimator();
    r.updates_hold = est.update_count()[0] - r.updates_excite;
    r.main_ticks = k;
    r.axis_ticks = axis_ticks;
    r.mean_error = error_sum / hold_ticks as f64;
    let loop_gain = (ctl.law().gain().gain()[0] * est.estimate()[0]).to_f64();
    let tol = if core::mem::size_of::<T>() == 4 { 1e-6 } else { 1e-12 };
    assert!((loop_gain - K0).abs() < tol * K0, "K_f K_se = {loop_gain}");
    (r, link)
}

/// The link's output at `t0 + offsets` after a ramp of set-points handed
/// over from `t0` on, starting at rest at `q0`.
fn ramp_through(link: &mut AxisLink<f64, 1, 4>, t0: u64, q0: f64) -> Vec<f64> {
    link.reset(t0, &v(q0));
    let mut out = Vec::new();
    for j in 0..10u64 {
        let t = t0 + j * MAIN_NS;
        link.main_tick(t, &SetPoint::at_rest(v(q0 + 1e-3 * j as f64)));
        // The axis ticks of this main period, on the 1.6 ms grid (t0 is a
        // common instant of both clocks).
        let first = t.div_ceil(AXIS_NS) * AXIS_NS;
        out.extend((first..t + MAIN_NS).step_by(AXIS_NS as usize).map(|ta| link.axis_tick(ta).position[0]));
    }
    out
}

#[test]
fn ten_million_noisy_ticks_at_constant_force_neither_drift_the_estimate_nor_the_clock() {
    let (r, mut link) = run::<f64>(HOLD_TICKS, EXCITATION, true);
    println!("{r:#?}");

    // Adaptation converged during the excitation: the estimate is the true
    // stiffness to the noise's accuracy, and noise alone never updates it.
    assert!(r.updates_excite > 50, "{r:?}");
    assert!((r.estimate_at_hold / K_SE - 1.0).abs() < 0.05, "{r:?}");
    assert!(r.drift < 0.01, "{r:?}");
    // The noise stays below the excitation threshold with a margin.
    assert!(r.max_velocity_hold < EXCITATION / 2.0, "{r:?}");
    // The held force is right on average (the integrator), within a few
    // noise deviations at every tick.
    assert!(r.mean_error.abs() < 0.1 * NOISE, "{r:?}");
    assert!(r.max_error < 10.0 * NOISE, "{r:?}");

    // Integer time: 10⁷ ticks of 10 ms are exactly 10⁵ s, the axis CPU ran
    // exactly once per 1.6 ms, and the clock in seconds is exact.
    assert_eq!(r.main_ticks, EXCITE_TICKS + HOLD_TICKS);
    assert_eq!(r.end_ns - r.hold_start_ns, 100_000 * 1_000_000_000);
    assert_eq!(r.end_ns, (EXCITE_TICKS + HOLD_TICKS) * MAIN_NS);
    assert_eq!(r.axis_ticks, r.end_ns / AXIS_NS);
    assert_eq!(r.axis_ticks, 62_506_250);
    assert_eq!(r.end_ns as f64 * 1e-9, 100_010.0);
    // The interpolation at 10⁵ s is bit for bit what it is at 0 s.
    let late = ramp_through(&mut link, r.end_ns, 0.2);
    let mut fresh = AxisLink::<f64, 1, 4>::new(AxisLinkConfig::default()).unwrap();
    let early = ramp_through(&mut fresh, 0, 0.2);
    assert_eq!(late.len(), early.len());
    assert_eq!(late, early);
}

/// The same hold in `f32`, the scalar of a Cortex-M4F controller: the
/// incremental PI's output accumulates 10⁷ increments of about 10⁻⁵ rad on
/// about 0.19 rad (`f32` resolves 1.5·10⁻⁸ there), and the estimator runs in
/// single precision.
#[test]
fn in_f32_ten_million_noisy_ticks_do_not_drift_the_estimate_either() {
    let (r, _) = run::<f32>(HOLD_TICKS, EXCITATION, true);
    println!("{r:#?}");
    assert!(r.updates_excite > 50, "{r:?}");
    assert!((r.estimate_at_hold / K_SE - 1.0).abs() < 0.05, "{r:?}");
    assert!(r.drift < 0.01, "{r:?}");
    assert!(r.max_velocity_hold < EXCITATION / 2.0, "{r:?}");
    assert!(r.mean_error.abs() < 0.1 * NOISE, "{r:?}");
    assert!(r.max_error < 10.0 * NOISE, "{r:?}");
    assert_eq!((r.main_ticks, r.axis_ticks), (EXCITE_TICKS + HOLD_TICKS, 62_506_250));
}

/// The counter-test: the same noise, with the excitation guard off
/// (threshold 0), updates the estimator on every tick, and the noise's
/// correlation through the loop drives the estimate to a bound within 10⁵
/// ticks — which is what the guard prevents above. The bounds still hold.
#[test]
fn without_the_excitation_guard_the_same_noise_drifts_the_estimate_to_a_bound() {
    let (r, _) = run::<f64>(100_000, 0.0, false);
    println!("{r:#?}");
    assert_eq!(r.updates_hold, 100_000, "{r:?}");
    assert!(r.drift > 1.0, "{r:?}");
}
