//! The `ros2` format: a ROS 2 bag in MCAP. Round trip of every channel, the
//! declarations ROS 2 tools look at, the schema texts in rosbag2's layout,
//! the CDR bytes of a message worked out by hand, and what the reader
//! refuses. (python/tests/test_log_ros2.py reads such files with `rosbags`
//! and `mcap-ros2-support`.)

mod common;

use std::borrow::Cow;
use std::collections::BTreeMap;

use common::{SharedSink, assert_prefix, write_interleaved};
use forcectl_log::ros2::{self, MAX_STAMP_NS, definition};
use forcectl_log::{Axes, Channel, ForceSample, LogError, LogFormat, LogReader, LogWriter, Ros2Topic, WriterOptions};

const COUNTS: [u64; Channel::COUNT] = [120, 60, 40, 80, 9];

fn ros2_options(chunk_bytes: u64) -> WriterOptions {
    WriterOptions { chunk_bytes, format: LogFormat::Ros2 }
}

#[test]
fn round_trip_of_every_channel() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("run-ros2.mcap");
    let mut log = LogWriter::create_with(&path, ros2_options(4096)).unwrap();
    write_interleaved(&mut log, COUNTS);
    assert_eq!(log.finish().unwrap().as_array(), COUNTS);

    let read = LogReader::open(&path).unwrap();
    assert!(!read.is_truncated());
    assert_eq!(read.foreign_messages(), 0);
    assert_prefix(&read, COUNTS);
    // Every part of a sample carries the sample's sequence number.
    assert!(read.force().iter().zip(0..).all(|(m, i)| m.sequence == i && m.publish_time_ns == m.log_time_ns));

    let bytes = std::fs::read(&path).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().unwrap();
    let stats = summary.stats.as_ref().unwrap();
    // Three topics each for force, pose and joints; one for controller and events.
    let [f, p, j, c, e] = COUNTS;
    assert_eq!(stats.message_count, 3 * (f + p + j) + c + e);
    assert_eq!(stats.channel_count, 11);
    // WrenchStamped, ForceStatus, PoseStamped, PointStamped, JointState, ControllerState, Event.
    assert_eq!(stats.schema_count, 7);
    for (id, channel) in &summary.channels {
        let ours = Ros2Topic::from_topic(&channel.topic).unwrap();
        assert_eq!(stats.channel_message_counts[id], COUNTS[ours.channel().index()], "{}", channel.topic);
        assert_eq!(channel.message_encoding, "cdr");
        let schema = channel.schema.as_ref().unwrap();
        assert_eq!((schema.name.as_str(), schema.encoding.as_str()), (ours.schema_name(), "ros2msg"));
        assert_eq!(std::str::from_utf8(&schema.data).unwrap(), definition(ours.schema_name()).unwrap());
    }
    // The header's profile is the one ROS 2 readers require.
    let header = mcap::read::LinearReader::new(&bytes).unwrap().next().unwrap().unwrap();
    match header {
        mcap::records::Record::Header(h) => assert_eq!(h.profile, "ros2"),
        other => panic!("first record {other:?}"),
    }

    // FORCECTL_LOG_OUT_DIR=DIR keeps the file as DIR/round_trip-ros2.mcap
    // (counts as in COUNTS) for python/tests/test_log_ros2.py.
    if let Some(out) = std::env::var_os("FORCECTL_LOG_OUT_DIR") {
        std::fs::copy(&path, std::path::Path::new(&out).join("round_trip-ros2.mcap")).unwrap();
    }
}

/// The text of `msg/PACKAGE/TYPE.msg`.
fn msg(name: &str) -> String {
    std::fs::read_to_string(format!("{}/msg/{name}.msg", env!("CARGO_MANIFEST_DIR"))).unwrap()
}

/// The delimiter rosbag2 puts before a dependency.
fn delimiter(name: &str) -> String {
    format!("\n{}\nMSG: {name}\n", "=".repeat(80))
}

