//! Binding of the GNSS/INS run: arrays and a settings dict in, a dict of arrays out.

use crate::conversion::{c_order, rows, to_rows, vector};
use landnav_core::attitude::{dcm_from_euler, quat_from_euler};
use landnav_core::error_state::{ClockNoise, ErrVec, ImuNoise, N, SYSTEMS};
use landnav_core::integration::{
    run, smooth_chunk as core_smooth_chunk, Aiding, Config, Epoch, Forward, ImuChunk, Init, Inputs,
    RawAiding, Timing, UpdateRecord, CLOCK_COLS, NOMINAL_COLS,
};
use landnav_core::measurements::satellite::Satellite;
use landnav_core::mechanization::{ImuIncrement, NavState};
use landnav_core::smoother::Carry;
use landnav_core::tight::{ClockInit, SatBias};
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

/// A setting that may be absent (those of the tightly coupled filter only).
fn get_or<'py, T: FromPyObjectOwned<'py>>(
    d: &Bound<'py, PyDict>,
    key: &str,
    default: T,
) -> PyResult<T> {
    match d.get_item(key)? {
        None => Ok(default),
        Some(_) => get(d, key),
    }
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

/// The columns of a satellite row of the tightly coupled filter, exported to Python.
pub const SATELLITE_COLUMNS: [&str; 13] = [
    "system",
    "satellite",
    "x_m",
    "y_m",
    "z_m",
    "vx_m_s",
    "vy_m_s",
    "vz_m_s",
    "range_m",
    "range_var_m2",
    "rate_m_s",
    "rate_var",
    "range_slow_var_m2",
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

fn engine_config(settings: &Bound<'_, PyDict>) -> PyResult<Config> {
    let gate: Vec<f64> = get(settings, "gate")?;
    if gate.len() != 4 {
        return Err(PyValueError::new_err(
            "setting \"gate\": expected 4 values (index 0 unused)",
        ));
    }
    let mount = vec3(settings, "mounting_rpy_rad")?;
    Ok(Config {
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
        clock: {
            let d = ClockNoise::default();
            ClockNoise {
                bias_psd: get_or(settings, "clock_bias_psd", d.bias_psd)?,
                drift_psd: get_or(settings, "clock_drift_psd", d.drift_psd)?,
                isb_psd: get_or(settings, "clock_isb_psd", d.isb_psd)?,
            }
        },
        sat_bias: {
            let d = SatBias::default();
            SatBias {
                on: get_or(settings, "sat_bias", d.on)?,
                corr_time_s: get_or(settings, "sat_bias_corr_s", d.corr_time_s)?,
                code_corr_time_s: get_or(settings, "code_corr_s", d.code_corr_time_s)?,
            }
        },
        clock_init: {
            let d = ClockInit::default();
            ClockInit {
                bias_std_m: get_or(settings, "clock_init_std", d.bias_std_m)?,
                drift_std_m_s: get_or(settings, "clock_drift_init_std", d.drift_std_m_s)?,
                reset_m: get_or(settings, "clock_reset", d.reset_m)?,
            }
        },
    })
}

/// The satellites per GNSS epoch, from `offsets` (one more than the epochs) and rows of
/// `SATELLITE_COLUMNS`.
fn satellites(
    offsets: &PyReadonlyArray1<'_, i64>,
    table: &PyReadonlyArray2<'_, f64>,
) -> PyResult<(Vec<usize>, Vec<Satellite>)> {
    let off = offsets
        .as_slice()
        .map_err(|_| PyValueError::new_err("satellite offsets must be contiguous"))?;
    if off.iter().any(|&o| o < 0) {
        return Err(PyValueError::new_err(
            "satellite offsets must not be negative",
        ));
    }
    let flat = rows(table, SATELLITE_COLUMNS.len(), "satellites")?;
    let mut sats = Vec::with_capacity(flat.len() / SATELLITE_COLUMNS.len());
    for r in flat.chunks_exact(SATELLITE_COLUMNS.len()) {
        let system = r[0] as usize;
        if !(r[0] >= 0.0 && system < SYSTEMS && r[0] == system as f64 && r[1] >= 0.0) {
            return Err(PyValueError::new_err(format!(
                "satellite row: system {} (0 GPS, 1 GLONASS, 2 Galileo, 3 BeiDou) or number {} out of range",
                r[0], r[1]
            )));
        }
        sats.push(Satellite {
            system,
            id: r[1] as u32,
            pos_e: Vector3::new(r[2], r[3], r[4]),
            vel_e: Vector3::new(r[5], r[6], r[7]),
            range_m: r[8],
            range_var_m2: r[9],
            rate_m_s: r[10],
            rate_var: r[11],
            slow_var_m2: r[12],
        });
    }
    Ok((off.iter().map(|&o| o as usize).collect(), sats))
}

fn engine_init(init: &Bound<'_, PyDict>) -> PyResult<Init> {
    let st: Vec<f64> = get(init, "state")?;
    let errs: Vec<f64> = get(init, "imu_errors")?;
    let std: Vec<f64> = get(init, "std")?;
    if st.len() != 9 || errs.len() != 12 || std.len() != N {
        return Err(PyValueError::new_err(
            "init: state needs 9 values, imu_errors 12, std 21",
        ));
    }
    let v3 = |a: &[f64], i: usize| Vector3::new(a[i], a[i + 1], a[i + 2]);
    Ok(Init {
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
    })
}

fn increment(p: &PyReadonlyArray1<'_, f64>) -> PyResult<ImuIncrement> {
    let p = vector(p, "prev")?;
    if p.len() != 7 {
        return Err(PyValueError::new_err(
            "prev: expected dtheta (3), dv (3), dt",
        ));
    }
    Ok(ImuIncrement {
        dtheta_b: Vector3::new(p[0], p[1], p[2]),
        dv_b: Vector3::new(p[3], p[4], p[5]),
        dt_s: p[6],
    })
}

/// The aiding arrays, copied (they are small beside the IMU's, and a forward pass fed in
/// chunks keeps them between calls).
struct OwnedAiding {
    gnss: [Vec<f64>; 3],
    vel: Option<[Vec<f64>; 2]>,
    odo: [Vec<f64>; 2],
    tilt: [Vec<f64>; 3],
    raw: Option<(Vec<usize>, Vec<Satellite>)>,
}

impl OwnedAiding {
    fn view(&self) -> Aiding<'_> {
        Aiding {
            gnss_t: &self.gnss[0],
            gnss_llh: &self.gnss[1],
            gnss_std: &self.gnss[2],
            gnss_vel: self.vel.as_ref().map(|[v, s]| (&v[..], &s[..])),
            odo_t: &self.odo[0],
            odo_speed: &self.odo[1],
            tilt_t: &self.tilt[0],
            tilt_rp: &self.tilt[1],
            tilt_std: &self.tilt[2],
            raw: self.raw.as_ref().map(|(o, s)| RawAiding {
                offsets: o,
                satellites: s,
            }),
        }
    }
}

type Opt1<'py> = Option<PyReadonlyArray1<'py, f64>>;
type Opt2<'py> = Option<PyReadonlyArray2<'py, f64>>;

#[allow(clippy::too_many_arguments)]
fn owned_aiding(
    gnss_t: &PyReadonlyArray1<'_, f64>,
    gnss_llh: &PyReadonlyArray2<'_, f64>,
    gnss_std: &PyReadonlyArray2<'_, f64>,
    gnss_vel: &Opt2<'_>,
    gnss_vel_std: &Opt2<'_>,
    odo_t: &Opt1<'_>,
    odo_speed: &Opt1<'_>,
    tilt_t: &Opt1<'_>,
    tilt_rp: &Opt2<'_>,
    tilt_std: &Opt2<'_>,
) -> PyResult<OwnedAiding> {
    let vel = match (gnss_vel, gnss_vel_std) {
        (Some(a), Some(b)) => Some([
            rows(a, 3, "gnss_vel")?.to_vec(),
            rows(b, 3, "gnss_vel_std")?.to_vec(),
        ]),
        (None, None) => None,
        _ => {
            return Err(PyValueError::new_err(
                "give gnss_vel and gnss_vel_std together",
            ))
        }
    };
    let odo = match (odo_t, odo_speed) {
        (Some(a), Some(b)) => [
            vector(a, "odo_t")?.to_vec(),
            vector(b, "odo_speed")?.to_vec(),
        ],
        (None, None) => [vec![], vec![]],
        _ => return Err(PyValueError::new_err("give odo_t and odo_speed together")),
    };
    let tilt = match (tilt_t, tilt_rp, tilt_std) {
        (Some(a), Some(b), Some(c)) => [
            vector(a, "tilt_t")?.to_vec(),
            rows(b, 2, "tilt_rp")?.to_vec(),
            rows(c, 2, "tilt_std")?.to_vec(),
        ],
        (None, None, None) => [vec![], vec![], vec![]],
        _ => {
            return Err(PyValueError::new_err(
                "give tilt_t, tilt_rp and tilt_std together",
            ))
        }
    };
    Ok(OwnedAiding {
        gnss: [
            vector(gnss_t, "gnss_t")?.to_vec(),
            rows(gnss_llh, 3, "gnss_llh")?.to_vec(),
            rows(gnss_std, 3, "gnss_std")?.to_vec(),
        ],
        vel,
        odo,
        tilt,
        raw: None,
    })
}

fn updates_array<'py>(
    py: Python<'py>,
    updates: &[UpdateRecord],
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let mut u = Vec::with_capacity(updates.len() * UPDATE_COLUMNS.len());
    let flag = |b: bool| if b { 1.0 } else { 0.0 };
    for r in updates {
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
    to_rows(py, u, UPDATE_COLUMNS.len())
}

fn timing_dict<'py>(py: Python<'py>, t: &Timing) -> PyResult<Bound<'py, PyDict>> {
    let tm = PyDict::new(py);
    tm.set_item("total_s", t.total)?;
    tm.set_item("propagation_s", t.propagation)?;
    tm.set_item("updates_s", t.updates)?;
    tm.set_item("smoothing_s", t.smoothing)?;
    tm.set_item(
        "mechanization_and_rest_s",
        t.total - t.propagation - t.updates - t.smoothing,
    )?;
    Ok(tm)
}

