//! ABB Externally Guided Motion (EGM): protobuf (proto2) over UDP.
//!
//! Every EGM cycle (4 ms, or the `\SampleRate` of `EGMActPose`) the robot
//! sends an [`EgmRobot`](proto::EgmRobot); the sensor (forcectl) answers with
//! an [`EgmSensor`](proto::EgmSensor) whose `planned.cartesian` is the pose
//! to go to (position guidance, `EGMRunPose`) or whose `planned.joints` are
//! the joint positions (joint guidance, `EGMRunJoint`), or with an
//! [`EgmSensorPathCorr`](proto::EgmSensorPathCorr) (path correction,
//! `EGMMoveL` with a correction frame). The header's `mtype` tells them
//! apart: `MSGTYPE_CORRECTION` and `MSGTYPE_PATH_CORRECTION`. The messages are
//! `proto/egm.proto`, compiled into [`proto`] by prost in the build.
//!
//! Read fields: `header.seqno` (the cycle count), `header.tm` (ms),
//! `feedBack.cartesian` (the flange pose in the correction frame, mm and
//! quaternion), `feedBack.joints` (deg), `motorState`, `mciState`,
//! `rapidExecState`, `measuredForce` (the robot's force channel, when it has
//! one) and `RAPIDfromRobot` (`digVal` and `dnum`: inputs the RAPID program
//! passes on; input `n` is high when `dnum[n]` is non-zero). Everything else
//! is skipped.
//!
//! The robot's message is read by [`RobotDecoder`], a walk over the wire
//! format into fixed arrays that allocates nothing (prost's own decoder
//! allocates a vector per repeated field); its output is checked against
//! prost's decoding of the same bytes by the property tests. The sensor's
//! answer is encoded by prost from a message kept across cycles into a fixed
//! buffer.

use prost::Message;

use crate::DecodeError;

/// The generated EGM messages (`proto/egm.proto`).
#[allow(missing_docs, unreachable_pub, clippy::all)]
pub mod proto {
    include!(concat!(env!("OUT_DIR"), "/abb.egm.rs"));
}

/// Largest message the decoder accepts, bytes.
pub const MAX_MESSAGE: usize = 4096;

/// Up to `N` values of a repeated field, and how many the message had.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Repeated<const N: usize> {
    /// The first `N` values (zero beyond `count`).
    pub values: [f64; N],
    /// Values in the message (may exceed `N`: the rest are dropped).
    pub count: usize,
}

impl<const N: usize> Default for Repeated<N> {
    fn default() -> Self {
        Self { values: [0.0; N], count: 0 }
    }
}

impl<const N: usize> Repeated<N> {
    fn push(&mut self, v: f64) {
        if self.count < N {
            self.values[self.count] = v;
        }
        self.count += 1;
    }

    /// The values kept.
    pub fn as_slice(&self) -> &[f64] {
        &self.values[..self.count.min(N)]
    }
}

/// What forcectl reads of an [`EgmRobot`](proto::EgmRobot).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotView {
    /// `header.seqno`.
    pub seqno: Option<u32>,
    /// `header.tm`, ms.
    pub tm: Option<u32>,
    /// `header.mtype`.
    pub mtype: Option<i32>,
    /// `feedBack.joints`, deg.
    pub joints: Repeated<6>,
    /// `feedBack.cartesian.pos`, mm, if complete.
    pub position: Option<[f64; 3]>,
    /// `feedBack.cartesian.orient` (u0 u1 u2 u3), if complete.
    pub orientation: Option<[f64; 4]>,
    /// `motorState.state`.
    pub motors: Option<i32>,
    /// `mciState.state`.
    pub mci: Option<i32>,
    /// `rapidExecState.state`.
    pub rapid: Option<i32>,
    /// `measuredForce.fcActive`.
    pub fc_active: Option<bool>,
    /// `measuredForce.force`.
    pub force: Repeated<6>,
    /// `RAPIDfromRobot.digVal`.
    pub dig_val: Option<bool>,
    /// `RAPIDfromRobot.dnum`.
    pub dnum: Repeated<16>,
}

/// The protobuf wire format, read without allocation.
struct Wire<'a> {
    b: &'a [u8],
}

