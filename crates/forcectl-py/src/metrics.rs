//! The one converter of the simulator's metrics and traces to Python: step
//! metrics, force metrics, impact metrics as dicts (NaN where a time was
//! never reached, `None` where there are no metrics), a trace as a dict of
//! NumPy columns.

use forcectl_sim::metrics::{ForceMetrics, ImpactMetrics, StepMetrics};
use forcectl_sim::trace::Trace;
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Sets `rise_time`, `overshoot_pct`, `settling_time`, `steady_state_error`
/// and `peak` of `m` in `d` (all NaN without a step).
pub(crate) fn step_into(d: &Bound<'_, PyDict>, m: Option<&StepMetrics>) -> PyResult<()> {
    let nan = f64::NAN;
    d.set_item("rise_time", m.and_then(|m| m.rise_time).unwrap_or(nan))?;
    d.set_item("overshoot_pct", m.map_or(nan, |m| m.overshoot_pct))?;
    d.set_item("settling_time", m.and_then(|m| m.settling_time).unwrap_or(nan))?;
    d.set_item("steady_state_error", m.map_or(nan, |m| m.steady_state_error))?;
    d.set_item("peak", m.map_or(nan, |m| m.peak))?;
    Ok(())
}

/// The step metrics as a dict.
pub(crate) fn step<'py>(py: Python<'py>, m: &StepMetrics) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    step_into(&d, Some(m))?;
    Ok(d)
}

/// The force metrics of a held force as a dict, or `None`.
pub(crate) fn force<'py>(py: Python<'py>, m: &Option<ForceMetrics>) -> PyResult<Bound<'py, PyAny>> {
    let Some(m) = m else { return Ok(py.None().into_bound(py)) };
    let d = PyDict::new(py);
    for (k, v) in [
        ("force_ref", m.force_ref),
        ("band", m.band),
        ("duration", m.duration_s),
        ("mean", m.mean),
        ("std", m.std),
        ("error_pct", m.error_pct),
        ("max", m.max),
        ("min", m.min),
        ("below_per_minute", m.below_per_minute()),
        ("above_per_minute", m.above_per_minute()),
    ] {
        d.set_item(k, v)?;
    }
    for (k, v) in [
        ("samples", m.samples),
        ("below", m.below),
        ("above", m.above),
        ("below_excursions", m.below_excursions),
        ("above_excursions", m.above_excursions),
    ] {
        d.set_item(k, v)?;
    }
    Ok(d.into_any())
}

/// The impact metrics as a dict, or `None`.
pub(crate) fn impact<'py>(py: Python<'py>, m: &Option<ImpactMetrics>) -> PyResult<Bound<'py, PyAny>> {
    let Some(m) = m else { return Ok(py.None().into_bound(py)) };
    let d = PyDict::new(py);
    d.set_item("peak", m.peak)?;
    d.set_item("overshoot_pct", m.overshoot_pct)?;
    d.set_item("time_to_reference", m.time_to_reference.unwrap_or(f64::NAN))?;
    d.set_item("settling_time", m.settling_time.unwrap_or(f64::NAN))?;
    Ok(d.into_any())
}

/// Every column of `trace` into `d`, by its name.
pub(crate) fn columns_into(d: &Bound<'_, PyDict>, trace: &Trace) -> PyResult<()> {
    for name in trace.names() {
        d.set_item(name, PyArray1::from_slice(d.py(), trace.column(name).unwrap_or_default()))?;
    }
    Ok(())
}

/// The trace as a dict of columns.
pub(crate) fn columns<'py>(py: Python<'py>, trace: &Trace) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    columns_into(&d, trace)?;
    Ok(d)
}

/// The names of the simulator's trace columns, exported as module constants
/// (`TASK_COLUMNS`, `ADAPTIVE_COLUMNS`, `STEP_COLUMNS`): the Python package
/// names its fields after them.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    use pyo3::types::PyTuple;
    let py = m.py();
    m.add("TASK_COLUMNS", PyTuple::new(py, forcectl_sim::scenario::task::TASK_COLUMNS)?)?;
    m.add("ADAPTIVE_COLUMNS", PyTuple::new(py, forcectl_sim::scenario::ADAPTIVE_COLUMNS)?)?;
    m.add("STEP_COLUMNS", PyTuple::new(py, forcectl_sim::scenario::STEP_COLUMNS)?)?;
    Ok(())
}
