//! Filters: the anti-alias low-pass and the state-variable filter (Tustin).

use forcectl::filter::{LowPass, LowPassConfig, StateVariableFilter, StateVariableFilterConfig};
use numpy::PyArray1;
use pyo3::prelude::*;

use crate::axes::{by_axes, new_axes, on_axes};
use crate::conv::{self, Floats};
use crate::errors::{self, IntoPy};

by_axes!(LowPassAxes, LowPass);
by_axes!(SvfAxes, StateVariableFilter);

fn channels(py: Python<'_>, block: &str, channels: usize) -> PyResult<usize> {
    if (1..=conv::MAX_AXES).contains(&channels) {
        Ok(channels)
    } else {
        Err(errors::argument(py, block, "channels", channels as f64, "must lie in [1, 6]"))
    }
}

fn lowpass_new<const N: usize>(py: Python<'_>, pole: f64, period: f64) -> PyResult<LowPass<f64, N>> {
    LowPass::new(LowPassConfig { pole, period }).py_err(py)
}

fn svf_new<const N: usize>(py: Python<'_>, time_constant: f64, period: f64) -> PyResult<StateVariableFilter<f64, N>> {
    StateVariableFilter::new(StateVariableFilterConfig { time_constant, period }).py_err(py)
}

/// `a/(s+a)` by Tustin on 1 to 6 channels.
#[pyclass(module = "forcectl._forcectl", name = "LowPass")]
#[derive(Clone)]
pub(crate) struct PyLowPass {
    inner: LowPassAxes,
}

const LP: &str = "LowPass";
const SVF: &str = "StateVariableFilter";

#[pymethods]
impl PyLowPass {
    #[new]
    #[pyo3(signature = (pole = 50.0, period = 0.01, *, channels = 1))]
    fn new(py: Python<'_>, pole: f64, period: f64, channels: usize) -> PyResult<Self> {
        let n = self::channels(py, LP, channels)?;
        Ok(Self { inner: new_axes!(LowPassAxes, n, lowpass_new(py, pole, period)) })
    }

    fn step<'py>(&mut self, py: Python<'py>, u: Floats) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(LowPassAxes, &mut self.inner, f => {
            let u = conv::vector_of(py, &u, LP, "u")?;
            Ok(conv::array1(py, &f.step(&u)))
        })
    }

    fn run<'py>(&mut self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(LowPassAxes, &mut self.inner, f => {
            let rows = conv::series(u, LP, "u")?;
            let out: Vec<_> = rows.iter().map(|r| f.step(r)).collect();
            conv::rows(py, &out, true)
        })
    }

    #[pyo3(signature = (value = Floats::one(0.0)))]
    fn reset(&mut self, py: Python<'_>, value: Floats) -> PyResult<()> {
        on_axes!(LowPassAxes, &mut self.inner, f => {
            f.reset(&conv::vector_of(py, &value, LP, "value")?);
            Ok(())
        })
    }

    #[getter]
    fn output<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(LowPassAxes, &self.inner, f => conv::array1(py, f.output()))
    }

    #[getter]
    fn channels(&self) -> usize {
        on_axes!(LowPassAxes, &self.inner, f => f.output().len())
    }

    #[getter]
    fn coefficients(&self) -> (f64, f64) {
        on_axes!(LowPassAxes, &self.inner, f => f.coefficients())
    }

    fn __repr__(&self) -> String {
        let (k, p) = self.coefficients();
        format!("LowPass(channels={}, K={k}, p={p})", self.channels())
    }
}

/// `s/(b s + 1)` (Nemec & Zlajpah 1994 eq. 16) by Tustin on 1 to 6 channels.
#[pyclass(module = "forcectl._forcectl", name = "StateVariableFilter")]
#[derive(Clone)]
pub(crate) struct PyStateVariableFilter {
    inner: SvfAxes,
}

#[pymethods]
impl PyStateVariableFilter {
    #[new]
    #[pyo3(signature = (time_constant = 0.05, period = 0.01, *, channels = 1))]
    fn new(py: Python<'_>, time_constant: f64, period: f64, channels: usize) -> PyResult<Self> {
        let n = self::channels(py, SVF, channels)?;
        Ok(Self { inner: new_axes!(SvfAxes, n, svf_new(py, time_constant, period)) })
    }

    fn step<'py>(&mut self, py: Python<'py>, u: Floats) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(SvfAxes, &mut self.inner, f => {
            let u = conv::vector_of(py, &u, SVF, "u")?;
            Ok(conv::array1(py, &f.step(&u)))
        })
    }

    fn run<'py>(&mut self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(SvfAxes, &mut self.inner, f => {
            let rows = conv::series(u, SVF, "u")?;
            let out: Vec<_> = rows.iter().map(|r| f.step(r)).collect();
            conv::rows(py, &out, true)
        })
    }

    #[pyo3(signature = (value = Floats::one(0.0)))]
    fn reset(&mut self, py: Python<'_>, value: Floats) -> PyResult<()> {
        on_axes!(SvfAxes, &mut self.inner, f => {
            f.reset(&conv::vector_of(py, &value, SVF, "value")?);
            Ok(())
        })
    }

    #[getter]
    fn output<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(SvfAxes, &self.inner, f => conv::array1(py, f.output()))
    }

    #[getter]
    fn channels(&self) -> usize {
        on_axes!(SvfAxes, &self.inner, f => f.output().len())
    }

    #[getter]
    fn coefficients(&self) -> (f64, f64) {
        on_axes!(SvfAxes, &self.inner, f => f.coefficients())
    }

    fn __repr__(&self) -> String {
        let (g, p) = self.coefficients();
        format!("StateVariableFilter(channels={}, g={g}, p={p})", self.channels())
    }
}
