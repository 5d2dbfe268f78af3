//! The `main_tick` target: the whole main tick of the core under arbitrary
//! configurations and inputs.
//!
//! # What is driven
//!
//! A [`ForceController`] (conditioner → FSEL selection → law → eq. 1
//! combination → guard) with one of four laws: `Adaptive<OuterLaw>` (PIV),
//! `Adaptive<IncrementalPi>` (Nemec & Zlajpah 1994 eq. 9 with the adaptive gain of
//! eq. 17–18), and the same two laws without adaptation (so that their gains
//! can be set from outside); `N = 1` (a joint, one sensor channel) or
//! `N = 6` (a Cartesian task, a six-channel sensor); `f32` or `f64`. Its
//! command goes through an [`AxisLink`] (exchange delay line, then the
//! axis-CPU interpolator), evaluated at every axis tick.
//!
//! The first bytes choose the scalar, `N` and the law; then the
//! configuration is decoded, in plausible mode (valid by construction: `new`
//! must accept it) or wild mode (each field wild with probability 1/4:
//! `new` must refuse it with an error, or accept it and then meet every
//! claim). The rest of the input is a sequence of calls: main ticks (inputs
//! from a closed loop — an ideal position loop pressing on a spring, with
//! noise and occasional wild entries — or entirely arbitrary), `engage`,
//! `clear_fault`, `arm`, `disarm`, adaptation `reset`, gain changes
//! (`set_gains`, `set_gain`), `set_bias`, conditioner `reset`, link
//! `reset`, and missed main ticks (the axis CPU runs on).
//!
//! # Claims checked after every call
//!
//! 1. Nothing panics; every output is finite.
//! 2. The law's output `u` (per axis): `|u| <= limits.max` exactly, and on a
//!    step `|u(k) - u(k-1)| <= limits.max_rate · T` (up to the rounding of
//!    `u(k-1) ± max_rate T`).
//! 3. The command `y` on a force axis: `|y(k) - y(k-1)| <= max_speed · T`
//!    (the guard), and `|y| <= limits.max` (the law's bound) — after an
//!    `engage` on a command outside that bound, the excess never grows.
//!    On a position axis, a tick without fault commands the path (eq. 1).
//!    A faulted sensor sample holds the command; a non-finite raw sample or
//!    gravity entry is reported as a sensor fault.
//! 4. The routed force is within `saturation - deadband` of its channel;
//!    contact is only reported on force axes.
//! 5. Adaptation: the estimate within `[estimate_min, estimate_max]`, the
//!    covariance within `[covariance_min, covariance_max]`, `λ` within
//!    `[λ_min, 1]` (or the constant `λ`), the gain `K_f` within
//!    `[gain_min, gain_max]`, and the incremental PI running at exactly that
//!    gain.
//! 6. A refused gain change leaves the law unchanged; an accepted one does
//!    not move the output.
//! 7. The axis set-point is finite and, inside a segment from the set-point
//!    `(q_0, v_0)` at the push to the knot `(q_1, v_1)`, within
//!
//!    ```text
//!    [min(q_0, q_1) − E, max(q_0, q_1) + E],   E = T/4 · max(|v_0|, |v_1|)
//!    ```
//!
//!    because the Hermite form is `h00 q_0 + h01 q_1 + T (h10 v_0 + h11 v_1)`
//!    with `h00, h01 >= 0`, `h00 + h01 = 1`, and `|h10| + |h11| = u (1 − u)
//!    <= 1/4` on `[0, 1]`. With estimated knot velocities this becomes a
//!    bound on the recent set-points themselves (the knots: the commands
//!    that left the exchange): with `D` the spread of the last `p + 2`
//!    knots, backward differences of order `p` give `|v T| <= c_v D` with
//!    `c_v` = 1, 2, 10/3 (the sums of the absolute difference weights: 1;
//!    (3 + 1)/2; (11 + 7 + 2)/6), so the set-point stays within the hull of
//!    those knots ± `D/4`, `D/2`, `5D/6`. (These bounds are proven, not
//!    tight: a unit step overshoots 4/27 with the first-order difference.)
//!    Both hold for any push times at or after the segment end (a missed
//!    main tick starts the next segment at rest), which is all the harness
//!    produces; a tolerance of a few rounding units of the operands covers
//!    the arithmetic.

use core::fmt::Debug;

use forcectl::adapt::{Adaptive, AdaptiveGain, StiffnessEstimator};
use forcectl::controller::{ControllerInput, ForceController, ForceControllerConfig};
use forcectl::law::ForceLaw;
use forcectl::timing::{AxisLink, AxisLinkConfig, KnotVelocity, SetPoint, TimingConfig};
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, ConfigError, Fault, Forgetting, GuardConfig, IncrementalPi,
    IncrementalPiConfig, OuterGains, OuterLaw, OuterLawConfig, OutputLimits, Scalar, Selection,
    StiffnessEstimatorConfig,
};
use nalgebra::SVector;

