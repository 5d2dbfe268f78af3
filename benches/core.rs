//! The core crate's step paths, in `f32` and `f64`, for one axis and six:
//! every force law, the filters, the stiffness estimator, the interpolator
//! and the main → axis link, and the whole adaptive main tick; with two
//! peers in the same run (the `pid` crate's PI step, a hand-written scalar
//! RLS).
//!
//! ```text
//! cargo bench --bench core                       # everything
//! cargo bench --bench core -- 'tick/'            # the whole main tick only
//! ```
//!
//! Ids read `group/variant/scalar/N<axes>`. Set-up (construction, input
//! tables) is outside the timed closures; every timed iteration is one step
//! on the next entry of a seeded input table (see `common`).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use forcectl::adapt::Forgetting;
use forcectl::filter::{LowPass, LowPassConfig, StateVariableFilter, StateVariableFilterConfig};
use forcectl::timing::{AxisLink, AxisLinkConfig, Interpolator, InterpolatorConfig, KnotVelocity, SetPoint};
use forcectl::{
    Conditioner, ConditionerConfig, Guard, GuardConfig, IncrementalPi, IncrementalPiConfig, OuterGains, OuterInput,
    OuterLaw, OuterLawConfig, OutputLimits, Scalar, Selection, StiffnessEstimator, StiffnessEstimatorConfig,
};
use nalgebra::SVector;

mod common;
use common::tick::{contact_samples, controller, tick_inputs};
use common::{TABLE, ThreadCpuTime, scalar_name, uniform, uniform_f64};

const MASK: usize = TABLE - 1;

/// Main period of Nemec & Zlajpah 1994 (10 ms) and the axis period (1.6 ms), ns.
const MAIN_NS: u64 = 10_000_000;
const AXIS_NS: u64 = 1_600_000;

fn v<T: Scalar, const N: usize>(x: f64) -> SVector<T, N> {
    SVector::repeat(T::of(x))
}

// ---------------------------------------------------------------------------
// Force laws.

fn law_inputs<T: Scalar, const N: usize>() -> Vec<OuterInput<T, N>> {
    let force = uniform::<T, N>(1, 4.0, 6.0);
    let velocity = uniform::<T, N>(2, -0.01, 0.01);
    force.into_iter().zip(velocity).map(|(force, velocity)| OuterInput { force_ref: v(5.0), force, velocity }).collect()
}

fn laws<T: Scalar, const N: usize>(c: &mut Criterion<ThreadCpuTime>) {
    let (t, x) = (scalar_name::<T>(), law_inputs::<T, N>());
    // Pérez-Ubeda et al. 2020 Table 6's gains (K_d scaled so that noise does not saturate the
    // output), the UR3's 8 ms period is not needed: 2 ms, the sensor rate.
    let limits = OutputLimits { max: v(0.05), max_rate: v(5.0), period: T::of(0.002) };
    let (kp, kd, ki, kv, kff) = (v(0.001), v(3e-5), v(1e-4), v(0.03), v(1e-6));
    let configs = [
        ("P", OuterLawConfig::p(kp, limits)),
        ("PD", OuterLawConfig::pd(kp, kd, limits)),
        ("PV", OuterLawConfig::pv(kp, kv, limits)),
        ("PI", OuterLawConfig::pi(kp, ki, limits)),
        ("PID", OuterLawConfig::pid(kp, kd, ki, limits)),
        ("PIV", OuterLawConfig::piv(kp, ki, kv, limits)),
        ("P+FF", OuterLawConfig::p_ff(kp, kff, limits)),
    ];
    for (name, cfg) in configs {
        let mut law = OuterLaw::<T, N>::new(cfg).unwrap();
        let mut k = 0;
        c.bench_function(&format!("law/{name}/{t}/N{N}"), |b| {
            b.iter(|| {
                let out = law.step(black_box(&x[k & MASK]));
                k += 1;
                black_box(out)
            })
        });
    }

    // Nemec & Zlajpah 1994 eq. 9 at the design point, fed force errors.
    let e = uniform::<T, N>(3, -1.0, 1.0);
    let limits = OutputLimits { max: v(1.0), max_rate: v(100.0), period: T::of(0.01) };
    let mut pi = IncrementalPi::<T, N>::new(IncrementalPiConfig { gain: v(0.001), xi: v(0.997), limits }).unwrap();
    let mut k = 0;
    c.bench_function(&format!("law/IncrementalPi/{t}/N{N}"), |b| {
        b.iter(|| {
            let out = pi.step(black_box(&e[k & MASK]));
            k += 1;
            black_box(out)
        })
    });

    // The bumpless gain change the adaptive law makes on every adapted tick:
    // validation of the five gain vectors, the coefficients, the transfer.
    let mut law = OuterLaw::<T, N>::new(OuterLawConfig::piv(kp, ki, kv, limits)).unwrap();
    let g = uniform::<T, N>(4, 0.0005, 0.002);
    let gains: Vec<OuterGains<T, N>> =
        g.iter().map(|kp| OuterGains { kp: *kp, kd: v(0.0), ki: kp * T::of(0.1), kv, kff: v(0.0) }).collect();
    let mut k = 0;
    c.bench_function(&format!("law/PIV.set_gains/{t}/N{N}"), |b| {
        b.iter(|| {
            let r = law.set_gains(black_box(&gains[k & MASK]));
            k += 1;
            black_box(r)
        })
    });
}

