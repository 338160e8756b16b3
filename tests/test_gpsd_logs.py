"""Receivers' logs from GPSD's regression suite (tests/data/receivers, BSD-2-Clause) that hold
what the simple logs do not: positions only in RMC or GLL, GGA positions from too few
satellites, sentences of one epoch stamped with fewer decimals, a u-blox 7 that sends NAV-SOL
and no NAV-PVT, and logs whose content alone says what they are. Expected values: GPSD's own
reports (the *.tpv.json files, from its *.log.chk) and pyubx2's decoding."""

import datetime as dt
import json
import warnings
from pathlib import Path

import numpy as np
import pymap3d
import pytest
from typer.testing import CliRunner

from landnav.cli import app
from landnav.errors import DataWarning, InputError
from landnav.io.formats import content_format
from landnav.io.kfgins import read_gnss
from landnav.io.nmea import read_nmea
from landnav.io.ubx import read_ubx
from landnav.units import DEG
from nmea_sentences import sentence

DATA = Path(__file__).parent / "data" / "receivers"


def _gpsd(name: str) -> list[dict]:
    return json.loads((DATA / name).with_suffix(".tpv.json").read_text())


def _time_of_day(x: dict) -> float:
    # GPSD dates these old logs 1024 weeks on (its rollover rule): the time of day is the receiver's
    t = dt.datetime.fromisoformat(x["time"].replace("Z", "+00:00"))
    return t.hour * 3600 + t.minute * 60 + t.second + t.microsecond * 1e-6


def _read(name: str):
    with warnings.catch_warnings(record=True) as w:
        warnings.simplefilter("always")
        g, week = read_nmea(DATA / name, with_week=True)
    return g, week, " | ".join(str(x.message) for x in w)


@pytest.mark.parametrize("name,n,note,flat", [
    # a Garmin's GGA says 00 satellites beside its fix: GPSD takes the RMC's position (mode 2).
    # GPSD never reports the log's last epoch (its cycle ends at the next epoch's first sentence)
    ("garmin-foretrex201.log", 7, "4 epochs with no GGA or GNS fix, their RMC position taken as a 2-D fix", 4),
    # a Magellan's GLL stamped .30 beside its GGA's .303: one epoch, not a restart of the log
    ("magellan-315.log", 3, None, 0),
    # a Hemisphere coasting (quality 1, 00 satellites, no RMC) is no fix: GPSD reports none either
    ("hemisphere-coasting.log", 6, "15 GGA sentences with fewer than 3 satellites used: no GNSS fix from them", 0),
])
def test_fixes_equal_gpsds_reports(name, n, note, flat):
    g, week, text = _read(name)
    want = _gpsd(name)
    assert len(g) == n and n - len(want) in (0, 1) and "restarts" not in text
    assert (note in text) if note else text == ""
    k = len(want)
    np.testing.assert_allclose(g.lat_rad[:k] / DEG, [x["lat"] for x in want], atol=1e-8, rtol=0)
    np.testing.assert_allclose(g.lon_rad[:k] / DEG, [x["lon"] for x in want], atol=1e-8, rtol=0)
    leap = {1598: 15, 1314: 13, 2017: 18}[week]
    tod = (g.time_s[:k] - leap) % 86400.0
    np.testing.assert_allclose(tod, [_time_of_day(x) for x in want], atol=1e-6)
    assert np.isnan(g.height_m).sum() == flat          # the RMC fixes, and only they, are 2-D


def test_a_u_blox_7_with_nav_sol_only_against_pyubx2():
    """NAV-SOL (ECEF, cm) is the fix of a u-blox 5-8 log without NAV-PVT: positions equal pyubx2's
    decoding converted by pymap3d, the std is pAcc / sqrt(3) per axis, the week NAV-SOL's own."""
    from pyubx2 import UBXReader
    path = DATA / "navisys-gr701w-navsol.ubx.log"
    assert content_format(path) == "ubx"
    with path.open("rb") as f:
        sols = [m for _raw, m in UBXReader(f, protfilter=2, quitonerror=0)
                if m is not None and m.identity == "NAV-SOL" and m.gpsFix >= 2 and m.gpsfixOK]
    u = read_ubx(path)
    g = u.gnss
    assert len(g) == len(sols) == 60 and u.week == sols[0].week == 2126 and u.imu is None
    lat, lon, h = pymap3d.ecef2geodetic(*(np.array([getattr(m, k) for m in sols]) / 100 for k in ("ecefX", "ecefY", "ecefZ")))
    np.testing.assert_allclose(g.lat_rad / DEG, lat, atol=1e-10, rtol=0)
    np.testing.assert_allclose(g.lon_rad / DEG, lon, atol=1e-10, rtol=0)
    np.testing.assert_allclose(g.height_m, h, atol=1e-6)
    np.testing.assert_allclose(g.time_s, [m.iTOW / 1e3 + m.fTOW * 1e-9 for m in sols], atol=1e-9)
    np.testing.assert_allclose(g.std_ned_m, np.repeat([[m.pAcc / 100 / np.sqrt(3)] for m in sols], 3, 1), rtol=1e-12)
    v = np.array([pymap3d.ecef2nedv(m.ecefVX / 100, m.ecefVY / 100, m.ecefVZ / 100, la, lo)
                  for m, la, lo in zip(sols, lat, lon)])
    np.testing.assert_allclose(g.v_n, v, atol=1e-9)


