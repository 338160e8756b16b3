use crate::conversion::{c_order, to_rows};
use landnav_core::columns::Column;
use landnav_core::text::{self, Layout, Spec};
use numpy::{
    PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2, PyUntypedArrayMethods,
};
use pyo3::buffer::PyBuffer;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict};

/// The cores this process may use (its affinity and cgroup quota): what the core's text
/// threads count, and what a local cluster shares among its workers.
#[pyfunction]
pub fn usable_cores() -> usize {
    text::usable_cores()
}

/// `LANDNAV_THREADS` as the core reads it, the cap on its text threads; None when unset or
/// not a whole number of at least 1.
#[pyfunction]
pub fn text_thread_cap() -> Option<usize> {
    text::thread_cap()
}

/// The rows of `arrays` (each (n, k_i) float64, C-contiguous, the same n) side by side as
/// text, one format per column: ("f", n) is `%.nf`, ("e", n) is `%.ne`, ("g", n) is `%.ng`,
/// ("r", 0) the shortest round-trip digits, ("l", 0) the label of `labels` whose index the
/// value is; columns separated by `sep`, NaN written as `nan`, lines ended by `\n`. The arrays
/// are read in place: no table is assembled first.
#[pyfunction]
#[pyo3(signature = (arrays, specs, sep=' ', nan="nan", labels=Vec::new()))]
pub fn format_table<'py>(
    py: Python<'py>,
    arrays: Vec<PyReadonlyArray2<'py, f64>>,
    specs: Vec<(String, usize)>,
    sep: char,
    nan: &str,
    labels: Vec<String>,
) -> PyResult<Bound<'py, PyBytes>> {
    let specs: Vec<Spec> = specs
        .iter()
        .map(|(k, p)| match k.as_str() {
            "f" => Ok(Spec::Fixed(*p)),
            "e" => Ok(Spec::Exp(*p)),
            "g" => Ok(Spec::General(*p)),
            "r" => Ok(Spec::Shortest),
            "l" => Ok(Spec::Label),
            other => Err(PyValueError::new_err(format!(
                "format kind {other:?}: \"f\", \"e\", \"g\", \"r\" or \"l\""
            ))),
        })
        .collect::<PyResult<_>>()?;
    let rows = arrays.first().map_or(0, |a| a.shape()[0]);
    let mut columns = Vec::with_capacity(specs.len());
    for (i, a) in arrays.iter().enumerate() {
        let (n, k) = (a.shape()[0], a.shape()[1]);
        if n != rows {
            return Err(PyValueError::new_err(format!(
                "array {i}: {n} rows, the first has {rows}"
            )));
        }
        let flat = c_order(a, &format!("array {i}"))?;
        columns.extend((0..k).filter_map(|c| Column::new(flat, k, c)));
    }
    if columns.len() != specs.len() && rows > 0 {
        return Err(PyValueError::new_err(format!(
            "{} formats for {} columns",
            specs.len(),
            columns.len()
        )));
    }
    if rows == 0 {
        return Ok(PyBytes::new(py, b""));
    }
    let layout = Layout {
        sep,
        nan,
        labels: &labels,
    };
    let pieces = py
        .detach(|| text::format_pieces(&columns, &specs, &layout))
        .map_err(|(c, r)| {
            PyValueError::new_err(format!(
                "column {c}, row {r}: {} is not the index of one of the {} labels",
                columns[c].get(r),
                labels.len()
            ))
        })?;
    let len = pieces.iter().map(String::len).sum();
    // the pieces copied once, straight into the bytes object
    PyBytes::new_with(py, len, |buf| {
        let mut at = 0;
        for p in &pieces {
            buf[at..at + p.len()].copy_from_slice(p.as_bytes());
            at += p.len();
        }
        Ok(())
    })
}

