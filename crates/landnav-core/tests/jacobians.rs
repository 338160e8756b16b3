//! Every measurement model's `H` against finite differences of its own `z = h(x) - measured`:
//! the computed state is the true one perturbed by one error-state component (the signs of
//! `error_state`: navigation errors computed minus true, the gyro bias true minus estimated,
//! which moves the corrected rate by `+db_g`), and `(z(perturbed) - z(true)) / eps` must equal
//! that column of `H`. Covered: the position, velocity, attitude and gyro-bias columns; the
//! models do not depend on the accelerometer states, and their gyro scale-factor columns
//! (the rate times the bias column) are not modelled (see the README, issue 14).

use landnav_core::attitude::{quat_from_euler, quat_from_rotvec};
use landnav_core::earth::EarthAt;
use landnav_core::error_state::{BG_ID, PHI_ID, P_ID, V_ID};
use landnav_core::measurements::satellite::Satellite;
use landnav_core::measurements::{
    doppler, gnss_position, gnss_velocity, nhc, odometer, pseudorange, tilt, zupt, Measurement,
};
use landnav_core::mechanization::NavState;
use nalgebra::{Matrix3, Vector3};

const EPS: f64 = 1e-6;

fn truth() -> (NavState, Vector3<f64>) {
    let s = NavState {
        lat_rad: 0.7,
        lon_rad: 0.2,
        height_m: 150.0,
        v_n: Vector3::new(8.0, -5.0, 0.3),
        q_nb: quat_from_euler(&Vector3::new(0.05, -0.08, 2.2)),
    };
    (s, Vector3::new(0.02, -0.01, 0.3)) // omega_nb_b (rad/s): a turning car
}

/// The computed state and corrected rate erring by `eps` in error-state component `j`.
fn perturbed(s: &NavState, w: &Vector3<f64>, j: usize, eps: f64) -> (NavState, Vector3<f64>) {
    let mut c = *s;
    let mut w = *w;
    let e = EarthAt::new(s.lat_rad, s.height_m, &s.v_n);
    match j {
        _ if j == P_ID => c.lat_rad += eps / e.rm_h,
        _ if j == P_ID + 1 => c.lon_rad += eps / (e.rn_h * s.lat_rad.cos()),
        _ if j == P_ID + 2 => c.height_m -= eps,
        _ if (V_ID..V_ID + 3).contains(&j) => c.v_n[j - V_ID] += eps,
        _ if (PHI_ID..PHI_ID + 3).contains(&j) => {
            let mut phi = Vector3::zeros();
            phi[j - PHI_ID] = eps;
            c.q_nb = quat_from_rotvec(&phi).inverse() * s.q_nb;
        }
        _ if (BG_ID..BG_ID + 3).contains(&j) => w[j - BG_ID] += eps,
        _ => unreachable!(),
    }
    (c, w)
}

fn check<const M: usize>(name: &str, model: impl Fn(&NavState, &Vector3<f64>) -> Measurement<M>) {
    check_with(name, EPS, 1e-6, model)
}

/// [`check`] with the step of the non-position columns and the tolerance: a satellite's range
/// (2e7 m) resolves 4e-9 m, so an angle step of 1e-3 rad (1.7 mm at the antenna) leaves
/// 2e-6 of rounding in the difference quotient and 3e-7 of its third-order term.
fn check_with<const M: usize>(
    name: &str,
    eps_other: f64,
    tol: f64,
    model: impl Fn(&NavState, &Vector3<f64>) -> Measurement<M>,
) {
    let (s, w) = truth();
    let m0 = model(&s, &w);
    let cols: Vec<usize> = (P_ID..P_ID + 3)
        .chain(V_ID..V_ID + 3)
        .chain(PHI_ID..PHI_ID + 3)
        .chain(BG_ID..BG_ID + 3)
        .collect();
    let scale = m0.h.abs().max().max(1e-3);
    for j in cols {
        // central differences: the second-order terms cancel; a position step of 1e-6 m is
        // below a latitude's float resolution (1e-16 rad is 0.6 nm), and h is linear in it
        let eps = if (P_ID..P_ID + 3).contains(&j) {
            1e-2
        } else {
            eps_other
        };
        let (cp, wp) = perturbed(&s, &w, j, eps);
        let (cm, wm) = perturbed(&s, &w, j, -eps);
        let fd = (model(&cp, &wp).z - model(&cm, &wm).z) / (2.0 * eps);
        for r in 0..M {
            let h = m0.h[(r, j)];
            assert!(
                (fd[r] - h).abs() <= tol * scale,
                "{name}: H[{r}, {j}] = {h:.9e}, finite differences {:.9e}",
                fd[r]
            );
        }
    }
}

