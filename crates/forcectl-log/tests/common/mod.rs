//! Shared by the tests of forcectl-log: deterministic messages, byte sinks
//! that fail or stall on command, and a checker for the subset of JSON
//! Schema the channel schemas use.
#![allow(dead_code, unreachable_pub)]

use std::io::{self, Write};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Condvar, Mutex};

use forcectl_log::{
    Axes, Channel, ControllerSample, Event, EventKind, ForceSample, JointSample, LogMessage, LogWriter, MAX_AXES,
    PoseSample, Quaternion, Vector3,
};
use serde_json::Value;

/// `len` values that differ per message `i`, per field `salt` and per axis,
/// with full 17-digit mantissas (so a lossy number format would show).
pub fn axes(i: u64, salt: f64, len: usize) -> Axes {
    (0..len).map(|k| ((i as f64 + 1.0) * 0.37 + k as f64 * 1.3 + salt).sin() * 10.0_f64.powi(k as i32 - 1)).collect()
}

fn len(i: u64, min: usize) -> usize {
    min + (i as usize) % (MAX_AXES + 1 - min)
}

fn v3(i: u64, salt: f64) -> Vector3 {
    let a = axes(i, salt, 3);
    Vector3 { x: a[0], y: a[1], z: a[2] }
}

/// The `i`-th `/force` message: 1 to 6 axes.
pub fn force(i: u64) -> ForceSample {
    let n = len(i, 1);
    ForceSample {
        measured: axes(i, 0.1, n),
        reference: axes(i, 0.2, n),
        conditioned: axes(i, 0.3, n),
        sensor_fault: i % 7 == 3,
    }
}

/// The `i`-th `/pose` message.
pub fn pose(i: u64) -> PoseSample {
    let q = axes(i, 0.4, 4);
    let norm = q.iter().map(|c| c * c).sum::<f64>().sqrt();
    PoseSample {
        position: v3(i, 0.5),
        orientation: Quaternion { x: q[0] / norm, y: q[1] / norm, z: q[2] / norm, w: q[3] / norm },
        setpoint: v3(i, 0.6),
        commanded: v3(i, 0.7),
    }
}

/// The `i`-th `/joints` message: 6 joints, the motor side missing for odd `i`.
pub fn joints(i: u64) -> JointSample {
    let motor = if i.is_multiple_of(2) { 6 } else { 0 };
    JointSample {
        q: axes(i, 0.8, 6),
        q_d: axes(i, 0.9, 6),
        theta: axes(i, 1.0, motor),
        dq: axes(i, 1.1, 6),
        dtheta: axes(i, 1.2, motor),
    }
}

/// The `i`-th `/controller` message: 0 to 6 axes.
pub fn controller(i: u64) -> ControllerSample {
    let n = len(i, 0);
    ControllerSample {
        u: axes(i, 1.3, n),
        force_error: axes(i, 1.4, n),
        k_se: axes(i, 1.5, n).iter().map(|k| 350.0 + 100.0 * k).collect(),
        k_se_cov: axes(i, 1.6, n).iter().map(|p| p * p).collect(),
        k_f: axes(i, 1.7, n),
        lambda: 0.95 + 0.0001 * i as f64,
        estimator_updating: !i.is_multiple_of(3),
        guard_fault: i % 11 == 5,
        sensor_fault: i % 13 == 6,
    }
}

/// The `i`-th `/events` message: phases and messages, never a fault (a fault
/// closes the chunk, which the chunking tests control themselves).
pub fn event(i: u64) -> Event {
    const PHASES: [&str; 5] = ["approach", "contact", "impact", "tracking", "depart"];
    if i % 3 == 2 {
        Event { kind: EventKind::Message, text: format!("message {i}: déjà vu \"quoted\" \\ µm").into() }
    } else {
        Event::phase(PHASES[i as usize % PHASES.len()])
    }
}

/// The `i`-th message of `channel`.
pub fn message(channel: Channel, i: u64) -> LogMessage {
    match channel {
        Channel::Force => force(i).into(),
        Channel::Pose => pose(i).into(),
        Channel::Joints => joints(i).into(),
        Channel::Controller => controller(i).into(),
        Channel::Events => event(i).into(),
    }
}

/// Time of the `i`-th message of `channel`: 1 ms steps, channels a few µs
/// apart as a loop would produce them.
pub fn time_ns(channel: Channel, i: u64) -> u64 {
    1_000_000 * i + 1_000 * channel.index() as u64 + 17
}