// ---------------------------------------------------------------------------
// Filters.

fn filters<T: Scalar, const N: usize>(c: &mut Criterion<ThreadCpuTime>) {
    let (t, u) = (scalar_name::<T>(), uniform::<T, N>(5, -10.0, 10.0));
    let mut lp = LowPass::<T, N>::new(LowPassConfig { pole: T::of(50.0), period: T::of(0.002) }).unwrap();
    let mut k = 0;
    c.bench_function(&format!("filter/LowPass/{t}/N{N}"), |b| {
        b.iter(|| {
            let y = lp.step(black_box(&u[k & MASK]));
            k += 1;
            black_box(y)
        })
    });
    let cfg = StateVariableFilterConfig { time_constant: T::of(0.05), period: T::of(0.01) };
    let mut svf = StateVariableFilter::<T, N>::new(cfg).unwrap();
    let mut k = 0;
    c.bench_function(&format!("filter/StateVariableFilter/{t}/N{N}"), |b| {
        b.iter(|| {
            let y = svf.step(black_box(&u[k & MASK]));
            k += 1;
            black_box(y)
        })
    });
}

// ---------------------------------------------------------------------------
// Stiffness estimator, and its peer.

fn estimator<T: Scalar, const N: usize>(c: &mut Criterion<ThreadCpuTime>) {
    let t = scalar_name::<T>();
    let (x, f) = contact_samples::<T, N>();
    let cfg = StiffnessEstimatorConfig::<T, N>::nominal(v(350.0), v(1e-4));
    let variable = StiffnessEstimatorConfig {
        forgetting: Forgetting::Variable { sigma0: v(3.6e4), lambda_min: T::of(0.9) },
        ..cfg
    };
    for (name, cfg) in [("constant", cfg), ("variable", variable)] {
        let mut est = StiffnessEstimator::new(cfg).unwrap();
        est.arm();
        let contact = [true; N];
        // The timed path is the updating one: all but a few samples (near
        // the turning points of the motion) update every axis.
        let mut probe = est;
        let mut updated = 0;
        for i in 0..2 * TABLE {
            probe.step(&f[i & MASK], &x[i & MASK], &contact);
            updated += probe.updating().iter().filter(|&&u| u).count();
        }
        assert!(updated >= 2 * TABLE * N * 15 / 16, "{name}: {updated} of {} updates", 2 * TABLE * N);
        let mut k = 0;
        c.bench_function(&format!("estimator/{name}/{t}/N{N}"), |b| {
            b.iter(|| {
                let i = k & MASK;
                let out = est.step(black_box(&f[i]), black_box(&x[i]), black_box(&contact));
                k += 1;
                black_box(out)
            })
        });
    }
}

/// The textbook form of what [`StiffnessEstimator::step`] computes on one
/// axis, without its guards: the Tustin state-variable filter `s/(b s + 1)`
/// on force and position, then a scalar RLS with constant forgetting,
/// `ε = y − θ φ`, `θ ← θ + P φ ε / (λ + φ² P)`, `P ← P / (λ + φ² P)`; or,
/// with `variable = Some((Σ0, λ_min))`, Fortescue's forgetting factor
/// `λ = 1 − ε² / (Σ0 (1 + φ² P))` limited to `[λ_min, 1]` (Nemec & Zlajpah 1994 ref. [3]).
#[derive(Clone, Copy)]
struct ScalarRls {
    g: f64,
    p_f: f64,
    f_prev: f64,
    x_prev: f64,
    df: f64,
    dx: f64,
    theta: f64,
    p: f64,
    lambda: f64,
    variable: Option<(f64, f64)>,
}

