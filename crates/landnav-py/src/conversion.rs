//! numpy <-> Rust slice helpers shared by the exposed functions.

use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// A contiguous (n, cols) float64 array as a flat slice, or a ValueError naming `what`.
pub fn rows<'a>(a: &'a PyReadonlyArray2<'_, f64>, cols: usize, what: &str) -> PyResult<&'a [f64]> {
    if a.shape()[1] != cols {
        return Err(PyValueError::new_err(format!(
            "{what}: expected shape (n, {cols}), got {:?}",
            a.shape()
        )));
    }
    c_order(a, what)
}

/// A 2-D array's values row after row. `as_slice` alone takes a Fortran-ordered array too (its
/// values column after column: `np.array([x, y, z]).T` is one), which read as rows is garbage.
pub fn c_order<'a>(a: &'a PyReadonlyArray2<'_, f64>, what: &str) -> PyResult<&'a [f64]> {
    let refuse = || {
        PyValueError::new_err(format!(
            "{what}: array must be C-contiguous (np.ascontiguousarray)"
        ))
    };
    if !a.is_c_contiguous() {
        return Err(refuse());
    }
    a.as_slice().map_err(|_| refuse())
}

/// A contiguous 1-D array (float64, bool...) as a slice, or a ValueError naming `what`.
pub fn vector<'a, T: numpy::Element>(
    a: &'a PyReadonlyArray1<'_, T>,
    what: &str,
) -> PyResult<&'a [T]> {
    a.as_slice()
        .map_err(|_| PyValueError::new_err(format!("{what}: array must be contiguous")))
}

/// A flat vector as a new (n, cols) array.
pub fn to_rows<'py>(
    py: Python<'py>,
    v: Vec<f64>,
    cols: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let n = v.len() / cols;
    PyArray1::from_vec(py, v).reshape([n, cols])
}
