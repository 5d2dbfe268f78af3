//! [`LogWriter`]: writes the channels of a run to an MCAP file, in small chunks.
//!
//! # Crash tolerance
//!
//! The file only ever grows (the MCAP writer runs with seeking disabled).
//! Messages collect in memory until the open chunk holds
//! [`WriterOptions::chunk_bytes`] bytes of messages; the chunk is then closed,
//! written whole and handed to the operating system (no `fsync`: it survives
//! the process being killed, not a power cut). So a process that dies at any
//! point leaves a file whose chunks are all complete except possibly the last,
//! and [`LogReader`](crate::LogReader) reads it up to its last complete chunk.
//! [`LogWriter::flushed`] tells how many messages are safe in that sense.
//! A [`Fault`](crate::EventKind::Fault) event closes the chunk at once.
//!
//! # Finishing
//!
//! [`LogWriter::finish`] closes the last chunk, writes the summary (index,
//! statistics, repeated schemas and channels) and the footer, flushes, and
//! returns the first error on the way; it must be called.
//!
//! Dropping a writer without `finish` does what the MCAP library's writer
//! does on drop: it attempts the same close (last chunk, summary, footer), but
//! any error is discarded. If that attempt fails, the file lacks its summary
//! and possibly its last chunk, and nobody is told. Dropping is the fallback
//! for unwinding after a panic, not a way to close a log.

use std::collections::BTreeMap;
use std::fs::{self, File};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use mcap::write::NoSeek;

use crate::LogError;
use crate::ros2::{self, Ros2Topic, SampleRef};
use crate::schema::{
    Channel, ChannelCounts, ControllerSample, Event, EventKind, ForceSample, JointSample, LogMessage, MESSAGE_ENCODING,
    PoseSample, SCHEMA_ENCODING,
};

/// Bytes of the MCAP message record around the payload: opcode (1), record
/// length (8), channel id (2), sequence (4), log time (8), publish time (8).
const MESSAGE_RECORD_OVERHEAD: u64 = 31;

/// How a log encodes its messages.
///
/// The default is [`LogFormat::Json`]: one message per sample whose schema
/// states every field's unit, any number of axes as it is, readable by any
/// JSON tool, Foxglove and the `mcap` readers, and the format every log so
/// far has. [`LogFormat::Ros2`] is for ROS 2 pipelines (rosbag2, `rosbags`,
/// viewers that decode only ROS 2 messages); it spreads a sample over
/// several standard messages. [`LogReader`](crate::LogReader) reads both.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum LogFormat {
    /// JSON messages with `forcectl.*` JSON Schemas ([`crate::schema`]).
    #[default]
    Json,
    /// CDR-encoded ROS 2 messages with `ros2msg` schemas, profile `ros2`:
    /// a ROS 2 bag in MCAP ([`crate::ros2`]).
    Ros2,
}

impl LogFormat {
    /// `json` or `ros2`.
    pub const fn name(self) -> &'static str {
        match self {
            LogFormat::Json => "json",
            LogFormat::Ros2 => "ros2",
        }
    }

    /// The format named `json` or `ros2`.
    pub fn from_name(name: &str) -> Option<LogFormat> {
        [LogFormat::Json, LogFormat::Ros2].into_iter().find(|f| f.name() == name)
    }
}

impl std::fmt::Display for LogFormat {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// Options of a [`LogWriter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct WriterOptions {
    /// A chunk is closed and written once its messages (payload plus record
    /// header) reach this many bytes. Smaller chunks lose less on a crash and
    /// cost a few more bytes and writes; 0 or 1 puts every message in a
    /// chunk of its own (in the `ros2` format: every sample, whose messages
    /// always share a chunk). Default [`WriterOptions::DEFAULT_CHUNK_BYTES`].
    pub chunk_bytes: u64,
    /// The encoding of the messages. Default [`LogFormat::Json`].
    pub format: LogFormat,
}

impl WriterOptions {
    /// 64 KiB: about 40 ms of a 1 kHz loop logging every channel, so a
    /// crash loses at most that much.
    pub const DEFAULT_CHUNK_BYTES: u64 = 64 * 1024;
}

impl Default for WriterOptions {
    fn default() -> Self {
        WriterOptions { chunk_bytes: WriterOptions::DEFAULT_CHUNK_BYTES, format: LogFormat::Json }
    }
}

