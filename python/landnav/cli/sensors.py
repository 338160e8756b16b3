"""``landnav characterize`` and ``calibrate``: a unit's noise and calibration."""

from pathlib import Path
from typing import Annotated, Optional

import typer

from landnav.cli.app import app, choice, console, fail, floats, out as stdout, progress, table
from landnav.errors import InputError
from landnav.units import DEG, DEG_PER_H, G0_M_S2, MG, MGAL


@app.command()
def characterize(
    static_log: Annotated[Path, typer.Argument(help="IMU increment file of the unit at rest (KF-GINS format)")],
    out: Annotated[Path, typer.Option(help="output folder: allan.csv, noise.csv, allan.png")] = Path("characterization"),
    write_config: Annotated[Optional[Path], typer.Option(help="write the filter's noise block here (.toml or KF-GINS .yaml)")] = None,
    grade: Annotated[Optional[str], typer.Option(help="compare with this preset's figures (rga300ca, mems-automotive, ...)")] = None,
    max_tau: Annotated[Optional[float], typer.Option(help="longest cluster time (s); the log must last twice as long")] = None,
    gyro_range: Annotated[Optional[float], typer.Option(help="gyro range (deg/s), to count saturated samples")] = None,
    accel_range: Annotated[Optional[float], typer.Option(help="accelerometer range (g), to count saturated samples")] = None,
    floors_from: Annotated[Optional[Path], typer.Option(help="configuration whose bias stds and correlation time are the floors of --write-config (else --grade's datasheet)")] = None,
) -> None:
    """Allan deviation of every axis with confidence intervals, fitted noise terms in filter
    units (deg/sqrt(h), m/s/sqrt(h), deg/h, mGal), and the filter's noise block."""
    from landnav import characterize as ch
    from landnav.io import read_imu
    from landnav.sim import GRADES

    choice(grade, GRADES, "--grade")
    try:
        with progress() as p:
            task = p.add_task("reading", total=3)
            imu = read_imu(static_log, strict=True)
            ch.check_static(imu, gyro_range * DEG if gyro_range else None,
                            accel_range * G0_M_S2 if accel_range else None)
            p.update(task, advance=1, description="Allan deviation")
            a = ch.allan(imu, max_tau)
            terms = ch.fit(a)
            p.update(task, advance=1, description="writing")
            units = ch.write_allan_results(out, a, terms, f"Allan deviation of {static_log.name}")
            floors, source = {}, ""
            if floors_from:
                from landnav.config import load
                fc = load(floors_from)
                floors = {k: min(fc.get("imu_noise", k)) for k in ("gyro_bias_std_deg_h", "accel_bias_std_mgal")}
                floors["corr_time_h"] = fc.get("imu_noise", "corr_time_h")
                source = str(floors_from)
            elif grade:
                g = GRADES[grade]
                floors = {"gyro_bias_std_deg_h": max(g.gyro_bias_dph, g.gyro_instability_dph),
                          "accel_bias_std_mgal": max(g.accel_bias_mg, g.accel_instability_mg) * MG / MGAL,
                          "corr_time_h": g.gyro_corr_time_s / 3600.0}
                source = f"the {grade} datasheet"
            notes: list[str] = []
            block = ch.noise_config(a, terms, floors=floors, floor_source=source, notes=notes) if write_config else None
            if write_config:
                ch.write_noise_config(write_config, block, str(static_log), notes)
            p.update(task, advance=1)
    except InputError as e:
        fail(e)
    stdout.print(table(f"Noise terms of {static_log.name} ({len(imu) * imu.nominal_dt_s / 3600:.2f} h)",
                       ("axis", "random walk", "bias instability", "rate random walk"),
                       [(axis, f"{r.random_walk:.4g} +- {r.random_walk_se:.2g} {r.random_walk_unit}",
                         f"{r.bias_instability:.4g} {r.bias_instability_unit}",
                         f"{r.rate_random_walk:.4g} {r.rate_random_walk_unit}") for axis, r in units.iterrows()]))
    if grade:
        chk = ch.datasheet_check(terms, GRADES[grade])
        chk.to_csv(out / "datasheet.csv", index=False, float_format="%.6g")
        stdout.print(table(f"against the {grade} figures", ("axis", "term", "fitted", "datasheet", "unit", "pass"),
                           [(r["axis"], r["term"], f"{r['fitted']:.4g}", f"{r['datasheet']:.4g}", r["unit"],
                             "pass" if r["pass"] else "FAIL") for r in chk.to_dict("records")], "left"))
    for n in (notes if write_config else []):
        console.print(f"[yellow]note:[/] {n}", highlight=False)
    console.print(f"results in {out}/" + (f"; noise block in {write_config}" if write_config else ""))


@app.command()
def calibrate(
    log: Annotated[Path, typer.Argument(help="IMU increment file (KF-GINS format)")],
    six_position: Annotated[bool, typer.Option("--six-position", help="accelerometers from six static orientations")] = False,
    rotations: Annotated[Optional[str], typer.Option(help="gyros from rotations of these angles (deg), comma-separated, in order")] = None,
    lat: Annotated[float, typer.Option(help="latitude of the test site (deg), for the local gravity")] = 45.0,
    height: Annotated[float, typer.Option(help="ellipsoidal height of the test site (m)")] = 0.0,
) -> None:
    """Calibration: accelerometer bias (mg), scale factor (ppm) and non-orthogonality from six
    static positions, or gyro scale factor (ppm) and bias (deg/h) from rotations of known angle."""
    from landnav import characterize as ch
    from landnav.io import read_imu

    try:
        imu = read_imu(log)
        if six_position == (rotations is not None):
            raise typer.BadParameter("give --six-position or --rotations")
        if six_position:
            r, g = ch.six_position_at(imu, lat, height)
            rows = [("xyz"[k], f"{r['bias_m_s2'][k] / MG:.4f} +- {r['bias_se_m_s2'][k] / MG:.4f}",
                     f"{r['scale'][k] * 1e6:.1f} +- {r['scale_se'][k] * 1e6:.1f}",
                     ", ".join(f"{1e3 * r['misalignment'][k, j]:.3f} +- {1e3 * r['misalignment_se'][k, j]:.3f}"
                               for j in range(3) if j != k),
                     f"{abs(r['residual_m_s2'][:, k]).max() / MG:.4f}") for k in range(3)]
            t = table(f"six-position calibration (g = {g:.6f} m/s^2; +- 1 sigma from the static samples' noise)",
                      ("axis", "bias (mg)", "scale factor (ppm)", "non-orthogonality (mrad)", "max residual (mg)"), rows)
        else:
            rot = ch.rotation_calibration(imu, floats(rotations, None, "--rotations"))
            t = table("gyro calibration from rotations and rests (+- 1 sigma)",
                      ("axis", "rotations", "scale factor (ppm)", "bias (deg/h)", "correlation", "max residual (deg)"),
                      [(ax, str(v["rotations"]), f"{v['scale'] * 1e6:.1f} +- {v['scale_se'] * 1e6:.1f}",
                        f"{v['bias_rad_s'] / DEG_PER_H:.3f} +- {v['bias_se_rad_s'] / DEG_PER_H:.3f}",
                        f"{v['correlation']:+.2f}", f"{abs(v['residual_deg']).max():.4f}") for ax, v in rot.items()])
            for ax, v in rot.items():
                for w in v["warnings"]:
                    console.print(f"[yellow]warning:[/] axis {ax}: {w}", highlight=False)
    except InputError as e:
        fail(e)
    stdout.print(t)
