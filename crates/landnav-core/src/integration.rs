//! The loosely coupled GNSS/INS run: strapdown mechanization at the IMU rate, the error-state
//! covariance at a lower fixed rate, updates (GNSS position and velocity, ZUPT and ZARU, the
//! non-holonomic constraint, odometer) with closed-loop feedback, and the RTS smoother.
//!
//! Why the covariance runs slower than the mechanization: the error dynamics of a land
//! vehicle change over seconds, not milliseconds, so evaluating `F` from the mean specific
//! force and rate of each covariance interval (`Config::cov_dt_s`: 0.2 s, 5 Hz, by default)
//! loses nothing measurable (5, 10 and 20 Hz agree within 0.3 %), and it makes the 21x21
//! algebra 40 times cheaper at 200 Hz.
//!
//! What the smoother stores, and why: one record per covariance epoch with `Phi`, the prior
//! and posterior covariances and the fed-back correction, packed (`smoother::Store`: upper
//! triangles, the diagonal rows of `Phi` as diagonals; 684 doubles, 5.5 kB). At 5 Hz an hour
//! is 18 000 records, about 0.1 GB; states at the IMU rate are not stored (the smoothed
//! solution is given at the covariance epochs, where the corrections are known).

use crate::attitude::{euler_from_quat, quat_from_rotvec};
use crate::earth::EarthAt;
use crate::error_state::{
    self as es, ClockNoise, Cov, Dynamics, ErrVec, ImuNoise, BA_ID, BG_ID, CLOCK_K, N, PHI_ID,
    P_ID, SA_ID, SG_ID, V_ID,
};
use crate::filter;
use crate::measurements::satellite::Satellite;
use crate::measurements::{
    doppler, gnss_position, gnss_velocity, nhc, odometer, pseudorange, tilt, zupt, Kind,
    Measurement,
};
use crate::mechanization::{step, ImuIncrement, NavState};
use crate::smoother::{rts_chunk, Carry, Records, Store};
use crate::tight::{self, ClockInit, ClockLayout, SatBias, Slots};
use nalgebra::{Matrix3, SMatrix, SVector, Vector3};
use std::fmt;

/// Filter settings, SI units.
#[derive(Clone, Debug)]
pub struct Config {
    pub cov_dt_s: f64,
    pub noise: ImuNoise,
    /// GNSS antenna from the IMU, body frame (m)
    pub gnss_lever_b: Vector3<f64>,
    pub use_gnss_velocity: bool,
    /// IMU-to-vehicle rotation (vehicle x forward, y right, z down)
    pub c_vb: Matrix3<f64>,
    /// vehicle reference point (non-holonomic constraint, odometer) from the IMU, body frame (m)
    pub vehicle_lever_b: Vector3<f64>,
    pub use_nhc: bool,
    pub nhc_std_m_s: f64,
    pub nhc_vertical_std_m_s: f64,
    pub use_zupt: bool,
    pub zupt_std_m_s: f64,
    /// per body axis
    pub zaru_std_rad_s: Vector3<f64>,
    /// a ZUPT needs the IMU's stillness and a filter speed below this (m/s): a vehicle
    /// cruising smoothly can look still to the IMU alone
    pub zupt_speed_max_m_s: f64,
    pub odometer_scale: f64,
    pub odometer_std_m_s: f64,
    /// chi-square gate for 1, 2, 3 degrees of freedom (index 0 unused); infinity disables
    pub gate: [f64; 4],
    /// after this many GNSS fixes in a row rejected by the gate, the next one is taken with
    /// the position covariance widened by its innovation: a filter that has drifted must not
    /// lock its only absolute aid out (0 disables the recovery)
    pub gnss_reject_limit: usize,
    /// a filter whose normalised innovations stay beyond this many sigma ...
    pub divergence_sigma: f64,
    /// ... for this long (s) has diverged
    pub divergence_s: f64,
    /// take inclinometer samples while moving too (with the stds given); otherwise only where
    /// a ZUPT applies: the angles of a levelling inclinometer are wrong while accelerating
    pub tilt_moving: bool,
    /// verify after every epoch that the covariance is symmetric positive definite (a
    /// Cholesky factorisation; for tests and debugging, about 1 us an epoch)
    pub check_spd: bool,
    /// also return the nominal state at every IMU record and every fix time, as propagated
    /// (before that time's updates): with the covariance epochs' corrections it gives the
    /// solution at any time (`Output::nominal`)
    pub nominal_output: bool,
    /// the tightly coupled filter's receiver clock: its noise and how it starts
    pub clock: ClockNoise,
    pub clock_init: ClockInit,
    /// the satellites' range bias states (`tight` module docs)
    pub sat_bias: SatBias,
}

/// Initial state, IMU error estimates and their standard deviations.
#[derive(Clone, Debug)]
pub struct Init {
    pub time_s: f64,
    pub state: NavState,
    /// gyro bias (rad/s), accel bias (m/s^2), gyro scale, accel scale
    pub imu_errors: [Vector3<f64>; 4],
    pub std: ErrVec,
}

/// Measurements of a run, time-ordered, flat slices (3 values per row for vectors).
pub struct Inputs<'a> {
    pub imu: ImuChunk<'a>,
    /// IMU record ending the interval that preceded the initial time
    pub prev: Option<ImuIncrement>,
    pub aid: Aiding<'a>,
}

/// The tightly coupled filter's measurements: the satellites of GNSS epoch `k` (the times
/// `Aiding::gnss_t`) are `satellites[offsets[k]..offsets[k + 1]]`.
#[derive(Clone, Copy)]
pub struct RawAiding<'a> {
    pub offsets: &'a [usize],
    pub satellites: &'a [Satellite],
}