const VARINT: u8 = 0;
const FIXED64: u8 = 1;
const LEN: u8 = 2;
const FIXED32: u8 = 5;

impl<'a> Wire<'a> {
    fn done(&self) -> bool {
        self.b.is_empty()
    }

    fn varint(&mut self) -> Result<u64, DecodeError> {
        let mut v = 0u64;
        for i in 0..10 {
            let (&byte, rest) = self.b.split_first().ok_or(DecodeError::Malformed("truncated varint"))?;
            self.b = rest;
            v |= u64::from(byte & 0x7f) << (7 * i);
            if byte & 0x80 == 0 {
                return Ok(v);
            }
        }
        Err(DecodeError::Malformed("varint longer than 10 bytes"))
    }

    fn key(&mut self) -> Result<(u64, u8), DecodeError> {
        let k = self.varint()?;
        let field = k >> 3;
        if field == 0 {
            return Err(DecodeError::Malformed("field number 0"));
        }
        Ok((field, (k & 7) as u8))
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], DecodeError> {
        if n > self.b.len() {
            return Err(DecodeError::Malformed("truncated field"));
        }
        let (head, rest) = self.b.split_at(n);
        self.b = rest;
        Ok(head)
    }

    fn fixed64(&mut self) -> Result<f64, DecodeError> {
        let b = self.take(8)?;
        Ok(f64::from_le_bytes([b[0], b[1], b[2], b[3], b[4], b[5], b[6], b[7]]))
    }

    fn len_delimited(&mut self) -> Result<Wire<'a>, DecodeError> {
        let n = self.varint()?;
        let n = usize::try_from(n).map_err(|_| DecodeError::Malformed("length out of range"))?;
        Ok(Wire { b: self.take(n)? })
    }

    fn skip(&mut self, wire: u8) -> Result<(), DecodeError> {
        match wire {
            VARINT => self.varint().map(drop),
            FIXED64 => self.take(8).map(drop),
            LEN => self.len_delimited().map(drop),
            FIXED32 => self.take(4).map(drop),
            _ => Err(DecodeError::Malformed("group or unknown wire type")),
        }
    }

    /// A `double` field of wire type `wire`.
    fn double(&mut self, wire: u8) -> Result<f64, DecodeError> {
        if wire != FIXED64 {
            return Err(DecodeError::Malformed("double with the wrong wire type"));
        }
        self.fixed64()
    }

    /// An `int32`/`uint32`/enum/bool field of wire type `wire`.
    fn int(&mut self, wire: u8) -> Result<u64, DecodeError> {
        if wire != VARINT {
            return Err(DecodeError::Malformed("integer with the wrong wire type"));
        }
        self.varint()
    }

    /// One occurrence of a `repeated double` field, packed or not.
    fn repeated<const N: usize>(&mut self, wire: u8, out: &mut Repeated<N>) -> Result<(), DecodeError> {
        match wire {
            FIXED64 => out.push(self.fixed64()?),
            LEN => {
                let mut p = self.len_delimited()?;
                if p.b.len() % 8 != 0 {
                    return Err(DecodeError::Malformed("packed doubles not a multiple of 8 bytes"));
                }
                while !p.done() {
                    out.push(p.fixed64()?);
                }
            }
            _ => return Err(DecodeError::Malformed("repeated double with the wrong wire type")),
        }
        Ok(())
    }

    /// Walks a message, calling `f(field, wire, self)` for each field; `f`
    /// reads or skips it.
    fn fields(
        mut self,
        mut f: impl FnMut(u64, u8, &mut Wire<'a>) -> Result<(), DecodeError>,
    ) -> Result<(), DecodeError> {
        while !self.done() {
            let (field, wire) = self.key()?;
            f(field, wire, &mut self)?;
        }
        Ok(())
    }

    fn message(&mut self, wire: u8) -> Result<Wire<'a>, DecodeError> {
        if wire != LEN {
            return Err(DecodeError::Malformed("message with the wrong wire type"));
        }
        self.len_delimited()
    }

    /// A one-field message `{ required enum state = 1; }`.
    fn state(&mut self, wire: u8) -> Result<i32, DecodeError> {
        let mut s = 0;
        self.message(wire)?.fields(|field, wire, w| {
            if field == 1 {
                s = w.int(wire)? as i32
            } else {
                w.skip(wire)?
            }
            Ok(())
        })?;
        Ok(s)
    }
}

