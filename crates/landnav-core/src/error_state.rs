//! The 21-state error model of the loosely coupled filter (phi-angle form; Shin 2005, ch. 4;
//! Groves 2013, ch. 14.2).
//!
//! The states and their signs (this is the one place they are defined; the feedback in
//! `integration.rs` and every measurement's `H` follow it):
//!
//! - navigation errors are **computed minus true**: position error in NED metres, velocity
//!   error NED, attitude error `phi` in the nav frame (`C_nb_computed = (I - [phi x]) C_nb`);
//!   feedback subtracts them (`v_n -= dv`, the attitude rotated by `+phi`);
//! - IMU error states are **true minus estimated**: the residual gyro and accelerometer
//!   biases and scale-factor errors, i.e. what the current estimates (subtracted from the raw
//!   increments, `(raw - b dt) / (1 + s)`) still lack; feedback adds them to the estimates.
//!
//! Biases and scale factors are first-order Gauss-Markov processes.

use nalgebra::{Matrix3, SMatrix, SVector, Vector3};

pub const N: usize = 21;
pub const P_ID: usize = 0;
pub const V_ID: usize = 3;
pub const PHI_ID: usize = 6;
pub const BG_ID: usize = 9;
pub const BA_ID: usize = 12;
pub const SG_ID: usize = 15;
pub const SA_ID: usize = 18;

/// The state's blocks of three, by name and first index (the one layout, exported to Python).
pub const BLOCKS: [(&str, usize); 7] = [
    ("position", P_ID),
    ("velocity", V_ID),
    ("attitude", PHI_ID),
    ("gyro_bias", BG_ID),
    ("accel_bias", BA_ID),
    ("gyro_scale", SG_ID),
    ("accel_scale", SA_ID),
];

/// The receiver clock of the tightly coupled filter, in metres of range, computed minus true like
/// the navigation errors. In its measurement models (`measurements::Ranging::clock_h`) and its
/// nominal values the clock is `CLOCK_K` quantities: the receiver clock against the reference
/// system's time (GPS's, where the run has GPS), the inter-system biases of GLONASS, Galileo
/// and BeiDou against it, and the drift (m/s); a satellite of system `k` (0 GPS, 1 GLONASS,
/// 2 Galileo, 3 BeiDou) sees the clock plus bias `k`. As states, after the 21 from
/// `CLOCK_ID`: the clock, the drift, then the bias of each system the run has beside its
/// reference (`tight::ClockLayout`): 23 to 26 states, and after them the satellites' bias
/// slots where they are on (`tight::Slots`). The loosely coupled filter has none.
pub const CLOCK_ID: usize = N;
pub const CLOCK_K: usize = 5;
pub const DRIFT: usize = 4;
pub const SYSTEMS: usize = 4;
/// The state count of the tightly coupled filter with every system.
pub const TIGHT_N: usize = N + CLOCK_K;

/// The receiver clock's random walks: white frequency noise on the bias (m^2/s) and
/// random-walk frequency on the drift (m^2/s^3), the two-state model of Brown and Hwang
/// (1997, sec. 9.3: `S_f = h0 / 2`, `S_g = 2 pi^2 h_-2`, times c^2); the inter-system biases
/// drift slowly (m^2/s).
#[derive(Clone, Copy, Debug)]
pub struct ClockNoise {
    pub bias_psd: f64,
    pub drift_psd: f64,
    pub isb_psd: f64,
}

impl Default for ClockNoise {
    /// A temperature-compensated crystal (Brown and Hwang's h0 = 2e-19, h-2 = 2e-20) and
    /// inter-system biases that wander 1 cm/sqrt(s).
    fn default() -> Self {
        const C2: f64 = crate::earth::C_M_S * crate::earth::C_M_S;
        ClockNoise {
            bias_psd: 2e-19 / 2.0 * C2,
            drift_psd: 2.0 * std::f64::consts::PI.powi(2) * 2e-20 * C2,
            isb_psd: 1e-4,
        }
    }
}

