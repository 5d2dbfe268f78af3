//! Pérez-Ubeda et al. 2020 §4 (Tables 2–4) and §6.1 (Fig. 6–8) against the simulated UR3:
//! the steady-state force of every inner loop (absolute position,
//! incremental position, velocity; Jacobian inverse and transpose) under
//! the P, PV and P+FF outer laws, and the force along a lateral stroke.
//!
//! # Set-up
//!
//! The UR3 (models/ur3.*, elastic joints of Table 5, 50 µs plant step) holds
//! a 5 mm ball probe straight down at x = −0.30 m, z = 0.10 m over a
//! frictionless aluminium plane (5·10⁶ N/m; Pérez-Ubeda et al. 2020 §2 analyses a
//! "frictionless and elastically compliant plane"). The robot's own loop
//! runs every 8 ms with [`InnerLoopConfig::ur3`]'s gains; the outer law is
//! the core's [`OuterLaw`] on the z axis only (`S_f = diag(0, 0, 1, 0, 0,
//! 0)`), also every 8 ms, on the ideal force measurement. Forces are the
//! paper's: `f` is the force the tool exerts on the environment (base
//! frame), so pressing down is `f_z < 0`, `f_d = −5 N`, and eq. 5 reads
//! `f_z = k_e (z − z_e)` for `z < z_e`.
//!
//! The command of each interface: position-controlled axes follow the plan
//! `x_p` (absolute: `x_d = x_p` there; incremental: `Δx_d = x_p ⊖ x`;
//! velocity: `ẋ_d = 5 s⁻¹ (x_p ⊖ x)`, the user program servoing its plan
//! through the interface, as a UR script does with the actual TCP pose), the
//! z axis takes the law's output `u`: `z_d = z_p + u`, `Δz_d = u`,
//! `ż_d = u`.
//!
//! # The steady states, derived (frictionless plane, link encoders)
//!
//! At rest the joints balance the contact, `Jᵀ f = τ`, so each loop
//! presents a Cartesian stiffness (or damping) `K` at the tool: `K_px`
//! (`K_pẋ`) for the Jacobian transpose, `K̃ = J⁻ᵀ K_pq J⁻¹` for the
//! inverse; write `C = K⁻¹` for its compliance. The plane pushes only along
//! z, so `f = f_z e_z`, and the position-controlled axes yield freely: the
//! robot deflects by `C f` in *every* direction. Along z this gives, with
//! `c = C_zz` and `x_e = z_e − z_p` (the surface from the command origin),
//!
//! ```text
//! absolute      f_z = (K_pf f_d + FF − x_e) / (1/k_e + K_pf + c)       zero error: FF = (1/k_e + c) f_d + x_e
//! incremental   f_z = (K_pf f_d + FF) / (K_pf + c)                     zero error: FF = c f_d
//! velocity      f_z = (K_pf f_d + FF) / (K_pf + c_v)                   zero error: FF = c_v f_d
//! ```
//!
//! For the Jacobian transpose `c = 1/K_px,zz` and these are eq. 41–42,
//! 49–50 and 59 exactly (z row). For the Jacobian inverse `c = (K̃⁻¹)_zz`,
//! while eq. 43–44, 51–52 and 61–62 evaluated with the full matrices give
//! `1/K̃_zz` in its place (and lateral forces `K̃_iz/K̃_zz f_z` that a
//! frictionless plane cannot supply): they hold only if the environment also
//! holds the position-controlled directions rigidly. On the UR3 at this pose
//! `K̃_zz` = 1982 N/m but `1/(K̃⁻¹)_zz` = 408 N/m. Eq. 60 and 62 put the
//! feed-forward term outside the inverse; with eq. 63–64's FF that would
//! give `f_∞ ≠ f_d`: the correct form is eq. 50's,
//! `(I + K S_f K_pf)⁻¹ (K S_f K_pf f_d + K FF)`. The zero-error
//! feed-forwards eq. 45–46, 53–54, 63–64 are right (eq. 46's `K̃⁻¹ f_d`
//! column carries exactly the lateral deflection).