#[derive(Clone, Copy, Debug)]
pub struct UpdateRecord {
    pub time_s: f64,
    pub kind: Kind,
    pub dim: usize,
    pub z: [f64; 3],
    pub nis: f64,
    pub accepted: bool,
    /// accepted by the recovery after repeated rejections, not by the gate
    pub forced: bool,
    /// the satellite's number (`Satellite::id`) for a pseudorange or Doppler, else 0
    pub satellite: u32,
}

/// One output epoch: state (lat, lon, h, v_n, roll, pitch, yaw), the 21 state stds with the
/// attitude part as roll, pitch, yaw std, and the IMU error estimates.
#[derive(Clone, Copy, Debug)]
pub struct Epoch {
    pub time_s: f64,
    pub state: [f64; 9],
    pub std: [f64; N],
    pub imu_errors: [f64; 12],
}

pub struct Output {
    pub forward: Vec<Epoch>,
    pub smoothed: Vec<Epoch>,
    pub updates: Vec<UpdateRecord>,
    pub timing: Timing,
    /// GNSS fixes not used because they lie outside the processed span: at or before the
    /// initial time, and after the last IMU record (counted, never moved into the span)
    pub gnss_outside: (usize, usize),
    /// with `Config::nominal_output`: rows of `NOMINAL_COLS`, time and the 9 navigation states
    /// (as `Epoch::state`), at every IMU record and fix time, before that time's updates
    pub nominal: Vec<f64>,
    /// the tightly coupled filter's clock at each forward epoch: rows of `CLOCK_COLS`, time, the
    /// clock's quantities (`error_state::CLOCK_ID`) and their stds (0: no state, as the
    /// reference's own bias; empty when loose)
    pub clock: Vec<f64>,
    /// receiver clock resets detected (a jump of all pseudoranges together)
    pub clock_resets: usize,
    /// satellites given a range bias state, and pseudoranges of satellites that found no slot
    pub bias_slots: (usize, usize),
}

/// Width of a row of `Output::clock`.
pub const CLOCK_COLS: usize = 1 + 2 * CLOCK_K;

/// Width of a row of `Output::nominal`: time and the 9 navigation states.
pub const NOMINAL_COLS: usize = 10;

/// Where the run's time went (s). Mechanization is the rest: `total - propagation - updates - smoothing`.
#[derive(Clone, Copy, Debug, Default)]
pub struct Timing {
    pub total: f64,
    pub propagation: f64,
    pub updates: f64,
    pub smoothing: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub enum RunError {
    Diverged { time_s: f64, sigma: f64, kind: Kind },
    NotPositiveDefinite { time_s: f64 },
    NonFinite { time_s: f64, kind: Kind },
    Input(String),
}

impl fmt::Display for RunError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Diverged { time_s, sigma, kind } => write!(
                f,
                "the filter diverged at {time_s:.3} s: {kind:?} innovations beyond {sigma:.0} sigma for the divergence period"
            ),
            Self::NotPositiveDefinite { time_s } => write!(f, "covariance lost positive definiteness at {time_s:.3} s"),
            Self::NonFinite { time_s, kind } => write!(
                f,
                "the state or covariance became non-finite at {time_s:.3} s in a {} update",
                kind.name()
            ),
            Self::Input(s) => write!(f, "{s}"),
        }
    }
}

impl std::error::Error for RunError {}

struct Nominal {
    s: NavState,
    errs: [Vector3<f64>; 4],
    /// the receiver clock (tightly coupled only; `error_state::CLOCK_ID`) and where its states are
    clock: [f64; CLOCK_K],
    layout: ClockLayout,
    /// the satellites' range biases (tightly coupled, `SatBias::on`)
    slots: Slots,
}

impl Nominal {
    fn correct(&self, raw: &ImuIncrement) -> ImuIncrement {
        let [bg, ba, sg, sa] = &self.errs;
        let dt = raw.dt_s;
        ImuIncrement {
            dtheta_b: (raw.dtheta_b - bg * dt).component_div(&(Vector3::repeat(1.0) + sg)),
            dv_b: (raw.dv_b - ba * dt).component_div(&(Vector3::repeat(1.0) + sa)),
            dt_s: dt,
        }
    }

    /// Closed-loop feedback of an estimated error (signs: `error_state` module docs; the
    /// clock states, computed minus true, are subtracted).
    fn feedback<const S: usize>(&mut self, dx: &SVector<f64, S>) {
        for k in 0..CLOCK_K {
            if let Some(i) = self.layout.state(k) {
                self.clock[k] -= dx[i];
            }
        }
        for j in 0..self.slots.count {
            self.slots.value_m[j] -= dx[self.slots.first + j];
        }
        let e = EarthAt::new(self.s.lat_rad, self.s.height_m, &self.s.v_n);
        self.s.lat_rad -= dx[P_ID] / e.rm_h;
        self.s.lon_rad -= dx[P_ID + 1] / (e.rn_h * e.cos_lat);
        self.s.height_m += dx[P_ID + 2];
        self.s.v_n -= dx.fixed_rows::<3>(V_ID);
        // C_true = (I + [phi x]) C_computed
        let phi: Vector3<f64> = dx.fixed_rows::<3>(PHI_ID).into();
        self.s.q_nb = quat_from_rotvec(&phi) * self.s.q_nb;
        for (g, id) in [BG_ID, BA_ID, SG_ID, SA_ID].iter().enumerate() {
            self.errs[g] += dx.fixed_rows::<3>(*id);
        }
    }

    fn state_row(&self) -> [f64; 9] {
        let rpy = euler_from_quat(&self.s.q_nb);
        let s = &self.s;
        [
            s.lat_rad, s.lon_rad, s.height_m, s.v_n.x, s.v_n.y, s.v_n.z, rpy.x, rpy.y, rpy.z,
        ]
    }

    fn errors_row(&self) -> [f64; 12] {
        let mut o = [0.0; 12];
        for g in 0..4 {
            o[3 * g..3 * g + 3].copy_from_slice(self.errs[g].as_slice());
        }
        o
    }
}