fn imu_chunk<'a>(
    imu_t: &'a PyReadonlyArray1<'_, f64>,
    dtheta_b: &'a PyReadonlyArray2<'_, f64>,
    dv_b: &'a PyReadonlyArray2<'_, f64>,
    stationary: &'a PyReadonlyArray1<'_, bool>,
) -> PyResult<ImuChunk<'a>> {
    Ok(ImuChunk {
        imu_t: vector(imu_t, "imu_t")?,
        dtheta: rows(dtheta_b, 3, "dtheta_b")?,
        dv: rows(dv_b, 3, "dv_b")?,
        stationary: stationary
            .as_slice()
            .map_err(|_| PyValueError::new_err("stationary must be contiguous"))?,
    })
}

/// The loosely coupled GNSS/INS filter and RTS smoother over a whole run. See `_core.pyi`.
#[pyfunction]
#[pyo3(signature = (settings, init, imu_t, dtheta_b, dv_b, stationary, gnss_t, gnss_llh, gnss_std,
                    gnss_vel=None, gnss_vel_std=None, odo_t=None, odo_speed=None, tilt_t=None,
                    tilt_rp=None, tilt_std=None, prev=None, satellite_offsets=None,
                    satellites=None))]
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
    gnss_vel: Opt2<'py>,
    gnss_vel_std: Opt2<'py>,
    odo_t: Opt1<'py>,
    odo_speed: Opt1<'py>,
    tilt_t: Opt1<'py>,
    tilt_rp: Opt2<'py>,
    tilt_std: Opt2<'py>,
    prev: Opt1<'py>,
    satellite_offsets: Option<PyReadonlyArray1<'py, i64>>,
    satellites: Opt2<'py>,
) -> PyResult<Bound<'py, PyDict>> {
    let cfg = engine_config(settings)?;
    let init = engine_init(init)?;
    let prev = prev.as_ref().map(increment).transpose()?;
    let mut aid = owned_aiding(
        &gnss_t,
        &gnss_llh,
        &gnss_std,
        &gnss_vel,
        &gnss_vel_std,
        &odo_t,
        &odo_speed,
        &tilt_t,
        &tilt_rp,
        &tilt_std,
    )?;
    aid.raw = match (&satellite_offsets, &satellites) {
        (Some(o), Some(t)) => Some(self::satellites(o, t)?),
        (None, None) => None,
        _ => {
            return Err(PyValueError::new_err(
                "give satellite_offsets and satellites together",
            ))
        }
    };
    let tight = aid.raw.is_some();
    let imu = imu_chunk(&imu_t, &dtheta_b, &dv_b, &stationary)?;
    let inputs = Inputs {
        imu,
        prev,
        aid: aid.view(),
    };
    let out = py
        .detach(|| run(&cfg, &init, &inputs))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let d = PyDict::new(py);
    d.set_item("forward", epochs(py, &out.forward)?)?;
    d.set_item("smoothed", epochs(py, &out.smoothed)?)?;
    d.set_item("updates", updates_array(py, &out.updates)?)?;
    d.set_item("timing", timing_dict(py, &out.timing)?)?;
    d.set_item("gnss_outside", out.gnss_outside)?;
    d.set_item("nominal", to_rows(py, out.nominal, NOMINAL_COLS)?)?;
    if tight {
        d.set_item("clock", to_rows(py, out.clock, CLOCK_COLS)?)?;
        d.set_item("clock_resets", out.clock_resets)?;
        d.set_item("bias_slots", out.bias_slots)?;
        let sats: Vec<f64> = out.updates.iter().map(|u| u.satellite as f64).collect();
        d.set_item("update_satellites", PyArray1::from_vec(py, sats))?;
    }
    Ok(d)
}

