//! Adaptation (Nemec & Zlajpah 1994 §2.3): the RLS stiffness estimator and the adaptive
//! gain `K_f = K_0 / K̂_se`.

use forcectl::adapt::{AdaptiveGain, AdaptiveGainConfig, Forgetting, StiffnessEstimator, StiffnessEstimatorConfig};
use numpy::PyArray1;
use pyo3::IntoPyObjectExt;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::axes::{by_axes, new_axes, on_axes};
use crate::conv::{self, Flags, Floats};
use crate::errors::IntoPy;
use crate::pickle::{self, Rest};

by_axes!(EstimatorAxes, StiffnessEstimator);
by_axes!(GainAxes, AdaptiveGain);

const EST: &str = "StiffnessEstimator";
const GAIN: &str = "AdaptiveGain";

/// The estimator's arguments as given from Python; `None` takes the value of
/// [`StiffnessEstimatorConfig::nominal`].
struct EstimatorArgs {
    nominal: Floats,
    velocity_threshold: Floats,
    period: Option<f64>,
    filter_time_constant: Option<f64>,
    forgetting: Option<f64>,
    sigma0: Option<Floats>,
    initial_estimate: Option<Floats>,
    estimate_min: Option<Floats>,
    estimate_max: Option<Floats>,
    initial_covariance: Option<Floats>,
    covariance_min: Option<Floats>,
    covariance_max: Option<Floats>,
    min_updates: Option<u32>,
}

fn estimator_new<const N: usize>(py: Python<'_>, a: &EstimatorArgs) -> PyResult<StiffnessEstimator<f64, N>> {
    let mut cfg =
        StiffnessEstimatorConfig::<f64, N>::nominal(conv::vector(&a.nominal.0), conv::vector(&a.velocity_threshold.0));
    if let Some(p) = a.period {
        cfg.period = p;
    }
    if let Some(b) = a.filter_time_constant {
        cfg.filter_time_constant = b;
    }
    cfg.forgetting = match (&a.sigma0, a.forgetting) {
        (Some(s), lambda_min) => {
            Forgetting::Variable { sigma0: conv::vector(&s.0), lambda_min: lambda_min.unwrap_or(0.5) }
        }
        (None, Some(lambda)) => Forgetting::Constant { lambda },
        (None, None) => cfg.forgetting,
    };
    let set = |dst: &mut nalgebra::SVector<f64, N>, v: &Option<Floats>| {
        if let Some(v) = v {
            *dst = conv::vector(&v.0);
        }
    };
    set(&mut cfg.initial_estimate, &a.initial_estimate);
    set(&mut cfg.estimate_min, &a.estimate_min);
    set(&mut cfg.estimate_max, &a.estimate_max);
    set(&mut cfg.initial_covariance, &a.initial_covariance);
    set(&mut cfg.covariance_min, &a.covariance_min);
    set(&mut cfg.covariance_max, &a.covariance_max);
    if let Some(m) = a.min_updates {
        cfg.min_updates = m;
    }
    StiffnessEstimator::new(cfg).py_err(py)
}

/// RLS estimate of `K_se` from filtered derivatives (Nemec & Zlajpah 1994 §2.3, eq. 16).
#[pyclass(module = "forcectl._forcectl", name = "StiffnessEstimator")]
#[derive(Clone)]
pub(crate) struct PyStiffnessEstimator {
    pub(crate) inner: EstimatorAxes,
    /// Made, reset, or stepped since.
    rest: Rest<()>,
}

impl PyStiffnessEstimator {
    /// A copy reset (`StiffnessEstimator::reset`, arming kept): what a
    /// controller takes from the estimator it is given is its configuration
    /// and arming, which the copy pickles.
    pub(crate) fn at_rest(&self) -> Self {
        let mut inner = self.inner.clone();
        on_axes!(EstimatorAxes, &mut inner, e => e.reset());
        Self { inner, rest: Rest::Reset(()) }
    }
}

