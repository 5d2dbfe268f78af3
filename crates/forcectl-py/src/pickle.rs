//! Pickling of the blocks a sweep sends to Dask workers.
//!
//! A block pickles as its constructor called with keyword arguments read
//! from the Rust block's own fields, plus the state the constructor cannot
//! set (restored by `__setstate__`). Unpickling goes through the constructor,
//! so the Rust block checks its configuration again; nothing is validated
//! here.

use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// `(functools.partial(type(obj), **kwargs), (), state)`: what
/// `__reduce__` returns. Sequences go in as lists, not arrays: a pickled
/// array may come back as an unaligned view into a message buffer
/// (protocol 5), which the conversions refuse.
pub(crate) fn by_keywords<'py>(
    obj: &Bound<'py, PyAny>,
    kwargs: &Bound<'py, PyDict>,
    state: Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyTuple>> {
    let py = obj.py();
    let partial = py.import("functools")?.getattr("partial")?;
    let make = partial.call((obj.get_type(),), Some(kwargs))?;
    PyTuple::new(py, [make, PyTuple::empty(py).into_any(), state])
}
