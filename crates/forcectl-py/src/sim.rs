//! The simulator: plants, the force step scenario, metrics and design tools.

use forcectl::timing::{AxisLinkConfig, KnotVelocity, TimingConfig};
use forcectl_sim::design::{DiscreteTf, ForceLoop, ForcePath, GainSearch, joint_loop_tf};
use forcectl_sim::metrics::{StepSpec, contact_losses, step_metrics};
use forcectl_sim::plant::{JointParams, JointPlant, JointPlantConfig, PositionLoop, TfPlant};
use forcectl_sim::scenario::{SplitJoint, StepPlant, StepResult, StepScenario, run_step};
use numpy::{Complex64, PyArray1, PyArray2};
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::{PyComplex, PyDict, PyTuple};

use crate::conv;
use crate::errors::{self, IntoPy};
use crate::metrics;
use crate::pickle;

/// Seconds to integer nanoseconds (rounded), refusing what does not fit.
pub(crate) fn ns(py: Python<'_>, block: &str, field: &str, seconds: f64) -> PyResult<u64> {
    let v = (seconds * 1e9).round();
    if !(v.is_finite() && v >= 0.0 && v < u64::MAX as f64) {
        return Err(errors::argument(py, block, field, seconds, "must be a finite, non-negative time in s"));
    }
    Ok(v as u64)
}

/// A stable discrete transfer function stepped once per period.
#[pyclass(module = "forcectl._forcectl", name = "TfPlant")]
#[derive(Clone)]
pub(crate) struct PyTfPlant {
    pub(crate) inner: TfPlant,
}

#[pymethods]
impl PyTfPlant {
    #[new]
    #[pyo3(signature = (num, den, period = 0.01))]
    fn new(py: Python<'_>, num: &Bound<'_, PyAny>, den: &Bound<'_, PyAny>, period: f64) -> PyResult<Self> {
        let num = conv::floats(num, "num")?;
        let den = conv::floats(den, "den")?;
        let period_ns = ns(py, "TfPlant", "period", period)?;
        Ok(Self { inner: TfPlant::new(&num, &den, period_ns).py_err(py)? })
    }

    #[staticmethod]
    fn riko106() -> Self {
        Self { inner: TfPlant::riko106() }
    }

    fn step(&mut self, u: f64) -> f64 {
        self.inner.step(u)
    }

    fn run<'py>(&mut self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let u = conv::floats(u, "u")?;
        let y: Vec<f64> = u.iter().map(|&v| self.inner.step(v)).collect();
        Ok(PyArray1::from_vec(py, y))
    }

    #[pyo3(signature = (u = 0.0))]
    fn reset_steady(&mut self, u: f64) {
        self.inner.reset_steady(u);
    }

    fn delayed(&self, py: Python<'_>, samples: usize) -> PyResult<Self> {
        Ok(Self { inner: TfPlant::from_tf(&self.inner.tf().delayed(samples)).py_err(py)? })
    }

    fn poles<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        let p = self.inner.tf().poles().py_err(py)?;
        Ok(PyArray1::from_vec(py, p))
    }

    #[getter]
    fn num<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.tf().num)
    }

    #[getter]
    fn den<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.tf().den)
    }

    #[getter]
    fn period(&self) -> f64 {
        self.inner.period_ns() as f64 * 1e-9
    }

    #[getter]
    fn dc_gain(&self) -> f64 {
        self.inner.tf().dc_gain()
    }

    #[getter]
    fn output(&self) -> f64 {
        self.inner.output()
    }

    #[getter]
    fn last_output(&self) -> f64 {
        self.inner.last_output()
    }

    #[getter]
    fn strictly_proper(&self) -> bool {
        self.inner.is_strictly_proper()
    }

    fn __repr__(&self) -> String {
        let tf = self.inner.tf();
        format!("TfPlant(num={:?}, den={:?}, period={})", tf.num, tf.den, self.period())
    }

    /// Pickles as `TfPlant(num, den, period)` (for sweeps on a Dask cluster):
    /// the transfer function and period; the copy starts at rest, as every
    /// sweep run does.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let tf = this.inner.tf();
        let kwargs = PyDict::new(py);
        kwargs.set_item("num", tf.num)?;
        kwargs.set_item("den", tf.den)?;
        kwargs.set_item("period", this.period())?;
        pickle::by_keywords(slf.as_any(), &kwargs, py.None().into_bound(py))
    }
}

