"""The updates table and its gates: updates.csv written without pandas is what pandas writes,
and the chi-square gates from closed forms equal the published quantiles and scipy's."""

import io

import numpy as np
import pandas as pd
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import chdtri

from landnav.processing.states import INNOVATION_UNITS, UPDATE_KINDS, chi2_gates, chi2_quantile
from landnav.processing.updates import Updates


def _updates(rng: np.random.Generator, n: int) -> Updates:
    dim = rng.integers(1, 4, n)
    inn = rng.normal(0, 1, (n, 3)) * 10.0 ** rng.integers(-9, 7, (n, 3))
    inn[:, 1][dim < 2] = np.nan
    inn[:, 2][dim < 3] = np.nan
    nis = rng.exponential(3, n)
    nis[:3] = [0.0, -0.0, np.inf][:min(3, n)]
    t = 345600.0 + np.cumsum(rng.choice([0.005, 0.2, 1.0, 1e-9], n))
    return Updates(t, rng.choice(UPDATE_KINDS, n), dim, inn[:, 0], inn[:, 1], inn[:, 2], nis,
                   np.sqrt(np.abs(nis) / dim), rng.random(n) < 0.9, rng.random(n) < 0.05)


@settings(max_examples=25, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(0, 400), st.integers(1, 97))
def test_updates_csv_is_what_pandas_writes(tmp_path_factory, seed, n, block):
    u = _updates(np.random.default_rng(seed), n)
    path = tmp_path_factory.mktemp("u") / "updates.csv"
    u.write_csv(path, block)
    f = u.frame()
    f["innovation_unit"] = f["kind"].map(INNOVATION_UNITS)
    want = io.StringIO()
    f.to_csv(want, index=False, float_format="%.12g")
    assert path.read_text() == want.getvalue()
    back = Updates.from_frame(pd.read_csv(path))
    assert len(back) == n and np.array_equal(back.kind, u.kind) and np.array_equal(back.accepted, u.accepted)
    assert np.allclose(back.nis, u.nis, rtol=1e-11, equal_nan=True)


def test_selecting_rows_and_kinds():
    u = _updates(np.random.default_rng(1), 200)
    g = u[u.kind == u.kind[5]]
    assert len(g) == int((u.kind == u.kind[5]).sum()) and set(g.kind) == {u.kind[5]}
    assert u.kinds()[0] == u.kind[0] and sorted(u.kinds()) == sorted(set(u.kind))
    assert u.equals(u[np.arange(len(u))]) and not u.equals(u[::-1])


# upper critical values of the chi-square distribution as tables print them (NIST/SEMATECH
# e-Handbook of Statistical Methods, 1.3.6.7.4), three decimals
PUBLISHED = {(1, 0.95): 3.841, (2, 0.95): 5.991, (3, 0.95): 7.815,
             (1, 0.99): 6.635, (2, 0.99): 9.210, (3, 0.99): 11.345,
             (1, 0.999): 10.828, (2, 0.999): 13.816, (3, 0.999): 16.266}


@pytest.mark.parametrize("dof,p", sorted(PUBLISHED))
def test_chi2_quantiles_equal_the_published_table(dof, p):
    assert chi2_quantile(dof, p) == pytest.approx(PUBLISHED[dof, p], abs=5.1e-4)


@pytest.mark.parametrize("p", [0.01, 0.1, 0.5, 0.9, 0.99, 0.9999, 1 - 1e-9, 1 - 1e-12, 1 - 1e-15])
def test_chi2_quantiles_equal_scipy(p):
    for dof in (1, 2, 3):
        assert chi2_quantile(dof, p) == pytest.approx(float(chdtri(dof, 1 - p)), rel=1e-12)
    assert chi2_gates(p)[1:] == [chi2_quantile(m, p) for m in (1, 2, 3)]


def test_chi2_refuses_what_it_does_not_cover():
    assert chi2_gates(1.0) == [np.inf] * 4
    for dof, p in ((4, 0.9), (1, 0.0), (2, 1.0)):
        with pytest.raises(ValueError):
            chi2_quantile(dof, p)
