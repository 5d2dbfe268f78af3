//! [`LogReader`]: reads a forcectl log back into typed messages per channel.
//!
//! The file is read front to back (the summary is not needed), so a file
//! whose writer crashed reads up to its last complete chunk: the reader
//! reports it as truncated instead of failing.

use std::fs::File;
use std::io::{BufReader, Read};
use std::path::{Path, PathBuf};

use mcap::McapError;
use serde::de::DeserializeOwned;

use crate::LogError;
use crate::ros2::{self, Assembler, Ros2Topic};
use crate::schema::{
    Channel, ChannelCounts, ControllerSample, Event, ForceSample, JointSample, LogMessage, MESSAGE_ENCODING,
    PoseSample, SCHEMA_ENCODING, Stamped,
};

/// The messages of a forcectl log, per channel, in file order.
///
/// Messages on topics that are not ours (another tool may add channels) are
/// skipped and counted in [`LogReader::foreign_messages`]. The whole log is
/// held in memory; [`LogReader::stream`] reads one message at a time.
#[derive(Debug, Clone, Default)]
pub struct LogReader {
    path: PathBuf,
    force: Vec<Stamped<ForceSample>>,
    pose: Vec<Stamped<PoseSample>>,
    joints: Vec<Stamped<JointSample>>,
    controller: Vec<Stamped<ControllerSample>>,
    events: Vec<Stamped<Event>>,
    foreign: u64,
    truncated: bool,
}

impl LogReader {
    /// Reads the log file at `path`.
    ///
    /// # Errors
    /// [`LogError::Open`] if the file cannot be opened; [`LogError::Read`] if it
    /// is not an MCAP file or a record is corrupt; [`LogError::Channel`] or
    /// [`LogError::Decode`] if one of our channels holds something else than
    /// this crate writes. A file that ends early is not an error.
    pub fn open(path: impl AsRef<Path>) -> Result<Self, LogError> {
        let path = path.as_ref();
        let file = File::open(path).map_err(|source| LogError::Open { path: path.to_path_buf(), source })?;
        Self::from_reader(BufReader::new(file), path)
    }

    /// Reads a log from any byte source; `name` stands for the file in errors.
    ///
    /// # Errors
    /// As [`LogReader::open`].
    pub fn from_reader(source: impl Read, name: impl Into<PathBuf>) -> Result<Self, LogError> {
        let mut messages = Messages::from_reader(source, name);
        let mut log = LogReader::default();
        for item in &mut messages {
            let Stamped { log_time_ns, publish_time_ns, sequence, msg } = item?;
            let stamp = (log_time_ns, publish_time_ns, sequence);
            match msg {
                LogMessage::Force(m) => put(&mut log.force, stamp, m),
                LogMessage::Pose(m) => put(&mut log.pose, stamp, m),
                LogMessage::Joints(m) => put(&mut log.joints, stamp, m),
                LogMessage::Controller(m) => put(&mut log.controller, stamp, m),
                LogMessage::Event(m) => put(&mut log.events, stamp, m),
            }
        }
        log.truncated = messages.is_truncated();
        log.foreign = messages.foreign_messages();
        log.path = messages.path;
        Ok(log)
    }

    /// Streams the messages of the log file at `path` one at a time, for logs
    /// too long to hold in memory (an hour at 1 kHz on four channels is some
    /// 14 million messages).
    ///
    /// # Errors
    /// [`LogError::Open`] if the file cannot be opened; the iterator yields
    /// the other errors of [`LogReader::open`].
    pub fn stream(path: impl AsRef<Path>) -> Result<Messages<BufReader<File>>, LogError> {
        let path = path.as_ref();
        let file = File::open(path).map_err(|source| LogError::Open { path: path.to_path_buf(), source })?;
        Ok(Messages::from_reader(BufReader::new(file), path))
    }

    /// The file's path (or the name given to [`LogReader::from_reader`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// True if the file ends early: its writer did not finish (a crash, a
    /// kill, a full disk). Everything up to the last complete chunk was read.
    pub fn is_truncated(&self) -> bool {
        self.truncated
    }

