//! The one error-mapping table: every Rust error kind to its Python exception.
//!
//! | Rust                                   | Python                                          |
//! |----------------------------------------|-------------------------------------------------|
//! | [`forcectl::ConfigError`]              | `ConfigError(ForcectlError, ValueError)`        |
//! | a bad argument shape (binding-side)    | `ConfigError(ForcectlError, ValueError)`        |
//! | [`forcectl_sim::design::DesignError`]  | `DesignError(ForcectlError, ArithmeticError)` (`Config` inside it: `ConfigError`) |
//! | [`forcectl_log::LogError`]             | `LogError(ForcectlError, OSError)`              |
//! | [`forcectl_model::ModelError`]         | `ModelError(ForcectlError, ValueError)`         |
//! | [`forcectl_sim::identify::IdentifyError`] | `IdentifyError(ForcectlError, ValueError)` (`Design` inside it: `DesignError`) |
//! | [`forcectl_log::series::SeriesError`]  | `SeriesError(ForcectlError, ValueError)`        |
//! | a wrong argument type                  | `TypeError` (raised by the conversions)         |
//! | a sweep stopped by Ctrl-C / a callback | the `KeyboardInterrupt` (or the callback's exception) itself |
//!
//! The exception classes are made at module initialisation with `type(name,
//! bases, namespace)`, because a class with two bases (`ForcectlError` and the
//! matching builtin) cannot be declared with `create_exception!`. Every
//! exception carries the fields of its Rust error as attributes, and its
//! message is the Rust error's `Display` text, which names the field and the
//! value.

use forcectl::ConfigError;
use forcectl_log::LogError;
use forcectl_log::series::SeriesError;
use forcectl_model::ModelError;
use forcectl_sim::design::DesignError;
use forcectl_sim::identify::IdentifyError;
use pyo3::IntoPyObjectExt;
use pyo3::exceptions::{PyArithmeticError, PyException, PyOSError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

/// The exception classes, created once per interpreter.
struct Classes {
    base: Py<PyType>,
    config: Py<PyType>,
    design: Py<PyType>,
    log: Py<PyType>,
    model: Py<PyType>,
    identify: Py<PyType>,
    series: Py<PyType>,
}

static CLASSES: PyOnceLock<Classes> = PyOnceLock::new();

/// A class `name(*bases)` of the module `forcectl`, whose attributes
/// `fields` default to `None` on the class (every raised instance sets them).
fn make_class<'py>(
    py: Python<'py>,
    name: &str,
    bases: &[Bound<'py, PyType>],
    doc: &str,
    fields: &[&str],
) -> PyResult<Bound<'py, PyType>> {
    let ns = PyDict::new(py);
    ns.set_item("__module__", "forcectl")?;
    ns.set_item("__doc__", doc)?;
    for f in fields {
        ns.set_item(*f, py.None())?;
    }
    let bases = PyTuple::new(py, bases)?;
    let cls = py.get_type::<PyType>().call1((name, bases, ns))?;
    Ok(cls.cast_into::<PyType>()?)
}

