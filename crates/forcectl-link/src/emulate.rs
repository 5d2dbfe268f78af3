//! The robot's side of a link, served from a simulated cell: a test and
//! demo tool (`forcectl emulate`), loopback by default.
//!
//! Each period the emulator advances the simulated robot one cycle
//! ([`SimRobot::step`]), sends the robot's packet ([`RobotSide::encode`])
//! and, with a sensor, one Net F/T record; waits up to one period for the
//! answer, applies it ([`RobotSide::decode`]) to the commanded pose
//! and commands the simulated robot. A cycle without a valid answer in time
//! is counted late, and the robot holds its commanded pose, as KUKA's and
//! ABB's controllers do; after `max_late` late cycles in a row it stops, as
//! they do.
//!
//! Faults can be injected at chosen cycles ([`Inject`]) to test the
//! driver's handling.

use std::time::{Duration, Instant};

use forcectl_model::Chain;
use nalgebra::{Isometry3, SVector};

use crate::netft::{Command, Record, Request, Scale};
use crate::transport::Peer;
use crate::{DecodeError, egm, pose, rsi};

/// What the simulated robot shows each cycle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimState {
    /// The flange pose, base frame, m.
    pub flange: Isometry3<f64>,
    /// Joints, rad.
    pub joints: [f64; 6],
    /// The force sensor's channels (unused ones zero).
    pub channels: [f64; 6],
    /// Digital inputs, bit `n` is input `n`.
    pub inputs: u64,
}

/// A simulated robot the emulator steps.
pub trait SimRobot {
    /// Advances one robot period; the state at its end.
    fn step(&mut self) -> SimState;
    /// The flange pose the robot's controller goes to from now on.
    fn command(&mut self, flange: &Isometry3<f64>);
}

/// A robot protocol, the robot's side.
pub trait RobotSide {
    /// The robot's packet of cycle `k` showing `s`.
    fn encode(&mut self, k: u64, s: &SimState, out: &mut [u8]) -> Result<usize, DecodeError>;
    /// The sequence of cycle `k` (what an answer echoes).
    fn seq(&self, k: u64) -> u64;
    /// An answer: the new commanded flange pose from `commanded`, and the
    /// sequence it answers (RSI: its IPOC; EGM: none, `None`).
    fn decode(
        &mut self,
        bytes: &[u8],
        commanded: &Isometry3<f64>,
    ) -> Result<(Isometry3<f64>, Option<u64>), DecodeError>;
    /// The answer last decoded is the one the robot follows.
    fn accept(&mut self) {}
    /// Commands the robot was given with a joint beyond its limits (an arm
    /// model is needed to know: 0 without one).
    fn beyond_limits(&self) -> u64 {
        0
    }
}

/// The commanded joints of a robot taking joint corrections: its arm
/// model, the joints it follows, and the commands beyond the limits.
#[derive(Debug)]
pub struct JointFollower {
    chain: Chain<f64, 6>,
    base: Isometry3<f64>,
    q: Option<SVector<f64, 6>>,
    pending: Option<SVector<f64, 6>>,
    /// Accepted commands with a joint outside its limits.
    pub beyond_limits: u64,
}

impl JointFollower {
    /// Follows joints of `chain` (flange at its tip).
    pub fn new(chain: Chain<f64, 6>) -> Self {
        Self { chain, base: Isometry3::identity(), q: None, pending: None, beyond_limits: 0 }
    }

    /// The robot shows `s`: the first one starts the commanded joints.
    fn show(&mut self, s: &SimState) {
        if self.q.is_none() {
            let q = SVector::from(s.joints);
            self.base = s.flange * self.chain.fk_tip(&q).inverse();
            self.q = Some(q);
        }
    }

    /// The flange pose of `q` (rad), kept as the pending command.
    fn go(&mut self, q: SVector<f64, 6>) -> Result<Isometry3<f64>, DecodeError> {
        if !q.iter().all(|v| v.is_finite()) {
            return Err(DecodeError::Field("joints not finite"));
        }
        self.pending = Some(q);
        Ok(self.base * self.chain.fk_tip(&q))
    }

    fn accept(&mut self) {
        if let Some(q) = self.pending.take() {
            self.beyond_limits += u64::from(!self.chain.within_limits(&q));
            self.q = Some(q);
        }
    }
}