use forcectl::{OuterInput, OuterLaw, OuterLawConfig, OutputLimits};
use forcectl_model::pose_error;
use forcectl_sim::env::geometry::{Material, SurfaceContact, SurfaceContactConfig, Workpiece};
use forcectl_sim::plant::{ElasticArm, ElasticArmConfig};
use forcectl_sim::robot::{Command, InnerLoop, InnerLoopConfig, Mapping, Mode, Workcell, ur3};
use nalgebra::{Matrix6, Point3, SVector, Vector3, Vector6};

const RADIUS: f64 = 0.005;
const F_D: f64 = -5.0;
const PERIOD: f64 = 0.008;
/// Outer P gains: m/N for the position loops, (m/s)/N for the velocity
/// loops (Pérez-Ubeda et al. 2020 Table 6's 0.001). Small enough for every loop to be
/// stable: the force loop closes over the 8 ms loop and the 33 Hz
/// motor-spring modes, which only the joints' 5 % damping damps in contact.
const KPF_POSITION: f64 = 1e-4;
const KPF_VELOCITY: f64 = 1e-3;
/// PV velocity gains: s for the position loops, dimensionless for velocity.
const KVF_POSITION: f64 = 3e-3;
const KVF_VELOCITY: f64 = 0.03;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Law {
    P,
    Pv,
    /// P+FF with the zero-error feed-forward of the derivation.
    Pff,
}

struct Setup {
    arm: forcectl_model::Arm<6>,
    q0: SVector<f64, 6>,
    cfg: ElasticArmConfig<6>,
}

fn setup(y: f64) -> Setup {
    let arm = ur3::load().unwrap();
    let q0 = ur3::joints(&arm, &ur3::stroke_pose(y, ur3::STROKE_Z), &SVector::from(ur3::STROKE_SEED)).unwrap();
    let cfg = ElasticArmConfig::from_arm(&arm, &q0, 50_000);
    Setup { arm, q0, cfg }
}

fn inner_cfg(s: &Setup, mode: Mode, mapping: Mapping) -> InnerLoopConfig<6> {
    InnerLoopConfig::ur3(mode, mapping, &s.arm.params.stiffness, &s.cfg.link_inertia, &s.cfg.motor_inertia)
}

/// `C_zz`, the loop's compliance along z at `q`.
fn czz(cfg: &InnerLoopConfig<6>, s: &Setup, q: &SVector<f64, 6>) -> f64 {
    cfg.active_matrix(&s.arm.chain, q).unwrap().try_inverse().unwrap()[(2, 2)]
}

fn cell(s: &Setup, icfg: InnerLoopConfig<6>, surface_z: f64, material: Material) -> Workcell<SurfaceContact, 6> {
    let floor = Workpiece::Plane { point: Point3::new(0.0, 0.0, surface_z - RADIUS), normal: Vector3::z_axis() };
    let env = SurfaceContact::new(SurfaceContactConfig {
        workpiece: floor,
        material,
        tool_radius: RADIUS,
        pad: None,
        slip_speed: 1e-3,
    })
    .unwrap();
    let mut arm = ElasticArm::new(s.cfg.clone()).unwrap();
    arm.rest_at(&s.q0);
    Workcell::new(arm, InnerLoop::new(icfg, s.arm.chain).unwrap(), env, None).unwrap()
}

