"""What makes the std honest, a test per cause: the consistency statistic itself, constraint
noise independent of the covariance rate, the GNSS errors' correlation, the mounting's
uncertainty, the lag measured on what it shifts and never on withheld fixes, and no silent
fallback or hidden gap."""

import warnings

import numpy as np
import pytest
from scipy import stats

from landnav.errors import DataWarning
from landnav.fleet.score import consistency
from landnav.processing.gnss_noise import decorrelated
from landnav.processing.pipeline import load, run
from landnav.types import GnssPositions


def test_consistency_of_standard_normal_samples(rng):
    """N(0, 1) samples: RMS(z)^2 n is chi-square with n degrees of freedom, the share within 2 is
    binomial with p = 0.9545; both inside their 99.9 % bands, and z twice too large outside."""
    n = 2000
    z = rng.standard_normal(n)
    c = consistency(z)
    lo, hi = (np.sqrt(stats.chi2.ppf(q, n) / n) for q in (0.0005, 0.9995))
    assert lo < c["rms_z"] < hi and c["z_samples"] == n
    p2 = 2 * stats.norm.cdf(2) - 1
    k_lo, k_hi = stats.binom.ppf([0.0005, 0.9995], n, p2) / n
    assert k_lo <= c["z_within_2"] <= k_hi
    assert consistency(2 * z)["rms_z"] > hi and consistency(2 * z)["z_within_2"] < k_lo
    assert np.isnan(consistency(np.empty(0))["rms_z"])
    # the band of an honest RMS(z) for n independent samples; one window is two (one per axis)
    np.testing.assert_allclose(consistency(z)["rms_z_band_95"], [np.sqrt(stats.chi2.ppf(q, n) / n) for q in (0.025, 0.975)])
    np.testing.assert_allclose(consistency(z[:200], 2)["rms_z_band_95"], [0.159, 1.921], atol=1e-3)


def test_gnss_decorrelation_gives_the_same_information_per_second():
    """With a correlation time T, fixes dt apart count as one per T: variance x T / dt, so 5 and
    10 Hz fixes give the same information per second (sum of 1/var over a second); a fix after a
    gap of T or more, and T = 0, are untouched."""
    def fixes(hz, n):
        t = np.arange(n) / hz
        t[n // 2:] += 5.0                          # a 5 s gap
        z = np.zeros(n)
        return GnssPositions(t, z + 0.8, z + 0.2, z + 10.0, np.full((n, 3), 0.05))
    info = {}
    for hz in (5.0, 10.0):
        g = fixes(hz, 100)
        d = decorrelated(g, 2.0)
        k = d.std_ned_m[:, 0] / g.std_ned_m[:, 0]
        assert k[0] == 1.0 and k[50] == 1.0        # the first fix and the one after the gap
        np.testing.assert_allclose(k[1:50], np.sqrt(2.0 * hz))
        info[hz] = np.sum(1 / d.std_ned_m[1:50, 0] ** 2) / (49 / hz)
    assert info[5.0] == pytest.approx(info[10.0])
    assert decorrelated(fixes(5.0, 10), 0.0).std_ned_m[3, 0] == 0.05


def wid(shared_data, name="trial02", **over):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        return load(None, fmt="wid", drive=shared_data / "wid-car-dev" / name, overrides=over or None)


def test_constraint_std_does_not_depend_on_the_covariance_rate(shared_data):
    """A real drive (WID trial02) with one GNSS window withheld and a fixed mounting: the
    forward position and yaw std at the window's end at 5, 10 and 20 Hz agree within 2 %
    (discretisation alone); fed as independent measurements at every epoch (the old rule:
    a constraint interval below the epoch's) the 20 Hz position std was 10 % below the 5 Hz one."""
    # the mounting and the lag given: no consider runs, the filter's own std alone; a small
    # VRW, so that NHC carries much of what the filter knows in the window (with the preset's
    # VRW of 1 the old rule's 20 Hz std is only 3 % smaller)
    cfg, inp = wid(shared_data, vehicle={"mounting_rpy_deg": [-1.3, 1.1, -2.0]},
                   time={"estimate_gnss_lag": False, "gnss_lag_s": -0.10},
                   imu_noise={"arw_deg_sqrt_h": 1.0, "vrw_m_s_sqrt_h": 0.1})
    a = inp.gnss.time_s[0] + 30.0
    win = [(a, a + 20.0)]

    def std_at_end(interval_s, hz):
        from landnav.config import with_overrides
        c = with_overrides(cfg, {"filter": {"covariance_rate_hz": hz, "constraint_interval_s": interval_s}}, "test")
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataWarning)
            s = run(inp, c, withhold=win).forward_std.at(np.array([a + 19.5]))
        return np.hypot(*s.pos_ned_m[0, :2]), s.att_rpy_rad[0, 2]
    ref = std_at_end(0.2, 5.0)
    for hz in (10.0, 20.0):
        np.testing.assert_allclose(std_at_end(0.2, hz), ref, rtol=0.02)
    old = std_at_end(1e-3, 20.0)
    assert old[0] < 0.95 * ref[0]


