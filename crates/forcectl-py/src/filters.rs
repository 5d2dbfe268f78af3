//! Filters: the anti-alias low-pass and the state-variable filter (Tustin).

use forcectl::filter::{LowPass, LowPassConfig, StateVariableFilter, StateVariableFilterConfig};
use numpy::PyArray1;
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::axes::{by_axes, new_axes, on_axes};
use crate::conv::{self, Floats};
use crate::errors::{self, IntoPy};
use crate::pickle::{self, Rest};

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
    /// `(pole, period)` as constructed: the core block keeps only its
    /// discrete coefficients, which do not give both back.
    config: (f64, f64),
    /// Made, reset to a value, or stepped since.
    rest: Rest<Vec<f64>>,
}

const LP: &str = "LowPass";
const SVF: &str = "StateVariableFilter";

#[pymethods]
impl PyLowPass {
    #[new]
    #[pyo3(signature = (pole = 50.0, period = 0.01, *, channels = 1))]
    fn new(py: Python<'_>, pole: f64, period: f64, channels: usize) -> PyResult<Self> {
        let n = self::channels(py, LP, channels)?;
        let inner = new_axes!(LowPassAxes, n, lowpass_new(py, pole, period));
        Ok(Self { inner, config: (pole, period), rest: Rest::Made })
    }

    fn step<'py>(&mut self, py: Python<'py>, u: Floats) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(LowPassAxes, &mut self.inner, f => {
            let u = conv::vector_of(py, &u, LP, "u")?;
            self.rest = Rest::Moved;
            Ok(conv::array1(py, &f.step(&u)))
        })
    }

    fn run<'py>(&mut self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(LowPassAxes, &mut self.inner, f => {
            let rows = conv::series(u, LP, "u")?;
            if !rows.is_empty() {
                self.rest = Rest::Moved;
            }
            let out: Vec<_> = rows.iter().map(|r| f.step(r)).collect();
            conv::rows(py, &out, true)
        })
    }

    #[pyo3(signature = (value = Floats::one(0.0)))]
    fn reset(&mut self, py: Python<'_>, value: Floats) -> PyResult<()> {
        on_axes!(LowPassAxes, &mut self.inner, f => {
            let v = conv::vector_of(py, &value, LP, "value")?;
            f.reset(&v);
            self.rest = Rest::Reset(v.as_slice().to_vec());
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

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the pole `a`, period and channel count it was made with, and, for a
    /// filter reset to a value, that value, which `__setstate__` resets it
    /// to. Only a filter at rest pickles (made or `reset`, not stepped
    /// since): the copy then filters as the original, bit for bit. A stepped
    /// filter's last input has no setter, so it refuses rather than come back
    /// at rest.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let state = this.rest.state("LowPass", "reset()")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("pole", this.config.0)?;
        kwargs.set_item("period", this.config.1)?;
        kwargs.set_item("channels", this.channels())?;
        pickle::by_keywords(slf.as_any(), &kwargs, state.into_bound_py_any(py)?)
    }

    /// Repeats the `reset(value)` pickled by `__reduce__`.
    fn __setstate__(&mut self, py: Python<'_>, state: Option<Floats>) -> PyResult<()> {
        match state {
            Some(value) => self.reset(py, value),
            None => Ok(()),
        }
    }
}

/// `s/(b s + 1)` (Nemec & Zlajpah 1994 eq. 16) by Tustin on 1 to 6 channels.
#[pyclass(module = "forcectl._forcectl", name = "StateVariableFilter")]
#[derive(Clone)]
pub(crate) struct PyStateVariableFilter {
    inner: SvfAxes,
    /// `(time_constant, period)` as constructed: the core block keeps only its
    /// discrete coefficients, which do not give both back.
    config: (f64, f64),
    /// Made, reset to a value, or stepped since.
    rest: Rest<Vec<f64>>,
}

#[pymethods]
impl PyStateVariableFilter {
    #[new]
    #[pyo3(signature = (time_constant = 0.05, period = 0.01, *, channels = 1))]
    fn new(py: Python<'_>, time_constant: f64, period: f64, channels: usize) -> PyResult<Self> {
        let n = self::channels(py, SVF, channels)?;
        let inner = new_axes!(SvfAxes, n, svf_new(py, time_constant, period));
        Ok(Self { inner, config: (time_constant, period), rest: Rest::Made })
    }

    fn step<'py>(&mut self, py: Python<'py>, u: Floats) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(SvfAxes, &mut self.inner, f => {
            let u = conv::vector_of(py, &u, SVF, "u")?;
            self.rest = Rest::Moved;
            Ok(conv::array1(py, &f.step(&u)))
        })
    }

    fn run<'py>(&mut self, py: Python<'py>, u: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(SvfAxes, &mut self.inner, f => {
            let rows = conv::series(u, SVF, "u")?;
            if !rows.is_empty() {
                self.rest = Rest::Moved;
            }
            let out: Vec<_> = rows.iter().map(|r| f.step(r)).collect();
            conv::rows(py, &out, true)
        })
    }

    #[pyo3(signature = (value = Floats::one(0.0)))]
    fn reset(&mut self, py: Python<'_>, value: Floats) -> PyResult<()> {
        on_axes!(SvfAxes, &mut self.inner, f => {
            let v = conv::vector_of(py, &value, SVF, "value")?;
            f.reset(&v);
            self.rest = Rest::Reset(v.as_slice().to_vec());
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

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the time constant `b`, period and channel count it was made with, and, for a
    /// filter reset to a value, that value, which `__setstate__` resets it
    /// to. Only a filter at rest pickles (made or `reset`, not stepped
    /// since): the copy then filters as the original, bit for bit. A stepped
    /// filter's last input has no setter, so it refuses rather than come back
    /// at rest.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let state = this.rest.state("StateVariableFilter", "reset()")?;
        let kwargs = PyDict::new(py);
        kwargs.set_item("time_constant", this.config.0)?;
        kwargs.set_item("period", this.config.1)?;
        kwargs.set_item("channels", this.channels())?;
        pickle::by_keywords(slf.as_any(), &kwargs, state.into_bound_py_any(py)?)
    }

    /// Repeats the `reset(value)` pickled by `__reduce__`.
    fn __setstate__(&mut self, py: Python<'_>, state: Option<Floats>) -> PyResult<()> {
        match state {
            Some(value) => self.reset(py, value),
            None => Ok(()),
        }
    }
}
