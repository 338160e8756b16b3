//! Binding of the GNSS/INS run: arrays and a settings dict in, a dict of arrays out.

use crate::conversion::{rows, vector};
use landnav_core::attitude::{dcm_from_euler, quat_from_euler};
use landnav_core::error_state::{ErrVec, ImuNoise, N};
use landnav_core::integration::{run, Config, Epoch, Init, Inputs, NOMINAL_COLS};
use landnav_core::mechanization::{ImuIncrement, NavState};
use nalgebra::Vector3;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::{PyKeyError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

fn get<'py, T: FromPyObjectOwned<'py>>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<T> {
    let item = d
        .get_item(key)?
        .ok_or_else(|| PyKeyError::new_err(format!("settings lack {key:?}")))?;
    item.extract::<T>()
        .map_err(|_| PyValueError::new_err(format!("setting {key:?}: wrong type")))
}

fn vec3<'py>(d: &Bound<'py, PyDict>, key: &str) -> PyResult<Vector3<f64>> {
    let v: Vec<f64> = get(d, key)?;
    if v.len() != 3 {
        return Err(PyValueError::new_err(format!(
            "setting {key:?}: expected 3 values"
        )));
    }
    Ok(Vector3::new(v[0], v[1], v[2]))
}

/// Width of an output row: time, 9 states, 21 stds, 12 IMU errors.
const ROW: usize = 1 + 9 + N + 12;

/// The blocks of an output row (name, first column, end column), exported to Python.
pub const ROW_BLOCKS: [(&str, usize, usize); 4] = [
    ("time_s", 0, 1),
    ("state", 1, 10),
    ("std", 10, 10 + N),
    ("imu_errors", 10 + N, ROW),
];

/// The columns of an updates row, exported to Python.
pub const UPDATE_COLUMNS: [&str; 9] = [
    "time_s",
    "kind",
    "dim",
    "innovation_1",
    "innovation_2",
    "innovation_3",
    "nis",
    "accepted",
    "forced",
];

fn epochs<'py>(py: Python<'py>, e: &[Epoch]) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut v = Vec::with_capacity(e.len() * ROW);
    for r in e {
        v.push(r.time_s);
        v.extend_from_slice(&r.state);
        v.extend_from_slice(&r.std);
        v.extend_from_slice(&r.imu_errors);
    }
    PyArray1::from_vec(py, v).reshape([e.len(), ROW])
}

/// The loosely coupled GNSS/INS filter and RTS smoother over a whole run. See `_core.pyi`.
#[pyfunction]
#[pyo3(signature = (settings, init, imu_t, dtheta_b, dv_b, stationary, gnss_t, gnss_llh, gnss_std,
                    gnss_vel=None, gnss_vel_std=None, odo_t=None, odo_speed=None, tilt_t=None,
                    tilt_rp=None, tilt_std=None, prev=None))]