impl ScalarRls {
    fn new(b: f64, period: f64, theta: f64, p: f64, lambda: f64, variable: Option<(f64, f64)>) -> Self {
        let g = 2.0 / (period + 2.0 * b);
        let p_f = (2.0 * b - period) / (2.0 * b + period);
        Self { g, p_f, f_prev: 0.0, x_prev: 0.0, df: 0.0, dx: 0.0, theta, p, lambda, variable }
    }

    #[inline]
    fn step(&mut self, f: f64, x: f64) -> f64 {
        self.df = self.p_f * self.df + self.g * (f - self.f_prev);
        self.dx = self.p_f * self.dx + self.g * (x - self.x_prev);
        (self.f_prev, self.x_prev) = (f, x);
        let (y, phi) = (self.df, self.dx);
        let eps = y - self.theta * phi;
        if let Some((sigma0, lambda_min)) = self.variable {
            self.lambda = (1.0 - eps * eps / (sigma0 * (1.0 + phi * phi * self.p))).clamp(lambda_min, 1.0);
        }
        let denom = self.lambda + phi * phi * self.p;
        self.theta += self.p * phi * eps / denom;
        self.p /= denom;
        self.theta
    }
}

fn estimator_peer(c: &mut Criterion<ThreadCpuTime>) {
    let (x, f) = contact_samples::<f64, 1>();
    // The forgetting of `estimator/constant` and `estimator/variable`.
    for (name, variable) in [("peer-scalar-rls", None), ("peer-scalar-rls-variable", Some((3.6e4, 0.9)))] {
        let mut rls = ScalarRls::new(0.05, 0.01, 350.0, 1e11, 0.995, variable);
        let mut k = 0;
        c.bench_function(&format!("estimator/{name}/f64/N1"), |b| {
            b.iter(|| {
                let i = k & MASK;
                let out = rls.step(black_box(f[i][0]), black_box(x[i][0]));
                k += 1;
                black_box(out)
            })
        });
    }
}

// ---------------------------------------------------------------------------
// Single-axis PI against the `pid` crate.

fn pi_peer(c: &mut Criterion<ThreadCpuTime>) {
    // The same PI on both sides: K_p = 0.001, K_i = 1e-4 per second at
    // 2 ms (the `pid` crate takes the integral gain per sample), output and
    // integral limited to ±0.05, force reference 5 N.
    let measured = uniform_f64(8, 4.0, 6.0);
    let (kp, ki, period, max) = (0.001, 1e-4, 0.002, 0.05);
    let mut peer = pid::Pid::<f64>::new(5.0, max);
    peer.p(kp, max).i(ki * period, max);
    let mut k = 0;
    c.bench_function("pi/peer-pid-crate/f64/N1", |b| {
        b.iter(|| {
            let out = peer.next_control_output(black_box(measured[k & MASK]));
            k += 1;
            black_box(out.output)
        })
    });
    let limits = OutputLimits { max: v(max), max_rate: v(1e6), period };
    let mut law = OuterLaw::<f64, 1>::new(OuterLawConfig::pi(v(kp), v(ki), limits)).unwrap();
    let input: Vec<OuterInput<f64, 1>> =
        measured.iter().map(|&m| OuterInput { force_ref: v(5.0), force: v(m), velocity: v(0.0) }).collect();
    let mut k = 0;
    c.bench_function("pi/OuterLaw-PI/f64/N1", |b| {
        b.iter(|| {
            let out = law.step(black_box(&input[k & MASK]));
            k += 1;
            black_box(out[0])
        })
    });
    let mut pi = IncrementalPi::<f64, 1>::new(IncrementalPiConfig { gain: v(kp), xi: v(0.9998), limits }).unwrap();
    let mut k = 0;
    c.bench_function("pi/IncrementalPi/f64/N1", |b| {
        b.iter(|| {
            let e = v::<f64, 1>(5.0) - input[k & MASK].force;
            let out = pi.step(black_box(&e));
            k += 1;
            black_box(out[0])
        })
    });
}

// ---------------------------------------------------------------------------
// Timing: the interpolator and the main → axis link.

