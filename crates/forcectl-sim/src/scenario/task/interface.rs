//! How a contact task's command reaches the robot's motion loop: a pose, an
//! increment, a twist, or a twist integrated as UR's `speedl` does.

use forcectl::validate::Check;
use forcectl::{ConfigError, Interval, Rule, TaskHooks};
use nalgebra::{Isometry3, Vector6};

use crate::robot::{Command, InnerLoopConfig, Mapping, Mode, compose};

/// How the task's command reaches the robot's motion loop.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Interface {
    /// [`Mode::AbsolutePosition`]: the command is the target pose, the plan
    /// offset by `R y` ([`Command::Pose`]; Pérez-Ubeda et al. 2020 Fig. 1a, UR `movel` to an
    /// absolute pose).
    Pose,
    /// [`Mode::IncrementalPosition`]: the command is the increment `R y`
    /// from the measured pose ([`Command::Increment`]; Fig. 1b).
    Increment,
    /// [`Mode::Velocity`]: the command is the twist `R y`
    /// ([`Command::Twist`]; Fig. 1c).
    Twist,
    /// A twist integrated by the robot controller into the target of its
    /// absolute position loop ([`Speedl`]), as UR's `speedl` does.
    Speedl(Speedl),
}

impl Interface {
    /// The interface a loop in `mode` takes directly.
    pub fn direct(mode: Mode) -> Self {
        match mode {
            Mode::AbsolutePosition => Interface::Pose,
            Mode::IncrementalPosition => Interface::Increment,
            Mode::Velocity => Interface::Twist,
        }
    }

    /// The loop mode the interface needs.
    pub fn mode(&self) -> Mode {
        match self {
            Interface::Pose | Interface::Speedl(_) => Mode::AbsolutePosition,
            Interface::Increment => Mode::IncrementalPosition,
            Interface::Twist => Mode::Velocity,
        }
    }

    /// A short name for tables and file names.
    pub fn name(&self) -> &'static str {
        match self {
            Interface::Pose => "absolute position",
            Interface::Increment => "incremental position",
            Interface::Twist => "velocity (P)",
            Interface::Speedl(_) => "velocity (PI, speedl)",
        }
    }
}

/// A velocity command integrated by the robot controller: every period
/// the commanded twist `ẋ_d` moves a target pose `x_T` (`x_T ← x_T ⊕ ẋ_d
/// T`, from the measured pose at the start), and the absolute position loop
/// is sent `x_T ⊕ L ẋ_d`, with the lead `L = K_dx K_px⁻¹` per Cartesian
/// axis. With the Jacobian-transpose loop `τ = Jᵀ (K_px e − K_dx ẋ)` this is
/// exactly Pérez-Ubeda et al.'s PI velocity loop, eq. 25 (Cartesian form):
///
/// ```text
/// τ = Jᵀ [ K_dx (ẋ_d − ẋ) + K_px ∫ (ẋ_d − ẋ) dt ]      ∫(ẋ_d − ẋ) dt = x_T − x
/// ```
///
/// with the proportional gain `K_pẋ = K_dx` of the P velocity loop and the
/// integral gain `K_iẋ = K_px`, which acts as an active stiffness (eq. 32;
/// constant for the transpose). Against a surface the integral keeps
/// pushing while `ẋ_d ≠ 0`, so any outer law settles where its output is
/// zero: "if the velocity control is a proportional-integral control, the
/// force error in steady state will be zero" (Pérez-Ubeda et al. 2020 §4.4.3). This is also
/// what UR's `speedl` does: the controller turns the commanded tool speed
/// into position set-points for its joint servos. Translations compose
/// exactly; rotations to first order in `ẋ_d T`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Speedl {
    /// `L = K_dx / K_px` per Cartesian axis, s (0 where `K_px = 0`).
    pub lead: Vector6<f64>,
    target: Option<Isometry3<f64>>,
}

impl Speedl {
    /// For the absolute Jacobian-transpose position loop `cfg`: the lead
    /// from its gains. Errors: `mode`/`mapping` of another loop
    /// ([`Rule::Within`] the one allowed value: 0 = absolute position,
    /// 1 = Jacobian transpose).
    pub fn new(cfg: &InnerLoopConfig<6>) -> Result<Self, ConfigError> {
        let check = Check::new("Speedl");
        if cfg.mode != Mode::AbsolutePosition {
            return Err(check.error("mode", mode_code(cfg.mode), Rule::Within(Interval::closed(0.0, 0.0))));
        }
        if cfg.mapping != Mapping::JacobianTranspose {
            return Err(check.error("mapping", 0.0, Rule::Within(Interval::closed(1.0, 1.0))));
        }
        let lead = Vector6::from_fn(|i, _| {
            let k = cfg.cartesian_gain[i];
            if k > 0.0 { cfg.cartesian_damping[i] / k } else { 0.0 }
        });
        Ok(Self { lead, target: None })
    }

