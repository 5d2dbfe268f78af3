//! Bad input everywhere leaves nothing behind (RELIABILITY.md rows B…, C…):
//! every loader and writer that is given a bad path, a bad file or a bad
//! argument says what is wrong, and no file or folder appears that was not
//! there before (no half-written log, CSV, plot or output folder), and what
//! was there is untouched.
//!
//! The per-block configuration refusals, the malformed URDF and TOML files,
//! the CLI's argument messages and the MCAP writer's missing-folder and
//! full-device cases have their own tests next to their crates; these add
//! the destinations and paths that are wrong in other ways (a folder where a
//! file should be, a file where a folder should be, a FIFO, an empty name)
//! and the "nothing left behind" half for the `forcectl` binary.
//!
//! The binary is the `forcectl-cli` package's; this package cannot name it
//! through `CARGO_BIN_EXE_*`, so the first test that needs it asks cargo
//! for the workspace's test build (a no-op after `cargo test`, which has
//! built it already) and uses the path cargo reports.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

use forcectl_log::{LogError, LogReader, LogWriter};
use forcectl_model::ModelError;
use forcectl_model::params::{load_arm_params, load_seed1_joint};
use forcectl_model::urdf::load_chain;

/// What a folder entry is: a folder, a regular file (its length and a hash
/// of its bytes), or something else (a FIFO).
#[derive(Debug, PartialEq, Eq)]
enum Entry {
    Folder,
    File(usize, u64),
    Other,
}

/// Every entry under `dir`, recursively, by relative path.
fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Entry> {
    fn walk(root: &Path, dir: &Path, out: &mut BTreeMap<PathBuf, Entry>) {
        for e in fs::read_dir(dir).unwrap() {
            let e = e.unwrap();
            let path = e.path();
            let rel = path.strip_prefix(root).unwrap().to_path_buf();
            let kind = e.file_type().unwrap();
            if kind.is_dir() {
                out.insert(rel, Entry::Folder);
                walk(root, &path, out);
            } else if kind.is_file() {
                let bytes = fs::read(&path).unwrap();
                let mut h = std::hash::DefaultHasher::new();
                std::hash::Hash::hash(&bytes, &mut h);
                out.insert(rel, Entry::File(bytes.len(), std::hash::Hasher::finish(&h)));
            } else {
                out.insert(rel, Entry::Other);
            }
        }
    }
    let mut out = BTreeMap::new();
    walk(dir, dir, &mut out);
    out
}

/// A temporary folder with a regular file `file.txt`, an empty folder
/// `folder/` and a FIFO `fifo` in it (the three kinds of wrong destination).
fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("file.txt"), "keep me\n").unwrap();
    fs::create_dir(dir.path().join("folder")).unwrap();
    let fifo = dir.path().join("fifo");
    let status = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
    assert!(status.success());
    dir
}

fn models() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("models")
}

// ------------------------------------------------------------------- files

#[test]
fn b1_model_loaders_refuse_bad_paths_naming_them_and_create_nothing() {
    let dir = workspace();
    let before = snapshot(dir.path());
    let d = dir.path();
    for path in [d.join("missing.urdf"), d.join("folder"), d.join("file.txt").join("below.urdf"), d.join("nowhere/x")] {
        let e = load_chain::<6>(&path, "base_link", "tool0").map(|_| ()).unwrap_err();
        assert!(matches!(e, ModelError::Io { .. }), "{path:?}: {e:?}");
        let msg = e.to_string();
        assert!(msg.starts_with(&format!("{}: cannot read:", path.display())), "{msg}");
        let e = load_arm_params::<6>(&path).map(|_| ()).unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}: cannot read:", path.display())), "{e}");
        let e = load_seed1_joint(&path).map(|_| ()).unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}: cannot read:", path.display())), "{e}");
    }
    // A file of the other kind: a parameter file given as URDF and back.
    let e = load_chain::<6>(models().join("ur3.toml"), "base_link", "tool0").map(|_| ()).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}: invalid URDF", models().join("ur3.toml").display())), "{e}");
    let e = load_arm_params::<6>(models().join("ur3.urdf")).map(|_| ()).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}:", models().join("ur3.urdf").display())), "{e}");
    // An empty file.
    fs::write(d.join("empty.toml"), "").unwrap();
    let e = load_seed1_joint(d.join("empty.toml")).map(|_| ()).unwrap_err();
    assert!(e.to_string().contains("missing field"), "{e}");
    fs::remove_file(d.join("empty.toml")).unwrap();
    assert_eq!(snapshot(d), before, "a loader changed the folder");
}

