//! Measurement models, one file each. Every model returns `Option<Measurement<M>>` with the
//! innovation `z = predicted - measured = H x + v`, its Jacobian `H` against the error state
//! and the noise covariance `R`; `None` when it does not apply.

pub mod doppler;
pub mod gnss_position;
pub mod gnss_velocity;
pub mod nhc;
pub mod odometer;
pub mod pseudorange;
pub mod satellite;
pub mod tilt;
pub mod zupt;

use crate::error_state::{CLOCK_K, N};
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
    Pseudorange = 7,
    Doppler = 8,
}

impl Kind {
    /// Every kind, in the order of its code.
    pub const ALL: [Kind; 9] = [
        Kind::GnssPosition,
        Kind::GnssVelocity,
        Kind::Zupt,
        Kind::Zaru,
        Kind::Nhc,
        Kind::Odometer,
        Kind::Tilt,
        Kind::Pseudorange,
        Kind::Doppler,
    ];

    /// The name in the updates table and in the configuration.
    pub fn name(self) -> &'static str {
        match self {
            Kind::GnssPosition => "gnss_position",
            Kind::GnssVelocity => "gnss_velocity",
            Kind::Zupt => "zupt",
            Kind::Zaru => "zaru",
            Kind::Nhc => "nhc",
            Kind::Odometer => "odometer",
            Kind::Tilt => "tilt",
            Kind::Pseudorange => "pseudorange",
            Kind::Doppler => "doppler",
        }
    }
}

pub struct Measurement<const M: usize> {
    pub kind: Kind,
    pub z: SVector<f64, M>,
    pub h: SMatrix<f64, M, N>,
    pub r: SMatrix<f64, M, M>,
}

/// A satellite's measurement of the tightly coupled filter: the navigation part as the other
/// models give it, the coefficients of the clock states (`error_state::CLOCK_ID` on) and the
/// satellite it came from.
pub struct Ranging {
    pub m: Measurement<1>,
    pub clock_h: [f64; CLOCK_K],
    pub satellite: u32,
}
