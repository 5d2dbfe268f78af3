//! Force laws: the incremental PI of Nemec & Zlajpah 1994 eq. 9 and the outer laws of
//! Pérez-Ubeda et al. 2020 Table 1.

use forcectl::law::{IncrementalPi, IncrementalPiConfig, OuterGains, OuterInput, OuterLaw, OuterLawConfig};
use forcectl::{OutputLimits, Saturation};
use nalgebra::SVector;
use numpy::PyArray1;
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::axes::{by_axes, new_axes, on_axes};
use crate::conv::{self, Floats};
use crate::errors::IntoPy;
use crate::pickle;

by_axes!(PiAxes, IncrementalPi);
by_axes!(OuterAxes, OuterLaw);

pub(crate) fn saturation_names(s: &[Saturation]) -> Vec<&'static str> {
    s.iter()
        .map(|s| match s {
            Saturation::None => "none",
            Saturation::High => "high",
            Saturation::Low => "low",
        })
        .collect()
}

fn limits<const N: usize>(max: &Floats, max_rate: &Floats, period: f64) -> OutputLimits<f64, N> {
    OutputLimits { max: conv::vector(&max.0), max_rate: conv::vector(&max_rate.0), period }
}

const PI: &str = "IncrementalPi";

/// Nemec & Zlajpah 1994 eq. 9, `q_d(k) = q_d(k-1) + K_f (e(k) - ξ e(k-1))`, on 1 to 6 axes.
#[pyclass(module = "forcectl._forcectl", name = "IncrementalPi")]
#[derive(Clone)]
pub(crate) struct PyIncrementalPi {
    pub(crate) inner: PiAxes,
}

fn pi_new<const N: usize>(
    py: Python<'_>,
    gain: &Floats,
    xi: &Floats,
    max: &Floats,
    max_rate: &Floats,
    period: f64,
) -> PyResult<IncrementalPi<f64, N>> {
    let cfg = IncrementalPiConfig {
        gain: conv::vector(&gain.0),
        xi: conv::vector(&xi.0),
        limits: limits(max, max_rate, period),
    };
    IncrementalPi::new(cfg).py_err(py)
}

#[pymethods]
impl PyIncrementalPi {
    #[new]
    #[pyo3(signature = (gain, xi = Floats::one(0.997), *, max = Floats::one(1.0), max_rate = Floats::one(10.0), period = 0.01))]
    fn new(py: Python<'_>, gain: Floats, xi: Floats, max: Floats, max_rate: Floats, period: f64) -> PyResult<Self> {
        let n =
            conv::axis_count(py, PI, &[("gain", &gain.0), ("xi", &xi.0), ("max", &max.0), ("max_rate", &max_rate.0)])?;
        Ok(Self { inner: new_axes!(PiAxes, n, pi_new(py, &gain, &xi, &max, &max_rate, period)) })
    }

