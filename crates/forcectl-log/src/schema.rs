//! The channels of a forcectl log, their message types and their JSON Schemas.
//!
//! One MCAP channel per signal group. Messages are JSON objects (message
//! encoding `json`), each channel declares a JSON Schema (schema encoding
//! `jsonschema`, draft 2020-12) whose field descriptions carry the units, so
//! the official `mcap` readers and Foxglove decode a log without project code.
//!
//! | topic         | schema                | Rust type            |
//! |---------------|-----------------------|----------------------|
//! | `/force`      | `forcectl.Force`      | [`ForceSample`]      |
//! | `/pose`       | `forcectl.Pose`       | [`PoseSample`]       |
//! | `/joints`     | `forcectl.Joints`     | [`JointSample`]      |
//! | `/controller` | `forcectl.Controller` | [`ControllerSample`] |
//! | `/events`     | `forcectl.Event`      | [`Event`]            |
//!
//! Time is not a field of the messages: every MCAP message carries its
//! `log_time` and `publish_time` in nanoseconds of simulated (or real) time,
//! and both are the instant the sample belongs to.
//!
//! Per-axis quantities are [`Axes`]: up to [`MAX_AXES`] values inline, no
//! heap, written as a JSON array of their length (an empty array means "not
//! measured"). JSON has no NaN or infinity: a non-finite value is written as
//! `null` (the schemas allow it) and read back as NaN, so a sensor fault that
//! produced NaN stays visible in the log.

use std::borrow::Cow;

use arrayvec::ArrayVec;
use serde::{Deserialize, Deserializer, Serialize};
use serde_json::{Value, json};

/// The most axes (joints or Cartesian directions) a message holds: a 6-axis
/// arm, or a full wrench `[Fx, Fy, Fz, Mx, My, Mz]`.
pub const MAX_AXES: usize = 6;

/// Per-axis values, `0..=MAX_AXES` of them, stored inline.
///
/// Build one from a slice (`Axes::try_from(&v[..])`, which fails for more than
/// [`MAX_AXES`] values), from a full array (`Axes::from([0.0; 6])`), or by
/// `push`/`extend`.
pub type Axes = ArrayVec<f64, MAX_AXES>;

/// Message encoding of every channel.
pub const MESSAGE_ENCODING: &str = "json";
/// Schema encoding of every channel.
pub const SCHEMA_ENCODING: &str = "jsonschema";

/// A channel of a forcectl log: one signal group.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Channel {
    /// `/force`: measured, reference and conditioned force ([`ForceSample`]).
    Force,
    /// `/pose`: tool pose, path set-point, commanded position ([`PoseSample`]).
    Pose,
    /// `/joints`: joint and motor positions and velocities ([`JointSample`]).
    Joints,
    /// `/controller`: law output, stiffness estimate, gains ([`ControllerSample`]).
    Controller,
    /// `/events`: phase changes, faults, messages ([`Event`]).
    Events,
}

impl Channel {
    /// Number of channels.
    pub const COUNT: usize = 5;

    /// Every channel, in the order their ids are assigned in a file.
    pub const ALL: [Channel; Channel::COUNT] =
        [Channel::Force, Channel::Pose, Channel::Joints, Channel::Controller, Channel::Events];

