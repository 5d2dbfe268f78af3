//! The interpreter on the deburring cell: what each statement makes the
//! simulated robot do, the run-time errors, contact loss mid-track, and the
//! pacing of the loop on a simulated clock.

use std::time::Duration;

use forcectl::Phase;
use forcectl_cli::program::cells::{DEBURR_MAX_FORCE, deburr_run_config, deburr_spec};
use forcectl_cli::program::exec::{Clock, Outcome, Pacer, SystemClock, run, step};
use forcectl_cli::program::{
    Axis, Interpreter, Logger, Robot, RunError, RunErrorKind, Status, check, parse, phase_index,
};
use forcectl_log::LogMessage;
use forcectl_sim::scenario::deburr::{DEBURR_FORCE, DeburrCell, DeburrConfig, riko_arm, wrist_sensor};
use forcectl_sim::sensor::GRAVITY;
use nalgebra::Vector3;

/// Everything the interpreter logged.
#[derive(Default)]
struct Record {
    /// (time, commanded TCP position, measured TCP position).
    poses: Vec<(f64, Vector3<f64>, Vector3<f64>)>,
    /// (time, routed force per axis) during FTRACKs.
    forces: Vec<(f64, [f64; 6])>,
    events: Vec<(f64, String)>,
}

impl Logger for Record {
    fn log(&mut self, t: u64, msg: LogMessage) {
        let t = t as f64 * 1e-9;
        match msg {
            LogMessage::Pose(p) => self.poses.push((
                t,
                Vector3::new(p.commanded.x, p.commanded.y, p.commanded.z),
                Vector3::new(p.position.x, p.position.y, p.position.z),
            )),
            LogMessage::Force(f) if f.conditioned.len() == 6 => {
                self.forces.push((t, std::array::from_fn(|i| f.conditioned[i])))
            }
            LogMessage::Event(e) => self.events.push((t, e.text.into_owned())),
            _ => {}
        }
    }
}

struct Run {
    cell: DeburrCell,
    interp: Interpreter<3>,
    record: Record,
    result: Result<Outcome, RunError>,
}

fn run_program(source: &str, cfg: DeburrConfig) -> Run {
    run_moving(source, cfg, None)
}

/// Runs `source`, moving the workpiece by `moved.1` (m, base frame) once the
/// simulated time reaches `moved.0` s.
fn run_moving(source: &str, cfg: DeburrConfig, moved: Option<(f64, Vector3<f64>)>) -> Run {
    let arm = riko_arm().unwrap();
    let mut cell = DeburrCell::new(&arm, &cfg).unwrap();
    let spec = deburr_spec(&cell, &arm);
    let tuning = deburr_run_config(&cell, &arm, 0.01).unwrap();
    let task = check(&parse(source).unwrap(), &spec.info()).unwrap();
    let mut interp = Interpreter::new(&task, spec, tuning, cell.period_ns()).unwrap();
    let mut record = Record::default();
    let result = match moved {
        None => run::<_, SystemClock, 3>(&mut interp, &mut cell, &mut record, None, 100_000),
        Some((at, offset)) => {
            let mut ticks = 0;
            let mut done = false;
            loop {
                if !done && ticks as f64 * 0.01 >= at {
                    cell.move_workpiece(&offset).unwrap();
                    done = true;
                }
                match step(&mut interp, &mut cell, &mut record) {
                    Err(e) => break Err(e),
                    Ok(Status::Done) => {
                        break Ok(Outcome {
                            ticks,
                            time_s: ticks as f64 * 0.01,
                            overruns: Default::default(),
                            finished: true,
                        });
                    }
                    Ok(Status::Running) => ticks += 1,
                }
                assert!(ticks < 100_000);
            }
        }
    };
    Run { cell, interp, record, result }
}

fn fig8() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/programs/deburring.rrl")).unwrap()
}

