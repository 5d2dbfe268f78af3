//! The composed main tick (`forcectl::controller::ForceController`): sensor
//! conditioning, FSEL routing, a force law (optionally behind the adaptive
//! gain of Nemec & Zlajpah 1994 §2.3), the hybrid combination of Nemec & Zlajpah 1994 eq. 1 and the
//! guard, on 1 to 6 task axes with one sensor channel per axis.

use forcectl::adapt::Adaptive;
use forcectl::controller::{ControllerInput, ControllerOutput, ForceController, ForceControllerConfig};
use forcectl::law::{ForceLaw, LawInput};
use forcectl::{ConditionerConfig, GuardConfig, IncrementalPi, OuterLaw, Selection};
use nalgebra::SVector;
use numpy::PyArray1;
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

use crate::adapt::{PyAdaptiveGain, PyStiffnessEstimator};
use crate::axes::{by_axes, new_axes, on_axes};
use crate::conv::{self, Floats};
use crate::errors::{self, IntoPy};
use crate::laws::{PyIncrementalPi, PyOuterLaw};
use crate::pickle;

const B: &str = "ForceController";

/// The law of a controller built from Python: either law of the core, with
/// or without the adaptive gain in front.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Law<const N: usize> {
    Pi(IncrementalPi<f64, N>),
    Outer(OuterLaw<f64, N>),
    AdaptivePi(Adaptive<f64, IncrementalPi<f64, N>, N>),
    AdaptiveOuter(Adaptive<f64, OuterLaw<f64, N>, N>),
}

macro_rules! on_law {
    ($value:expr, $l:ident => $body:expr) => {
        match $value {
            Law::Pi($l) => $body,
            Law::Outer($l) => $body,
            Law::AdaptivePi($l) => $body,
            Law::AdaptiveOuter($l) => $body,
        }
    };
}

impl<const N: usize> ForceLaw<f64, N> for Law<N> {
    fn step(&mut self, input: &LawInput<f64, N>) -> SVector<f64, N> {
        on_law!(self, l => ForceLaw::step(l, input))
    }

    fn engage(&mut self, command: &SVector<f64, N>, input: &LawInput<f64, N>) {
        on_law!(self, l => ForceLaw::engage(l, command, input))
    }

    fn output(&self) -> &SVector<f64, N> {
        on_law!(self, l => ForceLaw::output(l))
    }
}

impl<const N: usize> Law<N> {
    /// The loop gain in use: `K_f` of eq. 9, or `K_p` of a Table 1 law.
    fn loop_gain(&self) -> SVector<f64, N> {
        use forcectl::law::AdaptableGain;
        match self {
            Law::Pi(l) => l.loop_gain(),
            Law::Outer(l) => l.loop_gain(),
            Law::AdaptivePi(a) => a.law().loop_gain(),
            Law::AdaptiveOuter(a) => a.law().loop_gain(),
        }
    }

    /// The stiffness estimate, with the adaptive gain.
    fn estimate(&self) -> Option<SVector<f64, N>> {
        match self {
            Law::AdaptivePi(a) => Some(*a.estimator().estimate()),
            Law::AdaptiveOuter(a) => Some(*a.estimator().estimate()),
            Law::Pi(_) | Law::Outer(_) => None,
        }
    }
}

type Controller<T, const N: usize> = ForceController<T, Law<N>, N, N>;

by_axes!(ControllerAxes, Controller);

/// The configuration arguments as given from Python.
struct Args<'a, 'py> {
    law: &'a Bound<'py, PyAny>,
    estimator: Option<&'a Bound<'py, PyStiffnessEstimator>>,
    gain: Option<&'a Bound<'py, PyAdaptiveGain>>,
    selection: Option<Vec<i8>>,
    range: Floats,
    saturation: Option<Floats>,
    deadband: Floats,
    bias: Floats,
    stuck_samples: u32,
    max_speed: Floats,
    max_deviation: Floats,
    max_force: Option<Floats>,
    contact_threshold: Floats,
}

