//! The simulator's plants, alone and in whole runs: Nemec & Zlajpah's `G(z)` and
//! joint model (10 s under the split timing), Pérez-Ubeda et al.'s six-joint elastic arm
//! (a fine step, with and without contact) and 60 s of Pérez-Ubeda et al.'s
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
use forcectl_sim::env::geometry::{Environment, Material, Pad, SurfaceContact, SurfaceContactConfig, Workpiece};
use forcectl_sim::plant::{ElasticArm, ElasticArmConfig, JointPlant, JointPlantConfig, PositionLoop, TfPlant};
use forcectl_sim::robot::ur3;
use forcectl_sim::scenario::stiffness::XI;
use forcectl_sim::scenario::ur3::outer::{Derivative, Law};
use forcectl_sim::scenario::ur3::polishing::PolishProtocol;
use forcectl_sim::scenario::ur3::{Loop, PICK_BAND, Stroke, Ur3 as Ur3Cell};
use forcectl_sim::scenario::{LoopDesign, NOMINAL_STIFFNESS, Riko106Plant, StepScenario, run_step};
use nalgebra::{Point3, SVector, Vector3, Vector6};

mod common;
use common::{TABLE, ThreadCpuTime, uniform, uniform_f64};

const MASK: usize = TABLE - 1;

// ---------------------------------------------------------------------------
// Nemec & Zlajpah 1994.

fn riko106(c: &mut Criterion<ThreadCpuTime>) {
    let u = uniform_f64(20, -1.0, 1.0);
    let mut g = TfPlant::riko106();
    let mut k = 0;
    c.bench_function("plant/TfPlant.step/riko106", |b| {
        b.iter(|| {
            let y = g.step(black_box(u[k & MASK]));
            k += 1;
            black_box(y)
        })
    });

    let cfg = JointPlantConfig {
        params: Riko106Plant::joint_params(),
        step_ns: 100_000,
        position_loop: PositionLoop::Sampled,
    };
    let mut joint = JointPlant::new(cfg).unwrap();
    joint.command(1e-3, 0.0);
    let f = uniform_f64(21, -10.0, 10.0);
    let mut k = 0;
    c.bench_function("plant/JointPlant.step/riko106", |b| {
        b.iter(|| {
            joint.step(black_box(f[k & MASK]));
            k += 1;
            black_box(joint.position())
        })
    });
}

/// Nemec & Zlajpah's force step on the joint model under the split timing: 10 s of
/// the incremental PI (eq. 9, ξ = [`XI`] as in the Fig. 5 experiments; the
/// printed 0.997 has not settled within 10 s) at the ζ = 0.5 design gain, the axis CPU's
/// interpolation and position loop, the unilateral contact and the
/// anti-alias filter at the 100 µs plant step (100 000 plant steps, 6 250
/// axis ticks, 1 000 main ticks), trace and metrics included.
fn joint_split(c: &mut Criterion<ThreadCpuTime>) {
    let plant = Riko106Plant::Joint.step_plant();
    let design = LoopDesign::new(&plant, NOMINAL_STIFFNESS, XI, 0.5).unwrap();
    let sc = StepScenario { plant, gain: design.gain, xi: XI, duration_ns: 10_000_000_000, ..StepScenario::riko106() };
    let check = run_step(&sc).unwrap();
    assert_eq!(check.contact_losses, 0);
    assert!((check.metrics.steady_state_error / sc.force_ref).abs() < 0.02, "{:?}", check.metrics);
    c.bench_function("scenario/JointPlant-split-10s/riko106", |b| b.iter(|| black_box(run_step(black_box(&sc)))));
}

// ---------------------------------------------------------------------------
// Pérez-Ubeda et al. 2020: the UR3.

const RADIUS: f64 = 0.005;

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

/// 60 s of Pérez-Ubeda et al.'s polishing (§6.3) as `forcectl reproduce` runs it: the
/// UR3 through its Jacobian-transpose velocity loop (8 ms), the PIV law of
/// Table 6 at 5 N on the polishing pad over the tilted aluminium plate of
/// [`PolishProtocol::full`], the HEX-EB165 sensor model, the plant at 50 µs
/// (160 fine steps per robot period, each with forward kinematics, `J` and
/// the contact query): approach, impact and a 0.1 m stroke at 2 mm/s
/// (`scenario::ur3::run`, the trace of every period included).
fn polishing(c: &mut Criterion<ThreadCpuTime>) {
    let ur3 = Ur3Cell::load().unwrap();
    let surface = PolishProtocol::full().surface;
    let stroke = Stroke { from: 0.0, to: 0.1, speed: 0.002 };
    let piv = Law::Piv.config(Derivative::PerSample);
    let once = || forcectl_sim::scenario::ur3::run(&ur3, Loop::Velocity, piv, 5.0, &surface, &stroke, 300).unwrap();
    // The run is the claim's: about 60 s simulated, the force held.
    let r = once();
    let t = r.column("time_s");
    let simulated = t[t.len() - 1] - t[0];
    let m = r.tracking_metrics(PICK_BAND).unwrap();
    println!(
        "polishing: {simulated:.2} s simulated ({} periods), mean {:.3} N (5 N), std {:.3} N",
        t.len(),
        m.mean,
        m.std
    );
    assert!((55.0..65.0).contains(&simulated), "{simulated} s");
    assert!((m.mean - 5.0).abs() < 0.1, "{m:?}");
    c.bench_function("scenario/UR3-polishing-60s/ur3", |b| b.iter(|| black_box(once())));
}

criterion_group! {
    name = benches;
    config = common::micro();
    targets = riko106, elastic_arm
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
