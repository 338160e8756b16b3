"""The GNSS/INS filter and smoother against the simulator's truth."""

import dataclasses

import numpy as np
import pytest

from landnav import InputError, sim
from landnav.config import with_overrides
from landnav.evaluate import compare
from landnav.processing.integrate import process
from landnav.fleet.outage import study, windows_every
from landnav.io.formats import RunInputs
from landnav.fleet.study import LEVER_M
from landnav.config import config_for_grade
from landnav.sim.sensors import GRADES

LEVER = list(LEVER_M)


def datasheet_config(grade, **sections):
    """The datasheet configuration of a simulated grade (config_for_grade's default: pessimistic
    bias models, NHC and ZUPT on),
    with the covariance checked after every epoch and the given sections overriding."""
    sections.setdefault("filter", {})
    sections["filter"].setdefault("check_covariance", True)
    return with_overrides(config_for_grade(grade), sections, "test")


# the filter does not model axis misalignment; for the consistency tests the simulated unit
# has none, so that its biases are what the filter can estimate
TACTICAL = dataclasses.replace(GRADES["tactical"], gyro_misalign_deg=0.0, accel_misalign_deg=0.0)


@pytest.fixture(scope="module")
def tactical_run():
    s = sim.simulate("city", TACTICAL, 1, gnss_std_ned_m=(0.02, 0.02, 0.02), lever_arm_b_m=LEVER)
    return s, process(s.imu, s.gnss, datasheet_config(TACTICAL))


def test_tactical_city_forward_rms_below_5_cm(tactical_run):
    s, sol = tactical_run
    e = compare(sol.forward, s.truth)
    assert np.sqrt(np.mean(e.horizontal_m ** 2)) < 0.05      # measured 0.018 m
    es = compare(sol.smoothed, s.truth)
    assert np.sqrt(np.mean(es.horizontal_m ** 2)) < np.sqrt(np.mean(e.horizontal_m ** 2))
    assert (sol.smoothed_std.pos_ned_m <= sol.forward_std.pos_ned_m + 1e-9).all()


def test_biases_converge_within_3_sigma(tactical_run):
    s, sol = tactical_run
    te, est, sd = s.imu_errors, sol.forward_imu_errors, sol.forward_std
    half = est.time_s > est.time_s[0] + 0.5 * (est.time_s[-1] - est.time_s[0])
    k = np.searchsorted(te.time_s, est.time_s[half]).clip(0, len(te.time_s) - 1)
    for name in ("gyro_bias_rad_s", "accel_bias_m_s2"):
        z = (getattr(est, name)[half] - getattr(te, name)[k]) / getattr(sd, name)[half]
        assert np.abs(z[-1]).max() < 3, (name, z[-1])
        assert np.mean(np.abs(z) < 3) > 0.95, name


def test_gnss_outliers_are_rejected_and_do_not_move_the_solution():
    kw = dict(gnss_std_ned_m=(0.02, 0.02, 0.02), lever_arm_b_m=LEVER)
    clean = sim.simulate("city", TACTICAL, 3, **kw)
    dirty = sim.simulate("city", TACTICAL, 3, n_outliers=10, **kw)
    assert len(dirty.info["outliers"]) == 10
    cfg = datasheet_config(TACTICAL)
    a, b = process(clean.imu, clean.gnss, cfg), process(dirty.imu, dirty.gnss, cfg)
    t_out = [dirty.truth.time_s[0] + o["time_rel_s"] for o in dirty.info["outliers"]]
    u = b.updates[b.updates.kind == "gnss_position"]
    for t in t_out:
        row = u[np.isclose(u.time_s, t, rtol=0, atol=1e-6)]
        if len(row):   # an outlier before the automatic initialisation is not used at all
            assert not row.accepted[0], t
    assert (~u.accepted).sum() == sum(np.isclose(u.time_s[:, None], t_out, rtol=0, atol=1e-6).any(axis=1))
    for t in t_out:
        k = np.searchsorted(b.forward.time_s, t)
        if k < len(b.forward) and b.forward.time_s[k] == t:
            d = compare(b.forward, a.forward.at(b.forward.time_s[k:k + 1]))
            assert (np.abs(d.pos_ned_m[0]) < 3 * b.forward_std.pos_ned_m[k]).all()


def test_constraints_and_smoothing_shrink_outage_errors():
    """mems-automotive, 1 Hz GNSS (0.5 m), 60 s outages every 5 minutes of the hour-long drive."""
    g = GRADES["mems-automotive"]
    s = sim.simulate("long", g, 1, lever_arm_b_m=LEVER)
    w = windows_every(s.truth.time_s[0], s.truth.time_s[-1], 300.0, 60.0)
    with_c = study(RunInputs(s.imu, s.gnss), datasheet_config(g, nhc={"std_m_s": 0.05}), w, s.truth).table
    none = study(RunInputs(s.imu, s.gnss), datasheet_config(g, nhc={"enabled": False}, zupt={"enabled": False}), w, s.truth).table
    assert len(w) == 12
    assert none.forward_max_m.mean() > 5 * with_c.forward_max_m.mean()        # measured 5.6x
    assert with_c.forward_max_m.max() > 3 * with_c.smoothed_max_m.max()       # measured 9.7x


