"""Bad input of recorded drives, on copies of the bundled phone drive and small WID-like
tables: one clear error naming the file and line, or a counted warning; nothing dropped
unsaid."""

import shutil
import warnings

import numpy as np
import pytest

from landnav.demo_drive import drive_path
from landnav.errors import DataWarning, InputError
from landnav.processing.pipeline import load, prepared, run

ACC, GYRO, GNSS = "20201104_093418_Acc.csv", "20201104_093418_Gyro.csv", "20201104_093418_GNSS.csv"


@pytest.fixture
def drive(tmp_path):
    d = tmp_path / "drive"
    shutil.copytree(drive_path(), d)
    return d


def lines(path):
    return path.read_text().splitlines(keepends=True)


def read(d, **overrides):
    return load(None, fmt="nsr", drive=d, overrides=overrides or None)


def warned(pattern, f, *args, **kw):
    """f(*args, **kw) and every DataWarning it gave; one of them must match ``pattern``."""
    import re
    with warnings.catch_warnings(record=True) as rec:
        warnings.simplefilter("always", DataWarning)
        out = f(*args, **kw)
    texts = [str(w.message) for w in rec if issubclass(w.category, DataWarning)]
    assert any(re.search(pattern, t) for t in texts), texts
    return out, " | ".join(texts)


def quiet_read(d, **overrides):
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DataWarning)
        return read(d, **overrides)


def test_streams_over_different_spans_use_the_overlap(drive):
    """Accelerometer cut 10 s short: the gyro's last 10 s are not used, and that is said."""
    acc = lines(drive / ACC)
    (drive / ACC).write_text("".join(acc[:-500]))
    (_cfg, inp), _ = warned("outside the other's span", read, drive)
    cut = inp.notes["imu_pairing"]
    assert cut["gyro_after_s"] == pytest.approx(10.0, abs=0.1)
    assert inp.imu.time_s[-1] <= inp.imu.time_s[0] + 90.1


def test_clock_reset_names_the_line(drive):
    g = lines(drive / GYRO)
    g[1000] = "1" + g[1000][1:].replace(g[1000].split(";")[0][1:], "0" * (len(g[1000].split(";")[0]) - 1), 1)
    (drive / GYRO).write_text("".join(g))
    with pytest.raises(InputError, match=r"Gyro.csv, line 1001: stamp .* does not come after .* clock was reset"):
        read(drive)


def test_hole_in_a_stream_is_refused_with_its_line(drive):
    g = lines(drive / GYRO)
    (drive / GYRO).write_text("".join(g[:2000] + g[2200:]))
    with pytest.raises(InputError, match=r"Gyro.csv, line 2001: a 4\.\d+ s hole"):
        read(drive)


def test_bad_accuracies_and_held_fixes_are_counted(drive):
    g = lines(drive / GNSS)
    f = g[20].split(";")
    f[7] = "0.0"                      # Hor Acc zero
    g[20] = ";".join(f)
    f = g[30].split(";")
    f[7] = "1e9"                      # absurd
    g[30] = ";".join(f)
    held = g[40].split(";")
    g[41] = ";".join(g[41].split(";")[:2] + held[2:4] + g[41].split(";")[4:])   # position of the fix before
    (drive / GNSS).write_text("".join(g))
    (_cfg, inp), text = warned("fixes with an accuracy", read, drive)
    assert "2 fixes with an accuracy of zero" in text and "line 21, line 31" in text
    assert "1 held GNSS fixes" in text or "2 held GNSS fixes" in text
    assert inp.notes["gnss_bad_accuracy"] == 2
    assert len(inp.gnss) == 99 - 2 - inp.notes["gnss_held_fixes"]


def test_placeholder_columns_are_said_and_replaced(drive):
    """The 2020-11-04 phone writes Vert Acc 100 and Speed Acc 20 in every row (SOURCE.md): the
    reader reports them as not given, the noise model gives the [drive] defaults, and says so."""
    (cfg, inp), _ = warned("all 99 rows of Vert Acc hold the one value 100", read, drive)
    assert inp.notes["placeholders"]["Vert Acc"] == {"in_file": 100.0}
    assert np.all(inp.gnss.std_ned_m[:, 2] == cfg.get("drive", "gnss_std_ned_m")[2])
    assert "drive.gnss_std_ned_m" in inp.notes["gnss_noise"]["position_std"]
    # Speed Acc not given: the speed std is the floor, and no fix's velocity std is below it
    assert np.all(inp.gnss.v_std_ned[:, :2] >= cfg.get("drive", "gnss_speed_std_m_s"))
    assert inp.gnss.complete


