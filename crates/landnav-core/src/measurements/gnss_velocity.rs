//! GNSS antenna velocity: `v_ant = v_n + C_nb (omega_nb_b x l_b)`, with the lever-arm rotation
//! term. Its errors: `dv + [C_nb (omega x l) x] phi - C_nb [l x] db_g` (to first order).

use super::{Kind, Measurement};
use crate::error_state::{skew, BG_ID, PHI_ID, V_ID};
use crate::mechanization::NavState;
use nalgebra::{Matrix3, SMatrix, Vector3};

pub fn measure(
    s: &NavState,
    omega_nb_b: &Vector3<f64>,
    lever_b: &Vector3<f64>,
    v_fix: &Vector3<f64>,
    std_ned: &Vector3<f64>,
) -> Measurement<3> {
    let c_nb = s.q_nb.to_rotation_matrix().into_inner();
    let rot_n = c_nb * omega_nb_b.cross(lever_b);
    let z = s.v_n + rot_n - v_fix;
    let mut hm = SMatrix::<f64, 3, 21>::zeros();
    hm.fixed_view_mut::<3, 3>(0, V_ID)
        .copy_from(&Matrix3::identity());
    hm.fixed_view_mut::<3, 3>(0, PHI_ID)
        .copy_from(&skew(&rot_n));
    hm.fixed_view_mut::<3, 3>(0, BG_ID)
        .copy_from(&(-c_nb * skew(lever_b)));
    Measurement {
        kind: Kind::GnssVelocity,
        z,
        h: hm,
        r: Matrix3::from_diagonal(&std_ned.component_mul(std_ned)),
    }
}
