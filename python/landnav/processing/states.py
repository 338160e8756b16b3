"""The engine's layouts, read from the Rust core (defined there once, never mirrored): the
21-state error vector's blocks, the columns of an output row and of an updates row, the update
kinds, and the chi-square gates on the normalised innovation.

``STATE["attitude"]`` is the slice of the attitude error in a state vector or std row;
``ROW["std"]`` the stds' columns of an output row; ``UPDATE_KINDS[code]`` a kind's name.
"""

from __future__ import annotations

import math
from statistics import NormalDist

from landnav import _core

N_STATES: int = _core.N_STATES
STATE: dict[str, slice] = {name: slice(a, a + 3) for name, a in _core.STATE_BLOCKS}
ROW: dict[str, slice] = {name: slice(a, b) for name, a, b in _core.OUTPUT_ROW}
UPDATE_KINDS: tuple[str, ...] = tuple(_core.UPDATE_KINDS)
UPDATE_COLUMNS: dict[str, int] = {name: i for i, name in enumerate(_core.UPDATE_COLUMNS)}
INNOVATION_UNITS = {"gnss_position": "m", "gnss_velocity": "m/s", "zupt": "m/s", "zaru": "rad/s", "nhc": "m/s",
                    "odometer": "m/s", "tilt": "rad", "pseudorange": "m", "doppler": "m/s"}
assert set(INNOVATION_UNITS) == set(UPDATE_KINDS), "a new update kind needs its innovation unit here"


def chi2_gates(probability: float) -> list[float]:
    """The gate on the NIS for 1, 2 and 3 degrees of freedom (index 0 unused, as the engine
    takes it): the chi-square quantile at ``probability``; no gate at 1."""
    if probability >= 1:
        return [math.inf] * 4
    return [math.inf] + [chi2_quantile(m, probability) for m in (1, 2, 3)]


def chi2_quantile(dof: int, probability: float) -> float:
    """The chi-square quantile for 1, 2 or 3 degrees of freedom, from closed forms (scipy.special
    takes 0.3 s to import, a third of a run's start): for 1 the square of a normal quantile,
    for 2 -2 ln(1 - p), for 3 Newton's method on the exact survival function
    erfc(sqrt(x/2)) + sqrt(2x/pi) exp(-x/2) (tested against scipy's chdtri to 1e-12)."""
    if not 0.0 < probability < 1.0:
        raise ValueError(f"a chi-square quantile needs 0 < probability < 1, got {probability}")
    q = 1.0 - probability
    if dof == 1:
        return NormalDist().inv_cdf(q / 2.0) ** 2     # the lower tail keeps its digits where q is tiny
    if dof == 2:
        return -2.0 * math.log(q)
    if dof != 3:
        raise ValueError(f"chi2_quantile covers 1 to 3 degrees of freedom, got {dof}")
    x = -2.0 * math.log(q) + 1.0                       # above the quantile for 2: a start on the right side
    for _ in range(100):
        r = math.sqrt(x / 2.0)
        sf = math.erfc(r) + 2.0 * r / math.sqrt(math.pi) * math.exp(-x / 2.0)
        pdf = r / math.sqrt(math.pi) * math.exp(-x / 2.0)
        step = (math.log(sf) - math.log(q)) * sf / pdf   # Newton on log sf: well scaled in the far tail
        x = max(x + step, x / 4.0)
        if abs(step) <= 1e-15 * x:
            return x
    raise ArithmeticError(f"chi-square quantile for {probability} did not converge")


def normalised_gate(probability: float, dim: int) -> float:
    """The gate on the normalised innovation sqrt(NIS / dim) of an update of ``dim`` rows."""
    return math.sqrt(chi2_gates(probability)[dim] / dim) if probability < 1 else math.inf