/// The clock states' transition and process noise over `dt` (exact for this model), in the
/// states' order (clock, drift, then the biases): a run with `k` clock states takes their
/// top-left `k x k`.
pub fn clock_transition(
    noise: &ClockNoise,
    dt: f64,
) -> (
    SMatrix<f64, CLOCK_K, CLOCK_K>,
    SMatrix<f64, CLOCK_K, CLOCK_K>,
) {
    let mut phi = SMatrix::<f64, CLOCK_K, CLOCK_K>::identity();
    phi[(0, 1)] = dt;
    let mut q = SMatrix::<f64, CLOCK_K, CLOCK_K>::zeros();
    let (sf, sg) = (noise.bias_psd, noise.drift_psd);
    q[(0, 0)] = sf * dt + sg * dt * dt * dt / 3.0;
    q[(0, 1)] = sg * dt * dt / 2.0;
    q[(1, 0)] = q[(0, 1)];
    q[(1, 1)] = sg * dt;
    for k in 2..CLOCK_K {
        q[(k, k)] = noise.isb_psd * dt;
    }
    (phi, q)
}

pub type Cov = SMatrix<f64, N, N>;
pub type ErrVec = SVector<f64, N>;

/// Noise of the IMU error model, SI units, per body axis (forward, right, down): white noise
/// as root-PSD, Gauss-Markov std and correlation time.
#[derive(Clone, Copy, Debug)]
pub struct ImuNoise {
    /// angle random walk, rad/sqrt(s)
    pub arw: Vector3<f64>,
    /// velocity random walk, m/s/sqrt(s)
    pub vrw: Vector3<f64>,
    /// gyro bias std, rad/s
    pub gb_std: Vector3<f64>,
    /// accelerometer bias std, m/s^2
    pub ab_std: Vector3<f64>,
    /// gyro scale-factor std (ratio)
    pub gs_std: Vector3<f64>,
    /// accelerometer scale-factor std (ratio)
    pub as_std: Vector3<f64>,
    /// correlation time of all four Gauss-Markov processes, s
    pub corr_time_s: f64,
    /// angle random walk added to the roll and pitch axes, rad/sqrt(s): a unit without roll
    /// and pitch gyros (the RGA300CA) feeds zero rates there, and the vehicle's unsensed tilt
    /// rates are this noise (added to phi north and east, exact for a level vehicle)
    pub tilt_arw: f64,
}

/// What the system matrix needs about the interval.
pub struct Dynamics {
    pub c_nb: Matrix3<f64>,
    /// mean corrected specific force and angular rate over the interval, body frame
    pub f_b: Vector3<f64>,
    pub omega_ib_b: Vector3<f64>,
    pub v_n: Vector3<f64>,
    pub lat_rad: f64,
    pub rm_h: f64,
    pub rn_h: f64,
    pub gravity: f64,
    pub omega_ie_n: Vector3<f64>,
    pub omega_en_n: Vector3<f64>,
}

