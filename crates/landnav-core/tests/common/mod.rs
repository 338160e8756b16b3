//! What the run tests share: the filter settings of a tactical-grade unit on a car.

use landnav_core::error_state::ImuNoise;
use landnav_core::integration::Config;
use nalgebra::{Matrix3, Vector3};

pub fn config() -> Config {
    Config {
        cov_dt_s: 0.2,
        noise: ImuNoise {
            arw: Vector3::repeat(0.1f64.to_radians() / 60.0),
            vrw: Vector3::repeat(0.05 / 60.0),
            gb_std: Vector3::repeat(5f64.to_radians() / 3600.0),
            ab_std: Vector3::repeat(1e-3 * 9.8),
            gs_std: Vector3::repeat(1e-3),
            as_std: Vector3::repeat(1e-3),
            corr_time_s: 3600.0,
            tilt_arw: 0.0,
        },
        gnss_lever_b: Vector3::zeros(),
        use_gnss_velocity: false,
        c_vb: Matrix3::identity(),
        vehicle_lever_b: Vector3::zeros(),
        use_nhc: true,
        nhc_std_m_s: 0.1,
        nhc_vertical_std_m_s: 0.1,
        use_zupt: true,
        zupt_std_m_s: 0.01,
        zaru_std_rad_s: Vector3::repeat(0.01f64.to_radians()),
        zupt_speed_max_m_s: 0.5,
        odometer_scale: 0.0,
        odometer_std_m_s: 0.1,
        gate: [f64::INFINITY, 15.1, 18.4, 21.1],
        gnss_reject_limit: 5,
        divergence_sigma: 1e3,
        divergence_s: 10.0,
        tilt_moving: false,
        check_spd: true,
        nominal_output: true,
        clock: Default::default(),
        clock_init: Default::default(),
        sat_bias: Default::default(),
    }
}
