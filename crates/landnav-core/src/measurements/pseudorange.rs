//! A satellite's pseudorange: the range from the antenna plus the receiver clock and the
//! satellite system's bias. The antenna errs by `dr + [C_nb l_b x] phi` (as for a GNSS
//! position), and the range by minus the line of sight along it.

use super::satellite::{sight, Satellite};
use super::{Kind, Measurement, Ranging};
use crate::error_state::{skew, CLOCK_K, PHI_ID, P_ID};
use crate::mechanization::NavState;
use nalgebra::{Matrix1, SMatrix, Vector1, Vector3};

/// `clock`: the nominal clock states (`error_state::CLOCK_ID` layout).
pub fn measure(
    s: &NavState,
    lever_b: &Vector3<f64>,
    sat: &Satellite,
    clock: &[f64; CLOCK_K],
) -> Ranging {
    let g = sight(s, lever_b, sat);
    let mut clock_h = [0.0; CLOCK_K];
    clock_h[0] = 1.0;
    let mut bias = clock[0];
    if sat.system > 0 {
        clock_h[sat.system] = 1.0;
        bias += clock[sat.system];
    }
    let l_n = s.q_nb * lever_b;
    let mut h = SMatrix::<f64, 1, 21>::zeros();
    let minus_u = -g.u_n.transpose();
    h.fixed_view_mut::<1, 3>(0, P_ID).copy_from(&minus_u);
    h.fixed_view_mut::<1, 3>(0, PHI_ID)
        .copy_from(&(minus_u * skew(&l_n)));
    Ranging {
        m: Measurement {
            kind: Kind::Pseudorange,
            z: Vector1::new(g.range_m + bias - sat.range_m),
            h,
            r: Matrix1::new(sat.range_var_m2),
        },
        clock_h,
        satellite: sat.id,
    }
}