/// Fig. 8 end to end: every statement in order, each doing what the
/// language reference says, against closed-form expectations.
#[test]
fn fig8_runs_statement_by_statement() {
    let r = run_program(&fig8(), DeburrConfig::default());
    let outcome = r.result.unwrap();
    assert!(outcome.finished);
    let steps = r.interp.steps();
    let kinds: Vec<&str> = steps.iter().map(|s| s.keyword).collect();
    assert_eq!(kinds, ["TCP", "APPRO", "CALIBRATE FS", "FTRACK", "DEPART", "HOME"]);
    assert!(steps.iter().all(|s| s.end_s >= s.start_s), "{steps:?}");

    // APPRO TO 1 FOR 0 -10 0 from home (100 mm above location 1): 90 mm at
    // SPEED = 50 % of MAXSP 1000 mm/s; the quintic profile peaks at 1.875
    // times its mean speed, so it lasts ceil(1.875 * 0.09 / 0.5 / 0.01) = 34 ticks.
    let appro = steps[1];
    assert!((appro.end_s - appro.start_s - 0.33).abs() < 1e-9, "{appro:?}");
    let peak = r
        .record
        .poses
        .windows(2)
        .filter(|w| w[0].0 >= appro.start_s && w[1].0 <= appro.end_s)
        .map(|w| (w[1].1 - w[0].1).norm() / 0.01)
        .fold(0.0, f64::max);
    assert!(peak <= 0.5 * (1.0 + 1e-9) && peak > 0.45, "peak commanded speed {peak} m/s");
    // At the end of the calibration the tool is 10 mm back from location 1
    // along the tool's -y (up), within the servo's settling.
    let target = r.cell.location * nalgebra::Translation3::new(0.0, -0.010, 0.0);
    let at_cal = r.record.poses.iter().find(|p| p.0 >= steps[2].end_s).unwrap();
    assert!((at_cal.2 - target.translation.vector).norm() < 2e-4, "{:?}", at_cal.2 - target.translation.vector);

    // CALIBRATE FS: the bias is the sensor's own offset plus the tool's
    // weight at that pose, through the A/D wiring: channel 1 = -F_y with the
    // 1.5 kg tool hanging along the tool's +y; channel 2 = T_y (no moment of
    // a weight along the lever); channel 3 = T_z + 2 mm of coupling of F_y.
    let s = wrist_sensor(1);
    let f_y = s.bias[1] + s.tool_mass * GRAVITY;
    let expected = [-f_y, s.bias[4], s.bias[5] + 0.002 * f_y];
    let bias = r.interp.bias();
    for i in 0..3 {
        let tol = if i == 0 { 0.25 } else { 0.02 };
        assert!((bias[i] - expected[i]).abs() < tol, "channel {}: {} vs {}", i + 1, bias[i], expected[i]);
    }

    // FTRACK: approach, impact, tracking, ended by input 0 after the tool
    // travelled 140 mm along the edge at 10 mm/s.
    let t = r.interp.tracks()[0];
    for p in [Phase::Approach, Phase::Impact, Phase::Tracking] {
        assert!(t.phase_seconds[phase_index(p)] > 0.0, "{p} never entered: {t:?}");
    }
    assert_eq!(t.phase_seconds[phase_index(Phase::Lost)], 0.0);
    assert!(t.phase_first[phase_index(Phase::Approach)] < t.phase_first[phase_index(Phase::Impact)]);
    assert!(t.phase_first[phase_index(Phase::Impact)] < t.phase_first[phase_index(Phase::Tracking)]);
    let tracking = t.phase_seconds[phase_index(Phase::Tracking)];
    assert!((tracking - 14.0).abs() < 0.3, "tracking for {tracking} s at 10 mm/s over 140 mm");
    assert!((t.normal.mean - DEBURR_FORCE).abs() < 0.5, "{:?}", t.normal);
    // The approach: 10 mm clear plus the wrist's deflection before 5 N, at 10 mm/s.
    let approach = t.phase_seconds[phase_index(Phase::Approach)];
    assert!((approach - 1.05).abs() < 0.1, "approach {approach} s");
    assert!(t.approach_speed_max <= 0.0115, "{}", t.approach_speed_max);

    // DEPART FOR 0 -10 0 then HOME: back to the home pose.
    let last = r.record.poses.last().unwrap();
    assert!((last.1 - r.cell.home.translation.vector).norm() < 1e-9);
    assert!((last.2 - r.cell.home.translation.vector).norm() < 2e-3, "{:?}", last.2);
    let names: Vec<&str> = r.record.events.iter().map(|e| e.1.as_str()).collect();
    let find = |n: &str| names.iter().position(|e| *e == n).unwrap_or_else(|| panic!("no {n} in {names:?}"));
    assert!(find("approach") < find("impact") && find("impact") < find("tracking") && find("tracking") < find("until"));
    assert!(find("line 14: DEPART") > find("until"));
    assert_eq!(*names.last().unwrap(), "program done");
}

