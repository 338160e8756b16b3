"""Processing configuration: landnav's TOML, or a KF-GINS YAML file taken as it is.

Both are checked against one schema: an unknown or misspelt key is an error naming the file,
the line and the nearest valid key; a missing required key is named; a value outside its
physical range (an ``initatt`` yaw beyond 360 deg, an ARW of 1e6 deg/sqrt(h)) is an error that
says the range and the unit. Units are part of landnav's key names; KF-GINS keys carry the
KF-GINS units (deg, deg/h, mGal, ppm, h).
"""

from __future__ import annotations

import difflib
import math
import re
import tomllib
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from landnav.errors import InputError
from landnav.units import DEG, DEG_PER_H, DEG_PER_SQRT_H, M_S_PER_SQRT_H, MG, MGAL, PPM

from landnav.config.schema import (  # noqa: F401  (the schema is part of this API)
    AXES, KFGINS_KEYS, KFGINS_NOISE, KFGINS_REQUIRED, SCHEMA, STR3, TIME_KEYS, VEC3, Key,
)


def axes(values, unit: float) -> list[float]:
    """Per-axis configuration values in SI."""
    return [float(x) * unit for x in values]


@dataclass
class Config:
    """A checked configuration: ``values[section][key]`` in the schema's units, plus where it
    came from. :meth:`settings` and :meth:`initial` convert to SI for the engine."""

    values: dict[str, dict[str, Any]]
    source: str = "<defaults>"
    dialect: str = "landnav"
    base_dir: Path = field(default_factory=Path.cwd)
    # the (section, key) pairs a file, an override or a caller gave: the rest are the schema's
    # defaults (a default mounting is nobody's measurement: processing/pipeline.py)
    given: frozenset = frozenset()

    def is_given(self, section: str, key: str) -> bool:
        return (section, key) in self.given

    def get(self, section: str, key: str):
        return self.values[section][key]

    def path(self, key: str) -> Path | None:
        p = self.values["input"][key]
        return (self.base_dir / p) if p else None

    def clock_settings(self) -> dict:
        """The tightly coupled filter's clock settings (the engine's names)."""
        c = self.values["clock"]
        return {"clock_bias_psd": c["bias_psd_m2_s"], "clock_drift_psd": c["drift_psd_m2_s3"],
                "clock_isb_psd": c["isb_psd_m2_s"], "clock_init_std": c["init_std_m"],
                "clock_drift_init_std": c["drift_init_std_m_s"], "clock_reset": c["reset_m"],
                "sat_bias": self.values["gnss"]["satellite_biases"],
                "sat_bias_corr_s": self.values["gnss"]["satellite_bias_corr_time_s"],
                "code_corr_s": self.values["gnss"]["code_correlation_s"]}

    def settings(self) -> dict:
        """The engine's settings (SI), without the chi-square gates (see integrate.py)."""
        v = self.values
        n, z = v["imu_noise"], v["zupt"]
        # A constraint's error (a wheel's slip, the body's sway, a stop's creep) is correlated
        # over about filter.constraint_interval_s: fed at every covariance epoch as independent
        # measurements, the constraints would add information in proportion to the rate. Each
        # epoch's variance is widened by interval / epoch (never narrowed), so the information
        # per second, and the std, are the same at 5, 10 or 20 Hz.
        widen = math.sqrt(max(1.0, v["filter"]["constraint_interval_s"] * v["filter"]["covariance_rate_hz"]))
        return {
            "cov_dt_s": 1.0 / v["filter"]["covariance_rate_hz"],
            "arw": axes(n["arw_deg_sqrt_h"], DEG_PER_SQRT_H), "vrw": axes(n["vrw_m_s_sqrt_h"], M_S_PER_SQRT_H),
            "gb_std": axes(n["gyro_bias_std_deg_h"], DEG_PER_H), "ab_std": axes(n["accel_bias_std_mgal"], MGAL),
            "gs_std": axes(n["gyro_scale_std_ppm"], PPM), "as_std": axes(n["accel_scale_std_ppm"], PPM),
            "corr_time_s": n["corr_time_h"] * 3600.0, "tilt_arw": 0.0,
            "tilt_moving": v["inclinometer"]["moving_std_deg"] > 0,
            "gnss_lever_b": list(v["gnss"]["lever_arm_frd_m"]), "use_gnss_velocity": v["gnss"]["use_velocity"],
            "mounting_rpy_rad": [a * DEG for a in v["vehicle"]["mounting_rpy_deg"]],
            "vehicle_lever_b": list(v["vehicle"]["reference_point_frd_m"]),
            "use_nhc": v["nhc"]["enabled"], "nhc_std": v["nhc"]["std_m_s"] * widen,
            "nhc_vertical_std": (v["nhc"].get("vertical_std_m_s") or v["nhc"]["std_m_s"]) * widen,
            "use_zupt": z["enabled"], "zupt_std": z["std_m_s"] * widen,
            # a ZARU compares the mean rate over one covariance interval: the gyro's white noise
            # is in it (independent from interval to interval: not widened)
            "zaru_std": [math.hypot(z["zaru_std_deg_s"] * DEG * widen,
                                    a * DEG_PER_SQRT_H * math.sqrt(v["filter"]["covariance_rate_hz"]))
                         for a in n["arw_deg_sqrt_h"]],
            "zupt_speed_max": z["speed_max_m_s"],
            "odometer_scale": v["odometer"]["scale_factor"], "odometer_std": v["odometer"]["std_m_s"],
            "divergence_sigma": v["filter"]["divergence_sigma"], "divergence_s": v["filter"]["divergence_s"],
            "gnss_reject_limit": v["filter"]["gnss_reject_limit"], "check_spd": v["filter"]["check_covariance"],
        }

    def initial_imu_errors(self) -> np.ndarray:
        i = self.values["init"]
        return np.concatenate([np.array(i["gyro_bias_deg_h"]) * DEG_PER_H, np.array(i["accel_bias_mgal"]) * MGAL,
                               np.array(i["gyro_scale_ppm"]) * PPM, np.array(i["accel_scale_ppm"]) * PPM])

    def initial_std(self) -> np.ndarray:
        """The 21 initial standard deviations (SI); IMU errors default to the noise model's."""
        i, n = self.values["init"], self.values["imu_noise"]
        def pick(key, noise_key, unit):
            x = i[key] if i[key] is not None else n[noise_key]
            return np.array(x, dtype=float) * unit
        return np.concatenate([
            np.array(i["position_std_ned_m"]), np.array(i["velocity_std_ned_m_s"]),
            np.array(i["attitude_std_rpy_deg"]) * DEG,
            pick("gyro_bias_std_deg_h", "gyro_bias_std_deg_h", DEG_PER_H),
            pick("accel_bias_std_mgal", "accel_bias_std_mgal", MGAL),
            pick("gyro_scale_std_ppm", "gyro_scale_std_ppm", PPM),
            pick("accel_scale_std_ppm", "accel_scale_std_ppm", PPM),
        ])


