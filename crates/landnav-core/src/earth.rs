//! WGS84 earth model: radii of curvature, Somigliana normal gravity with its height term,
//! Earth rate and transport rate in the NED frame (NIMA TR8350.2, ch. 3 and 4).

use nalgebra::{Matrix3, Vector3};

/// Semi-major axis (m).
pub const A_M: f64 = 6_378_137.0;
/// Flattening.
pub const F: f64 = 1.0 / 298.257_223_563;
/// First eccentricity squared, f (2 - f).
pub const E2: f64 = F * (2.0 - F);
/// Earth rotation rate (rad/s).
pub const OMEGA_IE_RAD_S: f64 = 7.292_115e-5;
/// Earth gravitational constant GM (m^3/s^2), including the atmosphere.
pub const GM_M3_S2: f64 = 3.986_004_418e14;
/// Normal gravity at the equator (m/s^2).
pub const GAMMA_E_M_S2: f64 = 9.780_325_335_9;
/// Normal gravity at the poles (m/s^2).
pub const GAMMA_P_M_S2: f64 = 9.832_184_937_8;
/// Semi-minor axis (m).
pub const B_M: f64 = A_M * (1.0 - F);
/// Somigliana's constant k = b gamma_p / (a gamma_e) - 1.
pub const K_SOMIGLIANA: f64 = B_M * GAMMA_P_M_S2 / (A_M * GAMMA_E_M_S2) - 1.0;
/// m = omega^2 a^2 b / GM.
pub const M_RATIO: f64 = OMEGA_IE_RAD_S * OMEGA_IE_RAD_S * A_M * A_M * B_M / GM_M3_S2;

/// Meridian (north-south) and prime-vertical (east-west) radii of curvature (m).
#[inline]
pub fn radii_m(lat_rad: f64) -> (f64, f64) {
    let s = lat_rad.sin();
    let w2 = 1.0 - E2 * s * s;
    let w = w2.sqrt();
    let rn = A_M / w;
    let rm = A_M * (1.0 - E2) / (w2 * w);
    (rm, rn)
}

/// Normal gravity magnitude (m/s^2) at geodetic latitude and ellipsoidal height:
/// Somigliana's closed formula on the ellipsoid, then the second-order height expansion of
/// TR8350.2 eq. 4-3. Includes the centrifugal acceleration; points down along the normal.
#[inline]
pub fn normal_gravity_m_s2(lat_rad: f64, height_m: f64) -> f64 {
    let s2 = lat_rad.sin().powi(2);
    normal_gravity_from_sin2(s2, height_m)
}

#[inline]
fn normal_gravity_from_sin2(s2: f64, height_m: f64) -> f64 {
    normal_gravity_with_w(s2, (1.0 - E2 * s2).sqrt(), height_m)
}

/// Normal gravity given sin^2(lat) and w = sqrt(1 - e^2 sin^2(lat)), shared with the radii.
#[inline]
fn normal_gravity_with_w(s2: f64, w: f64, height_m: f64) -> f64 {
    let g0 = GAMMA_E_M_S2 * (1.0 + K_SOMIGLIANA * s2) / w;
    g0 * (1.0 - 2.0 / A_M * (1.0 + F + M_RATIO - 2.0 * F * s2) * height_m
        + 3.0 / (A_M * A_M) * height_m * height_m)
}

/// Earth rate resolved in NED (rad/s).
#[inline]
pub fn omega_ie_n(lat_rad: f64) -> Vector3<f64> {
    Vector3::new(
        OMEGA_IE_RAD_S * lat_rad.cos(),
        0.0,
        -OMEGA_IE_RAD_S * lat_rad.sin(),
    )
}

/// Transport rate (rotation of NED relative to ECEF) resolved in NED (rad/s).
#[inline]
pub fn omega_en_n(lat_rad: f64, height_m: f64, v_n: &Vector3<f64>) -> Vector3<f64> {
    let (rm, rn) = radii_m(lat_rad);
    transport_rate(lat_rad.tan(), rm + height_m, rn + height_m, v_n)
}