#[test]
fn ftrack_until_time_and_speed_along_the_task_frame() {
    let src = "MAXSP = 100 20\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 -5 0\nFSEL 0 1 0 0 2 3\n\
               FTRACK 8 40 0 0 0 0 UNTIL TIME 4\n";
    let r = run_program(src, DeburrConfig::default());
    r.result.unwrap();
    let t = r.interp.tracks()[0];
    assert!((t.end_s - t.start_s - 4.0).abs() < 0.011, "{t:?}");
    assert!((t.normal.mean - 40.0).abs() < 1.0, "{:?}", t.normal);
    // The path advanced along the task x (the tool's x at the FTRACK's start,
    // base +x) at 8 mm/s during tracking: exactly in the command; the tool
    // follows it within the servo's lag and its compliance under the contact
    // load (a PD servo: the 40 N and their friction deflect it by about 1 mm).
    let loc = r.cell.location.translation.vector;
    let last = r.record.poses.last().unwrap();
    // (A tick's command uses the path before that tick's advance.)
    let expected = 0.008 * (t.phase_seconds[phase_index(Phase::Tracking)] - 0.01);
    assert!(((last.1 - loc).x - expected).abs() < 1e-9, "{} vs {expected}", (last.1 - loc).x);
    assert!((r.cell.travelled() - expected).abs() < 2e-3, "{} vs {expected}", r.cell.travelled());
}

fn run_error(source: &str) -> RunError {
    match run_program(source, DeburrConfig::default()).result {
        Err(e) => e,
        Ok(o) => panic!("ran: {o:?}"),
    }
}

#[test]
fn run_time_errors_name_the_statement() {
    // CALIBRATE FS with the tool pressed 5 mm into the edge by a position move.
    let e = run_error("MAXSP = 100 20\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 5 0\nCALIBRATE FS\n");
    assert_eq!((e.line, e.column, e.keyword), (4, 1, "CALIBRATE FS"));
    assert_eq!(e.kind, RunErrorKind::CalibrateInContact);
    assert!(e.to_string().contains("move the tool clear"), "{e}");
    // Pressing with -70 N along y: the tool approaches along -y, away from the
    // edge, and finds nothing within 50 mm.
    let e = run_error(
        "MAXSP = 100 20\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 -10 0\nFSEL 0 1 0 0 2 3\n\
                       FTRACK 10 -70 0 0 0 0 UNTIL SIG 0\n",
    );
    assert_eq!((e.line, e.keyword), (5, "FTRACK"));
    assert!(matches!(e.kind, RunErrorKind::NoContact { travelled } if (travelled - 0.05).abs() < 2e-4), "{e}");
    // An approach faster than MAXSP.
    let e = run_error(
        "MAXSP = 5 20\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 -10 0\nFSEL 0 1 0 0 2 3\n\
                       FTRACK 2 70 0 0 0 0 UNTIL SIG 0\n",
    );
    assert!(matches!(e.kind, RunErrorKind::ApproachTooFast { speed, limit } if speed == 0.01 && limit == 0.005), "{e}");
    // While tracking at 70 N the workpiece is pushed 10 mm up at 6 s: through
    // the wrist's 10 N/mm the force jumps past the guard's 150 N and the
    // motion stops.
    let src = "MAXSP = 1000 40\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 -10 0\nFSEL 0 1 0 0 2 3\n\
               FTRACK 10 70 0 0 0 0 UNTIL SIG 0\n";
    let r = run_moving(src, DeburrConfig::default(), Some((6.0, Vector3::new(0.0, 0.0, 0.010))));
    let Err(e) = r.result else { panic!("no force stop") };
    assert!(
        matches!(e.kind, RunErrorKind::ForceLimit { axis: Axis::Y, value, limit } if value > limit && limit == DEBURR_MAX_FORCE),
        "{e}"
    );
    assert!(e.time_s >= 6.0 && e.time_s < 6.1, "{e}");
}

