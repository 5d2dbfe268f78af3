//! The simulator's plants, alone and in whole runs: seed 1's `G(z)` and
//! joint model (10 s under the split timing), seed 2's six-joint elastic arm
//! (a fine step with contact, a robot period of the work cell) and 60 s of
//! UR3 polishing.
//!
//! ```text
//! cargo bench --bench plants
//! ```
//!
//! The whole runs build their plants and controllers outside the timing
//! (`iter_batched` with a fresh copy per iteration) and time the simulated
//! seconds only.

use std::hint::black_box;

use criterion::{BatchSize, Criterion, criterion_group, criterion_main};
use forcectl::{OuterInput, OuterLaw, OuterLawConfig, OutputLimits};
use forcectl_model::pose_error;
use forcectl_sim::env::geometry::{Environment, Material, Pad, SurfaceContact, SurfaceContactConfig, Workpiece};
use forcectl_sim::plant::{ElasticArm, ElasticArmConfig, JointPlant, JointPlantConfig, PositionLoop, TfPlant};
use forcectl_sim::robot::{Command, InnerLoop, InnerLoopConfig, Mapping, Mode, Workcell, ur3};
use forcectl_sim::scenario::stiffness::XI;
use forcectl_sim::scenario::{LoopDesign, NOMINAL_STIFFNESS, Seed1Plant, StepScenario, run_step};
use forcectl_sim::sensor::{ForceSensor, ForceSensorConfig};
use nalgebra::{Point3, SVector, Vector1, Vector3, Vector6};

mod common;
use common::{TABLE, ThreadCpuTime, uniform, uniform_f64};

const MASK: usize = TABLE - 1;

// ---------------------------------------------------------------------------
// Seed 1.

fn seed1(c: &mut Criterion<ThreadCpuTime>) {
    let u = uniform_f64(20, -1.0, 1.0);
    let mut g = TfPlant::seed1();
    let mut k = 0;
    c.bench_function("plant/TfPlant.step/seed1", |b| {
        b.iter(|| {
            let y = g.step(black_box(u[k & MASK]));
            k += 1;
            black_box(y)
        })
    });

    let cfg =
        JointPlantConfig { params: Seed1Plant::joint_params(), step_ns: 100_000, position_loop: PositionLoop::Sampled };
    let mut joint = JointPlant::new(cfg).unwrap();
    joint.command(1e-3, 0.0);
    let f = uniform_f64(21, -10.0, 10.0);
    let mut k = 0;
    c.bench_function("plant/JointPlant.step/seed1", |b| {
        b.iter(|| {
            joint.step(black_box(f[k & MASK]));
            k += 1;
            black_box(joint.position())
        })
    });
}

/// Seed 1's force step on the joint model under the split timing: 10 s of
/// the incremental PI (eq. 9, ξ = [`XI`] as in the Fig. 5 experiments; the
/// printed 0.997 has not settled within 10 s) at the ζ = 0.5 design gain, the axis CPU's
/// interpolation and position loop, the unilateral contact and the
/// anti-alias filter at the 100 µs plant step (100 000 plant steps, 6 250
/// axis ticks, 1 000 main ticks), trace and metrics included.
fn joint_split(c: &mut Criterion<ThreadCpuTime>) {
    let plant = Seed1Plant::Joint.step_plant();
    let design = LoopDesign::new(&plant, NOMINAL_STIFFNESS, XI, 0.5).unwrap();
    let sc = StepScenario { plant, gain: design.gain, xi: XI, duration_ns: 10_000_000_000, ..StepScenario::seed1() };
    let check = run_step(&sc).unwrap();
    assert_eq!(check.contact_losses, 0);
    assert!((check.metrics.steady_state_error / sc.force_ref).abs() < 0.02, "{:?}", check.metrics);
    c.bench_function("scenario/JointPlant-split-10s/seed1", |b| b.iter(|| black_box(run_step(black_box(&sc)))));
}

// ---------------------------------------------------------------------------
// Seed 2: the UR3.

const RADIUS: f64 = 0.005;
const F_D: f64 = -5.0;
const PERIOD: f64 = 0.008;

struct Ur3 {
    arm: forcectl_model::Arm<6>,
    q0: SVector<f64, 6>,
    cfg: ElasticArmConfig<6>,
}