#[inline]
fn transport_rate(tan_lat: f64, rm_h: f64, rn_h: f64, v_n: &Vector3<f64>) -> Vector3<f64> {
    transport_rate_inv(tan_lat, 1.0 / rm_h, 1.0 / rn_h, v_n)
}

/// Transport rate from the reciprocal radii (the hot loop keeps those, saving divisions).
#[inline]
pub(crate) fn transport_rate_inv(
    tan_lat: f64,
    inv_rm_h: f64,
    inv_rn_h: f64,
    v_n: &Vector3<f64>,
) -> Vector3<f64> {
    Vector3::new(
        v_n.y * inv_rn_h,
        -v_n.x * inv_rm_h,
        -v_n.y * tan_lat * inv_rn_h,
    )
}

/// Everything the mechanization needs about the earth at one point, computed with one set
/// of trigonometric calls.
#[derive(Clone, Copy, Debug)]
pub struct EarthAt {
    /// Meridian radius plus height (m).
    pub rm_h: f64,
    /// Prime-vertical radius plus height (m).
    pub rn_h: f64,
    /// 1 / rm_h and 1 / rn_h.
    pub inv_rm_h: f64,
    pub inv_rn_h: f64,
    pub cos_lat: f64,
    pub tan_lat: f64,
    pub gravity_n: Vector3<f64>,
    pub omega_ie_n: Vector3<f64>,
    pub omega_en_n: Vector3<f64>,
}

impl EarthAt {
    #[inline]
    pub fn new(lat_rad: f64, height_m: f64, v_n: &Vector3<f64>) -> Self {
        let (s, c) = lat_rad.sin_cos();
        let w2 = 1.0 - E2 * s * s;
        let w = w2.sqrt();
        let rn_h = A_M / w + height_m;
        let rm_h = A_M * (1.0 - E2) / (w2 * w) + height_m;
        let g = normal_gravity_with_w(s * s, w, height_m);
        let (inv_rm_h, inv_rn_h) = (1.0 / rm_h, 1.0 / rn_h);
        let tan_lat = s / c;
        EarthAt {
            rm_h,
            rn_h,
            inv_rm_h,
            inv_rn_h,
            cos_lat: c,
            tan_lat,
            gravity_n: Vector3::new(0.0, 0.0, g),
            omega_ie_n: Vector3::new(OMEGA_IE_RAD_S * c, 0.0, -OMEGA_IE_RAD_S * s),
            omega_en_n: transport_rate_inv(tan_lat, inv_rm_h, inv_rn_h, v_n),
        }
    }
}

/// Speed of light (m/s), as the GNSS interface specifications define it.
pub const C_M_S: f64 = 299_792_458.0;

/// ECEF position (m) of a geodetic latitude, longitude (rad) and ellipsoidal height (m).
#[inline]
pub fn ecef_from_llh(lat_rad: f64, lon_rad: f64, height_m: f64) -> Vector3<f64> {
    let (sl, cl) = lat_rad.sin_cos();
    let (so, co) = lon_rad.sin_cos();
    let rn = A_M / (1.0 - E2 * sl * sl).sqrt();
    Vector3::new(
        (rn + height_m) * cl * co,
        (rn + height_m) * cl * so,
        (rn * (1.0 - E2) + height_m) * sl,
    )
}

