//! Whitespace-separated numeric tables in memory: the KF-GINS text layouts (IMU, GNSS, nav,
//! std, imu_err). Bytes in, numbers out, and back; Python reads and writes the files, this
//! module never touches one.
//!
//! Parsing is strict and all-or-nothing: `None` for anything but a clean table (a token that
//! is not a number, a non-finite value, a row of another width, no data), and the caller's
//! slow path then names the line. Formatting writes exactly what C's `printf` (and Python's
//! `%`) writes for `%.Nf`, `%.Ne` and `%.Ng`: Rust's float formatting rounds the exact binary
//! value half to even as they do; only the exponent is written C's way (`e-05`, not `e-5`).

use crate::columns::Column;
use std::fmt::Write;

/// A column's format: `Fixed(n)` is printf's `%.nf`, `Exp(n)` its `%.ne`; `Shortest` the
/// fewest significant digits that read back to the same double (the `zmij` crate, the same
/// digits as `ryu` at 0.7x its time here: plain below 1e16 and from 1e-5, e-notation beyond,
/// `2.5e-7`, `1e+16`): bit-exact round trips at a seventh of `%.16e`'s cost.
/// `General(n)` is printf's `%.ng`; `Label` writes the layout's label whose index the value
/// is (a CSV's names and flags, from small integer codes).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Spec {
    Fixed(usize),
    Exp(usize),
    General(usize),
    Shortest,
    Label,
}

/// What goes between the columns, what a NaN is written as, and the labels of `Spec::Label`
/// columns: KF-GINS text is `' '`, `"nan"` and none (`Layout::TEXT`); a CSV of pandas's kind
/// is `','` and `""`.
#[derive(Clone, Copy)]
pub struct Layout<'a> {
    pub sep: char,
    pub nan: &'a str,
    pub labels: &'a [String],
}

impl Layout<'_> {
    pub const TEXT: Layout<'static> = Layout {
        sep: ' ',
        nan: "nan",
        labels: &[],
    };

    /// The first value of a `Label` column among `columns` that is not the index of a label
    /// (its column and row), or `None` when all are.
    fn bad_label(&self, columns: &[Column], specs: &[Spec]) -> Option<(usize, usize)> {
        let n = self.labels.len() as f64;
        columns
            .iter()
            .zip(specs)
            .enumerate()
            .filter(|(_, (_, s))| **s == Spec::Label)
            .find_map(|(c, (col, _))| {
                (0..col.len())
                    .find(|&r| {
                        let v = col.get(r);
                        !(v >= 0.0 && v < n && v.fract() == 0.0)
                    })
                    .map(|r| (c, r))
            })
    }
}

/// A parsed table: row-major values, the width, and the 1-based file line of each row.
pub struct Table {
    pub values: Vec<f64>,
    pub width: usize,
    pub lines: Vec<u64>,
}

/// The cores this process may use: its CPU affinity (`taskset`, a container's cpuset) and, on
/// Linux, its cgroup's CPU quota (`docker --cpus`), not the machine's count.
pub fn usable_cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// How many threads the table work uses: the usable cores, at most 8, one for small tables;
/// `LANDNAV_THREADS` caps it (a batch of worker processes sharing the cores sets it, or each
/// worker's threads would contend for the same cores).
fn threads(bytes: usize) -> usize {
    if bytes < 1 << 20 {
        return 1;
    }
    let cores = usable_cores().min(8);
    thread_cap().map_or(cores, |cap| cores.min(cap))
}

/// `LANDNAV_THREADS` as a cap on the text threads: a whole number of at least 1, else none.
pub fn thread_cap() -> Option<usize> {
    std::env::var("LANDNAV_THREADS")
        .ok()
        .and_then(|v| v.parse::<usize>().ok())
        .filter(|&cap| cap >= 1)
}

/// Into how many pieces `n` threads cut `bytes` of work: four a thread (of 256 kB at least),
/// taken one after the other as each thread finishes its last, so that a core that is slow or
/// shared with another process does less of the work instead of holding up the rest.
fn pieces_for(n: usize, bytes: usize) -> usize {
    (4 * n).min(bytes >> 18).max(n)
}