/// Writes `counts[c]` messages on each channel `c`, interleaved in time
/// order as a control loop would.
pub fn write_interleaved<W: Write>(log: &mut LogWriter<W>, counts: [u64; Channel::COUNT]) {
    let longest = counts.iter().copied().max().unwrap_or(0);
    for i in 0..longest {
        for channel in Channel::ALL {
            if i < counts[channel.index()] {
                log.write(time_ns(channel, i), &message(channel, i)).expect("write");
            }
        }
    }
}

/// Bytes that stay readable after the writer is gone, and a switch that makes
/// every later write fail like a full disk.
#[derive(Clone, Default)]
pub struct SharedSink {
    pub bytes: Arc<Mutex<Vec<u8>>>,
    pub fail: Arc<AtomicBool>,
}

impl SharedSink {
    pub fn contents(&self) -> Vec<u8> {
        self.bytes.lock().unwrap().clone()
    }

    pub fn start_failing(&self) {
        self.fail.store(true, Ordering::SeqCst);
    }
}

impl Write for SharedSink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        if self.fail.load(Ordering::SeqCst) {
            return Err(io::Error::new(io::ErrorKind::StorageFull, "no space left (simulated)"));
        }
        self.bytes.lock().unwrap().extend_from_slice(buf);
        Ok(buf.len())
    }

    fn flush(&mut self) -> io::Result<()> {
        if self.fail.load(Ordering::SeqCst) {
            return Err(io::Error::new(io::ErrorKind::StorageFull, "no space left (simulated)"));
        }
        Ok(())
    }
}

/// A byte sink whose writes wait while its gate is closed: a disk that stalls.
#[derive(Clone, Default)]
pub struct GatedSink {
    pub inner: SharedSink,
    closed: Arc<(Mutex<bool>, Condvar)>,
}

impl GatedSink {
    pub fn close(&self) {
        *self.closed.0.lock().unwrap() = true;
    }

    pub fn open(&self) {
        *self.closed.0.lock().unwrap() = false;
        self.closed.1.notify_all();
    }

    fn wait_open(&self) {
        let (lock, cv) = &*self.closed;
        let mut closed = lock.lock().unwrap();
        while *closed {
            closed = cv.wait(closed).unwrap();
        }
    }
}

impl Write for GatedSink {
    fn write(&mut self, buf: &[u8]) -> io::Result<usize> {
        self.wait_open();
        self.inner.write(buf)
    }

    fn flush(&mut self) -> io::Result<()> {
        self.wait_open();
        self.inner.flush()
    }
}

/// The keywords the channel schemas may use; anything else is a typo.
const KEYWORDS: [&str; 10] = [
    "$schema",
    "title",
    "description",
    "type",
    "properties",
    "required",
    "additionalProperties",
    "items",
    "maxItems",
    "enum",
];
const TYPES: [&str; 7] = ["null", "boolean", "object", "array", "number", "integer", "string"];

/// Checks that `schema` is a well-formed JSON Schema in the subset above:
/// known keywords, known type names, `required` naming declared properties,
/// a description on every property. Returns the problems found.
pub fn check_schema(schema: &Value, at: &str) -> Vec<String> {
    let mut problems = Vec::new();
    let Some(obj) = schema.as_object() else {
        return vec![format!("{at}: a schema must be an object")];
    };
    for key in obj.keys() {
        if !KEYWORDS.contains(&key.as_str()) {
            problems.push(format!("{at}: unknown keyword {key:?}"));
        }
    }
    match obj.get("type") {
        Some(Value::String(t)) if TYPES.contains(&t.as_str()) => {}
        Some(Value::Array(ts))
            if !ts.is_empty() && ts.iter().all(|t| t.as_str().is_some_and(|t| TYPES.contains(&t))) => {}
        other => problems.push(format!("{at}: bad or missing type {other:?}")),
    }
    if let Some(d) = obj.get("description")
        && d.as_str().is_none_or(|d| d.trim().is_empty())
    {
        problems.push(format!("{at}: empty description"));
    }
    if let Some(props) = obj.get("properties") {
        let Some(props) = props.as_object() else {
            problems.push(format!("{at}: properties must be an object"));
            return problems;
        };
        for (name, sub) in props {
            if sub.get("description").is_none() {
                problems.push(format!("{at}.{name}: no description"));
            }
            problems.extend(check_schema(sub, &format!("{at}.{name}")));
        }
        match obj.get("required").and_then(Value::as_array) {
            Some(req) => {
                for r in req {
                    if !r.as_str().is_some_and(|r| props.contains_key(r)) {
                        problems.push(format!("{at}: required {r} is not a property"));
                    }
                }
            }
            None => problems.push(format!("{at}: no required list")),
        }
    }
    if let Some(items) = obj.get("items") {
        problems.extend(check_schema(items, &format!("{at}[]")));
    }
    if let Some(max) = obj.get("maxItems")
        && max.as_u64().is_none()
    {
        problems.push(format!("{at}: maxItems must be a non-negative integer"));
    }
    if let Some(additional) = obj.get("additionalProperties")
        && !additional.is_boolean()
    {
        problems.push(format!("{at}: additionalProperties must be a boolean here"));
    }
    if let Some(e) = obj.get("enum")
        && e.as_array().is_none_or(|e| e.is_empty())
    {
        problems.push(format!("{at}: enum must be a non-empty array"));
    }
    problems
}