/// KUKA RSI's robot side: IPOC counts the period in ms from `ipoc0`;
/// `RKorr` is applied as a relative correction in the base frame, `AKorr`
/// (with an arm model, [`RsiRobot::with_arm`]) as relative axis
/// corrections in deg.
#[derive(Debug)]
pub struct RsiRobot {
    sen_type: rsi::SenType,
    decoder: rsi::SensorDecoder,
    period_ms: u64,
    ipoc0: u64,
    arm: Option<JointFollower>,
}

impl RsiRobot {
    /// Answers of type `sen_type` expected, `period_ms` per cycle; `RKorr` only.
    pub fn new(sen_type: rsi::SenType, period_ms: u64) -> Self {
        Self { sen_type, decoder: rsi::SensorDecoder::new(), period_ms, ipoc0: 1_000_000, arm: None }
    }

    /// The same, taking `AKorr` too, with the arm `chain`.
    pub fn with_arm(mut self, chain: Chain<f64, 6>) -> Self {
        self.arm = Some(JointFollower::new(chain));
        self
    }
}

impl RobotSide for RsiRobot {
    fn encode(&mut self, k: u64, s: &SimState, out: &mut [u8]) -> Result<usize, DecodeError> {
        if let Some(a) = self.arm.as_mut() {
            a.show(s);
        }
        let msg = rsi::RobotMessage {
            ipoc: self.seq(k),
            rist: pose::to_xyzabc(&s.flange),
            aipos: s.joints.map(f64::to_degrees),
            delay: 0,
            inputs: s.inputs,
        };
        rsi::encode_robot(&msg, out)
    }

    fn seq(&self, k: u64) -> u64 {
        self.ipoc0 + k * self.period_ms
    }

    fn decode(
        &mut self,
        bytes: &[u8],
        commanded: &Isometry3<f64>,
    ) -> Result<(Isometry3<f64>, Option<u64>), DecodeError> {
        let m = self.decoder.decode(bytes, &self.sen_type)?;
        match (m.korr, self.arm.as_mut()) {
            (rsi::Korr::Cartesian(k), _) => {
                let step = pose::from_xyzabc(&k);
                let (dt, dr) = pose::base_step(&Isometry3::identity(), &step);
                Ok((pose::apply_base_step(commanded, &dt, &dr), Some(m.ipoc)))
            }
            (rsi::Korr::Axis(k), Some(a)) => {
                let q = a.q.ok_or(DecodeError::Field("AKorr before the first packet"))?;
                let flange = a.go(q + SVector::from(k.map(f64::to_radians)))?;
                Ok((flange, Some(m.ipoc)))
            }
            (rsi::Korr::Axis(_), None) => Err(DecodeError::Field("AKorr: the emulator has no arm model")),
        }
    }

    fn accept(&mut self) {
        if let Some(a) = self.arm.as_mut() {
            a.accept();
        }
    }

    fn beyond_limits(&self) -> u64 {
        self.arm.as_ref().map_or(0, |a| a.beyond_limits)
    }
}

/// ABB EGM's robot side: position guidance (`EGMRunPose`), joint guidance
/// (`EGMRunJoint`, with an arm model) or path correction (`EGMMoveL` on a
/// path that stands at the first pose shown, the correction in that pose's
/// tool frame); answers of another kind are refused, as the robot's
/// running instruction does.
#[derive(Debug, Default)]
pub struct EgmRobot {
    encoder: egm::RobotEncoder,
    /// Send the force channels in `measuredForce`.
    pub force_in_packet: bool,
    mode: EgmMode,
    arm: Option<JointFollower>,
    origin: Option<Isometry3<f64>>,
}

/// What an EGM robot's RAPID program runs.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EgmMode {
    /// `EGMRunPose`.
    #[default]
    Pose,
    /// `EGMRunJoint`.
    Joint,
    /// `EGMMoveL` with path correction.
    Path,
}

impl EgmRobot {
    /// A robot running `mode`; joint guidance needs the arm `chain`.
    pub fn new(mode: EgmMode, chain: Option<Chain<f64, 6>>) -> Self {
        Self { mode, arm: chain.map(JointFollower::new), ..Self::default() }
    }
}

impl RobotSide for EgmRobot {
    fn encode(&mut self, k: u64, s: &SimState, out: &mut [u8]) -> Result<usize, DecodeError> {
        if let Some(a) = self.arm.as_mut() {
            a.show(s);
        }
        self.origin.get_or_insert(s.flange);
        let (position, orientation) = pose::to_egm(&s.flange);
        let frame = egm::RobotFrame {
            seqno: k as u32,
            tm: k as u32,
            position,
            orientation,
            joints: s.joints.map(f64::to_degrees),
            force: self.force_in_packet.then_some(s.channels),
            inputs: s.inputs as u16,
        };
        self.encoder.encode(&frame, out)
    }

