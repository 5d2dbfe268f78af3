//! `forcectl drive`: an RRL task or a constant-force hold on a robot
//! interface (KUKA RSI, ABB EGM), with the force from an ATI Net F/T stream
//! or the robot's own force channel.
//!
//! The program runs through the same interpreter as `forcectl run`; the
//! robot is a [`LinkRobot`] whose snapshot waits for the robot's packet and
//! whose command is the interface's correction. A hold is a generated RRL
//! program (approach taught location 1, CALIBRATE FS, FSEL on the cell's
//! pressing axis, FTRACK the force UNTIL TIME). Ctrl-C and every fault end
//! the run with zero corrections sent and the reason printed.
//!
//! With `--mcap` the loop is logged as `forcectl run` logs it (the same
//! interpreter messages through the same non-blocking queue); `--identify`
//! adds the identification experiment of [`excitation`](super::excitation)
//! to the corrections.

use std::net::SocketAddr;
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Duration;

use forcectl_cli::program::exec::{SinkLogger, step};
use forcectl_cli::program::{CellSpec, Interpreter, Logger, NullLogger, RunConfig, Status, Task, check, parse};
use forcectl_link::link::{Correction, Egm, Interface, Link, LinkConfig, NetFt, Rsi, StepLimits};
use forcectl_link::netft::Scale;
use forcectl_link::posture::{PostureConfig, PostureGuard};
use forcectl_link::rsi::SenType;
use forcectl_link::transport::Peer;
use forcectl_log::{Event, LogMessage, LogSink, LogWriter};

use super::excitation::{ExcitationArgs, ExcitationLimits, ExcitedLogger, ExcitedRobot, MAX_DEVIATION};
use super::link_cell::{Cell, LinkRobot, Model, Spec, arm_chain};
use super::run::{LOG_QUEUE, log_summary};
use crate::error::CliError;

/// The robot interface.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum RobotArg {
    /// KUKA RobotSensorInterface: XML over UDP, relative Cartesian corrections (RKorr).
    Rsi,
    /// ABB Externally Guided Motion: protobuf over UDP, position guidance.
    Egm,
}

/// The correction the link sends.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum CorrectionArg {
    /// The flange pose: RSI RKorr (relative, base frame), EGM position guidance (EGMRunPose).
    Cartesian,
    /// The joints: RSI AKorr (relative, deg), EGM joint guidance (EGMRunJoint); from the cell's arm model.
    Joint,
    /// EGM path correction (EGMMoveL with \PathCorr): the flange's offset from where the run started.
    Path,
}

impl CorrectionArg {
    /// The link's correction on `robot`, or why there is none.
    pub(crate) fn on(self, robot: RobotArg) -> Result<Correction, CliError> {
        match (robot, self) {
            (RobotArg::Rsi, CorrectionArg::Cartesian) => Ok(Correction::Cartesian),
            (RobotArg::Rsi, CorrectionArg::Joint) => Ok(Correction::Axis),
            (RobotArg::Egm, CorrectionArg::Cartesian) => Ok(Correction::Pose),
            (RobotArg::Egm, CorrectionArg::Joint) => Ok(Correction::Joint),
            (RobotArg::Egm, CorrectionArg::Path) => Ok(Correction::Path),
            (RobotArg::Rsi, CorrectionArg::Path) => {
                Err(CliError::Usage("--correction path: RSI has no path correction; give cartesian or joint".into()))
            }
        }
    }
}

fn parse_pair(s: &str) -> Result<(f64, f64), String> {
    let (a, b) = s.split_once(',').ok_or_else(|| format!("'{s}': expected SLOW,STOP"))?;
    let num = |x: &str| x.trim().parse::<f64>().map_err(|_| format!("'{x}' is not a number"));
    Ok((num(a)?, num(b)?))
}

