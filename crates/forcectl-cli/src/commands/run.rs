//! `forcectl run`: an RRL program on a simulated robot.
//!
//! The order of things, so that a bad program or a bad option leaves no file
//! behind: read and parse the program; load the robot model and build its
//! cell; check the program against the cell; only then create the MCAP log
//! (its folder must exist) and start its logging thread; run; finish the
//! log. A run that fails after the log was created still finishes it — the
//! log of a failed run is the one most worth reading — with a fault event
//! saying what went wrong, then the command exits with status 1.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use forcectl_cli::program::cells::{
    DEBURR_APPROACH_SPEED, POLISH_APPROACH_SPEED, PolishCell, PolishCellConfig, deburr_run_config, deburr_spec,
    polish_run_config, polish_spec,
};
use forcectl_cli::program::exec::{Outcome, Pacer, SinkLogger, SystemClock, WithSignals, run as run_loop};
use forcectl_cli::program::{
    Axis, CellSpec, Interpreter, Logger, NullLogger, PHASES, Robot, RunConfig, RunError, Task, check, parse,
};
use forcectl_log::{Channel, Event, LogMessage, LogSink, LogWriter, SinkReport, WriterOptions};
use forcectl_model::{Arm, load_arm};
use forcectl_sim::scenario::deburr::{DeburrCell, DeburrConfig, wrist_sensor};
use forcectl_sim::scenario::ur3::Ur3;

use super::excitation::{ExcitationLimits, ExcitedLogger, ExcitedRobot, MAX_DEVIATION};
use crate::RunArgs;
use crate::error::CliError;

/// Capacity of the log queue, messages: at 100 Hz and five channels, 8 s of
/// a stalled disk.
pub(crate) const LOG_QUEUE: usize = 4096;

/// The simulated cells, by the robot model's file stem.
const CELLS: &str = "riko106 (the deburring cell of Nemec & Zlajpah 1994 §4) and ur3 (the polishing cell of Pérez-Ubeda et al. 2020 §5.3 and §6.3)";

/// The robot files of `--robot`: `models/riko106` or `models/riko106.urdf`
/// (with the `.toml` beside it), and the file stem.
fn robot_files(robot: &Path) -> Result<(PathBuf, PathBuf, String), CliError> {
    let base = match robot.extension().and_then(|e| e.to_str()) {
        Some("urdf" | "toml") => robot.with_extension(""),
        _ => robot.to_path_buf(),
    };
    let stem = base.file_name().and_then(|s| s.to_str()).unwrap_or_default().to_string();
    let (urdf, toml) = (base.with_extension("urdf"), base.with_extension("toml"));
    for f in [&urdf, &toml] {
        if !f.is_file() {
            return Err(CliError::Usage(format!(
                "--robot {}: no file '{}'; give the model's path without extension (models/riko106 for \
                 models/riko106.urdf and models/riko106.toml) or the .urdf with its .toml beside it",
                robot.display(),
                f.display()
            )));
        }
    }
    Ok((urdf, toml, stem))
}

/// `N=SECONDS` of `--signal`.
pub(crate) fn parse_signal(s: &str) -> Result<(u8, f64), String> {
    let (n, t) = s.split_once('=').ok_or_else(|| format!("'{s}': expected N=SECONDS, e.g. 0=12.5"))?;
    let n: u8 =
        n.trim().parse().ok().filter(|n| *n <= 15).ok_or_else(|| format!("'{n}': the input must be 0 to 15"))?;
    let t: f64 = t
        .trim()
        .parse()
        .ok()
        .filter(|t: &f64| t.is_finite() && *t >= 0.0)
        .ok_or_else(|| format!("'{t}': the time must be a number of seconds >= 0"))?;
    Ok((n, t))
}

/// Runs `forcectl run`.
pub(crate) fn run(args: &RunArgs) -> Result<(), CliError> {
    let file = args.program.display().to_string();
    let source = std::fs::read_to_string(&args.program).map_err(CliError::io("read the program", &args.program))?;
    let program = parse(&source).map_err(|e| CliError::Program(e.render(&file, &source)))?;
    let (urdf, toml, stem) = robot_files(&args.robot)?;
    match stem.as_str() {
        "riko106" => {
            let arm: Arm<6> = load_arm(&urdf, &toml, "base_link", "flange")?;
            let cfg = DeburrConfig { sensor: wrist_sensor(args.seed), ..DeburrConfig::default() };
            let cell = DeburrCell::new(&arm, &cfg).map_err(|e| CliError::Usage(format!("the deburring cell: {e}")))?;
            let mut spec = deburr_spec(&cell, &arm);
            let tuning =
                deburr_run_config(&cell, &arm, args.approach_speed.map_or(DEBURR_APPROACH_SPEED, |v| v * 1e-3))?;
            let tuning = RunConfig { time_limit: args.time_limit, ..tuning };
            spec.signals.extend(args.signal.iter().map(|(n, _)| *n));
            let task = check(&program, &spec.info()).map_err(|e| CliError::Program(e.render(&file, &source)))?;
            execute(args, &file, &task, spec, tuning, cell)
        }
        "ur3" => {
            let arm: Arm<6> = load_arm(&urdf, &toml, "base_link", "tool0")?;
            let ur3 = Ur3 { arm };
            let cfg = PolishCellConfig { seed: args.seed, ..PolishCellConfig::default() };
            let cell = PolishCell::new(&ur3, &cfg).map_err(|e| CliError::Usage(format!("the polishing cell: {e}")))?;
            let mut spec = polish_spec(&cell, &ur3.arm);
            let tuning = polish_run_config(&cell, args.approach_speed.map_or(POLISH_APPROACH_SPEED, |v| v * 1e-3));
            let tuning = RunConfig { time_limit: args.time_limit, ..tuning };
            spec.signals.extend(args.signal.iter().map(|(n, _)| *n));
            let task = check(&program, &spec.info()).map_err(|e| CliError::Program(e.render(&file, &source)))?;
            execute(args, &file, &task, spec, tuning, cell)
        }
        _ => Err(CliError::Usage(format!(
            "--robot {}: no simulated cell for the robot '{stem}'; forcectl run knows {CELLS}",
            args.robot.display()
        ))),
    }
}

