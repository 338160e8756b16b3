//! Rauch-Tung-Striebel smoother over a closed-loop (error-state) forward pass.
//!
//! At record `k` the forward pass stored the transition `Phi_k` from record `k-1`, the prior
//! and posterior covariances, and the correction `dx_k` it fed back into the nominal state.
//! Relative to the forward posterior, the smoothed correction is
//! `ds_k = C_k (ds_{k+1} + dx_{k+1})` with `C_k = P+_k Phi_{k+1}^T (P-_{k+1})^-1`, because the
//! prior of record `k+1` is the posterior nominal minus the correction fed back there; the
//! smoothed covariance is `Ps_k = P+_k + C_k (Ps_{k+1} - P-_{k+1}) C_k^T` (Rauch, Tung and
//! Striebel 1965; Groves 2013, sec. 3.4.2).
//!
//! The records are packed into one flat buffer: covariances as upper triangles, and `Phi` as
//! its first `dense` rows plus the diagonal of the rest (the Gauss-Markov states' rows are
//! diagonal). For the 21-state filter that is 684 values (5.5 kB) a record.

use nalgebra::{SMatrix, SVector};

pub struct Store<const S: usize> {
    dense: usize,
    stride: usize,
    data: Vec<f64>,
}

impl<const S: usize> Store<S> {
    /// `dense`: how many leading rows of Phi are full; the others must be diagonal.
    pub fn new(dense: usize, capacity: usize) -> Self {
        let tri = S * (S + 1) / 2;
        let stride = dense * S + (S - dense) + 2 * tri + S;
        Store {
            dense,
            stride,
            data: Vec::with_capacity(stride * capacity),
        }
    }

    pub fn len(&self) -> usize {
        self.data.len() / self.stride
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    pub fn push(
        &mut self,
        phi: &SMatrix<f64, S, S>,
        p_prior: &SMatrix<f64, S, S>,
        p_post: &SMatrix<f64, S, S>,
        dx: &SVector<f64, S>,
    ) {
        for i in 0..self.dense {
            for j in 0..S {
                self.data.push(phi[(i, j)]);
            }
        }
        for i in self.dense..S {
            // checked in release builds too: a full row stored as its diagonal would silently
            // change the smoother (252 comparisons an epoch for the 21-state filter)
            assert!(
                (0..S).all(|j| j == i || phi[(i, j)] == 0.0),
                "Phi row {i} is not diagonal"
            );
            self.data.push(phi[(i, i)]);
        }
        for p in [p_prior, p_post] {
            for i in 0..S {
                for j in i..S {
                    self.data.push(p[(i, j)]);
                }
            }
        }
        self.data.extend_from_slice(dx.as_slice());
    }

    /// The records as a borrowed view (the smoother reads them so, from memory or from a
    /// chunk read back from disk).
    pub fn records(&self) -> Records<'_, S> {
        Records {
            dense: self.dense,
            stride: self.stride,
            data: &self.data,
        }
    }

    /// Room for `records` more records.
    pub fn reserve(&mut self, records: usize) {
        self.data.reserve(records * self.stride);
    }

    /// Values per record.
    pub fn stride(&self) -> usize {
        self.stride
    }

    /// The packed records so far, leaving the store empty (a long run writes them to disk
    /// chunk by chunk).
    pub fn take(&mut self) -> Vec<f64> {
        std::mem::take(&mut self.data)
    }
}

/// Packed records (see [`Store`]), borrowed.
#[derive(Clone, Copy)]
pub struct Records<'a, const S: usize> {
    dense: usize,
    stride: usize,
    data: &'a [f64],
}

impl<'a, const S: usize> Records<'a, S> {
    /// Records packed by a [`Store`] with `dense` full rows of Phi; `None` when `data` is not a
    /// whole number of records.
    pub fn new(dense: usize, data: &'a [f64]) -> Option<Self> {
        let tri = S * (S + 1) / 2;
        let stride = dense * S + (S - dense) + 2 * tri + S;
        (dense <= S && data.len() % stride == 0).then_some(Records {
            dense,
            stride,
            data,
        })
    }

    pub fn len(&self) -> usize {
        self.data.len() / self.stride
    }

    pub fn is_empty(&self) -> bool {
        self.data.is_empty()
    }