fn timing<T: Scalar, const N: usize>(c: &mut Criterion<ThreadCpuTime>) {
    let t = scalar_name::<T>();
    let knots = uniform::<T, N>(9, -0.5, 0.5);
    let cfg = InterpolatorConfig { period_ns: MAIN_NS, velocity: KnotVelocity::Backward1 };
    let mut ip = Interpolator::<T, N>::new(cfg).unwrap();
    for (k, q) in knots.iter().take(4).enumerate() {
        ip.push(k as u64 * MAIN_NS, &SetPoint::at_rest(*q));
    }
    // Times inside the last segment (the cubic, not the held ends).
    let start = 3 * MAIN_NS;
    let times: Vec<u64> = uniform_f64(10, 0.001, 0.999).iter().map(|u| start + (u * MAIN_NS as f64) as u64).collect();
    let mut k = 0;
    c.bench_function(&format!("timing/Interpolator.evaluate/{t}/N{N}"), |b| {
        b.iter(|| {
            let s = ip.evaluate(black_box(times[k & MASK]));
            k += 1;
            black_box(s)
        })
    });

    let mut link = AxisLink::<T, N, 4>::new(AxisLinkConfig::default()).unwrap();
    let mut main = 0u64;
    c.bench_function(&format!("timing/AxisLink.main_tick/{t}/N{N}"), |b| {
        b.iter(|| {
            link.main_tick(main * MAIN_NS, black_box(&SetPoint::at_rest(knots[main as usize & MASK])));
            main += 1;
        })
    });
    let mut k = 0;
    let at = main.saturating_sub(1) * MAIN_NS;
    c.bench_function(&format!("timing/AxisLink.axis_tick/{t}/N{N}"), |b| {
        b.iter(|| {
            let s = link.axis_tick(black_box(at + (times[k & MASK] - start)));
            k += 1;
            black_box(s)
        })
    });
    // One main period of the link: a hand-over and the 6 or 7 axis ticks
    // (6.25 on average) that fall in it.
    let mut link = AxisLink::<T, N, 4>::new(AxisLinkConfig::default()).unwrap();
    let (mut main, mut axis) = (0u64, 0u64);
    c.bench_function(&format!("timing/AxisLink.main_period/{t}/N{N}"), |b| {
        b.iter(|| {
            let t0 = main * MAIN_NS;
            link.main_tick(t0, black_box(&SetPoint::at_rest(knots[main as usize & MASK])));
            let mut acc = T::zero();
            while axis * AXIS_NS < t0 + MAIN_NS {
                acc += link.axis_tick(axis * AXIS_NS).position[N - 1];
                axis += 1;
            }
            main += 1;
            black_box(acc)
        })
    });
}

// ---------------------------------------------------------------------------
// The whole adaptive main tick.

fn whole_tick<T: Scalar, const N: usize>(c: &mut Criterion<ThreadCpuTime>, fsel: [i8; N], variant: &str) {
    let t = scalar_name::<T>();
    let input = tick_inputs::<T, N>();

    // The timed path: every force axis in contact, excited, adapting.
    let mut probe = controller::<T, N>(fsel);
    let adapted = fsel.iter().filter(|&&s| s != 0).count();
    let mut updated = 0;
    for k in 0..2 * TABLE {
        let out = probe.step(&input[k & MASK]);
        assert!(out.fault.is_none() && out.contact.iter().filter(|&&c| c).count() == adapted);
        updated += probe.law().estimator().updating().iter().filter(|&&u| u).count();
    }
    assert!(updated >= 2 * TABLE * adapted * 15 / 16, "{updated} of {} updates", 2 * TABLE * adapted);

    // Controller, delay line and interpolation: one main period.
    let mut ctl = controller::<T, N>(fsel);
    let mut link = AxisLink::<T, N, 4>::new(AxisLinkConfig::default()).unwrap();
    let (mut main, mut axis) = (0u64, 0u64);
    c.bench_function(&format!("tick/{variant}/{t}/N{N}"), |b| {
        b.iter(|| {
            let t0 = main * MAIN_NS;
            let out = ctl.step(black_box(&input[main as usize & MASK]));
            link.main_tick(t0, &SetPoint::at_rest(out.command));
            let mut acc = T::zero();
            while axis * AXIS_NS < t0 + MAIN_NS {
                acc += link.axis_tick(axis * AXIS_NS).position[N - 1];
                axis += 1;
            }
            main += 1;
            black_box(acc)
        })
    });

    // The main CPU's share of it: controller and hand-over (delay line and
    // the start of the axis segment), without the axis CPU's evaluations.
    let mut ctl = controller::<T, N>(fsel);
    let mut link = AxisLink::<T, N, 4>::new(AxisLinkConfig::default()).unwrap();
    let mut main = 0u64;
    c.bench_function(&format!("tick/{variant}.main-cpu/{t}/N{N}"), |b| {
        b.iter(|| {
            let out = ctl.step(black_box(&input[main as usize & MASK]));
            link.main_tick(main * MAIN_NS, &SetPoint::at_rest(out.command));
            main += 1;
            black_box(link.interpolator().last_knot().position[N - 1])
        })
    });

    // The controller alone.
    let mut ctl = controller::<T, N>(fsel);
    let mut k = 0;
    c.bench_function(&format!("tick/{variant}.controller/{t}/N{N}"), |b| {
        b.iter(|| {
            let out = ctl.step(black_box(&input[k & MASK]));
            k += 1;
            black_box(out)
        })
    });
}

