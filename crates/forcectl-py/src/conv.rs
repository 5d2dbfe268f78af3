//! Conversions between Python values and the Rust types of the blocks.
//!
//! Per-axis arguments accept a number (the same value on every axis) or a
//! sequence / 1-D array of one value per axis; the axis count `N` of a block
//! (1 to [`MAX_AXES`]) is the length of the first argument with more than
//! one entry; every other must have one entry or as many. Series (one row per
//! sample) accept a 1-D array for a one-axis block or a `(samples, N)` array.
//! Outputs are NumPy `float64` arrays. A string, `None` or an object that is
//! not a number where a number is expected is a `TypeError` naming the
//! argument; a wrong length or shape is a `ConfigError` naming it.

use nalgebra::SVector;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyString};

use crate::errors;

/// Most axes a block built from Python has (a wrench: 6).
pub(crate) const MAX_AXES: usize = 6;

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".into())
}

fn type_error(name: &str, expected: &str, obj: &Bound<'_, PyAny>) -> PyErr {
    let shown = obj.repr().map(|r| r.to_string()).unwrap_or_default();
    let shown: String = shown.chars().take(60).collect();
    let prefix = if name.is_empty() { String::new() } else { format!("{name}: ") };
    PyTypeError::new_err(format!("{prefix}expected {expected}, got {} {shown}", type_name(obj)))
}

/// [`floats`] for PyO3's argument extraction, which adds the argument's
/// name to the error as a note.
fn floats_unnamed(obj: &Bound<'_, PyAny>) -> PyResult<Vec<f64>> {
    floats(obj, "")
}

/// [`bools`] for PyO3's argument extraction.
fn bools_unnamed(obj: &Bound<'_, PyAny>) -> PyResult<Vec<bool>> {
    bools(obj, "")
}

fn is_text(obj: &Bound<'_, PyAny>) -> bool {
    obj.is_instance_of::<PyString>() || obj.is_instance_of::<PyBytes>()
}

