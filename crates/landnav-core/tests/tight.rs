//! The tightly coupled run on a unit at rest whose truth is known exactly: perfect sensors, a
//! receiver clock with a known bias and drift, and satellites whose pseudoranges and range
//! rates are those of the true antenna (the Earth turning during each signal's travel as the
//! model has it). The filter must find the position from a start 8 m off, and the clock; with
//! one satellite left and a clock that holds (an oven crystal) it must hold that satellite's
//! line of sight better than with none, and with two and a phone's crystal the direction of
//! their difference.

use landnav_core::attitude::{dcm_from_euler, quat_from_euler};
use landnav_core::earth::{c_en, ecef_from_llh, normal_gravity_m_s2, omega_ie_n, radii_m};
use landnav_core::error_state::{ErrVec, PHI_ID, P_ID, V_ID};
use landnav_core::integration::{run, Aiding, Config, ImuChunk, Init, Inputs, Output, RawAiding};
use landnav_core::measurements::satellite::{sight, Satellite};
use landnav_core::mechanization::NavState;
use nalgebra::Vector3;

mod common;

const BIAS_M: f64 = 1234.5;
const DRIFT_M_S: f64 = 0.3;

/// The run tests' settings without the vehicle constraints (a unit on a table, not a car) and
/// with an antenna off the IMU.
fn config() -> Config {
    Config {
        gnss_lever_b: Vector3::new(0.3, 0.2, -1.0),
        use_nhc: false,
        use_zupt: false,
        nominal_output: false,
        ..common::config()
    }
}

struct Truth {
    s: NavState,
    imu_t: Vec<f64>,
    dtheta: Vec<f64>,
    dv: Vec<f64>,
    t0: f64,
}

fn at_rest(secs: f64) -> Truth {
    let (lat, lon, h) = (45f64.to_radians(), 7f64.to_radians(), 300.0);
    let rpy = Vector3::new(0.0, 0.0, 30f64.to_radians());
    let c_bn = dcm_from_euler(&rpy).transpose();
    let (rate, t0) = (100.0, 345_600.0);
    let n = (rate * secs) as usize;
    let dth = c_bn * omega_ie_n(lat) / rate;
    let dvb = c_bn * Vector3::new(0.0, 0.0, -normal_gravity_m_s2(lat, h)) / rate;
    Truth {
        s: NavState {
            lat_rad: lat,
            lon_rad: lon,
            height_m: h,
            v_n: Vector3::zeros(),
            q_nb: quat_from_euler(&rpy),
        },
        imu_t: (1..=n).map(|k| t0 + k as f64 / rate).collect(),
        dtheta: (0..n).flat_map(|_| [dth.x, dth.y, dth.z]).collect(),
        dv: (0..n).flat_map(|_| [dvb.x, dvb.y, dvb.z]).collect(),
        t0,
    }
}

/// Six satellites around the sky (NED directions at 20 200 km), GPS and BeiDou; their measurements
/// at the true antenna with the receiver's clock at `t`.
fn satellites(truth: &Truth, t: f64, lever: &Vector3<f64>) -> Vec<Satellite> {
    let s = &truth.s;
    let r = ecef_from_llh(s.lat_rad, s.lon_rad, s.height_m);
    let c = c_en(s.lat_rad, s.lon_rad);
    // (azimuth, elevation, system): one at the zenith, two GPS east and west at 45 deg
    let dirs = [
        (0.0, 90.0, 0),
        (90.0, 45.0, 0),
        (270.0, 45.0, 0),
        (200.0, 25.0, 3),
        (40.0, 35.0, 3),
        (330.0, 60.0, 3),
    ];
    dirs.iter()
        .enumerate()
        .map(|(k, &(az, el, system)): (usize, &(f64, f64, usize))| {
            let (az, el) = (az.to_radians(), el.to_radians());
            let u = Vector3::new(az.cos() * el.cos(), az.sin() * el.cos(), -el.sin());
            let mut sat = Satellite {
                system,
                id: k as u32 + 1,
                pos_e: r + c * u * 2.02e7,
                vel_e: Vector3::zeros(),
                range_m: 0.0,
                range_var_m2: 1.0,
                slow_var_m2: 0.0,
                rate_m_s: 0.0,
                rate_var: 0.01,
            };
            let g = sight(s, lever, &sat);
            let isb = if sat.system == 3 { 7.0 } else { 0.0 };
            sat.range_m = g.range_m + BIAS_M + DRIFT_M_S * (t - truth.t0) + isb;
            // the antenna at rest on the Earth: only the satellite's (zero) velocity and the drift
            sat.rate_m_s = g.u_e.dot(&g.sat_vel_e) + DRIFT_M_S;
            sat
        })
        .collect()
}

