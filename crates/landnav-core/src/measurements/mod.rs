//! Measurement models, one file each. Every model returns `Option<Measurement<M>>` with the
//! innovation `z = predicted - measured = H x + v`, its Jacobian `H` against the error state
//! and the noise covariance `R`; `None` when it does not apply.

pub mod gnss_position;
pub mod gnss_velocity;
pub mod nhc;
pub mod odometer;
pub mod tilt;
pub mod zupt;

use crate::error_state::N;
use nalgebra::{SMatrix, SVector};

/// Which model produced an update (the code is written to the updates table).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u8)]
pub enum Kind {
    GnssPosition = 0,
    GnssVelocity = 1,
    Zupt = 2,
    Zaru = 3,
    Nhc = 4,
    Odometer = 5,
    Tilt = 6,
}

pub struct Measurement<const M: usize> {
    pub kind: Kind,
    pub z: SVector<f64, M>,
    pub h: SMatrix<f64, M, N>,
    pub r: SMatrix<f64, M, M>,
}
