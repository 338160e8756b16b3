"""landnav: land-vehicle INS/GNSS post-processing.

Types
-----
``ImuIncrements`` (time, ``dtheta_b``, ``dv_b``), ``GnssPositions`` (antenna positions and
their std), ``Trajectory`` (time, position, ``v_n``, ``rpy_rad``, optional stds), ``NavState``
(one state), ``ImuErrors`` and ``StateStd`` (the filter's IMU error estimates and state stds).

Frames
------
- n: local-level North-East-Down (NED).
- b: body, forward-right-down; readers rotate other mountings into it.
- e: ECEF on the WGS84 ellipsoid; geodetic latitude, longitude, ellipsoidal height.
- Attitude: quaternion ``q_nb`` inside the core, Euler ZYX at the edges,
  ``C_nb = Rz(yaw) Ry(pitch) Rx(roll)`` rotates body vectors into n.

Variable naming
---------------
Frames are suffixes (``v_n``, ``f_b``, ``omega_ie_n``), units too where not SI (``lat_deg``,
``accel_x_g``). A rotation ``x_ab`` (``q_ab``, ``c_ab``) maps vectors from frame b into frame a,
``v_a = c_ab v_b``: ``c_nb`` takes body vectors into n, ``c_vb`` into the vehicle frame. The
filter's state blocks and update kinds come from the Rust core (``landnav.processing.states``).
Inside everything is SI and radians.

Packages
--------
``io`` readers and writers; ``config``; ``processing`` (standstill, alignment, mechanization,
the filter, the one run path ``pipeline``); ``thesis`` (the 2004 study); ``characterize``;
``output`` (results folder, exports, report); ``plotting``; ``fleet`` (batches, studies,
outages, scores); ``sim``; ``cli``.

Units
-----
m, s, m/s, m/s^2, rad, rad/s inside. Degrees, g, deg/h, mGal and ppm only in files and on
the command line, named there.

References
----------
Savage (1998), strapdown algorithms; Shin (2005), low-cost INS; Groves (2013), Principles of
GNSS, Inertial, and Multisensor Integrated Navigation Systems; NIMA TR8350.2 (WGS84).
"""

from landnav.errors import DataWarning, InputError

__version__ = "0.1.0"
__all__ = ["DataWarning", "GnssPositions", "ImuErrors", "ImuIncrements", "InputError", "NavState",
           "StateStd", "Trajectory", "core_version", "mechanize"]

# imported on first use, so that `landnav --help` and the commands reach their work without
# loading numpy and the core first (PEP 562)
_LAZY = {"core_version": ("landnav._core", "__version__"), "mechanize": ("landnav.processing.mechanize", "mechanize"),
         **{name: ("landnav.types", name) for name in ("GnssPositions", "ImuErrors", "ImuIncrements", "NavState",
                                                       "StateStd", "Trajectory")}}


def __getattr__(name: str):
    if name in _LAZY:
        import importlib
        module, attr = _LAZY[name]
        value = getattr(importlib.import_module(module), attr)
        globals()[name] = value
        return value
    raise AttributeError(f"module 'landnav' has no attribute {name!r}")
