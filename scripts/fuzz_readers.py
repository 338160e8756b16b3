"""The long run of tests/test_fuzz_readers.py: damaged files through every reader.

    python scripts/fuzz_readers.py [--files 14000] [--seed 1]

Each file is a valid one with one to three random damages (see tests/fuzz_readers.py); prints,
per reader, how many were read (with warnings) and how many refused with InputError, and the
seconds taken. Any other exception stops the run with the damaged file kept for a test."""

from __future__ import annotations

import argparse
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests"))

from fuzz_readers import MUTATIONS, attempt, mutate, readers, seeds  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--files", type=int, default=14000)
    ap.add_argument("--seed", type=int, default=1)
    a = ap.parse_args()
    rng = np.random.default_rng(a.seed)
    work = Path(tempfile.mkdtemp(prefix="landnav_fuzz_"))
    valid = seeds(work / "seeds")
    table = readers()
    names = sorted(table)
    counts = {n: {"ok": 0, "input_error": 0} for n in names}
    t0 = time.perf_counter()
    for i in range(a.files):
        name = names[i % len(names)]
        suffix, read = table[name]
        data = valid[name]
        for k in rng.choice(MUTATIONS, int(rng.integers(1, 4))):
            data = mutate(data, str(k), rng)
        p = work / f"{name}{suffix}"
        p.write_bytes(data)
        try:
            counts[name][attempt(read, p)] += 1
        except Exception:
            keep = work / f"defect_{i}_{name}{suffix}"
            p.rename(keep)
            print(f"{name}: an exception other than InputError on {keep}", file=sys.stderr)
            raise
    dt = time.perf_counter() - t0
    for n in names:
        print(f"{n:12s} read {counts[n]['ok']:5d}, refused (InputError) {counts[n]['input_error']:5d}")
    print(f"{a.files} damaged files, 0 other exceptions, {dt:.1f} s")


if __name__ == "__main__":
    main()