/// `f` of every item on `n` threads, each taking the next item when it is done, the results
/// in the items' order. A panic in `f` is a bug: it propagates.
fn on_threads<T: Send, R: Send>(items: Vec<T>, n: usize, f: impl Fn(T) -> R + Sync) -> Vec<R> {
    use std::sync::atomic::{AtomicUsize, Ordering};
    use std::sync::Mutex;
    let queue: Vec<Mutex<Option<T>>> = items.into_iter().map(|t| Mutex::new(Some(t))).collect();
    let next = AtomicUsize::new(0);
    let mut done: Vec<(usize, R)> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..n.min(queue.len()))
            .map(|_| {
                s.spawn(|| {
                    let mut out = Vec::new();
                    loop {
                        let k = next.fetch_add(1, Ordering::Relaxed);
                        let Some(slot) = queue.get(k) else { break };
                        if let Ok(Some(item)) = slot.lock().map(|mut g| g.take()) {
                            out.push((k, f(item)));
                        }
                    }
                    out
                })
            })
            .collect();
        handles
            .into_iter()
            .flat_map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
            .collect()
    });
    done.sort_by_key(|(k, _)| *k);
    done.into_iter().map(|(_, r)| r).collect()
}

/// How the numbers of a line are separated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Sep {
    /// Any run of blanks; `#` starts a comment (the KF-GINS text layouts).
    Whitespace,
    /// One delimiter byte between fields, blanks around it allowed; no comments, no empty
    /// fields (a CSV's body).
    Byte(u8),
}

/// Parse a table whose width is one of `widths`. Lines may end in `\n` or `\r\n`; `#` starts
/// a comment; blank lines are skipped. Large inputs are parsed in pieces cut at line ends, on
/// as many threads as there are cores.
pub fn parse(raw: &[u8], widths: &[usize]) -> Option<Table> {
    parse_sep(raw, widths, Sep::Whitespace)
}

/// [`parse`] with the fields separated as `sep` says.
pub fn parse_sep(raw: &[u8], widths: &[usize], sep: Sep) -> Option<Table> {
    let n = threads(raw.len());
    if n == 1 {
        return parse_piece(raw, widths, sep);
    }
    let mut cuts = vec![0usize];
    let parts = pieces_for(n, raw.len());
    for k in 1..parts {
        let at = (raw.len() * k / parts).max(*cuts.last().unwrap());
        let end = memchr::memchr(b'\n', &raw[at..]).map_or(raw.len(), |i| at + i + 1);
        cuts.push(end);
    }
    cuts.push(raw.len());
    let pieces: Vec<&[u8]> = cuts.windows(2).map(|w| &raw[w[0]..w[1]]).collect();
    let width = first_width(raw, widths, sep)?;
    // Each piece writes its rows into its own slot of one table sized for a row per line (no
    // per-thread tables merged by copying, which cost more than the second thread saved); the
    // slots are closed up afterwards over the comment and blank lines' rows.
    let newlines = on_threads(pieces.clone(), n, |p| memchr::memchr_iter(b'\n', p).count());
    let slot_rows: Vec<usize> = newlines.iter().map(|c| c + 1).collect();
    let total: usize = slot_rows.iter().sum();
    let mut values = vec![0.0; total * width];
    let mut lines = vec![0u64; total];
    let mut work = Vec::with_capacity(pieces.len());
    let (mut v_rest, mut l_rest) = (&mut values[..], &mut lines[..]);
    let mut first_line = 0u64;
    for (k, p) in pieces.iter().enumerate() {
        let (v, vr) = std::mem::take(&mut v_rest).split_at_mut(slot_rows[k] * width);
        let (l, lr) = std::mem::take(&mut l_rest).split_at_mut(slot_rows[k]);
        (v_rest, l_rest) = (vr, lr);
        work.push((*p, first_line, v, l));
        first_line += newlines[k] as u64;
    }
    let rows = on_threads(work, n, |(p, f, v, l)| parse_into(p, width, f, sep, v, l));
    let mut at = 0;
    let mut slot = 0;
    for (r, size) in rows.into_iter().zip(&slot_rows) {
        let r = r?; // a bad line: the slow path names it
        if slot != at {
            values.copy_within(slot * width..(slot + r) * width, at * width);
            lines.copy_within(slot..slot + r, at);
        }
        at += r;
        slot += size;
    }
    values.truncate(at * width);
    lines.truncate(at);
    Some(Table {
        values,
        width,
        lines,
    })
}