#[pymethods]
impl PyStiffnessEstimator {
    #[new]
    #[pyo3(signature = (nominal, velocity_threshold, *, period = None, filter_time_constant = None, forgetting = None, sigma0 = None, initial_estimate = None, estimate_min = None, estimate_max = None, initial_covariance = None, covariance_min = None, covariance_max = None, min_updates = None, armed = true))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        py: Python<'_>,
        nominal: Floats,
        velocity_threshold: Floats,
        period: Option<f64>,
        filter_time_constant: Option<f64>,
        forgetting: Option<f64>,
        sigma0: Option<Floats>,
        initial_estimate: Option<Floats>,
        estimate_min: Option<Floats>,
        estimate_max: Option<Floats>,
        initial_covariance: Option<Floats>,
        covariance_min: Option<Floats>,
        covariance_max: Option<Floats>,
        min_updates: Option<u32>,
        armed: bool,
    ) -> PyResult<Self> {
        let a = EstimatorArgs {
            nominal,
            velocity_threshold,
            period,
            filter_time_constant,
            forgetting,
            sigma0,
            initial_estimate,
            estimate_min,
            estimate_max,
            initial_covariance,
            covariance_min,
            covariance_max,
            min_updates,
        };
        let mut lists: Vec<(&str, &[f64])> =
            vec![("nominal", &a.nominal.0), ("velocity_threshold", &a.velocity_threshold.0)];
        for (name, v) in [
            ("sigma0", &a.sigma0),
            ("initial_estimate", &a.initial_estimate),
            ("estimate_min", &a.estimate_min),
            ("estimate_max", &a.estimate_max),
            ("initial_covariance", &a.initial_covariance),
            ("covariance_min", &a.covariance_min),
            ("covariance_max", &a.covariance_max),
        ] {
            if let Some(v) = v {
                lists.push((name, &v.0));
            }
        }
        let n = conv::axis_count(py, EST, &lists)?;
        let mut inner = new_axes!(EstimatorAxes, n, estimator_new(py, &a));
        if armed {
            on_axes!(EstimatorAxes, &mut inner, e => e.arm());
        }
        Ok(Self { inner, rest: Rest::Made })
    }

    #[pyo3(signature = (force, position, in_contact = Flags::one(true)))]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        force: Floats,
        position: Floats,
        in_contact: Flags,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(EstimatorAxes, &mut self.inner, e => {
            let f = conv::vector_of(py, &force, EST, "force")?;
            let x = conv::vector_of(py, &position, EST, "position")?;
            let c = conv::flags_of(py, &in_contact, EST, "in_contact")?;
            self.rest = Rest::Moved;
            Ok(conv::array1(py, &e.step(&f, &x, &c)))
        })
    }

    #[pyo3(signature = (force, position, in_contact = None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        force: &Bound<'py, PyAny>,
        position: &Bound<'py, PyAny>,
        in_contact: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(EstimatorAxes, &mut self.inner, e => {
            let f = conv::series(force, EST, "force")?;
            let x = conv::series(position, EST, "position")?;
            if x.len() != f.len() {
                let rule = format!("must have {} samples, as `force`", f.len());
                return Err(crate::errors::argument(py, EST, "position", x.len() as f64, &rule));
            }
            let c = match in_contact {
                Some(c) => conv::flag_series(c, f.len(), EST, "in_contact")?,
                None => vec![[true; _]; f.len()],
            };
            if !f.is_empty() {
                self.rest = Rest::Moved;
            }
            let out: Vec<_> = (0..f.len()).map(|k| e.step(&f[k], &x[k], &c[k])).collect();
            conv::rows(py, &out, true)
        })
    }

    fn arm(&mut self) {
        on_axes!(EstimatorAxes, &mut self.inner, e => e.arm())
    }

    fn disarm(&mut self) {
        on_axes!(EstimatorAxes, &mut self.inner, e => e.disarm())
    }

    fn reset(&mut self) {
        on_axes!(EstimatorAxes, &mut self.inner, e => e.reset());
        self.rest = Rest::Reset(());
    }

    #[getter]
    fn armed(&self) -> bool {
        on_axes!(EstimatorAxes, &self.inner, e => e.is_armed())
    }

    #[getter]
    fn axes(&self) -> usize {
        on_axes!(EstimatorAxes, &self.inner, e => e.estimate().len())
    }

    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(EstimatorAxes, &self.inner, e => conv::array1(py, e.estimate()))
    }

    #[getter]
    fn covariance<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(EstimatorAxes, &self.inner, e => conv::array1(py, e.covariance()))
    }

    #[getter]
    fn forgetting_factor<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(EstimatorAxes, &self.inner, e => conv::array1(py, e.lambda()))
    }

    #[getter]
    fn updating(&self) -> Vec<bool> {
        on_axes!(EstimatorAxes, &self.inner, e => e.updating().to_vec())
    }

    #[getter]
    fn update_count(&self) -> Vec<u32> {
        on_axes!(EstimatorAxes, &self.inner, e => e.update_count().to_vec())
    }

    #[getter]
    fn has_data(&self) -> Vec<bool> {
        on_axes!(EstimatorAxes, &self.inner, e => e.has_data().to_vec())
    }

    fn __repr__(&self) -> String {
        on_axes!(EstimatorAxes, &self.inner, e => format!(
            "StiffnessEstimator(estimate={:?}, armed={})", e.estimate().as_slice(), e.is_armed()
        ))
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the estimator's configuration (`StiffnessEstimator::config`:
    /// period, filter, forgetting, bounds, initial values, excitation
    /// threshold, `min_updates`) and whether it is armed; a reset estimator
    /// is reset again by `__setstate__`. Only an estimator at rest pickles
    /// (made or `reset`, not stepped since): the copy then estimates as the
    /// original, bit for bit. A stepped estimator's filters and RLS state
    /// have no setter, so it refuses rather than come back at rest.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        let state = this.rest.state(EST, "reset()")?.map(|()| true);
        let kwargs = PyDict::new(py);
        on_axes!(EstimatorAxes, &this.inner, e => {
            let c = e.config();
            // `nominal` and `velocity_threshold` only seed the fields given
            // next; the threshold is the excitation threshold itself.
            kwargs.set_item("nominal", c.initial_estimate.as_slice())?;
            kwargs.set_item("velocity_threshold", c.excitation_threshold.as_slice())?;
            kwargs.set_item("period", c.period)?;
            kwargs.set_item("filter_time_constant", c.filter_time_constant)?;
            match c.forgetting {
                Forgetting::Constant { lambda } => kwargs.set_item("forgetting", lambda)?,
                Forgetting::Variable { sigma0, lambda_min } => {
                    kwargs.set_item("forgetting", lambda_min)?;
                    kwargs.set_item("sigma0", sigma0.as_slice())?;
                }
            }
            for (name, v) in [
                ("initial_estimate", &c.initial_estimate),
                ("estimate_min", &c.estimate_min),
                ("estimate_max", &c.estimate_max),
                ("initial_covariance", &c.initial_covariance),
                ("covariance_min", &c.covariance_min),
                ("covariance_max", &c.covariance_max),
            ] {
                kwargs.set_item(name, v.as_slice())?;
            }
            kwargs.set_item("min_updates", c.min_updates)?;
            kwargs.set_item("armed", e.is_armed())?;
        });
        pickle::by_keywords(slf.as_any(), &kwargs, state.into_bound_py_any(py)?)
    }

    /// Repeats the `reset()` pickled by `__reduce__`.
    fn __setstate__(&mut self, state: Option<bool>) {
        if state == Some(true) {
            self.reset();
        }
    }
}

