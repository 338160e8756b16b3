"""BeiDou D1 and D2 subframes as words (BeiDou B1I ICD 3.0, 5.1): ten 30-bit words, each in the
low 30 bits of a 32-bit word as Android and u-blox hand them over, de-interleaved: 22
information bits then the two BCH(15,11) parity nibbles (word 1: 15 plain bits and one
codeword); the fields in them, by bit position from the subframe's first bit; and the
ephemeris record that D1's subframes and D2's pages both make."""

from __future__ import annotations

from typing import Any

import numpy as np

from landnav.gpstime import BDT_BEHIND_GPS_S, BDT_WEEK0_GPS_WEEK, WEEK_S
from landnav.io.gps_lnav import URA_M

PREAMBLE = 0x712
SC = np.pi
BITS = 300


def parity(info11: int) -> int:
    """The BCH(15,11) parity nibble of 11 information bits (generator x^4 + x + 1)."""
    r = info11 << 4
    for i in range(14, 3, -1):
        if r >> i & 1:
            r ^= 0b10011 << (i - 4)
    return r & 0xF


def frame_bits(words: list[int]) -> int | None:
    """The 300 bits of a subframe (parity bits in place) as one integer; None if a codeword's
    parity fails."""
    out = 0
    for k, w in enumerate(words):
        w &= 0x3FFFFFFF
        if k == 0:
            ok = parity((w >> 4) & 0x7FF) == (w & 0xF)
        else:
            ok = parity((w >> 19) & 0x7FF) == (w >> 4) & 0xF and parity((w >> 8) & 0x7FF) == w & 0xF
        if not ok:
            return None
        out = (out << 30) | w
    return out


def field_u(bits: int, *parts: tuple[int, int]) -> int:
    """An unsigned field made of (start, length) parts, most significant first."""
    v = 0
    for start, n in parts:
        v = (v << n) | ((bits >> (BITS - start - n)) & ((1 << n) - 1))
    return v


def field_s(bits: int, *parts: tuple[int, int]) -> int:
    """A two's complement field made of (start, length) parts."""
    n = sum(p[1] for p in parts)
    v = field_u(bits, *parts)
    return v - (1 << n) if v >> (n - 1) else v


KEPLER = ("af0", "af1", "af2", "delta_n", "cuc", "m0", "e", "cus", "crc", "crs", "sqrt_a", "i0", "cic", "omega_dot",
          "cis", "idot", "omega0", "omega")


def record(prn: int, f: dict[str, Any]) -> dict[str, Any]:
    """The ephemeris record (``Ephemerides.from_records``) of satellite ``prn`` from its decoded
    fields ``f`` (the ``sow`` of the first subframe or page, BDT ``week``, ``toe``, ``toc``, the
    clock and Keplerian elements): toe and toc dated in the week nearest the transmission, onto
    GPS time."""
    toe_week = int(f["week"]) + int(round((f["sow"] - f["toe"]) / WEEK_S))
    toc_week = int(f["week"]) + int(round((f["sow"] - f["toc"]) / WEEK_S))
    gps = BDT_WEEK0_GPS_WEEK * WEEK_S + BDT_BEHIND_GPS_S
    return {"sat": f"C{prn:02d}", "toe_s": gps + toe_week * WEEK_S + f["toe"], "toc_s": gps + toc_week * WEEK_S + f["toc"],
            "toe_sow_s": f["toe"], "week": float(toe_week), "accuracy_m": URA_M[min(int(f["urai"]), 15)],
            "health": float(f["health"]), "tgd_s": f["tgd1"], "tgd2_s": f["tgd2"], "iodc": float(f["aodc"]),
            "iode": float(f["aode"]), "transmit_sow_s": f["sow"], **{k: float(f[k]) for k in KEPLER}}