/// Writes a forcectl log: the five [`Channel`]s of a run, as an MCAP file.
///
/// Uncompressed chunks (no C library in the dependency tree, and every MCAP
/// reader reads them). Every `write_*` takes the sample's time in ns of
/// simulated (or real) time; it becomes the message's `log_time` and
/// `publish_time`, and the messages of each channel are numbered from 0.
///
/// `W` is where the bytes go: a buffered file for [`LogWriter::create`], any
/// [`Write`] for [`LogWriter::from_writer`].
///
/// Call [`LogWriter::finish`] and check its result. Dropping the writer
/// instead attempts the same close but discards its error (see the
/// [module docs](self) for what that can lose).
///
/// ```
/// use forcectl_log::{Axes, Event, ForceSample, LogReader, LogWriter};
///
/// # fn main() -> Result<(), forcectl_log::LogError> {
/// let path = std::env::temp_dir().join(format!("forcectl-log-doc-{}.mcap", std::process::id()));
/// let mut log = LogWriter::create(&path)?;
/// log.write_event(0, &Event::phase("approach"))?;
/// let force = ForceSample { measured: Axes::from_iter([0.0, 0.0, -4.9]), ..Default::default() };
/// log.write_force(1_000_000, &force)?;
/// log.finish()?;
///
/// let read = LogReader::open(&path)?;
/// assert_eq!(read.force()[0].msg.measured[2], -4.9);
/// assert_eq!(read.force()[0].log_time_ns, 1_000_000);
/// assert!(!read.is_truncated());
/// # std::fs::remove_file(&path).ok();
/// # Ok(())
/// # }
/// ```
pub struct LogWriter<W: Write = BufWriter<File>> {
    mcap: mcap::Writer<NoSeek<W>>,
    path: PathBuf,
    options: WriterOptions,
    /// MCAP channel id of each [`Channel`] (JSON format).
    channel_ids: [u16; Channel::COUNT],
    /// MCAP channel id of each [`Ros2Topic`] (ROS 2 format).
    ros2_ids: [u16; Ros2Topic::COUNT],
    /// Messages written per channel (also the next sequence number).
    written: ChannelCounts,
    /// Messages in closed chunks per channel.
    flushed: ChannelCounts,
    /// Message bytes in the open chunk.
    chunk_fill: u64,
    /// Reused serialisation buffer.
    buf: Vec<u8>,
}

impl LogWriter<BufWriter<File>> {
    /// Creates (or replaces) the file at `path` with [`WriterOptions::default`].
    ///
    /// # Errors
    /// [`LogError::Create`] if the file cannot be created; [`LogError::Io`] if
    /// the header cannot be written. Either way no file is left behind.
    pub fn create(path: impl AsRef<Path>) -> Result<Self, LogError> {
        Self::create_with(path, WriterOptions::default())
    }

    /// Creates (or replaces) the file at `path` with the given options.
    ///
    /// The header, schemas and channels are written and flushed before this
    /// returns, so a full disk or a read-only medium shows here and not at the
    /// first sample.
    ///
    /// # Errors
    /// As [`LogWriter::create`].
    pub fn create_with(path: impl AsRef<Path>, options: WriterOptions) -> Result<Self, LogError> {
        let path = path.as_ref();
        let file = File::create(path).map_err(|source| LogError::Create { path: path.to_path_buf(), source })?;
        // Only a regular file we just created is ours to remove; never a
        // device such as /dev/full or /dev/null.
        let regular = file.metadata().map(|m| m.is_file()).unwrap_or(false);
        match Self::from_writer(BufWriter::new(file), path, options) {
            Ok(writer) => Ok(writer),
            Err(err) => {
                if regular {
                    // Best effort: the write error is what the caller needs to see.
                    let _ = fs::remove_file(path);
                }
                Err(err)
            }
        }
    }
}