/// The run with the satellites chosen at each epoch by `keep(epoch time, satellites)`.
fn tight_run(truth: &Truth, keep: impl Fn(f64, Vec<Satellite>) -> Vec<Satellite>) -> Output {
    tight_run_with(&config(), truth, keep)
}

fn tight_run_with(
    cfg: &Config,
    truth: &Truth,
    keep: impl Fn(f64, Vec<Satellite>) -> Vec<Satellite>,
) -> Output {
    tight_run_from(cfg, truth, keep, 10.0)
}

/// As `tight_run_with`, the start's position std `pos_std_m`.
fn tight_run_from(
    cfg: &Config,
    truth: &Truth,
    keep: impl Fn(f64, Vec<Satellite>) -> Vec<Satellite>,
    pos_std_m: f64,
) -> Output {
    let secs = truth.imu_t.len() as f64 / 100.0;
    let gnss_t: Vec<f64> = (1..secs as usize).map(|k| truth.t0 + k as f64).collect();
    let mut offsets = vec![0usize];
    let mut sats = Vec::new();
    for &t in &gnss_t {
        sats.extend(keep(t, satellites(truth, t, &cfg.gnss_lever_b)));
        offsets.push(sats.len());
    }
    let nan = vec![f64::NAN; 3 * gnss_t.len()];
    let mut aid = Aiding::gnss_only(&gnss_t, &nan, &nan);
    aid.raw = Some(RawAiding {
        offsets: &offsets,
        satellites: &sats,
    });
    let mut std = ErrVec::repeat(1e-3);
    for i in 0..3 {
        std[P_ID + i] = pos_std_m;
        std[V_ID + i] = 0.1;
        std[PHI_ID + i] = 0.1f64.to_radians();
    }
    // the start 8 m off north and 3 m up
    let (rm, _) = radii_m(truth.s.lat_rad);
    let mut s0 = truth.s;
    s0.lat_rad += 8.0 / rm;
    s0.height_m += 3.0;
    let init = Init {
        time_s: truth.t0,
        state: s0,
        imu_errors: [Vector3::zeros(); 4],
        std,
    };
    let stationary = vec![false; truth.imu_t.len()];
    let inp = Inputs {
        imu: ImuChunk {
            imu_t: &truth.imu_t,
            dtheta: &truth.dtheta,
            dv: &truth.dv,
            stationary: &stationary,
        },
        prev: None,
        aid,
    };
    run(cfg, &init, &inp).expect("the tightly coupled run")
}

/// North, east, down error (m) of an epoch's position.
fn ned_error(truth: &Truth, e: &[f64; 9]) -> Vector3<f64> {
    let (rm, rn) = radii_m(truth.s.lat_rad);
    Vector3::new(
        (e[0] - truth.s.lat_rad) * (rm + truth.s.height_m),
        (e[1] - truth.s.lon_rad) * (rn + truth.s.height_m) * truth.s.lat_rad.cos(),
        -(e[2] - truth.s.height_m),
    )
}