def test_mounting_uncertainty_widens_the_std_where_nhc_bridges(shared_data):
    """An estimated mounting's pitch and yaw std reach the solution's std (consider runs): in a
    withheld window, where NHC alone holds the heading, the forward position std grows beyond
    the filter's own, by the deviation of the run with the yaw moved by its std; where fixes
    are used the widening is small against the window's."""
    cfg, inp = wid(shared_data, time={"estimate_gnss_lag": False, "gnss_lag_s": -0.10})   # the mounting alone
    a = inp.gnss.time_s[0] + 30.0
    win = [(a, a + 20.0)]
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        sol = run(inp, cfg, withhold=win)
    m = sol.meta["mounting"]
    assert set(sol.meta["consider"]["mounting_std_deg"]) == {"pitch", "yaw"}
    assert "gnss_lag_std_s" not in sol.meta["consider"]
    from landnav.config import with_overrides
    given = with_overrides(cfg, {"vehicle": {"mounting_rpy_deg": [round(x, 4) for x in m["rpy_deg"]]}}, "test")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        own = run(inp, given, withhold=win)       # the same mounting, taken as exact (std 0)
    assert "consider" not in own.meta
    t = sol.forward.time_s
    inside = (t > a + 10) & (t < a + 20)
    h = lambda s: np.hypot(s.pos_ned_m[:, 0], s.pos_ned_m[:, 1])   # noqa: E731
    added = np.sqrt(np.maximum(h(sol.forward_std) ** 2 - h(own.forward_std) ** 2, 0.0))   # the consider part
    assert (h(sol.forward_std) >= h(own.forward_std) - 1e-12).all()
    # 0.39 deg of yaw over the window's 10-20 s at 3-4 m/s walks decimetres sideways
    assert added[inside].max() > 0.1
    aided = (t > a - 20) & (t < a - 5)
    assert added[aided].max() < 0.5 * added[inside].max()


def test_the_lag_never_sees_withheld_fixes(shared_data):
    """A score run's lag is found on the fixes that remain: moving the withheld fixes 50 m
    leaves it the same to the last bit, while the estimate on every fix differs."""
    from dataclasses import replace

    from landnav.fleet.score import score_windows
    from landnav.processing.timing import lag_estimates
    cfg, inp = wid(shared_data)
    win = score_windows(inp.gnss, 20.0, 20.0, 50.0)
    inside = np.zeros(len(inp.gnss), bool)
    for a, b in win:
        inside |= (inp.gnss.time_s >= a) & (inp.gnss.time_s < b)
    moved = replace(inp, gnss=replace(inp.gnss, lat_rad=inp.gnss.lat_rad + inside * np.sin(np.arange(len(inside)))
                                      * 50.0 / 6.4e6))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        lags = [run(x, cfg, withhold=win).meta["gnss_lag_estimate"] for x in (inp, moved)]
    assert lags[0]["lag_s"] == lags[1]["lag_s"] is not None
    assert lags[0]["lag_s"] != lag_estimates(inp.imu, inp.gnss)["lag_s"]
    assert lags[0]["stamped"] == ("early" if lags[0]["lag_s"] < 0 else "late")


def test_smoothed_fallback_is_marked():
    """A smoothed row the engine could not give (NaN) is the forward row, and said."""
    from landnav.processing.integrate import smoothed_fallbacks
    from landnav.processing.states import ROW
    fwd = np.random.default_rng(1).random((4, ROW["imu_errors"].stop))
    smo = fwd + 1.0
    smo[2, ROW["state"].start] = np.nan
    with pytest.warns(DataWarning, match="1 smoothed epochs without a finite smoothed state"):
        bad = smoothed_fallbacks(fwd, smo)
    assert bad.tolist() == [False, False, True, False]
    np.testing.assert_array_equal(smo[2], fwd[2])
    np.testing.assert_array_equal(smo[0], fwd[0] + 1.0)


