//! The loop of `forcectl run` allocates nothing once it runs: every tick of
//! Fig. 8's deburring program and of Pérez-Ubeda et al.'s polishing program — the interpreter with the core's controller,
//! the messages to the log queue, and the simulated robot — under the
//! workspace's counting allocator.

#[allow(unreachable_pub)]
#[path = "../../../tests/common/alloc_counter.rs"]
mod alloc_counter;

use alloc_counter::{Counting, allocations_during};
use forcectl_cli::program::cells::{
    POLISH_APPROACH_SPEED, PolishCell, PolishCellConfig, deburr_run_config, deburr_spec, polish_run_config, polish_spec,
};
use forcectl_cli::program::exec::SinkLogger;
use forcectl_cli::program::{CellSpec, Interpreter, Logger, Robot, RunConfig, Status, check, parse};
use forcectl_log::{LogSink, LogWriter};
use forcectl_sim::scenario::deburr::{DeburrCell, DeburrConfig, riko_arm};
use forcectl_sim::scenario::ur3::Ur3;

#[global_allocator]
static ALLOC: Counting = Counting;

/// Runs `program` (a file of `models/programs/`) to its end on `cell`,
/// logging to an MCAP file; returns the ticks and the allocations counted in
/// the controller and in the simulated robot.
fn run_counting<R: Robot<M>, const M: usize>(
    program: &str,
    cell: &mut R,
    spec: CellSpec<M>,
    cfg: RunConfig,
) -> (usize, u64, u64) {
    let path = format!("{}/../../models/programs/{program}", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(path).unwrap();
    let task = check(&parse(&src).unwrap(), &spec.info()).unwrap();
    let mut interp = Interpreter::new(&task, spec, cfg, cell.period_ns()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let sink = LogSink::spawn(LogWriter::create(dir.path().join("run.mcap")).unwrap(), 4096).unwrap();
    let mut log = SinkLogger::new(&sink);
    let (mut controller, mut robot, mut ticks) = (0, 0, 0);
    loop {
        let (a, s) = allocations_during(|| cell.snapshot());
        robot += a;
        let (a, status) = allocations_during(|| interp.tick(&s, &*cell, &mut log as &mut dyn Logger).unwrap());
        controller += a;
        let flange = interp.flange_command();
        let (a, r) = allocations_during(|| cell.command(&flange));
        r.unwrap();
        robot += a;
        ticks += 1;
        if status == Status::Done {
            break;
        }
    }
    println!("{program}: {ticks} ticks: {controller} allocations in the controller, {robot} in the simulated robot");
    sink.finish().unwrap();
    (ticks, controller, robot)
}

#[test]
fn the_loop_body_allocates_nothing() {
    let arm = riko_arm().unwrap();
    let mut cell = DeburrCell::new(&arm, &DeburrConfig::default()).unwrap();
    let spec = deburr_spec(&cell, &arm);
    let cfg = deburr_run_config(&cell, &arm, 0.01).unwrap();
    let (ticks, controller, robot) = run_counting("deburring.rrl", &mut cell, spec, cfg);
    assert!(ticks > 1500, "{ticks}");
    assert_eq!(controller, 0);
    assert_eq!(robot, 0);
}

/// The same for the polishing program on the UR3 cell (six channels, the
/// elastic arm and its contact).
#[test]
fn the_polishing_loop_body_allocates_nothing() {
    let ur3 = Ur3::load().unwrap();
    let mut cell = PolishCell::new(&ur3, &PolishCellConfig::default()).unwrap();
    let spec = polish_spec(&cell, &ur3.arm);
    let cfg = polish_run_config(&cell, POLISH_APPROACH_SPEED);
    let (ticks, controller, robot) = run_counting("polishing.rrl", &mut cell, spec, cfg);
    // Two FTRACKs of 20 s at 8 ms, and the motions between.
    assert!(ticks > 5000, "{ticks}");
    assert_eq!(controller, 0);
    assert_eq!(robot, 0);
}
