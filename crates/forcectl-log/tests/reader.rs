//! LogReader: files cut anywhere read as a truncated prefix; files that are
//! not ours are errors naming the file; foreign channels are skipped.

mod common;

use std::borrow::Cow;
use std::collections::BTreeMap;
use std::io::Cursor;
use std::sync::Arc;

use common::{SharedSink, write_interleaved};
use forcectl_log::{Channel, LogError, LogMessage, LogReader, LogWriter, Messages, WriterOptions};

/// A finished log in memory, one message per chunk.
fn one_message_per_chunk(counts: [u64; Channel::COUNT]) -> Vec<u8> {
    let sink = SharedSink::default();
    let mut log =
        LogWriter::from_writer(sink.clone(), "memory", WriterOptions { chunk_bytes: 1, ..Default::default() }).unwrap();
    write_interleaved(&mut log, counts);
    log.finish().unwrap();
    sink.contents()
}

fn read(bytes: &[u8]) -> LogReader {
    LogReader::from_reader(Cursor::new(bytes), "memory").unwrap()
}

/// The messages of a log in file order, as (topic index, sequence).
fn order(log: &LogReader) -> Vec<(usize, u32, u64)> {
    let mut all: Vec<(usize, u32, u64)> = Vec::new();
    all.extend(log.force().iter().map(|m| (0, m.sequence, m.log_time_ns)));
    all.extend(log.pose().iter().map(|m| (1, m.sequence, m.log_time_ns)));
    all.extend(log.joints().iter().map(|m| (2, m.sequence, m.log_time_ns)));
    all.extend(log.controller().iter().map(|m| (3, m.sequence, m.log_time_ns)));
    all.extend(log.events().iter().map(|m| (4, m.sequence, m.log_time_ns)));
    all.sort_by_key(|&(_, _, t)| t);
    all
}

#[test]
fn a_file_cut_at_a_chunk_end_holds_exactly_the_chunks_before() {
    let counts = [8, 8, 8, 8, 8];
    let bytes = one_message_per_chunk(counts);
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    // The first chunk holds the schemas and channels, then one message each.
    assert_eq!(summary.chunk_indexes.len(), 41);
    let full = read(&bytes);
    assert!(!full.is_truncated());
    let all = order(&full);
    assert_eq!(all.len(), 40);
    for (k, chunk) in summary.chunk_indexes.iter().enumerate() {
        // The chunk and the message indexes that follow it.
        let end = (chunk.chunk_start_offset + chunk.chunk_length + chunk.message_index_length) as usize;
        let cut = read(&bytes[..end]);
        assert!(cut.is_truncated(), "cut after chunk {k}");
        assert_eq!(cut.counts().total(), k as u64, "cut after chunk {k}");
        assert_eq!(order(&cut), all[..k], "cut after chunk {k}");
        // One byte short of the chunk's end: that chunk's message is lost.
        let short = (chunk.chunk_start_offset + chunk.chunk_length - 1) as usize;
        if k > 0 {
            assert_eq!(read(&bytes[..short]).counts().total(), k as u64 - 1, "cut inside chunk {k}");
        }
    }
}

#[test]
fn a_file_cut_anywhere_reads_as_a_truncated_prefix() {
    let counts = [6, 5, 4, 3, 2];
    let sink = SharedSink::default();
    let mut log =
        LogWriter::from_writer(sink.clone(), "memory", WriterOptions { chunk_bytes: 700, ..Default::default() })
            .unwrap();
    write_interleaved(&mut log, counts);
    log.finish().unwrap();
    let bytes = sink.contents();
    let full = read(&bytes);
    assert_eq!(full.counts().as_array(), counts);
    let all = order(&full);
    let mut last = 0;
    // Every third byte of the ~22 kB file (the schemas make up most of it):
    // cuts land inside every kind of record and field.
    for len in (0..bytes.len()).step_by(3) {
        let cut = read(&bytes[..len]);
        assert!(cut.is_truncated(), "cut at {len} of {}", bytes.len());
        let got = order(&cut);
        assert_eq!(got, all[..got.len()], "cut at {len}: not a prefix");
        assert!(got.len() >= last, "cut at {len}: fewer messages than a shorter cut");
        last = got.len();
        // Values are intact, not only the count.
        for (m, i) in cut.force().iter().zip(0..) {
            assert_eq!(m.msg, common::force(i));
        }
        for (m, i) in cut.controller().iter().zip(0..) {
            assert_eq!(m.msg, common::controller(i));
        }
    }
    // Cut before the summary everything is there: the data end record is
    // the last thing before it.
    assert_eq!(last, 20);
}