#[test]
fn six_satellites_find_the_position_and_the_clock() {
    let truth = at_rest(60.0);
    let out = tight_run(&truth, |_, s| s);
    let last = out.forward.last().unwrap();
    let err = ned_error(&truth, &last.state);
    for i in 0..3 {
        // exact measurements of an assumed 1 m noise: the error stays well within the std,
        // which six satellites over a minute bring below a metre
        assert!(err[i].abs() < 3.0 * last.std[P_ID + i], "axis {i}: {err:?}");
        assert!(
            last.std[P_ID + i] < 1.0,
            "axis {i}: std {}",
            last.std[P_ID + i]
        );
    }
    // the clock: bias (GPS), BeiDou's inter-system bias, drift, each within 3 sigma
    let row = out
        .clock
        .chunks(landnav_core::integration::CLOCK_COLS)
        .last()
        .unwrap();
    let t = row[0] - truth.t0;
    let want = [BIAS_M + DRIFT_M_S * t, 0.0, 0.0, 7.0, DRIFT_M_S];
    for k in [0, 3, 4] {
        assert!(
            (row[1 + k] - want[k]).abs() < 3.0 * row[6 + k],
            "clock state {k}: {row:?}"
        );
    }
    assert!(out.updates.iter().all(|u| u.accepted));
    assert_eq!(out.clock_resets, 0);
    // the smoother ran over the clock states too: its position std never above the forward's
    for (f, s) in out.forward.iter().zip(&out.smoothed) {
        assert!(s.std[P_ID] <= f.std[P_ID] * (1.0 + 1e-9) + 1e-12);
    }
}

#[test]
fn one_satellite_holds_its_line_of_sight() {
    // an oven crystal (Brown and Hwang: h0 = 2e-25, h-2 = 6e-25): a TCXO's clock wanders 50 m a
    // minute, and a lone satellite's pseudorange then says little about the position
    let mut cfg = config();
    let c2 = 299_792_458.0f64.powi(2);
    cfg.clock.bias_psd = 2e-25 / 2.0 * c2;
    cfg.clock.drift_psd = 2.0 * std::f64::consts::PI.powi(2) * 6e-25 * c2;
    let truth = at_rest(90.0);
    let after = truth.t0 + 30.0;
    let one = tight_run_with(
        &cfg,
        &truth,
        |t, s| if t < after { s } else { s[..1].to_vec() },
    );
    let none = tight_run_with(&cfg, &truth, |t, s| if t < after { s } else { Vec::new() });
    // the first satellite is at the zenith: it sees the down axis
    let (a, b) = (one.forward.last().unwrap(), none.forward.last().unwrap());
    assert!(
        a.std[P_ID + 2] < 0.5 * b.std[P_ID + 2],
        "down std with one satellite {}, with none {}",
        a.std[P_ID + 2],
        b.std[P_ID + 2]
    );
    let err = ned_error(&truth, &a.state);
    assert!(err[2].abs() < 3.0 * a.std[P_ID + 2]);
}

#[test]
fn a_clock_step_of_a_millisecond_is_a_reset() {
    let truth = at_rest(40.0);
    let step = truth.t0 + 20.0;
    let out = tight_run(&truth, |t, mut s| {
        if t >= step {
            for x in &mut s {
                x.range_m += 299_792.458;
            }
        }
        s
    });
    assert_eq!(out.clock_resets, 1);
    let last = out.forward.last().unwrap();
    let err = ned_error(&truth, &last.state);
    assert!(
        err.norm() < 3.0 * last.std[P_ID].max(last.std[P_ID + 2]),
        "{err:?}"
    );
}

#[test]
fn two_satellites_hold_the_direction_of_their_difference() {
    // a phone's crystal: the clock is differenced away, what remains is the direction of
    // u1 - u2, here east (the two GPS satellites east and west at 45 deg)
    let truth = at_rest(90.0);
    let after = truth.t0 + 30.0;
    let two = tight_run(&truth, |t, s| if t < after { s } else { s[1..3].to_vec() });
    let none = tight_run(&truth, |t, s| if t < after { s } else { Vec::new() });
    let (a, b) = (two.forward.last().unwrap(), none.forward.last().unwrap());
    assert!(
        a.std[P_ID + 1] < 0.2 * b.std[P_ID + 1],
        "east std with two satellites {}, with none {}",
        a.std[P_ID + 1],
        b.std[P_ID + 1]
    );
    let err = ned_error(&truth, &a.state);
    assert!(err[1].abs() < 3.0 * a.std[P_ID + 1]);
}

