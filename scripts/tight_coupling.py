"""Tight coupling against loose on what it is for (docs/real-drives.md, "Tight coupling on the
city drive"; docs/simulator.md): nothing here is chosen by looking at these numbers.

- ``city``: the real phone city drive (../shared/data/nsr-phone-drives), fixes withheld 20 s in
  every 50 s (``landnav score --withhold 20:20:50``), loosely coupled and tightly coupled with
  each window keeping the 3, 2, 1 or 0 highest satellites; and the real 53 s gap: the forward
  position just before the first fix after it (the propagated nominal, before that fix's
  update), against that fix, and the satellites the phone gave in the gap.
- ``orchard``: the simulated city drive with a 40 s orchard row every 100 s (the raw GNSS
  simulator's default errors), the worst horizontal error in each row of the loosely coupled
  run on the single-point fixes and of the tightly coupled run on the same observations.
- ``orchard-errors``: the same drive with the simulator's errors taken away in turn (the missed
  ionosphere, then the troposphere, then multipath: white noise left; last that with the
  tightly coupled filter told the simulator's own variances), the worst rows and RMS(z)
  against the truth: which error limits what.
- ``orchard-biases``: the orchard drive at three seeds of the raw GNSS, tightly coupled with the
  pseudoranges' atmosphere residuals taken as white and as a bias state per satellite
  (``gnss.satellite_biases``): the worst rows, RMS(z) per seed and pooled, the engine's time.

    python scripts/tight_coupling.py city
    python scripts/tight_coupling.py orchard
    python scripts/tight_coupling.py orchard-errors
    python scripts/tight_coupling.py orchard-biases
"""

from __future__ import annotations

import argparse
import platform
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CITY = ROOT.parent / "shared" / "data" / "nsr-phone-drives" / "20201121_152755_city"
GAP_AFTER_S = 571612.0          # the first fix after the 53 s gap (GPS seconds of week; SOURCE.md)


def _machine() -> str:
    cpu = platform.machine()
    try:
        cpu = next(line.split(":", 1)[1].strip() for line in Path("/proc/cpuinfo").read_text().splitlines()
                   if line.startswith("model name"))
    except (OSError, StopIteration):
        pass
    return f"{cpu}, {platform.system()}, Python {platform.python_version()}"


def city() -> None:
    from real_drive_figures import forward_before_update     # scripts/ is on a script's path

    from landnav.errors import DataWarning
    from landnav.fleet.score import score
    from landnav.processing.pipeline import load, run
    warnings.simplefilter("ignore", DataWarning)
    print(f"machine: {_machine()}")
    print("| run | forward mean of max (m) | smoothed (m) | interpolation (m) | RMS(z) forward | smoothed |")
    print("|---|---|---|---|---|---|")
    runs = [("loose", None, 0, False)] + [(f"tight, {k} kept", "tight", k, False) for k in (3, 2, 1, 0)]
    runs += [(f"tight, {k} kept, satellite bias states", "tight", k, True) for k in (3, 0)]
    for name, coupling, keep, biases in runs:
        over = {"gnss": {"coupling": coupling, "satellite_biases": biases}} if coupling else None
        cfg, inputs = load(None, drive=CITY, fmt="nsr", overrides=over)
        s = score(inputs, cfg, "20:20:50", keep_satellites=keep).summary()
        c = s["consistency"]
        print(f"| {name} | {s['forward_mean_of_max_m']:.2f} | {s['smoothed_mean_of_max_m']:.2f} | "
              f"{s['interpolation_mean_of_max_m']:.2f} | {c['forward']['rms_z']:.2f} | {c['smoothed']['rms_z']:.2f} |")
    print()
    print("the 53 s gap: forward position before the first fix after it, against that fix")
    for coupling in (None, "tight"):
        over = {"gnss": {"coupling": coupling}} if coupling else None
        cfg, inputs = load(None, drive=CITY, fmt="nsr", overrides=over)
        sol = run(inputs, cfg, nominal=True)
        g = inputs.gnss
        k = int(np.argmin(np.abs(g.time_s - GAP_AFTER_S)))
        off, std = forward_before_update(sol, g, k, g.time_s[k] - float(sol.meta.get("gnss_lag_s") or 0.0))
        line = (f"  {coupling or 'loose'}: {off:.1f} m, the forward pass's horizontal std "
                f"{std:.1f} m (the fix's stated std {g.std_ned_m[k, 0]:.1f} m)")
        if coupling:
            sats = inputs.satellites
            m = (sats.time_s > GAP_AFTER_S - 53.0) & (sats.time_s < GAP_AFTER_S)
            n_gap = sats.per_epoch()[m]
            line += (f"; satellites with a usable pseudorange in the gap's {int(m.sum())} epochs: "
                     f"{int((n_gap > 0).sum())} epochs with any, {int(n_gap.sum())} in all")
        print(line)


def _orchard_tools():
    """The orchard drive's runs and their worst rows (tests/test_tight.py), the machine said."""
    import sys
    sys.path.insert(0, str(ROOT / "tests"))
    import test_tight
    print(f"machine: {_machine()}")
    return test_tight._window_max, test_tight.orchard_runs


