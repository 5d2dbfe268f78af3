//! Every force law against a sequence computed independently of the code
//! under test: 30 steps of a contact ramp (reference 10 N, then 2 N) that
//! drive each law into its magnitude and rate limits and, for the integrating
//! laws, through conditional integration (increments that would deepen the
//! saturation dropped or taken only up to the delivered output: PI steps 0-8
//! and 15-16, PID steps 0-10 and 15, PIV steps 0-8 and 15) and the integral
//! bound (PI steps 10-13, PID step 13, PIV steps 10-13). The incremental PI
//! sits on its magnitude limit for steps 7-13, leaves it on the first step
//! the error reverses (its anti-windup), and is rate-limited at steps 26-27.
//!
//! The expected values were printed by this Python script (plain Python 3),
//! written from the equations and the discretisation stated in the doc
//! comments of `OuterLaw` and `IncrementalPi`, not from the Rust code:
//!
//! ```text
//! # Reference sequences for the force laws, written from the equations of
//! # Pérez-Ubeda et al. 2020 Table 1 / Nemec & Zlajpah 1994 eq. 9 and the discretisation stated in the docs.
//! T = 0.01
//! MAX, RATE = 0.5, 20.0            # |u| <= 0.5, |du| <= 20 * 0.01 = 0.2 per step
//! fd = [10.0] * 15 + [2.0] * 15
//! f = [0.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 9.6, 10.3,
//!      9.5, 8.0, 6.0, 4.5, 3.2, 2.6, 2.2, 1.9, 1.8, 1.9, 2.05, 2.1, 2.0, 2.0, 2.0]
//! v = [0.0, 0.05, 0.1, 0.2, 0.25, 0.3, 0.3, 0.25, 0.2, 0.2, 0.15, 0.1, 0.1, 0.05, 0.02,
//!      -0.1, -0.3, -0.4, -0.35, -0.3, -0.2, -0.1, -0.05, 0.0, 0.02, 0.03, 0.01, 0.0, 0.0, 0.0]
//!
//! def limit(r, last, mx, step):
//!     u = min(max(r, -mx), mx)
//!     u = min(max(u, last - step), last + step)
//!     return u, (1 if r > u else (-1 if r < u else 0))
//!
//! def outer(kp=0.0, kd=0.0, ki=0.0, kv=0.0, kff=0.0, imax=MAX):
//!     u_last, integ, e_prev, out = 0.0, 0.0, None, []
//!     for k in range(len(fd)):
//!         e = fd[k] - f[k]
//!         de = 0.0 if e_prev is None else e - e_prev
//!         base = kp * e + kd * de / T - kv * v[k] + kff * fd[k]
//!         cand = min(max(integ + ki * T * e, -imax), imax)
//!         u, s = limit(base + cand, u_last, MAX, RATE * T)
//!         if s > 0 and cand > integ:      # conditional integration: only up to
//!             integ = max(integ, u - base)  # what the limited output delivers
//!         elif s < 0 and cand < integ:
//!             integ = min(integ, u - base)
//!         else:
//!             integ = cand
//!         out.append(u); u_last = u; e_prev = e
//!     return out
//!
//! def incremental(kf, xi, err, mx, step):
//!     q, e_prev, out = 0.0, 0.0, []
//!     for e in err:
//!         q, _ = limit(q + kf * (e - xi * e_prev), q, mx, step)
//!         out.append(q); e_prev = e
//!     return out
//!
//! def show(name, xs):
//!     print("const %s: [f64; %d] = [" % (name, len(xs)))
//!     print("    " + ", ".join(repr(x) for x in xs) + ",")
//!     print("];")
//!
//! show("P", outer(kp=0.07))
//! show("PD", outer(kp=0.07, kd=0.0004))
//! show("PV", outer(kp=0.07, kv=0.6))
//! show("PI", outer(kp=0.06, ki=1.5, imax=0.3))
//! show("PID", outer(kp=0.03, kd=0.0004, ki=1.5))
//! show("PIV", outer(kp=0.06, ki=1.5, kv=0.6, imax=0.4))
//! show("P_FF", outer(kp=0.07, kff=0.016))
//! ERR = [4.0] * 14 + [-3.0] * 8 + [0.5, 0.0, -0.5, 1.0, 12.0, -1.0, 0.25, 0.0]
//! show("INC_PI", incremental(0.02, 0.6, ERR, 0.3, 15.0 * T))
//! ```

use forcectl::{IncrementalPi, IncrementalPiConfig, OuterGains, OuterInput, OuterLaw, OuterLawConfig, OutputLimits};
use nalgebra::{SVector, Vector1, Vector2};

