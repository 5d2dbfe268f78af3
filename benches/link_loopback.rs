//! A robot link's cycle on loopback at 4 ms, 10^4 cycles, against the
//! emulator (its own thread): the robot's packet in, the newest force
//! sample, the adaptive main tick of `benches/core.rs` (six force axes,
//! f64), the posture guard on the RIKO 106 of `models/`, the answer out.
//! Prints the receive-to-send latency (from the packet's arrival to the
//! answer leaving, per cycle) as p50 / p99 / max, and the deadline misses
//! (an answer later than the 4 ms period). KUKA RSI with an ATI Net F/T
//! stream (RKorr), and ABB EGM with the robot's force channel (position
//! guidance). Not a criterion benchmark: one run of wall-clock cycles.
//!
//! ```text
//! cargo bench --bench link_loopback
//! ```

use std::net::SocketAddr;
use std::time::Duration;

use forcectl_link::emulate::{EgmMode, EgmRobot, Emulator, Inject, RobotSide, RsiRobot, SimRobot, SimState};
use forcectl_link::link::{Egm, Interface, Link, LinkConfig, NetFt, Rsi};
use forcectl_link::netft::Scale;
use forcectl_link::posture::{PostureConfig, PostureGuard};
use forcectl_link::rsi::SenType;
use forcectl_link::transport::Peer;
use forcectl_model::{Chain, IkConfig};
use nalgebra::{Isometry3, SVector, Translation3};

mod common;
use common::TABLE;
use common::tick::{controller, tick_inputs};

const CYCLES: u64 = 10_000;
const PERIOD: Duration = Duration::from_millis(4);

/// The deburring cell's start joints, deg.
const AIPOS: [f64; 6] = [13.493399, -29.829115, 5.922753, 77.626975, -84.574193, -113.317788];

fn riko() -> Chain<f64, 6> {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/models/riko106.urdf");
    forcectl_model::urdf::load_chain::<6>(urdf, "base_link", "flange").unwrap().chain
}

/// A robot whose joints follow its commanded flange (inverse kinematics
/// from the last joints), with a force that grows as it presses along z.
struct Kinematic {
    chain: Chain<f64, 6>,
    q: SVector<f64, 6>,
    z0: f64,
}

impl SimRobot for Kinematic {
    fn step(&mut self) -> SimState {
        let flange = self.chain.fk_tip(&self.q);
        let f = (self.z0 - flange.translation.z) * 3.5e4;
        SimState { flange, joints: self.q.into(), channels: [0.0, 0.0, f, 0.0, 0.0, 0.0], inputs: 0 }
    }

    fn command(&mut self, flange: &Isometry3<f64>) {
        if let Ok(q) = self.chain.inverse_kinematics(flange, &self.q, &IkConfig::default()) {
            self.q = q;
        }
    }
}

fn addr(port: u16) -> SocketAddr {
    SocketAddr::from(([127, 0, 0, 1], port))
}

fn run<I: Interface>(name: &str, interface: I, mut side: Box<dyn RobotSide + Send>, base: u16, sensor: bool) {
    let (robot, drive, sensor_addr) = (addr(base), addr(base + 1), addr(base + 2));
    let chain = riko();
    let q0 = SVector::from(AIPOS.map(f64::to_radians));
    let emulator = std::thread::spawn(move || {
        let mut emu = Emulator {
            robot: Peer::bind(robot, drive).unwrap(),
            sensor: sensor.then(|| (Peer::bind(sensor_addr, drive).unwrap(), Scale::default())),
            stranger: None,
            period: PERIOD,
            max_late: 0,
            attach: Duration::from_secs(5),
            inject: Inject::default(),
        };
        let z0 = chain.fk_tip(&q0).translation.z;
        let mut sim = Kinematic { chain, q: q0, z0 };
        emu.run(&mut sim, side.as_mut(), CYCLES + 100, &|| false).unwrap()
    });
    let cfg = LinkConfig::for_period(PERIOD);
    let guard = PostureGuard::new(chain, PostureConfig::default()).unwrap();
    let netft = sensor.then(|| NetFt::new(Peer::bind(addr(base + 3), sensor_addr).unwrap(), Scale::default()));
    let mut link = Link::new(interface, Peer::bind(drive, robot).unwrap(), netft, cfg, Some(guard)).unwrap();
    let mut ctl = controller::<f64, 6>([1, 2, 3, 4, 5, 6]);
    let input = tick_inputs::<f64, 6>();
    let mut latencies = Vec::with_capacity(CYCLES as usize);
    let mut start = None;
    for k in 0..CYCLES {
        let c = link.receive().unwrap_or_else(|f| panic!("{name}: cycle {k}: {f}"));
        let s = *start.get_or_insert(c.state.flange);
        let mut inp = input[k as usize & (TABLE - 1)];
        inp.raw[2] += c.wrench[2] * 1e-9;
        let cmd = ctl.step(&inp).command;
        // Press 0.2 mm below the start and back, the tick's command riding on it.
        let depth = 2e-4 * (1.0 - ((k as f64) * 0.01).cos()) + (cmd[2] - inp.position[2]).clamp(-1e-6, 1e-6);
        link.answer(&(Translation3::new(0.0, 0.0, -depth) * s)).unwrap_or_else(|f| panic!("{name}: cycle {k}: {f}"));
        latencies.push(link.latency.last);
    }
    link.stop(5);
    let report = emulator.join().unwrap();
    latencies.sort();
    let at = |q: f64| latencies[((q * latencies.len() as f64).ceil() as usize).clamp(1, latencies.len()) - 1];
    let us = |d: Duration| d.as_secs_f64() * 1e6;
    println!(
        "{name}: {} cycles at {} ms: receive-to-send p50 {:.1} us, p99 {:.1} us, max {:.1} us; deadline misses {} \
         (the robot counted {} late of {} cycles); corrections slowed {}",
        latencies.len(),
        PERIOD.as_millis(),
        us(at(0.5)),
        us(at(0.99)),
        us(*latencies.last().unwrap()),
        link.latency.misses,
        report.late,
        report.cycles,
        link.counters.slowed
    );
}

fn main() {
    // `cargo bench` passes `--bench`; `cargo test --benches` would pass nothing else.
    if std::env::args().any(|a| a == "--list") {
        return;
    }
    let t = SenType::new("forcectl").unwrap();
    run("rsi+netft/RKorr", Rsi::new(t, 4), Box::new(RsiRobot::new(t, 4)), 49880, true);
    let mut side = EgmRobot::new(EgmMode::Pose, None);
    side.force_in_packet = true;
    run("egm/pose", Egm::new(), Box::new(side), 49890, false);
}