def orchard() -> None:
    _window_max, orchard_runs = _orchard_tools()
    s, scenes, sats, loose, tc, _gnss = orchard_runs()
    rel = sats.time_s - s.truth.time_s[0]
    n = sats.per_epoch()
    print("| row (s) | satellites above the mask | loose forward (m) | tight forward (m) | loose smoothed (m) | tight smoothed (m) |")
    print("|---|---|---|---|---|---|")
    cols = [_window_max(p, s, scenes) for p in (loose.forward, tc.forward, loose.smoothed, tc.smoothed)]
    for i, w in enumerate(scenes):
        m = (rel >= w.start_s) & (rel < w.end_s)
        print(f"| {w.start_s:.0f}-{w.end_s:.0f} | {n[m].min()}-{n[m].max()} | "
              + " | ".join(f"{c[i]:.2f}" for c in cols) + " |")
    print("| worst | | " + " | ".join(f"{c.max():.2f}" for c in cols) + " |")
    print()
    print("RMS(z) against the truth, every epoch, north / east (z = error / the pass's own std)")
    for name, sol in (("loose", loose), ("tight", tc)):
        row = _rms_z(sol, s)
        print(f"  {name}: forward {row[0]}, smoothed {row[1]}")


def _rms_z(sol, s) -> list[str]:
    """RMS(z) north / east against the truth, forward and smoothed, as the tables print it."""
    return ["{:.2f} / {:.2f}".format(*r) for r in _rms_z_values(sol, s)]


def _rms_z_values(sol, s) -> list[np.ndarray]:
    """RMS(z) north and east against the truth at every epoch (z = error / the pass's own std),
    forward and smoothed."""
    from landnav.evaluate import compare
    out = []
    for pas, sd in ((sol.forward, sol.forward_std), (sol.smoothed, sol.smoothed_std)):
        e = compare(pas, s.truth)
        k = np.searchsorted(sd.time_s, e.time_s).clip(0, len(sd.time_s) - 1)
        z = e.pos_ned_m[:, :2] / sd.pos_ned_m[k, :2]
        out.append(np.sqrt(np.mean(z ** 2, axis=0)))
    return out


def orchard_errors() -> None:
    from landnav.sim.raw_gnss import RawErrors
    _window_max, orchard_runs = _orchard_tools()
    print("| simulated errors | worst row: loose forward / tight forward (m) | loose smoothed / tight smoothed (m) "
          "| RMS(z) N / E: tight forward | tight smoothed |")
    print("|---|---|---|---|---|")
    white = RawErrors(iono_miss=0.0, trop_miss=0.0, multipath_m=(0.0, 0.0))
    for name, errors, told in (("all (the defaults)", RawErrors(), False),
                               ("no missed ionosphere", RawErrors(iono_miss=0.0), False),
                               ("no missed atmosphere", RawErrors(iono_miss=0.0, trop_miss=0.0), False),
                               ("white noise only", white, False),
                               ("white noise only, the filter told its variances", white, True)):
        s, scenes, _sats, loose, tc, _gnss = orchard_runs(errors, told=told)
        w = [_window_max(p, s, scenes).max() for p in (loose.forward, tc.forward, loose.smoothed, tc.smoothed)]
        z = _rms_z(tc, s)
        print(f"| {name} | {w[0]:.2f} / {w[1]:.2f} | {w[2]:.2f} / {w[3]:.2f} | {z[0]} | {z[1]} |")


def orchard_biases() -> None:
    _window_max, orchard_runs = _orchard_tools()
    print("| raw GNSS seed | satellite biases | worst row: tight forward (m) | tight smoothed (m) "
          "| RMS(z) N / E: tight forward | tight smoothed | engine (s) |")
    print("|---|---|---|---|---|---|---|")
    pooled: dict[bool, list] = {False: [], True: []}
    for seed in (1, 2, 3):
        for biases in (False, True):
            s, scenes, _sats, _loose, tc, _gnss = orchard_runs(seed=seed, biases=biases)
            w = [_window_max(p, s, scenes).max() for p in (tc.forward, tc.smoothed)]
            zf, zs = _rms_z_values(tc, s)
            pooled[biases].append([*zf, *zs])
            print(f"| {seed} | {'states' if biases else 'white'} | {w[0]:.2f} | {w[1]:.2f} | "
                  f"{zf[0]:.2f} / {zf[1]:.2f} | {zs[0]:.2f} / {zs[1]:.2f} | "
                  f"{tc.timing_s['total_s']:.2f} |")
    for biases, rows in pooled.items():
        r = np.sqrt(np.mean(np.square(rows), axis=0))
        print(f"pooled RMS(z), {'states' if biases else 'white'}: forward {r[0]:.2f} / {r[1]:.2f}, "
              f"smoothed {r[2]:.2f} / {r[3]:.2f}")


if __name__ == "__main__":
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("part", choices=("city", "orchard", "orchard-errors", "orchard-biases"))
    a = ap.parse_args()
    {"city": city, "orchard": orchard, "orchard-errors": orchard_errors, "orchard-biases": orchard_biases}[a.part]()
