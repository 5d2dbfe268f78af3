//! The driver side of a robot interface: wait for the robot's packet, read
//! the newest sensor sample, hand both to the controller, send its answer
//! before the deadline, with every fault handled.
//!
//! A protocol is an [`Interface`] (decode the robot's packet into a
//! [`RobotState`], encode the answer that moves the flange towards a target
//! pose, or holds it); [`Link`] is the same for every protocol.
//!
//! # Faults and their actions
//!
//! | fault | detected | action |
//! |---|---|---|
//! | packet from another address | sender ≠ the configured peer | dropped unread, counted (`strangers`) |
//! | malformed packet | the decoder refuses it | dropped, counted; [`Fault::Malformed`] (stop) after `max_malformed` in a row |
//! | lost packets | the sequence (IPOC, seqno) skips | counted; the cycle runs; [`Fault::LostPackets`] (stop) when one gap exceeds `max_lost` |
//! | duplicated packet | the sequence repeats | answered again with a hold (zero correction), no controller tick |
//! | reordered packet | the sequence goes back | dropped unanswered (the robot has moved on), counted |
//! | late cycle | the answer leaves more than `deadline` after the packet came | counted (`deadline misses`); [`Fault::LateCycles`] (stop) after `max_late` in a row |
//! | robot stops sending | no valid packet for `silence` (the first one: `first_packet`) | [`Fault::RobotSilent`] (stop) |
//! | sensor stream does not start | no sample yet | the start request is sent again every 25 cycles; [`Fault::SensorSilent`] after `sensor_stop` |
//! | sensor stream stops | no new sample for `sensor_hold` | the robot is held (zero correction) while the controller runs; [`Fault::SensorSilent`] (stop) after `sensor_stop` |
//! | sensor jumps | a channel changes by more than `sensor_jump` between samples | [`Fault::SensorJump`] (stop) |
//! | correction too large | a step beyond `max_step` per cycle | the step is cut to `max_step` (the robot slows) |
//! | correction too far | the flange more than `max_offset` from where the link started | [`Fault::CorrectionLimit`] (stop) |
//! | joint limit near | a joint within `joint_slow` of a limit it moves towards ([`PostureGuard`]) | the step is scaled down (the robot slows) |
//! | joint limit reached | the step would end within `joint_stop` of the limit | [`Fault::JointLimit`] (stop; the step is not sent) |
//! | singular pose near | the manipulability below `manipulability_slow` and falling | the step is scaled down (the robot slows) |
//! | singular pose reached | the step would end below `manipulability_stop` | [`Fault::Singular`] (stop; the step is not sent) |
//!
//! "Stop" means: [`Link::receive`] or [`Link::answer`] returns the fault; the
//! caller then calls [`Link::stop`], which answers the robot's next packets
//! with zero corrections (RSI: zero RKorr; EGM: the last commanded pose) for
//! a bounded time, and reports. A packet is never acted on beyond its
//! documented fields.

use std::fmt;
use std::time::{Duration, Instant};

use nalgebra::Isometry3;

use crate::netft::{Command, Record, Request, Scale};
use crate::posture::PostureGuard;
use crate::stats::Latency;
use crate::transport::Peer;
use crate::{ConfigError, DecodeError, egm, pose, rsi};

/// What a robot packet says (base frame, SI units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RobotState {
    /// The packet's sequence (RSI IPOC, EGM seqno).
    pub seq: u64,
    /// The flange pose, m.
    pub flange: Isometry3<f64>,
    /// Joint positions, rad.
    pub joints: [f64; 6],
    /// Digital inputs, bit `n` is input `n`.
    pub inputs: u64,
    /// The robot's own force channel (EGM `measuredForce`), if it sent one.
    pub force: Option<[f64; 6]>,
}

/// Per-cycle limits of the correction.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepLimits {
    /// Largest translation per cycle, m.
    pub max_step: f64,
    /// Largest rotation per cycle, rad.
    pub max_rotation: f64,
    /// Largest distance of the flange from where the link started, m.
    pub max_offset: f64,
}