/// Arguments of `forcectl drive`.
#[derive(Debug, clap::Args)]
pub(crate) struct DriveArgs {
    /// The robot interface.
    #[arg(long, value_enum)]
    pub(crate) robot: RobotArg,
    /// The address the robot sends to (bound exactly, nothing else).
    #[arg(long, value_name = "ADDR")]
    pub(crate) listen: SocketAddr,
    /// The robot's address: only its packets are read, the answers go there.
    #[arg(long, value_name = "ADDR")]
    pub(crate) robot_addr: SocketAddr,
    /// An ATI Net F/T sensor, netft://HOST:PORT (its RDT port, 49152 on a real sensor).
    #[arg(long, value_name = "netft://ADDR", value_parser = parse_netft)]
    pub(crate) sensor: Option<SocketAddr>,
    /// The local address of the sensor socket [default: the --listen host, any port].
    #[arg(long, value_name = "ADDR")]
    pub(crate) sensor_listen: Option<SocketAddr>,
    /// The sensor's counts per N and per N m (its calibration's cfgcpf and cfgcpt).
    #[arg(long, value_name = "CPF,CPT", default_value = "1000000,1000000", value_parser = parse_scale)]
    pub(crate) counts: Scale,
    /// The cell the program is written for: its taught locations, tool, sensor channels, tuning.
    #[arg(long, value_enum)]
    pub(crate) model: Model,
    /// The RRL program to run.
    #[arg(long, value_name = "FILE.rrl", conflicts_with = "hold", required_unless_present = "hold")]
    pub(crate) program: Option<std::path::PathBuf>,
    /// A constant force on the cell's pressing axis: riko y=FORCE N, ur3 z=FORCE N.
    #[arg(long, value_name = "AXIS=FORCE N", value_parser = parse_hold)]
    pub(crate) hold: Option<(char, f64)>,
    /// How long the hold presses, s.
    #[arg(long, value_name = "S", default_value_t = 10.0)]
    pub(crate) hold_for: f64,
    /// The robot's period, ms: 4 or 12 on RSI, the \SampleRate on EGM (the UR3 cell: 8).
    #[arg(long, value_name = "MS")]
    pub(crate) period_ms: u64,
    /// RSI: the SENTYPE of the robot's RSI_EthernetConfig.xml.
    #[arg(long, value_name = "NAME", default_value = "forcectl")]
    pub(crate) sen_type: String,
    /// Answer the robot with zero corrections while the controller runs (check signs first).
    #[arg(long)]
    pub(crate) dry_run: bool,
    /// Largest flange speed a correction may ask for, mm/s (the per-cycle step limit is this times
    /// the period; a larger step is cut, the robot slows).
    #[arg(long, value_name = "MM/S", default_value_t = 1000.0)]
    pub(crate) max_speed: f64,
    /// Largest flange rotation speed a correction may ask for, deg/s.
    #[arg(long, value_name = "DEG/S", default_value_t = 90.0)]
    pub(crate) max_turn: f64,
    /// Largest distance of the flange from where the run started, mm (beyond: stop with a fault).
    #[arg(long, value_name = "MM", default_value_t = 500.0)]
    pub(crate) max_offset: f64,
    /// What the answers carry.
    #[arg(long, value_enum, default_value = "cartesian")]
    pub(crate) correction: CorrectionArg,
    /// Within SLOW deg of a joint limit (the cell's URDF) corrections towards it slow down; one that would bring
    /// the joint within STOP deg stops the run.
    #[arg(long, value_name = "SLOW,STOP", default_value = "10,2", value_parser = parse_pair)]
    pub(crate) joint_margins: (f64, f64),
    /// Below a manipulability of SLOW m^3 (Yoshikawa's sqrt(det(J J^T)), the cell's URDF) corrections that lower it
    /// slow down; one that would bring it below STOP stops the run.
    #[arg(long, value_name = "SLOW,STOP", default_value = "2e-3,5e-4", value_parser = parse_pair)]
    pub(crate) manipulability: (f64, f64),
    /// No joint-limit and singularity guard (a cell whose URDF is not the robot's; the robot's controller then
    /// stops with its own error). Not with --correction joint, which needs the arm model.
    #[arg(long)]
    pub(crate) no_posture_guard: bool,
    /// Print the program --hold generates and exit.
    #[arg(long, requires = "hold")]
    pub(crate) print_program: bool,
    /// Stop after this many cycles.
    #[arg(long, value_name = "N", default_value_t = 1_000_000)]
    pub(crate) max_cycles: u64,
    /// Write the drive loop as an MCAP log, in the format of `forcectl run --mcap`; its folder
    /// must exist.
    #[arg(long, value_name = "FILE.mcap")]
    pub(crate) mcap: Option<std::path::PathBuf>,
    /// The identification experiment (--identify and its settings).
    #[command(flatten)]
    pub(crate) excitation: ExcitationArgs,
}

