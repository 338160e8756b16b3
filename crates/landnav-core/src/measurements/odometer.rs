//! Odometer / wheel speed: the forward speed of the vehicle reference point. The measured
//! speed is divided by `1 + scale_factor` (the odometer's known scale-factor error). The
//! velocity and its Jacobian are the non-holonomic constraint's, forward row.

use super::nhc::{rows_into, vehicle_velocity};
use super::{Kind, Measurement};
use crate::mechanization::NavState;
use nalgebra::{Matrix1, Matrix3, Vector1, Vector3};

pub fn measure(
    s: &NavState,
    c_vb: &Matrix3<f64>,
    omega_nb_b: &Vector3<f64>,
    lever_b: &Vector3<f64>,
    speed_m_s: f64,
    scale_factor: f64,
    std_m_s: f64,
) -> Measurement<1> {
    let vv = vehicle_velocity(s, c_vb, omega_nb_b, lever_b);
    Measurement {
        kind: Kind::Odometer,
        z: Vector1::new(vv.v_v.x - speed_m_s / (1.0 + scale_factor)),
        h: rows_into(&vv, [0]),
        r: Matrix1::new(std_m_s * std_m_s),
    }
}
