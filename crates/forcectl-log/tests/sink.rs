//! LogSink: everything arrives through a large queue; a full queue drops and
//! counts instead of blocking; the logging thread's errors come back from
//! finish; try_flush puts queued messages in the file while the run goes on.

mod common;

use std::io::{self, Cursor, Write};
use std::sync::mpsc;

use common::{GatedSink, SharedSink, message, time_ns};
use forcectl_log::sink::SINK_METADATA;
use forcectl_log::{Channel, Dropped, LogError, LogReader, LogSink, LogWriter, WriterOptions};

fn sink_metadata(bytes: &[u8]) -> std::collections::BTreeMap<String, String> {
    let summary = mcap::Summary::read(bytes).unwrap().unwrap();
    let index = summary.metadata_indexes.iter().find(|m| m.name == SINK_METADATA).expect("sink metadata");
    mcap::read::metadata(bytes, index).unwrap().metadata
}

#[test]
fn with_room_in_the_queue_everything_arrives() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let writer = LogWriter::create_with(&path, WriterOptions { chunk_bytes: 2048, ..Default::default() }).unwrap();
    let sink = LogSink::spawn(writer, 2000).unwrap();
    assert_eq!(sink.path(), path);
    let counts = [400, 300, 200, 100, 50];
    for i in 0..400 {
        for c in Channel::ALL {
            if i < counts[c.index()] {
                assert_eq!(sink.try_log(time_ns(c, i), message(c, i)), Ok(()));
            }
        }
    }
    let report = sink.finish().unwrap();
    assert_eq!(report.written.as_array(), counts);
    assert_eq!(report.dropped.total(), 0);

    let read = LogReader::open(&path).unwrap();
    assert!(!read.is_truncated());
    assert_eq!(read.counts().as_array(), counts);
    for (m, i) in read.joints().iter().zip(0..) {
        assert_eq!((m.log_time_ns, m.sequence), (time_ns(Channel::Joints, i), i as u32));
        assert_eq!(m.msg, common::joints(i));
    }
    for (m, i) in read.events().iter().zip(0..) {
        assert_eq!(m.msg, common::event(i));
    }
    let meta = sink_metadata(&std::fs::read(&path).unwrap());
    assert_eq!(meta["dropped /force"], "0");
    assert_eq!(meta["dropped /events"], "0");
    assert_eq!(meta["queue capacity"], "2000");
}

#[test]
fn a_full_queue_drops_and_counts_instead_of_blocking() {
    const CAPACITY: usize = 4;
    const PER_CHANNEL: u64 = 40;
    let disk = GatedSink::default();
    // Every message closes a chunk, so the logging thread writes to the disk
    // for every message, and the disk stalls from now on.
    let writer =
        LogWriter::from_writer(disk.clone(), "stalled", WriterOptions { chunk_bytes: 1, ..Default::default() })
            .unwrap();
    disk.close();
    let sink = LogSink::spawn(writer, CAPACITY).unwrap();

    // With the disk stalled, the logging thread holds at most one message
    // and the queue four: the rest must come back at once as dropped. (If
    // try_log blocked, this loop would never end.)
    let mut accepted = [0_u64; Channel::COUNT];
    let mut dropped = [0_u64; Channel::COUNT];
    let mut accepted_ids: Vec<(Channel, u64)> = Vec::new();
    for i in 0..PER_CHANNEL {
        for c in Channel::ALL {
            match sink.try_log(time_ns(c, i), message(c, i)) {
                Ok(()) => {
                    accepted[c.index()] += 1;
                    accepted_ids.push((c, i));
                }
                Err(Dropped::QueueFull) => dropped[c.index()] += 1,
                Err(Dropped::WriterStopped) => panic!("the writer did not fail"),
            }
        }
    }
    let total = PER_CHANNEL * Channel::COUNT as u64;
    let accepted_total: u64 = accepted.iter().sum();
    assert!(accepted_total <= CAPACITY as u64 + 1, "accepted {accepted_total}");
    assert!(dropped.iter().sum::<u64>() >= total - CAPACITY as u64 - 1);
    assert_eq!(sink.dropped().as_array(), dropped);

    disk.open();
    let report = sink.finish().unwrap();
    assert_eq!(report.dropped.as_array(), dropped);
    assert_eq!(report.written.as_array(), accepted);
    for c in Channel::ALL {
        assert_eq!(report.written.get(c) + report.dropped.get(c), PER_CHANNEL, "{}", c.topic());
    }

    // The file holds exactly the accepted messages, in order, and records the drops.
    let bytes = disk.inner.contents();
    let read = LogReader::from_reader(Cursor::new(&bytes), "stalled").unwrap();
    assert!(!read.is_truncated());
    assert_eq!(read.counts().as_array(), accepted);
    let mut times: Vec<u64> = Vec::new();
    times.extend(read.force().iter().map(|m| m.log_time_ns));
    times.extend(read.pose().iter().map(|m| m.log_time_ns));
    times.extend(read.joints().iter().map(|m| m.log_time_ns));
    times.extend(read.controller().iter().map(|m| m.log_time_ns));
    times.extend(read.events().iter().map(|m| m.log_time_ns));
    times.sort_unstable();
    let expected: Vec<u64> = accepted_ids.iter().map(|&(c, i)| time_ns(c, i)).collect();
    assert_eq!(times, expected);
    let meta = sink_metadata(&bytes);
    for c in Channel::ALL {
        assert_eq!(meta[&format!("dropped {}", c.topic())], dropped[c.index()].to_string());
    }
}

