//! `forcectl emulate`: a robot interface served from the simulator on
//! loopback: a test and demo tool.

use std::net::SocketAddr;
use std::time::Duration;

use forcectl_link::emulate::{EgmMode, EgmRobot, Emulator, Inject, RobotSide, RsiRobot, SimRobot};
use forcectl_link::link::Correction;
use forcectl_link::netft::Scale;
use forcectl_link::rsi::SenType;
use forcectl_link::transport::Peer;

use super::drive::{CorrectionArg, RobotArg};
use super::link_cell::{Cell, Model, Sim, arm_chain};
use crate::error::CliError;

/// Arguments of `forcectl emulate`.
#[derive(Debug, clap::Args)]
pub(crate) struct EmulateArgs {
    /// The robot interface to serve.
    #[arg(long, value_enum)]
    pub(crate) robot: RobotArg,
    /// The simulated cell.
    #[arg(long, value_enum)]
    pub(crate) model: Model,
    /// Serve a Net F/T sensor stream of the cell's sensor channels (Fx..Tz = channels 1..6).
    #[arg(long, value_name = "KIND", value_parser = ["netft"])]
    pub(crate) sensor: Option<String>,
    /// The robot's address (the driver's --robot-addr).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:49500")]
    pub(crate) listen: SocketAddr,
    /// The driver's address (its --listen).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:49501")]
    pub(crate) drive_addr: SocketAddr,
    /// The sensor's address (the driver's --sensor netft://ADDR).
    #[arg(long, value_name = "ADDR", default_value = "127.0.0.1:49502")]
    pub(crate) sensor_listen: SocketAddr,
    /// The period, ms (the UR3 cell: 8).
    #[arg(long, value_name = "MS")]
    pub(crate) period_ms: u64,
    /// The correction the robot takes (RSI takes RKorr and AKorr either way; EGM runs EGMRunPose, EGMRunJoint or
    /// EGMMoveL with path correction and refuses the other kinds).
    #[arg(long, value_enum, default_value = "cartesian")]
    pub(crate) correction: CorrectionArg,
    /// RSI: the SENTYPE answers must carry.
    #[arg(long, value_name = "NAME", default_value = "forcectl")]
    pub(crate) sen_type: String,
    /// Serve this many cycles, then stop.
    #[arg(long, value_name = "N", default_value_t = 10_000)]
    pub(crate) cycles: u64,
    /// Stop after this many late cycles in a row, as the robot does (0: never).
    #[arg(long, value_name = "N", default_value_t = 100)]
    pub(crate) max_late: u64,
    /// Inject faults: lose=K (or lose=K:N, N packets), duplicate=K, reorder=K, late=K, silent=K, sensor-stop=K,
    /// sensor-jump=K, malformed=K, stranger=K (K the cycle), comma-separated.
    #[arg(long, value_name = "FAULT=CYCLE,...", value_parser = parse_inject)]
    pub(crate) inject: Option<Inject>,
}

fn parse_inject(s: &str) -> Result<Inject, String> {
    let mut i = Inject::default();
    for part in s.split(',').filter(|p| !p.is_empty()) {
        let (name, at) = part.split_once('=').ok_or_else(|| format!("'{part}': expected FAULT=CYCLE"))?;
        let (at, count) = at.split_once(':').unwrap_or((at, "1"));
        let k: u64 = at.parse().map_err(|_| format!("'{at}': expected a cycle number"))?;
        let slot = match name {
            "lose" => {
                i.lose_count = count.parse().map_err(|_| format!("'{count}': expected a count"))?;
                &mut i.lose
            }
            "duplicate" => &mut i.duplicate,
            "reorder" => &mut i.reorder,
            "late" => &mut i.late,
            "silent" => &mut i.silent,
            "sensor-stop" => &mut i.sensor_stop,
            "sensor-jump" => &mut i.sensor_jump,
            "malformed" => &mut i.malformed,
            "stranger" => &mut i.stranger,
            _ => return Err(format!("unknown fault '{name}'")),
        };
        *slot = Some(k);
    }
    Ok(i)
}

pub(crate) fn run(args: &EmulateArgs) -> Result<(), CliError> {
    let period_ns = args.period_ms.saturating_mul(1_000_000);
    if period_ns == 0 {
        return Err(CliError::Usage("--period-ms must be > 0".into()));
    }
    let (cell, _) = Cell::new(args.model, period_ns)?;
    let bind = |a: SocketAddr, peer: SocketAddr| {
        Peer::bind(a, peer).map_err(|e| CliError::Usage(format!("cannot bind {a}: {e}")))
    };
    let sensor = match args.sensor {
        Some(_) => Some((bind(args.sensor_listen, args.drive_addr)?, Scale::default())),
        None => None,
    };
    let inject = args.inject.unwrap_or_default();
    let stranger = if inject.stranger.is_some() {
        Some(bind(SocketAddr::new(args.listen.ip(), 0), args.drive_addr)?)
    } else {
        None
    };
    let mut emu = Emulator {
        robot: bind(args.listen, args.drive_addr)?,
        sensor,
        stranger,
        period: Duration::from_nanos(period_ns),
        max_late: args.max_late,
        attach: Duration::from_secs(10),
        inject,
    };
    let mut side: Box<dyn RobotSide> = match args.robot {
        RobotArg::Rsi => {
            let t = SenType::new(&args.sen_type).map_err(|e| CliError::Usage(format!("--sen-type: {e}")))?;
            Box::new(RsiRobot::new(t, args.period_ms).with_arm(arm_chain(args.model)?))
        }
        RobotArg::Egm => {
            let mode = match args.correction.on(args.robot)? {
                Correction::Joint => EgmMode::Joint,
                Correction::Path => EgmMode::Path,
                _ => EgmMode::Pose,
            };
            let mut e = EgmRobot::new(mode, Some(arm_chain(args.model)?));
            e.force_in_packet = args.sensor.is_none();
            Box::new(e)
        }
    };
    let mut sim: Box<dyn SimRobot> = match cell {
        Cell::Riko(c) => Box::new(Sim::<_, 3> { cell: *c }),
        Cell::Ur3(c) => Box::new(Sim::<_, 6> { cell: *c }),
    };
    let r = emu
        .run(sim.as_mut(), side.as_mut(), args.cycles, &|| false)
        .map_err(|e| CliError::Usage(format!("the emulator's network: {e}")))?;
    println!(
        "forcectl emulate: cycles {}, answered {}, late {}, rejected {}, broke off {}, largest step {:.4} mm, \
         joint commands beyond the limits {}",
        r.cycles,
        r.answered,
        r.late,
        r.rejected,
        r.broke_off,
        r.max_step_nm as f64 * 1e-6,
        r.beyond_limits
    );
    Ok(())
}
