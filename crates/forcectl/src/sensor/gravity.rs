//! Tool-gravity compensation: the wrench the tool's weight puts on a wrist
//! force/torque sensor at a given orientation.

use nalgebra::{Rotation3, SVector, Vector3};

use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::validate::Check;

const CHECK: Check = Check::new("ToolGravity");

/// Standard gravity `g_n` in m/s² (CGPM 1901), the magnitude to use when the
/// local value is not known.
pub const STANDARD_GRAVITY: f64 = 9.806_65;

/// The inertial data of the tool mounted on the sensor, as far as gravity
/// compensation needs it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolModel<T> {
    /// Mass `m` of everything beyond the sensor's measuring plane, in kg.
    pub mass: T,
    /// Centre of mass `c` in the sensor frame, in m, measured from the
    /// sensor's origin (the point about which it reports torques).
    pub com: Vector3<T>,
}

/// Configuration of a [`ToolGravity`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolGravityConfig<T> {
    /// The tool. `mass` must be `>= 0`, `com` finite.
    pub tool: ToolModel<T>,
    /// Gravitational acceleration in the robot's base frame, m/s²; with the
    /// base z axis up, `(0, 0, -STANDARD_GRAVITY)`. Finite, non-zero.
    pub gravity: Vector3<T>,
}

/// The wrench the tool's weight applies to the sensor, in the sensor frame:
///
/// ```text
/// f = R^T m g        (N)
/// τ = c × f          (N m, about the sensor origin)
/// w = (f_x, f_y, f_z, τ_x, τ_y, τ_z)
/// ```
///
/// Frames and signs:
/// - `R` is the orientation of the sensor frame in the base frame: its
///   columns are the sensor axes written in base coordinates, `v_base = R
///   v_sensor`; so `R^T` carries the base-frame weight `m g` into the
///   sensor frame.
/// - `g` is the base-frame gravity vector (pointing down), `c` the centre of
///   mass in the sensor frame.
/// - The sensor is taken to report the wrench the tool applies to it: at
///   rest and out of contact it reads `bias + w`, and in contact `bias + w +
///   F_ext`, where `F_ext` is the wrench the environment applies to the tool
///   (expressed in the sensor frame, torque about the sensor origin). The
///   [`Conditioner`](crate::sensor::Conditioner) subtracts `bias + w` and
///   leaves `F_ext`. A sensor that reports the reaction instead needs its
///   raw reading negated before conditioning.
///
/// This is the "effect of gravity on the sensor and tool" that Nemec & Zlajpah 1994 §3
/// removes with CALIBRATE FS, made pose-dependent so that it stays removed
/// when the tool turns.
///
/// ```
/// use forcectl::sensor::{STANDARD_GRAVITY, ToolGravity, ToolGravityConfig, ToolModel};
/// use nalgebra::{Rotation3, Vector3};
/// let g = STANDARD_GRAVITY;
/// let tool = ToolModel { mass: 1.0, com: Vector3::new(0.0, 0.0, 0.1) };
/// let grav = ToolGravity::new(ToolGravityConfig { tool, gravity: Vector3::new(0.0, 0.0, -g) }).unwrap();
/// // Sensor z axis pointing down (a half-turn about base x): the weight pulls along +z_sensor.
/// let down = Rotation3::from_axis_angle(&Vector3::x_axis(), std::f64::consts::PI);
/// let w = grav.wrench(&down);
/// assert!((w - nalgebra::SVector::<f64, 6>::new(0.0, 0.0, g, 0.0, 0.0, 0.0)).norm() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct ToolGravity<T> {
    tool: ToolModel<T>,
    /// `m g` in the base frame, N.
    weight: Vector3<T>,
}

impl<T: Scalar> ToolGravity<T> {
    /// Validates the tool and the gravity vector.
    pub fn new(cfg: ToolGravityConfig<T>) -> Result<Self, ConfigError> {
        CHECK.non_negative("mass", cfg.tool.mass)?;
        CHECK.each("com", &cfg.tool.com, Rule::Finite)?;
        CHECK.each("gravity", &cfg.gravity, Rule::Finite)?;
        CHECK.positive("gravity", cfg.gravity.norm())?;
        Ok(Self { tool: cfg.tool, weight: cfg.gravity * cfg.tool.mass })
    }

    /// The tool's gravity wrench in the sensor frame at sensor orientation
    /// `orientation` (`R`, sensor in base). A non-finite `R` gives a
    /// non-finite wrench, which the conditioner reports as
    /// [`SensorFault::NotFinite`](crate::sensor::SensorFault::NotFinite).
    #[inline]
    pub fn wrench(&self, orientation: &Rotation3<T>) -> SVector<T, 6> {
        let f = orientation.inverse_transform_vector(&self.weight);
        let t = self.tool.com.cross(&f);
        SVector::<T, 6>::new(f.x, f.y, f.z, t.x, t.y, t.z)
    }

    /// The tool model.
    pub fn tool(&self) -> &ToolModel<T> {
        &self.tool
    }

    /// The tool's weight `m g` in the base frame, N.
    pub fn weight(&self) -> &Vector3<T> {
        &self.weight
    }
}
