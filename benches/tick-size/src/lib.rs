//! The whole adaptive main tick of BENCHMARKS.md as standalone, non-generic
//! functions, so that their machine code can be measured on its own when
//! the crate is built for the Cortex-M4F (`thumbv7em-none-eabihf`, `f32`):
//!
//! - [`main_tick`]: one main-CPU tick of the 6-axis controller — sensor
//!   conditioning, FSEL routing, the PIV law behind the adaptive gain
//!   (stiffness estimator and `K_f = K_0 / K̂_se`), the hybrid combination,
//!   the guard — and the hand-over of its command to the main → axis link
//!   (delay line and interpolator knot);
//! - [`axis_tick`]: one axis-CPU tick, the interpolated set-point;
//! - [`main_tick_1`] and [`axis_tick_1`]: the same for one axis;
//! - [`task_tick`]: one task tick of the 6-axis controller — the same
//!   blocks with the task phases of the contact normal between the routing
//!   and the law (`TaskController`).
//!
//! Everything the ticks call is inlined into them (the core's step paths
//! are generic and `#[inline]`), so each function's symbol size is the
//! code of its whole tick. `BENCHMARKS.md` gives the commands.

#![no_std]

use forcectl::adapt::Adaptive;
use forcectl::controller::{
    ControllerInput, ControllerOutput, ForceController, ForceControllerConfig, TaskController, TaskControllerConfig,
    TaskInput, TaskOutput,
};
use forcectl::timing::{AxisLink, AxisLinkConfig, SetPoint};
use forcectl::{
    AdaptiveGainConfig, ConditionerConfig, ConfigError, GuardConfig, OuterLaw, OuterLawConfig, OutputLimits,
    PhaseConfig, Selection, StiffnessEstimatorConfig,
};
use nalgebra::SVector;

/// The controller of the 6-axis tick: PIV behind the adaptive gain, six task
/// axes, a six-channel wrench sensor.
pub type Controller<const N: usize> = ForceController<f32, Adaptive<f32, OuterLaw<f32, N>, N>, N, N>;

/// The main → axis link: four set-points of exchange capacity.
pub type Link<const N: usize> = AxisLink<f32, N, 4>;

/// What one tick needs: the controller and the link.
#[derive(Clone, Copy, Debug)]
pub struct Tick<const N: usize> {
    /// The controller.
    pub controller: Controller<N>,
    /// The link to the axis CPU.
    pub link: Link<N>,
}

impl<const N: usize> Tick<N> {
    /// The configuration of the benchmark's tick (`benches/core.rs`), every
    /// axis force controlled.
    pub fn new() -> Result<Self, ConfigError> {
        Ok(Self {
            controller: ForceController::new(config()?, law()?)?,
            link: AxisLink::new(AxisLinkConfig::default())?,
        })
    }
}

/// The law of the ticks: PIV behind the adaptive gain, armed.
fn law<const N: usize>() -> Result<Adaptive<f32, OuterLaw<f32, N>, N>, ConfigError> {
    let v = SVector::<f32, N>::repeat;
    let limits = OutputLimits { max: v(0.05), max_rate: v(0.5), period: 0.01 };
    let piv = OuterLaw::new(OuterLawConfig::piv(v(0.001), v(0.0001), v(0.03), limits))?;
    let est = StiffnessEstimatorConfig::nominal(v(350.0), v(1e-4));
    let gain = AdaptiveGainConfig { k0: v(0.35), gain_min: v(1e-5), gain_max: v(0.01), initial_gain: v(0.001) };
    let mut law = Adaptive::new(piv, est, gain)?;
    law.arm();
    Ok(law)
}

/// The blocks around the law: every axis force controlled.
fn config<const N: usize>() -> Result<ForceControllerConfig<f32, N, N>, ConfigError> {
    let v = SVector::<f32, N>::repeat;
    {
        let cfg = ForceControllerConfig {
            conditioner: ConditionerConfig {
                range: v(200.0),
                saturation: v(150.0),
                deadband: v(0.05),
                bias: v(0.1),
                stuck_samples: 50,
            },
            selection: Selection::new(core::array::from_fn(|i| (i + 1) as i8))?,
            guard: GuardConfig { max_speed: v(0.1), max_deviation: v(1.0), max_force: v(180.0), period: 0.01 },
            contact_threshold: v(1.0),
        };
        Ok(cfg)
    }
}

/// The task controller of the 6-axis task tick: the controller of [`Tick`]
/// with the phases of the contact normal on axis 3 (z).
pub type Task = TaskController<f32, Adaptive<f32, OuterLaw<f32, 6>, 6>, 6, 6>;

/// The task tick's controller: approach at 10 mm/s, depart 10 mm, 10 ms.
pub fn task() -> Result<Task, ConfigError> {
    let phases = PhaseConfig::new(0.01, 0.01, 0.01);
    TaskController::new(TaskControllerConfig { controller: config()?, phases, normal: 2, normal_sign: 1.0 }, law()?)
}

/// One task tick of six axes (a position interface: the core's default hooks).
#[inline(never)]
pub fn task_tick(task: &mut Task, input: &TaskInput<f32, 6, 6>) -> TaskOutput<f32, 6> {
    task.step(input, &mut ())
}

/// One main tick of six axes at time `t_ns`: the controller's step, and its
/// command handed to the axis link.
#[inline(never)]
pub fn main_tick(tick: &mut Tick<6>, t_ns: u64, input: &ControllerInput<f32, 6, 6>) -> ControllerOutput<f32, 6> {
    let out = tick.controller.step(input);
    tick.link.main_tick(t_ns, &SetPoint::at_rest(out.command));
    out
}

/// One axis tick of six axes at time `t_ns`.
#[inline(never)]
pub fn axis_tick(link: &Link<6>, t_ns: u64) -> SetPoint<f32, 6> {
    link.axis_tick(t_ns)
}

/// One main tick of one axis (see [`main_tick`]).
#[inline(never)]
pub fn main_tick_1(tick: &mut Tick<1>, t_ns: u64, input: &ControllerInput<f32, 1, 1>) -> ControllerOutput<f32, 1> {
    let out = tick.controller.step(input);
    tick.link.main_tick(t_ns, &SetPoint::at_rest(out.command));
    out
}

/// One axis tick of one axis.
#[inline(never)]
pub fn axis_tick_1(link: &Link<1>, t_ns: u64) -> SetPoint<f32, 1> {
    link.axis_tick(t_ns)
}