/// The forward pass fed chunk by chunk (a drive too long to hold). See `_core.pyi`.
#[pyclass(module = "landnav._core")]
pub struct ForwardPass {
    fw: Forward,
    aid: OwnedAiding,
}

#[pymethods]
impl ForwardPass {
    #[new]
    #[pyo3(signature = (settings, init, prev, gnss_t, gnss_llh, gnss_std, gnss_vel=None,
                        gnss_vel_std=None, odo_t=None, odo_speed=None, tilt_t=None, tilt_rp=None,
                        tilt_std=None))]
    #[allow(clippy::too_many_arguments)]
    fn new<'py>(
        settings: &Bound<'py, PyDict>,
        init: &Bound<'py, PyDict>,
        prev: PyReadonlyArray1<'py, f64>,
        gnss_t: PyReadonlyArray1<'py, f64>,
        gnss_llh: PyReadonlyArray2<'py, f64>,
        gnss_std: PyReadonlyArray2<'py, f64>,
        gnss_vel: Opt2<'py>,
        gnss_vel_std: Opt2<'py>,
        odo_t: Opt1<'py>,
        odo_speed: Opt1<'py>,
        tilt_t: Opt1<'py>,
        tilt_rp: Opt2<'py>,
        tilt_std: Opt2<'py>,
    ) -> PyResult<Self> {
        let cfg = engine_config(settings)?;
        let init = engine_init(init)?;
        let aid = owned_aiding(
            &gnss_t,
            &gnss_llh,
            &gnss_std,
            &gnss_vel,
            &gnss_vel_std,
            &odo_t,
            &odo_speed,
            &tilt_t,
            &tilt_rp,
            &tilt_std,
        )?;
        let fw = Forward::<N>::new(&cfg, &init, &increment(&prev)?, &aid.view())
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
        Ok(ForwardPass { fw, aid })
    }

    /// Runs the pass over the next IMU records.
    fn feed<'py>(
        &mut self,
        py: Python<'py>,
        imu_t: PyReadonlyArray1<'py, f64>,
        dtheta_b: PyReadonlyArray2<'py, f64>,
        dv_b: PyReadonlyArray2<'py, f64>,
        stationary: PyReadonlyArray1<'py, bool>,
    ) -> PyResult<()> {
        let imu = imu_chunk(&imu_t, &dtheta_b, &dv_b, &stationary)?;
        let (fw, aid) = (&mut self.fw, &self.aid);
        py.detach(|| fw.feed(&aid.view(), &imu))
            .map_err(|e| PyRuntimeError::new_err(e.to_string()))
    }

    /// What the pass produced since the last call.
    fn drain<'py>(&mut self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let stride = self.fw.record_stride();
        let out = self.fw.drain();
        let d = PyDict::new(py);
        d.set_item("records", to_rows(py, out.records, stride)?)?;
        d.set_item("forward", epochs(py, &out.forward)?)?;
        d.set_item("updates", updates_array(py, &out.updates)?)?;
        d.set_item("nominal", to_rows(py, out.nominal, NOMINAL_COLS)?)?;
        Ok(d)
    }

    /// The pass's timing and the fixes outside the span fed.
    fn finish<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (outside, timing) = self.fw.finish(&self.aid.view());
        let d = PyDict::new(py);
        d.set_item("timing", timing_dict(py, &timing)?)?;
        d.set_item("gnss_outside", outside)?;
        Ok(d)
    }
}