    fn seq(&self, k: u64) -> u64 {
        k
    }

    fn decode(&mut self, bytes: &[u8], _: &Isometry3<f64>) -> Result<(Isometry3<f64>, Option<u64>), DecodeError> {
        let (_, g) = egm::decode_answer(bytes)?;
        let target = match (self.mode, g) {
            (EgmMode::Pose, egm::Guidance::Pose(p, q)) => {
                pose::from_egm(&p, &q).ok_or(DecodeError::Field("planned.cartesian"))?
            }
            (EgmMode::Joint, egm::Guidance::Joints(j)) => {
                let a = self.arm.as_mut().ok_or(DecodeError::Field("planned.joints: the emulator has no arm model"))?;
                a.go(SVector::from(j.map(f64::to_radians)))?
            }
            (EgmMode::Path, egm::Guidance::Path(c, _)) => {
                let o = self.origin.ok_or(DecodeError::Field("pathCorr before the first packet"))?;
                let offset = nalgebra::Vector3::new(c[0], c[1], c[2]) * pose::MM;
                if !offset.iter().all(|v| v.is_finite()) {
                    return Err(DecodeError::Field("pathCorr not finite"));
                }
                Isometry3::from_parts((o.translation.vector + o.rotation * offset).into(), o.rotation)
            }
            _ => return Err(DecodeError::Field("an answer of another kind than the running EGM instruction")),
        };
        Ok((target, None))
    }

    fn accept(&mut self) {
        if let Some(a) = self.arm.as_mut() {
            a.accept();
        }
    }

    fn beyond_limits(&self) -> u64 {
        self.arm.as_ref().map_or(0, |a| a.beyond_limits)
    }
}

/// Faults to inject, each at a cycle (`None`: never).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Inject {
    /// Drop this cycle's robot packet and the next `lose_count - 1`.
    pub lose: Option<u64>,
    /// How many packets `lose` drops.
    pub lose_count: u64,
    /// Send this cycle's robot packet twice.
    pub duplicate: Option<u64>,
    /// Send this cycle's packet after the next one's.
    pub reorder: Option<u64>,
    /// End this cycle before its answer can come (the answer is late).
    pub late: Option<u64>,
    /// Stop sending robot packets from this cycle on.
    pub silent: Option<u64>,
    /// Stop the sensor stream from this cycle on.
    pub sensor_stop: Option<u64>,
    /// Add 500 N to Fx from this cycle on.
    pub sensor_jump: Option<u64>,
    /// Send a malformed packet in place of this cycle's.
    pub malformed: Option<u64>,
    /// Send a copy of this cycle's packet from another address first.
    pub stranger: Option<u64>,
}

/// How the emulation went.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Report {
    /// Cycles served.
    pub cycles: u64,
    /// Cycles answered in time.
    pub answered: u64,
    /// Cycles without a valid answer in time (the robot's late count).
    pub late: u64,
    /// Answers refused (malformed, wrong type, wrong IPOC).
    pub rejected: u64,
    /// Whether the robot stopped after `max_late` late cycles in a row.
    pub broke_off: bool,
    /// The largest per-cycle translation of the commanded pose, nm.
    pub max_step_nm: u64,
    /// Joint commands beyond the arm's limits (robot sides with an arm model).
    pub beyond_limits: u64,
}

/// The emulator's set-up.
#[derive(Debug)]
pub struct Emulator {
    /// The robot socket, to the driver.
    pub robot: Peer,
    /// The sensor socket and its calibration; the stream starts when the
    /// driver's START request comes (from anyone: the sensor answers whoever asks).
    pub sensor: Option<(Peer, Scale)>,
    /// Another socket for [`Inject::stranger`].
    pub stranger: Option<Peer>,
    /// The period.
    pub period: Duration,
    /// Late cycles in a row after which the robot stops (0: never).
    pub max_late: u64,
    /// Wait for the first answer this long before counting late cycles (the
    /// driver starting up).
    pub attach: Duration,
    /// Faults to inject.
    pub inject: Inject,
}