/// The lines of `raw` as `raw.split(|&b| b == b'\n')` cuts them (an empty last one after a
/// final newline), the newlines found by memchr's vectorised search: byte by byte, finding
/// them was a large part of a parse's time (benches/: the hour's IMU read 0.245 -> 0.178 s).
fn lines(raw: &[u8]) -> impl Iterator<Item = &[u8]> {
    let mut start = 0;
    memchr::memchr_iter(b'\n', raw)
        .map(Some)
        .chain(std::iter::once(None))
        .map(move |newline| {
            let end = newline.unwrap_or(raw.len());
            let line = &raw[start..end];
            start = end + 1;
            line
        })
}

/// The width of the first data line, if it is one of `widths`.
fn first_width(raw: &[u8], widths: &[usize], sep: Sep) -> Option<usize> {
    let mut buf = Vec::new();
    for line in lines(raw) {
        scan(line, sep, &mut buf)?;
        if !buf.is_empty() {
            return widths.contains(&buf.len()).then_some(buf.len());
        }
    }
    None
}

fn scan(line: &[u8], sep: Sep, values: &mut Vec<f64>) -> Option<()> {
    match sep {
        Sep::Whitespace => scan_blank_separated(line, values),
        Sep::Byte(d) => scan_delimited(line, d, values),
    }
}

/// The rows of `raw` (lines from `first_line` + 1 on) into `values` and `lines`, which have
/// room for a row per line; `None` for a bad line or a row not `width` wide.
fn parse_into(
    raw: &[u8],
    width: usize,
    first_line: u64,
    sep: Sep,
    values: &mut [f64],
    lines: &mut [u64],
) -> Option<usize> {
    let mut rows = 0;
    each_row(raw, width, first_line, sep, |row, line| {
        values[rows * width..(rows + 1) * width].copy_from_slice(row);
        lines[rows] = line;
        rows += 1;
    })?;
    Some(rows)
}

/// One thread's whole table: the width that of the first data line.
fn parse_piece(raw: &[u8], widths: &[usize], sep: Sep) -> Option<Table> {
    let width = first_width(raw, widths, sep)?;
    let mut values = Vec::with_capacity(raw.len() / 12);
    let mut lines = Vec::new();
    each_row(raw, width, 0, sep, |row, line| {
        values.extend_from_slice(row);
        lines.push(line);
    })?;
    Some(Table {
        values,
        width,
        lines,
    })
}

/// `emit(row, line)` for each data line of `raw` (1-based lines counted from `first_line`),
/// comments and blank lines skipped; `None` for a bad line or a row not `width` wide.
fn each_row(
    raw: &[u8],
    width: usize,
    first_line: u64,
    sep: Sep,
    mut emit: impl FnMut(&[f64], u64),
) -> Option<()> {
    let mut row = Vec::with_capacity(2 * width);
    for (k, line) in lines(raw).enumerate() {
        row.clear();
        scan(line, sep, &mut row)?;
        if row.is_empty() {
            continue;
        }
        if row.len() != width {
            return None;
        }
        emit(&row, first_line + k as u64 + 1);
    }
    Some(())
}

/// One pass over a line: blanks skipped, each number parsed where it starts (fast-float2, the
/// same grammar as str::parse); a number must end at a blank, a comment or the line's end.
fn scan_blank_separated(line: &[u8], values: &mut Vec<f64>) -> Option<()> {
    let mut i = 0;
    while i < line.len() {
        let c = line[i];
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == b'#' {
            break;
        }
        let (v, used) = fast_float2::parse_partial::<f64, _>(&line[i..]).ok()?;
        i += used;
        if !v.is_finite() || (i < line.len() && !line[i].is_ascii_whitespace() && line[i] != b'#') {
            return None;
        }
        values.push(v);
    }
    Some(())
}