/// Standard deviations with the attitude error expressed as roll, pitch, yaw: the horizontal
/// `phi` rotated into the heading frame (exact for small errors and level attitude).
fn std_row(p_diag_and_ne: (&ErrVec, f64), yaw: f64) -> [f64; N] {
    let (d, p_ne) = p_diag_and_ne;
    let mut o = [0.0; N];
    for i in 0..N {
        o[i] = d[i].max(0.0).sqrt();
    }
    let (s, c) = yaw.sin_cos();
    let (pnn, pee) = (d[PHI_ID], d[PHI_ID + 1]);
    o[PHI_ID] = (c * c * pnn + 2.0 * c * s * p_ne + s * s * pee)
        .max(0.0)
        .sqrt();
    o[PHI_ID + 1] = (s * s * pnn - 2.0 * c * s * p_ne + c * c * pee)
        .max(0.0)
        .sqrt();
    o
}

struct Divergence {
    timing: Timing,
    /// per measurement kind: since when its innovations are beyond the divergence sigma
    since: [Option<f64>; 9],
    gnss_rejected_in_row: usize,
}

/// The IMU records of a run, or of one chunk of it (flat slices, 3 values per row).
#[derive(Clone, Copy)]
pub struct ImuChunk<'a> {
    pub imu_t: &'a [f64],
    pub dtheta: &'a [f64],
    pub dv: &'a [f64],
    pub stationary: &'a [bool],
}

/// The aiding measurements of a whole run (small beside the IMU's: they are given once).
#[derive(Clone, Copy)]
pub struct Aiding<'a> {
    pub gnss_t: &'a [f64],
    pub gnss_llh: &'a [f64],
    pub gnss_std: &'a [f64],
    pub gnss_vel: Option<(&'a [f64], &'a [f64])>,
    pub odo_t: &'a [f64],
    pub odo_speed: &'a [f64],
    /// inclinometer roll and pitch (rad, 2 per row) and their stds (rad; infinite: unused)
    pub tilt_t: &'a [f64],
    pub tilt_rp: &'a [f64],
    pub tilt_std: &'a [f64],
    /// satellites per GNSS epoch (the tightly coupled filter; `None`: loosely coupled)
    pub raw: Option<RawAiding<'a>>,
}

impl<'a> Aiding<'a> {
    /// GNSS positions (lat, lon, h and their stds N, E, D per row) and nothing else.
    pub fn gnss_only(gnss_t: &'a [f64], gnss_llh: &'a [f64], gnss_std: &'a [f64]) -> Self {
        Aiding {
            gnss_t,
            gnss_llh,
            gnss_std,
            gnss_vel: None,
            odo_t: &[],
            odo_speed: &[],
            tilt_t: &[],
            tilt_rp: &[],
            tilt_std: &[],
            raw: None,
        }
    }
}

/// What the forward pass produced since the last [`Forward::drain`]: the smoother's packed
/// records (`smoother::Store` layout, one per forward epoch), the forward epochs, the
/// updates and (with `Config::nominal_output`) the nominal rows.
pub struct Drained {
    pub records: Vec<f64>,
    pub forward: Vec<Epoch>,
    pub updates: Vec<UpdateRecord>,
    pub nominal: Vec<f64>,
    /// rows of `CLOCK_COLS` (tightly coupled only)
    pub clock: Vec<f64>,
}

/// The forward pass, resumable: fed the IMU records chunk by chunk it gives, bit for bit,
/// what one call over all of them gives ([`run`] is this with one chunk). A run of days
/// keeps only a chunk of IMU records in memory, and its smoother records can go to disk
/// between chunks ([`Forward::drain`], [`smooth_chunk`]).
pub struct Forward<const S: usize = N> {
    cfg: Config,
    qc: es::Density,
    ps: Pass<S>,
    /// time of the last record fed (the initial time before any)
    t: f64,
    next_cov: f64,
    /// the next GNSS fix
    g: usize,
    gnss_before: usize,
    /// IMU records fed so far (for messages)
    fed: usize,
    elapsed_s: f64,
}

impl<const S: usize> Forward<S> {
    /// `prev`: the IMU record ending the interval before the initial time (raw, as measured).
    pub fn new(
        cfg: &Config,
        init: &Init,
        prev: &ImuIncrement,
        aid: &Aiding,
    ) -> Result<Self, RunError> {
        let ng = aid.gnss_t.len();
        if aid.gnss_llh.len() != 3 * ng || aid.gnss_std.len() != 3 * ng {
            return Err(RunError::Input("GNSS arrays differ in length".into()));
        }
        let t = init.time_s;
        let layout = aid
            .raw
            .map_or(ClockLayout::none(), |r| ClockLayout::of(r.satellites));
        let slots = Slots::new(N + layout.states, cfg.sat_bias.on && aid.raw.is_some());
        if S != N + layout.states + slots.count {
            return Err(RunError::Input(format!(
                "a filter of {S} states for {} clock and {} bias states",
                layout.states, slots.count
            )));
        }
        if let Some(raw) = &aid.raw {
            let ok = raw.offsets.len() == ng + 1
                && raw.offsets.windows(2).all(|w| w[0] <= w[1])
                && raw.offsets.last() == Some(&raw.satellites.len());
            if !ok {
                return Err(RunError::Input(
                    "satellite offsets do not match the GNSS epochs".into(),
                ));
            }
        }
        let nom = Nominal {
            s: init.state,
            errs: init.imu_errors,
            clock: [0.0; CLOCK_K],
            layout,
            slots,
        };
        let prev = nom.correct(prev);
        let mut p = SMatrix::<f64, S, S>::zeros();
        for i in 0..N {
            p[(i, i)] = init.std[i] * init.std[i];
        }
        // the clock starts unknown: the first satellites set it (`tight::initialise`)
        for i in N..S {
            p[(i, i)] = 1.0;
        }
        // a fix at the initial time itself would duplicate the initial epoch: start after it
        let g = aid.gnss_t.partition_point(|&tg| tg <= t + 1e-9);
        let mut ps = Pass {
            nom,
            p,
            prev,
            dv_n_prev: Vector3::zeros(),
            acc_th: Vector3::zeros(),
            acc_dv: Vector3::zeros(),
            acc_dt: 0.0,
            records: Store::with_rows(es::DENSE, layout.states, slots.count, 0),
            forward: Vec::new(),
            nominal: Vec::new(),
            updates: Vec::new(),
            div: Divergence {
                timing: Timing::default(),
                since: [None; 9],
                gnss_rejected_in_row: 0,
            },
            o: aid.odo_t.partition_point(|&to| to < t - 1e-9),
            a: aid.tilt_t.partition_point(|&ta| ta < t - 1e-9),
            clock_set: tight::ClockSet::default(),
            clock: Vec::new(),
        };
        // the initial record (the smoother's starting point)
        ps.records
            .push(&SMatrix::identity(), &ps.p, &ps.p, &SVector::zeros());
        ps.forward.push(epoch_row(t, &ps.nom, &ps.p));
        Ok(Forward {
            cfg: cfg.clone(),
            // the density of equal-axis white noise does not depend on the attitude: once
            qc: es::noise_density(&cfg.noise, &Matrix3::identity()),
            ps,
            t,
            next_cov: t + cfg.cov_dt_s,
            g,
            gnss_before: g,
            fed: 0,
            elapsed_s: 0.0,
        })
    }

