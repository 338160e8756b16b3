//! The tightly coupled filter's receiver clock: which states a run has (`ClockLayout`), their
//! propagation beside the 21, how the first satellites set them, and a measurement row over
//! all the states.
//!
//! A receiver's clock is unknown to the metre until satellites see it, and some receivers
//! (phones among them) step it by whole milliseconds: every pseudorange then moves by the
//! same hundreds of kilometres. A clock state not yet set, or one that all of an epoch's
//! pseudoranges contradict by more than `ClockInit::reset_m`, is set from the median of their
//! innovations, with its std `ClockInit::bias_std_m` and no correlation with the rest: a
//! state started afresh.
//!
//! A satellite's range has slow errors too: the ionosphere and troposphere the models miss stay
//! for the length of its pass. Taken as white they average down epoch after epoch, and the
//! filter grows sure of a position they shift. With `SatBias::on`, up to `BIAS_SLOTS`
//! satellites at a time each have a range bias state (first-order Gauss-Markov, computed minus
//! true like the clock), after the clock states: a slot is given to a satellite when it is
//! first seen, starting at its atmosphere variance (`Satellite::slow_var_m2`), and taken back
//! by another only when all are in use this epoch (the longest unseen first). A satellite
//! without a slot (more than `BIAS_SLOTS` in view) has its slow variance widened by the
//! correlation time over the epochs' interval, as the loosely coupled fixes' correlated errors
//! are (`processing/gnss_noise.py`): fed every epoch, it tells once per correlation time what
//! it knows of the position.

use crate::error_state::{self as es, ClockNoise, Cov, CLOCK_ID, CLOCK_K, DRIFT, N, SYSTEMS};
use crate::measurements::satellite::Satellite;
use crate::measurements::{doppler, pseudorange, Ranging};
use crate::mechanization::NavState;
use nalgebra::{DMatrix, SMatrix, Vector3};

/// How many satellites can have a range bias state at once: more than a single system's
/// satellites in view, so that a car's sky rarely runs out of slots.
pub const BIAS_SLOTS: usize = 24;

/// The satellites' range bias states (module docs): off by default; and the correlation time
/// of the code's other errors (multipath), for which its white variance is widened by that
/// time over the epoch interval (0, the default: white).
#[derive(Clone, Copy, Debug)]
pub struct SatBias {
    pub on: bool,
    pub corr_time_s: f64,
    pub code_corr_time_s: f64,
}

impl Default for SatBias {
    /// The atmosphere residuals' correlation time, about 30 min (Groves 2013, sec. 9.3.2).
    fn default() -> Self {
        SatBias {
            on: false,
            corr_time_s: 1800.0,
            code_corr_time_s: 0.0,
        }
    }
}

/// Which satellite each bias slot holds, its nominal bias (m) and variance, and the counts.
#[derive(Clone, Copy, Debug)]
pub struct Slots {
    /// the state of slot 0 (the slots follow the clock states), and how many (0: none)
    pub first: usize,
    pub count: usize,
    /// each slot's satellite (`Satellite::id`; 0: free)
    sat: [u32; BIAS_SLOTS],
    /// when each slot's satellite was last seen
    last_s: [f64; BIAS_SLOTS],
    /// the slow variance of each slot's satellite when last seen (its process noise's scale)
    pub var_m2: [f64; BIAS_SLOTS],
    pub value_m: [f64; BIAS_SLOTS],
    /// slots given to a satellite; measurements of a satellite that found none free
    pub assigned: usize,
    pub without: usize,
    /// the widening of a satellite's slow variance without a slot, and of the code's white
    /// variance (`assign` sets them)
    widen: f64,
    code_widen: f64,
    prev_epoch_s: f64,
}

impl Slots {
    pub fn new(first: usize, on: bool) -> Self {
        Slots {
            first,
            count: if on { BIAS_SLOTS } else { 0 },
            sat: [0; BIAS_SLOTS],
            last_s: [f64::NEG_INFINITY; BIAS_SLOTS],
            var_m2: [0.0; BIAS_SLOTS],
            value_m: [0.0; BIAS_SLOTS],
            assigned: 0,
            without: 0,
            widen: 1.0,
            code_widen: 1.0,
            prev_epoch_s: f64::NEG_INFINITY,
        }
    }

