//! The robot link's per-cycle work: decode the robot's packet and encode
//! the answer, for KUKA RSI (`<Rob>` in, `<Sen>` with RKorr out) and ABB EGM
//! (`EgmRobot` in, `EgmSensor` out), and the Net F/T record; and a whole
//! cycle, `link/{rsi,egm}/cycle...`: the interface's decode, the adaptive
//! main tick of `benches/core.rs` (six force axes, f64), the posture guard
//! on the RIKO 106 of `models/` and the interface's encode (RKorr and AKorr,
//! position and joint guidance). The network is `benches/link_loopback.rs`'s.
//!
//! ```text
//! cargo bench --bench link
//! ```
//!
//! Timed by the benchmark thread's CPU clock, as `benches/core.rs` is.

use std::f64::consts::FRAC_1_SQRT_2;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use forcectl_link::egm::{RobotDecoder as EgmDecoder, RobotEncoder, RobotFrame, SensorEncoder};
use forcectl_link::link::{Answer, Correction, Egm, Interface, Rsi};
use forcectl_link::netft::Record;
use forcectl_link::posture::{PostureConfig, PostureGuard};
use forcectl_link::rsi::{Korr, RobotDecoder, RobotMessage, SenType, SensorMessage, encode_robot, encode_sensor};
use nalgebra::Translation3;

mod common;
use common::tick::{controller, tick_inputs};
use common::{TABLE, ThreadCpuTime};

/// The deburring cell's start joints (deg) and flange (mm, deg), as
/// `forcectl emulate --model riko` sends them.
const AIPOS: [f64; 6] = [13.493399, -29.829115, 5.922753, 77.626975, -84.574193, -113.317788];
const RIST: [f64; 6] = [600.0, 100.0, 750.0, 0.0, 0.0, -90.0];

/// One cycle through `interface`: decode `packet`, the main tick on the
/// next input, the guard, encode the answer into `out`.
fn cycle_bench<I: Interface>(c: &mut Criterion<ThreadCpuTime>, name: &str, mut interface: I, packet: &[u8]) {
    let urdf = concat!(env!("CARGO_MANIFEST_DIR"), "/models/riko106.urdf");
    let chain = forcectl_model::urdf::load_chain::<6>(urdf, "base_link", "flange").unwrap().chain;
    let mut guard = PostureGuard::new(chain, PostureConfig::default()).unwrap();
    let first = interface.decode(packet).unwrap();
    guard.begin(&first.joints, &first.flange);
    let mut ctl = controller::<f64, 6>([1, 2, 3, 4, 5, 6]);
    let input = tick_inputs::<f64, 6>();
    let mut commanded = first.flange;
    let mut out = [0u8; 1024];
    let mut k = 0usize;
    c.bench_function(name, |b| {
        b.iter(|| {
            let state = interface.decode(black_box(packet)).unwrap();
            let mut inp = input[k & (TABLE - 1)];
            for i in 0..3 {
                inp.position[i] += state.flange.translation.vector[i] * 1e-9;
            }
            let cmd = ctl.step(&inp).command;
            // A step of the command's size about the commanded pose,
            // alternating so that the posture stays where it is.
            let sign = if k.is_multiple_of(2) { 1.0 } else { -1.0 };
            let d = (cmd[0] - inp.position[0]).clamp(-1e-4, 1e-4) * sign + 1e-5 * sign;
            let target = Translation3::new(d, -d, d) * commanded;
            let a = guard.admit(&commanded, &target).unwrap();
            let answer = Answer { commanded: &commanded, target: Some(&a.target), joints: Some((&a.from, &a.to)) };
            let n = interface.encode(&state, &answer, &mut out).unwrap();
            commanded = a.target;
            k += 1;
            black_box(n)
        })
    });
}

fn cycles(c: &mut Criterion<ThreadCpuTime>) {
    let mut packet = [0u8; 1024];
    let msg = RobotMessage { ipoc: 4_208_275, rist: RIST, aipos: AIPOS, delay: 0, inputs: 1 };
    let n = encode_robot(&msg, &mut packet).unwrap();
    let t = SenType::new("forcectl").unwrap();
    cycle_bench(c, "link/rsi/cycle-RKorr", Rsi::new(t, 4), &packet[..n]);
    cycle_bench(c, "link/rsi/cycle-AKorr", Rsi::new(t, 4).axis(), &packet[..n]);
    let flange = forcectl_link::pose::from_xyzabc(&RIST);
    let (position, orientation) = forcectl_link::pose::to_egm(&flange);
    let frame = RobotFrame { seqno: 7, tm: 28, position, orientation, joints: AIPOS, force: Some([1.0; 6]), inputs: 1 };
    let m = RobotEncoder::new().encode(&frame, &mut packet).unwrap();
    cycle_bench(c, "link/egm/cycle-pose", Egm::new(), &packet[..m]);
    cycle_bench(c, "link/egm/cycle-joint", Egm::with(Correction::Joint).unwrap(), &packet[..m]);
}

fn rsi(c: &mut Criterion<ThreadCpuTime>) {
    let mut packet = [0u8; 1024];
    let msg = RobotMessage {
        ipoc: 4_208_275,
        rist: [445.123456, -12.5, 890.000001, 0.25, 89.75, -179.5],
        aipos: [0.1, -90.2, 90.3, 0.4, 0.5, 0.6],
        delay: 0,
        inputs: 1,
    };
    let n = encode_robot(&msg, &mut packet).unwrap();
    let t = SenType::new("forcectl").unwrap();
    let mut d = RobotDecoder::new();
    let mut out = [0u8; 512];
    c.bench_function("link/rsi/decode+encode", |b| {
        b.iter(|| {
            let m = d.decode(black_box(&packet[..n])).unwrap();
            let korr = Korr::Cartesian([0.01, -0.02, 0.003, 0.0, 0.0, 0.001]);
            encode_sensor(&SensorMessage { korr, ipoc: m.ipoc }, &t, &mut out).unwrap()
        })
    });
}

fn egm(c: &mut Criterion<ThreadCpuTime>) {
    let mut packet = [0u8; 1024];
    let frame = RobotFrame {
        seqno: 7,
        tm: 28,
        position: [445.1, -12.5, 890.0],
        orientation: [0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0],
        joints: [0.1, -90.2, 90.3, 0.4, 0.5, 0.6],
        force: Some([1.0, 2.0, 70.0, 0.1, 0.2, 0.3]),
        inputs: 1,
    };
    let n = RobotEncoder::new().encode(&frame, &mut packet).unwrap();
    let mut enc = SensorEncoder::new();
    let mut out = [0u8; 512];
    c.bench_function("link/egm/decode+encode", |b| {
        b.iter(|| {
            let v = EgmDecoder.decode(black_box(&packet[..n])).unwrap();
            let p = v.position.unwrap();
            enc.pose(v.seqno.unwrap(), 0, &p, &[0.0, FRAC_1_SQRT_2, FRAC_1_SQRT_2, 0.0], &mut out).unwrap()
        })
    });
}

fn netft(c: &mut Criterion<ThreadCpuTime>) {
    let bytes = Record { rdt_sequence: 1, ft_sequence: 2, status: 0, counts: [1, 2, 3, 4, 5, 6] }.encode();
    c.bench_function("link/netft/decode", |b| b.iter(|| Record::decode(black_box(&bytes)).unwrap()));
}

criterion_group! {
    name = benches;
    config = common::micro();
    targets = rsi, egm, netft, cycles
}
criterion_main!(benches);