impl Default for StepLimits {
    /// 1 mm and 0.2° per cycle (250 mm/s and 50°/s at 4 ms), 300 mm in all.
    fn default() -> Self {
        Self { max_step: 1e-3, max_rotation: 0.2f64.to_radians(), max_offset: 0.3 }
    }
}

/// The answer of one cycle, as the link hands it to the [`Interface`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Answer<'a> {
    /// The flange pose commanded until now, the robot's base frame.
    pub commanded: &'a Isometry3<f64>,
    /// The flange pose to command now (already limited by the link), or a
    /// hold (`None`).
    pub target: Option<&'a Isometry3<f64>>,
    /// With the arm's model ([`PostureGuard`]): the commanded joints before
    /// and after this answer (equal on a hold), rad.
    pub joints: Option<(&'a [f64; 6], &'a [f64; 6])>,
}

/// A robot protocol, the driver's side.
pub trait Interface {
    /// Its name.
    fn name(&self) -> &'static str;
    /// The correction it sends.
    fn correction(&self) -> Correction;
    /// The increment of the sequence per cycle.
    fn seq_step(&self) -> u64;
    /// The robot's packet.
    fn decode(&mut self, bytes: &[u8]) -> Result<RobotState, DecodeError>;
    /// The answer to the cycle of `state`.
    fn encode(&mut self, state: &RobotState, answer: &Answer<'_>, out: &mut [u8]) -> Result<usize, DecodeError>;
}

/// The correction a link sends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Correction {
    /// RSI `RKorr`: the flange's step per cycle, X Y Z A B C in the base frame.
    Cartesian,
    /// RSI `AKorr`: the joints' step per cycle, A1..A6 (needs the arm's model).
    Axis,
    /// EGM position guidance, `planned.cartesian`: the flange pose (`EGMRunPose`).
    Pose,
    /// EGM joint guidance, `planned.joints`: the joint positions (`EGMRunJoint`; needs the arm's model).
    Joint,
    /// EGM path correction, `EgmSensorPathCorr`: the flange's offset from
    /// where the link started, in that pose's tool frame (`EGMMoveL` with
    /// `EGMActMove \PathCorr`); the robot's path keeps its orientation.
    Path,
}

impl Correction {
    /// Whether it is written in joints (the link needs the arm's model).
    pub fn in_joints(self) -> bool {
        matches!(self, Correction::Axis | Correction::Joint)
    }
}

fn joint_answer<'a>(a: &Answer<'a>) -> Result<&'a [f64; 6], DecodeError> {
    let (from, to) = a.joints.ok_or(DecodeError::Missing("commanded joints (the link has no arm model)"))?;
    Ok(if a.target.is_some() { to } else { from })
}

/// KUKA RSI: relative Cartesian corrections (`RKorr`) in the base frame, or
/// axis corrections (`AKorr`).
#[derive(Debug)]
pub struct Rsi {
    decoder: rsi::RobotDecoder,
    sen_type: rsi::SenType,
    ipoc_step: u64,
    axis: bool,
}

impl Rsi {
    /// Answers of type `sen_type` with `RKorr`, the robot's IPOC counting
    /// `period_ms` per cycle.
    pub fn new(sen_type: rsi::SenType, period_ms: u64) -> Self {
        Self { decoder: rsi::RobotDecoder::new(), sen_type, ipoc_step: period_ms.max(1), axis: false }
    }

    /// The same with axis corrections (`AKorr`, the RSI context's AXISCORR
    /// object in relative mode, deg) in place of `RKorr`.
    pub fn axis(mut self) -> Self {
        self.axis = true;
        self
    }
}

