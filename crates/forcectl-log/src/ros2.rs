//! The `ros2` log format: the channels of a run as ROS 2 messages, CDR-encoded,
//! the way a ROS 2 bag stored in MCAP holds them.
//!
//! A file in this format has the MCAP profile `ros2`, every channel has the
//! message encoding `cdr` and a schema in the `ros2msg` encoding whose text
//! is the full message definition with its dependencies, concatenated as
//! rosbag2's MCAP storage writes it ([`definition`]). So rosbag2, the
//! `rosbags` Python library, `mcap-ros2-support`'s decoder and Foxglove read
//! a log with no forcectl code.
//!
//! Each sample of a forcectl [`Channel`] becomes one message on each of the
//! topics of its group, written one after the other with the same time:
//!
//! | channel       | topic                    | type                               | fields                                |
//! |---------------|--------------------------|------------------------------------|---------------------------------------|
//! | `/force`      | `/force/measured`        | `geometry_msgs/msg/WrenchStamped`  | measured force, N, N m, in `tool0`    |
//! |               | `/force/reference`       | `geometry_msgs/msg/WrenchStamped`  | reference force, N, N m, in `tool0`   |
//! |               | `/force/status`          | `forcectl_msgs/msg/ForceStatus`    | axis counts, conditioned force, fault |
//! | `/joints`     | `/joint_states`          | `sensor_msgs/msg/JointState`       | link side: q (rad), dq/dt (rad/s)     |
//! |               | `/joint_states/motor`    | `sensor_msgs/msg/JointState`       | motor side θ, dθ/dt, link-side units  |
//! |               | `/joint_states/command`  | `sensor_msgs/msg/JointState`       | commanded q_d (rad)                   |
//! | `/pose`       | `/tcp_pose`              | `geometry_msgs/msg/PoseStamped`    | TCP pose, m, in `base_link`           |
//! |               | `/tcp_pose/setpoint`     | `geometry_msgs/msg/PointStamped`   | path set-point, m, in `base_link`     |
//! |               | `/tcp_pose/commanded`    | `geometry_msgs/msg/PointStamped`   | commanded position, m, in `base_link` |
//! | `/controller` | `/controller`            | `forcectl_msgs/msg/ControllerState`| the [`ControllerSample`]              |
//! | `/events`     | `/events`                | `forcectl_msgs/msg/Event`          | the [`Event`]                         |
//!
//! Conventions of REP 103: SI units (m, rad, N, N m, s), right-handed frames,
//! quaternions `x y z w`. The base frame is [`BASE_FRAME`], the tool frame
//! [`TOOL_FRAME`] (the names ROS-Industrial robot descriptions use); joint
//! states carry an empty frame id and the joint names [`JOINT_NAMES`].
//! `header.stamp` is the sample's time (the MCAP `log_time` too).
//!
//! A wrench has six components and a force task one to six axes: the axes
//! are the first components in the order `Fx Fy Fz Mx My Mz`, the others are
//! written as 0, and `/force/status` says how many belong to the task, so a
//! log reads back exactly as it was written.

use std::collections::BTreeSet;

use crate::schema::{
    Axes, Channel, ControllerSample, Event, EventKind, ForceSample, JointSample, LogMessage, MAX_AXES,
};
use crate::schema::{PoseSample, Quaternion, Vector3};

/// Message encoding of every channel of a `ros2` log.
pub const MESSAGE_ENCODING: &str = "cdr";
/// Schema encoding of every channel of a `ros2` log.
pub const SCHEMA_ENCODING: &str = "ros2msg";
/// MCAP profile of a `ros2` log (what ROS 2 tools check for).
pub const PROFILE: &str = "ros2";
/// Frame id of the robot's base: poses and points are given in it.
pub const BASE_FRAME: &str = "base_link";
/// Frame id of the tool flange: wrenches, the force status and the
/// controller state are given in it.
pub const TOOL_FRAME: &str = "tool0";
/// Names of the joints in `sensor_msgs/msg/JointState`, in the order of the
/// axes of a [`JointSample`].
pub const JOINT_NAMES: [&str; MAX_AXES] = ["joint_1", "joint_2", "joint_3", "joint_4", "joint_5", "joint_6"];

