//! The tightly coupled filter's receiver clock: its states' propagation beside the 21, how
//! the first satellites set them, and a measurement row over all the states.
//!
//! A receiver's clock is unknown to the metre until satellites see it, and some receivers
//! (phones among them) step it by whole milliseconds: every pseudorange then moves by the
//! same hundreds of kilometres. A clock state not yet set, or one that all of an epoch's
//! pseudoranges contradict by more than `ClockInit::reset_m`, is set from the median of their
//! innovations, with its std `ClockInit::bias_std_m` and no correlation with the rest: a
//! state started afresh.

use crate::error_state::{self as es, ClockNoise, Cov, CLOCK_ID, CLOCK_K, DRIFT, N, SYSTEMS};
use crate::measurements::satellite::Satellite;
use crate::measurements::{doppler, pseudorange, Ranging};
use crate::mechanization::NavState;
use nalgebra::{SMatrix, Vector3};

#[derive(Clone, Copy, Debug)]
pub struct ClockInit {
    pub bias_std_m: f64,
    pub drift_std_m_s: f64,
    /// all pseudoranges off by more than this (m, median): the receiver stepped its clock
    pub reset_m: f64,
}

impl Default for ClockInit {
    /// A median of innovations is good to the position's error (metres to tens of metres);
    /// a millisecond step is 300 km.
    fn default() -> Self {
        ClockInit {
            bias_std_m: 100.0,
            drift_std_m_s: 10.0,
            reset_m: 10_000.0,
        }
    }
}

/// Which clock states the satellites have set, and the resets seen.
#[derive(Clone, Copy, Debug, Default)]
pub struct ClockSet {
    /// the receiver clock, the inter-system biases (index 0 unused) and the drift
    pub bias: bool,
    pub isb: [bool; SYSTEMS],
    pub drift: bool,
    /// the system whose clock the receiver clock state is (GPS once GPS is seen)
    pub reference: usize,
    pub resets: usize,
}

/// The clock part of the covariance propagation, with the nominal clock: `phi_s` gets the
/// clock's transition, `p` its blocks (the navigation block is propagated by the caller).
pub fn propagate<const S: usize>(
    p: &mut SMatrix<f64, S, S>,
    phi_s: &mut SMatrix<f64, S, S>,
    clock: &mut [f64; CLOCK_K],
    phi_nav: &Cov,
    noise: &ClockNoise,
    dt: f64,
) {
    let (phi_c, q_c) = es::clock_transition(noise, dt);
    let p_nc = phi_nav * p.fixed_view::<N, CLOCK_K>(0, CLOCK_ID) * phi_c.transpose();
    let p_cc =
        phi_c * p.fixed_view::<CLOCK_K, CLOCK_K>(CLOCK_ID, CLOCK_ID) * phi_c.transpose() + q_c;
    p.fixed_view_mut::<N, CLOCK_K>(0, CLOCK_ID).copy_from(&p_nc);
    p.fixed_view_mut::<CLOCK_K, N>(CLOCK_ID, 0)
        .copy_from(&p_nc.transpose());
    p.fixed_view_mut::<CLOCK_K, CLOCK_K>(CLOCK_ID, CLOCK_ID)
        .copy_from(&(0.5 * (p_cc + p_cc.transpose())));
    phi_s
        .fixed_view_mut::<CLOCK_K, CLOCK_K>(CLOCK_ID, CLOCK_ID)
        .copy_from(&phi_c);
    clock[0] += clock[DRIFT] * dt;
}

/// A satellite measurement's row over all `S` states.
pub fn row<const S: usize>(r: &Ranging) -> SMatrix<f64, 1, S> {
    let mut h = SMatrix::<f64, 1, S>::zeros();
    h.fixed_view_mut::<1, N>(0, 0).copy_from(&r.m.h);
    for k in 0..CLOCK_K {
        h[CLOCK_ID + k] = r.clock_h[k];
    }
    h
}

