//! Seed 1's deburring program through `forcectl drive` ↔ `forcectl emulate`
//! on loopback, over KUKA RSI and ABB EGM at 12 ms, against the same program
//! run in process on the same cell: the normal force's mean, standard
//! deviation and maximum within 10 % (with every answer in time the link
//! run is the in-process run: 70.008 N, 1.848 N, 78.19 N both ways), and
//! every cycle of the run answered within its 12 ms deadline. Every process
//! is bounded in cycles, and killed after 120 s.

use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use forcectl_cli::program::cells::run_deburr;
use forcectl_sim::scenario::deburr::{DeburrConfig, wrist_sensor};

const BIN: &str = env!("CARGO_BIN_EXE_forcectl");
const PROGRAM: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/programs/deburring.rrl");

fn wait(mut child: Child, limit: Duration) -> (bool, String) {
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
fn stats(out: &str) -> (f64, f64, f64) {
    let line = out.lines().find(|l| l.starts_with("FTRACK")).unwrap_or_else(|| panic!("no FTRACK line in:\n{out}"));
    let num = |key: &str| -> f64 {
        let rest = &line[line.find(key).unwrap_or_else(|| panic!("{key} in {line}")) + key.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    (num("mean "), num("std "), num("max "))
}

fn misses(out: &str) -> u64 {
    let l = out.lines().find(|l| l.contains("deadline misses")).unwrap();
    let rest = &l[l.find("deadline misses ").unwrap() + 16..];
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

fn run_pair(robot: &str, base: u16, sensor: bool) -> String {
    let (robot_addr, drive_addr, sensor_addr) =
        (format!("127.0.0.1:{base}"), format!("127.0.0.1:{}", base + 1), format!("127.0.0.1:{}", base + 2));
    let mut emu = Command::new(BIN);
    emu.args(["emulate", "--robot", robot, "--model", "riko", "--period-ms", "12", "--cycles", "2500"]).args([
        "--listen",
        &robot_addr,
        "--drive-addr",
        &drive_addr,
        "--sensor-listen",
        &sensor_addr,
    ]);
    if sensor {
        emu.args(["--sensor", "netft"]);
    }
    let emu = emu.stdout(Stdio::piped()).spawn().unwrap();
    std::thread::sleep(Duration::from_millis(300));
    let mut drive = Command::new(BIN);
    drive.args(["drive", "--robot", robot, "--model", "riko", "--period-ms", "12", "--max-cycles", "2400"]).args([
        "--listen",
        &drive_addr,
        "--robot-addr",
        &robot_addr,
        "--program",
        PROGRAM,
    ]);
    if sensor {
        drive.args(["--sensor", &format!("netft://{sensor_addr}")]);
    }
    let (ok, out) = wait(drive.stdout(Stdio::piped()).spawn().unwrap(), Duration::from_secs(120));
    let (_, emu_out) = wait(emu, Duration::from_secs(60));
    eprintln!("{emu_out}");
    assert!(ok, "drive failed:\n{out}\nemulator:\n{emu_out}");
    assert!(out.contains("stopped: the program ended"), "{out}");
    out
}

fn in_process() -> (f64, f64, f64) {
    let mut cfg = DeburrConfig { sensor: wrist_sensor(1), ..DeburrConfig::default() };
    cfg.timing.main_period_ns = 12_000_000;
    let source = std::fs::read_to_string(PROGRAM).unwrap();
    let run = run_deburr(&source, &cfg).unwrap();
    run.result.unwrap();
    let n = run.tracks[0].normal;
    (n.mean, n.std(), n.max)
}

fn within(label: &str, link: (f64, f64, f64), reference: (f64, f64, f64)) {
    eprintln!(
        "{label}: link mean {:.3} std {:.3} max {:.3}; in process mean {:.3} std {:.3} max {:.3}",
        link.0, link.1, link.2, reference.0, reference.1, reference.2
    );
    for (name, a, b) in [("mean", link.0, reference.0), ("std", link.1, reference.1), ("max", link.2, reference.2)] {
        assert!((a - b).abs() <= 0.1 * b.abs(), "{label}: {name} {a} vs {b} in process");
    }
}

#[test]
fn deburring_over_rsi_matches_in_process() {
    let out = run_pair("rsi", 49610, true);
    eprintln!("{out}");
    within("rsi", stats(&out), in_process());
    assert_eq!(misses(&out), 0, "{out}");
}

#[test]
fn deburring_over_egm_matches_in_process() {
    let out = run_pair("egm", 49620, false);
    eprintln!("{out}");
    within("egm", stats(&out), in_process());
    assert_eq!(misses(&out), 0, "{out}");
}
