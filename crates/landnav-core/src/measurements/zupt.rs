//! Zero-velocity update (the vehicle stands still: `v_n = 0`) and zero angular-rate update
//! (the body turns only with the Earth: the corrected gyro rate equals `C_bn omega_ie_n`, so
//! what remains is the residual gyro bias).

use super::{Kind, Measurement};
use crate::error_state::{skew, BG_ID, PHI_ID, V_ID};
use crate::mechanization::NavState;
use nalgebra::{Matrix3, SMatrix, Vector3};

pub fn zupt(s: &NavState, std_m_s: f64) -> Measurement<3> {
    let mut h = SMatrix::<f64, 3, 21>::zeros();
    h.fixed_view_mut::<3, 3>(0, V_ID)
        .copy_from(&Matrix3::identity());
    Measurement {
        kind: Kind::Zupt,
        z: s.v_n,
        h,
        r: Matrix3::identity() * std_m_s * std_m_s,
    }
}

/// `omega_ib_b`: mean corrected gyro rate over the last interval; `omega_ie_n`: Earth rate.
pub fn zaru(
    s: &NavState,
    omega_ib_b: &Vector3<f64>,
    omega_ie_n: &Vector3<f64>,
    std_rad_s: &Vector3<f64>,
) -> Measurement<3> {
    let c_bn = s.q_nb.inverse().to_rotation_matrix().into_inner();
    let z = omega_ib_b - c_bn * omega_ie_n;
    let mut h = SMatrix::<f64, 3, 21>::zeros();
    h.fixed_view_mut::<3, 3>(0, BG_ID)
        .copy_from(&Matrix3::identity());
    // C_bn_computed = C_bn (I + [phi x]): the predicted Earth rate moves by -C_bn [phi x] omega_ie
    h.fixed_view_mut::<3, 3>(0, PHI_ID)
        .copy_from(&(c_bn * skew(omega_ie_n)));
    Measurement {
        kind: Kind::Zaru,
        z,
        h,
        r: Matrix3::from_diagonal(&std_rad_s.component_mul(std_rad_s)),
    }
}