fn execute<R: Robot<M>, const M: usize>(
    args: &RunArgs,
    file: &str,
    task: &Task,
    spec: CellSpec<M>,
    tuning: RunConfig,
    robot: R,
) -> Result<(), CliError> {
    let robot_name = spec.robot.clone();
    let cell_name = spec.cell.clone();
    let signals = args.signal.iter().map(|&(n, t)| (n, (t * 1e9).round() as u64)).collect();
    let period_ns = robot.period_ns();
    let excitation =
        args.excitation.excitation(task, &excitation_limits(task, &spec, &tuning, period_ns), period_ns)?;
    let mut robot = ExcitedRobot::new(WithSignals::new(robot, signals), excitation.as_ref());
    let mut interp = Interpreter::new(task, spec, tuning, period_ns)?;
    let max_ticks = max_ticks(task, &tuning, period_ns);
    // The log comes last: everything that can be refused has been checked.
    let sink = match &args.mcap {
        Some(path) => {
            let options = WriterOptions { format: args.log_format.into(), ..WriterOptions::default() };
            let writer = LogWriter::create_with(path, options)?;
            Some(LogSink::spawn(writer, LOG_QUEUE)?)
        }
        None => None,
    };
    let wall = Instant::now();
    let result = {
        let mut sink_logger = sink.as_ref().map(SinkLogger::new);
        let mut null = NullLogger;
        let log: &mut dyn Logger = match sink_logger.as_mut() {
            Some(l) => l,
            None => &mut null,
        };
        let log = &mut ExcitedLogger::new(log, excitation.as_ref());
        if args.realtime {
            let mut pacer = Pacer::new(SystemClock::default(), Duration::from_nanos(period_ns));
            run_loop(&mut interp, &mut robot, log, Some(&mut pacer), max_ticks)
        } else {
            run_loop::<_, SystemClock, M>(&mut interp, &mut robot, log, None, max_ticks)
        }
    };
    let elapsed = wall.elapsed();
    // Record a failure in the log, then finish it whatever happened.
    if let (Err(e), Some(s)) = (&result, &sink) {
        let ns = (e.time_s * 1e9).round() as u64;
        let _ = s.try_log(ns, LogMessage::Event(Event::fault(format!("run failed: {e}"))));
    }
    let report = match sink {
        Some(s) => Some(s.finish()?),
        None => None,
    };
    let summary = summary(file, &robot_name, &cell_name, &interp, &result, elapsed, period_ns, args, report);
    print!("{summary}");
    if let Some(ex) = &excitation {
        println!("{}", ex.report(period_ns));
    }
    match result {
        Ok(o) if o.finished => Ok(()),
        Ok(o) => Err(CliError::Usage(format!(
            "the program did not end within {:.0} s of simulated time (every FTRACK is limited to --time-limit)",
            o.time_s
        ))),
        Err(e) => Err(CliError::Run(e)),
    }
}

/// What `--identify` must stay within on a simulated cell: the guard's
/// force limit, its deviation limit, and the first FTRACK's speed limit
/// (MAXSP) times the period for the step per tick.
fn excitation_limits<const M: usize>(
    task: &Task,
    spec: &CellSpec<M>,
    tuning: &RunConfig,
    period_ns: u64,
) -> ExcitationLimits {
    let speed = task.tracks().next().map_or(f64::INFINITY, |(_, t)| t.limits.translational);
    ExcitationLimits {
        stiffness: tuning.normal_stiffness,
        max_force: spec.max_force,
        max_step: speed * period_ns as f64 * 1e-9,
        max_deviation: MAX_DEVIATION,
    }
}