/// Nemec & Zlajpah's joint parameters with the overrides of `params` (a dict of field
/// names to numbers).
fn joint_params(params: Option<&Bound<'_, PyDict>>) -> PyResult<JointParams> {
    let mut p = JointParams::riko106();
    if let Some(d) = params {
        for (k, v) in d.iter() {
            let key: String = k.extract()?;
            let value = conv::float(&v, &key)?;
            let slot = match key.as_str() {
                "k_p" => &mut p.k_p,
                "k_ff" => &mut p.k_ff,
                "k_v" => &mut p.k_v,
                "k_vi" => &mut p.k_vi,
                "k_t" => &mut p.k_t,
                "k_i" => &mut p.k_i,
                "k_b" => &mut p.k_b,
                "r" => &mut p.r,
                "b_eff" => &mut p.b_eff,
                "h_eff" => &mut p.h_eff,
                "n" => &mut p.n,
                _ => {
                    return Err(PyTypeError::new_err(format!(
                        "params: unknown joint parameter {key:?} (known: k_p, k_ff, k_v, k_vi, k_t, k_i, k_b, r, b_eff, h_eff, n)"
                    )));
                }
            };
            *slot = value;
        }
    }
    Ok(p)
}

fn params_dict<'py>(py: Python<'py>, p: &JointParams) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    for (k, v) in [
        ("k_p", p.k_p),
        ("k_ff", p.k_ff),
        ("k_v", p.k_v),
        ("k_vi", p.k_vi),
        ("k_t", p.k_t),
        ("k_i", p.k_i),
        ("k_b", p.k_b),
        ("r", p.r),
        ("b_eff", p.b_eff),
        ("h_eff", p.h_eff),
        ("n", p.n),
    ] {
        d.set_item(k, v)?;
    }
    Ok(d)
}