#[test]
fn an_empty_file_is_a_truncated_empty_log() {
    let log = read(&[]);
    assert!(log.is_truncated());
    assert_eq!(log.counts().total(), 0);
}

#[test]
fn a_file_that_is_not_mcap_is_an_error_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("notes.mcap");
    std::fs::write(&path, "this is a text file, not an MCAP log").unwrap();
    let err = LogReader::open(&path).unwrap_err();
    assert!(matches!(err, LogError::Read { messages: 0, source: mcap::McapError::BadMagic, .. }), "{err:?}");
    assert!(err.to_string().contains("notes.mcap"), "{err}");

    let missing = dir.path().join("missing.mcap");
    let err = LogReader::open(&missing).unwrap_err();
    assert!(matches!(&err, LogError::Open { path, .. } if *path == missing), "{err:?}");
}

/// A file written with the MCAP library directly: a `/force` channel declared
/// as given, one message on it, and one message on a `/camera` channel.
fn handmade(encoding: &str, schema_name: &str, force_body: &[u8]) -> Vec<u8> {
    let mut out = Cursor::new(Vec::new());
    let mut w = mcap::Writer::new(&mut out).unwrap();
    let schema = Arc::new(mcap::Schema {
        id: 1,
        name: schema_name.into(),
        encoding: "jsonschema".into(),
        data: Cow::Owned(serde_json::to_vec(&Channel::Force.schema()).unwrap()),
    });
    let channel = |id, topic: &str, encoding: &str, schema| {
        Arc::new(mcap::Channel {
            id,
            topic: topic.into(),
            schema,
            message_encoding: encoding.into(),
            metadata: BTreeMap::new(),
        })
    };
    let force = channel(1, "/force", encoding, Some(schema));
    let camera = channel(2, "/camera", "raw", None);
    for (channel, body) in [(camera.clone(), &b"\x00\x01"[..]), (force, force_body), (camera, &b"\x02"[..])] {
        w.write(&mcap::Message { channel, sequence: 4, log_time: 10, publish_time: 10, data: Cow::Borrowed(body) })
            .unwrap();
    }
    w.finish().unwrap();
    drop(w);
    out.into_inner()
}

const FORCE_BODY: &[u8] = br#"{"measured":[1.5,null],"reference":[2,0],"conditioned":[1.25,0],"sensor_fault":true}"#;

#[test]
fn foreign_channels_are_skipped_and_counted() {
    let log = read(&handmade("json", "forcectl.Force", FORCE_BODY));
    assert!(!log.is_truncated());
    assert_eq!(log.foreign_messages(), 2);
    assert_eq!(log.counts().as_array(), [1, 0, 0, 0, 0]);
    let m = &log.force()[0];
    assert_eq!((m.log_time_ns, m.publish_time_ns, m.sequence), (10, 10, 4));
    assert_eq!(m.msg.measured[0], 1.5);
    assert!(m.msg.measured[1].is_nan());
    assert_eq!(&m.msg.reference[..], [2.0, 0.0]);
    assert!(m.msg.sensor_fault);
}

