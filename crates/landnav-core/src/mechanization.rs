//! Strapdown mechanization in NED from IMU increments (Savage 1998; Shin 2005, sec. 2.3).
//!
//! One step takes the state at `t_{k-1}`, the previous increment (over `t_{k-2}..t_{k-1}`)
//! and the current one (over `t_{k-1}..t_k`), and returns the state at `t_k`:
//!
//! 1. velocity: the body increment gets the rotational-motion term `dtheta x dv / 2` and
//!    the two-sample sculling term `(dtheta_prev x dv + dv_prev x dtheta) / 12`, is rotated
//!    with `C_nb(t_{k-1})` and the half-interval nav-frame rotation `(I - [zeta x] / 2)`, and
//!    Coriolis and normal gravity are added at mid-interval;
//! 2. position: trapezoidal in latitude, longitude and height with the radii at mid-interval;
//! 3. attitude: `q_nb(k) = q(-zeta) q_nb(k-1) q(phi)`, where `phi = dtheta + dtheta_prev x
//!    dtheta / 12` is the two-sample (previous-epoch) coning-corrected rotation vector and
//!    `zeta = (omega_ie_n + omega_en_n) dt` is the rotation of the nav frame, both at
//!    mid-interval.
//!
//! Mid-interval earth quantities are evaluated once per step at a position and velocity
//! extrapolated from the previous step (a second-order estimate; the error it leaves is far
//! below that of the two-sample algorithms).

use crate::attitude::{euler_from_quat, quat_from_rotvec};
use crate::earth::{transport_rate_inv, EarthAt};
use nalgebra::{UnitQuaternion, Vector3};
use std::f64::consts::PI;
use std::fmt;

/// Position, velocity and attitude at one instant.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NavState {
    pub lat_rad: f64,
    pub lon_rad: f64,
    pub height_m: f64,
    pub v_n: Vector3<f64>,
    pub q_nb: UnitQuaternion<f64>,
}

/// IMU increments over one interval of length `dt_s`, body frame.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ImuIncrement {
    pub dtheta_b: Vector3<f64>,
    pub dv_b: Vector3<f64>,
    pub dt_s: f64,
}

/// Why a run could not be mechanized; `index` is the increment's position in the run.
#[derive(Clone, Debug, PartialEq)]
pub enum MechanizationError {
    LengthMismatch {
        what: &'static str,
        expected: usize,
        got: usize,
    },
    NonPositiveInterval {
        index: usize,
        dt_s: f64,
    },
    NonFinite {
        index: usize,
        what: &'static str,
    },
}

impl fmt::Display for MechanizationError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::LengthMismatch {
                what,
                expected,
                got,
            } => {
                write!(f, "{what}: expected {expected} values, got {got}")
            }
            Self::NonPositiveInterval { index, dt_s } => {
                write!(f, "increment {index}: interval {dt_s} s is not positive")
            }
            Self::NonFinite { index, what } => write!(f, "increment {index}: {what} is not finite"),
        }
    }
}

impl std::error::Error for MechanizationError {}

/// Rotation vector of the body over the current interval from two successive angle increments:
/// `dtheta + w dtheta_prev x dtheta`, the two-sample (previous-epoch) coning correction, exact
/// to third order for an angular rate linear in time (Savage 1998, part 1, eq. 40), with the
/// weight `w` of [`two_sample_weight`] (1/12 for equal intervals).
#[inline]
pub fn coning_rotation_vector(
    dtheta_prev: &Vector3<f64>,
    dtheta: &Vector3<f64>,
    weight: f64,
) -> Vector3<f64> {
    dtheta + dtheta_prev.cross(dtheta) * weight
}

/// The weight of the two-sample coning and sculling cross products when the previous interval
/// lasted `h_prev` and the current one `h` (1/12 when they are equal).
///
/// For a rate linear in time, `omega = w0 + w1 t` over `[-h_prev, h]`, the coning integral over
/// the current interval is `(1/2) int alpha x omega dt = h^3 / 12 (w0 x w1)`, while the
/// increments give `dtheta_prev x dtheta = h_prev h (h_prev + h) / 2 (w0 x w1)`; their ratio is
/// `h^2 / (6 h_prev (h_prev + h))`. The sculling terms follow the same algebra. Increments are
/// split unequally wherever a GNSS fix falls inside an IMU interval.
#[inline]
pub fn two_sample_weight(h_prev: f64, h: f64) -> f64 {
    if h_prev == h || h_prev.is_nan() || h_prev <= 0.0 {
        1.0 / 12.0
    } else {
        h * h / (6.0 * h_prev * (h_prev + h))
    }
}