def test_city_gap_shows_as_a_gap(shared_data, tmp_path):
    """The city phone drive's real 53 s gap (SOURCE.md; NHC bridges it) is a GNSS gap in
    summary.json, the report and the KML, never "gnss"."""
    from landnav.output.export import export
    from landnav.output.report import write_report
    from landnav.output.results import read_results, write_run
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        cfg, inp = load(None, fmt="nsr", drive=shared_data / "nsr-phone-drives" / "20201121_152755_city")
        sol = run(inp, cfg)
    gaps = [g for g in sol.summary()["gnss_gaps"] if abs(g["length_s"] - 53.0) < 0.5]
    assert len(gaps) == 1 and gaps[0]["path_m"] > 400 and gaps[0]["constrained_share"] > 0.5
    g = gaps[0]
    t = sol.forward.time_s
    inside = (t > g["start_s"] + 2) & (t < g["end_s"] - 2)
    assert not (sol.kind_of_epochs()[inside] == "gnss").any()
    write_run(sol, tmp_path)
    res = read_results(tmp_path)
    export(res, tmp_path, ["kml"])
    name = f"GNSS gap {g['start_s']:.1f}-{g['end_s']:.1f} s (53.0 s, bridged by the vehicle constraints)"
    assert name in (tmp_path / "track.kml").read_text()
    write_report(res, tmp_path / "report.html")
    assert f"{g['start_s']:.2f}" in (tmp_path / "report.html").read_text()


def test_the_lag_uncertainty_is_carried_into_the_std(shared_data):
    """The fixes' lag is estimated with a std (a jackknife over blocks of fixes); where the
    smoothed track follows the fixes, a lag off by dt puts it v dt along the track, so the std
    the lag adds (the consider run's) is about the speed times the lag's std."""
    cfg, inp = wid(shared_data, vehicle={"mounting_rpy_deg": [-1.3, 1.1, -2.0]})
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        sol = run(inp, cfg)
        lag = sol.meta["gnss_lag_estimate"]
        given = run(inp, wid(shared_data, vehicle={"mounting_rpy_deg": [-1.3, 1.1, -2.0]},
                             time={"estimate_gnss_lag": False, "gnss_lag_s": lag["lag_s"]})[0])
    assert 0.001 < lag["std_s"] < 0.2 and sol.meta["consider"]["gnss_lag_std_s"] == lag["std_s"]
    assert "consider" not in given.meta
    h = lambda s: np.hypot(s.pos_ned_m[:, 0], s.pos_ned_m[:, 1])   # noqa: E731
    added = np.sqrt(np.maximum(h(sol.smoothed_std) ** 2 - h(given.smoothed_std) ** 2, 0.0))
    speed = np.hypot(sol.smoothed.v_n[:, 0], sol.smoothed.v_n[:, 1])
    fast = speed > 3.0
    ratio = np.median(added[fast] / (speed[fast] * lag["std_s"]))
    assert 0.8 < ratio < 1.2, ratio     # measured 0.999 (10-90 %: 0.95-1.02)


def test_a_configured_lag_carries_its_std(shared_data):
    """A configured lag (``time.gnss_lag_s``, estimation off or failed) with
    ``time.gnss_lag_std_s`` widens the std as an estimated one does: about the speed times
    that std where the track follows the fixes; with std 0 it is exact (no consider run)."""
    mount = {"mounting_rpy_deg": [-1.3, 1.1, -2.0]}
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        exact = run(*reversed(wid(shared_data, vehicle=mount, time={"estimate_gnss_lag": False, "gnss_lag_s": -0.1})))
        known = run(*reversed(wid(shared_data, vehicle=mount, time={"estimate_gnss_lag": False, "gnss_lag_s": -0.1,
                                                                     "gnss_lag_std_s": 0.05})))
    assert "consider" not in exact.meta and known.meta["consider"]["gnss_lag_std_s"] == 0.05
    np.testing.assert_array_equal(known.smoothed.lat_rad, exact.smoothed.lat_rad)   # the track is the same
    h = lambda s: np.hypot(s.pos_ned_m[:, 0], s.pos_ned_m[:, 1])   # noqa: E731
    added = np.sqrt(np.maximum(h(known.smoothed_std) ** 2 - h(exact.smoothed_std) ** 2, 0.0))
    speed = np.hypot(known.smoothed.v_n[:, 0], known.smoothed.v_n[:, 1])
    fast = speed > 3.0
    assert 0.8 < np.median(added[fast] / (speed[fast] * 0.05)) < 1.2


def test_a_score_tells_each_pass(shared_data):
    """`landnav score`'s bar names each pass as it starts: the mounting's first pass, the filter
    and smoother, and each consider run of the std (the mounting's pitch and yaw, the lag)."""
    from landnav.fleet.score import score
    cfg, inp = wid(shared_data)
    stages: list[str] = []
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        score(inp, cfg, "20:20:50", progress=lambda stage, f: stages.append(stage))
    assert [s.split(": ", 1)[1] for s in stages] == [
        "the mounting's first pass (no NHC)", "forward filter and smoother",
        "std: consider run 1 of 3 (the mounting's pitch moved by its std)",
        "std: consider run 2 of 3 (the mounting's yaw moved by its std)",
        "std: consider run 3 of 3 (the fixes' lag moved by its std)"]
    assert all(s.startswith("2 windows withheld: ") for s in stages)