fn gain_new<const N: usize>(
    py: Python<'_>,
    k0: &Floats,
    gain_min: &Floats,
    gain_max: &Floats,
    initial_gain: &Floats,
) -> PyResult<AdaptiveGain<f64, N>> {
    AdaptiveGain::new(AdaptiveGainConfig {
        k0: conv::vector(&k0.0),
        gain_min: conv::vector(&gain_min.0),
        gain_max: conv::vector(&gain_max.0),
        initial_gain: conv::vector(&initial_gain.0),
    })
    .py_err(py)
}

/// `K_f = clamp(K_0 / K̂_se, gain_min, gain_max)` (Nemec & Zlajpah 1994 eq. 17–18).
#[pyclass(module = "forcectl._forcectl", name = "AdaptiveGain")]
#[derive(Clone)]
pub(crate) struct PyAdaptiveGain {
    pub(crate) inner: GainAxes,
    /// Made or reset (the same state), or stepped since.
    rest: Rest<()>,
}

impl PyAdaptiveGain {
    /// A copy reset (`AdaptiveGain::reset`): what a controller takes from
    /// the gain it is given is its configuration, which the copy pickles.
    pub(crate) fn at_rest(&self) -> Self {
        let mut inner = self.inner.clone();
        on_axes!(GainAxes, &mut inner, g => g.reset());
        Self { inner, rest: Rest::Made }
    }
}