/// The rotation from NED at a latitude and longitude into ECEF (its columns are north, east
/// and down in ECEF).
#[inline]
pub fn c_en(lat_rad: f64, lon_rad: f64) -> Matrix3<f64> {
    let (sl, cl) = lat_rad.sin_cos();
    let (so, co) = lon_rad.sin_cos();
    Matrix3::new(
        -sl * co,
        -so,
        -cl * co, //
        -sl * so,
        co,
        -cl * so, //
        cl,
        0.0,
        -sl,
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    // Published values: TR8350.2 table 3.4 (derived constants) and eq. 4-1 endpoints.
    #[test]
    fn gravity_at_equator_and_pole_match_tr8350() {
        assert!((normal_gravity_m_s2(0.0, 0.0) - 9.780_325_335_9).abs() < 1e-10);
        let pole = normal_gravity_m_s2(std::f64::consts::FRAC_PI_2, 0.0);
        assert!((pole - 9.832_184_937_8).abs() < 1e-9);
        // TR8350.2: m = 0.00344978650684, k = 0.00193185265241
        assert!((M_RATIO - 0.003_449_786_506_84).abs() < 1e-13);
        // k derives from the 10-decimal gamma_e, gamma_p: agreement to their rounding.
        assert!((K_SOMIGLIANA - 0.001_931_852_652_41).abs() < 1e-11);
    }

    #[test]
    fn gravity_height_gradient_is_free_air() {
        // About -3.086e-6 s^-2 near the surface (free-air gradient).
        let g0 = normal_gravity_m_s2(0.785, 0.0);
        let g1 = normal_gravity_m_s2(0.785, 100.0);
        let grad = (g1 - g0) / 100.0;
        assert!((grad + 3.086e-6).abs() < 0.01e-6, "{grad}");
    }

    #[test]
    fn radii_at_equator_and_pole() {
        let (rm, rn) = radii_m(0.0);
        assert!((rn - A_M).abs() < 1e-6);
        assert!((rm - A_M * (1.0 - E2)).abs() < 1e-6);
        let (rm, rn) = radii_m(std::f64::consts::FRAC_PI_2);
        // At the pole both equal a^2 / b.
        assert!((rm - A_M * A_M / B_M).abs() < 1e-6);
        assert!((rn - A_M * A_M / B_M).abs() < 1e-6);
    }

    #[test]
    fn earth_at_agrees_with_the_separate_functions() {
        let v = Vector3::new(12.0, -7.0, 0.3);
        let e = EarthAt::new(0.7, 250.0, &v);
        let (rm, rn) = radii_m(0.7);
        assert!((e.rm_h - rm - 250.0).abs() < 1e-9 && (e.rn_h - rn - 250.0).abs() < 1e-9);
        assert!((e.gravity_n.z - normal_gravity_m_s2(0.7, 250.0)).abs() < 1e-15);
        assert!((e.omega_ie_n - omega_ie_n(0.7)).norm() < 1e-20);
        assert!((e.omega_en_n - omega_en_n(0.7, 250.0, &v)).norm() < 1e-18);
    }

    #[test]
    fn ecef_on_the_axes_and_ned_along_the_normal() {
        let p = ecef_from_llh(0.0, 0.0, 10.0);
        assert!((p - Vector3::new(A_M + 10.0, 0.0, 0.0)).norm() < 1e-9);
        let q = ecef_from_llh(std::f64::consts::FRAC_PI_2, 0.3, 0.0);
        assert!((q - Vector3::new(0.0, 0.0, B_M)).norm() < 1e-6);
        // a metre up along the normal moves the ECEF point by minus the down column
        let (lat, lon) = (0.7, -1.9);
        let c = c_en(lat, lon);
        let d = ecef_from_llh(lat, lon, 101.0) - ecef_from_llh(lat, lon, 100.0);
        assert!((d + c.column(2)).norm() < 1e-9);
        // and a northward arc of 1 m along the north column
        let (rm, _) = radii_m(lat);
        let n = ecef_from_llh(lat + 0.5 / (rm + 100.0), lon, 100.0)
            - ecef_from_llh(lat - 0.5 / (rm + 100.0), lon, 100.0);
        assert!((n - c.column(0)).norm() < 1e-8);
        assert!((c.transpose() * c - Matrix3::identity()).abs().max() < 1e-15);
    }
}