/// One mechanization step. `dv_n_prev` is the velocity change of the previous step, used only
/// to extrapolate the mid-interval velocity (zero at the first step). Returns the new state
/// and this step's velocity change.
#[inline]
pub fn step(
    s: &NavState,
    prev: &ImuIncrement,
    cur: &ImuIncrement,
    dv_n_prev: &Vector3<f64>,
) -> (NavState, Vector3<f64>) {
    let dt = cur.dt_s;
    // Mid-interval position and velocity, extrapolated. A spherical radius is enough for a
    // half-step latitude offset (relative error 1e-2 of a 1e-8 rad offset).
    let v_ext = s.v_n + 0.5 * dv_n_prev;
    let lat_ext = s.lat_rad + 0.5 * dt * v_ext.x / crate::earth::A_M;
    let h_ext = s.height_m - 0.5 * dt * v_ext.z;
    let e = EarthAt::new(lat_ext, h_ext, &v_ext);

    // Velocity.
    let omega_in_n = e.omega_ie_n + e.omega_en_n;
    let zeta = omega_in_n * dt;
    let rot = 0.5 * cur.dtheta_b.cross(&cur.dv_b);
    let wgt = two_sample_weight(prev.dt_s, dt);
    let scul = (prev.dtheta_b.cross(&cur.dv_b) + prev.dv_b.cross(&cur.dtheta_b)) * wgt;
    let dv_f_bn = s.q_nb * (cur.dv_b + rot + scul);
    let dv_f_n = dv_f_bn - 0.5 * zeta.cross(&dv_f_bn);
    let dv_gc_n = (e.gravity_n - (2.0 * e.omega_ie_n + e.omega_en_n).cross(&v_ext)) * dt;
    let dv_n = dv_f_n + dv_gc_n;
    let v_new = s.v_n + dv_n;
    let v_mid = s.v_n + 0.5 * dv_n;

    // Position.
    let height_m = s.height_m - v_mid.z * dt;
    let lat_rad = s.lat_rad + v_mid.x * dt * e.inv_rm_h;
    let mut lon_rad = s.lon_rad + v_mid.y * dt * e.inv_rn_h / e.cos_lat;
    if lon_rad > PI {
        lon_rad -= 2.0 * PI;
    } else if lon_rad <= -PI {
        lon_rad += 2.0 * PI;
    }

    // Attitude, with the transport rate of the now known mid-interval velocity.
    let zeta = (e.omega_ie_n + transport_rate_inv(e.tan_lat, e.inv_rm_h, e.inv_rn_h, &v_mid)) * dt;
    let phi = coning_rotation_vector(&prev.dtheta_b, &cur.dtheta_b, wgt);
    let q = quat_from_rotvec(&(-zeta)) * s.q_nb * quat_from_rotvec(&phi);
    let q_nb = UnitQuaternion::new_normalize(q.into_inner());

    (
        NavState {
            lat_rad,
            lon_rad,
            height_m,
            v_n: v_new,
            q_nb,
        },
        dv_n,
    )
}

/// Number of values per output row of [`mechanize_run`]:
/// lat, lon (rad), height (m), v_n (m/s, 3), roll, pitch, yaw (rad).
pub const OUT_COLS: usize = 9;

