//! Per-sample conditioning of a force/torque sensor: fault detection, bias and
//! tool-gravity removal, saturation, deadband.

use nalgebra::SVector;

use crate::Scalar;
use crate::error::{ConfigError, Interval, Rule};
use crate::scalar::all_finite;
use crate::sensor::SensorFault;
use crate::validate::Check;

const CHECK: Check = Check::new("Conditioner");

/// Configuration of a [`Conditioner`], per channel (`M` channels: 6 for a
/// wrench `(Fx, Fy, Fz, Tx, Ty, Tz)`, 3 for Nemec & Zlajpah's wrist sensor).
///
/// Units are the sensor's: N for forces, N m for torques. For the OnRobot
/// HEX-EB165 of Pérez-Ubeda et al. 2020 §5.1 the measuring range is 200 N and 10 N m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ConditionerConfig<T, const M: usize> {
    /// Measuring range: a raw reading with `|x| > range` is an
    /// [`SensorFault::OutOfRange`]. Must be `> 0`.
    pub range: SVector<T, M>,
    /// Saturation: the compensated value is clamped to `[-saturation,
    /// saturation]`. Must satisfy `0 < saturation <= range`.
    pub saturation: SVector<T, M>,
    /// Half-width `d` of the continuous deadband. Must satisfy
    /// `0 <= deadband < saturation`; 0 disables it.
    pub deadband: SVector<T, M>,
    /// Sensor offset removed from every reading, in raw units (normally from
    /// [`BiasCalibration`](crate::sensor::BiasCalibration)). Must satisfy
    /// `|bias| <= range`.
    pub bias: SVector<T, M>,
    /// A channel whose raw reading is bit-identical for this many consecutive
    /// samples is [`SensorFault::Stuck`]; 0 disables the check, otherwise it
    /// must be `>= 2`. Choose it well above the longest run of identical
    /// readings the converter's resolution gives at rest (a 16-bit converter
    /// with noise of a few counts rarely repeats for more than ~10 samples).
    /// One count for all channels: they share the converter and the link.
    pub stuck_samples: u32,
}

/// One conditioned sample: the value a force law may use, and the fault
/// found in the raw sample, if any.
///
/// On a fault, `value` is the last good conditioned value (zero before the
/// first good sample): a faulted sample never reaches the output.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conditioned<T, const M: usize> {
    /// The conditioned value, per channel, in the sensor frame (N, N m).
    pub value: SVector<T, M>,
    /// The fault found in this sample: the first faulted channel in index
    /// order, and on that channel the first of not-finite, out-of-range,
    /// stuck.
    pub fault: Option<SensorFault>,
}

/// Sensor conditioning at the sensor rate (500 Hz for the HEX-EB165, Pérez-Ubeda et al. 2020
/// §5.1, up to 1 kHz). Per channel `i`, for a raw reading `x`:
///
/// ```text
/// fault  :  sequence as the previous sample's -> Stale (step_sequenced only)
///           x not finite                      -> NotFinite
///           |x| > range                       -> OutOfRange
///           x identical for stuck_samples     -> Stuck
/// y1 = x - bias - g                   (bias and tool gravity, Nemec & Zlajpah 1994 §3 CALIBRATE FS)
/// y2 = clamp(y1, -saturation, saturation)
/// y  = sign(y2) max(|y2| - d, 0)      (continuous deadband)
/// ```
///
/// `g` is the wrench the tool's weight puts on the sensor at the current
/// pose, passed by the caller on every step (from
/// [`ToolGravity::wrench`](crate::sensor::ToolGravity::wrench); zero
/// without a tool model). A non-finite `y1` (from a non-finite `g`) is
/// reported as [`SensorFault::NotFinite`].
///
/// **Deadband.** The deadband is continuous (soft-threshold): outside the
/// band the output is shifted towards zero by `d`, so it has no step at
/// `|y| = d` and a force law never sees a jump of `d` when noise crosses the
/// threshold (a hard deadband `y = y2` for `|y2| > d` would inject exactly
/// such steps and can drive a limit cycle around the threshold). The price:
/// outside the band the output reads `d` less than the load, so an
/// integrating law settles at `F_d + d`. Keep `d` at the noise level, well
/// below the force set-point.
///
/// **Faults.** When any channel of a sample is faulted the whole sample is
/// discarded: the output stays at the last good conditioned vector and the
/// fault is reported, so the caller can stop. The stuck counters still run on
/// every channel. The next good sample is conditioned normally (recovery
/// needs no reset). The output is finite and `|value[i]| <= saturation[i] - d[i]`
/// for any input. A sensor whose samples carry a sequence number can also
/// report a dropout (no new sample) at once, through
/// [`step_sequenced`](Self::step_sequenced).
///
/// ```
/// use forcectl::sensor::{Conditioner, ConditionerConfig, SensorFault};
/// use nalgebra::{SVector, Vector3};
/// let cfg = ConditionerConfig {
///     range: Vector3::new(200.0, 200.0, 10.0),
///     saturation: Vector3::new(150.0, 150.0, 8.0),
///     deadband: Vector3::new(0.5, 0.5, 0.0),
///     bias: Vector3::new(2.0, -1.0, 0.1),
///     stuck_samples: 0,
/// };
/// let mut c = Conditioner::<f64, 3>::new(cfg).unwrap();
/// let zero = SVector::zeros();
/// let out = c.step(&Vector3::new(12.0, 300.0, 0.3), &zero);
/// assert_eq!(out.fault, Some(SensorFault::OutOfRange { channel: 1 }));
/// assert_eq!(out.value, Vector3::zeros()); // nothing good seen yet
/// let out = c.step(&Vector3::new(12.0, -181.0, 0.3), &zero);
/// assert_eq!(out.fault, None);
/// // 12 - 2 - 0.5; clamp(-180) = -150, + 0.5; 0.3 - 0.1
/// assert!((out.value - Vector3::new(9.5, -149.5, 0.2)).norm() < 1e-12);
/// ```
#[derive(Clone, Copy, Debug)]
pub struct Conditioner<T, const M: usize> {
    range: SVector<T, M>,
    saturation: SVector<T, M>,
    deadband: SVector<T, M>,
    bias: SVector<T, M>,
    stuck_samples: u32,
    /// Previous raw reading per channel, for the stuck check.
    prev: SVector<T, M>,
    /// Consecutive identical readings per channel (0 before the first).
    run: [u32; M],
    /// The last good conditioned sample.
    last: SVector<T, M>,
    /// Sequence number of the last sample taken by
    /// [`step_sequenced`](Self::step_sequenced) (`None` before the first).
    sequence: Option<u32>,
    /// Consecutive stale samples seen by `step_sequenced`.
    stale: u32,
}