/// The `.msg` files, by the package resource name rosbag2 writes after
/// `MSG: ` (`package/Type`).
const DEFINITIONS: [(&str, &str); 14] = [
    ("builtin_interfaces/Time", include_str!("../msg/builtin_interfaces/Time.msg")),
    ("std_msgs/Header", include_str!("../msg/std_msgs/Header.msg")),
    ("geometry_msgs/Vector3", include_str!("../msg/geometry_msgs/Vector3.msg")),
    ("geometry_msgs/Wrench", include_str!("../msg/geometry_msgs/Wrench.msg")),
    ("geometry_msgs/WrenchStamped", include_str!("../msg/geometry_msgs/WrenchStamped.msg")),
    ("geometry_msgs/Point", include_str!("../msg/geometry_msgs/Point.msg")),
    ("geometry_msgs/Quaternion", include_str!("../msg/geometry_msgs/Quaternion.msg")),
    ("geometry_msgs/Pose", include_str!("../msg/geometry_msgs/Pose.msg")),
    ("geometry_msgs/PoseStamped", include_str!("../msg/geometry_msgs/PoseStamped.msg")),
    ("geometry_msgs/PointStamped", include_str!("../msg/geometry_msgs/PointStamped.msg")),
    ("sensor_msgs/JointState", include_str!("../msg/sensor_msgs/JointState.msg")),
    ("forcectl_msgs/ForceStatus", include_str!("../msg/forcectl_msgs/ForceStatus.msg")),
    ("forcectl_msgs/ControllerState", include_str!("../msg/forcectl_msgs/ControllerState.msg")),
    ("forcectl_msgs/Event", include_str!("../msg/forcectl_msgs/Event.msg")),
];

const PRIMITIVES: [&str; 14] = [
    "bool", "byte", "char", "float32", "float64", "int8", "uint8", "int16", "uint16", "int32", "uint32", "int64",
    "uint64", "string",
];

/// `package/Type` of `package/msg/Type` or `package/Type`.
fn resource(name: &str) -> Option<(&str, &str)> {
    let (package, rest) = name.split_once('/')?;
    let ty = rest.strip_prefix("msg/").unwrap_or(rest);
    Some((package, ty))
}

/// The `.msg` text of a type given as `package/Type` or `package/msg/Type`.
fn msg_text(name: &str) -> Option<&'static str> {
    let (package, ty) = resource(name)?;
    DEFINITIONS.iter().find(|(n, _)| resource(n) == Some((package, ty))).map(|(_, text)| *text)
}

/// The types a `.msg` text refers to, as rosbag2 finds them: the first word
/// of every field line that is not a primitive, qualified with `package`
/// when it has no package of its own; sorted.
fn dependencies(text: &str, package: &str) -> BTreeSet<String> {
    let mut deps = BTreeSet::new();
    for line in text.lines() {
        let line = line.trim_start();
        let end = line.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_' || c == '/')).unwrap_or(line.len());
        let (ty, rest) = line.split_at(end);
        let rest = match rest.strip_prefix('[') {
            Some(r) => r.split_once(']').map_or("", |(_, after)| after),
            None => rest,
        };
        if ty.is_empty() || !rest.starts_with(char::is_whitespace) || PRIMITIVES.contains(&ty) {
            continue;
        }
        deps.insert(if ty.contains('/') { ty.to_owned() } else { format!("{package}/{ty}") });
    }
    deps
}

/// The full `ros2msg` definition of `root` (`package/msg/Type`): its `.msg`
/// text, then every type it depends on, directly or not, each once, depth
/// first in sorted order, each preceded by a line of 80 `=` and a line
/// `MSG: package/Type`, as rosbag2's MCAP storage writes a schema.
///
/// `None` for a type this crate has no definition of.
pub fn definition(root: &str) -> Option<String> {
    fn append(name: &str, seen: &mut BTreeSet<String>, out: &mut String) -> Option<()> {
        let text = msg_text(name)?;
        out.push_str(text);
        let (package, _) = resource(name)?;
        for dep in dependencies(text, package) {
            if seen.insert(dep.clone()) {
                out.push('\n');
                out.push_str(&"=".repeat(80));
                out.push_str("\nMSG: ");
                out.push_str(&dep);
                out.push('\n');
                append(&dep, seen, out)?;
            }
        }
        Some(())
    }
    let mut out = String::new();
    append(root, &mut BTreeSet::new(), &mut out)?;
    Some(out)
}

