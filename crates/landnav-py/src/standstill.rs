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