    fn get(
        &self,
        k: usize,
    ) -> (
        SMatrix<f64, S, S>,
        SMatrix<f64, S, S>,
        SMatrix<f64, S, S>,
        SVector<f64, S>,
    ) {
        let mut it = self.data[k * self.stride..(k + 1) * self.stride]
            .iter()
            .copied();
        let mut phi = SMatrix::zeros();
        for i in 0..self.dense {
            for j in 0..S {
                phi[(i, j)] = it.next().unwrap();
            }
        }
        for i in self.dense..S {
            phi[(i, i)] = it.next().unwrap();
        }
        let mut unpack = || {
            let mut p = SMatrix::<f64, S, S>::zeros();
            for i in 0..S {
                for j in i..S {
                    let v = it.next().unwrap();
                    p[(i, j)] = v;
                    p[(j, i)] = v;
                }
            }
            p
        };
        let p_prior = unpack();
        let p_post = unpack();
        let dx = SVector::from_iterator(it);
        (phi, p_prior, p_post, dx)
    }
}

/// Inverse of a symmetric positive definite matrix: Cholesky `P = L L^T`, `L^-1` by forward
/// substitution, `P^-1 = L^-T L^-1`. Three times faster here than a Cholesky solve with S
/// right-hand sides (nalgebra's triangular solves are column-at-a-time).
pub fn spd_inverse<const S: usize>(p: &SMatrix<f64, S, S>) -> Option<SMatrix<f64, S, S>> {
    let l = p.cholesky()?.unpack();
    let mut li = SMatrix::<f64, S, S>::zeros();
    for j in 0..S {
        li[(j, j)] = 1.0 / l[(j, j)];
        for i in j + 1..S {
            let mut acc = 0.0;
            for k in j..i {
                acc += l[(i, k)] * li[(k, j)];
            }
            li[(i, j)] = -acc / l[(i, i)];
        }
    }
    Some(li.transpose() * li)
}

/// Per record: the smoothed correction and the smoothed variances.
pub type Smoothed<const S: usize> = Vec<(SVector<f64, S>, SVector<f64, S>)>;

/// What the backward pass carries from the first record of a later chunk into the chunk
/// before it: that record's smoothed correction and covariance, its transition, prior and
/// fed-back correction.
#[derive(Clone, Debug)]
pub struct Carry<const S: usize> {
    pub ds: SVector<f64, S>,
    pub ps: SMatrix<f64, S, S>,
    pub phi_next: SMatrix<f64, S, S>,
    pub prior_next: SMatrix<f64, S, S>,
    pub dx_next: SVector<f64, S>,
}

/// Smoothed corrections (to remove from the forward posterior states, as the forward pass
/// removes its own) and the smoothed variances. `Err(k)` if the prior covariance of record
/// `k` is not positive definite.
pub fn rts<const S: usize>(store: &Store<S>) -> Result<Smoothed<S>, usize> {
    rts_chunk(store.records(), None).map(|(out, _)| out)
}

/// [`rts`] over a chunk of the records: `carry` from the chunk after it (`None` for the
/// last chunk of the run); returns the carry for the chunk before. Chunk by chunk, from the
/// last to the first, it gives the same numbers as one pass over all records. `Err(k)` as
/// for [`rts`], with `k == records.len()` for the carried record.
pub fn rts_chunk<const S: usize>(
    records: Records<'_, S>,
    carry: Option<Carry<S>>,
) -> Result<(Smoothed<S>, Option<Carry<S>>), usize> {
    let n = records.len();
    let mut out = vec![(SVector::zeros(), SVector::zeros()); n];
    let mut carry = carry;
    for k in (0..n).rev() {
        let (phi_k, prior_k, post_k, dx_k) = records.get(k);
        let (ds, ps) = match &carry {
            // the last record of the run: smoothed = filtered
            None => (SVector::zeros(), post_k),
            Some(c) => {
                let inv = spd_inverse(&c.prior_next).ok_or(k + 1)?;
                let gain = post_k * c.phi_next.transpose() * inv;
                let p = post_k + gain * (c.ps - c.prior_next) * gain.transpose();
                (gain * (c.ds + c.dx_next), 0.5 * (p + p.transpose()))
            }
        };
        out[k] = (ds, ps.diagonal());
        carry = Some(Carry {
            ds,
            ps,
            phi_next: phi_k,
            prior_next: prior_k,
            dx_next: dx_k,
        });
    }
    Ok((out, carry))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spd_inverse_is_the_inverse() {
        let b = SMatrix::<f64, 21, 21>::from_fn(|i, j| ((i * 7 + j * 3) % 11) as f64 * 0.1 - 0.5);
        let p = b * b.transpose() + SMatrix::<f64, 21, 21>::identity() * 0.01;
        let inv = spd_inverse(&p).unwrap();
        assert!((inv * p - SMatrix::<f64, 21, 21>::identity()).abs().max() < 1e-9);
        assert!(spd_inverse(&(-p)).is_none());
    }
}
