//! KUKA RobotSensorInterface (Ethernet RSI): XML over UDP.
//!
//! Every interpolation cycle (4 ms with IPO_FAST, 12 ms with IPO) the robot
//! sends one `<Rob>` document; the sensor (forcectl) answers before the
//! cycle ends with one `<Sen Type="...">` document that echoes the robot's
//! `IPOC`:
//!
//! ```xml
//! <Rob Type="KUKA">
//!   <RIst X="500.0" Y="0.0" Z="800.0" A="0.0" B="90.0" C="0.0"/>
//!   <AIPos A1="0.0" A2="-90.0" A3="90.0" A4="0.0" A5="0.0" A6="0.0"/>
//!   <Delay D="0"/>
//!   <DiL>1</DiL>
//!   <IPOC>4208275</IPOC>
//! </Rob>
//!
//! <Sen Type="ImFree"><RKorr X="0.01" Y="0.0" Z="-0.02" A="0.0" B="0.0" C="0.0"/><IPOC>4208275</IPOC></Sen>
//! ```
//!
//! Read fields (everything else is ignored): `RIst` (Cartesian actual pose
//! of the flange in the base frame, mm and deg, [`crate::pose`]), `AIPos`
//! (axis actual, deg), `IPOC` (the robot's timestamp, ms), `Delay D` (late
//! answers the robot has counted), `DiL` (the digital inputs as a bit mask,
//! input `n` is bit `n`). forcectl writes `RKorr` (a Cartesian correction per
//! cycle: the RSI context's POSCORR object in relative mode with the base
//! frame as reference, mm and deg) or `AKorr` (axis corrections per cycle,
//! deg) and the echoed `IPOC`. A zero correction holds the robot where it is.
//!
//! Both directions are parsed with quick-xml from a reader that lives across
//! packets (its buffers keep their capacity) and written with quick-xml into
//! a caller's fixed buffer: a well-formed cycle allocates nothing.

use std::io::{BufRead, Cursor, Read};

use quick_xml::Reader;
use quick_xml::Writer;
use quick_xml::events::{BytesEnd, BytesStart, BytesText, Event};

use crate::DecodeError;

/// Largest document the decoders accept, bytes (the robot's `<Rob>` with
/// every standard element is under 1 kB).
pub const MAX_DOCUMENT: usize = 4096;

/// Longest `Sen Type` / `Rob Type` name, bytes.
pub const MAX_TYPE: usize = 32;

/// What the robot sent in one cycle.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct RobotMessage {
    /// `IPOC`: the robot's timestamp, ms.
    pub ipoc: u64,
    /// `RIst`: X Y Z (mm) A B C (deg) of the flange in the base frame.
    pub rist: [f64; 6],
    /// `AIPos`: A1..A6, deg.
    pub aipos: [f64; 6],
    /// `Delay D`: the late answers the robot counted (0 if absent).
    pub delay: u32,
    /// `DiL`: digital inputs, bit `n` is input `n` (0 if absent).
    pub inputs: u64,
}

/// The correction of a `<Sen>` answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Korr {
    /// `RKorr`: X Y Z (mm) A B C (deg) per cycle, base frame.
    Cartesian([f64; 6]),
    /// `AKorr`: A1..A6 per cycle, deg.
    Axis([f64; 6]),
}

/// One `<Sen>` answer.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SensorMessage {
    /// The correction.
    pub korr: Korr,
    /// The echoed `IPOC`.
    pub ipoc: u64,
}

/// A `Sen Type` name: 1 to [`MAX_TYPE`] bytes of `[A-Za-z0-9_-]` (written
/// into the answer's attribute without escaping).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SenType {
    bytes: [u8; MAX_TYPE],
    len: usize,
}

impl SenType {
    /// `name` if it is a valid type name.
    pub fn new(name: &str) -> Result<Self, crate::ConfigError> {
        let ok = !name.is_empty()
            && name.len() <= MAX_TYPE
            && name.bytes().all(|b| b.is_ascii_alphanumeric() || b == b'_' || b == b'-');
        if !ok {
            return Err(crate::ConfigError::new(
                "sen_type",
                name,
                "1 to 32 characters of A-Z a-z 0-9 _ - (the SENTYPE of the robot's RSI_EthernetConfig.xml)",
            ));
        }
        let mut bytes = [0; MAX_TYPE];
        bytes[..name.len()].copy_from_slice(name.as_bytes());
        Ok(Self { bytes, len: name.len() })
    }

