"""A command imports what it uses and no more (issue 16's start-up): `landnav --help` loads
neither numpy nor the core, `landnav process` none of pandas, scipy, matplotlib, Dask, pyarrow
or the receiver-log readers. Each run is a fresh interpreter: in this test process they are
all imported already."""

import os
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from landnav.cli import app

# runs the command as `landnav` does, then names the listed modules it loaded
PROBE = """
import runpy, sys
watched = sys.argv[1].split(",")
sys.argv = ["landnav", *sys.argv[2:]]
code = 0
try:
    runpy.run_module("landnav", run_name="__main__")
except SystemExit as e:
    code = e.code
print("LOADED " + ",".join(m for m in watched if m in sys.modules), file=sys.stderr)
sys.exit(code)
"""

# what a navigation run needs none of: tables, statistics, plots, batches, Parquet, receiver
# logs, wavelets, YAML (the configuration here is TOML)
NOT_FOR_PROCESS = ("pandas", "scipy", "matplotlib", "dask", "distributed", "pyarrow", "pyubx2", "pynmea2",
                   "pywt", "yaml")
NOT_FOR_HELP = ("numpy", "landnav._core", "pymap3d", "rich.progress", *NOT_FOR_PROCESS)


def loaded(args: list[str], watched: tuple[str, ...], cwd) -> list[str]:
    r = subprocess.run([sys.executable, "-c", PROBE, ",".join(watched), *args], capture_output=True, text=True,
                       cwd=cwd)
    assert r.returncode == 0, r.stderr
    line = next(x for x in r.stderr.splitlines() if x.startswith("LOADED "))
    return [m for m in line[len("LOADED "):].split(",") if m]


@pytest.fixture(scope="module")
def drive(tmp_path_factory):
    from landnav.demo import demo_config_text
    from landnav.sim import GRADES
    d = tmp_path_factory.mktemp("startup")
    r = CliRunner().invoke(app, ["simulate", "--scenario", "straight", "--grade", "mems-automotive", "--seed", "2",
                                 "--imu-rate", "100", "--out", str(d / "data")])
    assert r.exit_code == 0, r.output
    (d / "c.toml").write_text(demo_config_text(GRADES["mems-automotive"]).replace("imu_rate_hz = 200",
                                                                                   "imu_rate_hz = 100"))
    return d


def test_help_loads_no_numerics(tmp_path):
    assert loaded(["--help"], NOT_FOR_HELP, tmp_path) == []
    assert loaded(["process", "--help"], NOT_FOR_HELP, tmp_path) == []


def test_process_loads_no_tables_plots_or_cluster(drive):
    # the probe sees the modules: the run did load numpy and the core
    assert loaded(["process", "--config", "c.toml", "--imu", "data/imu.txt", "--gnss", "data/gnss.txt", "--out",
                   "out"], ("numpy", "landnav._core", *NOT_FOR_PROCESS), drive) == ["numpy", "landnav._core"]
    assert (drive / "out" / "summary.json").exists()


def test_importing_the_cli_leaves_the_process_alone(tmp_path):
    """Importing landnav.cli (a notebook, a test) sets nothing in the process; the command
    (``landnav``, ``python -m landnav``) sets its one OpenBLAS thread before numpy's import."""
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    show = "import os; print(os.environ.get('OPENBLAS_NUM_THREADS'))"
    r = subprocess.run([sys.executable, "-c", "import landnav.cli; " + show], capture_output=True, text=True,
                       env=env, cwd=tmp_path)
    assert r.returncode == 0 and r.stdout.strip() == "None", r.stderr
    probe = ("import runpy, sys; sys.argv = ['landnav', '--help']\ntry:\n    runpy.run_module('landnav', "
             "run_name='__main__')\nexcept SystemExit:\n    pass\n" + show)
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, env=env, cwd=tmp_path)
    assert r.stdout.strip().splitlines()[-1] == "1", r.stderr