fn classes(py: Python<'_>) -> PyResult<&Classes> {
    CLASSES.get_or_try_init(py, || {
        let base = make_class(
            py,
            "ForcectlError",
            &[py.get_type::<PyException>()],
            "Base class of every error raised by forcectl.",
            &[],
        )?;
        let config = make_class(
            py,
            "ConfigError",
            &[base.clone(), py.get_type::<PyValueError>()],
            "A configuration value or argument was refused.\n\n\
             Attributes\n----------\n\
             block : str\n    The block whose configuration was refused, e.g. ``'IncrementalPi'``.\n\
             field : str\n    The field or argument, e.g. ``'gain'``.\n\
             axis : int or None\n    The axis (or channel, or run) index of a per-axis field.\n\
             value : float\n    The offending value.\n\
             rule : str\n    The rule it broke, e.g. ``'must be > 0'``.",
            &["block", "field", "axis", "value", "rule"],
        )?;
        let design = make_class(
            py,
            "DesignError",
            &[base.clone(), py.get_type::<PyArithmeticError>()],
            "A design computation failed: a root finder did not converge, or the searched\n\
             quantity was not reached inside the gain range.\n\n\
             Attributes\n----------\n\
             kind : str\n    ``'no_convergence'`` or ``'not_in_range'``.\n\
             what : str or None\n    What was searched (``'instability'``, ``'damping'``).\n\
             lo, hi : float or None\n    The searched gain range, rad/N.\n\
             degree : int or None\n    Degree of the polynomial whose roots did not converge.",
            &["kind", "what", "lo", "hi", "degree"],
        )?;
        let log = make_class(
            py,
            "LogError",
            &[base.clone(), py.get_type::<PyOSError>()],
            "A log file could not be created, written, opened or decoded.\n\n\
             Attributes\n----------\n\
             path : str\n    The log file.\n\
             kind : str\n    Which step failed: ``'create'``, ``'open'``, ``'io'``, ``'write'``, ``'encode'``,\n    \
             ``'read'``, ``'channel'``, ``'decode'``, ``'stamp'`` (a time past the ROS 2 stamp),\n    \
             ``'spawn'``, ``'thread_panicked'``, ``'config'``.",
            &["kind", "path"],
        )?;
        let model = make_class(
            py,
            "ModelError",
            &[base.clone(), py.get_type::<PyValueError>()],
            "A robot model or parameter file could not be loaded; the message names the file,\n\
             the element or key and the value.\n\n\
             Attributes\n----------\n\
             file : str\n    The file.\n\
             kind : str\n    ``'io'``, ``'xml'``, ``'urdf'``, ``'toml'``, ``'param'``, ``'length'``, ``'invalid'``, ...",
            &["kind", "file"],
        )?;
        let identify = make_class(
            py,
            "IdentifyError",
            &[base.clone(), py.get_type::<PyValueError>()],
            "The data cannot identify the force loop; the message says what to record instead.\n\n\
             Attributes\n----------\n\
             kind : str\n    ``'too_short'``, ``'no_excitation'``, ``'saturated'``, ``'no_contact'``, ``'bad_data'``\n    \
             (non-finite values, mismatched lengths, a bad model file) or ``'setting'`` (a search setting).",
            &["kind"],
        )?;
        let series = make_class(
            py,
            "SeriesError",
            &[base.clone(), py.get_type::<PyValueError>()],
            "A log lacks what identification needs; the message names the channel or field to record.\n\n\
             Attributes\n----------\n\
             kind : str\n    ``'missing_channel'``, ``'not_joined'``, ``'missing_axis'`` or ``'empty'``.\n\
             topic : str or None\n    The missing channel's topic (``'/force'``, ``'/controller'``) of ``'missing_channel'``.",
            &["kind", "topic"],
        )?;
        Ok::<_, PyErr>(Classes {
            base: base.unbind(),
            config: config.unbind(),
            design: design.unbind(),
            log: log.unbind(),
            model: model.unbind(),
            identify: identify.unbind(),
            series: series.unbind(),
        })
    })
}

/// Adds the exception classes to the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let c = classes(py)?;
    m.add("ForcectlError", c.base.bind(py))?;
    m.add("ConfigError", c.config.bind(py))?;
    m.add("DesignError", c.design.bind(py))?;
    m.add("LogError", c.log.bind(py))?;
    m.add("ModelError", c.model.bind(py))?;
    m.add("IdentifyError", c.identify.bind(py))?;
    m.add("SeriesError", c.series.bind(py))?;
    Ok(())
}

/// An exception of class `cls` with message `msg` and the given attributes.
fn raise(py: Python<'_>, cls: &Py<PyType>, msg: String, attrs: &[(&str, Bound<'_, PyAny>)]) -> PyErr {
    let build = || -> PyResult<PyErr> {
        let exc = cls.bind(py).call1((msg.clone(),))?;
        for (name, value) in attrs {
            exc.setattr(*name, value)?;
        }
        Ok(PyErr::from_value(exc))
    };
    build().unwrap_or_else(|e| e)
}

fn config_error(
    py: Python<'_>,
    msg: String,
    block: &str,
    field: &str,
    axis: Option<usize>,
    value: f64,
    rule: String,
) -> PyErr {
    match classes(py) {
        Ok(c) => {
            let attrs = (|| -> PyResult<Vec<(&str, Bound<'_, PyAny>)>> {
                Ok(vec![
                    ("block", block.into_bound_py_any(py)?),
                    ("field", field.into_bound_py_any(py)?),
                    ("axis", axis.into_bound_py_any(py)?),
                    ("value", value.into_bound_py_any(py)?),
                    ("rule", rule.into_bound_py_any(py)?),
                ])
            })();
            match attrs {
                Ok(attrs) => raise(py, &c.config, msg, &attrs),
                Err(e) => e,
            }
        }
        Err(e) => e,
    }
}