fn ur3() -> Ur3 {
    let arm = ur3::load().unwrap();
    let q0 = ur3::joints(&arm, &ur3::stroke_pose(0.0, ur3::STROKE_Z), &SVector::from(ur3::STROKE_SEED)).unwrap();
    let cfg = ElasticArmConfig::from_arm(&arm, &q0, 50_000);
    Ur3 { arm, q0, cfg }
}

/// The polishing surface: a polymer plate under the probe at the stroke's
/// height, the polishing pad in series (1·10⁴ N/m), Coulomb friction 0.3.
fn plate() -> SurfaceContact {
    let floor = Workpiece::Plane { point: Point3::new(0.0, 0.0, ur3::STROKE_Z - RADIUS), normal: Vector3::z_axis() };
    SurfaceContact::new(SurfaceContactConfig {
        workpiece: floor,
        material: Material::POLYMER,
        tool_radius: RADIUS,
        pad: Some(Pad::POLISHING),
        slip_speed: 1e-3,
    })
    .unwrap()
}

fn elastic_arm(c: &mut Criterion<ThreadCpuTime>) {
    let s = ur3();
    let mut arm = ElasticArm::new(s.cfg.clone()).unwrap();
    arm.rest_at(&s.q0);
    let tau = uniform::<f64, 6>(22, -1.0, 1.0);
    let ext = uniform::<f64, 6>(23, -1.0, 1.0);
    let mut k = 0;
    c.bench_function("plant/ElasticArm6.step", |b| {
        b.iter(|| {
            let i = k & MASK;
            arm.step(black_box(&tau[i]), black_box(&ext[i]));
            k += 1;
        })
    });

    // One fine step with contact, as the work cell makes it: the arm's exact
    // step, forward kinematics and J at the new pose, the plate's wrench
    // from the TCP pose and twist, and Jᵀ w for the next step. Every
    // iteration starts from the same state (a fresh copy, made outside the
    // timing), the probe resting 0.5 mm deep in the pad (5 N).
    let below = ur3::joints(&s.arm, &ur3::stroke_pose(0.0, ur3::STROKE_Z - 5e-4), &s.q0).unwrap();
    let mut pressed = ElasticArm::new(s.cfg.clone()).unwrap();
    pressed.rest_at(&below);
    let mut env = plate();
    let frames = pressed.chain().frames(&below);
    let w0 = env.wrench(&frames.tcp, &Vector6::zeros());
    assert!(w0[2] > 4.0, "the probe is not pressing: {w0}");
    let tau_ext0 = pressed.chain().jacobian_of(&frames).transpose() * w0;
    let hold = -tau_ext0;
    c.bench_function("plant/ElasticArm6.step+contact", |b| {
        b.iter_batched_ref(
            || pressed.clone(),
            |arm| {
                arm.step(black_box(&hold), &tau_ext0);
                let q = arm.link_position();
                let frames = arm.chain().frames(&q);
                let jac = arm.chain().jacobian_of(&frames);
                let w = env.wrench(&frames.tcp, &(jac * arm.link_velocity()));
                black_box(jac.transpose() * w)
            },
            BatchSize::SmallInput,
        )
    });
}

/// A UR3 polishing a polymer plate through its Jacobian-transpose velocity
/// loop (8 ms) at 5 N: the core's PIV law (seed 2 Table 6's gains,
/// `K_pf` = 0.001 (m/s)/N, `K_if` = 0.0001, `K_vf` = 0.03) on the tool's z
/// axis, the other axes servoing the stroke plan, 1 s of settling and then
/// back-and-forth strokes of 0.2 m along y at 20 mm/s. The HEX-EB165 sensor
/// model samples at 500 Hz with its noise; the plant runs at 50 µs (160
/// fine steps per robot period, each with forward kinematics, J and the
/// contact query).
///
/// This is a minimal loop over the simulator's [`Workcell`] written for the
/// benchmark (the simulator has no task runner for seed 2 yet).
struct Polishing {
    cell: Workcell<SurfaceContact, 6>,
    law: OuterLaw<f64, 1>,
}

