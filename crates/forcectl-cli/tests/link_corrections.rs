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

mod link_common;

use link_common::{BIN, hold_source, in_process_of, number, pair_with, stats, within};

fn in_process() -> (f64, f64, f64) {
    in_process_of(&hold_source())
}

fn hold(robot: &str, correction: &str, base: u16, sensor: bool) {
    let task = ["--hold", "y=70N", "--hold-for", "5"];
    let mode = ["--correction", correction];
    let emu_extra = [&["--cycles", "1500"][..], &mode].concat();
    let drive_extra = [&["--max-cycles", "1400"][..], &mode].concat();
    let (ok, out, emu) = pair_with(robot, base, sensor, &emu_extra, &drive_extra, &task);
    eprintln!("{out}\n{emu}");
    assert!(ok && out.contains("stopped: the program ended"), "{out}\n{emu}");
    within(&format!("{robot} {correction}"), stats(&out), in_process());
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
