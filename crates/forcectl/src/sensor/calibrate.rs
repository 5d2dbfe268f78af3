//! CALIBRATE FS (Nemec & Zlajpah 1994 §3): the sensor bias from samples taken out of
//! contact, and the identification of the tool's weight and centre of mass.
//!
//! Nemec & Zlajpah 1994 removes "the offset of the sensor and A/D converter, as well as the
//! effect of gravity on the sensor and tool" with CALIBRATE FS, and notes
//! that "during the calibration, the force sensor should not be in contact
//! with the environment". Both calibrations here refuse rather than return a
//! bias spoiled by contact:
//!
//! - [`BiasCalibration`] averages a configured number of samples at one pose,
//!   minus the known tool-gravity wrench at that pose;
//! - [`ToolIdentification`] identifies bias, tool mass and centre of mass
//!   together from samples at several known orientations (linear least
//!   squares on fixed-size normal equations, solved by Cholesky).
//!
//! Both are fed one raw sample per call, together with the fault the
//! [`Conditioner`](crate::sensor::Conditioner) found in it and the caller's
//! contact flag, and both report a [`CalibrationStatus`]. A refusal is
//! final: call `restart` to try again.

use core::fmt;

use nalgebra::{Cholesky, Rotation3, SMatrix, SVector, Vector3};

use crate::Scalar;
use crate::error::{ConfigError, Rule};
use crate::sensor::{SensorFault, ToolModel};
use crate::validate::Check;

const BIAS: Check = Check::new("BiasCalibration");
const IDENT: Check = Check::new("ToolIdentification");

/// The smallest accepted relative Cholesky pivot `L_ii² / A_ii` of the
/// identification's normal matrix `A`. `L_ii² / A_ii` is the squared sine of
/// the angle between regressor column `i` and the span of the columns before
/// it (scale-free). It falls below `1e-3` when the sensor-frame gravity
/// directions of the poses lie within about 5° of each other (three
/// directions 4° apart are refused, 5° apart accepted), and the
/// identification is refused as [`Refusal::NotInformative`]: so close
/// together, the torque noise would reach the centre of mass about
/// `1/sin 5° ≈ 11` times more amplified than with poses 90° apart.
pub const MIN_RELATIVE_PIVOT: f64 = 1e-3;

/// Why a calibration was refused.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Refusal {
    /// The caller reported contact with the environment.
    InContact,
    /// The spread `max - min` of the compensated samples on `channel`
    /// exceeded the configured bound: the tool touched something or moved.
    Spread {
        /// 0-based channel index.
        channel: usize,
    },
    /// A sample was faulted (reported by the conditioner, or not finite).
    Fault(SensorFault),
    /// The tool-gravity load or the orientation passed in was not finite.
    NonFiniteInput,
    /// The orientations do not determine bias, weight and centre of mass
    /// (fewer than three distinct gravity directions in the sensor frame, or
    /// directions too close; see [`MIN_RELATIVE_PIVOT`]).
    NotInformative,
    /// The identified weight is not larger than the force spread bound, so
    /// the centre of mass (torque / weight) is not determined.
    NoToolWeight,
}

impl fmt::Display for Refusal {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Refusal::InContact => f.write_str("calibration refused: the sensor is in contact"),
            Refusal::Spread { channel } => {
                write!(f, "calibration refused: channel {channel} spread beyond its bound (contact or motion)")
            }
            Refusal::Fault(fault) => write!(f, "calibration refused: {fault}"),
            Refusal::NonFiniteInput => f.write_str("calibration refused: the tool load or orientation is not finite"),
            Refusal::NotInformative => {
                f.write_str("calibration refused: the orientations do not determine the tool (need 3 distinct)")
            }
            Refusal::NoToolWeight => f.write_str("calibration refused: no measurable tool weight"),
        }
    }
}

impl core::error::Error for Refusal {}

/// The result of a calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Calibration<T, const M: usize> {
    /// The sensor bias, raw units (N, N m), for
    /// [`Conditioner::set_bias`](crate::sensor::Conditioner::set_bias).
    pub bias: SVector<T, M>,
    /// The identified tool, when the calibration identifies one.
    pub tool: Option<ToolModel<T>>,
}