    /// Each satellite's slot at time `t` (module docs), new slots started afresh in the
    /// covariance, the smoother's prior and the transition of this epoch.
    pub fn assign<const S: usize>(
        &mut self,
        p: &mut SMatrix<f64, S, S>,
        prior: &mut SMatrix<f64, S, S>,
        phi: &mut SMatrix<f64, S, S>,
        sats: &[Satellite],
        t: f64,
        bias: &SatBias,
    ) -> Vec<Option<usize>> {
        let dt = t - self.prev_epoch_s;
        self.widen = (bias.corr_time_s / dt).max(1.0);
        self.code_widen = (bias.code_corr_time_s / dt).max(1.0);
        self.prev_epoch_s = t;
        let mut slot: Vec<Option<usize>> = sats
            .iter()
            .map(|sat| (0..self.count).find(|&j| self.sat[j] == sat.id))
            .collect();
        if self.count == 0 {
            return slot;
        }
        let mut busy = [false; BIAS_SLOTS];
        for j in slot.iter().flatten() {
            busy[*j] = true;
        }
        for (i, sat) in sats.iter().enumerate() {
            if slot[i].is_some() || sat.slow_var_m2.is_nan() || sat.slow_var_m2 <= 0.0 {
                continue;
            }
            let free = (0..self.count)
                .filter(|&j| !busy[j])
                .min_by(|&a, &b| self.last_s[a].total_cmp(&self.last_s[b]));
            let Some(j) = free else {
                self.without += 1;
                continue;
            };
            afresh(
                (&mut *p, &mut *prior, &mut *phi),
                self.first + j,
                sat.slow_var_m2,
            );
            (self.sat[j], self.value_m[j]) = (sat.id, 0.0);
            self.assigned += 1;
            busy[j] = true;
            slot[i] = Some(j);
        }
        for (i, sat) in sats.iter().enumerate() {
            if let Some(j) = slot[i] {
                self.last_s[j] = t;
                self.var_m2[j] = sat.slow_var_m2;
            }
        }
        slot
    }

    /// `sat` as the filter measures it with slot `j`: its range less the nominal bias, its
    /// white variance less the slow part the state carries; without a slot (all in use) its
    /// slow variance widened (module docs). Without bias states the whole variance is the
    /// code's; what is the code's is widened for its correlation (`SatBias`).
    pub fn corrected(&self, sat: &Satellite, j: Option<usize>) -> Satellite {
        let mut s = *sat;
        let slow = if self.count > 0 && sat.slow_var_m2 > 0.0 {
            sat.slow_var_m2
        } else {
            0.0
        };
        let code = (sat.range_var_m2 - slow).max(1e-6 * sat.range_var_m2) * self.code_widen;
        match j {
            Some(j) => {
                s.range_m -= self.value_m[j];
                s.range_var_m2 = code;
            }
            None => s.range_var_m2 = code + slow * self.widen,
        }
        s
    }
}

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

/// Where each of the clock's `CLOCK_K` quantities (`error_state::CLOCK_ID`) is among the states
/// after the 21: the clock and the drift always, a system's bias where the run has that system
/// beside its reference (GPS where it has GPS, else the first system it has). A bias without a
/// state is zero: the reference's own, and a system the run never sees.
#[derive(Clone, Copy, Debug)]
pub struct ClockLayout {
    pub at: [Option<usize>; CLOCK_K],
    /// how many clock states
    pub states: usize,
    /// the system whose clock the clock state is
    pub reference: usize,
}

impl ClockLayout {
    /// The layout of a run with these satellites.
    pub fn of(sats: &[Satellite]) -> Self {
        let mut present = [false; SYSTEMS];
        for sat in sats {
            present[sat.system] = true;
        }
        let reference = (0..SYSTEMS).find(|&k| present[k]).unwrap_or(0);
        let mut at = [None; CLOCK_K];
        at[0] = Some(0);
        at[DRIFT] = Some(1);
        let mut n = 2;
        for k in 1..SYSTEMS {
            if present[k] && k != reference {
                at[k] = Some(n);
                n += 1;
            }
        }
        ClockLayout {
            at,
            states: n,
            reference,
        }
    }

