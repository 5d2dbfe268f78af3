//! The one error type of the crate: it names the log file and what failed.

use std::io;
use std::path::PathBuf;

/// What went wrong with a log file.
///
/// Every variant names the file (for a writer or reader built on an arbitrary
/// byte stream, the name it was given) and the step that failed. The display
/// text includes the underlying cause, so `eprintln!("{err}")` is enough for a
/// user; [`std::error::Error::source`] gives the cause as a value.
#[derive(Debug, thiserror::Error)]
pub enum LogError {
    /// The file could not be created (missing directory, no permission, …).
    /// Nothing is left behind.
    #[error("cannot create log file {}: {source}", path.display())]
    Create {
        /// The path that was to be created.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: io::Error,
    },
    /// The file could not be opened for reading.
    #[error("cannot open log file {}: {source}", path.display())]
    Open {
        /// The path that was to be opened.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: io::Error,
    },
    /// Writing to the file failed at the operating-system level (disk full,
    /// device gone, …).
    #[error("writing log file {} failed while {action}: {source}", path.display())]
    Io {
        /// The log file.
        path: PathBuf,
        /// The step that failed, e.g. "writing a /force message".
        action: &'static str,
        /// The operating system's reason.
        #[source]
        source: io::Error,
    },
    /// The MCAP writer refused a record (for example every write after a
    /// failed one: the file then ends at its last complete chunk).
    #[error("writing log file {} failed while {action}: {source}", path.display())]
    Write {
        /// The log file.
        path: PathBuf,
        /// The step that failed.
        action: &'static str,
        /// The MCAP library's reason.
        #[source]
        source: mcap::McapError,
    },
    /// A message could not be serialised to JSON.
    #[error("log file {}: cannot serialise a message for {topic}: {source}", path.display())]
    Encode {
        /// The log file.
        path: PathBuf,
        /// The channel the message was meant for.
        topic: &'static str,
        /// The serialiser's reason.
        #[source]
        source: serde_json::Error,
    },
    /// The file is not a readable MCAP file (bad magic, corrupt record, …).
    /// A file that merely ends early is not an error: see
    /// [`LogReader::is_truncated`](crate::LogReader::is_truncated).
    #[error("reading log file {} failed after {messages} messages: {source}", path.display())]
    Read {
        /// The log file.
        path: PathBuf,
        /// How many messages had been read before the failure.
        messages: u64,
        /// The MCAP library's reason.
        #[source]
        source: mcap::McapError,
    },
    /// A channel of ours is declared with another encoding or schema than the
    /// one this crate writes.
    #[error("log file {}: channel {topic} has {what} {found:?}, expected {expected:?}", path.display())]
    Channel {
        /// The log file.
        path: PathBuf,
        /// The channel's topic.
        topic: String,
        /// Which property differs ("message encoding", "schema name", …).
        what: &'static str,
        /// The value found in the file.
        found: String,
        /// The value this crate writes.
        expected: &'static str,
    },
    /// A message on one of our channels does not decode as that channel's type.
    #[error("log file {}: message {sequence} on {topic} does not match its schema: {source}", path.display())]
    Decode {
        /// The log file.
        path: PathBuf,
        /// The channel's topic.
        topic: &'static str,
        /// The message's sequence number on its channel.
        sequence: u32,
        /// The deserialiser's reason.
        #[source]
        source: serde_json::Error,
    },
    /// A message on one of our channels of a `ros2` log does not decode as
    /// the CDR of its type, or the messages of a sample do not fit together.
    #[error("log file {}: message {sequence} on {topic} does not decode: {what}", path.display())]
    DecodeCdr {
        /// The log file.
        path: PathBuf,
        /// The topic.
        topic: &'static str,
        /// The message's sequence number on its topic.
        sequence: u32,
        /// What is wrong with it.
        what: &'static str,
    },
    /// A sample's time does not fit a ROS 2 time stamp (`int32` seconds: at
    /// most 2^31 - 1 s, early 2038 as Unix time).
    #[error(
        "log file {}: a {topic} sample at {time_ns} ns is past the largest ROS 2 time stamp (2^31 - 1 s); \
         write such times in the json format, or count them from the start of the run",
        path.display()
    )]
    Stamp {
        /// The log file.
        path: PathBuf,
        /// The channel of the sample.
        topic: &'static str,
        /// The sample's time, ns.
        time_ns: u64,
    },
    /// The logging thread of a [`LogSink`](crate::LogSink) could not be started.
    #[error("cannot start the logging thread for {}: {source}", path.display())]
    Spawn {
        /// The log file.
        path: PathBuf,
        /// The operating system's reason.
        #[source]
        source: io::Error,
    },
    /// The logging thread of a [`LogSink`](crate::LogSink) panicked; the file
    /// ends at its last complete chunk.
    #[error("the logging thread for {} panicked", path.display())]
    ThreadPanicked {
        /// The log file.
        path: PathBuf,
    },
    /// An option is out of range.
    #[error("log option {field} = {value} is invalid: {rule}")]
    Config {
        /// The option's name.
        field: &'static str,
        /// The rejected value.
        value: u64,
        /// What the value must satisfy.
        rule: &'static str,
    },
}

impl LogError {
    /// Maps an error of the MCAP writer: an I/O failure becomes [`LogError::Io`]
    /// (so its text shows the operating system's reason), anything else
    /// [`LogError::Write`].
    pub(crate) fn from_mcap(path: &std::path::Path, action: &'static str, err: mcap::McapError) -> Self {
        match err {
            mcap::McapError::Io(source) => LogError::Io { path: path.to_path_buf(), action, source },
            source => LogError::Write { path: path.to_path_buf(), action, source },
        }
    }
}
