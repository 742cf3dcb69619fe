//! numpy in and out: turning an argument into C-ordered float64 values with a checked shape,
//! and checking an `out=` array, with errors that name the argument and the shape expected.
//!
//! The fast path (a C-contiguous float64 array) costs a type check; anything else that holds
//! real numbers (a list, an int or float32 array, a strided view) is converted by numpy once.

use std::borrow::Cow;

use std::ffi::c_int;

use numpy::npyffi::{self, _PyArray_GET_ITEM_DATA, NPY_ARRAY_WRITEABLE, PY_ARRAY_API, npy_intp};
use numpy::{
    PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods,
};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::PyAny;

use crate::errors::{checked_bytes, checked_elements, memory_error, try_with_capacity};

/// A shape as Python prints it: `(6,)`, `(100, 6)`.
pub(crate) fn shape_str(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!(
            "({})",
            shape
                .iter()
                .map(|n| n.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// An argument as a C-contiguous float64 array.
pub(crate) struct Input<'py> {
    array: Bound<'py, PyArrayDyn<f64>>,
    pub name: Cow<'static, str>,
}

impl<'py> Input<'py> {
    pub fn shape(&self) -> &[usize] {
        self.array.shape()
    }

    /// The values in C order. Callers copy them out before any Python code can run (and
    /// before they write any output), so no other reference can change them meanwhile.
    pub fn values(&self) -> &[f64] {
        // SAFETY: the array is C-contiguous float64 (checked in `input`), alive for 'py, and
        // only read while the GIL is held and no mutable view of it exists in this call.
        unsafe { self.array.as_slice() }.expect("checked C-contiguous")
    }

    /// Fails with ValueError naming the first entry that is NaN or infinite.
    pub fn check_finite(&self) -> PyResult<()> {
        let values = self.values();
        if let Some(k) = values.iter().position(|x| !x.is_finite()) {
            let shape = self.shape();
            let index = if shape.len() == 2 {
                format!("[{}, {}]", k / shape[1], k % shape[1])
            } else {
                format!("[{k}]")
            };
            return Err(PyValueError::new_err(format!(
                "{}{index} is {}: expected finite values",
                self.name, values[k]
            )));
        }
        Ok(())
    }
}

fn asarray<'py>(py: Python<'py>) -> PyResult<&'py Bound<'py, PyAny>> {
    static FUNCTION: PyOnceLock<Py<PyAny>> = PyOnceLock::new();
    FUNCTION
        .get_or_try_init(py, || {
            Ok::<_, PyErr>(py.import("numpy")?.getattr("asarray")?.unbind())
        })
        .map(|f| f.bind(py))
}

/// A short description of what `obj` is, for messages.
fn describe(obj: &Bound<'_, PyAny>) -> String {
    if let Ok(a) = obj.cast::<PyUntypedArray>() {
        let dtype = a.dtype().str().map(|s| s.to_string()).unwrap_or_default();
        format!("a {dtype} array of shape {}", shape_str(a.shape()))
    } else {
        obj.get_type()
            .name()
            .map(|n| format!("{n}"))
            .unwrap_or_else(|_| "an object".into())
    }
}

/// `obj` as float64 values in C order. Integers and floats of any width are converted;
/// booleans, complex numbers, strings and objects raise TypeError.
pub(crate) fn input<'py>(
    obj: &Bound<'py, PyAny>,
    name: impl Into<Cow<'static, str>>,
) -> PyResult<Input<'py>> {
    let name = name.into();
    if let Ok(array) = obj.cast::<PyArrayDyn<f64>>()
        && array.is_c_contiguous()
    {
        return Ok(Input {
            array: array.clone(),
            name,
        });
    }
    let py = obj.py();
    let type_error = || {
        PyTypeError::new_err(format!(
            "{name}: expected an array of real numbers (float64), got {}",
            describe(obj)
        ))
    };
    let untyped = match obj.cast::<PyUntypedArray>() {
        Ok(a) => a.clone(),
        Err(_) => asarray(py)?
            .call1((obj,))
            .map_err(|_| type_error())?
            .cast_into::<PyUntypedArray>()
            .map_err(|_| type_error())?,
    };
    // 'i' signed, 'u' unsigned integers, 'f' floats: everything else is not a real number.
    if !matches!(untyped.dtype().kind(), b'i' | b'u' | b'f') {
        return Err(type_error());
    }
    // order="C" copies a strided or Fortran array; unlike ascontiguousarray it keeps 0-d.
    let kwargs = pyo3::types::PyDict::new(py);
    kwargs.set_item("dtype", numpy::dtype::<f64>(py))?;
    kwargs.set_item("order", "C")?;
    let converted = asarray(py)?.call((untyped,), Some(&kwargs))?;
    let array = converted
        .cast_into::<PyArrayDyn<f64>>()
        .map_err(|_| type_error())?;
    Ok(Input { array, name })
}

/// How many states a call is for: one (arguments of shape `(dof,)`) or a batch of `T`
/// (arguments of shape `(T, dof)`), the same for every argument.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum States {
    One,
    Batch(usize),
}

impl States {
    /// The output's shape for a per-state result of shape `per_state`.
    pub fn output_shape(self, per_state: &[usize]) -> Vec<usize> {
        match self {
            States::One => per_state.to_vec(),
            States::Batch(t) => std::iter::once(t)
                .chain(per_state.iter().copied())
                .collect(),
        }
    }
}

