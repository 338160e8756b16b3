use crate::conversion::{rows, vector};
use numpy::{PyArray1, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// The IMU half of the standstill detector (`landnav_core::standstill::still_mask`):
/// `dtheta_b`, `dv_b` (n, 3), `dt` (n,), the window `w` in samples. Released from the GIL.
#[pyfunction]
pub fn still_mask<'py>(
    py: Python<'py>,
    dtheta_b: PyReadonlyArray2<'py, f64>,
    dv_b: PyReadonlyArray2<'py, f64>,
    dt: PyReadonlyArray1<'py, f64>,
    w: usize,
    accel_std_max: f64,
    gyro_max: f64,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let (th, dv, dt) = (
        rows(&dtheta_b, 3, "dtheta_b")?,
        rows(&dv_b, 3, "dv_b")?,
        vector(&dt, "dt")?,
    );
    if th.len() != 3 * dt.len() || dv.len() != 3 * dt.len() || w < 2 {
        return Err(PyValueError::new_err(
            "still_mask: dtheta_b, dv_b and dt differ in length, or the window is under 2 samples",
        ));
    }
    let m =
        py.detach(|| landnav_core::standstill::still_mask(th, dv, dt, w, accel_std_max, gyro_max));
    Ok(PyArray1::from_vec(py, m))
}

/// The GNSS half of the standstill detector (`landnav_core::standstill::fix_veto`): per time of
/// `t`, whether its nearest fix of `fix_t` (ascending, two or more) is within `tol` and `moving`.
#[pyfunction]
pub fn fix_veto<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    fix_t: PyReadonlyArray1<'py, f64>,
    moving: PyReadonlyArray1<'py, bool>,
    tol: f64,
) -> PyResult<Bound<'py, PyArray1<bool>>> {
    let (t, fix_t, moving) = (
        vector(&t, "t")?,
        vector(&fix_t, "fix_t")?,
        vector(&moving, "moving")?,
    );
    if fix_t.len() < 2 || moving.len() != fix_t.len() {
        return Err(PyValueError::new_err(
            "fix_veto: fewer than two fixes, or moving and fix_t differ in length",
        ));
    }
    let v = py.detach(|| landnav_core::standstill::fix_veto(t, fix_t, moving, tol));
    Ok(PyArray1::from_vec(py, v))
}
