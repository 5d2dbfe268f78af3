//! LogWriter: a round trip of every channel, chunking, and the error paths
//! that can be provoked (missing directory, full device, a sink that fails).

mod common;

use std::io::Cursor;

use common::{SharedSink, time_ns, write_interleaved};
use forcectl_log::{Channel, Event, ForceSample, LogError, LogReader, LogWriter, WriterOptions};

/// Messages per channel in the round trip: different on every channel so
/// that a mix-up of channels shows.
const COUNTS: [u64; Channel::COUNT] = [300, 150, 75, 200, 12];

fn summary(bytes: &[u8]) -> mcap::Summary {
    mcap::Summary::read(bytes).expect("summary").expect("a summary section")
}

/// Asserts that `log` holds exactly the first `counts[c]` messages of every
/// channel `c` as the generators in `common` make them.
fn assert_holds(log: &LogReader, counts: [u64; Channel::COUNT]) {
    assert_eq!(log.counts().as_array(), counts);
    let check = |c: Channel, i: usize, t: u64, p: u64, s: u32| {
        assert_eq!(t, time_ns(c, i as u64), "{} #{i} log time", c.topic());
        assert_eq!(p, t, "{} #{i} publish time", c.topic());
        assert_eq!(s, i as u32, "{} #{i} sequence", c.topic());
    };
    for (i, m) in log.force().iter().enumerate() {
        check(Channel::Force, i, m.log_time_ns, m.publish_time_ns, m.sequence);
        assert_eq!(m.msg, common::force(i as u64), "/force #{i}");
    }
    for (i, m) in log.pose().iter().enumerate() {
        check(Channel::Pose, i, m.log_time_ns, m.publish_time_ns, m.sequence);
        assert_eq!(m.msg, common::pose(i as u64), "/pose #{i}");
    }
    for (i, m) in log.joints().iter().enumerate() {
        check(Channel::Joints, i, m.log_time_ns, m.publish_time_ns, m.sequence);
        assert_eq!(m.msg, common::joints(i as u64), "/joints #{i}");
    }
    for (i, m) in log.controller().iter().enumerate() {
        check(Channel::Controller, i, m.log_time_ns, m.publish_time_ns, m.sequence);
        assert_eq!(m.msg, common::controller(i as u64), "/controller #{i}");
    }
    for (i, m) in log.events().iter().enumerate() {
        check(Channel::Events, i, m.log_time_ns, m.publish_time_ns, m.sequence);
        assert_eq!(m.msg, common::event(i as u64), "/events #{i}");
    }
}

#[test]
fn round_trip_of_every_channel() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run.mcap");
    let mut log = LogWriter::create_with(&path, WriterOptions { chunk_bytes: 4096, ..Default::default() }).unwrap();
    assert_eq!(log.path(), path);
    write_interleaved(&mut log, COUNTS);
    assert_eq!(log.written().as_array(), COUNTS);
    let counts = log.finish().unwrap();
    assert_eq!(counts.as_array(), COUNTS);
    assert_eq!(counts.total(), 737);
    assert_eq!(counts.get(Channel::Joints), 75);

    let read = LogReader::open(&path).unwrap();
    assert!(!read.is_truncated());
    assert_eq!(read.foreign_messages(), 0);
    assert_holds(&read, COUNTS);

    // The MCAP library's summary agrees, per channel and per topic.
    let bytes = std::fs::read(&path).unwrap();
    let summary = summary(&bytes);
    let stats = summary.stats.as_ref().unwrap();
    assert_eq!(stats.message_count, 737);
    assert_eq!(stats.channel_count, 5);
    assert_eq!(stats.schema_count, 5);
    for (id, channel) in &summary.channels {
        let ours = Channel::from_topic(&channel.topic).unwrap();
        assert_eq!(stats.channel_message_counts[id], COUNTS[ours.index()], "{}", channel.topic);
        assert_eq!(channel.message_encoding, "json");
        let schema = channel.schema.as_ref().unwrap();
        assert_eq!(schema.encoding, "jsonschema");
        assert_eq!(schema.name, ours.schema_name());
        assert_eq!(serde_json::from_slice::<serde_json::Value>(&schema.data).unwrap(), ours.schema());
    }
    // Uncompressed chunks of about 4 KiB: a few dozen of them.
    assert!(summary.chunk_indexes.len() > 10, "{} chunks", summary.chunk_indexes.len());
    assert!(summary.chunk_indexes.iter().all(|c| c.compression.is_empty()));
    assert_eq!(stats.message_start_time, 17);
    assert_eq!(stats.message_end_time, time_ns(Channel::Force, 299));

    // For tests/read_with_mcap.py (the official Python reader):
    // FORCECTL_LOG_OUT_DIR=DIR keeps a copy as DIR/round_trip.mcap, whose
    // counts are /force 300, /pose 150, /joints 75, /controller 200, /events 12.
    if let Some(out) = std::env::var_os("FORCECTL_LOG_OUT_DIR") {
        std::fs::copy(&path, std::path::Path::new(&out).join("round_trip.mcap")).unwrap();
    }
}