/// A number (`float`, `int`, NumPy scalar, anything with `__float__`).
pub(crate) fn float(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<f64> {
    if is_text(obj) || obj.is_none() {
        return Err(type_error(name, "a number", obj));
    }
    obj.extract::<f64>().map_err(|_| type_error(name, "a number", obj))
}

/// A number or a sequence / 1-D array of numbers.
pub(crate) fn floats(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    if is_text(obj) || obj.is_none() {
        return Err(type_error(name, "a number or a sequence of numbers", obj));
    }
    if let Ok(x) = obj.extract::<f64>() {
        return Ok(vec![x]);
    }
    let (values, shape) = array(obj, name)?;
    if shape.len() != 1 {
        let py = obj.py();
        return Err(errors::argument(py, "argument", name, shape.len() as f64, "must be a number or one-dimensional"));
    }
    Ok(values)
}

/// Any array-like of numbers as `float64`, with its shape.
pub(crate) fn array(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    if is_text(obj) || obj.is_none() {
        return Err(type_error(name, "an array of numbers", obj));
    }
    let py = obj.py();
    let np = py.import("numpy")?;
    let arr = np.call_method1("asarray", (obj, "float64")).map_err(|_| type_error(name, "an array of numbers", obj))?;
    let arr = arr.cast_into::<numpy::PyArrayDyn<f64>>().map_err(|_| type_error(name, "an array of numbers", obj))?;
    let shape = arr.shape().to_vec();
    let values = arr.to_vec().or_else(|_| {
        // Not contiguous: copy through NumPy.
        let c = np.call_method1("ascontiguousarray", (&arr,))?;
        let c = c.cast_into::<numpy::PyArrayDyn<f64>>()?;
        c.to_vec().map_err(|e| PyTypeError::new_err(format!("{name}: {e}")))
    })?;
    Ok((values, shape))
}

/// A per-axis argument as extracted by PyO3: a number or a sequence / 1-D
/// array of numbers (a wrong type is a `TypeError`; PyO3 adds a note naming
/// the argument).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Floats(pub(crate) Vec<f64>);

impl Floats {
    /// One value (broadcast to every axis): the form of a default argument.
    pub(crate) fn one(x: f64) -> Self {
        Floats(vec![x])
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Floats {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        floats_unnamed(&obj).map(Floats)
    }
}

/// Per-axis flags as extracted by PyO3: a bool or a sequence of bools.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Flags(pub(crate) Vec<bool>);

impl Flags {
    /// One flag (broadcast to every axis): the form of a default argument.
    pub(crate) fn one(b: bool) -> Self {
        Flags(vec![b])
    }
}

impl<'a, 'py> FromPyObject<'a, 'py> for Flags {
    type Error = PyErr;

    fn extract(obj: Borrowed<'a, 'py, PyAny>) -> PyResult<Self> {
        bools_unnamed(&obj).map(Flags)
    }
}

/// A boolean, or a sequence of booleans.
pub(crate) fn bools(obj: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<bool>> {
    if is_text(obj) || obj.is_none() {
        return Err(type_error(name, "a bool or a sequence of bools", obj));
    }
    if let Ok(b) = obj.extract::<bool>() {
        return Ok(vec![b]);
    }
    let (values, shape) = array(obj, name)?;
    if shape.len() > 2 {
        return Err(errors::argument(obj.py(), "argument", name, shape.len() as f64, "must have at most 2 dimensions"));
    }
    Ok(values.into_iter().map(|v| v != 0.0).collect())
}

/// The axis count of a block from its per-axis arguments: the length of the
/// first one with more than one entry (1 if none has); every argument must
/// have 1 or that many entries, at most [`MAX_AXES`].
pub(crate) fn axis_count(py: Python<'_>, block: &str, args: &[(&str, &[f64])]) -> PyResult<usize> {
    let n = args.iter().map(|(_, v)| v.len()).find(|&l| l > 1).unwrap_or(1);
    for (name, v) in args {
        if v.is_empty() {
            return Err(errors::argument(py, block, name, 0.0, "must have at least one entry"));
        }
        if n > MAX_AXES {
            return Err(errors::argument(py, block, name, v.len() as f64, "must have at most 6 entries (axes)"));
        }
        if v.len() != 1 && v.len() != n {
            let rule = format!("must have 1 or {n} entries (one per axis)");
            return Err(errors::argument(py, block, name, v.len() as f64, &rule));
        }
    }
    Ok(n)
}

/// A per-axis vector from 1 (broadcast) or `N` values (checked by
/// [`axis_count`]).
pub(crate) fn vector<const N: usize>(v: &[f64]) -> SVector<f64, N> {
    SVector::from_fn(|i, _| if v.len() == 1 { v[0] } else { v.get(i).copied().unwrap_or(f64::NAN) })
}

/// A per-axis argument of a built block: 1 (broadcast) or exactly `N` values.
pub(crate) fn vector_of<const N: usize>(
    py: Python<'_>,
    v: &Floats,
    block: &str,
    name: &str,
) -> PyResult<SVector<f64, N>> {
    if v.0.len() != 1 && v.0.len() != N {
        let rule = format!("must have 1 or {N} entries (one per axis)");
        return Err(errors::argument(py, block, name, v.0.len() as f64, &rule));
    }
    Ok(vector(&v.0))
}

/// Per-axis flags of a built block: 1 (broadcast) or exactly `N`.
pub(crate) fn flags_of<const N: usize>(py: Python<'_>, v: &Flags, block: &str, name: &str) -> PyResult<[bool; N]> {
    if v.0.len() != 1 && v.0.len() != N {
        let rule = format!("must have 1 or {N} entries (one per axis)");
        return Err(errors::argument(py, block, name, v.0.len() as f64, &rule));
    }
    Ok(core::array::from_fn(|i| if v.0.len() == 1 { v.0[0] } else { v.0[i] }))
}

/// A series for an `N`-axis block: `(samples,)` when `N = 1`, or
/// `(samples, N)`; also `(samples, 1)` broadcast to every axis. Returns the
/// rows.
pub(crate) fn series<const N: usize>(
    obj: &Bound<'_, PyAny>,
    block: &str,
    name: &str,
) -> PyResult<Vec<SVector<f64, N>>> {
    let (values, shape) = array(obj, name)?;
    let py = obj.py();
    match shape.as_slice() {
        [k] if N == 1 => Ok((0..*k).map(|i| SVector::from_element(values[i])).collect()),
        [_, 1] => Ok(values.iter().map(|&v| SVector::from_element(v)).collect()),
        [k, n] if *n == N => Ok((0..*k).map(|i| SVector::from_row_slice(&values[i * N..(i + 1) * N])).collect()),
        [_, n] => Err(errors::argument(py, block, &format!("{name}.shape[1]"), *n as f64, &format!("must be {N}"))),
        _ => {
            let rule =
                if N == 1 { "must be one-dimensional (samples,)" } else { "must be two-dimensional (samples, axes)" };
            Err(errors::argument(py, block, &format!("{name}.ndim"), shape.len() as f64, rule))
        }
    }
}

/// A series input of block `block`: a constant (one value, or one per axis)
/// repeated `samples` times, or one row per sample: as many as the leading
/// series `leading` has.
pub(crate) fn const_or_series<const N: usize>(
    obj: &Bound<'_, PyAny>,
    samples: usize,
    block: &str,
    name: &str,
    leading: &str,
) -> PyResult<Vec<SVector<f64, N>>> {
    if let Ok(v) = floats(obj, name)
        && (v.len() == 1 || (N > 1 && v.len() == N))
    {
        return Ok(vec![vector(&v); samples]);
    }
    let rows = series(obj, block, name)?;
    if rows.len() != samples {
        let rule = format!("must have {samples} samples, as `{leading}`");
        return Err(errors::argument(obj.py(), block, name, rows.len() as f64, &rule));
    }
    Ok(rows)
}

/// A series of per-axis flags, like [`series`]; a single bool or a 1-D
/// sequence of `N` flags applies to every sample.
pub(crate) fn flag_series<const N: usize>(
    obj: &Bound<'_, PyAny>,
    samples: usize,
    block: &str,
    name: &str,
) -> PyResult<Vec<[bool; N]>> {
    if let Ok(b) = obj.extract::<bool>() {
        return Ok(vec![[b; N]; samples]);
    }
    let (values, shape) = array(obj, name)?;
    let py = obj.py();
    let flag = |v: f64| v != 0.0;
    match shape.as_slice() {
        [k] if N == 1 && *k == samples => Ok(values.iter().map(|&v| [flag(v); N]).collect()),
        [k, n] if *k == samples && *n == N => {
            Ok((0..*k).map(|i| core::array::from_fn(|j| flag(values[i * N + j]))).collect())
        }
        _ => {
            let rule = format!("must be a bool or have the shape ({samples}, {N})");
            Err(errors::argument(py, block, &format!("{name}.size"), values.len() as f64, &rule))
        }
    }
}

/// A vector as a 1-D NumPy array.
pub(crate) fn array1<'py, const N: usize>(py: Python<'py>, v: &SVector<f64, N>) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v.as_slice())
}

/// Rows of vectors as a `(samples, N)` NumPy array (or `(samples,)` when
/// `squeeze` and `N = 1`).
pub(crate) fn rows<'py, const N: usize>(
    py: Python<'py>,
    rows: &[SVector<f64, N>],
    squeeze: bool,
) -> PyResult<Bound<'py, PyAny>> {
    let flat: Vec<f64> = rows.iter().flat_map(|r| r.iter().copied()).collect();
    if squeeze && N == 1 {
        return Ok(PyArray1::from_vec(py, flat).into_any());
    }
    let a = PyArray1::from_vec(py, flat).reshape([rows.len(), N])?;
    Ok(a.into_any())
}

/// A flat row-major buffer as a `(rows, cols)` array.
pub(crate) fn matrix(py: Python<'_>, flat: Vec<f64>, shape: [usize; 2]) -> PyResult<Bound<'_, PyArray2<f64>>> {
    PyArray1::from_vec(py, flat).reshape(shape)
}
