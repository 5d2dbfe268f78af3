//! The contact task runner on the simulated UR3: the phase sequence of
//! Pérez-Ubeda et al. 2020 §5.3, the PI velocity interface (eq. 25) against the P velocity
//! loop (eq. 55–56), contact loss and re-approach, the emergency stop,
//! configuration errors.

use forcectl::{ConditionerConfig, GuardConfig, OuterLawConfig, OutputLimits, Phase, PhaseConfig, Rule, Selection};
use forcectl_model::Chain;
use forcectl_sim::env::geometry::{Environment, Material, Pad, SurfaceContact, SurfaceContactConfig, Workpiece};
use forcectl_sim::plant::{ArmPlant, ElasticArm, ElasticArmConfig};
use forcectl_sim::robot::{
    Command, InnerLoop, InnerLoopConfig, Mapping, Mode, UR3_CARTESIAN_DAMPING, UR3_CARTESIAN_STIFFNESS, Workcell, ur3,
};
use forcectl_sim::scenario::task::{
    ContactTask, Interface, Line, Outcome, Path, Speedl, StopReason, TASK_COLUMNS, TaskConfig, TaskEventKind,
    TaskFrame, phase_code,
};
use nalgebra::{Isometry3, Point3, SVector, Vector3, Vector6};

const RADIUS: f64 = 0.005;
const T: f64 = 0.008;

/// A plane at `ur3::STROKE_Z` (the ball touching it at the stroke height),
/// lowered by `step` for `y > y_step`.
struct SteppedPlane {
    near: SurfaceContact,
    far: SurfaceContact,
    y_step: f64,
}

fn plane(height: f64) -> SurfaceContact {
    padded_plane(height, None)
}

/// [`plane`] with `pad` between the ball and the plate.
fn padded_plane(height: f64, pad: Option<Pad>) -> SurfaceContact {
    SurfaceContact::new(SurfaceContactConfig {
        workpiece: Workpiece::Plane {
            point: Point3::new(0.0, 0.0, ur3::STROKE_Z - RADIUS + height),
            normal: Vector3::z_axis(),
        },
        material: Material { friction: 0.0, ..Material::POLYMER },
        tool_radius: RADIUS,
        pad,
        slip_speed: 1e-3,
    })
    .unwrap()
}

impl Environment for SteppedPlane {
    fn wrench(&mut self, tcp: &Isometry3<f64>, twist: &Vector6<f64>) -> Vector6<f64> {
        if tcp.translation.y > self.y_step { self.far.wrench(tcp, twist) } else { self.near.wrench(tcp, twist) }
    }
}

/// The UR3 1 mm above the surface: its elastic-arm configuration at that
/// pose, the pose's joints, and its motion loop of `mode` and `mapping`.
fn ur3_at_start(mode: Mode, mapping: Mapping) -> (ElasticArmConfig<6>, SVector<f64, 6>, InnerLoop<6>) {
    let arm = ur3::load().unwrap();
    let q0 = ur3::joints(&arm, &ur3::stroke_pose(0.0, ur3::STROKE_Z + 1e-3), &SVector::from(ur3::STROKE_SEED)).unwrap();
    let cfg = ElasticArmConfig::from_arm(&arm, &q0, 50_000);
    let icfg = InnerLoopConfig::ur3(mode, mapping, &arm.params.stiffness, &cfg.link_inertia, &cfg.motor_inertia);
    (cfg, q0, InnerLoop::new(icfg, arm.chain).unwrap())
}

fn cell(mode: Mode, mapping: Mapping, step: f64, y_step: f64) -> Workcell<SteppedPlane, 6> {
    let (cfg, q0, inner) = ur3_at_start(mode, mapping);
    let mut a = ElasticArm::new(cfg).unwrap();
    a.rest_at(&q0);
    let env = SteppedPlane { near: plane(0.0), far: plane(-step), y_step };
    Workcell::new(a, inner, env, None).unwrap()
}

fn z(v: f64) -> Vector6<f64> {
    Vector6::new(0.0, 0.0, v, 0.0, 0.0, 0.0)
}

