"""From the frozen input dataclasses (params.py) to the kernel's flat arrays.

Numeric fields broadcast to a common batch size; the control period must be the same for every
run (one time grid). Profiles and events are sampled on the control grid t_k = k T_c.
"""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from robust_pi.errors import BadInputError
from robust_pi.model.engine import layout as L
from robust_pi.model.engine.schedule_pack import packed_schedule
from robust_pi.model.lti import packed_stage
from robust_pi.model.params import (FirmwareParams, FloorMap, ManoeuvreSpec, PlantParams, Profile,
                                    SensorParams)

SOURCE = "engine inputs"
PLANT_INDEX = {"mass": L.MASS, "inertia": L.INERTIA, "r": L.R, "a": L.A, "b": L.B, "h": L.H,
               "cx": L.CX, "cy": L.CY, "warp": L.WARP, "jw": L.JW, "ke": L.KE,
               "resistance": L.RES, "eta": L.ETA, "tau_c": L.TAUC, "b_v": L.BV,
               "v_bat": L.VBAT, "pwm_levels": L.LEVELS, "cpr": L.CPR, "mu_nominal": L.MU0,
               "mu_rr": L.MURR, "v_s": L.VS, "omega_eps": L.OMEPS, "g": L.G}
SENSOR_INDEX = {"gyro_noise_density": L.GND, "gyro_bias": L.GBIAS, "gyro_scale_error": L.GSCALE,
                "yaw_latency_samples": L.GLAT, "gyro_bias_walk": L.GWALK}
FIRMWARE_INDEX = {"t_c": L.TC, "kp_w": L.KPW, "ki_w": L.KIW, "pwm_clamp": L.PWMCLAMP,
                  "heading_kp": L.HKP, "heading_ki": L.HKI, "heading_clamp": L.HCLAMP}


@dataclass(frozen=True, kw_only=True)
class Packed:
    """Kernel inputs for one batch (shapes in kernel.run_batch)."""

    par: np.ndarray
    lat: np.ndarray
    geo: np.ndarray
    mask: np.ndarray
    mup: np.ndarray
    cmd: np.ndarray
    weak: np.ndarray
    unload: np.ndarray
    t: np.ndarray
    stages: tuple[np.ndarray, np.ndarray]   # heading filter, heading controller (lti.packed_stage)
    stages_on: np.ndarray                   # (2,) bool: which of them runs
    schedule: tuple = ()                    # heading gain schedule (schedule_pack.packed_schedule)
    schedule_on: bool = False               # run it instead of the fixed PI


def _column(obj, name: str, batch: int | None) -> np.ndarray:
    value = np.asarray(getattr(obj, name), dtype=float)
    if value.ndim > 1 or (value.ndim == 1 and batch is not None and value.size not in (1, batch)):
        raise BadInputError(f"shape {value.shape} does not broadcast to ({batch},)",
                            source=SOURCE, key=f"{type(obj).__name__}.{name}")
    return value


def batch_size(objs, batch: int | None) -> int:
    """Common batch size of every array field of the given parameter objects (and ``batch``)."""
    sizes = {batch} if batch is not None else set()
    for obj in objs:
        for f in fields(obj):
            value = getattr(obj, f.name)
            if isinstance(value, np.ndarray) and value.ndim == 1 and value.size != 1:
                sizes.add(value.size)
    if len(sizes) > 1:
        raise BadInputError(f"inconsistent batch sizes {sorted(sizes)}", source=SOURCE,
                            key="batch")
    return sizes.pop() if sizes else 1


def parameter_rows(plant: PlantParams, sensors: SensorParams, firmware: FirmwareParams,
                   batch: int, gyro_bias: float | None) -> np.ndarray:
    """(batch, NPAR) parameter rows."""
    par = np.empty((batch, L.NPAR))
    for obj, index in ((plant, PLANT_INDEX), (sensors, SENSOR_INDEX), (firmware, FIRMWARE_INDEX)):
        for name, col in index.items():
            par[:, col] = _column(obj, name, batch)
    if gyro_bias is not None:
        par[:, L.GBIAS] = gyro_bias
    bandwidth = _column(sensors, "gyro_bandwidth", batch) * np.ones(batch)
    if not np.all(bandwidth > 0):
        raise BadInputError("must be > 0 Hz (math.inf: no filter)", source=SOURCE, key="SensorParams.gyro_bandwidth")
    par[:, L.GTAUF] = 1.0 / (2.0 * np.pi * bandwidth)
    for name, col in (("mass", L.MASS), ("inertia", L.INERTIA), ("r", L.R), ("jw", L.JW),
                      ("resistance", L.RES), ("v_s", L.VS), ("omega_eps", L.OMEPS),
                      ("pwm_levels", L.LEVELS), ("cpr", L.CPR), ("t_c", L.TC)):
        if not np.all(par[:, col] > 0):
            raise BadInputError("must be > 0", source=SOURCE, key=name)
    if np.any(par[:, L.TC] != par[0, L.TC]):
        raise BadInputError("the control period must be equal for every run of a batch",
                            source=SOURCE, key="FirmwareParams.t_c")
    return par


