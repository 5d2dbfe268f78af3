//! Sensor conditioning: bias and tool-gravity compensation, deadband,
//! saturation, fault detection, calibration.
//!
//! The first stage of the data flow. A wrist force/torque sensor with `M`
//! channels (6 for a wrench `(Fx, Fy, Fz, Tx, Ty, Tz)`, e.g. the OnRobot
//! HEX-EB165 of Pérez-Ubeda et al. 2020 §5.1: 200 N, 10 N m, up to 500 Hz; 3 for Nemec & Zlajpah's
//! wrist sensor) is sampled at its own rate and conditioned before any force
//! law sees it:
//!
//! ```text
//! raw ──► Conditioner ──► value (N, N m, sensor frame) ──► Selection::forces ──► law
//!           ▲    ▲
//!           │    └── ToolGravity::wrench(R)   tool weight at the current pose
//!           └─────── bias                      from BiasCalibration / ToolIdentification
//! ```
//!
//! - [`Conditioner`]: fault detection (not finite, out of range, stuck),
//!   bias and tool-gravity removal, saturation, continuous deadband;
//! - [`ToolGravity`]: the wrench the tool's weight puts on the sensor, `f =
//!   R^T m g`, `τ = c × f`;
//! - [`BiasCalibration`] and [`ToolIdentification`]: CALIBRATE FS of Nemec & Zlajpah 1994
//!   §3, refused while in contact;
//! - [`CrossCheck`]: agreement with an independent force estimate (motor
//!   currents), the check that finds a drifting bias.
//!
//! Conventions, shared by all of them: values are in the sensor frame, in
//! N and N m, torques about the sensor origin; the sensor reports the wrench
//! the tool applies to it, so after compensation the value is the wrench the
//! environment applies to the tool (see [`ToolGravity`] for the frames).

mod calibrate;
mod conditioning;
mod crosscheck;
mod fault;
mod gravity;

pub use calibrate::{
    BiasCalibration, BiasCalibrationConfig, Calibration, CalibrationStatus, MIN_RELATIVE_PIVOT, Refusal,
    ToolIdentification, ToolIdentificationConfig,
};
pub use conditioning::{Conditioned, Conditioner, ConditionerConfig};
pub use crosscheck::{CrossCheck, CrossCheckConfig};
pub use fault::SensorFault;
pub use gravity::{STANDARD_GRAVITY, ToolGravity, ToolGravityConfig, ToolModel};