fn law(mode: Mode, law: Law, kff: f64) -> OuterLaw<f64, 6> {
    let lim = OutputLimits { max: SVector::repeat(0.2), max_rate: SVector::repeat(2.0), period: PERIOD };
    let (kp, kv) = match mode {
        Mode::Velocity => (KPF_VELOCITY, KVF_VELOCITY),
        _ => (KPF_POSITION, KVF_POSITION),
    };
    let z = |v: f64| SVector::<f64, 6>::from([0.0, 0.0, v, 0.0, 0.0, 0.0]);
    let cfg = match law {
        Law::P => OuterLawConfig::p(z(kp), lim),
        Law::Pv => OuterLawConfig::pv(z(kp), z(kv), lim),
        Law::Pff => OuterLawConfig::p_ff(z(kp), z(kff), lim),
    };
    OuterLaw::new(cfg).unwrap()
}

/// One robot period of the force loop on z: the law's `u` from the measured
/// force and TCP velocity, the command composed as in the module docs with
/// the plan `plan` (and `offset` added to the absolute z command), the
/// cell advanced. Returns the force on the environment, `f_z`.
fn tick(
    cell: &mut Workcell<SurfaceContact, 6>,
    law: &mut OuterLaw<f64, 6>,
    mode: Mode,
    plan: &nalgebra::Isometry3<f64>,
    plan_twist: &Vector6<f64>,
    offset: f64,
    ff: f64,
) -> f64 {
    let f = -cell.measured_wrench();
    let x = cell.arm().tcp_pose();
    let v = cell.arm().tcp_twist();
    let z = |a: f64| SVector::<f64, 6>::from([0.0, 0.0, a, 0.0, 0.0, 0.0]);
    let u = law.step(&OuterInput { force_ref: z(F_D), force: z(f[2]), velocity: z(v[2]) })[2] + ff;
    let cmd = match mode {
        Mode::AbsolutePosition => {
            let mut p = *plan;
            p.translation.z += offset + u;
            Command::Pose(p)
        }
        Mode::IncrementalPosition => {
            let mut d = pose_error(&x, plan) + plan_twist * PERIOD;
            d[2] = u;
            Command::Increment(d)
        }
        Mode::Velocity => {
            let mut d = pose_error(&x, plan) * 5.0 + plan_twist;
            d[2] = u;
            Command::Twist(d)
        }
    };
    cell.period(&cmd);
    -cell.wrench()[2]
}

/// Runs one combination for 5 s at the stroke's middle and returns the
/// mean force of the last 0.4 s and its prediction.
///
/// The Jacobian-inverse loops deflect by centimetres under 5 N (`C_zz` ≈
/// 2.5 mm/N), far enough for `J` to change: every relation above holds
/// exactly with `K̃` at the pose the arm rests at (the loop maps its error
/// with the `J` of the current pose), so the prediction uses `C_zz` there,
/// and the zero-error feed-forward is recomputed every period from the
/// current `J`, as Pérez-Ubeda et al. 2020 §4.2.3 says it must ("it is necessary to know the
/// Jacobian matrix to calculate the stiffness in each sampling period"):
/// the P law of the core plus `FF(q_k)`. The Jacobian-transpose loops use
/// the core's P+FF law with the constant gain `K_ff` = eq. 45/53/63.
fn steady_state(mode: Mode, mapping: Mapping, which: Law) -> (f64, f64) {
    let s = setup(0.0);
    let icfg = inner_cfg(&s, mode, mapping);
    let c = czz(&icfg, &s, &s.q0);
    let per_period_ff = which == Law::Pff && mapping == Mapping::JacobianInverse;
    let k_e = Material::ALUMINIUM.stiffness;
    // The absolute loop's surface lies 0.2 mm below the command origin
    // (x_e = −0.2 mm); the others start 0.2 mm above it too.
    let x_e = -2e-4;
    let kp = if mode == Mode::Velocity { KPF_VELOCITY } else { KPF_POSITION };
    let compliance = if mode == Mode::AbsolutePosition { 1.0 / k_e + c } else { c };
    let (kff, offset) = match which {
        Law::Pff => (compliance, if mode == Mode::AbsolutePosition { x_e } else { 0.0 }),
        _ => (0.0, 0.0),
    };
    let frictionless = Material { friction: 0.0, ..Material::ALUMINIUM };
    let mut cell = cell(&s, icfg, ur3::STROKE_Z + x_e, frictionless);
    let mut law = if per_period_ff { law(mode, Law::P, 0.0) } else { law(mode, which, kff) };
    let plan = ur3::stroke_pose(0.0, ur3::STROKE_Z);
    let k_env = if mode == Mode::AbsolutePosition { 1.0 / k_e } else { 0.0 };
    let mut f = Vec::new();
    for _ in 0..625 {
        let ff = if per_period_ff { (k_env + czz(&icfg, &s, &cell.arm().link_position())) * F_D } else { 0.0 };
        f.push(tick(&mut cell, &mut law, mode, &plan, &Vector6::zeros(), offset, ff));
    }
    let c = if mapping == Mapping::JacobianInverse { czz(&icfg, &s, &cell.arm().link_position()) } else { c };
    let compliance = if mode == Mode::AbsolutePosition { 1.0 / k_e + c } else { c };
    let tail = &f[f.len() - 50..];
    let mean = tail.iter().sum::<f64>() / tail.len() as f64;
    let spread = tail.iter().fold(0.0f64, |m, v| m.max((v - mean).abs()));
    assert!(spread < 2e-3 * mean.abs(), "{mode:?} {mapping:?} {which:?}: not settled, spread {spread}");
    let xe = if mode == Mode::AbsolutePosition { x_e } else { 0.0 };
    let predicted = match which {
        Law::Pff => F_D,
        _ => (kp * F_D - xe) / (kp + compliance),
    };
    (mean, predicted)
}