/// The parameters of Nemec & Zlajpah's joint model (the parameter table of §2.1).
#[pyfunction]
pub(crate) fn riko106_joint_params(py: Python<'_>) -> PyResult<Bound<'_, PyDict>> {
    params_dict(py, &JointParams::riko106())
}

/// Nemec & Zlajpah's continuous single joint (eq. 5–8) integrated at a fine step.
#[pyclass(module = "forcectl._forcectl", name = "JointPlant")]
#[derive(Clone)]
pub(crate) struct PyJointPlant {
    inner: JointPlant,
    /// Made, reset to `(q, f_ext)`, or commanded or stepped since.
    rest: pickle::Rest<(f64, f64)>,
}

#[pymethods]
impl PyJointPlant {
    #[new]
    #[pyo3(signature = (*, step = 1e-4, position_loop = "analog", params = None))]
    fn new(py: Python<'_>, step: f64, position_loop: &str, params: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let position_loop = match position_loop {
            "analog" => PositionLoop::Analog,
            "sampled" => PositionLoop::Sampled,
            other => {
                return Err(PyValueError::new_err(format!(
                    "JointPlant: `position_loop` = {other:?} must be 'analog' or 'sampled'"
                )));
            }
        };
        let cfg = JointPlantConfig {
            params: joint_params(params)?,
            step_ns: ns(py, "JointPlant", "step", step)?,
            position_loop,
        };
        Ok(Self { inner: JointPlant::new(cfg).py_err(py)?, rest: pickle::Rest::Made })
    }

    #[pyo3(signature = (q_ref, qdot_ref = 0.0))]
    fn command(&mut self, q_ref: f64, qdot_ref: f64) {
        self.inner.command(q_ref, qdot_ref);
        self.rest = pickle::Rest::Moved;
    }

    #[pyo3(signature = (f_ext = 0.0))]
    fn step(&mut self, f_ext: f64) {
        self.inner.step(f_ext);
        self.rest = pickle::Rest::Moved;
    }

    #[pyo3(signature = (q = 0.0, f_ext = 0.0))]
    fn reset(&mut self, q: f64, f_ext: f64) {
        self.inner.reset(q, f_ext);
        self.rest = pickle::Rest::Reset((q, f_ext));
    }

    #[getter]
    fn position(&self) -> f64 {
        self.inner.position()
    }

    #[getter]
    fn velocity(&self) -> f64 {
        self.inner.velocity()
    }

    #[getter]
    fn state(&self) -> (f64, f64, f64) {
        let [q, w, z] = self.inner.state();
        (q, w, z)
    }

    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, &self.inner.config().params)
    }

    fn __repr__(&self) -> String {
        format!("JointPlant(position={}, velocity={})", self.inner.position(), self.inner.velocity())
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the plant's parameters, step and position loop, and, for a plant
    /// `reset(q, f_ext)`, that reset, which `__setstate__` repeats. Only a
    /// plant at rest pickles (made or reset, not commanded or stepped
    /// since): the copy then runs as the original, bit for bit. A moved
    /// plant's state has no setter, so it refuses rather than come back at
    /// rest.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let state = this.rest.state("JointPlant", "reset()")?;
        let cfg = this.inner.config();
        let kwargs = PyDict::new(py);
        kwargs.set_item("step", cfg.step_ns as f64 * 1e-9)?;
        let position_loop = match cfg.position_loop {
            PositionLoop::Analog => "analog",
            PositionLoop::Sampled => "sampled",
        };
        kwargs.set_item("position_loop", position_loop)?;
        kwargs.set_item("params", params_dict(py, &cfg.params)?)?;
        pickle::by_keywords(slf.as_any(), &kwargs, state.into_bound_py_any(py)?)
    }

    /// Repeats the `reset(q, f_ext)` pickled by `__reduce__`.
    fn __setstate__(&mut self, state: Option<(f64, f64)>) {
        if let Some((q, f_ext)) = state {
            self.reset(q, f_ext);
        }
    }
}

/// The joint model under Nemec & Zlajpah's split timing, as the plant of a step
/// scenario.
#[pyclass(module = "forcectl._forcectl", name = "SplitJoint")]
#[derive(Clone)]
pub(crate) struct PySplitJoint {
    pub(crate) inner: SplitJoint,
}

#[pymethods]
impl PySplitJoint {
    #[new]
    #[pyo3(signature = (*, params = None, plant_step = 1e-4, main_period = 0.01, axis_period = 0.0016, exchange_delay = 1, antialias_pole = 50.0))]
    fn new(
        py: Python<'_>,
        params: Option<&Bound<'_, PyDict>>,
        plant_step: f64,
        main_period: f64,
        axis_period: f64,
        exchange_delay: usize,
        antialias_pole: f64,
    ) -> PyResult<Self> {
        let b = "SplitJoint";
        let timing = TimingConfig {
            main_period_ns: ns(py, b, "main_period", main_period)?,
            axis_period_ns: ns(py, b, "axis_period", axis_period)?,
            exchange_delay,
        };
        let inner = SplitJoint {
            params: joint_params(params)?,
            plant_step_ns: ns(py, b, "plant_step", plant_step)?,
            link: AxisLinkConfig { timing, velocity: KnotVelocity::default() },
            antialias_pole,
        };
        Ok(Self { inner })
    }