def _line_of(text: str, key: str) -> int | None:
    m = re.search(rf"^\s*{re.escape(key)}\s*[:=]", text, re.MULTILINE)
    return text[: m.start()].count("\n") + 1 + (text[m.start():m.end()].count("\n")) if m else None


def _nearest(name: str, options) -> str:
    near = difflib.get_close_matches(name, list(options), n=1, cutoff=0.5)
    return f"; did you mean {near[0]!r}?" if near else f"; valid keys: {', '.join(sorted(options))}"


def _check_value(section: str, key: str, spec: Key, value, path, text, shown: str):
    line = _line_of(text, shown.split(".")[-1])
    def bad(msg):
        return InputError(f"{shown}: {msg}", source=path, line=line)
    if value is None:
        return None
    if spec.kind is bool:
        if not isinstance(value, bool):
            raise bad(f"expected true or false, got {value!r}")
        return value
    if spec.kind is str:
        if not isinstance(value, str):
            raise bad(f"expected a string, got {value!r}")
        if spec.choices and value not in spec.choices:
            raise bad(f"{value!r} is not one of {', '.join(map(repr, spec.choices))}"
                      + _nearest(value, spec.choices).replace("; valid keys:", "; valid:"))
        return value
    if spec.kind == STR3:
        if not isinstance(value, list) or len(value) != 3 or not all(isinstance(v, str) and v for v in value):
            raise bad(f"expected 3 column names, e.g. [\"gx\", \"gy\", \"gz\"], got {value!r}")
        return list(value)
    if spec.kind is int:
        if isinstance(value, bool) or not isinstance(value, int) or not spec.lo <= value <= spec.hi:
            raise bad(f"expected a whole number in [{spec.lo:g}, {spec.hi:g}] {spec.unit}, got {value!r}")
        return value
    if spec.kind == VEC3 and isinstance(value, str) and value in spec.choices:
        return value                 # a word in place of the numbers: "auto" (estimated from the data)
    if spec.kind == AXES and not isinstance(value, list):
        value = [value] * 3          # one number for all three axes (older KF-GINS copies)
    listed = spec.kind in (VEC3, AXES)
    vals = value if listed else [value]
    if listed and (not isinstance(value, list) or len(value) != 3):
        raise bad(f"expected 3 numbers [{spec.unit}]" + (" or one for all axes" if spec.kind == AXES else "")
                  + f", got {value!r}")
    out = []
    for x in vals:
        if isinstance(x, bool) or not isinstance(x, (int, float)) or not math.isfinite(x):
            raise bad(f"expected a finite number [{spec.unit}], got {x!r}")
        if not spec.lo <= x <= spec.hi:
            raise bad(f"{x!r} is outside [{spec.lo:g}, {spec.hi:g}] {spec.unit}: check the units")
        out.append(float(x))
    return out if listed else out[0]