    /// The MCAP topic, e.g. `/force`.
    pub const fn topic(self) -> &'static str {
        match self {
            Channel::Force => "/force",
            Channel::Pose => "/pose",
            Channel::Joints => "/joints",
            Channel::Controller => "/controller",
            Channel::Events => "/events",
        }
    }

    /// The schema's name, e.g. `forcectl.Force`.
    pub const fn schema_name(self) -> &'static str {
        match self {
            Channel::Force => "forcectl.Force",
            Channel::Pose => "forcectl.Pose",
            Channel::Joints => "forcectl.Joints",
            Channel::Controller => "forcectl.Controller",
            Channel::Events => "forcectl.Event",
        }
    }

    /// The channel with this topic, if it is one of ours.
    pub fn from_topic(topic: &str) -> Option<Channel> {
        Channel::ALL.into_iter().find(|c| c.topic() == topic)
    }

    /// Position of the channel in [`Channel::ALL`].
    pub const fn index(self) -> usize {
        self as usize
    }

    /// The channel's JSON Schema document.
    ///
    /// Every property is required, no other property is allowed, and every
    /// description states the unit.
    pub fn schema(self) -> Value {
        match self {
            Channel::Force => object(
                self,
                "Force at the tool: measured, reference and conditioned, per axis of the force task.",
                &[
                    (
                        "measured",
                        axes(
                            "Measured force per axis, N (forces) and N m (torques); a wrench is ordered \
                             Fx, Fy, Fz, Mx, My, Mz in the tool frame.",
                        ),
                    ),
                    ("reference", axes("Reference force per axis, N / N m, same order as measured.")),
                    (
                        "conditioned",
                        axes(
                            "Force after conditioning (offset, gravity compensation, filtering) as the force \
                             law sees it, N / N m.",
                        ),
                    ),
                    ("sensor_fault", boolean("True while the force sensor reports a fault or implausible data.")),
                ],
            ),
            Channel::Pose => object(
                self,
                "Tool centre point pose, the path set-point and the commanded position, in the base frame.",
                &[
                    ("position", vector3("Measured TCP position, m.")),
                    ("orientation", quaternion("Measured TCP orientation, unit quaternion (dimensionless).")),
                    ("setpoint", vector3("Path set-point of the TCP from the task program, m.")),
                    (
                        "commanded",
                        vector3(
                            "TCP position commanded to the robot's motion controller (set-point + force correction), m.",
                        ),
                    ),
                ],
            ),
            Channel::Joints => object(
                self,
                "Joint-space state of the arm; an empty array means the quantity is not measured.",
                &[
                    ("q", axes("Link-side joint positions q, rad.")),
                    ("q_d", axes("Commanded joint positions q_d, rad.")),
                    (
                        "theta",
                        axes("Motor-side positions theta referred to the link side through the gear ratio, rad."),
                    ),
                    ("dq", axes("Link-side joint velocities dq/dt, rad/s.")),
                    ("dtheta", axes("Motor-side velocities dtheta/dt referred to the link side, rad/s.")),
                ],
            ),
            Channel::Controller => object(
                self,
                "State of the outer force loop and its stiffness adaptation, per axis of the force task.",
                &[
                    (
                        "u",
                        axes(
                            "Force-law output per axis: a position correction in m (rad for joint axes) for a \
                             position inner loop, a velocity in m/s (rad/s) for a velocity inner loop.",
                        ),
                    ),
                    ("force_error", axes("Force error e = f_ref - f per axis, N / N m.")),
                    ("k_se", axes("Estimated stiffness of sensor and environment K_se per axis, N/m (N m/rad).")),
                    (
                        "k_se_cov",
                        axes("Covariance of the K_se estimate per axis (diagonal of the RLS covariance), (N/m)^2."),
                    ),
                    ("k_f", axes("Force gain K_f per axis, in the force law's units (m/N for a position inner loop).")),
                    (
                        "lambda",
                        number("Forgetting factor lambda of the RLS estimator, dimensionless, 0 < lambda <= 1."),
                    ),
                    ("estimator_updating", boolean("True while the stiffness estimator updates its estimate.")),
                    ("guard_fault", boolean("True while a guard limit (speed, deviation, force stop) is tripped.")),
                    ("sensor_fault", boolean("True while the controller treats the force sensor as faulty.")),
                ],
            ),
            Channel::Events => object(
                self,
                "Something that happened at one instant: a phase change, a fault or a message.",
                &[
                    (
                        "kind",
                        json!({
                            "type": "string",
                            "enum": ["phase", "fault", "message"],
                            "description": "phase: the task entered the phase named in text; fault: a fault was \
                                            raised; message: anything else worth a line in the log.",
                        }),
                    ),
                    (
                        "text",
                        json!({
                            "type": "string",
                            "description": "The phase name (approach, contact, impact, tracking, depart, ...) or \
                                            the fault or message text.",
                        }),
                    ),
                ],
            ),
        }
    }
}

