//! GNSS antenna position. The antenna is at `r + C_nb l_b`; with `C_nb_computed = (I - [phi x]) C_nb`
//! the predicted antenna position errs by `dr + [C_nb l_b x] phi`.

use super::{Kind, Measurement};
use crate::error_state::{skew, PHI_ID, P_ID};
use crate::mechanization::NavState;
use nalgebra::{Matrix3, SMatrix, Vector3};
use std::f64::consts::PI;

/// `rm_h`, `rn_h`: radii plus height at the state; `lat, lon, h` the fix (rad, m); `std_ned` (m).
pub fn measure(
    s: &NavState,
    rm_h: f64,
    rn_h: f64,
    lever_b: &Vector3<f64>,
    fix: (f64, f64, f64),
    std_ned: &Vector3<f64>,
) -> Measurement<3> {
    let (lat, lon, h) = fix;
    let l_n = s.q_nb * lever_b;
    let dlon = (s.lon_rad - lon + PI).rem_euclid(2.0 * PI) - PI;
    let z = Vector3::new(
        (s.lat_rad - lat) * rm_h + l_n.x,
        dlon * rn_h * s.lat_rad.cos() + l_n.y,
        -(s.height_m - h) + l_n.z,
    );
    let mut hm = SMatrix::<f64, 3, 21>::zeros();
    hm.fixed_view_mut::<3, 3>(0, P_ID)
        .copy_from(&Matrix3::identity());
    hm.fixed_view_mut::<3, 3>(0, PHI_ID).copy_from(&skew(&l_n));
    Measurement {
        kind: Kind::GnssPosition,
        z,
        h: hm,
        r: Matrix3::from_diagonal(&std_ned.component_mul(std_ned)),
    }
}
