"""The precise-reference car trials (wid-car-dev, read from ../shared/data, never copied):
withholding scores of landnav's own configuration against a constraint-free forward run (GNSS
positions only, the KF-GINS way) and linear interpolation across the gaps (20 s windows, the
first 20 s after the car first moves, one every 50 s)."""

import warnings

import numpy as np
import pytest

from landnav.errors import DataWarning
from landnav.fleet.score import score
from landnav.processing.pipeline import load

FREE = {"nhc": {"enabled": False}, "zupt": {"enabled": False}, "vehicle": {"mounting_rpy_deg": [0.0, 0.0, 0.0]}}


def trial(shared_data, name, overrides=None):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        return load(None, fmt="wid", drive=shared_data / "wid-car-dev" / name, overrides=overrides)


def test_wid_reader(shared_data):
    """The time column steps 0.1 a row at 100 Hz (SOURCE.md): found and said; the fixes are the
    rows where the held position changes (about 5 Hz)."""
    with pytest.warns(DataWarning, match="mis-scaled, the 13372 rows are taken as 0.01 s apart"):
        _cfg, inp = load(None, fmt="wid", drive=shared_data / "wid-car-dev" / "trial02")
    assert len(inp.imu) == 13372 - 1
    assert inp.imu.time_s[-1] == pytest.approx(133.71)
    assert inp.notes["gnss_updates"] == len(inp.gnss)
    assert np.median(np.diff(inp.gnss.time_s)) == pytest.approx(0.2, abs=0.01)
    assert inp.notes["gnss_std"].endswith("not reported")
    assert "drive.gnss_std_ned_m" in inp.notes["gnss_noise"]["position_std"]


@pytest.fixture(scope="module")
def scores(shared_data):
    out = {}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        for name in ("trial02", "trial09", "trial10"):
            cfg, inp = trial(shared_data, name)
            own = score(inp, cfg, "20:20:50")
            cfg_free, inp_free = trial(shared_data, name, FREE)
            out[name] = (own, score(inp_free, cfg_free, "20:20:50").summary())
    return out


@pytest.mark.parametrize("name", ["trial02", "trial09", "trial10"])
def test_wid_scores(scores, name):
    """Every pass far below the interpolation floor, the constrained forward run better than
    the free one (GNSS positions only), the output from the first fix on, and a std honest to
    its statistic: RMS(z) inside the 99.9 % chi-square band of 2 x the scored windows (the
    z of one window are one drift: one sample per axis)."""
    from scipy.stats import chi2
    own, free = scores[name]
    s = own.summary()
    assert s["scored_windows"] >= 1
    assert s["forward_mean_of_max_m"] < free["forward_mean_of_max_m"]
    assert s["smoothed_mean_of_max_m"] < s["interpolation_mean_of_max_m"] / 10
    n = 2 * s["scored_windows"]
    lo, hi = (float(np.sqrt(chi2.ppf(q, n) / n)) for q in (0.0005, 0.9995))
    for p in ("forward", "smoothed"):
        assert lo < s["consistency"][p]["rms_z"] < hi, (p, s["consistency"][p])
    sol = own.solution
    assert sol.forward.time_s[0] < 0.5            # from the first fix (the trial starts at 0 s)
    assert sol.meta["mounting"]["from"].startswith("estimated")


def test_wid_std_is_honest_over_all_offsets(shared_data):
    """The preset's std over more windows than one trial holds: the three trials withheld
    20 s every 50 s from 5, 20 and 35 s after the car first moves (as scripts/loo_presets.py
    chooses by), 13 windows in all. Per pass, RMS(z) of all their z lies in the 99.9 %
    chi-square band of 2 x 13 samples (0.59-1.44). In sample: the preset's values were chosen
    on these windows; the README gives each trial scored with values chosen on the others."""
    from scipy.stats import chi2
    z = {"forward": [], "smoothed": []}
    windows = 0
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        for name in ("trial02", "trial09", "trial10"):
            cfg, inp = trial(shared_data, name)
            for first in (5, 20, 35):
                p = score(inp, cfg, f"20:{first}:50").points
                windows += p.window.nunique()
                for k in z:
                    z[k].append(p.loc[p["pass"] == k, ["z_north", "z_east"]].to_numpy().ravel())
    n = 2 * windows
    lo, hi = (float(np.sqrt(chi2.ppf(q, n) / n)) for q in (0.0005, 0.9995))
    for k, v in z.items():
        rms = float(np.sqrt(np.mean(np.concatenate(v) ** 2)))
        assert lo < rms < hi, (k, rms, windows)


def test_wid_mounting_is_one_unit(scores):
    """The three trials are one car and one unit: the estimated mounting pitch agrees within
    0.5 deg and the yaw within 1.5 deg between them (measured 2026-12-17: 0.8-1.1 and -2.0 to
    -2.9 deg; the yaw rests on the first pass's heading)."""
    m = np.array([scores[n][0].solution.meta["mounting"]["rpy_deg"] for n in ("trial02", "trial09", "trial10")])
    assert np.ptp(m[:, 1]) < 0.5
    assert np.ptp(m[:, 2]) < 1.5


def test_wid_growth_curve(scores, tmp_path):
    """scores_growth.csv: the forward error grows into the window (its last second against its
    first); the smoothed one, pinned by the fix that closes the window, ends far below it and
    is smaller on average over the window (near the window's start the two are alike: the
    forward pass has just left a fix)."""
    from landnav.fleet.score import write_score
    own, _free = scores["trial02"]
    g = own.growth()
    fwd, smo = g[g["pass"] == "forward"].set_index("second"), g[g["pass"] == "smoothed"].set_index("second")
    assert fwd["mean"].iloc[-1] > 3 * fwd["mean"].iloc[0]
    assert smo["max"].iloc[-1] < fwd["max"].iloc[-1] / 3
    assert smo["mean"].mean() < fwd["mean"].mean()
    assert set(g.windows) <= {1, 2}
    paths = write_score(own, tmp_path)
    assert paths["scores_growth.csv"].read_text().startswith("pass,second,mean,max,windows")
