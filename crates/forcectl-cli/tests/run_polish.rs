//! `models/programs/polishing.rrl` on the UR3 polishing cell (Pérez-Ubeda et al. 2020 §5.3
//! and §6.3): the program runs to its end, each FTRACK holds its normal
//! force on the stroke (5 N, then 10 N) on a plate that is not where the
//! program was taught, and the approach keeps to its speed.

use forcectl::Phase;
use forcectl_cli::program::cells::{CellRun, POLISH_APPROACH_SPEED, PolishCellConfig, run_polish};
use forcectl_cli::program::{TrackReport, phase_index};
use forcectl_sim::env::geometry::{Material, Pad, series};
use forcectl_sim::robot::UR3_CARTESIAN_STIFFNESS;
use forcectl_sim::scenario::ur3::{PERIOD, sensor_config};

/// Pérez-Ubeda et al. 2020 Table 6: PIV's proportional gain, (m/s)/N.
const K_PF: f64 = 0.001;

fn program() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/programs/polishing.rrl")).unwrap()
}

/// The force's settling time after tracking starts, s: three time
/// constants `1/(K_pf k)` of the loop (1.1 s, `k` = 909 N/m the loop's
/// 1000 N/m in series with the pad and plate), leaving 5 % of the 0.5 N the
/// impact phase hands over.
const SETTLE: f64 = 3.3;

/// Mean, standard deviation and sample count of the true normal force on
/// the stroke of `track`: from [`SETTLE`] after tracking began to the
/// FTRACK's end.
fn stroke_stats(run: &CellRun, track: &TrackReport) -> (f64, f64, usize) {
    let col = |n: &str| run.trace.column(n).unwrap().to_vec();
    let (t, f) = (col("time_s"), col("true_force_n"));
    let from = track.phase_first[phase_index(Phase::Tracking)] + SETTLE;
    let x: Vec<f64> = (0..t.len()).filter(|&k| t[k] >= from && t[k] <= track.end_s).map(|k| f[k]).collect();
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let std = (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n).sqrt();
    (mean, std, x.len())
}

#[test]
fn polishing_program_holds_5_then_10_newtons() {
    let run = run_polish(&program(), &PolishCellConfig::default(), POLISH_APPROACH_SPEED).unwrap();
    run.result.as_ref().unwrap();
    let kinds: Vec<&str> = run.steps.iter().map(|s| s.keyword).collect();
    assert_eq!(kinds, ["APPRO", "CALIBRATE FS", "FTRACK", "DEPART", "FTRACK", "DEPART", "HOME"]);
    assert!(run.steps.iter().all(|s| s.end_s >= s.start_s), "{:?}", run.steps);
    assert_eq!(run.tracks.len(), 2);

    // The sensor's noise, 1 sigma, N.
    let noise = sensor_config(0).noise_std[2];
    for (track, force) in run.tracks.iter().zip([5.0, 10.0]) {
        // UNTIL TIME 20: the FTRACK lasts 20 s to the tick.
        assert!((track.end_s - track.start_s - 20.0).abs() < PERIOD, "{track:?}");
        for p in [Phase::Approach, Phase::Impact, Phase::Tracking] {
            assert!(track.phase_seconds[phase_index(p)] > 0.0, "{p} never entered: {track:?}");
        }
        let first = |p| track.phase_first[phase_index(p)];
        assert!(first(Phase::Approach) < first(Phase::Impact) && first(Phase::Impact) < first(Phase::Tracking));
        // At 3 mm/s the pad does not rebound the tool off the plate.
        assert_eq!(track.contact_losses, 0, "{track:?}");
        let (mean, std, n) = stroke_stats(&run, track);
        eprintln!(
            "FTRACK at {force} N: tracking from {:.2} s, stroke {n} samples: true force mean {mean:.4} N, std {std:.4} N; \
             approach speed up to {:.2} mm/s; peak {:.2} N",
            first(Phase::Tracking),
            track.approach_speed_max * 1e3,
            track.peak[2]
        );
        // At least 8 s of settled stroke (the FTRACK's 20 s less the approach,
        // the impact and the settling).
        assert!(n as f64 * PERIOD > 8.0, "{n} samples");
        // The mean within 5 % of the reference (the design's own error on the
        // tilted plate is 0.05 N: the plate's 0.05 mm/s along the normal over
        // K_pf = 0.001 (m/s)/N).
        assert!((mean - force).abs() < 0.05 * force, "mean {mean} N against {force} N");
        // The standard deviation: the loop passes the sensor's noise to the
        // contact through a first-order low-pass of gain K = K_pf T k per
        // tick, sigma_n sqrt(K/(2 - K)) = 0.006 N; the bound is four times
        // that, for the settling's tail (under 0.025 N at its start) and
        // the friction of the stroke.
        let k = K_PF
            * PERIOD
            * series(UR3_CARTESIAN_STIFFNESS[2], series(Material::ALUMINIUM.stiffness, Pad::POLISHING.stiffness));
        let bound = 4.0 * noise * (k / (2.0 - k)).sqrt();
        assert!(std < bound, "std {std} N against {bound} N");
        // The force never far off while tracking (what the controller saw).
        assert!(track.normal.min > 0.8 * force && track.normal.max < 1.2 * force, "{:?}", track.normal);
    }

    // The approach: the first from rest at the commanded 3 mm/s, within the
    // position loop's overshoot of a velocity step (lightly damped: 30 %); the
    // second starts while the arm still springs back from the DEPART before it
    // (10 mm in 0.37 s at SPEED). Both far below SPEED = 20 % of MAXSP 250 mm/s,
    // the speed of every free motion.
    let speed_limit = 0.2 * 0.250;
    assert!(run.tracks[0].approach_speed_max <= 1.3 * POLISH_APPROACH_SPEED, "{:?}", run.tracks[0]);
    for t in &run.tracks {
        assert!(t.approach_speed_max > 0.0 && t.approach_speed_max < speed_limit, "{t:?}");
    }
    // Every motion of the TCP, free or force-controlled, below SPEED with the
    // loop's overshoot: the measured speed between ticks.
    let col = |n: &str| run.trace.column(n).unwrap().to_vec();
    let (x, y, z) = (col("x_m"), col("y_m"), col("z_m"));
    let peak = (1..x.len())
        .map(|k| ((x[k] - x[k - 1]).powi(2) + (y[k] - y[k - 1]).powi(2) + (z[k] - z[k - 1]).powi(2)).sqrt() / PERIOD)
        .fold(0.0, f64::max);
    eprintln!("peak TCP speed {:.1} mm/s", peak * 1e3);
    assert!(peak < 1.3 * speed_limit, "peak TCP speed {peak} m/s");
}