fn parse_netft(s: &str) -> Result<SocketAddr, String> {
    let a = s.strip_prefix("netft://").ok_or_else(|| format!("'{s}': expected netft://HOST:PORT"))?;
    a.parse().map_err(|e| format!("'{a}': {e} (expected an address such as 192.168.1.1:49152)"))
}

fn parse_scale(s: &str) -> Result<Scale, String> {
    let (f, t) = s.split_once(',').ok_or_else(|| format!("'{s}': expected CPF,CPT"))?;
    let num = |x: &str| x.trim().parse::<f64>().map_err(|_| format!("'{x}' is not a number"));
    Scale::new(num(f)?, num(t)?).map_err(|e| e.to_string())
}

fn parse_hold(s: &str) -> Result<(char, f64), String> {
    let (axis, force) = s.split_once('=').ok_or_else(|| format!("'{s}': expected AXIS=FORCE N, e.g. z=10N"))?;
    let axis = match axis.trim() {
        "x" => 'x',
        "y" => 'y',
        "z" => 'z',
        a => return Err(format!("axis '{a}': expected x, y or z")),
    };
    let f = force.trim().trim_end_matches('N').trim();
    let f: f64 = f.parse().map_err(|_| format!("'{force}': expected a force in N, e.g. 10N"))?;
    if f.is_finite() && f > 0.0 { Ok((axis, f)) } else { Err(format!("the force must be > 0 N, got {f}")) }
}

/// The RRL program of a hold of `force` N along `axis` for `seconds` on `model`.
pub(crate) fn hold_program(model: Model, axis: char, force: f64, seconds: f64) -> Result<String, CliError> {
    // Per cell: the pressing axis, its FSEL, the approach offset and speeds
    // of the cell's own program (deburring.rrl with Fig. 8's tool, polishing.rrl).
    let (pressing, fsel, offset, maxsp, tool) = match model {
        Model::Riko => ('y', "0 1 0 0 0 0", "0 -10 0", "1000 40", "TCP 1 = 0 350 0 0 0 0\n"),
        Model::Ur3 => ('z', "0 0 -3 0 0 0", "0 0 -10", "250 30", ""),
    };
    if axis != pressing {
        return Err(CliError::Usage(format!(
            "--hold {axis}=...: the {model:?} cell's sensor presses along {pressing}; give --hold {pressing}={force}N"
        )));
    }
    let values = if pressing == 'y' { format!("0 {force} 0 0 0 0") } else { format!("0 0 {force} 0 0 0") };
    Ok(format!(
        "* constant-force hold: {force} N along {axis} for {seconds} s\nMAXSP = {maxsp}\nSPEED = 20\n{tool}\
         APPRO TO 1 FOR {offset}\nCALIBRATE FS\nFSEL {fsel}\nFTRACK {values} UNTIL TIME {seconds}\n\
         DEPART FOR {offset}\n"
    ))
}

