//! A writer killed mid-run leaves a file that reads up to its last complete
//! chunk, values intact: once with a real `abort()` in a child process, once
//! in-process by forgetting the writer (no destructor, no final flush).

mod common;

use std::process::Command;

use common::{assert_prefix, write_interleaved};
use forcectl_log::{Channel, LogFormat, LogReader, LogWriter, WriterOptions};

const CRASH_FILE: &str = "FORCECTL_LOG_CRASH_FILE";
/// `json` or `ros2`: the format the child writes.
const CRASH_FORMAT: &str = "FORCECTL_LOG_CRASH_FORMAT";
/// Messages the child writes per channel before it aborts.
const CHILD_COUNTS: [u64; Channel::COUNT] = [250, 250, 250, 250, 25];

/// Run by [`a_writer_killed_by_abort_leaves_a_readable_file`] in a child
/// process: writes, reports what is flushed, and aborts without unwinding.
#[test]
#[ignore = "runs only as the child process of a_writer_killed_by_abort_leaves_a_readable_file"]
fn child_writes_then_aborts() {
    let Some(path) = std::env::var_os(CRASH_FILE) else {
        eprintln!("{CRASH_FILE} is not set: nothing to do");
        return;
    };
    let format = std::env::var(CRASH_FORMAT).ok().and_then(|f| LogFormat::from_name(&f)).unwrap_or_default();
    let mut log = LogWriter::create_with(&path, WriterOptions { chunk_bytes: 8 * 1024, format }).unwrap();
    write_interleaved(&mut log, CHILD_COUNTS);
    let [f, p, j, c, e] = log.flushed().as_array();
    println!("flushed {f} {p} {j} {c} {e}");
    let [f, p, j, c, e] = log.written().as_array();
    println!("written {f} {p} {j} {c} {e}");
    std::process::abort();
}

fn parse_counts(stdout: &str, label: &str) -> [u64; Channel::COUNT] {
    let line = stdout
        .lines()
        .find_map(|l| l.split_once(label).map(|(_, rest)| rest))
        .unwrap_or_else(|| panic!("no {label}in {stdout}"));
    let v: Vec<u64> = line.split_whitespace().map(|n| n.parse().unwrap()).collect();
    v.try_into().unwrap()
}

/// Runs the child in `format`; returns the file, what was flushed and the reader.
fn kill_a_writer(format: LogFormat, dir: &std::path::Path) -> (std::path::PathBuf, [u64; Channel::COUNT]) {
    let path = dir.join(format!("crashed-{format}.mcap"));
    let out = Command::new(std::env::current_exe().unwrap())
        .args(["--exact", "child_writes_then_aborts", "--ignored", "--nocapture", "--test-threads=1"])
        .env(CRASH_FILE, &path)
        .env(CRASH_FORMAT, format.name())
        .output()
        .unwrap();
    assert!(!out.status.success(), "the child must die, not pass");
    let stdout = String::from_utf8_lossy(&out.stdout);
    let flushed = parse_counts(&stdout, "flushed ");
    let written = parse_counts(&stdout, "written ");
    assert_eq!(written, CHILD_COUNTS);
    // 8 KiB chunks of ~200-400-byte messages: many closed chunks, and an
    // open one that died with the process.
    let flushed_total: u64 = flushed.iter().sum();
    assert!(flushed_total > 500 && flushed_total < 1025, "{format}: flushed {flushed:?}");
    (path, flushed)
}

#[test]
fn a_writer_killed_by_abort_leaves_a_readable_file() {
    let dir = tempfile::tempdir().unwrap();
    for format in [LogFormat::Json, LogFormat::Ros2] {
        let (path, flushed) = kill_a_writer(format, dir.path());
        let log = LogReader::open(&path).unwrap();
        assert!(log.is_truncated());
        // Exactly what was in closed chunks: every one reached the file, and
        // the open chunk never touched it.
        assert_prefix(&log, flushed);
        // For python/tests/test_log_ros2.py: FORCECTL_LOG_OUT_DIR=DIR keeps
        // the file as DIR/crashed-FORMAT.mcap with the flushed counts beside it.
        if let Some(out) = std::env::var_os("FORCECTL_LOG_OUT_DIR") {
            let out = std::path::Path::new(&out);
            std::fs::copy(&path, out.join(format!("crashed-{format}.mcap"))).unwrap();
            let counts: Vec<String> = flushed.iter().map(u64::to_string).collect();
            std::fs::write(out.join(format!("crashed-{format}.counts")), counts.join(" ")).unwrap();
        }
    }
}

#[test]
fn a_forgotten_writer_leaves_what_was_flushed() {
    let dir = tempfile::tempdir().unwrap();
    for (chunk_bytes, format) in
        [1, 3000, u64::MAX].into_iter().flat_map(|c| [(c, LogFormat::Json), (c, LogFormat::Ros2)])
    {
        let path = dir.path().join(format!("forgotten-{chunk_bytes}-{format}.mcap"));
        let mut log = LogWriter::create_with(&path, WriterOptions { chunk_bytes, format }).unwrap();
        write_interleaved(&mut log, [30, 20, 10, 5, 3]);
        let flushed = log.flushed().as_array();
        // No destructor: the open chunk and the summary are never written.
        std::mem::forget(log);
        let read = LogReader::open(&path).unwrap();
        assert!(read.is_truncated());
        assert_prefix(&read, flushed);
        let total: u64 = flushed.iter().sum();
        match chunk_bytes {
            // Every message in a chunk of its own: all of them survive.
            1 => assert_eq!(flushed, [30, 20, 10, 5, 3]),
            // One chunk never closed: only the schemas survive.
            u64::MAX => assert_eq!(total, 0),
            // 68 messages of ~100-450 bytes in 3 kB chunks: some closed, one open.
            _ => assert!(total > 30 && total < 68, "{format}: {flushed:?}"),
        }
    }
}