    #[getter]
    fn params<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        params_dict(py, &self.inner.params)
    }

    #[getter]
    fn main_period(&self) -> f64 {
        self.inner.link.timing.main_period_ns as f64 * 1e-9
    }

    fn __repr__(&self) -> String {
        let t = &self.inner.link.timing;
        format!(
            "SplitJoint(main_period={}, axis_period={}, exchange_delay={}, plant_step={})",
            t.main_period_ns as f64 * 1e-9,
            t.axis_period_ns as f64 * 1e-9,
            t.exchange_delay,
            self.inner.plant_step_ns as f64 * 1e-9
        )
    }

    /// Pickles (for sweeps on a Dask cluster) as the constructor called with
    /// the joint parameters and timing of the Rust scenario plant; the
    /// times go back to the same integer nanoseconds, so the copy's runs
    /// are the original's, bit for bit.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let j = slf.borrow().inner;
        let t = &j.link.timing;
        let kwargs = PyDict::new(py);
        kwargs.set_item("params", params_dict(py, &j.params)?)?;
        kwargs.set_item("plant_step", j.plant_step_ns as f64 * 1e-9)?;
        kwargs.set_item("main_period", t.main_period_ns as f64 * 1e-9)?;
        kwargs.set_item("axis_period", t.axis_period_ns as f64 * 1e-9)?;
        kwargs.set_item("exchange_delay", t.exchange_delay)?;
        kwargs.set_item("antialias_pole", j.antialias_pole)?;
        pickle::by_keywords(slf.as_any(), &kwargs, py.None().into_bound(py))
    }
}

/// The plant argument of the scenarios: a `TfPlant`, a `SplitJoint` or
/// `None` (Nemec & Zlajpah's printed `G(z)`).
pub(crate) fn step_plant(plant: Option<&Bound<'_, PyAny>>) -> PyResult<StepPlant> {
    match plant {
        None => Ok(StepPlant::Tf(TfPlant::riko106())),
        Some(p) => {
            if let Ok(tf) = p.cast::<PyTfPlant>() {
                Ok(StepPlant::Tf(tf.borrow().inner.clone()))
            } else if let Ok(j) = p.cast::<PySplitJoint>() {
                Ok(StepPlant::Joint(j.borrow().inner))
            } else {
                let t = p.get_type().name().map(|n| n.to_string()).unwrap_or_default();
                Err(PyTypeError::new_err(format!("plant: expected a TfPlant, a SplitJoint or None, got {t}")))
            }
        }
    }
}

/// The scenario from the Python arguments.
#[allow(clippy::too_many_arguments)]
pub(crate) fn scenario(
    py: Python<'_>,
    plant: Option<&Bound<'_, PyAny>>,
    gain: f64,
    stiffness: f64,
    xi: f64,
    force_ref: f64,
    max_command: f64,
    max_rate: f64,
    duration: f64,
    band: f64,
) -> PyResult<StepScenario> {
    Ok(StepScenario {
        plant: step_plant(plant)?,
        stiffness,
        gain,
        xi,
        force_ref,
        max_command,
        max_rate,
        duration_ns: ns(py, "StepScenario", "duration", duration)?,
        band,
    })
}

fn metrics_dict<'py>(py: Python<'py>, r: &StepResult) -> PyResult<Bound<'py, PyDict>> {
    let d = metrics::step(py, &r.metrics)?;
    d.set_item("max_force", r.max_force)?;
    d.set_item("contact_losses", r.contact_losses)?;
    Ok(d)
}