    /// Room for `records` more IMU records and their epochs (one allocation, not doublings).
    fn reserve(&mut self, records: usize, span_s: f64, fixes: usize) {
        let epochs = (span_s / self.cfg.cov_dt_s) as usize + fixes + 2;
        self.ps.forward.reserve(epochs);
        self.ps.records.reserve(epochs);
        if self.cfg.nominal_output {
            self.ps
                .nominal
                .reserve(NOMINAL_COLS * (records + fixes + 1));
        }
    }

    /// Runs the forward pass over the next IMU records (times after those fed before).
    pub fn feed(&mut self, aid: &Aiding, imu: &ImuChunk) -> Result<(), RunError> {
        let n = imu.imu_t.len();
        if imu.dtheta.len() != 3 * n || imu.dv.len() != 3 * n || imu.stationary.len() != n {
            return Err(RunError::Input("IMU arrays differ in length".into()));
        }
        let started = std::time::Instant::now();
        // room for the chunk's epochs at once: a chunk's Vecs grown by doubling would hold
        // up to twice their size, and copy it
        if let Some(&last) = imu.imu_t.last() {
            let fixes =
                aid.gnss_t[self.g.min(aid.gnss_t.len())..].partition_point(|&tg| tg <= last + 1e-9);
            self.reserve(n, last - self.t, fixes);
        }
        let cfg = &self.cfg;
        let ps = &mut self.ps;
        let ng = aid.gnss_t.len();
        let (mut t, mut g, mut next_cov) = (self.t, self.g, self.next_cov);
        let raw = |k: usize, t_prev: f64| ImuIncrement {
            dtheta_b: Vector3::from_column_slice(&imu.dtheta[3 * k..3 * k + 3]),
            dv_b: Vector3::from_column_slice(&imu.dv[3 * k..3 * k + 3]),
            dt_s: imu.imu_t[k] - t_prev,
        };
        let result = (|| {
            for k in 0..n {
                let t_k = imu.imu_t[k];
                let mut inc = ps.nom.correct(&raw(k, t));
                if inc.dt_s.is_nan() || inc.dt_s <= 0.0 {
                    return Err(RunError::Input(format!(
                        "IMU record {}: time does not increase",
                        self.fed + k
                    )));
                }
                // GNSS fixes inside this interval: split the increment at each (linear in time)
                while g < ng && aid.gnss_t[g] <= t_k + 1e-9 {
                    // strictly inside (t, t_k] by construction: every earlier fix was consumed
                    let tg = aid.gnss_t[g];
                    let lam = ((tg - t) / inc.dt_s).clamp(0.0, 1.0);
                    if lam > 1e-9 {
                        let part = ImuIncrement {
                            dtheta_b: inc.dtheta_b * lam,
                            dv_b: inc.dv_b * lam,
                            dt_s: inc.dt_s * lam,
                        };
                        ps.advance(&part);
                        inc = ImuIncrement {
                            dtheta_b: inc.dtheta_b * (1.0 - lam),
                            dv_b: inc.dv_b * (1.0 - lam),
                            dt_s: inc.dt_s * (1.0 - lam),
                        };
                    }
                    t = tg;
                    if cfg.nominal_output {
                        ps.record_nominal(t);
                    }
                    let at_cov = t >= next_cov - 1e-6;
                    ps.epoch(cfg, &self.qc, aid, imu.stationary[k], Some(g), at_cov, t)?;
                    if at_cov {
                        next_cov +=
                            cfg.cov_dt_s * ((t - next_cov) / cfg.cov_dt_s + 1.0).floor().max(1.0);
                    }
                    g += 1;
                }
                if inc.dt_s > 1e-9 {
                    ps.advance(&inc);
                }
                t = t_k;
                if cfg.nominal_output {
                    ps.record_nominal(t);
                }
                if t >= next_cov - 1e-6 && ps.acc_dt > 0.0 {
                    ps.epoch(cfg, &self.qc, aid, imu.stationary[k], None, true, t)?;
                    next_cov +=
                        cfg.cov_dt_s * ((t - next_cov) / cfg.cov_dt_s + 1.0).floor().max(1.0);
                }
            }
            Ok(())
        })();
        (self.t, self.g, self.next_cov) = (t, g, next_cov);
        self.fed += n;
        self.elapsed_s += started.elapsed().as_secs_f64();
        result
    }