fn type_matches(t: &str, v: &Value) -> bool {
    match t {
        "null" => v.is_null(),
        "boolean" => v.is_boolean(),
        "object" => v.is_object(),
        "array" => v.is_array(),
        "number" => v.is_number(),
        "integer" => v.is_i64() || v.is_u64(),
        "string" => v.is_string(),
        _ => false,
    }
}

/// Validates `value` against `schema` (the subset in [`check_schema`]).
/// Returns the violations found; empty means valid.
pub fn validate(schema: &Value, value: &Value, at: &str) -> Vec<String> {
    let mut errors = Vec::new();
    let ok_type = match schema.get("type") {
        Some(Value::String(t)) => type_matches(t, value),
        Some(Value::Array(ts)) => ts.iter().any(|t| t.as_str().is_some_and(|t| type_matches(t, value))),
        _ => true,
    };
    if !ok_type {
        errors.push(format!("{at}: {value} is not of type {}", schema["type"]));
        return errors;
    }
    if let Some(e) = schema.get("enum").and_then(Value::as_array)
        && !e.contains(value)
    {
        errors.push(format!("{at}: {value} is not one of {e:?}"));
    }
    if let Value::Object(obj) = value {
        let props = schema.get("properties").and_then(Value::as_object);
        for r in schema.get("required").and_then(Value::as_array).into_iter().flatten() {
            if let Some(r) = r.as_str()
                && !obj.contains_key(r)
            {
                errors.push(format!("{at}: required property {r} missing"));
            }
        }
        for (key, sub) in obj {
            match props.and_then(|p| p.get(key)) {
                Some(sub_schema) => errors.extend(validate(sub_schema, sub, &format!("{at}.{key}"))),
                None if schema.get("additionalProperties") == Some(&Value::Bool(false)) => {
                    errors.push(format!("{at}: property {key} not allowed"))
                }
                None => {}
            }
        }
    }
    if let Value::Array(items) = value {
        if let Some(max) = schema.get("maxItems").and_then(Value::as_u64)
            && items.len() as u64 > max
        {
            errors.push(format!("{at}: {} items, at most {max} allowed", items.len()));
        }
        if let Some(item_schema) = schema.get("items") {
            for (k, item) in items.iter().enumerate() {
                errors.extend(validate(item_schema, item, &format!("{at}[{k}]")));
            }
        }
    }
    errors
}

/// Asserts two numbers are the same value, NaN included (bit patterns of
/// NaN may differ).
pub fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// Asserts that `log` holds the first `counts[c]` generated messages of
/// every channel `c`.
pub fn assert_prefix(log: &forcectl_log::LogReader, counts: [u64; Channel::COUNT]) {
    assert_eq!(log.counts().as_array(), counts);
    for (m, i) in log.force().iter().zip(0..) {
        assert_eq!((m.log_time_ns, m.msg.clone()), (time_ns(Channel::Force, i), force(i)));
    }
    for (m, i) in log.pose().iter().zip(0..) {
        assert_eq!((m.log_time_ns, m.msg.clone()), (time_ns(Channel::Pose, i), pose(i)));
    }
    for (m, i) in log.joints().iter().zip(0..) {
        assert_eq!((m.log_time_ns, m.msg.clone()), (time_ns(Channel::Joints, i), joints(i)));
    }
    for (m, i) in log.controller().iter().zip(0..) {
        assert_eq!((m.log_time_ns, m.msg.clone()), (time_ns(Channel::Controller, i), controller(i)));
    }
    for (m, i) in log.events().iter().zip(0..) {
        assert_eq!((m.log_time_ns, m.msg.clone()), (time_ns(Channel::Events, i), event(i)));
    }
}