def test_auto_initialisation_finds_heading_and_level():
    s = sim.simulate("city", TACTICAL, 2, gnss_std_ned_m=(0.02, 0.02, 0.02), lever_arm_b_m=LEVER, heading_deg=-120.0)
    sol = process(s.imu, s.gnss, datasheet_config(TACTICAL))
    ref = s.truth.at(np.array([sol.initial.time_s]))
    d = (sol.initial.rpy_rad - ref.rpy_rad[0] + np.pi) % (2 * np.pi) - np.pi
    assert np.degrees(np.abs(d[:2])).max() < 0.1 and np.degrees(abs(d[2])) < 1.0


def test_configured_initialisation_runs_as_kf_gins_does():
    s = sim.simulate("straight", TACTICAL, 1, gnss_std_ned_m=(0.05, 0.05, 0.05), lever_arm_b_m=LEVER)
    st = s.truth.state(1)   # the first IMU record ends one interval after the truth's first epoch
    init = dict(mode="config", position_deg_deg_m=[np.degrees(st.lat_rad), np.degrees(st.lon_rad), st.height_m],
                velocity_ned_m_s=list(st.v_n), attitude_rpy_deg=list(np.degrees(st.rpy_rad)),
                position_std_ned_m=[0.1, 0.1, 0.1], velocity_std_ned_m_s=[0.05] * 3, attitude_std_rpy_deg=[0.5, 0.5, 1.0])
    sol = process(s.imu, s.gnss, datasheet_config(TACTICAL, init=init))
    assert sol.forward.time_s[0] == s.truth.time_s[1]
    assert np.sqrt(np.mean(compare(sol.forward, s.truth).horizontal_m ** 2)) < 0.05


def test_odometer_updates_are_used():
    from landnav.types import Odometer
    s = sim.simulate("city", GRADES["mems-automotive"], 1, lever_arm_b_m=LEVER)
    speed = np.linalg.norm(s.truth.v_n, axis=1)[::20] * (1 + 0.01)   # 10 Hz, 1 % scale factor
    odo = Odometer(s.truth.time_s[::20], speed)
    w = [(s.truth.time_s[0] + 400, s.truth.time_s[0] + 460)]
    cfg = datasheet_config(GRADES["mems-automotive"], odometer={"scale_factor": 0.01, "std_m_s": 0.05})
    with_odo = study(RunInputs(s.imu, s.gnss, odo), cfg, w, s.truth)
    without = study(RunInputs(s.imu, s.gnss), cfg, w, s.truth)
    assert (with_odo.solution.updates.kind == "odometer").sum() > 1000
    assert with_odo.table.forward_max_m[0] < without.table.forward_max_m[0]


# --- bad input ----------------------------------------------------------------------------

def test_non_overlapping_files_and_wrong_rate():
    a = sim.simulate("static", "perfect", 1, duration_s=20.0)
    b = sim.simulate("static", "perfect", 1, duration_s=20.0, sow0=400000.0)
    cfg = datasheet_config(GRADES["perfect"])
    with pytest.raises(InputError, match="do not overlap in time"):
        process(a.imu, b.gnss, cfg)
    with pytest.raises(InputError, match="the IMU data rate is 200 Hz, the configuration says 100 Hz"):
        process(a.imu, a.gnss, datasheet_config(GRADES["perfect"], input={"imu_rate_hz": 100.0}))


def test_diverging_filter_stops_with_the_time():
    """GNSS claiming 1 cm while it scatters by 20 m, with the gate open: innovations far beyond
    100 sigma for 10 s stop the run with a message instead of NaNs."""
    s = sim.simulate("straight", "tactical", 1, gnss_std_ned_m=(20.0, 20.0, 20.0), lever_arm_b_m=LEVER)
    from landnav.types import GnssPositions
    g = s.gnss
    liar = GnssPositions(g.time_s, g.lat_rad, g.lon_rad, g.height_m, np.full_like(g.std_ned_m, 0.01))
    init = dict(mode="config", position_deg_deg_m=[45.0, 10.0, 100.0], attitude_rpy_deg=[0.0, 0.0, 30.0])
    cfg = datasheet_config(GRADES["tactical"], init=init, filter={"gate_probability": 1.0, "check_covariance": True})
    with pytest.raises(InputError, match=r"the filter diverged at 34\d{4}\.\d{3} s"):
        process(s.imu, liar, cfg)