/// A JSON Schema object with every property required and none other allowed.
fn object(channel: Channel, description: &str, properties: &[(&str, Value)]) -> Value {
    let props: serde_json::Map<String, Value> =
        properties.iter().map(|(name, schema)| ((*name).to_owned(), schema.clone())).collect();
    let required: Vec<&str> = properties.iter().map(|(name, _)| *name).collect();
    json!({
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "title": channel.schema_name(),
        "description": description,
        "type": "object",
        "properties": props,
        "required": required,
        "additionalProperties": false,
    })
}

/// A real number, or `null` for a non-finite value.
fn number(description: &str) -> Value {
    json!({ "type": ["number", "null"], "description": description })
}

fn boolean(description: &str) -> Value {
    json!({ "type": "boolean", "description": description })
}

fn axes(description: &str) -> Value {
    json!({
        "type": "array",
        "items": { "type": ["number", "null"] },
        "maxItems": MAX_AXES,
        "description": description,
    })
}

fn vector3(description: &str) -> Value {
    let coord = |axis: &str| number(&format!("{axis} coordinate, m."));
    json!({
        "type": "object",
        "properties": { "x": coord("x"), "y": coord("y"), "z": coord("z") },
        "required": ["x", "y", "z"],
        "additionalProperties": false,
        "description": description,
    })
}

fn quaternion(description: &str) -> Value {
    json!({
        "type": "object",
        "properties": {
            "x": number("Vector part, x (i) component."),
            "y": number("Vector part, y (j) component."),
            "z": number("Vector part, z (k) component."),
            "w": number("Scalar part."),
        },
        "required": ["x", "y", "z", "w"],
        "additionalProperties": false,
        "description": description,
    })
}

/// Reads a number written by serde_json, where `null` stands for a
/// non-finite value: `null` becomes NaN.
fn de_real<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
    Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::NAN))
}

/// [`de_real`] for every element of an [`Axes`]; more than [`MAX_AXES`]
/// elements is an error.
fn de_axes<'de, D: Deserializer<'de>>(d: D) -> Result<Axes, D::Error> {
    let values = ArrayVec::<Option<f64>, MAX_AXES>::deserialize(d)?;
    Ok(values.into_iter().map(|v| v.unwrap_or(f64::NAN)).collect())
}

/// A point or displacement in 3-D space, m.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Vector3 {
    /// x coordinate, m.
    #[serde(deserialize_with = "de_real")]
    pub x: f64,
    /// y coordinate, m.
    #[serde(deserialize_with = "de_real")]
    pub y: f64,
    /// z coordinate, m.
    #[serde(deserialize_with = "de_real")]
    pub z: f64,
}

impl From<[f64; 3]> for Vector3 {
    fn from([x, y, z]: [f64; 3]) -> Self {
        Vector3 { x, y, z }
    }
}

/// An orientation as a unit quaternion `w + x i + y j + z k` (field names
/// as Foxglove's schemas spell them, so the order cannot be mistaken).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Quaternion {
    /// Vector part, i component.
    #[serde(deserialize_with = "de_real")]
    pub x: f64,
    /// Vector part, j component.
    #[serde(deserialize_with = "de_real")]
    pub y: f64,
    /// Vector part, k component.
    #[serde(deserialize_with = "de_real")]
    pub z: f64,
    /// Scalar part.
    #[serde(deserialize_with = "de_real")]
    pub w: f64,
}

impl Quaternion {
    /// No rotation.
    pub const IDENTITY: Quaternion = Quaternion { x: 0.0, y: 0.0, z: 0.0, w: 1.0 };
}

