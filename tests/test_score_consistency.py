"""The withholding score's consistency on a simulated drive whose filter model is the
simulator's own (``config_for_grade(..., model="simulator")``, consistent by
tests/test_consistency.py) and whose GNSS noise is white at its stated std: the z of the
withheld fixes then come from an honest std, and their RMS lies in the chi-square band of
their independent count (one per window and axis). Measured over seeds 1-3: forward 1.04-1.15,
smoothed 0.98-1.01, with or without NHC."""

import numpy as np
from scipy.stats import chi2

from landnav import sim
from landnav.config import config_for_grade
from landnav.fleet.score import score
from landnav.io.formats import RunInputs


def test_simulated_scores_are_consistent():
    g = sim.GRADES["mems-automotive"]
    s = sim.simulate("city", g, 2, gnss_std_ned_m=(0.5, 0.5, 1.0), lever_arm_b_m=(0.0, 0.0, -1.0))
    cfg = config_for_grade(g, (0.0, 0.0, -1.0), model="simulator")     # NHC and ZUPT on, the mounting known
    sc = score(RunInputs(s.imu, s.gnss, week=s.info["week"]), cfg, "20:20:50")
    c = sc.summary()["consistency"]
    n = c["forward"]["independent"]
    assert n >= 30                                   # 20-minute drive: 20 s windows every 50 s
    lo, hi = (float(np.sqrt(chi2.ppf(q, n) / n)) for q in (0.0005, 0.9995))
    for p in ("forward", "smoothed"):
        assert lo < c[p]["rms_z"] < hi, (p, c[p], lo, hi)
    # and the band catches a std off by 2x either way
    assert not lo < 2 * c["forward"]["rms_z"] < hi and not lo < c["forward"]["rms_z"] / 2 < hi