/// Pérez-Ubeda et al. 2020 Tables 2–4 as printed, evaluated with the full matrices, z row:
/// `(I + K S_f K_pf + K S_f C_e)⁻¹ (K S_f K_pf f_d − K S_f x_e)` with
/// `C_e = S_f / k_e` for the absolute loop (eq. 41, 43), without the
/// environment terms for the others (eq. 49, 51, 59, 61).
fn printed(k: &Matrix6<f64>, mode: Mode, x_e: f64) -> f64 {
    let sf = Matrix6::from_diagonal(&Vector6::new(0.0, 0.0, 1.0, 0.0, 0.0, 0.0));
    let kp = if mode == Mode::Velocity { KPF_VELOCITY } else { KPF_POSITION };
    let kpf = Matrix6::identity() * kp;
    let fd = Vector6::new(0.0, 0.0, F_D, 0.0, 0.0, 0.0);
    let xe = Vector6::new(0.0, 0.0, x_e, 0.0, 0.0, 0.0);
    let (ce, xe) = match mode {
        Mode::AbsolutePosition => (sf / Material::ALUMINIUM.stiffness, xe),
        _ => (Matrix6::zeros(), Vector6::zeros()),
    };
    let a = Matrix6::identity() + k * sf * kpf + k * sf * ce;
    (a.try_inverse().unwrap() * (k * sf * kpf * fd - k * sf * xe))[2]
}

const MODES: [Mode; 3] = [Mode::AbsolutePosition, Mode::IncrementalPosition, Mode::Velocity];
const MAPPINGS: [Mapping; 2] = [Mapping::JacobianTranspose, Mapping::JacobianInverse];