/// The parts of the 6-axis tick timed alone (f64), for the breakdown in
/// BENCHMARKS.md: conditioning, guard, the adaptive law.
fn tick_parts(c: &mut Criterion<ThreadCpuTime>) {
    const N: usize = 6;
    let input = tick_inputs::<f64, N>();
    let cfg =
        ConditionerConfig { range: v(200.0), saturation: v(150.0), deadband: v(0.05), bias: v(0.1), stuck_samples: 50 };
    let mut cond = Conditioner::<f64, N>::new(cfg).unwrap();
    let zero = SVector::zeros();
    let mut k = 0;
    c.bench_function("part/Conditioner/f64/N6", |b| {
        b.iter(|| {
            let out = cond.step(black_box(&input[k & MASK].raw), &zero);
            k += 1;
            black_box(out)
        })
    });
    let sel = Selection::<N, N>::new([1, 2, 3, 4, 5, 6]).unwrap();
    let gcfg = GuardConfig { max_speed: v(0.1), max_deviation: v(1.0), max_force: v(180.0), period: 0.01 };
    let mut guard = Guard::<f64, N>::new(gcfg).unwrap();
    let mut k = 0;
    c.bench_function("part/Guard/f64/N6", |b| {
        b.iter(|| {
            let x = &input[k & MASK];
            let out = guard.step(&sel, black_box(&(x.position * 1e-3)), &x.path, &x.position, &x.raw);
            k += 1;
            black_box(out)
        })
    });
    let ctl = controller::<f64, N>([1, 2, 3, 4, 5, 6]);
    let mut law = *ctl.law();
    let law_input: Vec<forcectl::LawInput<f64, N>> = input
        .iter()
        .map(|x| forcectl::LawInput {
            force_ref: x.force_ref,
            force: x.raw - v(0.15),
            velocity: x.velocity,
            position: x.position,
            contact: [true; N],
        })
        .collect();
    let mut k = 0;
    c.bench_function("part/Adaptive<PIV>/f64/N6", |b| {
        b.iter(|| {
            let out = forcectl::ForceLaw::step(&mut law, black_box(&law_input[k & MASK]));
            k += 1;
            black_box(out)
        })
    });
}

fn all_f32_f64<const N: usize>(c: &mut Criterion<ThreadCpuTime>) {
    laws::<f32, N>(c);
    laws::<f64, N>(c);
    filters::<f32, N>(c);
    filters::<f64, N>(c);
    estimator::<f32, N>(c);
    estimator::<f64, N>(c);
    timing::<f32, N>(c);
    timing::<f64, N>(c);
}

fn one_axis(c: &mut Criterion<ThreadCpuTime>) {
    all_f32_f64::<1>(c);
    whole_tick::<f32, 1>(c, [1], "adaptive-PIV");
    whole_tick::<f64, 1>(c, [1], "adaptive-PIV");
}

fn six_axes(c: &mut Criterion<ThreadCpuTime>) {
    all_f32_f64::<6>(c);
    // All six axes force controlled (the worst case: six estimators and six
    // gains updated every tick), and the selection of tests/no_alloc.rs
    // (three force axes, three position axes).
    whole_tick::<f32, 6>(c, [1, 2, 3, 4, 5, 6], "adaptive-PIV");
    whole_tick::<f64, 6>(c, [1, 2, 3, 4, 5, 6], "adaptive-PIV");
    whole_tick::<f64, 6>(c, [0, 0, 3, 0, 5, 6], "adaptive-PIV-3force");
    tick_parts(c);
}

fn peers(c: &mut Criterion<ThreadCpuTime>) {
    pi_peer(c);
    estimator_peer(c);
}

criterion_group! {
    name = benches;
    config = common::micro();
    targets = peers, one_axis, six_axes
}
criterion_main!(benches);