const T: f64 = 0.01;
const FD: [f64; 30] = [
    10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, 10.0, //
    2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0, 2.0,
];
const F: [f64; 30] = [
    0.0, 0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0, 8.0, 9.0, 9.6, 10.3, //
    9.5, 8.0, 6.0, 4.5, 3.2, 2.6, 2.2, 1.9, 1.8, 1.9, 2.05, 2.1, 2.0, 2.0, 2.0,
];
const V: [f64; 30] = [
    0.0, 0.05, 0.1, 0.2, 0.25, 0.3, 0.3, 0.25, 0.2, 0.2, 0.15, 0.1, 0.1, 0.05, 0.02, //
    -0.1, -0.3, -0.4, -0.35, -0.3, -0.2, -0.1, -0.05, 0.0, 0.02, 0.03, 0.01, 0.0, 0.0, 0.0,
];
const ERR: [f64; 30] = [
    4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, 4.0, //
    -3.0, -3.0, -3.0, -3.0, -3.0, -3.0, -3.0, -3.0, 0.5, 0.0, -0.5, 1.0, 12.0, -1.0, 0.25, 0.0,
];

const P: [f64; 30] = [
    0.2,
    0.4,
    0.5,
    0.5,
    0.5,
    0.5,
    0.49000000000000005,
    0.42000000000000004,
    0.35000000000000003,
    0.28,
    0.21000000000000002,
    0.14,
    0.07,
    0.02800000000000003,
    -0.021000000000000053,
    -0.22100000000000006,
    -0.42000000000000004,
    -0.28,
    -0.17500000000000002,
    -0.08400000000000002,
    -0.04200000000000001,
    -0.014000000000000014,
    0.007000000000000007,
    0.013999999999999999,
    0.007000000000000007,
    -0.003499999999999988,
    -0.007000000000000007,
    0.0,
    0.0,
    0.0,
];
const PD: [f64; 30] = [
    0.2,
    0.4,
    0.5,
    0.5,
    0.5,
    0.5,
    0.45000000000000007,
    0.38000000000000006,
    0.31000000000000005,
    0.24000000000000002,
    0.17,
    0.1,
    0.030000000000000006,
    0.004000000000000042,
    -0.0490000000000001,
    -0.2490000000000001,
    -0.36000000000000004,
    -0.2,
    -0.11500000000000002,
    -0.03200000000000002,
    -0.018000000000000006,
    0.0019999999999999827,
    0.019000000000000017,
    0.017999999999999995,
    0.003000000000000012,
    -0.009499999999999984,
    -0.009000000000000018,
    0.0040000000000000036,
    0.0,
    0.0,
];
const PV: [f64; 30] = [
    0.2,
    0.4,
    0.5,
    0.5,
    0.44500000000000006,
    0.38000000000000006,
    0.31000000000000005,
    0.27,
    0.23000000000000004,
    0.16000000000000003,
    0.12000000000000002,
    0.08000000000000002,
    0.010000000000000009,
    -0.0019999999999999706,
    -0.03300000000000006,
    -0.23300000000000007,
    -0.24000000000000005,
    -0.040000000000000036,
    0.034999999999999976,
    0.09599999999999997,
    0.07799999999999999,
    0.045999999999999985,
    0.037000000000000005,
    0.013999999999999999,
    -0.004999999999999993,
    -0.021499999999999988,
    -0.013000000000000008,
    0.0,
    0.0,
    0.0,
];
const PI: [f64; 30] = [
    0.2,
    0.4,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.48,
    0.42,
    0.36,
    0.324,
    0.27749999999999997,
    0.07749999999999996,
    -0.12250000000000005,
    -0.06250000000000006,
    -0.010000000000000064,
    0.04999999999999992,
    0.07699999999999993,
    0.09799999999999992,
    0.11749999999999994,
    0.12649999999999995,
    0.12199999999999994,
    0.11224999999999995,
    0.10774999999999993,
    0.11374999999999993,
    0.11374999999999993,
    0.11374999999999993,
];
const PID: [f64; 30] = [
    0.2,
    0.4,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.485,
    0.48800000000000004,
    0.4584999999999999,
    0.2584999999999999,
    0.2855,
    0.3055,
    0.293,
    0.306,
    0.287,
    0.288,
    0.2945,
    0.2925,
    0.283,
    0.27575,
    0.27675,
    0.28575,
    0.28175,
    0.28175,
];
const PIV: [f64; 30] = [
    0.2,
    0.4,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.49,
    0.46,
    0.4,
    0.394,
    0.3655,
    0.16549999999999998,
    0.1255,
    0.2455,
    0.268,
    0.298,
    0.265,
    0.22599999999999998,
    0.2155,
    0.1945,
    0.178,
    0.16225,
    0.16974999999999998,
    0.18175,
    0.18175,
    0.18175,
];
const P_FF: [f64; 30] = [
    0.2,
    0.4,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.5,
    0.44000000000000006,
    0.37,
    0.30000000000000004,
    0.23,
    0.18800000000000003,
    0.13899999999999996,
    -0.061000000000000054,
    -0.26100000000000007,
    -0.24800000000000003,
    -0.14300000000000002,
    -0.05200000000000002,
    -0.010000000000000009,
    0.017999999999999988,
    0.03900000000000001,
    0.046,
    0.03900000000000001,
    0.02850000000000001,
    0.024999999999999994,
    0.032,
    0.032,
    0.032,
];
const INC_PI: [f64; 30] = [
    0.08,
    0.112,
    0.14400000000000002,
    0.17600000000000002,
    0.20800000000000002,
    0.24000000000000002,
    0.272,
    0.3,
    0.3,
    0.3,
    0.3,
    0.3,
    0.3,
    0.3,
    0.19199999999999998,
    0.16799999999999998,
    0.144,
    0.11999999999999998,
    0.09599999999999997,
    0.07199999999999997,
    0.04799999999999996,
    0.023999999999999955,
    0.06999999999999995,
    0.06399999999999995,
    0.053999999999999944,
    0.07999999999999995,
    0.22999999999999993,
    0.07999999999999993,
    0.09699999999999993,
    0.09399999999999993,
];