impl<T: Scalar, const M: usize> Conditioner<T, M> {
    /// Validates the configuration; the output starts at zero.
    pub fn new(cfg: ConditionerConfig<T, M>) -> Result<Self, ConfigError> {
        CHECK.each("range", &cfg.range, Rule::Positive)?;
        for i in 0..M {
            let at = |e: ConfigError| e.at_axis(i);
            let s = CHECK.positive("saturation", cfg.saturation[i]).map_err(at)?;
            CHECK.rule("saturation", s, Rule::AtMost(cfg.range[i].to_f64())).map_err(at)?;
            let d = CHECK.non_negative("deadband", cfg.deadband[i]).map_err(at)?;
            if d >= s {
                return Err(CHECK.error("deadband", d.to_f64(), Rule::BelowField("saturation")).at_axis(i));
            }
        }
        Self::check_bias(&cfg.bias, &cfg.range)?;
        if cfg.stuck_samples == 1 {
            return Err(CHECK.error("stuck_samples", 1.0, Rule::AtLeast(2.0)));
        }
        Ok(Self {
            range: cfg.range,
            saturation: cfg.saturation,
            deadband: cfg.deadband,
            bias: cfg.bias,
            stuck_samples: cfg.stuck_samples,
            prev: SVector::zeros(),
            run: [0; M],
            last: SVector::zeros(),
            sequence: None,
            stale: 0,
        })
    }

    fn check_bias(bias: &SVector<T, M>, range: &SVector<T, M>) -> Result<(), ConfigError> {
        for i in 0..M {
            let r = range[i].to_f64();
            CHECK.within("bias", bias[i], Interval::closed(-r, r)).map_err(|e| e.at_axis(i))?;
        }
        Ok(())
    }

    /// Conditions one raw sample; `gravity` is the tool's gravity wrench at
    /// the current pose in the sensor frame (zero without a tool model).
    #[inline]
    pub fn step(&mut self, raw: &SVector<T, M>, gravity: &SVector<T, M>) -> Conditioned<T, M> {
        // Stuck bookkeeping runs on every channel of every sample.
        for i in 0..M {
            let repeat = self.run[i] > 0 && raw[i] == self.prev[i];
            self.run[i] = if repeat { self.run[i].saturating_add(1) } else { 1 };
        }
        self.prev = *raw;
        let y = raw - self.bias - gravity;
        // One test over every channel, without a branch per channel: a finite
        // reading within its range (NaN and ±inf are not), a finite
        // corrected value, not stuck. Which channel failed, and how, is
        // looked up only when one did.
        let mut good = all_finite(y.iter());
        for i in 0..M {
            good &= (raw[i].abs() <= self.range[i]) & !self.stuck(i);
        }
        if !good {
            return Conditioned { value: self.last, fault: self.first_fault(raw, &y) };
        }
        self.last = y.zip_zip_map(&self.saturation, &self.deadband, |y, s, d| {
            let y = if y > s {
                s
            } else if y < -s {
                -s
            } else {
                y
            };
            // `y − d` above the deadband, `y + d` below it, zero within.
            y - if y > d {
                d
            } else if y < -d {
                -d
            } else {
                y
            }
        });
        Conditioned { value: self.last, fault: None }
    }