/// Reads `N` doubles numbered 1..=N; all must be present.
fn coordinates<const N: usize>(w: Wire<'_>, what: &'static str) -> Result<[f64; N], DecodeError> {
    let mut v = [0.0; N];
    let mut seen = 0u32;
    w.fields(|field, wire, w| {
        match usize::try_from(field) {
            Ok(k @ 1..) if k <= N => {
                v[k - 1] = w.double(wire)?;
                seen |= 1 << (k - 1);
            }
            _ => w.skip(wire)?,
        }
        Ok(())
    })?;
    if seen == (1 << N) - 1 { Ok(v) } else { Err(DecodeError::Missing(what)) }
}

/// Decodes [`EgmRobot`](proto::EgmRobot) messages into [`RobotView`]s
/// without allocating.
#[derive(Clone, Copy, Debug, Default)]
pub struct RobotDecoder;

impl RobotDecoder {
    /// The fields of `bytes` that forcectl reads.
    pub fn decode(&self, bytes: &[u8]) -> Result<RobotView, DecodeError> {
        if bytes.len() > MAX_MESSAGE {
            return Err(DecodeError::TooLong { len: bytes.len(), max: MAX_MESSAGE });
        }
        let mut v = RobotView::default();
        Wire { b: bytes }.fields(|field, wire, w| {
            match field {
                1 => w.message(wire)?.fields(|f, wire, w| {
                    match f {
                        1 => v.seqno = Some(w.int(wire)? as u32),
                        2 => v.tm = Some(w.int(wire)? as u32),
                        3 => v.mtype = Some(w.int(wire)? as i32),
                        _ => w.skip(wire)?,
                    }
                    Ok(())
                })?,
                2 => w.message(wire)?.fields(|f, wire, w| {
                    match f {
                        1 => w
                            .message(wire)?
                            .fields(|f, wire, w| if f == 1 { w.repeated(wire, &mut v.joints) } else { w.skip(wire) })?,
                        2 => w.message(wire)?.fields(|f, wire, w| {
                            match f {
                                1 => v.position = Some(coordinates::<3>(w.message(wire)?, "feedBack.cartesian.pos")?),
                                2 => {
                                    v.orientation =
                                        Some(coordinates::<4>(w.message(wire)?, "feedBack.cartesian.orient")?)
                                }
                                _ => w.skip(wire)?,
                            }
                            Ok(())
                        })?,
                        _ => w.skip(wire)?,
                    }
                    Ok(())
                })?,
                4 => v.motors = Some(w.state(wire)?),
                5 => v.mci = Some(w.state(wire)?),
                8 => v.rapid = Some(w.state(wire)?),
                9 => w.message(wire)?.fields(|f, wire, w| {
                    match f {
                        1 => v.fc_active = Some(w.int(wire)? != 0),
                        2 => w.repeated(wire, &mut v.force)?,
                        _ => w.skip(wire)?,
                    }
                    Ok(())
                })?,
                13 => w.message(wire)?.fields(|f, wire, w| {
                    match f {
                        1 => v.dig_val = Some(w.int(wire)? != 0),
                        2 => w.repeated(wire, &mut v.dnum)?,
                        _ => w.skip(wire)?,
                    }
                    Ok(())
                })?,
                _ => w.skip(wire)?,
            }
            Ok(())
        })?;
        Ok(v)
    }
}

/// Encodes the sensor's answers from messages kept across cycles.
#[derive(Debug)]
pub struct SensorEncoder {
    guidance: proto::EgmSensor,
    joints: proto::EgmSensor,
    path: proto::EgmSensorPathCorr,
}

impl Default for SensorEncoder {
    fn default() -> Self {
        Self::new()
    }
}

fn header(seqno: u32, tm: u32, mtype: proto::egm_header::MessageType) -> proto::EgmHeader {
    proto::EgmHeader { seqno: Some(seqno), tm: Some(tm), mtype: Some(mtype as i32) }
}

