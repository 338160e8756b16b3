//! The whole run (`integration::run`: mechanization, covariance, updates, the packed smoother
//! store and the RTS pass) on a vehicle at rest, whose truth is known exactly: perfect sensors,
//! GNSS at the true position, an initial roll and pitch error that levelling must remove.

use landnav_core::attitude::{dcm_from_euler, euler_from_quat, quat_from_euler};
use landnav_core::earth::{normal_gravity_m_s2, omega_ie_n};
use landnav_core::error_state::{ErrVec, N, PHI_ID, P_ID};
use landnav_core::integration::{
    run, smooth_chunk, Aiding, Epoch, Forward, ImuChunk, Init, Inputs, NOMINAL_COLS,
};
use landnav_core::mechanization::{ImuIncrement, NavState};
use nalgebra::Vector3;

mod common;
use common::config;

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
        imu: ImuChunk {
            imu_t: &imu_t,
            dtheta: &dtheta,
            dv: &dv,
            stationary: &stationary,
        },
        prev: None,
        aid: Aiding::gnss_only(&gnss_t, &llh, &std),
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

/// A run fed in chunks, and smoothed in chunks of other sizes from the last to the first,
/// gives the one-call run's numbers bit for bit: the promise a drive of days rests on.
#[test]
fn chunked_forward_and_backward_passes_equal_the_whole_run() {
    let (lat, lon, h) = (30f64.to_radians(), 114f64.to_radians(), 20.0);
    let (rate, secs) = (200.0, 60.0);
    let n = (rate * secs) as usize;
    let dt = 1.0 / rate;
    let t0 = 100_000.0;
    let imu_t: Vec<f64> = (1..=n).map(|k| t0 + k as f64 * dt).collect();
    // at rest with a wobble, so the gains and corrections are not all alike
    let g = normal_gravity_m_s2(lat, h);
    let mut dtheta = Vec::with_capacity(3 * n);
    let mut dv = Vec::with_capacity(3 * n);
    for k in 0..n {
        let w = (k as f64 * 0.013).sin();
        dtheta.extend_from_slice(&[1e-5 * w * dt, -2e-5 * w * dt, 3e-5 * dt]);
        dv.extend_from_slice(&[0.02 * w * dt, 0.01 * dt, -g * dt]);
    }
    // fixes between records (they split increments), one exactly on a record
    let mut gnss_t: Vec<f64> = (1..secs as usize).map(|k| t0 + k as f64 + 0.0037).collect();
    gnss_t[10] = imu_t[2199];
    let llh: Vec<f64> = gnss_t.iter().flat_map(|_| [lat, lon, h]).collect();
    let std: Vec<f64> = gnss_t.iter().flat_map(|_| [0.5, 0.5, 1.0]).collect();
    let stationary: Vec<bool> = (0..n).map(|k| (k / 1500) % 2 == 0).collect();
    let mut s0 = ErrVec::repeat(1e-3);
    for i in 0..3 {
        s0[P_ID + i] = 1.0;
        s0[PHI_ID + i] = 0.5f64.to_radians();
    }
    let init = Init {
        time_s: t0,
        state: NavState {
            lat_rad: lat,
            lon_rad: lon,
            height_m: h,
            v_n: Vector3::zeros(),
            q_nb: quat_from_euler(&Vector3::new(0.01, -0.02, 1.0)),
        },
        imu_errors: [Vector3::zeros(); 4],
        std: s0,
    };
    let inp = Inputs {
        imu: ImuChunk {
            imu_t: &imu_t,
            dtheta: &dtheta,
            dv: &dv,
            stationary: &stationary,
        },
        prev: None,
        aid: Aiding::gnss_only(&gnss_t, &llh, &std),
    };
    let cfg = config();
    let whole = run(&cfg, &init, &inp).expect("the run");

    let aid = inp.aid;
    let prev = ImuIncrement {
        dtheta_b: Vector3::from_column_slice(&dtheta[..3]),
        dv_b: Vector3::from_column_slice(&dv[..3]),
        dt_s: imu_t[0] - t0,
    };
    let mut fw = Forward::<N>::new(&cfg, &init, &prev, &aid).unwrap();
    let (mut records, mut forward, mut updates, mut nominal) = (vec![], vec![], vec![], vec![]);
    // cuts at odd places, one right after the record a fix falls on
    let cuts = [0, 997, 2200, 2201, 7000, n];
    for w in cuts.windows(2) {
        let (a, b) = (w[0], w[1]);
        let chunk = ImuChunk {
            imu_t: &imu_t[a..b],
            dtheta: &dtheta[3 * a..3 * b],
            dv: &dv[3 * a..3 * b],
            stationary: &stationary[a..b],
        };
        fw.feed(&aid, &chunk).unwrap();
        let d = fw.drain();
        records.extend(d.records);
        forward.extend(d.forward);
        updates.extend(d.updates);
        nominal.extend(d.nominal);
    }
    assert_eq!(fw.finish(&aid).0, whole.gnss_outside);
    let same = |a: &[Epoch], b: &[Epoch]| {
        a.len() == b.len()
            && a.iter().zip(b).all(|(x, y)| {
                x.time_s == y.time_s
                    && x.state == y.state
                    && x.std == y.std
                    && x.imu_errors == y.imu_errors
            })
    };
    assert!(same(&forward, &whole.forward));
    assert_eq!(nominal, whole.nominal);
    assert_eq!(updates.len(), whole.updates.len());
    assert!(updates
        .iter()
        .zip(&whole.updates)
        .all(|(a, b)| a.time_s == b.time_s && a.z == b.z && a.nis == b.nis));

    // backward in chunks that do not match the forward ones
    let stride = fw.record_stride();
    let m = forward.len();
    let mut smoothed = vec![None; m];
    let mut carry = None;
    let mut end = m;
    for size in [41, 1, 100, 7].iter().cycle() {
        if end == 0 {
            break;
        }
        let start = end.saturating_sub(*size);
        let carried = forward.get(end).map_or(f64::NAN, |e| e.time_s);
        let (sm, c) = smooth_chunk(
            &records[stride * start..stride * end],
            &forward[start..end],
            carry,
            carried,
        )
        .unwrap();
        for (i, e) in sm.into_iter().enumerate() {
            smoothed[start + i] = Some(e);
        }
        carry = c;
        end = start;
    }
    let smoothed: Vec<Epoch> = smoothed.into_iter().map(Option::unwrap).collect();
    assert!(same(&smoothed, &whole.smoothed));
    // and the smoother did work: the smoothed start differs from the forward one
    assert_ne!(whole.smoothed[0].state, whole.forward[0].state);
}