def test_a_2d_ubx_fix_has_no_height(tmp_path):
    """A NAV-PVT of fix type 2 is a 2-D fix: its height and vertical std are NaN (the noise
    model's 2-D rule decides them), counted; with ubx.min_fix_type = 3 it is left out."""
    from pyubx2 import GET, UBXMessage
    frames = b""
    for k, fix in enumerate((3, 2, 3)):
        frames += UBXMessage("NAV", "NAV-PVT", GET, iTOW=1000 * (100 + k), year=2024, month=6, day=3, hour=0, min=0,
                             sec=k, validDate=1, validTime=1, fixType=fix, gnssFixOk=1, lon=114.0,
                             lat=22.3, height=50_000, hMSL=48_000, hAcc=1500, vAcc=3000, sAcc=100,
                             numSV=9).serialize()
    (tmp_path / "f.ubx").write_bytes(frames)
    with pytest.warns(DataWarning, match="1 epochs"):
        g = read_ubx(tmp_path / "f.ubx").gnss
    assert np.isnan(g.height_m).tolist() == [False, True, False] and np.isnan(g.std_ned_m[1, 2])
    with pytest.warns(DataWarning, match="without a fix of type >= 3"):
        assert len(read_ubx(tmp_path / "f.ubx", {"min_fix_type": 3}).gnss) == 2


@pytest.mark.parametrize("head", [
    b",1.7,-30.40,M,-13.9,M,,*7D\r\n",                       # a capture that opens mid-sentence
    b"\x8b\x00\xe2\xb1\x91\x00\x13\r\n",                      # binary noise before the sentences
    b"$PSRFTXTVersion GSW3.2.2_3.1.00.12-SDK003P1.01a *78\r\n",   # a SiRF banner
])
def test_nmea_found_by_its_sentences_after_a_ragged_start(tmp_path, head):
    p = tmp_path / "capture.log"
    p.write_bytes(head + (sentence("GPGGA,193221.00,2037.72792,N,08704.08478,W,1,04,1.7,-30.40,M,-13.9,M,,")
                          + "\r\n").encode() * 2)
    assert content_format(p) == "nmea"


def test_binary_of_another_protocol_is_one_error(tmp_path):
    """A SiRF binary log (A0 A2 ... B0 B3 frames) is none of landnav's formats: one error saying
    so, not a table it could not map."""
    p = tmp_path / "sirf.log"
    p.write_bytes(b"# a SiRF log\n" + bytes.fromhex("a0a20029020000") + bytes(range(40)) + bytes.fromhex("b0b3") * 50)
    with pytest.raises(InputError, match="binary data, none of the formats landnav reads"):
        content_format(p)
    r = CliRunner().invoke(app, ["convert", str(p), "--out", str(tmp_path / "out")])
    assert r.exit_code == 2 and r.output.startswith("error: ") and "binary data" in r.output


def test_a_ubx_log_whose_fixes_are_nmea(tmp_path):
    """A u-blox log of RXM-RAWX measurements with its fixes as NMEA between the frames (as a
    ZED-F9P writes when both protocols are on): convert finds the GNSS fixes in the NMEA."""
    from pyubx2 import GET, UBXMessage
    raw = UBXMessage("RXM", "RXM-RAWX", GET, rcvTow=100.0, week=2300, leapS=18, numMeas=0, recStat=1).serialize()
    nmea = "".join(sentence(f"GNGGA,0000{k:02d}.00,2218.0000,N,11400.0000,E,1,09,0.8,48.0,M,2.0,M,,") + "\r\n"
                   + sentence(f"GNRMC,0000{k:02d}.00,A,2218.0000,N,11400.0000,E,0.0,0.0,030624,,,A") + "\r\n"
                   for k in range(3)).encode()
    (tmp_path / "f9p.ubx").write_bytes(raw + nmea + raw)
    r = CliRunner().invoke(app, ["convert", str(tmp_path / "f9p.ubx"), "--out", str(tmp_path / "out")])
    assert r.exit_code == 0, r.output
    g = read_gnss(tmp_path / "out" / "gnss.txt")
    assert len(g) == 3 and np.allclose(g.lat_rad / DEG, 22.3) and np.allclose(g.height_m, 50.0)