/// Tolerance: the script and the law evaluate the same operations in a
/// possibly different order; 1e-12 is far above the rounding of values < 1.
const TOL: f64 = 1e-12;

fn limits<const N: usize>() -> OutputLimits<f64, N> {
    OutputLimits { max: SVector::repeat(0.5), max_rate: SVector::repeat(20.0), period: T }
}

fn input(k: usize) -> OuterInput<f64, 1> {
    OuterInput { force_ref: Vector1::new(FD[k]), force: Vector1::new(F[k]), velocity: Vector1::new(V[k]) }
}

fn v1(x: f64) -> Vector1<f64> {
    Vector1::new(x)
}

fn check(name: &str, cfg: OuterLawConfig<f64, 1>, expected: &[f64; 30]) {
    let mut law = OuterLaw::new(cfg).unwrap();
    for (k, want) in expected.iter().enumerate() {
        let got = law.step(&input(k))[0];
        assert!((got - want).abs() < TOL, "{name} step {k}: got {got}, expected {want}");
    }
}

#[test]
fn p_matches_reference_sequence() {
    check("P", OuterLawConfig::p(v1(0.07), limits()), &P);
}

#[test]
fn pd_matches_reference_sequence() {
    check("PD", OuterLawConfig::pd(v1(0.07), v1(0.0004), limits()), &PD);
}

#[test]
fn pv_matches_reference_sequence() {
    check("PV", OuterLawConfig::pv(v1(0.07), v1(0.6), limits()), &PV);
}

#[test]
fn pi_matches_reference_sequence_through_anti_windup() {
    let cfg = OuterLawConfig { integral_max: v1(0.3), ..OuterLawConfig::pi(v1(0.06), v1(1.5), limits()) };
    check("PI", cfg, &PI);
}

#[test]
fn pid_matches_reference_sequence_through_anti_windup() {
    check("PID", OuterLawConfig::pid(v1(0.03), v1(0.0004), v1(1.5), limits()), &PID);
}

#[test]
fn piv_matches_reference_sequence_through_anti_windup() {
    let cfg = OuterLawConfig { integral_max: v1(0.4), ..OuterLawConfig::piv(v1(0.06), v1(1.5), v1(0.6), limits()) };
    check("PIV", cfg, &PIV);
}

#[test]
fn p_ff_matches_reference_sequence() {
    check("P+FF", OuterLawConfig::p_ff(v1(0.07), v1(0.016), limits()), &P_FF);
}

#[test]
fn incremental_pi_matches_reference_sequence_through_saturation() {
    let limits = OutputLimits { max: v1(0.3), max_rate: v1(15.0), period: T };
    let mut pi = IncrementalPi::<f64, 1>::new(IncrementalPiConfig { gain: v1(0.02), xi: v1(0.6), limits }).unwrap();
    for (k, want) in INC_PI.iter().enumerate() {
        let got = pi.step(&v1(ERR[k]))[0];
        assert!((got - want).abs() < TOL, "incremental PI step {k}: got {got}, expected {want}");
    }
}

/// Per-axis gains: one two-axis law whose axis 0 is the PI above and axis 1
/// the PV above reproduces both sequences, so the axes do not interact.
#[test]
fn per_axis_gains_run_two_laws_side_by_side() {
    let gains = OuterGains {
        kp: Vector2::new(0.06, 0.07),
        kd: Vector2::zeros(),
        ki: Vector2::new(1.5, 0.0),
        kv: Vector2::new(0.0, 0.6),
        kff: Vector2::zeros(),
    };
    let cfg = OuterLawConfig { integral_max: Vector2::new(0.3, 0.5), ..OuterLawConfig::with_gains(gains, limits()) };
    let mut law = OuterLaw::<f64, 2>::new(cfg).unwrap();
    for k in 0..30 {
        let x = OuterInput {
            force_ref: Vector2::repeat(FD[k]),
            force: Vector2::repeat(F[k]),
            velocity: Vector2::new(0.0, V[k]),
        };
        let u = law.step(&x);
        assert!((u[0] - PI[k]).abs() < TOL, "axis 0 step {k}: {} vs {}", u[0], PI[k]);
        assert!((u[1] - PV[k]).abs() < TOL, "axis 1 step {k}: {} vs {}", u[1], PV[k]);
    }
}