    /// The name.
    pub fn as_str(&self) -> &str {
        // Checked ASCII at construction.
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

/// The bytes of one packet, as a [`BufRead`] the persistent reader reads.
#[derive(Debug)]
struct Packet {
    bytes: Box<[u8; MAX_DOCUMENT]>,
    len: usize,
    pos: usize,
}

impl Read for Packet {
    fn read(&mut self, out: &mut [u8]) -> std::io::Result<usize> {
        let avail = self.fill_buf()?;
        let n = avail.len().min(out.len());
        out[..n].copy_from_slice(&avail[..n]);
        self.consume(n);
        Ok(n)
    }
}

impl BufRead for Packet {
    fn fill_buf(&mut self) -> std::io::Result<&[u8]> {
        Ok(&self.bytes[self.pos..self.len])
    }

    fn consume(&mut self, n: usize) {
        self.pos = (self.pos + n).min(self.len);
    }
}

/// A quick-xml reader kept across packets: each packet is the next root
/// element of one stream, so the reader's buffers are reused. Any error or
/// an unfinished document rebuilds it (allocating: only on faults).
#[derive(Debug)]
struct XmlReader {
    reader: Reader<Packet>,
    buf: Vec<u8>,
}

fn new_reader() -> Reader<Packet> {
    let mut r = Reader::from_reader(Packet { bytes: Box::new([0; MAX_DOCUMENT]), len: 0, pos: 0 });
    r.config_mut().trim_text(true);
    r
}

/// An element's start as the decoders see it.
enum Item<'a> {
    /// A start or empty element: its name and its attributes.
    Open(&'a BytesStart<'a>),
    /// Text inside the current element.
    Text(&'a [u8]),
}

impl XmlReader {
    fn new() -> Self {
        Self { reader: new_reader(), buf: Vec::with_capacity(MAX_DOCUMENT) }
    }

    /// Walks one document in `bytes` (one root element), handing each
    /// element and text to `visit` with its depth (root = 1).
    fn walk(
        &mut self,
        bytes: &[u8],
        mut visit: impl FnMut(usize, &[u8], Item<'_>) -> Result<(), DecodeError>,
    ) -> Result<(), DecodeError> {
        if bytes.len() > MAX_DOCUMENT {
            return Err(DecodeError::TooLong { len: bytes.len(), max: MAX_DOCUMENT });
        }
        let result = self.walk_inner(bytes, &mut visit);
        if result.is_err() {
            self.reader = new_reader();
        }
        result
    }

    fn walk_inner(
        &mut self,
        bytes: &[u8],
        visit: &mut impl FnMut(usize, &[u8], Item<'_>) -> Result<(), DecodeError>,
    ) -> Result<(), DecodeError> {
        {
            let p = self.reader.get_mut();
            p.bytes[..bytes.len()].copy_from_slice(bytes);
            p.len = bytes.len();
            p.pos = 0;
        }
        let mut depth = 0usize;
        let mut current = [0u8; 16];
        let mut current_len = 0usize;
        let mut seen_root = false;
        // Every event consumes at least one byte: at most `len + 1` events.
        for _ in 0..=bytes.len() {
            self.buf.clear();
            let ev = self.reader.read_event_into(&mut self.buf).map_err(|_| DecodeError::Malformed("XML syntax"))?;
            match ev {
                Event::Start(e) => {
                    if depth == 0 && seen_root {
                        return Err(DecodeError::Malformed("more than one root element"));
                    }
                    seen_root = true;
                    depth += 1;
                    let name = e.name();
                    let n = name.as_ref().len().min(current.len());
                    current[..n].copy_from_slice(&name.as_ref()[..n]);
                    current_len = n;
                    visit(depth, name.as_ref(), Item::Open(&e))?;
                }
                Event::Empty(e) => {
                    if depth == 0 {
                        return Err(DecodeError::Malformed("the root element is empty"));
                    }
                    visit(depth + 1, e.name().as_ref(), Item::Open(&e))?;
                }
                Event::Text(t) => {
                    if depth == 0 {
                        if t.iter().all(u8::is_ascii_whitespace) {
                            continue;
                        }
                        return Err(DecodeError::Malformed("text outside the root element"));
                    }
                    visit(depth, &current[..current_len], Item::Text(&t))?;
                }
                Event::End(_) => {
                    depth -= 1;
                    current_len = 0;
                    if depth == 0 {
                        return Ok(());
                    }
                }
                Event::Eof => return Err(DecodeError::Malformed("the document ends inside an element")),
                Event::GeneralRef(_) | Event::CData(_) | Event::DocType(_) => {
                    return Err(DecodeError::Malformed("entity, CDATA or DOCTYPE"));
                }
                Event::Comment(_) | Event::Decl(_) | Event::PI(_) => {}
            }
        }
        Err(DecodeError::Malformed("the document does not end"))
    }
}

fn number<T: std::str::FromStr>(raw: &[u8], what: &'static str) -> Result<T, DecodeError> {
    std::str::from_utf8(raw).ok().and_then(|s| s.trim().parse().ok()).ok_or(DecodeError::Field(what))
}

fn finite(raw: &[u8], what: &'static str) -> Result<f64, DecodeError> {
    let v: f64 = number(raw, what)?;
    if v.is_finite() { Ok(v) } else { Err(DecodeError::Field(what)) }
}

/// Reads the six attributes `keys` of `e` into `out`; each must be present.
fn six(e: &BytesStart<'_>, keys: &[&[u8]; 6], what: &'static str, out: &mut [f64; 6]) -> Result<(), DecodeError> {
    let mut seen = 0u8;
    for a in e.attributes().with_checks(false) {
        let a = a.map_err(|_| DecodeError::Malformed("attribute syntax"))?;
        if let Some(i) = keys.iter().position(|k| *k == a.key.as_ref()) {
            // quick-xml's duplicate check allocates; this one does not.
            if seen & (1 << i) != 0 {
                return Err(DecodeError::Malformed("an attribute given twice"));
            }
            out[i] = finite(&a.value, what)?;
            seen |= 1 << i;
        }
    }
    if seen == 0b11_1111 { Ok(()) } else { Err(DecodeError::Missing(what)) }
}

const XYZABC: [&[u8]; 6] = [b"X", b"Y", b"Z", b"A", b"B", b"C"];
const AXES: [&[u8]; 6] = [b"A1", b"A2", b"A3", b"A4", b"A5", b"A6"];

/// Decodes `<Rob>` documents (see the [module docs](self)).
#[derive(Debug)]
pub struct RobotDecoder {
    xml: XmlReader,
}

impl Default for RobotDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl RobotDecoder {
    /// A decoder with its buffers allocated.
    pub fn new() -> Self {
        Self { xml: XmlReader::new() }
    }

    /// One `<Rob>` document. `RIst`, `AIPos` and `IPOC` are required.
    pub fn decode(&mut self, bytes: &[u8]) -> Result<RobotMessage, DecodeError> {
        let mut m = RobotMessage::default();
        let mut have = (false, false, false);
        self.xml.walk(bytes, |depth, name, item| {
            match (depth, name, item) {
                (1, b"Rob", Item::Open(_)) => {}
                (1, _, Item::Open(_)) => return Err(DecodeError::Malformed("the root element is not <Rob>")),
                (2, b"RIst", Item::Open(e)) => {
                    six(e, &XYZABC, "RIst", &mut m.rist)?;
                    have.0 = true;
                }
                (2, b"AIPos", Item::Open(e)) => {
                    six(e, &AXES, "AIPos", &mut m.aipos)?;
                    have.1 = true;
                }
                (2, b"Delay", Item::Open(e)) => {
                    for a in e.attributes().with_checks(false) {
                        let a = a.map_err(|_| DecodeError::Malformed("attribute syntax"))?;
                        if a.key.as_ref() == b"D" {
                            m.delay = number(&a.value, "Delay")?;
                        }
                    }
                }
                (2, b"IPOC", Item::Text(t)) => {
                    m.ipoc = number(t, "IPOC")?;
                    have.2 = true;
                }
                (2, b"DiL", Item::Text(t)) => m.inputs = number(t, "DiL")?,
                _ => {}
            }
            Ok(())
        })?;
        match have {
            (false, _, _) => Err(DecodeError::Missing("RIst")),
            (_, false, _) => Err(DecodeError::Missing("AIPos")),
            (_, _, false) => Err(DecodeError::Missing("IPOC")),
            _ => Ok(m),
        }
    }
}

/// Decodes `<Sen>` answers (the robot side: the emulator and tests).
#[derive(Debug)]
pub struct SensorDecoder {
    xml: XmlReader,
}

impl Default for SensorDecoder {
    fn default() -> Self {
        Self::new()
    }
}

impl SensorDecoder {
    /// A decoder with its buffers allocated.
    pub fn new() -> Self {
        Self { xml: XmlReader::new() }
    }

    /// One `<Sen>` answer of type `sen_type`: exactly one of `RKorr` and
    /// `AKorr`, and `IPOC`.
    pub fn decode(&mut self, bytes: &[u8], sen_type: &SenType) -> Result<SensorMessage, DecodeError> {
        let mut korr: Option<Korr> = None;
        let mut ipoc = None;
        let mut typed = false;
        self.xml.walk(bytes, |depth, name, item| {
            match (depth, name, item) {
                (1, b"Sen", Item::Open(e)) => {
                    for a in e.attributes().with_checks(false) {
                        let a = a.map_err(|_| DecodeError::Malformed("attribute syntax"))?;
                        if a.key.as_ref() == b"Type" {
                            typed = &*a.value == sen_type.as_str().as_bytes();
                        }
                    }
                }
                (1, _, Item::Open(_)) => return Err(DecodeError::Malformed("the root element is not <Sen>")),
                (2, b"RKorr" | b"AKorr", Item::Open(e)) => {
                    if korr.is_some() {
                        return Err(DecodeError::Malformed("more than one correction"));
                    }
                    let mut v = [0.0; 6];
                    if name == b"RKorr" {
                        six(e, &XYZABC, "RKorr", &mut v)?;
                        korr = Some(Korr::Cartesian(v));
                    } else {
                        six(e, &AXES, "AKorr", &mut v)?;
                        korr = Some(Korr::Axis(v));
                    }
                }
                (2, b"IPOC", Item::Text(t)) => ipoc = Some(number(t, "IPOC")?),
                _ => {}
            }
            Ok(())
        })?;
        if !typed {
            return Err(DecodeError::Field("Sen Type"));
        }
        Ok(SensorMessage {
            korr: korr.ok_or(DecodeError::Missing("RKorr or AKorr"))?,
            ipoc: ipoc.ok_or(DecodeError::Missing("IPOC"))?,
        })
    }
}

/// A fixed buffer that `core::fmt` writes into (for the attribute text).
struct Line<const N: usize> {
    bytes: [u8; N],
    len: usize,
}

impl<const N: usize> Line<N> {
    fn new() -> Self {
        Self { bytes: [0; N], len: 0 }
    }

    fn as_str(&self) -> &str {
        std::str::from_utf8(&self.bytes[..self.len]).unwrap_or("")
    }
}

impl<const N: usize> std::fmt::Write for Line<N> {
    fn write_str(&mut self, s: &str) -> std::fmt::Result {
        let end = self.len + s.len();
        if end > N {
            return Err(std::fmt::Error);
        }
        self.bytes[self.len..end].copy_from_slice(s.as_bytes());
        self.len = end;
        Ok(())
    }
}

/// Decimals written: 1e-6 mm and 1e-6 deg.
const DECIMALS: usize = 6;

fn element_with_six(
    w: &mut Writer<Cursor<&mut [u8]>>,
    name: &str,
    keys: &[&[u8]; 6],
    v: &[f64; 6],
) -> Result<(), DecodeError> {
    use std::fmt::Write as _;
    let mut line = Line::<256>::new();
    let full = DecodeError::Malformed("buffer too small");
    line.write_str(name).map_err(|_| full)?;
    for (k, x) in keys.iter().zip(v) {
        if !x.is_finite() {
            return Err(DecodeError::Field("correction not finite"));
        }
        let k = std::str::from_utf8(k).unwrap_or("");
        write!(line, " {k}=\"{x:.DECIMALS$}\"").map_err(|_| full)?;
    }
    w.write_event(Event::Empty(BytesStart::from_content(line.as_str(), name.len()))).map_err(|_| full)
}

fn text_element(w: &mut Writer<Cursor<&mut [u8]>>, name: &str, value: u64) -> Result<(), DecodeError> {
    use std::fmt::Write as _;
    let full = DecodeError::Malformed("buffer too small");
    let mut line = Line::<24>::new();
    write!(line, "{value}").map_err(|_| full)?;
    w.write_event(Event::Start(BytesStart::new(name))).map_err(|_| full)?;
    w.write_event(Event::Text(BytesText::from_escaped(line.as_str()))).map_err(|_| full)?;
    w.write_event(Event::End(BytesEnd::new(name))).map_err(|_| full)
}

/// Writes the answer `msg` into `out`; its length. Fails on a buffer too
/// small or a correction that is not finite.
pub fn encode_sensor(msg: &SensorMessage, sen_type: &SenType, out: &mut [u8]) -> Result<usize, DecodeError> {
    use std::fmt::Write as _;
    let full = DecodeError::Malformed("buffer too small");
    let mut w = Writer::new(Cursor::new(out));
    let mut root = Line::<64>::new();
    write!(root, "Sen Type=\"{}\"", sen_type.as_str()).map_err(|_| full)?;
    w.write_event(Event::Start(BytesStart::from_content(root.as_str(), 3))).map_err(|_| full)?;
    match &msg.korr {
        Korr::Cartesian(v) => element_with_six(&mut w, "RKorr", &XYZABC, v)?,
        Korr::Axis(v) => element_with_six(&mut w, "AKorr", &AXES, v)?,
    }
    text_element(&mut w, "IPOC", msg.ipoc)?;
    w.write_event(Event::End(BytesEnd::new("Sen"))).map_err(|_| full)?;
    Ok(w.into_inner().position() as usize)
}

/// Writes the robot's document `msg` into `out` (the emulator's side); its
/// length.
pub fn encode_robot(msg: &RobotMessage, out: &mut [u8]) -> Result<usize, DecodeError> {
    use std::fmt::Write as _;
    let full = DecodeError::Malformed("buffer too small");
    let mut w = Writer::new(Cursor::new(out));
    w.write_event(Event::Start(BytesStart::from_content("Rob Type=\"KUKA\"", 3))).map_err(|_| full)?;
    element_with_six(&mut w, "RIst", &XYZABC, &msg.rist)?;
    element_with_six(&mut w, "AIPos", &AXES, &msg.aipos)?;
    let mut delay = Line::<32>::new();
    write!(delay, "Delay D=\"{}\"", msg.delay).map_err(|_| full)?;
    w.write_event(Event::Empty(BytesStart::from_content(delay.as_str(), 5))).map_err(|_| full)?;
    text_element(&mut w, "DiL", msg.inputs)?;
    text_element(&mut w, "IPOC", msg.ipoc)?;
    w.write_event(Event::End(BytesEnd::new("Rob"))).map_err(|_| full)?;
    Ok(w.into_inner().position() as usize)
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    const KUKA_SAMPLE: &str = r#"<Rob Type="KUKA">
<RIst X="445.0" Y="0.0" Z="890.0" A="0.0" B="90.0" C="0.0"/>
<RSol X="445.0" Y="0.0" Z="890.0" A="0.0" B="90.0" C="0.0"/>
<AIPos A1="0.0" A2="-90.0" A3="90.0" A4="0.0" A5="0.0" A6="0.0"/>
<ASPos A1="0.0" A2="-90.0" A3="90.0" A4="0.0" A5="0.0" A6="0.0"/>
<Delay D="2"/>
<Digout o1="0" o2="1" o3="0"/>
<IPOC>4208275</IPOC>
</Rob>"#;

    #[test]
    fn reads_a_robot_document_with_extra_elements() {
        let m = RobotDecoder::new().decode(KUKA_SAMPLE.as_bytes()).unwrap();
        assert_eq!(m.ipoc, 4_208_275);
        assert_eq!(m.rist, [445.0, 0.0, 890.0, 0.0, 90.0, 0.0]);
        assert_eq!(m.aipos, [0.0, -90.0, 90.0, 0.0, 0.0, 0.0]);
        assert_eq!(m.delay, 2);
        assert_eq!(m.inputs, 0);
    }

    #[test]
    fn writes_the_answer_kuka_expects() {
        let t = SenType::new("ImFree").unwrap();
        let mut out = [0u8; 512];
        let msg = SensorMessage { korr: Korr::Cartesian([0.5, -0.25, 0.0, 0.0, 0.0, 1.0]), ipoc: 42 };
        let n = encode_sensor(&msg, &t, &mut out).unwrap();
        assert_eq!(
            std::str::from_utf8(&out[..n]).unwrap(),
            "<Sen Type=\"ImFree\"><RKorr X=\"0.500000\" Y=\"-0.250000\" Z=\"0.000000\" A=\"0.000000\" \
             B=\"0.000000\" C=\"1.000000\"/><IPOC>42</IPOC></Sen>"
        );
    }

    #[test]
    fn refuses_missing_and_bad_fields() {
        let mut d = RobotDecoder::new();
        let no_ipoc = KUKA_SAMPLE.replace("<IPOC>4208275</IPOC>", "");
        assert_eq!(d.decode(no_ipoc.as_bytes()), Err(DecodeError::Missing("IPOC")));
        let nan = KUKA_SAMPLE.replacen("X=\"445.0\"", "X=\"NaN\"", 1);
        assert_eq!(d.decode(nan.as_bytes()), Err(DecodeError::Field("RIst")));
        let short = KUKA_SAMPLE.replacen(" C=\"0.0\"", "", 1);
        assert_eq!(d.decode(short.as_bytes()), Err(DecodeError::Missing("RIst")));
        assert!(d.decode(&KUKA_SAMPLE.as_bytes()[..100]).is_err());
        assert!(d.decode(b"<Sen Type=\"x\"></Sen>").is_err());
        let twice = KUKA_SAMPLE.replacen(" Y=\"0.0\"", " X=\"1.0\"", 1);
        assert_eq!(d.decode(twice.as_bytes()), Err(DecodeError::Malformed("an attribute given twice")));
        // And it still reads a good document after the faults.
        assert_eq!(d.decode(KUKA_SAMPLE.as_bytes()).unwrap().ipoc, 4_208_275);
    }

    #[test]
    fn sen_type_is_checked() {
        assert!(SenType::new("ImFree").is_ok());
        assert!(SenType::new("").is_err());
        assert!(SenType::new("a\"b").is_err());
        assert!(SenType::new(&"x".repeat(33)).is_err());
    }

    fn six_values() -> impl Strategy<Value = [f64; 6]> {
        prop::array::uniform6(-1e4..1e4f64)
    }

    /// Values as written: rounded to the decimals of [`DECIMALS`].
    fn rounded(v: [f64; 6]) -> [f64; 6] {
        v.map(|x| format!("{x:.DECIMALS$}").parse().unwrap())
    }

    proptest! {
        #[test]
        fn robot_documents_round_trip(rist in six_values(), aipos in six_values(), ipoc in any::<u64>(),
                                      delay in any::<u32>(), inputs in any::<u64>()) {
            let msg = RobotMessage { ipoc, rist, aipos, delay, inputs };
            let mut out = [0u8; 1024];
            let n = encode_robot(&msg, &mut out).unwrap();
            let back = RobotDecoder::new().decode(&out[..n]).unwrap();
            prop_assert_eq!(back, RobotMessage { rist: rounded(rist), aipos: rounded(aipos), ..msg });
        }

        #[test]
        fn answers_round_trip(v in six_values(), ipoc in any::<u64>(), axis in any::<bool>()) {
            let t = SenType::new("forcectl").unwrap();
            let korr = if axis { Korr::Axis(v) } else { Korr::Cartesian(v) };
            let mut out = [0u8; 512];
            let n = encode_sensor(&SensorMessage { korr, ipoc }, &t, &mut out).unwrap();
            let back = SensorDecoder::new().decode(&out[..n], &t).unwrap();
            let expect = match korr { Korr::Axis(v) => Korr::Axis(rounded(v)), Korr::Cartesian(v) => Korr::Cartesian(rounded(v)) };
            prop_assert_eq!(back, SensorMessage { korr: expect, ipoc });
        }

        #[test]
        fn arbitrary_bytes_never_panic(bytes in prop::collection::vec(any::<u8>(), 0..600)) {
            let mut d = RobotDecoder::new();
            let _ = d.decode(&bytes);
            let _ = SensorDecoder::new().decode(&bytes, &SenType::new("x").unwrap());
            // The decoder recovers after any input.
            prop_assert_eq!(d.decode(KUKA_SAMPLE.as_bytes()).unwrap().ipoc, 4_208_275);
        }

        #[test]
        fn mutated_documents_never_panic(at in 0usize..400, byte in any::<u8>(), cut in 0usize..420) {
            let mut doc = KUKA_SAMPLE.as_bytes().to_vec();
            let at = at.min(doc.len() - 1);
            doc[at] = byte;
            doc.truncate(cut.max(1).min(doc.len()));
            let mut d = RobotDecoder::new();
            let _ = d.decode(&doc);
            prop_assert_eq!(d.decode(KUKA_SAMPLE.as_bytes()).unwrap().ipoc, 4_208_275);
        }
    }
}