#[test]
fn our_topic_with_another_encoding_or_schema_is_an_error() {
    let err =
        LogReader::from_reader(Cursor::new(handmade("cbor", "forcectl.Force", FORCE_BODY)), "x.mcap").unwrap_err();
    assert_eq!(err.to_string(), r#"log file x.mcap: channel /force has message encoding "cbor", expected "json""#);
    let err = LogReader::from_reader(Cursor::new(handmade("json", "other.Force", FORCE_BODY)), "x.mcap").unwrap_err();
    assert_eq!(
        err.to_string(),
        r#"log file x.mcap: channel /force has schema name "other.Force", expected "forcectl.Force""#
    );
}

#[test]
fn a_message_that_does_not_match_its_schema_is_a_decode_error() {
    let body = br#"{"measured":"12 N","reference":[],"conditioned":[],"sensor_fault":false}"#;
    let err = LogReader::from_reader(Cursor::new(handmade("json", "forcectl.Force", body)), "x.mcap").unwrap_err();
    match &err {
        LogError::Decode { path, topic, sequence, .. } => {
            assert_eq!(path.to_str(), Some("x.mcap"));
            assert_eq!(*topic, "/force");
            assert_eq!(*sequence, 4);
        }
        other => panic!("expected Decode, got {other:?}"),
    }
    assert!(err.to_string().starts_with("log file x.mcap: message 4 on /force does not match its schema: "), "{err}");
}

#[test]
fn streaming_yields_what_reading_whole_does() {
    let counts = [9, 7, 5, 3, 2];
    let sink = SharedSink::default();
    let mut log =
        LogWriter::from_writer(sink.clone(), "memory", WriterOptions { chunk_bytes: 500, ..Default::default() })
            .unwrap();
    write_interleaved(&mut log, counts);
    let flushed = log.flushed();
    log.finish().unwrap();
    let bytes = sink.contents();

    let whole = read(&bytes);
    let mut stream = Messages::from_reader(Cursor::new(&bytes), "memory");
    let mut seen = [0_u64; Channel::COUNT];
    for item in &mut stream {
        let m = item.unwrap();
        let c = m.msg.channel();
        let i = seen[c.index()];
        assert_eq!(m.sequence, i as u32);
        assert_eq!(m.log_time_ns, common::time_ns(c, i));
        assert_eq!(m.msg, common::message(c, i));
        seen[c.index()] += 1;
    }
    assert_eq!(seen, whole.counts().as_array());
    assert_eq!(seen, counts);
    assert!(!stream.is_truncated());

    // Cut inside the summary: every message, then a truncated end.
    let summary_start = mcap::read::footer(&bytes).unwrap().summary_start as usize;
    let mut cut = Messages::from_reader(Cursor::new(&bytes[..summary_start + 10]), "memory");
    assert_eq!(cut.by_ref().count(), 26);
    assert!(cut.is_truncated());
    // Cut in the middle: what was flushed before the last chunk boundary at least.
    let mut cut = Messages::from_reader(Cursor::new(&bytes[..bytes.len() / 2]), "memory");
    let n = cut.by_ref().collect::<Result<Vec<_>, _>>().unwrap().len();
    assert!(n > 0 && (n as u64) < flushed.total(), "{n}");
    assert!(cut.is_truncated());
    assert!(cut.next().is_none(), "the stream stays ended");
}

#[test]
fn a_stream_ends_with_its_first_error() {
    let body = br#"{"measured":[],"reference":[],"conditioned":[]}"#;
    let mut stream = Messages::from_reader(Cursor::new(handmade("json", "forcectl.Force", body)), "x.mcap");
    let items: Vec<_> = stream.by_ref().collect();
    assert_eq!(items.len(), 1);
    assert!(matches!(items[0], Err(LogError::Decode { sequence: 4, .. })), "{:?}", items[0]);
    assert_eq!(stream.foreign_messages(), 1, "the camera message before the bad one");
    assert!(!stream.is_truncated());

    let mut ok = Messages::from_reader(Cursor::new(handmade("json", "forcectl.Force", FORCE_BODY)), "x.mcap");
    let items: Vec<_> = ok.by_ref().map(|m| m.unwrap().msg).collect();
    assert!(matches!(&items[..], [LogMessage::Force(f)] if f.sensor_fault));
    assert_eq!(ok.foreign_messages(), 2);
    assert_eq!(ok.path().to_str(), Some("x.mcap"));
}
