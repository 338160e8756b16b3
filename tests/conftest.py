import numpy as np
import pytest

from landnav import sim


@pytest.fixture(scope="session")
def city_perfect():
    """The 20-minute city drive, perfect sensors at 200 Hz."""
    return sim.simulate("city", "perfect", seed=1)


@pytest.fixture(scope="session")
def straight_perfect():
    return sim.simulate("straight", "perfect", seed=1)


@pytest.fixture
def rng():
    return np.random.default_rng(12345)


SHARED_DATA = __import__("pathlib").Path(__file__).resolve().parents[1].parent / "shared" / "data"


@pytest.fixture(scope="session")
def shared_data():
    """``../shared/data``, the real recorded drives: absent in a user's clone (skip, with the
    reason), required in CI (``CI`` set: fail)."""
    import os
    if not SHARED_DATA.is_dir():
        if os.environ.get("CI"):
            pytest.fail(f"CI is set but the real drives are missing: {SHARED_DATA}")
        pytest.skip(f"the real recorded drives are not here ({SHARED_DATA}): a clone without ../shared/data")
    return SHARED_DATA
