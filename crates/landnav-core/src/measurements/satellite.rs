//! What the tightly coupled filter is given per satellite and epoch, and the line of sight
//! both of its models share.
//!
//! The caller (which knows the ephemerides and the atmosphere) gives the satellite's position
//! and velocity at the signal's transmission time in the Earth frame of that time, and the
//! measurements already corrected for what does not depend on the receiver's state: the
//! pseudorange plus the satellite clock, less the group delay, the ionosphere and the
//! troposphere; the range rate (-lambda D) plus the satellite clock drift, less the Sagnac rate.
//! The models add the Earth's rotation during the signal's travel (Sagnac) here, where the
//! receiver's position is known.

use crate::earth::{c_en, ecef_from_llh, C_M_S, OMEGA_IE_RAD_S};
use crate::mechanization::NavState;
use nalgebra::{Matrix3, Vector3};

#[derive(Clone, Copy, Debug)]
pub struct Satellite {
    /// 0 GPS, 1 GLONASS, 2 Galileo, 3 BeiDou (`error_state::CLOCK_ID` layout)
    pub system: usize,
    /// the caller's number for the satellite (reported with each update)
    pub id: u32,
    pub pos_e: Vector3<f64>,
    pub vel_e: Vector3<f64>,
    pub range_m: f64,
    pub range_var_m2: f64,
    /// the part of `range_var_m2` that is slow (the atmosphere models' errors): a bias state's
    /// where the satellite has one (`tight::Slots`)
    pub slow_var_m2: f64,
    /// NaN: no Doppler
    pub rate_m_s: f64,
    pub rate_var: f64,
}

/// The receiver-to-satellite geometry at the antenna: range, unit line of sight in ECEF and
/// NED, the satellite's velocity in the receiving frame, the rotation into NED.
pub struct Sight {
    pub range_m: f64,
    pub u_e: Vector3<f64>,
    pub u_n: Vector3<f64>,
    pub sat_vel_e: Vector3<f64>,
    pub c_en: Matrix3<f64>,
}

/// The geometry for an antenna at `r + C_nb l_b`; the satellite rotated by the Earth's turn
/// during the signal's travel (two iterations of the light time: millimetres).
pub fn sight(s: &NavState, lever_b: &Vector3<f64>, sat: &Satellite) -> Sight {
    let c = c_en(s.lat_rad, s.lon_rad);
    let ant = ecef_from_llh(s.lat_rad, s.lon_rad, s.height_m) + c * (s.q_nb * lever_b);
    let mut tau = (sat.pos_e - ant).norm() / C_M_S;
    let mut rot = Matrix3::identity();
    for _ in 0..2 {
        let (sn, cs) = (OMEGA_IE_RAD_S * tau).sin_cos();
        rot = Matrix3::new(cs, sn, 0.0, -sn, cs, 0.0, 0.0, 0.0, 1.0);
        tau = (rot * sat.pos_e - ant).norm() / C_M_S;
    }
    let d = rot * sat.pos_e - ant;
    let range_m = d.norm();
    let u_e = d / range_m;
    Sight {
        range_m,
        u_e,
        u_n: c.transpose() * u_e,
        sat_vel_e: rot * sat.vel_e,
        c_en: c,
    }
}