impl Interface for Rsi {
    fn name(&self) -> &'static str {
        "rsi"
    }

    fn correction(&self) -> Correction {
        if self.axis { Correction::Axis } else { Correction::Cartesian }
    }

    fn seq_step(&self) -> u64 {
        self.ipoc_step
    }

    fn decode(&mut self, bytes: &[u8]) -> Result<RobotState, DecodeError> {
        let m = self.decoder.decode(bytes)?;
        Ok(RobotState {
            seq: m.ipoc,
            flange: pose::from_xyzabc(&m.rist),
            joints: m.aipos.map(f64::to_radians),
            inputs: m.inputs,
            force: None,
        })
    }

    fn encode(&mut self, state: &RobotState, answer: &Answer<'_>, out: &mut [u8]) -> Result<usize, DecodeError> {
        let korr = if self.axis {
            let to = joint_answer(answer)?;
            let from = answer.joints.map_or(to, |j| j.0);
            rsi::Korr::Axis(std::array::from_fn(|i| (to[i] - from[i]).to_degrees()))
        } else {
            rsi::Korr::Cartesian(match answer.target {
                None => [0.0; 6],
                Some(t) => {
                    // The step as a pose whose X Y Z A B C are the correction.
                    let (dt, dr) = pose::base_step(answer.commanded, t);
                    let step = pose::apply_base_step(&Isometry3::identity(), &dt, &dr);
                    pose::to_xyzabc(&step)
                }
            })
        };
        rsi::encode_sensor(&rsi::SensorMessage { korr, ipoc: state.seq }, &self.sen_type, out)
    }
}

/// ABB EGM: position guidance (`planned.cartesian`), joint guidance
/// (`planned.joints`) or path correction (`EgmSensorPathCorr`).
#[derive(Debug)]
pub struct Egm {
    decoder: egm::RobotDecoder,
    encoder: egm::SensorEncoder,
    seqno: u32,
    mode: Correction,
    origin: Option<Isometry3<f64>>,
}

impl Default for Egm {
    fn default() -> Self {
        Self::new()
    }
}

impl Egm {
    /// Position guidance.
    pub fn new() -> Self {
        Self {
            decoder: egm::RobotDecoder,
            encoder: egm::SensorEncoder::new(),
            seqno: 0,
            mode: Correction::Pose,
            origin: None,
        }
    }

    /// `correction`: [`Correction::Pose`], [`Correction::Joint`] or
    /// [`Correction::Path`] (the others are RSI's: refused naming them).
    pub fn with(correction: Correction) -> Result<Self, ConfigError> {
        match correction {
            Correction::Pose | Correction::Joint | Correction::Path => Ok(Self { mode: correction, ..Self::new() }),
            c => Err(ConfigError::new("correction", &format!("{c:?}"), "pose, joint or path on EGM")),
        }
    }
}

impl Interface for Egm {
    fn name(&self) -> &'static str {
        "egm"
    }

    fn correction(&self) -> Correction {
        self.mode
    }

    fn seq_step(&self) -> u64 {
        1
    }

    fn decode(&mut self, bytes: &[u8]) -> Result<RobotState, DecodeError> {
        let v = self.decoder.decode(bytes)?;
        let seq = v.seqno.ok_or(DecodeError::Missing("header.seqno"))?;
        let p = v.position.ok_or(DecodeError::Missing("feedBack.cartesian.pos"))?;
        let q = v.orientation.ok_or(DecodeError::Missing("feedBack.cartesian.orient"))?;
        let flange = pose::from_egm(&p, &q).ok_or(DecodeError::Field("feedBack.cartesian"))?;
        let mut joints = [0.0; 6];
        for (j, v) in joints.iter_mut().zip(v.joints.as_slice()) {
            *j = v.to_radians();
        }
        let mut inputs = 0u64;
        for (n, d) in v.dnum.as_slice().iter().enumerate() {
            inputs |= u64::from(*d != 0.0) << n;
        }
        let force = (v.force.count >= 6).then_some(v.force.values);
        Ok(RobotState { seq: u64::from(seq), flange, joints, inputs, force })
    }

    fn encode(&mut self, state: &RobotState, answer: &Answer<'_>, out: &mut [u8]) -> Result<usize, DecodeError> {
        let goal = answer.target.unwrap_or(answer.commanded);
        self.seqno = self.seqno.wrapping_add(1);
        let tm = state.seq as u32;
        match self.mode {
            Correction::Joint => {
                let q = joint_answer(answer)?.map(f64::to_degrees);
                self.encoder.joints(self.seqno, tm, &q, out)
            }
            Correction::Path => {
                let origin = *self.origin.get_or_insert(*answer.commanded);
                let offset = origin.rotation.inverse() * (goal.translation.vector - origin.translation.vector);
                let mm = offset / pose::MM;
                self.encoder.path_correction(self.seqno, tm, &[mm.x, mm.y, mm.z], 0, out)
            }
            _ => {
                let (p, q) = pose::to_egm(goal);
                self.encoder.pose(self.seqno, tm, &p, &q, out)
            }
        }
    }
}

