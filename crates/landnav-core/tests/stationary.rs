//! A vehicle at rest at 45 deg N for one hour, perfect sensors: the increments are exactly
//! Earth rate and the reaction to gravity in the body frame, so any drift is the algorithm's.

use landnav_core::attitude::{dcm_from_euler, quat_from_euler};
use landnav_core::earth::{normal_gravity_m_s2, omega_ie_n, radii_m};
use landnav_core::mechanization::{mechanize_run, NavState, OUT_COLS};
use nalgebra::Vector3;

#[test]
fn one_hour_at_rest_drifts_less_than_a_centimetre() {
    let (lat, lon, h) = (45f64.to_radians(), 7f64.to_radians(), 300.0);
    let rpy = Vector3::new(10f64.to_radians(), -5f64.to_radians(), 120f64.to_radians());
    let c_bn = dcm_from_euler(&rpy).transpose();
    let dt = 0.005;
    let n = 720_000;
    let dtheta_b = c_bn * omega_ie_n(lat) * dt;
    let dv_b = c_bn * Vector3::new(0.0, 0.0, -normal_gravity_m_s2(lat, h)) * dt;
    let mut dtheta = Vec::with_capacity(3 * n);
    let mut dv = Vec::with_capacity(3 * n);
    for _ in 0..n {
        dtheta.extend_from_slice(dtheta_b.as_slice());
        dv.extend_from_slice(dv_b.as_slice());
    }
    let init = NavState {
        lat_rad: lat,
        lon_rad: lon,
        height_m: h,
        v_n: Vector3::zeros(),
        q_nb: quat_from_euler(&rpy),
    };
    let mut out = vec![0.0; OUT_COLS * n];
    mechanize_run(&init, None, &dtheta, &dv, &vec![dt; n], &mut out).unwrap();
    let (rm, rn) = radii_m(lat);
    let last = &out[OUT_COLS * (n - 1)..];
    let north = (last[0] - lat) * (rm + h);
    let east = (last[1] - lon) * (rn + h) * lat.cos();
    assert!(
        north.hypot(east) < 0.01,
        "horizontal drift {} m",
        north.hypot(east)
    );
    assert!(
        (last[2] - h).abs() < 0.10,
        "vertical drift {} m",
        last[2] - h
    );
    for k in 0..3 {
        assert!((last[6 + k] - rpy[k]).abs() < 1e-9, "attitude {k} drifted");
    }
}

#[test]
fn bad_increments_are_named_by_index() {
    let init = NavState {
        lat_rad: 0.5,
        lon_rad: 0.1,
        height_m: 0.0,
        v_n: Vector3::zeros(),
        q_nb: quat_from_euler(&Vector3::zeros()),
    };
    let mut dtheta = vec![0.0; 9];
    dtheta[4] = f64::NAN;
    let mut out = vec![0.0; 3 * OUT_COLS];
    let err = mechanize_run(&init, None, &dtheta, &[0.0; 9], &[0.01; 3], &mut out).unwrap_err();
    assert_eq!(err.to_string(), "increment 1: delta-theta is not finite");
    let err = mechanize_run(
        &init,
        None,
        &[0.0; 9],
        &[0.0; 9],
        &[0.01, 0.0, 0.01],
        &mut out,
    )
    .unwrap_err();
    assert_eq!(err.to_string(), "increment 1: interval 0 s is not positive");
    let err = mechanize_run(&init, None, &[0.0; 6], &[0.0; 9], &[0.01; 3], &mut out).unwrap_err();
    assert!(err.to_string().starts_with("dtheta_b: expected 9"));
}
