//! A satellite's range rate (from its Doppler): the satellite's velocity less the antenna's,
//! along the line of sight, plus the receiver clock drift. The antenna's velocity errs as in
//! `gnss_velocity`; the line of sight turns with the position error, `du/dr = -(I - u u^T) / rho`.

use super::satellite::{sight, Satellite};
use super::{Kind, Measurement, Ranging};
use crate::earth::EarthAt;
use crate::error_state::{skew, BG_ID, CLOCK_K, DRIFT, PHI_ID, P_ID, V_ID};
use crate::mechanization::NavState;
use nalgebra::{Matrix1, Matrix3, SMatrix, Vector1, Vector3};

/// `None` without a Doppler.
pub fn measure(
    s: &NavState,
    omega_nb_b: &Vector3<f64>,
    lever_b: &Vector3<f64>,
    sat: &Satellite,
    clock: &[f64; CLOCK_K],
) -> Option<Ranging> {
    if !sat.rate_m_s.is_finite() {
        return None;
    }
    let g = sight(s, lever_b, sat);
    let c_nb = s.q_nb.to_rotation_matrix().into_inner();
    let rot_n = c_nb * omega_nb_b.cross(lever_b);
    let v_ant_n = s.v_n + rot_n;
    let dv_e = g.sat_vel_e - g.c_en * v_ant_n;
    let rate = g.u_e.dot(&dv_e);
    let mut clock_h = [0.0; CLOCK_K];
    clock_h[DRIFT] = 1.0;
    let minus_u = -g.u_n.transpose();
    let mut h = SMatrix::<f64, 1, 21>::zeros();
    // a position error turns the line of sight and, less, the frame the velocity is in
    let proj = Matrix3::identity() - g.u_e * g.u_e.transpose();
    let turn = -(proj * dv_e).transpose() * g.c_en / g.range_m;
    let frame = frame_turn(s, &g.c_en, &v_ant_n);
    h.fixed_view_mut::<1, 3>(0, P_ID)
        .copy_from(&(turn - g.u_e.transpose() * frame));
    h.fixed_view_mut::<1, 3>(0, V_ID).copy_from(&minus_u);
    // the attitude moves the antenna's velocity and, through the lever arm, its position
    let l_n = c_nb * lever_b;
    h.fixed_view_mut::<1, 3>(0, PHI_ID)
        .copy_from(&(minus_u * skew(&rot_n) + turn * skew(&l_n)));
    h.fixed_view_mut::<1, 3>(0, BG_ID)
        .copy_from(&(g.u_n.transpose() * c_nb * skew(lever_b)));
    Some(Ranging {
        m: Measurement {
            kind: Kind::Doppler,
            z: Vector1::new(rate + clock[DRIFT] - sat.rate_m_s),
            h,
            r: Matrix1::new(sat.rate_var),
        },
        clock_h,
        satellite: sat.id,
    })
}

/// `d(C_en v_n) / d(dr_n)`: the Earth-frame velocity's change with a north and east position
/// error (the NED frame turns with latitude and longitude), columns north, east, down.
fn frame_turn(s: &NavState, c: &Matrix3<f64>, v_n: &Vector3<f64>) -> Matrix3<f64> {
    let e = EarthAt::new(s.lat_rad, s.height_m, &s.v_n);
    let (n, ea, d) = (c.column(0), c.column(1), c.column(2));
    let (sl, cl) = s.lat_rad.sin_cos();
    let d_lat = d * v_n.x - n * v_n.z;
    let d_lon = -ea * (sl * v_n.x) + (n * sl + d * cl) * v_n.y - ea * (cl * v_n.z);
    let mut m = Matrix3::zeros();
    m.set_column(0, &(d_lat / e.rm_h));
    m.set_column(1, &(d_lon / (e.rn_h * cl)));
    m
}