/// Why the link stopped.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Fault {
    /// No valid robot packet for this long.
    RobotSilent(Duration),
    /// One gap of this many packets.
    LostPackets(u64),
    /// This many answers in a row left after the deadline.
    LateCycles(u32),
    /// This many malformed packets in a row; the last error.
    Malformed(u32, DecodeError),
    /// No new sensor sample for this long.
    SensorSilent(Duration),
    /// A channel jumped by this much (N or N m) between two samples.
    SensorJump {
        /// The channel, 0-based (Fx Fy Fz Tx Ty Tz).
        channel: usize,
        /// The change.
        jump: f64,
    },
    /// The flange would go this far (m) from where the link started.
    CorrectionLimit(f64),
    /// The sensor reported a bad status word.
    SensorStatus(u32),
    /// The socket failed.
    Io(std::io::ErrorKind),
    /// The operator stopped the run (Ctrl-C).
    Interrupted,
    /// The step would bring joint `joint` (0-based) to `position`, inside
    /// the stop margin of its limit `limit` (rad).
    JointLimit {
        /// The joint, 0-based.
        joint: usize,
        /// Where the step would put it, rad.
        position: f64,
        /// The limit it moves towards, rad.
        limit: f64,
    },
    /// The step would bring the arm to a manipulability of `manipulability`
    /// (m³), below the stop threshold `stop`.
    Singular {
        /// After the step, m³.
        manipulability: f64,
        /// The threshold, m³.
        stop: f64,
    },
}

impl fmt::Display for Fault {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Fault::RobotSilent(d) => write!(f, "robot silent: no valid packet for {} ms", d.as_millis()),
            Fault::LostPackets(n) => write!(f, "lost packets: {n} robot packets missing in one gap"),
            Fault::LateCycles(n) => write!(f, "late cycles: {n} answers in a row after the deadline"),
            Fault::Malformed(n, e) => write!(f, "malformed packets: {n} in a row, the last: {e}"),
            Fault::SensorSilent(d) => write!(f, "sensor silent: no new force sample for {} ms", d.as_millis()),
            Fault::SensorJump { channel, jump } => {
                write!(f, "sensor jump: channel {} changed by {jump:.1} between two samples", channel + 1)
            }
            Fault::CorrectionLimit(d) => {
                write!(f, "correction limit: the flange would go {:.1} mm from its start", d * 1e3)
            }
            Fault::SensorStatus(s) => write!(f, "sensor status 0x{s:08x}: the sensor reports a fault"),
            Fault::Io(k) => write!(f, "network: {k}"),
            Fault::Interrupted => f.write_str("interrupted by the operator"),
            Fault::JointLimit { joint, position, limit } => write!(
                f,
                "joint limit: joint {} would go to {:.2} deg, {:.2} deg from its limit {:.2} deg",
                joint + 1,
                position.to_degrees(),
                (limit - position).abs().to_degrees(),
                limit.to_degrees()
            ),
            Fault::Singular { manipulability, stop } => write!(
                f,
                "singular pose: the manipulability would fall to {manipulability:.3e} m^3, below {stop:.3e} m^3"
            ),
        }
    }
}

/// Thresholds of the fault handling (see the [module docs](self)).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinkConfig {
    /// The robot's period.
    pub period: Duration,
    /// An answer must leave within this of the packet's arrival.
    pub deadline: Duration,
    /// No valid robot packet for this long stops the link.
    pub silence: Duration,
    /// The first packet may take this long (the robot's program starting).
    pub first_packet: Duration,
    /// Largest gap of lost packets that is tolerated.
    pub max_lost: u64,
    /// Malformed packets in a row that stop the link.
    pub max_malformed: u32,
    /// Late answers in a row that stop the link.
    pub max_late: u32,
    /// No new sensor sample for this long holds the robot.
    pub sensor_hold: Duration,
    /// ... and for this long stops the link.
    pub sensor_stop: Duration,
    /// Largest change of a channel between samples, N or N m.
    pub sensor_jump: f64,
    /// The correction's limits.
    pub limits: StepLimits,
}

