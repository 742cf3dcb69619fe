//! Python exceptions for zerog's typed errors, and the last line of defence that keeps a Rust
//! panic from reaching the interpreter.
//!
//! Every zerog exception derives from `ValueError` (bad input) except `InternalError`
//! (`RuntimeError`, a bug in zerog) and `ModelInUseError` (`RuntimeError`, a model changed
//! while another thread holds it), so `except ValueError` catches every mistake a user can
//! make and nothing else. Memory that cannot be had is Python's own `MemoryError`, with the
//! size asked for.

use std::panic::{AssertUnwindSafe, catch_unwind};

use pyo3::exceptions::{
    PyFileNotFoundError, PyMemoryError, PyOSError, PyRuntimeError, PyValueError,
};
use pyo3::prelude::*;
use pyo3::{PyErr, create_exception};
use zerog_dynamics::{DynamicsError as RustDynamicsError, LoadError, ModelError as RustModelError};
use zerog_record::RecordError as RustRecordError;

create_exception!(
    zerog,
    UrdfError,
    PyValueError,
    "A URDF zerog cannot turn into a serial-arm model."
);
create_exception!(
    zerog,
    ModelError,
    PyValueError,
    "Values a model cannot take (negative mass, non-finite gravity, ...)."
);
create_exception!(
    zerog,
    DynamicsError,
    PyValueError,
    "Forward dynamics has no answer at this state (mass matrix not positive definite)."
);
create_exception!(
    zerog,
    RecordError,
    PyValueError,
    "An experiment record that cannot be read or written."
);
create_exception!(
    zerog,
    ConfigError,
    PyValueError,
    "A controller or reference configuration that is not valid."
);
create_exception!(
    zerog,
    IdentifyError,
    PyValueError,
    "An experiment, option or limit that identification or excitation design cannot use."
);
create_exception!(
    zerog,
    ModelInUseError,
    PyRuntimeError,
    "A Model changed (gravity or parameters set) while another thread held it: set it when no call on it is running, or change a copy (Model.copy())."
);
create_exception!(
    zerog,
    InternalError,
    PyRuntimeError,
    "A bug in zerog (a Rust panic caught at the Python boundary): please report it."
);

/// Runs `f`, turning a panic into `InternalError` instead of letting it unwind into Python.
/// Every function the module exports runs inside this.
pub(crate) fn guard<T>(f: impl FnOnce() -> PyResult<T>) -> PyResult<T> {
    match catch_unwind(AssertUnwindSafe(f)) {
        Ok(result) => result,
        Err(payload) => {
            let message = payload
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| payload.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(InternalError::new_err(format!(
                "internal error in zerog (please report it): {message}"
            )))
        }
    }
}

/// `MemoryError` for `bytes` that `what` needed and could not get (or that no machine has:
/// a size that overflows). Every binding that allocates from a size the caller chose maps
/// its failure here, so Python sees the size, not a Rust abort or an `InternalError`.
pub(crate) fn memory_error(what: &str, bytes: Option<usize>) -> PyErr {
    match bytes {
        Some(b) => PyMemoryError::new_err(format!(
            "{what}: cannot allocate {b} bytes ({:.3} GiB)",
            b as f64 / f64::from(1u32 << 30)
        )),
        None => PyMemoryError::new_err(format!(
            "{what}: the size asked for overflows the address space"
        )),
    }
}

/// The bytes of `count` values of `element` bytes each, or `MemoryError` if that overflows
/// (or exceeds `isize::MAX`, the most any allocation can hold).
pub(crate) fn checked_bytes(what: &str, count: usize, element: usize) -> PyResult<usize> {
    count
        .checked_mul(element)
        .filter(|&b| b <= isize::MAX as usize)
        .ok_or_else(|| memory_error(what, None))
}

/// The number of elements of `shape`, or `MemoryError` if the product overflows.
pub(crate) fn checked_elements(what: &str, shape: &[usize]) -> PyResult<usize> {
    shape
        .iter()
        .try_fold(1usize, |n, &d| n.checked_mul(d))
        .ok_or_else(|| memory_error(what, None))
}

/// An empty vector with room for `len` values, or `MemoryError` naming `what` and the bytes,
/// where `Vec::with_capacity` (and `vec![x; len]`, `to_vec`) would abort the process.
pub(crate) fn try_with_capacity<T>(what: &str, len: usize) -> PyResult<Vec<T>> {
    let bytes = checked_bytes(what, len, size_of::<T>().max(1))?;
    let mut v = Vec::new();
    v.try_reserve_exact(len)
        .map_err(|_| memory_error(what, Some(bytes)))?;
    Ok(v)
}

pub(crate) fn load_error(e: LoadError) -> PyErr {
    match &e {
        LoadError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => UrdfError::new_err(e.to_string()),
    }
}

pub(crate) fn model_error(what: &str, e: RustModelError) -> PyErr {
    ModelError::new_err(format!("{what}: {e}"))
}

pub(crate) fn dynamics_error(algorithm: &str, state: Option<usize>, e: RustDynamicsError) -> PyErr {
    match state {
        Some(s) => DynamicsError::new_err(format!("{algorithm}, state {s}: {e}")),
        None => DynamicsError::new_err(format!("{algorithm}: {e}")),
    }
}

pub(crate) fn record_error(e: RustRecordError) -> PyErr {
    match &e {
        RustRecordError::FileNotFound { .. } => PyFileNotFoundError::new_err(e.to_string()),
        RustRecordError::Io { .. } => PyOSError::new_err(e.to_string()),
        _ => RecordError::new_err(e.to_string()),
    }
}

/// Registers the exception types on the module.
pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("UrdfError", py.get_type::<UrdfError>())?;
    m.add("ModelError", py.get_type::<ModelError>())?;
    m.add("DynamicsError", py.get_type::<DynamicsError>())?;
    m.add("RecordError", py.get_type::<RecordError>())?;
    m.add("ConfigError", py.get_type::<ConfigError>())?;
    m.add("IdentifyError", py.get_type::<IdentifyError>())?;
    m.add("ModelInUseError", py.get_type::<ModelInUseError>())?;
    m.add("InternalError", py.get_type::<InternalError>())?;
    Ok(())
}