impl Default for Quaternion {
    /// The identity, not the (invalid) zero quaternion.
    fn default() -> Self {
        Quaternion::IDENTITY
    }
}

/// `/force`: the force at the tool, per axis of the force task.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForceSample {
    /// Measured force, N (forces) and N m (torques); a wrench is ordered
    /// `Fx, Fy, Fz, Mx, My, Mz` in the tool frame.
    #[serde(deserialize_with = "de_axes")]
    pub measured: Axes,
    /// Reference force, same axes and units.
    #[serde(deserialize_with = "de_axes")]
    pub reference: Axes,
    /// Force after conditioning (offset, gravity compensation, filtering),
    /// as the force law sees it.
    #[serde(deserialize_with = "de_axes")]
    pub conditioned: Axes,
    /// The sensor reports a fault or implausible data.
    pub sensor_fault: bool,
}

/// `/pose`: the tool centre point, its path set-point and the commanded
/// position, in the base frame.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PoseSample {
    /// Measured TCP position, m.
    pub position: Vector3,
    /// Measured TCP orientation.
    pub orientation: Quaternion,
    /// Path set-point of the TCP from the task program, m.
    pub setpoint: Vector3,
    /// TCP position commanded to the motion controller (set-point plus force
    /// correction), m.
    pub commanded: Vector3,
}

/// `/joints`: joint-space state. An empty [`Axes`] means "not measured"
/// (a rigid-joint model has no separate motor side, for example).
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JointSample {
    /// Link-side joint positions q, rad.
    #[serde(deserialize_with = "de_axes")]
    pub q: Axes,
    /// Commanded joint positions q_d, rad.
    #[serde(deserialize_with = "de_axes")]
    pub q_d: Axes,
    /// Motor-side positions θ referred to the link side through the gear
    /// ratio, rad (Pérez-Ubeda et al. 2020, elastic-joint model eq. 1–5).
    #[serde(deserialize_with = "de_axes")]
    pub theta: Axes,
    /// Link-side joint velocities, rad/s.
    #[serde(deserialize_with = "de_axes")]
    pub dq: Axes,
    /// Motor-side velocities referred to the link side, rad/s.
    #[serde(deserialize_with = "de_axes")]
    pub dtheta: Axes,
}

/// `/controller`: the outer force loop and its stiffness adaptation, per
/// axis of the force task.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ControllerSample {
    /// Force-law output: a position correction in m (rad) for a position
    /// inner loop, a velocity in m/s (rad/s) for a velocity inner loop.
    #[serde(deserialize_with = "de_axes")]
    pub u: Axes,
    /// Force error `e = f_ref − f`, N (N m).
    #[serde(deserialize_with = "de_axes")]
    pub force_error: Axes,
    /// Estimated stiffness of sensor and environment K̂_se, N/m (N m/rad).
    #[serde(deserialize_with = "de_axes")]
    pub k_se: Axes,
    /// Covariance of the K̂_se estimate (diagonal of the RLS covariance),
    /// (N/m)².
    #[serde(deserialize_with = "de_axes")]
    pub k_se_cov: Axes,
    /// Force gain K_f, in the force law's units (m/N for a position inner loop).
    #[serde(deserialize_with = "de_axes")]
    pub k_f: Axes,
    /// Forgetting factor λ of the RLS estimator, `0 < λ ≤ 1`.
    #[serde(deserialize_with = "de_real")]
    pub lambda: f64,
    /// The estimator is updating its estimate (it freezes out of contact).
    pub estimator_updating: bool,
    /// A guard limit (speed, deviation, force stop) is tripped.
    pub guard_fault: bool,
    /// The controller treats the force sensor as faulty.
    pub sensor_fault: bool,
}

/// What an [`Event`] reports.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum EventKind {
    /// The task entered the phase named in the event's text.
    Phase,
    /// A fault was raised; the text says which. A fault event also closes the
    /// current chunk, so it reaches the file even if the process dies next.
    Fault,
    /// Anything else worth a line in the log.
    Message,
}

