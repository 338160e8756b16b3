"""True trajectory on the WGS84 ellipsoid and exact IMU increments from a motion profile.

Position comes from integrating the NED velocity over each IMU interval with 4-point
Gauss-Legendre quadrature; latitude enters its own rate through the radii, which is resolved by
fixed-point iteration (three passes take the error below 1e-12 rad for drives of 100 km).

The increments are what ideal integrating sensors output: the integrals over each interval of
the angular rate ``omega_ib_b`` and specific force ``f_b`` resolved in the instantaneous body
frame, by the same quadrature, from

    omega_ib_b = omega_nb_b + C_bn (omega_ie_n + omega_en_n)
    f_b        = C_bn (dv_n/dt + (2 omega_ie_n + omega_en_n) x v_n - g_n)

with ``dv_n/dt`` and ``omega_nb_b`` analytic from the profile's derivatives (Groves 2013,
eq. 5.53-5.54). Nothing here calls the mechanization it is used to test.
"""

from __future__ import annotations

import numpy as np

from landnav.sim import earth
from landnav.sim.motion import Profile

_GL_X, _GL_W = np.polynomial.legendre.leggauss(4)
_CHUNK = 65536  # intervals per chunk: bounds memory for hour-long runs


def _kinematics(profile: Profile, t: np.ndarray):
    k = profile.evaluate(t)
    v, psi, theta = k["v"], k["psi"], k["theta"]
    cp, sp, ct, st = np.cos(psi), np.sin(psi), np.cos(theta), np.sin(theta)
    u = np.stack([ct * cp, ct * sp, -st], -1)
    du = np.stack([-st * k["theta_dot"] * cp - ct * sp * k["psi_dot"],
                   -st * k["theta_dot"] * sp + ct * cp * k["psi_dot"],
                   -ct * k["theta_dot"]], -1)
    v_n = v[..., None] * u
    vdot_n = k["v_dot"][..., None] * u + v[..., None] * du
    # roll = 0: omega_nb_b = [-psi_dot sin(theta), theta_dot, psi_dot cos(theta)]
    omega_nb_b = np.stack([-k["psi_dot"] * st, k["theta_dot"], k["psi_dot"] * ct], -1)
    return v_n, vdot_n, omega_nb_b, theta, psi


def _interval_nodes(t: np.ndarray) -> np.ndarray:
    """Gauss-Legendre node times, shape (n_intervals, 4)."""
    mid, half = 0.5 * (t[1:] + t[:-1]), 0.5 * np.diff(t)
    return mid[:, None] + half[:, None] * _GL_X[None, :]


def _integrate(values: np.ndarray, dt: np.ndarray) -> np.ndarray:
    """Integral over each interval of node values shaped (n, 4[, k])."""
    w = _GL_W.reshape((1, 4) + (1,) * (values.ndim - 2))
    return (values * w).sum(axis=1) * (0.5 * dt).reshape((-1,) + (1,) * (values.ndim - 2))


def _at_nodes(epoch_values: np.ndarray) -> np.ndarray:
    """Linear interpolation of per-epoch values to the nodes (used only inside radii and
    gravity, where the second-order error of 1e-13 relative is far below what matters)."""
    a, b = epoch_values[:-1, None], epoch_values[1:, None]
    s = 0.5 * (1 + _GL_X[None, :])
    return a + (b - a) * s


def true_trajectory(profile: Profile, lat0_rad: float, lon0_rad: float, h0_m: float):
    """True position, velocity, attitude at every IMU epoch ``k dt``, ``k = 0..n``.

    Returns ``t (s from start), lat, lon, h, v_n (n+1, 3), rpy (n+1, 3)``.
    """
    t = np.arange(profile.total_steps + 1) * profile.dt_s
    dt = np.diff(t)
    nodes = _interval_nodes(t)
    v_nodes = _kinematics(profile, nodes)[0]
    h = h0_m + np.concatenate(([0.0], np.cumsum(_integrate(-v_nodes[..., 2], dt))))
    h_nodes = _at_nodes(h)
    lat = np.full_like(t, lat0_rad)
    for _ in range(3):
        rm, _rn = earth.radii(_at_nodes(lat))
        lat = lat0_rad + np.concatenate(([0.0], np.cumsum(_integrate(v_nodes[..., 0] / (rm + h_nodes), dt))))
    lat_nodes = _at_nodes(lat)
    _rm, rn = earth.radii(lat_nodes)
    dlon = _integrate(v_nodes[..., 1] / ((rn + h_nodes) * np.cos(lat_nodes)), dt)
    lon = lon0_rad + np.concatenate(([0.0], np.cumsum(dlon)))
    lon = (lon + np.pi) % (2 * np.pi) - np.pi
    v_n, _vd, _w, theta, psi = _kinematics(profile, t)
    yaw = (psi + np.pi) % (2 * np.pi) - np.pi
    rpy = np.stack([np.zeros_like(t), theta, yaw], -1)
    return t, lat, lon, h, v_n, rpy


def true_increments(profile: Profile, t: np.ndarray, lat: np.ndarray, h: np.ndarray, progress=None):
    """Exact angle and velocity increments over each interval ``t[k-1]..t[k]``.

    Returns ``dtheta_b, dv_b``, shape (n, 3) each.
    """
    n = len(t) - 1
    dtheta = np.empty((n, 3))
    dv = np.empty((n, 3))
    for a in range(0, n, _CHUNK):
        b = min(n, a + _CHUNK)
        tt = t[a:b + 1]
        nodes = _interval_nodes(tt)
        v_n, vdot_n, omega_nb_b, theta, psi = _kinematics(profile, nodes)
        lat_n, h_n = _at_nodes(lat[a:b + 1]), _at_nodes(h[a:b + 1])
        c_nb = earth.dcm_from_euler(np.zeros_like(theta), theta, psi)
        w_ie = earth.omega_ie_n(lat_n)
        w_en = earth.omega_en_n(lat_n, h_n, v_n)
        g_n = np.zeros_like(v_n)
        g_n[..., 2] = earth.gravity(lat_n, h_n)
        f_n = vdot_n + np.cross(2 * w_ie + w_en, v_n) - g_n
        # C_bn x = C_nb^T x
        omega_ib_b = omega_nb_b + np.einsum("...ji,...j->...i", c_nb, w_ie + w_en)
        f_b = np.einsum("...ji,...j->...i", c_nb, f_n)
        dt = np.diff(tt)
        dtheta[a:b] = _integrate(omega_ib_b, dt)
        dv[a:b] = _integrate(f_b, dt)
        if progress is not None:
            progress(b - a)
    return dtheta, dv
