"""A drive streamed in chunks (processing/stream.py) against the same drive run whole: the
same numbers bit for bit, glitches and gaps across chunk boundaries included, and the file's
own lines named in errors from any chunk."""

import json
import warnings

import numpy as np
import pytest
from typer.testing import CliRunner

from landnav import sim
from landnav.cli import app
from landnav.config import config_for_grade, toml_section
from landnav.errors import DataWarning, InputError
from landnav.io import read_imu, write_imu
from landnav.processing.pipeline import load, run
from landnav.io.imu_chunks import ImuStream
from landnav.types import ImuIncrements

LEVER = (0.0, 0.0, -1.0)
CHUNK_S = 60.0


def _boundaries(path) -> list[int]:
    """Index of the first record of every chunk after the first."""
    sizes = [len(c) for c in ImuStream(path, CHUNK_S, 200.0).chunks()]
    return list(np.cumsum(sizes)[:-1])


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    """The city drive with a glitch of 3 samples across a chunk boundary and a configuration."""
    d = tmp_path_factory.mktemp("stream")
    g = sim.GRADES["mems-automotive"]
    s = sim.simulate("city", g, 3, lever_arm_b_m=LEVER)
    sim.write(s, d / "data")
    b = _boundaries(d / "data" / "imu.txt")[4]
    th = s.imu.dtheta_b.copy()
    th[b - 1:b + 2, 2] = 20.0 * 0.005       # 20 rad/s: a driver's glitch, not a car
    write_imu(d / "data" / "imu.txt", ImuIncrements(s.imu.time_s, th, s.imu.dv_b))
    b2 = _boundaries(d / "data" / "imu.txt")
    assert any(b - 1 < x <= b + 1 for x in b2), "the glitch straddles a chunk boundary"
    cfg = config_for_grade(g, LEVER)
    (d / "c.toml").write_text('[input]\nimu = "data/imu.txt"\ngnss = "data/gnss.txt"\ngps_week = 2345\n'
                              f'[processing]\nstream_chunk_s = {CHUNK_S}\n'
                              + toml_section(cfg, "imu_noise") + toml_section(cfg, "gnss")
                              # the simulated unit's mounting, known (not given it would be
                              # estimated: over the stream's head only, so not bit for bit)
                              + toml_section(cfg, "vehicle"))
    return d, s


def _run(d, stream: str):
    # streamed with every smoother record on disk (the CLI test below keeps them in memory)
    cfg, inputs = load(d / "c.toml", overrides={"processing": {"stream": stream, "stream_memory_mb": 0.0}})
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        sol = run(inputs, cfg, scratch_dir=d / "scratch")
    return sol, [str(x.message) for x in w if issubclass(x.category, DataWarning)]


def test_a_streamed_drive_equals_the_whole_run_bit_for_bit(drive):
    d, _s = drive
    whole, w_whole = _run(d, "off")
    streamed, w_streamed = _run(d, "on")
    assert streamed.meta["streamed"]["chunks"] >= 19 and streamed.meta["streamed"]["smoother_records_on_disk"]
    assert "streamed" not in whole.meta
    for name in ("forward", "smoothed"):
        a, b = getattr(whole, name), getattr(streamed, name)
        for f in ("time_s", "lat_rad", "lon_rad", "height_m", "v_n", "rpy_rad"):
            np.testing.assert_array_equal(getattr(a, f), getattr(b, f), err_msg=f"{name} {f}")
        sa, sb = getattr(whole, f"{name}_std"), getattr(streamed, f"{name}_std")
        np.testing.assert_array_equal(sa.pos_ned_m, sb.pos_ned_m)
        np.testing.assert_array_equal(sa.att_rpy_rad, sb.att_rpy_rad)
        np.testing.assert_array_equal(getattr(whole, f"{name}_imu_errors").gyro_bias_rad_s,
                                      getattr(streamed, f"{name}_imu_errors").gyro_bias_rad_s)
    assert whole.updates.equals(streamed.updates)
    assert whole.stationary_fraction == streamed.stationary_fraction
    assert whole.gnss_outside == streamed.gnss_outside
    # the glitch was found once, at the same place, and said once
    assert [g["time_s"] for g in streamed.meta["imu_glitches"]] == [g["time_s"] for g in whole.meta["imu_glitches"]]
    assert len(whole.meta["imu_glitches"]) == 1 and whole.meta["imu_glitches"][0]["samples"] == 3
    assert w_whole == w_streamed and len(w_streamed) == 1
    assert streamed.meta["imu_records"] == whole.meta["imu_records"]
    assert not list((d / "scratch").iterdir()), "the scratch file is removed"


