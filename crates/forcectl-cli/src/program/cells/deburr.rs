//! The deburring cell (robot `riko106`): Nemec & Zlajpah 1994 §4's cell
//! ([`forcectl_sim::scenario::deburr`]) as the interpreter sees it.

use forcectl_model::{Arm, IkError};
use forcectl_sim::design::DesignError;
use forcectl_sim::robot::riko::{RikoServo, ServoDesign};
use forcectl_sim::robot::split::Snapshot;
use forcectl_sim::scenario::deburr::{DEBURR_FORCE, DeburrCell, TOOL_LENGTH, WRIST_CHANNELS};
use forcectl_sim::scenario::stiffness::XI;
use nalgebra::{Isometry3, SVector, Vector3};

use super::runner::{CellRun, CellRunError, RecordedCell, run_cell};
use crate::program::{CellSpec, Robot, RunConfig};

impl Robot<WRIST_CHANNELS> for DeburrCell {
    fn period_ns(&self) -> u64 {
        self.robot.timing().main_period_ns
    }

    fn snapshot(&mut self) -> Snapshot<WRIST_CHANNELS> {
        self.robot.snapshot()
    }

    fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), IkError> {
        self.robot.command(flange)
    }

    fn input(&self, n: u8) -> bool {
        DeburrCell::input(self, n)
    }

    fn touching(&self) -> bool {
        self.true_force().1 > 0.0
    }

    fn joint_setpoint(&self) -> SVector<f64, 6> {
        *self.robot.setpoint()
    }
}

/// The approach speed of the deburring cell, m/s: Fig. 8's 10 mm/s along
/// the edge.
pub const DEBURR_APPROACH_SPEED: f64 = 0.010;

/// Force limit of the deburring cell, N (about twice Fig. 8's 70 N).
pub const DEBURR_MAX_FORCE: f64 = 150.0;
/// Torque limit of the deburring cell, N m.
pub const DEBURR_MAX_TORQUE: f64 = 10.0;

/// Contact threshold of the deburring cell, N: Pérez-Ubeda et al.'s 1 N is below the
/// noise of Nemec & Zlajpah's wrist sensor (0.4 N at 1 σ, 0.5 N resolution), so the
/// cell detects contact at 5 N; contact is lost below 2 N, impact ends within
/// 2 N of the reference.
pub const DEBURR_CONTACT_THRESHOLD: f64 = 5.0;

/// What the controller knows of the deburring cell: the RIKO's own tool
/// (its parameter file) before any TCP statement, home, location 1, input 0,
/// the limits, the wrist sensor's range and its noise spread for CALIBRATE
/// FS (4 N and 0.3 N m: the noise's ±4σ plus the resolution).
pub fn deburr_spec(cell: &DeburrCell, arm: &Arm<6>) -> CellSpec<WRIST_CHANNELS> {
    CellSpec {
        robot: arm.params.name.clone(),
        cell: "deburr".into(),
        default_tool: arm.params.tool,
        home: cell.home * cell.tool.inverse(),
        locations: vec![(1, cell.location)],
        signals: vec![0],
        max_force: DEBURR_MAX_FORCE,
        max_torque: DEBURR_MAX_TORQUE,
        sensor_range: SVector::from([300.0, 30.0, 30.0]),
        calibration_spread: SVector::from([4.0, 0.3, 0.3]),
    }
}

/// The controller's tuning for the deburring cell: the loop gain `K_0` of
/// the root-locus design along the edge's normal (ζ = 0.5, ξ =
/// [`XI`], [`ServoDesign`] with the servo's stiffness along the normal at
/// home), the nominal stiffnesses (the wrist sensor's compliance in series
/// with the workpiece along the normal; the tool's length times Fig. 8's
/// 70 N about the torque axes), approach at `approach_speed`.
pub fn deburr_run_config(cell: &DeburrCell, arm: &Arm<6>, approach_speed: f64) -> Result<RunConfig, DesignError> {
    let servo = RikoServo::default();
    let cfg = cell.robot.cell().arm().config();
    let inertia = cfg.link_inertia + cfg.motor_inertia;
    let chain = arm.chain.with_tcp(cell.tool).map_err(|_| DesignError::Config(forcectl_sim_config_error()))?;
    let normal = -(cell.location.rotation * Vector3::y());
    let servo_k = servo.stiffness_along(&chain, &cell.home_joints, &inertia, &normal);
    let contact = cell.robot.cell().env().inner().stiffness();
    let design = ServoDesign::new(&servo, cell.robot.timing(), contact, contact / servo_k, XI, 0.5)?;
    Ok(RunConfig {
        approach_speed,
        approach_limit: 0.05,
        time_limit: 120.0,
        loop_gain: design.loop_gain(),
        xi: XI,
        normal_stiffness: contact,
        torque_stiffness: TOOL_LENGTH * DEBURR_FORCE,
        impact_gain_scale: 0.5,
        contact_threshold: DEBURR_CONTACT_THRESHOLD,
        loss_threshold: 2.0,
        reach_band: 2.0,
        calibration_samples: 50,
        calibration_settle: 30,
    })
}