impl LinkConfig {
    /// Defaults for a robot period: deadline one period, silence 25 periods
    /// (at least 100 ms), the first packet within 10 s, 5 lost, 10 malformed, 5 late, sensor hold after 3
    /// periods and stop after 25 (at least 100 ms), jump 200 N.
    pub fn for_period(period: Duration) -> Self {
        let floor = Duration::from_millis(100);
        Self {
            period,
            deadline: period,
            silence: (period * 25).max(floor),
            first_packet: Duration::from_secs(10),
            max_lost: 5,
            max_malformed: 10,
            max_late: 5,
            sensor_hold: period * 3,
            sensor_stop: (period * 25).max(floor),
            sensor_jump: 200.0,
            limits: StepLimits::default(),
        }
    }

    /// Checks every field.
    pub fn check(&self) -> Result<(), ConfigError> {
        let pos = |name, d: Duration| {
            if d.is_zero() { Err(ConfigError::new(name, &format!("{d:?}"), "longer than zero")) } else { Ok(()) }
        };
        pos("period", self.period)?;
        pos("deadline", self.deadline)?;
        pos("silence", self.silence)?;
        pos("sensor_hold", self.sensor_hold)?;
        if self.sensor_stop < self.sensor_hold {
            return Err(ConfigError::new("sensor_stop", &format!("{:?}", self.sensor_stop), "at least sensor_hold"));
        }
        for (name, v) in [
            ("sensor_jump", self.sensor_jump),
            ("limits.max_step", self.limits.max_step),
            ("limits.max_rotation", self.limits.max_rotation),
            ("limits.max_offset", self.limits.max_offset),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(name, &v.to_string(), "a finite number > 0"));
            }
        }
        Ok(())
    }
}

/// What happened over the run.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Counters {
    /// Cycles handed to the controller.
    pub cycles: u64,
    /// Robot packets missing from the sequence.
    pub lost: u64,
    /// Duplicated packets (answered with a hold).
    pub duplicates: u64,
    /// Packets older than the last one (dropped).
    pub reordered: u64,
    /// Malformed packets.
    pub malformed: u64,
    /// Cycles answered with a hold because the sensor was stale.
    pub sensor_holds: u64,
    /// Sensor records missing from their sequence.
    pub sensor_lost: u64,
    /// Sensor records received.
    pub sensor_samples: u64,
    /// Corrections cut to the per-cycle limit.
    pub limited: u64,
    /// Corrections scaled down near a joint limit or a singular pose.
    pub slowed: u64,
}

/// The newest sample of an ATI Net F/T stream.
#[derive(Debug)]
pub struct NetFt {
    peer: Peer,
    scale: Scale,
    last_seq: Option<u32>,
    /// The newest wrench, N and N m.
    pub wrench: [f64; 6],
    /// When it came.
    pub at: Option<Instant>,
}

impl NetFt {
    /// A stream from the sensor at `peer`'s address through `peer`.
    pub fn new(peer: Peer, scale: Scale) -> Self {
        Self { peer, scale, last_seq: None, wrench: [0.0; 6], at: None }
    }

    /// Sends `command` to the sensor.
    pub fn request(&self, command: Command) -> std::io::Result<()> {
        self.peer.send(&Request { command, count: 0 }.encode())
    }

