//! Attitude algebra in landnav's conventions, as thin named functions over nalgebra.
//!
//! Euler angles are ZYX (yaw, then pitch, then roll): `C_nb = Rz(yaw) Ry(pitch) Rx(roll)`,
//! so `C_nb` rotates body (forward-right-down) vectors into NED. The quaternion `q_nb` is the
//! same rotation. Rotation vectors `phi` give `q = [cos(|phi|/2), sin(|phi|/2) phi/|phi|]`.

use nalgebra::{Matrix3, Quaternion, Rotation3, UnitQuaternion, Vector3};

/// Roll, pitch, yaw (rad).
pub type Euler = Vector3<f64>;

/// `C_nb` from roll, pitch, yaw (rad).
pub fn dcm_from_euler(rpy: &Euler) -> Matrix3<f64> {
    let (sr, cr) = rpy.x.sin_cos();
    let (sp, cp) = rpy.y.sin_cos();
    let (sy, cy) = rpy.z.sin_cos();
    Matrix3::new(
        cp * cy,
        sr * sp * cy - cr * sy,
        cr * sp * cy + sr * sy,
        cp * sy,
        sr * sp * sy + cr * cy,
        cr * sp * sy - sr * cy,
        -sp,
        sr * cp,
        cr * cp,
    )
}

/// Roll, pitch, yaw (rad) from `C_nb`; yaw in (-pi, pi], pitch in [-pi/2, pi/2].
/// Pitch uses atan2 rather than asin so that it keeps full precision near +-90 deg.
pub fn euler_from_dcm(c_nb: &Matrix3<f64>) -> Euler {
    let roll = c_nb[(2, 1)].atan2(c_nb[(2, 2)]);
    let pitch = (-c_nb[(2, 0)]).atan2((c_nb[(2, 1)].powi(2) + c_nb[(2, 2)].powi(2)).sqrt());
    let yaw = c_nb[(1, 0)].atan2(c_nb[(0, 0)]);
    Vector3::new(roll, pitch, yaw)
}

/// `q_nb` from `C_nb` (nalgebra's robust rotation-matrix conversion).
pub fn quat_from_dcm(c_nb: &Matrix3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*c_nb))
}

/// `C_nb` from `q_nb`.
pub fn dcm_from_quat(q_nb: &UnitQuaternion<f64>) -> Matrix3<f64> {
    q_nb.to_rotation_matrix().into_inner()
}

/// `q_nb` from roll, pitch, yaw (rad).
pub fn quat_from_euler(rpy: &Euler) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z)
}

/// Roll, pitch, yaw (rad) from `q_nb`: [`euler_from_dcm`] on the five DCM elements it needs,
/// written out in the quaternion's components (this runs once per epoch in the hot loop).
#[inline]
pub fn euler_from_quat(q_nb: &UnitQuaternion<f64>) -> Euler {
    let (w, x, y, z) = (q_nb.w, q_nb.i, q_nb.j, q_nb.k);
    let c11 = w * w + x * x - y * y - z * z;
    let c21 = 2.0 * (x * y + w * z);
    let c31 = 2.0 * (x * z - w * y);
    let c32 = 2.0 * (y * z + w * x);
    let c33 = w * w - x * x - y * y + z * z;
    Vector3::new(
        atan2(c32, c33),
        atan2(-c31, (c32 * c32 + c33 * c33).sqrt()),
        atan2(c21, c11),
    )
}

/// `y.atan2(x)` through the one-argument arc tangent of the ratio that is at most one in
/// size (the identity `atan2(y, x) = sign(y) pi/2 - atan(x/y)` for |y| > |x|). Within 2 ulp of
/// the libm atan2 and about twice as fast; it runs three times per epoch in the hot loop.
/// Returns +pi (not -pi) for y = -0 and x < 0, keeping yaw in (-pi, pi].
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    use std::f64::consts::{FRAC_PI_2, PI};
    if x.abs() >= y.abs() {
        if x == 0.0 {
            return 0.0; // both zero
        }
        let a = (y / x).atan();
        if x > 0.0 {
            a
        } else if y >= 0.0 {
            a + PI
        } else {
            a - PI
        }
    } else {
        let a = (x / y).atan();
        if y > 0.0 {
            FRAC_PI_2 - a
        } else {
            -FRAC_PI_2 - a
        }
    }
}