/// A delimited line: number, delimiter, number, ...; blanks around a field allowed; an empty
/// field (two delimiters, a trailing one) or anything else refuses the table.
fn scan_delimited(line: &[u8], d: u8, values: &mut Vec<f64>) -> Option<()> {
    let skip = |mut i: usize| {
        while i < line.len() && line[i] != d && line[i].is_ascii_whitespace() {
            i += 1;
        }
        i
    };
    let mut i = skip(0);
    if i == line.len() {
        return Some(()); // a blank line
    }
    loop {
        let (v, used) = fast_float2::parse_partial::<f64, _>(&line[i..]).ok()?;
        if !v.is_finite() {
            return None;
        }
        values.push(v);
        i = skip(i + used);
        if i == line.len() {
            return Some(());
        }
        if line[i] != d {
            return None;
        }
        i = skip(i + 1);
    }
}

fn push_value(out: &mut String, x: f64, spec: Spec, layout: &Layout) {
    if spec == Spec::Label {
        out.push_str(&layout.labels[x as usize]); // checked by format_pieces
        return;
    }
    if x.is_nan() {
        out.push_str(layout.nan);
        return;
    }
    if x.is_infinite() {
        out.push_str(if x > 0.0 { "inf" } else { "-inf" });
        return;
    }
    match spec {
        Spec::Fixed(p) => {
            if !fixed_fast(out, x, p) {
                let _ = write!(out, "{x:.p$}");
            }
        }
        Spec::Exp(p) => {
            let start = out.len();
            let _ = write!(out, "{x:.p$e}");
            c_exponent(out, start);
        }
        Spec::General(p) => push_general(out, x, p.max(1)),
        Spec::Shortest => {
            let mut b = zmij::Buffer::new();
            out.push_str(b.format_finite(x));
        }
        Spec::Label => unreachable!("written above"),
    }
}

/// `%.pg` of a finite `x`: its `p` significant digits, rounded once, in fixed notation when
/// their exponent X is in -4..p, else in e-notation; trailing zeros of the fraction and a bare
/// point dropped (C's rule, and Python's).
fn push_general(out: &mut String, x: f64, p: usize) {
    let mut b = itoa::Buffer::new();
    if let Some((r, exp)) = general_fast(x.abs(), p) {
        place_general(out, x.is_sign_negative(), b.format(r), exp, p);
        return;
    }
    // the exact digits from `%.{p-1}e`; fixed notation from the same digits is what
    // `%.{p-1-X}f` writes: both round at the same place, and where the rounding carried into a
    // new leading digit (9.99..95 to 10) the coarser place rounds to the same power of ten
    let e = format!("{:.prec$e}", x.abs(), prec = p - 1);
    let (m, exp) = e.split_once('e').expect("an exponent");
    let digits: String = m.chars().filter(char::is_ascii_digit).collect();
    place_general(
        out,
        x.is_sign_negative(),
        &digits,
        exp.parse().expect("an integer"),
        p,
    );
}

/// The `p` significant digits of `a` > 0 as an integer and their exponent, by one scaling
/// with an exact power of ten (one rounding error, at most `s 2^-53`) where the scaled value
/// is provably farther than that from a rounding boundary; `None` near one (or for zero, or
/// exponents a power table of 10^22 does not reach), where the exact formatter decides.
fn general_fast(a: f64, p: usize) -> Option<(u64, i32)> {
    const P10: [f64; 23] = [
        1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15, 1e16,
        1e17, 1e18, 1e19, 1e20, 1e21, 1e22,
    ];
    if !(1..=15).contains(&p) || a == 0.0 {
        return None;
    }
    let scaled = |k: i32| -> Option<f64> {
        let t = *P10.get(k.unsigned_abs() as usize)?;
        Some(if k >= 0 { a * t } else { a / t })
    };
    let mut exp = a.log10().floor() as i32;
    let mut s = scaled(p as i32 - 1 - exp)?;
    // log10 may be one off beside a power of ten
    if s < P10[p - 1] {
        exp -= 1;
        s = scaled(p as i32 - 1 - exp)?;
    } else if s >= P10[p] {
        exp += 1;
        s = scaled(p as i32 - 1 - exp)?;
    }
    let r = s.round();
    if ((s - r).abs() - 0.5).abs() <= s * f64::EPSILON * 2.0 || r < P10[p - 1] {
        return None;
    }
    // a carry into a new digit (9.99..96 to 10.0..0) is the next power of ten
    Some(if r >= P10[p] {
        (r as u64 / 10, exp + 1)
    } else {
        (r as u64, exp)
    })
}

