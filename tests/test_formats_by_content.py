"""Files are read by what they hold, not by their names: real receivers' NMEA logs renamed
.log with '#' comment lines (as gpsd's corpus keeps them), a UBX log without its ending, a
RINEX header told apart; `landnav convert` finds the kind itself and needs no noise figures."""

from pathlib import Path

import numpy as np
import pytest
from typer.testing import CliRunner

from landnav.cli import app
from landnav.errors import InputError
from landnav.io import read_gnss
from landnav.io.inspect import inspect_file
from nmea_sentences import sentence

RECEIVERS = Path(__file__).parent / "data" / "receivers"
LOGS = sorted(RECEIVERS.glob("*.nmea"))


@pytest.mark.parametrize("log", LOGS, ids=[p.stem for p in LOGS])
def test_nmea_by_its_sentences_under_any_name(tmp_path, log):
    """A receiver's log as gpsd's corpus has it (a .log name, '#' comments ahead): found as
    NMEA by inspect, converted with neither --kind nor a configuration, to the same fixes as
    under its own name."""
    renamed = tmp_path / (log.stem + ".log")
    renamed.write_text("# Name: " + log.stem + "\n# Submitter: a test\n#\n" + log.read_text(errors="replace"))
    assert inspect_file(renamed)["format"] == "nmea"
    r = CliRunner().invoke(app, ["convert", str(renamed), "--out", str(tmp_path / "a")])
    assert r.exit_code == 0, r.output
    r = CliRunner().invoke(app, ["convert", str(log), "--kind", "gnss", "--out", str(tmp_path / "b")])
    assert r.exit_code == 0, r.output
    a, b = read_gnss(tmp_path / "a" / "gnss.txt"), read_gnss(tmp_path / "b" / "gnss.txt")
    np.testing.assert_array_equal(a.lat_rad, b.lat_rad)
    np.testing.assert_array_equal(a.time_s, b.time_s)


def test_ubx_by_its_sync_bytes_and_both_kinds_written(tmp_path):
    """A simulated UBX log (NAV-PVT and ESF-MEAS) named .dat: found by its frames; without
    --kind both kinds are written (imu.txt, gnss.txt)."""
    r = CliRunner().invoke(app, ["simulate", "--out", str(tmp_path / "s"), "--scenario", "straight", "--grade",
                                 "tactical", "--also", "ubx"])
    assert r.exit_code == 0, r.output
    log = tmp_path / "recording.dat"
    log.write_bytes((tmp_path / "s" / "drive.ubx").read_bytes())
    assert inspect_file(log)["format"] == "ubx"
    r = CliRunner().invoke(app, ["convert", str(log), "--out", str(tmp_path / "drive")])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "drive" / "imu.txt").stat().st_size > 0 and (tmp_path / "drive" / "gnss.txt").stat().st_size > 0


def test_a_configuration_for_reading_needs_no_noise(tmp_path):
    """convert with a configuration that maps only what the reader and the GNSS noise model
    need (no [imu_noise]); the stds of fixes without a GST are HDOP x drive.gnss_uere_m, as a
    run's are, and the rule is printed."""
    from landnav.io.nmea import read_nmea_log
    log = LOGS[0]
    cfg = tmp_path / "read.toml"
    cfg.write_text('[drive]\ngnss_uere_m = 2.0\n')
    r = CliRunner().invoke(app, ["convert", str(log), "--out", str(tmp_path / "g"), "--config", str(cfg)])
    assert r.exit_code == 0, r.output
    assert "noise model: HDOP x drive.gnss_uere_m = 2 m" in r.output
    hdop = max(read_nmea_log(log).segments, key=len).hdop
    g = read_gnss(tmp_path / "g" / "gnss.txt")
    np.testing.assert_allclose(g.std_ned_m[:, 0], np.round(2.0 * hdop, 3), atol=1e-3)
    np.testing.assert_allclose(g.std_ned_m[:, 2], np.round(3.0 * hdop, 3), atol=1e-3)