fn forcectl_sim_config_error() -> forcectl::ConfigError {
    forcectl::validate::Check::new("DeburrCell").error("tool", f64::NAN, forcectl::Rule::Finite)
}

/// Columns of a deburring run's trace ([`run_deburr`]), one row per main
/// tick: `time_s`, `phase` ([`CELL_RUN_PREFIX`](super::CELL_RUN_PREFIX)), `force_n` (the normal
/// force the controller used, pressing positive), `pitch_nm` and `yaw_nm`
/// (the wrist torques it used), `true_force_n` (the true contact force along
/// the tool's pressing axis), `travelled_m` (the tool's end along the edge
/// from location 1).
pub const DEBURR_COLUMNS: [&str; 7] =
    ["time_s", "phase", "force_n", "pitch_nm", "yaw_nm", "true_force_n", "travelled_m"];

impl RecordedCell<WRIST_CHANNELS> for DeburrCell {
    const COLUMNS: [&'static str; 7] = DEBURR_COLUMNS;
    const PERIOD_S: f64 = 0.01;

    fn row(&self, f: &[f64; 6]) -> [f64; 5] {
        [f[1], f[4], f[5], self.true_force().0, self.travelled()]
    }
}

/// Fig. 9's numbers of a deburring run ([`CellRun::fig9`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fig9 {
    /// The metrics (times from the start of tracking).
    pub metrics: forcectl_sim::metrics::Fig9Metrics,
    /// The shape change: when the tool's end entered and left the bump, s
    /// from the start of tracking.
    pub change: (f64, f64),
    /// Standard deviation of the true contact force on the flat, N.
    pub true_std: f64,
}

impl CellRun {
    /// Fig. 9's numbers ([`fig9_metrics`](forcectl_sim::metrics::fig9_metrics)):
    /// the shape change is where the tool's end is on Fig. 9's bump (from
    /// [`FIG9_SHAPE_CHANGE`](forcectl_sim::scenario::deburr::FIG9_SHAPE_CHANGE)`.0`
    /// times 10 mm/s along the edge, for the bump's length), judged with a
    /// margin of 0.5 s on both sides, a recovery band of ±3 N, from 1 s of
    /// tracking on. `None` if the run never tracked or never crossed the bump
    /// (or is not a deburring run: its trace has no [`DEBURR_COLUMNS`]).
    pub fn fig9(&self) -> Option<Fig9> {
        use forcectl_sim::metrics::{Fig9Spec, fig9_metrics};
        use forcectl_sim::scenario::deburr::{DEBURR_SPEED, FIG9_BUMP_LENGTH, FIG9_SHAPE_CHANGE};
        let rows = self.tracking_rows();
        let col = |n: &str| -> Vec<f64> {
            let c = self.trace.column(n).unwrap_or_default();
            rows.iter().map(|&(_, k)| c[k]).collect()
        };
        let t: Vec<f64> = rows.iter().map(|&(t, _)| t).collect();
        let s = col("travelled_m");
        let when = |d: f64| s.iter().position(|&x| x >= d).map(|k| t[k]);
        let start = FIG9_SHAPE_CHANGE.0 * DEBURR_SPEED;
        let change = (when(start)?, when(start + FIG9_BUMP_LENGTH)?);
        let f_true = col("true_force_n");
        let flat: Vec<f64> =
            (0..t.len()).filter(|&k| t[k] >= 1.0 && t[k] < change.0 - 0.5).map(|k| f_true[k]).collect();
        let mean = flat.iter().sum::<f64>() / flat.len().max(1) as f64;
        let true_std = (flat.iter().map(|f| (f - mean).powi(2)).sum::<f64>() / flat.len().max(1) as f64).sqrt();
        let spec = Fig9Spec { f_d: DEBURR_FORCE, change, margin: 0.5, band: 3.0, settle: 1.0 };
        let metrics = fig9_metrics(&t, &col("force_n"), &col("pitch_nm"), &col("yaw_nm"), &spec);
        Some(Fig9 { metrics, change, true_std })
    }
}

/// Runs `source` on the deburring cell built from `cfg` with the cell's
/// tuning ([`deburr_run_config`], approach at 10 mm/s) and records it (for
/// the claims and tests of Nemec & Zlajpah 1994 §4; `forcectl run` logs to MCAP instead).
pub fn run_deburr(source: &str, cfg: &forcectl_sim::scenario::deburr::DeburrConfig) -> Result<CellRun, CellRunError> {
    let arm = forcectl_sim::scenario::deburr::riko_arm().map_err(forcectl_sim::scenario::deburr::CellError::from)?;
    let mut cell = DeburrCell::new(&arm, cfg)?;
    let spec = deburr_spec(&cell, &arm);
    let tuning = deburr_run_config(&cell, &arm, 0.01)?;
    run_cell(source, &mut cell, spec, tuning)
}
