//! Sweeps of the force step: the Rust engine on all cores with the GIL
//! released, a progress callback and Ctrl-C handled while it runs.
//!
//! The engine (`forcectl_sim::sweep`) runs on a scoped thread and writes
//! straight into NumPy arrays allocated here. The calling thread waits with
//! the GIL released, and every `interval` seconds (or when the sweep ends)
//! takes the GIL back to run Python's signal handlers (`check_signals`:
//! Ctrl-C raises `KeyboardInterrupt` there) and the progress callback. An
//! exception from either cancels the sweep; the workers stop after their
//! current batch, the thread is joined, and the exception propagates.

use std::sync::{Condvar, Mutex};
use std::time::Duration;

use forcectl_sim::sweep::{
    RunMetrics, StepRuns, SweepBuffers, SweepControl, SweepError, Traces, sweep_shape, sweep_step_into,
};
use numpy::{Element, PyArray1, PyArray2, PyArrayMethods, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::exceptions::{PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::conv::Floats;
use crate::errors;
use crate::sim;

fn sweep_error(py: Python<'_>, e: &SweepError) -> PyErr {
    match e {
        SweepError::Config(c) if c.axis.is_some() => errors::config_in_run(py, c),
        SweepError::Config(c) => errors::config(py, c),
        // Only reached when the workers were cancelled without a Python
        // exception (cannot happen here: cancel follows an exception).
        SweepError::Cancelled { .. } => PyRuntimeError::new_err(e.to_string()),
    }
}

/// The array the traces go into, in the precision asked for.
enum ForceArray<'py> {
    F64(Bound<'py, PyArray2<f64>>),
    F32(Bound<'py, PyArray2<f32>>),
}

/// A write guard on a [`ForceArray`].
enum ForceWrite<'py> {
    F64(PyReadwriteArray2<'py, f64>),
    F32(PyReadwriteArray2<'py, f32>),
}

/// `out` as an array of `E` (NumPy's `dtype`) of shape `(n, samples)`,
/// C-contiguous.
fn out_array<'py, E: Element>(
    out: &Bound<'py, PyAny>,
    dtype: &str,
    n: usize,
    samples: usize,
) -> PyResult<Bound<'py, PyArray2<E>>> {
    let o = out
        .cast::<PyArray2<E>>()
        .map_err(|_| PyValueError::new_err(format!("sweep: `out` must be a 2-D {dtype} array (runs × samples)")))?;
    if o.shape() != [n, samples] {
        return Err(PyValueError::new_err(format!(
            "sweep: `out` has shape {:?}, must be ({n}, {samples}) (runs × samples)",
            o.shape()
        )));
    }
    if !o.is_c_contiguous() {
        return Err(PyValueError::new_err("sweep: `out` must be C-contiguous"));
    }
    Ok(o.clone())
}

fn write_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(format!("sweep: `out`: {e}"))
}

/// Runs the force step once per run; per-run parameters are 1-D arrays of
/// equal length (or one value). `single` stores the traces as `float32`.
#[pyfunction]
#[pyo3(signature = (plant = None, *, gain = Floats::one(0.06), stiffness = Floats::one(350.0), xi = Floats::one(0.997), force_ref = Floats::one(70.0), max_command = Floats::one(100.0), max_rate = Floats::one(1e4), duration = 3.0, band = 0.02, threads = 0, traces = true, metrics = true, progress = None, interval = 0.05, out = None, single = false))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn sweep_step<'py>(
    py: Python<'py>,
    plant: Option<&Bound<'py, PyAny>>,
    gain: Floats,
    stiffness: Floats,
    xi: Floats,
    force_ref: Floats,
    max_command: Floats,
    max_rate: Floats,
    duration: f64,
    band: f64,
    threads: usize,
    traces: bool,
    metrics: bool,
    progress: Option<&Bound<'py, PyAny>>,
    interval: f64,
    out: Option<Bound<'py, PyAny>>,
    single: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if !(interval.is_finite() && interval > 0.0) {
        return Err(errors::argument(py, "sweep", "interval", interval, "must be > 0 (s)"));
    }
    let base = sim::scenario(py, plant, 0.06, 350.0, 0.997, 70.0, 100.0, 1e4, duration, band)?;
    let runs = StepRuns {
        gain: &gain.0,
        stiffness: &stiffness.0,
        xi: &xi.0,
        force_ref: &force_ref.0,
        max_command: &max_command.0,
        max_rate: &max_rate.0,
    };
    let (n, samples) = sweep_shape(&base, &runs).map_err(|e| sweep_error(py, &e))?;
    // The traces go into `out` when the caller gives one (a buffer reused
    // across sweeps: no fresh pages to fault in), else into a new array.
    let force = match (traces, out) {
        (false, Some(_)) => {
            return Err(PyValueError::new_err("sweep: `out` is given but traces=False: there are no traces to write"));
        }
        (false, None) => None,
        (true, Some(o)) if single => Some(ForceArray::F32(out_array(&o, "float32", n, samples)?)),
        (true, Some(o)) => Some(ForceArray::F64(out_array(&o, "float64", n, samples)?)),
        (true, None) if single => Some(ForceArray::F32(PyArray2::zeros(py, [n, samples], false))),
        (true, None) => Some(ForceArray::F64(PyArray2::zeros(py, [n, samples], false))),
    };
    let mut force_rw = match force.as_ref() {
        Some(ForceArray::F64(f)) => Some(ForceWrite::F64(f.try_readwrite().map_err(write_error)?)),
        Some(ForceArray::F32(f)) => Some(ForceWrite::F32(f.try_readwrite().map_err(write_error)?)),
        None => None,
    };
    let mut run_metrics = if metrics { vec![nan_metrics(); n] } else { Vec::new() };
    let buffers = SweepBuffers {
        force: match force_rw.as_mut() {
            Some(ForceWrite::F64(rw)) => Some(Traces::F64(rw.as_slice_mut().map_err(write_error)?)),
            Some(ForceWrite::F32(rw)) => Some(Traces::F32(rw.as_slice_mut().map_err(write_error)?)),
            None => None,
        },
        metrics: metrics.then_some(run_metrics.as_mut_slice()),
    };

    let control = SweepControl::new();
    let finished = (Mutex::new(false), Condvar::new());
    let wait = Duration::from_secs_f64(interval);
    let outcome: PyResult<Result<(), SweepError>> = std::thread::scope(|s| {
        let worker = s.spawn(|| {
            let r = sweep_step_into(&base, &runs, threads, &control, buffers);
            let (lock, cv) = &finished;
            if let Ok(mut done) = lock.lock() {
                *done = true;
            }
            cv.notify_all();
            r
        });
        loop {
            let done = py.detach(|| {
                let (lock, cv) = &finished;
                match lock.lock() {
                    Ok(g) => cv.wait_timeout_while(g, wait, |done| !*done).map(|(g, _)| *g).unwrap_or(true),
                    Err(_) => true,
                }
            });
            let checked = py.check_signals().and_then(|()| match progress {
                Some(cb) => cb.call1((control.done(), n)).map(|_| ()),
                None => Ok(()),
            });
            if let Err(e) = checked {
                control.cancel();
                let _ = py.detach(|| worker.join());
                return Err(e);
            }
            if done {
                break;
            }
        }
        py.detach(|| worker.join()).map_err(|_| PyRuntimeError::new_err("the sweep's worker thread panicked"))
    });
    outcome?.map_err(|e| sweep_error(py, &e))?;
    drop(force_rw);

    let d = PyDict::new(py);
    d.set_item("runs", n)?;
    d.set_item("samples", samples)?;
    let period = match &base.plant {
        forcectl_sim::scenario::StepPlant::Tf(p) => p.period_ns(),
        forcectl_sim::scenario::StepPlant::Joint(j) => j.link.timing.main_period_ns,
    } as f64
        * 1e-9;
    d.set_item("period", period)?;
    match force {
        Some(ForceArray::F64(f)) => d.set_item("force", f)?,
        Some(ForceArray::F32(f)) => d.set_item("force", f)?,
        None => {}
    }
    if metrics {
        let col = |f: fn(&RunMetrics) -> f64| PyArray1::from_vec(py, run_metrics.iter().map(f).collect());
        d.set_item("rise_time", col(|m| m.rise_time))?;
        d.set_item("overshoot_pct", col(|m| m.overshoot_pct))?;
        d.set_item("settling_time", col(|m| m.settling_time))?;
        d.set_item("steady_state_error", col(|m| m.steady_state_error))?;
        d.set_item("peak", col(|m| m.peak))?;
        d.set_item("max_force", col(|m| m.max_force))?;
        let losses: Vec<u64> = run_metrics.iter().map(|m| m.contact_losses as u64).collect();
        d.set_item("contact_losses", PyArray1::from_vec(py, losses))?;
    }
    Ok(d)
}

fn nan_metrics() -> RunMetrics {
    RunMetrics {
        rise_time: f64::NAN,
        overshoot_pct: f64::NAN,
        settling_time: f64::NAN,
        steady_state_error: f64::NAN,
        peak: f64::NAN,
        max_force: f64::NAN,
        contact_losses: 0,
    }
}
