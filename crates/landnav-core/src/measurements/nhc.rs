//! Non-holonomic constraint: a wheeled vehicle does not slide sideways or jump, so the lateral
//! and vertical velocity of its reference point in the vehicle frame are zero.
//!
//! `v_v = C_vb (C_bn v_n + omega_nb_b x l_b)`, with `C_vb` the IMU-to-vehicle mounting rotation
//! and `l_b` the reference point (e.g. the rear axle centre) from the IMU, body frame. With
//! `C_bn_computed = C_bn (I + [phi x])`: `dv_b = C_bn dv - C_bn [v_n x] phi`.

use super::{Kind, Measurement};
use crate::error_state::{skew, PHI_ID, V_ID};
use crate::mechanization::NavState;
use nalgebra::{Matrix2, Matrix3, SMatrix, Vector2, Vector3};

/// The reference point's velocity in the vehicle frame, and the rows of its Jacobian against
/// the velocity and attitude errors (3x3 each; row 0 forward, 1 lateral, 2 vertical). Shared
/// with the odometer, which measures row 0.
pub(super) fn vehicle_velocity(
    s: &NavState,
    c_vb: &Matrix3<f64>,
    omega_nb_b: &Vector3<f64>,
    lever_b: &Vector3<f64>,
) -> (Vector3<f64>, Matrix3<f64>, Matrix3<f64>) {
    let c_bn = s.q_nb.inverse().to_rotation_matrix().into_inner();
    let v_v = c_vb * (c_bn * s.v_n + omega_nb_b.cross(lever_b));
    let hv = c_vb * c_bn;
    (v_v, hv, -hv * skew(&s.v_n))
}

/// Jacobian rows `rows` of [`vehicle_velocity`] placed into the error state.
pub(super) fn rows_into<const M: usize>(
    hv: &Matrix3<f64>,
    hphi: &Matrix3<f64>,
    rows: [usize; M],
) -> SMatrix<f64, M, 21> {
    let mut h = SMatrix::<f64, M, 21>::zeros();
    for (r, row) in rows.iter().enumerate() {
        for c in 0..3 {
            h[(r, V_ID + c)] = hv[(*row, c)];
            h[(r, PHI_ID + c)] = hphi[(*row, c)];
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
    let (v_v, hv, hphi) = vehicle_velocity(s, c_vb, omega_nb_b, lever_b);
    Measurement {
        kind: Kind::Nhc,
        z: Vector2::new(v_v.y, v_v.z),
        h: rows_into(&hv, &hphi, [1, 2]),
        r: Matrix2::from_diagonal(&Vector2::new(
            std_lateral_m_s * std_lateral_m_s,
            std_vertical_m_s * std_vertical_m_s,
        )),
    }
}