pub(crate) fn run(args: &DriveArgs) -> Result<(), CliError> {
    let period_ns = args.period_ms.saturating_mul(1_000_000);
    if period_ns == 0 {
        return Err(CliError::Usage("--period-ms must be > 0".into()));
    }
    let source = match (&args.program, args.hold) {
        (Some(p), _) => std::fs::read_to_string(p).map_err(|source| CliError::Io {
            action: "read the program",
            path: p.clone(),
            source,
        })?,
        (None, Some((axis, f))) => hold_program(args.model, axis, f, args.hold_for)?,
        (None, None) => return Err(CliError::Usage("give --program FILE.rrl or --hold AXIS=FORCE".into())),
    };
    if args.print_program {
        print!("{source}");
        return Ok(());
    }
    if args.robot == RobotArg::Rsi && args.sensor.is_none() {
        return Err(CliError::Usage(
            "RSI has no force channel: give the force sensor with --sensor netft://ADDR".into(),
        ));
    }
    let (_, spec) = Cell::new(args.model, period_ns)?;
    let interrupt = Arc::new(AtomicBool::new(false));
    {
        let flag = interrupt.clone();
        // A second handler cannot be installed (tests call run twice): the first one serves.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
    }
    let mut cfg = LinkConfig::for_period(Duration::from_nanos(period_ns));
    let t = period_ns as f64 * 1e-9;
    cfg.limits = StepLimits {
        max_step: args.max_speed * 1e-3 * t,
        max_rotation: args.max_turn.to_radians() * t,
        max_offset: args.max_offset * 1e-3,
    };
    let correction = args.correction.on(args.robot)?;
    let posture = PostureConfig {
        joint_slow: args.joint_margins.0.to_radians(),
        joint_stop: args.joint_margins.1.to_radians(),
        manipulability_slow: args.manipulability.0,
        manipulability_stop: args.manipulability.1,
    };
    let posture = PostureGuard::new(arm_chain(args.model)?, posture)
        .map_err(|e| CliError::Usage(format!("--joint-margins, --manipulability: {e}")))?;
    let posture = (!args.no_posture_guard).then_some(posture);
    let robot = Peer::bind(args.listen, args.robot_addr).map_err(|e| bind_error(args.listen, e))?;
    let sensor = match args.sensor {
        Some(addr) => {
            let local = args.sensor_listen.unwrap_or(SocketAddr::new(args.listen.ip(), 0));
            Some(NetFt::new(Peer::bind(local, addr).map_err(|e| bind_error(local, e))?, args.counts))
        }
        None => None,
    };
    match args.robot {
        RobotArg::Rsi => {
            let t = SenType::new(&args.sen_type).map_err(|e| CliError::Usage(format!("--sen-type: {e}")))?;
            let rsi = Rsi::new(t, args.period_ms);
            let rsi = if correction == Correction::Axis { rsi.axis() } else { rsi };
            let link = Link::new(rsi, robot, sensor, cfg, posture).map_err(|e| CliError::Usage(e.to_string()))?;
            drive_spec(link, &source, spec, args, interrupt)
        }
        RobotArg::Egm => {
            let egm = Egm::with(correction).map_err(|e| CliError::Usage(e.to_string()))?;
            let link = Link::new(egm, robot, sensor, cfg, posture).map_err(|e| CliError::Usage(e.to_string()))?;
            drive_spec(link, &source, spec, args, interrupt)
        }
    }
}

fn bind_error(addr: SocketAddr, e: std::io::Error) -> CliError {
    CliError::Usage(format!("cannot bind {addr}: {e}; give an address of this machine that no other program uses"))
}

fn drive_spec<I: Interface>(
    link: Link<I>,
    source: &str,
    spec: Spec,
    args: &DriveArgs,
    interrupt: Arc<AtomicBool>,
) -> Result<(), CliError> {
    match spec {
        Spec::Riko(s, t) => drive(LinkRobot::<I, 3>::new(link, args.dry_run, interrupt), source, s, t, args),
        Spec::Ur3(s, t) => drive(LinkRobot::<I, 6>::new(link, args.dry_run, interrupt), source, s, t, args),
    }
}