    fn step<'py>(&mut self, py: Python<'py>, error: Floats) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(PiAxes, &mut self.inner, pi => {
            let e = conv::vector_of(py, &error, PI, "error")?;
            Ok(conv::array1(py, &pi.step(&e)))
        })
    }

    fn run<'py>(&mut self, py: Python<'py>, errors: &Bound<'py, PyAny>) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(PiAxes, &mut self.inner, pi => {
            let rows = conv::series(errors, PI, "errors")?;
            let out: Vec<_> = rows.iter().map(|e| pi.step(e)).collect();
            conv::rows(py, &out, true)
        })
    }

    fn set_gain(&mut self, py: Python<'_>, gain: Floats) -> PyResult<()> {
        on_axes!(PiAxes, &mut self.inner, pi => {
            let g = conv::vector_of(py, &gain, PI, "gain")?;
            pi.set_gain(&g).py_err(py)
        })
    }

    #[pyo3(signature = (output = Floats::one(0.0), error = Floats::one(0.0)))]
    fn reset(&mut self, py: Python<'_>, output: Floats, error: Floats) -> PyResult<()> {
        on_axes!(PiAxes, &mut self.inner, pi => {
            let o = conv::vector_of(py, &output, PI, "output")?;
            let e = conv::vector_of(py, &error, PI, "error")?;
            pi.reset(&o, &e);
            Ok(())
        })
    }

    #[getter]
    fn axes(&self) -> usize {
        on_axes!(PiAxes, &self.inner, pi => pi.gain().len())
    }

    #[getter]
    fn output<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(PiAxes, &self.inner, pi => conv::array1(py, pi.output()))
    }

    #[getter]
    fn gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(PiAxes, &self.inner, pi => conv::array1(py, pi.gain()))
    }

    #[getter]
    fn xi<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(PiAxes, &self.inner, pi => conv::array1(py, pi.xi()))
    }

    #[getter]
    fn last_error<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(PiAxes, &self.inner, pi => conv::array1(py, pi.last_error()))
    }

    #[getter]
    fn period(&self) -> f64 {
        on_axes!(PiAxes, &self.inner, pi => pi.limits().period)
    }

    #[getter]
    fn saturation(&self) -> Vec<&'static str> {
        on_axes!(PiAxes, &self.inner, pi => saturation_names(pi.saturation()))
    }

    fn __repr__(&self) -> String {
        on_axes!(PiAxes, &self.inner, pi => format!(
            "IncrementalPi(gain={:?}, xi={:?}, period={})",
            pi.gain().as_slice(), pi.xi().as_slice(), pi.limits().period
        ))
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor
    /// called with the law's gain, zero and limits, and its state
    /// `(q_d(k-1), e(k-1))`, which `__setstate__` restores with `reset`:
    /// the copy's next steps are the original's, bit for bit. The
    /// saturation flags of the last step start clear.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let kwargs = PyDict::new(py);
        let state = on_axes!(PiAxes, &slf.borrow().inner, pi => {
            let l = pi.limits();
            kwargs.set_item("gain", pi.gain().as_slice())?;
            kwargs.set_item("xi", pi.xi().as_slice())?;
            kwargs.set_item("max", l.max.as_slice())?;
            kwargs.set_item("max_rate", l.max_rate.as_slice())?;
            kwargs.set_item("period", l.period)?;
            (pi.output().as_slice().to_vec(), pi.last_error().as_slice().to_vec())
        });
        pickle::by_keywords(slf.as_any(), &kwargs, state.into_bound_py_any(py)?)
    }

    /// Restores the state pickled by `__reduce__`.
    fn __setstate__(&mut self, py: Python<'_>, state: (Floats, Floats)) -> PyResult<()> {
        self.reset(py, state.0, state.1)
    }
}

const OUTER: &str = "OuterLaw";

/// The general outer force law of Pérez-Ubeda et al. 2020 Table 1, on 1 to 6 axes.
#[pyclass(module = "forcectl._forcectl", name = "OuterLaw")]
#[derive(Clone)]
pub(crate) struct PyOuterLaw {
    pub(crate) inner: OuterAxes,
    /// Whether the law is at rest (made or `reset`, not stepped since): only
    /// then does it pickle, as its stored signals cannot be set again.
    at_rest: bool,
}

/// Gains and limits of an outer law as given from Python.
struct OuterArgs {
    kp: Floats,
    kd: Floats,
    ki: Floats,
    kv: Floats,
    kff: Floats,
    max: Floats,
    max_rate: Floats,
    period: f64,
    integral_max: Option<Floats>,
    transfer_time_constant: f64,
}

fn outer_new<const N: usize>(py: Python<'_>, a: &OuterArgs) -> PyResult<OuterLaw<f64, N>> {
    let gains = OuterGains {
        kp: conv::vector(&a.kp.0),
        kd: conv::vector(&a.kd.0),
        ki: conv::vector(&a.ki.0),
        kv: conv::vector(&a.kv.0),
        kff: conv::vector(&a.kff.0),
    };
    let mut cfg = OuterLawConfig::with_gains(gains, limits(&a.max, &a.max_rate, a.period));
    if let Some(im) = &a.integral_max {
        cfg.integral_max = conv::vector(&im.0);
    }
    cfg.transfer_time_constant = a.transfer_time_constant;
    OuterLaw::new(cfg).py_err(py)
}