#[inline]
pub fn skew(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[inline]
pub fn set_block(m: &mut Cov, r: usize, c: usize, b: &Matrix3<f64>) {
    m.fixed_view_mut::<3, 3>(r, c).copy_from(b);
}

/// Continuous-time system matrix F of `dx/dt = F x + G w`.
pub fn system_matrix(d: &Dynamics, noise: &ImuNoise) -> Cov {
    let mut f = Cov::zeros();
    let omega_in = d.omega_ie_n + d.omega_en_n;
    set_block(&mut f, P_ID, P_ID, &(-skew(&d.omega_en_n)));
    set_block(&mut f, P_ID, V_ID, &Matrix3::identity());
    // vertical channel: normal gravity decreases upwards by 2 g / R per metre
    f[(V_ID + 2, P_ID + 2)] = 2.0 * d.gravity / (d.rm_h * d.rn_h).sqrt();
    set_block(
        &mut f,
        V_ID,
        V_ID,
        &(-skew(&(2.0 * d.omega_ie_n + d.omega_en_n))),
    );
    set_block(&mut f, V_ID, PHI_ID, &skew(&(d.c_nb * d.f_b)));
    set_block(&mut f, V_ID, BA_ID, &d.c_nb);
    set_block(
        &mut f,
        V_ID,
        SA_ID,
        &(d.c_nb * Matrix3::from_diagonal(&d.f_b)),
    );
    // attitude: the transport rate's dependence on the velocity error
    let mut dw = Matrix3::zeros();
    dw[(0, 1)] = 1.0 / d.rn_h;
    dw[(1, 0)] = -1.0 / d.rm_h;
    dw[(2, 1)] = -d.lat_rad.tan() / d.rn_h;
    set_block(&mut f, PHI_ID, V_ID, &dw);
    set_block(&mut f, PHI_ID, PHI_ID, &(-skew(&omega_in)));
    set_block(&mut f, PHI_ID, BG_ID, &(-d.c_nb));
    set_block(
        &mut f,
        PHI_ID,
        SG_ID,
        &(-d.c_nb * Matrix3::from_diagonal(&d.omega_ib_b)),
    );
    let beta = -1.0 / noise.corr_time_s;
    for i in BG_ID..N {
        f[(i, i)] = beta;
    }
    f
}

/// Spectral density of the driving noise mapped into the error state, `G Q G^T`: block
/// diagonal, one 3x3 block per state block. The white noises are per body axis, so their
/// nav-frame images are `C_nb diag(q) C_nb^T` (full blocks that turn with the vehicle); with
/// equal axes that is `q I` whatever the attitude, and is taken so, exactly. The
/// Gauss-Markov states are body-frame: their blocks are diagonal.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Density {
    pub blocks: [Matrix3<f64>; N / 3],
}

fn nav_image(c_nb: &Matrix3<f64>, root_psd: &Vector3<f64>) -> Matrix3<f64> {
    let q = root_psd.component_mul(root_psd);
    if q.x == q.y && q.y == q.z {
        Matrix3::from_diagonal_element(q.x)
    } else {
        c_nb * Matrix3::from_diagonal(&q) * c_nb.transpose()
    }
}

pub fn noise_density(noise: &ImuNoise, c_nb: &Matrix3<f64>) -> Density {
    let gm = |s: &Vector3<f64>| {
        Matrix3::from_diagonal(&(s.component_mul(s) * (2.0 / noise.corr_time_s)))
    };
    let mut blocks = [Matrix3::zeros(); N / 3];
    blocks[V_ID / 3] = nav_image(c_nb, &noise.vrw);
    blocks[PHI_ID / 3] = nav_image(c_nb, &noise.arw);
    blocks[PHI_ID / 3][(0, 0)] += noise.tilt_arw * noise.tilt_arw;
    blocks[PHI_ID / 3][(1, 1)] += noise.tilt_arw * noise.tilt_arw;
    blocks[BG_ID / 3] = gm(&noise.gb_std);
    blocks[BA_ID / 3] = gm(&noise.ab_std);
    blocks[SG_ID / 3] = gm(&noise.gs_std);
    blocks[SA_ID / 3] = gm(&noise.as_std);
    Density { blocks }
}

impl Density {
    /// Whether the density depends on the attitude (a white noise differs between axes).
    pub fn turns_with(noise: &ImuNoise) -> bool {
        let uneven = |v: &Vector3<f64>| v.x != v.y || v.y != v.z;
        uneven(&noise.arw) || uneven(&noise.vrw)
    }

    pub fn diagonal(&self) -> ErrVec {
        let mut d = ErrVec::zeros();
        for (b, m) in self.blocks.iter().enumerate() {
            for k in 0..3 {
                d[3 * b + k] = m[(k, k)];
            }
        }
        d
    }
}

/// Rows (and columns) below this index of F and Phi are diagonal: the Gauss-Markov states
/// depend only on themselves. The covariance algebra uses it to skip 12 of 21 rows.
pub const DENSE: usize = BG_ID;