#[test]
fn schemas_concatenate_dependencies_as_rosbag2_does() {
    // Sorted at each level (geometry_msgs before std_msgs), depth first,
    // each type once.
    let wrench = [
        msg("geometry_msgs/WrenchStamped"),
        delimiter("geometry_msgs/Wrench"),
        msg("geometry_msgs/Wrench"),
        delimiter("geometry_msgs/Vector3"),
        msg("geometry_msgs/Vector3"),
        delimiter("std_msgs/Header"),
        msg("std_msgs/Header"),
        delimiter("builtin_interfaces/Time"),
        msg("builtin_interfaces/Time"),
    ]
    .concat();
    assert_eq!(definition("geometry_msgs/msg/WrenchStamped").unwrap(), wrench);
    let pose = [
        msg("geometry_msgs/PoseStamped"),
        delimiter("geometry_msgs/Pose"),
        msg("geometry_msgs/Pose"),
        delimiter("geometry_msgs/Point"),
        msg("geometry_msgs/Point"),
        delimiter("geometry_msgs/Quaternion"),
        msg("geometry_msgs/Quaternion"),
        delimiter("std_msgs/Header"),
        msg("std_msgs/Header"),
        delimiter("builtin_interfaces/Time"),
        msg("builtin_interfaces/Time"),
    ]
    .concat();
    assert_eq!(definition("geometry_msgs/msg/PoseStamped").unwrap(), pose);
    // A primitive array (float64[]) and constants (uint8 PHASE=0) are no dependencies.
    let event = [
        msg("forcectl_msgs/Event"),
        delimiter("std_msgs/Header"),
        msg("std_msgs/Header"),
        delimiter("builtin_interfaces/Time"),
        msg("builtin_interfaces/Time"),
    ]
    .concat();
    assert_eq!(definition("forcectl_msgs/msg/Event").unwrap(), event);
    assert!(
        definition("forcectl_msgs/msg/ControllerState").unwrap().starts_with(&msg("forcectl_msgs/ControllerState"))
    );
    assert_eq!(definition("nav_msgs/msg/Odometry"), None);
}

/// The CDR payload of the first message in `bytes` on `topic`.
fn payload(bytes: &[u8], topic: &str) -> Vec<u8> {
    mcap::MessageStream::new(bytes)
        .unwrap()
        .map(Result::unwrap)
        .find(|m| m.channel.topic == topic)
        .map(|m| m.data.into_owned())
        .unwrap()
}

