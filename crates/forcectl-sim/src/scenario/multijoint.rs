//! Nemec & Zlajpah 1994 §2.2: the multi-joint force loop against the
//! single-joint design. The loop is designed for one joint of the RIKO-like
//! arm (the contact stiffness mapped to the joint by eq. 13) and then closed
//! along the tool's normal of the whole arm in the deburring cell
//! ([`deburr`](super::deburr)) with the same loop gain (eq. 14–15).

use forcectl::timing::TimingConfig;
use forcectl::validate::Check;
use forcectl::{ConditionerConfig, ControllerInput, ForceController, ForceControllerConfig, GuardConfig};
use forcectl::{ConfigError, IncrementalPi, IncrementalPiConfig, OutputLimits, Rule, Selection};
use forcectl_model::{Arm, IkError};
use nalgebra::{Matrix6, SVector, Translation3, Vector1, Vector3};

use super::deburr::{CellError, DeburrCell, DeburrConfig};
use crate::design::DiscreteTf;
use crate::env::edge::EdgeProfile;
use crate::metrics::{StepMetrics, StepSpec, step_metrics};
use crate::plant::TfPlant;
use crate::robot::riko::ServoDesign;
use crate::sensor::ForceSensorConfig;
use crate::trace::Trace;

const CHECK: Check = Check::new("MultiJointConfig");

/// A force step along the tool's normal on the multi-joint arm against the
/// single-joint design of Nemec & Zlajpah 1994 §2.1–2.2 ([`multijoint_step`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MultiJointConfig {
    /// The force step, N (from 0: the tool rests on the edge, touching).
    pub force: f64,
    /// Time of the step, s.
    pub at_s: f64,
    /// Simulated time, s.
    pub duration_s: f64,
    /// The PI zero ξ.
    pub xi: f64,
    /// The damping ratio the single joint is designed for.
    pub zeta: f64,
    /// The joint of the single-joint design (0-based; Nemec & Zlajpah's is the third).
    pub joint: usize,
}

impl Default for MultiJointConfig {
    /// A 20 N step at 0.1 s (2 mm of the wrist's compliance: small motion,
    /// low speed), 1.5 s, ξ = 0.8, ζ = 0.5, joint 3.
    fn default() -> Self {
        Self { force: 20.0, at_s: 0.1, duration_s: 1.5, xi: 0.8, zeta: 0.5, joint: 2 }
    }
}

/// What [`multijoint_step`] found.
#[derive(Clone, Debug)]
pub struct MultiJointResult {
    /// Nemec & Zlajpah 1994 eq. 13: the joint stiffness matrix `K_sq = Jᵀ K_sc J` at
    /// location 1, `K_sc` the contact's stiffness along the tool's normal,
    /// N m/rad.
    pub k_sq: Matrix6<f64>,
    /// The servo's position gains `K_p,i`, N m/rad.
    pub servo_kp: SVector<f64, 6>,
    /// The link inertias `M_i` at the working pose, kg m².
    pub link_inertia: SVector<f64, 6>,
    /// The motor inertias through the gears `B_i = n_i² J_m,i`, kg m².
    pub motor_inertia: SVector<f64, 6>,
    /// The contact stiffness along the normal `K_se`, N/m.
    pub k_se: f64,
    /// The single-joint design: joint `joint` with `K_sq,jj` as its
    /// contact stiffness (Nemec & Zlajpah 1994 eq. 4 and 13 mapped to the joint).
    pub single: ServoDesign,
    /// The loop gain of that design, `K_0 = K_f K_sq,jj`, used by the
    /// Cartesian loop as `K_f = K_0 / K_se` (Nemec & Zlajpah 1994 eq. 14–15).
    pub loop_gain: f64,
    /// The contact over the servo stiffness along the normal at the tool
    /// (the Cartesian counterpart of the joint's `ρ`).
    pub cartesian_rho: f64,
    /// The single-joint design's closed-loop step (the discrete model the
    /// root locus is drawn on), N: `time_s`, `force_n`.
    pub single_trace: Trace,
    /// The multi-joint arm's step, N: `time_s`, `force_n` (measured),
    /// `true_force_n`.
    pub multi_trace: Trace,
    /// Step metrics of the two.
    pub single_step: StepMetrics,
    /// Step metrics of the multi-joint arm.
    pub multi_step: StepMetrics,
    /// The single-joint design model with the arm's whole compliance along
    /// the normal, `ρ = Σ_i K_sq,ii / K_p,i` (the contact couples the joints:
    /// every joint yields under it), same gain: `time_s`, `force_n`.
    pub coupled_trace: Trace,
    /// Its step metrics.
    pub coupled_step: StepMetrics,
}