fn encode_into(msg: &impl Message, out: &mut [u8]) -> Result<usize, DecodeError> {
    let cap = out.len();
    let mut w: &mut [u8] = out;
    msg.encode(&mut w).map_err(|_| DecodeError::Malformed("buffer too small"))?;
    Ok(cap - w.len())
}

impl SensorEncoder {
    /// Encoders for position guidance and path correction.
    pub fn new() -> Self {
        use proto::egm_header::MessageType;
        Self {
            guidance: proto::EgmSensor {
                header: Some(header(0, 0, MessageType::MsgtypeCorrection)),
                planned: Some(proto::EgmPlanned {
                    cartesian: Some(proto::EgmPose {
                        pos: Some(proto::EgmCartesian::default()),
                        orient: Some(proto::EgmQuaternion { u0: 1.0, ..Default::default() }),
                        euler: None,
                    }),
                    ..Default::default()
                }),
                ..Default::default()
            },
            joints: proto::EgmSensor {
                header: Some(header(0, 0, MessageType::MsgtypeCorrection)),
                planned: Some(proto::EgmPlanned {
                    joints: Some(proto::EgmJoints { joints: Vec::with_capacity(6) }),
                    ..Default::default()
                }),
                ..Default::default()
            },
            path: proto::EgmSensorPathCorr {
                header: Some(header(0, 0, MessageType::MsgtypePathCorrection)),
                path_corr: Some(proto::EgmPathCorr::default()),
            },
        }
    }

    /// Position guidance to `pos` (mm) and `orient` (u0 u1 u2 u3): the
    /// message's length in `out`.
    pub fn pose(
        &mut self,
        seqno: u32,
        tm: u32,
        pos: &[f64; 3],
        orient: &[f64; 4],
        out: &mut [u8],
    ) -> Result<usize, DecodeError> {
        if !pos.iter().chain(orient).all(|v| v.is_finite()) {
            return Err(DecodeError::Field("pose not finite"));
        }
        if let Some(h) = self.guidance.header.as_mut() {
            h.seqno = Some(seqno);
            h.tm = Some(tm);
        }
        if let Some(c) = self.guidance.planned.as_mut().and_then(|p| p.cartesian.as_mut()) {
            c.pos = Some(proto::EgmCartesian { x: pos[0], y: pos[1], z: pos[2] });
            c.orient = Some(proto::EgmQuaternion { u0: orient[0], u1: orient[1], u2: orient[2], u3: orient[3] });
        }
        encode_into(&self.guidance, out)
    }

    /// Joint guidance to `joints` (deg): the message's length in `out`.
    /// Allocation-free (the message's vector keeps its capacity).
    pub fn joints(&mut self, seqno: u32, tm: u32, joints: &[f64; 6], out: &mut [u8]) -> Result<usize, DecodeError> {
        if !joints.iter().all(|v| v.is_finite()) {
            return Err(DecodeError::Field("joints not finite"));
        }
        if let Some(h) = self.joints.header.as_mut() {
            h.seqno = Some(seqno);
            h.tm = Some(tm);
        }
        if let Some(j) = self.joints.planned.as_mut().and_then(|p| p.joints.as_mut()) {
            j.joints.clear();
            j.joints.extend_from_slice(joints);
        }
        encode_into(&self.joints, out)
    }

    /// A path correction `pos` (mm, in the sensor tool frame) measured
    /// `age` ms ago.
    pub fn path_correction(
        &mut self,
        seqno: u32,
        tm: u32,
        pos: &[f64; 3],
        age: u32,
        out: &mut [u8],
    ) -> Result<usize, DecodeError> {
        if !pos.iter().all(|v| v.is_finite()) {
            return Err(DecodeError::Field("correction not finite"));
        }
        if let Some(h) = self.path.header.as_mut() {
            h.seqno = Some(seqno);
            h.tm = Some(tm);
        }
        self.path.path_corr =
            Some(proto::EgmPathCorr { pos: proto::EgmCartesian { x: pos[0], y: pos[1], z: pos[2] }, age });
        encode_into(&self.path, out)
    }
}

