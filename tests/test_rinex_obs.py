"""RINEX 3 observation files: every value, flag and epoch as the format defines them, against
a plain decoding of the same lines, on a written file with the format's corners and on a real
receiver's file (u-blox M8T in Hong Kong, converted by RTKLIB)."""

from pathlib import Path

import numpy as np
import pytest

from landnav.errors import DataWarning, InputError
from landnav.io.rinex_obs import read_rinex_obs
from rinex_obs_text import epoch, header

HK_OBS = Path(__file__).parents[2] / "shared" / "data" / "urbannav-tst-dev" / "COM3_190428_124409.obs"
T0 = 2051 * 604800 + 45873.997     # 2019-04-28 12:44:33.997 GPS time (week 2051 began that day)


def _plain(path: Path) -> dict:
    """(epoch line's time text, satellite) -> {code: value} by slicing each field and float()."""
    lines = path.read_text().splitlines()
    types, out, system = {}, {}, None
    i = 0
    while "END OF HEADER" not in lines[i]:
        if "SYS / # / OBS TYPES" in lines[i]:
            if lines[i][0] != " ":
                system = lines[i][0]
                types[system] = []
            types[system] += lines[i][7:60].split()
        i += 1
    stamp = None
    for line in lines[i + 1:]:
        if line.startswith(">"):
            stamp = line[2:29] if line[31] in "01" else None
            continue
        if stamp is None or line[0] not in types:
            continue
        for k, c in enumerate(types[line[0]]):
            f = line[3 + 16 * k:17 + 16 * k]
            if f.strip():
                out.setdefault((stamp, line[:3].replace(" ", "0")), {})[c] = float(f)
    return out


def test_the_formats_corners(tmp_path):
    """More than 13 codes (a continuation line), negative and blank values, loss-of-lock digits,
    a power-failure epoch (flag 1: data), an event epoch with header records (flag 4:
    skipped, counted), BeiDou time (14 s behind GPS), and a damaged epoch line."""
    codes = ["C1C", "L1C", "D1C", "S1C", "C2W", "L2W", "D2W", "S2W", "C5Q", "L5Q", "D5Q", "S5Q", "C1W", "L1W"]
    text = header({"G": codes, "C": ["C2I", "L2I", "D2I", "S2I"]}, "BDT")
    text += epoch(0.0, {"G05": [(20604864.859, 1), (108279273.140, 3), -1759.052, 29.0] + [None] * 10,
                        "C11": [22238239.302, None, -1212.376, 20.0]})
    text += epoch(1.0, {"G05": [20604865.0] + [None] * 12 + [108279200.5]}, flag=1)
    text += "> 2019  4 28 12 44 35.0000000  4  2\n" + f"{'a comment':60}COMMENT\n" + f"{'':60}MARKER NAME\n"
    text += "> 2019  4 28 12 4x 36.0000000  0  1\nG05  20604866.000\n"
    text += epoch(3.0, {"G07": [-1.5, None, None, 0.25] + [None] * 10})
    p = tmp_path / "corners.obs"
    p.write_text(text)
    with pytest.warns(DataWarning) as got:
        o = read_rinex_obs(p)
    said = " ".join(str(w.message) for w in got)
    assert "1 event epochs" in said and "1 observation epochs or lines damaged" in said
    assert len(o) == 4 and list(o.sat) == ["G05", "C11", "G05", "G07"]
    # BDT epochs: 14 s later in GPS time
    np.testing.assert_allclose(o.time_s - o.time_s[0], [0.0, 0.0, 1.0, 3.0], atol=1e-9)
    assert o.values["C1C"][0] == 20604864.859 and o.lli["C1C"][0] == 1 and o.lli["L1C"][0] == 3
    assert o.values["D1C"][0] == -1759.052 and np.isnan(o.values["L2I"][1]) and o.values["D2I"][1] == -1212.376
    assert o.values["L1W"][2] == 108279200.5 and list(o.epoch_flag) == [0, 0, 1, 0]
    assert o.values["C1C"][3] == -1.5 and o.values["S1C"][3] == 0.25 and np.isnan(o.values["C2I"][0])


def test_the_epoch_time_is_exact(tmp_path):
    """The epoch's seconds to the 0.1 us the line gives, on the float of seconds since 1980 (its
    0.24 us resolution): the whole seconds and the fraction added once."""
    p = tmp_path / "t.obs"
    p.write_text(header({"G": ["C1C"]}) + "> 2019  4 28 12 44 33.9970000  0  1\nG01  20000000.000\n")
    assert read_rinex_obs(p).time_s[0] == T0


def test_wrong_files_are_one_error(tmp_path):
    nav = tmp_path / "n.rnx"
    nav.write_text(f"{'     3.04':9}{'':11}{'N: GNSS NAV DATA':40}RINEX VERSION / TYPE\n")
    with pytest.raises(InputError, match="observation files"):
        read_rinex_obs(nav)
    back = tmp_path / "b.obs"
    back.write_text(header({"G": ["C1C"]}) + epoch(10.0, {"G01": [2e7]}) + epoch(5.0, {"G01": [2e7]}))
    with pytest.raises(InputError, match="back in time"):
        read_rinex_obs(back)


@pytest.mark.skipif(not HK_OBS.exists(), reason="../shared/data (UrbanNav) is not here")
def test_a_receivers_file_equals_a_plain_decoding():
    """Every value of the u-blox file (GPS and BeiDou, 1760 epochs) equals float() of its field,
    and every field the plain decoding finds is read."""
    o = read_rinex_obs(HK_OBS)
    want = _plain(HK_OBS)
    assert len(o.epochs()) == 1760 and o.time_s[0] == T0 and len(o) == len(want)
    stamps = [line[2:29] for line in HK_OBS.read_text().splitlines() if line.startswith(">")]
    ep = np.searchsorted(o.epochs(), o.time_s)
    index = {(stamps[e], s): r for r, (e, s) in enumerate(zip(ep, o.sat))}
    n = 0
    for (stamp, sat), codes in want.items():
        r = index[(stamp, sat)]
        for c, v in codes.items():
            assert o.values[c][r] == v, (stamp, sat, c)
            n += 1
    blank = sum(int(np.isfinite(o.values[c]).sum()) for c in o.values)
    assert n == blank and n > 90000


def test_inspect_describes_an_observation_file(tmp_path):
    from typer.testing import CliRunner

    from landnav.cli import app
    p = tmp_path / "o.obs"
    p.write_text(header({"G": ["C1C", "S1C"], "C": ["C2I"]}) + epoch(0.0, {"G05": [2.1e7, 40.0], "C11": [2.2e7]})
                 + epoch(1.0, {"G05": [2.1e7, None]}))
    r = CliRunner().invoke(app, ["inspect", str(p)])
    assert r.exit_code == 0, r.output
    out = r.output.replace("\n", " ")
    assert "2 GPS, 1 BeiDou satellite records of 2 satellites" in out and "C1C 2, C2I 1, S1C 1" in out
