//! Identification of the force loop (`forcectl_sim::identify`) from arrays
//! or from a log (`forcectl_log::LogReader::loop_series`), and the model
//! file: conversions only. The identification's and the series' errors are
//! raised as `IdentifyError` and `SeriesError` (both `ValueError`s) with the
//! Rust message (what to record instead), through the table of `errors.rs`.

use forcectl_log::LogReader;
use forcectl_sim::identify::{
    ArxModel, ArxSearch, Identification, Method, ModelFile, contact_stiffness, fit_orders, identify,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPy;
use crate::sim::ns;

fn method_of(name: &str) -> PyResult<Method> {
    match name {
        "output-error" => Ok(Method::OutputError),
        "arx" => Ok(Method::Arx),
        other => Err(PyValueError::new_err(format!("method '{other}': use 'output-error' or 'arx'"))),
    }
}

fn search(
    max_order: usize,
    max_delay: usize,
    validation_fraction: f64,
    offset: bool,
    method: &str,
    contact_force: f64,
) -> PyResult<ArxSearch> {
    Ok(ArxSearch {
        max_na: max_order,
        max_nb: max_order,
        max_delay,
        validation_fraction,
        offset,
        contact_force,
        method: method_of(method)?,
    })
}

/// The model as a dict (the fields of the Python `IdentifiedModel`).
fn model_dict<'py>(py: Python<'py>, m: &ArxModel, method: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let p = m.parameters();
    d.set_item("method", method)?;
    d.set_item("period", m.period_ns as f64 * 1e-9)?;
    d.set_item("delay", m.delay)?;
    d.set_item("a", m.a.clone())?;
    d.set_item("b", m.b.clone())?;
    d.set_item("offset", m.offset)?;
    d.set_item("theta", m.theta())?;
    d.set_item("std", m.std_errors())?;
    d.set_item("ci95", m.confidence_intervals())?;
    let cov: Vec<Vec<f64>> = (0..p).map(|i| (0..p).map(|j| m.covariance[(i, j)]).collect()).collect();
    d.set_item("covariance", cov)?;
    d.set_item("noise_std", m.noise_variance.sqrt())?;
    d.set_item("validation_fit", m.validation_fit)?;
    d.set_item("validation_rms", m.validation_rms)?;
    d.set_item("aic", m.aic)?;
    d.set_item("estimation_rows", m.estimation_rows)?;
    d.set_item("validation_rows", m.validation_rows)?;
    Ok(d)
}

fn identification_dict<'py>(py: Python<'py>, id: &Identification, method: &str) -> PyResult<Bound<'py, PyDict>> {
    let d = model_dict(py, &id.model, method)?;
    d.set_item("range", id.range)?;
    d.set_item("validation_start", id.validation_start)?;
    Ok(d)
}

/// Identifies the ARX model from command `u` to force `y` sampled every
/// `period` s; with `orders = (d, na, nb)` fits that one candidate without
/// the search and the data checks.
#[pyfunction]
#[pyo3(signature = (u, y, *, period, orders = None, max_order = 4, max_delay = 10, validation_fraction = 0.3, offset = true, method = "output-error", contact_force = 0.5))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn identify_arrays<'py>(
    py: Python<'py>,
    u: Vec<f64>,
    y: Vec<f64>,
    period: f64,
    orders: Option<(usize, usize, usize)>,
    max_order: usize,
    max_delay: usize,
    validation_fraction: f64,
    offset: bool,
    method: &str,
    contact_force: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let period_ns = ns(py, "identify", "period", period)?;
    let s = search(max_order, max_delay, validation_fraction, offset, method, contact_force)?;
    match orders {
        Some(o) => {
            let m = py.detach(|| fit_orders(&u, &y, period_ns, o, &s)).py_err(py)?;
            let d = model_dict(py, &m, method)?;
            d.set_item("range", (0, y.len()))?;
            d.set_item("validation_start", m.estimation_rows + o.1.max(o.0 + o.2 - 1))?;
            Ok(d)
        }
        None => {
            let id = py.detach(|| identify(&u, &y, period_ns, &s)).py_err(py)?;
            identification_dict(py, &id, method)
        }
    }
}

/// Identifies from a forcectl MCAP log (one axis, the excitation window);
/// the dict also holds the series (`time`, `command`, `force`), the axis,
/// the force field and `k_se` (None when the log does not give it).
#[pyfunction]
#[pyo3(signature = (path, *, axis = None, max_order = 4, max_delay = 10, validation_fraction = 0.3, offset = true, method = "output-error", contact_force = 0.5))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn identify_log<'py>(
    py: Python<'py>,
    path: std::path::PathBuf,
    axis: Option<usize>,
    max_order: usize,
    max_delay: usize,
    validation_fraction: f64,
    offset: bool,
    method: &str,
    contact_force: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let s = search(max_order, max_delay, validation_fraction, offset, method, contact_force)?;
    let log = py.detach(|| LogReader::open(&path)).py_err(py)?;
    let series = log.loop_series(axis).py_err(py)?;
    let id = py.detach(|| identify(&series.command, &series.force, series.period_ns, &s)).py_err(py)?;
    let d = identification_dict(py, &id, method)?;
    let (lo, hi) = id.range;
    let k_se = if series.position.is_empty() {
        None
    } else {
        contact_stiffness(&series.position[lo..hi], &series.force[lo..hi])
    };
    d.set_item("k_se", k_se)?;
    d.set_item("time", series.time_ns.iter().map(|&t| t as f64 * 1e-9).collect::<Vec<f64>>())?;
    d.set_item("command", series.command)?;
    d.set_item("force", series.force)?;
    d.set_item("axis", series.axis)?;
    d.set_item("force_field", series.force_field.name())?;
    Ok(d)
}

/// Reads a model file written by `forcectl identify --model`.
#[pyfunction]
pub(crate) fn read_model<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let text = std::fs::read_to_string(&path)
        .map_err(|e| pyo3::exceptions::PyOSError::new_err(format!("cannot read '{}': {e}", path.display())))?;
    let f = ModelFile::from_toml(&text).py_err(py)?;
    let m = f.model().py_err(py)?;
    let d = model_dict(py, &m, &f.model.method)?;
    d.set_item("k_se", f.k_se)?;
    d.set_item("log", f.source.log)?;
    Ok(d)
}