/// The Python exception of a [`ConfigError`].
pub(crate) fn config(py: Python<'_>, e: &ConfigError) -> PyErr {
    config_error(py, e.to_string(), e.block, e.field, e.axis, e.value, e.rule.to_string())
}

/// The Python exception of a [`ConfigError`] whose `axis` is the index of a
/// run in a sweep (the message says "run" instead of the axis subscript).
pub(crate) fn config_in_run(py: Python<'_>, e: &ConfigError) -> PyErr {
    let run = e.axis.map_or(String::new(), |i| format!(" (run {i})"));
    let msg = format!("{}: `{}` = {} {}{run}", e.block, e.field, e.value, e.rule);
    config_error(py, msg, e.block, e.field, e.axis, e.value, e.rule.to_string())
}

/// A refused argument found by the binding itself (a shape or a count), as a
/// `ConfigError` naming the argument and its value.
pub(crate) fn argument(py: Python<'_>, block: &str, field: &str, value: f64, rule: &str) -> PyErr {
    config_error(py, format!("{block}: `{field}` = {value} {rule}"), block, field, None, value, rule.to_string())
}

/// The Python exception of a [`DesignError`].
pub(crate) fn design(py: Python<'_>, e: &DesignError) -> PyErr {
    let c = match classes(py) {
        Ok(c) => c,
        Err(e) => return e,
    };
    let none = || py.None().into_bound(py);
    let f = |x: f64| x.into_pyobject(py).map(Bound::into_any);
    let built: PyResult<Vec<(&str, Bound<'_, PyAny>)>> = (|| {
        Ok(match e {
            DesignError::Config(inner) => return Err(config(py, inner)),
            DesignError::NoConvergence { degree } => vec![
                ("kind", "no_convergence".into_pyobject(py)?.into_any()),
                ("what", none()),
                ("lo", none()),
                ("hi", none()),
                ("degree", degree.into_pyobject(py)?.into_any()),
            ],
            DesignError::NotInRange { what, lo, hi } => vec![
                ("kind", "not_in_range".into_pyobject(py)?.into_any()),
                ("what", what.into_pyobject(py)?.into_any()),
                ("lo", f(*lo)?),
                ("hi", f(*hi)?),
                ("degree", none()),
            ],
        })
    })();
    match built {
        Ok(attrs) => raise(py, &c.design, e.to_string(), &attrs),
        Err(err) => err,
    }
}

/// The Python exception of a [`LogError`].
pub(crate) fn log(py: Python<'_>, e: &LogError) -> PyErr {
    let c = match classes(py) {
        Ok(c) => c,
        Err(e) => return e,
    };
    let (kind, path) = match e {
        LogError::Create { path, .. } => ("create", Some(path)),
        LogError::Open { path, .. } => ("open", Some(path)),
        LogError::Io { path, .. } => ("io", Some(path)),
        LogError::Write { path, .. } => ("write", Some(path)),
        LogError::Encode { path, .. } => ("encode", Some(path)),
        LogError::Read { path, .. } => ("read", Some(path)),
        LogError::Channel { path, .. } => ("channel", Some(path)),
        // A CDR message of a ros2 log that does not decode is the same
        // failure as a JSON message that does not.
        LogError::Decode { path, .. } | LogError::DecodeCdr { path, .. } => ("decode", Some(path)),
        LogError::Stamp { path, .. } => ("stamp", Some(path)),
        LogError::Spawn { path, .. } => ("spawn", Some(path)),
        LogError::ThreadPanicked { path } => ("thread_panicked", Some(path)),
        LogError::Config { .. } => ("config", None),
    };
    let attrs = (|| -> PyResult<Vec<(&str, Bound<'_, PyAny>)>> {
        let path = match path {
            Some(p) => p.display().to_string().into_bound_py_any(py)?,
            None => py.None().into_bound(py),
        };
        Ok(vec![("kind", kind.into_bound_py_any(py)?), ("path", path)])
    })();
    match attrs {
        Ok(attrs) => raise(py, &c.log, e.to_string(), &attrs),
        Err(err) => err,
    }
}

