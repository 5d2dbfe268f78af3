//! Folder snapshots for the "bad input leaves nothing behind" tests: what a
//! folder holds, recursively, so that a test can compare it before and
//! after a refused call; and a folder with the three kinds of wrong
//! destination in it.
//!
//! Used by `tests/reliability_bad_input.rs` and, through `#[path]`, by the
//! CLI's `crates/forcectl-cli/tests/bad_input.rs` (which needs the binary
//! through `CARGO_BIN_EXE_forcectl`, so it lives in the CLI's package).
#![allow(dead_code, unreachable_pub)]

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};
use std::process::Command;

/// What a folder entry is: a folder, a regular file (its length and a hash
/// of its bytes), or something else (a FIFO).
#[derive(Debug, PartialEq, Eq)]
pub enum Entry {
    Folder,
    File(usize, u64),
    Other,
}

/// Every entry under `dir`, recursively, by relative path.
pub fn snapshot(dir: &Path) -> BTreeMap<PathBuf, Entry> {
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
pub fn workspace() -> tempfile::TempDir {
    let dir = tempfile::tempdir().unwrap();
    fs::write(dir.path().join("file.txt"), "keep me\n").unwrap();
    fs::create_dir(dir.path().join("folder")).unwrap();
    let fifo = dir.path().join("fifo");
    let status = Command::new("mkfifo").arg(&fifo).status().expect("mkfifo runs");
    assert!(status.success());
    dir
}