impl MultiJointResult {
    /// `|K_ij| / √(K_ii K_jj)` for `i ≠ j` (1 for joints the contact couples
    /// fully), the largest.
    pub fn largest_coupling(&self) -> f64 {
        let k = &self.k_sq;
        let mut worst = 0.0f64;
        for i in 0..6 {
            for j in 0..6 {
                let d = (k[(i, i)] * k[(j, j)]).sqrt();
                if i != j && d > 1e-9 * k.norm() {
                    worst = worst.max(k[(i, j)].abs() / d);
                }
            }
        }
        worst
    }

    /// Per joint, the contact's joint stiffness against the servo's,
    /// `K_sq,ii / K_p,i` (the weight of eq. 13's last term).
    pub fn relative_to_servo(&self) -> SVector<f64, 6> {
        SVector::from_fn(|i, _| self.k_sq[(i, i)] / self.servo_kp[i])
    }
}

/// Errors of [`multijoint_step`].
#[derive(Debug, thiserror::Error)]
pub enum MultiJointError {
    /// The cell.
    #[error("{0}")]
    Cell(#[from] CellError),
    /// The design.
    #[error("{0}")]
    Design(#[from] crate::design::DesignError),
    /// A block refused its configuration.
    #[error("{0}")]
    Config(#[from] ConfigError),
    /// A commanded pose out of reach.
    #[error("{0}")]
    Reach(#[from] IkError),
}

/// Nemec & Zlajpah 1994 §2.2 on the RIKO-like arm: the force loop designed
/// for one joint (the root locus of §2.1 on [`RikoServo::loop_tf`](crate::robot::riko::RikoServo::loop_tf), the
/// contact stiffness mapped to the joint by eq. 13, `K_sq,jj`), then used for
/// the whole arm along the tool's normal with the same loop gain (eq. 14–15:
/// `K_f K_se = K_0`), a force step from touching, an ideal sensor. Returns
/// eq. 13's matrix at the working pose, both step responses and their
/// metrics.
pub fn multijoint_step(arm: &Arm<6>, cfg: &MultiJointConfig) -> Result<MultiJointResult, MultiJointError> {
    let deburr = DeburrConfig {
        profile: EdgeProfile::flat(-0.03, 0.22),
        sensor: ForceSensorConfig::ideal(1_000_000),
        ..DeburrConfig::default()
    };
    let mut cell = DeburrCell::new(arm, &deburr)?;
    cell.rest_at_location();
    let (servo, timing) = (deburr.servo, deburr.timing);
    let k_se = cell.robot.cell().env().inner().stiffness();
    let q = cell.location_joints;
    let chain = cell.tool_chain();
    let normal = cell.location.rotation * Vector3::y();
    let mut k_sc = Matrix6::zeros();
    k_sc.fixed_view_mut::<3, 3>(0, 0).copy_from(&(normal * normal.transpose() * k_se));
    let k_sq = forcectl_model::stiffness::joint_stiffness(&chain.jacobian(&q), &k_sc);
    let inertia = cell.rigid_inertia();
    let servo_kp = inertia * (servo.omega * servo.omega);
    let j = cfg.joint.min(5);
    let k_q = k_sq[(j, j)];
    let single = ServoDesign::new(&servo, &timing, k_q, k_q / servo_kp[j], cfg.xi, cfg.zeta)?;
    let loop_gain = single.loop_gain();
    let cartesian_rho = k_se / servo.stiffness_along(&chain, &q, &inertia, &normal);
    let step = StepPlan::new(cfg, &timing);
    let single_trace = step.design_model(&servo.loop_tf(&timing, single.rho), k_q, single.gain)?;
    let coupled_trace = step.design_model(&servo.loop_tf(&timing, cartesian_rho), k_q, single.gain)?;
    let multi_trace = step.on_arm(&mut cell, loop_gain / k_se)?;
    let metrics = |tr: &Trace| step.metrics(tr);
    let arm_cfg = cell.robot.cell().arm().config();
    Ok(MultiJointResult {
        k_sq,
        servo_kp,
        link_inertia: arm_cfg.link_inertia,
        motor_inertia: arm_cfg.motor_inertia,
        k_se,
        single,
        loop_gain,
        cartesian_rho,
        single_step: metrics(&single_trace)?,
        multi_step: metrics(&multi_trace)?,
        coupled_step: metrics(&coupled_trace)?,
        coupled_trace,
        single_trace,
        multi_trace,
    })
}

/// The force step of [`multijoint_step`] at the main period: its reference
/// per tick, the PI's limits and the step metrics.
struct StepPlan<'a> {
    cfg: &'a MultiJointConfig,
    period: f64,
    ticks: usize,
    limits: OutputLimits<f64, 1>,
}

impl<'a> StepPlan<'a> {
    fn new(cfg: &'a MultiJointConfig, timing: &TimingConfig) -> Self {
        let period = timing.main_period_ns as f64 * 1e-9;
        let ticks = (cfg.duration_s / period).round() as usize;
        let limits = OutputLimits { max: Vector1::new(1.0), max_rate: Vector1::new(10.0), period };
        Self { cfg, period, ticks, limits }
    }

    /// The force reference at tick `k`, N.
    fn force_ref(&self, k: usize) -> f64 {
        if k as f64 * self.period >= self.cfg.at_s - 1e-9 { self.cfg.force } else { 0.0 }
    }

    /// The incremental PI of gain `gain` and the configured zero.
    fn pi(&self, gain: f64) -> Result<IncrementalPi<f64, 1>, ConfigError> {
        IncrementalPi::new(IncrementalPiConfig {
            gain: Vector1::new(gain),
            xi: Vector1::new(self.cfg.xi),
            limits: self.limits,
        })
    }

    /// The single-joint design model: plant `tf`, PI of gain `gain`, contact
    /// spring `k_q`, at the main period: `time_s`, `force_n`.
    fn design_model(&self, tf: &DiscreteTf, k_q: f64, gain: f64) -> Result<Trace, ConfigError> {
        let mut plant = TfPlant::from_tf(tf)?;
        let mut pi = self.pi(gain)?;
        let mut trace = Trace::new(&["time_s", "force_n"]);
        for k in 0..self.ticks {
            let f = k_q * plant.output();
            trace.push(&[k as f64 * self.period, f]);
            let u = pi.step(&Vector1::new(self.force_ref(k) - f))[0];
            plant.step(u);
        }
        Ok(trace)
    }

    /// The multi-joint arm: the normal force-controlled by the core's
    /// controller with a PI of gain `gain` (m/N), everything else held:
    /// `time_s`, `force_n` (measured), `true_force_n`.
    fn on_arm(&self, cell: &mut DeburrCell, gain: f64) -> Result<Trace, MultiJointError> {
        let v = Vector1::new;
        let ctl_cfg = ForceControllerConfig {
            conditioner: ConditionerConfig {
                range: v(1e4),
                saturation: v(1e4),
                deadband: v(0.0),
                bias: v(0.0),
                stuck_samples: 0,
            },
            selection: Selection::<1, 1>::new([1])?,
            guard: GuardConfig { max_speed: v(1.0), max_deviation: v(1.0), max_force: v(1e4), period: self.period },
            contact_threshold: v(0.0),
        };
        let mut ctl = ForceController::new(ctl_cfg, self.pi(gain)?)?;
        let frame = cell.location;
        let mut trace = Trace::new(&["time_s", "force_n", "true_force_n"]);
        for k in 0..self.ticks {
            let s = cell.robot.snapshot();
            let x = (frame.inverse() * (s.flange * cell.tool)).translation.y;
            let f = s.channels[0];
            trace.push(&[s.time_ns as f64 * 1e-9, f, cell.true_force().0]);
            let input = ControllerInput {
                raw: v(f),
                gravity: v(0.0),
                force_ref: v(self.force_ref(k)),
                path: v(0.0),
                position: v(x),
                velocity: v(0.0),
            };
            let u = ctl.step(&input).command[0];
            cell.robot.command(&(frame * Translation3::new(0.0, u, 0.0) * cell.tool.inverse()))?;
        }
        Ok(trace)
    }

    /// The step metrics of a trace's `time_s` and `force_n`.
    fn metrics(&self, tr: &Trace) -> Result<StepMetrics, ConfigError> {
        let spec = StepSpec { t0: self.cfg.at_s, initial: 0.0, target: self.cfg.force, band: 0.02 };
        let (t, f) = (tr.column("time_s").unwrap_or_default(), tr.column("force_n").unwrap_or_default());
        step_metrics(t, f, &spec).ok_or(CHECK.error("force", self.cfg.force, Rule::Positive))
    }
}
