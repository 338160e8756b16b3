"""Is the filter's covariance honest? Monte-Carlo NEES of position, velocity and attitude, forward
and smoothed, over 20 seeds of the tactical city drive, with the simulator's own error model
(config_for_grade(..., model="simulator")).

Per seed, the time-averaged NEES of each 3-state block (the sum of the three components'
squared errors over their variances: its expectation is 3 whatever the correlations between
them); the seeds are independent, so the mean of the 20 averages has a band from their spread
(Student t, 99 %). Epochs within a drive are correlated, which is why the band comes from the
seeds and not from a chi-square of all epochs."""

import dataclasses

import numpy as np
import pytest
from scipy.stats import t as student_t

from landnav import sim
from landnav.config import config_for_grade, with_overrides
from landnav.evaluate import compare
from landnav.processing.integrate import process

SEEDS = range(1, 21)
LEVER = (0.2, -0.1, -1.0)
# the filter does not model axis misalignment: the simulated unit has none
TACTICAL = dataclasses.replace(sim.GRADES["tactical"], gyro_misalign_deg=0.0, accel_misalign_deg=0.0)
BLOCKS = ("forward position", "forward velocity", "forward attitude",
          "smoothed position", "smoothed velocity", "smoothed attitude")


def _nees(cfg) -> np.ndarray:
    """(seeds, 6): each seed's time-averaged NEES of the six blocks."""
    out = []
    for seed in SEEDS:
        s = sim.simulate("city", TACTICAL, seed, gnss_std_ned_m=(0.02, 0.02, 0.02), lever_arm_b_m=LEVER)
        sol = process(s.imu, s.gnss, cfg)
        row = []
        for tr, sd in ((sol.forward, sol.forward_std), (sol.smoothed, sol.smoothed_std)):
            e = compare(tr, s.truth)
            for err, sig in ((e.pos_ned_m, sd.pos_ned_m), (e.vel_ned_m_s, sd.vel_ned_m_s), (e.att_rpy_rad, sd.att_rpy_rad)):
                row.append(float(((err / sig) ** 2).sum(axis=1).mean()))
        out.append(row)
    return np.array(out)


def _band(x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    se = x.std(axis=0, ddof=1) / np.sqrt(len(x))
    return x.mean(axis=0), student_t.ppf(0.995, len(x) - 1) * se


@pytest.fixture(scope="module")
def unconstrained():
    cfg = config_for_grade(TACTICAL, LEVER, model="simulator")
    return _nees(with_overrides(cfg, {"nhc": {"enabled": False}, "zupt": {"enabled": False}}, "test"))


def test_gnss_ins_nees_is_consistent_forward_and_smoothed(unconstrained):
    """GNSS/INS alone, the filter's model the simulator's: every block's mean NEES within the
    99 % band of its mean around 3 (measured: forward 3.05 / 3.06 / 3.14, smoothed 3.15 / 3.04 /
    2.96, bands 0.09 / 0.12 / 0.40 and 0.18 / 0.14 / 0.47), and the bands narrow enough to see a
    10 % error in position and velocity. The smoothed covariance is the full RTS recursion
    (Ps kept whole from epoch to epoch, its diagonal output): as consistent as the forward."""
    mean, band = _band(unconstrained)
    for name, m, b in zip(BLOCKS, mean, band):
        assert abs(m - 3.0) < b, (name, m, b)
    assert (band[[0, 1, 3, 4]] < 0.3).all(), band


def test_conservative_presets_are_pessimistic_not_optimistic(unconstrained):
    """The presets as a datasheet gives them (the turn-on bias as the Gauss-Markov process)
    and the vehicle constraints (their 0.1 m/s noise is set for real vehicles; the simulated
    one obeys them exactly): the filter claims more uncertainty than it has, never less. The
    consistency test above fails with the conservative model (forward attitude 1.96, band
    0.27; forward position 2.73, band 0.08), which the old single-sample bounds (2.7..19 on the
    9-state sum) accepted. Measured with the constraints: 2.92 / 2.86 / 2.83 forward, 3.10 /
    2.98 / 2.77 smoothed."""
    conservative = _band(_nees(config_for_grade(TACTICAL, LEVER)))
    constrained = _band(_nees(config_for_grade(TACTICAL, LEVER, model="simulator")))
    for (mean, band), what in ((conservative, "conservative"), (constrained, "constraints")):
        assert (mean < 3.0 + band).all(), (what, mean, band)      # never optimistic
    assert conservative[0][2] + conservative[1][2] < 3.0, conservative       # attitude clearly pessimistic
    assert (constrained[0] > 2.4).all(), constrained                # within 20 %: measured 2.77..3.10
