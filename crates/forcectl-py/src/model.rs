//! Robot model and parameter files (`forcectl-model`).

use forcectl_model::params::load_riko106_joint;
use pyo3::prelude::*;
use pyo3::types::PyDict;

use crate::errors::IntoPy;

/// Reads a Nemec & Zlajpah 1994 joint parameter file (TOML, like `models/riko106_joint.toml`):
/// every value of the file by its name, and under `"params"` the joint
/// model's parameters for `JointPlant`/`SplitJoint`/`joint_loop_plant`.
#[pyfunction]
pub(crate) fn load_joint_params<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let j = load_riko106_joint(&path).py_err(py)?;
    let d = PyDict::new(py);
    for (k, v) in [
        ("force_gain", j.force_gain),
        ("force_zero", j.force_zero),
        ("position_gain", j.position_gain),
        ("velocity_feedforward", j.velocity_feedforward),
        ("velocity_p", j.velocity_p),
        ("velocity_i", j.velocity_i),
        ("tachometer", j.tachometer),
        ("torque_constant", j.torque_constant),
        ("back_emf", j.back_emf),
        ("resistance", j.resistance),
        ("damping", j.damping),
        ("inertia", j.inertia),
        ("environment_stiffness", j.environment_stiffness),
        ("reduction", j.reduction),
        ("anti_alias_pole", j.anti_alias_pole),
        ("period", j.period),
    ] {
        d.set_item(k, v)?;
    }
    let p = PyDict::new(py);
    for (k, v) in [
        ("k_p", j.position_gain),
        ("k_ff", j.velocity_feedforward),
        ("k_v", j.velocity_p),
        ("k_vi", j.velocity_i),
        ("k_t", j.tachometer),
        ("k_i", j.torque_constant),
        ("k_b", j.back_emf),
        ("r", j.resistance),
        ("b_eff", j.damping),
        ("h_eff", j.inertia),
        ("n", j.gear_ratio()),
    ] {
        p.set_item(k, v)?;
    }
    d.set_item("params", p)?;
    Ok(d)
}