fn median(mut v: Vec<f64>) -> Option<f64> {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return None;
    }
    v.sort_by(|a, b| a.total_cmp(b));
    let n = v.len();
    Some(if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    })
}

/// Starts clock state `k` afresh at `value` with variance `var`, in the covariance and in the
/// smoother's prior of this epoch.
fn restart<const S: usize>(
    p: &mut SMatrix<f64, S, S>,
    prior: &mut SMatrix<f64, S, S>,
    k: usize,
    var: f64,
) {
    for m in [p, prior] {
        m.row_mut(CLOCK_ID + k).fill(0.0);
        m.column_mut(CLOCK_ID + k).fill(0.0);
        m[(CLOCK_ID + k, CLOCK_ID + k)] = var;
    }
}

/// Sets the clock states that this epoch's satellites see and that are not yet set, or were
/// stepped (see the module docs).
#[allow(clippy::too_many_arguments)]
pub fn initialise<const S: usize>(
    p: &mut SMatrix<f64, S, S>,
    prior: &mut SMatrix<f64, S, S>,
    clock: &mut [f64; CLOCK_K],
    set: &mut ClockSet,
    s: &NavState,
    lever_b: &Vector3<f64>,
    omega_nb_b: &Vector3<f64>,
    sats: &[Satellite],
    init: &ClockInit,
) {
    if sats.is_empty() {
        return;
    }
    let z = |clock: &[f64; CLOCK_K], pick: &dyn Fn(&Satellite) -> bool| {
        sats.iter()
            .filter(|sat| pick(sat))
            .map(|sat| pseudorange::measure(s, lever_b, sat, clock).m.z[0])
            .collect::<Vec<_>>()
    };
    let bias_var = init.bias_std_m * init.bias_std_m;
    if set.bias {
        if let Some(m) = median(z(clock, &|_| true)) {
            if m.abs() > init.reset_m {
                set.bias = false;
                set.resets += 1;
            }
        }
    }
    if !set.bias {
        // GPS where it is seen: the receiver clock is GPS's; else the first system seen
        let gps = sats.iter().any(|sat| sat.system == 0);
        let first = sats[0].system;
        let refsys = if gps { 0 } else { first };
        if let Some(m) = median(z(clock, &|sat| sat.system == refsys)) {
            clock[0] -= m;
            restart(p, prior, 0, bias_var);
            set.bias = true;
            set.reference = refsys;
            set.isb = [false; SYSTEMS];
            set.isb[refsys] = refsys != 0;
        }
    } else if set.reference != 0 && sats.iter().any(|sat| sat.system == 0) {
        // GPS seen at last: the clock state becomes GPS's and the biases move with it, by an
        // offset known as well as a clock that starts (added to the states it shifts)
        if let Some(m) = median(z(clock, &|sat| sat.system == 0)) {
            let mut j = SMatrix::<f64, S, 1>::zeros();
            j[CLOCK_ID] = 1.0;
            clock[0] -= m;
            for k in 1..SYSTEMS {
                if set.isb[k] {
                    clock[k] += m;
                    j[CLOCK_ID + k] = -1.0;
                }
            }
            let add = j * j.transpose() * bias_var;
            *p += add;
            *prior += add;
            set.reference = 0;
        }
    }
    for k in 1..SYSTEMS {
        if set.isb[k] || !sats.iter().any(|sat| sat.system == k) {
            continue;
        }
        if let Some(m) = median(z(clock, &|sat| sat.system == k)) {
            clock[k] -= m;
            restart(p, prior, k, bias_var);
            set.isb[k] = true;
        }
    }
    if !set.drift {
        let rates: Vec<f64> = sats
            .iter()
            .filter_map(|sat| doppler::measure(s, omega_nb_b, lever_b, sat, clock))
            .map(|r| r.m.z[0])
            .collect();
        if let Some(m) = median(rates) {
            clock[DRIFT] -= m;
            restart(p, prior, DRIFT, init.drift_std_m_s * init.drift_std_m_s);
            set.drift = true;
        }
    }
}