/// The surface drops away by 15 mm during tracking (more than the wrist's
/// 7 mm of deflection at 70 N): the contact is lost,
/// the path stops, the tool re-approaches at half the approach speed and
/// re-contacts; the speed towards the surface never exceeds MAXSP (20 mm/s
/// here, the guard's bound on what the force law may command), and the force
/// never exceeds the limit on re-contact.
#[test]
fn contact_loss_mid_track() {
    let src = "MAXSP = 20 20\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 -10 0\nCALIBRATE FS\nFSEL 0 1 0 0 2 3\n\
               FTRACK 10 70 0 0 0 0 UNTIL SIG 0\nDEPART FOR 0 -10 0\n";
    // (At MAXSP = 20 mm/s the APPRO takes 8.4 s: the FTRACK tracks from 12 s.)
    let r = run_moving(src, DeburrConfig::default(), Some((15.0, Vector3::new(0.0, 0.0, -0.015))));
    r.result.unwrap();
    let t = r.interp.tracks()[0];
    assert_eq!(t.contact_losses, 1, "{t:?}");
    assert!(t.phase_seconds[phase_index(Phase::Lost)] > 0.0);
    // Measured speed towards the surface during approach and re-approach
    // (from 0.1 s into each: the springing back of the servo's deflection
    // when the contact goes is the robot's, not a commanded approach).
    assert!(t.approach_speed_max <= 0.020, "{} m/s", t.approach_speed_max);
    // Commanded speed along the normal (tool y = base -z) over the whole FTRACK.
    let (start, end) = (t.start_s, t.end_s);
    let vmax = r
        .record
        .poses
        .windows(2)
        .filter(|w| w[0].0 >= start && w[1].0 <= end)
        .map(|w| -(w[1].1.z - w[0].1.z) / 0.01)
        .fold(0.0, f64::max);
    assert!(vmax <= 0.020 * (1.0 + 1e-9), "commanded {vmax} m/s towards the surface");
    assert!(t.recontact_peak > 0.0 && t.recontact_peak <= DEBURR_MAX_FORCE, "{}", t.recontact_peak);
    assert!(t.peak[1] <= DEBURR_MAX_FORCE);
    println!(
        "contact loss: re-approach {:.2} s, peak after re-contact {:.1} N, approach speed max {:.1} mm/s",
        t.phase_seconds[phase_index(Phase::Lost)],
        t.recontact_peak,
        t.approach_speed_max * 1e3
    );
    // Tracking resumed and held the force on the lower level.
    assert!((t.normal.mean - DEBURR_FORCE).abs() < 1.5, "{:?}", t.normal);
    let names: Vec<&str> = r.record.events.iter().map(|e| e.1.as_str()).collect();
    let lost = names.iter().position(|e| *e == "lost").unwrap();
    assert_eq!(&names[lost..lost + 3], ["lost", "impact", "tracking"]);
}

/// A clock that only moves when told: the work of a tick takes what the
/// test says, sleeping jumps to the deadline.
struct FakeClock {
    now: Duration,
    sleeps: Vec<Duration>,
}

impl Clock for FakeClock {
    fn now(&self) -> Duration {
        self.now
    }

    fn sleep_until(&mut self, t: Duration) {
        if t > self.now {
            self.sleeps.push(t);
            self.now = t;
        }
    }
}

