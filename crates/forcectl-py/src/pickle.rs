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

/// What a block whose stepped state has no setter has done since it was
/// made: such a block pickles only at rest, with the state `S` that
/// `__setstate__` restores through the block's own `reset`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Rest<S> {
    /// As the constructor left it.
    Made,
    /// Reset (to `S`), not stepped since.
    Reset(S),
    /// Stepped (or commanded, engaged): its state cannot be restored.
    Moved,
}

impl<S: Clone> Rest<S> {
    /// The state to pickle (`None`: as made), or the `TypeError` of a block
    /// that has moved.
    pub(crate) fn state(&self, block: &str, reset: &str) -> PyResult<Option<S>> {
        match self {
            Rest::Made => Ok(None),
            Rest::Reset(s) => Ok(Some(s.clone())),
            Rest::Moved => Err(moved(block, Some(reset))),
        }
    }
}

/// The `TypeError` of a block that pickles only at rest and has stepped;
/// `reset` names the call that brings it back to rest, if any.
pub(crate) fn moved(block: &str, reset: Option<&str>) -> PyErr {
    let remedy = match reset {
        Some(r) => format!("pickle it before stepping or after {r}"),
        None => "pickle it before stepping".to_owned(),
    };
    pyo3::exceptions::PyTypeError::new_err(format!(
        "{block}: a stepped block does not pickle (its state cannot be restored); {remedy}"
    ))
}
