//! The controller's tuning for a run of a program: approach, limits, the
//! force law's design and the phases' thresholds.

use forcectl::ConfigError;
use forcectl::validate::Check;

/// The controller's tuning.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunConfig {
    /// Speed of the approach to contact along the normal, m/s (at most
    /// MAXSP: the run refuses a faster one).
    pub approach_speed: f64,
    /// Travel along the normal without contact after which an FTRACK
    /// fails, m.
    pub approach_limit: f64,
    /// Longest FTRACK, s.
    pub time_limit: f64,
    /// The loop gain `K_0 = K_f K_se` of the root-locus design (Nemec & Zlajpah 1994
    /// eq. 15: the same for every axis).
    pub loop_gain: f64,
    /// The PI zero `ξ` of eq. 9.
    pub xi: f64,
    /// Nominal sensor-plus-environment stiffness along the normal, N/m.
    pub normal_stiffness: f64,
    /// Nominal torque stiffness of a torque axis, N m/rad.
    pub torque_stiffness: f64,
    /// The impact phase's gain scale (Pérez-Ubeda et al. 2020 §5.3), in (0, 1].
    pub impact_gain_scale: f64,
    /// Contact when the normal force exceeds it, N (Pérez-Ubeda et al. 2020 §5.3: 1 N with
    /// the HEX-EB165; well above the sensor's noise).
    pub contact_threshold: f64,
    /// Contact is lost when the normal force stays below it for three
    /// ticks, N (below the contact threshold).
    pub loss_threshold: f64,
    /// Impact ends when the normal force is within this of its reference, N.
    pub reach_band: f64,
    /// Samples CALIBRATE FS averages.
    pub calibration_samples: u32,
    /// Ticks CALIBRATE FS waits for the arm to come to rest first.
    pub calibration_settle: u32,
}

impl RunConfig {
    /// Checks the tuning for a run at the main period `period_ns`; errors
    /// (block `"RunConfig"`) name the field: `approach_speed`,
    /// `approach_limit`, `time_limit`, `loop_gain`, `normal_stiffness`,
    /// `torque_stiffness` (each `> 0`), `xi` (in `[0, 1]`),
    /// `impact_gain_scale` (in `(0, 1]`), `reach_band` (`>= 0`),
    /// `period_ns` (`> 0`).
    pub fn check(&self, period_ns: u64) -> Result<(), ConfigError> {
        let check = Check::new("RunConfig");
        check.positive("approach_speed", self.approach_speed)?;
        check.positive("approach_limit", self.approach_limit)?;
        check.positive("time_limit", self.time_limit)?;
        check.positive("loop_gain", self.loop_gain)?;
        check.within("xi", self.xi, forcectl::Interval::closed(0.0, 1.0))?;
        check.positive("normal_stiffness", self.normal_stiffness)?;
        check.positive("torque_stiffness", self.torque_stiffness)?;
        check.within("impact_gain_scale", self.impact_gain_scale, forcectl::Interval::open_closed(0.0, 1.0))?;
        check.non_negative("reach_band", self.reach_band)?;
        check.positive("period_ns", period_ns as f64)?;
        Ok(())
    }
}