def _finish(raw: dict[str, dict], path, text, dialect: str, shown_names: dict, readers_only: bool = False) -> Config:
    values: dict[str, dict[str, Any]] = {}
    for section, keys in SCHEMA.items():
        values[section] = {}
        for key, spec in keys.items():
            got = raw.get(section, {}).get(key)
            shown = shown_names.get((section, key), f"{section}.{key}")
            if got is None and spec.required and not readers_only:
                raise InputError(f"missing key {shown!r} [{spec.unit}]", source=path)
            values[section][key] = _check_value(section, key, spec, got, path, text, shown) if got is not None else spec.default
    i = values["init"]
    if i["mode"] not in ("config", "auto"):
        raise InputError(f"init.mode: {i['mode']!r} is neither 'config' nor 'auto'", source=path,
                         line=_line_of(text, "mode"))
    if i["mode"] == "config":
        for key in ("position_deg_deg_m", "attitude_rpy_deg"):
            if i[key] is None:
                raise InputError(f"missing key {shown_names.get(('init', key), 'init.' + key)!r}: needed when the "
                                 "initial state comes from the configuration", source=path)
        lat, lon, _h = i["position_deg_deg_m"]
        if not -90 <= lat <= 90 or not -180 <= lon <= 360:
            raise InputError(f"initial position {lat}, {lon} deg: latitude must be within +-90 deg, longitude "
                             "within [-180, 360] deg", source=path, line=_line_of(text, shown_names.get(
                                 ("init", "position_deg_deg_m"), "position_deg_deg_m")))
        r, p, _y = i["attitude_rpy_deg"]
        if not -180 <= r <= 180 or not -90 <= p <= 90:
            raise InputError(f"initial roll {r} / pitch {p} deg: roll within +-180, pitch within +-90 deg",
                             source=path, line=_line_of(text, shown_names.get(("init", "attitude_rpy_deg"), "attitude_rpy_deg")))
    base = Path(path).parent if path is not None else Path.cwd()
    given = frozenset((s, k) for s, keys in raw.items() if isinstance(keys, dict) for k, v in keys.items()
                      if v is not None)
    return Config(values, str(path) if path is not None else "<defaults>", dialect, base, given)


def _move_keys(raw: dict, where) -> None:
    """Keys that have moved (schema.MOVED) taken from their old place, with a warning; both
    given and different is an error."""
    from landnav.config.schema import MOVED
    from landnav.errors import warn_data
    for (s, k), (s2, k2, why) in MOVED.items():
        if isinstance(raw.get(s), dict) and k in raw[s]:
            value = raw[s].pop(k)
            now = raw.setdefault(s2, {}).get(k2)
            if now is not None and now != value:
                raise InputError(f"{s}.{k} = {value!r} and {s2}.{k2} = {now!r}: {s}.{k} is {s2}.{k2} now, "
                                 "give it once", source=where)
            raw[s2][k2] = value
            warn_data(f"{s}.{k} is {s2}.{k2} now ({why}): taken as that", where)