#[test]
fn a_chunk_closes_once_it_holds_chunk_bytes() {
    // One message per chunk: everything is on disk after every write.
    let sink = SharedSink::default();
    let mut log =
        LogWriter::from_writer(sink.clone(), "memory", WriterOptions { chunk_bytes: 1, ..Default::default() }).unwrap();
    for i in 0..20 {
        log.write_force(i, &common::force(i)).unwrap();
        assert_eq!(log.flushed(), log.written());
        assert_eq!(log.flushed().get(Channel::Force), i + 1);
    }
    log.finish().unwrap();
    // The schemas and channels have a chunk of their own, then 20 chunks of one message.
    assert_eq!(summary(&sink.contents()).chunk_indexes.len(), 21);

    // Never closed by size: only by flush and by a fault event.
    let sink = SharedSink::default();
    let mut log =
        LogWriter::from_writer(sink.clone(), "memory", WriterOptions { chunk_bytes: u64::MAX, ..Default::default() })
            .unwrap();
    let header_len = sink.contents().len();
    for i in 0..5 {
        log.write_force(i, &common::force(i)).unwrap();
    }
    assert_eq!(log.flushed().total(), 0);
    assert_eq!(sink.contents().len(), header_len, "an open chunk stays in memory");
    log.flush().unwrap();
    assert_eq!(log.flushed().get(Channel::Force), 5);
    log.write_event(6, &Event::phase("contact")).unwrap();
    assert_eq!(log.flushed().total(), 5);
    log.write_event(7, &Event::fault("force stop")).unwrap();
    assert_eq!(log.flushed().total(), 7);
    assert_eq!(log.flushed().get(Channel::Events), 2);
    log.finish().unwrap();
    // Schemas, the five force samples, the two events.
    assert_eq!(summary(&sink.contents()).chunk_indexes.len(), 3);
}

#[test]
fn chunk_size_is_counted_in_message_bytes() {
    // A /force message with one zero axis is {"measured":[0.0],"reference":[0.0],
    // "conditioned":[0.0],"sensor_fault":false}: 18 + 18 + 20 + 21 = 77 bytes,
    // 108 with the 31-byte record header. A 300-byte chunk closes after every
    // 3rd message (324 bytes).
    let msg = ForceSample {
        measured: [0.0].into_iter().collect(),
        reference: [0.0].into_iter().collect(),
        conditioned: [0.0].into_iter().collect(),
        sensor_fault: false,
    };
    assert_eq!(serde_json::to_vec(&msg).unwrap().len(), 77);
    let mut log = LogWriter::from_writer(
        SharedSink::default(),
        "memory",
        WriterOptions { chunk_bytes: 300, ..Default::default() },
    )
    .unwrap();
    let mut flushed = Vec::new();
    for i in 0..10 {
        log.write_force(i, &msg).unwrap();
        flushed.push(log.flushed().total());
    }
    assert_eq!(flushed, [0, 0, 3, 3, 3, 6, 6, 6, 9, 9]);
    log.finish().unwrap();
}

#[test]
fn create_in_a_missing_directory_names_the_path_and_leaves_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("no-such-dir").join("run.mcap");
    let err = LogWriter::create(&path).unwrap_err();
    match &err {
        LogError::Create { path: p, source } => {
            assert_eq!(p, &path);
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("expected Create, got {other:?}"),
    }
    let text = err.to_string();
    assert!(text.starts_with("cannot create log file "), "{text}");
    assert!(text.contains("no-such-dir/run.mcap"), "{text}");
    assert!(!dir.path().join("no-such-dir").exists());
}

#[cfg(target_os = "linux")]
#[test]
fn create_on_a_full_device_fails_at_create_and_leaves_the_device() {
    use std::os::unix::fs::FileTypeExt;
    let full = std::path::Path::new("/dev/full");
    if !full.exists() {
        eprintln!("no /dev/full on this machine; skipped");
        return;
    }
    let err = LogWriter::create(full).unwrap_err();
    match &err {
        LogError::Io { path, action, source } => {
            assert_eq!(path, full);
            assert_eq!(*action, "writing the header, schemas and channels");
            assert_eq!(source.kind(), std::io::ErrorKind::StorageFull);
        }
        other => panic!("expected Io, got {other:?}"),
    }
    // Only regular files are removed after a failed create.
    assert!(std::fs::metadata(full).unwrap().file_type().is_char_device());
}