def test_the_cli_writes_the_same_files_streamed(drive):
    d, s = drive
    outs = {}
    for mode in ("off", "on"):
        cfg = d / f"c_{mode}.toml"
        cfg.write_text((d / "c.toml").read_text().replace("[processing]\n", f'[processing]\nstream = "{mode}"\n'))
        with pytest.warns(DataWarning, match="1 IMU glitch"):
            r = CliRunner().invoke(app, ["process", "--config", str(cfg), "--out", str(d / mode)])
        assert r.exit_code == 0, r.output
        outs[mode] = d / mode
    for f in ("forward.nav", "smoothed.nav", "std.txt", "smoothed_std.txt", "imu_err.txt", "updates.csv"):
        assert (outs["off"] / f).read_bytes() == (outs["on"] / f).read_bytes(), f
    sim_imu = s.imu
    s = json.loads((outs["on"] / "summary.json").read_text())
    assert s["streamed"]["chunk_s"] == CHUNK_S and not s["streamed"]["smoother_records_on_disk"] and s["imu_records"] == len(sim_imu)
    assert "streamed" not in json.loads((outs["off"] / "summary.json").read_text())
    r = CliRunner().invoke(app, ["process", "--config", str(d / "c_on.toml"), "--out", str(d / "r"), "--rate", "imu"])
    assert r.exit_code == 2 and "streamed drive does not keep" in r.output


def _lines(path):
    return path.read_bytes().splitlines(keepends=True)


def test_chunks_of_any_size_are_the_file_as_read_whole(drive, tmp_path):
    d, _s = drive
    lines = _lines(d / "data" / "imu.txt")
    # comments and blank lines inside, a last line without its newline
    body = lines[:3000] + [b"# a comment\n", b"\n"] + lines[3000:6000]
    body[-1] = body[-1].rstrip(b"\n")
    (tmp_path / "imu.txt").write_bytes(b"".join(body))
    whole = read_imu(tmp_path / "imu.txt")
    for block in (700, 4096, 1 << 20):
        parts = list(ImuStream(tmp_path / "imu.txt", CHUNK_S, 200.0, block_bytes=block).chunks())
        assert len(parts) > 1 or block == 1 << 20
        np.testing.assert_array_equal(np.concatenate([p.time_s for p in parts]), whole.time_s)
        np.testing.assert_array_equal(np.concatenate([p.dv_b for p in parts]), whole.dv_b)
        np.testing.assert_array_equal(np.concatenate([p.lines for p in parts]), whole.lines)
        # each chunk's first interval is the one before it in the file
        np.testing.assert_array_equal(np.concatenate([p.dt_s for p in parts])[1:], whole.dt_s[1:])


def test_errors_in_a_later_chunk_name_the_files_line(drive, tmp_path):
    d, _s = drive
    lines = _lines(d / "data" / "imu.txt")
    head = sum(1 for x in lines if x.startswith(b"#"))
    k = _boundaries(d / "data" / "imu.txt")[7] + 50          # a record inside the ninth chunk
    bad = lines.copy()
    bad[head + k] = bad[head + k].replace(b" ", b" x", 1)
    (tmp_path / "bad.txt").write_bytes(b"".join(bad))
    with pytest.raises(InputError) as whole:
        read_imu(tmp_path / "bad.txt")
    with pytest.raises(InputError) as streamed:
        list(ImuStream(tmp_path / "bad.txt", CHUNK_S, 200.0).chunks())
    assert streamed.value.line == whole.value.line == head + k + 1
    # a step back in time at a chunk's first record: named by its line
    k = _boundaries(d / "data" / "imu.txt")[2]
    back = lines.copy()
    back[head + k], back[head + k - 1] = back[head + k - 1], back[head + k]
    (tmp_path / "back.txt").write_bytes(b"".join(back))
    with pytest.raises(InputError, match="time goes backwards") as e:
        list(ImuStream(tmp_path / "back.txt", CHUNK_S, 200.0).chunks())
    assert e.value.line in (head + k, head + k + 1)


def test_gaps_across_chunks_are_counted_once(drive, tmp_path):
    d, _s = drive
    imu = read_imu(d / "data" / "imu.txt")
    cut = _boundaries(d / "data" / "imu.txt")
    drop = np.zeros(len(imu), dtype=bool)
    for b in (cut[1], cut[5] + 100):
        drop[b:b + 20] = True                 # 0.1 s gaps, one at a chunk's start
    keep = ~drop
    write_imu(tmp_path / "gaps.txt", ImuIncrements(imu.time_s[keep], imu.dtheta_b[keep], imu.dv_b[keep]))
    with pytest.warns(DataWarning) as whole:
        read_imu(tmp_path / "gaps.txt")
    with pytest.warns(DataWarning) as streamed:
        list(ImuStream(tmp_path / "gaps.txt", CHUNK_S, 200.0).chunks())
    assert [str(w.message) for w in whole] == [str(w.message) for w in streamed]
    assert "2 gaps" in str(streamed[0].message)
    with pytest.raises(InputError, match="gap of"):
        list(ImuStream(tmp_path / "gaps.txt", CHUNK_S, 200.0, strict=True).chunks())