/// The force step of Nemec & Zlajpah 1994 eq. 9: trace columns and metrics.
#[pyfunction]
#[pyo3(signature = (plant = None, *, gain = 0.06, stiffness = 350.0, xi = 0.997, force_ref = 70.0, max_command = 100.0, max_rate = 1e4, duration = 3.0, band = 0.02))]
#[allow(clippy::too_many_arguments)]
pub(crate) fn step_response<'py>(
    py: Python<'py>,
    plant: Option<&Bound<'py, PyAny>>,
    gain: f64,
    stiffness: f64,
    xi: f64,
    force_ref: f64,
    max_command: f64,
    max_rate: f64,
    duration: f64,
    band: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let sc = scenario(py, plant, gain, stiffness, xi, force_ref, max_command, max_rate, duration, band)?;
    let r = py.detach(|| run_step(&sc)).py_err(py)?;
    let d = metrics::columns(py, &r.trace)?;
    d.set_item("metrics", metrics_dict(py, &r)?)?;
    Ok(d)
}

/// Step metrics of `y(t)` (see `forcectl_sim::metrics`).
#[pyfunction]
#[pyo3(signature = (t, y, *, target, initial = 0.0, t0 = 0.0, band = 0.02))]
pub(crate) fn step_metrics_of<'py>(
    py: Python<'py>,
    t: &Bound<'py, PyAny>,
    y: &Bound<'py, PyAny>,
    target: f64,
    initial: f64,
    t0: f64,
    band: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let t = conv::floats(t, "t")?;
    let y = conv::floats(y, "y")?;
    if t.len() != y.len() {
        return Err(errors::argument(
            py,
            "step_metrics",
            "y.size",
            y.len() as f64,
            &format!("must be {}, as `t`", t.len()),
        ));
    }
    let spec = StepSpec { t0, initial, target, band };
    let Some(m) = step_metrics(&t, &y, &spec) else {
        return Err(errors::argument(
            py,
            "step_metrics",
            "target",
            target,
            "must differ from `initial`, with a sample at or after `t0`",
        ));
    };
    metrics::step(py, &m)
}

/// Contact losses in a sequence of contact flags.
#[pyfunction]
#[pyo3(name = "contact_losses")]
pub(crate) fn contact_losses_of(flags: &Bound<'_, PyAny>) -> PyResult<usize> {
    let f = conv::bools(flags, "flags")?;
    Ok(contact_losses(f))
}

/// The force loop of Nemec & Zlajpah 1994 eq. 9 around a discrete plant, for root-locus design.
#[pyclass(module = "forcectl._forcectl", name = "ForceLoop")]
#[derive(Clone)]
pub(crate) struct PyForceLoop {
    inner: ForceLoop,
}

fn search(lo: f64, hi: f64, points: usize, rel_tol: f64) -> GainSearch {
    GainSearch { lo, hi, points, rel_tol }
}

#[pymethods]
impl PyForceLoop {
    #[new]
    #[pyo3(signature = (plant = None, *, stiffness = 350.0, xi = 0.997))]
    fn new(py: Python<'_>, plant: Option<PyRef<'_, PyTfPlant>>, stiffness: f64, xi: f64) -> PyResult<Self> {
        let tf = plant.map_or_else(|| TfPlant::riko106().tf(), |p| p.inner.tf());
        Ok(Self { inner: ForceLoop::new(tf, stiffness, xi).py_err(py)? })
    }