impl Emulator {
    /// Serves `cycles` cycles of `sim` through `side`, paced at the period,
    /// or until `stop()` says so (checked once per cycle).
    pub fn run(
        &mut self,
        sim: &mut dyn SimRobot,
        side: &mut dyn RobotSide,
        cycles: u64,
        stop: &dyn Fn() -> bool,
    ) -> std::io::Result<Report> {
        let mut report = Report::default();
        let mut out = [0u8; 4096];
        let mut held: Option<([u8; 4096], usize)> = None;
        let mut commanded: Option<Isometry3<f64>> = None;
        let mut streaming = false;
        let mut rdt = 0u32;
        let mut late_run = 0u64;
        let mut attached = false;
        let mut last: Option<SimState> = None;
        let mut owed = false;
        let begin = Instant::now();
        let inj = self.inject;
        let at = |x: Option<u64>, k: u64| x == Some(k);
        let from = |x: Option<u64>, k: u64| x.is_some_and(|c| k >= c);
        for k in 0..cycles {
            if stop() {
                break;
            }
            let t0 = begin + self.period * k as u32;
            let now = Instant::now();
            if t0 > now {
                std::thread::sleep(t0 - now);
            }
            // The robot stands still until the driver first answers: the
            // simulation advances only from then on.
            // Every step is followed by exactly one command (the simulated
            // controllers take them alternately).
            let stepped = attached || last.is_none();
            let s = match last {
                Some(s) if !stepped => s,
                _ => {
                    owed = true;
                    sim.step()
                }
            };
            last = Some(s);
            let c = *commanded.get_or_insert(s.flange);
            let n = side.encode(k, &s, &mut out).map_err(std::io::Error::other)?;
            report.cycles += 1;
            // The sensor: START/STOP requests, then this cycle's record.
            if let Some((peer, scale)) = self.sensor.as_mut() {
                while peer.recv_until(Instant::now(), true)? {
                    match Request::decode(peer.data()).map(|r| r.command) {
                        Ok(Command::StartRealtime | Command::StartBuffered) => streaming = true,
                        Ok(Command::Stop) => streaming = false,
                        _ => {}
                    }
                }
                if streaming && !from(inj.sensor_stop, k) {
                    let mut w = s.channels;
                    if from(inj.sensor_jump, k) {
                        w[0] += 500.0;
                    }
                    let r = Record { rdt_sequence: rdt, ft_sequence: rdt, status: 0, counts: scale.counts(&w) };
                    rdt = rdt.wrapping_add(1);
                    peer.send(&r.encode())?;
                }
            }
            // The robot packet, with the faults of this cycle.
            let lost = inj.lose.is_some_and(|c| k >= c && k < c + inj.lose_count.max(1));
            if from(inj.silent, k) || lost {
            } else if at(inj.malformed, k) {
                self.robot.send(b"<Rob Type=\"KUKA\"><RIst X=\"1\"")?;
            } else if at(inj.reorder, k) {
                let mut b = [0u8; 4096];
                b[..n].copy_from_slice(&out[..n]);
                held = Some((b, n));
            } else {
                if at(inj.stranger, k)
                    && let Some(st) = &self.stranger
                {
                    st.send(&out[..n])?;
                }
                self.robot.send(&out[..n])?;
                if at(inj.duplicate, k) {
                    self.robot.send(&out[..n])?;
                }
                if let Some((b, m)) = held.take() {
                    self.robot.send(&b[..m])?;
                }
            }
            // The answer, within one period of the packet leaving (a cycle
            // that starts late, the emulator's own jitter, is not charged
            // to the driver).
            let end = if at(inj.late, k) { Instant::now() } else { Instant::now() + self.period };
            let want = side.seq(k);
            let mut got = false;
            let mut new_cmd = c;
            while self.robot.recv_until(end, false)? {
                match side.decode(self.robot.data(), &new_cmd) {
                    Ok((target, seq)) if seq.is_none_or(|q| q == want) => {
                        side.accept();
                        new_cmd = target;
                        got = true;
                        // EGM: the newest answer counts; RSI: one per IPOC.
                        if seq.is_some() {
                            break;
                        }
                    }
                    Ok(_) => {} // an answer to an earlier cycle
                    Err(_) => report.rejected += 1,
                }
            }
            if got {
                attached = true;
                report.answered += 1;
                late_run = 0;
                let step = (new_cmd.translation.vector - c.translation.vector).norm();
                report.max_step_nm = report.max_step_nm.max((step * 1e9) as u64);
                commanded = Some(new_cmd);
                if owed {
                    sim.command(&new_cmd);
                    owed = false;
                }
            } else {
                if owed && attached {
                    sim.command(&c);
                    owed = false;
                }
                if attached || begin.elapsed() > self.attach {
                    report.late += 1;
                    late_run += 1;
                    if self.max_late > 0 && late_run >= self.max_late {
                        report.broke_off = true;
                        break;
                    }
                }
            }
        }
        report.beyond_limits = side.beyond_limits();
        Ok(report)
    }
}