#[test]
fn finish_returns_the_error_of_the_last_flush() {
    let sink = SharedSink::default();
    let mut log = LogWriter::from_writer(sink.clone(), "memory", WriterOptions::default()).unwrap();
    write_interleaved(&mut log, [10, 10, 10, 10, 3]);
    // Everything so far sits in the open chunk; the disk fills up now.
    sink.start_failing();
    let err = log.finish().unwrap_err();
    match &err {
        LogError::Io { path, action, source } => {
            assert_eq!(path.to_str(), Some("memory"));
            assert_eq!(*action, "closing the last chunk and writing the summary");
            assert_eq!(source.kind(), std::io::ErrorKind::StorageFull);
        }
        other => panic!("expected Io, got {other:?}"),
    }
    assert_eq!(
        err.to_string(),
        "writing log file memory failed while closing the last chunk and writing the summary: \
         no space left (simulated)"
    );
    // What reached the disk reads as a truncated log without messages.
    let read = LogReader::from_reader(Cursor::new(sink.contents()), "memory").unwrap();
    assert!(read.is_truncated());
    assert_eq!(read.counts().total(), 0);
}

#[test]
fn after_a_failed_write_every_write_fails_and_the_file_ends_at_its_last_chunk() {
    let sink = SharedSink::default();
    let mut log =
        LogWriter::from_writer(sink.clone(), "memory", WriterOptions { chunk_bytes: 1, ..Default::default() }).unwrap();
    for i in 0..7 {
        log.write_force(time_ns(Channel::Force, i), &common::force(i)).unwrap();
    }
    sink.start_failing();
    // The message goes into the chunk in memory; closing the chunk fails.
    let first = log.write_force(time_ns(Channel::Force, 7), &common::force(7)).unwrap_err();
    assert!(matches!(first, LogError::Io { action: "closing a chunk", .. }), "{first:?}");
    let second = log.write_pose(0, &common::pose(0)).unwrap_err();
    assert!(
        matches!(second, LogError::Write { source: mcap::McapError::AttemptedWriteAfterFailure, .. }),
        "{second:?}"
    );
    assert!(log.finish().is_err());

    let read = LogReader::from_reader(Cursor::new(sink.contents()), "memory").unwrap();
    assert!(read.is_truncated());
    assert_holds(&read, [7, 0, 0, 0, 0]);
}

#[test]
fn dropping_without_finish_closes_the_file_on_a_best_effort_basis() {
    let sink = SharedSink::default();
    {
        let mut log = LogWriter::from_writer(sink.clone(), "memory", WriterOptions::default()).unwrap();
        write_interleaved(&mut log, [5, 4, 3, 2, 1]);
    }
    let read = LogReader::from_reader(Cursor::new(sink.contents()), "memory").unwrap();
    assert!(!read.is_truncated());
    assert_holds(&read, [5, 4, 3, 2, 1]);

    // On a failing sink the drop is silent: no panic, and the file ends at
    // its last complete chunk.
    let sink = SharedSink::default();
    {
        let mut log =
            LogWriter::from_writer(sink.clone(), "memory", WriterOptions { chunk_bytes: 1, ..Default::default() })
                .unwrap();
        write_interleaved(&mut log, [3, 0, 0, 0, 0]);
        sink.start_failing();
    }
    let read = LogReader::from_reader(Cursor::new(sink.contents()), "memory").unwrap();
    assert!(read.is_truncated());
    assert_holds(&read, [3, 0, 0, 0, 0]);
}

#[test]
fn metadata_records_are_written() {
    let sink = SharedSink::default();
    let mut log = LogWriter::from_writer(sink.clone(), "memory", WriterOptions::default()).unwrap();
    log.write_force(1, &common::force(1)).unwrap();
    let entries = [("scenario".to_owned(), "nemec1994-fig5".to_owned()), ("k_f".to_owned(), "0.066".to_owned())];
    log.write_metadata("forcectl.run", &entries.into_iter().collect()).unwrap();
    // Writing metadata closes the chunk.
    assert_eq!(log.flushed().total(), 1);
    log.finish().unwrap();
    let bytes = sink.contents();
    let summary = summary(&bytes);
    assert_eq!(summary.metadata_indexes.len(), 1);
    let metadata = mcap::read::metadata(&bytes, &summary.metadata_indexes[0]).unwrap();
    assert_eq!(metadata.name, "forcectl.run");
    assert_eq!(metadata.metadata["scenario"], "nemec1994-fig5");
    assert_eq!(metadata.metadata["k_f"], "0.066");
}
