"""Attitude conversions: round trips to 1e-12, and agreement with an independent DCM formula."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from landnav import _core
from landnav.sim import earth as sim_earth

angles = st.tuples(
    st.floats(-np.pi + 1e-6, np.pi - 1e-6),
    st.floats(-np.pi / 2 + 1e-3, np.pi / 2 - 1e-3),   # away from gimbal lock, where Euler is singular
    st.floats(-np.pi + 1e-6, np.pi - 1e-6),
)


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


@settings(max_examples=300, deadline=None)
@given(st.lists(angles, min_size=1, max_size=20))
def test_euler_dcm_quaternion_rotvec_round_trips(rows):
    rpy = np.array(rows)
    c = _core.dcm_from_euler(rpy)
    np.testing.assert_allclose(_wrap(_core.euler_from_dcm(c) - rpy), 0, atol=1e-12)
    q = _core.quat_from_dcm(c)
    np.testing.assert_allclose(np.linalg.norm(q, axis=1), 1, atol=1e-14)
    np.testing.assert_allclose(_core.dcm_from_quat(q), c, atol=1e-12)
    phi = _core.rotvec_from_quat(q)
    assert (np.linalg.norm(phi, axis=1) <= np.pi + 1e-12).all()
    q2 = _core.quat_from_rotvec(phi)
    # q and -q are one rotation
    sign = np.sign(np.sum(q * q2, axis=1))[:, None]
    np.testing.assert_allclose(q2 * sign, q, atol=1e-12)


@settings(max_examples=200, deadline=None)
@given(arrays(np.float64, (8, 3), elements=st.floats(-3.0, 3.0)))
def test_rotvec_quaternion_round_trip(phi):
    phi = phi[np.linalg.norm(phi, axis=1) < np.pi - 1e-6]
    if len(phi):
        np.testing.assert_allclose(_core.rotvec_from_quat(_core.quat_from_rotvec(phi)), phi, atol=1e-12)


@settings(max_examples=100, deadline=None)
@given(st.lists(angles, min_size=1, max_size=10))
def test_core_dcm_matches_the_simulator_formula(rows):
    rpy = np.array(rows)
    c_sim = sim_earth.dcm_from_euler(rpy[:, 0], rpy[:, 1], rpy[:, 2]).reshape(-1, 9)
    np.testing.assert_allclose(_core.dcm_from_euler(rpy), c_sim, atol=1e-15)


def test_known_rotation():
    # yaw 90 deg: body forward points east
    c = _core.dcm_from_euler(np.array([[0.0, 0.0, np.pi / 2]])).reshape(3, 3)
    np.testing.assert_allclose(c @ [1, 0, 0], [0, 1, 0], atol=1e-15)
    # pitch 90 deg: body forward points up (-down)
    c = _core.dcm_from_euler(np.array([[0.0, np.pi / 2, 0.0]])).reshape(3, 3)
    np.testing.assert_allclose(c @ [1, 0, 0], [0, 0, -1], atol=1e-15)


def test_the_core_refuses_column_ordered_rows():
    """A Fortran-ordered (n, 3) array (``np.array([r, p, y]).T``) is contiguous, but its values
    run column after column: the core read them as rows and returned another rotation, without
    a word. It is now a ValueError, in every entry point that takes rows."""
    rpy = np.array([[0.1, 0.2, 0.3], [0.0, 0.0, 0.0]])
    by_columns = np.asfortranarray(rpy)
    assert by_columns.flags.f_contiguous and not by_columns.flags.c_contiguous
    with pytest.raises(ValueError, match="rpy: array must be C-contiguous"):
        _core.dcm_from_euler(by_columns)
    with pytest.raises(ValueError, match="array 0: array must be C-contiguous"):
        _core.format_table([by_columns], [("f", 3)] * 3)
    dt = np.full(2, 0.005)
    with pytest.raises(ValueError, match="dv_b: array must be C-contiguous"):
        _core.still_mask(np.zeros((2, 3)), by_columns, dt, 2, 0.05, 0.01)
    np.testing.assert_array_equal(_core.dcm_from_euler(np.ascontiguousarray(by_columns)), _core.dcm_from_euler(rpy))