fn input<const N: usize>(
    py: Python<'_>,
    force_ref: &Floats,
    force: &Floats,
    velocity: &Floats,
) -> PyResult<OuterInput<f64, N>> {
    Ok(OuterInput {
        force_ref: conv::vector_of(py, force_ref, OUTER, "force_ref")?,
        force: conv::vector_of(py, force, OUTER, "force")?,
        velocity: conv::vector_of(py, velocity, OUTER, "velocity")?,
    })
}

#[pymethods]
impl PyOuterLaw {
    #[new]
    #[pyo3(signature = (*, kp = Floats::one(0.0), kd = Floats::one(0.0), ki = Floats::one(0.0), kv = Floats::one(0.0), kff = Floats::one(0.0), max = Floats::one(1.0), max_rate = Floats::one(10.0), period = 0.002, integral_max = None, transfer_time_constant = 0.1))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        kp: Floats,
        kd: Floats,
        ki: Floats,
        kv: Floats,
        kff: Floats,
        max: Floats,
        max_rate: Floats,
        period: f64,
        integral_max: Option<Floats>,
        transfer_time_constant: f64,
    ) -> PyResult<Self> {
        let a = OuterArgs { kp, kd, ki, kv, kff, max, max_rate, period, integral_max, transfer_time_constant };
        let mut args: Vec<(&str, &[f64])> = vec![
            ("kp", &a.kp.0),
            ("kd", &a.kd.0),
            ("ki", &a.ki.0),
            ("kv", &a.kv.0),
            ("kff", &a.kff.0),
            ("max", &a.max.0),
            ("max_rate", &a.max_rate.0),
        ];
        if let Some(im) = &a.integral_max {
            args.push(("integral_max", &im.0));
        }
        let n = conv::axis_count(py, OUTER, &args)?;
        Ok(Self { inner: new_axes!(OuterAxes, n, outer_new(py, &a)), at_rest: true })
    }

    #[pyo3(signature = (force_ref, force, velocity = Floats::one(0.0)))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        force_ref: Floats,
        force: Floats,
        velocity: Floats,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(OuterAxes, &mut self.inner, law => {
            let x = input(py, &force_ref, &force, &velocity)?;
            self.at_rest = false;
            Ok(conv::array1(py, &law.step(&x)))
        })
    }

    #[pyo3(signature = (force_ref, force, velocity = None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        force_ref: &Bound<'py, PyAny>,
        force: &Bound<'py, PyAny>,
        velocity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(OuterAxes, &mut self.inner, law => {
            let f = conv::series(force, OUTER, "force")?;
            let fr = conv::const_or_series(force_ref, f.len(), OUTER, "force_ref", "force")?;
            let v = match velocity {
                Some(v) => conv::const_or_series(v, f.len(), OUTER, "velocity", "force")?,
                None => vec![SVector::zeros(); f.len()],
            };
            self.at_rest &= f.is_empty();
            let out: Vec<_> = (0..f.len())
                .map(|k| law.step(&OuterInput { force_ref: fr[k], force: f[k], velocity: v[k] }))
                .collect();
            conv::rows(py, &out, true)
        })
    }

    #[pyo3(signature = (*, kp = None, kd = None, ki = None, kv = None, kff = None))]
    fn set_gains(
        &mut self,
        py: Python<'_>,
        kp: Option<Floats>,
        kd: Option<Floats>,
        ki: Option<Floats>,
        kv: Option<Floats>,
        kff: Option<Floats>,
    ) -> PyResult<()> {
        on_axes!(OuterAxes, &mut self.inner, law => {
            let mut g = *law.gains();
            for (dst, v, name) in [(&mut g.kp, kp, "kp"), (&mut g.kd, kd, "kd"), (&mut g.ki, ki, "ki"), (&mut g.kv, kv, "kv"), (&mut g.kff, kff, "kff")] {
                if let Some(v) = v {
                    *dst = conv::vector_of(py, &v, OUTER, name)?;
                }
            }
            law.set_gains(&g).py_err(py)
        })
    }

    #[pyo3(signature = (command, force_ref, force, velocity = Floats::one(0.0)))]
    fn engage<'py>(
        &mut self,
        py: Python<'py>,
        command: Floats,
        force_ref: Floats,
        force: Floats,
        velocity: Floats,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(OuterAxes, &mut self.inner, law => {
            let c = conv::vector_of(py, &command, OUTER, "command")?;
            let x = input(py, &force_ref, &force, &velocity)?;
            self.at_rest = false;
            Ok(conv::array1(py, &law.engage(&c, &x)))
        })
    }

    fn reset(&mut self) {
        on_axes!(OuterAxes, &mut self.inner, law => law.reset());
        self.at_rest = true;
    }

    #[getter]
    fn axes(&self) -> usize {
        on_axes!(OuterAxes, &self.inner, law => law.output().len())
    }

    #[getter]
    fn output<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(OuterAxes, &self.inner, law => conv::array1(py, law.output()))
    }

    #[getter]
    fn integral<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(OuterAxes, &self.inner, law => conv::array1(py, law.integral()))
    }

    #[getter]
    fn transfer_offset<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(OuterAxes, &self.inner, law => conv::array1(py, law.transfer_offset()))
    }

    #[getter]
    fn period(&self) -> f64 {
        on_axes!(OuterAxes, &self.inner, law => law.limits().period)
    }

    #[getter]
    fn saturation(&self) -> Vec<&'static str> {
        on_axes!(OuterAxes, &self.inner, law => saturation_names(law.saturation()))
    }

    #[getter]
    fn gains<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        on_axes!(OuterAxes, &self.inner, law => {
            let g = law.gains();
            let d = PyDict::new(py);
            for (name, v) in [("kp", &g.kp), ("kd", &g.kd), ("ki", &g.ki), ("kv", &g.kv), ("kff", &g.kff)] {
                d.set_item(name, conv::array1(py, v))?;
            }
            Ok(d)
        })
    }

    fn __repr__(&self) -> String {
        on_axes!(OuterAxes, &self.inner, law => {
            let g = law.gains();
            format!(
                "OuterLaw(kp={:?}, kd={:?}, ki={:?}, kv={:?}, kff={:?}, period={})",
                g.kp.as_slice(), g.kd.as_slice(), g.ki.as_slice(), g.kv.as_slice(), g.kff.as_slice(), law.limits().period
            )
        })
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor
    /// called with the law's configuration in force (`OuterLaw::config`:
    /// gains, limits, integral bound, transfer time constant). Only a law
    /// at rest pickles (made or `reset`, not stepped or engaged since): the
    /// copy then steps as the original, bit for bit. A stepped law's stored
    /// signals have no setter, so it refuses rather than come back at rest.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        if !this.at_rest {
            return Err(PyTypeError::new_err(
                "OuterLaw: a law that has stepped does not pickle (its stored signals cannot be restored); \
                 pickle it before stepping or after reset()",
            ));
        }
        let kwargs = PyDict::new(py);
        on_axes!(OuterAxes, &this.inner, law => {
            let c = law.config();
            let g = &c.gains;
            for (name, v) in [("kp", &g.kp), ("kd", &g.kd), ("ki", &g.ki), ("kv", &g.kv), ("kff", &g.kff)] {
                kwargs.set_item(name, v.as_slice())?;
            }
            kwargs.set_item("max", c.limits.max.as_slice())?;
            kwargs.set_item("max_rate", c.limits.max_rate.as_slice())?;
            kwargs.set_item("period", c.limits.period)?;
            kwargs.set_item("integral_max", c.integral_max.as_slice())?;
            kwargs.set_item("transfer_time_constant", c.transfer_time_constant)?;
        });
        pickle::by_keywords(slf.as_any(), &kwargs, py.None().into_bound(py))
    }
}