/// The law object's `N`-axis block, with the adaptive gain when given.
fn law_of<const N: usize>(py: Python<'_>, a: &Args<'_, '_>) -> PyResult<(Law<N>, f64)> {
    let mismatch = |what: &str, n: usize| {
        errors::argument(py, B, &format!("{what}.axes"), n as f64, &format!("must be {N}, as the law's"))
    };
    let (law, period) = if let Ok(pi) = a.law.cast::<PyIncrementalPi>() {
        let pi = pi.borrow();
        let l = *pi.inner.get::<N>().ok_or_else(|| mismatch("law", pi.inner.axes()))?;
        (Law::Pi(l), l.limits().period)
    } else if let Ok(outer) = a.law.cast::<PyOuterLaw>() {
        let outer = outer.borrow();
        let l = *outer.inner.get::<N>().ok_or_else(|| mismatch("law", outer.inner.axes()))?;
        (Law::Outer(l), l.limits().period)
    } else {
        let t = a.law.get_type().name()?;
        return Err(PyTypeError::new_err(format!(
            "ForceController: `law` must be an IncrementalPi or an OuterLaw, not {t}"
        )));
    };
    let law = match (a.estimator, a.gain) {
        (None, None) => law,
        (Some(e), Some(g)) => {
            let (e, g) = (e.borrow(), g.borrow());
            let est = e.inner.get::<N>().ok_or_else(|| mismatch("estimator", e.inner.axes()))?;
            let gain = g.inner.get::<N>().ok_or_else(|| mismatch("gain", g.inner.axes()))?;
            let (ec, gc) = (*est.config(), *gain.config());
            let armed = est.is_armed();
            match law {
                Law::Pi(l) => {
                    let mut ad = Adaptive::new(l, ec, gc).py_err(py)?;
                    if armed {
                        ad.arm();
                    }
                    Law::AdaptivePi(ad)
                }
                Law::Outer(l) => {
                    let mut ad = Adaptive::new(l, ec, gc).py_err(py)?;
                    if armed {
                        ad.arm();
                    }
                    Law::AdaptiveOuter(ad)
                }
                adaptive => adaptive,
            }
        }
        _ => {
            return Err(PyTypeError::new_err(
                "ForceController: give both `estimator` and `gain` for the adaptive gain, or neither",
            ));
        }
    };
    Ok((law, period))
}

/// What a controller was built from, for pickling: the core controller
/// does not hand back its conditioner and guard configuration, and its law
/// has been retuned by the adaptive gain.
#[derive(Clone)]
struct Kept {
    /// The law object as given (a copy, with its state).
    law: KeptLaw,
    /// The estimator and gain as given, reset: the controller takes only
    /// their configuration (and the estimator's arming).
    adaptive: Option<(PyStiffnessEstimator, PyAdaptiveGain)>,
    /// The configuration the core controller was validated with, per axis.
    config: KeptConfig,
}

#[derive(Clone)]
#[allow(clippy::large_enum_variant, reason = "one value per controller, read only when it pickles")]
enum KeptLaw {
    Pi(PyIncrementalPi),
    Outer(PyOuterLaw),
}