use super::decode::{Source, epsilon_of_size, tiny_of_size};

/// Capacity of the main → axis exchange.
pub const CAP: usize = 4;

/// Calls after which a run stops even if input is left.
pub const MAX_CALLS: usize = 4096;

/// Axis ticks evaluated per main period at most (the rest are skipped, so a
/// tiny axis period cannot make a run endless).
pub const MAX_AXIS_TICKS: usize = 16;

/// Runs one fuzz input; panics when a claim fails.
pub fn run(data: &[u8]) {
    let mut s = Source::new(data);
    let sel = s.byte();
    let kind = Kind::of(sel >> 2);
    match (sel & 1 == 1, sel & 2 == 2) {
        (false, false) => run_typed::<f64, 1>(&mut s, kind),
        (false, true) => run_typed::<f64, 6>(&mut s, kind),
        (true, false) => run_typed::<f32, 1>(&mut s, kind),
        (true, true) => run_typed::<f32, 6>(&mut s, kind),
    }
}

/// The law under the controller.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// `Adaptive<OuterLaw>` with PIV gains (Pérez-Ubeda et al. 2020 eq. 9).
    AdaptivePiv,
    /// `Adaptive<IncrementalPi>` (Nemec & Zlajpah 1994 eq. 9, 17–18).
    AdaptivePi,
    /// `OuterLaw` (PIV) alone, gains set from outside.
    Piv,
    /// `IncrementalPi` alone, gain set from outside.
    Pi,
}

impl Kind {
    fn of(b: u8) -> Self {
        match b % 4 {
            0 => Kind::AdaptivePiv,
            1 => Kind::AdaptivePi,
            2 => Kind::Piv,
            _ => Kind::Pi,
        }
    }
}

pub(crate) fn vector<T: Scalar, const N: usize>(a: [f64; N]) -> SVector<T, N> {
    SVector::from(a.map(T::of))
}

/// Everything decoded before the first call.
pub(crate) struct Setup<T: Scalar, const N: usize> {
    pub(crate) wild: bool,
    pub(crate) ctl: ForceControllerConfig<T, N, N>,
    limits: OutputLimits<T, N>,
    pub(crate) pi: IncrementalPiConfig<T, N>,
    pub(crate) outer: OuterLawConfig<T, N>,
    pub(crate) estimator: StiffnessEstimatorConfig<T, N>,
    pub(crate) gain: AdaptiveGainConfig<T, N>,
    link: AxisLinkConfig,
    pub(crate) env: Env<N>,
}

/// The closed loop that makes plausible inputs: an ideal position loop (the
/// robot is where the last command put it) pressing on a spring per axis.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Env<const N: usize> {
    pub(crate) stiffness: f64,
    pub(crate) contact: [f64; N],
    pub(crate) noise: f64,
    pub(crate) force_ref: [f64; N],
    pub(crate) path: [f64; N],
}

