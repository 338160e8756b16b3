"""Damaged copies of valid input files, for the readers' fuzz test (tests/test_fuzz_readers.py)
and its long run (scripts/fuzz_readers.py). Every reader, on any bytes, must return a result
(warnings allowed) or raise InputError: nothing else."""

from __future__ import annotations

import warnings
from pathlib import Path

import numpy as np

from landnav.errors import InputError

MUTATIONS = ("cut", "flip", "double_line", "drop_line", "swap_lines", "bad_field", "bom_crlf", "garbage", "twice",
             "empty", "truncate_line")
BAD_FIELDS = (b"nan", b"inf", b"-inf", b"1e308", b"1e400", b"", b"-", b"0x1F", b"1,5", b"\xff\xfe")


def mutate(data: bytes, kind: str, rng: np.random.Generator) -> bytes:
    lines = data.splitlines(keepends=True) or [b""]
    k = int(rng.integers(len(lines)))
    if kind == "cut":
        return data[:int(rng.integers(len(data) + 1))]
    if kind == "flip":
        b = bytearray(data)
        for _ in range(int(rng.integers(1, 8))):
            if b:
                b[int(rng.integers(len(b)))] = int(rng.integers(256))
        return bytes(b)
    if kind == "double_line":
        return b"".join(lines[:k + 1] + lines[k:])
    if kind == "drop_line":
        return b"".join(lines[:k] + lines[k + 1:])
    if kind == "swap_lines":
        j = int(rng.integers(len(lines)))
        lines[k], lines[j] = lines[j], lines[k]
        return b"".join(lines)
    if kind == "bad_field":
        sep = b"," if b"," in lines[k] else b"\t" if b"\t" in lines[k] else b" "
        parts = lines[k].split(sep)
        parts[int(rng.integers(len(parts)))] = BAD_FIELDS[int(rng.integers(len(BAD_FIELDS)))]
        lines[k] = sep.join(parts)
        return b"".join(lines)
    if kind == "bom_crlf":
        return b"\xef\xbb\xbf" + data.replace(b"\n", b"\r\n")
    if kind == "garbage":
        pos = int(rng.integers(len(data) + 1))
        return data[:pos] + rng.bytes(int(rng.integers(1, 200))) + data[pos:]
    if kind == "twice":
        return data + data
    if kind == "empty":
        return b""
    if kind == "truncate_line":
        lines[k] = lines[k][:int(rng.integers(len(lines[k]) + 1))]
        return b"".join(lines)
    raise ValueError(kind)


def readers() -> dict:
    """Reader name -> (file suffix, read function)."""
    from landnav.io import read_gnss, read_imu
    from landnav.io.columns import read_imu_columns
    from landnav.io.gyroview import read_gyroview_blocks
    from landnav.io.imu_chunks import ImuStream
    from landnav.io.nmea import read_nmea
    from landnav.io.ubx import read_ubx
    cols = {"time": "t", "time_unit": "s", "time_epoch": "gps_week_seconds", "time_zone": "UTC", "gps_week": -1,
            "delimiter": ",", "gyro": ["gx", "gy", "gz"], "gyro_unit": "rad/s", "accel": ["ax", "ay", "az"],
            "accel_unit": "m/s^2", "axes": "forward,right,down"}
    return {"kfgins_imu": (".txt", read_imu),
            # a drive of days' reader, in blocks of 700 bytes: lines cut across every block
            "kfgins_imu_chunks": (".txt", lambda p: list(ImuStream(p, 60.0, 50.0, block_bytes=700).chunks())),
            "kfgins_gnss": (".txt", read_gnss), "nmea": (".nmea", read_nmea),
            "ubx": (".ubx", read_ubx), "gyroview": (".txt", read_gyroview_blocks),
            "csv_imu": (".csv", lambda p: read_imu_columns(p, cols)),
            "parquet_imu": (".parquet", lambda p: read_imu_columns(p, cols))}


def seeds(folder: Path) -> dict[str, bytes]:
    """A small valid file per reader."""
    from landnav import sim
    from landnav.io import write_gnss, write_imu
    from landnav.io.gyroview import write_gyroview
    from landnav.io.nmea import write_nmea
    from landnav.io.ubx import write_ubx
    from landnav.sim.gyroview import gyroview_log
    d = sim.simulate("static", "mems-automotive", 1, rate_hz=50.0, duration_s=4.0, week=2345)
    folder.mkdir(parents=True, exist_ok=True)
    write_imu(folder / "imu.txt", d.imu)
    write_gnss(folder / "gnss.txt", d.gnss)
    write_nmea(folder / "fix.nmea", d.gnss, 2345)
    write_ubx(folder / "log.ubx", d.gnss, 2345, d.imu, accel_lag_s=0.005, nmea=True)
    write_gyroview(folder / "gyro.txt", gyroview_log(d))
    rates = np.column_stack([d.imu.time_s, d.imu.dtheta_b / d.imu.dt_s[:, None], d.imu.dv_b / d.imu.dt_s[:, None]])
    (folder / "imu.csv").write_text("t,gx,gy,gz,ax,ay,az\n" + "\n".join(",".join(f"{x:.9g}" for x in r) for r in rates))
    import pandas as pd
    pd.read_csv(folder / "imu.csv").to_parquet(folder / "imu.parquet")
    names = {"kfgins_imu": "imu.txt", "kfgins_imu_chunks": "imu.txt", "kfgins_gnss": "gnss.txt", "nmea": "fix.nmea", "ubx": "log.ubx",
             "gyroview": "gyro.txt", "csv_imu": "imu.csv", "parquet_imu": "imu.parquet"}
    return {k: (folder / v).read_bytes() for k, v in names.items()}


def attempt(read, path: Path) -> str:
    """'ok' or 'input_error'; any other exception propagates (a reader defect)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        try:
            read(path)
        except InputError:
            return "input_error"
    return "ok"