#[allow(clippy::too_many_arguments)]
pub fn integrate<'py>(
    py: Python<'py>,
    settings: &Bound<'py, PyDict>,
    init: &Bound<'py, PyDict>,
    imu_t: PyReadonlyArray1<'py, f64>,
    dtheta_b: PyReadonlyArray2<'py, f64>,
    dv_b: PyReadonlyArray2<'py, f64>,
    stationary: PyReadonlyArray1<'py, bool>,
    gnss_t: PyReadonlyArray1<'py, f64>,
    gnss_llh: PyReadonlyArray2<'py, f64>,
    gnss_std: PyReadonlyArray2<'py, f64>,
    gnss_vel: Option<PyReadonlyArray2<'py, f64>>,
    gnss_vel_std: Option<PyReadonlyArray2<'py, f64>>,
    odo_t: Option<PyReadonlyArray1<'py, f64>>,
    odo_speed: Option<PyReadonlyArray1<'py, f64>>,
    tilt_t: Option<PyReadonlyArray1<'py, f64>>,
    tilt_rp: Option<PyReadonlyArray2<'py, f64>>,
    tilt_std: Option<PyReadonlyArray2<'py, f64>>,
    prev: Option<PyReadonlyArray1<'py, f64>>,
) -> PyResult<Bound<'py, PyDict>> {
    let gate: Vec<f64> = get(settings, "gate")?;
    if gate.len() != 4 {
        return Err(PyValueError::new_err(
            "setting \"gate\": expected 4 values (index 0 unused)",
        ));
    }
    let mount = vec3(settings, "mounting_rpy_rad")?;
    let cfg = Config {
        cov_dt_s: get(settings, "cov_dt_s")?,
        noise: ImuNoise {
            arw: vec3(settings, "arw")?,
            vrw: vec3(settings, "vrw")?,
            gb_std: vec3(settings, "gb_std")?,
            ab_std: vec3(settings, "ab_std")?,
            gs_std: vec3(settings, "gs_std")?,
            as_std: vec3(settings, "as_std")?,
            corr_time_s: get(settings, "corr_time_s")?,
            tilt_arw: get(settings, "tilt_arw")?,
        },
        gnss_lever_b: vec3(settings, "gnss_lever_b")?,
        use_gnss_velocity: get(settings, "use_gnss_velocity")?,
        // the mounting angles rotate vehicle axes into body axes: C_vb = C_bv^T
        c_vb: dcm_from_euler(&mount).transpose(),
        vehicle_lever_b: vec3(settings, "vehicle_lever_b")?,
        use_nhc: get(settings, "use_nhc")?,
        nhc_std_m_s: get(settings, "nhc_std")?,
        nhc_vertical_std_m_s: get(settings, "nhc_vertical_std")?,
        use_zupt: get(settings, "use_zupt")?,
        zupt_std_m_s: get(settings, "zupt_std")?,
        zaru_std_rad_s: vec3(settings, "zaru_std")?,
        zupt_speed_max_m_s: get(settings, "zupt_speed_max")?,
        odometer_scale: get(settings, "odometer_scale")?,
        odometer_std_m_s: get(settings, "odometer_std")?,
        gate: [gate[0], gate[1], gate[2], gate[3]],
        divergence_sigma: get(settings, "divergence_sigma")?,
        divergence_s: get(settings, "divergence_s")?,
        gnss_reject_limit: get(settings, "gnss_reject_limit")?,
        check_spd: get(settings, "check_spd")?,
        nominal_output: get(settings, "nominal_output")?,
        tilt_moving: get(settings, "tilt_moving")?,
    };
    let st: Vec<f64> = get(init, "state")?;
    let errs: Vec<f64> = get(init, "imu_errors")?;
    let std: Vec<f64> = get(init, "std")?;
    if st.len() != 9 || errs.len() != 12 || std.len() != N {
        return Err(PyValueError::new_err(
            "init: state needs 9 values, imu_errors 12, std 21",
        ));
    }
    let v3 = |a: &[f64], i: usize| Vector3::new(a[i], a[i + 1], a[i + 2]);
    let init = Init {
        time_s: get(init, "time_s")?,
        state: NavState {
            lat_rad: st[0],
            lon_rad: st[1],
            height_m: st[2],
            v_n: v3(&st, 3),
            q_nb: quat_from_euler(&v3(&st, 6)),
        },
        imu_errors: [v3(&errs, 0), v3(&errs, 3), v3(&errs, 6), v3(&errs, 9)],
        std: ErrVec::from_column_slice(&std),
    };
    let prev = match &prev {
        Some(p) => {
            let p = vector(p, "prev")?;
            if p.len() != 7 {
                return Err(PyValueError::new_err(
                    "prev: expected dtheta (3), dv (3), dt",
                ));
            }
            Some(ImuIncrement {
                dtheta_b: v3(p, 0),
                dv_b: v3(p, 3),
                dt_s: p[6],
            })
        }
        None => None,
    };
    let stationary = stationary
        .as_slice()
        .map_err(|_| PyValueError::new_err("stationary must be contiguous"))?;
    let (vel, vel_std) = match (&gnss_vel, &gnss_vel_std) {
        (Some(a), Some(b)) => (
            Some(rows(a, 3, "gnss_vel")?),
            Some(rows(b, 3, "gnss_vel_std")?),
        ),
        (None, None) => (None, None),
        _ => {
            return Err(PyValueError::new_err(
                "give gnss_vel and gnss_vel_std together",
            ))
        }
    };
    let (ot, os) = match (&odo_t, &odo_speed) {
        (Some(a), Some(b)) => (vector(a, "odo_t")?, vector(b, "odo_speed")?),
        (None, None) => (&[][..], &[][..]),
        _ => return Err(PyValueError::new_err("give odo_t and odo_speed together")),
    };
    let (tt, trp, tstd) = match (&tilt_t, &tilt_rp, &tilt_std) {
        (Some(a), Some(b), Some(c)) => (
            vector(a, "tilt_t")?,
            rows(b, 2, "tilt_rp")?,
            rows(c, 2, "tilt_std")?,
        ),
        (None, None, None) => (&[][..], &[][..], &[][..]),
        _ => {
            return Err(PyValueError::new_err(
                "give tilt_t, tilt_rp and tilt_std together",
            ))
        }
    };
    let inputs = Inputs {
        imu_t: vector(&imu_t, "imu_t")?,
        dtheta: rows(&dtheta_b, 3, "dtheta_b")?,
        dv: rows(&dv_b, 3, "dv_b")?,
        prev,
        stationary,
        gnss_t: vector(&gnss_t, "gnss_t")?,
        gnss_llh: rows(&gnss_llh, 3, "gnss_llh")?,
        gnss_std: rows(&gnss_std, 3, "gnss_std")?,
        gnss_vel: vel.zip(vel_std),
        odo_t: ot,
        odo_speed: os,
        tilt_t: tt,
        tilt_rp: trp,
        tilt_std: tstd,
    };
    let out = py
        .detach(|| run(&cfg, &init, &inputs))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("forward", epochs(py, &out.forward)?)?;
    d.set_item("smoothed", epochs(py, &out.smoothed)?)?;
    let mut u = Vec::with_capacity(out.updates.len() * UPDATE_COLUMNS.len());
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    for r in &out.updates {
        u.extend_from_slice(&[
            r.time_s,
            r.kind as u8 as f64,
            r.dim as f64,
            r.z[0],
            r.z[1],
            r.z[2],
            r.nis,
            flag(r.accepted),
            flag(r.forced),
        ]);
    }
    d.set_item(
        "updates",
        PyArray1::from_vec(py, u).reshape([out.updates.len(), UPDATE_COLUMNS.len()])?,
    )?;
    let tm = PyDict::new(py);
    tm.set_item("total_s", out.timing.total)?;
    tm.set_item("propagation_s", out.timing.propagation)?;
    tm.set_item("updates_s", out.timing.updates)?;
    tm.set_item("smoothing_s", out.timing.smoothing)?;
    tm.set_item(
        "mechanization_and_rest_s",
        out.timing.total - out.timing.propagation - out.timing.updates - out.timing.smoothing,
    )?;
    d.set_item("timing", tm)?;
    d.set_item("gnss_outside", out.gnss_outside)?;
    let rows = out.nominal.len() / NOMINAL_COLS;
    d.set_item(
        "nominal",
        PyArray1::from_vec(py, out.nominal).reshape([rows, NOMINAL_COLS])?,
    )?;
    Ok(d)
}