    /// Reads every record waiting; keeps the newest. Whether a new one came.
    fn poll(&mut self, counters: &mut Counters, jump_limit: f64) -> Result<bool, Fault> {
        let mut fresh = false;
        // Bounded: at most this many records per cycle are read.
        for _ in 0..256 {
            let got = self.peer.recv_until(Instant::now(), false).map_err(|e| Fault::Io(e.kind()))?;
            if !got {
                break;
            }
            let Ok(r) = Record::decode(self.peer.data()) else {
                counters.malformed += 1;
                continue;
            };
            if let Some(last) = self.last_seq {
                let d = r.rdt_sequence.wrapping_sub(last);
                if d == 0 || d > u32::MAX / 2 {
                    continue; // duplicate or older
                }
                counters.sensor_lost += u64::from(d - 1);
            }
            if r.status != 0 {
                return Err(Fault::SensorStatus(r.status));
            }
            let w = self.scale.wrench(&r.counts);
            if self.last_seq.is_some() {
                for (channel, (a, b)) in w.iter().zip(&self.wrench).enumerate() {
                    if (a - b).abs() > jump_limit {
                        return Err(Fault::SensorJump { channel, jump: a - b });
                    }
                }
            }
            self.last_seq = Some(r.rdt_sequence);
            self.wrench = w;
            self.at = Some(Instant::now());
            counters.sensor_samples += 1;
            fresh = true;
        }
        Ok(fresh)
    }
}

/// One cycle as the controller sees it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Cycle {
    /// The robot's packet.
    pub state: RobotState,
    /// The newest force sample (Fx Fy Fz Tx Ty Tz, N and N m; the robot's
    /// own channel without a sensor stream, zero if neither).
    pub wrench: [f64; 6],
    /// Cycles since the link started.
    pub index: u64,
}

/// The driver's side of a robot link (see the [module docs](self)).
#[derive(Debug)]
pub struct Link<I> {
    interface: I,
    robot: Peer,
    sensor: Option<NetFt>,
    cfg: LinkConfig,
    out: Box<[u8; 4096]>,
    cycle: Option<Cycle>,
    received: Option<Instant>,
    last_valid: Instant,
    started_at: Instant,
    start: Option<Isometry3<f64>>,
    commanded: Isometry3<f64>,
    hold: bool,
    answered: bool,
    malformed_run: u32,
    late_run: u32,
    posture: Option<PostureGuard>,
    /// What happened.
    pub counters: Counters,
    /// Receive-to-send latency and deadline misses.
    pub latency: Latency,
}

impl<I: Interface> Link<I> {
    /// A link to the robot through `robot`, with the force from `sensor`
    /// (its stream is started here) or from the robot's packets, the
    /// posture kept inside the arm's limits by `posture` (required for
    /// corrections in joints).
    pub fn new(
        interface: I,
        robot: Peer,
        sensor: Option<NetFt>,
        cfg: LinkConfig,
        posture: Option<PostureGuard>,
    ) -> Result<Self, ConfigError> {
        cfg.check()?;
        if interface.correction().in_joints() && posture.is_none() {
            return Err(ConfigError::new(
                "posture",
                "none",
                "the arm's model (a PostureGuard): axis and joint corrections are computed from it",
            ));
        }
        if let Some(s) = &sensor {
            // A failed start shows as a silent sensor.
            let _ = s.request(Command::StartRealtime);
        }
        Ok(Self {
            interface,
            robot,
            sensor,
            cfg,
            out: Box::new([0; 4096]),
            cycle: None,
            received: None,
            last_valid: Instant::now(),
            started_at: Instant::now(),
            start: None,
            commanded: Isometry3::identity(),
            hold: false,
            answered: true,
            malformed_run: 0,
            late_run: 0,
            posture,
            counters: Counters::default(),
            latency: Latency::default(),
        })
    }

    /// The interface.
    pub fn interface(&self) -> &I {
        &self.interface
    }

    /// The configuration.
    pub fn config(&self) -> &LinkConfig {
        &self.cfg
    }

    /// The posture guard, if the link has the arm's model.
    pub fn posture(&self) -> Option<&PostureGuard> {
        self.posture.as_ref()
    }

    /// Datagrams from other senders, dropped.
    pub fn strangers(&self) -> u64 {
        self.robot.strangers + self.sensor.as_ref().map_or(0, |s| s.peer.strangers)
    }