#[test]
fn without_gps_beidou_is_the_reference_and_no_state_is_spent_on_absent_systems() {
    let truth = at_rest(60.0);
    let out = tight_run(&truth, |_, s| {
        s.into_iter()
            .map(|mut x| {
                if x.system == 0 {
                    // the GPS satellites made BeiDou's: their range gets BeiDou's bias
                    x.system = 3;
                    x.range_m += 7.0;
                }
                x
            })
            .collect()
    });
    let last = out.forward.last().unwrap();
    let err = ned_error(&truth, &last.state);
    assert!(
        err.norm() < 3.0 * last.std[P_ID].max(last.std[P_ID + 2]),
        "{err:?}"
    );
    // the clock state is BeiDou's clock (GPS's plus its 7 m), and the biases without a state
    // are exactly zero
    let row = out
        .clock
        .chunks(landnav_core::integration::CLOCK_COLS)
        .last()
        .unwrap();
    let want = BIAS_M + DRIFT_M_S * (row[0] - truth.t0) + 7.0;
    assert!((row[1] - want).abs() < 3.0 * row[6], "{row:?}");
    assert!(row[2..5].iter().all(|&b| b == 0.0) && row[7..10].iter().all(|&s| s == 0.0));
}

/// A standard normal sample stream (xorshift64* and Box-Muller: the test's own, reproducible).
struct Normal(u64);

impl Normal {
    fn uniform(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        ((self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11) as f64 + 0.5) / (1u64 << 53) as f64
    }

    fn sample(&mut self) -> f64 {
        let (u, v) = (self.uniform(), self.uniform());
        (-2.0 * u.ln()).sqrt() * (2.0 * std::f64::consts::PI * v).cos()
    }
}

#[test]
fn a_bias_state_per_satellite_keeps_the_std_honest_where_the_bias_is_constant() {
    // Each run's six satellites have a constant range error of std 3 m (the atmosphere a
    // model misses, over a minute); the rest is exact. With a bias state per satellite the
    // final position error over its std is a standard normal: over RUNS runs the sum of
    // squares per axis is chi-square with RUNS degrees of freedom. Taken as white, the same
    // variance averages down over the minute and the std is several times too small.
    const RUNS: usize = 60;
    // chi-square(60) 0.05 % and 99.95 % quantiles
    const BAND: (f64, f64) = (30.34, 102.69);
    let slow_var: f64 = 9.0;
    let truth = at_rest(60.0);
    let mut normal = Normal(0x9e37_79b9_7f4a_7c15);
    let draws: Vec<Vec<f64>> = (0..RUNS)
        .map(|_| (0..6).map(|_| slow_var.sqrt() * normal.sample()).collect())
        .collect();
    let sums = |on: bool| {
        let mut cfg = config();
        cfg.sat_bias.on = on;
        cfg.sat_bias.corr_time_s = 1e7;
        let mut sum = Vector3::zeros();
        for b in &draws {
            let out = tight_run_from(
                &cfg,
                &truth,
                |_, sats| {
                    sats.into_iter()
                        .zip(b)
                        .map(|(mut s, bias)| {
                            s.range_m += bias;
                            s.range_var_m2 = 1.0 + slow_var;
                            s.slow_var_m2 = slow_var;
                            s
                        })
                        .collect()
                },
                1e3,
            );
            assert_eq!(out.bias_slots, (if on { 6 } else { 0 }, 0));
            let last = out.forward.last().unwrap();
            let err = ned_error(&truth, &last.state);
            for i in 0..3 {
                sum[i] += (err[i] / last.std[P_ID + i]).powi(2);
            }
        }
        sum
    };
    let with = sums(true);
    for i in 0..3 {
        assert!(
            BAND.0 < with[i] && with[i] < BAND.1,
            "axis {i}: sum of z^2 {with:?} outside {BAND:?}"
        );
    }
    let white = sums(false);
    assert!(white.iter().all(|&w| w > 3.0 * BAND.1), "white: {white:?}");
}