/// A topic of a `ros2` log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Ros2Topic {
    /// `/force/measured`: the measured wrench.
    ForceMeasured,
    /// `/force/reference`: the reference wrench.
    ForceReference,
    /// `/force/status`: axis counts, conditioned force, sensor fault.
    ForceStatus,
    /// `/joint_states`: link-side positions and velocities.
    JointStates,
    /// `/joint_states/motor`: motor-side positions and velocities.
    MotorStates,
    /// `/joint_states/command`: commanded joint positions.
    JointCommand,
    /// `/tcp_pose`: the measured TCP pose.
    TcpPose,
    /// `/tcp_pose/setpoint`: the path set-point.
    TcpSetpoint,
    /// `/tcp_pose/commanded`: the commanded TCP position.
    TcpCommanded,
    /// `/controller`: the controller's state.
    Controller,
    /// `/events`: phase changes, faults, messages.
    Events,
}

impl Ros2Topic {
    /// Number of topics.
    pub const COUNT: usize = 11;

    /// Every topic, in the order their channel ids are assigned in a file.
    pub const ALL: [Ros2Topic; Ros2Topic::COUNT] = [
        Ros2Topic::ForceMeasured,
        Ros2Topic::ForceReference,
        Ros2Topic::ForceStatus,
        Ros2Topic::TcpPose,
        Ros2Topic::TcpSetpoint,
        Ros2Topic::TcpCommanded,
        Ros2Topic::JointStates,
        Ros2Topic::MotorStates,
        Ros2Topic::JointCommand,
        Ros2Topic::Controller,
        Ros2Topic::Events,
    ];

    /// The MCAP topic.
    pub const fn topic(self) -> &'static str {
        match self {
            Ros2Topic::ForceMeasured => "/force/measured",
            Ros2Topic::ForceReference => "/force/reference",
            Ros2Topic::ForceStatus => "/force/status",
            Ros2Topic::JointStates => "/joint_states",
            Ros2Topic::MotorStates => "/joint_states/motor",
            Ros2Topic::JointCommand => "/joint_states/command",
            Ros2Topic::TcpPose => "/tcp_pose",
            Ros2Topic::TcpSetpoint => "/tcp_pose/setpoint",
            Ros2Topic::TcpCommanded => "/tcp_pose/commanded",
            Ros2Topic::Controller => "/controller",
            Ros2Topic::Events => "/events",
        }
    }

    /// The message type, e.g. `geometry_msgs/msg/WrenchStamped` (the schema's name).
    pub const fn schema_name(self) -> &'static str {
        match self {
            Ros2Topic::ForceMeasured | Ros2Topic::ForceReference => "geometry_msgs/msg/WrenchStamped",
            Ros2Topic::ForceStatus => "forcectl_msgs/msg/ForceStatus",
            Ros2Topic::JointStates | Ros2Topic::MotorStates | Ros2Topic::JointCommand => "sensor_msgs/msg/JointState",
            Ros2Topic::TcpPose => "geometry_msgs/msg/PoseStamped",
            Ros2Topic::TcpSetpoint | Ros2Topic::TcpCommanded => "geometry_msgs/msg/PointStamped",
            Ros2Topic::Controller => "forcectl_msgs/msg/ControllerState",
            Ros2Topic::Events => "forcectl_msgs/msg/Event",
        }
    }

    /// The forcectl channel whose samples this topic carries (part of).
    pub const fn channel(self) -> Channel {
        match self {
            Ros2Topic::ForceMeasured | Ros2Topic::ForceReference | Ros2Topic::ForceStatus => Channel::Force,
            Ros2Topic::JointStates | Ros2Topic::MotorStates | Ros2Topic::JointCommand => Channel::Joints,
            Ros2Topic::TcpPose | Ros2Topic::TcpSetpoint | Ros2Topic::TcpCommanded => Channel::Pose,
            Ros2Topic::Controller => Channel::Controller,
            Ros2Topic::Events => Channel::Events,
        }
    }

    /// The topics a sample of `channel` is written on, in the order they are written.
    pub const fn of(channel: Channel) -> &'static [Ros2Topic] {
        match channel {
            Channel::Force => &[Ros2Topic::ForceMeasured, Ros2Topic::ForceReference, Ros2Topic::ForceStatus],
            Channel::Pose => &[Ros2Topic::TcpPose, Ros2Topic::TcpSetpoint, Ros2Topic::TcpCommanded],
            Channel::Joints => &[Ros2Topic::JointStates, Ros2Topic::MotorStates, Ros2Topic::JointCommand],
            Channel::Controller => &[Ros2Topic::Controller],
            Channel::Events => &[Ros2Topic::Events],
        }
    }

    /// The topic with this name, if it is one of ours.
    pub fn from_topic(topic: &str) -> Option<Ros2Topic> {
        Ros2Topic::ALL.into_iter().find(|t| t.topic() == topic)
    }

    /// Position of the topic in [`Ros2Topic::ALL`].
    pub(crate) fn index(self) -> usize {
        Ros2Topic::ALL.iter().position(|&t| t == self).unwrap_or(0)
    }

    /// Position of the topic in its channel's group ([`Ros2Topic::of`]).
    fn part(self) -> usize {
        Ros2Topic::of(self.channel()).iter().position(|&t| t == self).unwrap_or(0)
    }
}

