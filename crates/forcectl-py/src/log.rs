//! MCAP run logs: the writer and the reader of `forcectl-log`.
//!
//! `read_log` returns plain data (per channel: a dict of NumPy arrays, one
//! row per message; per-axis fields as `(messages, axes)` arrays padded with
//! NaN to the longest message); the Python package wraps it in `forcectl.Log`.

use std::path::PathBuf;

use forcectl_log::{
    Axes, ControllerSample, Event, EventKind, ForceSample, JointSample, LogFormat, LogReader, LogWriter, PoseSample,
    Quaternion, Stamped, Vector3, WriterOptions,
};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::conv::{self, Floats};
use crate::errors::{self, IntoPy};

const WRITER: &str = "LogWriter";

fn axes(py: Python<'_>, v: &Floats, name: &str) -> PyResult<Axes> {
    Axes::try_from(v.0.as_slice())
        .map_err(|_| errors::argument(py, WRITER, name, v.0.len() as f64, "must have at most 6 entries"))
}

fn vector3(py: Python<'_>, v: &Floats, name: &str) -> PyResult<Vector3> {
    match v.0.as_slice() {
        [x, y, z] => Ok(Vector3 { x: *x, y: *y, z: *z }),
        _ => Err(errors::argument(py, WRITER, name, v.0.len() as f64, "must have 3 entries (x, y, z)")),
    }
}

/// Writes a forcectl log (MCAP); call `finish()` (or use it as a context manager).
#[pyclass(module = "forcectl._forcectl", name = "LogWriter")]
pub(crate) struct PyLogWriter {
    inner: Option<LogWriter>,
    path: PathBuf,
}

impl PyLogWriter {
    fn writer(&mut self) -> PyResult<&mut LogWriter> {
        self.inner
            .as_mut()
            .ok_or_else(|| PyValueError::new_err(format!("log {} is already finished", self.path.display())))
    }
}

#[pymethods]
impl PyLogWriter {
    #[new]
    #[pyo3(signature = (path, *, chunk_bytes = WriterOptions::DEFAULT_CHUNK_BYTES, format = "json"))]
    fn new(py: Python<'_>, path: PathBuf, chunk_bytes: u64, format: &str) -> PyResult<Self> {
        let format = LogFormat::from_name(format).ok_or_else(|| {
            PyValueError::new_err(format!("LogWriter: `format` = {format:?} must be 'json' or 'ros2'"))
        })?;
        let w = LogWriter::create_with(&path, WriterOptions { chunk_bytes, format }).py_err(py)?;
        Ok(Self { inner: Some(w), path })
    }

    #[pyo3(signature = (time_ns, measured, reference = Floats(Vec::new()), conditioned = Floats(Vec::new()), sensor_fault = false))]
    fn write_force(
        &mut self,
        py: Python<'_>,
        time_ns: u64,
        measured: Floats,
        reference: Floats,
        conditioned: Floats,
        sensor_fault: bool,
    ) -> PyResult<()> {
        let msg = ForceSample {
            measured: axes(py, &measured, "measured")?,
            reference: axes(py, &reference, "reference")?,
            conditioned: axes(py, &conditioned, "conditioned")?,
            sensor_fault,
        };
        self.writer()?.write_force(time_ns, &msg).py_err(py)
    }

    #[pyo3(signature = (time_ns, position, orientation = Floats(vec![0.0, 0.0, 0.0, 1.0]), setpoint = Floats(vec![0.0; 3]), commanded = Floats(vec![0.0; 3])))]
    fn write_pose(
        &mut self,
        py: Python<'_>,
        time_ns: u64,
        position: Floats,
        orientation: Floats,
        setpoint: Floats,
        commanded: Floats,
    ) -> PyResult<()> {
        let orientation = match orientation.0.as_slice() {
            [x, y, z, w] => Quaternion { x: *x, y: *y, z: *z, w: *w },
            _ => {
                let n = orientation.0.len() as f64;
                return Err(errors::argument(py, WRITER, "orientation", n, "must have 4 entries (x, y, z, w)"));
            }
        };
        let msg = PoseSample {
            position: vector3(py, &position, "position")?,
            orientation,
            setpoint: vector3(py, &setpoint, "setpoint")?,
            commanded: vector3(py, &commanded, "commanded")?,
        };
        self.writer()?.write_pose(time_ns, &msg).py_err(py)
    }

    #[pyo3(signature = (time_ns, q, q_d = Floats(Vec::new()), theta = Floats(Vec::new()), dq = Floats(Vec::new()), dtheta = Floats(Vec::new())))]
    #[allow(clippy::too_many_arguments)]
    fn write_joints(
        &mut self,
        py: Python<'_>,
        time_ns: u64,
        q: Floats,
        q_d: Floats,
        theta: Floats,
        dq: Floats,
        dtheta: Floats,
    ) -> PyResult<()> {
        let msg = JointSample {
            q: axes(py, &q, "q")?,
            q_d: axes(py, &q_d, "q_d")?,
            theta: axes(py, &theta, "theta")?,
            dq: axes(py, &dq, "dq")?,
            dtheta: axes(py, &dtheta, "dtheta")?,
        };
        self.writer()?.write_joints(time_ns, &msg).py_err(py)
    }

