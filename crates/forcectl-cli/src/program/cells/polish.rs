//! The polishing cell (robot `ur3`): Pérez-Ubeda et al. 2020 §5.3 and §6.3's polishing set-up
//! ([`forcectl_sim::scenario::ur3::polishing`]) as the interpreter sees it.

use forcectl::DEFAULT_CONTACT_THRESHOLD;
use forcectl_model::{Arm, IkError, pose_error};
use forcectl_sim::env::geometry::{SurfaceContact, series};
use forcectl_sim::robot::split::Snapshot;
use forcectl_sim::robot::{Command, Workcell, ur3};
use forcectl_sim::scenario::ur3::outer::Law;
use forcectl_sim::scenario::ur3::polishing::PolishProtocol;
use forcectl_sim::scenario::ur3::{FORCE_STOP, Loop, PERIOD, RADIUS, Surface, Ur3, Ur3Error, sensor_config};
use nalgebra::{Isometry3, SVector, Vector3};

use super::runner::{CellRun, CellRunError, RecordedCell, run_cell};
use crate::program::{CellSpec, Robot, RunConfig};

/// Channels of the HEX-EB165: `F_x F_y F_z T_x T_y T_z` in the TCP frame.
pub const POLISH_CHANNELS: usize = 6;

/// Height of home above location 1, m (ASSUMED: clear of the plate by more
/// than polishing.rrl's 10 mm approach offset).
pub const POLISH_HOME_HEIGHT: f64 = 0.05;

/// Torque limit of the polishing cell, N m (ASSUMED: half the HEX-EB165's
/// 10 N m range).
pub const POLISH_MAX_TORQUE: f64 = 5.0;

/// The approach speed of the polishing cell, m/s: Pérez-Ubeda et al.'s rule, the impact
/// law's own command at the contact threshold `½ K_pf (F_d − 1 N)`, gives
/// 2 mm/s at 5 N and 4.5 mm/s at 10 N; one speed between the two. From
/// 5 mm/s on, the pad rebounds the tool off the plate at contact (the arm's
/// ~10 kg on the pad's 10 N/mm: a 5 Hz mode damped by a few %), and the
/// FTRACK re-approaches once.
pub const POLISH_APPROACH_SPEED: f64 = 0.003;

/// The polishing cell's set-up.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PolishCellConfig {
    /// The real plate and the pad.
    pub surface: Surface,
    /// Seed of the sensor's noise.
    pub seed: u64,
}

impl Default for PolishCellConfig {
    /// [`PolishProtocol::full`]'s plate with the pad, noise seed 1.
    fn default() -> Self {
        Self { surface: PolishProtocol::full().surface, seed: 1 }
    }
}

/// The UR3 polishing cell of Pérez-Ubeda et al. 2020 §5.3 and §6.3.
///
/// - **Robot**: the UR3 of `models/ur3.*` with its elastic joints, built by
///   [`Ur3::cell`] as for the velocity loop of every Pérez-Ubeda et al. 2020 experiment with
///   force control ([`Loop::Velocity`]): the Jacobian-transpose position
///   loop on the link encoders every 8 ms, `τ = Jᵀ (K_px e − K_dx ẋ)`
///   (Pérez-Ubeda et al. 2020 eq. 37; 1000 N/m, 40 N s/m). The interpreter's TCP pose of
///   each main tick is that loop's target. Its increment per tick is the
///   velocity command of Pérez-Ubeda et al. 2020 Fig. 1c integrated into the target, which
///   is what `speedl` does ([`Speedl`](forcectl_sim::scenario::task::Speedl),
///   Pérez-Ubeda et al. 2020 eq. 25) less its lead `L ẋ_d` (`L = K_dx/K_px` = 40 ms). The lead
///   is a velocity feed-forward. It would turn every step of the commanded
///   velocity into a jump of the target: 0.4 mm when an approach at 10 mm/s
///   meets the plate and the law takes over.
/// - **Tool and sensor**: the ball of radius [`RADIUS`] with the polishing
///   pad ([`Pad::POLISHING`](forcectl_sim::env::geometry::Pad::POLISHING)) 0.10 m below the flange (`models/ur3.toml`'s
///   `[tool]`, the chain's TCP), the HEX-EB165 at the TCP with its six
///   channels in the TCP frame ([`sensor_config`]: 500 Hz, 0.1 N noise,
///   0.1 N resolution). The tool points down, so the plate's push on the
///   tool reads on channel 3 as `−F_z`: polishing.rrl's `FSEL 0 0 -3 0 0 0`.
/// - **Plate**: [`PolishProtocol::full`]'s aluminium plate, 1 mm lower than
///   taught at the stroke's start and falling by 5 mm per metre along +y.
/// - **Locations**: home 50 mm above location 1 ([`POLISH_HOME_HEIGHT`]);
///   location 1 is the TCP on the taught plate at the stroke's start
///   (x = −0.30 m, y = 0, z = 0.10 m, tool down: the tool frame is the
///   base turned by π about x, so the tool's +y is the base's −y and
///   polishing.rrl's first stroke climbs the plate's slope, the second
///   descends it). No digital inputs.
#[derive(Debug)]
pub struct PolishCell {
    cell: Workcell<SurfaceContact, 6>,
    chain: forcectl_model::Chain<f64, 6>,
    /// The tool: the TCP in the flange frame.
    pub tool: Isometry3<f64>,
    /// Location 1: the TCP on the taught plate at the stroke's start.
    pub location: Isometry3<f64>,
    /// Home: the TCP [`POLISH_HOME_HEIGHT`] above location 1.
    pub home: Isometry3<f64>,
    /// The contact stiffness along the normal: the plate and the pad in
    /// series, N/m.
    pub contact_stiffness: f64,
    command: Command,
    setpoint: SVector<f64, 6>,
    time_ns: u64,
    started: bool,
}

