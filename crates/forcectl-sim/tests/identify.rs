//! Identification of the force loop from simulated experiments with known
//! plants (Nemec & Zlajpah 1994: the printed G(z) at 350 N/rad, the joint
//! under the split timing), with the force sensor's noise, 10 s of PRBS.

use forcectl_sim::design::{C64, DiscreteTf, ForceLoop, GainSearch, roots};
use forcectl_sim::env::geometry::Material;
use forcectl_sim::identify::{ArxSearch, Identification, identify};
use forcectl_sim::plant::TfPlant;
use forcectl_sim::scenario::excite::{
    ArmExcitation, Excitation, ExcitationRun, impulse_response as arm_impulse_response, run_arm_excitation,
    run_excitation,
};
use forcectl_sim::scenario::ur3::Ur3;
use forcectl_sim::scenario::{StepHook, StepPlant, StepScenario, run_step, run_step_with};

const XI: f64 = 0.997;

/// Command and measured force inside the excitation window.
fn window(run: &ExcitationRun) -> (Vec<f64>, Vec<f64>) {
    let tr = &run.result.trace;
    let t = tr.column("time_s").unwrap();
    let u = tr.column("command_rad").unwrap();
    let f = tr.column("force_n").unwrap();
    let (a, b) = (run.window_ns.0 as f64 * 1e-9 - 1e-9, run.window_ns.1 as f64 * 1e-9 - 1e-9);
    let keep: Vec<usize> = (0..t.len()).filter(|&k| t[k] >= a && t[k] < b).collect();
    (keep.iter().map(|&k| u[k]).collect(), keep.iter().map(|&k| f[k]).collect())
}

fn run(ex: &Excitation) -> Identification {
    let r = run_excitation(ex).unwrap();
    let (u, y) = window(&r);
    identify(&u, &y, ex.period_ns(), &ArxSearch::default()).unwrap()
}

/// Adds a constant preload command and, at tick `at`, a pulse.
struct Pulse {
    preload: f64,
    pulse: f64,
    at_ns: u64,
}

impl StepHook for Pulse {
    fn command(&mut self, time_ns: u64, _q_d: f64) -> f64 {
        self.preload + if time_ns == self.at_ns { self.pulse } else { 0.0 }
    }
}

/// The sampled impulse response from command to force of a scenario's
/// plant, measured in the simulator itself (not from a model): the force
/// with a preload and a pulse at tick `at`, minus the force with the preload
/// alone, per unit pulse, for `taps` ticks from the pulse. The law's output
/// is replaced by the preload, so the loop is open.
fn impulse_response(sc: &StepScenario, period_ns: u64, at: u64, taps: usize) -> Vec<f64> {
    let force = |pulse: f64| {
        let mut hook = Pulse { preload: 0.1, pulse, at_ns: at * period_ns };
        let r = run_step_with(sc, &mut hook).unwrap();
        r.trace.column("force_n").unwrap().to_vec()
    };
    let (base, hit) = (force(0.0), force(1e-3));
    (0..taps).map(|j| (hit[at as usize + j] - base[at as usize + j]) / 1e-3).collect()
}

/// The smallest lag whose impulse-response coefficient exceeds 1e-3 of the
/// largest: the delay in samples.
fn delay_of(h: &[f64]) -> usize {
    let max = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    h.iter().position(|v| v.abs() > 1e-3 * max).unwrap()
}

/// The critical gain of the loop around an FIR plant, with a sweep suited
/// to its gains.
fn critical(num: Vec<f64>, period_ns: u64, lo: f64, hi: f64) -> f64 {
    let g = DiscreteTf { num, den: vec![1.0], period_ns };
    let s = GainSearch { lo, hi, points: 200, rel_tol: 1e-6 };
    ForceLoop::new(g, 1.0, XI).unwrap().critical_gain(&s).unwrap()
}

fn nearest(z: C64, set: &[C64]) -> f64 {
    set.iter().map(|p| (p - z).norm()).fold(f64::INFINITY, f64::min)
}