/// A clean numeric table (width one of `widths`) as (values (n, k), 1-based line of each row),
/// or None for anything else: the caller's slow path names the bad line. `raw`: a read-only
/// buffer of bytes (`bytes`, or a file mapped read-only with `mmap`). `delimiter`: one byte
/// between fields (a CSV body) instead of blanks with `#` comments.
#[pyfunction]
#[pyo3(signature = (raw, widths, delimiter=None))]
#[allow(clippy::type_complexity)]
pub fn parse_table<'py>(
    py: Python<'py>,
    raw: PyBuffer<u8>,
    widths: Vec<usize>,
    delimiter: Option<u8>,
) -> PyResult<Option<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray1<u64>>)>> {
    // read-only and contiguous: nothing can change the bytes while the GIL is released
    if !raw.readonly() || !raw.is_c_contiguous() {
        return Err(PyValueError::new_err(
            "parse_table reads a read-only contiguous buffer (bytes or a read-only mmap)",
        ));
    }
    // SAFETY: the buffer is held (and so kept alive and unmoved) until `raw` drops at return,
    // it is read-only and contiguous, and u8 has no invalid values
    let bytes: &[u8] = match raw.len_bytes() {
        0 => &[],
        n => unsafe { std::slice::from_raw_parts(raw.buf_ptr() as *const u8, n) },
    };
    let sep = delimiter.map_or(text::Sep::Whitespace, text::Sep::Byte);
    match py.detach(|| text::parse_sep(bytes, &widths, sep)) {
        None => Ok(None),
        Some(t) => Ok(Some((
            to_rows(py, t.values, t.width)?,
            PyArray1::from_vec(py, t.lines),
        ))),
    }
}

/// The UBX messages in `data` (landnav_core::ubx_frames): a dict of arrays `start`, `class`,
/// `id`, `length` and the counts `other_bytes`, `bad_checksum`, `truncated`, `damaged_at`.
#[pyfunction]
pub fn ubx_frames<'py>(py: Python<'py>, data: &[u8]) -> PyResult<Bound<'py, PyDict>> {
    let f = py.detach(|| landnav_core::ubx_frames::scan(data));
    let d = PyDict::new(py);
    d.set_item("start", PyArray1::from_vec(py, f.start))?;
    d.set_item("class", PyArray1::from_vec(py, f.class))?;
    d.set_item("id", PyArray1::from_vec(py, f.id))?;
    d.set_item("length", PyArray1::from_vec(py, f.length))?;
    d.set_item("other_bytes", f.other_bytes)?;
    d.set_item("bad_checksum", f.bad_checksum)?;
    d.set_item("truncated", f.truncated)?;
    d.set_item("damaged_at", f.damaged_at)?;
    Ok(d)
}

/// ESF-MEAS messages decoded (landnav_core::ubx_frames::esf_meas): a dict of `tag_ms` (m,);
/// per sensor (`gyro`, `accel`) the triads of the messages holding all three axes as (n, 3)
/// raw values, `*_message` their message indices and `*_partial` the count of messages with
/// only some axes; `speed` (k, 2) and `tick` (k, 2) as (message index, field).
#[pyfunction]
pub fn esf_meas<'py>(
    py: Python<'py>,
    data: &[u8],
    start: PyReadonlyArray1<'py, u64>,
    length: PyReadonlyArray1<'py, u32>,
) -> PyResult<Bound<'py, PyDict>> {
    let (s, l) = (start.as_slice()?, length.as_slice()?);
    let e = py.detach(|| landnav_core::ubx_frames::esf_meas(data, s, l));
    let d = PyDict::new(py);
    d.set_item("tag_ms", PyArray1::from_vec(py, e.tag_ms))?;
    for (name, t) in [("gyro", e.gyro), ("accel", e.accel)] {
        let m = t.message.len();
        let xyz: Vec<f64> = t.xyz.iter().flatten().map(|&v| v as f64).collect();
        d.set_item(format!("{name}_message"), PyArray1::from_vec(py, t.message))?;
        d.set_item(name, PyArray1::from_vec(py, xyz).reshape([m, 3])?)?;
        d.set_item(format!("{name}_partial"), t.partial)?;
    }
    let pairs = |v: Vec<(u32, i64)>| {
        let k = v.len();
        PyArray1::from_vec(
            py,
            v.into_iter()
                .flat_map(|(i, x)| [i as i64, x])
                .collect::<Vec<i64>>(),
        )
        .reshape([k, 2])
    };
    d.set_item(
        "speed",
        pairs(e.speed.into_iter().map(|(i, x)| (i, x as i64)).collect())?,
    )?;
    d.set_item(
        "tick",
        pairs(e.tick.into_iter().map(|(i, x)| (i, x as i64)).collect())?,
    )?;
    Ok(d)
}