/// Pressing down with 5 N along a 20 mm stroke along +y, P law on the
/// normal (u in m/s for a twist), approach at `approach` m/s.
fn config(kp: f64, approach: f64) -> TaskConfig {
    let limits = OutputLimits { max: Vector6::repeat(0.05), max_rate: Vector6::repeat(1.0), period: T };
    let mut phases = PhaseConfig::new(T, approach, 0.005);
    phases.depart_speed = 0.01;
    // Under a P law on an integrating loop the force only tends to 5 N.
    phases.reach_band = 0.1;
    TaskConfig {
        frame: TaskFrame::pressing_down(),
        selection: Selection::new([0, 0, -3, 0, 0, 0]).unwrap(),
        normal: 2,
        force_ref: z(5.0),
        law: OuterLawConfig::p(z(kp), limits),
        conditioner: ConditionerConfig {
            range: Vector6::repeat(200.0),
            saturation: Vector6::repeat(200.0),
            deadband: Vector6::zeros(),
            bias: Vector6::zeros(),
            stuck_samples: 0,
        },
        guard: GuardConfig {
            max_speed: Vector6::repeat(1.0),
            max_deviation: Vector6::repeat(0.05),
            max_force: Vector6::repeat(40.0),
            period: T,
        },
        phases,
        speed: 0.01,
        acceleration: 0.05,
        servo_gain: 0.0,
        dwell_before: 0.5,
        dwell_after: 0.2,
        timeout: 20.0,
        record_stiffness: false,
    }
}

fn stroke(length: f64) -> Line {
    Line::new(ur3::stroke_pose(0.0, ur3::STROKE_Z), ur3::stroke_pose(length, ur3::STROKE_Z))
}

fn speedl_cell(step: f64, y_step: f64) -> (Workcell<SteppedPlane, 6>, Interface) {
    let c = cell(Mode::AbsolutePosition, Mapping::JacobianTranspose, step, y_step);
    let i = Interface::Speedl(Speedl::new(c.inner().config()).unwrap());
    (c, i)
}

