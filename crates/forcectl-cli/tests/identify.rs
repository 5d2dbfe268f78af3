//! `forcectl identify`: a simulated experiment on the printed G(z) of
//! Nemec & Zlajpah 1994 identified from its MCAP log, the model file read
//! back by `forcectl design --model`, and bad logs refused with what to
//! record instead.

use std::path::Path;
use std::process::{Command, Output};

use forcectl_log::{Axes, ControllerSample, ForceSample, LogWriter};

fn forcectl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forcectl")).args(args).output().expect("the binary runs")
}

fn text(o: &Output) -> (String, String) {
    (String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

/// The number after `label` on its line of `s` (the report's `K_f = x` form).
fn number_after(s: &str, label: &str) -> f64 {
    let line = s.lines().find(|l| l.starts_with(label)).unwrap_or_else(|| panic!("no '{label}' in {s}"));
    let rest = line.split("K_f = ").nth(1).unwrap();
    rest.split_whitespace().next().unwrap().parse().unwrap()
}

#[test]
fn a_simulated_run_is_identified_and_designed_on() {
    let dir = tempfile::tempdir().unwrap();
    let p = |n: &str| dir.path().join(n).display().to_string();
    let o = forcectl(&[
        "identify",
        &p("run.mcap"),
        "--simulate",
        "printed",
        "--model",
        &p("m.toml"),
        "--plot",
        &p("fit.svg"),
    ]);
    let (out, err) = text(&o);
    assert!(o.status.success(), "{out}{err}");
    assert!(out.contains("delay                 1 samples (10 ms)"), "{out}");
    // The true loop's critical gain in closed form: 0.22442 rad/N.
    let k = number_after(&out, "critical gain");
    assert!((k / 0.22442 - 1.0).abs() < 0.05, "{k}\n{out}");
    assert!(out.contains("(slope of the force over /joints q)"), "{out}");
    let svg = std::fs::read_to_string(p("fit.svg")).unwrap();
    assert!(svg.starts_with("<svg") && svg.contains("measured"), "{}", &svg[..200.min(svg.len())]);
    let o = forcectl(&["design", "--model", &p("m.toml")]);
    let (dout, derr) = text(&o);
    assert!(o.status.success(), "{dout}{derr}");
    assert_eq!(number_after(&dout, "critical gain"), k, "{dout}");
    assert!(dout.contains("gain margin") && dout.contains("K_0"), "{dout}");
}

fn refused(args: &[&str], needle: &str) {
    let o = forcectl(args);
    let (out, err) = text(&o);
    assert!(!o.status.success(), "{out}");
    assert!(err.contains(needle), "expected '{needle}' in: {err}");
}

#[test]
fn bad_runs_are_refused_with_what_to_record() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("run.mcap").display().to_string();
    refused(&["identify", &log, "--simulate", "printed", "--duration", "1"], "too short");
    refused(&["identify", &log, "--simulate", "printed", "--amplitude", "1e-9"], "no excitation");
    refused(&["identify", &log, "--simulate", "printed", "--force", "195"], "saturated");
    refused(&["identify", &log, "--simulate", "printed", "--force", "2"], "no contact");
}

fn write_log(path: &Path, controller: bool, force: impl Fn(usize) -> f64) {
    let mut w = LogWriter::create(path).unwrap();
    for k in 0..2000 {
        let ns = k as u64 * 10_000_000;
        let f = ForceSample { measured: Axes::from_iter([force(k)]), ..Default::default() };
        w.write_force(ns, &f).unwrap();
        if controller {
            let u = if (k * 7919) % 13 < 6 { 0.1 } else { -0.1 };
            w.write_controller(ns, &ControllerSample { u: Axes::from_iter([u]), ..Default::default() }).unwrap();
        }
    }
    w.finish().unwrap();
}

#[test]
fn logs_without_channels_or_contact_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("a.mcap");
    write_log(&path, false, |_| 10.0);
    refused(&["identify", &path.display().to_string()], "no /controller messages");
    write_log(&path, true, |k| 0.01 * (k % 3) as f64);
    refused(&["identify", &path.display().to_string()], "no contact");
    refused(&["identify", &path.display().to_string(), "--axis", "3"], "axis 3 is not logged");
}
