"""RINEX 2.11 observation files: the same epochs written in RINEX 2.11 and 3.04 read to the same
values under RINEX 3 codes; continuation lines, bare GPS numbers, events and damage."""

import warnings

import numpy as np
import pytest

from landnav.errors import InputError
from landnav.io.rinex2_obs import code3, read_rinex2_obs
from landnav.io.rinex_obs import read_rinex_obs
from rinex_obs_text import epoch as epoch3
from rinex_obs_text import header as header3

TYPES2 = ["C1", "L1", "D1", "S1", "P2", "L2"]
T0 = 2050 * 604800 + 561600.0          # 2019-04-27 12:00:00 GPS


def _value(v, lli=None):
    return " " * 16 if v is None else f"{v:14.3f}{' ' if lli is None else lli} "


def _header2():
    head = [f"{'     2.11':9}{'':11}{'OBSERVATION DATA':20}{'M (MIXED)':20}RINEX VERSION / TYPE",
            f"{' -2419215.8865  5385498.5603  2405403.6314':60}APPROX POSITION XYZ",
            f"{'     6    C1    L1    D1    S1    P2    L2':60}# / TYPES OF OBSERV",
            f"{'  2019     4    27    12     0    0.0000000     GPS':60}TIME OF FIRST OBS",
            f"{'':60}END OF HEADER"]
    return "\n".join(head) + "\n"


def _epoch2(t_s, sats, flag=0, bare=False):
    import datetime as dt
    when = dt.datetime(1980, 1, 6) + dt.timedelta(seconds=t_s)
    sec = when.second + when.microsecond / 1e6
    names = [(f"{int(s[1:]):3d}" if bare and s[0] == "G" else s) for s in sats]
    head = f" {when.year % 100:02d} {when.month:2d} {when.day:2d} {when.hour:2d} {when.minute:2d}{sec:11.7f}  {flag}{len(sats):3d}"
    lines = [head + "".join(names[:12])]
    for k in range(12, len(names), 12):
        lines.append(" " * 32 + "".join(names[k:k + 12]))
    for s, vs in sats.items():
        lines.append("".join(_value(*v) if isinstance(v, tuple) else _value(v) for v in vs[:5]).rstrip())
        lines.append("".join(_value(*v) if isinstance(v, tuple) else _value(v) for v in vs[5:]).rstrip())
    return "\n".join(lines) + "\n"


def _sats(k):
    rng = np.random.default_rng(k)
    out = {}
    for j in range(10):
        out[f"G{j + 1:02d}"] = [2.0e7 + rng.uniform(0, 5e6), (1.1e8 + rng.uniform(0, 1e7), 1), rng.uniform(-3e3, 3e3),
                                45.25, 2.0e7 + 1.0, 8.6e7]
    for j in range(4):
        out[f"R{j + 1:02d}"] = [1.9e7 + j, 1.0e8, -100.5, 40.0, None, 7.7e7]
    out["E11"] = [2.3e7, 1.2e8, 50.0, 42.0, None, None]
    return out


def test_rinex_2_and_3_read_the_same(tmp_path):
    two = tmp_path / "site.19o"
    two.write_text(_header2() + "".join(_epoch2(T0 + k, _sats(k), bare=k == 1) for k in range(3)))
    o2 = read_rinex2_obs(two)
    # the same values in RINEX 3.04, by the codes RINEX 3 maps them to
    types3 = {"G": ["C1C", "L1C", "D1C", "S1C", "C2W", "L2W"], "R": ["C1C", "L1C", "D1C", "S1C", "C2P", "L2P"],
              "E": ["C1X", "L1X", "D1X", "S1X"]}
    three = tmp_path / "site.rnx"
    three.write_text(header3(types3) + "".join(
        epoch3(T0 + k, {s: (v if s[0] != "E" else v[:4]) for s, v in _sats(k).items()}) for k in range(3)))
    o3 = read_rinex_obs(three)
    assert (o2.sat == o3.sat).all() and np.array_equal(o2.time_s, o3.time_s)
    assert sorted(o2.values) == sorted(o3.values)
    for c in o3.values:
        assert np.array_equal(o2.values[c], o3.values[c], equal_nan=True), c
    assert o2.lli["L1C"][0] == 1 and o2.approx_position_ecef_m[0] == pytest.approx(-2419215.8865)
    assert len(o2.epochs()) == 3 and len(o2) == 45                   # 15 satellites: a continuation line


def test_codes_as_rinex_3_maps_rinex_2():
    assert [code3("G", t) for t in ("C1", "P1", "L1", "C2", "P2", "L2", "S2", "C5")] == \
        ["C1C", "C1W", "L1C", "C2X", "C2W", "L2W", "S2W", "C5X"]
    assert [code3("R", t) for t in ("C1", "P2", "L2")] == ["C1C", "C2P", "L2P"]
    assert code3("E", "C1") == "C1X" and code3("E", "C7") == "C7X" and code3("C", "C1") is None


def test_events_and_damage_counted(tmp_path):
    ev = " 19  4 27 12  0  1.0000000  4  1\n" + f"{'an inserted comment':60}COMMENT\n"
    body = _epoch2(T0, _sats(0)) + ev + _epoch2(T0 + 2, _sats(2))
    bad = body.replace("45.250", "4x.250", 1)
    p = tmp_path / "ev.19o"
    p.write_text(_header2() + bad)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        o = read_rinex2_obs(p)
    said = " ".join(str(w.message) for w in caught)
    assert "1 event epochs" in said and "1 observation values that are no F14.3 number" in said
    assert len(o.epochs()) == 2 and np.isnan(o.values["S1C"][0])
    p.write_text(_header2().replace("# / TYPES OF OBSERV", "# / TYPES OF OBSERX"))
    with pytest.raises(InputError, match="no observation types"):
        read_rinex2_obs(p)