#[test]
fn line_and_frame() {
    let l = stroke(0.2);
    assert!((l.length() - 0.2).abs() < 1e-15);
    assert!(
        (l.pose(0.05).translation.vector - ur3::stroke_pose(0.05, ur3::STROKE_Z).translation.vector).norm() < 1e-15
    );
    assert_eq!(l.pose(-1.0), l.start);
    let f = TaskFrame::pressing_down();
    assert!((f.axis(2) - Vector3::new(0.0, 0.0, -1.0)).norm() < 1e-15);
    assert!((f.axis(1) - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-15);
    let v = Vector6::new(1.0, 2.0, 3.0, 4.0, 5.0, 6.0);
    assert!((f.to_task(&v) - Vector6::new(-1.0, 2.0, -3.0, -4.0, 5.0, -6.0)).norm() < 1e-14);
    assert!((f.to_base(&f.to_task(&v)) - v).norm() < 1e-14);
}

/// The speedl interface realises eq. 25 on the absolute Jacobian-transpose
/// loop: its lead is `K_dx/K_px`, and in free space a constant twist is
/// followed without a velocity error once the transient has passed.
#[test]
fn speedl_is_a_pi_velocity_loop() {
    let mut c = cell(Mode::AbsolutePosition, Mapping::JacobianTranspose, 0.0, 1.0);
    let mut s = Speedl::new(c.inner().config()).unwrap();
    for i in 0..6 {
        assert_eq!(s.lead[i], UR3_CARTESIAN_DAMPING[i] / UR3_CARTESIAN_STIFFNESS[i]);
    }
    // Lift off the plane at 5 mm/s (base +z): no contact.
    let twist = Vector6::new(0.0, 0.0, 0.005, 0.0, 0.0, 0.0);
    for _ in 0..500 {
        let x = c.arm().tcp_pose();
        let cmd = s.command(&twist, &x, T);
        c.period(&cmd);
    }
    let v = c.arm().tcp_twist();
    assert!((v[2] - 0.005).abs() < 1e-4, "vz {}", v[2]);
    // The integrated target leads the tool by no more than the transient's lag.
    let gap = s.target().unwrap().translation.z - c.arm().tcp_pose().translation.z;
    assert!(gap.abs() < 5e-4, "{gap}");
    // A loop of another mode or mapping has no speedl.
    let e = Speedl::new(&InnerLoopConfig { mapping: Mapping::JacobianInverse, ..*c.inner().config() }).unwrap_err();
    assert_eq!(e.field, "mapping");
}

/// The whole task of Pérez-Ubeda et al. 2020 §5.3 with the PI velocity interface on a
/// frictionless plane: approach, contact above 1 N, impact at half the
/// proportional gain, tracking once 5 N is reached, the stroke, depart,
/// done. With eq. 25's integral the P law holds 5 N with no steady-state
/// error (the force is within 2 % of 5 N over the stroke).
#[test]
fn phases_of_the_task() {
    let (mut c, iface) = speedl_cell(0.0, 1.0);
    let mut cfg = config(2e-3, 2e-3);
    cfg.phases = PhaseConfig { depart_distance: 0.01, ..cfg.phases };
    let task = ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap();
    let r = task.run(&mut c);
    assert_eq!(r.outcome, Outcome::Completed);
    let phases: Vec<Phase> = r
        .events
        .iter()
        .filter_map(|e| match e.kind {
            TaskEventKind::Phase(p) => Some(p.to),
            _ => None,
        })
        .collect();
    assert_eq!(phases, [Phase::Approach, Phase::Impact, Phase::Tracking, Phase::Depart, Phase::Done]);
    assert_eq!(r.trace.names().collect::<Vec<_>>(), TASK_COLUMNS);
    let t = r.column("time_s");
    assert!((t[1] - t[0] - T).abs() < 1e-12);
    // Contact at the first sample above 1 N; the impact runs at half gain.
    let c_t = r.contact_time().unwrap();
    let k = t.iter().position(|&x| x == c_t).unwrap();
    assert!(r.column("force_n")[k] > 1.0 && r.column("force_n")[k - 1] <= 1.0);
    assert_eq!(r.column("gain_scale")[k], 0.5);
    // The stroke: the path covers 20 mm, the force stays at 5 N.
    let (s0, s1) = r.stroke().unwrap();
    assert!(s1 > s0);
    assert_eq!(*r.column("path_s_m").last().unwrap(), 0.02);
    let m = r.tracking_metrics(1.0).unwrap();
    assert!(m.error_pct < 2.0 && m.std < 0.2, "{m:?}");
    assert_eq!((m.below, m.above), (0, 0));
    // The depart moves the target up by its distance (10 mm), which first
    // relieves the 5 N the target held below the surface: f/k with k the
    // loop's K_px (1000 N/m) in series with the plate and the joints,
    // about 5 mm. The tool rises by the rest.
    let zs = r.column("z_m");
    let pressed = zs[t.iter().position(|&x| x >= s1).unwrap()];
    let rise = zs[zs.len() - 1] - pressed;
    assert!((rise - (0.010 - 5.0 / UR3_CARTESIAN_STIFFNESS[2])).abs() < 5e-4, "{rise}");
    assert_eq!(*r.column("phase").last().unwrap(), phase_code(Phase::Done));
}

/// The P velocity loop (eq. 55) pushes against the surface with
/// `K_pẋ ẋ_d` (eq. 56). The approach at 2 mm/s hits the surface hard enough
/// for a moment above 1 N (the impact), the P law then asks for
/// `K_pẋ K_pf/(1 + K_pẋ K_pf) f_d` = 0.19 N (eq. 59), below the 0.5 N loss
/// threshold: the contact is lost, and the re-approach at `v` = 1 mm/s
/// rests on the surface with `K_pẋ,zz v` = 40 N s/m × 1 mm/s = 0.04 N,
/// below the 1 N contact threshold, for good.
#[test]
fn p_velocity_loop_stalls_on_the_surface() {
    let mut c = cell(Mode::Velocity, Mapping::JacobianTranspose, 0.0, 1.0);
    let mut cfg = config(1e-3, 2e-3);
    cfg.timeout = 4.0;
    let v = cfg.phases.reapproach_speed;
    let task = ContactTask::new(cfg, stroke(0.02), Interface::Twist, &c).unwrap();
    let r = task.run(&mut c);
    assert_eq!(r.outcome, Outcome::Timeout);
    assert_eq!(r.contact_losses(), 1);
    assert_eq!(*r.column("phase").last().unwrap(), phase_code(Phase::Lost));
    assert!(r.stroke().is_none());
    let f = *r.column("true_force_n").last().unwrap();
    let expected = UR3_CARTESIAN_DAMPING[2] * v;
    assert!((f - expected).abs() < 0.05 * expected, "{f} vs {expected}");
}

/// A 1 mm step down in the surface mid-stroke: the contact is lost, the law
/// is frozen while the tool re-approaches at the re-approach speed, and the
/// task resumes tracking on the lower surface.
#[test]
fn contact_loss_and_reapproach() {
    let (mut c, iface) = speedl_cell(1e-3, 0.01);
    let cfg = config(2e-3, 2e-3);
    let reapproach = cfg.phases.reapproach_speed;
    let task = ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap();
    let r = task.run(&mut c);
    assert_eq!(r.outcome, Outcome::Completed);
    assert_eq!(r.contact_losses(), 1);
    let ph = r.column("phase");
    let lost: Vec<usize> = (0..ph.len()).filter(|&i| ph[i] == phase_code(Phase::Lost)).collect();
    assert!(!lost.is_empty());
    let u = r.column("u_n");
    let cmd = r.column("command_n");
    for &i in &lost {
        assert_eq!(u[i], u[lost[0]], "law not frozen");
    }
    // After the first tick (the guard's rate bound), the re-approach speed.
    for &i in &lost[1..] {
        assert!((cmd[i] - reapproach).abs() < 1e-12);
    }
    // Back in contact after the loss, tracking again, and the stroke ends at 5 N.
    let after = *lost.last().unwrap() + 1;
    assert_eq!(ph[after], phase_code(Phase::Impact));
    // Re-engaged bumplessly: the law takes over the re-approach command as it was.
    assert!((cmd[after] - cmd[after - 1]).abs() < 1e-12, "{} -> {}", cmd[after - 1], cmd[after]);
    assert!((u[after] - cmd[after - 1]).abs() < 1e-12);
    let f = r.column("force_n");
    let end = r.stroke().unwrap().1;
    let k = r.column("time_s").iter().position(|&t| t >= end).unwrap();
    assert!((f[k] - 5.0).abs() < 0.5, "{}", f[k]);
}

/// A force above the guard's limit is an emergency stop: the task aborts,
/// the robot is sent a stop, the outcome says why.
#[test]
fn force_limit_is_an_emergency_stop() {
    let (mut c, iface) = speedl_cell(0.0, 1.0);
    let mut cfg = config(2e-3, 2e-3);
    cfg.guard.max_force = Vector6::repeat(3.0);
    let mut task = ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap();
    let mut last = None;
    for _ in 0..2000 {
        let s = task.step(&mut c);
        if s.outcome != Outcome::Running {
            last = Some(s);
            break;
        }
    }
    let s = last.unwrap();
    assert!(matches!(s.outcome, Outcome::Stopped(StopReason::ForceLimit(_))));
    assert_eq!(s.phase, Phase::Idle);
    // Further periods hold the stop.
    let s2 = task.step(&mut c);
    assert!(matches!(s2.command, Command::Pose(_)));
    let r = task.finish();
    assert!(r.emergency_stop().is_some());
}

#[test]
fn configuration_errors() {
    let (c, iface) = speedl_cell(0.0, 1.0);
    // A twist for an absolute position loop.
    let e = ContactTask::new(config(1e-3, 2e-3), stroke(0.02), Interface::Twist, &c).unwrap_err();
    assert_eq!((e.field, e.value), ("interface", 2.0));
    // The normal must be a force axis.
    let mut cfg = config(1e-3, 2e-3);
    cfg.normal = 1;
    let e = ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap_err();
    assert_eq!((e.field, e.axis, e.value), ("selection.fsel", Some(1), 0.0));
    // Periods must be the robot's.
    let mut cfg = config(1e-3, 2e-3);
    cfg.law.limits.period = 0.01;
    let e = ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap_err();
    assert_eq!(e.field, "law.limits.period");
    assert_eq!(e.rule, Rule::Within(forcectl::Interval::closed(T, T)));
    let mut cfg = config(1e-3, 2e-3);
    cfg.speed = 0.0;
    assert_eq!(ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap_err().field, "speed");
}

/// A second [`ArmPlant`]: the UR3's chain with rigid joints — link and
/// motor one body per joint, of inertia `M + B` and viscous friction
/// `F_q + F_θ`, no gear spring — stepped by semi-implicit Euler,
/// `J q̈ = τ + τ_ext − F q̇`.
struct RigidArm {
    chain: Chain<f64, 6>,
    inertia: SVector<f64, 6>,
    friction: SVector<f64, 6>,
    q: SVector<f64, 6>,
    qd: SVector<f64, 6>,
    step_ns: u64,
    time_ns: u64,
}

impl RigidArm {
    /// The rigid counterpart of `cfg`, at rest at `q`.
    fn new(cfg: &ElasticArmConfig<6>, q: SVector<f64, 6>) -> Self {
        Self {
            chain: cfg.chain,
            inertia: cfg.link_inertia + cfg.motor_inertia,
            friction: cfg.link_friction + cfg.motor_friction,
            q,
            qd: SVector::zeros(),
            step_ns: cfg.step_ns,
            time_ns: 0,
        }
    }
}

impl ArmPlant<6> for RigidArm {
    fn chain(&self) -> &Chain<f64, 6> {
        &self.chain
    }
    fn step_ns(&self) -> u64 {
        self.step_ns
    }
    fn time_ns(&self) -> u64 {
        self.time_ns
    }
    fn link_position(&self) -> SVector<f64, 6> {
        self.q
    }
    fn link_velocity(&self) -> SVector<f64, 6> {
        self.qd
    }
    fn motor_position(&self) -> SVector<f64, 6> {
        self.q
    }
    fn motor_velocity(&self) -> SVector<f64, 6> {
        self.qd
    }
    fn step_external(&mut self, tau: &SVector<f64, 6>, _wrench: &Vector6<f64>, tau_ext: &SVector<f64, 6>) {
        let h = self.step_ns as f64 * 1e-9;
        let qdd = (tau + tau_ext - self.friction.component_mul(&self.qd)).component_div(&self.inertia);
        self.qd += qdd * h;
        self.q += self.qd * h;
        self.time_ns += self.step_ns;
    }
}

/// The same task on another arm plant: [`phases_of_the_task`]'s stroke with
/// the PI velocity interface, on [`RigidArm`] in place of the elastic arm,
/// both pressing through the polishing pad of Pérez-Ubeda et al. 2020 §5.1
/// (`Pad::POLISHING`, 10⁴ N/m: on the bare 10⁶ N/m plate the rigid arm,
/// with no joint springs to soften the impact, bounces off and loses the
/// contact). Eq. 25's integral leaves the P law no steady-state force error
/// (Pérez-Ubeda et al. 2020 §4.4.3), so on both arms the force over the
/// stroke is 5 N within 2 % (measured 0.16 %), through the same phases; the
/// pad is far softer than either arm, so the rigid arm's mean force is the
/// elastic arm's within 0.1 % (measured 2e-6) and the approach meets the
/// surface on the same period. Without joint springs there is no eq. 12
/// stiffness (NaN), while the loop's active stiffness is recorded.
#[test]
fn contact_task_runs_on_another_arm_plant() {
    let run = |rigid: bool| {
        let mut cfg = config(2e-3, 2e-3);
        cfg.phases = PhaseConfig { depart_distance: 0.01, ..cfg.phases };
        cfg.record_stiffness = true;
        let (arm, q0, inner) = ur3_at_start(Mode::AbsolutePosition, Mapping::JacobianTranspose);
        let iface = Interface::Speedl(Speedl::new(inner.config()).unwrap());
        let pad = Some(Pad::POLISHING);
        let env = SteppedPlane { near: padded_plane(0.0, pad), far: padded_plane(0.0, pad), y_step: 1.0 };
        if rigid {
            let mut c = Workcell::new(RigidArm::new(&arm, q0), inner, env, None).unwrap();
            ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap().run(&mut c)
        } else {
            let mut a = ElasticArm::new(arm).unwrap();
            a.rest_at(&q0);
            let mut c = Workcell::new(a, inner, env, None).unwrap();
            ContactTask::new(cfg, stroke(0.02), iface, &c).unwrap().run(&mut c)
        }
    };
    let (elastic, rigid) = (run(false), run(true));
    let phases = |r: &forcectl_sim::scenario::task::TaskResult| -> Vec<Phase> {
        r.events
            .iter()
            .filter_map(|e| match e.kind {
                TaskEventKind::Phase(p) => Some(p.to),
                _ => None,
            })
            .collect()
    };
    assert_eq!(rigid.outcome, Outcome::Completed);
    assert_eq!(phases(&rigid), [Phase::Approach, Phase::Impact, Phase::Tracking, Phase::Depart, Phase::Done]);
    assert_eq!(phases(&rigid), phases(&elastic));
    for r in [&elastic, &rigid] {
        let m = r.tracking_metrics(1.0).unwrap();
        assert!(m.error_pct < 2.0, "{m:?}");
        assert_eq!(*r.column("path_s_m").last().unwrap(), 0.02);
    }
    let mean = |r: &forcectl_sim::scenario::task::TaskResult| r.tracking_metrics(1.0).unwrap().mean;
    let (me, mr) = (mean(&elastic), mean(&rigid));
    assert!((mr - me).abs() < 1e-3 * me, "mean force {mr} N on the rigid arm, {me} N on the elastic arm");
    assert_eq!(rigid.contact_time(), elastic.contact_time());
    assert!(rigid.column("kz_n_per_m").iter().all(|k| k.is_nan()));
    assert!(elastic.column("kz_n_per_m").iter().all(|k| k.is_finite()));
    assert!(rigid.column("active_k_n").iter().all(|k| k.is_finite() && *k > 0.0));
}
