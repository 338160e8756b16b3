//! PyO3 binding of landnav-core: numpy arrays in, numpy arrays out, whole runs per call.
//! No algorithms live here; the numerical work is released from the GIL.

mod attitude;
mod conversion;
mod earth;
mod integration;
mod mechanization;
mod poses;
mod standstill;
mod text;

use landnav_core::error_state::{BLOCKS, N};
use landnav_core::measurements::Kind;
use pyo3::prelude::*;

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    // the layouts Python slices by: defined here once, never mirrored by hand
    m.add(
        "UPDATE_KINDS",
        Kind::ALL.iter().map(|k| k.name()).collect::<Vec<_>>(),
    )?;
    m.add("STATE_BLOCKS", BLOCKS.to_vec())?;
    m.add("N_STATES", N)?;
    m.add("OUTPUT_ROW", integration::ROW_BLOCKS.to_vec())?;
    m.add("UPDATE_COLUMNS", integration::UPDATE_COLUMNS.to_vec())?;
    m.add("SATELLITE_COLUMNS", integration::SATELLITE_COLUMNS.to_vec())?;
    // values per packed smoother record (landnav_core::smoother::Store)
    m.add(
        "SMOOTHER_RECORD",
        landnav_core::smoother::Store::<N>::new(landnav_core::error_state::DENSE, 0).stride(),
    )?;
    m.add_function(wrap_pyfunction!(mechanization::mechanize, m)?)?;
    m.add_function(wrap_pyfunction!(integration::integrate, m)?)?;
    m.add_function(wrap_pyfunction!(integration::smooth_chunk, m)?)?;
    m.add_class::<integration::ForwardPass>()?;
    m.add_class::<integration::SmootherCarry>()?;
    m.add_function(wrap_pyfunction!(earth::normal_gravity, m)?)?;
    m.add_function(wrap_pyfunction!(earth::radii, m)?)?;
    m.add_function(wrap_pyfunction!(earth::overlapping_avar, m)?)?;
    m.add_function(wrap_pyfunction!(attitude::dcm_from_euler, m)?)?;
    m.add_function(wrap_pyfunction!(attitude::euler_from_dcm, m)?)?;
    m.add_function(wrap_pyfunction!(attitude::quat_from_dcm, m)?)?;
    m.add_function(wrap_pyfunction!(attitude::dcm_from_quat, m)?)?;
    m.add_function(wrap_pyfunction!(attitude::quat_from_rotvec, m)?)?;
    m.add_function(wrap_pyfunction!(attitude::rotvec_from_quat, m)?)?;
    m.add_function(wrap_pyfunction!(poses::poses_at, m)?)?;
    m.add_function(wrap_pyfunction!(standstill::still_mask, m)?)?;
    m.add_function(wrap_pyfunction!(standstill::fix_veto, m)?)?;
    m.add_function(wrap_pyfunction!(text::format_table, m)?)?;
    m.add_function(wrap_pyfunction!(text::usable_cores, m)?)?;
    m.add_function(wrap_pyfunction!(text::text_thread_cap, m)?)?;
    m.add_function(wrap_pyfunction!(text::parse_table, m)?)?;
    m.add_function(wrap_pyfunction!(text::ubx_frames, m)?)?;
    m.add_function(wrap_pyfunction!(text::esf_meas, m)?)?;
    Ok(())
}