def test_glitch_is_repaired_and_reported_a_long_run_refused(drive):
    cfg, inp = quiet_read(drive)
    w = inp.imu.dtheta_b.copy()
    w[2000:2002] += 0.4                     # 20 rad/s over 20 ms, two samples
    glitched = type(inp)(type(inp.imu)(inp.imu.time_s, w, inp.imu.dv_b, "glitched", first_dt_s=inp.imu.first_dt_s),
                         inp.gnss, None, inp.week, inp.notes)
    meta: dict = {}
    fixed = warned(r"1 IMU glitch runs .* replaced", prepared, glitched, cfg, meta)[0].imu
    (g,) = meta["imu_glitches"]
    assert g["time_s"] == pytest.approx(inp.imu.time_s[2000]) and g["samples"] == 2
    np.testing.assert_allclose(fixed.dtheta_b[1990:2010], inp.imu.dtheta_b[1990:2010], atol=0.01)
    w[3000:3020] += 0.4
    long = type(inp)(type(inp.imu)(inp.imu.time_s, w, inp.imu.dv_b, "glitched", first_dt_s=inp.imu.first_dt_s),
                     inp.gnss, None, inp.week, inp.notes)
    with pytest.raises(InputError, match=r"20 IMU samples from .* more than a glitch"):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", DataWarning)
            run(long, cfg)


def test_not_a_drive_folder(tmp_path):
    with pytest.raises(InputError, match=r"expected one \*_Acc.csv in the folder, found 0"):
        read(tmp_path)
    with pytest.raises(InputError, match="not a comma2k19 segment"):
        load(None, fmt="comma2k19", drive=tmp_path)
    with pytest.raises(InputError, match="file or folder not found"):
        load(None, fmt="wid", drive=tmp_path / "nothing")


def wid_table(path, step, rows=3000, rate=100.0):
    """A WID-like GNSS.csv: a car at rest then driving north at 2 m/s, positions held for 20 rows."""
    t = np.arange(rows) * step
    k = np.arange(rows)
    north = np.where(k > 500, (k - 500) / rate * 2.0, 0.0)
    lat = 32.0 + np.degrees((north // 0.4 * 0.4) / 6.37e6)
    lat = np.repeat(lat[::20], 20)[:rows]
    a = np.column_stack([t, lat, np.full(rows, 35.0), np.full(rows, 100.0), np.zeros(rows), np.zeros(rows),
                         np.ones(rows), np.zeros((rows, 3)), np.zeros((rows, 3))])
    head = "Timestamp,Lat_GNSS,Long_GNSS,Height_GNSS,Acc_X,Acc_Y,Acc_Z,Gyro_X,Gyro_Y,Gyro_Z,Magn_X,Magn_Y,Magn_Z"
    np.savetxt(path, a, delimiter=",", header=head, comments="", fmt="%.10g")


def test_wid_time_column_against_the_rate(tmp_path):
    """As written at the configured rate: used as is; 10x too coarse (the published trials): said
    and rows taken at the rate; neither: an error naming both."""
    wid_table(tmp_path / "ok.csv", 0.01)
    _cfg, inp = load(None, fmt="wid", drive=tmp_path / "ok.csv")
    assert inp.notes["time_column"] == "as written"
    wid_table(tmp_path / "coarse.csv", 0.1)
    with pytest.warns(DataWarning, match="10x the interval .* mis-scaled"):
        _cfg, inp = load(None, fmt="wid", drive=tmp_path / "coarse.csv")
    assert inp.imu.time_s[1] - inp.imu.time_s[0] == pytest.approx(0.01)
    wid_table(tmp_path / "odd.csv", 0.037)
    with pytest.raises(InputError, match=r"steps 0.037 s a row, which is not 1/100 s"):
        load(None, fmt="wid", drive=tmp_path / "odd.csv")
    assert "gnss_std" in inp.notes and inp.notes["gnss_held_rows"] > 0
