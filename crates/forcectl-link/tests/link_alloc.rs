//! The driver's cycle allocates nothing: 10^5 cycles of `Link::receive` and
//! `Link::answer` against the emulator on loopback, over RSI with a Net F/T
//! stream and over EGM with the robot's force channel, under the
//! workspace's counting allocator (per thread: the emulator runs on its own
//! thread and is not counted).

#[allow(unreachable_pub, dead_code)]
#[path = "../../../tests/common/alloc_counter.rs"]
mod alloc_counter;

use std::net::SocketAddr;
use std::time::Duration;

use alloc_counter::{Counting, allocations_during};
use forcectl_link::emulate::{EgmRobot, Emulator, Inject, RobotSide, RsiRobot, SimRobot, SimState};
use forcectl_link::link::{Egm, Interface, Link, LinkConfig, NetFt, Rsi};
use forcectl_link::netft::Scale;
use forcectl_link::rsi::SenType;
use forcectl_link::transport::Peer;
use nalgebra::{Isometry3, Translation3};

#[global_allocator]
static ALLOC: Counting = Counting;

const CYCLES: u64 = 100_000;

/// A robot whose flange goes where it is commanded, with a force that
/// follows its height.
struct Follow {
    flange: Isometry3<f64>,
}

impl SimRobot for Follow {
    fn step(&mut self) -> SimState {
        let z = self.flange.translation.z;
        SimState {
            flange: self.flange,
            joints: [0.1; 6],
            channels: [0.0, 0.0, (0.5 - z) * 1e3, 0.0, 0.0, 0.0],
            inputs: 1,
        }
    }

    fn command(&mut self, flange: &Isometry3<f64>) {
        self.flange = *flange;
    }
}

fn addr(port: u16) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], port))
}

fn run<I: Interface>(interface: I, mut side: Box<dyn RobotSide + Send>, base: u16, sensor: bool) -> (u64, u64) {
    let (robot, drive, sensor_addr) = (addr(base), addr(base + 1), addr(base + 2));
    let emulator = std::thread::spawn(move || {
        let mut emu = Emulator {
            robot: Peer::bind(robot, drive).unwrap(),
            sensor: sensor.then(|| (Peer::bind(sensor_addr, drive).unwrap(), Scale::default())),
            stranger: None,
            period: Duration::from_micros(20),
            max_late: 0,
            attach: Duration::from_secs(5),
            inject: Inject::default(),
        };
        let mut sim = Follow { flange: Isometry3::from_parts(Translation3::new(0.4, 0.0, 0.5), Default::default()) };
        emu.run(&mut sim, side.as_mut(), CYCLES + 200, &|| false).unwrap()
    });
    let mut cfg = LinkConfig::for_period(Duration::from_millis(4));
    // Counted, not acted on, here: the loop runs as fast as loopback goes.
    cfg.max_late = u32::MAX;
    cfg.max_lost = u64::MAX;
    cfg.sensor_hold = Duration::from_secs(1);
    cfg.sensor_stop = Duration::from_secs(2);
    cfg.silence = Duration::from_secs(2);
    let netft = sensor.then(|| NetFt::new(Peer::bind(addr(base + 3), sensor_addr).unwrap(), Scale::default()));
    let mut link = Link::new(interface, Peer::bind(drive, robot).unwrap(), netft, cfg, None).unwrap();
    let mut allocations = 0;
    let mut cycles = 0;
    for k in 0..CYCLES {
        let (a, c) = allocations_during(|| link.receive());
        let c = c.unwrap();
        // Press down 1 µm per cycle.
        let target = c.state.flange * Translation3::new(0.0, 0.0, -1e-6);
        let (b, r) = allocations_during(|| link.answer(&target));
        r.unwrap();
        if k >= 10 {
            allocations += a + b;
            cycles += 1;
        }
    }
    link.stop(5);
    let report = emulator.join().unwrap();
    println!("{cycles} cycles, {allocations} allocations; emulator {report:?}; counters {:?}", link.counters);
    (cycles, allocations)
}

#[test]
fn rsi_codecs_allocate_nothing() {
    use forcectl_link::rsi::{
        Korr, RobotDecoder, RobotMessage, SensorDecoder, SensorMessage, encode_robot, encode_sensor,
    };
    let t = SenType::new("forcectl").unwrap();
    let mut out = [0u8; 1024];
    let n = encode_robot(&RobotMessage { ipoc: 4, rist: [1.0; 6], ..Default::default() }, &mut out).unwrap();
    let mut d = RobotDecoder::new();
    let mut s = SensorDecoder::new();
    d.decode(&out[..n]).unwrap();
    let (a, r) = allocations_during(|| d.decode(&out[..n]));
    r.unwrap();
    let mut ans = [0u8; 512];
    let (b, m) =
        allocations_during(|| encode_sensor(&SensorMessage { korr: Korr::Cartesian([0.5; 6]), ipoc: 4 }, &t, &mut ans));
    let m = m.unwrap();
    s.decode(&ans[..m], &t).unwrap();
    let (c, _) = allocations_during(|| s.decode(&ans[..m], &t));
    assert_eq!((a, b, c), (0, 0, 0));
}

#[test]
fn rsi_cycles_allocate_nothing() {
    let side = Box::new(RsiRobot::new(SenType::new("forcectl").unwrap(), 4));
    let (cycles, allocations) = run(Rsi::new(SenType::new("forcectl").unwrap(), 4), side, 49800, true);
    assert_eq!(cycles, CYCLES - 10);
    assert_eq!(allocations, 0);
}

#[test]
fn egm_cycles_allocate_nothing() {
    let mut side = EgmRobot::default();
    side.force_in_packet = true;
    let (cycles, allocations) = run(Egm::new(), Box::new(side), 49810, false);
    assert_eq!(cycles, CYCLES - 10);
    assert_eq!(allocations, 0);
}
