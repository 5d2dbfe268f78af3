//! Pérez-Ubeda et al.'s experiments on the simulated UR3 (`forcectl_sim::scenario::ur3`):
//! the inner loops (§6.1), the outer laws (§6.2) and polishing (§6.3), each
//! run in Rust with the GIL released (the runs of one experiment in
//! parallel), returned as dicts of NumPy columns and metrics.

use forcectl_sim::env::geometry::Material;
use forcectl_sim::scenario::task::{Outcome, TaskEventKind, TaskResult};
use forcectl_sim::scenario::ur3::inner::{InnerProtocol, run_inner};
use forcectl_sim::scenario::ur3::outer::{Derivative, OuterProtocol, run_outer};
use forcectl_sim::scenario::ur3::polishing::{Polish, PolishProtocol, run_polishing};
use forcectl_sim::scenario::ur3::{PICK_BAND, Stroke, Ur3, Ur3Error};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::errors::{self, IntoPy};
use crate::metrics;

impl<T> IntoPy<T> for Result<T, Ur3Error> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| match e {
            Ur3Error::Model(m) => errors::model(py, &m),
            Ur3Error::Config(c) => errors::config(py, &c),
            Ur3Error::Reach { y, error } => {
                errors::argument(py, "Stroke", "y", y, &format!("is out of the UR3's reach ({error})"))
            }
        })
    }
}

/// The `"quick"` or the `"full"` protocol of an experiment.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Length {
    Quick,
    Full,
}

fn length(protocol: &str, name: &str) -> PyResult<Length> {
    match protocol {
        "quick" => Ok(Length::Quick),
        "full" => Ok(Length::Full),
        other => Err(PyValueError::new_err(format!("{name}: `protocol` = {other:?} must be 'quick' or 'full'"))),
    }
}

fn material(name: &str, block: &str) -> PyResult<Material> {
    match name {
        "polymer" => Ok(Material::POLYMER),
        "aluminium" => Ok(Material::ALUMINIUM),
        other => {
            Err(PyValueError::new_err(format!("{block}: `material` = {other:?} must be 'polymer' or 'aluminium'")))
        }
    }
}

/// The stroke `(from, to, speed)` (m, m, m/s) over `default`, checked by
/// [`Stroke::new`].
fn stroke(py: Python<'_>, s: Option<(f64, f64, f64)>, default: Stroke) -> PyResult<Stroke> {
    let Some((from, to, speed)) = s else { return Ok(default) };
    Stroke::new(from, to, speed).map_err(|e| errors::config(py, &e))
}

fn positive(py: Python<'_>, block: &str, field: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() && v > 0.0 { Ok(v) } else { Err(errors::argument(py, block, field, v, "must be finite and > 0")) }
}

fn finite(py: Python<'_>, block: &str, field: &str, v: f64) -> PyResult<f64> {
    if v.is_finite() { Ok(v) } else { Err(errors::argument(py, block, field, v, "must be finite")) }
}

fn outcome(o: &Outcome) -> &'static str {
    match o {
        Outcome::Running => "running",
        Outcome::Completed => "completed",
        Outcome::Stopped(_) => "stopped",
        Outcome::Timeout => "timeout",
    }
}

fn event_name(k: &TaskEventKind) -> String {
    match k {
        TaskEventKind::Phase(p) => format!("phase {:?} -> {:?}", p.from, p.to),
        TaskEventKind::Guard(g) => format!("guard {g:?}"),
        TaskEventKind::PathStart => "path start".into(),
        TaskEventKind::PathEnd => "path end".into(),
        TaskEventKind::Stop(s) => format!("stop {s:?}"),
    }
}

/// The record of a task: columns, events, outcome and its windows.
fn task_dict<'py>(py: Python<'py>, r: &TaskResult) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("columns", metrics::columns(py, &r.trace)?)?;
    let events = PyList::empty(py);
    for e in &r.events {
        events.append((e.time_s, event_name(&e.kind)))?;
    }
    d.set_item("events", events)?;
    d.set_item("outcome", outcome(&r.outcome))?;
    d.set_item("period", r.period)?;
    d.set_item("stroke", r.stroke())?;
    d.set_item("contact_time", r.contact_time())?;
    d.set_item("contact_losses", r.contact_losses())?;
    d.set_item("emergency_stop", r.emergency_stop())?;
    d.set_item("metrics", metrics::force(py, &r.tracking_metrics(PICK_BAND))?)?;
    Ok(d)
}

fn load(py: Python<'_>) -> PyResult<Ur3> {
    py.detach(Ur3::load).py_err(py)
}