/// Transition matrix and process noise over `dt`: `Phi = I + F dt + (F dt)^2 / 2` (the square
/// by 3x3 blocks, F being block sparse) and `Q = Qc dt + (F Qc + Qc F^T) dt^2 / 2 +
/// F Qc F^T dt^3 / 3`, the expansion of the integral of `Phi(s) Qc Phi(s)^T` to third order
/// (Qc block diagonal; every term by blocks).
pub fn discretise(f: &Cov, qc: &Density, dt: f64) -> (Cov, Cov) {
    let fdt = f * dt;
    let mut sq = Cov::zeros();
    // which 3x3 blocks of F dt are not zero, found once (the loops below ask 700 times)
    let mut nz = [[false; N / 3]; N / 3];
    for (bi, row) in nz.iter_mut().enumerate() {
        for (bk, b) in row.iter_mut().enumerate() {
            *b = fdt
                .fixed_view::<3, 3>(3 * bi, 3 * bk)
                .iter()
                .any(|&x| x != 0.0);
        }
    }
    for bi in (0..N).step_by(3) {
        for bk in (0..N).step_by(3) {
            if !nz[bi / 3][bk / 3] {
                continue;
            }
            let a = fdt.fixed_view::<3, 3>(bi, bk).into_owned();
            for bj in (0..N).step_by(3) {
                if nz[bk / 3][bj / 3] {
                    let prod = a * fdt.fixed_view::<3, 3>(bk, bj);
                    let mut dst = sq.fixed_view_mut::<3, 3>(bi, bj);
                    dst += prod;
                }
            }
        }
    }
    let phi = Cov::identity() + fdt + 0.5 * sq;
    let mut q = Cov::zeros();
    for (b, m) in qc.blocks.iter().enumerate() {
        set_block(&mut q, 3 * b, 3 * b, &(m * dt));
    }
    // (F Qc)_ij = F_ij Qc_jj and (Qc F^T)_ij = Qc_ii F_ji^T, block by block
    for bi in (0..N).step_by(3) {
        for bj in (0..N).step_by(3) {
            let mut add = Matrix3::zeros();
            if nz[bi / 3][bj / 3] {
                add += fdt.fixed_view::<3, 3>(bi, bj) * qc.blocks[bj / 3];
            }
            if nz[bj / 3][bi / 3] {
                add += qc.blocks[bi / 3] * fdt.fixed_view::<3, 3>(bj, bi).transpose();
            }
            if add != Matrix3::zeros() {
                let mut dst = q.fixed_view_mut::<3, 3>(bi, bj);
                dst += add * (0.5 * dt);
            }
        }
    }
    // the third-order term F Qc F^T dt^3 / 3 (by blocks): without it Q is indefinite when an
    // attitude noise is large against the velocity noise (g^2 q_phi dt^2 / 4 > q_v, e.g. the
    // unsensed tilt rate of a reduced sensor set), and the covariance loses definiteness
    for bk in (0..N).step_by(3) {
        let qk = qc.blocks[bk / 3];
        for bi in (0..N).step_by(3) {
            if !nz[bi / 3][bk / 3] {
                continue;
            }
            let a = fdt.fixed_view::<3, 3>(bi, bk) * qk;
            for bj in (0..N).step_by(3) {
                if nz[bj / 3][bk / 3] {
                    let prod = a * fdt.fixed_view::<3, 3>(bj, bk).transpose() * (dt / 3.0);
                    let mut dst = q.fixed_view_mut::<3, 3>(bi, bj);
                    dst += prod;
                }
            }
        }
    }
    // the (i, j) and (j, i) blocks were summed in different orders: make Q exactly symmetric
    let q = 0.5 * (q + q.transpose());
    (phi, q)
}

