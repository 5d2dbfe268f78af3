//! Running `forcectl drive` against `forcectl emulate` on loopback, bounded
//! in cycles and in time.

#![allow(dead_code, unreachable_pub)]

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use forcectl_cli::program::cells::run_deburr;
use forcectl_sim::scenario::deburr::{DeburrConfig, wrist_sensor};

pub const BIN: &str = env!("CARGO_BIN_EXE_forcectl");
pub const PROGRAM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/programs/deburring.rrl");

pub fn wait(mut child: Child, limit: Duration) -> (bool, String) {
    let end = Instant::now() + limit;
    loop {
        match child.try_wait() {
            Ok(Some(status)) => {
                let out = child.wait_with_output().map(|o| String::from_utf8_lossy(&o.stdout).into_owned());
                return (status.success(), out.unwrap_or_default());
            }
            _ if Instant::now() > end => {
                let _ = child.kill();
                return (false, "killed after the time limit".into());
            }
            _ => std::thread::sleep(Duration::from_millis(50)),
        }
    }
}

/// `(mean, std, max)` of the first FTRACK line of `drive`'s output.
pub fn stats(out: &str) -> (f64, f64, f64) {
    let line = out.lines().find(|l| l.starts_with("FTRACK")).unwrap_or_else(|| panic!("no FTRACK line in:\n{out}"));
    let num = |key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    (num("mean "), num("std "), num("max "))
}

pub fn misses(out: &str) -> u64 {
    let l = out.lines().find(|l| l.contains("deadline misses")).unwrap();
    let rest = &l[l.find("deadline misses ").unwrap() + 16..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

/// Runs `emulate` (the deburring cell at 12 ms) and `drive` on ports
/// `base..base+3` with extra arguments; `(drive succeeded, drive's output,
/// the emulator's output)`.
pub fn pair(robot: &str, base: u16, sensor: bool, emu_extra: &[&str], drive_extra: &[&str]) -> (bool, String, String) {
    let program = ["--program", PROGRAM];
    pair_with(robot, base, sensor, emu_extra, drive_extra, &program)
}

/// [`pair`] with the task's arguments (`--program FILE` or `--hold ...`).
pub fn pair_with(
    robot: &str,
    base: u16,
    sensor: bool,
    emu_extra: &[&str],
    drive_extra: &[&str],
    task: &[&str],
) -> (bool, String, String) {
    let (robot_addr, drive_addr, sensor_addr) =
        (format!("127.0.0.1:{base}"), format!("127.0.0.1:{}", base + 1), format!("127.0.0.1:{}", base + 2));
    let mut emu = Command::new(BIN);
    emu.args(["emulate", "--robot", robot, "--model", "riko", "--period-ms", "12"])
        .args(["--listen", &robot_addr, "--drive-addr", &drive_addr, "--sensor-listen", &sensor_addr])
        .args(emu_extra);
    if sensor {
        emu.args(["--sensor", "netft"]);
    }
    let emu = emu.stdout(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let mut drive = Command::new(BIN);
    drive
        .args(["drive", "--robot", robot, "--model", "riko", "--period-ms", "12"])
        .args(["--listen", &drive_addr, "--robot-addr", &robot_addr])
        .args(task)
        .args(drive_extra);
    if sensor {
        drive.args(["--sensor", &format!("netft://{sensor_addr}")]);
    }
    let (ok, out) = wait(drive.stdout(Stdio::piped()).spawn().unwrap(), Duration::from_secs(120));
    let (_, emu_out) = wait(emu, Duration::from_secs(60));
    (ok, out, emu_out)
}

/// The number after `key` in `out`.
pub fn number(out: &str, key: &str) -> f64 {
    let at = out.find(key).unwrap_or_else(|| panic!("no '{key}' in:\n{out}"));
    let rest = &out[at + key.len()..];
    let end = rest.find(|c: char| !(c.is_ascii_digit() || c == '.' || c == '-')).unwrap_or(rest.len());
    rest[..end].parse().unwrap_or_else(|_| panic!("'{key}' not followed by a number in:\n{out}"))
}

/// The whole deburring program, answers checked, with the posture guard
/// (the default): the program's closest approach to a limit is joint 3 at
/// −45.15°, 14.85° from the −60° of `models/riko106.urdf`, outside the
/// default 10° slow margin.
pub fn run_pair(robot: &str, base: u16, sensor: bool) -> String {
    let drive = ["--max-cycles", "2400"];
    let (ok, out, emu_out) = pair(robot, base, sensor, &["--cycles", "2500"], &drive);
    eprintln!("{emu_out}");
    assert!(ok, "drive failed:\n{out}\nemulator:\n{emu_out}");
    assert!(out.contains("stopped: the program ended"), "{out}");
    out
}

/// The program `--hold y=70N --hold-for 5` generates.
pub fn hold_source() -> String {
    let out = std::process::Command::new(BIN)
        .args(["drive", "--robot", "rsi", "--listen", "127.0.0.1:1", "--robot-addr", "127.0.0.1:2", "--model", "riko"])
        .args(["--period-ms", "12", "--hold", "y=70N", "--hold-for", "5", "--print-program"])
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

/// `(mean, std, max)` of the normal force of `source` run in process on the
/// deburring cell at 12 ms.
pub fn in_process_of(source: &str) -> (f64, f64, f64) {
    let mut cfg = DeburrConfig { sensor: wrist_sensor(1), ..DeburrConfig::default() };
    cfg.timing.main_period_ns = 12_000_000;
    let run = run_deburr(source, &cfg).unwrap();
    run.result.unwrap();
    let n = run.tracks[0].normal;
    (n.mean, n.std(), n.max)
}

/// The link run's `(mean, std, max)` within 10 % of the in-process run's.
pub fn within(label: &str, link: (f64, f64, f64), reference: (f64, f64, f64)) {
    eprintln!(
        "{label}: link mean {:.3} std {:.3} max {:.3}; in process mean {:.3} std {:.3} max {:.3}",
        link.0, link.1, link.2, reference.0, reference.1, reference.2
    );
    for (name, a, b) in [("mean", link.0, reference.0), ("std", link.1, reference.1), ("max", link.2, reference.2)] {
        assert!((a - b).abs() <= 0.1 * b.abs(), "{label}: {name} {a} vs {b} in process");
    }
}
