//! Nemec & Zlajpah's deburring program through `forcectl drive` ↔ `forcectl emulate`
//! on loopback, over KUKA RSI and ABB EGM at 12 ms, against the same program
//! run in process on the same cell: the normal force's mean, standard
//! deviation and maximum within 10 % (with every answer in time the link
//! run is the in-process run: 70.008 N, 1.848 N, 78.19 N both ways). The
//! deadline misses are printed, not asserted: they measure the host's
//! scheduling, not the code (BENCHMARKS.md has the loopback latency run).
//! Every process is bounded in cycles, and killed after 120 s.

use forcectl_cli::program::cells::run_deburr;
use forcectl_sim::scenario::deburr::{DeburrConfig, wrist_sensor};

mod link_common;

use link_common::{BIN, PROGRAM, misses, pair_with, run_pair, stats};

fn in_process() -> (f64, f64, f64) {
    in_process_of(&std::fs::read_to_string(PROGRAM).unwrap())
}

fn in_process_of(source: &str) -> (f64, f64, f64) {
    let mut cfg = DeburrConfig { sensor: wrist_sensor(1), ..DeburrConfig::default() };
    cfg.timing.main_period_ns = 12_000_000;
    let run = run_deburr(source, &cfg).unwrap();
    run.result.unwrap();
    let n = run.tracks[0].normal;
    (n.mean, n.std(), n.max)
}

fn report_misses(out: &str) {
    eprintln!("deadline misses: {} (12 ms deadline)", misses(out));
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
    report_misses(&out);
}

#[test]
fn deburring_over_egm_matches_in_process() {
    let out = run_pair("egm", 49620, false);
    eprintln!("{out}");
    within("egm", stats(&out), in_process());
    report_misses(&out);
}

/// The program `--hold y=70N --hold-for 5` generates.
fn hold_source() -> String {
    let out = std::process::Command::new(BIN)
        .args(["drive", "--robot", "rsi", "--listen", "127.0.0.1:1", "--robot-addr", "127.0.0.1:2", "--model", "riko"])
        .args(["--period-ms", "12", "--hold", "y=70N", "--hold-for", "5", "--print-program"])
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

fn hold(robot: &str, base: u16, sensor: bool) {
    let task = ["--hold", "y=70N", "--hold-for", "5"];
    let (ok, out, emu) = pair_with(robot, base, sensor, &["--cycles", "1500"], &["--max-cycles", "1400"], &task);
    eprintln!("{out}\n{emu}");
    assert!(ok && out.contains("stopped: the program ended"), "{out}");
    within(&format!("hold over {robot}"), stats(&out), in_process_of(&hold_source()));
    report_misses(&out);
}

#[test]
fn a_constant_force_hold_over_rsi_matches_in_process() {
    hold("rsi", 49630, true);
}

#[test]
fn a_constant_force_hold_over_egm_matches_in_process() {
    hold("egm", 49640, false);
}
