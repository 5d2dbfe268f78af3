//! The identification experiment on a running task: `forcectl run
//! --identify` on the simulated deburring cell of Nemec & Zlajpah 1994, and
//! `forcectl drive --identify --mcap` against `forcectl emulate` serving the
//! same cell on loopback, each followed by `forcectl identify` on its log.
//!
//! The truth is the cell's own response from the normal command to the
//! conditioned normal force, measured in process on the same cell without
//! the sensor's noise and resolution: the constant-force hold runs to 3 s
//! of tracking, then the loop is opened (the flange held at its last
//! command) and a pulse along the normal is given at one tick; the force
//! with the pulse minus the force without, per metre, is the sampled impulse
//! response (averaged over the phases of the split timing), whose first
//! non-zero tap is the delay and whose loop with the incremental PI of
//! eq. 9 (ξ = 0.997, the design's) has the true critical gain.

use forcectl_cli::program::cells::{DEBURR_APPROACH_SPEED, deburr_run_config, deburr_spec};
use forcectl_cli::program::exec::step;
use forcectl_cli::program::{Interpreter, Logger, Robot, check, parse};
use forcectl_log::LogMessage;
use forcectl_sim::design::{DiscreteTf, ForceLoop, GainSearch};
use forcectl_sim::scenario::deburr::{DeburrCell, DeburrConfig, riko_arm, wrist_sensor};
use forcectl_sim::sensor::ForceSensorConfig;
use nalgebra::{Translation3, Vector3, Vector6};

mod link_common;

const BIN: &str = env!("CARGO_BIN_EXE_forcectl");
const XI: f64 = 0.997;

/// `forcectl drive --hold y=70N --hold-for S` on the deburring cell.
fn hold_program(seconds: f64) -> String {
    let out = std::process::Command::new(BIN)
        .args(["drive", "--robot", "egm", "--listen", "127.0.0.1:1", "--robot-addr", "127.0.0.1:2", "--model", "riko"])
        .args(["--period-ms", "10", "--hold", "y=70N", "--hold-for", &seconds.to_string(), "--print-program"])
        .output()
        .unwrap();
    assert!(out.status.success());
    String::from_utf8(out.stdout).unwrap()
}

/// Keeps the conditioned force of `axis` from each `/force` message.
struct ForceOf {
    axis: usize,
    last: f64,
}

impl Logger for ForceOf {
    fn log(&mut self, _: u64, msg: LogMessage) {
        if let LogMessage::Force(f) = msg
            && let Some(v) = f.conditioned.get(self.axis)
        {
            self.last = *v;
        }
    }
}

/// The sampled impulse response of the deburring cell at `period_ns` (see
/// the module docs), `taps` ticks from the pulse. The axis CPU's 1.6 ms
/// does not divide the main period, so the cell is periodic in time (every
/// 8 main ticks at 10 ms, every 4 at 12 ms): the response is averaged over
/// pulses at 8 successive phases, `taps + 1` ticks apart (one run holds them
/// all; the response has died out before the next).
fn impulse_response(period_ns: u64, taps: usize) -> Vec<f64> {
    const PHASES: usize = 8;
    let spacing = taps + 1;
    let source = hold_program(60.0);
    let run = |pulse: f64| -> Vec<f64> {
        let arm = riko_arm().unwrap();
        let ideal = ForceSensorConfig { noise_std: Vector6::zeros(), resolution: Vector6::zeros(), ..wrist_sensor(1) };
        let mut cfg = DeburrConfig { sensor: ideal, ..DeburrConfig::default() };
        cfg.timing.main_period_ns = period_ns;
        let mut cell = DeburrCell::new(&arm, &cfg).unwrap();
        let spec = deburr_spec(&cell, &arm);
        let tuning = deburr_run_config(&cell, &arm, DEBURR_APPROACH_SPEED).unwrap();
        let task = check(&parse(&source).unwrap(), &spec.info()).unwrap();
        let axis = task.tracks().next().unwrap().1.normal.index();
        let mut interp = Interpreter::new(&task, spec, tuning, period_ns).unwrap();
        let mut log = ForceOf { axis, last: f64::NAN };
        let settle = (3e9 / period_ns as f64) as u64;
        let mut tracking = 0;
        while tracking < settle {
            step(&mut interp, &mut cell, &mut log).unwrap();
            if interp.phase() == Some(forcectl::Phase::Tracking) {
                tracking += 1;
            }
        }
        let held = interp.flange_command();
        let normal = interp.tool_command().rotation * Vector3::ith(axis, 1.0);
        let mut force = Vec::new();
        for k in 0..PHASES * spacing + 1 {
            let s = cell.snapshot();
            interp.tick(&s, &cell, &mut log).unwrap();
            force.push(log.last);
            let shift = if k % spacing == 0 && k < PHASES * spacing { pulse } else { 0.0 };
            cell.command(&(Translation3::from(normal * shift) * held)).unwrap();
        }
        force
    };
    let pulse = 5e-4;
    let (base, hit) = (run(0.0), run(pulse));
    // Pulse p is commanded at tick p·spacing; tap j is the force j ticks later.
    (1..=taps)
        .map(|j| {
            let sum: f64 = (0..PHASES).map(|p| hit[p * spacing + j] - base[p * spacing + j]).sum();
            sum / (PHASES as f64 * pulse)
        })
        .collect()
}