/// Checks the shapes of the inputs against `dof`, all alike.
pub(crate) fn states(inputs: &[Input<'_>], dof: usize) -> PyResult<States> {
    let first = &inputs[0];
    let states = match *first.shape() {
        [n] if n == dof => States::One,
        [t, n] if n == dof => States::Batch(t),
        _ => {
            return Err(PyValueError::new_err(format!(
                "{}: expected shape ({dof},) or (T, {dof}), got {}",
                first.name,
                shape_str(first.shape())
            )));
        }
    };
    for other in &inputs[1..] {
        if other.shape() != first.shape() {
            return Err(PyValueError::new_err(format!(
                "{}: expected shape {} like {}, got {}",
                other.name,
                shape_str(first.shape()),
                first.name,
                shape_str(other.shape())
            )));
        }
    }
    Ok(states)
}

/// The `out=` array: float64 (TypeError otherwise), writeable, C-contiguous and of exactly
/// `shape` (ValueError otherwise).
pub(crate) fn output<'py>(
    out: &Bound<'py, PyAny>,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let array = out.cast::<PyArrayDyn<f64>>().map_err(|_| {
        PyTypeError::new_err(format!(
            "out: expected a float64 numpy array of shape {}, got {}",
            shape_str(shape),
            describe(out)
        ))
    })?;
    if array.shape() != shape {
        return Err(PyValueError::new_err(format!(
            "out: expected shape {}, got {}",
            shape_str(shape),
            shape_str(array.shape())
        )));
    }
    if !array.is_c_contiguous() {
        return Err(PyValueError::new_err(
            "out: expected a C-contiguous array (numpy.ascontiguousarray)",
        ));
    }
    // SAFETY: `array` is a live numpy array; reading its flags needs the GIL, which is held.
    let flags = unsafe { (*_PyArray_GET_ITEM_DATA(array.as_array_ptr())).flags };
    if flags & NPY_ARRAY_WRITEABLE == 0 {
        return Err(PyValueError::new_err("out: the array is read-only"));
    }
    Ok(array.clone())
}

/// The most elements any array may have: numpy's sizes are `isize`, and the bytes must fit
/// an allocation.
const MAX_BYTES: usize = isize::MAX as usize;

/// A new float64 array of `shape` for `what`'s result, every element to be written by the
/// caller; `MemoryError` with the bytes asked for when they overflow or numpy cannot get them
/// (rust-numpy's own constructor panics on numpy's null: "PyObject pointer is null").
pub(crate) fn new_output<'py>(
    py: Python<'py>,
    what: &str,
    shape: &[usize],
) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let elements = checked_elements(what, shape)?;
    let bytes = checked_bytes(what, elements, size_of::<f64>())?;
    debug_assert!(bytes <= MAX_BYTES);
    let mut dims: Vec<npy_intp> = shape.iter().map(|&d| d as npy_intp).collect();
    let ndim = c_int::try_from(dims.len()).map_err(|_| {
        PyValueError::new_err(format!("{what}: {} dimensions is too many", dims.len()))
    })?;
    // SAFETY: the arguments are what rust-numpy's `PyArray::new` passes (type object, a new
    // reference to the float64 descriptor, which the call steals, `dims` alive for the call,
    // no strides, data or base object); the GIL is held. Uninitialised float64 memory is only
    // exposed after the caller wrote all of it (or the array is dropped on error).
    let ptr = unsafe {
        PY_ARRAY_API.PyArray_NewFromDescr(
            py,
            npyffi::get_type_object(py, npyffi::NpyTypes::PyArray_Type),
            numpy::dtype::<f64>(py).into_dtype_ptr(),
            ndim,
            dims.as_mut_ptr(),
            std::ptr::null_mut(),
            std::ptr::null_mut(),
            0,
            std::ptr::null_mut(),
        )
    };
    if ptr.is_null() {
        // numpy set MemoryError (or, for a shape it refuses, ValueError): ours says the size.
        let cause = PyErr::take(py);
        return Err(match cause {
            Some(e) if !e.is_instance_of::<pyo3::exceptions::PyMemoryError>(py) => e,
            _ => memory_error(
                &format!("{what} (a result of shape {})", shape_str(shape)),
                Some(bytes),
            ),
        });
    }
    // SAFETY: a non-null new reference to a float64 ndarray, just made.
    Ok(unsafe { Bound::from_owned_ptr(py, ptr).cast_into_unchecked() })
}

/// A copy of `input`'s values that may outlive the GIL; `MemoryError` instead of the abort
/// that `to_vec` gives when the memory is not there.
pub(crate) fn owned_copy(input: &Input<'_>) -> PyResult<Vec<f64>> {
    let values = input.values();
    let mut v = try_with_capacity(&format!("{} (a copy)", input.name), values.len())?;
    v.extend_from_slice(values);
    Ok(v)
}

/// The values of an array this call owns or was handed as `out=`, for writing.
///
/// # Safety
/// No other view of the array's memory may be alive while the slice is (inputs are copied
/// out before any output is written), and the array must be float64 and C-contiguous (made
/// by [`new_output`] or checked by [`output`]).
#[allow(clippy::mut_from_ref)] // the numpy array is Python-owned memory, not Rust-borrowed
pub(crate) unsafe fn values_mut<'a>(array: &'a Bound<'_, PyArrayDyn<f64>>) -> &'a mut [f64] {
    // SAFETY: forwarded to the caller (see above).
    unsafe { array.as_slice_mut() }.expect("checked C-contiguous")
}