    /// The integrated target `x_T` (`None` before the first command).
    pub fn target(&self) -> Option<&Isometry3<f64>> {
        self.target.as_ref()
    }

    /// The pose command for the twist `twist` (base frame) held over the
    /// next `period` s, the robot at `measured`; advances `x_T`.
    pub fn command(&mut self, twist: &Vector6<f64>, measured: &Isometry3<f64>, period: f64) -> Command {
        let x_t = *self.target.get_or_insert(*measured);
        let pose = compose(&x_t, &self.lead.component_mul(twist));
        self.target = Some(compose(&x_t, &(twist * period)));
        Command::Pose(pose)
    }

    /// Holds the target where it is (a stop): the command without lead.
    pub fn hold(&mut self, measured: &Isometry3<f64>) -> Command {
        Command::Pose(*self.target.get_or_insert(*measured))
    }
}

pub(super) fn mode_code(mode: Mode) -> f64 {
    match mode {
        Mode::AbsolutePosition => 0.0,
        Mode::IncrementalPosition => 1.0,
        Mode::Velocity => 2.0,
    }
}

/// How the robot's interface takes the normal's command while the law is
/// not in charge ([`TaskHooks`]): a pose offset is the target itself (the
/// defaults), an increment the step from the measured offset to the target,
/// a twist the phase's velocity; the other force axes of an increment or a
/// twist follow the path.
#[derive(Clone, Copy, Debug)]
pub(super) enum Form {
    Pose,
    Increment,
    Twist,
}

impl TaskHooks<f64> for Form {
    fn normal_command(&mut self, target: f64, position: f64, velocity: f64) -> f64 {
        match self {
            Form::Pose => target,
            Form::Increment => target - position,
            Form::Twist => velocity,
        }
    }

    fn held_command(&mut self, last: f64, path: f64) -> f64 {
        match self {
            Form::Pose => last,
            Form::Increment | Form::Twist => path,
        }
    }
}

impl Interface {
    /// The path term `x_p` of eq. 1 in the interface's units, from the
    /// deviation `dev = plan ⊖ x` and the plan's twist (task axes): a pose
    /// offset from the plan (0: the plan itself); the increment that reaches
    /// the plan's next pose, `(plan ⊖ x) + ẋ_p T`; the twist
    /// `k_s (plan ⊖ x) + ẋ_p` that servoes the plan with the gain
    /// `servo_gain`.
    pub(super) fn path_term(
        &self,
        dev: &Vector6<f64>,
        plan_twist: &Vector6<f64>,
        period: f64,
        servo_gain: f64,
    ) -> Vector6<f64> {
        match self {
            Interface::Pose => Vector6::zeros(),
            Interface::Increment => -dev + plan_twist * period,
            Interface::Twist | Interface::Speedl(_) => -dev * servo_gain + plan_twist,
        }
    }

    /// The loop's command for the task's command `y` in base axes (`yb`),
    /// with the plan's pose `plan` and the measured pose `x`.
    pub(super) fn command(
        &mut self,
        yb: &Vector6<f64>,
        plan: &Isometry3<f64>,
        x: &Isometry3<f64>,
        period: f64,
    ) -> Command {
        match self {
            Interface::Pose => Command::Pose(compose(plan, yb)),
            Interface::Increment => Command::Increment(*yb),
            Interface::Twist => Command::Twist(*yb),
            Interface::Speedl(s) => s.command(yb, x, period),
        }
    }

    /// A stop, the robot at `x`: its pose held, a zero increment or twist.
    pub(super) fn stop(&mut self, x: &Isometry3<f64>) -> Command {
        match self {
            Interface::Pose => Command::Pose(*x),
            Interface::Increment => Command::Increment(Vector6::zeros()),
            Interface::Twist => Command::Twist(Vector6::zeros()),
            Interface::Speedl(s) => s.hold(x),
        }
    }

    pub(super) fn form(&self) -> Form {
        match self {
            Interface::Pose => Form::Pose,
            Interface::Increment => Form::Increment,
            Interface::Twist | Interface::Speedl(_) => Form::Twist,
        }
    }
}