#[test]
fn the_logging_threads_error_comes_back_from_finish() {
    let disk = SharedSink::default();
    let writer =
        LogWriter::from_writer(disk.clone(), "full-disk", WriterOptions { chunk_bytes: 1, ..Default::default() })
            .unwrap();
    let sink = LogSink::spawn(writer, 64).unwrap();
    disk.start_failing();
    for i in 0..10 {
        // Queued or, once the thread has stopped, dropped: never blocked.
        let _ = sink.try_log(i, common::force(i));
    }
    let err = sink.finish().unwrap_err();
    match &err {
        LogError::Io { path, action, source } => {
            assert_eq!(path.to_str(), Some("full-disk"));
            assert_eq!(*action, "closing a chunk");
            assert_eq!(source.kind(), io::ErrorKind::StorageFull);
        }
        other => panic!("expected Io, got {other:?}"),
    }
}

#[test]
fn after_the_writer_stopped_messages_count_as_dropped() {
    let disk = SharedSink::default();
    let writer =
        LogWriter::from_writer(disk.clone(), "full-disk", WriterOptions { chunk_bytes: 1, ..Default::default() })
            .unwrap();
    let sink = LogSink::spawn(writer, 64).unwrap();
    disk.start_failing();
    // The first message fails the thread; from then on the queue has no
    // receiver. Keep logging until that shows.
    let mut stopped = 0;
    let mut i = 0;
    while stopped == 0 {
        if sink.try_log(i, common::pose(i)) == Err(Dropped::WriterStopped) {
            stopped += 1;
        }
        i += 1;
        std::thread::yield_now();
    }
    assert!(sink.dropped().get(Channel::Pose) >= 1);
    assert!(sink.finish().is_err());
}

#[test]
fn a_queue_of_zero_is_refused() {
    let writer = LogWriter::from_writer(SharedSink::default(), "memory", WriterOptions::default()).unwrap();
    let err = LogSink::spawn(writer, 0).unwrap_err();
    assert!(matches!(err, LogError::Config { field: "queue capacity", value: 0, .. }), "{err:?}");
    assert_eq!(err.to_string(), "log option queue capacity = 0 is invalid: must be at least 1");
}

/// Bytes in memory, and a message to the test at every flush.
struct Announcing {
    bytes: SharedSink,
    flushes: mpsc::Sender<usize>,
}

impl Write for Announcing {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.bytes.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        let _ = self.flushes.send(self.bytes.contents().len());
        Ok(())
    }
}

#[test]
fn try_flush_puts_the_queued_messages_in_the_file_while_the_run_goes_on() {
    let bytes = SharedSink::default();
    let (tx, flushes) = mpsc::channel();
    let out = Announcing { bytes: bytes.clone(), flushes: tx };
    let writer =
        LogWriter::from_writer(out, "memory", WriterOptions { chunk_bytes: u64::MAX, ..Default::default() }).unwrap();
    // The header was flushed at creation.
    let header_len = flushes.recv().unwrap();
    let sink = LogSink::spawn(writer, 64).unwrap();
    for i in 0..5 {
        sink.try_log(time_ns(Channel::Force, i), common::force(i)).unwrap();
    }
    sink.try_flush().unwrap();
    let flushed_len = flushes.recv().unwrap();
    assert!(flushed_len > header_len);
    // The run is still going: the file has no summary yet, but the five
    // messages are in it.
    let now = LogReader::from_reader(Cursor::new(bytes.contents()), "memory").unwrap();
    assert!(now.is_truncated());
    assert_eq!(now.counts().as_array(), [5, 0, 0, 0, 0]);
    assert_eq!(now.force()[4].msg, common::force(4));
    sink.try_log(9, common::pose(0)).unwrap();
    let report = sink.finish().unwrap();
    assert_eq!(report.written.as_array(), [5, 1, 0, 0, 0]);
}

/// Bytes in memory; the first write after `arm` panics (once).
#[derive(Clone, Default)]
struct PanicsOnce {
    bytes: SharedSink,
    armed: std::sync::Arc<std::sync::atomic::AtomicBool>,
}

impl Write for PanicsOnce {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.armed.swap(false, std::sync::atomic::Ordering::SeqCst) {
            panic!("simulated bug in the byte sink");
        }
        self.bytes.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        Ok(())
    }
}

#[test]
fn a_panic_on_the_logging_thread_comes_back_from_finish() {
    let out = PanicsOnce::default();
    let writer =
        LogWriter::from_writer(out.clone(), "buggy", WriterOptions { chunk_bytes: 1, ..Default::default() }).unwrap();
    let sink = LogSink::spawn(writer, 16).unwrap();
    for i in 0..3 {
        sink.try_log(time_ns(Channel::Force, i), common::force(i)).unwrap();
    }
    sink.try_flush().unwrap();
    out.armed.store(true, std::sync::atomic::Ordering::SeqCst);
    let _ = sink.try_log(99, common::pose(0));
    let err = sink.finish().unwrap_err();
    assert!(matches!(&err, LogError::ThreadPanicked { path } if path.to_str() == Some("buggy")), "{err:?}");
    assert_eq!(err.to_string(), "the logging thread for buggy panicked");
}