/// `digits` (p of them, the first not 0 unless all are) with exponent `exp`, as `%.pg` places
/// them.
fn place_general(out: &mut String, negative: bool, digits: &str, exp: i32, p: usize) {
    if negative {
        out.push('-');
    }
    let digits = if digits.bytes().all(|d| d == b'0') {
        "0"
    } else {
        digits
    };
    let frac_end = |d: &str| d.trim_end_matches('0').len();
    if exp < -4 || exp >= p as i32 {
        out.push_str(&digits[..1]);
        let rest = &digits[1..frac_end(digits).max(1)];
        if !rest.is_empty() {
            out.push('.');
            out.push_str(rest);
        }
        let _ = write!(out, "e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs());
    } else if exp >= 0 {
        let int = (exp as usize + 1).min(digits.len());
        out.push_str(&digits[..int]);
        out.extend(std::iter::repeat_n('0', exp as usize + 1 - int));
        let frac = &digits[int..frac_end(digits).max(int)];
        if !frac.is_empty() {
            out.push('.');
            out.push_str(frac);
        }
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', (-exp - 1) as usize));
        out.push_str(&digits[..frac_end(digits)]);
    }
}

const POW10: [f64; 16] = [
    1e0, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8, 1e9, 1e10, 1e11, 1e12, 1e13, 1e14, 1e15,
];

/// `%.pf` by integer arithmetic where that is provably the correctly rounded result: `x 10^p`
/// carries one rounding error (10^p is exact), at most `|s| 2^-52` here; when the scaled value
/// is farther than that from a rounding boundary, rounding it gives the digits the exact value
/// would. Near a boundary (or beyond 2^53) it declines and the exact formatter writes them.
fn fixed_fast(out: &mut String, x: f64, p: usize) -> bool {
    if p >= POW10.len() {
        return false;
    }
    let s = x.abs() * POW10[p];
    if s >= 9.0e15 {
        return false;
    }
    let r = s.round();
    let margin = s * f64::EPSILON * 2.0 + f64::MIN_POSITIVE;
    if ((s - r).abs() - 0.5).abs() <= margin {
        return false;
    }
    if x.is_sign_negative() {
        out.push('-');
    }
    // the digits of round(x 10^p) once (itoa: constant divisors, not write!'s machinery), the
    // point put p digits from the end
    let mut b = itoa::Buffer::new();
    let digits = b.format(r as u64); // exact: r < 2^53
    if p == 0 {
        out.push_str(digits);
    } else if digits.len() > p {
        let (int, frac) = digits.split_at(digits.len() - p);
        out.push_str(int);
        out.push('.');
        out.push_str(frac);
    } else {
        out.push_str("0.");
        out.extend(std::iter::repeat_n('0', p - digits.len()));
        out.push_str(digits);
    }
    true
}

/// Rust writes e-5 and e5; C writes e-05 and e+05.
fn c_exponent(out: &mut String, start: usize) {
    let e = start + out[start..].find('e').unwrap_or(out.len() - start);
    let exp: i32 = out[e + 1..].parse().unwrap_or(0);
    out.truncate(e);
    let _ = write!(out, "e{}{:02}", if exp < 0 { '-' } else { '+' }, exp.abs());
}

/// Rows of `values` (row-major, `specs.len()` columns), one line each, columns separated by
/// one space, each line ended by `\n`; large tables in pieces on every core.
pub fn format(values: &[f64], specs: &[Spec]) -> String {
    let w = specs.len();
    let cols: Vec<Column> = (0..w).filter_map(|c| Column::new(values, w, c)).collect();
    format_pieces(&cols, specs, &Layout::TEXT)
        .expect("no Label column: a text table has no labels")
        .concat()
}

/// The table of `columns` (one spec each, of equal length) as text in consecutive pieces, one
/// per thread: a caller that copies them into its own buffer (a Python bytes object) saves the
/// join's copy of the whole text. `Err((column, row))`: the first value of a `Label` column
/// that is not the index of one of the layout's labels (nothing written).
pub fn format_pieces(
    columns: &[Column],
    specs: &[Spec],
    layout: &Layout,
) -> Result<Vec<String>, (usize, usize)> {
    let rows = columns.first().map_or(0, |c| c.len());
    assert!(
        columns.len() == specs.len() && columns.iter().all(|c| c.len() == rows),
        "one spec per column, the columns of one length"
    );
    if let Some(bad) = layout.bad_label(columns, specs) {
        return Err(bad);
    }
    let n = threads(rows * columns.len() * 8);
    if n == 1 {
        return Ok(vec![format_rows(columns, specs, layout, 0, rows)]);
    }
    let per = rows.div_ceil(pieces_for(n, rows * columns.len() * 8));
    let ranges: Vec<(usize, usize)> = (0..rows.div_ceil(per))
        .map(|k| (k * per, ((k + 1) * per).min(rows)))
        .collect();
    Ok(on_threads(ranges, n, |(a, b)| {
        format_rows(columns, specs, layout, a, b)
    }))
}

/// Rows `a..b` of the table.
fn format_rows(columns: &[Column], specs: &[Spec], layout: &Layout, a: usize, b: usize) -> String {
    let mut out = String::with_capacity((b - a) * specs.len() * 20);
    for r in a..b {
        for (c, (col, &spec)) in columns.iter().zip(specs).enumerate() {
            if c > 0 {
                out.push(layout.sep);
            }
            push_value(&mut out, col.get(r), spec, layout);
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn formats_as_printf() {
        let specs = [Spec::Fixed(9), Spec::Exp(16), Spec::Fixed(2), Spec::Exp(3)];
        let s = format(
            &[
                345600.005,
                1.25e-5,
                0.125,
                -0.0,
                2.5,
                f64::NAN,
                -f64::INFINITY,
                1e300,
            ],
            &specs,
        );
        assert_eq!(
            s,
            "345600.005000000 1.2500000000000001e-05 0.12 -0.000e+00\n\
             2.500000000 nan -inf 1.000e+300\n"
        );
    }

    #[test]
    fn general_and_labels_as_python_writes_them() {
        // the expected text is Python's f"{v:.12g}" (C's %.12g): ties to even (1234567890125),
        // carries into a new digit (9.9999999999995), the edges of fixed notation (1e-4, 1e-5,
        // 12 and 13 integer digits), subnormals and the largest double
        let vals = [
            0.0,
            -0.0,
            1.0,
            0.1,
            0.0001,
            1e-05,
            -0.000123456789012345,
            123456789012.0,
            1234567890123.0,
            9.9999999999995,
            99999999999.95,
            1e-300,
            5e-324,
            f64::MAX,
            345601.2,
            -2.5,
            1234567890125.0,
            0.5,
            1e+16,
            3.0,
        ];
        let s = format(&vals, &[Spec::General(12); 20]);
        assert_eq!(
            s,
            "0 -0 1 0.1 0.0001 1e-05 -0.000123456789012 123456789012 1.23456789012e+12 10 \
             99999999999.9 1e-300 4.94065645841e-324 1.79769313486e+308 345601.2 -2.5 \
             1.23456789012e+12 0.5 1e+16 3\n"
        );
        let s = format(
            &[2.5, 0.000125, 1234.5, 99950.0, 0.00999951],
            &[Spec::General(3); 5],
        );
        assert_eq!(s, "2.5 0.000125 1.23e+03 1e+05 0.01\n");
        // a CSV: labels by index, NaN empty
        let labels = ["gnss".to_string(), "nhc".to_string()];
        let csv = Layout {
            sep: ',',
            nan: "",
            labels: &labels,
        };
        let flat = [1.0, 0.5, f64::NAN, 0.0, 2.0, 1.0];
        let cols: Vec<Column> = (0..3).filter_map(|c| Column::new(&flat, 3, c)).collect();
        let specs = [Spec::Label, Spec::General(12), Spec::General(12)];
        assert_eq!(
            format_pieces(&cols, &specs, &csv).unwrap().concat(),
            "nhc,0.5,\ngnss,2,1\n"
        );
        for bad in [2.0, -1.0, 0.5, f64::NAN] {
            let flat = [0.0, bad];
            let col = [Column::new(&flat, 1, 0).unwrap()];
            assert_eq!(
                format_pieces(&col, &[Spec::Label], &csv),
                Err((0, 1)),
                "{bad}"
            );
        }
    }

    #[test]
    fn lines_are_cut_as_split_cuts_them() {
        let mut cases: Vec<Vec<u8>> = [
            &b""[..],
            b"\n",
            b"a",
            b"a\n",
            b"a\nb",
            b"\n\n",
            b"a\r\nb\n\n c",
        ]
        .iter()
        .map(|c| c.to_vec())
        .collect();
        // and bytes at random, a newline one in four (a fixed linear congruential sequence)
        let mut x = 12345u64;
        for len in [1usize, 31, 32, 33, 64, 1000, 5000] {
            cases.push(
                (0..len)
                    .map(|_| {
                        x = x
                            .wrapping_mul(6364136223846793005)
                            .wrapping_add(1442695040888963407);
                        if (x >> 33) % 4 == 0 {
                            b'\n'
                        } else {
                            b'a' + (x >> 40) as u8 % 26
                        }
                    })
                    .collect(),
            );
        }
        for c in &cases {
            let expected: Vec<&[u8]> = c.split(|&b| b == b'\n').collect();
            assert_eq!(
                lines(c).collect::<Vec<_>>(),
                expected,
                "{:?}",
                String::from_utf8_lossy(c)
            );
        }
    }

    #[test]
    fn parses_clean_tables_and_refuses_the_rest() {
        let t = parse(b"# header\n1 2 3\r\n\n4.5e1 -5 6 # note\n", &[3]).unwrap();
        assert_eq!(t.values, vec![1.0, 2.0, 3.0, 45.0, -5.0, 6.0]);
        assert_eq!((t.width, t.lines.clone()), (3, vec![2, 4]));
        assert!(parse(b"1 2 3\n4 5\n", &[3]).is_none());
        assert!(parse(b"1 2 x\n", &[3]).is_none());
        // what str::parse refuses, a prefix parse must not take: the number ends at a separator
        for bad in [
            "1e", "1.5.3", "0x10", "1_0", "1,5", "2x", "infinity", "1e400",
        ] {
            let row = format!("1 2 {bad}\n");
            assert!(parse(row.as_bytes(), &[3]).is_none(), "{bad}");
        }
        let t = parse(b"1 2 3# note\n+4 .5 6.\n", &[3]).unwrap();
        assert_eq!(t.values, vec![1.0, 2.0, 3.0, 4.0, 0.5, 6.0]);
        // delimited: blanks around fields, CRLF, a blank line; empty fields and comments refused
        let c = Sep::Byte(b',');
        let t = parse_sep(b"1, 2 ,3\r\n\n4,5,6\n", &[3], c).unwrap();
        assert_eq!(
            (t.values, t.lines),
            (vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0], vec![1, 3])
        );
        for bad in [
            "1,,3\n",
            "1,2,3,\n",
            ",1,2\n",
            "1,2,3 # c\n",
            "1 2,3\n",
            "1;2;3\n",
            "1,2,nan\n",
        ] {
            assert!(parse_sep(bad.as_bytes(), &[3], c).is_none(), "{bad:?}");
        }
        assert!(parse(b"1 2 nan\n", &[3]).is_none());
        assert!(parse(b"# only\n\n", &[3]).is_none());
        assert!(parse(b"1 2 3 4\n", &[3, 7]).is_none());
        assert!(parse(b"1 2 3\n", &[7, 3]).is_some());
    }

    #[test]
    fn pieces_on_threads_equal_one_pass() {
        // 3 MB: parsed and formatted in pieces; a comment and a blank line inside
        let mut vals = Vec::new();
        let mut x = 0.5_f64;
        for _ in 0..300_000 {
            x = (x * 997.0 + 0.1).fract();
            vals.push(x * 1e3);
        }
        let specs = [Spec::Fixed(6), Spec::Exp(12), Spec::Fixed(3)];
        let s = format(&vals, &specs);
        let cols: Vec<Column> = (0..3).map(|c| Column::new(&vals, 3, c).unwrap()).collect();
        assert_eq!(
            s,
            format_rows(&cols, &specs, &Layout::TEXT, 0, vals.len() / 3)
        );
        // the same table held column by column, one contiguous column after the other
        let by_column: Vec<f64> = (0..3)
            .flat_map(|c| vals.iter().skip(c).step_by(3).copied())
            .collect();
        let cols: Vec<Column> = by_column
            .chunks_exact(vals.len() / 3)
            .map(|c| Column::new(c, 1, 0).unwrap())
            .collect();
        assert_eq!(
            format_pieces(&cols, &specs, &Layout::TEXT)
                .unwrap()
                .concat(),
            s
        );
        let mut text = String::from("# head\n");
        for (k, line) in s.lines().enumerate() {
            text.push_str(line);
            text.push('\n');
            if k == 50_000 {
                text.push_str("# inside\n\n");
            }
        }
        let t = parse(text.as_bytes(), &[3]).unwrap();
        let one = parse_piece(text.as_bytes(), &[3], Sep::Whitespace).unwrap();
        assert_eq!((t.values.len(), t.width), (vals.len(), 3));
        assert_eq!(t.values, one.values);
        assert_eq!(t.lines, one.lines);
        assert_eq!(t.lines[50_001], 50_005);
        let bad = text.replacen("\n", "\n1 2\n", 60_000);
        assert!(parse(bad.as_bytes(), &[3]).is_none());
    }

    #[test]
    fn shortest_reads_back_bit_for_bit() {
        assert_eq!(
            format(&[0.1, 1.0, -2.5e-7, 5e-324], &[Spec::Shortest; 4]),
            "0.1 1.0 -2.5e-7 5e-324\n"
        );
        let mut x = 0.3_f64;
        let vals: Vec<f64> = (0..10_000)
            .map(|_| {
                x = (x * 997.0 + 0.1).fract();
                (x - 0.5) * 10f64.powi((x * 40.0) as i32 - 20)
            })
            .collect();
        let back = parse(format(&vals, &[Spec::Shortest]).as_bytes(), &[1]).unwrap();
        assert_eq!(back.values, vals);
    }

    #[test]
    fn fixed_fast_path_equals_the_exact_formatter() {
        let mut x = 0.1234_f64;
        for k in 0..200_000 {
            x = (x * 997.0 + 0.1).fract();
            let v = (x - 0.5) * 10f64.powi((k % 14) - 6);
            for p in [0usize, 3, 6, 9, 12] {
                let mut fast = String::new();
                if fixed_fast(&mut fast, v, p) {
                    assert_eq!(fast, format!("{v:.p$}"), "{v} at {p}");
                }
            }
        }
        // ties and their neighbours decline or agree
        for v in [0.125, 0.375, 2.5, -2.5, 0.0009765625, 1e15, -0.0, 0.0] {
            for p in [0usize, 2, 9] {
                let mut fast = String::new();
                if fixed_fast(&mut fast, v, p) {
                    assert_eq!(fast, format!("{v:.p$}"), "{v} at {p}");
                }
            }
        }
    }

    #[test]
    fn round_trips_17_significant_digits() {
        let mut x = 0.123_456_789_f64;
        let mut vals = Vec::new();
        for _ in 0..1000 {
            x = (x * 997.0 + 0.1).fract() * 1e-3 - 5e-4;
            vals.push(x);
        }
        let s = format(&vals, &[Spec::Exp(16)]);
        let back = parse(s.as_bytes(), &[1]).unwrap();
        assert_eq!(back.values, vals);
    }
}
