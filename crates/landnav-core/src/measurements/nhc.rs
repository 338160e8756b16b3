//! Non-holonomic constraint: a wheeled vehicle does not slide sideways or jump, so the lateral
//! and vertical velocity of its reference point in the vehicle frame are zero.
//!
//! `v_v = C_vb (C_bn v_n + omega_nb_b x l_b)`, with `C_vb` the IMU-to-vehicle mounting rotation
//! and `l_b` the reference point (e.g. the rear axle centre) from the IMU, body frame. With
//! `C_bn_computed = C_bn (I + [phi x])`: `dv_b = C_bn dv - C_bn [v_n x] phi`. The lever-arm
//! rotation term uses the corrected gyro rate, so a residual gyro bias (true minus estimated)
//! adds `C_vb (db_g x l_b) = -C_vb [l_b x] db_g`, as for the GNSS velocity (tested against
//! finite differences).

use super::{Kind, Measurement};
use crate::error_state::{skew, BG_ID, PHI_ID, V_ID};
use crate::mechanization::NavState;
use nalgebra::{Matrix2, Matrix3, SMatrix, Vector2, Vector3};

/// The reference point's velocity in the vehicle frame and its Jacobian blocks against the
/// velocity, attitude and gyro-bias errors (rows 0 forward, 1 lateral, 2 vertical). Shared
/// with the odometer, which measures row 0.
pub(super) struct VehicleVelocity {
    pub v_v: Vector3<f64>,
    pub hv: Matrix3<f64>,
    pub hphi: Matrix3<f64>,
    pub hbg: Matrix3<f64>,
}

pub(super) fn vehicle_velocity(
    s: &NavState,
    c_vb: &Matrix3<f64>,
    omega_nb_b: &Vector3<f64>,
    lever_b: &Vector3<f64>,
) -> VehicleVelocity {
    let c_bn = s.q_nb.inverse().to_rotation_matrix().into_inner();
    let v_v = c_vb * (c_bn * s.v_n + omega_nb_b.cross(lever_b));
    let hv = c_vb * c_bn;
    VehicleVelocity {
        v_v,
        hv,
        hphi: -hv * skew(&s.v_n),
        hbg: -c_vb * skew(lever_b),
    }
}

/// Jacobian rows `rows` of [`vehicle_velocity`] placed into the error state.
pub(super) fn rows_into<const M: usize>(
    vv: &VehicleVelocity,
    rows: [usize; M],
) -> SMatrix<f64, M, 21> {
    let mut h = SMatrix::<f64, M, 21>::zeros();
    for (r, row) in rows.iter().enumerate() {
        for c in 0..3 {
            h[(r, V_ID + c)] = vv.hv[(*row, c)];
            h[(r, PHI_ID + c)] = vv.hphi[(*row, c)];
            h[(r, BG_ID + c)] = vv.hbg[(*row, c)];
        }
    }
    h
}

pub fn measure(
    s: &NavState,
    c_vb: &Matrix3<f64>,
    omega_nb_b: &Vector3<f64>,
    lever_b: &Vector3<f64>,
    std_lateral_m_s: f64,
    std_vertical_m_s: f64,
) -> Measurement<2> {
    let vv = vehicle_velocity(s, c_vb, omega_nb_b, lever_b);
    Measurement {
        kind: Kind::Nhc,
        z: Vector2::new(vv.v_v.y, vv.v_v.z),
        h: rows_into(&vv, [1, 2]),
        r: Matrix2::from_diagonal(&Vector2::new(
            std_lateral_m_s * std_lateral_m_s,
            std_vertical_m_s * std_vertical_m_s,
        )),
    }
}
