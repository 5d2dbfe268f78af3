//! `forcectl run` as a process: nothing is written for a bad program, the
//! MCAP log reads back (with our reader and with the official `mcap` Python
//! package) with the counts the summary prints, a failed run still finishes
//! its log, and a run killed mid-way leaves a log that reads up to its last
//! chunk.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use forcectl_log::{EventKind, LogReader};

const ROOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../..");

fn forcectl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forcectl")).current_dir(ROOT).args(args).output().expect("the binary runs")
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

fn fig8() -> String {
    format!("{ROOT}/models/programs/deburring.rrl")
}

/// The test virtual environment of `scripts/test`, if it has been made.
fn venv_python() -> Option<PathBuf> {
    let p = PathBuf::from(ROOT).join("target/pyenv/bin/python");
    p.is_file().then_some(p)
}

/// Runs crates/forcectl-log/tests/read_with_mcap.py on `file` with the venv's
/// Python (the official `mcap` package), or says why it was skipped.
fn python_check(file: &Path, expect: &BTreeMap<String, u64>, truncated: bool) -> Option<String> {
    let Some(python) = venv_python() else {
        eprintln!(
            "SKIPPED the mcap Python check: no target/pyenv (./scripts/test makes it; python/tests/test_run_cli.py \
             runs the same check in the Python suite)"
        );
        return None;
    };
    let mut cmd = Command::new(python);
    cmd.arg(format!("{ROOT}/crates/forcectl-log/tests/read_with_mcap.py")).arg(file);
    for (topic, n) in expect {
        cmd.arg("--expect").arg(format!("{topic}={n}"));
    }
    if truncated {
        cmd.arg("--truncated");
    }
    let out = cmd.output().unwrap();
    assert!(out.status.success(), "read_with_mcap.py failed:\n{}\n{}", text(&out.stdout), text(&out.stderr));
    Some(text(&out.stdout))
}

/// `/force 1813, /pose 1813, ...` of the summary's log line.
fn summary_counts(stdout: &str) -> BTreeMap<String, u64> {
    let line = stdout.lines().find(|l| l.trim_start().starts_with("log ")).unwrap_or_else(|| panic!("{stdout}"));
    let (_, rest) = line.split_once(": ").unwrap();
    let (counts, dropped) = rest.split_once("; dropped ").unwrap();
    assert_eq!(dropped.trim(), "0", "{line}");
    counts
        .split(", ")
        .map(|c| {
            let (t, n) = c.split_once(' ').unwrap();
            (t.to_string(), n.parse().unwrap())
        })
        .collect()
}

fn reader_counts(log: &LogReader) -> BTreeMap<String, u64> {
    let c = log.counts();
    forcectl_log::Channel::ALL.iter().map(|ch| (ch.topic().to_string(), c.get(*ch))).collect()
}

/// The log of a finished run at `path` against the run's summary `stdout`:
/// one message per channel and tick on /force, /pose, /joints and
/// /controller, every channel's count as the summary gives it, not
/// truncated, and the `events` among its events. Returns the log and the
/// summary's counts.
fn read_back(stdout: &str, path: &Path, events: &[&str]) -> (LogReader, BTreeMap<String, u64>) {
    let ticks: u64 = stdout.split(" ticks,").next().unwrap().rsplit(' ').next().unwrap().parse().unwrap();
    let expected = summary_counts(stdout);
    for topic in ["/force", "/pose", "/joints", "/controller"] {
        assert_eq!(expected[topic], ticks, "{topic}");
    }
    let log = LogReader::open(path).unwrap();
    assert!(!log.is_truncated());
    assert_eq!(reader_counts(&log), expected);
    let logged: Vec<&str> = log.events().iter().map(|e| e.msg.text.as_ref()).collect();
    for want in events {
        assert!(logged.contains(want), "{want} not in {logged:?}");
    }
    (log, expected)
}

