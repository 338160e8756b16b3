"""The ``landnav`` application and what every command shares: the console (errors on stderr,
one line each, never wrapped), option parsing, progress bars and the one way to fail."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, NoReturn

import typer
from rich.console import Console
from rich.markup import escape

if TYPE_CHECKING:   # imported where used: a command that shows no bar or table does not load them
    from rich.progress import Progress
    from rich.table import Table

app = typer.Typer(add_completion=False, no_args_is_help=True,
                  help="landnav: land-vehicle INS/GNSS post-processing. SI units inside; "
                       "degrees, g and deg/h only at the edges, named in each option.")
thesis_app = typer.Typer(add_completion=False, no_args_is_help=True,
                         help="The 2004 study's experiments on Gyroview logs, printed beside the study's tables.")
app.add_typer(thesis_app, name="thesis")

# soft_wrap: a message is one line whatever the width (a log file, a pipe, CI)
console = Console(stderr=True, soft_wrap=True)
out = Console(soft_wrap=False)


def one_line_warning(message, category, filename, lineno, line=None) -> str:
    """A warning as the command line says it: ``warning: what`` on one line, like an error
    (never Python's format with landnav's source file and line). A DataWarning names the
    input file and the places itself."""
    from landnav.errors import DataWarning
    kind = "" if issubclass(category, DataWarning) else f"{category.__name__}: "
    return "warning: " + kind + " ".join(str(message).split()) + "\n"


@app.callback()
def _every_command() -> None:
    # the format only: warnings still go to stderr once per place, and tests still record them
    import warnings
    warnings.formatwarning = one_line_warning


def floats(text: str, n: int | None, what: str) -> list[float]:
    try:
        vals = [float(x) for x in text.split(",")]
    except ValueError:
        raise typer.BadParameter(f"{what}: expected comma-separated numbers, got {text!r}") from None
    if n is not None and len(vals) != n:
        raise typer.BadParameter(f"{what}: expected {n} comma-separated numbers, got {len(vals)}")
    return vals


def spans(text: str | None, option: str) -> list[tuple[float, float]] | None:
    """``"a:b,c:d"`` as [(a, b), (c, d)] (seconds), or None."""
    if not text:
        return None
    res = []
    for part in text.split(","):
        if not part.strip():
            continue
        try:
            a, b = (float(x) for x in part.split(":"))
        except ValueError:
            raise typer.BadParameter(f"{option}: {part.strip()!r} is not start:end in seconds") from None
        if not b > a:
            raise typer.BadParameter(f"{option}: {part.strip()!r} ends before it starts")
        res.append((a, b))
    return res


def progress() -> Progress:
    from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

    # no bar where nobody watches (a log file, a pipe, CI): it would leave a blank line. Two
    # refreshes a second: rich's default of 10 took 1.9 % of a core (0.4 % at 2), CPU that a
    # batch's workers and a long run's engine share the cores with; the clock shows seconds
    return Progress(TextColumn("{task.description}"), BarColumn(), TextColumn("{task.percentage:>3.0f}%"),
                    TimeElapsedColumn(), console=console, transient=True, disable=not console.is_terminal,
                    refresh_per_second=2)


def fail(e: Exception) -> NoReturn:
    console.print(f"[bold red]error:[/] {escape(str(e))}", highlight=False)
    raise typer.Exit(2)


# what a file's name ends in: an --out given such a name was meant as a file, not a folder
FILE_SUFFIXES = (".txt", ".nav", ".html", ".csv", ".png", ".json", ".toml", ".yaml", ".geojson", ".kml")


def out_folder(path: Path, writes: str) -> Path:
    """``--out`` is the folder a command writes into, in every command: made if missing. A
    name that looks like a file's (an --out of a version that took a file) is one error line
    saying what the command writes there."""
    if path.suffix.lower() in FILE_SUFFIXES and not path.is_dir():
        from landnav.errors import InputError
        fail(InputError(f"--out {path}: --out is the folder to write into, and {path.name!r} looks like a file "
                        f"name; this command writes {writes} there"))
    path.mkdir(parents=True, exist_ok=True)
    return path


def choice(value: str | None, valid, option: str) -> None:
    """A mistyped choice is one error line listing the valid ones (exit 2), not a traceback."""
    if value is not None and value not in valid:
        from landnav.errors import InputError
        fail(InputError(f"{option} {value!r}: expected one of {', '.join(valid)}"))


def coupling_override(coupling: str | None) -> dict | None:
    """``--coupling loose|tight`` as a configuration override (gnss.coupling); None: the configuration's."""
    if coupling is None:
        return None
    choice(coupling, ("loose", "tight"), "--coupling")
    return {"gnss": {"coupling": coupling}}


def list_files(paths: dict) -> None:
    for k, v in paths.items():
        console.print(f"  {k}: {v}")


def table(title: str, columns, rows, justify: str = "right") -> Table:
    from rich.table import Table

    t = Table(title=title)
    for c in columns:
        t.add_column(c, justify=justify)  # type: ignore[arg-type]
    for r in rows:
        t.add_row(*r)
    return t


def updates_table(summary: dict, title: str) -> Table:
    return table(title, ("update", "accepted", "rejected"),
                 [(k, str(v["accepted"]), str(v["rejected"])) for k, v in summary["updates"].items()])
