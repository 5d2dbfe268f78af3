//! # forcectl-log — MCAP logs of forcectl runs
//!
//! A run is written as an [MCAP](https://mcap.dev) file with one channel per
//! signal group, each declaring a JSON Schema whose descriptions carry the
//! units, so the official `mcap` readers (Python, C++, Go, …) and Foxglove
//! read a log without any forcectl code:
//!
//! | topic         | message              | what                                                        |
//! |---------------|----------------------|-------------------------------------------------------------|
//! | `/force`      | [`ForceSample`]      | measured, reference, conditioned force (N, N m), sensor fault |
//! | `/pose`       | [`PoseSample`]       | TCP position (m) and orientation, path set-point, command   |
//! | `/joints`     | [`JointSample`]      | q, q_d, motor-side θ (rad), velocities (rad/s)              |
//! | `/controller` | [`ControllerSample`] | law output u, force error, K̂_se and covariance, K_f, λ, flags |
//! | `/events`     | [`Event`]            | phase changes, faults, messages                             |
//!
//! Message times (`log_time`, `publish_time`) are nanoseconds of simulated
//! (or real) time. See [`schema`] for the encoding details (JSON, `null` for
//! non-finite numbers).
//!
//! That is the default [`LogFormat::Json`]. With [`LogFormat::Ros2`]
//! ([`WriterOptions::format`]) the same samples are written as a ROS 2 bag
//! in MCAP instead: standard messages (`geometry_msgs/msg/WrenchStamped`,
//! `sensor_msgs/msg/JointState`, `geometry_msgs/msg/PoseStamped`, …) and
//! forcectl's own for the controller and the events, CDR-encoded with
//! `ros2msg` schemas, which rosbag2, `rosbags` and Foxglove decode; see
//! [`ros2`]. [`LogReader`] reads both.
//!
//! - [`LogWriter`] writes a file in small uncompressed chunks; a writer that
//!   is killed leaves a file readable up to its last complete chunk.
//!   [`LogWriter::finish`] must be called and its `Result` checked.
//! - [`LogSink`] puts a writer on a logging thread behind a bounded queue:
//!   [`LogSink::try_log`] never blocks and does not allocate; dropped
//!   messages are counted and reported by [`LogSink::finish`].
//! - [`LogReader`] reads a log back into typed messages per channel and
//!   reports a truncated file instead of failing on it; [`LogReader::stream`]
//!   yields the messages one at a time for logs too long for memory.
//! - [`LogReader::loop_series`] joins one axis's command and force for
//!   identifying the force loop's plant ([`series`]).
//!
//! ```
//! use forcectl_log::{Axes, ControllerSample, Event, LogReader, LogWriter};
//!
//! # fn main() -> Result<(), forcectl_log::LogError> {
//! let path = std::env::temp_dir().join(format!("forcectl-log-crate-doc-{}.mcap", std::process::id()));
//! let mut log = LogWriter::create(&path)?;
//! log.write_event(0, &Event::phase("contact"))?;
//! let state = ControllerSample { k_se: Axes::from_iter([350.0]), lambda: 0.98, ..Default::default() };
//! log.write_controller(10_000_000, &state)?;
//! let counts = log.finish()?;
//! assert_eq!(counts.total(), 2);
//!
//! let read = LogReader::open(&path)?;
//! assert_eq!(read.controller()[0].msg.k_se[0], 350.0);
//! assert_eq!(read.events()[0].msg.text, "contact");
//! # std::fs::remove_file(&path).ok();
//! # Ok(())
//! # }
//! ```

mod error;
pub mod reader;
pub mod ros2;
pub mod schema;
pub mod series;
pub mod sink;
pub mod writer;

pub use error::LogError;
pub use reader::{LogReader, Messages};
pub use ros2::Ros2Topic;
pub use schema::{
    Axes, Channel, ChannelCounts, ControllerSample, Event, EventKind, ForceSample, JointSample, LogMessage, MAX_AXES,
    PoseSample, Quaternion, Stamped, Vector3,
};
pub use series::{ForceField, LoopSeries, SeriesError};
pub use sink::{Dropped, LogSink, SinkReport};
pub use writer::{LogFormat, LogWriter, WriterOptions};