    /// Sends the answer to `state`: `target` with the joints before and
    /// after it, `joints` (`None`: the guard's commanded joints, held).
    fn send_answer(
        &mut self,
        state: &RobotState,
        target: Option<&Isometry3<f64>>,
        joints: Option<(&[f64; 6], &[f64; 6])>,
    ) -> Result<(), Fault> {
        let held = self.posture.as_ref().map(PostureGuard::joints);
        let answer =
            Answer { commanded: &self.commanded, target, joints: joints.or_else(|| held.as_ref().map(|q| (q, q))) };
        let n = self.interface.encode(state, &answer, &mut self.out[..]).map_err(|e| Fault::Malformed(0, e))?;
        self.robot.send(&self.out[..n]).map_err(|e| Fault::Io(e.kind()))
    }

    /// Waits for the robot's next packet (bounded by `silence`), reads the
    /// sensor, and returns the cycle for the controller. Handles duplicates,
    /// reordering, malformed packets and strangers itself (module docs).
    pub fn receive(&mut self) -> Result<Cycle, Fault> {
        if !self.answered
            && let Some(c) = self.cycle
        {
            // The previous cycle was not answered: hold it now.
            self.send_answer(&c.state, None, None)?;
            self.answered = true;
        }
        // Each pass consumes one datagram or ends at the silence deadline.
        for _ in 0..100_000 {
            let deadline = match self.cycle {
                None => self.started_at + self.cfg.first_packet,
                Some(_) => self.last_valid + self.cfg.silence,
            };
            let got = self.robot.recv_until(deadline, false).map_err(|e| Fault::Io(e.kind()))?;
            let now = Instant::now();
            if !got {
                return Err(Fault::RobotSilent(now - self.last_valid));
            }
            let state = match self.interface.decode(self.robot.data()) {
                Ok(s) => s,
                Err(e) => {
                    self.counters.malformed += 1;
                    self.malformed_run += 1;
                    if self.malformed_run >= self.cfg.max_malformed {
                        return Err(Fault::Malformed(self.malformed_run, e));
                    }
                    continue;
                }
            };
            self.malformed_run = 0;
            if let Some(prev) = self.cycle {
                let step = self.interface.seq_step();
                let d = state.seq.wrapping_sub(prev.state.seq);
                if d == 0 {
                    self.counters.duplicates += 1;
                    self.send_answer(&state, None, None)?;
                    continue;
                }
                if d > u64::MAX / 2 {
                    self.counters.reordered += 1;
                    continue;
                }
                let lost = (d / step).saturating_sub(1);
                self.counters.lost += lost;
                if lost > self.cfg.max_lost {
                    return Err(Fault::LostPackets(lost));
                }
            } else {
                self.start = Some(state.flange);
                self.commanded = state.flange;
                if let Some(p) = self.posture.as_mut() {
                    p.begin(&state.joints, &state.flange);
                }
            }
            self.last_valid = now;
            self.received = Some(now);
            let mut wrench = state.force.unwrap_or([0.0; 6]);
            self.hold = false;
            if let Some(s) = self.sensor.as_mut() {
                // Until the first sample: ask again every 25 cycles (a
                // request sent before the sensor listened is lost).
                if s.at.is_none() && self.counters.cycles.is_multiple_of(25) {
                    let _ = s.request(Command::StartRealtime);
                }
                s.poll(&mut self.counters, self.cfg.sensor_jump)?;
                let age = now.saturating_duration_since(s.at.unwrap_or(self.started_at));
                let first = self.cycle.is_none();
                match s.at {
                    None if first => {}
                    _ if age > self.cfg.sensor_stop => return Err(Fault::SensorSilent(age)),
                    _ if age > self.cfg.sensor_hold => {
                        self.hold = true;
                        self.counters.sensor_holds += 1;
                    }
                    _ => {}
                }
                wrench = s.wrench;
            }
            let index = self.cycle.map_or(0, |c| c.index + 1);
            let cycle = Cycle { state, wrench, index };
            self.cycle = Some(cycle);
            self.answered = false;
            self.counters.cycles += 1;
            return Ok(cycle);
        }
        Err(Fault::RobotSilent(Instant::now() - self.last_valid))
    }