impl PolishCell {
    /// The cell of `cfg` on `ur3`, the arm at rest at home, the clock at 0.
    pub fn new(ur3: &Ur3, cfg: &PolishCellConfig) -> Result<Self, Ur3Error> {
        let (mut cell, _) = ur3.cell(Loop::Velocity, &cfg.surface, 0.0, cfg.seed)?;
        let q_home = ur3.joints(0.0, ur3::STROKE_Z + POLISH_HOME_HEIGHT)?;
        cell.arm_mut().rest_at(&q_home);
        cell.sense();
        let home = cell.arm().tcp_pose();
        let contact_stiffness = match cfg.surface.pad {
            Some(p) => series(cfg.surface.material.stiffness, p.stiffness),
            None => cfg.surface.material.stiffness,
        };
        Ok(Self {
            chain: *cell.arm().chain(),
            tool: ur3.arm.params.tool,
            location: ur3::stroke_pose(0.0, ur3::STROKE_Z),
            home,
            contact_stiffness,
            command: Command::Pose(home),
            setpoint: q_home,
            time_ns: 0,
            started: false,
            cell,
        })
    }

    /// The work cell (arm, loop, sensor, plate).
    pub fn workcell(&self) -> &Workcell<SurfaceContact, 6> {
        &self.cell
    }

    /// The TCP's pose (link encoders).
    pub fn tcp_pose(&self) -> Isometry3<f64> {
        self.cell.arm().tcp_pose()
    }

    /// The true contact force along the tool's pressing axis (its +z,
    /// down), N: the plate's push on the tool, positive when pressing.
    pub fn true_force(&self) -> f64 {
        let w = self.cell.wrench();
        -Vector3::new(w[0], w[1], w[2]).dot(&(self.tcp_pose().rotation * Vector3::z()))
    }
}

impl Robot<POLISH_CHANNELS> for PolishCell {
    fn period_ns(&self) -> u64 {
        self.cell.inner().config().period_ns
    }

    /// One robot period with the last command (none before the first
    /// snapshot), then the encoders and the sensor's held sample.
    fn snapshot(&mut self) -> Snapshot<POLISH_CHANNELS> {
        if self.started {
            self.cell.period(&self.command);
            self.time_ns += self.period_ns();
        }
        self.started = true;
        let x = self.tcp_pose();
        Snapshot {
            time_ns: self.time_ns,
            sampled_ns: self.time_ns,
            joints: self.cell.arm().link_position(),
            flange: x * self.tool.inverse(),
            channels: *self.cell.reading(),
        }
    }

    /// `flange · tool` as the position loop's target (see [`PolishCell`]).
    /// A non-finite pose or one at a singular Jacobian is refused.
    fn command(&mut self, flange: &Isometry3<f64>) -> Result<(), IkError> {
        let target = flange * self.tool;
        let measured = self.tcp_pose();
        let q = self.cell.arm().link_position();
        // The joint set-point the target means, to first order (for the log).
        let e = pose_error(&measured, &target);
        let dq = self.chain.jacobian(&q).lu().solve(&e).ok_or(IkError::Singular)?;
        if !dq.iter().all(|v| v.is_finite()) {
            return Err(IkError::Singular);
        }
        self.setpoint = q + dq;
        self.command = Command::Pose(target);
        Ok(())
    }

    fn input(&self, _: u8) -> bool {
        false
    }

    fn touching(&self) -> bool {
        let w = self.cell.wrench();
        Vector3::new(w[0], w[1], w[2]).norm() > 0.0
    }

    fn joint_setpoint(&self) -> SVector<f64, 6> {
        self.setpoint
    }
}