/// The printed G(z) at 350 N/rad, three noise seeds: the delay is the
/// printed one sample, the critical gain within 5 % of the true loop's
/// 0.2244 rad/N (found: 0.2239, 0.2249, 0.2247), the true poles 0.951 and
/// 0.496 each within 0.01 of an identified pole (found 0.944-0.951 and
/// 0.498-0.502), and every other identified pole of modulus > 0.1 within
/// 0.05 of an identified zero (a cancelled pair that does not shape the
/// response). The true poles 0.0099 and −0.0086 are below what 10 s of data
/// resolve.
#[test]
fn printed_g_at_350_n_per_rad() {
    let truth = ForceLoop::new(TfPlant::riko106().tf(), 350.0, XI).unwrap();
    let k_true = truth.critical_gain(&GainSearch::default()).unwrap();
    let true_poles = TfPlant::riko106().tf().poles().unwrap();
    for seed in [1, 2, 3] {
        let id = run(&Excitation::printed(seed));
        let m = &id.model;
        assert_eq!(m.delay, 1, "seed {seed}");
        let k = m.force_loop(XI).unwrap().critical_gain(&GainSearch::default()).unwrap();
        assert!((k / k_true - 1.0).abs() < 0.05, "seed {seed}: {k} vs {k_true}");
        let poles = m.poles().unwrap();
        let zeros = roots(&m.b).unwrap();
        for z in true_poles.iter().filter(|z| z.norm() > 0.1) {
            assert!(nearest(*z, &poles) < 0.01, "seed {seed}: true pole {z}, identified {poles:?}");
        }
        for z in poles.iter().filter(|z| z.norm() > 0.1) {
            let cancelled = nearest(*z, &zeros) < 0.05;
            assert!(nearest(*z, &true_poles) < 0.02 || cancelled, "seed {seed}: pole {z}, zeros {zeros:?}");
        }
        assert!(m.validation_fit > 90.0, "seed {seed}: fit {}", m.validation_fit);
    }
}

/// The joint under the split timing (tracking feed-forward, 20 ms loop
/// delay): the truth is the simulator's own impulse response from command
/// to force (measured with the loop open), whose delay is 2 samples (the
/// axis CPU's interpolation starts moving within the 20 ms) and whose loop
/// is critical at 6.43e-3 rad/N — 19 % above the design model
/// `joint_loop_tf` (ZOH, pure 20 ms delay: 3 samples, 5.39e-3 rad/N). The
/// identified delay is exact, the critical gain within 5 % of the measured
/// one, and a pole within 0.02 of the anti-alias filter's e^{−0.5} = 0.607.
#[test]
fn joint_under_split_timing() {
    let ex = Excitation::joint(1);
    let mut open = ex.scenario.clone();
    open.duration_ns = 6_000_000_000;
    open.gain = 1e-12;
    let h = impulse_response(&open, ex.period_ns(), 300, 250);
    let k_true = critical(h[..150].to_vec(), ex.period_ns(), 1e-4, 1e-1);
    let id = run(&ex);
    let m = &id.model;
    assert_eq!(m.delay, delay_of(&h));
    assert_eq!(m.delay, 2);
    let k = m.force_loop(XI).unwrap().critical_gain(&GainSearch::default()).unwrap();
    assert!((k / k_true - 1.0).abs() < 0.05, "{k} vs {k_true}");
    let poles = m.poles().unwrap();
    assert!(nearest(C64::new((-0.5f64).exp(), 0.0), &poles) < 0.02, "{poles:?}");
}

/// The whole loop: identify from a simulated run, design for ζ = 0.5 on
/// the identified model, run the true plant again with that gain. The
/// design's prediction is the step response of the identified model in the
/// same loop (the law, its limits, the unilateral contact); overshoot and
/// 2 % settling time of the true plant's response are within 20 % of it.
/// With the paper's PI zero ξ = 0.997 the ζ = 0.5 pair has a small residue
/// and the step does not overshoot (the slow pole near the PI zero sets the
/// settling); ξ = 0 (the pure integrator of eq. 9) and ξ = 0.5 let the pair
/// show, with 14-20 % of overshoot.
#[test]
fn identify_design_and_run_again() {
    let cases = [
        (Excitation::printed(4), 0.997, 350.0),
        (Excitation::printed(4), 0.0, 350.0),
        (Excitation::joint(4), 0.5, 350.0),
    ];
    for (ex, xi, k_se) in cases {
        let id = run(&ex);
        let gain = id.model.force_loop(xi).unwrap().gain_for_damping(0.5, &GainSearch::default()).unwrap();
        let step = |plant: StepPlant, stiffness: f64| {
            let sc = StepScenario {
                plant,
                stiffness,
                gain,
                xi,
                force_ref: 30.0,
                duration_ns: 30_000_000_000,
                ..StepScenario::riko106()
            };
            run_step(&sc).unwrap().metrics
        };
        let predicted = step(StepPlant::Tf(TfPlant::from_tf(&id.model.tf()).unwrap()), 1.0);
        let actual = step(ex.scenario.plant.clone(), k_se);
        let (po, ao) = (predicted.overshoot_pct, actual.overshoot_pct);
        let (ps, as_) = (predicted.settling_time.unwrap(), actual.settling_time.unwrap());
        let what = format!("xi {xi}, K_f {gain}: overshoot {ao:.2} % vs {po:.2} %, settling {as_:.2} s vs {ps:.2} s");
        if xi == 0.997 {
            assert!(po < 1.0 && ao < 1.0, "{what}");
        } else {
            assert!(po > 10.0 && (ao - po).abs() <= 0.2 * po, "{what}");
        }
        assert!((as_ - ps).abs() <= 0.2 * ps, "{what}");
    }
}

