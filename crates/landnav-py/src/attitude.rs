//! Vectorised attitude conversions (rows of Euler angles, flattened 3x3 DCMs, quaternions as
//! w, x, y, z), for tests and for the Python layer.

use crate::conversion::{rows, to_rows};
use landnav_core::attitude as att;
use nalgebra::{Matrix3, Quaternion, UnitQuaternion, Vector3};
use numpy::{PyArray2, PyReadonlyArray2};
use pyo3::prelude::*;

fn map_rows<'py>(
    py: Python<'py>,
    a: PyReadonlyArray2<'py, f64>,
    cols_in: usize,
    cols_out: usize,
    what: &str,
    f: impl Fn(&[f64], &mut [f64]),
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let src = rows(&a, cols_in, what)?;
    let mut out = vec![0.0; src.len() / cols_in * cols_out];
    for (i, o) in src
        .chunks_exact(cols_in)
        .zip(out.chunks_exact_mut(cols_out))
    {
        f(i, o);
    }
    to_rows(py, out, cols_out)
}

fn dcm(v: &[f64]) -> Matrix3<f64> {
    Matrix3::from_row_slice(v)
}

fn put_dcm(m: &Matrix3<f64>, o: &mut [f64]) {
    for r in 0..3 {
        for c in 0..3 {
            o[3 * r + c] = m[(r, c)];
        }
    }
}

fn quat(v: &[f64]) -> UnitQuaternion<f64> {
    UnitQuaternion::from_quaternion(Quaternion::new(v[0], v[1], v[2], v[3]))
}

fn put_quat(q: &UnitQuaternion<f64>, o: &mut [f64]) {
    o.copy_from_slice(&[q.w, q.i, q.j, q.k]);
}

/// (n, 3) roll, pitch, yaw (rad) -> (n, 9) row-major C_nb.
#[pyfunction]
pub fn dcm_from_euler<'py>(
    py: Python<'py>,
    rpy: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    map_rows(py, rpy, 3, 9, "rpy", |i, o| {
        put_dcm(&att::dcm_from_euler(&Vector3::from_column_slice(i)), o)
    })
}

/// (n, 9) row-major C_nb -> (n, 3) roll, pitch, yaw (rad).
#[pyfunction]
pub fn euler_from_dcm<'py>(
    py: Python<'py>,
    c_nb: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    map_rows(py, c_nb, 9, 3, "c_nb", |i, o| {
        o.copy_from_slice(att::euler_from_dcm(&dcm(i)).as_slice())
    })
}

/// (n, 9) row-major C_nb -> (n, 4) q_nb (w, x, y, z).
#[pyfunction]
pub fn quat_from_dcm<'py>(
    py: Python<'py>,
    c_nb: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    map_rows(py, c_nb, 9, 4, "c_nb", |i, o| {
        put_quat(&att::quat_from_dcm(&dcm(i)), o)
    })
}

/// (n, 4) q_nb (w, x, y, z) -> (n, 9) row-major C_nb.
#[pyfunction]
pub fn dcm_from_quat<'py>(
    py: Python<'py>,
    q_nb: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    map_rows(py, q_nb, 4, 9, "q_nb", |i, o| {
        put_dcm(&att::dcm_from_quat(&quat(i)), o)
    })
}

/// (n, 3) rotation vectors (rad) -> (n, 4) quaternions (w, x, y, z).
#[pyfunction]
pub fn quat_from_rotvec<'py>(
    py: Python<'py>,
    phi: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    map_rows(py, phi, 3, 4, "phi", |i, o| {
        put_quat(&att::quat_from_rotvec(&Vector3::from_column_slice(i)), o)
    })
}

/// (n, 4) quaternions (w, x, y, z) -> (n, 3) rotation vectors (rad).
#[pyfunction]
pub fn rotvec_from_quat<'py>(
    py: Python<'py>,
    q: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    map_rows(py, q, 4, 3, "q", |i, o| {
        o.copy_from_slice(att::rotvec_from_quat(&quat(i)).as_slice())
    })
}