def sample_profile(profile: Profile, t: np.ndarray, key: str) -> np.ndarray:
    """Right-continuous piecewise-linear profile at times t, held outside its breakpoints."""
    times, values = np.asarray(profile.times, float), np.asarray(profile.values, float)
    if times.size == 0 or times.size != values.size or np.any(np.diff(times) < 0):
        raise BadInputError("needs equally many non-decreasing times and values",
                            source=SOURCE, key=key)
    idx = np.searchsorted(times, t, side="right") - 1
    out = np.where(idx < 0, values[0], values[-1])
    inner = (idx >= 0) & (idx < times.size - 1)
    i = idx[inner]
    frac = (t[inner] - times[i]) / (times[i + 1] - times[i])
    out[inner] = values[i] + frac * (values[i + 1] - values[i])
    return out


def event_factors(events, t: np.ndarray, key: str) -> np.ndarray:
    """(steps, 4) product of the factors of the events active at each t_k (t0 <= t < t1)."""
    out = np.ones((t.size, 4))
    for n, ev in enumerate(events):
        if ev.wheel not in range(4) or ev.factor < 0 or ev.t1 < ev.t0:
            raise BadInputError("wheel in 0..3, factor >= 0, t0 <= t1", source=SOURCE,
                                key=f"{key}[{n}]")
        out[(t >= ev.t0) & (t < ev.t1), ev.wheel] *= ev.factor
    return out


def floor_arrays(floor: FloorMap, manoeuvre: ManoeuvreSpec, batch: int):
    """Patch rectangles (P, 4), wheel masks (P, 4) and friction (batch, P)."""
    patches = tuple(floor.patches) + tuple(manoeuvre.patches)
    geo = np.array([[p.x0, p.x1, p.y0, p.y1] for p in patches], dtype=float).reshape(-1, 4)
    mask = np.zeros((len(patches), 4), dtype=np.bool_)
    mup = np.empty((batch, len(patches)))
    for n, p in enumerate(patches):
        if p.x1 < p.x0 or p.y1 < p.y0 or any(w not in range(4) for w in p.wheels):
            raise BadInputError("needs x0 <= x1, y0 <= y1, wheels in 0..3", source=SOURCE,
                                key=f"patches[{n}]")
        mask[n, list(p.wheels)] = True
        mup[:, n] = _column(p, "mu", batch)
    return geo, mask, mup


def pack(plant, firmware, sensors, floor, manoeuvre: ManoeuvreSpec, batch: int | None) -> Packed:
    """Everything the kernel needs except the noise and the external yaw-rate input."""
    patches = tuple(floor.patches) + tuple(manoeuvre.patches)
    nb = batch_size((plant, firmware, sensors, *patches), batch)
    par = parameter_rows(plant, sensors, firmware, nb, manoeuvre.gyro_bias)
    t_c = par[0, L.TC]
    steps = int(round(manoeuvre.duration / t_c))
    if steps < 1:
        raise BadInputError("shorter than one control period", source=SOURCE,
                            key="ManoeuvreSpec.duration")
    t = np.arange(steps) * t_c
    cmd = np.stack([sample_profile(getattr(manoeuvre, k), t, f"ManoeuvreSpec.{k}")
                    for k in ("vx", "vy", "wz", "heading")], axis=1)
    lat = par[:, L.GLAT].copy()
    if not np.all(np.isfinite(lat) & (lat >= 0)):
        raise BadInputError("must be a finite number >= 0 of control periods", source=SOURCE,
                            key="SensorParams.yaw_latency_samples")
    geo, mask, mup = floor_arrays(floor, manoeuvre, nb)
    (sf, on_f), (sk, on_k) = (packed_stage(getattr(firmware, name, None))
                              for name in ("heading_filter", "heading_controller"))
    schedule, schedule_on = packed_schedule(getattr(firmware, "heading_schedule", None))
    return Packed(par=par, lat=lat, geo=geo, mask=mask, mup=mup, cmd=cmd, t=t, schedule=schedule,
                  schedule_on=schedule_on,
                  weak=event_factors(manoeuvre.weak_motors, t, "ManoeuvreSpec.weak_motors"),
                  unload=event_factors(manoeuvre.unloads, t, "ManoeuvreSpec.unloads"),
                  stages=(sf, sk), stages_on=np.array([on_f, on_k], dtype=np.bool_))