fn drive<I: Interface, const M: usize>(
    robot: LinkRobot<I, M>,
    source: &str,
    spec: CellSpec<M>,
    tuning: RunConfig,
    args: &DriveArgs,
) -> Result<(), CliError> {
    let program = parse(source).map_err(|e| CliError::Usage(format!("the program: {e}")))?;
    let task = check(&program, &spec.info()).map_err(|e| CliError::Usage(format!("the program: {e}")))?;
    let period_ns = args.period_ms * 1_000_000;
    let excitation = args.excitation.excitation(&task, &excitation_limits(&task, &spec, &tuning, args), period_ns)?;
    let mut interp = Interpreter::new(&task, spec, tuning, period_ns)?;
    // The log comes last: everything that can be refused has been checked.
    let sink = match &args.mcap {
        Some(path) => Some(LogSink::spawn(LogWriter::create(path)?, LOG_QUEUE)?),
        None => None,
    };
    let mut robot = ExcitedRobot::new(robot, excitation.as_ref());
    let mut ticks = 0u64;
    let end: Result<&str, String> = {
        let mut sink_logger = sink.as_ref().map(SinkLogger::new);
        let mut null = NullLogger;
        let log: &mut dyn Logger = match sink_logger.as_mut() {
            Some(l) => l,
            None => &mut null,
        };
        let mut log = ExcitedLogger::new(log, excitation.as_ref());
        loop {
            let status = step(&mut interp, &mut robot, &mut log);
            ticks += 1;
            if let Some(f) = robot.robot.fault {
                break Err(f.to_string());
            }
            match status {
                Err(e) => break Err(e.to_string()),
                Ok(Status::Done) => break Ok("the program ended"),
                Ok(Status::Running) if ticks >= args.max_cycles => break Ok("--max-cycles reached"),
                Ok(Status::Running) => {}
            }
        }
    };
    let robot = &mut robot.robot;
    let zeros = robot.link.stop(25);
    // Record a failure in the log, then finish it whatever happened.
    if let (Err(e), Some(s)) = (&end, &sink) {
        let ns = ticks.saturating_mul(period_ns);
        let _ = s.try_log(ns, LogMessage::Event(Event::fault(format!("drive stopped: {e}"))));
    }
    let report = match sink {
        Some(s) => Some(s.finish()?),
        None => None,
    };
    let link = &robot.link;
    let c = link.counters;
    let l = &link.latency;
    println!(
        "forcectl drive: {} over {} ({:?} corrections), {} ms{}",
        args.model_name(),
        link.interface().name(),
        link.interface().correction(),
        args.period_ms,
        if args.dry_run { ", dry run" } else { "" }
    );
    for st in interp.steps() {
        println!("step line {} {}: {:.3} s to {:.3} s", st.line, st.keyword, st.start_s, st.end_s);
    }
    for t in interp.tracks() {
        println!(
            "FTRACK line {}: normal force mean {:.3} N, std {:.3} N, max {:.3} N, {} ticks tracking, {} contact losses",
            t.line,
            t.normal.mean,
            t.normal.std(),
            t.normal.max,
            t.normal.n,
            t.contact_losses
        );
    }
    println!(
        "cycles {}, lost {}, duplicated {}, reordered {}, malformed {}, strangers {}, sensor holds {}, sensor samples {}, \
         sensor lost {}, corrections limited {}, slowed near a joint limit or a singular pose {}",
        c.cycles,
        c.lost,
        c.duplicates,
        c.reordered,
        c.malformed,
        link.strangers(),
        c.sensor_holds,
        c.sensor_samples,
        c.sensor_lost,
        c.limited,
        c.slowed
    );
    println!(
        "latency receive-to-send p50 {} us, p99 {} us, max {} us; deadline misses {} of {} (deadline {} ms)",
        l.quantile(0.5).as_micros(),
        l.quantile(0.99).as_micros(),
        l.max.as_micros(),
        l.misses,
        l.cycles,
        link.config().deadline.as_millis()
    );
    if let Some(p) = link.posture().filter(|p| p.lowest().is_finite()) {
        let (joint, d) = p.closest();
        println!(
            "posture: closest to a joint limit joint {} at {:.2} deg, lowest manipulability {:.3e} m^3",
            joint + 1,
            d.to_degrees(),
            p.lowest()
        );
    }
    if let (Some(r), Some(path)) = (report, &args.mcap) {
        println!("{}", log_summary(path, &r));
    }
    if let Some(ex) = &excitation {
        println!("{}", ex.report(period_ns).trim_start());
    }
    println!(
        "stopped: {}; {zeros} zero corrections sent",
        match &end {
            Ok(r) => r,
            Err(r) => r.as_str(),
        }
    );
    end.map(|_| ()).map_err(|r| CliError::Usage(format!("the run stopped: {r}")))
}

/// What `--identify` must stay within on the robot: the guard's force and
/// deviation limits, and per tick the smaller of the FTRACK's speed limit
/// (MAXSP) and the link's step limit (--max-speed) times the period.
fn excitation_limits<const M: usize>(
    task: &Task,
    spec: &CellSpec<M>,
    tuning: &RunConfig,
    args: &DriveArgs,
) -> ExcitationLimits {
    let t = args.period_ms as f64 * 1e-3;
    let speed = task.tracks().next().map_or(f64::INFINITY, |(_, tr)| tr.limits.translational);
    ExcitationLimits {
        stiffness: tuning.normal_stiffness,
        max_force: spec.max_force,
        max_step: speed.min(args.max_speed * 1e-3) * t,
        max_deviation: MAX_DEVIATION,
    }
}

impl DriveArgs {
    fn model_name(&self) -> &'static str {
        match self.model {
            Model::Riko => "riko",
            Model::Ur3 => "ur3",
        }
    }
}
