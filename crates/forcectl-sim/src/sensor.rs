//! The six-axis force/torque sensor between flange and tool (Pérez-Ubeda et al. 2020 §5.1:
//! OnRobot HEX-EB165, 500 Hz, 200 N and 10 N m range; Nemec & Zlajpah 1994 §4 blames the
//! chattering of its deburring forces on "poor resolution, cross-coupling
//! and noise of the sensor").
//!
//! # Model
//!
//! The sensor measures, in its own frame, the wrench the tool applies to it:
//! the contact wrench passed through the tool plus the tool's weight. With
//! `R` the sensor's orientation in the base frame, `w_c` the contact wrench
//! on the tool referred to the sensor origin (base frame), `m` the tool's
//! mass and `r` its centre of mass in the sensor frame:
//!
//! ```text
//! g_s  = Rᵀ (0, 0, −m g)                                 weight in the sensor frame
//! w    = [Rᵀ f_c ; Rᵀ m_c] + [g_s ; r × g_s]              true wrench, sensor frame
//! y    = sat( quant( C w + b + n ) )                      the reading
//! ```
//!
//! - `C`: the 6×6 cross-coupling (calibration) matrix, near the identity;
//! - `b`: a constant bias (offset), per channel;
//! - `n`: white Gaussian noise, per channel standard deviation, from a
//!   seeded ChaCha8 generator (reproducible for a given seed);
//! - `quant`: rounding to the channel's resolution (`round(v/q) q`; a
//!   resolution of 0 turns it off);
//! - `sat`: clamping to the channel's range `±range`.
//!
//! The sensor samples at its own rate on integer time: sample `k` is taken
//! at `t_k = k · period` (ns, exact) and held until `t_{k+1}`; a read at
//! time `t` returns the latest sample with `t_k <= t` (sample-and-hold). The
//! noise of a sample is drawn once, when it is taken, so a held value does
//! not change between samples.
//!
//! ```
//! use forcectl_sim::sensor::{ForceSensor, ForceSensorConfig};
//! use nalgebra::{UnitQuaternion, Vector6};
//! let mut s = ForceSensor::new(ForceSensorConfig::ideal(2_000_000)).unwrap();
//! let w = Vector6::new(0.0, 0.0, -5.0, 0.0, 0.0, 0.0);
//! assert_eq!(s.read(0, &w, &UnitQuaternion::identity())[2], -5.0);
//! // Held until the next sample at 2 ms.
//! let w2 = Vector6::new(0.0, 0.0, -7.0, 0.0, 0.0, 0.0);
//! assert_eq!(s.read(1_999_999, &w2, &UnitQuaternion::identity())[2], -5.0);
//! assert_eq!(s.read(2_000_000, &w2, &UnitQuaternion::identity())[2], -7.0);
//! ```

use forcectl::validate::Check;
use forcectl::{ConfigError, Rule};
use nalgebra::{Matrix6, UnitQuaternion, Vector3, Vector6};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

const CHECK: Check = Check::new("ForceSensor");

/// Standard gravity, m/s².
pub const GRAVITY: f64 = 9.80665;

/// The HEX-EB165's sampling period: 500 Hz (Pérez-Ubeda et al. 2020 §5.1), ns.
pub const HEX_EB165_PERIOD_NS: u64 = 2_000_000;

/// Configuration of a [`ForceSensor`]. Channels are `[F_x, F_y, F_z, T_x,
/// T_y, T_z]` in the sensor frame, N and N m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceSensorConfig {
    /// Sampling period, ns (> 0).
    pub period_ns: u64,
    /// Noise standard deviation per channel (≥ 0).
    pub noise_std: Vector6<f64>,
    /// Resolution (quantisation step) per channel (≥ 0; 0: none).
    pub resolution: Vector6<f64>,
    /// Constant bias per channel (finite).
    pub bias: Vector6<f64>,
    /// Range per channel: readings are clamped to `±range` (> 0).
    pub range: Vector6<f64>,
    /// Cross-coupling matrix `C` (finite).
    pub coupling: Matrix6<f64>,
    /// Tool mass below the sensor, kg (≥ 0).
    pub tool_mass: f64,
    /// Tool centre of mass in the sensor frame, m (finite).
    pub tool_com: Vector3<f64>,
    /// Seed of the noise generator.
    pub seed: u64,
}

impl ForceSensorConfig {
    /// A perfect sensor sampling every `period_ns`: no noise, resolution,
    /// bias, coupling or weight, and an unlimited range.
    pub fn ideal(period_ns: u64) -> Self {
        Self {
            period_ns,
            noise_std: Vector6::zeros(),
            resolution: Vector6::zeros(),
            bias: Vector6::zeros(),
            range: Vector6::repeat(f64::MAX),
            coupling: Matrix6::identity(),
            tool_mass: 0.0,
            tool_com: Vector3::zeros(),
            seed: 0,
        }
    }

