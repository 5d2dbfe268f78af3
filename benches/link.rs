//! The robot link's per-cycle codec work: decode the robot's packet and
//! encode the answer, for KUKA RSI (`<Rob>` in, `<Sen>` with RKorr out) and
//! ABB EGM (`EgmRobot` in, `EgmSensor` out), and the Net F/T record. The
//! main tick between the two is benchmarked by `benches/core.rs`
//! (`tick/...`); a cycle costs the sum.
//!
//! ```text
//! cargo bench --bench link
//! ```

use std::f64::consts::FRAC_1_SQRT_2;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use forcectl_link::egm::{RobotDecoder as EgmDecoder, RobotEncoder, RobotFrame, SensorEncoder};
use forcectl_link::netft::Record;
use forcectl_link::rsi::{Korr, RobotDecoder, RobotMessage, SenType, SensorMessage, encode_robot, encode_sensor};

fn rsi(c: &mut Criterion) {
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

fn egm(c: &mut Criterion) {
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

fn netft(c: &mut Criterion) {
    let bytes = Record { rdt_sequence: 1, ft_sequence: 2, status: 0, counts: [1, 2, 3, 4, 5, 6] }.encode();
    c.bench_function("link/netft/decode", |b| b.iter(|| Record::decode(black_box(&bytes)).unwrap()));
}

criterion_group!(benches, rsi, egm, netft);
criterion_main!(benches);