/// The Python exception of a [`ModelError`].
pub(crate) fn model(py: Python<'_>, e: &ModelError) -> PyErr {
    let c = match classes(py) {
        Ok(c) => c,
        Err(e) => return e,
    };
    let (kind, file) = match e {
        ModelError::Io { file, .. } => ("io", file),
        ModelError::Xml { file, .. } => ("xml", file),
        ModelError::UrdfValue { file, .. } => ("urdf_value", file),
        ModelError::UrdfMissing { file, .. } => ("urdf_missing", file),
        ModelError::Urdf { file, .. } => ("urdf", file),
        ModelError::LinkNotFound { file, .. } => ("link_not_found", file),
        ModelError::NoPath { file, .. } => ("no_path", file),
        ModelError::JointCount { file, .. } => ("joint_count", file),
        ModelError::UnsupportedJoint { file, .. } => ("unsupported_joint", file),
        ModelError::Invalid { file, .. } => ("invalid", file),
        ModelError::Toml { file, .. } => ("toml", file),
        ModelError::Param { file, .. } => ("param", file),
        ModelError::Length { file, .. } => ("length", file),
        ModelError::JointName { file, .. } => ("joint_name", file),
        _ => ("other", &String::new()),
    };
    let attrs = (|| -> PyResult<Vec<(&str, Bound<'_, PyAny>)>> {
        Ok(vec![("kind", kind.into_bound_py_any(py)?), ("file", file.into_bound_py_any(py)?)])
    })();
    match attrs {
        Ok(attrs) => raise(py, &c.model, e.to_string(), &attrs),
        Err(err) => err,
    }
}

/// The Python exception of an [`IdentifyError`].
pub(crate) fn identify(py: Python<'_>, e: &IdentifyError) -> PyErr {
    let c = match classes(py) {
        Ok(c) => c,
        Err(e) => return e,
    };
    let kind = match e {
        IdentifyError::Design(inner) => return design(py, inner),
        IdentifyError::TooShort { .. } => "too_short",
        IdentifyError::NoExcitation { .. } => "no_excitation",
        IdentifyError::Saturated { .. } => "saturated",
        IdentifyError::NoContact { .. } => "no_contact",
        IdentifyError::BadData(_) => "bad_data",
        IdentifyError::Setting(_) => "setting",
    };
    match kind.into_bound_py_any(py) {
        Ok(k) => raise(py, &c.identify, e.to_string(), &[("kind", k)]),
        Err(err) => err,
    }
}

/// The Python exception of a [`SeriesError`].
pub(crate) fn series(py: Python<'_>, e: &SeriesError) -> PyErr {
    let c = match classes(py) {
        Ok(c) => c,
        Err(e) => return e,
    };
    let (kind, topic) = match e {
        SeriesError::MissingChannel { topic, .. } => ("missing_channel", Some(*topic)),
        SeriesError::NotJoined { .. } => ("not_joined", None),
        SeriesError::MissingAxis { .. } => ("missing_axis", None),
        SeriesError::Empty(_) => ("empty", None),
    };
    let attrs = (|| -> PyResult<Vec<(&str, Bound<'_, PyAny>)>> {
        Ok(vec![("kind", kind.into_bound_py_any(py)?), ("topic", topic.into_bound_py_any(py)?)])
    })();
    match attrs {
        Ok(attrs) => raise(py, &c.series, e.to_string(), &attrs),
        Err(err) => err,
    }
}

impl<T> IntoPy<T> for Result<T, IdentifyError> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| identify(py, &e))
    }
}

impl<T> IntoPy<T> for Result<T, SeriesError> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| series(py, &e))
    }
}

impl<T> IntoPy<T> for Result<T, ModelError> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| model(py, &e))
    }
}

/// `Result<T, ConfigError>` → `PyResult<T>`.
pub(crate) trait IntoPy<T> {
    /// Maps the error through the table above.
    fn py_err(self, py: Python<'_>) -> PyResult<T>;
}

impl<T> IntoPy<T> for Result<T, ConfigError> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| config(py, &e))
    }
}

impl<T> IntoPy<T> for Result<T, DesignError> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| design(py, &e))
    }
}

impl<T> IntoPy<T> for Result<T, LogError> {
    fn py_err(self, py: Python<'_>) -> PyResult<T> {
        self.map_err(|e| log(py, &e))
    }
}