/// `Phi P Phi^T` for a Phi whose rows and columns from [`DENSE`] on are diagonal, at about
/// 40 % of the dense cost; the result is symmetrised.
pub fn propagate(phi: &Cov, p: &Cov) -> Cov {
    // A = Phi P: dense top rows, scaled bottom rows
    let mut a = Cov::zeros();
    let top = phi.fixed_view::<DENSE, N>(0, 0) * p;
    a.fixed_view_mut::<DENSE, N>(0, 0).copy_from(&top);
    for i in DENSE..N {
        let d = phi[(i, i)];
        for j in 0..N {
            a[(i, j)] = d * p[(i, j)];
        }
    }
    // B = A Phi^T: dense left columns, scaled right columns
    let mut b = Cov::zeros();
    let left = a * phi.fixed_view::<DENSE, N>(0, 0).transpose();
    b.fixed_view_mut::<N, DENSE>(0, 0).copy_from(&left);
    for j in DENSE..N {
        let d = phi[(j, j)];
        for i in 0..N {
            b[(i, j)] = a[(i, j)] * d;
        }
    }
    0.5 * (b + b.transpose())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn skew_is_the_cross_product() {
        let a = Vector3::new(1.0, -2.0, 0.5);
        let b = Vector3::new(0.3, 0.7, -1.1);
        assert!((skew(&a) * b - a.cross(&b)).norm() < 1e-15);
    }

    #[test]
    fn sparse_algebra_matches_dense() {
        let mut f = Cov::zeros();
        let mut x = 0.37_f64;
        let mut next = || {
            x = (x * 997.0 + 0.1).fract();
            x - 0.5
        };
        for i in 0..DENSE {
            for j in 0..N {
                f[(i, j)] = next();
            }
        }
        for i in DENSE..N {
            f[(i, i)] = -0.01;
        }
        let mut p = Cov::zeros();
        for i in 0..N {
            for j in 0..N {
                p[(i, j)] = next();
            }
        }
        let p = p * p.transpose();
        let qc = Density {
            blocks: [Matrix3::from_diagonal_element(0.3); N / 3],
        };
        let (phi, q) = discretise(&f, &qc, 0.1);
        let fdt = f * 0.1;
        let phi_dense = Cov::identity() + fdt + 0.5 * fdt * fdt;
        assert!((phi - phi_dense).abs().max() < 1e-14);
        let dense = phi_dense * p * phi_dense.transpose();
        assert!((propagate(&phi, &p) - dense).abs().max() < 1e-12);
        // against the trapezoid rule: they differ in third order, so halving dt divides the
        // difference by eight
        let qd = Cov::from_diagonal(&qc.diagonal());
        let diff = |dt: f64| {
            let (phi, q) = discretise(&f, &qc, dt);
            (q - 0.5 * (phi * qd * phi.transpose() + qd) * dt)
                .abs()
                .max()
        };
        let _ = q;
        let ratio = diff(0.1) / diff(0.05);
        assert!((6.0..10.0).contains(&ratio), "{ratio}");
    }

    /// Per-axis white noise: the nav-frame density is the rotated body density, and the block
    /// discretisation equals the dense third-order formula with that full Qc.
    #[test]
    fn per_axis_noise_turns_with_the_body_and_discretises_as_dense() {
        let noise = ImuNoise {
            arw: Vector3::new(1e-4, 3e-4, 2e-4),
            vrw: Vector3::new(1e-3, 2e-3, 5e-3),
            gb_std: Vector3::new(1e-5, 2e-5, 3e-5),
            ab_std: Vector3::new(1e-3, 2e-3, 3e-3),
            gs_std: Vector3::repeat(1e-4),
            as_std: Vector3::repeat(2e-4),
            corr_time_s: 1000.0,
            tilt_arw: 0.0,
        };
        let c_nb = crate::attitude::dcm_from_euler(&Vector3::new(0.3, -0.2, 2.0));
        let mut d = level_at_rest(
            Vector3::new(0.5, -0.3, -9.8),
            Vector3::new(5e-5, 0.0, -4e-5),
        );
        d.c_nb = c_nb;
        d.omega_ib_b = Vector3::new(0.01, -0.02, 0.1);
        d.v_n = Vector3::new(10.0, 3.0, 0.0);
        let qc = noise_density(&noise, &c_nb);
        // a body-x vibration is seen along the body's x axis in the nav frame
        let x_n = c_nb * Vector3::x();
        let q_v = qc.blocks[V_ID / 3];
        assert!(((q_v * x_n) - x_n * 1e-6).norm() < 1e-18, "{q_v}");
        let f = system_matrix(&d, &noise);
        let dt = 0.2;
        let (_phi, q) = discretise(&f, &qc, dt);
        let mut qd = Cov::zeros();
        for (b, m) in qc.blocks.iter().enumerate() {
            set_block(&mut qd, 3 * b, 3 * b, m);
        }
        let dense = qd * dt
            + (f * qd + qd * f.transpose()) * (dt * dt / 2.0)
            + f * qd * f.transpose() * (dt * dt * dt / 3.0);
        assert!(
            (q - dense).abs().max() < 1e-12 * dense.abs().max(),
            "{}",
            (q - dense).abs().max()
        );
        // equal axes: exactly q I, as before per-axis noise
        let even = ImuNoise {
            arw: Vector3::repeat(2e-4),
            vrw: Vector3::repeat(2e-3),
            ..noise
        };
        assert!(!Density::turns_with(&even) && Density::turns_with(&noise));
        assert_eq!(
            noise_density(&even, &c_nb).blocks[V_ID / 3],
            Matrix3::from_diagonal_element(4e-6)
        );
    }

    /// A level body at rest at 28.6 deg latitude, sensing `f_b` and the Earth rate `omega_ie_n`.
    fn level_at_rest(f_b: Vector3<f64>, omega_ie_n: Vector3<f64>) -> Dynamics {
        Dynamics {
            c_nb: Matrix3::identity(),
            f_b,
            omega_ib_b: Vector3::zeros(),
            v_n: Vector3::zeros(),
            lat_rad: 0.5,
            rm_h: 6.4e6,
            rn_h: 6.4e6,
            gravity: 9.8,
            omega_ie_n,
            omega_en_n: Vector3::zeros(),
        }
    }

    #[test]
    fn process_noise_stays_positive_semidefinite_with_a_large_tilt_noise() {
        // a reduced sensor set: 1 deg/sqrt(s) of unsensed tilt noise against a VRW of
        // 0.04 m/s/sqrt(h); at rest, f_b = -g. The second-order Q alone is indefinite here.
        let noise = ImuNoise {
            arw: Vector3::repeat(2.25 / 60.0 * 0.017453),
            vrw: Vector3::repeat(0.04 / 60.0),
            gb_std: Vector3::repeat(1e-4),
            ab_std: Vector3::repeat(0.03),
            gs_std: Vector3::repeat(1e-3),
            as_std: Vector3::repeat(1e-3),
            corr_time_s: 3600.0,
            tilt_arw: 0.017453,
        };
        let d = level_at_rest(
            Vector3::new(0.0, 0.0, -9.8),
            Vector3::new(7.29e-5 * 0.877, 0.0, -7.29e-5 * 0.479),
        );
        let f = system_matrix(&d, &noise);
        let qc = noise_density(&noise, &d.c_nb);
        let (_phi, q) = discretise(&f, &qc, 0.2);
        let eig = q.symmetric_eigen().eigenvalues;
        let (lo, hi) = (eig.min(), eig.max());
        assert!(lo > -1e-12 * hi, "min eigenvalue {lo} of Q (max {hi})");
        // and the velocity-attitude block the third-order term repairs is positive definite
        let vphi = q.fixed_view::<6, 6>(V_ID, V_ID).into_owned();
        assert!(vphi.cholesky().is_some());
    }

    #[test]
    fn gauss_markov_discretisation_keeps_the_stationary_variance() {
        let noise = ImuNoise {
            arw: Vector3::zeros(),
            vrw: Vector3::zeros(),
            gb_std: Vector3::repeat(1e-4),
            ab_std: Vector3::zeros(),
            gs_std: Vector3::zeros(),
            as_std: Vector3::zeros(),
            corr_time_s: 100.0,
            tilt_arw: 0.0,
        };
        let d = level_at_rest(Vector3::zeros(), Vector3::zeros());
        let f = system_matrix(&d, &noise);
        let (phi, q) = discretise(&f, &noise_density(&noise, &d.c_nb), 0.1);
        let mut p = Cov::zeros();
        p[(BG_ID, BG_ID)] = 1e-8;
        for _ in 0..10_000 {
            p = phi * p * phi.transpose() + q;
        }
        // a Gauss-Markov process started at its stationary variance stays there
        assert!(
            (p[(BG_ID, BG_ID)] / 1e-8 - 1.0).abs() < 1e-3,
            "{}",
            p[(BG_ID, BG_ID)]
        );
    }
}