def load_toml(path: str | Path, readers_only: bool = False) -> Config:
    path = Path(path)
    text = _read(path)
    try:
        raw = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise InputError(f"not valid TOML: {e}", source=path) from None
    _move_keys(raw, path)
    for section, keys in raw.items():
        if section not in SCHEMA:
            raise InputError(f"unknown section [{section}]{_nearest(section, SCHEMA)}", source=path,
                             line=_line_of(text.replace("[", "").replace("]", " ="), section))
        if not isinstance(keys, dict):
            raise InputError(f"{section} must be a [section] of keys", source=path, line=_line_of(text, section))
        for key in keys:
            if key not in SCHEMA[section]:
                raise InputError(f"unknown key {section}.{key}{_nearest(key, SCHEMA[section])}", source=path,
                                 line=_line_of(text, key))
    return _finish(raw, path, text, "landnav", {}, readers_only)


def load_kfgins_yaml(path: str | Path, readers_only: bool = False) -> Config:
    import yaml

    path = Path(path)
    text = _read(path)
    try:
        # libyaml's loader where PyYAML was built with it: the same documents, 9x faster
        doc = yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))
    except yaml.YAMLError as e:
        raise InputError(f"not valid YAML: {e}", source=path) from None
    if not isinstance(doc, dict):
        raise InputError("expected a mapping of KF-GINS keys", source=path)
    valid = set(KFGINS_KEYS) | {"imunoise", "imudatalen"}
    for key in doc:
        if key not in valid:
            raise InputError(f"unknown key {key!r}{_nearest(key, valid)}", source=path, line=_line_of(text, key))
    for key in KFGINS_REQUIRED:
        if key not in doc:
            raise InputError(f"missing key {key!r}", source=path)
    if doc.get("imudatalen", 7) != 7:
        raise InputError(f"imudatalen {doc['imudatalen']!r}: landnav reads the 7-column IMU format",
                         source=path, line=_line_of(text, "imudatalen"))
    raw: dict[str, dict] = {s: {} for s in SCHEMA}
    shown = {}
    for key, (section, name) in KFGINS_KEYS.items():
        if key in doc:
            raw[section][name] = doc[key]
            shown[(section, name)] = key
    noise = doc["imunoise"]
    if not isinstance(noise, dict):
        raise InputError("imunoise must be a mapping", source=path, line=_line_of(text, "imunoise"))
    for key in noise:
        if key not in KFGINS_NOISE:
            raise InputError(f"unknown key imunoise.{key}{_nearest(key, KFGINS_NOISE)}", source=path,
                             line=_line_of(text, key))
    for key, name in KFGINS_NOISE.items():
        if key not in noise:
            raise InputError(f"missing key 'imunoise.{key}'", source=path)
        raw["imu_noise"][name] = noise[key]
        shown[("imu_noise", name)] = f"imunoise.{key}"
    # KF-GINS semantics: the initial state is configured, GNSS positions only, no constraints
    raw["init"]["mode"] = "config"
    raw["gnss"]["use_velocity"] = False
    raw["nhc"]["enabled"] = False
    raw["zupt"]["enabled"] = False
    if raw["input"].get("start_s") is not None and raw["input"]["start_s"] < 0:
        raw["input"]["start_s"] = 0.0
    return _finish(raw, path, text, "kf-gins", shown, readers_only)


def load(path: str | Path, readers_only: bool = False) -> Config:
    """A configuration file by its ending: ``.yaml``/``.yml`` (KF-GINS) or ``.toml`` (landnav).
    ``readers_only``: for reading files alone (``landnav convert``): the filter's noise keys,
    which no reader uses, may be absent (None)."""
    p = Path(path)
    if p.suffix.lower() in (".yaml", ".yml"):
        return load_kfgins_yaml(p, readers_only)
    if p.suffix.lower() == ".toml":
        return load_toml(p, readers_only)
    raise InputError("configuration must be .toml (landnav) or .yaml (KF-GINS)", source=p)


def with_overrides(cfg: Config, overrides: dict, where: str) -> Config:
    """A copy of ``cfg`` with ``overrides`` ({section: {key: value}}) applied and checked like a
    file's keys: an unknown section or key is an error naming ``where`` and the nearest key."""
    raw = {s: dict(v) for s, v in cfg.values.items()}
    overrides = {s: dict(v) if isinstance(v, dict) else v for s, v in overrides.items()}
    _move_keys(overrides, where)
    for section, keys in overrides.items():
        if section not in SCHEMA:
            raise InputError(f"unknown section {section!r}{_nearest(section, SCHEMA)}", source=where)
        if not isinstance(keys, dict):
            raise InputError(f"override {section!r} must be a table of keys", source=where)
        for key, value in keys.items():
            if key not in SCHEMA[section]:
                raise InputError(f"unknown key {section}.{key}{_nearest(key, SCHEMA[section])}", source=where)
            raw[section][key] = value
    out = _finish({s: {k: v for k, v in d.items() if v is not None} for s, d in raw.items()}, None, "",
                  cfg.dialect, {})
    out.source, out.base_dir = f"{cfg.source} + overrides of {where}", cfg.base_dir
    out.given = cfg.given | {(s, k) for s, keys in overrides.items() for k in keys}
    return out


