"""The core's text tables (landnav_core::text) against Python's own formatting and parsing: every
%.Nf and %.Ne digit as Python's % writes it, the shortest format reading back bit for bit,
the parsed values and line numbers those of float() line by line."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from landnav import _core
from landnav.errors import InputError
from landnav.io.table import SHORTEST, read_table, write_table

finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=1, max_size=50), st.sampled_from(["%.9f", "%.16e", "%.6f", "%.12f", "%.0f", "%.3e"]))
def test_format_equals_pythons_percent(values, fmt):
    got = _core.format_table([np.array(values)[:, None]], [(fmt[-1], int(fmt[2:-1]))]).decode()
    assert got == "".join((fmt + "\n") % v for v in values)


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=1, max_size=50))
def test_shortest_reads_back_bit_for_bit(values):
    text = _core.format_table([np.array(values)[:, None]], [("r", 0)])
    back, lines = _core.parse_table(text, [1])
    assert back[:, 0].tolist() == [v + 0.0 for v in values]     # -0.0 == 0.0 as floats; the bits below
    assert np.array_equal(back[:, 0].view(np.int64), np.array(values).view(np.int64))
    assert lines.tolist() == list(range(1, len(values) + 1))


def test_parse_equals_float_line_by_line(tmp_path):
    rng = np.random.default_rng(3)
    v = rng.standard_normal((2000, 7)) * 10.0 ** rng.integers(-9, 9, (2000, 7))
    write_table(tmp_path / "t.txt", [v[:, :1], v[:, 1:]], ["%.9f", SHORTEST], ["head"])
    text = (tmp_path / "t.txt").read_text().splitlines()
    text.insert(500, "")
    text.insert(900, "# a comment inside")
    text[1200] += "   # and one at a line's end"
    (tmp_path / "t.txt").write_text("\r\n".join(text) + "\r\n")
    data, lines = read_table(tmp_path / "t.txt", (7,))
    want = [(k, [float(x) for x in line.split("#")[0].split()]) for k, line in enumerate(text, 1)
            if line.split("#")[0].strip()]
    assert lines.tolist() == [k for k, _ in want]
    np.testing.assert_array_equal(data, np.array([r for _, r in want]))
    np.testing.assert_array_equal(data[:, 1:], v[:, 1:])             # the shortest digits: bit for bit


def test_bad_tables_still_name_their_line(tmp_path):
    p = tmp_path / "bad.txt"
    p.write_text("1 2 3 4 5 6 7\n1 2 3 4 5 6 x\n")
    with pytest.raises(InputError, match=r"line 2: column 7: 'x' is not a number"):
        read_table(p, (7,))
    p.write_text("1 2 3 4 5 6 7\n1 2 3 4 5 6 inf\n")
    with pytest.raises(InputError, match=r"line 2: column 7: 'inf' is not a finite number"):
        read_table(p, (7,))
    p.write_text("# only a comment\n\n")
    with pytest.raises(InputError, match="no data lines"):
        read_table(p, (7,))