#[test]
fn pacer_keeps_deadlines_without_drift_and_counts_overruns() {
    let ms = Duration::from_millis;
    let mut p = Pacer::new(FakeClock { now: ms(1000), sleeps: Vec::new() }, ms(10));
    // The work of each tick, ms. Deadlines are 1000 + 10 k:
    // 1003 -> sleep to 1010; 1022 > 1020: late 2; 1023 -> sleep to 1030;
    // 1055 > 1040: late 15; 1059 > 1050: late 9; 1059 -> sleep to 1060
    // (back on the grid: lateness does not carry into drift).
    for w in [3, 12, 1, 25, 4, 0] {
        let now = p.clock().now() + ms(w);
        p.clock_mut().now = now;
        p.wait();
    }
    let o = p.overruns();
    assert_eq!((o.ticks, o.count, o.worst), (6, 3, ms(15)));
    let sleeps: Vec<u128> = p.clock().sleeps.iter().map(|d| d.as_millis()).collect();
    assert_eq!(sleeps, [1010, 1030, 1060]);
    // Deadlines are k T from the start, exact after a million ticks.
    assert_eq!(p.deadline(1_000_000), ms(1000) + Duration::from_secs(10_000));
}

/// The deburring cell with a NaN on one sensor channel every `every`-th
/// tick after the first `after` (CALIBRATE FS rightly refuses a faulted
/// sample); the times of the ticks it spoilt.
struct NanEvery {
    cell: DeburrCell,
    every: u64,
    after: u64,
    ticks: u64,
    spoilt: Vec<u64>,
}

impl Robot<3> for NanEvery {
    fn period_ns(&self) -> u64 {
        self.cell.period_ns()
    }

    fn snapshot(&mut self) -> forcectl_sim::robot::split::Snapshot<3> {
        let mut s = self.cell.snapshot();
        self.ticks += 1;
        if self.ticks > self.after && self.ticks.is_multiple_of(self.every) {
            s.channels[1] = f64::NAN;
            self.spoilt.push(s.time_ns);
        }
        s
    }

    fn command(&mut self, flange: &nalgebra::Isometry3<f64>) -> Result<(), forcectl_model::IkError> {
        self.cell.command(flange)
    }

    fn input(&self, n: u8) -> bool {
        Robot::input(&self.cell, n)
    }

    fn touching(&self) -> bool {
        self.cell.touching()
    }

    fn joint_setpoint(&self) -> nalgebra::SVector<f64, 6> {
        self.cell.joint_setpoint()
    }
}

/// Each faulted sample of an FTRACK is conditioned once and counted once:
/// the run's sensor-fault counter equals the number of spoilt samples that
/// fell on FTRACK ticks (those whose force message carries the routed
/// forces), in every phase of the FTRACK, and Fig. 8's task still ends.
#[test]
fn every_faulted_sample_is_counted_once() {
    let arm = riko_arm().unwrap();
    let cell = DeburrCell::new(&arm, &DeburrConfig::default()).unwrap();
    let spec = deburr_spec(&cell, &arm);
    let tuning = deburr_run_config(&cell, &arm, 0.01).unwrap();
    let task = check(&parse(&fig8()).unwrap(), &spec.info()).unwrap();
    let mut interp = Interpreter::new(&task, spec, tuning, cell.period_ns()).unwrap();
    let mut robot = NanEvery { cell, every: 97, after: 300, ticks: 0, spoilt: Vec::new() };
    let mut record = Record::default();
    let outcome = run::<_, SystemClock, 3>(&mut interp, &mut robot, &mut record, None, 100_000).unwrap();
    assert!(outcome.finished);
    let track_ticks: std::collections::BTreeSet<u64> =
        record.forces.iter().map(|(t, _)| (t * 1e9).round() as u64).collect();
    let in_track = robot.spoilt.iter().filter(|t| track_ticks.contains(t)).count() as u64;
    assert!(in_track > 10, "{in_track} spoilt samples in FTRACK ticks");
    assert_eq!(interp.counters().sensor_faults, in_track);
}
