//! Roll and pitch measured by an inclinometer (e.g. the Crossbow RGA300CA's angle outputs).
//!
//! Only the third row of `C_nb` (the body axes' down components) fixes roll and pitch:
//! `roll = atan2(c32, c33)`, `pitch = atan2(-c31, hypot(c32, c33))`. With
//! `C_true = (I + [phi x]) C_computed` that row moves by `[-phi_e, phi_n, 0] C`, so the
//! innovation `z = computed - measured = -J phi`, `J` the angles' derivative by that row
//! times the row's by `phi`.

use super::{Kind, Measurement};
use crate::error_state::PHI_ID;
use crate::mechanization::NavState;
use nalgebra::{Matrix2, RowVector3, SMatrix, Vector2};
use std::f64::consts::PI;

fn wrap(a: f64) -> f64 {
    (a + PI).rem_euclid(2.0 * PI) - PI
}

pub fn measure(s: &NavState, roll_pitch: (f64, f64), std_rad: (f64, f64)) -> Measurement<2> {
    let c = s.q_nb.to_rotation_matrix().into_inner();
    let r: RowVector3<f64> = c.row(2).into();
    let h23 = r[1] * r[1] + r[2] * r[2];
    let s23 = h23.sqrt();
    let roll = r[1].atan2(r[2]);
    let pitch = (-r[0]).atan2(s23);
    // d(roll, pitch) / d(row 3)
    let d_roll = RowVector3::new(0.0, r[2] / h23, -r[1] / h23);
    let d_pitch = RowVector3::new(-s23, r[0] * r[1] / s23, r[0] * r[2] / s23);
    // d(row 3) / d(phi_n), d(phi_e): rows [0, 1, 0] C and [-1, 0, 0] C
    let dn: RowVector3<f64> = c.row(1).into();
    let de: RowVector3<f64> = -c.row(0);
    let mut h = SMatrix::<f64, 2, 21>::zeros();
    for (i, d) in [d_roll, d_pitch].iter().enumerate() {
        h[(i, PHI_ID)] = -d.dot(&dn);
        h[(i, PHI_ID + 1)] = -d.dot(&de);
    }
    Measurement {
        kind: Kind::Tilt,
        z: Vector2::new(wrap(roll - roll_pitch.0), pitch - roll_pitch.1),
        h,
        r: Matrix2::from_diagonal(&Vector2::new(std_rad.0 * std_rad.0, std_rad.1 * std_rad.1)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::attitude::{euler_from_quat, quat_from_euler, quat_from_rotvec};
    use nalgebra::Vector3;

    fn state(rpy: Vector3<f64>) -> NavState {
        NavState {
            lat_rad: 0.5,
            lon_rad: 0.1,
            height_m: 10.0,
            v_n: Vector3::zeros(),
            q_nb: quat_from_euler(&rpy),
        }
    }

    #[test]
    fn jacobian_matches_finite_differences() {
        for rpy in [
            Vector3::new(0.0, 0.0, 0.0),
            Vector3::new(0.1, -0.2, 2.5),
            Vector3::new(-0.4, 0.3, -1.0),
            Vector3::new(3.0, 0.2, 0.7),
        ] {
            let s = state(rpy);
            let m = measure(&s, (rpy.x, rpy.y), (1.0, 1.0));
            assert!(m.z.norm() < 1e-12);
            for axis in 0..3 {
                let eps = 1e-6;
                let mut phi = Vector3::zeros();
                phi[axis] = eps;
                // the state whose computed attitude errs by phi: true = (I + [phi x]) computed
                let comp = quat_from_rotvec(&phi).inverse() * s.q_nb;
                let e = euler_from_quat(&comp);
                let mut dx = nalgebra::SVector::<f64, 21>::zeros();
                dx[PHI_ID + axis] = eps;
                let pred = m.h * dx;
                assert!(
                    (wrap(e.x - rpy.x) - pred[0]).abs() < 1e-11,
                    "roll, axis {axis}, {rpy:?}"
                );
                assert!(
                    (e.y - rpy.y - pred[1]).abs() < 1e-11,
                    "pitch, axis {axis}, {rpy:?}"
                );
            }
        }
    }
}