pub(crate) fn decode<T: Scalar, const N: usize>(s: &mut Source) -> Setup<T, N> {
    let wild = s.rarely(64);
    let w = wild;

    // The sampling period shared by the law, the guard and the estimator.
    let period = s.field(w, |s| match s.byte() % 5 {
        0 => 0.01,
        1 => 0.008,
        2 => 0.002,
        3 => 0.001,
        _ => s.log_range(1e-4, 0.1),
    });

    let range: [f64; N] = s.array(|s, _| s.field(w, |s| s.log_range(1.0, 1e4)));
    let saturation: [f64; N] = s.array(|s, i| s.field(w, |s| range[i] * s.range(0.1, 1.0)));
    let deadband: [f64; N] =
        s.array(|s, i| s.field(w, |s| if s.chance(128) { 0.0 } else { saturation[i] * s.range(0.0, 0.1) }));
    let bias: [f64; N] = s.array(|s, i| s.field(w, |s| range[i] * s.range(-0.1, 0.1)));
    let stuck_samples = if w && s.rarely(64) {
        s.u32()
    } else if s.chance(128) {
        0
    } else {
        2 + u32::from(s.byte())
    };
    let fsel: [i8; N] = core::array::from_fn(|i| {
        if w && s.rarely(64) {
            s.byte() as i8
        } else if s.chance(96) {
            0
        } else {
            let k = (i + 1) as i8;
            if s.chance(64) { -k } else { k }
        }
    });
    // An invalid FSEL falls back to position control here; `Selection::new`
    // is fuzzed for its refusal in `selection_refuses_or_accepts`.
    let selection = selection_refuses_or_accepts::<N>(fsel);

    let max: [f64; N] = s.array(|s, _| s.field(w, |s| s.magnitude(1e-4, 10.0, 16)));
    let max_rate: [f64; N] = s.array(|s, _| s.field(w, |s| s.log_range(1e-3, 100.0)));
    let limits = OutputLimits { max: vector(max), max_rate: vector(max_rate), period: T::of(period) };

    let guard = GuardConfig {
        max_speed: vector(s.array(|s, _| s.field(w, |s| s.log_range(1e-4, 10.0)))),
        max_deviation: vector(s.array(|s, _| s.field(w, |s| s.log_range(1e-4, 10.0)))),
        max_force: vector(s.array(|s, _| s.field(w, |s| s.log_range(10.0, 1e4)))),
        period: T::of(s.field(w, |_| period)),
    };
    let contact_threshold = vector(s.array(|s, _| s.field(w, |s| s.range(0.0, 5.0))));
    let ctl = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range: vector(range),
            saturation: vector(saturation),
            deadband: vector(deadband),
            bias: vector(bias),
            stuck_samples,
        },
        selection,
        guard,
        contact_threshold,
    };

    let pi = IncrementalPiConfig {
        gain: vector(s.array(|s, _| s.field(w, |s| s.log_range(1e-6, 1.0)))),
        xi: vector(s.array(|s, _| s.field(w, |s| s.unit()))),
        limits,
    };
    let kp = vector(s.array(|s, _| s.field(w, |s| s.magnitude(1e-6, 0.1, 16))));
    let ki = vector(s.array(|s, _| s.field(w, |s| s.magnitude(1e-7, 1e-2, 32))));
    let kv = vector(s.array(|s, _| s.field(w, |s| s.magnitude(1e-4, 1.0, 32))));
    let outer = OuterLawConfig {
        integral_max: vector(s.array(|s, i| s.field(w, |s| max[i] * s.range(0.0, 2.0)))),
        transfer_time_constant: T::of(s.field(w, |s| s.log_range(1e-3, 10.0))),
        ..OuterLawConfig::piv(kp, ki, kv, limits)
    };

    let nominal: [f64; N] = s.array(|s, _| s.log_range(10.0, 1e5));
    let threshold: [f64; N] = s.array(|s, _| s.log_range(1e-6, 0.1));
    let base = StiffnessEstimatorConfig::<f64, N>::nominal(SVector::from(nominal), SVector::from(threshold));
    let forgetting = if s.chance(128) {
        Forgetting::Constant { lambda: T::of(s.field(w, |s| s.range(0.9, 1.0))) }
    } else {
        Forgetting::Variable {
            sigma0: vector(s.array(|s, _| s.field(w, |s| s.log_range(1e-3, 1e6)))),
            lambda_min: T::of(s.field(w, |s| s.range(0.5, 1.0))),
        }
    };
    let estimator = StiffnessEstimatorConfig {
        period: T::of(s.field(w, |_| period)),
        filter_time_constant: T::of(s.field(w, |s| period * s.range(0.6, 20.0))),
        forgetting,
        initial_estimate: vector(s.array(|s, i| s.field(w, |_| base.initial_estimate[i]))),
        estimate_min: vector(s.array(|s, i| s.field(w, |_| base.estimate_min[i]))),
        estimate_max: vector(s.array(|s, i| s.field(w, |_| base.estimate_max[i]))),
        initial_covariance: vector(s.array(|s, i| s.field(w, |_| base.initial_covariance[i]))),
        covariance_min: vector(s.array(|s, i| s.field(w, |_| base.covariance_min[i]))),
        covariance_max: vector(s.array(|s, i| s.field(w, |_| base.covariance_max[i]))),
        excitation_threshold: vector(s.array(|s, i| s.field(w, |_| base.excitation_threshold[i]))),
        min_updates: if w && s.rarely(64) { s.u32() } else { u32::from(s.byte() % 32) },
    };
    let gain_min: [f64; N] = s.array(|s, _| s.field(w, |s| s.log_range(1e-7, 1e-2)));
    let gain_max: [f64; N] = s.array(|s, i| s.field(w, |s| gain_min[i] * s.log_range(1.0, 1e4)));
    let gain = AdaptiveGainConfig {
        k0: vector(s.array(|s, _| s.field(w, |s| s.log_range(1e-3, 100.0)))),
        gain_min: vector(gain_min),
        gain_max: vector(gain_max),
        initial_gain: vector(s.array(|s, i| s.field(w, |s| s.log_range(gain_min[i], gain_max[i])))),
    };

    let main_ns = if w && s.rarely(64) { s.u64() } else { ((period * 1e9).round() as u64).max(100_000) };
    let axis_ns = if w && s.rarely(64) {
        s.u64()
    } else {
        let frac = [0.16, 0.1, 0.5, 1.0 / 3.0, 0.999][usize::from(s.byte() % 5)];
        ((main_ns as f64 * frac) as u64).clamp(1, main_ns.saturating_sub(1).max(1))
    };
    let exchange_delay = if w && s.rarely(64) { usize::from(s.byte()) } else { usize::from(s.byte()) % (CAP + 1) };
    let velocity = match s.byte() % 4 {
        0 => KnotVelocity::Supplied,
        1 => KnotVelocity::Backward1,
        2 => KnotVelocity::Backward2,
        _ => KnotVelocity::Backward3,
    };
    let link = AxisLinkConfig {
        timing: TimingConfig { main_period_ns: main_ns, axis_period_ns: axis_ns, exchange_delay },
        velocity,
    };

    let env = Env {
        stiffness: s.log_range(10.0, 1e5),
        contact: s.array(|s, _| s.range(-0.01, 0.01)),
        noise: s.magnitude(1e-3, 1.0, 64),
        force_ref: s.array(|s, _| s.range(0.0, 50.0)),
        path: s.array(|s, _| s.range(-0.1, 0.1)),
    };
    Setup { wild, ctl, limits, pi, outer, estimator, gain, link, env }
}

