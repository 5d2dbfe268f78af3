//! Nemec & Zlajpah 1994 §4, Fig. 8–9: the deburring program on the RIKO-like arm.
//!
//! Fig. 8's program, verbatim, runs through the RRL interpreter of
//! `forcectl run` on the simulated deburring cell
//! (`forcectl_sim::scenario::deburr`): the split controller (10 ms main CPU,
//! the core's `AxisLink` to the 1.6 ms axis CPU, 20 ms of loop delay), the
//! adaptive incremental PI (`Adaptive<IncrementalPi>`, armed by CALIBRATE
//! FS) on the normal force and the two wrist torques (FSEL 0 1 0 0 2 3 with
//! the three-channel wrist sensor), 10 mm/s along the edge, a 4 mm bump
//! where Fig. 9's shape changes (between 5 and 9 s of tracking).
//!
//! Claims, with the numbers (printed) they are judged by:
//!
//! - outside the shape change (from 1 s into tracking to 0.5 s before the
//!   bump, and from 0.5 s after it), the normal force stays within ±3 N of 70 N (the sensor's
//!   own noise and resolution are ±1.5 N of that);
//! - during the shape change it deviates (Fig. 9) by at most 10 N and is back
//!   within ±3 N within 0.5 s after the bump;
//! - the wrist torques stay within ±0.5 N m outside the shape change; during
//!   it the yaw torque (the tool's axis against the tilted normal, 350 mm of
//!   lever) rises to a few N m and is driven back to zero;
//! - the force chatters as Nemec & Zlajpah 1994 says, from the sensor: with the sensor model
//!   (noise 0.4 N, resolution 0.5 N, coupling) the standard deviation of the
//!   measured force on the flat is more than 5 times that with an ideal sensor.

use forcectl_cli::program::cells::{CellRun, run_deburr};
use forcectl_sim::metrics::Fig9Metrics;
use forcectl_sim::scenario::deburr::{DEBURR_FORCE, DeburrConfig, FIG9_SHAPE_CHANGE};
use forcectl_sim::sensor::ForceSensorConfig;

fn fig8() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/models/programs/deburring.rrl")).unwrap()
}

/// Fig. 9's numbers of a run (times from the start of tracking; the shape
/// change is where the tool's end is on the bump).
fn metrics(r: &CellRun) -> (Fig9Metrics, (f64, f64), f64) {
    let f = r.fig9().expect("the run tracked over the bump");
    (f.metrics, f.change, f.true_std)
}

#[test]
fn fig9_force_and_torques_over_the_shape_change() {
    let r = run_deburr(&fig8(), &DeburrConfig::default()).unwrap();
    r.result.clone().unwrap();
    let (m, change, true_std) = metrics(&r);
    println!(
        "Fig. 9 (sensor model): shape change {:.2}-{:.2} s of tracking; |F - 70| <= {:.2} N outside, peak {:.2} N \
         inside, recovery {:?} s; |T| <= {:.3} N m outside, {:.2} N m inside; chattering std {:.3} N (true force \
         {:.3} N), flat mean {:.2} N",
        change.0,
        change.1,
        m.band_outside,
        m.peak_inside,
        m.recovery,
        m.torque_outside,
        m.torque_inside,
        m.chatter_std,
        true_std,
        m.flat_mean
    );
    // The shape change is where Fig. 9 has it, within the servo's lag.
    assert!((change.0 - FIG9_SHAPE_CHANGE.0).abs() < 0.3 && (change.1 - FIG9_SHAPE_CHANGE.1).abs() < 0.3, "{change:?}");
    assert!(m.band_outside <= 3.0, "{m:?}");
    assert!(m.peak_inside > m.band_outside && m.peak_inside <= 10.0, "{m:?}");
    assert!(m.recovery.is_some_and(|t| t <= 0.5), "{m:?}");
    assert!(m.torque_outside <= 0.5, "{m:?}");
    assert!(m.torque_inside > 1.0 && m.torque_inside < 10.0, "{m:?}");
    assert!((m.flat_mean - DEBURR_FORCE).abs() < 0.5, "{m:?}");
    // The program ended on input 0 after 140 mm, departed and went home.
    let kinds: Vec<&str> = r.steps.iter().map(|s| s.keyword).collect();
    assert_eq!(kinds, ["TCP", "APPRO", "CALIBRATE FS", "FTRACK", "DEPART", "HOME"]);
    assert!(r.steps.iter().all(|s| !s.end_s.is_nan()));
    assert_eq!(r.tracks[0].contact_losses, 0);
}

#[test]
fn fig9_chattering_comes_from_the_sensor() {
    let noisy = run_deburr(&fig8(), &DeburrConfig::default()).unwrap();
    let ideal =
        run_deburr(&fig8(), &DeburrConfig { sensor: ForceSensorConfig::ideal(1_000_000), ..Default::default() })
            .unwrap();
    ideal.result.clone().unwrap();
    let (mn, _, tn) = metrics(&noisy);
    let (mi, _, ti) = metrics(&ideal);
    println!(
        "chattering on the flat: measured std {:.3} N with the sensor model, {:.4} N with an ideal sensor; true force \
         std {:.3} N and {:.4} N; wrist torques |T| <= {:.3} and {:.4} N m",
        mn.chatter_std, mi.chatter_std, tn, ti, mn.torque_outside, mi.torque_outside
    );
    assert!(mn.chatter_std > 5.0 * mi.chatter_std, "{mn:?} vs {mi:?}");
    // The noise reaches the contact: the true force chatters more too.
    assert!(tn > ti, "{tn} vs {ti}");
}