def test_the_old_uere_key_is_taken_with_a_warning(tmp_path):
    from landnav.config import load
    from landnav.errors import DataWarning
    cfg = tmp_path / "old.toml"
    cfg.write_text('[nmea]\nuere_m = 2.0\n')
    with pytest.warns(DataWarning, match="nmea.uere_m is drive.gnss_uere_m now"):
        assert load(cfg, readers_only=True).get("drive", "gnss_uere_m") == 2.0


def test_rinex_is_named_not_misread(tmp_path):
    """A RINEX observation file is read as RINEX, not as a table landnav failed to parse: a cut
    header is one error saying what is missing (RINEX 2 as 3), and convert (which writes
    receivers' fixes) says it is raw GNSS."""
    f = tmp_path / "site0010.21o"
    f.write_text(f"{'     3.04           OBSERVATION DATA    M':60}RINEX VERSION / TYPE\n")
    with pytest.raises(InputError, match="no END OF HEADER line"):
        inspect_file(f)
    old = tmp_path / "site0010.99o"
    old.write_text(f"{'     2.11           OBSERVATION DATA    M':60}RINEX VERSION / TYPE\n")
    with pytest.raises(InputError, match="no END OF HEADER line"):
        inspect_file(old)
    r = CliRunner().invoke(app, ["convert", str(f), "--kind", "gnss", "--out", str(tmp_path / "g")])
    assert r.exit_code == 2 and "a RINEX file" in r.output



def test_gga_without_quality_or_altitude_is_a_2d_fix(tmp_path):
    """gpsd's mode 2: a GGA with an empty quality field, or without an altitude, is a fix; the
    reader reports no height for it (NaN), and the noise model gives it the height of the fix
    before with a 10 km vertical std; both are counted in the warnings. Quality 0 stays no fix."""
    from landnav.config import defaults
    from landnav.errors import DataWarning
    from landnav.io.nmea import read_nmea
    from landnav.processing.gnss_noise import NO_HEIGHT_STD_M, completed
    rows = [sentence("GPGGA,120000.00,4530.0000,N,01000.0000,E,1,08,1.0,100.0,M,0.0,M,,"),
            sentence("GPGGA,120001.00,4530.0001,N,01000.0000,E,,08,1.0,100.5,M,0.0,M,,"),
            sentence("GPGGA,120002.00,4530.0002,N,01000.0000,E,1,08,1.0,,M,,M,,"),
            sentence("GPGGA,120003.00,4530.0003,N,01000.0000,E,0,00,1.0,100.0,M,0.0,M,,")]
    f = tmp_path / "mode2.log"
    f.write_text("\n".join(rows) + "\n")
    with pytest.warns(DataWarning) as got:
        g = read_nmea(f)
    said = " ".join(str(w.message) for w in got)
    assert "1 2-D fixes (no altitude)" in said and "1 GGA fixes without a quality field" in said
    assert len(g) == 3 and np.isnan(g.height_m[2]) and not g.complete
    np.testing.assert_array_equal(g.hdop, [1.0, 1.0, 1.0])
    notes: dict = {}
    g = completed(g, defaults(readers_only=True), notes)
    np.testing.assert_array_equal(g.height_m, [100.0, 100.5, 100.5])
    assert g.std_ned_m[2, 2] == NO_HEIGHT_STD_M and g.std_ned_m[1, 2] == 1.5 and g.complete
    assert "1 2-D fixes" in notes["gnss_noise"]["no_height"]


def test_numbers_are_no_header(tmp_path):
    """A first line of numbers (tab-separated, exponents' e included) is data, not a CSV header;
    a line of names is one, whatever the file's name."""
    from landnav.io.formats import _table_header
    data = tmp_path / "imu.txt"
    data.write_text("345600.0\t1.2e-05\t-2E-05\t3e-05\t0.01\t0.02\t9.8\n")
    header = tmp_path / "imu.dat"
    header.write_text("# logger v2\ntime;gx;gy;gz\n1;2;3;4\n")
    assert not _table_header(data) and inspect_file(data)["format"] == "kfgins_imu"
    assert _table_header(header)