def toml_section(cfg: Config, section: str) -> str:
    """One section of ``cfg`` as TOML text (keys without a value left out), e.g. to write a
    configuration file from a checked one."""
    def value(v):
        if isinstance(v, bool):
            return "true" if v else "false"
        if isinstance(v, str):
            return '"' + v.replace("\\", "\\\\").replace('"', '\\"') + '"'
        if isinstance(v, list):
            return "[" + ", ".join(value(x) for x in v) + "]"
        return repr(v)
    lines = [f"[{section}]"] + [f"{k} = {value(v)}" for k, v in cfg.values[section].items() if v is not None]
    return "\n".join(lines) + "\n"


def defaults(readers_only: bool = False, **sections) -> Config:
    """A configuration from the schema defaults and keyword sections (for the API and tests),
    e.g. ``defaults(imu_noise={...}, init={...})``; ``readers_only`` as for :func:`load`."""
    return _finish(sections, None, "", "landnav", {}, readers_only)


def _read(path: Path) -> str:
    try:
        return path.read_text()
    except FileNotFoundError:
        raise InputError("configuration file not found", source=path) from None


def config_for_grade(grade, lever_arm_frd_m=(0.0, 0.0, -1.0), model: str = "datasheet") -> Config:
    """The filter configured with a simulated grade's noise, NHC and ZUPT on, automatic
    initialisation; the antenna at ``lever_arm_frd_m`` (m).

    ``model="datasheet"`` (what a datasheet gives a user): the larger of the turn-on bias
    and the instability as the Gauss-Markov bias (1 h) and the scale factors likewise, so the
    filter lets constant errors wander: its covariance is pessimistic on the simulator (forward
    NEES of attitude about 2 where 3 is consistent). ``model="simulator"``: the simulator's own
    error model, the turn-on bias and scale factor as initial stds (they are constant) and only
    the instability as the Gauss-Markov process with its correlation time; with it the filter
    is consistent (tests/test_consistency.py)."""
    g = grade
    noise = dict(arw_deg_sqrt_h=max(g.arw_dpsh, 1e-4), vrw_m_s_sqrt_h=max(g.vrw_mpsph, 1e-4),
                 gyro_bias_std_deg_h=max(g.gyro_bias_dph, g.gyro_instability_dph, 1e-3),
                 accel_bias_std_mgal=max(g.accel_bias_mg, g.accel_instability_mg, 1e-3) * MG / MGAL,
                 gyro_scale_std_ppm=max(g.gyro_scale_ppm, 1.0), accel_scale_std_ppm=max(g.accel_scale_ppm, 1.0),
                 corr_time_h=1.0)
    init: dict = {}
    if model == "simulator":
        gi, ai = max(g.gyro_instability_dph, 1e-3), max(g.accel_instability_mg, 1e-4) * MG / MGAL
        init = {"gyro_bias_std_deg_h": [math.hypot(g.gyro_bias_dph, gi)] * 3,
                "accel_bias_std_mgal": [math.hypot(g.accel_bias_mg * MG / MGAL, ai)] * 3,
                "gyro_scale_std_ppm": [max(g.gyro_scale_ppm, 0.1)] * 3, "accel_scale_std_ppm": [max(g.accel_scale_ppm, 0.1)] * 3}
        # one correlation time in the filter: the gyros' (they dominate a land vehicle's drift)
        noise |= dict(gyro_bias_std_deg_h=gi, accel_bias_std_mgal=ai, gyro_scale_std_ppm=0.1, accel_scale_std_ppm=0.1,
                      corr_time_h=g.gyro_corr_time_s / 3600.0)
    elif model != "datasheet":
        raise ValueError(f"model {model!r}: datasheet or simulator")
    # the simulated unit is aligned with the vehicle: a known mounting, not the unsafe default
    return defaults(imu_noise=noise, init=init, gnss={"lever_arm_frd_m": list(lever_arm_frd_m)},
                    vehicle={"mounting_rpy_deg": [0.0, 0.0, 0.0]})