/// The dominant pole pair of a sampled impulse response: the roots of the
/// second-order recursion `h(k) = p1 h(k−1) + p2 h(k−2)` fitted by least
/// squares to its taps `from..to` (Prony's method on the tail, where the
/// slowest mode is left).
fn dominant_pair(h: &[f64], from: usize, to: usize) -> Vec<C64> {
    let (mut s11, mut s12, mut s22, mut r1, mut r2) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for k in from..to {
        let (x1, x2, y) = (h[k - 1], h[k - 2], h[k]);
        s11 += x1 * x1;
        s12 += x1 * x2;
        s22 += x2 * x2;
        r1 += x1 * y;
        r2 += x2 * y;
    }
    let det = s11 * s22 - s12 * s12;
    let (p1, p2) = ((r1 * s22 - r2 * s12) / det, (s11 * r2 - s12 * r1) / det);
    roots(&[1.0, -p1, -p2]).unwrap()
}

/// The elastic-joint UR3 of Pérez-Ubeda et al. 2020 on the absolute
/// position loop by the Jacobian transpose (eq. 37: 1000 N/m, 40 N s/m,
/// link encoders, 8 ms) pressing 5 N on polymer and on aluminium, the
/// HEX-EB165's noise (0.1 N) and resolution (0.1 N), 10 s of PRBS of
/// ±0.2 mm (±0.2 N at the static stiffness; the arm's lightly damped mode
/// makes the force swing by ±1.5 N). The truth is the cell's own impulse
/// response from command to force, measured noise-free with the loop open
/// at the preload's depth. Its delay is one sample (the command acts from
/// the tick it is given, the force is read at the next), its sum the static
/// stiffness (997 of 999 N/m over 2 s on polymer), and its critical gain
/// with ξ = 0.997 1.400e-4 m/N on polymer, 2.084e-4 m/N on aluminium; the
/// identified ones were 1.436e-4 and 2.055e-4 (2.6 % and 1.4 % off). The
/// mode that sets the critical gain, the pair fitted to the tail of the true
/// impulse response (`0.128 ± 0.931i` on polymer, `0.114 ± 0.940i` on
/// aluminium: |z| = 0.94, 27 Hz), is within 0.02 of an identified pole
/// (found within 0.006).
#[test]
fn elastic_ur3_on_polymer_and_aluminium() {
    let ur3 = Ur3::load().unwrap();
    for (name, material) in [("polymer", Material::POLYMER), ("aluminium", Material::ALUMINIUM)] {
        let ex = ArmExcitation::ur3(&ur3, material, 1).unwrap();
        let k_se = ex.nominal_stiffness(&ur3).unwrap();
        let depth = ex.force_ref / k_se;
        let h = arm_impulse_response(&ur3, &ex, depth, 0.1 * depth, 2_000_000_000, 250).unwrap();
        assert!((h.iter().sum::<f64>() / k_se - 1.0).abs() < 0.01, "{name}: sum {}", h.iter().sum::<f64>());
        let k_true = critical(h.clone(), ex.period_ns(), 1e-3 / k_se, 1e2 / k_se);
        let true_pair = dominant_pair(&h, 20, 200);
        let run = run_arm_excitation(&ur3, &ex).unwrap();
        let (u, y) = run.window();
        assert_eq!(u.len(), 1250, "{name}: 10 s at 8 ms");
        let id = identify(&u, &y, ex.period_ns(), &ArxSearch::default()).unwrap();
        let m = &id.model;
        let k = m.force_loop(XI).unwrap().critical_gain(&GainSearch::default()).unwrap();
        let poles = m.poles().unwrap();
        assert_eq!(m.delay, delay_of(&h), "{name}");
        assert_eq!(m.delay, 1, "{name}");
        assert!((k / k_true - 1.0).abs() < 0.05, "{name}: {k} vs {k_true}");
        for z in &true_pair {
            assert!(nearest(*z, &poles) < 0.02, "{name}: true pole {z}, identified {poles:?}");
        }
    }
}