    /// `/force` messages.
    pub fn force(&self) -> &[Stamped<ForceSample>] {
        &self.force
    }

    /// `/pose` messages.
    pub fn pose(&self) -> &[Stamped<PoseSample>] {
        &self.pose
    }

    /// `/joints` messages.
    pub fn joints(&self) -> &[Stamped<JointSample>] {
        &self.joints
    }

    /// `/controller` messages.
    pub fn controller(&self) -> &[Stamped<ControllerSample>] {
        &self.controller
    }

    /// `/events` messages.
    pub fn events(&self) -> &[Stamped<Event>] {
        &self.events
    }

    /// Messages read per channel.
    pub fn counts(&self) -> ChannelCounts {
        let len = |n: usize| n as u64;
        ChannelCounts::from_array([
            len(self.force.len()),
            len(self.pose.len()),
            len(self.joints.len()),
            len(self.controller.len()),
            len(self.events.len()),
        ])
    }

    /// Messages on topics that are not ours, skipped.
    pub fn foreign_messages(&self) -> u64 {
        self.foreign
    }
}

/// The messages of a forcectl log one at a time, in file order: see
/// [`LogReader::stream`].
///
/// Each item is a message of one of our channels, or the error that ends the
/// stream. Messages on foreign topics are skipped and counted. A file that
/// ends early ends the stream without an error; [`Messages::is_truncated`]
/// then says so.
pub struct Messages<R> {
    inner: mcap::io::MessageReader<R>,
    path: PathBuf,
    read: u64,
    foreign: u64,
    truncated: bool,
    done: bool,
    /// The samples of a `ros2` log being collected from their messages.
    ros2: Assembler,
}

impl<R: Read> Messages<R> {
    /// Streams a log from any byte source; `name` stands for the file in errors.
    pub fn from_reader(source: R, name: impl Into<PathBuf>) -> Self {
        Messages {
            inner: mcap::io::MessageReader::new(source),
            path: name.into(),
            read: 0,
            foreign: 0,
            truncated: false,
            done: false,
            ros2: Assembler::default(),
        }
    }

    /// True once the stream has ended because the file ends early (its
    /// writer did not finish). Everything up to the last complete chunk was
    /// yielded.
    pub fn is_truncated(&self) -> bool {
        self.truncated
    }

    /// Messages on topics that are not ours, skipped so far.
    pub fn foreign_messages(&self) -> u64 {
        self.foreign
    }

    /// The file's path (or the name given to [`Messages::from_reader`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn fail(&mut self, err: LogError) -> Option<Result<Stamped<LogMessage>, LogError>> {
        self.done = true;
        Some(Err(err))
    }
}

impl<R: Read> Iterator for Messages<R> {
    type Item = Result<Stamped<LogMessage>, LogError>;