    /// Values per smoother record in [`Drained::records`].
    pub fn record_stride(&self) -> usize {
        self.ps.records.stride()
    }

    /// Takes what the pass produced since the last call.
    pub fn drain(&mut self) -> Drained {
        Drained {
            records: self.ps.records.take(),
            forward: std::mem::take(&mut self.ps.forward),
            updates: std::mem::take(&mut self.ps.updates),
            nominal: std::mem::take(&mut self.ps.nominal),
            clock: std::mem::take(&mut self.ps.clock),
        }
    }

    /// Receiver clock resets detected so far.
    pub fn clock_resets(&self) -> usize {
        self.ps.clock_set.resets
    }

    /// Satellites given a range bias state so far, and pseudoranges without one.
    pub fn bias_slots(&self) -> (usize, usize) {
        let s = &self.ps.nom.slots;
        (s.assigned, s.without)
    }

    /// The fixes outside the processed span (at or before the initial time, after the last
    /// record fed) and the pass's timing (`smoothing` and `total` without the smoother).
    pub fn finish(&self, aid: &Aiding) -> ((usize, usize), Timing) {
        let mut timing = self.ps.div.timing;
        timing.total = self.elapsed_s;
        ((self.gnss_before, aid.gnss_t.len() - self.g), timing)
    }
}

/// The smoothed epochs of a chunk of forward epochs and their records (as drained), given
/// the carry from the chunk after it (`None` for the run's last chunk); returns the carry for
/// the chunk before. `carried_time_s`: the time of the carried record (for messages).
pub fn smooth_chunk(
    records: &[f64],
    forward: &[Epoch],
    carry: Option<Carry<N>>,
    carried_time_s: f64,
) -> Result<(Vec<Epoch>, Option<Carry<N>>), RunError> {
    smooth_chunk_of::<N>(records, forward, carry, carried_time_s)
}

/// [`smooth_chunk`] for a filter of `S` states.
pub fn smooth_chunk_of<const S: usize>(
    records: &[f64],
    forward: &[Epoch],
    carry: Option<Carry<S>>,
    carried_time_s: f64,
) -> Result<(Vec<Epoch>, Option<Carry<S>>), RunError> {
    smooth_records::<S>(
        records,
        S.saturating_sub(N),
        0,
        forward,
        carry,
        carried_time_s,
    )
}

/// [`smooth_chunk_of`] for records of `clock` clock states and `bias` bias states after them.
fn smooth_records<const S: usize>(
    records: &[f64],
    clock: usize,
    bias: usize,
    forward: &[Epoch],
    carry: Option<Carry<S>>,
    carried_time_s: f64,
) -> Result<(Vec<Epoch>, Option<Carry<S>>), RunError> {
    let recs = Records::<S>::with_rows(es::DENSE, clock, bias, records)
        .filter(|r| r.len() == forward.len())
        .ok_or_else(|| {
            RunError::Input("smoother records and forward epochs differ in number".into())
        })?;
    let (sm, carry) = rts_chunk(recs, carry).map_err(|k| RunError::NotPositiveDefinite {
        time_s: forward.get(k).map_or(carried_time_s, |e| e.time_s),
    })?;
    let smoothed = forward
        .iter()
        .zip(&sm)
        .map(|(f, (ds, var))| {
            let (ds, var) = (
                ds.fixed_rows::<N>(0).into_owned(),
                var.fixed_rows::<N>(0).into_owned(),
            );
            smoothed_row(f.time_s, &f.state, &f.imu_errors, &ds, &var)
        })
        .collect();
    Ok((smoothed, carry))
}

/// Runs the forward filter and the smoother over the whole data set: tightly coupled when
/// `Aiding::raw` gives satellites (the clock states beside the 21), else loosely coupled.
pub fn run(cfg: &Config, init: &Init, inp: &Inputs) -> Result<Output, RunError> {
    // tightly coupled: the clock, the drift and a bias per system beside the reference, and
    // the satellites' bias slots where they are on
    const B: usize = tight::BIAS_SLOTS;
    let clock = inp.aid.raw.map(|r| ClockLayout::of(r.satellites).states);
    match (clock, cfg.sat_bias.on) {
        (None, _) => run_with::<N>(cfg, init, inp),
        (Some(2), false) => run_with::<{ N + 2 }>(cfg, init, inp),
        (Some(3), false) => run_with::<{ N + 3 }>(cfg, init, inp),
        (Some(4), false) => run_with::<{ N + 4 }>(cfg, init, inp),
        (Some(_), false) => run_with::<{ es::TIGHT_N }>(cfg, init, inp),
        (Some(2), true) => run_with::<{ N + 2 + B }>(cfg, init, inp),
        (Some(3), true) => run_with::<{ N + 3 + B }>(cfg, init, inp),
        (Some(4), true) => run_with::<{ N + 4 + B }>(cfg, init, inp),
        (Some(_), true) => run_with::<{ es::TIGHT_N + B }>(cfg, init, inp),
    }
}