/// What the controller knows of the polishing cell: the UR3's tool (its
/// parameter file), home, location 1, the limits (the force stop of the
/// Pérez-Ubeda et al. 2020 experiments, [`FORCE_STOP`]), the HEX-EB165's range, and its
/// noise spread for CALIBRATE FS per channel: ±4σ of the noise plus the
/// resolution (0.9 N and 0.042 N m).
pub fn polish_spec(cell: &PolishCell, arm: &Arm<6>) -> CellSpec<POLISH_CHANNELS> {
    let sensor = sensor_config(0);
    CellSpec {
        robot: arm.params.name.clone(),
        cell: "polish".into(),
        default_tool: arm.params.tool,
        home: cell.home * cell.tool.inverse(),
        locations: vec![(1, cell.location)],
        signals: vec![],
        max_force: FORCE_STOP,
        max_torque: POLISH_MAX_TORQUE,
        sensor_range: sensor.range,
        calibration_spread: sensor.noise_std * 8.0 + sensor.resolution,
    }
}

/// The controller's tuning for the polishing cell, approach at
/// `approach_speed` (m/s).
///
/// The interpreter's law is Nemec & Zlajpah's incremental PI (eq. 9), not Pérez-Ubeda et al.'s
/// PIV. On the velocity interface its increment per period is the velocity
/// command, `ẋ_d = (K_f/T) (e(k) − ξ e(k−1))`; with `ξ` = 0 it is Pérez-Ubeda et al.'s
/// P velocity law (Table 1) with `K_pf = K_f/T`. The gain is PIV's
/// proportional gain of Table 6, the law of the polishing runs of §6.3:
/// `K_pf` = 0.001 (m/s)/N, so `K_f = K_pf T` and the loop gain `K_0 = K_f
/// K_se` = 0.080 with `K_se` the pad in series with the plate (9980 N/m).
/// The force then follows the command through the loop's target and its
/// stiffness `K_px` = 1000 N/m in series with the contact: a first
/// order loop with the time constant `1/(K_pf k)` = 1.1 s (`k` = 909 N/m),
/// far below the 5 Hz mode of the arm on the pad, and zero steady-state
/// error on a level plate (the target integrates the velocity command, as
/// Pérez-Ubeda et al. 2020 §4.4.3's PI velocity loop does).
/// PIV's integral (its zero at `K_if/K_pf` = 0.1 rad/s, a 10 s time
/// constant, which polishing.rrl's strokes of 10 s barely reach) and its
/// velocity feedback (`K_vf` = 0.03: 3 % of the measured velocity) are left
/// out. On the tilted plate the P law's error is the plate's speed along
/// the normal over `K_pf`: 0.05 N at 10 mm/s on 5 mm/m, too much force
/// where the plate rises under the stroke, too little where it falls.
///
/// The phases are Pérez-Ubeda et al. 2020 §5.3's: contact at 1 N, impact at half gain until
/// the force is within 0.5 N of its reference, contact lost below 0.5 N.
pub fn polish_run_config(cell: &PolishCell, approach_speed: f64) -> RunConfig {
    let kpf = Law::Piv.row().kpf;
    let k_se = cell.contact_stiffness;
    RunConfig {
        approach_speed,
        approach_limit: 0.05,
        time_limit: 120.0,
        loop_gain: kpf * PERIOD * k_se,
        xi: 0.0,
        normal_stiffness: k_se,
        // A torque axis under force control: the contact force's lever, the
        // ball's radius.
        torque_stiffness: k_se * RADIUS * RADIUS,
        impact_gain_scale: 0.5,
        contact_threshold: DEFAULT_CONTACT_THRESHOLD,
        loss_threshold: 0.5,
        reach_band: 0.5,
        // 0.5 s of samples after 0.5 s of rest at 8 ms.
        calibration_samples: 63,
        calibration_settle: 63,
    }
}

/// Columns of a polishing run's trace ([`run_polish`]), one row per main
/// tick: `time_s`, `phase` ([`CELL_RUN_PREFIX`](super::CELL_RUN_PREFIX)), `force_n` (the normal
/// force the controller used, pressing positive), `true_force_n`
/// ([`PolishCell::true_force`]), `x_m`, `y_m`, `z_m` (the TCP, base frame).
pub const POLISH_COLUMNS: [&str; 7] = ["time_s", "phase", "force_n", "true_force_n", "x_m", "y_m", "z_m"];

impl RecordedCell<POLISH_CHANNELS> for PolishCell {
    const COLUMNS: [&'static str; 7] = POLISH_COLUMNS;
    const PERIOD_S: f64 = PERIOD;

    fn row(&self, f: &[f64; 6]) -> [f64; 5] {
        let p = self.tcp_pose().translation.vector;
        [f[2], self.true_force(), p.x, p.y, p.z]
    }
}

/// Runs `source` on the polishing cell of `cfg` with the cell's tuning
/// ([`polish_run_config`], approach at `approach_speed` m/s) and records it
/// (for the tests; `forcectl run` logs to MCAP instead).
pub fn run_polish(source: &str, cfg: &PolishCellConfig, approach_speed: f64) -> Result<CellRun, CellRunError> {
    let ur3 = Ur3::load()?;
    let mut cell = PolishCell::new(&ur3, cfg)?;
    let spec = polish_spec(&cell, &ur3.arm);
    let tuning = polish_run_config(&cell, approach_speed);
    run_cell(source, &mut cell, spec, tuning)
}
