"""A RINEX 3 observation file written from rows (for tests and benchmarks)."""

import datetime as dt

GPS_EPOCH = dt.datetime(1980, 1, 6)


def header(types: dict[str, list[str]], time_system: str = "GPS") -> str:
    out = [f"{'     3.04':9}{'':11}{'OBSERVATION DATA':20}{'M: Mixed':20}RINEX VERSION / TYPE",
           f"{' -2419215.8865  5385498.5603  2405403.6314':60}APPROX POSITION XYZ"]
    for s, cs in types.items():
        head = f"{s}  {len(cs):3d}"
        for k in range(0, len(cs), 13):
            out.append(f"{(head if k == 0 else '      ') + ''.join(' ' + c for c in cs[k:k + 13]):60}SYS / # / OBS TYPES")
    out.append(f"{'  2019     4    28    12    44   33.9970000     ' + time_system:60}TIME OF FIRST OBS")
    out.append(f"{'':60}END OF HEADER")
    return "\n".join(out) + "\n"


def value(v) -> str:
    """F14.3 and the loss-of-lock and strength digits (blank for None)."""
    if v is None:
        return " " * 16
    x, lli = v if isinstance(v, tuple) else (v, None)
    return f"{x:14.3f}{' ' if lli is None else lli} "


def epoch(t_gps_s: float, sats: dict[str, list], flag: int = 0) -> str:
    when = GPS_EPOCH + dt.timedelta(seconds=t_gps_s)
    sec = when.second + when.microsecond / 1e6
    head = f"> {when.year:4d} {when.month:2d} {when.day:2d} {when.hour:2d} {when.minute:2d}{sec:11.7f}  {flag:d}{len(sats):3d}"
    return "\n".join([head] + [s + "".join(value(v) for v in vs) for s, vs in sats.items()]) + "\n"
