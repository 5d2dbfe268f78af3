//! Every fault of a robot link, injected by `forcectl emulate --inject` at
//! cycle 200 of Nemec & Zlajpah's deburring program over RSI at 12 ms (the FTRACK has
//! started: the tool presses 70 N on the edge), with the driver's documented
//! action and its numbers (forcectl_link::link's fault table). In every run
//! no commanded step exceeds the driver's per-cycle limit, 1000 mm/s times
//! 12 ms = 12 mm.

mod link_common;

use link_common::{number, pair};

/// Runs with `inject`, the driver stopping after `cycles` cycles.
fn faulted(base: u16, inject: &str, cycles: &str) -> (bool, String, String) {
    let (ok, out, emu) = pair("rsi", base, true, &["--cycles", "700", "--inject", inject], &["--max-cycles", cycles]);
    eprintln!("--inject {inject}\n{out}\n{emu}");
    assert!(number(&emu, "largest step ") <= 12.0, "{emu}");
    (ok, out, emu)
}

/// The run went on to `--max-cycles` (the fault's action let it continue).
fn went_on(ok: bool, out: &str) {
    assert!(ok && out.contains("stopped: --max-cycles reached"), "{out}");
}

#[test]
fn lost_packets_within_the_limit_are_counted() {
    let (ok, out, _) = faulted(49700, "lose=200:3", "300");
    went_on(ok, &out);
    assert_eq!(number(&out, "lost "), 3.0);
}

#[test]
fn a_gap_beyond_the_limit_stops() {
    let (ok, out, _) = faulted(49704, "lose=200:8", "300");
    assert!(!ok);
    assert!(out.contains("stopped: lost packets: 8 robot packets missing in one gap"), "{out}");
    // The robot's next 25 packets are answered with zero corrections.
    assert_eq!(number(&out, "in one gap; "), 25.0);
}

#[test]
fn a_duplicate_is_answered_with_a_hold() {
    let (ok, out, _) = faulted(49708, "duplicate=200", "300");
    went_on(ok, &out);
    assert_eq!(number(&out, "duplicated "), 1.0);
    assert_eq!(number(&out, "lost "), 0.0);
}

#[test]
fn a_reordered_packet_is_dropped() {
    let (ok, out, _) = faulted(49712, "reorder=200", "300");
    went_on(ok, &out);
    // 201 came before 200: one gap of one, then 200 too old.
    assert_eq!(number(&out, "reordered "), 1.0);
    assert_eq!(number(&out, "lost "), 1.0);
}

#[test]
fn a_late_cycle_is_held_by_the_robot() {
    let (ok, out, emu) = faulted(49716, "late=200", "300");
    went_on(ok, &out);
    // The robot's cycle 200 ends before the answer comes: it holds and
    // drops the late answer, and the run goes on. Its late count: that
    // cycle, then the 100 in a row after the driver stopped that make it
    // break off; a loaded host can add cycles that were late of themselves
    // (the driver's deadline misses, printed, not asserted).
    let late = number(&emu, "late ");
    eprintln!("late {late}, driver's deadline misses {}", number(&out, "deadline misses "));
    assert!(late >= 101.0, "{emu}");
}

#[test]
fn a_silent_robot_stops_the_run() {
    let (ok, out, _) = faulted(49720, "silent=200", "600");
    assert!(!ok);
    // Silence limit: 25 periods = 300 ms; nothing left to answer.
    let ms = number(&out, "robot silent: no valid packet for ");
    assert!((300.0..400.0).contains(&ms), "{out}");
    assert_eq!(number(&out, " ms; "), 0.0);
}

#[test]
fn a_stopped_sensor_holds_then_stops() {
    let (ok, out, _) = faulted(49724, "sensor-stop=200", "600");
    assert!(!ok);
    assert!(out.contains("stopped: sensor silent: no new force sample for"), "{out}");
    // Held from 3 periods (36 ms) to 300 ms: about 22 cycles.
    let holds = number(&out, "sensor holds ");
    assert!((18.0..=26.0).contains(&holds), "{out}");
}

#[test]
fn a_jumping_sensor_stops() {
    let (ok, out, _) = faulted(49728, "sensor-jump=200", "600");
    assert!(!ok);
    // 500 N added to Fx (channel 1) on top of the contact force's own change.
    let jump = number(&out, "stopped: sensor jump: channel 1 changed by ");
    assert!((490.0..510.0).contains(&jump), "{out}");
}

#[test]
fn a_malformed_packet_is_dropped() {
    let (ok, out, _) = faulted(49732, "malformed=200", "300");
    went_on(ok, &out);
    assert_eq!(number(&out, "malformed "), 1.0);
    // The malformed packet took cycle 200's place.
    assert_eq!(number(&out, "lost "), 1.0);
}

#[test]
fn a_stranger_is_not_read() {
    let (ok, out, _) = faulted(49736, "stranger=200", "300");
    went_on(ok, &out);
    assert_eq!(number(&out, "strangers "), 1.0);
    assert_eq!(number(&out, "duplicated "), 0.0);
}