fn run_with<const S: usize>(cfg: &Config, init: &Init, inp: &Inputs) -> Result<Output, RunError> {
    let (imu, aid) = (inp.imu, inp.aid);
    let n = imu.imu_t.len();
    let prev = match &inp.prev {
        Some(pr) => *pr,
        None if n > 0 && imu.dtheta.len() >= 3 && imu.dv.len() >= 3 => ImuIncrement {
            dtheta_b: Vector3::from_column_slice(&imu.dtheta[..3]),
            dv_b: Vector3::from_column_slice(&imu.dv[..3]),
            dt_s: imu.imu_t[0] - init.time_s,
        },
        None => return Err(RunError::Input("no IMU records".into())),
    };
    let mut fw = Forward::<S>::new(cfg, init, &prev, &aid)?;
    fw.feed(&aid, &imu)?;
    let (gnss_outside, mut timing) = fw.finish(&aid);
    let d = fw.drain();
    let t_smooth = std::time::Instant::now();
    let (clock, bias) = (fw.ps.nom.layout.states, fw.ps.nom.slots.count);
    let (smoothed, _) = smooth_records::<S>(&d.records, clock, bias, &d.forward, None, f64::NAN)?;
    timing.smoothing = t_smooth.elapsed().as_secs_f64();
    timing.total += timing.smoothing;
    Ok(Output {
        forward: d.forward,
        smoothed,
        updates: d.updates,
        timing,
        gnss_outside,
        nominal: d.nominal,
        clock: d.clock,
        clock_resets: fw.clock_resets(),
        bias_slots: fw.bias_slots(),
    })
}

/// The smoother keeps variances only, so the roll/pitch rotation of the smoothed attitude std
/// takes the phi_N-phi_E covariance as zero (their std is then the same for any heading).
fn smoothed_row(
    time_s: f64,
    state: &[f64; 9],
    errs: &[f64; 12],
    ds: &ErrVec,
    var: &ErrVec,
) -> Epoch {
    let lat = state[0];
    let e = EarthAt::new(lat, state[2], &Vector3::new(state[3], state[4], state[5]));
    let q = crate::attitude::quat_from_euler(&Vector3::new(state[6], state[7], state[8]));
    let phi: Vector3<f64> = ds.fixed_rows::<3>(PHI_ID).into();
    let q = quat_from_rotvec(&phi) * q;
    let rpy = euler_from_quat(&q);
    let mut st = [
        state[0] - ds[P_ID] / e.rm_h,
        state[1] - ds[P_ID + 1] / (e.rn_h * e.cos_lat),
        state[2] + ds[P_ID + 2],
        state[3] - ds[V_ID],
        state[4] - ds[V_ID + 1],
        state[5] - ds[V_ID + 2],
        rpy.x,
        rpy.y,
        rpy.z,
    ];
    // a correction that is not finite (a prior that lost its positive definiteness) is no
    // smoothed state: NaN, which the caller replaces by the forward epoch and says so
    if !st.iter().all(|x| x.is_finite()) {
        st = [f64::NAN; 9];
    }
    let mut er = *errs;
    for i in 0..12 {
        er[i] += ds[BG_ID + i];
    }
    Epoch {
        time_s,
        state: st,
        std: std_row((var, 0.0), rpy.z),
        imu_errors: er,
    }
}

fn epoch_row<const S: usize>(time_s: f64, nom: &Nominal, p: &SMatrix<f64, S, S>) -> Epoch {
    let state = nom.state_row();
    let d = ErrVec::from_fn(|i, _| p[(i, i)]);
    Epoch {
        time_s,
        state,
        std: std_row((&d, p[(PHI_ID, PHI_ID + 1)]), state[8]),
        imu_errors: nom.errors_row(),
    }
}

/// The forward pass's state between epochs.
struct Pass<const S: usize> {
    nom: Nominal,
    p: SMatrix<f64, S, S>,
    prev: ImuIncrement,
    dv_n_prev: Vector3<f64>,
    // accumulated since the last covariance epoch
    acc_th: Vector3<f64>,
    acc_dv: Vector3<f64>,
    acc_dt: f64,
    records: Store<S>,
    forward: Vec<Epoch>,
    /// the propagated nominal at IMU and fix times (empty unless `Config::nominal_output`)
    nominal: Vec<f64>,
    updates: Vec<UpdateRecord>,
    div: Divergence,
    /// the next odometer sample
    o: usize,
    /// the next inclinometer sample
    a: usize,
    /// which clock states the satellites have set
    clock_set: tight::ClockSet,
    clock: Vec<f64>,
}

impl<const S: usize> Pass<S> {
    fn record_nominal(&mut self, t: f64) {
        // a fix at an IMU record's time was recorded before its update: keep that one
        let len = self.nominal.len();
        if len >= NOMINAL_COLS && (self.nominal[len - NOMINAL_COLS] - t).abs() < 1e-9 {
            return;
        }
        self.nominal.push(t);
        self.nominal.extend_from_slice(&self.nom.state_row());
    }

    #[inline]
    fn advance(&mut self, inc: &ImuIncrement) {
        let (s, dvn) = step(&self.nom.s, &self.prev, inc, &self.dv_n_prev);
        self.nom.s = s;
        self.dv_n_prev = dvn;
        self.prev = *inc;
        self.acc_th += inc.dtheta_b;
        self.acc_dv += inc.dv_b;
        self.acc_dt += inc.dt_s;
    }