/// Quaternion of a rotation vector (rad). Exact for any angle; uses the series near zero.
#[inline]
pub fn quat_from_rotvec(phi: &Vector3<f64>) -> UnitQuaternion<f64> {
    let a2 = phi.norm_squared();
    let (c, k) = if a2 < 1e-4 {
        // cos(a/2) and sin(a/2)/a to the 4th order: the next terms, a^6/46080 and a^6/645120,
        // are below 3e-17 for a < 0.01 rad; this saves the trigonometry in the hot loop
        (
            1.0 - a2 / 8.0 + a2 * a2 / 384.0,
            0.5 - a2 / 48.0 + a2 * a2 / 3840.0,
        )
    } else {
        let a = a2.sqrt();
        let (s, c) = (0.5 * a).sin_cos();
        (c, s / a)
    };
    UnitQuaternion::new_unchecked(Quaternion::new(c, k * phi.x, k * phi.y, k * phi.z))
}

/// Rotation vector (rad) of a quaternion, angle in [0, pi].
pub fn rotvec_from_quat(q: &UnitQuaternion<f64>) -> Vector3<f64> {
    // Take the short way round: q and -q are the same rotation.
    let q = if q.w < 0.0 {
        -q.into_inner()
    } else {
        q.into_inner()
    };
    let s = q.imag().norm();
    if s < 1e-12 {
        return q.imag() * (2.0 / q.w);
    }
    let angle = 2.0 * s.atan2(q.w);
    q.imag() * (angle / s)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn close(a: &Matrix3<f64>, b: &Matrix3<f64>, tol: f64) -> bool {
        (a - b).abs().max() < tol
    }

    #[test]
    fn dcm_matches_the_product_of_elementary_rotations() {
        let rpy = Vector3::new(0.3, -0.4, 2.5);
        let rz = Rotation3::from_axis_angle(&Vector3::z_axis(), rpy.z);
        let ry = Rotation3::from_axis_angle(&Vector3::y_axis(), rpy.y);
        let rx = Rotation3::from_axis_angle(&Vector3::x_axis(), rpy.x);
        let c = (rz * ry * rx).into_inner();
        assert!(close(&c, &dcm_from_euler(&rpy), 1e-15));
        assert!(close(&dcm_from_quat(&quat_from_euler(&rpy)), &c, 1e-15));
    }

    #[test]
    fn round_trips_to_1e12() {
        for &(r, p, y) in &[
            (0.1, 0.2, 0.3),
            (-3.0, 1.5, -3.1),
            (2.0, -1.2, 0.0),
            (0.0, 0.0, 3.1),
        ] {
            let rpy = Vector3::new(r, p, y);
            let c = dcm_from_euler(&rpy);
            assert!((euler_from_dcm(&c) - rpy).abs().max() < 1e-12);
            let q = quat_from_dcm(&c);
            assert!(close(&dcm_from_quat(&q), &c, 1e-12));
            assert!((euler_from_quat(&q) - rpy).abs().max() < 1e-12);
            let phi = rotvec_from_quat(&q);
            assert!(quat_from_rotvec(&phi).angle_to(&q) < 1e-12);
        }
    }

    #[test]
    fn atan2_matches_libm() {
        let mut worst: f64 = 0.0;
        for i in 0..200_000 {
            let a = i as f64 * 0.000_031_415_9 - 3.2;
            for r in [1e-9, 0.3, 1.0, 7.0, 1e6] {
                let (y, x) = (r * a.sin(), r * a.cos());
                let d = (atan2(y, x) - y.atan2(x)).abs();
                let d = d.min((d - 2.0 * std::f64::consts::PI).abs()); // -pi vs +pi
                worst = worst.max(d / y.atan2(x).abs().max(1e-300) / f64::EPSILON);
            }
        }
        assert!(worst <= 2.0, "worst {worst} ulp");
        assert_eq!(atan2(0.0, 0.0), 0.0);
        assert_eq!(atan2(0.0, -1.0), std::f64::consts::PI);
        assert_eq!(atan2(1.0, 0.0), std::f64::consts::FRAC_PI_2);
    }

    #[test]
    fn small_rotation_vector_series_matches_closed_form() {
        for phi in [
            Vector3::new(3e-5, -2e-5, 1e-5),
            Vector3::new(0.006, -0.007, 0.004),
        ] {
            let q = quat_from_rotvec(&phi);
            let exact = UnitQuaternion::from_scaled_axis(phi);
            assert!((q.into_inner() - exact.into_inner()).norm() < 1e-16);
            assert!((rotvec_from_quat(&q) - phi).norm() < 1e-16);
        }
    }
}