/// `/events`: something that happened at one instant.
///
/// The text is a `Cow<'static, str>`: a literal (`"contact".into()`) costs no
/// allocation, which matters on a real-time loop.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Event {
    /// What kind of event.
    pub kind: EventKind,
    /// The phase name (approach, contact, impact, tracking, depart, …), or the
    /// fault or message text.
    pub text: Cow<'static, str>,
}

impl Event {
    /// The task entered `phase`.
    pub fn phase(phase: impl Into<Cow<'static, str>>) -> Self {
        Event { kind: EventKind::Phase, text: phase.into() }
    }

    /// A fault was raised.
    pub fn fault(text: impl Into<Cow<'static, str>>) -> Self {
        Event { kind: EventKind::Fault, text: text.into() }
    }

    /// A message.
    pub fn message(text: impl Into<Cow<'static, str>>) -> Self {
        Event { kind: EventKind::Message, text: text.into() }
    }
}

/// A message of any channel, as the [`LogSink`](crate::LogSink) queue carries it.
#[derive(Debug, Clone, PartialEq)]
pub enum LogMessage {
    /// A `/force` message.
    Force(ForceSample),
    /// A `/pose` message.
    Pose(PoseSample),
    /// A `/joints` message.
    Joints(JointSample),
    /// A `/controller` message.
    Controller(ControllerSample),
    /// An `/events` message.
    Event(Event),
}

impl LogMessage {
    /// The channel this message belongs on.
    pub const fn channel(&self) -> Channel {
        match self {
            LogMessage::Force(_) => Channel::Force,
            LogMessage::Pose(_) => Channel::Pose,
            LogMessage::Joints(_) => Channel::Joints,
            LogMessage::Controller(_) => Channel::Controller,
            LogMessage::Event(_) => Channel::Events,
        }
    }
}

macro_rules! into_log_message {
    ($($ty:ty => $variant:ident),* $(,)?) => {$(
        impl From<$ty> for LogMessage {
            fn from(m: $ty) -> Self {
                LogMessage::$variant(m)
            }
        }
    )*};
}

into_log_message!(
    ForceSample => Force,
    PoseSample => Pose,
    JointSample => Joints,
    ControllerSample => Controller,
    Event => Event,
);

/// A message as read back, with its MCAP header fields.
#[derive(Debug, Clone, PartialEq)]
pub struct Stamped<T> {
    /// MCAP `log_time`, ns of simulated (or real) time.
    pub log_time_ns: u64,
    /// MCAP `publish_time`, ns; equal to `log_time_ns` in files this crate writes.
    pub publish_time_ns: u64,
    /// Sequence number on its channel, counting from 0.
    pub sequence: u32,
    /// The message.
    pub msg: T,
}

/// A number of messages per channel.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ChannelCounts([u64; Channel::COUNT]);

impl ChannelCounts {
    /// The count of one channel.
    pub const fn get(&self, channel: Channel) -> u64 {
        self.0[channel.index()]
    }

    /// The sum over all channels.
    pub fn total(&self) -> u64 {
        self.0.iter().sum()
    }

    /// Counts in the order of [`Channel::ALL`].
    pub const fn as_array(&self) -> [u64; Channel::COUNT] {
        self.0
    }

    pub(crate) fn add(&mut self, channel: Channel, n: u64) {
        self.0[channel.index()] += n;
    }

    pub(crate) const fn from_array(counts: [u64; Channel::COUNT]) -> Self {
        ChannelCounts(counts)
    }
}

impl std::fmt::Display for ChannelCounts {
    /// `/force 10, /pose 10, …`
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        for (i, channel) in Channel::ALL.into_iter().enumerate() {
            if i > 0 {
                f.write_str(", ")?;
            }
            write!(f, "{} {}", channel.topic(), self.get(channel))?;
        }
        Ok(())
    }
}