/// The state of a running calibration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CalibrationStatus<T, const M: usize> {
    /// `have` of `need` samples collected.
    Collecting {
        /// Samples accepted so far.
        have: u32,
        /// Samples needed in all.
        need: u32,
    },
    /// Finished.
    Done(Calibration<T, M>),
    /// Refused; stays refused until `restart`.
    Refused(Refusal),
}

/// Running mean and spread of a vector signal. The mean is accumulated
/// relative to the first sample, which keeps `f32` sums of large, nearly
/// constant readings accurate.
#[derive(Clone, Copy, Debug)]
struct Averager<T, const M: usize> {
    n: u32,
    first: SVector<T, M>,
    sum: SVector<T, M>,
    min: SVector<T, M>,
    max: SVector<T, M>,
}

impl<T: Scalar, const M: usize> Averager<T, M> {
    fn new() -> Self {
        let z = SVector::zeros();
        Self { n: 0, first: z, sum: z, min: z, max: z }
    }

    /// Adds a finite sample; refuses when a channel's spread exceeds its bound.
    fn push(&mut self, x: &SVector<T, M>, max_spread: &SVector<T, M>) -> Result<(), Refusal> {
        if self.n == 0 {
            *self = Self { n: 0, first: *x, sum: SVector::zeros(), min: *x, max: *x };
        }
        for i in 0..M {
            let xi = x[i];
            if xi < self.min[i] {
                self.min[i] = xi;
            }
            if xi > self.max[i] {
                self.max[i] = xi;
            }
            // An overflowing (infinite) spread refuses too.
            let spread = self.max[i] - self.min[i];
            if !spread.finite() || spread > max_spread[i] {
                return Err(Refusal::Spread { channel: i });
            }
            self.sum[i] += xi - self.first[i];
        }
        self.n = self.n.saturating_add(1);
        Ok(())
    }

    /// The mean; only called with `n >= 1`.
    fn mean(&self) -> SVector<T, M> {
        self.first + self.sum / T::of(f64::from(self.n.max(1)))
    }
}

/// The checks common to both calibrations: out of contact, not faulted, finite.
fn admit<T: Scalar, const M: usize>(
    raw: &SVector<T, M>,
    fault: Option<SensorFault>,
    in_contact: bool,
) -> Result<(), Refusal> {
    if in_contact {
        return Err(Refusal::InContact);
    }
    if let Some(f) = fault {
        return Err(Refusal::Fault(f));
    }
    match raw.iter().position(|x| !x.finite()) {
        Some(channel) => Err(Refusal::Fault(SensorFault::NotFinite { channel })),
        None => Ok(()),
    }
}

/// Configuration of a [`BiasCalibration`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BiasCalibrationConfig<T, const M: usize> {
    /// Number of samples averaged, `>= 1` (e.g. 500: one second of the
    /// HEX-EB165 at 500 Hz).
    pub samples: u32,
    /// Largest accepted spread `max - min` of the compensated samples per
    /// channel, `> 0`, in N and N m: a few times the sensor's noise
    /// amplitude. A larger spread means contact or motion.
    pub max_spread: SVector<T, M>,
}