#[derive(Clone, Default)]
struct KeptConfig {
    selection: Vec<i8>,
    /// `range`, `saturation`, `deadband`, `bias`, `max_speed`,
    /// `max_deviation`, `max_force`, `contact_threshold`.
    vectors: Vec<(&'static str, Vec<f64>)>,
    stuck_samples: u32,
}

fn controller_new<const N: usize>(
    py: Python<'_>,
    a: &Args<'_, '_>,
    kept: &mut KeptConfig,
) -> PyResult<Controller<f64, N>> {
    let (law, period) = law_of::<N>(py, a)?;
    let fsel: [i8; N] = match &a.selection {
        None => core::array::from_fn(|i| (i + 1) as i8),
        Some(s) if s.len() == N => core::array::from_fn(|i| s[i]),
        Some(s) => {
            return Err(errors::argument(
                py,
                B,
                "selection.size",
                s.len() as f64,
                &format!("must be {N}, one per axis"),
            ));
        }
    };
    let range = conv::vector_of(py, &a.range, B, "range")?;
    let saturation = match &a.saturation {
        Some(s) => conv::vector_of(py, s, B, "saturation")?,
        None => range,
    };
    let cfg = ForceControllerConfig {
        conditioner: ConditionerConfig {
            range,
            saturation,
            deadband: conv::vector_of(py, &a.deadband, B, "deadband")?,
            bias: conv::vector_of(py, &a.bias, B, "bias")?,
            stuck_samples: a.stuck_samples,
        },
        selection: Selection::new(fsel).py_err(py)?,
        guard: GuardConfig {
            max_speed: conv::vector_of(py, &a.max_speed, B, "max_speed")?,
            max_deviation: conv::vector_of(py, &a.max_deviation, B, "max_deviation")?,
            max_force: match &a.max_force {
                Some(f) => conv::vector_of(py, f, B, "max_force")?,
                None => saturation,
            },
            period,
        },
        contact_threshold: conv::vector_of(py, &a.contact_threshold, B, "contact_threshold")?,
    };
    let controller = ForceController::new(cfg, law).py_err(py)?;
    let (c, g) = (&cfg.conditioner, &cfg.guard);
    *kept = KeptConfig {
        selection: cfg.selection.fsel().to_vec(),
        vectors: [
            ("range", &c.range),
            ("saturation", &c.saturation),
            ("deadband", &c.deadband),
            ("bias", &c.bias),
            ("max_speed", &g.max_speed),
            ("max_deviation", &g.max_deviation),
            ("max_force", &g.max_force),
            ("contact_threshold", &cfg.contact_threshold),
        ]
        .map(|(name, v)| (name, v.as_slice().to_vec()))
        .to_vec(),
        stuck_samples: c.stuck_samples,
    };
    Ok(controller)
}

/// One tick's inputs from Python values (one value or one per axis each).
struct TickArgs {
    raw: Floats,
    force_ref: Floats,
    path: Floats,
    position: Floats,
    velocity: Floats,
    gravity: Floats,
}

fn tick_input<const N: usize>(py: Python<'_>, t: &TickArgs) -> PyResult<ControllerInput<f64, N, N>> {
    Ok(ControllerInput {
        raw: conv::vector_of(py, &t.raw, B, "raw")?,
        gravity: conv::vector_of(py, &t.gravity, B, "gravity")?,
        force_ref: conv::vector_of(py, &t.force_ref, B, "force_ref")?,
        path: conv::vector_of(py, &t.path, B, "path")?,
        position: conv::vector_of(py, &t.position, B, "position")?,
        velocity: conv::vector_of(py, &t.velocity, B, "velocity")?,
    })
}

/// The main-CPU force controller of Nemec & Zlajpah 1994 §2–3 and Pérez-Ubeda et al. 2020 Fig. 1.
#[pyclass(module = "forcectl._forcectl", name = "ForceController")]
#[derive(Clone)]
pub(crate) struct PyForceController {
    inner: ControllerAxes,
    /// The last tick's fault, as its message.
    fault: Option<String>,
    /// The last tick's routed force and contact flags.
    force: Vec<f64>,
    contact: Vec<bool>,
    /// What it was built from, for pickling.
    kept: Kept,
    /// Whether it has not stepped or engaged since it was built.
    at_rest: bool,
}

impl PyForceController {
    fn keep<const N: usize>(&mut self, out: &ControllerOutput<f64, N>) {
        self.fault = out.fault.map(|f| f.to_string());
        self.force = out.force.as_slice().to_vec();
        self.contact = out.contact.to_vec();
    }
}

#[pymethods]
impl PyForceController {
    #[new]
    #[pyo3(signature = (law, *, range, max_speed, max_deviation, estimator = None, gain = None, selection = None, saturation = None, deadband = Floats::one(0.0), bias = Floats::one(0.0), stuck_samples = 0, max_force = None, contact_threshold = Floats::one(1.0)))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        py: Python<'py>,
        law: &Bound<'py, PyAny>,
        range: Floats,
        max_speed: Floats,
        max_deviation: Floats,
        estimator: Option<&Bound<'py, PyStiffnessEstimator>>,
        gain: Option<&Bound<'py, PyAdaptiveGain>>,
        selection: Option<Vec<i8>>,
        saturation: Option<Floats>,
        deadband: Floats,
        bias: Floats,
        stuck_samples: u32,
        max_force: Option<Floats>,
        contact_threshold: Floats,
    ) -> PyResult<Self> {
        let (n, kept_law) = if let Ok(pi) = law.cast::<PyIncrementalPi>() {
            let pi = pi.borrow();
            (pi.inner.axes(), KeptLaw::Pi(pi.clone()))
        } else if let Ok(outer) = law.cast::<PyOuterLaw>() {
            let outer = outer.borrow();
            (outer.inner.axes(), KeptLaw::Outer(outer.clone()))
        } else {
            let t = law.get_type().name()?;
            return Err(PyTypeError::new_err(format!(
                "ForceController: `law` must be an IncrementalPi or an OuterLaw, not {t}"
            )));
        };
        let a = Args {
            law,
            estimator,
            gain,
            selection,
            range,
            saturation,
            deadband,
            bias,
            stuck_samples,
            max_speed,
            max_deviation,
            max_force,
            contact_threshold,
        };
        let mut config = KeptConfig::default();
        let inner = new_axes!(ControllerAxes, n, controller_new(py, &a, &mut config));
        let adaptive = estimator.zip(gain).map(|(e, g)| (e.borrow().at_rest(), g.borrow().at_rest()));
        let kept = Kept { law: kept_law, adaptive, config };
        Ok(Self { inner, fault: None, force: vec![0.0; n], contact: vec![false; n], kept, at_rest: true })
    }

