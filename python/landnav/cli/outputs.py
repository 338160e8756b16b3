"""``landnav export``, ``plot`` and ``report`` of a results folder."""

from pathlib import Path
from typing import Annotated, Optional

import typer

from landnav.cli.app import app, console, fail, list_files, out_folder
from landnav.errors import InputError


@app.command("export")
def export_cmd(
    folder: Annotated[Path, typer.Argument(help="a results folder of landnav process")],
    to: Annotated[str, typer.Option(help="formats, comma-separated: geojson,kml,gpx,parquet,csv")] = "geojson,kml,gpx,parquet,csv",
    out: Annotated[Optional[Path], typer.Option(help="where to write (default: the results folder)")] = None,
    solution: Annotated[str, typer.Option(help="smoothed or forward")] = "smoothed",
    leap_seconds: Annotated[int, typer.Option(help="GPS - UTC (s) for the ISO 8601 times; -1: the run's, by the data's date as process does")] = -1,
) -> None:
    """Map-ready files of a solution: track.geojson (LineString + points with time, std and
    kind), track.kml (coloured by horizontal std), track.gpx, track.parquet (units in the
    schema), track.csv (units in the header)."""
    from landnav.output.export import export as write_exports
    from landnav.output.results import read_results

    if solution not in ("smoothed", "forward"):
        fail(InputError(f"--solution {solution!r}: smoothed or forward"))
    try:
        res = read_results(folder)
        paths = write_exports(res, out or folder, to, solution, res.leap_seconds(leap_seconds))
    except InputError as e:
        fail(e)
    list_files(paths)


@app.command("plot")
def plot_cmd(
    folder: Annotated[Path, typer.Argument(help="a results folder of landnav process")],
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file: error plots with +-3 sigma")] = None,
    out: Annotated[Optional[Path], typer.Option(help="where to write the PNGs (default: the results folder)")] = None,
) -> None:
    """Figures of a solution: track (coloured by std, outages marked), IMU error estimates,
    normalised innovations per update kind with the gate; with --truth the errors with +-3
    sigma and the error growth in outages."""
    from landnav.output.report import make_figures
    from landnav.output.results import read_results

    try:
        figs = make_figures(read_results(folder), out or folder, truth)
    except InputError as e:
        fail(e)
    list_files(figs)


@app.command("report")
def report_cmd(
    folder: Annotated[Path, typer.Argument(help="a results folder of landnav process")],
    truth: Annotated[Optional[Path], typer.Option(help="reference nav file: errors in the report")] = None,
    out: Annotated[Optional[Path], typer.Option(help="output folder: report.html (default: the results folder)")] = None,
) -> None:
    """One self-contained HTML report (figures embedded; opens without a network): run and
    accuracy summaries, update statistics, outages, all plots."""
    from landnav.output.report import write_report
    from landnav.output.results import read_results

    try:
        res = read_results(folder)
        path = write_report(res, (out_folder(out, "report.html") if out else folder) / "report.html", truth_path=truth)
    except InputError as e:
        fail(e)
    console.print(f"report: {path}")
