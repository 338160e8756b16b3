use crate::conversion::{rows, to_rows};
use landnav_core::text::{self, Spec};
use numpy::{PyArray1, PyArray2, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;

/// Rows of a (n, k) float64 array as text, one format per column: ("f", n) is `%.nf`,
/// ("e", n) is `%.ne`, ("r", 0) the shortest round-trip e-notation; columns separated by a
/// space, lines ended by `\n`.
#[pyfunction]
pub fn format_table<'py>(
    py: Python<'py>,
    values: PyReadonlyArray2<'py, f64>,
    specs: Vec<(String, usize)>,
) -> PyResult<Bound<'py, PyBytes>> {
    let specs: Vec<Spec> = specs
        .iter()
        .map(|(k, p)| match k.as_str() {
            "f" => Ok(Spec::Fixed(*p)),
            "e" => Ok(Spec::Exp(*p)),
            "r" => Ok(Spec::Shortest),
            other => Err(PyValueError::new_err(format!(
                "format kind {other:?}: \"f\" or \"e\""
            ))),
        })
        .collect::<PyResult<_>>()?;
    if values.shape()[0] > 0 && values.shape()[1] != specs.len() {
        return Err(PyValueError::new_err(format!(
            "{} formats for {} columns",
            specs.len(),
            values.shape()[1]
        )));
    }
    let flat = rows(&values, specs.len(), "values")?;
    let s = py.detach(|| text::format(flat, &specs));
    Ok(PyBytes::new(py, s.as_bytes()))
}

/// A clean numeric table (width one of `widths`) as (values (n, k), 1-based line of each row),
/// or None for anything else: the caller's slow path names the bad line.
#[pyfunction]
#[allow(clippy::type_complexity)]
pub fn parse_table<'py>(
    py: Python<'py>,
    raw: &[u8],
    widths: Vec<usize>,
) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<u64>>)>> {
    match py.detach(|| text::parse(raw, &widths)) {
        None => Ok(None),
        Some(t) => Ok(Some((
            to_rows(py, t.values, t.width)?,
            PyArray1::from_vec(py, t.lines),
        ))),
    }
}
