"""Exports read back by independent readers, the figures, and the report in a real browser."""

import json
import os
import shutil
import xml.etree.ElementTree as ET

import numpy as np
import pytest

from landnav import sim
from landnav.output.export import FORMATS, export
from landnav.io.formats import RunInputs
from landnav.output.results import read_results, write_run
from landnav.processing.pipeline import run
from landnav.config import config_for_grade
from landnav.config import with_overrides
from landnav.units import DEG

WEEK = 2345


@pytest.fixture(scope="module")
def results(tmp_path_factory):
    out = tmp_path_factory.mktemp("run")
    s = sim.simulate("straight", "mems-automotive", 2, rate_hz=100.0, lever_arm_b_m=(0, 0, -1.0), week=WEEK,
                     outages_s=[(100.0, 130.0)])
    sim.write(s, out / "data")
    cfg = with_overrides(config_for_grade(sim.GRADES["mems-automotive"]), {"input": {"imu_rate_hz": 100.0}}, "test")
    sol = run(RunInputs(s.imu, s.gnss, week=WEEK), cfg)
    write_run(sol, out)
    return read_results(out), out


def test_every_export_reads_back_with_independent_readers(results):
    res, out = results
    paths = export(res, out / "exp", FORMATS)
    tr = res.smoothed
    lat, lon = tr.lat_rad / DEG, tr.lon_rad / DEG
    # GeoJSON: valid by the geojson package, geometry by shapely
    import geojson
    import shapely.geometry
    doc = geojson.loads(paths["geojson"].read_text())
    assert doc.is_valid, doc.errors()
    line = shapely.geometry.shape(doc["features"][0]["geometry"])
    xy = np.array(line.coords)
    np.testing.assert_allclose(xy[:, 0], lon, atol=1e-9)
    np.testing.assert_allclose(xy[:, 1], lat, atol=1e-9)
    pts = [f for f in doc["features"][1:] if f["geometry"]["type"] == "Point"]
    assert len(pts) == len(lat)
    assert {"time_utc", "sow_s", "std_horizontal_m", "kind"} <= set(pts[0]["properties"])
    kinds = {p["properties"]["kind"] for p in pts}
    assert "gnss" in kinds and kinds <= {"gnss", "constrained", "free"}
    # each GNSS gap of the run is a line of its own, over the epochs that bridge it
    gaps = [f for f in doc["features"][1:] if f["properties"].get("kind") == "gnss_gap"]
    assert len(gaps) == len(res.gaps()) >= 1
    for f, g in zip(gaps, res.gaps()):
        assert f["geometry"]["type"] == "LineString" and f["properties"]["start_s"] == pytest.approx(g["start_s"])
        assert "GNSS gap" in f["properties"]["name"]
    assert pts[0]["properties"]["time_utc"].endswith("Z")
    # GPX by gpxpy
    import gpxpy
    g = gpxpy.parse(paths["gpx"].read_text())
    p = g.tracks[0].segments[0].points
    np.testing.assert_allclose([q.latitude for q in p], lat, atol=1e-9)
    np.testing.assert_allclose([q.longitude for q in p], lon, atol=1e-9)
    assert p[0].time.tzinfo is not None and p[0].time.year >= 2020
    # KML as XML against the KML 2.2 structure
    ns = {"k": "http://www.opengis.net/kml/2.2"}
    root = ET.parse(paths["kml"]).getroot()
    assert root.tag == "{http://www.opengis.net/kml/2.2}kml"
    doc_el = root.find("k:Document", ns)
    folders = {f.find("k:name", ns).text: f for f in doc_el.findall("k:Folder", ns)}
    lines = folders["track by horizontal std"].findall(".//k:Placemark/k:LineString/k:coordinates", ns)
    assert lines
    gap_names = [n.text for n in folders[next(k for k in folders if k.startswith("GNSS gaps"))].findall(
        ".//k:Placemark/k:name", ns)]
    assert len(gap_names) == len(res.gaps()) and all(n.startswith("GNSS gap") for n in gap_names)
    coords: list = []
    for el in lines:
        seg = [tuple(map(float, c.split(","))) for c in el.text.split()]
        # segments share their joints: every epoch appears once, in order
        coords += seg[1:] if coords and seg[0] == coords[-1] else seg
    uniq = np.array(coords)
    np.testing.assert_allclose(uniq[:, 0], lon, atol=1e-9)
    np.testing.assert_allclose(uniq[:, 1], lat, atol=1e-9)
    styles = root.findall(".//k:Style/k:LineStyle/k:color", ns)
    assert len({c.text for c in styles}) >= 1 and all(len(c.text) == 8 for c in styles)   # aabbggrr
    # Parquet by pyarrow, units in the schema
    import pyarrow.parquet as pq
    t = pq.read_table(paths["parquet"])
    np.testing.assert_allclose(t.column("lat_deg").to_numpy(), lat, atol=1e-12)
    assert t.schema.field("height_m").metadata[b"unit"].startswith(b"m")
    assert str(t.schema.field("time_utc").type) == "timestamp[ns, tz=UTC]"
    assert json.loads(t.schema.metadata[b"landnav"])["gps_week"] == WEEK
    # CSV with units in the header
    import pandas as pd
    df = pd.read_csv(paths["csv"])
    assert {"lat_deg", "lon_deg", "height_m", "std_horizontal_m", "time_utc"} <= set(df.columns)
    np.testing.assert_allclose(df.lat_deg, lat, atol=1e-9)