    /// A HEX-EB165-like sensor: 500 Hz, range 200 N and 10 N m (Pérez-Ubeda et al. 2020 §5.1).
    /// ASSUMED (no datasheet values in the papers): noise 0.1 N and
    /// 5 mN m (1 σ), resolution 0.05 N and 2 mN m, no bias, no coupling, no
    /// tool. Change the fields for a particular unit and tool.
    pub fn hex_eb165(seed: u64) -> Self {
        Self {
            period_ns: HEX_EB165_PERIOD_NS,
            noise_std: Vector6::new(0.1, 0.1, 0.1, 0.005, 0.005, 0.005),
            resolution: Vector6::new(0.05, 0.05, 0.05, 0.002, 0.002, 0.002),
            bias: Vector6::zeros(),
            range: Vector6::new(200.0, 200.0, 200.0, 10.0, 10.0, 10.0),
            coupling: Matrix6::identity(),
            tool_mass: 0.0,
            tool_com: Vector3::zeros(),
            seed,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), ConfigError> {
        CHECK.positive("period_ns", self.period_ns as f64)?;
        CHECK.each("noise_std", &self.noise_std, Rule::NonNegative)?;
        CHECK.each("resolution", &self.resolution, Rule::NonNegative)?;
        CHECK.each("bias", &self.bias, Rule::Finite)?;
        CHECK.each("range", &self.range, Rule::Positive)?;
        for (i, v) in self.coupling.iter().enumerate() {
            CHECK.finite("coupling", *v).map_err(|e| e.at_axis(i))?;
        }
        CHECK.non_negative("tool_mass", self.tool_mass)?;
        CHECK.each("tool_com", &self.tool_com, Rule::Finite)?;
        Ok(())
    }
}

/// The force sensor (see the [module docs](self)).
#[derive(Clone, Debug)]
pub struct ForceSensor {
    cfg: ForceSensorConfig,
    rng: ChaCha8Rng,
    next_ns: u64,
    held: Vector6<f64>,
    samples: u64,
}

impl ForceSensor {
    /// Validates and starts with no sample taken (the first read takes one).
    pub fn new(cfg: ForceSensorConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        Ok(Self { cfg, rng: ChaCha8Rng::seed_from_u64(cfg.seed), next_ns: 0, held: Vector6::zeros(), samples: 0 })
    }

    /// The configuration.
    pub fn config(&self) -> &ForceSensorConfig {
        &self.cfg
    }

    /// Samples taken so far.
    pub fn samples(&self) -> u64 {
        self.samples
    }

    /// The tool's weight as the sensor sees it at orientation `rotation`
    /// (sensor frame in the base frame): `[g_s ; r × g_s]`.
    pub fn tool_weight(&self, rotation: &UnitQuaternion<f64>) -> Vector6<f64> {
        let g = rotation.inverse() * Vector3::new(0.0, 0.0, -self.cfg.tool_mass * GRAVITY);
        let m = self.cfg.tool_com.cross(&g);
        Vector6::new(g.x, g.y, g.z, m.x, m.y, m.z)
    }

    /// The reading at time `time_ns` (non-decreasing between calls) of the
    /// contact wrench `contact` on the tool (base frame, moment about the
    /// sensor origin) with the sensor at orientation `rotation`. Takes a new
    /// sample when one is due, else returns the held one.
    pub fn read(&mut self, time_ns: u64, contact: &Vector6<f64>, rotation: &UnitQuaternion<f64>) -> Vector6<f64> {
        if time_ns >= self.next_ns {
            self.held = self.measure(contact, rotation);
            self.samples += 1;
            // The latest sampling instant at or before `time_ns`, then the next.
            let p = self.cfg.period_ns;
            self.next_ns = (time_ns / p + 1) * p;
        }
        self.held
    }

    /// One sample of the reading, taken now.
    pub fn measure(&mut self, contact: &Vector6<f64>, rotation: &UnitQuaternion<f64>) -> Vector6<f64> {
        let inv = rotation.inverse();
        let f = inv * Vector3::new(contact[0], contact[1], contact[2]);
        let m = inv * Vector3::new(contact[3], contact[4], contact[5]);
        let w = Vector6::new(f.x, f.y, f.z, m.x, m.y, m.z) + self.tool_weight(rotation);
        let c = &self.cfg;
        let raw = c.coupling * w + c.bias;
        Vector6::from_fn(|i, _| {
            let n: f64 = StandardNormal.sample(&mut self.rng);
            let v = raw[i] + c.noise_std[i] * n;
            let q = c.resolution[i];
            let v = if q > 0.0 { (v / q).round() * q } else { v };
            v.clamp(-c.range[i], c.range[i])
        })
    }
}
