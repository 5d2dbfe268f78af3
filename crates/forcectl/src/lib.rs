//! # forcectl — position-based force control, as firmware
//!
//! The part of forcectl that runs on a robot controller: `#![no_std]`, no
//! `alloc`, no panics on the step path, generic over the scalar `T`
//! ([`Scalar`]: `f32` on a Cortex-M4F, `f64` on a PC) and over the axis count
//! `N` (1 for a single joint, 6 for a Cartesian task).
//!
//! The robot's own controller only takes position or velocity commands; an
//! outer force loop turns the force error into such commands (Nemec &
//! Zlajpah 1994, eq. 1–3; Pérez-Ubeda et al. 2020, Fig. 1). Data flow
//! one way through small blocks:
//!
//! ```text
//! sensor → conditioning → force law → adaptation → timing → command
//! ```
//!
//! Every block is a value type with `new(config) -> Result<Self, ConfigError>`
//! (the configuration is checked once, and a [`ConfigError`] names the field,
//! the value and the rule) and an infallible `step`.
//!
//! Dimensions used throughout: `N` axes of the task (joint or Cartesian
//! directions in the tool frame); `M` sensor channels (6 for a wrench).
//! Units: forces in N, torques in N m, positions in rad or m, periods in s,
//! except the split-CPU timing ([`timing`]), which counts integer nanoseconds.

#![no_std]
#![forbid(unsafe_code)]

// Unit tests format messages and compare against std's float maths.
#[cfg(test)]
extern crate std;

mod error;
mod scalar;
pub mod validate;

// The blocks. Data flow through them as sensor → filter → hybrid (routing)
// → law → adapt → hybrid (combination) → guard → timing; `controller`
// composes one main tick from them.
pub mod adapt;
pub mod controller;
pub mod filter;
pub mod guard;
pub mod hybrid;
pub mod law;
pub mod phase;
pub mod sensor;
pub mod timing;

pub use adapt::{Adaptive, AdaptiveGain, AdaptiveGainConfig, Forgetting, StiffnessEstimator, StiffnessEstimatorConfig};
pub use controller::{
    ControllerInput, ControllerOutput, Fault, ForceController, ForceControllerConfig, TaskController,
    TaskControllerConfig, TaskHooks, TaskInput, TaskOutput,
};
pub use error::{ConfigError, Interval, Rule};
pub use law::{
    AdaptableGain, ForceLaw, IncrementalPi, IncrementalPiConfig, LawInput, Limiter, OuterGains, OuterInput, OuterLaw,
    OuterLawConfig, OutputLimits, Saturation, ScaledLaw,
};
pub use scalar::Scalar;

// Task phases of a contact task.
pub use phase::{
    DEFAULT_CONTACT_THRESHOLD, Phase, PhaseCommand, PhaseConfig, PhaseEvent, PhaseFault, PhaseInput, PhaseMachine,
    PhaseOutput, PhaseReason, PhaseSignal,
};

// Sensor conditioning, hybrid selection and task limits.
pub use guard::{Guard, GuardConfig, GuardFault, Guarded};
pub use hybrid::Selection;
pub use sensor::{
    BiasCalibration, BiasCalibrationConfig, Calibration, CalibrationStatus, Conditioned, Conditioner,
    ConditionerConfig, CrossCheck, CrossCheckConfig, Refusal, SensorFault, ToolGravity, ToolGravityConfig,
    ToolIdentification, ToolIdentificationConfig, ToolModel,
};

// Split main/axis timing.
pub use timing::{
    AxisLink, AxisLinkConfig, DelayLine, DelayLineConfig, Interpolator, InterpolatorConfig, KnotVelocity, SetPoint,
    TickFault, TickMonitor, TickMonitorConfig, TimingConfig,
};