/// The robot's message of one cycle (the emulator's side).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotFrame {
    /// Cycle count.
    pub seqno: u32,
    /// Time, ms.
    pub tm: u32,
    /// Flange position, mm.
    pub position: [f64; 3],
    /// Flange orientation, u0 u1 u2 u3.
    pub orientation: [f64; 4],
    /// Joints, deg.
    pub joints: [f64; 6],
    /// The force channel, if the robot has one.
    pub force: Option<[f64; 6]>,
    /// Digital inputs for `RAPIDfromRobot.dnum` (input `n` high: `dnum[n]` = 1).
    pub inputs: u16,
}

/// Encodes [`EgmRobot`](proto::EgmRobot) messages (the emulator's side).
#[derive(Debug)]
pub struct RobotEncoder {
    msg: proto::EgmRobot,
}

impl Default for RobotEncoder {
    fn default() -> Self {
        Self::new()
    }
}

impl RobotEncoder {
    /// An encoder: motors on, EGM running, RAPID running.
    pub fn new() -> Self {
        use proto::egm_mci_state::MciStateType;
        use proto::egm_motor_state::MotorStateType;
        use proto::egm_rapid_ctrl_exec_state::RapidCtrlExecStateType;
        Self {
            msg: proto::EgmRobot {
                header: Some(header(0, 0, proto::egm_header::MessageType::MsgtypeData)),
                feed_back: Some(proto::EgmFeedBack {
                    joints: Some(proto::EgmJoints { joints: vec![0.0; 6] }),
                    cartesian: Some(proto::EgmPose::default()),
                    ..Default::default()
                }),
                motor_state: Some(proto::EgmMotorState { state: MotorStateType::MotorsOn as i32 }),
                mci_state: Some(proto::EgmMciState { state: MciStateType::MciRunning as i32 }),
                rapid_exec_state: Some(proto::EgmRapidCtrlExecState {
                    state: RapidCtrlExecStateType::RapidRunning as i32,
                }),
                rapi_dfrom_robot: Some(proto::EgmRapiDdata { dig_val: Some(false), dnum: vec![0.0; 16] }),
                ..Default::default()
            },
        }
    }

    /// `frame` into `out`: its length.
    pub fn encode(&mut self, frame: &RobotFrame, out: &mut [u8]) -> Result<usize, DecodeError> {
        if let Some(h) = self.msg.header.as_mut() {
            h.seqno = Some(frame.seqno);
            h.tm = Some(frame.tm);
        }
        if let Some(fb) = self.msg.feed_back.as_mut() {
            if let Some(j) = fb.joints.as_mut() {
                j.joints.clear();
                j.joints.extend_from_slice(&frame.joints);
            }
            let [x, y, z] = frame.position;
            let [u0, u1, u2, u3] = frame.orientation;
            fb.cartesian = Some(proto::EgmPose {
                pos: Some(proto::EgmCartesian { x, y, z }),
                orient: Some(proto::EgmQuaternion { u0, u1, u2, u3 }),
                euler: None,
            });
        }
        match (&frame.force, self.msg.measured_force.as_mut()) {
            (Some(f), Some(m)) => {
                m.force.clear();
                m.force.extend_from_slice(f);
            }
            (Some(f), None) => {
                self.msg.measured_force = Some(proto::EgmMeasuredForce { fc_active: Some(false), force: f.to_vec() })
            }
            (None, _) => self.msg.measured_force = None,
        }
        if let Some(r) = self.msg.rapi_dfrom_robot.as_mut() {
            for (i, d) in r.dnum.iter_mut().enumerate() {
                *d = f64::from((frame.inputs >> i) & 1);
            }
        }
        encode_into(&self.msg, out)
    }
}

/// A sensor's answer as the robot reads it (the emulator's side).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Guidance {
    /// Position guidance: position mm, orientation u0..u3.
    Pose([f64; 3], [f64; 4]),
    /// Joint guidance: the first six joints, deg.
    Joints([f64; 6]),
    /// Path correction: the offset, mm, and its age, ms.
    Path([f64; 3], u32),
}

