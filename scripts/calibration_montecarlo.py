"""The long variant of tests/test_calibration_noise.py: the same Monte-Carlo checks of the
calibrations and experiments at the RGA300CA datasheet noise, over more seeds.

    python scripts/calibration_montecarlo.py [--seeds 200]

Prints, per estimate, the mean error, the seeds' spread, the mean reported standard error and
their ratio, and the share of seeds within the tolerance the test asserts."""

from __future__ import annotations

import argparse
import importlib.util
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seeds", type=int, default=200)
    a = ap.parse_args()
    spec = importlib.util.spec_from_file_location("calibration_noise", ROOT / "tests" / "test_calibration_noise.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    mod.SEEDS = range(1, a.seeds + 1)
    report = []

    def check(estimates, ses, truth, rel_tol, what):   # the test's check, reported instead of asserted
        import numpy as np
        e, se = np.asarray(estimates), np.asarray(ses)
        spread = e.std(ddof=1)
        report.append(f"{what:28s} mean error {e.mean() - truth:+.3e} (band {3 * spread / np.sqrt(len(e)):.1e}), "
                      f"spread {spread:.3e}, reported {se.mean():.3e} ({se.mean() / spread:.2f}x), "
                      f"within {100 * rel_tol:g} %: {np.mean(np.abs(e / truth - 1) < rel_tol):.1%}")

    mod._check = check
    for name in ("test_turntable_fit_under_datasheet_noise", "test_rotation_calibration_under_datasheet_noise"):
        print(f"== {name} ({a.seeds} seeds)", flush=True)
        getattr(mod, name)()
        print("\n".join(report), flush=True)
        report.clear()


if __name__ == "__main__":
    main()