#[test]
fn a_bad_program_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap");
    let cases = [
        // A syntax error: the parser's line and column.
        ("MAXSP = 1000 40\nFSEL 0 1 0 0 2 3\nFTRACK 10 70 0 0 0 0 UNTIL FORCE 80\n", ":3:28: expected SIG or TIME"),
        // A checker error against the robot: channel 4 of a 3-channel sensor.
        ("MAXSP = 1000 40\nFSEL 0 1 0 0 2 4\n", ":2:16: FSEL channel 4"),
        // FTRACK before FSEL.
        ("MAXSP = 1000 40\nFTRACK 10 70 0 0 0 0 UNTIL SIG 0\n", ":2:1: FTRACK before FSEL"),
    ];
    for (source, expected) in cases {
        let prog = dir.path().join("bad.rrl");
        std::fs::write(&prog, source).unwrap();
        let o = forcectl(&["run", prog.to_str().unwrap(), "--mcap", log.to_str().unwrap()]);
        assert!(!o.status.success());
        let err = text(&o.stderr);
        assert!(err.contains(&format!("bad.rrl{expected}")), "{err}");
        assert!(err.contains('^'), "the caret under the column: {err}");
        assert!(!log.exists(), "a log was created for a bad program");
    }
    // A robot without a cell (the UR3's files under another name), and a
    // missing robot file.
    let models = tempfile::tempdir().unwrap();
    for ext in ["urdf", "toml"] {
        std::fs::copy(format!("{ROOT}/models/ur3.{ext}"), models.path().join(format!("other.{ext}"))).unwrap();
    }
    let other = models.path().join("other");
    let o = forcectl(&["run", &fig8(), "--robot", other.to_str().unwrap(), "--mcap", log.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(err.contains("no simulated cell for the robot 'other'"), "{err}");
    assert!(err.contains("riko106") && err.contains("ur3"), "the cells are listed: {err}");
    let o = forcectl(&["run", &fig8(), "--robot", "models/nothing", "--mcap", log.to_str().unwrap()]);
    assert!(text(&o.stderr).contains("no file"), "{}", text(&o.stderr));
    assert!(!log.exists());
    assert_eq!(std::fs::read_dir(dir.path()).unwrap().count(), 1, "only bad.rrl");
}

#[test]
fn the_log_reads_back_with_the_counts_of_the_summary() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("deburr.mcap");
    let o = forcectl(&["run", &fig8(), "--mcap", path.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", text(&o.stderr));
    // The summary: steps with times, the FTRACK's phases and statistics.
    for want in ["line  13  FTRACK", "phases: approach", "impact", "tracking", "normal force while tracking: mean 70.0"]
    {
        assert!(stdout.contains(want), "no '{want}' in:\n{stdout}");
    }
    let (log, expected) =
        read_back(&stdout, &path, &["line 13: FTRACK", "approach", "impact", "tracking", "until", "program done"]);
    // The force the controller used is on /force: the normal force, axis y.
    let tracking: Vec<f64> = log
        .force()
        .iter()
        .filter(|m| m.log_time_ns > 5_000_000_000 && m.log_time_ns < 15_000_000_000)
        .map(|m| m.msg.conditioned[1])
        .collect();
    let mean = tracking.iter().sum::<f64>() / tracking.len() as f64;
    assert!((mean - 70.0).abs() < 1.0, "{mean}");
    if let Some(out) = python_check(&path, &expected, false) {
        assert!(out.contains("ok: every channel read with the mcap package"), "{out}");
    }
}

/// `--log-format ros2` writes the same run as a ROS 2 bag: it reads back
/// into exactly the samples of the json log of the same run, and its header
/// and channels are what ROS 2 readers look for.
#[test]
fn the_ros2_log_holds_the_samples_of_the_json_log() {
    let dir = tempfile::tempdir().unwrap();
    let json = dir.path().join("deburr-json.mcap");
    let ros2 = dir.path().join("deburr-ros2.mcap");
    let o = forcectl(&["run", &fig8(), "--mcap", json.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let o = forcectl(&["run", &fig8(), "--mcap", ros2.to_str().unwrap(), "--log-format", "ros2"]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", text(&o.stderr));
    let (from_ros2, _) = read_back(&stdout, &ros2, &["approach", "impact", "tracking", "program done"]);
    let from_json = LogReader::open(&json).unwrap();
    assert_eq!(from_ros2.force(), from_json.force());
    assert_eq!(from_ros2.pose(), from_json.pose());
    assert_eq!(from_ros2.joints(), from_json.joints());
    assert_eq!(from_ros2.controller(), from_json.controller());
    assert_eq!(from_ros2.events(), from_json.events());
    let bytes = std::fs::read(&ros2).unwrap();
    assert_eq!(&bytes[..8], b"\x89MCAP0\r\n");
    // Header record: opcode 1, length, then the profile string "ros2".
    assert_eq!(&bytes[17..25], b"\x04\0\0\0ros2");
    let o = forcectl(&["run", &fig8(), "--mcap", ros2.to_str().unwrap(), "--log-format", "yaml"]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(err.contains("json") && err.contains("ros2"), "the formats are listed: {err}");
}

/// Pérez-Ubeda et al.'s polishing program on the UR3: the summary's statistics, and the
/// log with one message per tick on every signal channel, read back.
#[test]
fn the_polishing_program_runs_on_the_ur3_and_logs() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("polish.mcap");
    let prog = format!("{ROOT}/models/programs/polishing.rrl");
    let o = forcectl(&["run", &prog, "--robot", "models/ur3", "--mcap", path.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert!(o.status.success(), "{stdout}\n{}", text(&o.stderr));
    for want in ["in the polish cell, main period 8 ms", "line  17  FTRACK", "line  19  FTRACK", "contact losses 0"] {
        assert!(stdout.contains(want), "no '{want}' in:\n{stdout}");
    }
    let events = ["line 17: FTRACK", "line 19: FTRACK", "approach", "impact", "tracking", "until", "program done"];
    let (log, expected) = read_back(&stdout, &path, &events);
    // The normal force the controller used (axis z, /force) on the settled
    // part of each stroke, 1 % of the reference (the cell's own test bounds
    // the true force; here the log must carry the same numbers): the
    // strokes' tracking begins about 10 s into each FTRACK (at 2.5 s and
    // 22.9 s), settled 3.3 s later.
    for (from, to, force) in [(16.0, 22.0, 5.0), (36.5, 42.5, 10.0)] {
        let f: Vec<f64> = log
            .force()
            .iter()
            .filter(|m| m.log_time_ns as f64 * 1e-9 >= from && (m.log_time_ns as f64 * 1e-9) < to)
            .map(|m| m.msg.conditioned[2])
            .collect();
        assert!(f.len() > 700, "{}", f.len());
        let mean = f.iter().sum::<f64>() / f.len() as f64;
        assert!((mean - force).abs() < 0.02 * force, "{mean} N against {force} N");
    }
    if let Some(out) = python_check(&path, &expected, false) {
        assert!(out.contains("ok: every channel read with the mcap package"), "{out}");
    }
}

#[test]
fn a_failed_run_finishes_its_log_and_exits_non_zero() {
    let dir = tempfile::tempdir().unwrap();
    let prog = dir.path().join("away.rrl");
    // Pressing along -y: the approach moves away from the edge.
    std::fs::write(
        &prog,
        "MAXSP = 1000 40\nTCP 1 = 0 350 0 0 0 0\nAPPRO TO 1 FOR 0 -10 0\nFSEL 0 1 0 0 2 3\nFTRACK 10 -70 0 0 0 0 UNTIL SIG 0\n",
    )
    .unwrap();
    let path = dir.path().join("failed.mcap");
    let o = forcectl(&["run", prog.to_str().unwrap(), "--mcap", path.to_str().unwrap()]);
    assert!(!o.status.success());
    let err = text(&o.stderr);
    assert!(err.contains("line 5, column 1 (FTRACK)") && err.contains("no contact after 50.0 mm"), "{err}");
    let log = LogReader::open(&path).unwrap();
    assert!(!log.is_truncated(), "the log was not finished");
    let last = log.events().last().unwrap();
    assert_eq!(last.msg.kind, EventKind::Fault);
    assert!(last.msg.text.contains("no contact"), "{:?}", last.msg);
    let expected = summary_counts(&text(&o.stdout));
    assert_eq!(reader_counts(&log), expected);
    python_check(&path, &expected, false);
}

#[test]
fn a_killed_realtime_run_leaves_a_readable_log() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("killed.mcap");
    let mut child = Command::new(env!("CARGO_BIN_EXE_forcectl"))
        .current_dir(ROOT)
        .args(["run", &fig8(), "--realtime", "--mcap", path.to_str().unwrap()])
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Fig. 8 takes 18 s at its period: kill it once a few 64 KiB chunks are
    // on disk (about 1.3 s of the run each), within 8 s at most.
    let start = Instant::now();
    while std::fs::metadata(&path).map_or(0, |m| m.len()) < 3 * 64 * 1024 && start.elapsed() < Duration::from_secs(8) {
        std::thread::sleep(Duration::from_millis(50));
    }
    assert!(child.try_wait().unwrap().is_none(), "the run ended before it was killed");
    child.kill().unwrap(); // SIGKILL
    let status = child.wait().unwrap();
    assert!(!status.success());
    let log = LogReader::open(&path).unwrap();
    assert!(log.is_truncated());
    let counts = reader_counts(&log);
    // Whole ticks up to the last closed chunk: the four per-tick channels
    // within a tick of each other, and in time order.
    let n = counts["/force"];
    assert!(n > 100, "{counts:?}");
    for topic in ["/pose", "/joints", "/controller"] {
        assert!(counts[topic].abs_diff(n) <= 1, "{counts:?}");
    }
    assert!(log.force().windows(2).all(|w| w[0].log_time_ns < w[1].log_time_ns));
    python_check(&path, &counts, true);
}

#[test]
fn the_help_is_the_language_reference() {
    let s = text(&forcectl(&["run", "--help"]).stdout);
    for needle in [
        "MAXSP = v w",
        "FTRACK c1 .. c6 UNTIL SIG n",
        "CALIBRATE FS",
        "--robot <PATH>",
        "[default: models/riko106]",
        "--mcap <FILE.mcap>",
        "--realtime",
        "--signal <N=SECONDS>",
        "still finishes the log",
        "Examples:",
    ] {
        assert!(s.contains(needle), "{needle} missing from:\n{s}");
    }
    let o = forcectl(&["run", &fig8(), "--signal", "20=1"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(text(&o.stderr).contains("the input must be 0 to 15"), "{}", text(&o.stderr));
}