/// The bias of CALIBRATE FS (Nemec & Zlajpah 1994 §3): with the tool out of contact, the
/// mean of `samples` samples of `raw - load`,
///
/// ```text
/// bias = (1/N) Σ_k (raw(k) - w(k))
/// ```
///
/// where `w(k)` is the tool's gravity wrench at the pose of sample `k` (from
/// [`ToolGravity::wrench`](crate::sensor::ToolGravity::wrench); zero when no
/// tool model is given, in which case the tool's weight at the calibration
/// pose is absorbed into the bias, as in Nemec & Zlajpah 1994).
///
/// Refused ([`CalibrationStatus::Refused`]) on the first sample where the
/// caller reports contact, the conditioner reports a fault, the sample or
/// load is not finite, or a channel's spread exceeds `max_spread`.
///
/// ```
/// use forcectl::sensor::{BiasCalibration, BiasCalibrationConfig, CalibrationStatus, Refusal};
/// use nalgebra::Vector3;
/// let cfg = BiasCalibrationConfig { samples: 4, max_spread: Vector3::repeat(0.5) };
/// let mut cal = BiasCalibration::<f64, 3>::new(cfg).unwrap();
/// let load = Vector3::new(0.0, 0.0, 9.8);
/// let mut status = cal.status();
/// for z in [10.0, 10.2, 10.0, 10.2] {
///     status = cal.step(&Vector3::new(1.0, -2.0, z), None, &load, false);
/// }
/// let CalibrationStatus::Done(done) = status else { panic!("{status:?}") };
/// assert!((done.bias - Vector3::new(1.0, -2.0, 0.3)).norm() < 1e-12);
///
/// cal.restart();
/// let status = cal.step(&Vector3::new(1.0, -2.0, 10.0), None, &load, true);
/// assert_eq!(status, CalibrationStatus::Refused(Refusal::InContact));
/// ```
#[derive(Clone, Copy, Debug)]
pub struct BiasCalibration<T, const M: usize> {
    samples: u32,
    max_spread: SVector<T, M>,
    avg: Averager<T, M>,
    status: CalibrationStatus<T, M>,
}

impl<T: Scalar, const M: usize> BiasCalibration<T, M> {
    /// Validates the configuration and starts collecting.
    pub fn new(cfg: BiasCalibrationConfig<T, M>) -> Result<Self, ConfigError> {
        if cfg.samples < 1 {
            return Err(BIAS.error("samples", f64::from(cfg.samples), Rule::AtLeast(1.0)));
        }
        BIAS.each("max_spread", &cfg.max_spread, Rule::Positive)?;
        Ok(Self {
            samples: cfg.samples,
            max_spread: cfg.max_spread,
            avg: Averager::new(),
            status: CalibrationStatus::Collecting { have: 0, need: cfg.samples },
        })
    }

    /// Feeds one raw sample with the conditioner's fault verdict on it, the
    /// tool's gravity wrench `load` at the current pose, and the caller's
    /// contact flag. Once done or refused, further samples are ignored.
    pub fn step(
        &mut self,
        raw: &SVector<T, M>,
        fault: Option<SensorFault>,
        load: &SVector<T, M>,
        in_contact: bool,
    ) -> CalibrationStatus<T, M> {
        if let CalibrationStatus::Collecting { .. } = self.status {
            self.status = match self.collect(raw, fault, load, in_contact) {
                Err(r) => CalibrationStatus::Refused(r),
                Ok(()) if self.avg.n >= self.samples => {
                    CalibrationStatus::Done(Calibration { bias: self.avg.mean(), tool: None })
                }
                Ok(()) => CalibrationStatus::Collecting { have: self.avg.n, need: self.samples },
            };
        }
        self.status
    }

    fn collect(
        &mut self,
        raw: &SVector<T, M>,
        fault: Option<SensorFault>,
        load: &SVector<T, M>,
        in_contact: bool,
    ) -> Result<(), Refusal> {
        admit(raw, fault, in_contact)?;
        let x = raw - load;
        if !x.iter().all(|v| v.finite()) {
            return Err(Refusal::NonFiniteInput);
        }
        self.avg.push(&x, &self.max_spread)
    }

    /// The current status.
    pub fn status(&self) -> CalibrationStatus<T, M> {
        self.status
    }

    /// Discards everything collected and starts again.
    pub fn restart(&mut self) {
        self.avg = Averager::new();
        self.status = CalibrationStatus::Collecting { have: 0, need: self.samples };
    }
}

/// Configuration of a [`ToolIdentification`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ToolIdentificationConfig<T> {
    /// Number of poses (orientations), `>= 3`.
    pub poses: u32,
    /// Samples averaged at each pose, `>= 1`.
    pub samples_per_pose: u32,
    /// Largest accepted spread per channel within one pose, `> 0` (N, N m);
    /// the identified weight must also exceed the largest force-channel bound.
    pub max_spread: SVector<T, 6>,
    /// Gravitational acceleration in the base frame, m/s², finite and
    /// non-zero (see [`ToolGravityConfig::gravity`](crate::sensor::ToolGravityConfig::gravity)).
    pub gravity: Vector3<T>,
}

