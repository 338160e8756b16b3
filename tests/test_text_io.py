"""The core's text tables (landnav_core::text) against Python's own formatting and parsing: every
%.Nf, %.Ne and %.Ng digit as Python's % writes it, a CSV's labels and empty NaNs, the shortest format reading back bit for bit,
the parsed values and line numbers those of float() line by line."""

import os

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from landnav import _core
from landnav.errors import InputError
from landnav.io.table import SHORTEST, read_table, write_table

finite = st.floats(allow_nan=False, allow_infinity=False)


@settings(max_examples=300, deadline=None)
@given(st.lists(finite, min_size=1, max_size=50), st.sampled_from(["%.9f", "%.16e", "%.6f", "%.12f", "%.0f", "%.3e",
                                                                       "%.12g", "%.1g", "%.3g", "%.17g"]))
def test_format_equals_pythons_percent(values, fmt):
    got = _core.format_table([np.array(values)[:, None]], [(fmt[-1], int(fmt[2:-1]))]).decode()
    assert got == "".join((fmt + "\n") % v for v in values)


@settings(max_examples=300, deadline=None)
@given(st.integers(-10**14, 10**14), st.integers(0, 8), st.integers(-4, 4))
def test_general_rounds_exact_ties_as_python(a, j, shift):
    # (10 a + 5) 10^j is an exact tie at %.Ng for N the digits of a (half to even, as C);
    # times a power of two it stays exact and the tie moves; its neighbours are no ties
    v = float((10 * a + 5) * 10**j) * 2.0**shift
    values = [v, np.nextafter(v, -np.inf), np.nextafter(v, np.inf)]
    for digits in range(1, 18):
        got = _core.format_table([np.array(values)[:, None]], [("g", digits)]).decode()
        assert got == "".join(f"%.{digits}g\n" % x for x in values)


def test_labels_separator_and_empty_nan():
    rows = np.array([[1.0, 0.25, np.nan], [0.0, -3.0, 1e-7]])
    got = _core.format_table([rows], [("l", 0), ("g", 12), ("g", 12)], sep=",", nan="", labels=["no", "yes"])
    assert got == b"yes,0.25,\nno,-3,1e-07\n"
    for bad in (2.0, -1.0, 0.5, np.nan):
        with pytest.raises(ValueError, match=r"column 0, row 1: .* not the index of one of the 2 labels"):
            _core.format_table([np.array([[0.0], [bad]])], [("l", 0)], labels=["no", "yes"])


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


@pytest.mark.parametrize("threads", ["1", "2", "3"])
def test_large_tables_in_pieces_equal_float_line_by_line(tmp_path, monkeypatch, threads):
    """Over 1 MB the core parses in pieces on threads, each into its slot of one table; the
    comment and blank lines (a block of them in the middle, where a piece may hold no data)
    close up, and the rows and their lines equal float()'s, file mapped, not read."""
    monkeypatch.setenv("LANDNAV_THREADS", threads)
    rng = np.random.default_rng(5)
    v = rng.standard_normal((40_000, 7)) * 10.0 ** rng.integers(-9, 9, (40_000, 7))
    write_table(tmp_path / "t.txt", [v[:, :1], v[:, 1:]], ["%.9f", SHORTEST], ["head"])
    text = (tmp_path / "t.txt").read_text().splitlines()
    text[20_000:20_000] = ["# a block of comments"] * 30_000 + [""] * 5
    text[1000] += "  # a note"
    (tmp_path / "t.txt").write_text("\n".join(text))            # the last line without its \n
    data, lines = read_table(tmp_path / "t.txt", (7,))
    want = [(k, [float(x) for x in line.split("#")[0].split()]) for k, line in enumerate(text, 1)
            if line.split("#")[0].strip()]
    assert lines.tolist() == [k for k, _ in want]
    np.testing.assert_array_equal(data, np.array([r for _, r in want]))
    # a row of another width in the second half refuses the fast path; the slow one names it
    text[-100] += " 1.5"
    (tmp_path / "t.txt").write_text("\n".join(text))
    with pytest.raises(InputError, match=f"line {len(text) - 99}: expected 7 columns"):
        read_table(tmp_path / "t.txt", (7,))


def test_parse_reads_only_read_only_buffers(tmp_path):
    assert _core.parse_table(memoryview(b"1 2\n3 4\n"), [2])[0].tolist() == [[1, 2], [3, 4]]
    with pytest.raises(ValueError, match="read-only"):
        _core.parse_table(bytearray(b"1 2\n"), [2])     # could change while the core reads it
    (tmp_path / "empty.txt").write_bytes(b"")
    with pytest.raises(InputError, match="file is empty"):
        read_table(tmp_path / "empty.txt", (2,))


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="named pipes are POSIX")
def test_tables_from_a_pipe_are_read_not_mapped(tmp_path):
    """A pipe (a shell's <(...)) cannot be mapped and has no size: it is read to its end."""
    import threading
    fifo = tmp_path / "imu.fifo"
    os.mkfifo(fifo)
    text = "".join(f"{k} 1 2 3 4 5 6\n" for k in range(1000)).encode()

    def feed():
        with open(fifo, "wb") as w:
            w.write(text)
    t = threading.Thread(target=feed)
    t.start()
    data, lines = read_table(fifo, (7,))
    t.join()
    assert data.shape == (1000, 7) and data[-1, 0] == 999 and lines[-1] == 1000


@pytest.mark.parametrize("fmt", ["%.9f", "%10.4f"])          # the core's path; Python's %-formatting
def test_tables_written_in_blocks_equal_the_whole_text(tmp_path, monkeypatch, fmt):
    """write_table formats and writes a few thousand rows at a time; the file is the one text
    Python's % makes of all the rows, with a whole-number column and a 2-D one, and a last
    block shorter than the others."""
    import landnav.io.table as table
    monkeypatch.setattr(table, "BLOCK_VALUES", 4096)              # 1024 rows a block: 4 blocks and a bit
    rng = np.random.default_rng(7)
    n = 4 * 1024 + 17
    week = np.full(n, 2300.0)
    v = rng.standard_normal((n, 3)) * 1e3
    write_table(tmp_path / "t.txt", [week, v], ["%d", fmt], ["head"])
    want = "# head\n" + "".join(f"%d {fmt} {fmt} {fmt}\n" % (w, *r) for w, r in zip(week, v))
    assert (tmp_path / "t.txt").read_text() == want
    write_table(tmp_path / "e.txt", [v[:0]], [fmt])                 # no rows: the header alone
    assert (tmp_path / "e.txt").read_text() == ""