/// Delay (samples) and critical gain (m/N) of the true cell at `period_ns`.
fn truth(period_ns: u64) -> (usize, f64) {
    let h = impulse_response(period_ns, 40);
    let max = h.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let delay = 1 + h.iter().position(|v| v.abs() > 1e-3 * max).unwrap();
    // h[j] is tap j + 1: prepend the zero tap of lag 0.
    let num: Vec<f64> = std::iter::once(0.0).chain(h.iter().copied()).collect();
    let g = DiscreteTf { num, den: vec![1.0], period_ns };
    let k = ForceLoop::new(g, 1.0, XI).unwrap().critical_gain(&GainSearch::default()).unwrap();
    let ms = period_ns as f64 * 1e-6;
    eprintln!(
        "truth at {ms} ms: taps {:?}, sum {:.1}, delay {delay}, critical gain {k:.5e}",
        &h[..10],
        h.iter().sum::<f64>()
    );
    (delay, k)
}

/// The identification report's delay and critical gain.
fn identified(log: &str) -> (usize, f64, String) {
    let out = std::process::Command::new(BIN).args(["identify", log, "--xi", "0.997"]).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    let line = |label: &str| text.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("{label}: {text}"));
    let delay = line("delay")[5..].split_whitespace().next().unwrap().parse().unwrap();
    let k = line("critical gain").split("K_f = ").nth(1).unwrap().split_whitespace().next().unwrap().parse().unwrap();
    (delay, k, text)
}

/// `forcectl run --identify` on the deburring cell at 10 ms: a 70 N hold,
/// 10 s of PRBS (±1.40 mm, ±14 N at the cell's nominal stiffness) after 1 s
/// of tracking. The identified delay is the true 2 samples and the critical
/// gain within 5 % of the true cell's (1.771e-4 against 1.777e-4 m/N; a
/// pulse at a single phase of the split timing gives 1.883e-4, the
/// phase-averaged response is the one a PRBS sees).
#[test]
fn run_identify_then_identify_gives_the_cells_delay_and_critical_gain() {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("hold.rrl");
    std::fs::write(&program, hold_program(14.0)).unwrap();
    let log = dir.path().join("run.mcap").display().to_string();
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/riko106");
    let out = std::process::Command::new(BIN)
        .args(["run", &program.display().to_string(), "--robot", models, "--mcap", &log, "--identify"])
        .output()
        .unwrap();
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(out.status.success(), "{text}{}", String::from_utf8_lossy(&out.stderr));
    assert!(text.contains("identify: PRBS") && !text.contains("cut short"), "{text}");
    let (delay, k, report) = identified(&log);
    eprintln!("{text}\n{report}");
    let (true_delay, true_k) = truth(10_000_000);
    assert_eq!(delay, true_delay, "{report}");
    assert!((k / true_k - 1.0).abs() < 0.05, "{k} vs {true_k}\n{report}");
}

/// `forcectl drive --identify --mcap` over ABB EGM at 12 ms against
/// `forcectl emulate` (the deburring cell), bounded to 2400 cycles and the
/// pair's time limits: the identified delay is the true 2 samples and the
/// critical gain within 5 % of the emulated cell's (1.639e-4 against
/// 1.648e-4 m/N).
#[test]
fn drive_identify_against_the_emulator_gives_the_cells_delay_and_critical_gain() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("drive.mcap").display().to_string();
    let task = ["--hold", "y=70N", "--hold-for", "14"];
    let drive = ["--max-cycles", "2300", "--mcap", &log, "--identify"];
    let (ok, out, emu) = link_common::pair_with("egm", 49650, false, &["--cycles", "2400"], &drive, &task);
    eprintln!("{out}\n{emu}");
    assert!(ok && out.contains("stopped: the program ended"), "{out}");
    assert!(out.contains("identify: PRBS") && !out.contains("cut short"), "{out}");
    assert!(out.contains(&format!("log {log}: /force")), "{out}");
    let (delay, k, report) = identified(&log);
    eprintln!("{report}");
    let (true_delay, true_k) = truth(12_000_000);
    assert_eq!(delay, true_delay, "{report}");
    assert!((k / true_k - 1.0).abs() < 0.05, "{k} vs {true_k}\n{report}");
}

/// An excitation beyond the guard's limits is refused before the run, with
/// what to change, and leaves no log; `--identify` needs `--mcap`.
#[test]
fn an_excitation_beyond_the_limits_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let program = dir.path().join("hold.rrl");
    std::fs::write(&program, hold_program(14.0)).unwrap();
    let program = program.display().to_string();
    let log = dir.path().join("run.mcap");
    let models = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/riko106");
    let run = |extra: &[&str]| {
        let o =
            std::process::Command::new(BIN).args(["run", &program, "--robot", models]).args(extra).output().unwrap();
        (o.status.success(), String::from_utf8_lossy(&o.stderr).into_owned())
    };
    let mcap = log.display().to_string();
    // 10 mm at the cell's nominal stiffness swings the force by far more
    // than the 70 N held.
    let (ok, err) = run(&["--mcap", &mcap, "--identify", "--identify-amplitude", "10"]);
    assert!(!ok && err.contains("the tool would lift off") && err.contains("--identify-amplitude"), "{err}");
    assert!(!log.exists());
    let (ok, err) = run(&["--identify"]);
    assert!(!ok && err.contains("--mcap"), "{err}");
}