    #[pyo3(signature = (time_ns, *, u = Floats(Vec::new()), force_error = Floats(Vec::new()), k_se = Floats(Vec::new()), k_se_cov = Floats(Vec::new()), k_f = Floats(Vec::new()), forgetting_factor = 1.0, estimator_updating = false, guard_fault = false, sensor_fault = false))]
    #[allow(clippy::too_many_arguments)]
    fn write_controller(
        &mut self,
        py: Python<'_>,
        time_ns: u64,
        u: Floats,
        force_error: Floats,
        k_se: Floats,
        k_se_cov: Floats,
        k_f: Floats,
        forgetting_factor: f64,
        estimator_updating: bool,
        guard_fault: bool,
        sensor_fault: bool,
    ) -> PyResult<()> {
        let msg = ControllerSample {
            u: axes(py, &u, "u")?,
            force_error: axes(py, &force_error, "force_error")?,
            k_se: axes(py, &k_se, "k_se")?,
            k_se_cov: axes(py, &k_se_cov, "k_se_cov")?,
            k_f: axes(py, &k_f, "k_f")?,
            lambda: forgetting_factor,
            estimator_updating,
            guard_fault,
            sensor_fault,
        };
        self.writer()?.write_controller(time_ns, &msg).py_err(py)
    }

    #[pyo3(signature = (time_ns, kind, text))]
    fn write_event(&mut self, py: Python<'_>, time_ns: u64, kind: &str, text: String) -> PyResult<()> {
        let msg = match kind {
            "phase" => Event::phase(text),
            "fault" => Event::fault(text),
            "message" => Event::message(text),
            _ => {
                return Err(PyValueError::new_err(format!(
                    "LogWriter: `kind` = {kind:?} must be 'phase', 'fault' or 'message'"
                )));
            }
        };
        self.writer()?.write_event(time_ns, &msg).py_err(py)
    }

    /// Closes the file; returns the message count per topic.
    fn finish<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let w = self
            .inner
            .take()
            .ok_or_else(|| PyValueError::new_err(format!("log {} is already finished", self.path.display())))?;
        let counts = w.finish().py_err(py)?;
        let d = PyDict::new(py);
        for ch in forcectl_log::Channel::ALL {
            d.set_item(ch.topic(), counts.get(ch))?;
        }
        Ok(d)
    }

    #[getter]
    fn path(&self) -> PathBuf {
        self.path.clone()
    }

    fn __enter__(slf: Py<Self>) -> Py<Self> {
        slf
    }

    #[pyo3(signature = (*_exc))]
    fn __exit__(&mut self, py: Python<'_>, _exc: &Bound<'_, pyo3::types::PyTuple>) -> PyResult<bool> {
        if self.inner.is_some() {
            self.finish(py)?;
        }
        Ok(false)
    }
}

/// Per-axis fields as a `(messages, width)` array, NaN-padded.
fn axes_matrix<'py>(py: Python<'py>, rows: &[&Axes]) -> PyResult<Bound<'py, PyAny>> {
    let width = rows.iter().map(|r| r.len()).max().unwrap_or(0);
    let mut flat = vec![f64::NAN; rows.len() * width];
    for (i, r) in rows.iter().enumerate() {
        flat[i * width..i * width + r.len()].copy_from_slice(r);
    }
    Ok(conv::matrix(py, flat, [rows.len(), width])?.into_any())
}

fn stamps<'py, T>(py: Python<'py>, d: &Bound<'py, PyDict>, msgs: &[Stamped<T>]) -> PyResult<()> {
    let t: Vec<u64> = msgs.iter().map(|m| m.log_time_ns).collect();
    let s: Vec<u32> = msgs.iter().map(|m| m.sequence).collect();
    d.set_item("time_ns", PyArray1::from_vec(py, t))?;
    d.set_item("sequence", PyArray1::from_vec(py, s))?;
    Ok(())
}

fn floats1<'py>(py: Python<'py>, v: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_vec(py, v)
}

fn flags<'py>(py: Python<'py>, v: Vec<bool>) -> Bound<'py, PyArray1<bool>> {
    PyArray1::from_vec(py, v)
}

fn vec3<'py>(py: Python<'py>, v: &[Vector3]) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = v.iter().flat_map(|p| [p.x, p.y, p.z]).collect();
    Ok(conv::matrix(py, flat, [v.len(), 3])?.into_any())
}