    /// A covariance epoch at `t`: propagation, the fix `gnss` if any, the vehicle
    /// constraints when `constraints`, and the records of the epoch.
    #[allow(clippy::too_many_arguments)]
    fn epoch(
        &mut self,
        cfg: &Config,
        qc: &es::Density,
        inp: &Aiding,
        stationary: bool,
        gnss: Option<usize>,
        constraints: bool,
        t: f64,
    ) -> Result<(), RunError> {
        let Pass {
            nom,
            p,
            acc_th,
            acc_dv,
            acc_dt,
            records,
            forward,
            updates,
            div,
            o,
            a,
            clock_set,
            clock,
            ..
        } = self;

        // propagate the covariance over the accumulated interval
        let t_prop = std::time::Instant::now();
        let s = &nom.s;
        let e = EarthAt::new(s.lat_rad, s.height_m, &s.v_n);
        let c_nb = s.q_nb.to_rotation_matrix().into_inner();
        let (f_b, w_b) = if *acc_dt > 0.0 {
            (*acc_dv / *acc_dt, *acc_th / *acc_dt)
        } else {
            (Vector3::zeros(), Vector3::zeros())
        };
        let mut phi = if *acc_dt > 0.0 {
            let d = Dynamics {
                c_nb,
                f_b,
                omega_ib_b: w_b,
                v_n: s.v_n,
                lat_rad: s.lat_rad,
                rm_h: e.rm_h,
                rn_h: e.rn_h,
                gravity: e.gravity_n.z,
                omega_ie_n: e.omega_ie_n,
                omega_en_n: e.omega_en_n,
            };
            let here;
            let qc = if es::Density::turns_with(&cfg.noise) {
                here = es::noise_density(&cfg.noise, &d.c_nb);
                &here
            } else {
                qc
            };
            let (phi, q) = es::discretise(&es::system_matrix(&d, &cfg.noise), qc, *acc_dt);
            let p_nav: Cov = p.fixed_view::<N, N>(0, 0).into_owned();
            p.fixed_view_mut::<N, N>(0, 0)
                .copy_from(&(es::propagate(&phi, &p_nav) + q));
            let mut phi_s = SMatrix::<f64, S, S>::zeros();
            phi_s.fixed_view_mut::<N, N>(0, 0).copy_from(&phi);
            if S > N {
                tight::propagate(
                    p,
                    &mut phi_s,
                    &mut nom.clock,
                    &nom.slots,
                    &cfg.sat_bias,
                    &phi,
                    &cfg.clock,
                    *acc_dt,
                );
            }
            phi_s
        } else {
            SMatrix::identity()
        };
        // the prior the smoother sees; a forced GNSS fix widens it too (see below)
        let mut prior = *p;
        div.timing.propagation += t_prop.elapsed().as_secs_f64();
        let t_upd = std::time::Instant::now();
        let mut dx_total = SVector::<f64, S>::zeros();
        let omega_nb_b = w_b - c_nb.transpose() * (e.omega_ie_n + e.omega_en_n);

        let mut apply = |m_kind: Kind,
                         dim: usize,
                         z: [f64; 3],
                         res: Option<filter::Outcome<S>>,
                         nom: &mut Nominal,
                         dx_total: &mut SVector<f64, S>,
                         forced: bool,
                         satellite: u32|
         -> Result<(), RunError> {
            let out = res.ok_or(RunError::NotPositiveDefinite { time_s: t })?;
            if !out.nis.is_finite() || !out.dx.iter().all(|x| x.is_finite()) {
                return Err(RunError::NonFinite {
                    time_s: t,
                    kind: m_kind,
                });
            }
            updates.push(UpdateRecord {
                time_s: t,
                kind: m_kind,
                dim,
                z,
                nis: out.nis,
                accepted: out.accepted,
                forced,
                satellite,
            });
            let sigma = (out.nis / dim as f64).sqrt();
            let since = &mut div.since[m_kind as usize];
            if sigma.is_nan() || sigma > cfg.divergence_sigma {
                let start = *since.get_or_insert(t);
                if t - start >= cfg.divergence_s {
                    return Err(RunError::Diverged {
                        time_s: t,
                        sigma: cfg.divergence_sigma,
                        kind: m_kind,
                    });
                }
            } else {
                *since = None;
            }
            if out.accepted {
                nom.feedback(&out.dx);
                *dx_total += out.dx;
            }
            Ok(())
        };
        fn z3<const M: usize>(m: &Measurement<M>) -> [f64; 3] {
            let mut z = [0.0; 3];
            for (dst, src) in z.iter_mut().zip(m.z.iter()) {
                *dst = *src;
            }
            z
        }

        if let (Some(gi), None) = (gnss, inp.raw) {
            let e = EarthAt::new(nom.s.lat_rad, nom.s.height_m, &nom.s.v_n);
            let fix = (
                inp.gnss_llh[3 * gi],
                inp.gnss_llh[3 * gi + 1],
                inp.gnss_llh[3 * gi + 2],
            );
            let std = Vector3::from_column_slice(&inp.gnss_std[3 * gi..3 * gi + 3]);
            let m = gnss_position::measure(&nom.s, e.rm_h, e.rn_h, &cfg.gnss_lever_b, fix, &std);
            let mut r = filter::apply(p, &m, cfg.gate[3]);
            let rejected = matches!(&r, Some(o) if !o.accepted);
            let mut forced = false;
            if rejected {
                div.gnss_rejected_in_row += 1;
                if cfg.gnss_reject_limit > 0 && div.gnss_rejected_in_row > cfg.gnss_reject_limit {
                    // the widening is process noise at this epoch: the smoother's prior gets
                    // it too, or its gain treats the forced jump as drift and spreads it back
                    for i in 0..3 {
                        p[(P_ID + i, P_ID + i)] += m.z[i] * m.z[i];
                        prior[(P_ID + i, P_ID + i)] += m.z[i] * m.z[i];
                    }
                    r = filter::apply(p, &m, f64::INFINITY);
                    forced = true;
                    div.gnss_rejected_in_row = 0;
                }
            } else {
                div.gnss_rejected_in_row = 0;
            }
            apply(m.kind, 3, z3(&m), r, nom, &mut dx_total, forced, 0)?;
            if let (true, Some((vel, vstd))) = (cfg.use_gnss_velocity, inp.gnss_vel) {
                let v = Vector3::from_column_slice(&vel[3 * gi..3 * gi + 3]);
                let vs = Vector3::from_column_slice(&vstd[3 * gi..3 * gi + 3]);
                let m = gnss_velocity::measure(&nom.s, &omega_nb_b, &cfg.gnss_lever_b, &v, &vs);
                let r = filter::apply(p, &m, cfg.gate[3]);
                apply(m.kind, 3, z3(&m), r, nom, &mut dx_total, false, 0)?;
            }
        }
        if let (Some(gi), Some(raw)) = (gnss, inp.raw) {
            // each satellite alone, gated alone: a reflected signal is one bad satellite
            let sats = &raw.satellites[raw.offsets[gi]..raw.offsets[gi + 1]];
            let (lever, layout) = (&cfg.gnss_lever_b, nom.layout);
            tight::initialise(
                p,
                &mut prior,
                &mut phi,
                &mut nom.clock,
                clock_set,
                &layout,
                &nom.s,
                lever,
                &omega_nb_b,
                sats,
                &cfg.clock_init,
            );
            let slot = nom
                .slots
                .assign(p, &mut prior, &mut phi, sats, t, &cfg.sat_bias);
            // all the pseudoranges, then all the Dopplers
            for rates in [false, true] {
                for (sat, &j) in sats.iter().zip(&slot) {
                    let (r, bias) = if rates {
                        let r = doppler::measure(&nom.s, &omega_nb_b, lever, sat, &nom.clock);
                        (r, None)
                    } else {
                        let sat = nom.slots.corrected(sat, j);
                        let r = pseudorange::measure(&nom.s, lever, &sat, &nom.clock);
                        (Some(r), j.map(|j| nom.slots.first + j))
                    };
                    let Some(r) = r else { continue };
                    let (z, var) = (r.m.z[0], r.m.r[(0, 0)]);
                    let res = filter::update_scalar(
                        p,
                        &tight::row::<S>(&r, &layout, bias),
                        z,
                        var,
                        cfg.gate[1],
                    );
                    apply(
                        r.m.kind,
                        1,
                        [z, 0.0, 0.0],
                        res,
                        nom,
                        &mut dx_total,
                        false,
                        sat.id,
                    )?;
                }
            }
        }
        if constraints {
            let still = stationary && nom.s.v_n.norm() < cfg.zupt_speed_max_m_s;
            if cfg.use_zupt && still {
                let m = zupt::zupt(&nom.s, cfg.zupt_std_m_s);
                let r = filter::apply(p, &m, cfg.gate[3]);
                apply(m.kind, 3, z3(&m), r, nom, &mut dx_total, false, 0)?;
                let e = EarthAt::new(nom.s.lat_rad, nom.s.height_m, &nom.s.v_n);
                let w_corr = w_b; // already corrected by the estimates at the time of mechanization
                let m = zupt::zaru(&nom.s, &w_corr, &e.omega_ie_n, &cfg.zaru_std_rad_s);
                let r = filter::apply(p, &m, cfg.gate[3]);
                apply(m.kind, 3, z3(&m), r, nom, &mut dx_total, false, 0)?;
            }
            if cfg.use_nhc && !still {
                let m = nhc::measure(
                    &nom.s,
                    &cfg.c_vb,
                    &omega_nb_b,
                    &cfg.vehicle_lever_b,
                    cfg.nhc_std_m_s,
                    cfg.nhc_vertical_std_m_s,
                );
                let r = filter::apply(p, &m, cfg.gate[2]);
                apply(m.kind, 2, z3(&m), r, nom, &mut dx_total, false, 0)?;
            }
            // odometer: the speed interpolated at this epoch
            let no = inp.odo_t.len();
            while *o < no && inp.odo_t[*o] < t {
                *o += 1;
            }
            if *o > 0 && *o < no {
                let (t0, t1) = (inp.odo_t[*o - 1], inp.odo_t[*o]);
                if t1 - t0 < 1.0 {
                    let w = (t - t0) / (t1 - t0);
                    let speed = inp.odo_speed[*o - 1] * (1.0 - w) + inp.odo_speed[*o] * w;
                    let m = odometer::measure(
                        &nom.s,
                        &cfg.c_vb,
                        &omega_nb_b,
                        &cfg.vehicle_lever_b,
                        speed,
                        cfg.odometer_scale,
                        cfg.odometer_std_m_s,
                    );
                    let r = filter::apply(p, &m, cfg.gate[1]);
                    apply(m.kind, 1, z3(&m), r, nom, &mut dx_total, false, 0)?;
                }
            }
        }
        // inclinometer: the latest sample at or before this epoch, if it is recent
        let still = stationary && nom.s.v_n.norm() < cfg.zupt_speed_max_m_s;
        if constraints && (cfg.tilt_moving || still) {
            let na = inp.tilt_t.len();
            while *a < na && inp.tilt_t[*a] <= t + 1e-9 {
                *a += 1;
            }
            if *a > 0 && t - inp.tilt_t[*a - 1] < 0.1 {
                let j = *a - 1;
                let std = (inp.tilt_std[2 * j], inp.tilt_std[2 * j + 1]);
                if std.0.is_finite() && std.1.is_finite() {
                    let m =
                        tilt::measure(&nom.s, (inp.tilt_rp[2 * j], inp.tilt_rp[2 * j + 1]), std);
                    let r = filter::apply(p, &m, cfg.gate[2]);
                    apply(m.kind, 2, z3(&m), r, nom, &mut dx_total, false, 0)?;
                }
            }
        }
        div.timing.updates += t_upd.elapsed().as_secs_f64();
        if cfg.check_spd && (p.cholesky().is_none() || (*p - p.transpose()).abs().max() > 0.0) {
            return Err(RunError::NotPositiveDefinite { time_s: t });
        }
        records.push(&phi, &prior, p, &dx_total);
        forward.push(epoch_row(t, nom, p));
        if S > N {
            clock.push(t);
            clock.extend_from_slice(&nom.clock);
            // a quantity without a state (the reference's own bias, an absent system's) is exact
            let std = |k| {
                nom.layout
                    .state(k)
                    .map_or(0.0, |i| p[(i, i)].max(0.0).sqrt())
            };
            clock.extend((0..CLOCK_K).map(std));
        }
        *acc_th = Vector3::zeros();
        *acc_dv = Vector3::zeros();
        *acc_dt = 0.0;
        Ok(())
    }
}