/// `Selection::new` on an arbitrary FSEL: a valid one is returned, an
/// invalid one must be an error naming an axis (and is replaced by
/// position-only control).
fn selection_refuses_or_accepts<const N: usize>(fsel: [i8; N]) -> Selection<N, N> {
    let valid = fsel.iter().all(|&k| usize::from(k.unsigned_abs()) <= N)
        && (0..N).all(|i| fsel[i] == 0 || (0..i).all(|j| fsel[j].unsigned_abs() != fsel[i].unsigned_abs()));
    match Selection::new(fsel) {
        Ok(sel) => {
            assert!(valid, "Selection accepted the invalid FSEL {fsel:?}");
            sel
        }
        Err(e) => {
            assert!(!valid, "Selection refused the valid FSEL {fsel:?}: {e}");
            assert!(e.axis.is_some_and(|a| a < N), "FSEL error names no axis: {e}");
            Selection::position_only()
        }
    }
}

/// A construction that either succeeds or is refused: plausible
/// configurations must be accepted, and every refusal formats.
pub(crate) fn built<X>(r: Result<X, ConfigError>, wild: bool) -> Option<X> {
    match r {
        Ok(x) => Some(x),
        Err(e) => {
            let msg = e.to_string();
            assert!(wild, "a valid configuration was refused: {msg}");
            assert!(msg.contains(e.field), "error message without its field: {msg}");
            None
        }
    }
}

fn run_typed<T: Scalar + Debug, const N: usize>(s: &mut Source, kind: Kind) {
    let setup = decode::<T, N>(s);
    let w = setup.wild;
    let Some(link) = built(AxisLink::<T, N, CAP>::new(setup.link), w) else { return };
    match kind {
        Kind::AdaptivePiv => {
            let Some(law) = built(OuterLaw::new(setup.outer), w) else { return };
            let Some(law) = built(Adaptive::new(law, setup.estimator, setup.gain), w) else { return };
            drive(s, &setup, law, link);
        }
        Kind::AdaptivePi => {
            let Some(law) = built(IncrementalPi::new(setup.pi), w) else { return };
            let Some(law) = built(Adaptive::new(law, setup.estimator, setup.gain), w) else { return };
            drive(s, &setup, law, link);
        }
        Kind::Piv => {
            let Some(law) = built(OuterLaw::new(setup.outer), w) else { return };
            drive(s, &setup, law, link);
        }
        Kind::Pi => {
            let Some(law) = built(IncrementalPi::new(setup.pi), w) else { return };
            drive(s, &setup, law, link);
        }
    }
}

/// What the harness needs to see of, and do to, each law.
trait Probe<T: Scalar, const N: usize>: ForceLaw<T, N> {
    fn limits(&self) -> &OutputLimits<T, N>;
    fn adaptation(&self) -> Option<(&StiffnessEstimator<T, N>, &AdaptiveGain<T, N>)> {
        None
    }
    /// Claim 5's check that the law runs at the adaptive gain.
    fn check_gain(&self) {}
    fn arm(&mut self) {}
    fn disarm(&mut self) {}
    fn reset_adaptation(&mut self) {}
    /// A gain change from outside (claim 6); a no-op for adaptive laws,
    /// whose gain the adaptation sets every tick.
    fn retune(&mut self, _s: &mut Source, _wild: bool) {}
}

