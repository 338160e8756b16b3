"""A u-blox dead-reckoning receiver's own fused solution as a reference trajectory, to compare
landnav's against (``landnav evaluate --reference drive.ubx``).

- NAV-PVAT (F9R): position, NED velocity and the vehicle's roll, pitch and heading at one
  iTOW; used whole when the log has it.
- Else NAV-PVT or HNR-PVT positions joined with the NAV-ATT or HNR-ATT attitude of the same
  iTOW. NAV-PVT carries the NED velocity; HNR-PVT only the ground speed and the direction of
  motion, so its horizontal velocity is gSpeed along headMot and its down velocity the
  negative central difference of its heights (stated in the trajectory's source).
- ESF-INS (compensated rates and accelerations) is not a pose: counted, not used.

Heights are above the ellipsoid; attitude in deg (pyubx2's scaling) becomes rad here. The
receiver's solution refers to its own reference point (the F9R's IMU unless configured
otherwise): compare with the lever arms in mind.
"""

from __future__ import annotations

import numpy as np

from landnav.trajectory import Trajectory
from landnav.units import DEG

MESSAGES = ("NAV-PVAT", "NAV-ATT", "HNR-PVT", "HNR-ATT", "NAV-PVT")


def _rows(msgs, fields) -> dict[int, tuple]:
    return {int(m.iTOW): tuple(float(getattr(m, f)) for f in fields) for m in msgs}


def reference(messages: dict[str, list], source: str, week: int | None) -> Trajectory | None:
    """The receiver's fused trajectory from the decoded messages (identity -> list), or None."""
    if messages.get("NAV-PVAT"):
        r = np.array([[m.iTOW * 1e-3, m.lat, m.lon, m.height * 1e-3, m.velN * 1e-3, m.velE * 1e-3, m.velD * 1e-3,
                       m.vehRoll, m.vehPitch, m.vehHeading] for m in messages["NAV-PVAT"]], dtype=float)
        what = "NAV-PVAT"
    else:
        att = _rows(messages.get("NAV-ATT", []) + messages.get("HNR-ATT", []), ("roll", "pitch", "heading"))
        if not att:
            return None
        pvt = messages.get("NAV-PVT", [])
        hnr = messages.get("HNR-PVT", [])
        if pvt:
            pos = {int(m.iTOW): (m.lat, m.lon, m.height * 1e-3, m.velN * 1e-3, m.velE * 1e-3, m.velD * 1e-3) for m in pvt}
            what = "NAV-PVT + attitude"
        elif hnr:
            t = np.array([m.iTOW * 1e-3 for m in hnr])
            h = np.array([m.height * 1e-3 for m in hnr])
            vd = -np.gradient(h, t) if len(t) > 1 else np.zeros(len(t))
            pos = {int(m.iTOW): (m.lat, m.lon, m.height * 1e-3, m.gSpeed * 1e-3 * np.cos(m.headMot * DEG),
                                 m.gSpeed * 1e-3 * np.sin(m.headMot * DEG), d) for m, d in zip(hnr, vd)}
            what = "HNR-PVT + attitude (down velocity from the heights)"
        else:
            return None
        common = sorted(set(pos) & set(att))
        if not common:
            return None
        r = np.array([[k * 1e-3, *pos[k], *att[k]] for k in common], dtype=float)
    order = np.argsort(r[:, 0], kind="stable")
    r = r[order]
    keep = np.concatenate(([True], np.diff(r[:, 0]) > 0))     # one record per iTOW
    r = r[keep]
    rpy = r[:, 7:10] * DEG
    rpy[:, 2] = np.angle(np.exp(1j * rpy[:, 2]))               # heading 0..360 deg -> -pi..pi
    return Trajectory(r[:, 0], r[:, 1] * DEG, r[:, 2] * DEG, r[:, 3], r[:, 4:7], rpy, week=week,
                      source=f"{source} ({what})")


def pvat_message(t_s: float, utc, lat_deg: float, lon_deg: float, h_m: float, v_n, rpy_deg) -> bytes:
    """A NAV-PVAT message (for tests and hand-offs), through pyubx2's generator."""
    from pyubx2 import GET, UBXMessage

    def e(x: float, lsb: float) -> float:      # pyubx2 truncates value / lsb towards zero
        n = round(float(x) / lsb)
        return (n + (0.25 if n >= 0 else -0.25)) * lsb
    return UBXMessage("NAV", "NAV-PVAT", GET, iTOW=int(round(t_s * 1000)), version=0, year=utc.year, month=utc.month,
                      day=utc.day, hour=utc.hour, min=utc.minute, sec=utc.second, fixType=3, numSV=12,
                      lat=e(lat_deg, 1e-7), lon=e(lon_deg, 1e-7), height=int(round(h_m * 1000)),
                      hMSL=int(round(h_m * 1000)), velN=int(round(v_n[0] * 1000)), velE=int(round(v_n[1] * 1000)),
                      velD=int(round(v_n[2] * 1000)), vehRoll=e(rpy_deg[0], 1e-5), vehPitch=e(rpy_deg[1], 1e-5),
                      vehHeading=e(rpy_deg[2] % 360.0, 1e-5)).serialize()
