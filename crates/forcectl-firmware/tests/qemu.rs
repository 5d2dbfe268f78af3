//! The firmware, built for `thumbv7em-none-eabihf` and run on qemu's MPS2
//! AN386 board (Cortex-M4F), prints the very trace of the host's `f32` run
//! of the same scenario, bit for bit, and follows the host's `f64` run
//! within [`common::F32_VS_F64`].
//!
//! Needs `qemu-system-arm` (Debian: `apt-get install qemu-system-arm`) and
//! the target (`rustup target add thumbv7em-none-eabihf`); `scripts/test`
//! installs both. Without them this test fails and says what to install.

mod common;

use std::io::Read;
use std::path::Path;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::thread;
use std::time::{Duration, Instant};

use forcectl_firmware::scenario::{Record, Scenario, TICKS};

const QEMU: &str = "qemu-system-arm";

/// A run lasts well under a second; this only bounds a firmware that hangs
/// (an exception handler spinning, for one) instead of exiting.
const RUN_LIMIT: Duration = Duration::from_secs(120);

fn require_qemu() {
    let found = Command::new(QEMU).arg("--version").output().is_ok_and(|out| out.status.success());
    assert!(
        found,
        "`{QEMU}` was not found: the firmware test needs it. Install it (Debian/Ubuntu: \
         `apt-get install qemu-system-arm`; `scripts/test` does so when it runs as root with apt)"
    );
}

fn cargo() -> Command {
    let mut cmd = Command::new(std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into()));
    // Inside the crate directory its `.cargo/config.toml` applies: the
    // thumbv7em-none-eabihf target and the qemu runner.
    cmd.current_dir(Path::new(env!("CARGO_MANIFEST_DIR")));
    cmd
}

fn drain(mut stream: impl Read + Send + 'static) -> thread::JoinHandle<String> {
    thread::spawn(move || {
        let mut text = String::new();
        let _ = stream.read_to_string(&mut text);
        text
    })
}

fn wait(child: &mut Child) -> Option<ExitStatus> {
    let start = Instant::now();
    while start.elapsed() < RUN_LIMIT {
        if let Some(status) = child.try_wait().expect("waiting for qemu") {
            return Some(status);
        }
        thread::sleep(Duration::from_millis(20));
    }
    let _ = child.kill();
    let _ = child.wait();
    None
}

/// Builds the firmware, runs it under qemu and returns its stdout.
fn run_firmware() -> String {
    let build = cargo().args(["build", "--release"]).status().expect("running cargo");
    assert!(
        build.success(),
        "building the firmware failed; is the target installed? (`rustup target add thumbv7em-none-eabihf`)"
    );
    let mut child = cargo()
        .args(["run", "--release", "--quiet"])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("running the firmware");
    let stdout = drain(child.stdout.take().expect("piped stdout"));
    let stderr = drain(child.stderr.take().expect("piped stderr"));
    let status = wait(&mut child);
    let (stdout, stderr) = (stdout.join().expect("stdout reader"), stderr.join().expect("stderr reader"));
    match status {
        None => panic!("the firmware did not exit within {RUN_LIMIT:?}; stderr:\n{stderr}"),
        Some(s) if !s.success() => panic!("the firmware failed ({s}); stdout:\n{stdout}\nstderr:\n{stderr}"),
        Some(_) => stdout,
    }
}

#[test]
fn firmware_on_qemu_prints_the_host_trace() {
    require_qemu();
    let output = run_firmware();

    // The first line reports CPACR: CP10 and CP11 in full access (bits
    // 20–23), which cortex-m-rt sets before `main` on an eabihf target.
    let header = output.lines().next().unwrap_or_default();
    let cpacr = header
        .strip_prefix("# cpacr 0x")
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|hex| u32::from_str_radix(hex, 16).ok())
        .unwrap_or_else(|| panic!("no CPACR report in the first line {header:?}"));
    assert_eq!(cpacr >> 20 & 0xF, 0xF, "the FPU is not enabled: CPACR = {cpacr:#010x}");

    let target: Vec<Record<f32>> = output
        .lines()
        .filter(|l| !l.starts_with('#'))
        .map(|l| Record::parse(l).unwrap_or_else(|| panic!("not a record: {l:?}")))
        .collect();
    assert_eq!(target.len(), TICKS as usize, "the firmware printed {} of {TICKS} ticks", target.len());

    let host: Vec<Record<f32>> = Scenario::<f32>::new().expect("scenario configuration").collect();
    let reference: Vec<Record<f64>> = Scenario::<f64>::new().expect("scenario configuration").collect();

    // Same binary32 operations in the same order (add, subtract, multiply,
    // divide, compare; no libm, no fused multiply-add, no flush-to-zero on
    // either side): IEEE 754 makes the results identical.
    let diffs = common::max_differences(&target, &host);
    for (name, (d, _)) in common::SIGNALS.iter().zip(diffs) {
        println!("max |host f32 − target f32| of {name}: {d:e}");
    }
    let first = host.iter().zip(&target).find(|(h, t)| {
        let bits = |r: &Record<f32>| common::signals(r).map(f64::to_bits);
        (h.tick, h.phase) != (t.tick, t.phase) || bits(h) != bits(t)
    });
    assert!(first.is_none(), "host and target differ first at {first:?} (max differences {diffs:?})");

    let diffs = common::assert_close("target f32 vs host f64", &target, &reference, common::F32_VS_F64);
    for (name, (d, scale)) in common::SIGNALS.iter().zip(diffs) {
        println!("max |target f32 − host f64| of {name}: {d:e} (full scale {scale})");
    }
}