fn outer_gains<T: Scalar, const N: usize>(s: &mut Source, wild: bool) -> OuterGains<T, N> {
    let mut g = || vector::<T, N>(s.array(|s, _| s.field(wild, |s| s.magnitude(1e-7, 1.0, 64))));
    OuterGains { kp: g(), kd: g(), ki: g(), kv: g(), kff: g() }
}

impl<T: Scalar, const N: usize> Probe<T, N> for OuterLaw<T, N> {
    fn limits(&self) -> &OutputLimits<T, N> {
        OuterLaw::limits(self)
    }

    fn retune(&mut self, s: &mut Source, wild: bool) {
        let gains = outer_gains::<T, N>(s, wild);
        let (old, out) = (*self.gains(), *self.output());
        match self.set_gains(&gains) {
            Ok(()) => {
                assert_eq!(*self.gains(), gains, "set_gains did not take the gains");
                assert_eq!(*self.output(), out, "set_gains moved the output");
            }
            Err(_) => assert_eq!(*self.gains(), old, "a refused set_gains changed the gains"),
        }
    }
}

impl<T: Scalar, const N: usize> Probe<T, N> for IncrementalPi<T, N> {
    fn limits(&self) -> &OutputLimits<T, N> {
        IncrementalPi::limits(self)
    }

    fn retune(&mut self, s: &mut Source, wild: bool) {
        let gain = vector::<T, N>(s.array(|s, _| s.field(wild, |s| s.log_range(1e-7, 1.0))));
        let (old, out) = (*self.gain(), *self.output());
        match self.set_gain(&gain) {
            Ok(()) => assert_eq!(*self.gain(), gain, "set_gain did not take the gain"),
            Err(_) => assert_eq!(*self.gain(), old, "a refused set_gain changed the gain"),
        }
        assert_eq!(*self.output(), out, "set_gain moved the output");
    }
}

impl<T: Scalar, const N: usize> Probe<T, N> for Adaptive<T, OuterLaw<T, N>, N> {
    fn limits(&self) -> &OutputLimits<T, N> {
        self.law().limits()
    }
    fn adaptation(&self) -> Option<(&StiffnessEstimator<T, N>, &AdaptiveGain<T, N>)> {
        Some((self.estimator(), self.gain()))
    }
    fn check_gain(&self) {
        let g = self.law().gains();
        for (name, v) in [("kp", &g.kp), ("kd", &g.kd), ("ki", &g.ki), ("kv", &g.kv), ("kff", &g.kff)] {
            assert!(v.iter().all(|x| x.finite() && *x >= T::zero()), "adapted {name} = {v:?}");
        }
    }
    fn arm(&mut self) {
        Adaptive::arm(self);
    }
    fn disarm(&mut self) {
        Adaptive::disarm(self);
    }
    fn reset_adaptation(&mut self) {
        Adaptive::reset(self);
    }
}

impl<T: Scalar, const N: usize> Probe<T, N> for Adaptive<T, IncrementalPi<T, N>, N> {
    fn limits(&self) -> &OutputLimits<T, N> {
        self.law().limits()
    }
    fn adaptation(&self) -> Option<(&StiffnessEstimator<T, N>, &AdaptiveGain<T, N>)> {
        Some((self.estimator(), self.gain()))
    }
    fn check_gain(&self) {
        assert_eq!(self.law().gain(), self.gain().gain(), "the PI does not run at the adaptive gain");
    }
    fn arm(&mut self) {
        Adaptive::arm(self);
    }
    fn disarm(&mut self) {
        Adaptive::disarm(self);
    }
    fn reset_adaptation(&mut self) {
        Adaptive::reset(self);
    }
}

/// The current interpolation segment as the harness saw it start.
#[derive(Clone, Copy, Debug)]
struct Segment<T: Scalar, const N: usize> {
    start: SetPoint<T, N>,
    end: SetPoint<T, N>,
}

/// The harness: the system under test and what it remembers to check it.
struct Harness<'a, T: Scalar, L, const N: usize> {
    setup: &'a Setup<T, N>,
    ctl: ForceController<T, L, N, N>,
    link: AxisLink<T, N, CAP>,
    /// Relative and absolute rounding units of `T`.
    eps: f64,
    tiny: f64,
    /// The law's output and the command before the current call.
    law_prev: SVector<T, N>,
    cmd_prev: SVector<T, N>,
    /// Per force axis, how far an engaged command lay beyond `limits.max`.
    excess: [f64; N],
    /// The command before `cmd_prev`: where the closed loop's robot was a
    /// tick ago (for its velocity).
    robot: SVector<T, N>,
    t: u64,
    next_axis: u64,
    segment: Segment<T, N>,
    /// The last knots, newest first.
    knots: [SVector<T, N>; 5],
}