#[test]
fn b2_a_log_that_cannot_be_created_leaves_nothing_and_names_the_path() {
    let dir = workspace();
    let d = dir.path();
    let before = snapshot(d);
    // A folder where the file should be, a file where a folder should be,
    // and a missing folder: refused at create, naming the path.
    for (path, kind) in [
        (d.join("folder"), std::io::ErrorKind::IsADirectory),
        (d.join("file.txt").join("run.mcap"), std::io::ErrorKind::NotADirectory),
        (d.join("no").join("run.mcap"), std::io::ErrorKind::NotFound),
    ] {
        let e = LogWriter::create(&path).map(|_| ()).unwrap_err();
        match &e {
            LogError::Create { path: p, source } => {
                assert_eq!(p, &path);
                assert_eq!(source.kind(), kind, "{path:?}");
            }
            other => panic!("{path:?}: expected Create, got {other:?}"),
        }
        assert!(e.to_string().starts_with(&format!("cannot create log file {}: ", path.display())), "{e}");
    }
    assert_eq!(snapshot(d), before);
    // The reader on the same paths: refused, nothing created either.
    for path in [d.join("folder"), d.join("file.txt"), d.join("missing.mcap")] {
        let e = LogReader::open(&path).map(|_| ()).unwrap_err();
        assert!(e.to_string().contains(&path.display().to_string()), "{e}");
    }
    assert_eq!(snapshot(d), before);
}

// --------------------------------------------------------------------- CLI

/// The `forcectl` binary, as cargo builds it for the workspace's tests.
///
/// `cargo test --no-run` with this run's package selection (the default
/// members) is the build `cargo test` has just done, so after it this is a
/// no-op; `cargo build -p forcectl-cli` would unify other features and
/// rebuild.
fn forcectl_bin() -> &'static Path {
    static BIN: OnceLock<PathBuf> = OnceLock::new();
    BIN.get_or_init(|| {
        let mut cmd = Command::new(env!("CARGO"));
        cmd.args(["test", "--no-run", "--message-format=json"]);
        cmd.current_dir(env!("CARGO_MANIFEST_DIR"));
        if std::env::current_exe().unwrap().components().any(|c| c.as_os_str() == "release") {
            cmd.arg("--release");
        }
        let out = cmd.output().expect("cargo runs");
        assert!(out.status.success(), "cargo failed:\n{}", String::from_utf8_lossy(&out.stderr));
        let stdout = String::from_utf8_lossy(&out.stdout);
        let key = "\"executable\":\"";
        stdout
            .lines()
            .filter(|l| l.contains("\"reason\":\"compiler-artifact\""))
            .filter_map(|l| {
                let start = l.find(key)? + key.len();
                let end = start + l[start..].find('"')?;
                Some(PathBuf::from(&l[start..end]))
            })
            // The binary itself, not its unit-test harness (`forcectl-<hash>`).
            .find(|p| p.file_name().is_some_and(|n| n == "forcectl"))
            .expect("cargo reports the forcectl binary")
    })
}

/// Runs `forcectl args` in `cwd`.
fn forcectl(cwd: &Path, args: &[&str]) -> Output {
    Command::new(forcectl_bin()).args(args).current_dir(cwd).output().expect("the binary runs")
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
