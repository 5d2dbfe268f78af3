//! The `forcectl` binary itself: what `design` prints, what `reproduce`
//! writes, and how bad arguments are refused.

use std::fs;
use std::path::Path;
use std::process::{Command, Output};

fn forcectl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forcectl")).args(args).output().expect("the binary runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

fn entries(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> =
        fs::read_dir(dir).unwrap().map(|e| e.unwrap().file_name().to_string_lossy().into_owned()).collect();
    v.sort();
    v
}

#[test]
fn design_prints_the_printed_g_numbers() {
    // Nemec & Zlajpah's printed G(z), K_se = 350 N/rad, ξ = 0.997: the critical gain
    // in closed form is −2 D(−1) / (K_se (1 + ξ) N(−1)) = 0.22442 rad/N.
    let o = forcectl(&["design"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = stdout(&o);
    let (d, n): (f64, f64) = (1.0 + 1.4488 + 0.4738 + 0.0005 - 0.00004, -0.0221 - 0.0180 + 0.0029 - 0.00007);
    let k = -2.0 * d / (350.0 * 1.997 * n);
    assert!((k - 0.2244).abs() < 5e-5, "closed form {k}");
    assert!(s.contains("critical gain         K_f = 0.2244 rad/N"), "{s}");
    assert!(s.contains("gain for zeta = 0.5   K_f = 0.09968 rad/N"), "{s}");
    assert!(s.contains("ratio                 2.252"), "{s}");
    assert!(s.contains("Nemec & Zlajpah 1994 prints"), "{s}");
}

#[test]
fn design_follows_its_options() {
    // K_se = 595 N/rad scales the loop gain by 1.7: the critical gain becomes
    // the paper's 0.132 rad/N.
    let s = stdout(&forcectl(&["design", "--kse", "595"]));
    assert!(s.contains("K_f = 0.1320 rad/N"), "{s}");
    let s = stdout(&forcectl(&["design", "--plant", "joint"]));
    assert!(s.contains("K_f = 5.389e-3 rad/N"), "{s}");
    assert!(s.contains("20 ms loop delay"), "{s}");
    let s = stdout(&forcectl(&["design", "--plant", "joint", "--feedforward", "table"]));
    assert!(s.contains("K_f = 6.165e-6 rad/N"), "{s}");
}

#[test]
fn design_writes_the_locus() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, svg) = (dir.path().join("locus.csv"), dir.path().join("locus.svg"));
    let o = forcectl(&["design", "--xi", "0.8", "--csv", csv.to_str().unwrap(), "--plot", svg.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("gain_rad_per_n,branch,re,im,modulus,zeta"));
    // 402 gains, 5 closed-loop poles each (the loop is of order 5).
    assert_eq!(lines.count(), 402 * 5);
    let plot = fs::read_to_string(&svg).unwrap();
    assert!(plot.starts_with("<svg") && plot.contains("critical K_f"), "{}", &plot[..80]);
    assert_eq!(entries(dir.path()), ["locus.csv", "locus.svg"]);
}

#[test]
fn reproduce_writes_the_table_and_the_files() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("repro");
    let o = forcectl(&["reproduce", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    let table = stdout(&o);
    assert!(table.starts_with("claim"), "{table}");
    assert!(table.contains("PASS") && table.contains("DIFFERS: 1.700x the printed gain"), "{table}");
    let progress = stderr(&o);
    assert!(progress.contains("[1/15] nz94.fig2-root-locus") && progress.contains("[15/15] pu20."), "{progress}");
    assert_eq!(entries(dir.path()), ["repro"], "nothing but the output folder");
    assert_eq!(entries(&out), ["claims.csv", "claims.md", "figures", "logs", "tables", "traces"]);
    let csv = fs::read_to_string(out.join("claims.csv")).unwrap();
    assert!(csv.starts_with("id,claim,paper,criterion,ours,verdict,reason\n"));
    // One line per table row.
    let rows = csv.lines().count() - 1;
    assert_eq!(fs::read_to_string(out.join("claims.md")).unwrap().lines().count(), rows + 2);
    for f in [
        "figures/fig2_root_locus_printed.svg",
        "figures/fig2_root_locus_joint.svg",
        "figures/fig5_stiffness_rise_printed.svg",
        "figures/fig6_estimated_gain_joint.svg",
        "traces/rise_joint_adaptive.csv",
        "traces/delay_step.csv",
        "figures/fig7_stiffness.svg",
        "figures/fig11_polishing_5n.svg",
        "tables/table6.csv",
        "traces/s6.1_velocity_aluminium.csv",
        "figures/fig9_deburring.svg",
        "traces/fig9_deburring.csv",
        "figures/multijoint_step.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // The log reads back: one controller sample per main tick of the 5 s run.
    let log = forcectl_log::LogReader::open(out.join("logs/rise_joint_adaptive.mcap")).unwrap();
    assert!(!log.is_truncated());
    assert_eq!(log.controller().len(), 500);
    let last = &log.controller()[499].msg;
    assert!((last.k_se[0] / 1400.0 - 1.0).abs() < 0.05, "estimate {}", last.k_se[0]);

    // A second run replaces the folder whole.
    fs::write(out.join("stale.txt"), "old").unwrap();
    let o = forcectl(&["reproduce", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("stale.txt").exists());
    assert_eq!(entries(dir.path()), ["repro"]);
}

#[test]
fn bad_arguments_are_refused_with_a_helpful_message() {
    let o = forcectl(&["design", "--kse", "-350"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("--kse") && e.contains("must be > 0, got -350"), "{e}");
    let o = forcectl(&["design", "--xi", "1.5"]);
    assert!(stderr(&o).contains("must be in [0, 1], got 1.5"));
    let o = forcectl(&["design", "--delay-ms", "15"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("multiple of the 10 ms sampling time"), "{}", stderr(&o));
    let o = forcectl(&["design", "--feedforward", "table"]);
    assert!(stderr(&o).contains("add --plant joint"), "{}", stderr(&o));
    let o = forcectl(&["reproduce", "--bogus"]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn reproduce_into_a_missing_or_wrong_place_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = forcectl(&["reproduce", "--out", dir.path().join("no/such/out").to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.contains("does not exist: create it first"), "{e}");
    assert!(entries(dir.path()).is_empty());
    let file = dir.path().join("out");
    fs::write(&file, "keep me").unwrap();
    let o = forcectl(&["reproduce", "--out", file.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stderr(&o).contains("exists and is not a folder"), "{}", stderr(&o));
    assert_eq!(fs::read_to_string(&file).unwrap(), "keep me");
    assert_eq!(entries(dir.path()), ["out"]);
}

#[test]
fn the_help_teaches() {
    let s = stdout(&forcectl(&["design", "--help"]));
    for needle in [
        "--kse <N/rad>",
        "[default: 350]",
        "[default: 0.997]",
        "--delay-ms <MS>",
        "Examples:",
        "forcectl design --kse 595",
    ] {
        assert!(s.contains(needle), "{needle} missing from:\n{s}");
    }
    let s = stdout(&forcectl(&["reproduce", "--help"]));
    assert!(s.contains("[default: out]") && s.contains("nothing is left behind"), "{s}");
}
