//! Nemec & Zlajpah's deburring program through `forcectl drive` ↔ `forcectl emulate`
//! on loopback, over KUKA RSI and ABB EGM at 12 ms, against the same program
//! run in process on the same cell: the normal force's mean, standard
//! deviation and maximum within 10 % (with every answer in time the link
//! run is the in-process run: 70.008 N, 1.848 N, 78.19 N both ways). The
//! deadline misses are printed, not asserted: they measure the host's
//! scheduling, not the code (BENCHMARKS.md has the loopback latency run).
//! Every process is bounded in cycles, and killed after 120 s.

mod link_common;

use link_common::{PROGRAM, hold_source, in_process_of, misses, number, pair_with, run_pair, stats, within};

fn in_process() -> (f64, f64, f64) {
    in_process_of(&std::fs::read_to_string(PROGRAM).unwrap())
}

fn report_misses(out: &str) {
    eprintln!("deadline misses: {} (12 ms deadline)", misses(out));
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

/// With wide joint margins (slow within 20°, stop within 16° of a limit)
/// the deburring program, which unguarded comes to 14.85° of joint 3's
/// limit and about 15.5° of joint 5's, is slowed and then stopped with a
/// named fault at the first step that would end inside the stop margin.
#[test]
fn deburring_stops_before_a_wide_joint_margin() {
    let drive = ["--max-cycles", "2400", "--joint-margins", "20,16"];
    let (ok, out, emu) = link_common::pair("egm", 49680, false, &["--cycles", "2500"], &drive);
    eprintln!("{out}\n{emu}");
    assert!(!ok);
    let stop = out.lines().find(|l| l.starts_with("stopped: joint limit: joint ")).unwrap_or_else(|| panic!("{out}"));
    // "... would go to -84.07 deg, 15.93 deg from its limit -100.00 deg; ..."
    let from_limit = number(stop, "deg, ");
    assert!((15.0..16.0).contains(&from_limit), "{stop}");
    assert!(number(&out, "slowed near a joint limit or a singular pose ") >= 1.0, "{out}");
}
