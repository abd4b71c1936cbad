"""Validation manoeuvres as data (docs/scenarios.md §manoeuvres, which fixes the names).

A manoeuvre is a body-velocity command profile and a heading set-point, each a piecewise-linear
``Curve`` ``{t = [...], value = [...], unit = "..."}`` (``t`` always in seconds; two equal times
make a step; the last value is held), plus events: floor patches (rectangles in world
coordinates, optionally only for some wheels), normal-load windows (a wheel's load multiplied by
``factor`` for ``t`` in [t0, t1]; 0 lifts it), weak motors (duty multiplied by ``duty_factor``) and
a gyro-bias override. Wheels are named FL, FR, RL, RR (docs/math.md §kinematics order).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from robust_pi.io.fields import Where, interval, keys, number, numbers, string, table
from robust_pi.scenario.fields import Limits, setting, unit_factor

WHEELS = ("FL", "FR", "RL", "RR")
_CURVE_UNITS = {"vx": "m/s", "vy": "m/s", "heading": "rad"}


@dataclass(frozen=True, kw_only=True)
class Curve:
    """Piecewise-linear signal in SI; right-continuous at steps, constant after the last point."""

    t: tuple[float, ...]
    value: tuple[float, ...]

    def __call__(self, time) -> np.ndarray:
        time = np.asarray(time, dtype=float)
        t, v = np.asarray(self.t), np.asarray(self.value)
        i = np.clip(np.searchsorted(t, time, side="right") - 1, 0, len(t) - 1)
        j = np.minimum(i + 1, len(t) - 1)
        span = t[j] - t[i]
        frac = np.where(span > 0, (time - t[i]) / np.where(span > 0, span, 1.0), 0.0)
        return np.where(time < t[0], v[0], v[i] + np.clip(frac, 0.0, 1.0) * (v[j] - v[i]))


ZERO = Curve(t=(0.0,), value=(0.0,))


@dataclass(frozen=True, kw_only=True)
class Patch:
    """A floor rectangle x in [x0, x1], y in [y0, y1] (m, world frame) with friction ``mu``."""

    x: tuple[float, float]
    y: tuple[float, float]
    mu: float
    wheels: tuple[int, ...]


@dataclass(frozen=True, kw_only=True)
class Unload:
    """Normal load of ``wheels`` multiplied by ``factor`` for t in ``t`` = (t0, t1) seconds."""

    wheels: tuple[int, ...]
    factor: float
    t: tuple[float, float]


@dataclass(frozen=True, kw_only=True)
class WeakMotor:
    """The motor of ``wheel`` delivers ``duty_factor`` times its commanded duty."""

    wheel: int
    duty_factor: float


@dataclass(frozen=True, kw_only=True)
class Manoeuvre:
    name: str
    description: str
    duration: float
    vx: Curve
    vy: Curve
    heading: Curve
    patches: tuple[Patch, ...]
    unloads: tuple[Unload, ...]
    weak_motors: tuple[WeakMotor, ...]
    gyro_bias: float | None


_KEYS = ("description", "duration", "vx", "vy", "heading", "patches", "unload", "weak_motor", "gyro_bias")


def read_manoeuvre(name: str, value, where: Where) -> Manoeuvre:
    spec = table(value, where)
    keys(spec, _KEYS, ("description", "duration"), where)
    duration = setting(spec["duration"], where.at("duration"), Limits(unit="s", lo=0.0, lo_open=True)).value
    curves = {k: read_curve(spec[k], where.at(k), _CURVE_UNITS[k], duration) if k in spec else ZERO
              for k in _CURVE_UNITS}
    bias = spec.get("gyro_bias")
    return Manoeuvre(
        name=name, description=string(spec["description"], where.at("description")), duration=duration, **curves,
        patches=tuple(read_patch(p, w) for p, w in _items(spec, "patches", where)),
        unloads=tuple(read_unload(u, w, duration) for u, w in _items(spec, "unload", where)),
        weak_motors=tuple(read_weak_motor(m, w) for m, w in _items(spec, "weak_motor", where)),
        gyro_bias=None if bias is None else setting(bias, where.at("gyro_bias"), Limits(unit="rad/s")).value)


def read_curve(value, where: Where, si_unit: str, duration: float) -> Curve:
    spec = table(value, where)
    keys(spec, ("t", "value", "unit"), ("t", "value", "unit"), where)
    factor = unit_factor(spec["unit"], where.at("unit"), si_unit)
    t = numbers(spec["t"], where.at("t"))
    if not t:
        raise where.at("t").error("expected at least one point")
    v = numbers(spec["value"], where.at("value"), length=len(t))
    if t[0] < 0 or any(b < a for a, b in zip(t, t[1:])) or t[-1] > duration:
        raise where.at("t").error(f"times must be non-decreasing and lie in [0, duration = {duration:g} s]")
    return Curve(t=tuple(t), value=tuple(x * factor for x in v))


def read_patch(value, where: Where) -> Patch:
    spec = table(value, where)
    keys(spec, ("x", "y", "unit", "mu", "wheels"), ("x", "y", "unit", "mu"), where)
    factor = unit_factor(spec["unit"], where.at("unit"), "m")
    x = tuple(e * factor for e in interval(spec["x"], where.at("x")))
    y = tuple(e * factor for e in interval(spec["y"], where.at("y")))
    mu = number(spec["mu"], where.at("mu"))
    if not 0.0 <= mu <= 2.0:
        raise where.at("mu").error(f"physically impossible friction coefficient {mu:g}: must lie in [0, 2]")
    wheels = wheel_list(spec["wheels"], where.at("wheels")) if "wheels" in spec else tuple(range(4))
    return Patch(x=x, y=y, mu=mu, wheels=wheels)


def read_unload(value, where: Where, duration: float) -> Unload:
    spec = table(value, where)
    keys(spec, ("wheels", "factor", "t"), ("wheels", "factor", "t"), where)
    factor = number(spec["factor"], where.at("factor"))
    if factor < 0:
        raise where.at("factor").error(f"a normal-load factor cannot be negative, got {factor:g}")
    t0, t1 = interval(spec["t"], where.at("t"))
    if t0 < 0 or t1 > duration:
        raise where.at("t").error(f"window must lie in [0, duration = {duration:g} s]")
    return Unload(wheels=wheel_list(spec["wheels"], where.at("wheels")), factor=factor, t=(t0, t1))


def read_weak_motor(value, where: Where) -> WeakMotor:
    spec = table(value, where)
    keys(spec, ("wheel", "duty_factor"), ("wheel", "duty_factor"), where)
    factor = number(spec["duty_factor"], where.at("duty_factor"))
    if not 0.0 <= factor <= 1.0:
        raise where.at("duty_factor").error(f"duty factor must lie in [0, 1], got {factor:g}")
    return WeakMotor(wheel=wheel_index(spec["wheel"], where.at("wheel")), duty_factor=factor)


def wheel_index(value, where: Where) -> int:
    name = string(value, where)
    if name not in WHEELS:
        raise where.error(f"unknown wheel {name!r}; expected one of {list(WHEELS)}")
    return WHEELS.index(name)


def wheel_list(value, where: Where) -> tuple[int, ...]:
    if not isinstance(value, list) or not value:
        raise where.error("expected a non-empty list of wheel names")
    return tuple(wheel_index(v, where.at(i)) for i, v in enumerate(value))


def _items(spec: dict, key: str, where: Where):
    items = spec.get(key, [])
    if not isinstance(items, list):
        raise where.at(key).error("expected an array of tables ([[...]])")
    return [(item, where.at(key).at(i)) for i, item in enumerate(items)]