#[test]
fn a_wrench_is_the_cdr_ros_2_writes() {
    let sink = SharedSink::default();
    let mut log = LogWriter::from_writer(sink.clone(), "memory", ros2_options(1)).unwrap();
    let sample = ForceSample {
        measured: Axes::from_iter([-4.5, 0.25]),
        reference: Axes::from_iter([1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
        conditioned: Axes::from_iter([-4.25]),
        sensor_fault: true,
    };
    log.write_force(1_500_000_007, &sample).unwrap();
    log.finish().unwrap();
    let bytes = sink.bytes.lock().unwrap().clone();

    // Encapsulation (CDR, little endian), stamp 1 s + 500000007 ns, frame id
    // "tool0" with its NUL (length 6), padding to the 8-byte boundary of the
    // first float64 (offsets count from after the encapsulation), the six
    // components with the ones past the task's two axes 0.
    let mut expected = vec![0, 1, 0, 0];
    expected.extend(1_i32.to_le_bytes());
    expected.extend(500_000_007_u32.to_le_bytes());
    expected.extend(6_u32.to_le_bytes());
    expected.extend(b"tool0\0");
    expected.extend([0; 6]);
    for x in [-4.5_f64, 0.25, 0.0, 0.0, 0.0, 0.0] {
        expected.extend(x.to_le_bytes());
    }
    assert_eq!(payload(&bytes, "/force/measured"), expected);

    // The status: same header, the axis counts 2 and 6, the sequence of one
    // float64 (its length at offset 20, the element aligned to 24), the flag.
    let mut status = expected[..4 + 18].to_vec();
    status.extend([2, 6]);
    status.extend(1_u32.to_le_bytes());
    status.extend((-4.25_f64).to_le_bytes());
    status.push(1);
    assert_eq!(payload(&bytes, "/force/status"), status);

    let read = LogReader::from_reader(bytes.as_slice(), "memory").unwrap();
    assert_eq!(read.force()[0].msg, sample);
    assert_eq!(read.force()[0].log_time_ns, 1_500_000_007);
}

#[test]
fn a_time_past_the_ros_2_stamp_is_refused_and_writes_nothing() {
    let sink = SharedSink::default();
    let mut log = LogWriter::from_writer(sink.clone(), "memory", ros2_options(1)).unwrap();
    log.write_force(MAX_STAMP_NS, &ForceSample::default()).unwrap();
    let err = log.write_force(MAX_STAMP_NS + 1, &ForceSample::default()).unwrap_err();
    assert!(matches!(err, LogError::Stamp { time_ns, topic: "/force", .. } if time_ns == MAX_STAMP_NS + 1), "{err}");
    assert!(err.to_string().contains("json format"), "{err}");
    assert_eq!(log.written().get(Channel::Force), 1);
    log.finish().unwrap();
    let read = LogReader::from_reader(sink.bytes.lock().unwrap().as_slice(), "memory").unwrap();
    assert_eq!(read.force().len(), 1);
    assert_eq!(read.force()[0].log_time_ns, MAX_STAMP_NS);
}

/// A hand-made ROS 2 file with `/force/measured` wrenches only: `n` of them.
fn wrenches_only(n: u32) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    let mut w = mcap::WriteOptions::new().profile("ros2").create(&mut out).unwrap();
    let name = "geometry_msgs/msg/WrenchStamped";
    let text = definition(name).unwrap();
    let schema = w.add_schema(name, "ros2msg", text.as_bytes()).unwrap();
    let channel = w.add_channel(schema, "/force/measured", "cdr", &BTreeMap::new()).unwrap();
    let mut body = vec![0, 1, 0, 0];
    body.extend([0; 8]);
    body.extend(1_u32.to_le_bytes());
    body.extend([0; 4]);
    body.extend([0; 48]);
    for sequence in 0..n {
        let header = mcap::records::MessageHeader { channel_id: channel, sequence, log_time: 0, publish_time: 0 };
        w.write_to_known_channel(&header, &body).unwrap();
    }
    w.finish().unwrap();
    drop(w);
    out.into_inner()
}

#[test]
fn a_sample_missing_its_other_messages_is_an_error() {
    for n in [1, 2] {
        let err = LogReader::from_reader(wrenches_only(n).as_slice(), "handmade").unwrap_err();
        assert!(matches!(err, LogError::DecodeCdr { .. }), "{err}");
        let text = err.to_string();
        assert!(text.contains("handmade"), "{text}");
        assert!(text.contains(if n == 1 { "ends inside a sample" } else { "incomplete" }), "{text}");
    }
}

#[test]
fn the_events_and_their_kinds_survive() {
    let sink = SharedSink::default();
    let mut log = LogWriter::from_writer(sink.clone(), "memory", ros2_options(1 << 20)).unwrap();
    let events = [
        forcectl_log::Event::phase("contact"),
        forcectl_log::Event::message(Cow::Owned("µ \"quoted\" \\".repeat(100))),
        forcectl_log::Event::fault(""),
    ];
    for (i, e) in events.iter().enumerate() {
        log.write_event(i as u64, e).unwrap();
    }
    // The fault closed the chunk: all three are on disk before finish.
    assert_eq!(log.flushed().get(Channel::Events), 3);
    log.finish().unwrap();
    let read = LogReader::from_reader(sink.bytes.lock().unwrap().as_slice(), "memory").unwrap();
    let back: Vec<_> = read.events().iter().map(|m| m.msg.clone()).collect();
    assert_eq!(back, events);
    assert_eq!(ros2::Ros2Topic::of(Channel::Events), [Ros2Topic::Events]);
}