fn drive<T: Scalar + Debug, L: Probe<T, N>, const N: usize>(
    s: &mut Source,
    setup: &Setup<T, N>,
    law: L,
    link: AxisLink<T, N, CAP>,
) {
    let Some(ctl) = built(ForceController::new(setup.ctl, law), setup.wild) else { return };
    let z = SVector::zeros();
    let rest = SetPoint::at_rest(z);
    let mut h = Harness {
        setup,
        law_prev: *ctl.law().output(),
        ctl,
        link,
        eps: epsilon_of_size(core::mem::size_of::<T>()),
        tiny: tiny_of_size(core::mem::size_of::<T>()),
        cmd_prev: z,
        excess: [0.0; N],
        robot: z,
        t: 0,
        next_axis: 0,
        segment: Segment { start: rest, end: rest },
        knots: [z; 5],
    };
    for _ in 0..MAX_CALLS {
        if s.is_empty() || !h.call(s) {
            break;
        }
    }
}

impl<T: Scalar + Debug, L: Probe<T, N>, const N: usize> Harness<'_, T, L, N> {
    /// One call; false when time would overflow.
    fn call(&mut self, s: &mut Source) -> bool {
        let op = s.byte();
        match op {
            0..=169 => {
                let input = self.closed_loop_input(s);
                self.step(s, &input)
            }
            170..=184 => {
                let command = self.vector(s, 0.2, 32);
                let input = self.closed_loop_input(s);
                self.engage(&command, &input);
                true
            }
            185..=189 => {
                self.ctl.clear_fault();
                true
            }
            190..=199 => {
                self.ctl.law_mut().arm();
                true
            }
            200..=204 => {
                self.ctl.law_mut().disarm();
                true
            }
            205..=209 => {
                self.ctl.law_mut().reset_adaptation();
                self.check_adaptation();
                true
            }
            210..=219 => {
                let wild = self.setup.wild || s.rarely(32);
                self.ctl.law_mut().retune(s, wild);
                true
            }
            220..=224 => {
                let bias = self.vector(s, 5.0, 32);
                let old = *self.ctl.conditioner_mut().bias();
                if self.ctl.conditioner_mut().set_bias(&bias).is_err() {
                    assert_eq!(*self.ctl.conditioner_mut().bias(), old, "a refused bias replaced the old one");
                }
                true
            }
            225..=229 => {
                self.ctl.conditioner_mut().reset();
                true
            }
            230..=234 => {
                let q = self.vector(s, 0.2, 32);
                self.link.reset(self.t, &q);
                let knot = *self.link.interpolator().last_knot();
                for i in 0..N {
                    assert!(knot.position[i].finite() && knot.velocity[i] == T::zero(), "link reset: {knot:?}");
                    if q[i].finite() {
                        assert_eq!(knot.position[i], q[i], "link reset did not take the position");
                    }
                }
                self.segment = Segment { start: knot, end: knot };
                self.knots = [knot.position; 5];
                true
            }
            235..=244 => self.axis_period(),
            _ => {
                let input = self.wild_input(s);
                self.step(s, &input)
            }
        }
    }

    fn vector(&self, s: &mut Source, scale: f64, wild: u8) -> SVector<T, N> {
        vector(s.array(|s, _| s.signal(scale, wild)))
    }

    /// Inputs of the closed loop, with noise and a wild entry now and then.
    fn closed_loop_input(&self, s: &mut Source) -> ControllerInput<T, N, N> {
        let env = &self.setup.env;
        let sel = &self.setup.ctl.selection;
        let bias = self.setup.ctl.conditioner.bias;
        let period = self.setup.limits.period.to_f64();
        let mut raw = [0.0; N];
        for (ch, r) in raw.iter_mut().enumerate() {
            *r = bias[ch].to_f64() + env.noise * s.range(-1.0, 1.0);
        }
        let mut position = [0.0; N];
        for i in 0..N {
            // The ideal position loop: the robot is where the last command put it.
            let x = self.cmd_prev[i].to_f64();
            position[i] = if sel.is_force(i) { x } else { env.path[i] + env.noise * 1e-4 * s.range(-1.0, 1.0) };
            if let Some((ch, sign)) = sel.channel(i) {
                let f = env.stiffness * (x - env.contact[i]).max(0.0);
                raw[ch] += if sign < 0 { -f } else { f };
            }
        }
        let velocity: [f64; N] =
            core::array::from_fn(|i| (self.cmd_prev[i].to_f64() - self.robot[i].to_f64()) / period);
        let spoil = |a: [f64; N], s: &mut Source| a.map(|x| if s.rarely(4) { s.wild() } else { x });
        ControllerInput {
            raw: vector(spoil(raw, s)),
            gravity: vector(spoil([0.0; N], s)),
            force_ref: vector(spoil(env.force_ref, s)),
            path: vector(spoil(env.path, s)),
            position: vector(spoil(position, s)),
            velocity: vector(spoil(velocity, s)),
        }
    }

    /// Inputs with every entry arbitrary.
    fn wild_input(&self, s: &mut Source) -> ControllerInput<T, N, N> {
        ControllerInput {
            raw: self.vector(s, 300.0, 64),
            gravity: self.vector(s, 10.0, 64),
            force_ref: self.vector(s, 100.0, 64),
            path: self.vector(s, 1.0, 64),
            position: self.vector(s, 1.0, 64),
            velocity: self.vector(s, 10.0, 64),
        }
    }

    fn engage(&mut self, command: &SVector<T, N>, input: &ControllerInput<T, N, N>) {
        self.ctl.engage(command, input);
        let max = self.ctl.law().limits().max;
        let u = *self.ctl.law().output();
        for i in 0..N {
            assert!(u[i].finite() && u[i].abs() <= max[i], "engage: law output {u:?} beyond ±{max:?}");
            // The guard takes over the command's finite entries.
            if command[i].finite() {
                self.cmd_prev[i] = command[i];
            }
            self.excess[i] = (self.cmd_prev[i].to_f64().abs() - max[i].to_f64()).max(0.0);
        }
        self.law_prev = u;
    }

    /// One main tick of the controller, then of the link; false when the
    /// next main tick's time would overflow.
    fn step(&mut self, s: &mut Source, input: &ControllerInput<T, N, N>) -> bool {
        let out = self.ctl.step(input);
        let sel = self.setup.ctl.selection;
        let eps = self.eps;

        // Claim 1 and 3 (faults): finite outputs, sensor faults reported and held.
        for i in 0..N {
            assert!(out.command[i].finite(), "command {:?}", out.command);
            assert!(out.force[i].finite(), "force {:?}", out.force);
        }
        let bad_sample = (0..N).any(|c| !(input.raw[c].finite() && input.gravity[c].finite()));
        if bad_sample {
            assert!(matches!(out.fault, Some(Fault::Sensor(_))), "non-finite sample not reported: {:?}", out.fault);
        }
        if matches!(out.fault, Some(Fault::Sensor(_))) {
            assert_eq!(out.command, self.cmd_prev, "a faulted sample moved the command");
            assert_eq!(*self.ctl.law().output(), self.law_prev, "a faulted sample stepped the law");
        }

        // Claim 2: the law's limits.
        let limits = *self.ctl.law().limits();
        let u = *self.ctl.law().output();
        for i in 0..N {
            let (ui, pi) = (u[i].to_f64(), self.law_prev[i].to_f64());
            let (max, step) = (limits.max[i].to_f64(), (limits.max_rate[i] * limits.period).to_f64());
            assert!(u[i].finite() && ui.abs() <= max, "axis {i}: law output |{ui}| > {max}");
            let tol = 4.0 * eps * (pi.abs() + step) + self.tiny;
            assert!((ui - pi).abs() <= step + tol, "axis {i}: law output {pi} -> {ui}, rate step {step}");
        }

        // Claims 3 and 4: the command and the routed force.
        let g = &self.setup.ctl.guard;
        let cond = &self.setup.ctl.conditioner;
        for i in 0..N {
            let (y, prev) = (out.command[i].to_f64(), self.cmd_prev[i].to_f64());
            if sel.is_force(i) {
                let step = (g.max_speed[i] * g.period).to_f64();
                let tol = 4.0 * eps * (prev.abs() + step) + self.tiny;
                assert!((y - prev).abs() <= step + tol, "axis {i}: command {prev} -> {y}, speed step {step}");
                let max = limits.max[i].to_f64();
                let bound = max + self.excess[i];
                let tol = 4.0 * eps * (bound + prev.abs()) + self.tiny;
                assert!(y.abs() <= bound + tol, "axis {i}: command |{y}| beyond {max} (+ engaged excess)");
                self.excess[i] = self.excess[i].min((y.abs() - max).max(0.0));
            } else {
                assert!(!out.contact[i], "contact reported on position axis {i}");
                if out.fault.is_none() {
                    assert_eq!(out.command[i], input.path[i], "axis {i}: position axis does not follow the path");
                }
            }
            let routed = match sel.channel(i) {
                Some((ch, _)) => (cond.saturation[ch] - cond.deadband[ch]).to_f64(),
                None => 0.0,
            };
            let f = out.force[i].to_f64().abs();
            assert!(f <= routed * (1.0 + 4.0 * eps), "axis {i}: routed force {f} beyond {routed}");
        }
        self.check_adaptation();

        self.law_prev = u;
        self.robot = self.cmd_prev;
        self.cmd_prev = out.command;
        self.main_tick(s, &out.command)
    }

    /// Claim 5.
    fn check_adaptation(&self) {
        let law = self.ctl.law();
        law.check_gain();
        let Some((est, gain)) = law.adaptation() else { return };
        let (c, gc) = (est.config(), gain.config());
        let (lambda_lo, lambda_hi) = match c.forgetting {
            Forgetting::Constant { lambda } => (lambda, lambda),
            Forgetting::Variable { lambda_min, .. } => (lambda_min, T::one()),
        };
        for i in 0..N {
            let (k, p, l, g) = (est.estimate()[i], est.covariance()[i], est.lambda()[i], gain.gain()[i]);
            assert!(k.finite() && k >= c.estimate_min[i] && k <= c.estimate_max[i], "axis {i}: estimate {k:?}");
            assert!(p.finite() && p >= c.covariance_min[i] && p <= c.covariance_max[i], "axis {i}: covariance {p:?}");
            assert!(l >= lambda_lo && l <= lambda_hi, "axis {i}: lambda {l:?}");
            assert!(g.finite() && g >= gc.gain_min[i] && g <= gc.gain_max[i], "axis {i}: gain {g:?}");
        }
    }

    /// The link's main tick at `t` with the command, then the axis ticks of
    /// the period.
    fn main_tick(&mut self, s: &mut Source, command: &SVector<T, N>) -> bool {
        let start = self.link.axis_tick(self.t);
        let velocity =
            if self.setup.link.velocity == KnotVelocity::Supplied { self.vector(s, 1.0, 16) } else { SVector::zeros() };
        self.link.main_tick(self.t, &SetPoint::new(*command, velocity));
        let end = *self.link.interpolator().last_knot();
        self.segment = Segment { start, end };
        let [k0, k1, k2, k3, _] = self.knots;
        self.knots = [end.position, k0, k1, k2, k3];
        self.axis_period()
    }

    /// The axis ticks in `[t, t + T_m)`, checked (claim 7); then `t += T_m`.
    /// False when that would overflow.
    fn axis_period(&mut self) -> bool {
        let timing = self.setup.link.timing;
        let Some(end) = self.t.checked_add(timing.main_period_ns) else { return false };
        let mut n = 0;
        while self.next_axis < end && n < MAX_AXIS_TICKS {
            let sp = self.link.axis_tick(self.next_axis);
            self.check_setpoint(&sp);
            let Some(next) = self.next_axis.checked_add(timing.axis_period_ns) else { return false };
            self.next_axis = next;
            n += 1;
        }
        if self.next_axis < end {
            // Skip the rest of this period's axis ticks.
            let a = timing.axis_period_ns;
            let Some(k) = end.div_ceil(a).checked_mul(a) else { return false };
            self.next_axis = k;
        }
        self.t = end;
        true
    }

    /// Claim 7 for one axis set-point.
    fn check_setpoint(&self, sp: &SetPoint<T, N>) {
        let t_m = self.setup.link.timing.main_period_ns as f64 * 1e-9;
        let order = match self.setup.link.velocity {
            KnotVelocity::Supplied => None,
            KnotVelocity::Backward1 => Some((3, 0.25)),
            KnotVelocity::Backward2 => Some((4, 0.5)),
            KnotVelocity::Backward3 => Some((5, 5.0 / 6.0)),
        };
        let Segment { start, end } = self.segment;
        for i in 0..N {
            let (q, v) = (sp.position[i].to_f64(), sp.velocity[i].to_f64());
            assert!(q.is_finite() && v.is_finite(), "axis {i}: set-point {sp:?}");
            let (q0, q1) = (start.position[i].to_f64(), end.position[i].to_f64());
            let vmax = start.velocity[i].to_f64().abs().max(end.velocity[i].to_f64().abs());
            let e = t_m / 4.0 * vmax;
            let tol = 32.0 * self.eps * (q0.abs() + q1.abs() + t_m * vmax) + 4.0 * self.tiny;
            assert!(
                q >= q0.min(q1) - e - tol && q <= q0.max(q1) + e + tol,
                "axis {i}: set-point {q:e} outside [{q0:e}, {q1:e}] ± {e:e} (segment {:?})",
                self.segment
            );
            if let Some((k, c)) = order {
                let knots = self.knots[..k].iter().map(|p| p[i].to_f64());
                let (lo, hi) = knots.clone().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| (a.min(x), b.max(x)));
                let d = hi - lo;
                let tol = 64.0 * self.eps * (lo.abs().max(hi.abs()) + d) + 4.0 * self.tiny;
                assert!(
                    q >= lo - c * d - tol && q <= hi + c * d + tol,
                    "axis {i}: set-point {q:e} outside the knots [{lo:e}, {hi:e}] ± {c} x {d:e}"
                );
            }
        }
    }
}