/// A bound on the run's length: every FTRACK at its time limit plus ten
/// minutes of everything else.
fn max_ticks(task: &Task, tuning: &RunConfig, period_ns: u64) -> u64 {
    let tracks = task.tracks().count() as f64;
    let seconds = tracks * tuning.time_limit + 600.0;
    (seconds * 1e9 / period_ns as f64).ceil() as u64
}

fn fmt_s(t: f64) -> String {
    if t.is_nan() { "-".into() } else { format!("{t:.2} s") }
}

#[allow(clippy::too_many_arguments)]
fn summary<const M: usize>(
    file: &str,
    robot: &str,
    cell: &str,
    interp: &Interpreter<M>,
    result: &Result<Outcome, RunError>,
    elapsed: Duration,
    period_ns: u64,
    args: &RunArgs,
    log: Option<SinkReport>,
) -> String {
    let mut s = String::new();
    let ticks = interp.counters().ticks;
    let sim = ticks as f64 * period_ns as f64 * 1e-9;
    let _ = writeln!(
        s,
        "{file}: {robot} in the {cell} cell, main period {} ms: {ticks} ticks, {sim:.2} s simulated in {:.2} s{}",
        period_ns as f64 * 1e-6,
        elapsed.as_secs_f64(),
        if args.realtime {
            " (real time)".to_string()
        } else {
            format!(" ({:.0}x real time)", sim / elapsed.as_secs_f64().max(1e-9))
        }
    );
    let tracks = interp.tracks();
    let mut track = tracks.iter();
    for step in interp.steps() {
        let when = if step.start_s.is_nan() {
            "not reached".to_string()
        } else if step.end_s.is_nan() {
            format!("{} - (stopped)", fmt_s(step.start_s))
        } else {
            format!("{} - {}", fmt_s(step.start_s), fmt_s(step.end_s))
        };
        let _ = writeln!(s, "  line {:>3}  {:<13} {when}", step.line, step.keyword);
        if step.keyword != "FTRACK" {
            continue;
        }
        let Some(r) = track.next() else { continue };
        let phases: Vec<String> = PHASES
            .iter()
            .enumerate()
            .filter(|(i, _)| r.phase_seconds[*i] > 0.0)
            .map(|(i, p)| format!("{p} {:.2} s from {:.2} s", r.phase_seconds[i], r.phase_first[i]))
            .collect();
        let _ =
            writeln!(s, "             phases: {}", if phases.is_empty() { "none".into() } else { phases.join(", ") });
        if r.normal.n > 0 {
            let _ = writeln!(
                s,
                "             normal force while tracking: mean {:.2} N, std {:.2} N, min {:.2} N, max {:.2} N ({} samples)",
                r.normal.mean,
                r.normal.std(),
                r.normal.min,
                r.normal.max,
                r.normal.n
            );
        }
        let torques: Vec<String> = Axis::ALL
            .iter()
            .filter(|a| !a.is_translational() && r.tracking[a.index()].n > 0)
            .map(|a| {
                let t = &r.tracking[a.index()];
                format!("{a} mean {:.3} std {:.3} max |T| {:.3} N m", t.mean, t.std(), t.min.abs().max(t.max.abs()))
            })
            .collect();
        if !torques.is_empty() {
            let _ = writeln!(s, "             torques while tracking: {}", torques.join("; "));
        }
        let _ = writeln!(
            s,
            "             contact losses {}, approach speed up to {:.1} mm/s, peak normal force {:.1} N",
            r.contact_losses,
            r.approach_speed_max * 1e3,
            r.peak.iter().copied().take(3).fold(0.0, f64::max)
        );
    }
    let c = interp.counters();
    if c.sensor_faults > 0 || c.deviations > 0 {
        let _ = writeln!(s, "  sensor faults {}, path deviations reported {}", c.sensor_faults, c.deviations);
    }
    match result {
        Ok(o) if args.realtime => {
            let _ = writeln!(
                s,
                "  timing: {} ticks paced at {} ms: {} overruns, worst lateness {:.3} ms",
                o.overruns.ticks,
                period_ns as f64 * 1e-6,
                o.overruns.count,
                o.overruns.worst.as_secs_f64() * 1e3
            );
        }
        Ok(_) => {
            let _ = writeln!(s, "  timing: not paced (as fast as possible; --realtime keeps the period)");
        }
        Err(_) => {}
    }
    if let (Some(r), Some(path)) = (log, &args.mcap) {
        let _ = writeln!(s, "  {}", log_summary(path, &r));
    }
    s
}

/// `log PATH: messages per channel; dropped ...` of a finished log.
pub(crate) fn log_summary(path: &Path, r: &SinkReport) -> String {
    let counts: Vec<String> = Channel::ALL.iter().map(|c| format!("{} {}", c.topic(), r.written.get(*c))).collect();
    format!(
        "log {}: {}; dropped {}",
        path.display(),
        counts.join(", "),
        if r.dropped.total() == 0 {
            "0".to_string()
        } else {
            Channel::ALL.iter().map(|c| format!("{} {}", c.topic(), r.dropped.get(*c))).collect::<Vec<_>>().join(", ")
        }
    )
}