/// Identification of the sensor bias together with the tool's mass and
/// centre of mass from a 6-axis sensor held still, out of contact, at
/// `poses` known orientations.
///
/// With `u = R^T g/|g|` the gravity direction in the sensor frame, `W =
/// m|g|` the weight and `c` the centre of mass, the model of
/// [`ToolGravity`](crate::sensor::ToolGravity) is linear in `θ = (b_f, W,
/// b_τ, W c)`:
///
/// ```text
/// f = b_f + W u
/// τ = b_τ + c × (W u) = b_τ - [u]× (W c)
/// ```
///
/// Per pose the samples are averaged (`ū`, `ȳ`) and the 6×10 regressor
/// `Φ(ū)` enters the normal equations `(Σ Φᵀ Φ) θ = Σ Φᵀ ȳ`, solved by
/// Cholesky when all poses are in; then `m = W/|g|`, `c = (W c)/W`. Three
/// poses with distinct gravity directions in the sensor frame determine `θ`
/// (e.g. sensor z, x and y axes in turn pointing down); rotations about the
/// vertical do not change `u` and add nothing.
///
/// The poses are fed in order: the caller holds the robot still at a pose
/// and calls `step` for each sample; after `samples_per_pose` samples the pose
/// is complete and the caller moves to the next one (without calling `step`
/// while moving). Refusals are as for [`BiasCalibration`] (per pose for the
/// spread), plus [`Refusal::NotInformative`] and [`Refusal::NoToolWeight`]
/// when the solution is not determined.
#[derive(Clone, Copy, Debug)]
pub struct ToolIdentification<T> {
    poses: u32,
    samples_per_pose: u32,
    max_spread: SVector<T, 6>,
    /// Unit gravity direction in the base frame.
    down: Vector3<T>,
    /// `|g|`, m/s².
    g: T,
    avg: Averager<T, 6>,
    u_sum: Vector3<T>,
    pose: u32,
    ata: SMatrix<T, 10, 10>,
    atb: SVector<T, 10>,
    status: CalibrationStatus<T, 6>,
}

impl<T: Scalar> ToolIdentification<T> {
    /// Validates the configuration and starts collecting at the first pose.
    pub fn new(cfg: ToolIdentificationConfig<T>) -> Result<Self, ConfigError> {
        if cfg.poses < 3 {
            return Err(IDENT.error("poses", f64::from(cfg.poses), Rule::AtLeast(3.0)));
        }
        if cfg.samples_per_pose < 1 {
            return Err(IDENT.error("samples_per_pose", f64::from(cfg.samples_per_pose), Rule::AtLeast(1.0)));
        }
        IDENT.each("max_spread", &cfg.max_spread, Rule::Positive)?;
        IDENT.each("gravity", &cfg.gravity, Rule::Finite)?;
        let g = IDENT.positive("gravity", cfg.gravity.norm())?;
        let mut s = Self {
            poses: cfg.poses,
            samples_per_pose: cfg.samples_per_pose,
            max_spread: cfg.max_spread,
            down: cfg.gravity / g,
            g,
            avg: Averager::new(),
            u_sum: Vector3::zeros(),
            pose: 0,
            ata: SMatrix::zeros(),
            atb: SVector::zeros(),
            status: CalibrationStatus::Collecting { have: 0, need: 0 },
        };
        s.restart();
        Ok(s)
    }

    fn need(&self) -> u32 {
        self.poses.saturating_mul(self.samples_per_pose)
    }