impl<W: Write> LogWriter<W> {
    /// Writes a log to any byte sink; `name` stands for the file in errors.
    ///
    /// The header, schemas and channels are written and `out` is flushed
    /// before this returns.
    ///
    /// # Errors
    /// [`LogError::Io`] or [`LogError::Write`] if the header cannot be written.
    pub fn from_writer(out: W, name: impl Into<PathBuf>, options: WriterOptions) -> Result<Self, LogError> {
        let path = name.into();
        let action = "writing the header, schemas and channels";
        let err = |e| LogError::from_mcap(&path, action, e);
        let mut mcap = mcap::WriteOptions::new()
            .compression(None)
            .profile(match options.format {
                LogFormat::Json => "",
                LogFormat::Ros2 => ros2::PROFILE,
            })
            .library(concat!("forcectl-log ", env!("CARGO_PKG_VERSION")))
            .use_chunks(true)
            // Append-only output: a chunk is assembled in memory and written
            // whole, so a crash never leaves a chunk header that lies.
            .disable_seeking(true)
            // Chunks are closed by this writer (see `chunk_fill`), not by size
            // inside the MCAP library, so that every closed chunk is flushed.
            .chunk_size(None)
            .create(NoSeek::new(out))
            .map_err(err)?;
        let mut channel_ids = [0; Channel::COUNT];
        let mut ros2_ids = [0; Ros2Topic::COUNT];
        match options.format {
            LogFormat::Json => {
                for channel in Channel::ALL {
                    let schema = serde_json::to_vec(&channel.schema()).map_err(|source| LogError::Encode {
                        path: path.clone(),
                        topic: channel.topic(),
                        source,
                    })?;
                    let schema_id = mcap.add_schema(channel.schema_name(), SCHEMA_ENCODING, &schema).map_err(err)?;
                    channel_ids[channel.index()] = mcap
                        .add_channel(schema_id, channel.topic(), MESSAGE_ENCODING, &BTreeMap::new())
                        .map_err(err)?;
                }
            }
            LogFormat::Ros2 => {
                // One schema per message type, shared by its topics.
                let mut schemas = BTreeMap::new();
                for topic in Ros2Topic::ALL {
                    let name = topic.schema_name();
                    let schema_id = match schemas.get(name) {
                        Some(&id) => id,
                        None => {
                            // Every type of Ros2Topic has its .msg files in this crate.
                            let text = ros2::definition(name).unwrap_or_default();
                            let id = mcap.add_schema(name, ros2::SCHEMA_ENCODING, text.as_bytes()).map_err(err)?;
                            schemas.insert(name, id);
                            id
                        }
                    };
                    ros2_ids[topic.index()] = mcap
                        .add_channel(schema_id, topic.topic(), ros2::MESSAGE_ENCODING, &BTreeMap::new())
                        .map_err(err)?;
                }
            }
        }
        // The schemas and channels go into a first chunk of their own, on disk
        // before the first sample.
        mcap.flush().map_err(err)?;
        Ok(LogWriter {
            mcap,
            path,
            options,
            channel_ids,
            ros2_ids,
            written: ChannelCounts::default(),
            flushed: ChannelCounts::default(),
            chunk_fill: 0,
            buf: Vec::with_capacity(1024),
        })
    }

    /// The file's path (or the name given to [`LogWriter::from_writer`]).
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// The options this writer runs with.
    pub fn options(&self) -> WriterOptions {
        self.options
    }

    /// Messages written so far, per channel.
    pub fn written(&self) -> ChannelCounts {
        self.written
    }

    /// Messages in closed chunks, per channel: what a reader finds in the file
    /// if the process dies now.
    pub fn flushed(&self) -> ChannelCounts {
        self.flushed
    }

    /// Writes a `/force` sample at `time_ns`.
    ///
    /// # Errors
    /// [`LogError::Io`] or [`LogError::Write`]; after an error every later
    /// write fails too, and the file ends at its last complete chunk.
    pub fn write_force(&mut self, time_ns: u64, msg: &ForceSample) -> Result<(), LogError> {
        self.put(Channel::Force, time_ns, SampleRef::Force(msg))
    }

    /// Writes a `/pose` sample at `time_ns`.
    ///
    /// # Errors
    /// As [`LogWriter::write_force`].
    pub fn write_pose(&mut self, time_ns: u64, msg: &PoseSample) -> Result<(), LogError> {
        self.put(Channel::Pose, time_ns, SampleRef::Pose(msg))
    }

    /// Writes a `/joints` sample at `time_ns`.
    ///
    /// # Errors
    /// As [`LogWriter::write_force`].
    pub fn write_joints(&mut self, time_ns: u64, msg: &JointSample) -> Result<(), LogError> {
        self.put(Channel::Joints, time_ns, SampleRef::Joints(msg))
    }

    /// Writes a `/controller` sample at `time_ns`.
    ///
    /// # Errors
    /// As [`LogWriter::write_force`].
    pub fn write_controller(&mut self, time_ns: u64, msg: &ControllerSample) -> Result<(), LogError> {
        self.put(Channel::Controller, time_ns, SampleRef::Controller(msg))
    }

    /// Writes an `/events` message at `time_ns`. A fault closes the chunk
    /// right after it, so the fault is in the file before anything else can
    /// go wrong.
    ///
    /// # Errors
    /// As [`LogWriter::write_force`].
    pub fn write_event(&mut self, time_ns: u64, msg: &Event) -> Result<(), LogError> {
        self.put(Channel::Events, time_ns, SampleRef::Event(msg))?;
        if msg.kind == EventKind::Fault { self.flush() } else { Ok(()) }
    }

    /// Writes a message of any channel at `time_ns`.
    ///
    /// # Errors
    /// As [`LogWriter::write_force`].
    pub fn write(&mut self, time_ns: u64, msg: &LogMessage) -> Result<(), LogError> {
        match msg {
            LogMessage::Force(m) => self.write_force(time_ns, m),
            LogMessage::Pose(m) => self.write_pose(time_ns, m),
            LogMessage::Joints(m) => self.write_joints(time_ns, m),
            LogMessage::Controller(m) => self.write_controller(time_ns, m),
            LogMessage::Event(m) => self.write_event(time_ns, m),
        }
    }

