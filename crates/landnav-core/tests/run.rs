//! The whole run (`integration::run`: mechanization, covariance, updates, the packed smoother
//! store and the RTS pass) on a vehicle at rest, whose truth is known exactly: perfect sensors,
//! GNSS at the true position, an initial roll and pitch error that levelling must remove.

use landnav_core::attitude::{dcm_from_euler, euler_from_quat, quat_from_euler};
use landnav_core::earth::{normal_gravity_m_s2, omega_ie_n};
use landnav_core::error_state::{ErrVec, ImuNoise, N, PHI_ID, P_ID};
use landnav_core::integration::{run, Config, Init, Inputs, NOMINAL_COLS};
use landnav_core::mechanization::NavState;
use nalgebra::{Matrix3, Vector3};

fn config() -> Config {
    Config {
        cov_dt_s: 0.2,
        noise: ImuNoise {
            arw: Vector3::repeat(0.1f64.to_radians() / 60.0),
            vrw: Vector3::repeat(0.05 / 60.0),
            gb_std: Vector3::repeat(5f64.to_radians() / 3600.0),
            ab_std: Vector3::repeat(1e-3 * 9.8),
            gs_std: Vector3::repeat(1e-3),
            as_std: Vector3::repeat(1e-3),
            corr_time_s: 3600.0,
            tilt_arw: 0.0,
        },
        gnss_lever_b: Vector3::zeros(),
        use_gnss_velocity: false,
        c_vb: Matrix3::identity(),
        vehicle_lever_b: Vector3::zeros(),
        use_nhc: true,
        nhc_std_m_s: 0.1,
        nhc_vertical_std_m_s: 0.1,
        use_zupt: true,
        zupt_std_m_s: 0.01,
        zaru_std_rad_s: Vector3::repeat(0.01f64.to_radians()),
        zupt_speed_max_m_s: 0.5,
        odometer_scale: 0.0,
        odometer_std_m_s: 0.1,
        gate: [f64::INFINITY, 15.1, 18.4, 21.1],
        gnss_reject_limit: 5,
        divergence_sigma: 1e3,
        divergence_s: 10.0,
        tilt_moving: false,
        check_spd: true,
        nominal_output: true,
    }
}

#[test]
fn a_unit_at_rest_is_levelled_and_the_smoother_never_widens_the_std() {
    let (lat, lon, h) = (45f64.to_radians(), 7f64.to_radians(), 300.0);
    let rpy = Vector3::new(2f64.to_radians(), -1f64.to_radians(), 30f64.to_radians());
    let c_bn = dcm_from_euler(&rpy).transpose();
    let (rate, secs) = (100.0, 120.0);
    let n = (rate * secs) as usize;
    let dt = 1.0 / rate;
    let t0 = 345_600.0;
    let dth = c_bn * omega_ie_n(lat) * dt;
    let dvb = c_bn * Vector3::new(0.0, 0.0, -normal_gravity_m_s2(lat, h)) * dt;
    let imu_t: Vec<f64> = (1..=n).map(|k| t0 + k as f64 * dt).collect();
    let dtheta: Vec<f64> = (0..n)
        .flat_map(|_| dth.iter().copied().collect::<Vec<_>>())
        .collect();
    let dv: Vec<f64> = (0..n)
        .flat_map(|_| dvb.iter().copied().collect::<Vec<_>>())
        .collect();
    let gnss_t: Vec<f64> = (1..secs as usize).map(|k| t0 + k as f64).collect();
    let llh: Vec<f64> = gnss_t.iter().flat_map(|_| [lat, lon, h]).collect();
    let std: Vec<f64> = gnss_t.iter().flat_map(|_| [0.5, 0.5, 1.0]).collect();
    let stationary = vec![true; n];
    // start levelled 0.3 deg wrong in roll and pitch, at the true position
    let off = Vector3::new(0.3f64.to_radians(), -0.3f64.to_radians(), 0.0);
    let mut s0 = ErrVec::repeat(1e-3);
    for i in 0..3 {
        s0[P_ID + i] = 1.0;
        s0[3 + i] = 0.1;
        s0[PHI_ID + i] = 1f64.to_radians();
    }
    let init = Init {
        time_s: t0,
        state: NavState {
            lat_rad: lat,
            lon_rad: lon,
            height_m: h,
            v_n: Vector3::zeros(),
            q_nb: quat_from_euler(&(rpy + off)),
        },
        imu_errors: [Vector3::zeros(); 4],
        std: s0,
    };
    let inp = Inputs {
        imu_t: &imu_t,
        dtheta: &dtheta,
        dv: &dv,
        prev: None,
        stationary: &stationary,
        gnss_t: &gnss_t,
        gnss_llh: &llh,
        gnss_std: &std,
        gnss_vel: None,
        odo_t: &[],
        odo_speed: &[],
        tilt_t: &[],
        tilt_rp: &[],
        tilt_std: &[],
    };
    let out = run(&config(), &init, &inp).expect("the run");
    // one epoch at the start, one per covariance interval (5 Hz), GNSS fixes fall on them
    assert_eq!(out.forward.len(), 1 + (secs / 0.2) as usize);
    assert_eq!(out.smoothed.len(), out.forward.len());
    assert_eq!(out.gnss_outside, (0, 0));
    // the nominal at every IMU record and fix time (the fixes fall on IMU records here), in
    // time order, and before the updates: at a fix it differs from the forward posterior
    assert_eq!(out.nominal.len(), NOMINAL_COLS * n);
    assert!(out
        .nominal
        .chunks(NOMINAL_COLS)
        .zip(&imu_t)
        .all(|(r, t)| r[0] == *t));
    let fixes = out
        .updates
        .iter()
        .filter(|u| u.kind.name() == "gnss_position")
        .count();
    assert_eq!(fixes, gnss_t.len());
    assert!(out.updates.iter().all(|u| u.accepted));
    for (f, s) in out.forward.iter().zip(&out.smoothed) {
        assert_eq!(f.time_s, s.time_s);
        // the attitude's output std is resolved in roll/pitch/yaw from the variances alone
        // (see smoothed_row), so only the other blocks are compared exactly
        for i in (0..N).filter(|i| !(PHI_ID..PHI_ID + 3).contains(i)) {
            assert!(
                s.std[i] <= f.std[i] * (1.0 + 1e-9) + 1e-15,
                "epoch {} state {i}",
                f.time_s
            );
        }
    }
    let roll_pitch_err = |e: &landnav_core::integration::Epoch| {
        let q = quat_from_euler(&Vector3::new(e.state[6], e.state[7], e.state[8]));
        let d = euler_from_quat(&(q * quat_from_euler(&rpy).inverse()));
        d.x.hypot(d.y).to_degrees()
    };
    // the ZUPT and gravity level the unit: the 0.42 deg tilt error is gone by the end, and the
    // smoother carries the level back to the start
    let last = out.forward.last().unwrap();
    assert!(roll_pitch_err(last) < 0.01, "{}", roll_pitch_err(last));
    assert!(roll_pitch_err(&out.forward[0]) > 0.4);
    assert!(
        roll_pitch_err(&out.smoothed[0]) < 0.05,
        "{}",
        roll_pitch_err(&out.smoothed[0])
    );
    // position stays at the truth within centimetres
    for e in &out.smoothed {
        assert!(
            ((e.state[0] - lat) * 6.37e6).abs() < 0.05 && ((e.state[1] - lon) * 4.5e6).abs() < 0.05
        );
    }
}