#[test]
fn gnss_position_with_a_lever_arm() {
    let lever = Vector3::new(0.8, -0.3, -1.5);
    let (s0, _) = truth();
    let e = EarthAt::new(s0.lat_rad, s0.height_m, &s0.v_n);
    // the fix where the antenna truly is (any fixed value would do: z's offset cancels)
    let fix = (s0.lat_rad + 1e-6, s0.lon_rad - 2e-6, s0.height_m + 1.0);
    check("gnss_position", |s, _w| {
        gnss_position::measure(s, e.rm_h, e.rn_h, &lever, fix, &Vector3::repeat(1.0))
    });
}

#[test]
fn gnss_velocity_with_a_lever_arm() {
    let lever = Vector3::new(0.8, -0.3, -1.5);
    let v_fix = Vector3::new(8.1, -4.9, 0.2);
    check("gnss_velocity", |s, w| {
        gnss_velocity::measure(s, w, &lever, &v_fix, &Vector3::repeat(0.1))
    });
}

fn mounting() -> Matrix3<f64> {
    landnav_core::attitude::dcm_from_euler(&Vector3::new(0.02, -0.03, 0.05)).transpose()
}

#[test]
fn nhc_with_mounting_and_reference_point() {
    let (c_vb, lever) = (mounting(), Vector3::new(-1.2, 0.1, 0.4));
    check("nhc", |s, w| nhc::measure(s, &c_vb, w, &lever, 0.1, 0.1));
}

#[test]
fn odometer_with_mounting_and_reference_point() {
    let (c_vb, lever) = (mounting(), Vector3::new(-1.2, 0.1, 0.4));
    check("odometer", |s, w| {
        odometer::measure(s, &c_vb, w, &lever, 9.0, 0.01, 0.05)
    });
}

#[test]
fn zupt_and_zaru() {
    check("zupt", |s, _w| zupt::zupt(s, 0.01));
    // the rate the ZARU compares is omega_ib_b: here the corrected rate stands for it
    let (s0, _) = truth();
    let e = EarthAt::new(s0.lat_rad, s0.height_m, &s0.v_n);
    check("zaru", |s, w| {
        zupt::zaru(s, w, &e.omega_ie_n, &Vector3::repeat(1e-4))
    });
}

#[test]
fn inclinometer_roll_and_pitch() {
    check("tilt", |s, _w| {
        tilt::measure(s, (0.05, -0.08), (1e-3, 1e-3))
    });
}

/// A GPS-like satellite 20 200 km up, north-east of the receiver and moving at 3.9 km/s.
fn satellite(system: usize) -> Satellite {
    let (s, _) = truth();
    let r = landnav_core::earth::ecef_from_llh(s.lat_rad, s.lon_rad, s.height_m);
    let c = landnav_core::earth::c_en(s.lat_rad, s.lon_rad);
    let pos_e = r + c * Vector3::new(9.0e6, 6.0e6, -1.6e7);
    Satellite {
        system,
        id: 7,
        pos_e,
        vel_e: Vector3::new(-1200.0, 3100.0, 2000.0),
        range_m: 2.1e7,
        range_var_m2: 4.0,
        slow_var_m2: 0.0,
        rate_m_s: -350.0,
        rate_var: 0.01,
    }
}

#[test]
fn pseudorange_with_a_lever_arm() {
    let lever = Vector3::new(0.8, -0.3, -1.5);
    let clock = [120.0, -3.0, 2.0, 9.0, 0.4];
    for system in [0, 3] {
        let sat = satellite(system);
        check_with("pseudorange", 1e-3, 1e-5, |s, _w| {
            pseudorange::measure(s, &lever, &sat, &clock).m
        });
        // the clock enters one for one: the receiver clock, and a system's own bias
        let (s0, _) = truth();
        let a = pseudorange::measure(&s0, &lever, &sat, &clock);
        let mut moved = clock;
        moved[0] += 1.0;
        moved[3] += 2.0;
        let b = pseudorange::measure(&s0, &lever, &sat, &moved);
        let expect = a.clock_h[0] + 2.0 * a.clock_h[3];
        assert!((b.m.z[0] - a.m.z[0] - expect).abs() < 1e-6);
        assert_eq!(a.clock_h[3], if system == 3 { 1.0 } else { 0.0 });
    }
}

#[test]
fn doppler_with_a_lever_arm() {
    let lever = Vector3::new(0.8, -0.3, -1.5);
    let clock = [120.0, 0.0, 0.0, 0.0, 0.4];
    let sat = satellite(0);
    check_with("doppler", 1e-3, 1e-5, |s, w| {
        doppler::measure(s, w, &lever, &sat, &clock).unwrap().m
    });
    let (s0, w0) = truth();
    let a = doppler::measure(&s0, &w0, &lever, &sat, &clock).unwrap();
    let mut moved = clock;
    moved[4] += 0.5;
    let b = doppler::measure(&s0, &w0, &lever, &sat, &moved).unwrap();
    assert!((b.m.z[0] - a.m.z[0] - 0.5).abs() < 1e-9 && a.clock_h[4] == 1.0);
    let none = Satellite {
        rate_m_s: f64::NAN,
        ..sat
    };
    assert!(doppler::measure(&s0, &w0, &lever, &none, &clock).is_none());
}
