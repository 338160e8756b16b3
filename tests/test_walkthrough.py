"""docs/own-drive.md, run as written: its shell commands (landnav ...) and its configuration,
in a fresh folder; the steps succeed and the smoothed track meets the simulated truth."""

import json
import re
import shlex
from pathlib import Path

from typer.testing import CliRunner

from landnav.cli import app
from landnav.evaluate import compare, summary
from landnav.io import read_nav

PAGE = Path(__file__).parents[1] / "docs" / "own-drive.md"


def test_the_walkthrough_runs_as_written(tmp_path, monkeypatch):
    text = PAGE.read_text()
    toml = re.search(r"```toml\n(.*?)```", text, re.S).group(1)
    commands = [ln.strip() for block in re.findall(r"```bash\n(.*?)```", text, re.S) for ln in block.splitlines()
                if ln.strip().startswith("landnav ")]
    assert len(commands) >= 6
    monkeypatch.chdir(tmp_path)
    runner = CliRunner()
    for cmd in commands:
        args = shlex.split(cmd)[1:]
        r = runner.invoke(app, args)
        assert r.exit_code == 0, (cmd, r.output)
        if args[0] == "simulate":
            monkeypatch.chdir(tmp_path / "drive")      # the page's `cd drive`
            Path("my-drive.toml").write_text(toml)
    d = tmp_path / "drive"
    s = json.loads((d / "results" / "summary.json").read_text())
    assert s["mounting"]["from"].startswith("estimated") and s["solution_kinds"]["gnss"] > 0.9
    e = summary(compare(read_nav(d / "results" / "smoothed.nav"), read_nav(d / "truth.nav")))
    assert e["horizontal_m"]["rms"] < 1.0        # 0.5 m fixes, a MEMS IMU: well inside the fixes' own error
    assert (d / "results" / "report.html").exists() and (d / "scores" / "scores.csv").exists()
