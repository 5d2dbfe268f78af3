//! The correction modes beside RSI `RKorr` and EGM position guidance,
//! through `forcectl drive` ↔ `forcectl emulate` on loopback at 12 ms: a
//! 70 N hold of Nemec & Zlajpah's deburring cell with RSI `AKorr` (axis
//! corrections), EGM joint guidance and EGM path correction. Each robot
//! side applies only its own kind of answer (the emulated EGM robot refuses
//! the others, as its running RAPID instruction does), so a run that
//! presses at all used the mode. The normal force's mean, standard
//! deviation and maximum are within 10 % of the same program run in
//! process, no answer is refused, and no joint command leaves the arm's
//! limits.

use forcectl_cli::program::cells::run_deburr;
use forcectl_sim::scenario::deburr::{DeburrConfig, wrist_sensor};

mod link_common;

use link_common::{BIN, number, pair_with, stats};

fn hold_source() -> String {
    let out = std::process::Command::new(BIN)
        .args(["drive", "--robot", "rsi", "--listen", "127.0.0.1:1", "--robot-addr", "127.0.0.1:2", "--model", "riko"])
        .args(["--period-ms", "12", "--hold", "y=70N", "--hold-for", "5", "--print-program"])
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

fn in_process() -> (f64, f64, f64) {
    let mut cfg = DeburrConfig { sensor: wrist_sensor(1), ..DeburrConfig::default() };
    cfg.timing.main_period_ns = 12_000_000;
    let run = run_deburr(&hold_source(), &cfg).unwrap();
    run.result.unwrap();
    let n = run.tracks[0].normal;
    (n.mean, n.std(), n.max)
}

fn hold(robot: &str, correction: &str, base: u16, sensor: bool) {
    let task = ["--hold", "y=70N", "--hold-for", "5"];
    let mode = ["--correction", correction];
    let emu_extra = [&["--cycles", "1500"][..], &mode].concat();
    let drive_extra = [&["--max-cycles", "1400"][..], &mode].concat();
    let (ok, out, emu) = pair_with(robot, base, sensor, &emu_extra, &drive_extra, &task);
    eprintln!("{out}\n{emu}");
    assert!(ok && out.contains("stopped: the program ended"), "{out}\n{emu}");
    let (link, reference) = (stats(&out), in_process());
    eprintln!("{robot} {correction}: link {link:?}, in process {reference:?}");
    for (name, a, b) in [("mean", link.0, reference.0), ("std", link.1, reference.1), ("max", link.2, reference.2)] {
        assert!((a - b).abs() <= 0.1 * b.abs(), "{name} {a} vs {b} in process");
    }
    assert_eq!(number(&emu, "rejected "), 0.0, "{emu}");
    assert_eq!(number(&emu, "joint commands beyond the limits "), 0.0, "{emu}");
}

#[test]
fn a_hold_over_rsi_axis_corrections_matches_in_process() {
    hold("rsi", "joint", 49650, true);
}

#[test]
fn a_hold_over_egm_joint_guidance_matches_in_process() {
    hold("egm", "joint", 49660, false);
}

#[test]
fn a_hold_over_egm_path_correction_matches_in_process() {
    hold("egm", "path", 49670, false);
}

#[test]
fn rsi_has_no_path_correction() {
    let out = std::process::Command::new(BIN)
        .args(["drive", "--robot", "rsi", "--listen", "127.0.0.1:1", "--robot-addr", "127.0.0.1:2", "--model", "riko"])
        .args(["--period-ms", "12", "--hold", "y=70N", "--sensor", "netft://127.0.0.1:3", "--correction", "path"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("--correction path: RSI has no path correction"), "{err}");
}

#[test]
fn posture_margins_are_checked_naming_the_option_and_value() {
    let out = std::process::Command::new(BIN)
        .args(["drive", "--robot", "egm", "--listen", "127.0.0.1:1", "--robot-addr", "127.0.0.1:2", "--model", "riko"])
        .args(["--period-ms", "12", "--hold", "y=70N", "--joint-margins", "2,5"])
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("posture.joint_slow = 0.0349"), "{err}");
}