    /// Answers the current cycle: the flange towards `target` (limited per
    /// cycle), or a hold while the sensor is stale.
    pub fn answer(&mut self, target: &Isometry3<f64>) -> Result<(), Fault> {
        self.answer_with(Some(target))
    }

    /// Answers the current cycle with a zero correction (`--dry-run`).
    pub fn hold(&mut self) -> Result<(), Fault> {
        self.answer_with(None)
    }

    fn answer_with(&mut self, target: Option<&Isometry3<f64>>) -> Result<(), Fault> {
        let Some(c) = self.cycle else { return Ok(()) };
        if self.answered {
            return Ok(());
        }
        let start = self.start.unwrap_or(c.state.flange);
        let mut goal = match target {
            Some(t) if !self.hold => Some(self.limit(t)),
            _ => None,
        };
        if let Some(g) = &goal {
            let off = (g.translation.vector - start.translation.vector).norm();
            if off.is_nan() || off > self.cfg.limits.max_offset {
                return Err(Fault::CorrectionLimit(off));
            }
        }
        let mut admitted = None;
        if let (Some(g), Some(p)) = (goal.as_mut(), self.posture.as_mut()) {
            // The guard's fault leaves the guard where it was: nothing is sent.
            let a = p.admit(&self.commanded, g)?;
            if a.scale < 1.0 {
                self.counters.slowed += 1;
                *g = a.target;
            }
            admitted = Some(a);
        }
        self.send_answer(&c.state, goal.as_ref(), admitted.as_ref().map(|a| (&a.from, &a.to)))?;
        if let Some(g) = goal {
            self.commanded = g;
        }
        self.answered = true;
        let latency = self.received.map_or(Duration::ZERO, |t| t.elapsed());
        if self.latency.record(latency, self.cfg.deadline) {
            self.late_run += 1;
            if self.late_run >= self.cfg.max_late {
                return Err(Fault::LateCycles(self.late_run));
            }
        } else {
            self.late_run = 0;
        }
        Ok(())
    }

    /// `target` reached from the commanded pose by at most one step.
    fn limit(&mut self, target: &Isometry3<f64>) -> Isometry3<f64> {
        let (mut dt, mut dr) = pose::base_step(&self.commanded, target);
        let l = self.cfg.limits;
        let nt = (dt[0] * dt[0] + dt[1] * dt[1] + dt[2] * dt[2]).sqrt();
        let nr = (dr[0] * dr[0] + dr[1] * dr[1] + dr[2] * dr[2]).sqrt();
        let st = if nt > l.max_step { l.max_step / nt } else { 1.0 };
        let sr = if nr > l.max_rotation { l.max_rotation / nr } else { 1.0 };
        if st < 1.0 || sr < 1.0 || !(nt.is_finite() && nr.is_finite()) {
            self.counters.limited += 1;
            if !(nt.is_finite() && nr.is_finite()) {
                return self.commanded;
            }
            dt = dt.map(|v| v * st);
            dr = dr.map(|v| v * sr);
        }
        pose::apply_base_step(&self.commanded, &dt, &dr)
    }

    /// Ends the run: answers the robot's packets with zero corrections for
    /// up to `cycles` cycles (bounded in time by `cycles` periods plus the
    /// silence), stops the sensor stream. The zero answers sent.
    pub fn stop(&mut self, cycles: u32) -> u32 {
        let mut sent = 0;
        if !self.answered
            && let Some(c) = self.cycle
            && self.send_answer(&c.state, None, None).is_ok()
        {
            self.answered = true;
            sent += 1;
        }
        let end = Instant::now() + self.cfg.period * cycles;
        while sent < cycles && Instant::now() < end {
            match self.robot.recv_until(end, false) {
                Ok(true) => {
                    if let Ok(state) = self.interface.decode(self.robot.data())
                        && self.send_answer(&state, None, None).is_ok()
                    {
                        sent += 1;
                    }
                }
                _ => break,
            }
        }
        if let Some(s) = &self.sensor {
            let _ = s.request(Command::Stop);
        }
        sent
    }
}