/// Mechanizes a whole run. `dtheta_b` and `dv_b` hold `n` increments as `3 n` values (row
/// major), `dt_s` their `n` intervals; `prev` is the increment that ended at the initial time
/// (for the two-sample corrections; `None` uses the first increment itself, which makes the
/// first corrections zero). Writes `n` rows of [`OUT_COLS`] values into `out`, the state at the
/// end of each interval. Allocates nothing.
pub fn mechanize_run(
    init: &NavState,
    prev: Option<&ImuIncrement>,
    dtheta_b: &[f64],
    dv_b: &[f64],
    dt_s: &[f64],
    out: &mut [f64],
) -> Result<(), MechanizationError> {
    let n = dt_s.len();
    for (what, got, expected) in [
        ("dtheta_b", dtheta_b.len(), 3 * n),
        ("dv_b", dv_b.len(), 3 * n),
        ("out", out.len(), OUT_COLS * n),
    ] {
        if got != expected {
            return Err(MechanizationError::LengthMismatch {
                what,
                expected,
                got,
            });
        }
    }
    let increment = |k: usize| -> Result<ImuIncrement, MechanizationError> {
        let dt = dt_s[k];
        if !dt.is_finite() {
            return Err(MechanizationError::NonFinite {
                index: k,
                what: "interval",
            });
        }
        if dt <= 0.0 {
            return Err(MechanizationError::NonPositiveInterval { index: k, dt_s: dt });
        }
        let dtheta = Vector3::from_column_slice(&dtheta_b[3 * k..3 * k + 3]);
        let dv = Vector3::from_column_slice(&dv_b[3 * k..3 * k + 3]);
        if !dtheta.iter().all(|x| x.is_finite()) {
            return Err(MechanizationError::NonFinite {
                index: k,
                what: "delta-theta",
            });
        }
        if !dv.iter().all(|x| x.is_finite()) {
            return Err(MechanizationError::NonFinite {
                index: k,
                what: "delta-v",
            });
        }
        Ok(ImuIncrement {
            dtheta_b: dtheta,
            dv_b: dv,
            dt_s: dt,
        })
    };
    if n == 0 {
        return Ok(());
    }
    let mut prev_imu = match prev {
        Some(p) => *p,
        None => increment(0)?,
    };
    let mut state = *init;
    let mut dv_n_prev = Vector3::zeros();
    for (k, row) in out.chunks_exact_mut(OUT_COLS).enumerate() {
        let cur = increment(k)?;
        let (next, dv_n) = step(&state, &prev_imu, &cur, &dv_n_prev);
        state = next;
        dv_n_prev = dv_n;
        prev_imu = cur;
        let rpy = euler_from_quat(&state.q_nb);
        row.copy_from_slice(&[
            state.lat_rad,
            state.lon_rad,
            state.height_m,
            state.v_n.x,
            state.v_n.y,
            state.v_n.z,
            rpy.x,
            rpy.y,
            rpy.z,
        ]);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rates linear in time over an unequal pair of intervals, the integrals by Simpson's rule
    /// on a fine grid (the integrands are polynomials: exact to rounding).
    #[test]
    fn two_sample_terms_with_unequal_intervals_match_the_linear_rate_integrals() {
        let (w0, w1) = (Vector3::new(0.3, -0.2, 0.1), Vector3::new(-2.0, 1.5, 0.7));
        let (f0, f1) = (Vector3::new(1.0, 0.4, -9.8), Vector3::new(0.5, -3.0, 0.2));
        for (h1, h) in [(0.01, 0.003), (0.002, 0.008), (0.005, 0.005)] {
            let inc = |a: Vector3<f64>, b: Vector3<f64>, t0: f64, t1: f64| {
                a * (t1 - t0) + b * (t1 * t1 - t0 * t0) / 2.0
            };
            let (dth_p, dth) = (inc(w0, w1, -h1, 0.0), inc(w0, w1, 0.0, h));
            let (dv_p, dv) = (inc(f0, f1, -h1, 0.0), inc(f0, f1, 0.0, h));
            let n = 2000;
            let (mut coning, mut sculling) = (Vector3::zeros(), Vector3::zeros());
            for i in 0..=n {
                let t = h * i as f64 / n as f64;
                let c = if i == 0 || i == n {
                    1.0
                } else if i % 2 == 1 {
                    4.0
                } else {
                    2.0
                };
                let (alpha, v) = (inc(w0, w1, 0.0, t), inc(f0, f1, 0.0, t));
                let (w, f) = (w0 + w1 * t, f0 + f1 * t);
                coning += alpha.cross(&w) * (0.5 * c);
                sculling += (alpha.cross(&f) + v.cross(&w)) * (0.5 * c);
            }
            coning *= h / n as f64 / 3.0;
            sculling *= h / n as f64 / 3.0;
            let wgt = two_sample_weight(h1, h);
            let c_est = dth_p.cross(&dth) * wgt;
            let s_est = (dth_p.cross(&dv) + dv_p.cross(&dth)) * wgt;
            assert!(
                (c_est - coning).norm() < 1e-12 * coning.norm(),
                "coning {h1} {h}: {c_est} vs {coning}"
            );
            assert!(
                (s_est - sculling).norm() < 1e-9 * sculling.norm(),
                "sculling {h1} {h}: {s_est} vs {sculling}"
            );
            if h1 != h {
                // the equal-interval weight is wrong here
                assert!((dth_p.cross(&dth) / 12.0 - coning).norm() > 0.1 * coning.norm());
            }
        }
    }
}