    fn poles<'py>(&self, py: Python<'py>, gain: f64) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
        Ok(PyArray1::from_vec(py, self.inner.poles(gain).py_err(py)?))
    }

    fn root_locus<'py>(&self, py: Python<'py>, gains: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyArray2<Complex64>>> {
        let gains = conv::floats(gains, "gains")?;
        let lp = &self.inner;
        let locus = py.detach(|| lp.root_locus(&gains)).py_err(py)?;
        let width = locus.iter().map(|p| p.poles.len()).max().unwrap_or(0);
        let mut flat = vec![Complex64::new(f64::NAN, f64::NAN); locus.len() * width];
        for (i, p) in locus.iter().enumerate() {
            flat[i * width..i * width + p.poles.len()].copy_from_slice(&p.poles);
        }
        numpy::PyArrayMethods::reshape(&PyArray1::from_vec(py, flat), [locus.len(), width])
    }

    fn characteristic<'py>(&self, py: Python<'py>, gain: f64) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_vec(py, self.inner.characteristic(gain))
    }

    fn dominant_damping(&self, py: Python<'_>, gain: f64) -> PyResult<f64> {
        self.inner.dominant_damping(gain).py_err(py)
    }

    fn dominant_pair<'py>(&self, py: Python<'py>, gain: f64) -> PyResult<Option<Bound<'py, PyComplex>>> {
        Ok(self.inner.dominant_pair(gain).py_err(py)?.map(|z| PyComplex::from_doubles(py, z.re, z.im)))
    }

    #[pyo3(signature = (*, lo = 1e-10, hi = 1e3, points = 3000, rel_tol = 1e-10))]
    fn critical_gain(&self, py: Python<'_>, lo: f64, hi: f64, points: usize, rel_tol: f64) -> PyResult<f64> {
        let s = search(lo, hi, points, rel_tol);
        let lp = &self.inner;
        py.detach(|| lp.critical_gain(&s)).py_err(py)
    }

    #[pyo3(signature = (zeta = 0.5, *, lo = 1e-10, hi = 1e3, points = 3000, rel_tol = 1e-10))]
    fn gain_for_damping(
        &self,
        py: Python<'_>,
        zeta: f64,
        lo: f64,
        hi: f64,
        points: usize,
        rel_tol: f64,
    ) -> PyResult<f64> {
        let s = search(lo, hi, points, rel_tol);
        let lp = &self.inner;
        py.detach(|| lp.gain_for_damping(zeta, &s)).py_err(py)
    }

    #[getter]
    fn plant(&self) -> PyResult<PyTfPlant> {
        let tf = self.inner.plant();
        // The plant was accepted by TfPlant::new already.
        TfPlant::from_tf(tf).map(|inner| PyTfPlant { inner }).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    #[getter]
    fn stiffness(&self) -> f64 {
        self.inner.k_se()
    }

    #[getter]
    fn xi(&self) -> f64 {
        self.inner.xi()
    }

    #[getter]
    fn period(&self) -> f64 {
        self.inner.plant().period_s()
    }

    fn __repr__(&self) -> String {
        format!("ForceLoop(stiffness={}, xi={}, period={})", self.inner.k_se(), self.inner.xi(), self.period())
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the loop's plant `G(z)` (a `TfPlant`, itself pickled as its
    /// constructor), `K_se` and `ξ`; the loop has no state, so the copy's
    /// poles, loci and gains are the original's, bit for bit.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let kwargs = PyDict::new(py);
        kwargs.set_item("plant", this.plant()?)?;
        kwargs.set_item("stiffness", this.inner.k_se())?;
        kwargs.set_item("xi", this.inner.xi())?;
        pickle::by_keywords(slf.as_any(), &kwargs, py.None().into_bound(py))
    }
}

/// The force-loop plant `G(z)` of the joint model (`z⁻ᵈ ZOH{a/(s+a) G1/(1 + K_se G2)}`).
#[pyfunction]
#[pyo3(signature = (*, params = None, antialias_pole = 50.0, period = 0.01, delay = 0.02, contact_stiffness = 350.0))]
pub(crate) fn joint_loop_plant(
    py: Python<'_>,
    params: Option<&Bound<'_, PyDict>>,
    antialias_pole: f64,
    period: f64,
    delay: f64,
    contact_stiffness: f64,
) -> PyResult<PyTfPlant> {
    let path = ForcePath {
        antialias_pole,
        period_ns: ns(py, "ForcePath", "period", period)?,
        delay_ns: ns(py, "ForcePath", "delay", delay)?,
        contact_stiffness,
    };
    let tf: DiscreteTf = joint_loop_tf(&joint_params(params)?, &path).py_err(py)?;
    Ok(PyTfPlant { inner: TfPlant::from_tf(&tf).py_err(py)? })
}