impl Polishing {
    fn new(s: &Ur3) -> Self {
        let icfg = InnerLoopConfig::ur3(
            Mode::Velocity,
            Mapping::JacobianTranspose,
            &s.arm.params.stiffness,
            &s.cfg.link_inertia,
            &s.cfg.motor_inertia,
        );
        let mut arm = ElasticArm::new(s.cfg.clone()).unwrap();
        arm.rest_at(&s.q0);
        let sensor = ForceSensor::new(ForceSensorConfig::hex_eb165(7)).unwrap();
        let cell = Workcell::new(arm, InnerLoop::new(icfg, s.arm.chain).unwrap(), plate(), Some(sensor)).unwrap();
        let v = Vector1::new;
        let limits = OutputLimits { max: v(0.05), max_rate: v(1.0), period: PERIOD };
        let law = OuterLaw::new(OuterLawConfig::piv(v(0.001), v(0.0001), v(0.03), limits)).unwrap();
        Self { cell, law }
    }

    /// The plan at time `t` (s): lateral position y and speed.
    fn plan(t: f64) -> (f64, f64) {
        let (speed, length) = (0.02, 0.2);
        let s = speed * (t - 1.0).max(0.0);
        let phase = s % (2.0 * length);
        if t < 1.0 {
            (0.0, 0.0)
        } else if phase < length {
            (phase, speed)
        } else {
            (2.0 * length - phase, -speed)
        }
    }

    /// Runs `periods` robot periods; returns the force on the plate along z
    /// at every period (N, negative when pressing).
    fn run(&mut self, periods: usize) -> Vec<f64> {
        let mut out = Vec::with_capacity(periods);
        for k in 0..periods {
            let (y, vy) = Self::plan(k as f64 * PERIOD);
            let plan = ur3::stroke_pose(y, ur3::STROKE_Z);
            let f = -self.cell.measured_wrench();
            let x = self.cell.arm().tcp_pose();
            let vz = self.cell.arm().tcp_twist()[2];
            let input =
                OuterInput { force_ref: Vector1::new(F_D), force: Vector1::new(f[2]), velocity: Vector1::new(vz) };
            let u = self.law.step(&input)[0];
            let mut twist = pose_error(&x, &plan) * 5.0 + Vector6::new(0.0, vy, 0.0, 0.0, 0.0, 0.0);
            twist[2] = u;
            self.cell.period(&Command::Twist(twist));
            out.push(-self.cell.wrench()[2]);
        }
        out
    }
}

fn workcell(c: &mut Criterion<ThreadCpuTime>) {
    let s = ur3();
    // One robot period (8 ms: the motion loop and 160 fine steps) while
    // polishing, from the state reached after 2 s.
    let mut p = Polishing::new(&s);
    p.run(250);
    let mut k = 0;
    c.bench_function("plant/Workcell6.period/ur3-polishing", |b| {
        b.iter(|| {
            let f = p.run(1);
            k += 1;
            black_box(f)
        })
    });
}

fn polishing(c: &mut Criterion<ThreadCpuTime>) {
    let s = ur3();
    // 60 s of polishing (7 500 robot periods, 1.2 million plant steps).
    let periods = 7_500;
    let f = Polishing::new(&s).run(periods);
    // The loop holds the force: after the first second, the mean within
    // 2 % of f_d and the plate never left.
    let tail = &f[125..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let worst = tail.iter().fold(0.0f64, |m, v| m.max((v - F_D).abs()));
    println!("polishing: mean f_z {mean:.3} N (f_d {F_D} N), largest |f_z − f_d| {worst:.3} N after 1 s");
    assert!((mean - F_D).abs() < 0.02 * F_D.abs(), "mean force {mean}");
    assert!(tail.iter().all(|&v| v < 0.0), "contact lost");
    c.bench_function("scenario/UR3-polishing-60s/ur3", |b| {
        b.iter_batched(|| Polishing::new(&s), |mut p| black_box(p.run(periods)), BatchSize::PerIteration)
    });
}

criterion_group! {
    name = benches;
    config = common::micro();
    targets = seed1, elastic_arm, workcell
}
criterion_group! {
    name = runs;
    config = common::long(20, 20);
    targets = joint_split
}
criterion_group! {
    name = polishing_runs;
    config = common::long(10, 40);
    targets = polishing
}
criterion_main!(benches, runs, polishing_runs);
