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
//! file should be, a file where a folder should be, a FIFO, an empty name).
//!
//! The `forcectl` binary's half (rows C1–C3) is in
//! `crates/forcectl-cli/tests/bad_input.rs`, where cargo names the binary.

use std::fs;
use std::path::{Path, PathBuf};

mod common;

use common::folder::{snapshot, workspace};
use forcectl_log::{LogError, LogReader, LogWriter};
use forcectl_model::ModelError;
use forcectl_model::params::{load_arm_params, load_riko106_joint};
use forcectl_model::urdf::load_chain;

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
        let e = load_riko106_joint(&path).map(|_| ()).unwrap_err();
        assert!(e.to_string().starts_with(&format!("{}: cannot read:", path.display())), "{e}");
    }
    // A file of the other kind: a parameter file given as URDF and back.
    let e = load_chain::<6>(models().join("ur3.toml"), "base_link", "tool0").map(|_| ()).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}: invalid URDF", models().join("ur3.toml").display())), "{e}");
    let e = load_arm_params::<6>(models().join("ur3.urdf")).map(|_| ()).unwrap_err();
    assert!(e.to_string().starts_with(&format!("{}:", models().join("ur3.urdf").display())), "{e}");
    // An empty file.
    fs::write(d.join("empty.toml"), "").unwrap();
    let e = load_riko106_joint(d.join("empty.toml")).map(|_| ()).unwrap_err();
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
