"""GPSD's whole regression corpus of receivers' logs (GPSD's source, test/daemon; BSD-2) through
`landnav convert` with no configuration, against GPSD's own reports (scripts/gpsd_corpus.py).
The corpus is not shipped: `bash .ci/gpsd_corpus.sh` fetches it from Debian's source package
and CI sets LANDNAV_GPSD_CORPUS to it; elsewhere this test skips."""

import os
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

sys.path.insert(0, str(Path(__file__).parents[1] / "scripts"))

from landnav.cli import app  # noqa: E402

CORPUS = os.environ.get("LANDNAV_GPSD_CORPUS")


def _convert(log: Path, out: Path) -> tuple[int, str, str]:
    r = CliRunner().invoke(app, ["convert", str(log), "--out", str(out)])
    crashed = r.exception is not None and not isinstance(r.exception, SystemExit)
    return (1 if crashed else r.exit_code), r.stdout, r.stderr + ("Traceback" if crashed else "")


@pytest.mark.skipif(not CORPUS, reason="GPSD's corpus is not here (bash .ci/gpsd_corpus.sh; LANDNAV_GPSD_CORPUS)")
def test_gpsds_corpus(tmp_path):
    """No log ends in a crash; in the NMEA and UBX logs where GPSD reports fixes landnav finds at
    least 97 % of them (the issue's bar), refuses none but a receiver's simulation mode, and no
    fix it writes at a time GPSD reports one is more than 1 m from what GPSD reports within a
    second of it, but for one: a ZED-F9P log's last epoch, whose report GPSD gives a second
    late (docs/formats.md)."""
    import gpsd_corpus as g
    logs = sorted(Path(CORPUS).glob("*.log"))
    assert len(logs) >= 150
    rows = [g.one_log(log, tmp_path / log.stem, _convert) for log in logs]
    assert [r["log"] for r in rows if r["crash"]] == []
    ours = [r for r in rows if r["gpsd_fixes"] and (r["nmea"] or r["exit"] == 0)]
    refused = [r["log"] for r in ours if r["exit"] != 0]
    assert set(refused) <= {"GPSmap-76S.log", "garmin-geko201.log"}, refused
    assert all("simulation" in r["error"] for r in ours if r["exit"] != 0)
    read = [r for r in ours if r["exit"] == 0]
    found, total = sum(r["found"] for r in read), sum(r["gpsd_fixes"] for r in read)
    assert found >= 0.97 * total, (found, total)
    wrong = [(r["log"], r["wrong"]) for r in rows if r["wrong"]]
    assert wrong in ([], [("ublox-zed-f9p-hp.log", 1)]), wrong
