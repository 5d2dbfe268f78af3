//! Bad input to the `forcectl` binary leaves nothing behind (RELIABILITY.md
//! rows C1–C3): every bad option and every wrong destination is refused with
//! a message naming it, before anything is computed, and the folder the
//! binary runs in is exactly as it was (no half-written CSV, plot or output
//! folder). The file loaders' and writers' half is
//! `tests/reliability_bad_input.rs` at the workspace root.

use std::path::Path;
use std::process::{Command, Output};

#[path = "../../../tests/common/folder.rs"]
mod folder;

use folder::{snapshot, workspace};

/// Runs `forcectl args` in `cwd`.
fn forcectl(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_forcectl")).args(args).current_dir(cwd).output().expect("the binary runs")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `args` fails with exit code `code` and a message containing every one of
/// `needles`, and leaves `dir` as it was.
fn refused(dir: &Path, args: &[&str], code: i32, needles: &[&str]) {
    let before = snapshot(dir);
    let o = forcectl(dir, args);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(code), "{args:?}:\n{e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: `{n}` missing from:\n{e}");
    }
    assert!(o.stdout.is_empty() || code == 1, "{args:?} printed {}", String::from_utf8_lossy(&o.stdout));
    assert_eq!(snapshot(dir), before, "{args:?} left something behind");
}

#[test]
fn c1_every_bad_design_option_is_refused_before_anything_is_written() {
    let dir = workspace();
    let d = dir.path();
    let files = ["--csv", "locus.csv", "--plot", "locus.svg"];
    let with = |opts: &[&'static str]| [opts, &files[..]].concat();
    for (opts, needles) in [
        (&["design", "--kse", "-350"][..], &["--kse", "must be > 0, got -350"][..]),
        (&["design", "--kse", "abc"], &["--kse", "'abc' is not a number"]),
        (&["design", "--kse", "inf"], &["--kse", "inf is not a finite number"]),
        (&["design", "--kse", "NaN"], &["--kse", "NaN is not a finite number"]),
        (&["design", "--xi", "1.5"], &["--xi", "must be in [0, 1], got 1.5"]),
        (&["design", "--zeta", "1"], &["--zeta", "must be in (0, 1), got 1"]),
        (&["design", "--zeta", "0"], &["--zeta", "must be in (0, 1), got 0"]),
        (&["design", "--delay-ms", "-10"], &["--delay-ms", "must be >= 0, got -10"]),
        (&["design", "--plant", "scara"], &["--plant", "scara", "printed, joint"]),
        (&["design", "--feedforward", "max"], &["--feedforward", "max"]),
        (&["design", "--kse"], &["--kse", "a value is required"]),
        (&["design", "--bogus"], &["--bogus"]),
        (&["desing"], &["desing", "design"]),
        (&[], &["Usage"]),
    ] {
        refused(d, &with(opts), 2, needles);
    }
    // Combinations clap cannot check: exit 1, with what to do.
    refused(d, &with(&["design", "--delay-ms", "15"]), 1, &["multiple of the 10 ms sampling time"]);
    refused(d, &with(&["design", "--feedforward", "table"]), 1, &["add --plant joint"]);
}

#[test]
fn c2_design_into_a_wrong_destination_writes_neither_file() {
    let dir = workspace();
    let d = dir.path();
    for (csv, plot, needle) in [
        ("no/such/locus.csv", "locus.svg", "the folder 'no/such' that should hold 'locus.csv' does not exist"),
        ("locus.csv", "no/such/locus.svg", "the folder 'no/such' that should hold 'locus.svg' does not exist"),
        ("folder", "locus.svg", "'folder' is a folder: give a file name"),
        ("locus.csv", "folder", "'folder' is a folder: give a file name"),
        ("file.txt/locus.csv", "locus.svg", "the folder 'file.txt' that should hold 'locus.csv' does not exist"),
        ("fifo", "locus.svg", "'fifo' exists and is not a regular file"),
        ("locus.csv", ".", "'.' does not name a file or folder"),
        ("locus.csv", "locus.csv", "'locus.csv' is named twice as an output"),
    ] {
        refused(d, &["design", "--csv", csv, "--plot", plot], 1, &[needle]);
    }
    refused(d, &["design", "--csv", "", "--plot", "locus.svg"], 2, &["a value is required for '--csv <FILE>'"]);
    // The refused run printed nothing of the design either: the report is
    // printed only after the destinations are known to be good.
    let o = forcectl(d, &["design", "--csv", "locus.csv", "--plot", "no/such/locus.svg"]);
    assert!(o.stdout.is_empty(), "{}", String::from_utf8_lossy(&o.stdout));
    // And a good run writes both.
    let o = forcectl(d, &["design", "--csv", "locus.csv", "--plot", "locus.svg"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(d.join("locus.csv").is_file() && d.join("locus.svg").is_file());
}

#[test]
fn c3_reproduce_into_a_wrong_place_or_with_bad_arguments_leaves_nothing() {
    let dir = workspace();
    let d = dir.path();
    // Bad arguments: clap refuses them before the default `out/` is made.
    refused(d, &["reproduce", "--bogus"], 2, &["--bogus"]);
    refused(d, &["reproduce", "--out"], 2, &["--out", "a value is required"]);
    refused(d, &["reproduce", "extra"], 2, &["extra"]);
    // Wrong destinations: named, nothing created, what was there kept.
    refused(d, &["reproduce", "--out", ""], 2, &["a value is required for '--out <DIR>'"]);
    refused(d, &["reproduce", "--out", "."], 1, &["'.' does not name a file or folder"]);
    refused(d, &["reproduce", "--out", "folder/.."], 1, &["does not name a file or folder"]);
    refused(d, &["reproduce", "--out", "file.txt"], 1, &["'file.txt' exists and is not a folder"]);
    refused(d, &["reproduce", "--out", "fifo"], 1, &["'fifo' exists and is not a folder"]);
    refused(
        d,
        &["reproduce", "--out", "file.txt/out"],
        1,
        &["the folder 'file.txt' that should hold 'out' does not exist"],
    );
    refused(
        d,
        &["reproduce", "--out", "no/such/out"],
        1,
        &["the folder 'no/such' that should hold 'out' does not exist"],
    );
}