    /// The loosely coupled filter's: no clock.
    pub fn none() -> Self {
        ClockLayout {
            at: [None; CLOCK_K],
            states: 0,
            reference: 0,
        }
    }

    /// The state index of quantity `k`, if it has one.
    pub fn state(&self, k: usize) -> Option<usize> {
        self.at[k].map(|i| CLOCK_ID + i)
    }
}

/// Which clock states the satellites have set, and the resets seen.
#[derive(Clone, Copy, Debug, Default)]
pub struct ClockSet {
    /// the receiver clock, the inter-system biases (by system) and the drift
    pub bias: bool,
    pub isb: [bool; SYSTEMS],
    pub drift: bool,
    /// the system whose clock the clock state is now (the layout's reference once it is seen)
    pub reference: usize,
    pub resets: usize,
}

/// The clock and bias part of the covariance propagation, with the nominal clock: `phi_s`
/// gets their transitions, `p` their blocks (the navigation block is propagated by the caller;
/// the clock states are `slots.first - N`, the bias slots follow them).
#[allow(clippy::too_many_arguments)]
pub fn propagate<const S: usize>(
    p: &mut SMatrix<f64, S, S>,
    phi_s: &mut SMatrix<f64, S, S>,
    clock: &mut [f64; CLOCK_K],
    slots: &Slots,
    bias: &SatBias,
    phi_nav: &Cov,
    noise: &ClockNoise,
    dt: f64,
) {
    let k = slots.first - N;
    let (phi5, q5) = es::clock_transition(noise, dt);
    let phi_c: DMatrix<f64> = phi5.view((0, 0), (k, k)).into_owned();
    let q_c: DMatrix<f64> = q5.view((0, 0), (k, k)).into_owned();
    let p_nc = phi_nav * p.view((0, CLOCK_ID), (N, k)) * phi_c.transpose();
    let p_cc = &phi_c * p.view((CLOCK_ID, CLOCK_ID), (k, k)) * phi_c.transpose() + q_c;
    p.view_mut((0, CLOCK_ID), (N, k)).copy_from(&p_nc);
    p.view_mut((CLOCK_ID, 0), (k, N))
        .copy_from(&p_nc.transpose());
    p.view_mut((CLOCK_ID, CLOCK_ID), (k, k))
        .copy_from(&((&p_cc + p_cc.transpose()) * 0.5));
    phi_s
        .view_mut((CLOCK_ID, CLOCK_ID), (k, k))
        .copy_from(&phi_c);
    clock[0] += clock[DRIFT] * dt;
    let (b, nb) = (slots.first, slots.count);
    if nb > 0 {
        // Gauss-Markov: each bias decays by f, its variance refilled towards its satellite's
        let f = (-dt / bias.corr_time_s).exp();
        let p_xb = phi_nav * p.view((0, b), (N, nb)) * f;
        let p_cb = &phi_c * p.view((CLOCK_ID, b), (k, nb)) * f;
        p.view_mut((0, b), (N, nb)).copy_from(&p_xb);
        p.view_mut((b, 0), (nb, N)).copy_from(&p_xb.transpose());
        p.view_mut((CLOCK_ID, b), (k, nb)).copy_from(&p_cb);
        p.view_mut((b, CLOCK_ID), (nb, k))
            .copy_from(&p_cb.transpose());
        for i in 0..nb {
            for j in 0..nb {
                p[(b + i, b + j)] *= f * f;
            }
            p[(b + i, b + i)] += slots.var_m2[i] * (1.0 - f * f);
            phi_s[(b + i, b + i)] = f;
        }
    }
}