def test_outage_epochs_are_marked(results):
    res, out = results
    from landnav.output.summary import gnss_outages
    gaps = gnss_outages(res)
    t0 = res.forward.time_s[0]
    assert any(abs(a - (345600.0 + 100.0)) < 2.0 and b - a > 25 for a, b in gaps), (gaps, t0)


def test_cli_export_plot_report(results, tmp_path):
    from typer.testing import CliRunner
    from landnav.cli import app
    res, out = results
    r = CliRunner().invoke(app, ["export", str(out), "--to", "geojson,kml", "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    assert (tmp_path / "track.geojson").exists() and (tmp_path / "track.kml").exists()
    r = CliRunner().invoke(app, ["export", str(out), "--to", "shp"])
    assert r.exit_code == 2 and "unknown export format 'shp'" in " ".join(r.output.split())
    r = CliRunner().invoke(app, ["plot", str(out), "--truth", str(out / "data" / "truth.nav"), "--out", str(tmp_path)])
    assert r.exit_code == 0, r.output
    for name in ("track", "errors", "imu_errors", "innovations", "outage_growth"):
        assert (tmp_path / f"{name}.png").stat().st_size > 20_000, name
    r = CliRunner().invoke(app, ["report", str(tmp_path / "nothing")])
    assert r.exit_code == 2 and "not a landnav results folder" in " ".join(r.output.split())


def test_export_takes_the_leap_seconds_of_the_datas_date(results, tmp_path):
    """`landnav export` of a folder alone gives UTC as `process` does, by the dated table: a
    drive of 2004 (GPS week 1270) 13 s, not today's 18; a given --leap-seconds stands."""
    from typer.testing import CliRunner
    from landnav.cli import app
    _res, out = results
    old = tmp_path / "old"
    shutil.copytree(out, old, ignore=shutil.ignore_patterns("data"))
    summary = json.loads((old / "summary.json").read_text())
    summary["gps_week"] = 1270
    summary["configuration_values"]["time"]["leap_seconds"] = -1
    (old / "summary.json").write_text(json.dumps(summary))
    for args, leap in (([], 13), (["--leap-seconds", "18"], 18)):
        r = CliRunner().invoke(app, ["export", str(old), "--to", "csv", "--out", str(tmp_path / str(leap)), *args])
        assert r.exit_code == 0, r.output
        import pandas as pd
        t = pd.read_csv(tmp_path / str(leap) / "track.csv")
        utc = pd.Timestamp(t["time_utc"].iloc[0]).tz_localize(None)
        gps = pd.Timestamp("1980-01-06") + pd.Timedelta(weeks=int(t["gps_week"].iloc[0])) + \
            pd.Timedelta(seconds=float(t["sow_s"].iloc[0]))
        assert (gps - utc).total_seconds() == pytest.approx(leap, abs=1e-3)


def _chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        p = shutil.which(name)
        if p:
            return p
    return None


def test_report_renders_in_headless_chromium(results, tmp_path):
    """The report opens in Debian's chromium without console errors, with every figure loaded,
    and a screenshot that is not blank."""
    browser, driver_path = _chromium(), shutil.which("chromedriver")
    if browser is None or driver_path is None:
        if os.environ.get("LANDNAV_REQUIRE_BROWSER") or os.environ.get("CI"):
            pytest.fail("chromium and chromedriver are required here (apt-get install chromium chromium-driver)")
        pytest.skip("no chromium/chromedriver (apt-get install chromium chromium-driver)")
    from landnav.output.report import write_report
    res, out = results
    html_path = write_report(res, tmp_path / "report.html", truth_path=out / "data" / "truth.nav")
    # self-contained: no external references at all
    text = html_path.read_text()
    assert "http://" not in text.replace("http://www.w3.org", "") and "https://" not in text
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service
    opts = webdriver.ChromeOptions()
    opts.binary_location = browser
    for a in ("--headless=new", "--no-sandbox", "--disable-gpu", "--window-size=1200,3000", "--disable-dev-shm-usage"):
        opts.add_argument(a)
    opts.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    drv = webdriver.Chrome(service=Service(driver_path), options=opts)
    try:
        drv.get(html_path.as_uri())
        assert "landnav report" in drv.title
        n_img = drv.execute_script("return document.images.length")
        loaded = drv.execute_script("return Array.from(document.images).filter(i => i.complete && i.naturalWidth > 300).length")
        assert n_img >= 5 and loaded == n_img
        errors = [e for e in drv.get_log("browser") if e["level"] == "SEVERE"]
        assert not errors, errors
        shot = tmp_path / "shot.png"
        drv.save_screenshot(str(shot))
    finally:
        drv.quit()
    import matplotlib.image as mpimg
    img = mpimg.imread(shot)
    assert img.shape[0] > 500 and img.shape[1] > 500
    assert img[..., :3].std() > 0.05          # not a blank page