/// The largest time a ROS 2 stamp holds (`int32` seconds), ns.
pub const MAX_STAMP_NS: u64 = i32::MAX as u64 * 1_000_000_000 + 999_999_999;

/// Little-endian CDR (XCDR1, as ROS 2 middleware writes it) into a buffer.
struct CdrWriter<'a> {
    buf: &'a mut Vec<u8>,
}

impl<'a> CdrWriter<'a> {
    /// Starts a message: the 4-byte encapsulation header (CDR, little endian).
    fn new(buf: &'a mut Vec<u8>) -> Self {
        buf.clear();
        buf.extend_from_slice(&[0, 1, 0, 0]);
        CdrWriter { buf }
    }

    /// Pads to a multiple of `n` bytes from the end of the encapsulation header.
    fn align(&mut self, n: usize) {
        while !(self.buf.len() - 4).is_multiple_of(n) {
            self.buf.push(0);
        }
    }

    fn u8(&mut self, v: u8) {
        self.buf.push(v);
    }

    fn bool(&mut self, v: bool) {
        self.buf.push(u8::from(v));
    }

    fn u32(&mut self, v: u32) {
        self.align(4);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn f64(&mut self, v: f64) {
        self.align(8);
        self.buf.extend_from_slice(&v.to_le_bytes());
    }

    fn string(&mut self, s: &str) {
        self.u32(s.len() as u32 + 1);
        self.buf.extend_from_slice(s.as_bytes());
        self.buf.push(0);
    }

    fn f64s(&mut self, v: &[f64]) {
        self.u32(v.len() as u32);
        for &x in v {
            self.f64(x);
        }
    }

    fn header(&mut self, time_ns: u64, frame_id: &str) {
        // Checked against MAX_STAMP_NS by the writer before any encoding.
        self.u32((time_ns / 1_000_000_000) as u32);
        self.u32((time_ns % 1_000_000_000) as u32);
        self.string(frame_id);
    }

    fn vector3(&mut self, v: &Vector3) {
        for x in [v.x, v.y, v.z] {
            self.f64(x);
        }
    }

    /// `names` joint names, then the arrays.
    fn joint_state(&mut self, time_ns: u64, position: &Axes, velocity: &Axes) {
        self.header(time_ns, "");
        let n = position.len().max(velocity.len());
        self.u32(n as u32);
        for name in &JOINT_NAMES[..n] {
            self.string(name);
        }
        self.f64s(position);
        self.f64s(velocity);
        self.f64s(&[]);
    }

    fn wrench(&mut self, time_ns: u64, axes: &Axes) {
        self.header(time_ns, TOOL_FRAME);
        let mut w = [0.0; MAX_AXES];
        w[..axes.len()].copy_from_slice(axes);
        for x in w {
            self.f64(x);
        }
    }
}

/// A sample of any channel, borrowed, as the writer encodes it.
#[derive(Debug, Clone, Copy, serde::Serialize)]
#[serde(untagged)]
pub(crate) enum SampleRef<'a> {
    Force(&'a ForceSample),
    Pose(&'a PoseSample),
    Joints(&'a JointSample),
    Controller(&'a ControllerSample),
    Event(&'a Event),
}

/// Encodes the part of `sample` that goes on `topic` (one of
/// [`Ros2Topic::of`] its channel) into `buf`, replacing its content.
pub(crate) fn encode(topic: Ros2Topic, time_ns: u64, sample: SampleRef<'_>, buf: &mut Vec<u8>) {
    let mut w = CdrWriter::new(buf);
    match (topic, sample) {
        (Ros2Topic::ForceMeasured, SampleRef::Force(f)) => w.wrench(time_ns, &f.measured),
        (Ros2Topic::ForceReference, SampleRef::Force(f)) => w.wrench(time_ns, &f.reference),
        (Ros2Topic::ForceStatus, SampleRef::Force(f)) => {
            w.header(time_ns, TOOL_FRAME);
            w.u8(f.measured.len() as u8);
            w.u8(f.reference.len() as u8);
            w.f64s(&f.conditioned);
            w.bool(f.sensor_fault);
        }
        (Ros2Topic::JointStates, SampleRef::Joints(j)) => w.joint_state(time_ns, &j.q, &j.dq),
        (Ros2Topic::MotorStates, SampleRef::Joints(j)) => w.joint_state(time_ns, &j.theta, &j.dtheta),
        (Ros2Topic::JointCommand, SampleRef::Joints(j)) => w.joint_state(time_ns, &j.q_d, &Axes::new()),
        (Ros2Topic::TcpPose, SampleRef::Pose(p)) => {
            w.header(time_ns, BASE_FRAME);
            w.vector3(&p.position);
            let q = p.orientation;
            for x in [q.x, q.y, q.z, q.w] {
                w.f64(x);
            }
        }
        (Ros2Topic::TcpSetpoint, SampleRef::Pose(p)) => {
            w.header(time_ns, BASE_FRAME);
            w.vector3(&p.setpoint);
        }
        (Ros2Topic::TcpCommanded, SampleRef::Pose(p)) => {
            w.header(time_ns, BASE_FRAME);
            w.vector3(&p.commanded);
        }
        (Ros2Topic::Controller, SampleRef::Controller(c)) => {
            w.header(time_ns, TOOL_FRAME);
            for v in [&c.u, &c.force_error, &c.k_se, &c.k_se_cov, &c.k_f] {
                w.f64s(v);
            }
            w.f64(c.lambda);
            w.bool(c.estimator_updating);
            w.bool(c.guard_fault);
            w.bool(c.sensor_fault);
        }
        (Ros2Topic::Events, SampleRef::Event(e)) => {
            w.header(time_ns, "");
            w.u8(match e.kind {
                EventKind::Phase => 0,
                EventKind::Fault => 1,
                EventKind::Message => 2,
            });
            w.string(&e.text);
        }
        // The writer only pairs a sample with the topics of its channel.
        _ => {}
    }
}

/// Why a CDR message does not decode.
pub(crate) type CdrError = &'static str;

/// Reads little-endian CDR, bounds-checked.
struct CdrReader<'a> {
    data: &'a [u8],
    pos: usize,
}

impl<'a> CdrReader<'a> {
    fn new(data: &'a [u8]) -> Result<Self, CdrError> {
        match data {
            [0, 1, _, _, ..] => Ok(CdrReader { data: &data[4..], pos: 0 }),
            [0, 0, _, _, ..] => Err("big-endian CDR is not supported"),
            _ => Err("no CDR encapsulation header"),
        }
    }

    fn take(&mut self, n: usize, align: usize) -> Result<&'a [u8], CdrError> {
        let start = self.pos.next_multiple_of(align);
        let end = start.checked_add(n).filter(|&e| e <= self.data.len()).ok_or("message ends early")?;
        self.pos = end;
        Ok(&self.data[start..end])
    }

    fn u8(&mut self) -> Result<u8, CdrError> {
        Ok(self.take(1, 1)?[0])
    }

    fn bool(&mut self) -> Result<bool, CdrError> {
        match self.u8()? {
            0 => Ok(false),
            1 => Ok(true),
            _ => Err("a bool is neither 0 nor 1"),
        }
    }

    fn u32(&mut self) -> Result<u32, CdrError> {
        let b = self.take(4, 4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn f64(&mut self) -> Result<f64, CdrError> {
        let b = self.take(8, 8)?;
        Ok(f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
    }

    fn string(&mut self) -> Result<&'a str, CdrError> {
        let n = self.u32()? as usize;
        let b = self.take(n, 1)?;
        let (last, text) = b.split_last().ok_or("a string has no terminating NUL")?;
        if *last != 0 {
            return Err("a string has no terminating NUL");
        }
        std::str::from_utf8(text).map_err(|_| "a string is not UTF-8")
    }

    fn axes(&mut self) -> Result<Axes, CdrError> {
        let n = self.u32()? as usize;
        if n > MAX_AXES {
            return Err("an array has more than 6 elements");
        }
        (0..n).map(|_| self.f64()).collect()
    }

    fn header(&mut self) -> Result<(), CdrError> {
        self.u32()?;
        self.u32()?;
        self.string()?;
        Ok(())
    }

    fn vector3(&mut self) -> Result<Vector3, CdrError> {
        Ok(Vector3 { x: self.f64()?, y: self.f64()?, z: self.f64()? })
    }

    fn wrench(&mut self) -> Result<[f64; MAX_AXES], CdrError> {
        self.header()?;
        let mut w = [0.0; MAX_AXES];
        for x in &mut w {
            *x = self.f64()?;
        }
        Ok(w)
    }

    /// Position and velocity of a `JointState` (names and effort skipped).
    fn joint_state(&mut self) -> Result<(Axes, Axes), CdrError> {
        self.header()?;
        let names = self.u32()?;
        for _ in 0..names.min(MAX_AXES as u32 + 1) {
            self.string()?;
        }
        if names as usize > MAX_AXES {
            return Err("a JointState has more than 6 joints");
        }
        let position = self.axes()?;
        let velocity = self.axes()?;
        self.axes()?;
        Ok((position, velocity))
    }
}

/// A decoded message of one topic: a part of a sample.
#[derive(Debug, Clone)]
enum Part {
    Wrench([f64; MAX_AXES]),
    ForceStatus { measured: usize, reference: usize, conditioned: Axes, sensor_fault: bool },
    Joints(Axes, Axes),
    Pose(Vector3, Quaternion),
    Point(Vector3),
    Sample(LogMessage),
}

fn decode(topic: Ros2Topic, data: &[u8]) -> Result<Part, CdrError> {
    let mut r = CdrReader::new(data)?;
    Ok(match topic {
        Ros2Topic::ForceMeasured | Ros2Topic::ForceReference => Part::Wrench(r.wrench()?),
        Ros2Topic::ForceStatus => {
            r.header()?;
            let measured = usize::from(r.u8()?);
            let reference = usize::from(r.u8()?);
            if measured > MAX_AXES || reference > MAX_AXES {
                return Err("an axis count is more than 6");
            }
            Part::ForceStatus { measured, reference, conditioned: r.axes()?, sensor_fault: r.bool()? }
        }
        Ros2Topic::JointStates | Ros2Topic::MotorStates | Ros2Topic::JointCommand => {
            let (p, v) = r.joint_state()?;
            Part::Joints(p, v)
        }
        Ros2Topic::TcpPose => {
            r.header()?;
            let position = r.vector3()?;
            let orientation = Quaternion { x: r.f64()?, y: r.f64()?, z: r.f64()?, w: r.f64()? };
            Part::Pose(position, orientation)
        }
        Ros2Topic::TcpSetpoint | Ros2Topic::TcpCommanded => {
            r.header()?;
            Part::Point(r.vector3()?)
        }
        Ros2Topic::Controller => {
            r.header()?;
            Part::Sample(LogMessage::Controller(ControllerSample {
                u: r.axes()?,
                force_error: r.axes()?,
                k_se: r.axes()?,
                k_se_cov: r.axes()?,
                k_f: r.axes()?,
                lambda: r.f64()?,
                estimator_updating: r.bool()?,
                guard_fault: r.bool()?,
                sensor_fault: r.bool()?,
            }))
        }
        Ros2Topic::Events => {
            r.header()?;
            let kind = match r.u8()? {
                0 => EventKind::Phase,
                1 => EventKind::Fault,
                2 => EventKind::Message,
                _ => return Err("an event kind is not PHASE, FAULT or MESSAGE"),
            };
            Part::Sample(LogMessage::Event(Event { kind, text: r.string()?.to_owned().into() }))
        }
    })
}

/// Builds a sample from the parts of its group, in the order of [`Ros2Topic::of`].
fn assemble(parts: Vec<Part>) -> Result<LogMessage, CdrError> {
    let first = |w: [f64; MAX_AXES], n: usize| -> Axes { w[..n].iter().copied().collect() };
    Ok(match <[Part; 3]>::try_from(parts) {
        Ok(
            [Part::Wrench(m), Part::Wrench(r), Part::ForceStatus { measured, reference, conditioned, sensor_fault }],
        ) => LogMessage::Force(ForceSample {
            measured: first(m, measured),
            reference: first(r, reference),
            conditioned,
            sensor_fault,
        }),
        Ok([Part::Joints(q, dq), Part::Joints(theta, dtheta), Part::Joints(q_d, _)]) => {
            LogMessage::Joints(JointSample { q, q_d, theta, dq, dtheta })
        }
        Ok([Part::Pose(position, orientation), Part::Point(setpoint), Part::Point(commanded)]) => {
            LogMessage::Pose(PoseSample { position, orientation, setpoint, commanded })
        }
        Ok(_) => return Err("the parts of a sample do not fit together"),
        Err(mut one) if one.len() == 1 => match one.pop() {
            Some(Part::Sample(m)) => m,
            _ => return Err("the parts of a sample do not fit together"),
        },
        Err(_) => return Err("the parts of a sample do not fit together"),
    })
}

/// A group of messages being collected into a sample.
#[derive(Debug)]
struct Pending {
    log_time_ns: u64,
    sequence: u32,
    parts: Vec<Part>,
}

/// Collects the messages of a `ros2` log into forcectl samples.
#[derive(Debug, Default)]
pub(crate) struct Assembler {
    pending: [Option<Pending>; Channel::COUNT],
}

/// A complete sample: channel, log time, publish time, sequence, message.
pub(crate) type Assembled = (u64, u64, u32, LogMessage);

impl Assembler {
    /// Takes the message of one topic; returns the sample once its group is complete.
    pub(crate) fn feed(
        &mut self,
        topic: Ros2Topic,
        log_time_ns: u64,
        publish_time_ns: u64,
        sequence: u32,
        data: &[u8],
    ) -> Result<Option<Assembled>, CdrError> {
        let part = decode(topic, data)?;
        let slot = &mut self.pending[topic.channel().index()];
        let index = topic.part();
        if index == 0 {
            if slot.is_some() {
                return Err("the previous sample of this channel is incomplete");
            }
            *slot = Some(Pending { log_time_ns, sequence, parts: Vec::with_capacity(3) });
        }
        let group = slot.as_mut().ok_or("the first message of this sample is missing")?;
        if group.parts.len() != index || group.log_time_ns != log_time_ns || group.sequence != sequence {
            return Err("a message of this sample is missing or out of order");
        }
        group.parts.push(part);
        if index + 1 < Ros2Topic::of(topic.channel()).len() {
            return Ok(None);
        }
        let group = slot.take().ok_or("the first message of this sample is missing")?;
        Ok(Some((group.log_time_ns, publish_time_ns, group.sequence, assemble(group.parts)?)))
    }

    /// True if a sample is still waiting for messages of its group.
    pub(crate) fn is_pending(&self) -> bool {
        self.pending.iter().any(Option::is_some)
    }
}