    fn next(&mut self) -> Option<Self::Item> {
        while !self.done {
            let Some(next) = self.inner.next() else {
                // A complete file ends with complete samples; a truncated one
                // (below) may end inside one, which is dropped.
                if self.ros2.is_pending() {
                    let err = LogError::DecodeCdr {
                        path: self.path.clone(),
                        topic: "(end of file)",
                        sequence: 0,
                        what: "the file ends inside a sample",
                    };
                    return self.fail(err);
                }
                return None;
            };
            let message = match next {
                Ok(message) => message,
                // The file stops inside a record, a chunk, the summary, or
                // before its end magic: what was read stands.
                Err(McapError::UnexpectedEof) => {
                    self.truncated = true;
                    self.done = true;
                    return None;
                }
                Err(source) => {
                    let err = LogError::Read { path: self.path.clone(), messages: self.read, source };
                    return self.fail(err);
                }
            };
            self.read += 1;
            if message.channel.message_encoding == ros2::MESSAGE_ENCODING {
                let Some(topic) = Ros2Topic::from_topic(&message.channel.topic) else {
                    self.foreign += 1;
                    continue;
                };
                if let Err(err) = check_ros2_channel(&self.path, topic, &message.channel) {
                    return self.fail(err);
                }
                match self.ros2.feed(topic, message.log_time, message.publish_time, message.sequence, &message.data) {
                    Ok(None) => continue,
                    Ok(Some((log_time_ns, publish_time_ns, sequence, msg))) => {
                        return Some(Ok(Stamped { log_time_ns, publish_time_ns, sequence, msg }));
                    }
                    Err(what) => {
                        let err = LogError::DecodeCdr {
                            path: self.path.clone(),
                            topic: topic.topic(),
                            sequence: message.sequence,
                            what,
                        };
                        return self.fail(err);
                    }
                }
            }
            let Some(channel) = Channel::from_topic(&message.channel.topic) else {
                self.foreign += 1;
                continue;
            };
            if let Err(err) = check_channel(&self.path, channel, &message.channel) {
                return self.fail(err);
            }
            let msg = match channel {
                Channel::Force => decode(&message.data).map(LogMessage::Force),
                Channel::Pose => decode(&message.data).map(LogMessage::Pose),
                Channel::Joints => decode(&message.data).map(LogMessage::Joints),
                Channel::Controller => decode(&message.data).map(LogMessage::Controller),
                Channel::Events => decode(&message.data).map(LogMessage::Event),
            };
            return match msg {
                Ok(msg) => Some(Ok(Stamped {
                    log_time_ns: message.log_time,
                    publish_time_ns: message.publish_time,
                    sequence: message.sequence,
                    msg,
                })),
                Err(source) => {
                    let err = LogError::Decode {
                        path: self.path.clone(),
                        topic: channel.topic(),
                        sequence: message.sequence,
                        source,
                    };
                    self.fail(err)
                }
            };
        }
        None
    }
}

impl<R> std::fmt::Debug for Messages<R> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Messages")
            .field("path", &self.path)
            .field("read", &self.read)
            .field("foreign", &self.foreign)
            .field("truncated", &self.truncated)
            .finish_non_exhaustive()
    }
}

/// Appends `msg` with its stamp.
fn put<T>(to: &mut Vec<Stamped<T>>, (log_time_ns, publish_time_ns, sequence): (u64, u64, u32), msg: T) {
    to.push(Stamped { log_time_ns, publish_time_ns, sequence, msg });
}

fn decode<T: DeserializeOwned>(data: &[u8]) -> Result<T, serde_json::Error> {
    serde_json::from_slice(data)
}

/// Checks that a channel with one of our JSON topics is declared the way
/// this crate writes it.
fn check_channel(path: &Path, channel: Channel, declared: &mcap::Channel<'_>) -> Result<(), LogError> {
    check_declared(path, declared, [MESSAGE_ENCODING, SCHEMA_ENCODING, channel.schema_name()])
}

/// Checks that a channel with one of our `ros2` topics is declared the way
/// this crate writes it (its CDR message encoding is already known).
fn check_ros2_channel(path: &Path, topic: Ros2Topic, declared: &mcap::Channel<'_>) -> Result<(), LogError> {
    check_declared(path, declared, [ros2::MESSAGE_ENCODING, ros2::SCHEMA_ENCODING, topic.schema_name()])
}

/// Checks a channel's message encoding, schema encoding and schema name.
fn check_declared(
    path: &Path,
    declared: &mcap::Channel<'_>,
    [message_encoding, schema_encoding, schema_name]: [&'static str; 3],
) -> Result<(), LogError> {
    let mismatch = |what, found: &str, expected| LogError::Channel {
        path: path.to_path_buf(),
        topic: declared.topic.clone(),
        what,
        found: found.to_owned(),
        expected,
    };
    if declared.message_encoding != message_encoding {
        return Err(mismatch("message encoding", &declared.message_encoding, message_encoding));
    }
    let Some(schema) = declared.schema.as_deref() else {
        return Err(mismatch("schema", "none", schema_name));
    };
    if schema.encoding != schema_encoding {
        return Err(mismatch("schema encoding", &schema.encoding, schema_encoding));
    }
    if schema.name != schema_name {
        return Err(mismatch("schema name", &schema.name, schema_name));
    }
    Ok(())
}