/// Every loop × mapping × law settles to the derived steady state within
/// 1 %; the feed-forwards of eq. 45–46, 53–54, 63–64 (z row) give `f_d`
/// within 1 %. For the Jacobian transpose the derived steady state is the
/// printed formula; for the Jacobian inverse the printed formula is off by
/// a factor of 2–4 on the UR3 (see the module docs).
#[test]
fn steady_state_force_of_every_inner_loop() {
    let s = setup(0.0);
    println!("loop                     mapping   law    simulated  formula   printed");
    for mode in MODES {
        for mapping in MAPPINGS {
            let icfg = inner_cfg(&s, mode, mapping);
            let k = icfg.active_matrix(&s.arm.chain, &s.q0).unwrap();
            let x_e = if mode == Mode::AbsolutePosition { -2e-4 } else { 0.0 };
            let pr = printed(&k, mode, x_e);
            for which in [Law::P, Law::Pv, Law::Pff] {
                let (sim, formula) = steady_state(mode, mapping, which);
                let shown = if which == Law::Pff { F_D } else { pr };
                println!(
                    "{mode:<22?} {mapping:<9} {which:<5?} {sim:9.4}  {formula:9.4}  {shown:9.4}",
                    mapping = match mapping {
                        Mapping::JacobianTranspose => "J^T",
                        Mapping::JacobianInverse => "J^-1",
                    }
                );
                assert!(
                    (sim - formula).abs() < 0.01 * formula.abs(),
                    "{mode:?} {mapping:?} {which:?}: {sim} vs {formula}"
                );
                if which == Law::P {
                    match mapping {
                        // The printed form is the derived one.
                        Mapping::JacobianTranspose => assert!((pr - formula).abs() < 1e-9 * formula.abs()),
                        // The printed form overestimates the force by > 2×.
                        Mapping::JacobianInverse => assert!(pr.abs() > 2.0 * formula.abs(), "{pr} vs {formula}"),
                    }
                }
            }
        }
    }
}

/// Eq. 12's `K_z` with Table 5's joint stiffness at `q`, and the loop's
/// effective stiffness `1/C_zz`.
fn stiffness_z(s: &Setup, icfg: &InnerLoopConfig<6>, q: &SVector<f64, 6>) -> (f64, f64) {
    let kx =
        forcectl_model::stiffness::cartesian_stiffness_at(&s.arm.chain, q, &s.arm.params.stiffness_matrix()).unwrap();
    (kx[(2, 2)], 1.0 / czz(icfg, s, q))
}

/// Runs the stroke of Pérez-Ubeda et al. 2020 Fig. 5–8: settle 2 s at y = 0 with P+FF (the
/// constant feed-forward gain of Pérez-Ubeda et al. 2020 §6.2.2, chosen for zero error at the
/// start), then slide along +y at 20 mm/s to y = 0.20 m over the polymer
/// plate (μ = 0.3). Returns (y, f_z, K_z of eq. 12, 1/C_zz) every 80 ms of
/// the stroke.
fn stroke(mode: Mode, mapping: Mapping) -> Vec<(f64, f64, f64, f64)> {
    let s = setup(0.0);
    let icfg = inner_cfg(&s, mode, mapping);
    let kff = czz(&icfg, &s, &s.q0);
    let mut cell = cell(&s, icfg, ur3::STROKE_Z, Material { friction: 0.0, ..Material::POLYMER });
    let mut law = law(mode, Law::Pff, kff);
    let speed = 0.02;
    let mut out = Vec::new();
    for k in 0..1750 {
        let t = (k as f64 - 250.0).max(0.0) * PERIOD;
        let y = (speed * t).min(0.20);
        let moving = k >= 250 && y < 0.20;
        let twist = Vector6::new(0.0, if moving { speed } else { 0.0 }, 0.0, 0.0, 0.0, 0.0);
        let plan = ur3::stroke_pose(y, ur3::STROKE_Z);
        let f = tick(&mut cell, &mut law, mode, &plan, &twist, 0.0, 0.0);
        if k >= 250 && k % 10 == 0 {
            let q = cell.arm().link_position();
            let (kz, keff) = stiffness_z(&s, &icfg, &q);
            out.push((cell.arm().tcp_pose().translation.y, f, kz, keff));
        }
    }
    out
}