    /// Whether channel `i < M` has read the same value `stuck_samples` times
    /// in a row (never with the check disabled by 0).
    #[inline(always)]
    fn stuck(&self, i: usize) -> bool {
        self.stuck_samples != 0 && self.run[i] >= self.stuck_samples
    }

    /// The fault of the first failing channel of a sample (raw `raw`,
    /// corrected `y`): not finite, out of range, or stuck, in that order.
    #[cold]
    #[inline(never)]
    fn first_fault(&self, raw: &SVector<T, M>, y: &SVector<T, M>) -> Option<SensorFault> {
        (0..M).find_map(|i| {
            let x = raw[i];
            if !x.finite() || !y[i].finite() {
                Some(SensorFault::NotFinite { channel: i })
            } else if x.abs() > self.range[i] {
                Some(SensorFault::OutOfRange { channel: i })
            } else if self.stuck(i) {
                Some(SensorFault::Stuck { channel: i })
            } else {
                None
            }
        })
    }

    /// Conditions one raw sample that carries the sensor's sequence number
    /// `sequence` (any counter the sensor or its driver advances with every
    /// new sample, e.g. the packet counter of a Net F/T or HEX link;
    /// wrapping is fine).
    ///
    /// A sample whose `sequence` equals the one of the previous call is
    /// **stale**: the sensor delivered nothing new since then (a dropout:
    /// the driver hands out its last sample again). A stale sample is
    /// reported as [`SensorFault::Stale`] on the tick it arrives, the output
    /// stays at the last good value, and nothing else happens: the stuck
    /// counters do not advance (a re-delivered sample is not a reading) and
    /// the sample is not checked further. Any other sequence number (the
    /// next one, or a jump: samples the caller did not read are not a
    /// fault) conditions the sample as [`step`](Self::step) does. The first
    /// call is never stale. [`stale_samples`](Self::stale_samples) counts
    /// the stale samples in a row, for a caller that stops after a dropout
    /// of a given length.
    ///
    /// Without sequence numbers a dropout shows only once the repeated
    /// reading has been identical for `stuck_samples` samples
    /// ([`SensorFault::Stuck`]); with them, on the first repeated one.
    ///
    /// ```
    /// use forcectl::sensor::{Conditioner, ConditionerConfig, SensorFault};
    /// use nalgebra::Vector1;
    /// let v = Vector1::<f64>::new;
    /// let cfg = ConditionerConfig { range: v(200.0), saturation: v(200.0), deadband: v(0.0), bias: v(0.0), stuck_samples: 0 };
    /// let mut c = Conditioner::new(cfg).unwrap();
    /// let g = v(0.0);
    /// assert_eq!(c.step_sequenced(&v(10.0), &g, 7).fault, None);
    /// // The driver hands out sample 7 again: stale, the output holds.
    /// let out = c.step_sequenced(&v(10.0), &g, 7);
    /// assert_eq!((out.fault, out.value[0], c.stale_samples()), (Some(SensorFault::Stale { channel: 0 }), 10.0, 1));
    /// // Samples 8 to 11 were never read: not a fault.
    /// assert_eq!(c.step_sequenced(&v(12.0), &g, 12).fault, None);
    /// assert_eq!(c.stale_samples(), 0);
    /// ```
    #[inline]
    pub fn step_sequenced(&mut self, raw: &SVector<T, M>, gravity: &SVector<T, M>, sequence: u32) -> Conditioned<T, M> {
        if self.sequence == Some(sequence) {
            self.stale = self.stale.saturating_add(1);
            return Conditioned { value: self.last, fault: Some(SensorFault::Stale { channel: 0 }) };
        }
        self.sequence = Some(sequence);
        self.stale = 0;
        self.step(raw, gravity)
    }

    /// Stale samples in a row seen by [`step_sequenced`](Self::step_sequenced)
    /// (0 after a new sample).
    #[inline]
    pub const fn stale_samples(&self) -> u32 {
        self.stale
    }

    /// The last good conditioned value.
    #[inline]
    pub fn output(&self) -> &SVector<T, M> {
        &self.last
    }

    /// The bias removed from every reading.
    pub fn bias(&self) -> &SVector<T, M> {
        &self.bias
    }

    /// Replaces the bias (after a calibration). Refused, leaving the old bias
    /// in place, unless every entry is finite and `|bias| <= range`.
    pub fn set_bias(&mut self, bias: &SVector<T, M>) -> Result<(), ConfigError> {
        Self::check_bias(bias, &self.range)?;
        self.bias = *bias;
        Ok(())
    }

    /// Forgets the history: the stuck counters restart, the output returns
    /// to zero, and the next sample of
    /// [`step_sequenced`](Self::step_sequenced) is not stale whatever its
    /// sequence number.
    pub fn reset(&mut self) {
        self.run = [0; M];
        self.prev = SVector::zeros();
        self.last = SVector::zeros();
        self.sequence = None;
        self.stale = 0;
    }
}