/// Any answer of the sensor (the emulator's side): `(seqno, what it asks)`,
/// by the header's `mtype`.
pub fn decode_answer(bytes: &[u8]) -> Result<(u32, Guidance), DecodeError> {
    use proto::egm_header::MessageType;
    let bad = |_| DecodeError::Malformed("protobuf");
    // Both messages start with the header (field 1).
    let head = proto::EgmSensorPathCorr::decode(bytes).ok().and_then(|m| m.header);
    if head.and_then(|h| h.mtype) == Some(MessageType::MsgtypePathCorrection as i32) {
        let m = proto::EgmSensorPathCorr::decode(bytes).map_err(bad)?;
        let seqno = m.header.and_then(|h| h.seqno).ok_or(DecodeError::Missing("header.seqno"))?;
        let c = m.path_corr.ok_or(DecodeError::Missing("pathCorr"))?;
        return Ok((seqno, Guidance::Path([c.pos.x, c.pos.y, c.pos.z], c.age)));
    }
    let msg = proto::EgmSensor::decode(bytes).map_err(bad)?;
    let seqno = msg.header.and_then(|h| h.seqno).ok_or(DecodeError::Missing("header.seqno"))?;
    let planned = msg.planned.ok_or(DecodeError::Missing("planned"))?;
    if let Some(pose) = planned.cartesian {
        let p = pose.pos.ok_or(DecodeError::Missing("planned.cartesian.pos"))?;
        let q = pose.orient.ok_or(DecodeError::Missing("planned.cartesian.orient"))?;
        return Ok((seqno, Guidance::Pose([p.x, p.y, p.z], [q.u0, q.u1, q.u2, q.u3])));
    }
    let j = planned.joints.ok_or(DecodeError::Missing("planned.cartesian or planned.joints"))?.joints;
    if j.len() < 6 {
        return Err(DecodeError::Missing("planned.joints: six values"));
    }
    Ok((seqno, Guidance::Joints(std::array::from_fn(|i| j[i]))))
}