#[pymethods]
impl PyAdaptiveGain {
    #[new]
    #[pyo3(signature = (k0, gain_min, gain_max, initial_gain))]
    fn new(py: Python<'_>, k0: Floats, gain_min: Floats, gain_max: Floats, initial_gain: Floats) -> PyResult<Self> {
        let n = conv::axis_count(
            py,
            GAIN,
            &[("k0", &k0.0), ("gain_min", &gain_min.0), ("gain_max", &gain_max.0), ("initial_gain", &initial_gain.0)],
        )?;
        let inner = new_axes!(GainAxes, n, gain_new(py, &k0, &gain_min, &gain_max, &initial_gain));
        Ok(Self { inner, rest: Rest::Made })
    }

    #[pyo3(signature = (estimate, has_data = Flags::one(true)))]
    fn step<'py>(&mut self, py: Python<'py>, estimate: Floats, has_data: Flags) -> PyResult<Bound<'py, PyArray1<f64>>> {
        on_axes!(GainAxes, &mut self.inner, g => {
            let k = conv::vector_of(py, &estimate, GAIN, "estimate")?;
            let d = conv::flags_of(py, &has_data, GAIN, "has_data")?;
            self.rest = Rest::Moved;
            Ok(conv::array1(py, &g.step(&k, &d)))
        })
    }

    #[pyo3(signature = (estimates, has_data = None))]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        estimates: &Bound<'py, PyAny>,
        has_data: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        on_axes!(GainAxes, &mut self.inner, g => {
            let k = conv::series(estimates, GAIN, "estimates")?;
            let d = match has_data {
                Some(d) => conv::flag_series(d, k.len(), GAIN, "has_data")?,
                None => vec![[true; _]; k.len()],
            };
            if !k.is_empty() {
                self.rest = Rest::Moved;
            }
            let out: Vec<_> = (0..k.len()).map(|i| g.step(&k[i], &d[i])).collect();
            conv::rows(py, &out, true)
        })
    }

    fn reset(&mut self) {
        on_axes!(GainAxes, &mut self.inner, g => g.reset());
        // `AdaptiveGain::reset` returns to the state `new` starts in.
        self.rest = Rest::Made;
    }

    #[getter]
    fn axes(&self) -> usize {
        on_axes!(GainAxes, &self.inner, g => g.gain().len())
    }

    #[getter]
    fn gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(GainAxes, &self.inner, g => conv::array1(py, g.gain()))
    }

    #[getter]
    fn saturated(&self) -> Vec<bool> {
        on_axes!(GainAxes, &self.inner, g => g.saturated().to_vec())
    }

    fn __repr__(&self) -> String {
        on_axes!(GainAxes, &self.inner, g => format!("AdaptiveGain(gain={:?})", g.gain().as_slice()))
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with the configuration (`AdaptiveGain::config`: `K_0`, the clamps,
    /// the initial gain). Only a gain at rest pickles (made or `reset`, not
    /// stepped since): the copy then steps as the original, bit for bit. The
    /// last gain and saturation flags of a stepped one have no setter, so it
    /// refuses rather than come back at rest.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        this.rest.state(GAIN, "reset()")?;
        let kwargs = PyDict::new(py);
        on_axes!(GainAxes, &this.inner, g => {
            let c = g.config();
            for (name, v) in [("k0", &c.k0), ("gain_min", &c.gain_min), ("gain_max", &c.gain_max), ("initial_gain", &c.initial_gain)] {
                kwargs.set_item(name, v.as_slice())?;
            }
        });
        pickle::by_keywords(slf.as_any(), &kwargs, py.None().into_bound(py))
    }
}
