//! The solution at any time (landnav_core::poses) for whole arrays of output times.

use crate::conversion::{rows, to_rows, vector};
use landnav_core::poses::{self, Column, Row, Rows, WIDTH};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

fn flat(rows: Vec<Row>) -> Vec<f64> {
    rows.into_iter().flatten().collect()
}

fn table<'a>(a: &'a PyReadonlyArray2<'_, f64>, offset: usize, what: &str) -> PyResult<Rows<'a>> {
    let cols = a.shape()[1];
    let flat = rows(a, cols, what)?;
    Rows::spanning(flat, cols, offset, WIDTH).ok_or_else(|| {
        PyValueError::new_err(format!(
            "{what}: {cols} columns, need {WIDTH} from column {offset}"
        ))
    })
}

/// (forward (n, 9), smoothed (n, 9), epoch interval k (n,), weight in it (n,)) at `t`;
/// `nominal` is the run's nominal table (time, then the 9 states), read in place.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn poses_at<'py>(
    py: Python<'py>,
    t: PyReadonlyArray1<'py, f64>,
    epoch_t: PyReadonlyArray1<'py, f64>,
    posterior: PyReadonlyArray2<'py, f64>,
    smoothed: PyReadonlyArray2<'py, f64>,
    nominal: PyReadonlyArray2<'py, f64>,
) -> PyResult<(
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<u64>>,
    Bound<'py, PyArray1<f64>>,
)> {
    let (t, ep) = (vector(&t, "t")?, vector(&epoch_t, "epoch_t")?);
    let (post, smo) = (
        table(&posterior, 0, "posterior")?,
        table(&smoothed, 0, "smoothed")?,
    );
    let nom = table(&nominal, 1, "nominal")?;
    let cols = nominal.shape()[1];
    let nt = Column::new(rows(&nominal, cols, "nominal")?, cols, 0)
        .ok_or_else(|| PyValueError::new_err("nominal: no time column"))?;
    let p = py
        .detach(|| poses::at_times(t, ep, post, smo, nt, nom))
        .map_err(PyValueError::new_err)?;
    let epoch: Vec<u64> = p.epoch.iter().map(|&k| k as u64).collect();
    Ok((
        to_rows(py, flat(p.forward), WIDTH)?,
        to_rows(py, flat(p.smoothed), WIDTH)?,
        PyArray1::from_vec(py, epoch),
        PyArray1::from_vec(py, p.weight),
    ))
}