    #[pyo3(signature = (raw, force_ref, *, path = Floats::one(0.0), position = Floats::one(0.0), velocity = Floats::one(0.0), gravity = Floats::one(0.0)))]
    #[allow(clippy::too_many_arguments)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        raw: Floats,
        force_ref: Floats,
        path: Floats,
        position: Floats,
        velocity: Floats,
        gravity: Floats,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let t = TickArgs { raw, force_ref, path, position, velocity, gravity };
        on_axes!(ControllerAxes, &mut self.inner, c => {
            let out = c.step(&tick_input(py, &t)?);
            self.at_rest = false;
            self.keep(&out);
            Ok(conv::array1(py, &out.command))
        })
    }

    #[pyo3(signature = (raw, force_ref, *, path = None, position = None, velocity = None, gravity = None))]
    #[allow(clippy::too_many_arguments)]
    fn run<'py>(
        &mut self,
        py: Python<'py>,
        raw: &Bound<'py, PyAny>,
        force_ref: &Bound<'py, PyAny>,
        path: Option<&Bound<'py, PyAny>>,
        position: Option<&Bound<'py, PyAny>>,
        velocity: Option<&Bound<'py, PyAny>>,
        gravity: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let d = PyDict::new(py);
        on_axes!(ControllerAxes, &mut self.inner, c => {
            let raw = conv::series(raw, B, "raw")?;
            let k = raw.len();
            let series = |v: Option<&Bound<'py, PyAny>>, name: &str| match v {
                Some(v) => conv::const_or_series(v, k, B, name, "raw"),
                None => Ok(vec![SVector::zeros(); k]),
            };
            let force_ref = conv::const_or_series(force_ref, k, B, "force_ref", "raw")?;
            let (path, position) = (series(path, "path")?, series(position, "position")?);
            let (velocity, gravity) = (series(velocity, "velocity")?, series(gravity, "gravity")?);
            let mut outs = Vec::with_capacity(k);
            self.at_rest &= k == 0;
            for i in 0..k {
                let input = ControllerInput {
                    raw: raw[i],
                    gravity: gravity[i],
                    force_ref: force_ref[i],
                    path: path[i],
                    position: position[i],
                    velocity: velocity[i],
                };
                outs.push(c.step(&input));
            }
            let command: Vec<_> = outs.iter().map(|o| o.command).collect();
            let force: Vec<_> = outs.iter().map(|o| o.force).collect();
            let contact: Vec<_> = outs.iter().map(|o| o.contact.map(f64::from).into()).collect::<Vec<SVector<f64, _>>>();
            let fault: Vec<Option<String>> = outs.iter().map(|o| o.fault.map(|f| f.to_string())).collect();
            d.set_item("command", conv::rows(py, &command, true)?)?;
            d.set_item("force", conv::rows(py, &force, true)?)?;
            d.set_item("contact", conv::rows(py, &contact, true)?.call_method1("astype", ("bool",))?)?;
            d.set_item("fault", fault)?;
            if let Some(last) = outs.last() {
                self.keep(last);
            }
        });
        py.import("forcectl._frame")?.getattr("Frame")?.call1((d,))
    }

    /// Takes over the robot's current command without a step (bumpless).
    #[pyo3(signature = (command, raw, force_ref, *, path = Floats::one(0.0), position = Floats::one(0.0), velocity = Floats::one(0.0), gravity = Floats::one(0.0)))]
    #[allow(clippy::too_many_arguments)]
    fn engage(
        &mut self,
        py: Python<'_>,
        command: Floats,
        raw: Floats,
        force_ref: Floats,
        path: Floats,
        position: Floats,
        velocity: Floats,
        gravity: Floats,
    ) -> PyResult<()> {
        let t = TickArgs { raw, force_ref, path, position, velocity, gravity };
        on_axes!(ControllerAxes, &mut self.inner, c => {
            let cmd = conv::vector_of(py, &command, B, "command")?;
            c.engage(&cmd, &tick_input(py, &t)?);
            self.at_rest = false;
            Ok(())
        })
    }

    fn clear_fault(&mut self) {
        on_axes!(ControllerAxes, &mut self.inner, c => c.clear_fault())
    }

    #[getter]
    fn axes(&self) -> usize {
        self.inner.axes()
    }

    #[getter]
    fn command<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(ControllerAxes, &self.inner, c => conv::array1(py, c.guard().command()))
    }

    #[getter]
    fn fault(&self) -> Option<String> {
        self.fault.clone()
    }

    #[getter]
    fn force<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        PyArray1::from_slice(py, &self.force)
    }

    #[getter]
    fn contact(&self) -> Vec<bool> {
        self.contact.clone()
    }

    #[getter]
    fn loop_gain<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        on_axes!(ControllerAxes, &self.inner, c => conv::array1(py, &c.law().loop_gain()))
    }

    #[getter]
    fn estimate<'py>(&self, py: Python<'py>) -> Option<Bound<'py, PyArray1<f64>>> {
        on_axes!(ControllerAxes, &self.inner, c => c.law().estimate().map(|e| conv::array1(py, &e)))
    }

    #[getter]
    fn selection(&self) -> Vec<i8> {
        on_axes!(ControllerAxes, &self.inner, c => c.selection().fsel().to_vec())
    }

    fn __repr__(&self) -> String {
        on_axes!(ControllerAxes, &self.inner, c => format!(
            "ForceController(axes={}, selection={:?}, command={:?})",
            c.selection().fsel().len(), c.selection().fsel(), c.guard().command().as_slice()
        ))
    }

    /// Pickles (for Dask workers, `copy.deepcopy`) as the constructor called
    /// with what the controller was built from: the law as given (pickled
    /// by its own rules: an `IncrementalPi` with its state, an `OuterLaw`
    /// only at rest), the estimator and gain (their configuration and
    /// arming) and the configuration the core controller was validated with
    /// (selection, conditioning, guard, contact threshold). Only a
    /// controller that has not stepped or engaged pickles: the copy then
    /// steps as the original, bit for bit. A stepped controller's
    /// conditioner, guard and law have no setters, so it refuses rather than
    /// come back at rest.
    fn __reduce__<'py>(slf: &Bound<'py, Self>) -> PyResult<Bound<'py, PyTuple>> {
        let py = slf.py();
        let this = slf.borrow();
        if !this.at_rest {
            return Err(pickle::moved(B, None));
        }
        let k = &this.kept;
        let kwargs = PyDict::new(py);
        match &k.law {
            KeptLaw::Pi(l) => kwargs.set_item("law", Bound::new(py, l.clone())?)?,
            KeptLaw::Outer(l) => kwargs.set_item("law", Bound::new(py, l.clone())?)?,
        }
        if let Some((e, g)) = &k.adaptive {
            kwargs.set_item("estimator", Bound::new(py, e.clone())?)?;
            kwargs.set_item("gain", Bound::new(py, g.clone())?)?;
        }
        kwargs.set_item("selection", &k.config.selection)?;
        for (name, v) in &k.config.vectors {
            kwargs.set_item(*name, v)?;
        }
        kwargs.set_item("stuck_samples", k.config.stuck_samples)?;
        pickle::by_keywords(slf.as_any(), &kwargs, py.None().into_bound(py))
    }
}