/// A satellite measurement's row over all `S` states; `bias`: the state of its range bias
/// (a pseudorange's, with a slot).
pub fn row<const S: usize>(
    r: &Ranging,
    layout: &ClockLayout,
    bias: Option<usize>,
) -> SMatrix<f64, 1, S> {
    let mut h = SMatrix::<f64, 1, S>::zeros();
    h.fixed_view_mut::<1, N>(0, 0).copy_from(&r.m.h);
    for k in 0..CLOCK_K {
        if let Some(i) = layout.state(k) {
            h[i] = r.clock_h[k];
        }
    }
    if let Some(i) = bias {
        h[i] = 1.0;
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

/// Starts clock quantity `k` afresh with variance `var`, in the covariance and in the smoother's
/// prior of this epoch, and in its transition: the new value owes nothing to the old one, so
/// the smoother does not carry what it learns of the one back into the other (nothing where
/// it has no state).
fn restart<const S: usize>(
    (p, prior, phi): (
        &mut SMatrix<f64, S, S>,
        &mut SMatrix<f64, S, S>,
        &mut SMatrix<f64, S, S>,
    ),
    layout: &ClockLayout,
    k: usize,
    var: f64,
) {
    if let Some(i) = layout.state(k) {
        afresh((p, prior, phi), i, var);
    }
}

/// State `i` started afresh with variance `var`: uncorrelated with the rest in the covariance
/// and the smoother's prior, and owing nothing to its old value in this epoch's transition
/// (its row of `phi` cleared; its column stays, as the drift still drives the clock).
fn afresh<const S: usize>(
    (p, prior, phi): (
        &mut SMatrix<f64, S, S>,
        &mut SMatrix<f64, S, S>,
        &mut SMatrix<f64, S, S>,
    ),
    i: usize,
    var: f64,
) {
    for m in [&mut *p, &mut *prior] {
        m.row_mut(i).fill(0.0);
        m.column_mut(i).fill(0.0);
        m[(i, i)] = var;
    }
    phi.row_mut(i).fill(0.0);
}

/// Sets the clock states that this epoch's satellites see and that are not yet set, or were
/// stepped (see the module docs).
#[allow(clippy::too_many_arguments)]
pub fn initialise<const S: usize>(
    p: &mut SMatrix<f64, S, S>,
    prior: &mut SMatrix<f64, S, S>,
    phi: &mut SMatrix<f64, S, S>,
    clock: &mut [f64; CLOCK_K],
    set: &mut ClockSet,
    layout: &ClockLayout,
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
    let reference = layout.reference;
    if !set.bias {
        // the run's reference system where it is seen (GPS if the run has it); else the first
        let first = sats[0].system;
        let refsys = if sats.iter().any(|sat| sat.system == reference) {
            reference
        } else {
            first
        };
        if let Some(m) = median(z(clock, &|sat| sat.system == refsys)) {
            clock[0] -= m;
            restart((p, prior, phi), layout, 0, bias_var);
            set.bias = true;
            set.reference = refsys;
            set.isb = [false; SYSTEMS];
            set.isb[refsys] = refsys != reference;
        }
    } else if set.reference != reference && sats.iter().any(|sat| sat.system == reference) {
        // the reference seen at last: the clock state becomes its clock and the biases move
        // with it, by an offset known as well as a clock that starts (added to the states it
        // shifts)
        if let Some(m) = median(z(clock, &|sat| sat.system == reference)) {
            let mut j = SMatrix::<f64, S, 1>::zeros();
            j[CLOCK_ID] = 1.0;
            clock[0] -= m;
            for (k, c) in clock.iter_mut().enumerate().take(SYSTEMS).skip(1) {
                if let (true, Some(i)) = (set.isb[k], layout.state(k)) {
                    *c += m;
                    j[i] = -1.0;
                }
            }
            let add = j * j.transpose() * bias_var;
            *p += add;
            *prior += add;
            set.reference = reference;
        }
    }
    for k in 1..SYSTEMS {
        if k == reference || set.isb[k] || !sats.iter().any(|sat| sat.system == k) {
            continue;
        }
        if let Some(m) = median(z(clock, &|sat| sat.system == k)) {
            clock[k] -= m;
            restart((p, prior, phi), layout, k, bias_var);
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
            restart(
                (p, prior, phi),
                layout,
                DRIFT,
                init.drift_std_m_s * init.drift_std_m_s,
            );
            set.drift = true;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sats(systems: &[usize]) -> Vec<Satellite> {
        systems
            .iter()
            .map(|&system| Satellite {
                system,
                id: 1,
                pos_e: Vector3::zeros(),
                vel_e: Vector3::zeros(),
                range_m: 0.0,
                range_var_m2: 1.0,
                slow_var_m2: 0.0,
                rate_m_s: f64::NAN,
                rate_var: 1.0,
            })
            .collect()
    }

    #[test]
    fn the_code_is_widened_for_its_correlation_and_the_slow_part_for_its_own() {
        let mut sat = sats(&[0])[0];
        (sat.range_var_m2, sat.slow_var_m2) = (10.0, 4.0);
        let bias = SatBias {
            on: false,
            corr_time_s: 100.0,
            code_corr_time_s: 15.0,
        };
        let (mut p, mut prior, mut phi) = (
            SMatrix::<f64, 23, 23>::identity(),
            SMatrix::<f64, 23, 23>::identity(),
            SMatrix::<f64, 23, 23>::identity(),
        );
        // off: the whole variance is the code's, widened 15 / 0.5 at epochs 0.5 s apart
        let mut off = Slots::new(23, false);
        for t in [0.0, 0.5] {
            off.assign(&mut p, &mut prior, &mut phi, &[sat], t, &bias);
        }
        assert_eq!(off.corrected(&sat, None).range_var_m2, 10.0 * 30.0);
        // on, with a slot: the state carries the slow part, the code's 6 is widened
        let mut on = Slots::new(N + 2, true);
        let mut p = SMatrix::<f64, { N + 2 + BIAS_SLOTS }, { N + 2 + BIAS_SLOTS }>::identity();
        let (mut prior, mut phi) = (p, p);
        on.assign(&mut p, &mut prior, &mut phi, &[sat], 0.0, &bias);
        let j = on.assign(&mut p, &mut prior, &mut phi, &[sat], 1.0, &bias)[0];
        assert_eq!(on.corrected(&sat, j).range_var_m2, 6.0 * 15.0);
        // and without one (all in use): the slow part widened by its own correlation time
        assert_eq!(
            on.corrected(&sat, None).range_var_m2,
            6.0 * 15.0 + 4.0 * 100.0
        );
        // white code, as before the widening: the variance as given
        let white = SatBias {
            code_corr_time_s: 0.0,
            ..bias
        };
        off.assign(&mut p, &mut prior, &mut phi, &[sat], 1.0, &white);
        assert_eq!(off.corrected(&sat, None).range_var_m2, 10.0);
    }

    #[test]
    fn a_restarted_clock_owes_nothing_to_its_old_value() {
        let layout = ClockLayout::of(&sats(&[0]));
        let mut p = SMatrix::<f64, 23, 23>::from_fn(|i, j| if i == j { 2.0 } else { 0.1 });
        let mut prior = p;
        let mut phi = SMatrix::<f64, 23, 23>::identity();
        phi[(N, N + 1)] = 0.5;
        restart((&mut p, &mut prior, &mut phi), &layout, 0, 9.0);
        for m in [&p, &prior] {
            for j in 0..23 {
                let want = if j == N { 9.0 } else { 0.0 };
                assert_eq!((m[(N, j)], m[(j, N)]), (want, want));
            }
            assert_eq!(m[(0, 1)], 0.1);
        }
        assert!(phi.row(N).iter().all(|&x| x == 0.0));
        assert_eq!(phi[(N + 1, N + 1)], 1.0);
    }

    #[test]
    fn a_state_for_each_system_beside_the_reference() {
        let l = ClockLayout::of(&sats(&[3, 0, 3]));
        assert_eq!((l.states, l.reference), (3, 0));
        assert_eq!(l.at, [Some(0), None, None, Some(2), Some(1)]);
        let l = ClockLayout::of(&sats(&[3, 2]));
        assert_eq!((l.states, l.reference), (3, 2));
        assert_eq!(l.at, [Some(0), None, None, Some(2), Some(1)]);
        let l = ClockLayout::of(&sats(&[0, 1, 2, 3]));
        assert_eq!(l.states, CLOCK_K);
        assert_eq!(ClockLayout::none().states, 0);
    }
}
