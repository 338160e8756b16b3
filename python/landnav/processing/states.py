"""The engine's layouts, read from the Rust core (defined there once, never mirrored): the
21-state error vector's blocks, the columns of an output row and of an updates row, the update
kinds, and the chi-square gates on the normalised innovation.

``STATE["attitude"]`` is the slice of the attitude error in a state vector or std row;
``ROW["std"]`` the stds' columns of an output row; ``UPDATE_KINDS[code]`` a kind's name.
"""

from __future__ import annotations

import math

from landnav import _core

N_STATES: int = _core.N_STATES
STATE: dict[str, slice] = {name: slice(a, a + 3) for name, a in _core.STATE_BLOCKS}
ROW: dict[str, slice] = {name: slice(a, b) for name, a, b in _core.OUTPUT_ROW}
UPDATE_KINDS: tuple[str, ...] = tuple(_core.UPDATE_KINDS)
UPDATE_COLUMNS: dict[str, int] = {name: i for i, name in enumerate(_core.UPDATE_COLUMNS)}
INNOVATION_UNITS = {"gnss_position": "m", "gnss_velocity": "m/s", "zupt": "m/s", "zaru": "rad/s", "nhc": "m/s",
                    "odometer": "m/s", "tilt": "rad"}
assert set(INNOVATION_UNITS) == set(UPDATE_KINDS), "a new update kind needs its innovation unit here"


def chi2_gates(probability: float) -> list[float]:
    """The gate on the NIS for 1, 2 and 3 degrees of freedom (index 0 unused, as the engine
    takes it): the chi-square quantile at ``probability``; no gate at 1."""
    if probability >= 1:
        return [math.inf] * 4
    from scipy.special import chdtri   # the inverse survival function; scipy.stats takes 1.5 s to import
    return [math.inf] + [float(chdtri(m, 1.0 - probability)) for m in (1, 2, 3)]


def normalised_gate(probability: float, dim: int) -> float:
    """The gate on the normalised innovation sqrt(NIS / dim) of an update of ``dim`` rows."""
    return math.sqrt(chi2_gates(probability)[dim] / dim) if probability < 1 else math.inf