/// The target pose of a sensor's answer (the emulator's side): `(seqno,
/// position mm, orientation u0..u3)`.
pub fn decode_guidance(bytes: &[u8]) -> Result<(u32, [f64; 3], [f64; 4]), DecodeError> {
    let msg = proto::EgmSensor::decode(bytes).map_err(|_| DecodeError::Malformed("protobuf"))?;
    let seqno = msg.header.and_then(|h| h.seqno).ok_or(DecodeError::Missing("header.seqno"))?;
    let pose = msg.planned.and_then(|p| p.cartesian).ok_or(DecodeError::Missing("planned.cartesian"))?;
    let p = pose.pos.ok_or(DecodeError::Missing("planned.cartesian.pos"))?;
    let q = pose.orient.ok_or(DecodeError::Missing("planned.cartesian.orient"))?;
    Ok((seqno, [p.x, p.y, p.z], [q.u0, q.u1, q.u2, q.u3]))
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    fn opt<T: std::fmt::Debug + Clone + 'static>(s: impl Strategy<Value = T> + 'static) -> BoxedStrategy<Option<T>> {
        prop::option::of(s).boxed()
    }

    fn doubles(n: usize) -> impl Strategy<Value = Vec<f64>> {
        prop::collection::vec(-1e6..1e6f64, 0..n)
    }

    prop_compose! {
        fn robot_message()(
            seqno in opt(any::<u32>()), tm in opt(any::<u32>()),
            joints in opt(doubles(9)),
            pos in opt(prop::array::uniform3(-1e4..1e4f64)),
            orient in opt(prop::array::uniform4(-1.0..1.0f64)),
            motors in opt(0..3i32), rapid in opt(0..3i32),
            force in opt(doubles(8)), dnum in opt(doubles(20)),
            planned in opt(doubles(6)), util in opt(0.0..100.0f64),
        ) -> proto::EgmRobot {
            proto::EgmRobot {
                header: Some(proto::EgmHeader { seqno, tm, mtype: Some(2) }),
                feed_back: Some(proto::EgmFeedBack {
                    joints: joints.map(|joints| proto::EgmJoints { joints }),
                    cartesian: Some(proto::EgmPose {
                        pos: pos.map(|[x, y, z]| proto::EgmCartesian { x, y, z }),
                        orient: orient.map(|[u0, u1, u2, u3]| proto::EgmQuaternion { u0, u1, u2, u3 }),
                        euler: None,
                    }),
                    ..Default::default()
                }),
                planned: planned.map(|joints| proto::EgmPlanned { joints: Some(proto::EgmJoints { joints }), ..Default::default() }),
                motor_state: motors.map(|state| proto::EgmMotorState { state }),
                rapid_exec_state: rapid.map(|state| proto::EgmRapidCtrlExecState { state }),
                measured_force: force.map(|force| proto::EgmMeasuredForce { fc_active: Some(true), force }),
                rapi_dfrom_robot: dnum.map(|dnum| proto::EgmRapiDdata { dig_val: None, dnum }),
                utilization_rate: util,
                ..Default::default()
            }
        }
    }

    fn check_against(v: &RobotView, m: &proto::EgmRobot) -> Result<(), TestCaseError> {
        let h = m.header.unwrap_or_default();
        prop_assert_eq!(v.seqno, h.seqno);
        prop_assert_eq!(v.tm, h.tm);
        let fb = m.feed_back.clone().unwrap_or_default();
        let joints = fb.joints.map(|j| j.joints).unwrap_or_default();
        prop_assert_eq!(v.joints.count, joints.len());
        prop_assert_eq!(v.joints.as_slice(), &joints[..joints.len().min(6)]);
        let c = fb.cartesian.unwrap_or_default();
        prop_assert_eq!(v.position, c.pos.map(|p| [p.x, p.y, p.z]));
        prop_assert_eq!(v.orientation, c.orient.map(|q| [q.u0, q.u1, q.u2, q.u3]));
        prop_assert_eq!(v.motors, m.motor_state.map(|s| s.state));
        prop_assert_eq!(v.rapid, m.rapid_exec_state.map(|s| s.state));
        let force = m.measured_force.clone().map(|f| f.force).unwrap_or_default();
        prop_assert_eq!(v.force.as_slice(), &force[..force.len().min(6)]);
        let dnum = m.rapi_dfrom_robot.clone().map(|f| f.dnum).unwrap_or_default();
        prop_assert_eq!(v.dnum.count, dnum.len());
        Ok(())
    }

    proptest! {
        /// prost's encoding read by the walker gives prost's values.
        #[test]
        fn the_walker_reads_what_prost_wrote(m in robot_message()) {
            let bytes = m.encode_to_vec();
            let v = RobotDecoder.decode(&bytes).unwrap();
            check_against(&v, &m)?;
        }

        /// Any bytes: no panic; where prost decodes them and the walker
        /// does too, they agree.
        #[test]
        fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..300)) {
            let walked = RobotDecoder.decode(&bytes);
            if let (Ok(v), Ok(m)) = (walked, proto::EgmRobot::decode(&bytes[..])) {
                // prost keeps the last value of a repeated scalar field
                // occurrence as the walker does; compare the header only
                // where both read it.
                prop_assert_eq!(v.seqno, m.header.and_then(|h| h.seqno));
            }
            let _ = decode_guidance(&bytes);
        }

        #[test]
        fn guidance_round_trips(seqno in any::<u32>(), tm in any::<u32>(),
                                pos in prop::array::uniform3(-1e4..1e4f64), q in prop::array::uniform4(-1.0..1.0f64)) {
            let mut out = [0u8; 256];
            let n = SensorEncoder::new().pose(seqno, tm, &pos, &q, &mut out).unwrap();
            prop_assert_eq!(decode_guidance(&out[..n]), Ok((seqno, pos, q)));
            let m = proto::EgmSensor::decode(&out[..n]).unwrap();
            prop_assert_eq!(m.header.unwrap().mtype, Some(proto::egm_header::MessageType::MsgtypeCorrection as i32));
        }

        #[test]
        fn robot_frames_round_trip(seqno in any::<u32>(), pos in prop::array::uniform3(-1e4..1e4f64),
                                   q in prop::array::uniform4(-1.0..1.0f64), j in prop::array::uniform6(-360.0..360.0f64),
                                   f in opt(prop::array::uniform6(-500.0..500.0f64)), inputs in any::<u16>()) {
            let frame = RobotFrame { seqno, tm: seqno.wrapping_mul(4), position: pos, orientation: q, joints: j, force: f, inputs };
            let mut out = [0u8; 1024];
            let n = RobotEncoder::new().encode(&frame, &mut out).unwrap();
            let v = RobotDecoder.decode(&out[..n]).unwrap();
            prop_assert_eq!(v.seqno, Some(seqno));
            prop_assert_eq!(v.position, Some(pos));
            prop_assert_eq!(v.orientation, Some(q));
            prop_assert_eq!(v.joints.as_slice(), &j[..]);
            prop_assert_eq!(v.force.count, if f.is_some() { 6 } else { 0 });
            for i in 0..16 { prop_assert_eq!(v.dnum.values[i] != 0.0, (inputs >> i) & 1 == 1); }
        }
    }

    proptest! {
        #[test]
        fn joint_guidance_round_trips(seqno in any::<u32>(), tm in any::<u32>(),
                                      j in prop::array::uniform6(-400.0..400.0f64)) {
            let mut out = [0u8; 256];
            let mut enc = SensorEncoder::new();
            // Twice through one encoder: the kept vector is refilled, not appended to.
            enc.joints(seqno.wrapping_sub(1), tm, &[0.0; 6], &mut out).unwrap();
            let n = enc.joints(seqno, tm, &j, &mut out).unwrap();
            prop_assert_eq!(decode_answer(&out[..n]), Ok((seqno, Guidance::Joints(j))));
            let m = proto::EgmSensor::decode(&out[..n]).unwrap();
            prop_assert_eq!(m.planned.unwrap().joints.unwrap().joints, j.to_vec());
        }

        #[test]
        fn path_corrections_round_trip(seqno in any::<u32>(), pos in prop::array::uniform3(-1e3..1e3f64),
                                       age in any::<u32>()) {
            let mut out = [0u8; 256];
            let n = SensorEncoder::new().path_correction(seqno, 0, &pos, age, &mut out).unwrap();
            prop_assert_eq!(decode_answer(&out[..n]), Ok((seqno, Guidance::Path(pos, age))));
        }

        #[test]
        fn any_answer_decodes_as_its_kind(seqno in any::<u32>(), pos in prop::array::uniform3(-1e4..1e4f64),
                                          q in prop::array::uniform4(-1.0..1.0f64)) {
            let mut out = [0u8; 256];
            let n = SensorEncoder::new().pose(seqno, 0, &pos, &q, &mut out).unwrap();
            prop_assert_eq!(decode_answer(&out[..n]), Ok((seqno, Guidance::Pose(pos, q))));
        }
    }

    #[test]
    fn path_correction_encodes() {
        let mut out = [0u8; 128];
        let n = SensorEncoder::new().path_correction(7, 28, &[0.0, 1.5, -0.5], 4, &mut out).unwrap();
        let m = proto::EgmSensorPathCorr::decode(&out[..n]).unwrap();
        let c = m.path_corr.unwrap();
        assert_eq!((c.pos.x, c.pos.y, c.pos.z, c.age), (0.0, 1.5, -0.5, 4));
        assert_eq!(m.header.unwrap().seqno, Some(7));
    }

    #[test]
    fn truncated_and_bad_wire_types_are_refused() {
        let mut out = [0u8; 1024];
        let frame = RobotFrame { seqno: 3, orientation: [1.0, 0.0, 0.0, 0.0], ..Default::default() };
        let n = RobotEncoder::new().encode(&frame, &mut out).unwrap();
        for cut in 1..n {
            // A cut inside a field is refused; a cut between top-level
            // fields is a shorter valid message.
            if let Ok(v) = RobotDecoder.decode(&out[..cut]) {
                assert_eq!(v.seqno, Some(3));
            }
        }
        // Field 1 (header) as a varint: the wrong wire type.
        assert!(RobotDecoder.decode(&[0x08, 0x01]).is_err());
        // A group (wire type 3).
        assert!(RobotDecoder.decode(&[0x7b]).is_err());
    }
}