/// Pérez-Ubeda et al. 2020 Fig. 7 and 8: along the lateral stroke eq. 12's `K_z` falls
/// towards the end, and with the incremental position loop by Jacobian
/// inverse (whose active stiffness is `α K_x`) the force follows it down;
/// with the velocity loop by Jacobian transpose it stays at `f_d`.
#[test]
fn force_along_the_stroke_follows_the_stiffness_only_for_the_jacobian_inverse() {
    let jinv = stroke(Mode::IncrementalPosition, Mapping::JacobianInverse);
    let jt = stroke(Mode::Velocity, Mapping::JacobianTranspose);
    println!("   y [m]   K_z eq.12 [N/m]   1/C_zz J^-1 [N/m]   f_z J^-1 inc [N]   f_z J^T vel [N]");
    for (a, b) in jinv.iter().zip(&jt).step_by(10) {
        println!("  {:+.3}   {:10.0}        {:8.1}            {:8.3}          {:8.3}", a.0, a.2, a.3, a.1, b.1);
    }
    let range = |v: &[(f64, f64, f64, f64)], i: usize| {
        let it = v.iter().map(|r| match i {
            1 => r.1,
            2 => r.2,
            _ => r.3,
        });
        (it.clone().fold(f64::MAX, f64::min), it.fold(f64::MIN, f64::max))
    };
    let (kz_min, kz_max) = range(&jinv, 2);
    let (ke_min, ke_max) = range(&jinv, 3);
    let (fi_min, fi_max) = range(&jinv, 1);
    let (ft_min, ft_max) = range(&jt, 1);
    let _ = (fi_min, fi_max);
    println!("K_z {kz_min:.0}..{kz_max:.0} N/m; 1/C_zz {ke_min:.0}..{ke_max:.0} N/m");
    println!("f_z J^-1 incremental {fi_min:.3}..{fi_max:.3} N; J^T velocity {ft_min:.3}..{ft_max:.3} N");
    // The stroke reaches its end, and K_z falls there by more than 20 %.
    assert!(jinv.last().unwrap().0 > 0.19 && jt.last().unwrap().0 > 0.19);
    assert!((kz_max - kz_min) / kz_max > 0.20);
    // Jacobian inverse: the force magnitude falls by more than 5 % towards
    // the end of the stroke; at rest there (the last sample) by what the
    // derivation predicts from the loop's compliance at the poses reached,
    // f = (K_pf + K_ff)/(K_pf + C_zz(q)) f_d. (While sliding, the damping
    // term −J⁻ᵀ K_dq J⁻¹ ẋ adds its coupled z component.)
    let (y0, f0, _, k0) = jinv[0];
    let (y1, f1, _, k1) = *jinv.last().unwrap();
    let predicted = (KPF_POSITION + 1.0 / k0) / (KPF_POSITION + 1.0 / k1);
    println!(
        "J^-1 incremental: f {f0:.3} N at y = {y0:.3} m -> {f1:.3} N at y = {y1:.3} m ({:.1} %), predicted ratio {predicted:.4}, simulated {:.4}",
        100.0 * (f1 - f0) / f0,
        f1 / f0
    );
    assert!((f0 - f1) / f0 > 0.05, "J^-1 drift: {f0} -> {f1}");
    assert!((f1 / f0 - predicted).abs() < 0.01, "{} vs {predicted}", f1 / f0);
    // Jacobian transpose velocity loop: sliding at constant speed (10 mm
    // past the start, 10 mm before the end: the start and stop of the
    // lateral motion shake the force by up to 0.6 N), within 2 % of f_d.
    let sliding: Vec<f64> = jt.iter().filter(|r| r.0 > 0.01 && r.0 < 0.19).map(|r| r.1).collect();
    let lo = sliding.iter().cloned().fold(f64::MAX, f64::min);
    let hi = sliding.iter().cloned().fold(f64::MIN, f64::max);
    println!("J^T velocity while sliding: {lo:.4}..{hi:.4} N");
    assert!(hi - lo < 0.02 * F_D.abs() && (hi - F_D).abs() < 0.02 * F_D.abs() && (lo - F_D).abs() < 0.02 * F_D.abs());
}