    /// Feeds one raw sample taken at sensor orientation `orientation` (`R`,
    /// sensor in base), with the conditioner's fault verdict and the caller's
    /// contact flag. Once done or refused, further samples are ignored.
    pub fn step(
        &mut self,
        raw: &SVector<T, 6>,
        fault: Option<SensorFault>,
        orientation: &Rotation3<T>,
        in_contact: bool,
    ) -> CalibrationStatus<T, 6> {
        if let CalibrationStatus::Collecting { .. } = self.status {
            self.status = match self.collect(raw, fault, orientation, in_contact) {
                Err(r) => CalibrationStatus::Refused(r),
                Ok(()) => {
                    if self.avg.n >= self.samples_per_pose {
                        self.close_pose();
                    }
                    if self.pose >= self.poses {
                        match self.solve() {
                            Ok(c) => CalibrationStatus::Done(c),
                            Err(r) => CalibrationStatus::Refused(r),
                        }
                    } else {
                        let have = self.pose.saturating_mul(self.samples_per_pose).saturating_add(self.avg.n);
                        CalibrationStatus::Collecting { have, need: self.need() }
                    }
                }
            };
        }
        self.status
    }

    fn collect(
        &mut self,
        raw: &SVector<T, 6>,
        fault: Option<SensorFault>,
        orientation: &Rotation3<T>,
        in_contact: bool,
    ) -> Result<(), Refusal> {
        admit(raw, fault, in_contact)?;
        let u = orientation.inverse_transform_vector(&self.down);
        if !u.iter().all(|v| v.finite()) {
            return Err(Refusal::NonFiniteInput);
        }
        self.avg.push(raw, &self.max_spread)?;
        self.u_sum += u;
        Ok(())
    }

    /// Adds the averaged pose to the normal equations.
    fn close_pose(&mut self) {
        let n = T::of(f64::from(self.avg.n.max(1)));
        let phi = regressor(&(self.u_sum / n));
        self.ata += phi.tr_mul(&phi);
        self.atb += phi.tr_mul(&self.avg.mean());
        self.avg = Averager::new();
        self.u_sum = Vector3::zeros();
        self.pose += 1;
    }

    fn solve(&self) -> Result<Calibration<T, 6>, Refusal> {
        let chol = Cholesky::new(self.ata).ok_or(Refusal::NotInformative)?;
        let l = chol.l_dirty();
        let min_pivot = T::of(MIN_RELATIVE_PIVOT);
        for i in 0..10 {
            let (a, p) = (self.ata[(i, i)], l[(i, i)]);
            if !(a > T::zero() && p * p >= min_pivot * a) {
                return Err(Refusal::NotInformative);
            }
        }
        let th = chol.solve(&self.atb);
        let weight = th[3];
        let floor = self.max_spread[0].max(self.max_spread[1]).max(self.max_spread[2]);
        if !weight.finite() || weight <= floor {
            return Err(Refusal::NoToolWeight);
        }
        let bias = SVector::<T, 6>::new(th[0], th[1], th[2], th[4], th[5], th[6]);
        let com = Vector3::new(th[7], th[8], th[9]) / weight;
        let mass = weight / self.g;
        if !(bias.iter().chain(com.iter()).all(|v| v.finite()) && mass.finite()) {
            return Err(Refusal::NotInformative);
        }
        Ok(Calibration { bias, tool: Some(ToolModel { mass, com }) })
    }

    /// The current status.
    pub fn status(&self) -> CalibrationStatus<T, 6> {
        self.status
    }

    /// Discards everything collected and starts again at the first pose.
    pub fn restart(&mut self) {
        self.avg = Averager::new();
        self.u_sum = Vector3::zeros();
        self.pose = 0;
        self.ata = SMatrix::zeros();
        self.atb = SVector::zeros();
        self.status = CalibrationStatus::Collecting { have: 0, need: self.need() };
    }
}

/// The regressor `Φ(u)` of one pose, `y = Φ(u) θ` with `θ = (b_f, W, b_τ, W c)`:
///
/// ```text
/// [ I  u  0   0     ]
/// [ 0  0  I  -[u]×  ]
/// ```
fn regressor<T: Scalar>(u: &Vector3<T>) -> SMatrix<T, 6, 10> {
    let mut phi = SMatrix::<T, 6, 10>::zeros();
    phi.fixed_view_mut::<3, 3>(0, 0).fill_with_identity();
    phi.fixed_view_mut::<3, 1>(0, 3).copy_from(u);
    phi.fixed_view_mut::<3, 3>(3, 4).fill_with_identity();
    phi.fixed_view_mut::<3, 3>(3, 7).copy_from(&(-u.cross_matrix()));
    phi
}
