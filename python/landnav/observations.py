"""Raw GNSS observations as a receiver records them: per epoch and satellite, each signal's
pseudorange, carrier phase, Doppler and C/N0 (RINEX 3 observation codes: C1C, L1C, D1C, S1C,
C2I, ...), with the loss-of-lock and signal-strength flags. Readers fill it
(``landnav.io.rinex_obs``).

One row per (epoch, satellite); a code the satellite's system does not record, or that is
blank in the file, is NaN. Times are GPS seconds since the GPS epoch (1980-01-06), as for
the ephemerides (``landnav.ephemeris``): a float of that size resolves 0.24 us, 1 mm of a
satellite's motion.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from landnav.checks import _lengths_match
from landnav.errors import InputError


@dataclass(frozen=True, eq=False)
class Observations:
    """Attributes
    ----------
    time_s : ndarray, shape (m,)
        The epoch of each row (receiver time, GPS seconds since the GPS epoch).
    sat : ndarray of str, shape (m,)
        "G05", "C11", ...
    values : dict of code -> ndarray, shape (m,)
        Pseudorange (m), carrier phase (cycles), Doppler (Hz), C/N0 (dB-Hz) by RINEX code.
    lli : dict of code -> ndarray of int8, shape (m,)
        Loss-of-lock indicator per code (0: none or blank; bit 0: a cycle slip possible).
    epoch_flag : ndarray of int8, shape (m,)
        The epoch's flag (0 OK, 1 power failure before it).
    approx_position_ecef_m : ndarray, shape (3,), optional
        The header's APPROX POSITION XYZ.
    """

    time_s: np.ndarray
    sat: np.ndarray
    values: dict[str, np.ndarray]
    lli: dict[str, np.ndarray]
    epoch_flag: np.ndarray
    source: str = "<array>"
    lines: np.ndarray | None = field(default=None, repr=False)
    approx_position_ecef_m: np.ndarray | None = None

    def __post_init__(self) -> None:
        m = len(self.time_s)
        _lengths_match(self.source, m, {"sat": self.sat, "epoch_flag": self.epoch_flag, **self.values})
        _lengths_match(self.source, m, self.lli)        # a code in both: its phase and its flags
        if m > 1 and np.any(np.diff(self.time_s) < 0):
            raise InputError("observation epochs go back in time", source=self.source)

    def __len__(self) -> int:
        return len(self.time_s)

    def epochs(self) -> np.ndarray:
        """The distinct epoch times, in order."""
        out: np.ndarray = np.unique(self.time_s)
        return out
