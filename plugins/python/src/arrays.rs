//! numpy at the boundary: float64 vectors and matrices in, checked for shape with a
//! `ValueError` that names the expected one; arrays out.

use numpy::ndarray::Array2;
use numpy::{IntoPyArray, PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::{PyTypeError, PyValueError};
use pyo3::prelude::*;

/// A shape as Python prints it: `(4,)`, `(8, 4)`.
pub fn shape_text(shape: &[usize]) -> String {
    match shape {
        [n] => format!("({n},)"),
        _ => format!("({})", shape.iter().map(usize::to_string).collect::<Vec<_>>().join(", ")),
    }
}

/// A 1-D float64 vector of `len` entries named `what`, from a numpy array or a sequence of
/// numbers, into `out` (cleared first).
pub fn vector_into(value: &Bound<'_, PyAny>, what: &str, len: usize, out: &mut Vec<f64>) -> PyResult<()> {
    out.clear();
    if let Ok(a) = value.cast::<PyArrayDyn<f64>>() {
        if a.shape() != [len] {
            return Err(PyValueError::new_err(format!("{what} must have shape ({len},), got {}", shape_text(a.shape()))));
        }
        let r = a.readonly();
        match r.as_slice() {
            Ok(s) => out.extend_from_slice(s),
            Err(_) => out.extend(r.as_array().iter().copied()),
        }
        return Ok(());
    }
    if value.cast::<numpy::PyUntypedArray>().is_ok() {
        let v: Vec<f64> =
            value.call_method1("astype", ("float64",))?.extract::<Vec<f64>>().map_err(|_| shape_error(what, value, &[len]))?;
        out.extend(v);
    } else {
        let v: Vec<f64> = value.extract().map_err(|_| PyTypeError::new_err(format!("{what} must be a float64 array of shape ({len},)")))?;
        out.extend(v);
    }
    if out.len() != len {
        return Err(PyValueError::new_err(format!("{what} must have shape ({len},), got ({},)", out.len())));
    }
    Ok(())
}

/// [`vector_into`] into a new vector.
pub fn vector(value: &Bound<'_, PyAny>, what: &str, len: usize) -> PyResult<Vec<f64>> {
    let mut out = Vec::with_capacity(len);
    vector_into(value, what, len, &mut out)?;
    Ok(out)
}

/// A C-contiguous float64 matrix of shape `(rows, cols)` named `what`, row-major.
pub fn matrix(value: &Bound<'_, PyAny>, what: &str, rows: usize, cols: usize) -> PyResult<Vec<f64>> {
    let a = value
        .cast::<PyArrayDyn<f64>>()
        .map_err(|_| PyTypeError::new_err(format!("{what} must be a float64 array of shape ({rows}, {cols})")))?;
    if a.shape() != [rows, cols] {
        return Err(PyValueError::new_err(format!("{what} must have shape ({rows}, {cols}), got {}", shape_text(a.shape()))));
    }
    let r = a.readonly();
    Ok(match r.as_slice() {
        Ok(s) => s.to_vec(),
        Err(_) => r.as_array().iter().copied().collect(),
    })
}

/// A writable C-contiguous float64 array of exactly `shape`, for results written in place.
pub fn out_array<'py>(value: &Bound<'py, PyAny>, what: &str, shape: &[usize]) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
    let expected =
        format!("({})", shape.iter().map(|s| s.to_string()).collect::<Vec<_>>().join(", ") + if shape.len() == 1 { "," } else { "" });
    let a =
        value.cast::<PyArrayDyn<f64>>().map_err(|_| PyTypeError::new_err(format!("{what} must be a float64 array of shape {expected}")))?;
    if a.shape() != shape {
        return Err(PyValueError::new_err(format!("{what} must have shape {expected}, got {}", shape_text(a.shape()))));
    }
    if !a.is_c_contiguous() {
        return Err(PyValueError::new_err(format!("{what} must be C-contiguous")));
    }
    Ok(a.clone())
}

fn shape_error(what: &str, value: &Bound<'_, PyAny>, shape: &[usize]) -> PyErr {
    let got = value.getattr("shape").map(|s| s.to_string()).unwrap_or_else(|_| "?".into());
    PyValueError::new_err(format!("{what} must have shape {}, got {got}", shape_text(shape)))
}

/// A vector as a new numpy array.
pub fn array1<'py>(py: Python<'py>, v: &[f64]) -> Bound<'py, PyArray1<f64>> {
    PyArray1::from_slice(py, v)
}

/// A `rows × cols` matrix from `at(i, j)` as a new numpy array.
pub fn array2<'py>(py: Python<'py>, rows: usize, cols: usize, at: impl Fn(usize, usize) -> f64) -> Bound<'py, PyArray2<f64>> {
    Array2::from_shape_fn((rows, cols), |(i, j)| at(i, j)).into_pyarray(py)
}