    /// Writes an MCAP metadata record (a named string map, e.g. the run's
    /// configuration). It closes the open chunk first.
    ///
    /// # Errors
    /// As [`LogWriter::write_force`].
    pub fn write_metadata(&mut self, name: &str, entries: &BTreeMap<String, String>) -> Result<(), LogError> {
        self.flush()?;
        let metadata = mcap::records::Metadata { name: name.to_owned(), metadata: entries.clone() };
        self.mcap.write_metadata(&metadata).map_err(|e| LogError::from_mcap(&self.path, "writing metadata", e))?;
        self.mcap.flush().map_err(|e| LogError::from_mcap(&self.path, "writing metadata", e))
    }

    /// Closes the open chunk (if it holds any message) and hands it to the
    /// operating system: every message written so far survives a crash.
    ///
    /// # Errors
    /// As [`LogWriter::write_force`].
    pub fn flush(&mut self) -> Result<(), LogError> {
        if self.flushed == self.written {
            return Ok(());
        }
        self.mcap.flush().map_err(|e| LogError::from_mcap(&self.path, "closing a chunk", e))?;
        self.flushed = self.written;
        self.chunk_fill = 0;
        Ok(())
    }

    /// Closes the last chunk, writes the summary and the footer, flushes the
    /// output, and returns how many messages the file holds per channel.
    ///
    /// This is the only way to learn whether the end of the file was written;
    /// see the [module docs](self) for what dropping does instead.
    ///
    /// # Errors
    /// [`LogError::Io`] or [`LogError::Write`]: the file then lacks its
    /// summary (and maybe its last chunk) and reads as truncated.
    pub fn finish(self) -> Result<ChannelCounts, LogError> {
        let LogWriter { mut mcap, path, written, .. } = self;
        let action = "closing the last chunk and writing the summary";
        mcap.finish().map_err(|e| LogError::from_mcap(&path, action, e))?;
        // After a successful finish the MCAP writer hands back the output
        // untouched; its buffered tail still has to reach the sink.
        let mut out = mcap.into_inner().into_inner();
        out.flush().map_err(|source| LogError::Io {
            path: path.clone(),
            action: "flushing the end of the file",
            source,
        })?;
        Ok(written)
    }

    fn put(&mut self, channel: Channel, time_ns: u64, sample: SampleRef<'_>) -> Result<(), LogError> {
        let n = self.written.get(channel);
        // A channel holds at most 2^32 messages with distinct sequence numbers
        // (50 days at 1 kHz); later ones wrap, which MCAP allows.
        let sequence = n as u32;
        match self.options.format {
            LogFormat::Json => {
                self.buf.clear();
                serde_json::to_writer(&mut self.buf, &sample).map_err(|source| LogError::Encode {
                    path: self.path.clone(),
                    topic: channel.topic(),
                    source,
                })?;
                self.put_record(channel, self.channel_ids[channel.index()], sequence, time_ns)?;
            }
            LogFormat::Ros2 => {
                if time_ns > ros2::MAX_STAMP_NS {
                    return Err(LogError::Stamp { path: self.path.clone(), topic: channel.topic(), time_ns });
                }
                // The messages of a sample go into one chunk: the chunk is
                // only closed after the last of them.
                for &topic in Ros2Topic::of(channel) {
                    ros2::encode(topic, time_ns, sample, &mut self.buf);
                    self.put_record(channel, self.ros2_ids[topic.index()], sequence, time_ns)?;
                }
            }
        }
        self.written.add(channel, 1);
        if self.chunk_fill >= self.options.chunk_bytes { self.flush() } else { Ok(()) }
    }

    /// Writes `self.buf` as a message on MCAP channel `id`.
    fn put_record(&mut self, channel: Channel, id: u16, sequence: u32, time_ns: u64) -> Result<(), LogError> {
        let header =
            mcap::records::MessageHeader { channel_id: id, sequence, log_time: time_ns, publish_time: time_ns };
        self.mcap.write_to_known_channel(&header, &self.buf).map_err(|e| {
            LogError::from_mcap(
                &self.path,
                match channel {
                    Channel::Force => "writing a /force message",
                    Channel::Pose => "writing a /pose message",
                    Channel::Joints => "writing a /joints message",
                    Channel::Controller => "writing a /controller message",
                    Channel::Events => "writing an /events message",
                },
                e,
            )
        })?;
        self.chunk_fill += self.buf.len() as u64 + MESSAGE_RECORD_OVERHEAD;
        Ok(())
    }
}

impl<W: Write> std::fmt::Debug for LogWriter<W> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("LogWriter")
            .field("path", &self.path)
            .field("options", &self.options)
            .field("written", &self.written)
            .field("flushed", &self.flushed)
            .finish_non_exhaustive()
    }
}
