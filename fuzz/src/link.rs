//! The robot-link decoders of `forcectl drive` (`forcectl_link`) under
//! arbitrary packets: KUKA RSI `<Rob>` and `<Sen>` documents, ABB EGM
//! `EgmRobot` and `EgmSensor` messages, ATI Net F/T RDT records and
//! requests.
//!
//! The first byte chooses how the rest becomes a packet: as it is, or
//! spliced into a valid packet at a position the next two bytes choose
//! (which reaches the decoders' field rules more often than noise does).
//!
//! Claims, for any packet:
//!
//! 1. No decoder panics.
//! 2. A decoder that refused a packet reads the next valid packet correctly
//!    (the RSI decoders keep their reader across packets).
//! 3. RSI: an accepted `<Rob>` has finite `RIst` and `AIPos`; an accepted
//!    `<Sen>` a finite correction.
//! 4. EGM: where prost decodes the same bytes too, the allocation-free walk
//!    reads the same header sequence number; an accepted pose has a unit
//!    quaternion once normalised.
//! 5. Net F/T: a record is accepted exactly when it has 36 bytes, and
//!    encodes back to the same bytes.

use forcectl_link::egm::{self, RobotDecoder as EgmDecoder};
use forcectl_link::netft::{Record, Request};
use forcectl_link::rsi::{RobotDecoder, RobotMessage, SenType, SensorDecoder, encode_robot};
use prost::Message;

const VALID_ROB: &[u8] = br#"<Rob Type="KUKA"><RIst X="1.0" Y="2.0" Z="3.0" A="4.0" B="5.0" C="6.0"/><AIPos A1="1" A2="2" A3="3" A4="4" A5="5" A6="6"/><Delay D="0"/><IPOC>12</IPOC></Rob>"#;

/// The packet of `data`: the bytes, or the bytes spliced into `valid`.
fn packet(data: &[u8], valid: &[u8]) -> Vec<u8> {
    match data {
        [mode, a, b, rest @ ..] if mode % 2 == 1 => {
            let at = (usize::from(*a) << 8 | usize::from(*b)) % (valid.len() + 1);
            let mut p = valid[..at].to_vec();
            p.extend_from_slice(rest);
            p.extend_from_slice(&valid[(at + rest.len()).min(valid.len())..]);
            p
        }
        [_, rest @ ..] => rest.to_vec(),
        [] => Vec::new(),
    }
}

/// Claims 1-3 for RSI.
pub fn rsi(data: &[u8]) {
    let p = packet(data, VALID_ROB);
    let mut d = RobotDecoder::new();
    if let Ok(m) = d.decode(&p) {
        assert!(m.rist.iter().chain(&m.aipos).all(|v| v.is_finite()), "non-finite value accepted: {m:?}");
    }
    let good = d.decode(VALID_ROB).expect("a valid document after any input");
    assert_eq!(
        good,
        RobotMessage {
            ipoc: 12,
            rist: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            aipos: [1.0, 2.0, 3.0, 4.0, 5.0, 6.0],
            delay: 0,
            inputs: 0
        }
    );
    let t = SenType::new("forcectl").expect("a valid type");
    let mut s = SensorDecoder::new();
    if let Ok(m) = s.decode(&p, &t) {
        let v = match m.korr {
            forcectl_link::rsi::Korr::Cartesian(v) | forcectl_link::rsi::Korr::Axis(v) => v,
        };
        assert!(v.iter().all(|x| x.is_finite()));
    }
    let mut out = [0u8; 1024];
    let n = encode_robot(&good, &mut out).expect("fits");
    assert_eq!(d.decode(&out[..n]), Ok(good));
}

/// Claims 1 and 4 for EGM.
pub fn egm(data: &[u8]) {
    let mut valid = [0u8; 512];
    let frame = egm::RobotFrame { seqno: 7, orientation: [1.0, 0.0, 0.0, 0.0], ..Default::default() };
    let n = egm::RobotEncoder::new().encode(&frame, &mut valid).expect("fits");
    let p = packet(data, &valid[..n]);
    let walked = EgmDecoder.decode(&p);
    if let (Ok(v), Ok(m)) = (&walked, egm::proto::EgmRobot::decode(&p[..])) {
        assert_eq!(v.seqno, m.header.and_then(|h| h.seqno), "the walk and prost disagree");
    }
    if let Ok(v) = walked
        && let (Some(pos), Some(q)) = (v.position, v.orientation)
        && let Some(pose) = forcectl_link::pose::from_egm(&pos, &q)
    {
        assert!((pose.rotation.quaternion().norm() - 1.0).abs() < 1e-9);
    }
    let _ = egm::decode_guidance(&p);
}

/// Claims 1 and 5 for Net F/T.
pub fn netft(data: &[u8]) {
    let bytes = data.get(1..).unwrap_or_default();
    match Record::decode(bytes) {
        Ok(r) => {
            assert_eq!(bytes.len(), 36);
            assert_eq!(&r.encode()[..], bytes);
        }
        Err(_) => assert_ne!(bytes.len(), 36),
    }
    if let Ok(r) = Request::decode(bytes) {
        assert_eq!(&r.encode()[..], bytes);
    }
}