/// Reads a forcectl log: `{channel: {field: array}}` plus `truncated` and
/// `foreign_messages`.
#[pyfunction]
pub(crate) fn read_log<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let log = py.detach(|| LogReader::open(&path)).py_err(py)?;
    let out = PyDict::new(py);

    let force = PyDict::new(py);
    stamps(py, &force, log.force())?;
    let f: Vec<&ForceSample> = log.force().iter().map(|m| &m.msg).collect();
    force.set_item("measured", axes_matrix(py, &f.iter().map(|m| &m.measured).collect::<Vec<_>>())?)?;
    force.set_item("reference", axes_matrix(py, &f.iter().map(|m| &m.reference).collect::<Vec<_>>())?)?;
    force.set_item("conditioned", axes_matrix(py, &f.iter().map(|m| &m.conditioned).collect::<Vec<_>>())?)?;
    force.set_item("sensor_fault", flags(py, f.iter().map(|m| m.sensor_fault).collect()))?;
    out.set_item("force", force)?;

    let pose = PyDict::new(py);
    stamps(py, &pose, log.pose())?;
    let p: Vec<&PoseSample> = log.pose().iter().map(|m| &m.msg).collect();
    pose.set_item("position", vec3(py, &p.iter().map(|m| m.position).collect::<Vec<_>>())?)?;
    let q: Vec<f64> =
        p.iter().flat_map(|m| [m.orientation.x, m.orientation.y, m.orientation.z, m.orientation.w]).collect();
    pose.set_item("orientation", conv::matrix(py, q, [p.len(), 4])?)?;
    pose.set_item("setpoint", vec3(py, &p.iter().map(|m| m.setpoint).collect::<Vec<_>>())?)?;
    pose.set_item("commanded", vec3(py, &p.iter().map(|m| m.commanded).collect::<Vec<_>>())?)?;
    out.set_item("pose", pose)?;

    let joints = PyDict::new(py);
    stamps(py, &joints, log.joints())?;
    let j: Vec<&JointSample> = log.joints().iter().map(|m| &m.msg).collect();
    joints.set_item("q", axes_matrix(py, &j.iter().map(|m| &m.q).collect::<Vec<_>>())?)?;
    joints.set_item("q_d", axes_matrix(py, &j.iter().map(|m| &m.q_d).collect::<Vec<_>>())?)?;
    joints.set_item("theta", axes_matrix(py, &j.iter().map(|m| &m.theta).collect::<Vec<_>>())?)?;
    joints.set_item("dq", axes_matrix(py, &j.iter().map(|m| &m.dq).collect::<Vec<_>>())?)?;
    joints.set_item("dtheta", axes_matrix(py, &j.iter().map(|m| &m.dtheta).collect::<Vec<_>>())?)?;
    out.set_item("joints", joints)?;

    let ctl = PyDict::new(py);
    stamps(py, &ctl, log.controller())?;
    let c: Vec<&ControllerSample> = log.controller().iter().map(|m| &m.msg).collect();
    ctl.set_item("u", axes_matrix(py, &c.iter().map(|m| &m.u).collect::<Vec<_>>())?)?;
    ctl.set_item("force_error", axes_matrix(py, &c.iter().map(|m| &m.force_error).collect::<Vec<_>>())?)?;
    ctl.set_item("k_se", axes_matrix(py, &c.iter().map(|m| &m.k_se).collect::<Vec<_>>())?)?;
    ctl.set_item("k_se_cov", axes_matrix(py, &c.iter().map(|m| &m.k_se_cov).collect::<Vec<_>>())?)?;
    ctl.set_item("k_f", axes_matrix(py, &c.iter().map(|m| &m.k_f).collect::<Vec<_>>())?)?;
    ctl.set_item("forgetting_factor", floats1(py, c.iter().map(|m| m.lambda).collect()))?;
    ctl.set_item("estimator_updating", flags(py, c.iter().map(|m| m.estimator_updating).collect()))?;
    ctl.set_item("guard_fault", flags(py, c.iter().map(|m| m.guard_fault).collect()))?;
    ctl.set_item("sensor_fault", flags(py, c.iter().map(|m| m.sensor_fault).collect()))?;
    out.set_item("controller", ctl)?;

    let events = PyDict::new(py);
    stamps(py, &events, log.events())?;
    let kinds: Vec<&str> = log
        .events()
        .iter()
        .map(|m| match m.msg.kind {
            EventKind::Phase => "phase",
            EventKind::Fault => "fault",
            EventKind::Message => "message",
        })
        .collect();
    let texts: Vec<String> = log.events().iter().map(|m| m.msg.text.to_string()).collect();
    events.set_item("kind", kinds)?;
    events.set_item("text", texts)?;
    out.set_item("events", events)?;

    out.set_item("truncated", log.is_truncated())?;
    out.set_item("foreign_messages", log.foreign_messages())?;
    out.set_item("path", log.path().to_path_buf())?;
    Ok(out)
}
