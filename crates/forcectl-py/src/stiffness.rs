//! Nemec & Zlajpah's stiffness experiments (§2.3, Fig. 5–6): the fixed and the
//! adaptive gain run through `forcectl_sim::scenario::stiffness`'s protocol.

use forcectl_sim::scenario::stiffness::{self, Experiment};
use forcectl_sim::scenario::{AdaptiveResult, GainMode, Riko106Plant, run_adaptive};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::{self, IntoPy};
use crate::metrics;

/// Seconds of a protocol time in ns.
fn s(ns: u64) -> f64 {
    ns as f64 * 1e-9
}

/// The trace, the contact losses and the protocol's metrics of one run.
fn run_dict<'py>(py: Python<'py>, r: &AdaptiveResult, test_step: bool) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("columns", metrics::columns(py, &r.trace)?)?;
    d.set_item("loss_times", PyArray1::from_slice(py, &r.loss_times_s))?;
    d.set_item("max_force", r.max_force)?;
    let change = s(stiffness::CHANGE_AT_NS);
    let end = f64::INFINITY;
    let m = PyDict::new(py);
    m.set_item("contact_losses", r.contact_losses())?;
    m.set_item("losses_after_change", r.losses_in(change, end))?;
    m.set_item("max_force", r.max_force)?;
    m.set_item("settle_after_change", r.within_band_after(change, stiffness::BAND).unwrap_or(f64::NAN))?;
    m.set_item("final_gain", r.last("gain_rad_per_n"))?;
    m.set_item("final_estimate", r.last("estimate_n_per_rad"))?;
    if test_step {
        let t0 = s(stiffness::TEST_AT_NS);
        let step = r.response(t0, end, stiffness::HELD_FORCE, stiffness::TEST_FORCE, 0.02);
        metrics::step_into(&m, step.as_ref())?;
    }
    d.set_item("metrics", m)?;
    Ok(d)
}

/// Nemec & Zlajpah 1994 Fig. 5–6: the protocol of `forcectl_sim::scenario::stiffness` with
/// the stiffness multiplied by `factor` at 2 s, run with the fixed and with
/// the adaptive gain (and, if `nominal`, with the fixed gain and no change);
/// `xi` defaults to the protocol's PI zero.
#[pyfunction]
#[pyo3(signature = (factor, *, plant = "printed", test_step = false, nominal = false, xi = None))]
pub(crate) fn stiffness_change<'py>(
    py: Python<'py>,
    factor: f64,
    plant: &str,
    test_step: bool,
    nominal: bool,
    xi: Option<f64>,
) -> PyResult<Bound<'py, PyDict>> {
    let plant = match plant {
        "printed" => Riko106Plant::Printed,
        "joint" => Riko106Plant::Joint,
        other => {
            return Err(PyValueError::new_err(format!(
                "stiffness_change: `plant` = {other:?} must be 'printed' or 'joint'"
            )));
        }
    };
    if !(factor.is_finite() && factor > 0.0) {
        return Err(errors::argument(py, "stiffness_change", "factor", factor, "must be finite and > 0"));
    }
    let xi = xi.unwrap_or(stiffness::XI);
    let ex = py.detach(|| Experiment::new(plant, xi)).py_err(py)?;
    let runs = py
        .detach(|| {
            let mut modes = vec![("fixed", GainMode::Fixed, factor), ("adaptive", GainMode::Adaptive, factor)];
            if nominal {
                modes.push(("nominal", GainMode::Fixed, 1.0));
            }
            modes
                .into_iter()
                .map(|(name, mode, f)| run_adaptive(&ex.scenario(mode, f, test_step)).map(|r| (name, r)))
                .collect::<Result<Vec<_>, _>>()
        })
        .py_err(py)?;
    let d = PyDict::new(py);
    for (name, r) in &runs {
        d.set_item(*name, run_dict(py, r, test_step)?)?;
    }
    let design = PyDict::new(py);
    let g = &ex.design;
    for (k, v) in [
        ("nominal_stiffness", g.nominal_stiffness),
        ("xi", g.xi),
        ("zeta", g.zeta),
        ("gain", g.gain),
        ("critical_gain", g.critical_gain),
        ("k0", g.k0()),
    ] {
        design.set_item(k, v)?;
    }
    d.set_item("design", design)?;
    let protocol = PyDict::new(py);
    protocol.set_item("plant", ex.plant.name())?;
    protocol.set_item("factor", factor)?;
    protocol.set_item("initial_force", stiffness::INITIAL_FORCE)?;
    protocol.set_item("held_force", stiffness::HELD_FORCE)?;
    protocol.set_item("test_force", if test_step { stiffness::TEST_FORCE } else { f64::NAN })?;
    protocol.set_item("change_at", s(stiffness::CHANGE_AT_NS))?;
    protocol.set_item("test_at", if test_step { s(stiffness::TEST_AT_NS) } else { f64::NAN })?;
    protocol
        .set_item("duration", s(if test_step { stiffness::TEST_DURATION_NS } else { stiffness::RISE_DURATION_NS }))?;
    protocol.set_item("band", stiffness::BAND)?;
    d.set_item("protocol", protocol)?;
    Ok(d)
}
