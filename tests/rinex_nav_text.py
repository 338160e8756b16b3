"""A RINEX 3.04 navigation file written from elements (for tests): the header with the
ionosphere's parameters and the leap seconds, and one 8-line record per ephemeris."""

# realistic broadcast elements (not any satellite's): a GPS MEO, a Galileo MEO, a BeiDou MEO
# and a BeiDou GEO (its reference plane inclined 5 deg, so i0 is near 0.1 rad after the turn)
GPS = dict(af0=-3.3e-06, af1=-8.5e-12, af2=0.0, iode=110.0, crs=-47.09, delta_n=4.16e-09, m0=2.2149, cuc=-2.46e-06,
           e=8.707e-03, cus=4.80e-06, sqrt_a=5153.657, toe_sow_s=561600.0, cic=-9.69e-08, omega0=-2.3558, cis=-8.57e-08,
           i0=0.97528, crc=295.53, omega=0.69311, omega_dot=-8.03e-09, idot=1.03e-10, week=2050.0, accuracy_m=2.0,
           health=0.0, tgd_s=5.59e-09, iodc=110.0, transmit_sow_s=554340.0)
GAL = dict(GPS, iode=50.0, e=2.5e-04, sqrt_a=5440.61, i0=0.9617, tgd_s=-1.8e-09, iodc=-2.1e-09, toe_sow_s=561000.0)
BDS_MEO = dict(GPS, iode=1.0, e=6.4e-04, sqrt_a=5282.62, i0=0.9609, tgd_s=1.4e-08, iodc=-3.0e-09, week=694.0,
               toe_sow_s=558000.0)   # 11:00 BDT on Saturday 2019-04-27
BDS_GEO = dict(BDS_MEO, e=4.6e-04, sqrt_a=6493.44, i0=0.0868, omega_dot=-1.5e-09, omega0=-3.0, idot=0.0)


def field(v: float) -> str:
    m, exp = f"{v:.12E}".split("E")
    return f"{m}D{int(exp):+03d}".rjust(19)


def _orbit(el: dict) -> list[list[float]]:
    """The seven lines after the epoch line, four fields each (RINEX 2 and 3 alike)."""
    return [[el["iode"], el["crs"], el["delta_n"], el["m0"]], [el["cuc"], el["e"], el["cus"], el["sqrt_a"]],
            [el["toe_sow_s"], el["cic"], el["omega0"], el["cis"]], [el["i0"], el["crc"], el["omega"], el["omega_dot"]],
            [el["idot"], 0.0, el["week"], 0.0], [el["accuracy_m"], el["health"], el["tgd_s"], el["iodc"]],
            [el["transmit_sow_s"], 4.0]]


def record(sat: str, when: tuple, el: dict) -> str:
    """One record; ``when`` the time of clock (y, m, d, h, min, s) in the system's time."""
    y, mo, d, h, mi, s = when
    rows = _orbit(el)
    head = f"{sat} {y:04d} {mo:02d} {d:02d} {h:02d} {mi:02d} {s:02d}" + "".join(field(el[k]) for k in ("af0", "af1", "af2"))
    return "\n".join([head] + ["    " + "".join(field(v) for v in r) for r in rows]) + "\n"


def header(system: str = "M") -> str:
    lines = [f"{'     3.04':9}{'':11}{'N: GNSS NAV DATA':20}{system + ': MIXED' if system == 'M' else system:20}RINEX VERSION / TYPE",
             f"{'landnav tests':20}{'':20}{'20190429 002839 UTC':20}PGM / RUN BY / DATE",
             "GPSA   9.3132D-09  1.4901D-08 -5.9605D-08 -1.1921D-07       IONOSPHERIC CORR",
             "GPSB   8.8064D+04  4.9152D+04 -1.3107D+05 -3.2768D+05       IONOSPHERIC CORR",
             f"{'    18':60}LEAP SECONDS", f"{'':60}END OF HEADER"]
    return "\n".join(lines) + "\n"


def record_v2(prn: int, when: tuple, el: dict) -> str:
    """One RINEX 2 GPS record (I2 PRN, a two-digit year, 3X indents)."""
    y, mo, d, h, mi, s = when
    rows = _orbit(el)
    head = f"{prn:2d} {y % 100:02d} {mo:2d} {d:2d} {h:2d} {mi:2d}{float(s):5.1f}" + "".join(field(el[k]) for k in ("af0", "af1", "af2"))
    return "\n".join([head] + ["   " + "".join(field(v) for v in r) for r in rows]) + "\n"


def header_v2() -> str:
    lines = [f"{'     2.11':9}{'':11}{'N: GPS NAV DATA':40}RINEX VERSION / TYPE",
             f"{'    0.9313D-08  0.1490D-07 -0.5960D-07 -0.1192D-06':60}ION ALPHA",
             f"{'    0.8806D+05  0.4915D+05 -0.1311D+06 -0.3277D+06':60}ION BETA",
             f"{'    18':60}LEAP SECONDS", f"{'':60}END OF HEADER"]
    return "\n".join(lines) + "\n"
