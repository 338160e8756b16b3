"""The configuration reference of docs/configuration.md: every section and key of the schema
(landnav.config.schema) with its type, default, range, unit and choices, generated so that it
cannot drift from the code.

    python scripts/config_reference.py            # rewrite the block in docs/configuration.md
    python scripts/config_reference.py --check    # fail where the page differs (CI)
"""

from __future__ import annotations

import argparse
import math
import re
import sys
from pathlib import Path

PAGE = Path(__file__).resolve().parents[1] / "docs" / "configuration.md"
MARK = re.compile(r"<!-- keys -->\n.*?<!-- /keys -->", re.S)

# what each section is for, one line each
SECTIONS = {
    "input": "what to read: files, formats, the IMU rate, the span, glitch limits",
    "drive": "what a logger leaves out: the GNSS noise model's defaults (processing/gnss_noise.py)",
    "init": "the initial state: from the configuration, or found at the first fix (\"auto\")",
    "imu_noise": "the IMU's noise and error model (required to process; not to convert)",
    "gnss": "the antenna and the fixes: lever arm, velocity use, correlated errors",
    "vehicle": "how the unit sits in the vehicle, and the constraints' reference point",
    "nhc": "the non-holonomic constraint (no sideways or vertical motion of the reference point)",
    "zupt": "zero-velocity and zero-angular-rate updates at standstill, and the detector",
    "inclinometer": "a unit with roll and pitch outputs and one yaw gyro (a Gyroview log)",
    "imu_columns": "a CSV or Parquet IMU file's columns; and the sensor's axes for every format",
    "gnss_columns": "a CSV or Parquet GNSS file's columns",
    "ubx": "u-blox UBX logs",
    "nmea": "NMEA 0183 logs",
    "processing": "the engine: the filter or the 2004 mechanization, streaming long drives",
    "time": "time bases: leap seconds, the fixes' lag against the IMU",
    "export": "map formats and the report after processing",
    "output": "the solution's output times",
    "odometer": "a wheel-speed log",
    "filter": "the filter's gates, rates and checks",
}


def _show(v) -> str:
    if v is None:
        return "(none)"
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return f'"{v}"'
    if isinstance(v, list):
        return "[" + ", ".join(_show(x) for x in v) + "]"
    return f"{v:g}" if isinstance(v, float) else str(v)


def _kind(k) -> str:
    from landnav.config.schema import AXES, STR3, VEC3
    return {VEC3: "3 numbers", STR3: "3 column names", AXES: "1 or 3 numbers (per axis)"}.get(
        k.kind, getattr(k.kind, "__name__", str(k.kind)))


def reference() -> str:
    from landnav.config.schema import SCHEMA
    out = ["<!-- keys -->"]
    for section, keys in SCHEMA.items():
        out += ["", f"### [{section}]", "", (lambda t: t[:1].upper() + t[1:])(SECTIONS.get(section, "")) + ".", "",
                "| key | type | default | range | unit, meaning |", "|---|---|---|---|---|"]
        for name, k in keys.items():
            rng = "" if math.isinf(k.lo) and math.isinf(k.hi) else f"{k.lo:g} .. {k.hi:g}"
            if k.choices:
                rng = " \\| ".join(f'"{c}"' for c in k.choices)
            default = "required" if k.required else _show(k.default)
            out.append(f"| `{name}` | {_kind(k)} | {default} | {rng} | {k.unit.replace('|', '/')} |")
    return "\n".join(out + ["", "<!-- /keys -->"])


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--check", action="store_true", help="fail where docs/configuration.md differs")
    a = ap.parse_args()
    text = PAGE.read_text()
    new = MARK.sub(lambda m: reference(), text, count=1)
    if "<!-- keys -->" not in text:
        print(f"{PAGE}: no <!-- keys --> block", file=sys.stderr)
        return 1
    if a.check:
        if new != text:
            print(f"{PAGE} differs from the schema: python scripts/config_reference.py", file=sys.stderr)
            return 1
        return 0
    PAGE.write_text(new)
    return 0


if __name__ == "__main__":
    sys.exit(main())
