"""cssrlib, the test-only oracle: skip where it is not installed (a user's clone), fail in CI
(``LANDNAV_REQUIRE_ORACLES``), and its broadcast records' fields under landnav's names."""

import os

import numpy as np
import pytest


def require_cssrlib() -> None:
    try:
        import cssrlib.ephemeris  # noqa: F401
        import cssrlib.rawnav  # noqa: F401
    except ImportError:
        if os.environ.get("LANDNAV_REQUIRE_ORACLES"):
            raise
        pytest.skip("cssrlib (the test-only oracle) is not installed: pip install --no-deps cssrlib bitstruct crccheck")


def kepler_fields(e) -> dict[str, float]:
    """A cssrlib Eph's elements by landnav's Ephemerides names (group delays and health apart:
    their meaning differs by system)."""
    return {"sqrt_a": np.sqrt(e.A), "e": e.e, "m0": e.M0, "delta_n": e.deln, "omega0": e.OMG0, "i0": e.i0,
            "omega": e.omg, "omega_dot": e.OMGd, "idot": e.idot, "cuc": e.cuc, "cus": e.cus, "crc": e.crc,
            "crs": e.crs, "cic": e.cic, "cis": e.cis, "af0": e.af0, "af1": e.af1, "af2": e.af2, "week": e.week}


def assert_same_record(ours, k: int, theirs: dict[str, float]) -> None:
    for name, v in theirs.items():
        assert getattr(ours, name)[k] == pytest.approx(v, rel=1e-12, abs=1e-15), name
