//! # forcectl-py — the `forcectl._forcectl` extension module
//!
//! Thin bindings of the Rust crates for the Python package `forcectl`
//! (`python/`). Nothing here computes control: every block, plant, design
//! tool and scenario is the Rust one; this crate converts arguments and
//! results (`conv.rs`) and maps errors to Python exceptions (`errors.rs`, one
//! table). Long work (sweeps, log reading) runs with the GIL released.
//!
//! Built by maturin (`pip install ./python`); it is not a default member of
//! the workspace, so `cargo test` needs no Python.

mod adapt;
mod arm;
mod axes;
mod controller;
mod conv;
mod errors;
mod filters;
mod identify;
mod laws;
mod log;
mod metrics;
mod model;
mod phase;
mod pickle;
mod sim;
mod stiffness;
mod sweep;
mod ur3;

use pyo3::prelude::*;

/// The extension module.
#[pymodule]
fn _forcectl(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    metrics::register(m)?;
    m.add_class::<laws::PyIncrementalPi>()?;
    m.add_class::<laws::PyOuterLaw>()?;
    m.add_class::<filters::PyLowPass>()?;
    m.add_class::<filters::PyStateVariableFilter>()?;
    m.add_class::<adapt::PyStiffnessEstimator>()?;
    m.add_class::<adapt::PyAdaptiveGain>()?;
    m.add_class::<controller::PyForceController>()?;
    m.add_class::<phase::PyPhaseMachine>()?;
    m.add_class::<log::PyLogWriter>()?;
    m.add_function(wrap_pyfunction!(log::read_log, m)?)?;
    m.add_class::<sim::PyTfPlant>()?;
    m.add_class::<sim::PyJointPlant>()?;
    m.add_class::<sim::PySplitJoint>()?;
    m.add_class::<sim::PyForceLoop>()?;
    m.add_function(wrap_pyfunction!(sim::riko106_joint_params, m)?)?;
    m.add_function(wrap_pyfunction!(sim::step_response, m)?)?;
    m.add_function(wrap_pyfunction!(sim::step_metrics_of, m)?)?;
    m.add_function(wrap_pyfunction!(sim::contact_losses_of, m)?)?;
    m.add_function(wrap_pyfunction!(sim::joint_loop_plant, m)?)?;
    m.add_function(wrap_pyfunction!(stiffness::stiffness_change, m)?)?;
    m.add_class::<arm::PyElasticArm>()?;
    m.add_function(wrap_pyfunction!(ur3::ur3_inner, m)?)?;
    m.add_function(wrap_pyfunction!(ur3::ur3_outer, m)?)?;
    m.add_function(wrap_pyfunction!(ur3::ur3_polishing, m)?)?;
    m.add_function(wrap_pyfunction!(sweep::sweep_step, m)?)?;
    m.add_function(wrap_pyfunction!(model::load_joint_params, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify_arrays, m)?)?;
    m.add_function(wrap_pyfunction!(identify::identify_log, m)?)?;
    m.add_function(wrap_pyfunction!(identify::read_model, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
