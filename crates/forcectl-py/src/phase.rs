//! The task-phase state machine of one contact normal
//! (`forcectl::PhaseMachine`: approach, impact, tracking, lost, depart).

use forcectl::{PhaseCommand, PhaseConfig, PhaseInput, PhaseMachine, PhaseOutput};
use numpy::PyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::errors::IntoPy;
use crate::pickle;

fn command(name: Option<&str>) -> PyResult<Option<PhaseCommand>> {
    match name {
        None => Ok(None),
        Some("approach") => Ok(Some(PhaseCommand::Approach)),
        Some("depart") => Ok(Some(PhaseCommand::Depart)),
        Some("abort") => Ok(Some(PhaseCommand::Abort)),
        Some(other) => Err(PyValueError::new_err(format!(
            "PhaseMachine: `command` = {other:?} must be 'approach', 'depart', 'abort' or None"
        ))),
    }
}

/// The phase machine of Pérez-Ubeda et al. 2020 §3, §5.3 (Fig. 5) and Nemec & Zlajpah 1994 Fig. 8.
#[pyclass(module = "forcectl._forcectl", name = "PhaseMachine")]
#[derive(Clone)]
pub(crate) struct PyPhaseMachine {
    inner: PhaseMachine<f64>,
    last: Option<PhaseOutput<f64>>,
}

#[pymethods]
impl PyPhaseMachine {
    #[new]
    #[pyo3(signature = (period, approach_speed, depart_distance, *, contact_threshold = None, loss_threshold = None, loss_ticks = None, reach_band = None, impact_gain_scale = None, reapproach_speed = None, depart_speed = None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        period: f64,
        approach_speed: f64,
        depart_distance: f64,
        contact_threshold: Option<f64>,
        loss_threshold: Option<f64>,
        loss_ticks: Option<u32>,
        reach_band: Option<f64>,
        impact_gain_scale: Option<f64>,
        reapproach_speed: Option<f64>,
        depart_speed: Option<f64>,
    ) -> PyResult<Self> {
        let d = PhaseConfig::new(period, approach_speed, depart_distance);
        let cfg = PhaseConfig {
            contact_threshold: contact_threshold.unwrap_or(d.contact_threshold),
            loss_threshold: loss_threshold.unwrap_or(d.loss_threshold),
            loss_ticks: loss_ticks.unwrap_or(d.loss_ticks),
            reach_band: reach_band.unwrap_or(d.reach_band),
            impact_gain_scale: impact_gain_scale.unwrap_or(d.impact_gain_scale),
            reapproach_speed: reapproach_speed.unwrap_or(d.reapproach_speed),
            depart_speed: depart_speed.unwrap_or(d.depart_speed),
            ..d
        };
        Ok(Self { inner: PhaseMachine::new(cfg).py_err(py)?, last: None })
    }

    #[pyo3(signature = (force, force_ref = 0.0, command = None))]
    fn step(&mut self, force: f64, force_ref: f64, command: Option<&str>) -> PyResult<&'static str> {
        let x = PhaseInput { force, force_ref, command: self::command(command)? };
        let out = self.inner.step(&x);
        self.last = Some(out);
        Ok(out.phase.name())
    }

    #[pyo3(signature = (force, force_ref = None, commands = None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        force: Vec<f64>,
        force_ref: Option<&Bound<'py, PyAny>>,
        commands: Option<Vec<Option<String>>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let k = force.len();
        let refs = match force_ref {
            None => vec![0.0; k],
            Some(r) => match r.extract::<f64>() {
                Ok(v) => vec![v; k],
                Err(_) => r.extract::<Vec<f64>>()?,
            },
        };
        let commands = commands.unwrap_or_else(|| vec![None; k]);
        for (name, n) in [("force_ref", refs.len()), ("commands", commands.len())] {
            if n != k {
                let rule = format!("must have {k} samples, as `force`");
                return Err(crate::errors::argument(py, "PhaseMachine", &format!("{name}.size"), n as f64, &rule));
            }
        }
        let mut phase = Vec::with_capacity(k);
        let (mut gain_scale, mut velocity, mut advance) = (Vec::new(), Vec::new(), Vec::new());
        let (mut event, mut fault, mut rejected) = (Vec::new(), Vec::new(), Vec::new());
        for i in 0..k {
            let x = PhaseInput { force: force[i], force_ref: refs[i], command: self::command(commands[i].as_deref())? };
            let out = self.inner.step(&x);
            phase.push(out.phase.name());
            gain_scale.push(out.gain_scale);
            velocity.push(out.velocity);
            advance.push(out.path_may_advance);
            event.push(out.event.map(|e| e.to_string()));
            fault.push(out.fault.map(|f| f.to_string()));
            rejected.push(out.rejected.map(|c| c.to_string()));
            self.last = Some(out);
        }
        let d = PyDict::new(py);
        d.set_item("phase", phase)?;
        d.set_item("gain_scale", PyArray1::from_vec(py, gain_scale))?;
        d.set_item("velocity", PyArray1::from_vec(py, velocity))?;
        d.set_item("path_may_advance", PyArray1::from_vec(py, advance))?;
        d.set_item("event", event)?;
        d.set_item("fault", fault)?;
        d.set_item("rejected", rejected)?;
        py.import("forcectl._frame")?.getattr("Frame")?.call1((d,))
    }

    #[getter]
    fn phase(&self) -> &'static str {
        self.inner.phase().name()
    }

    #[getter]
    fn event(&self) -> Option<String> {
        self.last.and_then(|o| o.event).map(|e| e.to_string())
    }

    #[getter]
    fn gain_scale(&self) -> f64 {
        self.last.map_or(0.0, |o| o.gain_scale)
    }

    #[getter]
    fn velocity(&self) -> f64 {
        self.last.map_or(0.0, |o| o.velocity)
    }

    #[getter]
    fn path_may_advance(&self) -> bool {
        self.last.is_some_and(|o| o.path_may_advance)
    }

    #[getter]
    fn fault(&self) -> Option<String> {
        self.last.and_then(|o| o.fault).map(|f| f.to_string())
    }

    #[getter]
    fn rejected(&self) -> Option<String> {
        self.last.and_then(|o| o.rejected).map(|c| c.to_string())
    }

    #[getter]
    fn depart_ticks(&self) -> u32 {
        self.inner.depart_ticks()
    }

    fn __repr__(&self) -> String {
        format!("PhaseMachine(phase={:?})", self.inner.phase().name())
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the machine's configuration (`PhaseMachine::config`). Only a
    /// machine that has not stepped pickles (it starts in Idle; the core has
    /// no reset): the copy then steps as the original, bit for bit. A
    /// stepped machine's phase and counters have no setter, so it refuses
    /// rather than come back in Idle.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        if this.last.is_some() {
            return Err(pickle::moved("PhaseMachine", None));
        }
        let c = this.inner.config();
        let kwargs = PyDict::new(py);
        for (name, v) in [
            ("period", c.period),
            ("approach_speed", c.approach_speed),
            ("depart_distance", c.depart_distance),
            ("contact_threshold", c.contact_threshold),
            ("loss_threshold", c.loss_threshold),
            ("reach_band", c.reach_band),
            ("impact_gain_scale", c.impact_gain_scale),
            ("reapproach_speed", c.reapproach_speed),
            ("depart_speed", c.depart_speed),
        ] {
            kwargs.set_item(name, v)?;
        }
        kwargs.set_item("loss_ticks", c.loss_ticks)?;
        pickle::by_keywords(slf.as_any(), &kwargs, py.None().into_bound(py))
    }
}
