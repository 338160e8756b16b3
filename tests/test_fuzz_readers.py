"""Every reader on damaged files (cut, flipped bytes, lines doubled, dropped or swapped,
NaN/inf/huge/empty fields, BOM and CRLF, binary garbage, a log twice): a result with counted
warnings or an InputError, never another exception. The long run: scripts/fuzz_readers.py."""

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from fuzz_readers import MUTATIONS, attempt, mutate, readers, seeds

READERS = readers()


@pytest.fixture(scope="module")
def valid(tmp_path_factory):
    return seeds(tmp_path_factory.mktemp("fuzz_seeds"))


@pytest.mark.parametrize("name", sorted(READERS))
def test_reader_survives_damage(name, valid, tmp_path_factory):
    suffix, read = READERS[name]
    folder = tmp_path_factory.mktemp(f"fuzz_{name}")
    assert attempt(read, folder.parent / "x") == "input_error"      # a missing file

    @settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
    @given(kinds=st.lists(st.sampled_from(MUTATIONS), min_size=1, max_size=3), seed=st.integers(0, 2 ** 32 - 1))
    def damaged(kinds, seed):
        rng = np.random.default_rng(seed)
        data = valid[name]
        for k in kinds:
            data = mutate(data, k, rng)
        p = folder / f"damaged{suffix}"
        p.write_bytes(data)
        attempt(read, p)

    damaged()