/// Pérez-Ubeda et al. 2020 §6.1 (Fig. 6–8): the absolute, incremental and velocity inner loops
/// on the polymer and the aluminium plate.
#[pyfunction]
#[pyo3(signature = (*, protocol = "quick", stroke = None, plate_height = 0.0, kp_position = None, kp_velocity = None, force_ref = None, segments = None))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn ur3_inner<'py>(
    py: Python<'py>,
    protocol: &str,
    stroke: Option<(f64, f64, f64)>,
    plate_height: f64,
    kp_position: Option<f64>,
    kp_velocity: Option<f64>,
    force_ref: Option<f64>,
    segments: Option<usize>,
) -> PyResult<Bound<'py, PyList>> {
    let b = "InnerProtocol";
    let base = match length(protocol, "ur3_inner")? {
        Length::Quick => InnerProtocol::quick(),
        Length::Full => InnerProtocol::full(),
    };
    let p = InnerProtocol {
        stroke: self::stroke(py, stroke, base.stroke)?,
        plate_height: finite(py, b, "plate_height", plate_height)?,
        kp_position: positive(py, b, "kp_position", kp_position.unwrap_or(base.kp_position))?,
        kp_velocity: positive(py, b, "kp_velocity", kp_velocity.unwrap_or(base.kp_velocity))?,
        force_ref: positive(py, b, "force_ref", force_ref.unwrap_or(base.force_ref))?,
        segments: segments.unwrap_or(base.segments),
    };
    if p.segments == 0 {
        return Err(errors::argument(py, b, "segments", 0.0, "must be > 0"));
    }
    let ur3 = load(py)?;
    let runs = py.detach(|| run_inner(&ur3, &p)).py_err(py)?;
    let out = PyList::empty(py);
    for r in &runs {
        let d = task_dict(py, &r.result)?;
        d.set_item("loop", r.l.tag())?;
        d.set_item("loop_name", r.l.name())?;
        d.set_item("plate", r.plate)?;
        let seg = PyDict::new(py);
        let col = |f: fn(&forcectl_sim::scenario::ur3::inner::Segment) -> f64| {
            PyArray1::from_vec(py, r.segments.iter().map(f).collect())
        };
        seg.set_item("y", col(|s| s.y))?;
        seg.set_item("kz", col(|s| s.kz))?;
        seg.set_item("active_k", col(|s| s.active_k))?;
        seg.set_item("mean", col(|s| s.mean))?;
        seg.set_item("std", col(|s| s.std))?;
        d.set_item("segments", seg)?;
        d.set_item("drift", r.drift().unwrap_or(f64::NAN))?;
        d.set_item("worst_segment_error", r.worst_segment_error(p.force_ref).unwrap_or(f64::NAN))?;
        out.append(d)?;
    }
    Ok(out)
}

/// Pérez-Ubeda et al. 2020 §6.2 (Fig. 9–10, Tables 6–7): P, PV, PD, PI, PIV and P+FF with
/// Table 6's gains on the velocity loop, then PD with `K_df` as printed.
#[pyfunction]
#[pyo3(signature = (*, protocol = "quick", stroke = None, material = "polymer", force_ref = None))]
pub(crate) fn ur3_outer<'py>(
    py: Python<'py>,
    protocol: &str,
    stroke: Option<(f64, f64, f64)>,
    material: &str,
    force_ref: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    let b = "OuterProtocol";
    let base = match length(protocol, "ur3_outer")? {
        Length::Quick => OuterProtocol::quick(),
        Length::Full => OuterProtocol::full(),
    };
    let p = OuterProtocol {
        stroke: self::stroke(py, stroke, base.stroke)?,
        material: self::material(material, b)?,
        force_ref: positive(py, b, "force_ref", force_ref.unwrap_or(base.force_ref))?,
    };
    let ur3 = load(py)?;
    let runs = py.detach(|| run_outer(&ur3, &p)).py_err(py)?;
    let out = PyList::empty(py);
    for r in &runs {
        let d = task_dict(py, &r.result)?;
        d.set_item("law", r.law.tag())?;
        d.set_item("law_name", r.law.name())?;
        d.set_item(
            "derivative",
            match r.derivative {
                Derivative::PerSample => "per_sample",
                Derivative::AsPrinted => "as_printed",
            },
        )?;
        d.set_item("impact", metrics::impact(py, &r.impact)?)?;
        d.set_item("points", r.points().map(|p| p.to_vec()))?;
        d.set_item("total", r.total())?;
        out.append(d)?;
    }
    Ok(out)
}

/// Pérez-Ubeda et al. 2020 §6.3 (Fig. 11–12, Table 8): polishing under PIV at each of `forces`
/// and the position-only program.
#[pyfunction]
#[pyo3(signature = (*, protocol = "quick", stroke = None, forces = None, uncontrolled_force = None, height = None, slope = None))]
pub(crate) fn ur3_polishing<'py>(
    py: Python<'py>,
    protocol: &str,
    stroke: Option<(f64, f64, f64)>,
    forces: Option<(f64, f64)>,
    uncontrolled_force: Option<f64>,
    height: Option<f64>,
    slope: Option<f64>,
) -> PyResult<Bound<'py, PyList>> {
    let b = "PolishProtocol";
    let base = match length(protocol, "ur3_polishing")? {
        Length::Quick => PolishProtocol::quick(),
        Length::Full => PolishProtocol::full(),
    };
    let (f0, f1) = forces.unwrap_or((base.forces[0], base.forces[1]));
    let mut surface = base.surface;
    surface.height = finite(py, b, "height", height.unwrap_or(surface.height))?;
    surface.slope = finite(py, b, "slope", slope.unwrap_or(surface.slope))?;
    let p = PolishProtocol {
        stroke: self::stroke(py, stroke, base.stroke)?,
        surface,
        forces: [positive(py, b, "forces[0]", f0)?, positive(py, b, "forces[1]", f1)?],
        uncontrolled_force: positive(
            py,
            b,
            "uncontrolled_force",
            uncontrolled_force.unwrap_or(base.uncontrolled_force),
        )?,
    };
    let ur3 = load(py)?;
    let runs = py.detach(|| run_polishing(&ur3, &p)).py_err(py)?;
    let out = PyList::empty(py);
    for r in &runs {
        let d = task_dict(py, &r.result)?;
        let (kind, f) = match r.kind {
            Polish::Controlled(f) => ("controlled", f),
            Polish::Uncontrolled(f) => ("uncontrolled", f),
        };
        d.set_item("kind", kind)?;
        d.set_item("force_ref", f)?;
        d.set_item("label", r.kind.label())?;
        out.append(d)?;
    }
    Ok(out)
}