/// What the backward pass carries between chunks (opaque to Python).
#[pyclass(module = "landnav._core", frozen)]
pub struct SmootherCarry(Carry<N>);

fn epochs_from(a: &PyReadonlyArray2<'_, f64>) -> PyResult<Vec<Epoch>> {
    let flat = rows(a, ROW, "forward")?;
    Ok(flat
        .chunks_exact(ROW)
        .map(|r| {
            let mut e = Epoch {
                time_s: r[0],
                state: [0.0; 9],
                std: [0.0; N],
                imu_errors: [0.0; 12],
            };
            e.state.copy_from_slice(&r[1..10]);
            e.std.copy_from_slice(&r[10..10 + N]);
            e.imu_errors.copy_from_slice(&r[10 + N..ROW]);
            e
        })
        .collect())
}

/// The smoothed rows of a chunk of forward rows and their records. See `_core.pyi`.
#[pyfunction]
#[pyo3(signature = (records, forward, carry=None, carried_time_s=f64::NAN))]
pub fn smooth_chunk<'py>(
    py: Python<'py>,
    records: PyReadonlyArray2<'py, f64>,
    forward: PyReadonlyArray2<'py, f64>,
    carry: Option<&SmootherCarry>,
    carried_time_s: f64,
) -> PyResult<(Bound<'py, PyArray2<f64>>, Option<SmootherCarry>)> {
    let recs = c_order(&records, "records")?;
    let fwd = epochs_from(&forward)?;
    let carry = carry.map(|c| c.0.clone());
    let (sm, c) = py
        .detach(|| core_smooth_chunk(recs, &fwd, carry, carried_time_s))
        .map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    Ok((epochs(py, &sm)?, c.map(SmootherCarry)))
}
