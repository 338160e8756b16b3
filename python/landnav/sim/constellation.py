"""Generated satellite constellations for the raw GNSS simulator: Walker constellations on
circular orbits with each system's nominal plane count, inclination and radius, written as
broadcast ephemerides (``Ephemerides``), so the simulator and the solution place satellites by
the same records as a real navigation file would.

GPS 24/6/1 at 55 deg and 26 559.7 km (IS-GPS-200's nominal 24-slot constellation in six
planes), Galileo 24/3/1 at 56 deg and 29 600 km (its Walker 24/3/1), BeiDou's MEOs 24/3/1 at
55 deg and 27 906 km. The orbits carry no harmonic terms: a satellite moves on its circle with
the system's gravity constant, the node fixed in inertial space (ECEF longitude of the node
falling with the Earth's rate). Each satellite gets a record every ``ISSUE_S`` (toe on the
hour), so that ``orbits.usable`` finds one within its age limit, and a clock polynomial drawn
from ``rng`` (offset within 0.5 ms, drift within 1e-11 s/s, as broadcast clocks are) and a
group delay within 10 ns.
"""

from __future__ import annotations

import numpy as np

from landnav.ephemeris import ELEMENTS, Ephemerides
from landnav.gnss.orbits import MU, OMEGA_E
from landnav.gpstime import BDT_BEHIND_GPS_S, BDT_WEEK0_GPS_WEEK, WEEK_S

# satellites, planes, phasing, inclination (deg), orbit radius (m), the PRNs used
WALKER = {"G": (24, 6, 1, 55.0, 26_559_700.0, range(1, 25)),
          "E": (24, 3, 1, 56.0, 29_600_000.0, range(1, 25)),
          "C": (24, 3, 1, 55.0, 27_906_100.0, range(19, 43))}    # MEO PRNs: no GEO among them
ISSUE_S = 7200.0


def walker(systems: str, t0_gps_s: float, t1_gps_s: float, rng: np.random.Generator,
           raan0_rad: float = 0.3) -> Ephemerides:
    """Records of the ``systems`` ("GEC", a letter each) valid from ``t0_gps_s`` to
    ``t1_gps_s`` (GPS seconds since the GPS epoch, both in one GPS week)."""
    week = int(t0_gps_s // WEEK_S)
    if int(t1_gps_s // WEEK_S) != week:
        raise ValueError("a generated constellation spans one GPS week")
    toes = np.arange(np.floor(t0_gps_s / 3600.0) * 3600.0, t1_gps_s + ISSUE_S, ISSUE_S)
    rows: list[dict[str, float | str]] = []
    for sys in systems:
        n_sat, planes, phasing, inc_deg, radius, prns = WALKER[sys]
        per = n_sat // planes
        n = np.sqrt(MU[sys] / radius ** 3)
        for k, prn in enumerate(prns):
            p, j = divmod(k, per)
            raan = raan0_rad + 2 * np.pi * p / planes
            u0 = 2 * np.pi * j / per + 2 * np.pi * phasing * p / n_sat      # argument of latitude at t0
            af0, af1, tgd = rng.uniform(-5e-4, 5e-4), rng.uniform(-1e-11, 1e-11), rng.uniform(-1e-8, 1e-8)
            for toe in toes:
                sow_gps = toe - week * WEEK_S
                # the system's own seconds of week and week (BeiDou's: 14 s and 1356 weeks behind)
                sow = sow_gps - BDT_BEHIND_GPS_S if sys == "C" else sow_gps
                wk = week - BDT_WEEK0_GPS_WEEK if sys == "C" else week
                # the ECEF node longitude is omega0 - omega_e * (system sow): omega0 keeps the
                # node fixed in inertial space across records
                rows.append({"sat": f"{sys}{prn:02d}", "toe_s": toe, "toc_s": toe, "m0": u0 + n * (toe - t0_gps_s),
                             "omega0": raan + OMEGA_E[sys] * (sow - sow_gps), "i0": np.radians(inc_deg),
                             "sqrt_a": np.sqrt(radius), "toe_sow_s": sow, "week": float(wk),
                             "af0": af0 + af1 * (toe - t0_gps_s), "af1": af1,
                             "tgd_s": tgd, "iode": float(int(toe // ISSUE_S) % 256),
                             # GPS's IODC ends in the IODE (IS-GPS-200 20.3.4.4); Galileo broadcasts none
                             "iodc": np.nan if sys == "E" else float(int(toe // ISSUE_S) % 256)})
    defaults = {k: 0.0 for k in ELEMENTS} | {"accuracy_m": 2.0, "tgd2_s": np.nan, "iodc": 0.0, "transmit_sow_s": 0.0}
    recs = [defaults | r for r in rows]
    return Ephemerides(np.array([r["sat"] for r in recs]), np.array([r["toc_s"] for r in recs], dtype=float),
                       np.array([r["toe_s"] for r in recs], dtype=float),
                       {k: np.array([r[k] for r in recs], dtype=float) for k in ELEMENTS}, "generated Walker constellation")
